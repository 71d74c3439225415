//! Shared helpers for the master's tests: the packed test FMUs and small systems.
#![allow(dead_code)]

use cosim::description::{Base, SystemDescription};
use cosim::{MemoryRecorder, Options, Result, System};
use std::path::PathBuf;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A packed FMU under target/fmu/ (test FMUs under target/fmu/test/); a missing one fails
/// the test with the command that makes it.
pub fn fmu(relative: &str) -> String {
    let path = root().join("target/fmu").join(relative);
    assert!(
        path.is_file(),
        "{} not found: run `cargo xtask package` first",
        path.display()
    );
    path.display().to_string()
}

pub fn gain() -> String {
    fmu("test/Gain.fmu")
}

pub fn integrator() -> String {
    fmu("test/Integrator.fmu")
}

/// A description from JSON text; `{gain}` and `{integrator}` are replaced by the FMU paths.
pub fn description(json: &str) -> SystemDescription {
    let json = json.replace("{gain}", &gain()).replace("{integrator}", &integrator());
    SystemDescription::from_json("test.json", &json, Base::CurrentDir).expect("test JSON parses")
}

pub fn try_run(json: &str) -> Result<(System, MemoryRecorder)> {
    let d = description(json);
    let mut system = cosim::build(&d, Options::default())?;
    let mut memory = MemoryRecorder::default();
    system.run(&mut [&mut memory])?;
    Ok((system, memory))
}

pub fn run(json: &str) -> (System, MemoryRecorder) {
    try_run(json).unwrap_or_else(|e| panic!("run failed: {e}"))
}

pub fn error_of(json: &str) -> String {
    match try_run(json) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cosim-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
