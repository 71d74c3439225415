//! `cargo xtask mutants --gate`: the bounded mutation check CI runs on each change
//! (docs/testing.md, "The gate"). The change is everything since the commit in
//! `.ci/mutants-base`; its mutants in the gated crates run against each crate's own tests,
//! a deterministic sample of at most `--most` of them when there are more. The gate fails
//! when one survives that `.cargo/mutants.toml` does not explain, and when an explanation
//! there no longer names exactly one mutant.

use super::{GROUPS, Group, ensure_cargo_mutants, outcome, packed_arguments, packed_baseline, write_diff};
use crate::{Result, cargo, target_dir, workspace_root};
use std::path::Path;

/// The file that names the commit the change under test starts from.
const BASE_FILE: &str = ".ci/mutants-base";
/// The explained mutants, cargo-mutants' own configuration.
const EXPLAINED_FILE: &str = ".cargo/mutants.toml";
/// Seconds a packed group's mutant may test (cargo-mutants' baseline, which would set the
/// timeout, is skipped: [`packed_baseline`]); its tests take 5 s on a quiet machine.
const PACKED_TIMEOUT: u64 = 120;

struct Options {
    base: Option<String>,
    most: usize,
}

fn parse(args: &[String]) -> Result<Options> {
    let mut options = Options { base: None, most: 40 };
    let mut args = args.iter();
    while let Some(arg) = args.next() {
        let mut value = |name: &str| args.next().cloned().ok_or(format!("{name} needs a value"));
        match arg.as_str() {
            "--base" => options.base = Some(value("--base")?),
            "--most" => {
                options.most = value("--most")?
                    .parse()
                    .ok()
                    .filter(|&most| most > 0)
                    .ok_or("--most needs a whole number above 0")?;
            }
            other => return Err(format!("unknown option {other}\n{USAGE}")),
        }
    }
    Ok(options)
}

pub const USAGE: &str = "cargo xtask mutants --gate [--base REV] [--most N]";

/// The commit `.ci/mutants-base` names (its first word; `#` lines are comments).
fn base_commit() -> Result<String> {
    let path = workspace_root().join(BASE_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    text.lines()
        .map(str::trim)
        .find(|line| !line.is_empty() && !line.starts_with('#'))
        .map(str::to_string)
        .ok_or(format!("{BASE_FILE} names no commit"))
}

/// The mutants cargo-mutants lists for `args` (its `--list`, one name a line).
fn list(args: &[&str]) -> Result<Vec<String>> {
    let out = cargo()
        .args(["mutants", "--list"])
        .args(args)
        .output()
        .map_err(|e| format!("cannot start cargo mutants: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "cargo mutants --list {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(str::to_string)
        .collect())
}

/// The regular expressions of `exclude_re` in `.cargo/mutants.toml`: one quoted string a
/// line, between `exclude_re = [` and `]`.
fn explanations(config: &str) -> Vec<String> {
    config
        .lines()
        .skip_while(|line| !line.starts_with("exclude_re"))
        .skip(1)
        .take_while(|line| line.trim() != "]")
        .map(str::trim)
        .filter_map(|line| line.strip_prefix('\'')?.strip_suffix("',"))
        .map(str::to_string)
        .collect()
}

/// Every explanation must name exactly one mutant of the workspace: one that names none is
/// stale (the code changed), one that names several would hide mutants nobody examined.
fn check_explanations() -> Result<()> {
    let path = workspace_root().join(EXPLAINED_FILE);
    let config = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut problems = Vec::new();
    for pattern in explanations(&config) {
        let mut named = list(&["--no-config", "--workspace", "--re", &pattern])?;
        // cargo-mutants 27.1 lists every struct-field deletion whatever `--re` says.
        named.retain(|name| !name.contains(": delete field ") || pattern.contains("delete field"));
        if named.len() != 1 {
            let some: Vec<&String> = named.iter().take(3).collect();
            problems.push(format!("{pattern} names {} mutants {some:?}", named.len()));
        }
    }
    match problems.is_empty() {
        true => Ok(()),
        false => Err(format!(
            "each entry of {EXPLAINED_FILE} must name exactly one mutant:\n{}",
            problems.join("\n")
        )),
    }
}

/// cargo-mutants' arguments that select a group's crate, its files and the change.
fn selection<'a>(group: &'a Group, diff: &'a str) -> Vec<&'a str> {
    let mut args = vec!["-p", group.package, "--in-diff", diff];
    for file in group.files {
        args.extend(["-f", file]);
    }
    args
}

/// One shard (`0/shards`, round-robin: every shards-th mutant) of a group's mutants in the
/// change, against the crate's own tests (a packed group's: the packed-FMU tests); returns
/// the missed ones. In the dev profile unless the group's tests need release ([`GateRun`]):
/// its incremental builds take a mutant in seconds instead of a minute (20 s for the
/// description crate in release, 2 s in dev).
fn run_sample(group: &Group, diff: &str, shards: usize, out: &Path) -> Result<Vec<String>> {
    let _ = std::fs::remove_dir_all(out.join("mutants.out"));
    let mut command = cargo();
    command
        .args(["mutants", "--in-place", "--no-shuffle"])
        .args(selection(group, diff))
        .args(["--shard", &format!("0/{shards}"), "--sharding", "round-robin"])
        .arg("--output")
        .arg(out);
    if group.packed {
        // Its own tests are the packed ones: the group's, whatever the run.
        packed_baseline(group)?;
        command.args(["--test-package", &group.test_packages.join(",")]);
        command.args(packed_arguments(PACKED_TIMEOUT));
    } else {
        command.args(["--test-package", group.package]);
    }
    if group.gate.release {
        command.args(["--profile", "release"]);
    }
    if let Some(test) = group.gate.skip {
        command.args(["--", "--", "--skip", test]);
    }
    let status = command
        .status()
        .map_err(|e| format!("cannot start cargo mutants: {e}"))?;
    // 0: all caught; 2: some missed; 3: some timed out (the tests noticed: they hang).
    if !matches!(status.code(), Some(0 | 2 | 3)) {
        return Err(format!("cargo mutants for {} failed with {status}", group.name));
    }
    Ok(outcome(out, "missed"))
}

/// The sample's size: the fewest shards that bring `total` mutants to `most` or fewer.
fn shards(total: usize, most: usize) -> usize {
    total.div_ceil(most).max(1)
}

/// What a sample of one in `shards` tests, as the gate says it.
fn sample(shards: usize) -> String {
    match shards {
        1 => "testing all".into(),
        _ => format!("testing one in {shards}"),
    }
}

/// `cargo xtask mutants --gate`.
pub fn gate(args: &[String]) -> Result<()> {
    let options = parse(args)?;
    ensure_cargo_mutants()?;
    check_explanations()?;
    let base = match options.base {
        Some(base) => base,
        None => base_commit()?,
    };
    let root = target_dir().join("mutants").join("gate");
    std::fs::create_dir_all(&root).map_err(|e| format!("{}: {e}", root.display()))?;
    let diff_path = root.join("change.diff");
    write_diff(&base, &diff_path)?;
    let diff = diff_path.to_string_lossy().into_owned();
    let mut counts = Vec::new();
    for group in GROUPS {
        counts.push((group, list(&selection(group, &diff))?.len()));
    }
    let total: usize = counts.iter().map(|(_, n)| n).sum();
    let shards = shards(total, options.most);
    println!(
        "mutation gate: {total} mutants in the change since {base}; {}",
        sample(shards)
    );
    let mut missed = Vec::new();
    for (group, count) in counts.iter().filter(|(_, n)| *n > 0) {
        let shards = shards.max(self::shards(*count, group.gate.most));
        println!("mutation gate: {}: {count} mutants, {}", group.name, sample(shards));
        missed.extend(run_sample(group, &diff, shards, &root.join(group.name))?);
    }
    match missed.is_empty() {
        true => Ok(()),
        false => Err(format!(
            "{} mutants of the change survived the tests of their crates:\n{}\n\
             kill each with a test of its crate, or explain it in {EXPLAINED_FILE} and docs/testing.md",
            missed.len(),
            missed.join("\n")
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sample_is_at_most_the_bound() {
        assert_eq!(
            [0, 1, 40, 41, 80, 81].map(|total| shards(total, 40)),
            [1, 1, 1, 2, 2, 3]
        );
        for total in 0..500_usize {
            assert!(total.div_ceil(shards(total, 40)) <= 40, "{total}");
        }
        assert_eq!(shards(7, usize::MAX), 1, "no bound of its own");
        let simulated = GROUPS.iter().filter(|g| g.gate.release).map(|g| g.package);
        assert_eq!(simulated.collect::<Vec<_>>(), ["balancing-robot", "pd-controller"]);
    }

    #[test]
    fn explanations_are_the_quoted_lines_of_exclude_re() {
        let config = "# a\nexclude_re = [\n    # why\n    '^a\\.rs:\\d+: replace',\n    'b',\n]\nother = ['c',]\n";
        assert_eq!(explanations(config), ["^a\\.rs:\\d+: replace", "b"]);
        let checked_in = std::fs::read_to_string(workspace_root().join(EXPLAINED_FILE)).unwrap();
        assert!(!explanations(&checked_in).is_empty());
        // Each run of entries stands under a comment that opens with its verdict.
        let (mut verdict, mut after_entry) = (false, true);
        for line in checked_in
            .lines()
            .skip_while(|l| !l.starts_with("exclude_re"))
            .map(str::trim)
        {
            if line.starts_with('#') {
                if after_entry {
                    verdict = line.starts_with("# equivalent") || line.starts_with("# accepted");
                }
                after_entry = false;
            } else if line.starts_with('\'') {
                assert!(verdict, "{line} has no verdict above it");
                after_entry = true;
            }
        }
    }

    #[test]
    fn options_are_parsed_and_refused_by_name() {
        let args = |list: &[&str]| list.iter().map(|a| a.to_string()).collect::<Vec<_>>();
        let options = parse(&args(&["--base", "v1", "--most", "7"])).unwrap();
        assert_eq!((options.base.as_deref(), options.most), (Some("v1"), 7));
        assert_eq!(parse(&args(&[])).unwrap().most, 40);
        let error = parse(&args(&["--most", "0"])).err().unwrap();
        assert_eq!(error, "--most needs a whole number above 0");
        let error = parse(&args(&["--in-diff"])).err().unwrap();
        assert_eq!(error, format!("unknown option --in-diff\n{USAGE}"));
    }
}
