//! What the tests that run the FMUs in other tools share (`cross_tool.rs`,
//! `other_tools.rs`): the packed files, the venv's Python and its scripts.

use crate::root;
use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

/// `target/fmu/` (or under `CARGO_TARGET_DIR`), with both FMUs and the SSP in it.
pub fn fmu_dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"));
    let dir = target.join("fmu");
    for file in ["BalancingRobot.fmu", "PDController.fmu", "BalancingRobotSystem.ssp"] {
        assert!(
            dir.join(file).exists(),
            "{} is missing: run `cargo xtask package` before `cargo test`",
            dir.join(file).display()
        );
    }
    dir
}

/// `.venv/bin/python` with fmpy and numpy importable, checked once.
pub fn python() -> PathBuf {
    static CHECKED: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    CHECKED
        .get_or_init(|| {
            let python = root().join(".venv/bin/python");
            if !python.exists() {
                return Err(format!(
                    "{} does not exist: run scripts/setup-venv.sh (creates the venv with the pinned fmpy)",
                    python.display()
                ));
            }
            let out = Command::new(&python)
                .args(["-c", "import fmpy, numpy; print(fmpy.__version__)"])
                .output()
                .map_err(|e| format!("cannot run {}: {e}", python.display()))?;
            if !out.status.success() {
                return Err(format!(
                    "fmpy is not importable in {}: run scripts/setup-venv.sh\n{}",
                    python.display(),
                    String::from_utf8_lossy(&out.stderr)
                ));
            }
            Ok(python)
        })
        .clone()
        .unwrap_or_else(|message| panic!("{message}"))
}

/// Runs a command; panics with its output unless it succeeds. Returns the output.
pub fn run(command: &mut Command) -> String {
    let failure = format!("{command:?} failed");
    run_or_report(command, &failure)
}

/// Runs a command; unless it succeeds, panics with `failure`, its exit status and its
/// output (a comparison's report). Returns the output: stdout, then stderr.
pub fn run_or_report(command: &mut Command, failure: &str) -> String {
    let out = command
        .output()
        .unwrap_or_else(|e| panic!("{failure}: cannot start {command:?}: {e}"));
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{failure} ({}):\n{text}", out.status);
    text
}

/// Runs `scripts/<name> --check` with this build's `cosim`: the doc tables that script
/// writes are what a fresh run gives, or the test fails with `stale`, which says how to
/// rewrite them.
pub fn check_script(name: &str, stale: &str) {
    let mut command = script(name);
    command.arg("--check").env("COSIM", crate::cosim_binary());
    run_or_report(&mut command, stale);
}

/// `python scripts/<name>`.
pub fn script(name: &str) -> Command {
    let mut command = Command::new(python());
    command.arg(root().join("scripts").join(name));
    command
}
