//! The runs of a study spread over threads. Each thread takes the next run index from a
//! shared counter (a run that falls early frees its thread at once), runs it (building that
//! run's instances from the FMUs loaded once, or in its worker process:
//! [`super::worker`]), and sends back its [`Outcome`]; the calling thread
//! hands the outcomes on in run order, whatever order they finish in, and keeps the
//! progress bar. Ctrl-C lets the runs under way finish their interrupted step, and the
//! rows of every run before the first one missing stay written.

use super::worker::{Isolation, Runner, Workers};
use super::{Outcome, Study};
use crate::error::{Result, system};
use crate::system::Options;
use std::collections::BTreeMap;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering::Relaxed};
use std::sync::mpsc;

/// How often the calling thread looks at the stop flag while it waits for outcomes.
const POLL: std::time::Duration = std::time::Duration::from_millis(20);

/// Runs `runs` of the study on `jobs` threads, each running its runs itself or in its
/// worker process ([`Isolation`]); `sink` gets every outcome in run order.
pub fn run(
    study: &Study,
    runs: Range<usize>,
    jobs: usize,
    options: Options,
    isolation: &Isolation,
    sink: &mut dyn FnMut(&Outcome) -> Result<()>,
) -> Result<()> {
    let next = AtomicUsize::new(runs.start);
    let cancelled = AtomicBool::new(false);
    let (sender, receiver) = mpsc::channel::<Result<Outcome>>();
    let mut bar = ProgressBar::new(runs.len());
    let mut delivered = runs.start;
    let mut result = Ok(());
    let workers = Workers::default();
    std::thread::scope(|scope| {
        for _ in 0..jobs.min(runs.len()) {
            let sender = sender.clone();
            let (next, cancelled, end, options, workers) = (&next, &cancelled, runs.end, &options, &workers);
            let work = move || {
                let mut runner = Runner::new(isolation, workers);
                while !cancelled.load(Relaxed) && !options.stop.requested() {
                    let run = next.fetch_add(1, Relaxed);
                    if run >= end {
                        break;
                    }
                    let outcome = runner.run(study, run, options);
                    if options.stop.requested() || sender.send(outcome).is_err() {
                        break;
                    }
                }
            };
            if let Err(error) = std::thread::Builder::new().spawn_scoped(scope, work) {
                cancelled.store(true, Relaxed);
                result = Err(system(format!("cannot start a thread for the study's runs: {error}")));
                break;
            }
        }
        drop(sender);
        let delivery = deliver(&receiver, &options, &workers, sink, &mut delivered, &mut bar);
        if let Err(error) = delivery {
            cancelled.store(true, Relaxed);
            if result.is_ok() {
                result = Err(error);
            }
        }
    });
    bar.finish();
    result?;
    if delivered < runs.end {
        return Err(system(format!(
            "interrupted: the rows of the first {} of {} runs are written",
            delivered - runs.start,
            runs.len()
        )));
    }
    Ok(())
}

/// Hands the outcomes to `sink` in run order as they arrive (`delivered` is the next run
/// due), until every thread is done; a stop request is passed on to the worker processes.
/// The first error (a thread's, the sink's) ends the delivery.
fn deliver(
    receiver: &mpsc::Receiver<Result<Outcome>>,
    options: &Options,
    workers: &Workers,
    sink: &mut dyn FnMut(&Outcome) -> Result<()>,
    delivered: &mut usize,
    bar: &mut ProgressBar,
) -> Result<()> {
    let mut waiting: BTreeMap<usize, Outcome> = BTreeMap::new();
    let mut interrupted = false;
    loop {
        let outcome = match receiver.recv_timeout(POLL) {
            Ok(outcome) => outcome?,
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if !interrupted && options.stop.requested() {
                    interrupted = true;
                    workers.interrupt();
                }
                continue;
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => return Ok(()),
        };
        waiting.insert(outcome.run, outcome);
        while let Some(outcome) = waiting.remove(delivered) {
            sink(&outcome)?;
            *delivered += 1;
            bar.advance();
        }
    }
}

/// Runs done and the time left, on stderr when it is a terminal.
struct ProgressBar(Option<indicatif::ProgressBar>);

impl ProgressBar {
    fn new(runs: usize) -> ProgressBar {
        use std::io::IsTerminal;
        if !std::io::stderr().is_terminal() {
            return ProgressBar(None);
        }
        let bar = indicatif::ProgressBar::new(runs as u64);
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {per_sec}, {elapsed} gone, {eta} left")
        {
            bar.set_style(style);
        }
        ProgressBar(Some(bar))
    }

    fn advance(&mut self) {
        if let Some(bar) = &self.0 {
            bar.inc(1);
        }
    }

    fn finish(&mut self) {
        if let Some(bar) = self.0.take() {
            bar.finish_and_clear();
        }
    }
}
