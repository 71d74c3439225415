//! The stepping loops: the trivial chain against the raw floor, and the robot's closed
//! loop (loop only, and the whole process) against the other tools.

use crate::raw::{Raw, vr};
use crate::tools::{loop_per_step, process_seconds, python};
use crate::{CHAIN, SSP, SSP_FMI3, STEP, Settings, Table, per, seconds, times};
use cosim::system_description::{Algorithm, SystemDescription};
use cosim::{FmuSet, Options, System};
use std::ffi::OsString;
use std::path::Path;
use std::process::Command;

const TOOLS: [(&str, &str); 3] = [
    ("fmpy", "fmpy FMU2Slave loop"),
    ("libcosim", "libcosim"),
    ("ecos", "ecos"),
];

/// Seconds per step of `cosim`'s stepping loop (library, no observer), from an initialized system.
fn cosim_per_step(description: &SystemDescription, fmus: &FmuSet) -> f64 {
    let mut system = System::new(description, fmus, Options::default()).unwrap_or_else(|e| panic!("{e}"));
    system.initialize().unwrap_or_else(|e| panic!("{e}"));
    let steps = system.steps();
    let elapsed = seconds(|| {
        while system.tick() < steps {
            system.step().unwrap_or_else(|e| panic!("{e}"));
        }
    });
    elapsed / steps as f64
}

fn load(path: &str, settings: &Settings) -> (SystemDescription, FmuSet) {
    let mut description = SystemDescription::load(Path::new(path)).unwrap_or_else(|e| panic!("{e}"));
    description.stop_time = description.start_time + settings.stop();
    let fmus = FmuSet::load(&description).unwrap_or_else(|e| panic!("{e}"));
    (description, fmus)
}

/// The raw loop over the chain's two binaries in the master's Jacobi order: per step and
/// FMU one set, one step, one get (the 6 FMI calls of `cosim`).
fn raw_chain_per_step(description: &SystemDescription, fmus: &FmuSet, steps: u64) -> f64 {
    let loaded = |index: usize| fmus.get(&description.fmus[index].path).expect("loaded");
    let (gain_fmu, integrator_fmu) = (loaded(0), loaded(1));
    let gain = Raw::new(gain_fmu, "gain", &[]);
    let integrator = Raw::new(integrator_fmu, "integrator", &[]);
    let (gain_u, gain_y) = (vr(gain_fmu, "u"), vr(gain_fmu, "y"));
    let (integrator_u, integrator_x) = (vr(integrator_fmu, "u"), vr(integrator_fmu, "x"));
    let (mut y, mut x) = (0.0, 0.0);
    let elapsed = seconds(|| {
        for tick in 0..steps {
            let time = tick as f64 * STEP;
            gain.set(gain_u, x);
            gain.step(time, STEP);
            integrator.set(integrator_u, y);
            integrator.step(time, STEP);
            y = gain.get(gain_y);
            x = integrator.get(integrator_x);
        }
    });
    std::hint::black_box((x, y));
    elapsed / steps as f64
}

/// Gain ⇄ Integrator: the master's overhead against the floor and the other tools.
pub fn chain(settings: &Settings, table: &mut Table) {
    let (mut description, fmus) = load(CHAIN, settings);
    let floor = settings.best(|| raw_chain_per_step(&description, &fmus, settings.steps));
    table.add(
        "chain",
        "raw loop (the floor)",
        per(floor, "step"),
        "6 FMI calls per step".into(),
    );
    let mut jacobi = 0.0;
    for (algorithm, name) in [(Algorithm::Jacobi, "Jacobi"), (Algorithm::GaussSeidel, "Gauss-Seidel")] {
        description.algorithm = algorithm;
        let cost = settings.best(|| cosim_per_step(&description, &fmus));
        if algorithm == Algorithm::Jacobi {
            jacobi = cost;
        }
        table.add(
            "chain",
            &format!("cosim, {name}"),
            per(cost, "step"),
            format!("{} the floor (target ≤ 1.5×)", times(cost, floor)),
        );
    }
    for (tool, name) in TOOLS {
        let cost = loop_per_step(settings, tool, CHAIN);
        table.add(
            "chain",
            name,
            per(cost, "step"),
            format!("{} the floor, {} cosim", times(cost, floor), times(cost, jacobi)),
        );
    }
}

/// The robot's closed loop from the SSP: the loop alone (the FMI 2.0 and the FMI 3.0
/// pair), then the whole process with a CSV of every step.
pub fn robot(settings: &Settings, table: &mut Table) {
    // The best time of a step of the loop alone, loaded from `ssp`.
    let loop_cost = |ssp| {
        let (description, fmus) = load(ssp, settings);
        settings.best(|| cosim_per_step(&description, &fmus))
    };
    let cosim = loop_cost(SSP);
    table.add(
        "robot loop",
        "cosim",
        per(cosim, "step"),
        "loop only, no recording".into(),
    );
    let fmi3 = loop_cost(SSP_FMI3);
    table.add(
        "robot loop",
        "cosim, the FMI 3.0 pair",
        per(fmi3, "step"),
        format!("{} the FMI 2.0 pair (target ≤ 1.1×)", times(fmi3, cosim)),
    );
    for (tool, name) in TOOLS {
        let cost = loop_per_step(settings, tool, SSP);
        let target = if tool == "fmpy" { " (target ≥ 100×)" } else { "" };
        table.add(
            "robot loop",
            name,
            per(cost, "step"),
            format!("{} cosim{target}", times(cost, cosim)),
        );
    }
    whole_process(settings, table);
}

/// A whole process: its case, what its ratio to `cosim run` is measured against, the
/// program and its arguments.
struct Process<'a> {
    case: &'static str,
    target: &'static str,
    program: Box<dyn Fn() -> Command + 'a>,
    args: Vec<OsString>,
}

/// `cosim run`, fmpy.ssp, libcosim, ecos and the bare Python imports, each for the
/// whole robot run from the SSP with a CSV of every step.
fn processes<'a>(settings: &'a Settings, stop: &str, ssp: &std::path::Path) -> Vec<Process<'a>> {
    let scratch = |file: &str| settings.scratch.path().join(file).into_os_string();
    let tool_run = |tool: &str, output: &str| {
        let args: [OsString; 7] = [
            "process".into(),
            tool.into(),
            ssp.into(),
            "--stop".into(),
            stop.into(),
            "--output".into(),
            scratch(output),
        ];
        args.to_vec()
    };
    vec![
        Process {
            case: "cosim run",
            target: "",
            program: Box::new(|| Command::new(&settings.cosim)),
            args: vec![
                "run".into(),
                SSP.into(),
                "--no-plot".into(),
                "--stop".into(),
                stop.into(),
                "-o".into(),
                scratch("cosim.csv"),
            ],
        },
        Process {
            case: "fmpy.ssp (run_ssp.py)",
            target: " (target ≥ 50×)",
            program: Box::new(|| python(settings, "run_ssp.py")),
            args: vec![
                ssp.into(),
                "--stop".into(),
                stop.into(),
                "-o".into(),
                scratch("fmpy.csv"),
            ],
        },
        Process {
            case: "libcosim (its own CSV writer)",
            target: " (target ≥ 5×)",
            program: Box::new(|| python(settings, "bench_tools.py")),
            args: tool_run("libcosim", "libcosim"),
        },
        Process {
            case: "ecos (its own CSV writer)",
            target: " (target ≥ 5×)",
            program: Box::new(|| python(settings, "bench_tools.py")),
            args: tool_run("ecos", "ecos.csv"),
        },
        Process {
            case: "python, imports only",
            target: ": what every Python run above pays first",
            program: Box::new(|| python(settings, "-c")),
            args: vec!["import fmpy.ssp.simulation, libcosimpy.CosimExecution, ecospy".into()],
        },
    ]
}

fn whole_process(settings: &Settings, table: &mut Table) {
    let stop = settings.stop().to_string();
    let ssp = std::path::absolute(SSP).expect("a path");
    let processes = processes(settings, &stop, &ssp);
    let mut cosim = None;
    for process in processes {
        let cost = process_seconds(settings, || {
            let mut command = (process.program)();
            command.args(&process.args);
            command
        });
        let note = match cosim {
            None => "the .ssp, CSV of every step".to_string(),
            Some(base) => format!("{} cosim{}", times(cost, base), process.target),
        };
        cosim.get_or_insert(cost);
        table.add("robot process", process.case, format!("{:.1} ms", cost * 1e3), note);
    }
}
