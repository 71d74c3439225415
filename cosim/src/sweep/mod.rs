//! Parameter studies (`cosim sweep`, docs/sweep.md): many runs of one system with varied
//! parameters, each reduced to a row of metrics while it runs.
//!
//! [`study`] reads and checks the study file, [`design`] makes its points, [`metrics`]
//! computes each run's metrics as an [`crate::Observer`] that keeps no trajectory and ends
//! a run when its stop condition holds, [`pool`] spreads the runs over threads (the FMU
//! binaries loaded once, every run its own instances), [`output`] writes the rows and the
//! summary, [`plot`] draws them. A run builds its system from its own values only, so its
//! row is the same whatever the thread count, the shard, or the runs before it.

pub mod design;
pub mod metrics;
pub mod output;
pub mod plot;
pub mod pool;
pub mod study;
pub mod worker;

pub use study::Study;

use crate::error::{Result, system};
use crate::system::{Options, System};
use metrics::MetricsRecorder;

/// What one run gave: its index, its varied values, its metrics.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub run: usize,
    pub values: Vec<f64>,
    /// In the study's order; `None` where a metric has no value (its window not reached).
    pub metrics: Vec<Option<f64>>,
    /// When the stop condition held, if it did.
    pub stopped_at: Option<f64>,
    /// Why the run failed (then it has no metrics).
    pub error: Option<String>,
}

/// Runs one run of a study: its own system from its own values, metrics on the fly.
pub fn run_one(study: &Study, run: usize, options: &Options) -> Outcome {
    let values = study.values(run);
    let description = study.description_of(&values);
    let mut recorder = MetricsRecorder::new(&study.metrics, study.stop_when.as_ref(), description.step_size);
    let result =
        System::new(&description, &study.fmus, options.clone()).and_then(|mut system| system.run(&mut [&mut recorder]));
    match result {
        Ok(_) => Outcome {
            run,
            values,
            metrics: recorder.values(),
            stopped_at: recorder.stopped_at(),
            error: None,
        },
        Err(error) => Outcome {
            run,
            values,
            metrics: vec![None; study.metrics.len()],
            stopped_at: None,
            error: Some(error.to_string()),
        },
    }
}

/// Threads (and worker processes) a study may use at most.
pub const MAX_JOBS: usize = 256;

/// The threads of a study: as asked (1 to [`MAX_JOBS`]), or one per core.
pub fn jobs(requested: Option<usize>) -> Result<usize> {
    match requested {
        Some(0) => Err(system("--jobs 0: must be at least 1")),
        Some(jobs) if jobs > MAX_JOBS => Err(system(format!(
            "--jobs {jobs}: at most {MAX_JOBS} (threads and worker processes of one study)"
        ))),
        Some(jobs) => Ok(jobs),
        None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
    }
}

/// `--shard i/n`: the `i`-th of `n` nearly equal, consecutive index ranges (1 ≤ i ≤ n).
pub fn shard(text: &str, runs: usize) -> Result<std::ops::Range<usize>> {
    let parsed = text
        .split_once('/')
        .and_then(|(i, n)| Some((i.trim().parse::<usize>().ok()?, n.trim().parse::<usize>().ok()?)));
    match parsed {
        Some((i, n)) if 1 <= i && i <= n => {
            let at = |k: usize| (k as u128 * runs as u128 / n as u128) as usize;
            Ok(at(i - 1)..at(i))
        }
        _ => Err(system(format!(
            "--shard {text}: expected i/n with 1 <= i <= n, e.g. 2/4"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_every_run_once_in_order() {
        let ranges: Vec<_> = (1..=4).map(|i| shard(&format!("{i}/4"), 10).unwrap()).collect();
        assert_eq!(ranges, [0..2, 2..5, 5..7, 7..10]);
        assert_eq!(shard("1/1", 7).unwrap(), 0..7);
        assert_eq!(shard("2/5", 2).unwrap(), 0..0, "more shards than runs: some are empty");
        for bad in ["0/4", "5/4", "1", "a/b", "1/0"] {
            assert_eq!(
                shard(bad, 10).unwrap_err().to_string(),
                format!("--shard {bad}: expected i/n with 1 <= i <= n, e.g. 2/4")
            );
        }
    }
}
