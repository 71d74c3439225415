//! `robot design`: LQR gains for the robot from its own model; `robot analyze`: the poles,
//! margins and frequency response of the loop of given gains (docs/analyze.md).

use clap::{Args, Parser, Subcommand, ValueEnum};
use robot_physics::robot::Input;
use robot_tool::analysis::{Analysis, report};
use robot_tool::analyze::Time;
use robot_tool::design::{DEFAULT_WEIGHTS, Weights, design};
use robot_tool::output::{defaults_source, parameter_file};
use robot_tool::setup::Setup;
use std::path::PathBuf;
use std::process::ExitCode;
use system_description::ParameterFile;

#[derive(Parser)]
#[command(name = "robot", about = "The self-balancing robot's design tool")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum Mode {
    Lqr,
    Pid,
}

#[derive(Subcommand)]
enum Command {
    /// Linearise the plant at upright, print A, B, the open-loop poles, the continuous and
    /// discrete LQR gains with their closed-loop poles, and the lqr/pid gains of the
    /// controller checked in the sampled loop; write them as a parameter file.
    Design(DesignArgs),
    /// The loop of the given gains: the closed-loop poles of the sampled loop, its gain,
    /// phase, delay and latency margins, and the Bode and Nyquist plots of the loop broken
    /// at the plant input (PNG and SVG).
    Analyze(AnalyzeArgs),
}

#[derive(Args)]
struct DesignArgs {
    /// Parameter files (cosim's format) over the FMUs' defaults; later files win.
    #[arg(long = "params", value_name = "FILE")]
    params: Vec<PathBuf>,
    /// The pure cart-pendulum: motors off, input u = F (N) on the base.
    #[arg(long)]
    motor_off: bool,
    /// Q = diag(q1, q2, q3, q4) on (p, theta, p_dot, theta_dot).
    #[arg(long, value_delimiter = ',', default_values_t = DEFAULT_WEIGHTS.q)]
    q: Vec<f64>,
    /// R on the input (command counts squared, or N squared with --motor-off).
    #[arg(long, default_value_t = DEFAULT_WEIGHTS.r)]
    r: f64,
    /// The pid mode's weight on the integral of p (m s) squared.
    #[arg(long, default_value_t = DEFAULT_WEIGHTS.integral)]
    integral_weight: f64,
    /// Sample period of the discrete design, s (default: the controller's sample_period).
    #[arg(long)]
    period: Option<f64>,
    /// The mode the parameter file selects.
    #[arg(long, value_enum, default_value = "lqr")]
    mode: Mode,
    /// Write the gains as a parameter file for `cosim run --params`.
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Write A, B, Q, R and each LQR's Riccati solution and gain as JSON.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Design for the default robot and rewrite controller/src/mode_defaults.rs (the
    /// start values of the lqr and pid gains).
    #[arg(long, conflicts_with_all = ["params", "motor_off", "q", "r", "integral_weight", "period", "output", "json"])]
    defaults: bool,
}

impl DesignArgs {
    fn weights(&self) -> Result<Weights, String> {
        let q: [f64; 4] = self
            .q
            .as_slice()
            .try_into()
            .map_err(|_| format!("--q: four weights q1,q2,q3,q4 are needed, not {}", self.q.len()))?;
        if !(self.r.is_finite() && self.r > 0.0) {
            return Err(format!("--r {}: the input weight must be a positive number", self.r));
        }
        if let Some(bad) = q
            .iter()
            .chain([&self.integral_weight])
            .find(|w| !(w.is_finite() && **w >= 0.0))
        {
            return Err(format!(
                "weight {bad}: the state weights must be finite and not negative"
            ));
        }
        Ok(Weights {
            q,
            r: self.r,
            integral: self.integral_weight,
        })
    }

    /// The plant and controller figures, and the input the design is for.
    fn setup(&self) -> Result<(Setup, Input), String> {
        let files = load_parameter_files(&self.params)?;
        let mut setup = Setup::load(&files)?;
        if let Some(period) = self.period {
            if !(period.is_finite() && period > 0.0) {
                return Err(format!(
                    "--period {period}: a sample period is a positive number of seconds"
                ));
            }
            setup.sample_period = period;
        }
        if self.motor_off {
            setup.robot.motor_enabled = false;
            return Ok((setup, Input::ExternalForce));
        }
        Ok((setup, Input::MotorCommand))
    }

    fn run(&self) -> Result<(), String> {
        let weights = self.weights()?;
        let (setup, input) = self.setup()?;
        let designed = design(&setup, input, &weights)?;
        let motor = setup.robot.motor;
        let input_name = if self.motor_off {
            "F (N)".to_string()
        } else {
            format!(
                "motor command (counts; the motor model gives {:.6} V per count, linear for |u| < {})",
                motor.voltage(1.0),
                motor.command_full_scale
            )
        };
        let closed_loop = setup.closed_loop(pd_controller::design::Law::Fig5(setup.pd_gains));
        let sampling = format!(
            "IR held {} samples and {} samples late, motor refreshed every {}, one-step delay, alpha filters",
            closed_loop.ir_hold, closed_loop.ir_latency, closed_loop.motor_refresh
        );
        print!("{}", robot_tool::output::report(&designed, &input_name, &sampling));
        if let Some(path) = &self.json {
            let json = robot_tool::output::design_json(&designed, &weights.q, weights.r);
            std::fs::write(path, serde_json::to_string_pretty(&json).expect("numbers"))
                .map_err(|e| format!("{}: {e}", path.display()))?;
        }
        let modes = designed.modes.as_ref();
        if self.defaults {
            let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../controller/src/mode_defaults.rs");
            let source = defaults_source(modes.expect("the motor-command design has mode gains"));
            std::fs::write(path, source).map_err(|e| format!("{path}: {e}"))?;
            println!("\nwrote {path}");
        } else if let Some(path) = &self.output {
            let modes = modes
                .ok_or("--output: the gains of u = F (--motor-off) cannot drive the controller's motor command")?;
            let mode_name = match self.mode {
                Mode::Lqr => "lqr",
                Mode::Pid => "pid",
            };
            let description = format!(
                "{mode_name} gains from `robot design` (Q = diag{:?}, R = {}, T = {} s)",
                weights.q, weights.r, setup.sample_period
            );
            std::fs::write(path, parameter_file(modes, mode_name, &description))
                .map_err(|e| format!("{}: {e}", path.display()))?;
            println!("\nwrote {}", path.display());
        }
        Ok(())
    }
}

#[derive(Args)]
struct AnalyzeArgs {
    /// Parameter files (cosim's format) over the FMUs' defaults; later files win.
    #[arg(long = "params", value_name = "FILE")]
    params: Vec<PathBuf>,
    /// One parameter over the files, as `cosim run --param` takes it (controller.k_tilt=-3000).
    #[arg(long = "param", value_name = "INSTANCE.NAME=VALUE")]
    param: Vec<String>,
    /// The continuous textbook loop (ideal sensors, no delay) instead of the sampled one.
    #[arg(long)]
    continuous: bool,
    /// The plots go to STEM.png and STEM.svg.
    #[arg(long, short, value_name = "STEM", default_value = "analysis")]
    output: PathBuf,
    /// Also write the poles, margins and crossings (and the continuous model) as JSON.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
}

impl AnalyzeArgs {
    fn run(&self) -> Result<(), String> {
        let mut files = load_parameter_files(&self.params)?;
        for param in &self.param {
            files.push(parameter_of(param)?);
        }
        let setup = Setup::load(&files)?;
        let time = if self.continuous {
            Time::Continuous
        } else {
            Time::Sampled
        };
        let analysis = Analysis::of(&setup, time)?;
        print!("{}", report(&analysis, &setup));
        if let Some(estimator) = setup.unmodelled_estimator {
            eprintln!(
                "robot analyze: note: the loop models the paper's IR tilt; this controller's estimator is {estimator}"
            );
        }
        for warning in analysis.warnings() {
            eprintln!("robot analyze: warning: {warning}");
        }
        let (png, svg) = robot_tool::loop_plot::write(&analysis, &self.output)?;
        println!("wrote {} and {}", png.display(), svg.display());
        if let Some(path) = &self.json {
            let text = serde_json::to_string_pretty(&robot_tool::analysis::json(&analysis)).expect("numbers and text");
            std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
            println!("wrote {}", path.display());
        }
        Ok(())
    }
}

fn load_parameter_files(paths: &[PathBuf]) -> Result<Vec<ParameterFile>, String> {
    paths
        .iter()
        .map(|path| ParameterFile::load(path).map_err(|e| e.to_string()))
        .collect()
}

/// `instance.name=value` as a parameter file of one value, named `--param` in messages.
fn parameter_of(param: &str) -> Result<ParameterFile, String> {
    let (instance, name, value) = cosim::settings::parse_param(param).map_err(|e| e.to_string())?;
    let values = std::collections::BTreeMap::from([(name.to_string(), value)]);
    Ok(ParameterFile {
        description: None,
        parameters: std::collections::BTreeMap::from([(instance.to_string(), values)]),
        file: "--param".into(),
    })
}

fn main() -> ExitCode {
    let (command, result) = match Cli::parse().command {
        Command::Design(args) => ("design", args.run()),
        Command::Analyze(args) => ("analyze", args.run()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("robot {command}: {message}");
            ExitCode::FAILURE
        }
    }
}
