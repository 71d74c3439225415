//! The other tools (scripts/bench_tools.py, scripts/run_ssp.py) and whole processes.

use crate::Settings;
use std::process::Command;

/// The first figure of /proc/loadavg, to say how busy the machine was.
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|text| text.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "unknown".into())
}

/// Runs a command to its end, panicking with its stderr if it fails; its stdout.
pub fn output_of(command: &mut Command) -> String {
    let out = command
        .output()
        .unwrap_or_else(|e| panic!("cannot start {command:?}: {e}"));
    assert!(
        out.status.success(),
        "{command:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// CPU seconds (user + system, every thread) of a whole process, the least of `repeat` runs.
pub fn process_seconds(settings: &Settings, mut command: impl FnMut() -> Command) -> f64 {
    settings.best(|| {
        let mut command = command();
        let started = children_cpu_time();
        output_of(&mut command);
        children_cpu_time() - started
    })
}

/// CPU seconds of every child process waited for so far (the benchmark runs one at a time).
fn children_cpu_time() -> f64 {
    // SAFETY: an all-zero rusage is a valid value for getrusage to overwrite.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `usage` is a valid rusage for getrusage to fill.
    let status = unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage) };
    assert_eq!(status, 0, "getrusage(RUSAGE_CHILDREN)");
    let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    seconds(usage.ru_utime) + seconds(usage.ru_stime)
}

/// A Python script of scripts/, run from there (the scripts import each other).
pub fn python(settings: &Settings, script: &str) -> Command {
    let mut command = Command::new(std::path::absolute(&settings.python).expect("a path"));
    command.current_dir("scripts").arg(script);
    command
}

/// Seconds per step of a tool's stepping loop (`bench_tools.py loop`), the least of `repeat`.
pub fn loop_per_step(settings: &Settings, tool: &str, system: &str) -> f64 {
    let system = std::path::absolute(system).expect("a path");
    settings.best(|| {
        let text = output_of(
            python(settings, "bench_tools.py")
                .args(["loop", tool])
                .arg(&system)
                .args(["--steps", &settings.steps.to_string()]),
        );
        // The last line: libcosim logs its warnings (e.g. that it ignores Enumeration
        // variables) on stdout before it.
        let facts = text.lines().rev().find(|line| !line.trim().is_empty()).unwrap_or("");
        let seconds = serde_json::from_str::<serde_json::Value>(facts)
            .ok()
            .and_then(|facts| facts["seconds"].as_f64())
            .unwrap_or_else(|| panic!("bench_tools.py printed {text}"));
        seconds / settings.steps as f64
    })
}
