//! What the tests in this folder share: where the workspace, the packed FMUs and the
//! `cosim` binary are, the master's test systems ([`master`]), a closed loop driven
//! through the plain FMI C API ([`closed_loop`]), the venv's tools ([`cross_tool`]) and
//! robot runs with their HTML view ([`view`]).

pub mod closed_loop;
pub mod cross_tool;
pub mod master;
pub mod view;

use std::path::PathBuf;

/// The workspace root (system files and FMU paths in the tests are relative to it).
pub fn root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .canonicalize()
        .expect("the workspace root exists")
}

/// `target/fmu/<relative>` (test FMUs under `target/fmu/test/`); a missing file fails the
/// test with the command that makes it.
pub fn packed_path(relative: &str) -> PathBuf {
    let path = root().join("target/fmu").join(relative);
    assert!(
        path.is_file(),
        "{} not found: run `cargo xtask package` first",
        path.display()
    );
    path
}

/// The `cosim` binary of the same build as this test (`target/<profile>/cosim`), which
/// `cargo xtask test` builds before the tests run.
pub fn cosim_binary() -> PathBuf {
    tool_binary("cosim")
}

/// A binary of the workspace from the same build as this test (`target/<profile>/NAME`:
/// `cosim`, or `robot`, which `cargo xtask package` builds).
pub fn tool_binary(name: &str) -> PathBuf {
    let test = std::env::current_exe().expect("the test knows its path");
    let profile_dir = test
        .parent()
        .and_then(|deps| deps.parent())
        .expect("tests run from target/<profile>/deps");
    let binary = profile_dir.join(name);
    assert!(
        binary.is_file(),
        "{} not found: build it with `cargo xtask package` (cargo xtask test does)",
        binary.display()
    );
    binary
}

/// The `cosim` command.
pub fn cosim_command() -> std::process::Command {
    std::process::Command::new(cosim_binary())
}
