//! `cargo xtask mutants`: mutation testing of the core crates with cargo-mutants
//! (docs/testing.md). Each crate's mutants run against the tests of every package that
//! exercises it, not its own tests alone: cargo-mutants' `--test-package` takes that list.
//! The runs are in place (`--in-place`: the build reuses this workspace's `target/`, one
//! mutant at a time), in the release profile the tests are built in anyway; `cosim`'s
//! stages, whose tests are the packed-FMU tests of `tests/`, in an incremental release
//! profile after `cargo xtask package`.

mod gate;

use crate::{Result, cargo, run, target_dir, workspace_root};
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// The cargo-mutants release the scores in docs/testing.md were measured with.
pub const CARGO_MUTANTS_VERSION: &str = "27.1.0";

/// A crate (or some of its files) whose mutants are tested, and the packages whose tests
/// can catch them.
struct Group {
    /// For `--crate` and the output folder: the package's name, or the part's.
    name: &'static str,
    package: &'static str,
    test_packages: &'static [&'static str],
    /// Only these files (globs, cargo-mutants' `-f`); all of the crate when empty.
    files: &'static [&'static str],
    /// How the gate runs this crate's mutants.
    gate: GateRun,
    /// Its tests are the packed-FMU tests of `tests/` ([`PACKED_TESTS`]), which need
    /// `cargo xtask package` first and run in the group whatever the run.
    packed: bool,
}

/// How `--gate` runs a crate's mutants against its own tests. Most crates' tests take a
/// second or two, and the dev profile builds a mutant in seconds. The FMU model crates'
/// tests simulate the robot: in dev they take minutes, in release 1 s (the plant) to 36 s
/// (the controller, whose design tests solve Riccati equations), and their random call
/// walk alone 17 s; so they run in release, without the walk (CI runs it anyway), and at
/// most `most` of their mutants, so that a change to them costs CI minutes, not an hour.
#[derive(Clone, Copy)]
struct GateRun {
    release: bool,
    most: usize,
    skip: Option<&'static str>,
}

const QUICK: GateRun = GateRun {
    release: false,
    most: usize::MAX,
    skip: None,
};

const SIMULATED: GateRun = GateRun {
    release: true,
    most: 8,
    skip: Some("random_call_sequences"),
};

/// `cosim`'s stages: 5 s of packed-FMU tests a mutant, after an incremental build of the
/// master (a packed group always builds in [`INCREMENTAL_PROFILE`]: [`packed_arguments`];
/// of this only `most` applies).
const PACKED: GateRun = GateRun {
    release: false,
    most: 8,
    skip: None,
};

/// The release profile with incremental builds (Cargo.toml): a mutant of `cosim` rebuilds
/// in 4 to 9 s (measured on the stages' run), and the tests run at release speed.
const INCREMENTAL_PROFILE: &str = "release-incremental";

/// The packed-FMU tests that build and step a `System` (the stages' tests), as cargo test
/// arguments: the master's test systems, its errors and misbehaving FMUs, FMI 3.0 import,
/// foreign FMUs, the state and value API, and `cosim`'s own tests (its integration test
/// makes cargo build the `cosim` binary that several of them spawn). The fmpy comparisons
/// are left out: CI runs them anyway, and they need the venv.
const PACKED_TESTS: &[&str] = &[
    "--features",
    "packed-fmu-tests/packed",
    "--lib",
    "--test",
    "emergency_once",
    "--test",
    "master_errors",
    "--test",
    "master_algorithms",
    "--test",
    "master_hostile",
    "--test",
    "master_misbehaving",
    "--test",
    "master_hot_loop",
    "--test",
    "master_robot",
    "--test",
    "fmi3_import",
    "--test",
    "foreign_fmus",
    "--test",
    "hostile_files",
    "--test",
    "system_access",
    "--",
    "--skip",
    "as_in_fmpy",
];

/// The FMU crates test the physics and the export layer through their FMI functions
/// (`fmi2-testing` also compares every FMU's generated description with the checked-in
/// one); the master's own tests load the system files and model descriptions. Of the
/// master, the sweep's metrics against `cosim`'s tests, and the stages that build and step
/// a system (`cosim/src/system/`) and the FMU instance under them (`cosim/src/instance*`)
/// against the packed-FMU tests (`tests/`): `cosim`'s own tests cannot load an FMU, so
/// against them every mutant of the stages survives (docs/testing.md).
const GROUPS: &[Group] = &[
    group("robot-physics", &["robot-physics", "balancing-robot", "pd-controller"]),
    group(
        "fmi2-export",
        &["fmi2-export", "fmi2-testing", "balancing-robot", "pd-controller"],
    ),
    group("fmi3-export", &["fmi3-export", "fmi3-testing"]),
    group(
        "sample-grid",
        &["sample-grid", "balancing-robot", "pd-controller", "system-description"],
    ),
    group("system-description", &["system-description", "cosim"]),
    group(
        "fmi2-model-description",
        &["fmi2-model-description", "fmi2-export", "system-description"],
    ),
    Group {
        gate: SIMULATED,
        ..group("balancing-robot", &["balancing-robot"])
    },
    // The clocked controller's tests (fmi3-testing) are the ones that run its `Sampled` side.
    Group {
        gate: SIMULATED,
        ..group("pd-controller", &["pd-controller", "fmi3-testing"])
    },
    Group {
        files: &["cosim/src/sweep/metrics.rs"],
        ..group("cosim", &["cosim"])
    },
    Group {
        name: "cosim-stages",
        files: &["cosim/src/system/*.rs"],
        gate: PACKED,
        packed: true,
        ..group("cosim", &["cosim", "packed-fmu-tests"])
    },
    // The FMU instance under the stages (both FMI versions' calls, their checks and
    // traces): what reaches it is a loaded FMU, so the same packed tests.
    Group {
        name: "cosim-instance",
        files: &["cosim/src/instance.rs", "cosim/src/instance/*.rs"],
        gate: PACKED,
        packed: true,
        ..group("cosim", &["cosim", "packed-fmu-tests"])
    },
];

const fn group(package: &'static str, test_packages: &'static [&'static str]) -> Group {
    Group {
        name: package,
        package,
        test_packages,
        files: &[],
        gate: QUICK,
        packed: false,
    }
}

/// A packed group's tests, run once unmutated before its mutants. cargo-mutants 27.1 runs
/// its baseline with the mutated package's tests only, which the packed tests' arguments
/// do not fit, so this run is the baseline instead ([`packed_arguments`] skips cargo-mutants'
/// own): an unmutated failure (FMUs not packed) would otherwise count every mutant caught.
/// It also pays the first build of the profile outside the mutants' build timeout.
fn packed_baseline(group: &Group) -> Result<()> {
    println!("mutation group {}: its packed-FMU tests, unmutated", group.name);
    run(cargo()
        .args(["test", "--profile", INCREMENTAL_PROFILE])
        .args(group.test_packages.iter().flat_map(|p| ["-p", p]))
        .args(PACKED_TESTS))
}

/// cargo-mutants' arguments for a packed group, after [`packed_baseline`] has passed: its
/// profile, no baseline of its own, `timeout` seconds a mutant, and the packed tests.
fn packed_arguments(timeout: u64) -> Vec<String> {
    let mut args: Vec<String> = ["--profile", INCREMENTAL_PROFILE, "--baseline", "skip", "--timeout"]
        .map(String::from)
        .into();
    args.extend([timeout.to_string(), "--".into()]);
    args.extend(PACKED_TESTS.iter().map(|a| a.to_string()));
    args
}

/// What `cargo xtask mutants` was asked for.
#[derive(Debug, Default)]
struct Options {
    crates: Vec<String>,
    /// Only the mutants in lines this diff touches (`git diff BASE...HEAD`).
    in_diff: Option<String>,
    shard: Option<String>,
    /// Groups start only while the budget lasts (a started group runs to its end).
    budget: Duration,
    /// Seconds a build or test of one mutant may take before it counts as a timeout.
    timeout: u64,
    /// Passed to cargo-mutants as they are (after `--`).
    extra: Vec<String>,
}

fn parse(args: &[String]) -> Result<Options> {
    let mut options = Options {
        budget: Duration::from_secs(60 * 60),
        timeout: 300,
        ..Options::default()
    };
    let mut args = args.iter().peekable();
    while let Some(arg) = args.next() {
        if arg == "--in-diff" {
            // The base is optional: `main` unless a ref follows.
            let base = args.next_if(|next| !next.starts_with('-'));
            options.in_diff = Some(base.map_or("main".to_string(), String::clone));
            continue;
        }
        let mut value = |name: &str| args.next().cloned().ok_or(format!("{name} needs a value"));
        match arg.as_str() {
            "--crate" => options.crates.push(value("--crate")?),
            "--shard" => options.shard = Some(value("--shard")?),
            "--budget-minutes" => {
                let minutes: u64 = value("--budget-minutes")?
                    .parse()
                    .map_err(|e| format!("--budget-minutes: {e}"))?;
                options.budget = Duration::from_secs(60 * minutes);
            }
            "--timeout" => options.timeout = value("--timeout")?.parse().map_err(|e| format!("--timeout: {e}"))?,
            "--" => options.extra = args.by_ref().cloned().collect(),
            other => return Err(format!("unknown option {other}\n{USAGE}\n{}", gate::USAGE)),
        }
    }
    if let Some(unknown) = options.crates.iter().find(|c| !GROUPS.iter().any(|g| g.name == *c)) {
        let known: Vec<&str> = GROUPS.iter().map(|g| g.name).collect();
        return Err(format!("no mutation group for {unknown}; known: {known:?}"));
    }
    Ok(options)
}

const USAGE: &str = "cargo xtask mutants [--crate NAME]... [--in-diff [BASE]] [--shard K/N] [--budget-minutes M] [--timeout S] [-- CARGO-MUTANTS-ARGS]";

/// cargo-mutants at the pinned version, installed from crates.io when missing or another.
fn ensure_cargo_mutants() -> Result<()> {
    let version = cargo().args(["mutants", "--version"]).output();
    let wanted = format!("cargo-mutants {CARGO_MUTANTS_VERSION}");
    if version.is_ok_and(|out| String::from_utf8_lossy(&out.stdout).trim() == wanted) {
        return Ok(());
    }
    run(cargo().args(["install", "--locked", &format!("cargo-mutants@{CARGO_MUTANTS_VERSION}")]))
}

/// The diff a change makes against `base`, from their merge base to the work tree (so that
/// uncommitted edits count too; in a clean clone that is `HEAD`), written for `--in-diff`.
fn write_diff(base: &str, path: &Path) -> Result<()> {
    let merge_base = git(&["merge-base", base, "HEAD"])?;
    let diff = git(&["diff", merge_base.trim(), "--", "*.rs"])?;
    std::fs::write(path, diff).map_err(|e| format!("writing {}: {e}", path.display()))
}

/// A git command's output in the workspace.
fn git(args: &[&str]) -> Result<String> {
    let out = Command::new("git")
        .args(args)
        .current_dir(workspace_root())
        .output()
        .map_err(|e| format!("cannot run git: {e}"))?;
    match out.status.success() {
        true => Ok(String::from_utf8_lossy(&out.stdout).into_owned()),
        false => Err(format!(
            "git {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr)
        )),
    }
}

/// One group's cargo-mutants run; its results land in `out/mutants.out`. Surviving mutants
/// are no failure here: the summary counts them.
fn run_group(group: &Group, options: &Options, diff: Option<&Path>, out: &Path) -> Result<()> {
    let mut command = cargo();
    command
        .args(["mutants", "--in-place", "--no-shuffle"])
        .args(["-p", group.package, "--test-package", &group.test_packages.join(",")])
        .args(group.files.iter().flat_map(|file| ["-f", file]))
        .arg("--output")
        .arg(out);
    if let Some(diff) = diff {
        command.arg("--in-diff").arg(diff);
    }
    if let Some(shard) = &options.shard {
        command.args(["--shard", shard]);
    }
    // cargo-mutants' own options come before the packed group's `--` and its test arguments.
    command.args(&options.extra);
    if group.packed {
        packed_baseline(group)?;
        command.args(packed_arguments(options.timeout));
    } else {
        command.args(["--profile", "release", "--timeout", &options.timeout.to_string()]);
    }
    let status = command
        .status()
        .map_err(|e| format!("cannot start cargo mutants: {e}"))?;
    // cargo-mutants exits 2 for missed mutants, 3 for timeouts: outcomes, not errors.
    match status.code() {
        Some(0 | 2 | 3) => Ok(()),
        _ => Err(format!("cargo mutants for {} failed with {status}", group.name)),
    }
}

/// Caught, missed, timeout, unviable: the lines of cargo-mutants' outcome lists.
fn counts(out: &Path) -> [usize; 4] {
    ["caught", "missed", "timeout", "unviable"].map(|name| outcome(out, name).len())
}

/// The mutants of one outcome (`caught`, `missed`, …) of the run written to `out`.
fn outcome(out: &Path, name: &str) -> Vec<String> {
    let text = std::fs::read_to_string(out.join("mutants.out").join(format!("{name}.txt"))).unwrap_or_default();
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(str::to_string)
        .collect()
}

/// The summary table: per crate the outcomes and the score, caught of caught + missed +
/// timeout (unviable mutants do not compile, so no test could see them).
fn summary(rows: &[(&str, Option<[usize; 4]>)]) -> String {
    let mut text =
        String::from("| crate | caught | missed | timeout | unviable | score |\n|---|---|---|---|---|---|\n");
    for (package, counts) in rows {
        let line = match counts {
            None => format!("| {package} | not run: the budget was spent |  |  |  |  |\n"),
            Some([caught, missed, timeout, unviable]) => {
                let viable = caught + missed + timeout;
                let score = match viable {
                    0 => "-".to_string(),
                    _ => format!("{:.0} %", 100.0 * *caught as f64 / viable as f64),
                };
                format!("| {package} | {caught} | {missed} | {timeout} | {unviable} | {score} |\n")
            }
        };
        text.push_str(&line);
    }
    text
}

/// `cargo xtask mutants`: every group (or those named), one after another, then the table.
/// With `--in-diff` it fails when a mutant of the change survived or timed out, so that it
/// can gate a change; a full run reports (its survivors are explained in docs/testing.md).
pub fn mutants(args: &[String]) -> Result<()> {
    if args.first().is_some_and(|arg| arg == "--gate") {
        return gate::gate(&args[1..]);
    }
    let options = parse(args)?;
    ensure_cargo_mutants()?;
    let root = target_dir().join("mutants");
    std::fs::create_dir_all(&root).map_err(|e| format!("{}: {e}", root.display()))?;
    let diff = match &options.in_diff {
        Some(base) => {
            let path = root.join("change.diff");
            write_diff(base, &path)?;
            Some(path)
        }
        None => None,
    };
    let started = Instant::now();
    let mut rows = Vec::new();
    for group in GROUPS
        .iter()
        .filter(|g| options.crates.is_empty() || options.crates.iter().any(|c| c == g.name))
    {
        if started.elapsed() > options.budget {
            rows.push((group.name, None));
            continue;
        }
        let out = root.join(group.name);
        let _ = std::fs::remove_dir_all(out.join("mutants.out"));
        run_group(group, &options, diff.as_deref(), &out)?;
        rows.push((group.name, Some(counts(&out))));
    }
    let table = summary(&rows);
    println!("{table}");
    let surviving: usize = rows
        .iter()
        .filter_map(|(_, c)| *c)
        .map(|[_, missed, timeout, _]| missed + timeout)
        .sum();
    match surviving {
        0 => Ok(()),
        _ if options.in_diff.is_none() => Ok(()),
        n => Err(format!(
            "{n} mutants survived (lists in {}/<crate>/mutants.out/missed.txt and timeout.txt)",
            root.display()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_summary_scores_caught_of_the_viable_mutants() {
        let table = summary(&[("a", Some([45, 4, 1, 7])), ("b", Some([0, 0, 0, 3])), ("c", None)]);
        assert_eq!(
            table.lines().skip(2).collect::<Vec<_>>(),
            [
                "| a | 45 | 4 | 1 | 7 | 90 % |",
                "| b | 0 | 0 | 0 | 3 | - |",
                "| c | not run: the budget was spent |  |  |  |  |"
            ]
        );
    }

    /// Each group tests its own crate, and names only packages of this workspace.
    #[test]
    fn every_group_names_workspace_packages_and_tests_itself() {
        let manifests: String = [
            "physics",
            "fmu",
            "controller",
            "fmi2-export",
            "fmi2-testing",
            "fmi3-export",
            "fmi3-testing",
            "sample-grid",
        ]
        .iter()
        .chain(&["system-description", "cosim", "fmi2-model-description", "tests"])
        .map(|dir| std::fs::read_to_string(workspace_root().join(dir).join("Cargo.toml")).unwrap())
        .collect();
        let mut names: Vec<&str> = GROUPS.iter().map(|g| g.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), GROUPS.len(), "one name a group: {names:?}");
        for group in GROUPS {
            assert!(group.test_packages.contains(&group.package), "{}", group.package);
            for package in group.test_packages {
                assert!(manifests.contains(&format!("name = \"{package}\"")), "{package}");
            }
        }
        let args = |list: &[&str]| list.iter().map(|a| a.to_string()).collect::<Vec<_>>();
        assert_eq!(parse(&args(&["--in-diff"])).unwrap().in_diff.as_deref(), Some("main"));
        let options = parse(&args(&["--in-diff", "v1", "--shard", "1/4"])).unwrap();
        assert_eq!(
            (options.in_diff.as_deref(), options.shard.as_deref()),
            (Some("v1"), Some("1/4"))
        );
        let error = parse(&["--crate".into(), "nope".into()]).unwrap_err();
        assert!(error.starts_with("no mutation group for nope"), "{error}");
    }

    /// The packed tests the stages run against exist: each a `[[test]]` of `tests/` or
    /// `cosim`'s own, so that a renamed test file fails here, not in a three-hour run.
    #[test]
    fn the_packed_tests_of_the_stages_exist() {
        let manifest = std::fs::read_to_string(workspace_root().join("tests/Cargo.toml")).unwrap();
        let targets = PACKED_TESTS
            .windows(2)
            .filter(|pair| pair[0] == "--test")
            .map(|pair| pair[1]);
        for target in targets {
            let own = workspace_root().join("cosim/tests").join(format!("{target}.rs"));
            assert!(
                manifest.contains(&format!("name = \"{target}\"")) || own.is_file(),
                "{target}"
            );
        }
        assert!(
            GROUPS
                .iter()
                .any(|g| g.packed && g.test_packages.contains(&"packed-fmu-tests"))
        );
    }
}
