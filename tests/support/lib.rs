//! What the tests in this folder share: where the workspace, the packed FMUs and the
//! `cosim` binary are, the master's test systems ([`master`]), a closed loop driven
//! through the plain FMI C API ([`closed_loop`]), the venv's tools ([`cross_tool`]) and
//! robot runs with their HTML view ([`view`]), and the scratch folder of a test
//! ([`scratch`]).

pub mod closed_loop;
pub mod cross_tool;
pub mod master;
pub mod view;

use std::path::{Path, PathBuf};

/// A fresh folder for one test (`$TMPDIR/cosim-test-<pid>-<name>`): removed when the test
/// passes, so that runs do not fill the disk; kept, and named on stderr, when it fails, so
/// that its files can be read.
pub struct Scratch(PathBuf);

/// A fresh [`Scratch`] folder named `name` (unique within one test binary).
pub fn scratch(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("cosim-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    Scratch(dir)
}

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<std::ffi::OsStr> for Scratch {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.as_os_str()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("the failed test's files are kept in {}", self.0.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scratch_folder_goes_with_a_passing_test_and_stays_after_a_failing_one() {
        let passed = scratch("scratch-passed");
        let path = passed.to_path_buf();
        std::fs::write(passed.join("a.csv"), "time\n").unwrap();
        drop(passed);
        assert!(!path.exists(), "{}", path.display());
        let failed = std::panic::catch_unwind(|| {
            let dir = scratch("scratch-failed");
            std::fs::write(dir.join("a.csv"), "time\n").unwrap();
            panic!("{}", dir.display());
        });
        let message = *failed.unwrap_err().downcast::<String>().unwrap();
        assert!(Path::new(&message).join("a.csv").is_file(), "{message}");
        std::fs::remove_dir_all(message).unwrap();
    }
}
