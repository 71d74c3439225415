//! `cargo xtask <task>`: the project's build tasks, in Rust so they run wherever cargo does.
//!
//! - `package`: builds every FMU crate in release mode and writes `target/fmu/<id>.fmu`
//!   (test FMUs to `target/fmu/test/`), and the FMI 3.0 twins to `target/fmu/fmi3/<id>.fmu`
//!   (`target/fmu/fmi3/test/`; the library in `binaries/x86_64-linux/`, the checked-in copy
//!   in `modelDescription/fmi3/`), and the clocked controller (FMI 3.0 with Event Mode) to
//!   `target/fmu/fmi3/clocked/PDController.fmu`. The `modelDescription.xml` and
//!   `documentation/index.html` inside are read out of the built library itself, so the
//!   Rust variable table is their only source; the copy in `modelDescription/` is
//!   rewritten too, and each FMU crate's tests fail if it drifts from the table. With no
//!   FMU named it builds the tools too: `target/release/cosim` and `target/release/robot`.
//! - `run`: `package`, then the default closed-loop simulation (`cosim run`).
//! - `test`: `package`, the Python venv with fmpy (`scripts/setup-venv.sh`), then every test
//!   (`cargo test --workspace --release`), then the Python package installed into the venv
//!   (`pip install ./python`), type-checked, and its tests (`pytest python/tests`).
//! - `package` also writes `target/fmu/BalancingRobotSystem.ssp` (SSP 1.0, `ssp.rs`), the
//!   system of `systems/robot.json`, and `target/fmu/fmi3/BalancingRobotSystem.ssp`, the
//!   same system over the FMI 3.0 pair.
//! - `golden`: `package`, then regenerates the golden results `tests/golden/*.csv` with
//!   `cosim run systems/golden/<name>.json` (docs/cross-tool.md).
//! - `agreement`: every installed FMI tool against `cosim`, written to `docs/agreement.md`
//!   (`agreement.rs`).
//! - `bench`: `package`, the venv, `cosim`, then the benchmark suite (`cosim/benches/speed`),
//!   which prints one table (docs/performance.md); `--quick` for a smoke run.
//! - `docs`: `package`, `cosim`, then every script that writes numbers or pictures of the
//!   docs from runs, with `--write` (docs/testing.md, "Numbers in the docs"); the tests
//!   check that the docs hold what fresh runs give.
//! - Every task runs its children with TMPDIR set to `target/tmp/<task>`, emptied as the
//!   task starts, and a 2 GiB limit on the size of a file (`contain_files`).
//! - `mutants`: cargo-mutants (pinned, installed when missing) over the core crates, each
//!   against the tests of every package that exercises it, then a summary table
//!   (`mutants.rs`, docs/testing.md); `--in-diff BASE` for what a change touches;
//!   `--gate`, the bounded check CI runs (`mutants/gate.rs`).

mod agreement;
mod mutants;
mod ssp;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// The FMI version an FMU crate exports.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Fmi {
    V2,
    V3,
    /// FMI 3.0 with an input clock and Event Mode: the clocked controller.
    V3Clocked,
}

impl Fmi {
    /// The prefix of the library's packaging functions (`fmi2exportModelDescription`).
    fn prefix(self) -> &'static str {
        match self {
            Fmi::V2 => "fmi2",
            Fmi::V3 | Fmi::V3Clocked => "fmi3",
        }
    }

    /// The folders of its FMUs below `target/fmu/` and its model descriptions below
    /// `modelDescription/`: none (FMI 2.0, as ever), `fmi3`, or `fmi3/clocked`.
    fn subfolders(self) -> &'static [&'static str] {
        match self {
            Fmi::V2 => &[],
            Fmi::V3 => &["fmi3"],
            Fmi::V3Clocked => &["fmi3", "clocked"],
        }
    }

    /// Where its packed FMUs go: `target/fmu/` (FMI 2.0, as ever), `target/fmu/fmi3/`, or
    /// `target/fmu/fmi3/clocked/`.
    fn out_dir(self) -> PathBuf {
        let root = target_dir().join("fmu");
        self.subfolders().iter().fold(root, |dir, folder| dir.join(folder))
    }

    /// The platform folder of `binaries/`: FMI 2.0's `linux64`, FMI 3.0's platform tuple.
    fn platform(self) -> &'static str {
        match self {
            Fmi::V2 => "linux64",
            Fmi::V3 | Fmi::V3Clocked => "x86_64-linux",
        }
    }

    /// The checked-in model descriptions: `modelDescription/`, `modelDescription/fmi3/` and
    /// `modelDescription/fmi3/clocked/`.
    fn checked_in_dir(self) -> PathBuf {
        let root = workspace_root().join("modelDescription");
        self.subfolders().iter().fold(root, |dir, folder| dir.join(folder))
    }
}

/// An FMU built from a crate of this workspace.
struct FmuCrate {
    package: &'static str,
    model_identifier: &'static str,
    /// Test FMUs go to `target/fmu/test/` (`target/fmu/fmi3/test/`) and have no checked-in
    /// model description.
    test_only: bool,
    fmi: Fmi,
}

/// Every FMU, in both FMI versions (the same model crate behind each export layer); the
/// misbehaving test FMU implements FMI 2.0 by hand.
const FMUS: &[FmuCrate] = &[
    FmuCrate {
        package: "balancing-robot-fmi2",
        model_identifier: "BalancingRobot",
        test_only: false,
        fmi: Fmi::V2,
    },
    FmuCrate {
        package: "pd-controller-fmi2",
        model_identifier: "PDController",
        test_only: false,
        fmi: Fmi::V2,
    },
    FmuCrate {
        package: "test-feedthrough-fmi2",
        model_identifier: "Feedthrough",
        test_only: true,
        fmi: Fmi::V2,
    },
    FmuCrate {
        package: "test-gain-fmi2",
        model_identifier: "Gain",
        test_only: true,
        fmi: Fmi::V2,
    },
    FmuCrate {
        package: "test-integrator-fmi2",
        model_identifier: "Integrator",
        test_only: true,
        fmi: Fmi::V2,
    },
    FmuCrate {
        package: "balancing-robot-fmi3",
        model_identifier: "BalancingRobot",
        test_only: false,
        fmi: Fmi::V3,
    },
    FmuCrate {
        package: "pd-controller-fmi3",
        model_identifier: "PDController",
        test_only: false,
        fmi: Fmi::V3,
    },
    FmuCrate {
        package: "pd-controller-fmi3-clocked",
        model_identifier: "PDController",
        test_only: false,
        fmi: Fmi::V3Clocked,
    },
    FmuCrate {
        package: "test-feedthrough-fmi3",
        model_identifier: "Feedthrough",
        test_only: true,
        fmi: Fmi::V3,
    },
    FmuCrate {
        package: "test-gain-fmi3",
        model_identifier: "Gain",
        test_only: true,
        fmi: Fmi::V3,
    },
    FmuCrate {
        package: "test-integrator-fmi3",
        model_identifier: "Integrator",
        test_only: true,
        fmi: Fmi::V3,
    },
    FmuCrate {
        package: "test-misbehaving",
        model_identifier: "Misbehaving",
        test_only: true,
        fmi: Fmi::V2,
    },
];

type Result<T> = std::result::Result<T, String>;

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf()
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"))
}

fn run(command: &mut Command) -> Result<()> {
    let status = command.status().map_err(|e| format!("cannot start {command:?}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{command:?} failed with {status}"))
    }
}

fn cargo() -> Command {
    let mut command = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    command.current_dir(workspace_root());
    command
}

/// Reads a text that the library writes with one of its `fmi2export*` functions.
fn read_text(library: &libloading::Library, symbol: &[u8]) -> Result<String> {
    type TextFn = unsafe extern "C" fn(*mut u8, usize) -> usize;
    let name = String::from_utf8_lossy(symbol).into_owned();
    let function: libloading::Symbol<TextFn> =
        unsafe { library.get(symbol) }.map_err(|e| format!("the library has no {name}: {e}"))?;
    let needed = unsafe { function(std::ptr::null_mut(), 0) };
    let mut buffer = vec![0u8; needed];
    unsafe { function(buffer.as_mut_ptr(), buffer.len()) };
    buffer.pop();
    String::from_utf8(buffer).map_err(|e| format!("{name} returned invalid UTF-8: {e}"))
}

fn write_fmu(path: &Path, library: &Path, fmu: &FmuCrate, model_description: &str, documentation: &str) -> Result<()> {
    let io = |e: std::io::Error| format!("writing {}: {e}", path.display());
    let binary = std::fs::read(library).map_err(|e| format!("reading {}: {e}", library.display()))?;
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).map_err(io)?);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let entries: [(String, &[u8]); 3] = [
        ("modelDescription.xml".into(), model_description.as_bytes()),
        (
            format!("binaries/{}/{}.so", fmu.fmi.platform(), fmu.model_identifier),
            &binary,
        ),
        ("documentation/index.html".into(), documentation.as_bytes()),
    ];
    for (name, data) in entries {
        zip.start_file(name, options).map_err(|e| e.to_string())?;
        zip.write_all(data).map_err(io)?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(())
}

/// Packs the FMUs named in `only` (model identifiers), or all of them, in both FMI versions.
fn package(only: &[String]) -> Result<()> {
    let selected: Vec<&FmuCrate> = FMUS
        .iter()
        .filter(|f| only.is_empty() || only.iter().any(|o| o == f.model_identifier))
        .collect();
    if selected.is_empty() {
        return Err(format!(
            "no FMU named {only:?}; known: {:?}",
            FMUS.iter().map(|f| f.model_identifier).collect::<Vec<_>>()
        ));
    }
    let mut build = cargo();
    build.args(["build", "--release", "--quiet"]);
    for fmu in &selected {
        build.args(["-p", fmu.package]);
    }
    // The tools beside the FMUs, in the same build: `cosim` (the tests in tests/ run it too)
    // and the design tool `robot` (README: `target/release/robot analyze`).
    if only.is_empty() {
        build.args(["-p", "cosim", "-p", "robot-tool"]);
    }
    run(&mut build)?;
    for fmu in selected {
        pack(fmu)?;
    }
    let robot = workspace_root().join("systems").join("robot.json");
    if let Some(ssp) = ssp::write_robot_system(&robot, &Fmi::V2.out_dir())? {
        println!("packed {}", ssp.display());
    }
    if let Some(ssp) = ssp::write_robot_system_fmi3(&robot, &Fmi::V3.out_dir())? {
        println!("packed {}", ssp.display());
    }
    Ok(())
}

/// Packs one built FMU crate: its library, and the model description and documentation
/// the library writes; a shipped FMU's model description is also checked in.
fn pack(fmu: &FmuCrate) -> Result<()> {
    let out = fmu.fmi.out_dir();
    let folder = if fmu.test_only { out.join("test") } else { out.clone() };
    std::fs::create_dir_all(folder).map_err(|e| e.to_string())?;
    let library = target_dir()
        .join("release")
        .join(format!("lib{}.so", fmu.package.replace('-', "_")));
    let loaded =
        unsafe { libloading::Library::new(&library) }.map_err(|e| format!("loading {}: {e}", library.display()))?;
    let prefix = fmu.fmi.prefix();
    let model_description = read_text(&loaded, format!("{prefix}exportModelDescription").as_bytes())?;
    let documentation = read_text(&loaded, format!("{prefix}exportDocumentation").as_bytes())?;
    let path = if fmu.test_only {
        out.join("test").join(format!("{}.fmu", fmu.model_identifier))
    } else {
        let dir = fmu.fmi.checked_in_dir();
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        let checked_in = dir.join(format!("{}.xml", fmu.model_identifier));
        std::fs::write(&checked_in, &model_description).map_err(|e| e.to_string())?;
        out.join(format!("{}.fmu", fmu.model_identifier))
    };
    write_fmu(&path, &library, fmu, &model_description, &documentation)?;
    println!("packed {}", path.display());
    Ok(())
}

/// The golden results of the cross-tool tests (tests/cross_tool.rs): one `cosim run` per
/// system file `systems/golden/<name>.json`, written to `tests/golden/<name>.csv`.
fn golden() -> Result<()> {
    package(&[])?;
    let dir = workspace_root().join("systems").join("golden");
    let results = workspace_root().join("tests").join("golden");
    let mut systems: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|path| path.extension().is_some_and(|x| x == "json"))
        .collect();
    systems.sort();
    for system in systems {
        let csv = results.join(system.with_extension("csv").file_name().expect("a file name"));
        run(cargo()
            .args([
                "run",
                "--release",
                "--quiet",
                "--bin",
                "cosim",
                "--",
                "run",
                "--no-plot",
                "--output",
            ])
            .arg(&csv)
            .arg(&system))?;
        println!("wrote {}", csv.display());
    }
    Ok(())
}

/// The default closed-loop simulation: pack the FMUs, then `cosim run --view` with its
/// embedded system, writing results.csv, results.png/.svg and the view results.html in
/// the current directory (cosim prints each path).
fn demo(extra: &[String]) -> Result<()> {
    package(&[])?;
    run(cargo()
        .args(["run", "--release", "--quiet", "--bin", "cosim", "--", "run", "--view"])
        .args(extra))
}

/// The scripts that write the docs' numbers, tables and pictures from runs, and their
/// arguments: each puts its blocks between `<!-- NAME: begin -->` and `<!-- NAME: end -->`,
/// and a test of tests/ fails while a doc differs from a fresh run (docs/testing.md).
const DOC_SCRIPTS: &[(&str, &[&str])] = &[
    ("fidelity_tables.py", &["--write"]),
    ("tutorial_numbers.py", &["--write"]),
    ("sweep_numbers.py", &["--write"]),
    (
        "mode_comparison.py",
        &["--write", "docs/controller.md", "--plot", "docs/modes"],
    ),
    ("estimator_comparison.py", &["--write"]),
    ("drive_effects.py", &["--write"]),
];

/// Every number of the docs that comes from a run, rewritten from fresh runs of this build
/// (after a change of the model: then review the diff). The scripts need only `python3`.
fn docs() -> Result<()> {
    package(&[])?;
    run(cargo().args(["build", "--release", "--quiet", "-p", "cosim"]))?;
    let cosim = target_dir().join("release").join("cosim");
    for (script, arguments) in DOC_SCRIPTS {
        println!("xtask: scripts/{script} {}", arguments.join(" "));
        run(Command::new("python3")
            .arg(workspace_root().join("scripts").join(script))
            .args(*arguments)
            .args(["--cosim".as_ref(), cosim.as_os_str()])
            .env("COSIM", &cosim)
            .current_dir(workspace_root()))?;
    }
    // `--plot docs/modes` draws a PNG beside the SVG that docs/controller.md shows.
    let _ = std::fs::remove_file(workspace_root().join("docs/modes.png"));
    println!("xtask: the docs hold what this build gives; review `git diff`");
    Ok(())
}

/// The Debian packages the build and the tests need (bindgen's libclang, ecos's oneTBB, the
/// browser tests' Chromium and its driver, the venv), as the README's install line names them.
const SYSTEM_PACKAGES: &[&str] = &[
    "libclang-dev",
    "libtbb12",
    "chromium",
    "chromium-driver",
    "python3-venv",
];

/// The README's one install line.
fn install_line() -> String {
    format!("sudo apt-get install {}", SYSTEM_PACKAGES.join(" "))
}

/// Before minutes of building: every system package installed, or the line that installs
/// them. Where `dpkg-query` is missing (not Debian) nothing can be checked, and it says so.
fn check_system_packages() -> Result<()> {
    let installed = |package: &str| {
        Command::new("dpkg-query")
            .args(["-W", "-f=${Status}", package])
            .output()
            .map(|out| String::from_utf8_lossy(&out.stdout).contains("install ok installed"))
    };
    if installed("dpkg").is_err() {
        eprintln!(
            "xtask: cannot check the system packages (no dpkg-query); the tests need: {}",
            install_line()
        );
        return Ok(());
    }
    let missing: Vec<&str> = SYSTEM_PACKAGES
        .iter()
        .copied()
        .filter(|package| !installed(package).unwrap_or(false))
        .collect();
    match missing.is_empty() {
        true => Ok(()),
        false => Err(format!(
            "missing system packages: {}; install them with: {}",
            missing.join(", "),
            install_line()
        )),
    }
}

/// Every test: pack the FMUs (the tests load the packed files), make the fmpy venv, then
/// the whole workspace's tests in release mode (the same build as the packed FMUs).
fn test(extra: &[String]) -> Result<()> {
    check_system_packages()?;
    package(&[])?;
    run(Command::new(workspace_root().join("scripts/setup-venv.sh")).current_dir(workspace_root()))?;
    run(cargo()
        .args([
            "test",
            "--workspace",
            "--release",
            "--features",
            "packed-fmu-tests/packed",
        ])
        .args(extra))?;
    python_tests()
}

/// The Python package: built and installed into `.venv` by `pip install ./python` (as a
/// user installs it; the build shares this target folder), type-checked, then its tests
/// (python/tests, the executed notebook among them) against the installed package.
fn python_tests() -> Result<()> {
    let python = install_python_package()?;
    run(Command::new(&python)
        .args(["-m", "mypy", "--strict", "--no-error-summary", "-p", "cosim"])
        .current_dir(workspace_root().join("python/tests")))?;
    run(Command::new(&python)
        .args(["-m", "pytest", "-q"])
        .env("CARGO_TARGET_DIR", target_dir())
        .current_dir(workspace_root().join("python/tests")))
}

/// `pip install ./python` into `.venv`, as a user installs the package (the build shares
/// this target folder); the venv's Python.
fn install_python_package() -> Result<PathBuf> {
    let python = workspace_root().join(".venv/bin/python");
    run(Command::new(&python)
        .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check"])
        .args(["--force-reinstall", "--no-deps", "./python"])
        .env("CARGO_TARGET_DIR", target_dir())
        .current_dir(workspace_root()))?;
    Ok(python)
}

/// The benchmark suite: what it runs must exist (the packed FMUs, the venv's tools, the
/// `cosim` binary), then the bench binary prints its table.
fn bench(extra: &[String]) -> Result<()> {
    package(&[])?;
    run(Command::new(workspace_root().join("scripts/setup-venv.sh")).current_dir(workspace_root()))?;
    run(cargo().args(["build", "--release", "--quiet", "-p", "cosim"]))?;
    install_python_package()?;
    run(cargo()
        .args(["bench", "--quiet", "-p", "cosim", "--bench", "speed", "--"])
        .args(extra))
}

const USAGE: &str = "usage: cargo xtask <task>

  package [MODEL...]  build the FMUs (default: all) and write target/fmu/<model>.fmu
  run [ARGS...]       package, then the default closed-loop simulation (cosim run --view ARGS)
  test [ARGS...]      package, create the fmpy venv, run every test (cargo test ARGS)
  golden              package, then regenerate tests/golden/*.csv (cosim run systems/golden/*.json)
  agreement           package, run every installed FMI tool against cosim, write docs/agreement.md
  docs                package, then rewrite every number, table and picture of the docs that comes from a run
  bench [--quick] [--repeat N]  package, then the benchmark suite: one table (docs/performance.md)
  mutants [--crate NAME]... [--in-diff BASE] [--shard K/N] [--budget-minutes M] [--timeout S] [-- ARGS]
                      cargo-mutants over the core crates, a summary table (docs/testing.md)
  mutants --gate [--base REV] [--most N]
                      the change's mutants since .ci/mutants-base (a sample of N), each crate's own tests";

/// The largest file a task's children may write: far above any result, FMU or build
/// artefact (the largest is about 100 MB), far below the disk. A mutant of the stages once
/// wrote rows without end until its timeout, 14 GB; past the limit the write fails
/// (`cosim` names the error; other processes die of SIGXFSZ), which fails the test.
const FILE_SIZE_LIMIT: u64 = 2 << 30;

/// Gives this task's children a private TMPDIR, `target/tmp/<task>`, emptied as the task
/// starts, and the [`FILE_SIZE_LIMIT`]. What tests, tools and killed mutants leave behind
/// then lasts one run in the target folder instead of piling up in /tmp across runs.
fn contain_files(task: &str) -> Result<()> {
    let dir = target_dir().join("tmp").join(task);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    // SAFETY: called first in main, before any thread is started.
    unsafe { std::env::set_var("TMPDIR", &dir) };
    let mut limit = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit and setrlimit read and write the one struct given. Only the soft
    // limit is lowered (never raised), so a child can still lower it further.
    unsafe {
        if libc::getrlimit(libc::RLIMIT_FSIZE, &mut limit) == 0 {
            limit.rlim_cur = limit.rlim_cur.min(FILE_SIZE_LIMIT);
            libc::setrlimit(libc::RLIMIT_FSIZE, &limit);
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let task: fn(&[String]) -> Result<()> = match args.first().map(String::as_str) {
        Some("package") => package,
        Some("run") => demo,
        Some("test") => test,
        Some("golden") => |_| golden(),
        Some("agreement") => agreement::agreement,
        Some("docs") => |_| docs(),
        Some("bench") => bench,
        Some("mutants") => mutants::mutants,
        _ => {
            eprintln!("{USAGE}");
            return ExitCode::from(2);
        }
    };
    match contain_files(&args[0]).and_then(|()| task(&args[1..])) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("xtask: {message}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_readme_installs_every_system_package_the_tests_check() {
        let readme = std::fs::read_to_string(super::workspace_root().join("README.md")).unwrap();
        assert!(
            readme.contains(&super::install_line()),
            "README.md lacks `{}`",
            super::install_line()
        );
    }
}
