//! The master over an FMU that breaks the FMI contract on purpose (test-fmus/misbehaving):
//! every misbehaviour ends in one `cosim: error:` line naming the instance and the time,
//! exit status 1 (0 where the run can go on), every row computed before in the CSV, and no
//! unpacked folder left behind.

use packed_fmu_tests::master::*;
use packed_fmu_tests::scratch;
use std::io::BufRead;
use std::path::Path;

/// `cosim simulate Misbehaving.fmu --param mode=<mode>` (misbehaving in the step ending
/// after 0.5 s, so the rows 0.0 to 0.5 are computed first) and extra arguments.
fn simulate(mode: u32, extra: &[&str]) -> Outcome {
    let fmu = misbehaving();
    let mode = format!("mode={mode}");
    let mut args = vec!["simulate", &fmu, "--param", &mode];
    args.extend_from_slice(extra);
    cosim_in_fresh_tmpdir(&format!("misbehaving-{mode}-{}", extra.len()), &args)
}

const ROWS_BEFORE: [&str; 6] = ["0.0", "0.1", "0.2", "0.30000000000000004", "0.4", "0.5"];

/// Exit 1, the message, the six rows before the failure, nothing left in TMPDIR.
fn assert_failed_cleanly(outcome: &Outcome, message: &str) {
    outcome.assert_failed_cleanly_with(message);
    assert_eq!(row_times(&outcome.csv), ROWS_BEFORE, "{}", outcome.csv);
}

#[test]
fn error_discard_fatal_and_pending_stop_the_run_cleanly() {
    for (mode, status) in [(1, "Error"), (2, "Discard"), (3, "Fatal"), (4, "Pending")] {
        let outcome = simulate(mode, &[]);
        assert_failed_cleanly(
            &outcome,
            &format!("cosim: error: instance 'Misbehaving': fmi2DoStep failed with {status} at t = 0.5"),
        );
    }
}

#[test]
fn a_segfault_abort_panic_or_exit_inside_the_fmu_keeps_the_rows_and_names_the_call() {
    for (mode, what) in [
        (5, "the FMU crashed (SIGSEGV)"),
        (6, "the FMU aborted (SIGABRT)"),
        (7, "the FMU called exit()"),
        (19, "the FMU aborted (SIGABRT)"),
    ] {
        let outcome = simulate(mode, &[]);
        assert_failed_cleanly(
            &outcome,
            &format!("cosim: error: instance 'Misbehaving': {what} in fmi2DoStep at t = 0.5"),
        );
    }
}

#[test]
fn a_hanging_step_is_ended_by_the_watchdog() {
    let started = std::time::Instant::now();
    let outcome = simulate(8, &["--step-timeout", "0.5"]);
    assert_failed_cleanly(
        &outcome,
        "cosim: error: instance 'Misbehaving': no answer within 0.5 s (--step-timeout) in fmi2DoStep at t = 0.5",
    );
    assert!(started.elapsed().as_secs_f64() < 5.0, "{:?}", started.elapsed());
}

#[test]
fn a_second_ctrl_c_ends_a_hanging_run_at_once() {
    let dir = scratch("misbehaving-ctrl-c");
    let tmp = dir.join("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    let csv = dir.join("out.csv");
    let mut child = cosim_command()
        .args(["simulate", &misbehaving(), "--param", "mode=8", "-o"])
        .arg(&csv)
        .env("TMPDIR", &tmp)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let pid = child.id() as i32;
    // The first Ctrl-C must come while the call hangs: wait for the FMU to say it hangs.
    let mut stderr = StderrLines::of(&mut child);
    stderr.wait_for(&mut child, "hangs from now on");
    // SAFETY: signals a child process of this test, which has not been waited for.
    unsafe { libc::kill(pid, libc::SIGINT) };
    std::thread::sleep(std::time::Duration::from_millis(200));
    // SAFETY: as above.
    unsafe { libc::kill(pid, libc::SIGINT) };
    let status = child.wait().unwrap();
    let stderr = stderr.all();
    assert_eq!(status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("instance 'Misbehaving': interrupted twice (the call did not return) in fmi2DoStep at t = 0.5"),
        "{stderr}"
    );
    assert_eq!(row_times(&std::fs::read_to_string(&csv).unwrap()), ROWS_BEFORE);
    assert_eq!(std::fs::read_dir(&tmp).unwrap().count(), 0);
}

#[test]
fn non_finite_outputs_warn_once_per_variable_or_fail_on_request() {
    for (mode, value) in [(9, "NaN"), (10, "inf")] {
        let warned = simulate(mode, &[]);
        assert_eq!(warned.code, Some(0), "{}", warned.stderr);
        let warning = format!("instance 'Misbehaving': fmi2GetReal returned {value} for 'y' at t = 0.6000000000000001");
        assert_eq!(
            warned.stderr.matches("fmi2GetReal returned").count(),
            1,
            "{}",
            warned.stderr
        );
        assert!(warned.stderr.contains(&warning), "{}", warned.stderr);
        assert_eq!(row_times(&warned.csv).len(), 11);

        let refused = simulate(mode, &["--non-finite", "error"]);
        assert_failed_cleanly(&refused, &format!("cosim: error: {warning} (--non-finite error)"));
    }
}

/// The warning names the output, not another variable of its value reference: here a
/// local alias of `y` (same Real value reference), listed before it.
#[test]
fn a_non_finite_output_is_named_by_the_output_not_its_alias() {
    let dir = scratch("alias-fmu");
    let aliased = dir.join("aliased.fmu");
    write_edited_description(Path::new(&misbehaving()), &aliased, |text| {
        let alias = r#"<ScalarVariable name="y_alias" valueReference="0" causality="local" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="y" "#;
        (text.replacen(r#"<ScalarVariable name="y" "#, alias, 1))
            .replace(r#"<Unknown index="1"/>"#, r#"<Unknown index="2"/>"#)
    });
    let aliased = aliased.display().to_string();
    let outcome = cosim_in_fresh_tmpdir("misbehaving-alias", &["simulate", &aliased, "--param", "mode=9"]);
    assert_eq!(outcome.code, Some(0), "{}", outcome.stderr);
    assert_mentions(
        &outcome.stderr,
        &["instance 'Misbehaving': fmi2GetReal returned NaN for 'y' at t = 0.6000000000000001"],
    );
}

#[test]
fn any_log_call_becomes_a_message() {
    for (mode, message) in [
        (11, "last log message: logged with status Pending"),
        (12, "last log message: (status 42) logged with status 42"),
        (13, "last log message: logged without an instance name"),
        (14, "last log message: logged without a category (NULL category)"),
        (15, "last log message: (NULL message)"),
        (16, "last log message: caf\u{fffd} \u{fffd} latin-1"),
        (18, "last log message: 7 of seven"),
    ] {
        let outcome = simulate(mode, &[]);
        assert_failed_cleanly(&outcome, "fmi2DoStep failed with Error at t = 0.5");
        assert!(outcome.stderr.contains(message), "mode {mode}: {}", outcome.stderr);
    }
}

#[test]
fn a_huge_log_message_is_cut() {
    let outcome = simulate(17, &[]);
    assert_failed_cleanly(&outcome, "fmi2DoStep failed with Error at t = 0.5");
    assert!(
        outcome.stderr.contains("[... cut: 1048576 bytes in all]"),
        "{}",
        &outcome.stderr[..200]
    );
    assert!(
        outcome.stderr.len() < 3 * 4200,
        "{} bytes of stderr",
        outcome.stderr.len()
    );
}

/// FMI 2.0 allows fmi2Terminate neither after a failed call nor before Initialization
/// Mode has been left: a failed instance is freed without it, in Initialization Mode and
/// after it.
#[test]
fn a_failed_instance_is_freed_without_terminating() {
    let fmu = misbehaving();
    for (at, failed) in [
        ("at=-1", "fmi2ExitInitializationMode failed with Error at t = 0.0"),
        ("at=0.5", "fmi2DoStep failed with Error at t = 0.5"),
    ] {
        let outcome = cosim_in_fresh_tmpdir(
            &format!("misbehaving-freed-{at}"),
            &["--log-fmi-calls", "simulate", &fmu, "--param", "mode=1", "--param", at],
        );
        outcome.assert_failed_cleanly_with(&format!("instance 'Misbehaving': {failed}"));
        assert!(!outcome.stderr.contains("fmi2Terminate"), "{}", outcome.stderr);
        assert!(outcome.stderr.contains("fmi2FreeInstance()"), "{}", outcome.stderr);
    }
}

/// FMI 2.0 §4.2.3: a discard with fmi2Terminated ends the run where the FMU got to, its
/// fmi2LastSuccessfulTime; a NaN there, though answered fmi2OK, is no time, so the step's
/// start is taken instead. That start has its row already when rows are recorded every
/// step (no second row at 0.5); with a row every 0.2 s, the row at 0.5 is the stop's.
#[test]
fn a_request_to_stop_with_no_last_successful_time_ends_the_run_at_the_step_start() {
    for (interval, rows) in [("0.1", &ROWS_BEFORE[..]), ("0.2", &["0.0", "0.2", "0.4", "0.5"][..])] {
        let outcome = simulate(20, &["--stop", "1", "--output-interval", interval]);
        assert_eq!(outcome.code, Some(0), "{}", outcome.stderr);
        assert_mentions(
            &outcome.stderr,
            &[
                "WARN: instance 'Misbehaving' asked to stop at t = 0.5 (fmi2Discard with fmi2Terminated): the run ends there",
            ],
        );
        assert_eq!(row_times(&outcome.csv), rows, "{}", outcome.csv);
    }
}

/// fmi2Warning is no failure: the step is done, the run goes on to its end, and the call
/// trace shows the status.
#[test]
fn a_step_that_warns_is_done_and_traced_as_a_warning() {
    let outcome = simulate(21, &["--stop", "0.7", "--log-fmi-calls"]);
    assert_eq!(outcome.code, Some(0), "{}", outcome.stderr);
    assert_mentions(
        &outcome.stderr,
        &[
            "[Misbehaving] WARN: fmi2DoStep: misbehaving warns on purpose (mode 21)",
            "[Misbehaving] fmi2DoStep(currentCommunicationPoint=0.5, communicationStepSize=0.1, noSetFMUStatePriorToCurrentPoint=true) -> Warning",
        ],
    );
    assert_eq!(outcome.stderr.matches(") -> Warning").count(), 2, "{}", outcome.stderr);
    assert_eq!(row_times(&outcome.csv).len(), 8, "0.0 to 0.7: {}", outcome.csv);
}

#[test]
fn a_run_of_more_than_a_billion_steps_is_warned_of() {
    let dir = scratch("misbehaving-long-run");
    let mut child = cosim_command()
        .args(["simulate", &misbehaving(), "--stop", "10000", "--step", "1e-6", "-o"])
        .arg(dir.join("out.csv"))
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The warning comes before the run starts, after Ctrl-C is handled: wait for it.
    let mut stderr = StderrLines::of(&mut child);
    stderr.wait_for(
        &mut child,
        "WARN: 10000000000 base steps of 0.000001 s from t = 0 to 10000: this run will take very long",
    );
    // SAFETY: signals a child process of this test, which has not been waited for.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let status = child.wait().unwrap();
    let stderr = stderr.all();
    assert!(stderr.contains("cosim: error: interrupted at t = "), "{stderr}");
    assert_eq!(status.code(), Some(1));
}

/// The stderr of a running `cosim`, line by line, read on a thread of its own.
struct StderrLines {
    seen: Vec<String>,
    lines: std::sync::mpsc::Receiver<String>,
}

impl StderrLines {
    fn of(child: &mut std::process::Child) -> StderrLines {
        let stderr = child.stderr.take().expect("stderr is piped");
        let (sender, lines) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in std::io::BufReader::new(stderr).lines().map_while(Result::ok) {
                if sender.send(line).is_err() {
                    break;
                }
            }
        });
        StderrLines {
            seen: Vec::new(),
            lines,
        }
    }

    /// Waits until a line contains `expected`; after 30 s kills the child and fails.
    fn wait_for(&mut self, child: &mut std::process::Child, expected: &str) {
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
        while !self.seen.iter().any(|line| line.contains(expected)) {
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) => self.seen.push(line),
                Err(_) => {
                    child.kill().unwrap();
                    panic!("no line with {expected:?} within 30 s: {:?}", self.seen);
                }
            }
        }
    }

    /// Every line, once the child has closed its stderr.
    fn all(mut self) -> String {
        self.seen.extend(self.lines.iter());
        self.seen.join("\n")
    }
}
