//! Runs of a study in worker processes, so that an FMU that crashes, exits or hangs costs
//! its run and not the study (docs/sweep.md, isolation).
//!
//! A worker is the `cosim` binary itself (`cosim sweep-worker STUDY ...`, a command the
//! help does not list): it loads the study as the parent did, then reads run numbers from
//! its stdin, one per line, and answers each with one line on its stdout: the run's
//! [`Outcome`], every number as the bits of its f64 so that the rows are those of a run on
//! a thread, bit for bit. Its own stdout is moved to its stderr first, so an FMU that prints
//! cannot break the protocol; its stderr (FMU logs, its last `cosim: error:` line) is
//! passed on to the parent's. When a worker dies, the parent writes the run it was on as
//! failed with the worker's last words, starts a new worker, and goes on.

use super::{Outcome, Study, run_one};
use crate::error::{Result, system};
use crate::instance::NonFinite;
use crate::system::Options;
use crate::unpack::Limits;
use serde_json::{Value as Json, json};
use std::ffi::OsString;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How a worker process is started: the program and its arguments.
#[derive(Clone, Debug)]
pub struct WorkerCommand {
    pub program: PathBuf,
    pub args: Vec<OsString>,
}

impl WorkerCommand {
    /// `program sweep-worker STUDY` (`program` a `cosim` binary) with the limits, the
    /// watchdog and the options of the parent.
    pub fn new(
        program: PathBuf,
        study: &Path,
        limits: Limits,
        step_timeout: Option<f64>,
        options: &Options,
    ) -> Result<WorkerCommand> {
        let study = std::path::absolute(study).map_err(|e| system(format!("{}: {e}", study.display())))?;
        let mut args: Vec<OsString> = vec!["sweep-worker".into(), study.into()];
        let non_finite = match options.non_finite {
            NonFinite::Warn => "warn",
            NonFinite::Error => "error",
        };
        args.extend(["--non-finite".into(), non_finite.into()]);
        args.extend(["--max-unpacked-mib".into(), (limits.total >> 20).to_string().into()]);
        args.extend(["--max-entry-mib".into(), (limits.entry >> 20).to_string().into()]);
        if let Some(seconds) = step_timeout {
            args.extend(["--step-timeout".into(), seconds.to_string().into()]);
        }
        let logging = [
            (options.log_calls, "--log-fmi-calls"),
            (options.fmu_logging, "--fmu-logging"),
        ];
        args.extend(logging.iter().filter(|(on, _)| *on).map(|(_, flag)| flag.into()));
        Ok(WorkerCommand { program, args })
    }
}

/// How the runs of a study are kept apart.
#[derive(Clone, Debug)]
pub enum Isolation {
    /// Every run on a thread of this process: nothing to start, but an FMU that crashes
    /// ends the study (the rows before are kept).
    Threads,
    /// Every run in a worker process started with this command.
    Processes(WorkerCommand),
}

/// An outcome as one protocol line (no line end).
pub fn encode(outcome: &Outcome) -> String {
    let bits = |x: &f64| json!(x.to_bits());
    json!({
        "run": outcome.run,
        "values": outcome.values.iter().map(bits).collect::<Vec<_>>(),
        "metrics": outcome.metrics.iter().map(|m| m.as_ref().map(bits)).collect::<Vec<_>>(),
        "stopped_at": outcome.stopped_at.as_ref().map(bits),
        "error": outcome.error,
    })
    .to_string()
}

/// A protocol line back into its outcome.
pub fn decode(line: &str) -> Option<Outcome> {
    let json: Json = serde_json::from_str(line).ok()?;
    let number = |value: &Json| value.as_u64().map(f64::from_bits);
    let optional = |value: &Json| {
        if value.is_null() {
            Some(None)
        } else {
            number(value).map(Some)
        }
    };
    Some(Outcome {
        run: usize::try_from(json["run"].as_u64()?).ok()?,
        values: json["values"].as_array()?.iter().map(number).collect::<Option<_>>()?,
        metrics: json["metrics"]
            .as_array()?
            .iter()
            .map(optional)
            .collect::<Option<_>>()?,
        stopped_at: optional(&json["stopped_at"])?,
        error: match &json["error"] {
            Json::Null => None,
            text => Some(text.as_str()?.to_string()),
        },
    })
}

/// The worker's side: answers every run number on stdin until stdin ends.
pub fn serve(study: &Study, options: &Options) -> Result<()> {
    let mut answers = protocol_stdout()?;
    for line in std::io::stdin().lock().lines() {
        let line = line?;
        let run: usize = line
            .trim()
            .parse()
            .map_err(|_| system(format!("sweep-worker: '{line}' is not a run number")))?;
        if run >= study.runs() {
            return Err(system(format!(
                "sweep-worker: no run {run} (the study has {})",
                study.runs()
            )));
        }
        let outcome = run_one(study, run, options);
        writeln!(answers, "{}", encode(&outcome))?;
        answers.flush()?;
    }
    Ok(())
}

/// The protocol's stream: the original stdout, which fd 1 then leaves for stderr.
fn protocol_stdout() -> Result<std::fs::File> {
    // SAFETY: dup and dup2 on the process's own standard descriptors; the new descriptor
    // is owned by the File from here on.
    unsafe {
        let protocol = libc::dup(1);
        if protocol < 0 || libc::dup2(2, 1) < 0 {
            return Err(std::io::Error::last_os_error().into());
        }
        Ok(std::os::fd::FromRawFd::from_raw_fd(protocol))
    }
}

/// The process ids of a study's live workers, so that a stop request reaches runs that
/// are under way in them (Ctrl-C from a terminal reaches them anyway; a Python
/// KeyboardInterrupt or a library's stop flag does not).
#[derive(Default)]
pub(crate) struct Workers(std::sync::Mutex<Vec<u32>>);

impl Workers {
    fn list(&self) -> std::sync::MutexGuard<'_, Vec<u32>> {
        self.0.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Asks every live worker to stop its run, as Ctrl-C would (SIGINT).
    pub(crate) fn interrupt(&self) {
        for &pid in self.list().iter() {
            // SAFETY: a signal to a child of ours that is still alive (unlisted before it
            // is waited for, so its pid cannot have been reused).
            unsafe { libc::kill(pid as libc::pid_t, libc::SIGINT) };
        }
    }
}

/// One worker process, seen from the parent.
pub(crate) struct Worker<'a> {
    workers: &'a Workers,
    child: Child,
    stdin: Option<ChildStdin>,
    stdout: BufReader<ChildStdout>,
    /// Passes the worker's stderr on; gives its last `cosim: error:` message.
    errors: Option<JoinHandle<Option<String>>>,
}

impl<'a> Worker<'a> {
    fn start(command: &WorkerCommand, workers: &'a Workers) -> Result<Worker<'a>> {
        let mut child = Command::new(&command.program);
        child
            .args(&command.args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        // SAFETY: prctl is async-signal-safe, as pre_exec requires. A worker dies with the
        // thread that started it (even in an FMU call that hangs), so none outlives cosim.
        unsafe {
            std::os::unix::process::CommandExt::pre_exec(&mut child, || {
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
                Ok(())
            });
        }
        let mut child = child.spawn().map_err(|e| {
            system(format!(
                "cannot start a worker process ({}): {e}",
                command.program.display()
            ))
        })?;
        let (stdin, stdout, stderr) = (child.stdin.take(), child.stdout.take(), child.stderr.take());
        let (Some(stdout), Some(stderr)) = (stdout, stderr) else {
            return Err(system("a worker process has no pipes"));
        };
        let errors = std::thread::Builder::new()
            .name("sweep-worker-stderr".into())
            .spawn(move || pass_on(stderr))
            .map_err(|e| system(format!("cannot start a thread for a worker's messages: {e}")))?;
        workers.list().push(child.id());
        Ok(Worker {
            workers,
            child,
            stdin,
            stdout: BufReader::new(stdout),
            errors: Some(errors),
        })
    }

    /// The outcome of `run`, or why the worker could not give it.
    fn run(&mut self, run: usize) -> std::result::Result<Outcome, String> {
        let asked = self
            .stdin
            .as_mut()
            .map(|stdin| writeln!(stdin, "{run}").and_then(|()| stdin.flush()));
        let mut line = String::new();
        if matches!(asked, Some(Ok(())))
            && self.stdout.read_line(&mut line).is_ok_and(|n| n > 0)
            && let Some(outcome) = decode(line.trim_end()).filter(|o| o.run == run)
        {
            return Ok(outcome);
        }
        Err(self.last_words())
    }

    /// Ends the worker (it is dead or broke the protocol); what it said, or how it ended.
    fn last_words(&mut self) -> String {
        self.stdin = None;
        self.unlist();
        let _ = self.child.kill();
        let status = self.child.wait();
        let said = self.errors.take().and_then(|errors| errors.join().ok()).flatten();
        match (said, status) {
            (Some(message), _) => message,
            (None, Ok(status)) => format!("the worker process ended ({status}) without a result"),
            (None, Err(error)) => format!("the worker process was lost ({error})"),
        }
    }
}

impl Worker<'_> {
    /// Takes the worker off the list before it is waited for.
    fn unlist(&self) {
        let pid = self.child.id();
        self.workers.list().retain(|&listed| listed != pid);
    }
}

impl Drop for Worker<'_> {
    /// Closes the worker's stdin, which ends it; kills it if it has not ended in a second.
    fn drop(&mut self) {
        self.stdin = None;
        self.unlist();
        let deadline = Instant::now() + Duration::from_secs(1);
        while matches!(self.child.try_wait(), Ok(None)) && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(5));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        if let Some(errors) = self.errors.take() {
            let _ = errors.join();
        }
    }
}

/// Copies a worker's stderr to ours line by line; its last `cosim: error: ` message.
fn pass_on(stderr: std::process::ChildStderr) -> Option<String> {
    let mut last = None;
    for line in BufReader::new(stderr).lines().map_while(std::result::Result::ok) {
        match line.strip_prefix("cosim: error: ") {
            Some(message) => last = Some(message.to_string()),
            None => eprintln!("{line}"),
        }
    }
    last
}

/// What one pool thread runs its runs with: in the thread itself, or in its worker
/// process, started on the first run and again after each one that dies.
pub(crate) enum Runner<'a> {
    Thread,
    Process {
        command: &'a WorkerCommand,
        workers: &'a Workers,
        worker: Option<Worker<'a>>,
    },
}

impl<'a> Runner<'a> {
    pub fn new(isolation: &'a Isolation, workers: &'a Workers) -> Runner<'a> {
        match isolation {
            Isolation::Threads => Runner::Thread,
            Isolation::Processes(command) => Runner::Process {
                command,
                workers,
                worker: None,
            },
        }
    }

    /// The outcome of a run; an error only when no worker can be started.
    pub fn run(&mut self, study: &Study, run: usize, options: &Options) -> Result<Outcome> {
        let Runner::Process {
            command,
            workers,
            worker,
        } = self
        else {
            return Ok(run_one(study, run, options));
        };
        let current = match worker {
            Some(current) => current,
            None => worker.insert(Worker::start(command, workers)?),
        };
        match current.run(run) {
            Ok(outcome) => Ok(outcome),
            Err(why) => {
                *worker = None;
                Ok(Outcome {
                    run,
                    values: study.values(run),
                    metrics: vec![None; study.metrics.len()],
                    stopped_at: None,
                    error: Some(why),
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_outcome_crosses_the_protocol_bit_for_bit() {
        let outcome = Outcome {
            run: 17,
            values: vec![0.1 + 0.2, -0.0, f64::MIN_POSITIVE],
            metrics: vec![Some(f64::NAN), None, Some(f64::INFINITY), Some(1e-300)],
            stopped_at: Some(1.2345678901234567),
            error: Some("instance 'a': \"quoted\"\nand a new line".into()),
        };
        let line = encode(&outcome);
        assert!(!line.contains('\n'), "one line: {line}");
        let back = decode(&line).unwrap();
        let bits = |o: &Outcome| {
            let metrics: Vec<Option<u64>> = o.metrics.iter().map(|m| m.map(f64::to_bits)).collect();
            let values: Vec<u64> = o.values.iter().map(|v| v.to_bits()).collect();
            (o.run, values, metrics, o.stopped_at.map(f64::to_bits), o.error.clone())
        };
        assert_eq!(bits(&back), bits(&outcome));
        assert_eq!(decode("{\"run\": 1}"), None);
        assert_eq!(decode("garbage"), None);
    }
}
