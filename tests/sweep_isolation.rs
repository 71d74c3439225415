//! A study whose FMU crashes, exits or hangs in some runs (test-fmus/misbehaving, in the
//! step ending after 0.5 s): each such run is a failed row naming why, in its worker
//! process, and every other row is that of a clean study, bit for bit; the CSV holds only
//! complete rows whatever ends the study (a full disk, SIGKILL); --jobs is bounded.

use packed_fmu_tests::cosim_command;
use packed_fmu_tests::master::{limit_file_size, misbehaving};
use packed_fmu_tests::scratch;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const RUNS: usize = 251;

/// A study of `RUNS` runs of Misbehaving (1 s at 10 ms), mode `modes(run)` in each.
fn study(dir: &Path, name: &str, modes: impl Fn(usize) -> u32) -> PathBuf {
    let system = dir.join("misbehaving.json");
    let fmu = misbehaving();
    std::fs::write(
        &system,
        format!(r#"{{"fmus": [{{"path": "{fmu}", "name": "m"}}], "stop_time": 1.0, "step_size": 0.01}}"#),
    )
    .unwrap();
    let points: Vec<String> = (0..RUNS).map(|run| format!("[{}]", modes(run))).collect();
    let text = format!(
        r#"{{"system": "misbehaving.json",
  "design": {{"kind": "list", "parameters": ["m.mode"], "points": [{}]}},
  "metrics": [{{"name": "last", "kind": "final", "variable": "m.y"}}, {{"name": "mean", "kind": "mean", "variable": "m.y"}}]}}"#,
        points.join(", ")
    );
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn sweep(dir: &Path, study: &Path, extra: &[&str]) -> (Output, String) {
    let csv = study.with_extension("csv");
    let out = cosim_command()
        .arg("sweep")
        .arg(study)
        .args(["--jobs", "2", "-o"])
        .arg(&csv)
        .args(extra)
        .current_dir(dir)
        .output()
        .unwrap();
    (out, std::fs::read_to_string(&csv).unwrap_or_default())
}

/// Every row but the failed ones (run, a text its row holds) is the clean study's.
fn assert_others_are_clean(csv: &str, clean: &str, failed: &[(usize, &str)]) {
    let (lines, clean_lines): (Vec<&str>, Vec<&str>) = (csv.lines().collect(), clean.lines().collect());
    assert_eq!(lines.len(), RUNS + 1, "every run has its row:\n{csv}");
    assert_eq!(lines[0], clean_lines[0]);
    for run in 0..RUNS {
        match failed.iter().find(|(r, _)| *r == run) {
            Some((_, why)) => {
                let expected = format!("{run},");
                assert!(
                    lines[run + 1].starts_with(&expected) && lines[run + 1].contains(why),
                    "{}",
                    lines[run + 1]
                );
            }
            None => assert_eq!(lines[run + 1], clean_lines[run + 1], "run {run}"),
        }
    }
}

#[test]
fn a_crash_exit_or_hang_costs_its_run_and_every_other_row_is_the_clean_studys() {
    let dir = scratch("sweep-isolation");
    let (out, clean) = sweep(&dir, &study(&dir, "clean.json", |_| 0), &[]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let segfault = study(&dir, "segfault.json", |run| if run == 200 { 5 } else { 0 });
    let (out, csv) = sweep(&dir, &segfault, &[]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let crashed = "\"instance 'm': the FMU crashed (SIGSEGV) in fmi2DoStep at t = 0.5\"";
    assert_others_are_clean(&csv, &clean, &[(200, crashed)]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("failed: 1 of 251 runs"));
    let modes = |run| match run {
        50 => 6,
        100 => 7,
        150 => 8,
        _ => 0,
    };
    let (out, csv) = sweep(&dir, &study(&dir, "others.json", modes), &["--step-timeout", "1"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_others_are_clean(
        &csv,
        &clean,
        &[
            (50, "the FMU aborted (SIGABRT) in fmi2DoStep"),
            (100, "the FMU called exit() in fmi2DoStep"),
            (150, "no answer within 1 s (--step-timeout)"),
        ],
    );
}

#[test]
fn without_isolation_a_crash_ends_the_study_keeping_complete_rows() {
    let dir = scratch("sweep-no-isolation");
    let (out, csv) = sweep(
        &dir,
        &study(&dir, "crash.json", |run| if run == 200 { 5 } else { 0 }),
        &["--no-isolation"],
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("the FMU crashed (SIGSEGV) in fmi2DoStep"));
    assert!(csv.ends_with('\n') && csv.lines().count() <= 201, "{csv}");
    assert!(csv.lines().skip(1).all(|line| line.split(',').count() == 5), "{csv}");
}

#[test]
fn jobs_are_bounded() {
    let dir = scratch("sweep-jobs");
    let out = cosim_command()
        .arg("sweep")
        .arg(study(&dir, "s.json", |_| 0))
        .args(["--jobs", "100000"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr).trim_end(),
        "cosim: error: --jobs 100000: at most 256 (threads and worker processes of one study)"
    );
}

#[test]
fn a_file_size_limit_cuts_the_sweep_back_to_complete_rows_and_says_how_many() {
    let dir = scratch("sweep-fsize");
    let path = study(&dir, "s.json", |_| 0);
    let csv = path.with_extension("csv");
    let mut command = cosim_command();
    command.arg("sweep").arg(&path).arg("-o").arg(&csv).current_dir(&dir);
    limit_file_size(&mut command, 3000);
    let out = command.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows = text.lines().count() - 1;
    assert!(
        text.len() <= 3000 && text.ends_with('\n') && rows > 10,
        "{rows} rows, {} bytes",
        text.len()
    );
    assert!(text.lines().skip(1).all(|line| line.split(',').count() == 5), "{text}");
    let expected = format!(
        "s.csv: cannot write (File too large (os error 27)); the file keeps the {rows} complete rows written before (at the row of run "
    );
    assert!(stderr.contains(&expected), "{stderr}");
}

/// Starts `command`, waits until `file` holds `lines` lines (at most 20 s), kills it with
/// SIGKILL; the file's text then.
fn kill_when(mut command: Command, file: &Path, lines: usize) -> String {
    let mut child = command.spawn().unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(20);
    while std::fs::read_to_string(file).map_or(0, |t| t.lines().count()) < lines && std::time::Instant::now() < deadline
    {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    std::fs::read_to_string(file).unwrap()
}

#[test]
fn rows_computed_before_a_hang_are_on_disk_when_the_process_is_killed() {
    let dir = scratch("run-hang-kill");
    let csv = dir.join("hang.csv");
    let mut command = cosim_command();
    command
        .args([
            "simulate",
            &misbehaving(),
            "--param",
            "mode=8",
            "--stop",
            "1",
            "--step",
            "0.001",
            "-o",
        ])
        .arg(&csv);
    let text = kill_when(command, &csv, 501);
    assert!(
        text.lines().count() >= 501,
        "header and the 500 rows from 0 to 0.499 s: {} lines",
        text.lines().count()
    );
    assert!(text.ends_with('\n'));
}

#[test]
fn a_killed_sweep_leaves_only_complete_rows() {
    let dir = scratch("sweep-kill");
    let path = study(&dir, "s.json", |run| if run == 120 { 8 } else { 0 });
    let csv = path.with_extension("csv");
    let mut command = cosim_command();
    command
        .arg("sweep")
        .arg(&path)
        .args(["--jobs", "1", "-o"])
        .arg(&csv)
        .current_dir(&dir);
    let text = kill_when(command, &csv, 101);
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert!(rows.len() >= 100 && text.ends_with('\n'), "{} rows", rows.len());
    assert!(rows.iter().all(|line| line.split(',').count() == 5), "{text}");
}

#[test]
fn cosim_dying_outside_an_fmu_call_is_not_blamed_on_an_fmu() {
    let dir = scratch("sweep-own-abort");
    let study = dir.join("long.json");
    let system = packed_fmu_tests::root().join("systems/robot.json");
    std::fs::write(
        &study,
        format!(
            r#"{{"system": "{}", "stop_time": 2000.0, "seeds": {{"parameter": "plant.noise_seed", "count": 4}},
  "metrics": [{{"name": "rms", "kind": "rms", "variable": "plant.theta"}}]}}"#,
            system.display()
        ),
    )
    .unwrap();
    let child = cosim_command()
        .arg("sweep")
        .arg(&study)
        .args(["--jobs", "1", "-o"])
        .arg(dir.join("long.csv"))
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(700));
    // SAFETY: a signal to our own child process.
    unsafe { libc::kill(child.id() as i32, libc::SIGABRT) };
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains(
            "cosim: error: cosim itself aborted (SIGABRT) outside any FMU call: out of memory, or an internal error"
        ),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
