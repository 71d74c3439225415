//! `cosim.sweep()`: a study's runs on threads through the library's pool, as `cosim sweep`
//! runs them, with the rows handed back as columns in the order of its CSV.

use crate::errors::{IntoPy, to_py};
use crate::wait::off_the_gil;
use cosim::Options;
use cosim::interrupt::StopFlag;
use cosim::sweep::output::{Columns, Field, one_line};
use cosim::sweep::worker::{Isolation, WorkerCommand};
use cosim::sweep::{Outcome, Study};
use cosim::unpack::Limits;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

/// A study file, or the JSON text of a dict with the folder its `system` is relative to.
#[derive(FromPyObject)]
pub enum StudySource {
    File(PathBuf),
    Json(String, PathBuf),
}

impl StudySource {
    fn load(&self) -> cosim::Result<Study> {
        match self {
            StudySource::File(path) => Study::load(path, Limits::default()),
            StudySource::Json(text, dir) => Study::from_json("the study dict", text, dir, Limits::default()),
        }
    }
}

/// One column of the output: runs as integers, values as floats (NaN where empty),
/// errors as text or None.
#[derive(IntoPyObject)]
pub enum Column {
    Runs(Vec<usize>),
    Numbers(Vec<f64>),
    Errors(Vec<Option<String>>),
}

/// The outcomes as the CSV's columns, named.
fn columns(study: &Study, outcomes: &[Outcome]) -> Vec<(String, Column)> {
    let columns = Columns::of(study);
    let column = |index: usize| match columns.field(index) {
        Field::Run => Column::Runs(outcomes.iter().map(|o| o.run).collect()),
        Field::Error => Column::Errors(outcomes.iter().map(|o| o.error.as_deref().map(one_line)).collect()),
        _ => Column::Numbers(
            outcomes
                .iter()
                .map(|o| columns.number(index, o).unwrap_or(f64::NAN))
                .collect(),
        ),
    };
    let named = columns.names().iter().enumerate();
    named.map(|(index, name)| (name.clone(), column(index))).collect()
}

/// Runs a study (or one shard, `i/n`) on `jobs` threads, each in a worker process when
/// `worker` names the `cosim` binary and a study file for it (as `cosim sweep` does),
/// else in this process; `progress(done, total)` is called with the GIL as runs
/// complete. The columns of every run, or the exception with the columns of the runs
/// completed before it as `partial`.
#[pyfunction]
#[pyo3(signature = (study, shard=None, jobs=None, progress=None, worker=None))]
pub fn sweep(
    py: Python<'_>,
    study: StudySource,
    shard: Option<String>,
    jobs: Option<usize>,
    progress: Option<Py<PyAny>>,
    worker: Option<(PathBuf, PathBuf)>,
) -> PyResult<Vec<(String, Column)>> {
    let loaded = py.detach(|| study.load()).py_err()?;
    let runs = match &shard {
        Some(shard) => cosim::sweep::shard(shard, loaded.runs()).py_err()?,
        None => 0..loaded.runs(),
    };
    let jobs = cosim::sweep::jobs(jobs).py_err()?;
    let stop = StopFlag::new();
    let options = Options {
        stop: stop.clone(),
        ..Options::default()
    };
    let isolation = match worker {
        Some((program, file)) => {
            Isolation::Processes(WorkerCommand::new(program, &file, Limits::default(), None, &options).py_err()?)
        }
        None => Isolation::Threads,
    };
    let done = AtomicUsize::new(0);
    let total = runs.len();
    let mut report_failed = None;
    let tick = |py: Python<'_>| {
        if let Some(progress) = &progress
            && let Err(error) = progress.call1(py, (done.load(Relaxed), total))
        {
            report_failed.get_or_insert(error);
        }
    };
    let ((outcomes, result), signalled) = off_the_gil(py, &stop, tick, || {
        let mut outcomes = Vec::with_capacity(total);
        let result = cosim::sweep::pool::run(&loaded, runs, jobs, options, &isolation, &mut |outcome| {
            outcomes.push(outcome.clone());
            done.store(outcomes.len(), Relaxed);
            Ok(())
        });
        (outcomes, result)
    })?;
    let columns = columns(&loaded, &outcomes);
    let failure = match (signalled.or(report_failed), result) {
        (None, Ok(())) => return Ok(columns),
        (Some(signal), Err(error)) if signal.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) => {
            crate::errors::Interrupted::new_err(error.to_string())
        }
        (Some(exception), _) => exception,
        (None, Err(error)) => to_py(&error),
    };
    failure.value(py).setattr("partial", columns)?;
    Err(failure)
}
