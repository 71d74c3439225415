//! The benchmark suite of docs/performance.md, one Markdown table: the master against the
//! floor (a raw loop over the same binaries) and against fmpy, libcosim and ecos on the
//! same FMUs; the FMUs against a hand count of their floating-point work; the CSV writer
//! and the start-up by phase.
//!
//! `cargo xtask bench [--quick] [--repeat N] [--only PART]` packs the FMUs, builds `cosim` and runs this
//! (`cargo bench -p cosim --bench speed -- [--quick] [--repeat N]` when both are built).
//! Every figure is CPU time (of this thread, or user + system of a whole process and its
//! threads), the minimum of `--repeat` runs (default 5), and every ratio is taken between
//! figures of the same run, so the figures hold on a busy machine. `--quick` runs
//! 300 steps and one repeat: it proves the suite works, its figures mean little.
//! A benchmark, never a test: nothing here fails because a machine is slow.

mod fmus;
mod loops;
mod python;
mod raw;
mod startup;
mod tools;

use std::path::PathBuf;

/// What a run measures and with what.
pub struct Settings {
    /// Base steps of every loop: 10,000 (10 s at 1 ms), 300 with `--quick`.
    pub steps: u64,
    pub repeat: usize,
    /// `--only PART`: the parts to run (chain, robot, fmus, csv, start-up, sweep, python); all by default.
    pub only: Vec<String>,
    pub python: PathBuf,
    pub cosim: PathBuf,
    /// Result files of the whole-process runs.
    pub scratch: tempfile::TempDir,
}

pub const STEP: f64 = 1e-3;
pub const SSP: &str = "target/fmu/BalancingRobotSystem.ssp";
/// The same system of the FMI 3.0 FMUs.
pub const SSP_FMI3: &str = "target/fmu/fmi3/BalancingRobotSystem.ssp";
pub const CHAIN: &str = "cosim/benches/speed/chain.json";

impl Settings {
    fn from_args() -> Result<Settings, String> {
        let mut settings = Settings {
            steps: 10_000,
            repeat: 5,
            only: Vec::new(),
            python: PathBuf::from(".venv/bin/python"),
            cosim: PathBuf::from("target/release/cosim"),
            scratch: tempfile::Builder::new()
                .prefix("cosim-bench-")
                .tempdir()
                .map_err(|e| e.to_string())?,
        };
        let mut args = std::env::args().skip(1);
        while let Some(arg) = args.next() {
            match arg.as_str() {
                "--quick" => (settings.steps, settings.repeat) = (300, 1),
                "--repeat" => {
                    settings.repeat = args
                        .next()
                        .and_then(|n| n.parse().ok())
                        .filter(|&n| n > 0)
                        .ok_or("--repeat needs a positive count")?;
                }
                "--only" => settings.only.push(args.next().ok_or("--only needs a part")?),
                // cargo bench passes --bench to every bench binary.
                "--bench" => {}
                other => {
                    return Err(format!(
                        "unknown option {other} (options: --quick, --repeat N, --only PART)"
                    ));
                }
            }
        }
        Ok(settings)
    }

    /// The stop time of a run of `steps` base steps.
    pub fn stop(&self) -> f64 {
        self.steps as f64 * STEP
    }

    /// The least of `repeat` measurements.
    pub fn best(&self, mut measure: impl FnMut() -> f64) -> f64 {
        (0..self.repeat).map(|_| measure()).fold(f64::INFINITY, f64::min)
    }
}

/// CPU seconds this thread spends in `work` (the FMUs run on it too): unlike the wall
/// clock, not counting the time other processes of a busy machine take.
pub fn seconds(work: impl FnOnce()) -> f64 {
    let started = thread_cpu_time();
    work();
    thread_cpu_time() - started
}

fn thread_cpu_time() -> f64 {
    let mut now = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `now` is a valid timespec for clock_gettime to fill.
    let status = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut now) };
    assert_eq!(status, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    now.tv_sec as f64 + now.tv_nsec as f64 * 1e-9
}

/// The table: one row per figure, the comparison it is part of in its note.
#[derive(Default)]
pub struct Table {
    rows: Vec<[String; 4]>,
}

impl Table {
    pub fn add(&mut self, section: &str, case: &str, figure: String, note: String) {
        self.rows.push([section.into(), case.into(), figure, note]);
    }

    fn print(&self) {
        println!("| part | case | figure | against |");
        println!("|---|---|---:|---|");
        for [section, case, figure, note] in &self.rows {
            println!("| {section} | {case} | {figure} | {note} |");
        }
    }
}

/// A time per step or per operation in the unit that keeps it readable.
pub fn per(seconds: f64, what: &str) -> String {
    match seconds {
        s if s >= 1e-3 => format!("{:.2} ms per {what}", s * 1e3),
        s if s >= 1e-6 => format!("{:.2} µs per {what}", s * 1e6),
        s => format!("{:.1} ns per {what}", s * 1e9),
    }
}

/// `a` in multiples of `b`.
pub fn times(a: f64, b: f64) -> String {
    format!("{:.2}×", a / b)
}

/// `cosim sweep` in worker processes (the default) against the same study on threads of
/// one process (`--no-isolation`): what a crash that costs one run instead of the study
/// costs (docs/sweep.md).
fn sweep_isolation(settings: &Settings, table: &mut Table) {
    let arguments = python::sweep_arguments(settings);
    let threads = python::cli_seconds(settings, &[&arguments[..], &["--no-isolation"]].concat());
    let isolated = python::cli_seconds(settings, &arguments);
    table.add(
        "sweep",
        "`cosim sweep` of examples/monte-carlo.json, 2 worker processes (wall)",
        format!("{isolated:.3} s"),
        format!(
            "{} the same study on 2 threads ({threads:.3} s, `--no-isolation`; target ≤ 1.05×)",
            times(isolated, threads)
        ),
    );
}

/// One part of the suite: it measures and adds its rows.
type Part = fn(&Settings, &mut Table);

fn main() -> std::process::ExitCode {
    // Paths are the workspace's, whoever started the binary (cargo bench: the package folder).
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let settings = match std::env::set_current_dir(root)
        .map_err(|e| format!("{root}: {e}"))
        .and_then(|()| Settings::from_args())
    {
        Ok(settings) => settings,
        Err(error) => {
            eprintln!("speed: {error}");
            return std::process::ExitCode::FAILURE;
        }
    };
    eprintln!(
        "speed: {} steps, best of {} (load: {})",
        settings.steps,
        settings.repeat,
        tools::load_average()
    );
    let mut table = Table::default();
    let parts: [(&str, Part); 8] = [
        ("chain", loops::chain),
        ("robot", loops::robot),
        ("fmus", fmus::costs),
        ("csv", startup::csv),
        ("start-up", startup::phases),
        ("start-up", startup::one_step),
        ("sweep", sweep_isolation),
        ("python", python::package),
    ];
    for (name, part) in parts {
        if settings.only.is_empty() || settings.only.iter().any(|only| only == name) {
            part(&settings, &mut table);
        }
    }
    table.print();
    std::process::ExitCode::SUCCESS
}
