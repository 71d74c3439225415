//! The `cosim` command line: run a system, inspect or simulate one FMU, plot results.

mod robot;

use clap::{Parser, Subcommand};
use cosim::error::system;
use cosim::fmu::Fmu;
use cosim::instance::NonFinite;
use cosim::plot::{self, Panel};
use cosim::recorder::{CsvRecorder, Observer, Progress};
use cosim::settings::{Settings, parse_algorithm, parse_value};
use cosim::sweep::Study;
use cosim::sweep::output::{Summary, SweepCsv};
use cosim::sweep::plot::Chart;
use cosim::sweep::worker::{Isolation, WorkerCommand};
use cosim::system_description::{Algorithm, FmuSpec, SystemDescription, Value};
use cosim::unpack::Limits;
use cosim::view;
use cosim::{Error, FmuSet, Options, Result, System};
use fmi2_model_description::Causality;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

#[derive(Parser)]
#[command(name = "cosim", version, about = "FMI 2.0 Co-Simulation master")]
struct Cli {
    /// Print every FMI call with its arguments and status (to stderr).
    #[arg(long, global = true)]
    log_fmi_calls: bool,
    /// Instantiate with loggingOn and every log category enabled (RUST_LOG=info shows them).
    #[arg(long, global = true)]
    fmu_logging: bool,
    #[command(subcommand)]
    command: Command,
}

/// Start, stop and step overrides shared by `run` and `simulate`.
#[derive(clap::Args)]
struct Timing {
    /// Start time, s.
    #[arg(long)]
    start: Option<f64>,
    /// Stop time, s.
    #[arg(long)]
    stop: Option<f64>,
    /// Base communication step, s.
    #[arg(long)]
    step: Option<f64>,
    /// Time between recorded rows, s (a multiple of the step).
    #[arg(long)]
    output_interval: Option<f64>,
}

/// Limits and checks of a run, shared by `run`, `simulate` and `sweep` (docs/master.md, failure behaviour).
#[derive(clap::Args)]
struct Safety {
    /// End the run with an error when one FMI call has not returned after this many seconds.
    #[arg(long, value_name = "SECONDS")]
    step_timeout: Option<f64>,
    /// What a NaN or infinite Real output answered with fmi2OK does: warn (once per variable) or error.
    #[arg(long, value_name = "WHAT", default_value = "warn", value_parser = parse_non_finite)]
    non_finite: NonFinite,
    /// Largest total size an FMU may unpack to, MiB.
    #[arg(long, value_name = "MIB", default_value_t = 1024)]
    max_unpacked_mib: u64,
    /// Largest size of one file in an FMU, unpacked, MiB.
    #[arg(long, value_name = "MIB", default_value_t = 512)]
    max_entry_mib: u64,
}

impl Safety {
    fn limits(&self) -> Limits {
        Limits {
            total: self.max_unpacked_mib.saturating_mul(1 << 20),
            entry: self.max_entry_mib.saturating_mul(1 << 20),
        }
    }

    /// Installs the emergency paths with the watchdog asked for and sets what a non-finite
    /// output does; the options of the run.
    fn install(&self, options: Options) -> Result<Options> {
        let timeout = match self.step_timeout {
            Some(seconds) if !(seconds > 0.0 && seconds < 1e9) => {
                return Err(system(format!(
                    "--step-timeout {seconds}: must be a positive number of seconds"
                )));
            }
            timeout => timeout.map(Duration::from_secs_f64),
        };
        cosim::emergency::install(timeout);
        Ok(Options {
            non_finite: self.non_finite,
            ..options
        })
    }
}

fn parse_non_finite(text: &str) -> std::result::Result<NonFinite, String> {
    match text {
        "warn" => Ok(NonFinite::Warn),
        "error" => Ok(NonFinite::Error),
        _ => Err(format!("unknown choice '{text}': use warn or error")),
    }
}

/// `--panels`: which panels the plot draws.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Panels {
    Main,
    All,
}

fn parse_panels(text: &str) -> std::result::Result<Panels, String> {
    match text {
        "main" => Ok(Panels::Main),
        "all" => Ok(Panels::All),
        _ => Err(format!("unknown choice '{text}': use main or all")),
    }
}

#[derive(Subcommand)]
enum Command {
    /// Run a system (.json, .ssp or .ssd); without a file, the robot closed loop.
    Run(RunArgs),
    /// Show an FMU's model information, capabilities and variables (like `fmpy info`).
    Info { fmu: PathBuf },
    /// Simulate one FMU; writes an fmpy-compatible CSV (plain variable names).
    Simulate(SimulateArgs),
    /// Plot a results CSV as PNG and SVG.
    Plot(PlotArgs),
    /// Write the animated HTML view of a robot run's CSV (docs/view.md).
    View(ViewArgs),
    /// Run a parameter study (docs/sweep.md): one CSV row of metrics per run, in parallel.
    Sweep(SweepArgs),
    /// Draw a sweep's CSV: a heat map (--x and --y), a line plot (--x) or a histogram.
    PlotSweep(PlotSweepArgs),
    /// Write the HTML view of a sweep (docs/view.md): a heat map linking to each run's view.
    ViewSweep(ViewSweepArgs),
    /// The worker process of `cosim sweep`: run numbers on stdin, outcomes on stdout.
    #[command(hide = true)]
    SweepWorker(SweepWorkerArgs),
}

#[derive(clap::Args)]
struct RunArgs {
    /// A system file: .json (docs/master.md), .ssp or .ssd.
    system: Option<PathBuf>,
    /// Results CSV.
    #[arg(short, long, default_value = "results.csv")]
    output: PathBuf,
    /// Skip writing <output>.png and <output>.svg.
    #[arg(long)]
    no_plot: bool,
    /// Also write <output>.html, the animated view of the robot (docs/view.md).
    #[arg(long)]
    view: bool,
    /// The plot's panels: main (a robot run's tilt, position, command, voltage, IR
    /// counts) or all (every column, one quantity per panel).
    #[arg(long, value_parser = parse_panels, default_value = "main")]
    panels: Panels,
    #[command(flatten)]
    timing: Timing,
    /// jacobi or gauss-seidel.
    #[arg(long, value_parser = parse_algorithm)]
    algorithm: Option<Algorithm>,
    /// No exchange in initialization: connected inputs keep their start values until
    /// their source has stepped once, as in fmpy.ssp (docs/master.md).
    #[arg(long)]
    no_initial_exchange: bool,
    /// A parameter of one instance, instance.name=value (repeatable), e.g.
    /// plant.theta0=0.1 or controller.k_tilt=-5000; or a field of the signal into an input,
    /// instance.input.field=value, e.g. plant.disturbance_force.time=12.
    #[arg(long = "param", value_name = "INSTANCE.NAME=VALUE")]
    params: Vec<String>,
    /// A parameter file (JSON: {"parameters": {"instance": {"name": value}}}) applied over
    /// the system's values (repeatable, later files win; --param wins over files), e.g.
    /// systems/params/vex-like.json.
    #[arg(long = "params", value_name = "FILE")]
    parameter_files: Vec<PathBuf>,
    #[command(flatten)]
    safety: Safety,
}

#[derive(clap::Args)]
struct SimulateArgs {
    fmu: PathBuf,
    /// Input CSV in fmpy format: a `time` column, then one column per input name.
    #[arg(short, long)]
    input: Option<PathBuf>,
    /// Results CSV (default: <model>_out.csv).
    #[arg(short, long)]
    output: Option<PathBuf>,
    #[command(flatten)]
    timing: Timing,
    /// A parameter or start value, name=value (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE")]
    params: Vec<String>,
    #[command(flatten)]
    safety: Safety,
}

#[derive(clap::Args)]
struct PlotArgs {
    csv: PathBuf,
    /// Columns to plot, one per panel (comma separated; default: the --panels).
    #[arg(long, value_delimiter = ',')]
    vars: Vec<String>,
    /// Without --vars or --group: main (a robot run's first panels; any other CSV: all)
    /// or all (every column, one quantity per panel).
    #[arg(long, value_parser = parse_panels, default_value = "main")]
    panels: Panels,
    /// A panel holding several columns, comma separated (repeatable).
    #[arg(long)]
    group: Vec<String>,
    /// Output stem (default: the CSV's path without extension).
    #[arg(short, long)]
    output: Option<PathBuf>,
}

#[derive(clap::Args)]
struct ViewArgs {
    /// Results CSVs of robot runs: the first one's view, compared with the others (their
    /// lines on its plots, one colour per run; their robots translucent).
    #[arg(required = true)]
    csv: Vec<PathBuf>,
    /// A parameter of the N-th run alone (1 is the first CSV), N:INSTANCE.NAME=VALUE
    /// (repeatable): what the compared runs were given differently.
    #[arg(long = "param-of", value_name = "N:INSTANCE.NAME=VALUE")]
    param_of: Vec<String>,
    /// The system the run came from, for the plant's parameters (default: the robot's).
    #[arg(long)]
    system: Option<PathBuf>,
    /// A parameter the run was given on the command line, instance.name=value (repeatable).
    #[arg(long = "param", value_name = "INSTANCE.NAME=VALUE")]
    params: Vec<String>,
    /// A parameter file the run was given (repeatable, as for `cosim run`).
    #[arg(long = "params", value_name = "FILE")]
    parameter_files: Vec<PathBuf>,
    /// The HTML file (default: the CSV's path with .html).
    #[arg(short, long)]
    output: Option<PathBuf>,
}

#[derive(clap::Args)]
struct SweepArgs {
    /// The study file (JSON, docs/sweep.md).
    study: PathBuf,
    /// Output CSV (default: the study's name with .csv, in the current folder).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Threads (default: every core).
    #[arg(long, short)]
    jobs: Option<usize>,
    /// Run only the i-th of n consecutive index ranges (1 <= i <= n), e.g. 2/4.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Run every run on a thread of this process instead of a worker process: no processes
    /// to start, but an FMU that crashes or exits ends the study (docs/sweep.md).
    #[arg(long)]
    no_isolation: bool,
    /// Also write the sweep's view, <output>.html, as `cosim view-sweep` does (docs/view.md).
    #[arg(long)]
    view: bool,
    #[command(flatten)]
    safety: Safety,
}

/// `cosim sweep-worker`: the worker process of a study (docs/sweep.md, isolation).
#[derive(clap::Args)]
struct SweepWorkerArgs {
    study: PathBuf,
    #[command(flatten)]
    safety: Safety,
}

#[derive(clap::Args)]
struct PlotSweepArgs {
    /// A CSV written by `cosim sweep`.
    csv: PathBuf,
    /// The metric to draw (a column of the CSV).
    #[arg(long)]
    metric: String,
    /// The varied parameter along x (without it: a histogram of the metric).
    #[arg(long)]
    x: Option<String>,
    /// The varied parameter along y: a heat map.
    #[arg(long, requires = "x")]
    y: Option<String>,
    /// The column that marks a run (default: stopped_at, when the study has a stop condition).
    #[arg(long)]
    mark: Option<String>,
    /// Output stem (default: the CSV's path without extension).
    #[arg(short, long)]
    output: Option<PathBuf>,
}

#[derive(clap::Args)]
struct ViewSweepArgs {
    /// A CSV written by `cosim sweep`.
    csv: PathBuf,
    /// The study file it was written from.
    #[arg(long)]
    study: PathBuf,
    /// The metric drawn first (default: the study's best, else its first metric).
    #[arg(long)]
    metric: Option<String>,
    /// The varied parameter along x (default: the design's first).
    #[arg(long)]
    x: Option<String>,
    /// The varied parameter along y (default: the design's second, if any, unless --x is
    /// given: --x alone draws a line plot).
    #[arg(long)]
    y: Option<String>,
    /// Also run these runs (comma separated) with their views, into <page>-runs/.
    #[arg(long, value_delimiter = ',')]
    runs: Vec<usize>,
    /// Also run the K best runs by the study's `best`, with their views.
    #[arg(long, value_name = "K")]
    best: Option<usize>,
    /// The HTML file (default: the CSV's path with .html).
    #[arg(short, long)]
    output: Option<PathBuf>,
}

/// Writes `<base>.png` and `<base>.svg` and says so: the panels, and the constant
/// columns of the CSV (`every_constant`) or of the panels in a table.
fn plot_next_to(table: &cosim::csv::Table, panels: &[Panel], every_constant: bool, base: &Path) -> Result<()> {
    let (svg, png) = (base.with_extension("svg"), base.with_extension("png"));
    let mut constants = plot::constant_columns(table);
    constants.retain(|(name, _)| every_constant || panels.iter().any(|p| p.columns.contains(name)));
    plot::plot(table, panels, &constants, &svg, &png)?;
    eprintln!("plotted {} and {}", png.display(), svg.display());
    Ok(())
}

fn stem(path: &Path) -> PathBuf {
    path.with_extension("")
}

/// Runs a system into a CSV file and reports the run.
fn run_system(system: &mut System, output: &Path, plain_names: bool) -> Result<()> {
    let mut csv = CsvRecorder::create(output, plain_names)?;
    let mut progress = Progress::new();
    let stats = system.run(&mut [&mut csv as &mut dyn Observer, &mut progress])?;
    eprintln!(
        "{} steps to t = {:?} in {:.3} s ({:.2} µs per step); wrote {}",
        stats.steps,
        stats.final_time,
        stats.seconds,
        stats.seconds * 1e6 / stats.steps.max(1) as f64,
        output.display()
    );
    Ok(())
}

impl RunArgs {
    /// What the options change on the system.
    fn settings(&self) -> Settings {
        Settings {
            start_time: self.timing.start,
            stop_time: self.timing.stop,
            step_size: self.timing.step,
            output_interval: self.timing.output_interval,
            algorithm: self.algorithm,
            initial_exchange: self.no_initial_exchange.then_some(false),
            ..parameter_settings(&self.parameter_files, &self.params)
        }
    }
}

/// `cosim run`: a system file, or the embedded robot system, with the options applied.
fn run(args: RunArgs, options: Options) -> Result<()> {
    let options = args.safety.install(options)?;
    let settings = args.settings();
    let description = described_system(args.system.as_deref(), &settings)?;
    let args_system: Vec<PathBuf> = args.system.iter().chain(&settings.parameter_files).cloned().collect();
    let RunArgs {
        output,
        no_plot,
        view,
        safety,
        panels,
        ..
    } = args;
    let mut outputs = vec![output.clone()];
    if !no_plot {
        outputs.extend([stem(&output).with_extension("png"), stem(&output).with_extension("svg")]);
    }
    if view {
        outputs.push(view::path_beside(&output));
    }
    let mut inputs: Vec<PathBuf> = args_inputs(&description);
    inputs.extend(args_system.iter().cloned());
    refuse_overwrite(&outputs, &inputs)?;
    create_folder_of(&output)?;
    let fmus = FmuSet::load_with(&description, safety.limits())?;
    let mut system = System::new(&description, &fmus, options)?;
    run_system(&mut system, &output, false)?;
    if !no_plot {
        let table = cosim::csv::Table::read(&output)?;
        let units: Vec<(String, Option<String>)> = system
            .columns()
            .iter()
            .map(|c| (c.name.clone(), c.unit.clone()))
            .collect();
        plot_next_to(&table, &chosen_panels(&table, &units, panels), true, &stem(&output))?;
    }
    if view {
        write_view(&output, &description, &fmus, &view::path_beside(&output))?;
    }
    Ok(())
}

/// Makes the folder an output goes in, so that a command such as a sweep page's
/// `-o pd-gains-runs/run-17.csv` works as printed.
fn create_folder_of(output: &Path) -> Result<()> {
    match output.parent().filter(|folder| !folder.as_os_str().is_empty()) {
        Some(folder) => std::fs::create_dir_all(folder)
            .map_err(|e| system(format!("{}: cannot create the folder ({e})", folder.display()))),
        None => Ok(()),
    }
}

/// The files a system reads besides its own: FMUs and its input CSV.
fn args_inputs(description: &SystemDescription) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = description.fmus.iter().map(|f| description.resolve(&f.path)).collect();
    files.extend(description.input_csv.iter().map(|csv| description.resolve(csv)));
    files
}

/// Refuses to write an output over one of the inputs (a typo such as `-o s.json`).
fn refuse_overwrite(outputs: &[PathBuf], inputs: &[PathBuf]) -> Result<()> {
    let same = |a: &Path, b: &Path| match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    for output in outputs {
        if let Some(input) = inputs.iter().find(|input| same(output, input)) {
            return Err(system(format!(
                "{}: the output would overwrite the input {} (choose another output)",
                output.display(),
                input.display()
            )));
        }
    }
    Ok(())
}

/// A system file, or the embedded robot system, with the settings applied.
fn described_system(path: Option<&Path>, settings: &Settings) -> Result<SystemDescription> {
    let mut description = match path {
        Some(path) => SystemDescription::load(path)?,
        None => robot::default_system(),
    };
    settings.apply(&mut description)?;
    Ok(description)
}

/// The settings of `--params` files and `--param`s alone.
fn parameter_settings(parameter_files: &[PathBuf], params: &[String]) -> Settings {
    Settings {
        parameter_files: parameter_files.to_vec(),
        params: params.to_vec(),
        ..Settings::default()
    }
}

/// Writes the view and says where.
fn write_view(csv: &Path, description: &SystemDescription, fmus: &FmuSet, output: &Path) -> Result<()> {
    view::write(csv, description, fmus, output)?;
    eprintln!("wrote the view {}", output.display());
    Ok(())
}

/// `cosim view`: the view of CSVs written before, each with the system's parameters, the
/// `--param`s and its own `--param-of`s.
fn view_csv(args: ViewArgs) -> Result<()> {
    let mut descriptions = Vec::with_capacity(args.csv.len());
    for run in 1..=args.csv.len() {
        let mut params = args.params.clone();
        params.extend(params_of_run(&args.param_of, run, args.csv.len())?);
        let settings = parameter_settings(&args.parameter_files, &params);
        descriptions.push(described_system(args.system.as_deref(), &settings)?);
    }
    let fmus = FmuSet::load(&descriptions[0])?;
    let output = args.output.unwrap_or_else(|| view::path_beside(&args.csv[0]));
    let mut inputs = args.csv.clone();
    inputs.extend(args.system.iter().chain(&args.parameter_files).cloned());
    refuse_overwrite(std::slice::from_ref(&output), &inputs)?;
    let runs: Vec<(&Path, &SystemDescription)> = args.csv.iter().map(PathBuf::as_path).zip(&descriptions).collect();
    view::write_compared(&runs, &fmus, &output)?;
    eprintln!("wrote the view {}", output.display());
    Ok(())
}

/// The `--param-of N:INSTANCE.NAME=VALUE` of run `run` (of `runs`), as `--param`s.
fn params_of_run(param_of: &[String], run: usize, runs: usize) -> Result<Vec<String>> {
    let mut params = Vec::new();
    for text in param_of {
        let parsed = text
            .split_once(':')
            .and_then(|(n, p)| Some((n.parse::<usize>().ok()?, p)));
        match parsed {
            Some((n, param)) if (1..=runs).contains(&n) => {
                if n == run {
                    params.push(param.to_string());
                }
            }
            _ => {
                return Err(system(format!(
                    "--param-of {text}: expected N:INSTANCE.NAME=VALUE, N a run from 1 to {runs}"
                )));
            }
        }
    }
    Ok(params)
}

/// `--param name=value` of `cosim simulate` into the parameters or the start values.
fn sort_simulate_params(fmu: &Fmu, params: &[String]) -> Result<(BTreeMap<String, Value>, BTreeMap<String, Value>)> {
    let (mut parameters, mut start_values) = (BTreeMap::new(), BTreeMap::new());
    for param in params {
        let (key, value) = param
            .split_once('=')
            .ok_or_else(|| system(format!("--param {param}: expected name=value")))?;
        let variable = fmu.variable(key).ok_or_else(|| {
            system(format!(
                "--param {param}: {} {}",
                fmu.name,
                fmu.description.missing_variable(key)
            ))
        })?;
        let value = parse_value(value).ok_or_else(|| {
            system(format!(
                "--param {param}: '{value}' is not a number, true/false or an item name"
            ))
        })?;
        if variable.causality == Causality::Parameter {
            parameters.insert(key.to_string(), value)
        } else {
            start_values.insert(key.to_string(), value)
        };
    }
    Ok((parameters, start_values))
}

/// `cosim simulate`: one FMU alone, times from its default experiment, inputs from a CSV
/// of plain names, results with plain names.
fn simulate(args: SimulateArgs, options: Options) -> Result<()> {
    let options = args.safety.install(options)?;
    let SimulateArgs {
        fmu: path,
        input,
        output,
        timing,
        params,
        safety,
    } = args;
    let fmu = Fmu::open_with(&path, safety.limits())?;
    let name = fmu.model_identifier().to_string();
    let experiment = fmu.description.default_experiment.unwrap_or_default();
    let start_time = timing.start.or(experiment.start_time).unwrap_or(0.0);
    let stop_time = timing.stop.or(experiment.stop_time).unwrap_or(start_time + 1.0);
    let step_size = timing
        .step
        .or(experiment.step_size)
        .unwrap_or((stop_time - start_time) / 500.0);
    let (parameters, start) = sort_simulate_params(&fmu, &params)?;
    let path = path.display().to_string();
    let description = SystemDescription {
        fmus: vec![FmuSpec {
            path: path.clone(),
            name: name.clone(),
            parameters,
            start,
            step_multiple: 1,
            logging: false,
        }],
        connections: Vec::new(),
        signals: Vec::new(),
        input_csv: input.map(|p| p.display().to_string()),
        record: Vec::new(),
        start_time,
        stop_time,
        step_size,
        output_interval: timing.output_interval,
        parameter_files: Vec::new(),
        algorithm: Algorithm::GaussSeidel,
        order: Vec::new(),
        initial_exchange: true,
        base: Default::default(),
        plain_input_instance: Some(name.clone()),
    };
    let output = output.unwrap_or_else(|| PathBuf::from(format!("{name}_out.csv")));
    let mut fmus = FmuSet::default();
    fmus.insert(&path, fmu);
    let mut system = System::new(&description, &fmus, options)?;
    run_system(&mut system, &output, true)
}

/// The `--panels` of a CSV: a robot run's main ones (any other CSV's: all), or all.
fn chosen_panels(table: &cosim::csv::Table, units: &[(String, Option<String>)], panels: Panels) -> Vec<Panel> {
    let main = (panels == Panels::Main).then(|| plot::main_panels(table)).flatten();
    main.unwrap_or_else(|| plot::panels_per_quantity(table, units))
}

/// `cosim plot`: chosen columns one per panel, or groups of columns per panel.
fn plot_csv(args: PlotArgs) -> Result<()> {
    let PlotArgs {
        csv,
        vars,
        group,
        output,
        panels,
    } = args;
    let table = cosim::csv::Table::read(&csv)?;
    for name in vars
        .iter()
        .map(String::as_str)
        .chain(group.iter().flat_map(|g| g.split(',')))
    {
        if table.column(name.trim()).is_none() {
            return Err(system(format!("{}: no column '{}'", csv.display(), name.trim())));
        }
    }
    let chosen = vars.is_empty() && group.is_empty();
    let panels: Vec<Panel> = if chosen {
        let units: Vec<(String, Option<String>)> = table.names.iter().skip(1).map(|n| (n.clone(), None)).collect();
        chosen_panels(&table, &units, panels)
    } else if group.is_empty() {
        plot::panels_per_column(&table, &vars, 16)
    } else {
        group
            .iter()
            .map(|g| Panel {
                title: g.clone(),
                columns: g.split(',').map(|c| c.trim().to_string()).collect(),
            })
            .collect()
    };
    plot_next_to(&table, &panels, chosen, &output.unwrap_or_else(|| stem(&csv)))
}

/// `cosim sweep`: every run of a study (or of one shard) on `--jobs` threads, rows in run
/// order into the CSV, the summary on stdout.
fn sweep(args: SweepArgs, options: Options) -> Result<()> {
    let options = args.safety.install(options)?;
    let study = Study::load(&args.study, args.safety.limits())?;
    let runs = match &args.shard {
        Some(shard) => cosim::sweep::shard(shard, study.runs())?,
        None => 0..study.runs(),
    };
    let jobs = cosim::sweep::jobs(args.jobs)?;
    let output = args
        .output
        .unwrap_or_else(|| PathBuf::from(args.study.file_stem().unwrap_or_default()).with_extension("csv"));
    let mut inputs = args_inputs(&study.description);
    inputs.push(args.study.clone());
    refuse_overwrite(std::slice::from_ref(&output), &inputs)?;
    let isolation = match args.no_isolation {
        true => Isolation::Threads,
        false => Isolation::Processes(worker_command(&args.study, &args.safety, &options)?),
    };
    let mut csv = SweepCsv::create(&output, &study)?;
    let mut summary = Summary::new(&study);
    let started = std::time::Instant::now();
    // A failed write of the CSV says itself what the file keeps; other failures say it here.
    let mut write_failed = false;
    let ran = cosim::sweep::pool::run(&study, runs.clone(), jobs, options, &isolation, &mut |outcome| {
        summary.add(&study, outcome);
        csv.write(outcome).inspect_err(|_| write_failed = true)
    });
    let finished = csv.finish();
    if let Err(error) = ran {
        if write_failed || error.to_string().starts_with("interrupted:") {
            return Err(error);
        }
        let kept = csv.rows_on_disk();
        return Err(system(format!(
            "{error}; {} keeps the complete rows of its first {kept} runs",
            output.display()
        )));
    }
    finished?;
    if args.view {
        let sweep = view::sweep::Sweep::read(&output, &study)?;
        write_sweep_view(&sweep, &sweep.choose(None, None, None)?, &view::path_beside(&output))?;
    }
    let seconds = started.elapsed().as_secs_f64();
    let report = format!(
        "{} runs ({} to {}) of {} on {jobs} thread{} in {seconds:.3} s ({:.1} runs/s); wrote {}\n{}",
        runs.len(),
        runs.start,
        runs.end.saturating_sub(1),
        study.file,
        if jobs == 1 { "" } else { "s" },
        runs.len() as f64 / seconds,
        output.display(),
        summary.report(&study)
    );
    // A reader that stops early (`| head -1`) is not an error: the rows are in the CSV.
    match std::io::Write::write_all(&mut std::io::stdout().lock(), report.as_bytes()) {
        Err(error) if error.kind() != std::io::ErrorKind::BrokenPipe => Err(error.into()),
        _ => Ok(()),
    }
}

/// The command that starts one worker process of this study: this binary, with the same
/// safety options and logging.
fn worker_command(study: &Path, safety: &Safety, options: &Options) -> Result<WorkerCommand> {
    let program = std::env::current_exe().map_err(|e| system(format!("cannot find the cosim binary: {e}")))?;
    WorkerCommand::new(program, study, safety.limits(), safety.step_timeout, options)
}

/// `cosim sweep-worker`: loads the study as the parent did, then serves its runs.
fn sweep_worker(args: SweepWorkerArgs, options: Options) -> Result<()> {
    let options = args.safety.install(options)?;
    let study = Study::load(&args.study, args.safety.limits())?;
    cosim::sweep::worker::serve(&study, &options)
}

/// `cosim plot-sweep`: the chart the options ask for.
fn plot_sweep(args: PlotSweepArgs) -> Result<()> {
    let chart = match (args.x, args.y) {
        (Some(x), Some(y)) => Chart::HeatMap { x, y },
        (Some(x), None) => Chart::Line { x },
        _ => Chart::Histogram,
    };
    let stem = args.output.unwrap_or_else(|| stem(&args.csv));
    let (png, svg) = cosim::sweep::plot::plot_sweep(&args.csv, &args.metric, &chart, args.mark.as_deref(), &stem)?;
    eprintln!("plotted {} and {}", png.display(), svg.display());
    Ok(())
}

/// `cosim view-sweep`: runs the runs asked for with `cosim run` (the command each run's
/// tooltip shows), then writes the page, which marks the runs whose view exists.
fn view_sweep(args: ViewSweepArgs, options: Options) -> Result<()> {
    let study = Study::load(&args.study, Limits::default())?;
    let sweep = view::sweep::Sweep::read(&args.csv, &study)?;
    let chosen = sweep.choose(args.metric.as_deref(), args.x.as_deref(), args.y.as_deref())?;
    let page = args.output.unwrap_or_else(|| view::path_beside(&args.csv));
    for index in sweep.selected(&args.runs, args.best)? {
        let arguments = view::sweep::rerun_arguments(&study, &page, index);
        eprintln!("run {index}: {}", view::sweep::shell_line(&arguments));
        let words = ["cosim", "run"].into_iter().map(String::from).chain(arguments);
        if let Command::Run(run_args) = Cli::try_parse_from(words).map_err(|e| system(e.to_string()))?.command {
            run(run_args, options.clone())?;
        }
    }
    write_sweep_view(&sweep, &chosen, &page)
}

/// Writes the sweep's page and says where.
fn write_sweep_view(sweep: &view::sweep::Sweep, chosen: &view::sweep::Chosen, page: &Path) -> Result<()> {
    sweep.write(chosen, page)?;
    eprintln!("wrote the sweep's view {}", page.display());
    Ok(())
}

fn main_result(cli: Cli) -> Result<()> {
    let options = Options {
        log_calls: cli.log_fmi_calls,
        fmu_logging: cli.fmu_logging,
        non_finite: NonFinite::Warn,
        stop: Default::default(),
    };
    cosim::logging::install();
    cosim::interrupt::install();
    match cli.command {
        Command::Run(args) => run(args, options),
        Command::Info { fmu } => {
            print!("{}", cosim::info::describe(&Fmu::open(&fmu)?));
            Ok(())
        }
        Command::Simulate(args) => simulate(args, options),
        Command::Plot(args) => plot_csv(args),
        Command::View(args) => view_csv(args),
        Command::Sweep(args) => sweep(args, options),
        Command::PlotSweep(args) => plot_sweep(args),
        Command::ViewSweep(args) => view_sweep(args, options),
        Command::SweepWorker(args) => sweep_worker(args, options),
    }
}

/// What to do about an error in this workspace: a missing FMU under an `fmu` folder is
/// one `cargo xtask package` makes (the generic library does not know that).
fn hint_for(error: &Error) -> &'static str {
    match error {
        Error::FmuNotFound { path }
            if path.components().any(|c| c.as_os_str() == "fmu") && path.extension().is_some_and(|e| e == "fmu") =>
        {
            ": run `cargo xtask package`"
        }
        _ => "",
    }
}

fn main() -> ExitCode {
    match main_result(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line whatever the message quotes: a name holding a newline or a terminal
            // escape cannot forge a second `cosim: error:` line or restyle the terminal.
            let message = format!("{e}{}", hint_for(&e));
            eprintln!("cosim: error: {}", system_description::error::shown(&message));
            ExitCode::FAILURE
        }
    }
}
