//! `cargo xtask agreement`: every installed FMI tool on the same cases, compared with
//! `cosim`, written to `docs/agreement.md` (docs/cross-tool.md says what is compared).
//!
//! The cases, the tools' scripts and the bands live in `scripts/agreement.py`, which the
//! tests in `tests/other_tools.rs` run case by case; this task packs the FMUs, makes the
//! venv, builds `cosim` and runs all of it. It fails when a tool that is installed leaves
//! its band (or the robot falls in its closed loop); a tool that is not installed is
//! listed as not run.

use crate::{Result, cargo, package, run, target_dir, workspace_root};
use std::process::Command;

pub fn agreement(extra: &[String]) -> Result<()> {
    package(&[])?;
    let root = workspace_root();
    run(Command::new(root.join("scripts/setup-venv.sh")).current_dir(&root))?;
    run(cargo().args(["build", "--release", "--quiet", "-p", "cosim"]))?;
    run(Command::new(root.join(".venv/bin/python"))
        .arg(root.join("scripts/agreement.py"))
        .arg("--cosim")
        .arg(target_dir().join("release/cosim"))
        .arg("--fmu-dir")
        .arg(target_dir().join("fmu"))
        .arg("--markdown")
        .arg(root.join("docs/agreement.md"))
        .args(extra)
        .current_dir(&root))
}
