//! `cosim.run()`: one run of a system into memory, as `cosim run` makes it (the same
//! settings, the same library call), and [`Run`], what it gives back.

use crate::errors::{IntoPy, to_py, with_partial};
use crate::wait::off_the_gil;
use crate::{PySettings, SystemSource, configured};
use cosim::csv::Table;
use cosim::error::file_error;
use cosim::interrupt::StopFlag;
use cosim::system_description::SystemDescription;
use cosim::{FmuSet, Options, Recording, System};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A run's rows, with the system and FMUs it came from (for the view).
#[pyclass(module = "cosim._native", frozen)]
pub struct Run {
    pub recording: Recording,
    pub description: SystemDescription,
    pub fmus: FmuSet,
}

/// The values as the bytes of an array of f64 in this machine's order (NumPy's float64).
fn float_bytes<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyBytes> {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_ne_bytes()).collect();
    PyBytes::new(py, &bytes)
}

#[pymethods]
impl Run {
    /// The recorded columns' names, `instance.variable`, in CSV order.
    fn names(&self) -> Vec<String> {
        self.recording.columns.iter().map(|c| c.name.clone()).collect()
    }

    /// Each column's unit, if its variable has one.
    fn units(&self) -> Vec<Option<String>> {
        self.recording.columns.iter().map(|c| c.unit.clone()).collect()
    }

    fn rows(&self) -> usize {
        self.recording.time.len()
    }

    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        float_bytes(py, &self.recording.time)
    }

    /// The values of column `index` (of [`Run::names`]).
    fn series<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyBytes>> {
        let series = self.recording.values.get(index).ok_or_else(|| {
            pyo3::exceptions::PyIndexError::new_err(format!(
                "no column {index} (there are {})",
                self.recording.values.len()
            ))
        })?;
        Ok(float_bytes(py, series))
    }

    /// The rows as `cosim run` writes its CSV.
    fn csv<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let mut text = Vec::new();
        self.recording.write_csv(&mut text, false)?;
        Ok(PyBytes::new(py, &text))
    }

    fn write_csv(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| write_csv(&self.recording, &path)).py_err()
    }

    /// The animated view's HTML page; `name` is the run's name on it.
    fn view(&self, py: Python<'_>, name: PathBuf) -> PyResult<String> {
        py.detach(|| {
            let table = self.table();
            cosim::view::page(&table, &name, &self.description, &self.fmus)
        })
        .py_err()
    }
}

impl Run {
    /// The rows as a table read from their CSV would hold them.
    fn table(&self) -> Table {
        let recording = &self.recording;
        let mut names = vec!["time".to_string()];
        names.extend(recording.columns.iter().map(|c| c.name.clone()));
        let mut columns = vec![recording.time.clone()];
        columns.extend(recording.values.iter().cloned());
        Table::from_columns(names, columns)
    }
}

fn write_csv(recording: &Recording, path: &Path) -> cosim::Result<()> {
    let file = std::fs::File::create(path).map_err(|e| file_error(path, format!("cannot create: {e}")))?;
    let mut out = std::io::BufWriter::new(file);
    recording
        .write_csv(&mut out, false)
        .and_then(|()| out.flush())
        .map_err(|e| file_error(path, format!("cannot write: {e}")))
}

/// Runs the system to its stop time into memory.
#[pyfunction]
pub fn run(py: Python<'_>, system: SystemSource, settings: PySettings) -> PyResult<Run> {
    let stop = StopFlag::new();
    let options = Options {
        stop: stop.clone(),
        ..Options::default()
    };
    let ((loaded, recording, result), signalled) = off_the_gil(
        py,
        &stop,
        |_| {},
        || {
            let loaded =
                configured(&system, settings).and_then(|description| Ok((FmuSet::load(&description)?, description)));
            let (fmus, description) = match loaded {
                Ok(loaded) => loaded,
                Err(error) => return (None, Recording::default(), Err(error)),
            };
            let mut recording = Recording::default();
            let result = System::new(&description, &fmus, options).and_then(|mut system| {
                recording = Recording::with_capacity(system.rows() as usize);
                system.run(&mut [&mut recording])
            });
            (Some((fmus, description)), recording, result)
        },
    )?;
    let Some((fmus, description)) = loaded else {
        let error = result.expect_err("a system that did not load gives its error");
        return Err(to_py(&error));
    };
    let run = Run {
        recording,
        description,
        fmus,
    };
    finished(py, run, result.map(|_| ()), signalled)
}

/// The run, or the exception that ended it with the run as `partial`: a signal handler's
/// exception first (Ctrl-C), else the library's error.
pub fn finished<T: pyo3::PyClass + Into<pyo3::PyClassInitializer<T>>>(
    py: Python<'_>,
    value: T,
    result: cosim::Result<()>,
    signalled: Option<PyErr>,
) -> PyResult<T> {
    match (result, signalled) {
        (Ok(()), None) => Ok(value),
        (Err(error @ cosim::Error::Interrupted { .. }), Some(signal))
            if signal.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) =>
        {
            Err(with_partial(py, &error, Py::new(py, value)?.into_any()))
        }
        (_, Some(signal)) => {
            signal.value(py).setattr("partial", Py::new(py, value)?)?;
            Err(signal)
        }
        (Err(error), None) => Err(with_partial(py, &error, Py::new(py, value)?.into_any())),
    }
}
