//! The Python package (python/, docs/python.md) against the `cosim` binary and fmpy:
//! `cosim.run()` against a whole `cosim run` process, `System.step()` from Python against
//! the native loop, `cosim.sweep` against `cosim sweep`, and the import time
//! (scripts/bench_python.py measures the Python side).

use crate::tools::{loop_per_step, output_of, process_seconds, python};
use crate::{SSP, Settings, Table, per, times};
use std::process::Command;

/// Runs `bench_python.py ARGS` once (the package must be installed: `pip install
/// ./python`); the JSON object it printed.
fn measure(settings: &Settings, args: &[&str]) -> serde_json::Value {
    let text = output_of(python(settings, "bench_python.py").args(args));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("bench_python.py printed no JSON ({e}): {text}"))
}

/// The least of `repeat` runs of one figure of `bench_python.py ARGS`.
fn best_of(settings: &Settings, args: &[&str], field: &str) -> f64 {
    settings.best(|| measure(settings, args)[field].as_f64().expect("a number"))
}

/// The study of the sweep rows: 1,000 noise seeds, or 10 of them with `--quick`.
pub fn sweep_arguments(settings: &Settings) -> Vec<&'static str> {
    let shard: &[&str] = if settings.steps < 10_000 {
        &["--shard", "1/100"]
    } else {
        &[]
    };
    [&["sweep", "../examples/monte-carlo.json", "--jobs", "2"][..], shard].concat()
}

/// Wall seconds of `cosim ARGUMENTS` run from scripts/, the least of `repeat`.
pub fn cli_seconds(settings: &Settings, arguments: &[&str]) -> f64 {
    settings.best(|| {
        let started = std::time::Instant::now();
        let mut command = Command::new(std::path::absolute(&settings.cosim).expect("a path"));
        command
            .current_dir("scripts")
            .args(arguments)
            .arg("-o")
            .arg(settings.scratch.path().join("sweep.csv"));
        output_of(&mut command);
        started.elapsed().as_secs_f64()
    })
}

pub fn package(settings: &Settings, table: &mut Table) {
    let stop = settings.stop().to_string();
    let run = best_of(settings, &["run", "--stop", &stop], "seconds");
    let scratch = settings.scratch.path().join("python-cli.csv");
    let cli = process_seconds(settings, || {
        let mut command = Command::new(&settings.cosim);
        command.args(["run", "--no-plot", "--stop", &stop, "-o"]).arg(&scratch);
        command
    });
    let fmpy = loop_per_step(settings, "fmpy", SSP) * settings.steps as f64;
    table.add(
        "python",
        "`cosim.run()`, the robot, every variable",
        per(run, "run"),
        format!(
            "{} the whole `cosim run` process ({}, its CSV included; target ≤ 1.2×); the fmpy loop {} slower (target ≥ 40×)",
            times(run, cli),
            per(cli, "run"),
            times(fmpy, run)
        ),
    );
    let steps = settings.steps as f64;
    let stepped = best_of(settings, &["steps", "--stop", &stop], "seconds") / steps;
    let native = best_of(settings, &["steps", "--stop", &stop], "native") / steps;
    table.add(
        "python",
        "`System.step()` once per step from Python",
        per(stepped, "step"),
        format!(
            "{} above the same system stepped in one call ({}, recording every variable; target ≤ 3 µs)",
            per(stepped - native, "step"),
            per(native, "step")
        ),
    );
    let arguments = sweep_arguments(settings);
    let package = best_of(settings, &arguments, "seconds");
    let cli = cli_seconds(settings, &arguments);
    let runs = measure(settings, &arguments)["runs"].as_u64().unwrap_or(0);
    table.add(
        "python",
        &format!("`cosim.sweep`, {runs} runs, 2 worker processes (wall)"),
        format!("{package:.3} s"),
        format!(
            "{} `cosim sweep`'s {cli:.3} s, the same workers (target ≤ 1.05×)",
            times(package, cli)
        ),
    );
    gym(settings, table);
    let import = best_of(settings, &["import"], "seconds");
    table.add(
        "python",
        "`import cosim`",
        per(import, "import"),
        "target ≤ 100 ms".into(),
    );
}

/// The rows of `cosim.gym`: steps per second, the most of `repeat` runs (100,000 steps,
/// 3,000 with `--quick`).
fn gym(settings: &Settings, table: &mut Table) {
    let steps = (settings.steps * 10).to_string();
    let runs: Vec<serde_json::Value> = (0..settings.repeat)
        .map(|_| measure(settings, &["gym", "--steps", &steps]))
        .collect();
    let most = |field: &str| runs.iter().filter_map(|run| run[field].as_f64()).fold(0.0, f64::max);
    let (single, unwrapped, vector, cartpole) = (most("single"), most("unwrapped"), most("vector"), most("cartpole"));
    let rate = |x: f64| format!("{:.0} k steps/s", x / 1000.0);
    table.add(
        "python",
        "`cosim.gym` env.step(), through `gymnasium.make`",
        rate(single),
        format!(
            "target ≥ 100 k; unwrapped {}; CartPole-v1 through `gymnasium.make` {} ({:.2}×)",
            rate(unwrapped),
            rate(cartpole),
            single / cartpole
        ),
    );
    table.add(
        "python",
        "`cosim.gym` vector env, 64 robots, both cores (wall)",
        format!("{:.2} M robot-steps/s", vector / 1e6),
        "target ≥ 1 M".into(),
    );
}
