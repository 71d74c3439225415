//! `cosim._native`: the cosim library crate as a Python extension module. Only glue lives
//! here: Python values to the library's [`Settings`], its errors to Python exceptions, the
//! GIL released while the library works. The Python side (`python/cosim/`) gives it its
//! Python shape (docstrings, NumPy arrays, pandas, tqdm, Dask).

mod errors;
mod gym;
mod run;
mod stepper;
mod study;
mod wait;

use cosim::settings::{Settings, parse_algorithm};
use cosim::system_description::{Base, SignalSpec, SystemDescription};
use pyo3::prelude::*;
use std::path::PathBuf;

/// Where a system comes from: a file, or the JSON text of a dict with the folder its
/// relative paths start from.
#[derive(FromPyObject)]
enum SystemSource {
    File(PathBuf),
    Json(String, PathBuf),
}

impl SystemSource {
    fn description(&self) -> cosim::Result<SystemDescription> {
        match self {
            SystemSource::File(path) => Ok(SystemDescription::load(path)?),
            SystemSource::Json(text, base) => Ok(SystemDescription::from_json(
                "the system dict",
                text,
                Base::Dir(base.clone()),
            )?),
        }
    }
}

/// The settings as the Python functions pass them: `params` already as the CLI's
/// `instance.name=value` texts, `signals` as the JSON text of a list in the system file's
/// format.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
struct PySettings {
    params: Vec<String>,
    param_files: Vec<PathBuf>,
    start_time: Option<f64>,
    stop_time: Option<f64>,
    step_size: Option<f64>,
    output_interval: Option<f64>,
    algorithm: Option<String>,
    initial_exchange: Option<bool>,
    record: Option<Vec<String>>,
    signals: Option<String>,
}

impl PySettings {
    fn settings(self) -> cosim::Result<Settings> {
        let algorithm = self
            .algorithm
            .as_deref()
            .map(parse_algorithm)
            .transpose()
            .map_err(cosim::error::system)?;
        let signals: Vec<SignalSpec> = match &self.signals {
            Some(text) => serde_json::from_str(text).map_err(|e| system_description::Error::Parse {
                file: "signals".into(),
                line: e.line(),
                column: e.column(),
                message: e.to_string(),
            })?,
            None => Vec::new(),
        };
        Ok(Settings {
            parameter_files: self.param_files,
            params: self.params,
            start_time: self.start_time,
            stop_time: self.stop_time,
            step_size: self.step_size,
            output_interval: self.output_interval,
            algorithm,
            initial_exchange: self.initial_exchange,
            record: self.record,
            signals,
        })
    }
}

/// The system of a source with the settings applied.
fn configured(source: &SystemSource, settings: PySettings) -> cosim::Result<SystemDescription> {
    let mut description = source.description()?;
    settings.settings()?.apply(&mut description)?;
    Ok(description)
}

#[pymodule]
fn _native(module: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::add_to(module)?;
    module.add_class::<run::Run>()?;
    module.add_class::<stepper::NativeSystem>()?;
    module.add_class::<gym::NativeEnv>()?;
    module.add_class::<gym::NativeVector>()?;
    module.add_function(wrap_pyfunction!(run::run, module)?)?;
    module.add_function(wrap_pyfunction!(study::sweep, module)?)?;
    module.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
