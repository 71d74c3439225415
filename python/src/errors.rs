//! The library's errors as Python exceptions, each carrying the CLI's message word for
//! word (`cosim: error: ` aside): [`Error`] and one subclass per kind of culprit, and
//! `Interrupted`, a `KeyboardInterrupt`, for a run stopped by Ctrl-C.

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyKeyboardInterrupt};
use pyo3::prelude::*;

create_exception!(
    cosim,
    Error,
    PyException,
    "Every error of cosim; the message is the CLI's."
);
create_exception!(
    cosim,
    DescriptionError,
    Error,
    "A system, parameter, study or signal that does not fit together or does not read."
);
create_exception!(
    cosim,
    FmuError,
    Error,
    "An FMU file that is missing, invalid, or lacks what the run needs; an instance that cannot be made."
);
create_exception!(
    cosim,
    SimulationError,
    Error,
    "An FMI call that failed during a run; the rows computed before are on `partial`."
);
create_exception!(cosim, FileError, Error, "A file that cannot be read or written.");
create_exception!(
    cosim,
    Interrupted,
    PyKeyboardInterrupt,
    "Ctrl-C stopped a run or a study; what was computed is on `partial`."
);

pub fn add_to(module: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = module.py();
    module.add("Error", py.get_type::<Error>())?;
    module.add("DescriptionError", py.get_type::<DescriptionError>())?;
    module.add("FmuError", py.get_type::<FmuError>())?;
    module.add("SimulationError", py.get_type::<SimulationError>())?;
    module.add("FileError", py.get_type::<FileError>())?;
    module.add("Interrupted", py.get_type::<Interrupted>())?;
    // What was computed before the failure; None where nothing was.
    py.get_type::<Error>().setattr("partial", py.None())?;
    py.get_type::<Interrupted>().setattr("partial", py.None())?;
    Ok(())
}

/// The exception of a library error, with the CLI's message.
pub fn to_py(error: &cosim::Error) -> PyErr {
    use cosim::Error as E;
    let message = error.to_string();
    match error {
        E::Description(_) => DescriptionError::new_err(message),
        E::FmuNotFound { .. }
        | E::CorruptFmu { .. }
        | E::WrongFmiVersion { .. }
        | E::NotCoSimulation { .. }
        | E::NoBinary { .. }
        | E::Binary { .. }
        | E::Capability { .. }
        | E::Instantiation { .. } => FmuError::new_err(message),
        // A stop request ends a run inside `System::advance`; seen here only from a bare step.
        E::Fmi { .. } | E::StopRequested { .. } => SimulationError::new_err(message),
        E::Interrupted { .. } => Interrupted::new_err(message),
        E::Io(_) | E::Unpack { .. } => FileError::new_err(message),
    }
}

/// The exception of a library error, with what was computed before it as `partial`.
pub fn with_partial(py: Python<'_>, error: &cosim::Error, partial: Py<PyAny>) -> PyErr {
    let exception = to_py(error);
    if let Err(failed) = exception.value(py).setattr("partial", partial) {
        return failed;
    }
    exception
}

/// For `?` on library results inside the glue.
pub trait IntoPy<T> {
    fn py_err(self) -> PyResult<T>;
}

impl<T> IntoPy<T> for cosim::Result<T> {
    fn py_err(self) -> PyResult<T> {
        self.map_err(|e| to_py(&e))
    }
}
