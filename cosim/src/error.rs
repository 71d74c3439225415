//! Every way a run can fail, each naming its culprit (file, instance, variable, time).

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{}: not found", .path.display())]
    FmuNotFound { path: PathBuf },
    #[error("{name}: not a valid FMU: {reason}")]
    CorruptFmu { name: String, reason: String },
    #[error("{name}: FMI version {version} is not supported (only FMI 2.0 and 3.0)")]
    WrongFmiVersion { name: String, version: String },
    #[error("{name}: the FMU offers no Co-Simulation interface (Model Exchange only)")]
    NotCoSimulation { name: String },
    #[error("{name}: the FMU has no binary for this platform: {missing} is missing")]
    NoBinary { name: String, missing: String },
    #[error("{name}: {binary} {reason}")]
    Binary {
        name: String,
        binary: String,
        reason: String,
    },
    /// The disk refused the unpacked FMU (full, read-only, a size limit): not the FMU's fault.
    #[error("{name}: cannot unpack the FMU: {reason}")]
    Unpack { name: String, reason: String },
    #[error("{name}: {capability}")]
    Capability { name: String, capability: String },
    #[error("instance '{instance}': cannot instantiate {fmu}{}", last_message(.message))]
    Instantiation {
        instance: String,
        fmu: String,
        message: Option<String>,
    },
    /// A system that does not fit together, a file that does not read, a parse error with
    /// its position: the description crate's kinds, with its messages.
    #[error(transparent)]
    Description(#[from] system_description::Error),
    #[error("instance '{instance}': {call} failed with {status} {}{}", at_time(*.time), last_message(.message))]
    Fmi {
        instance: String,
        call: &'static str,
        status: &'static str,
        time: f64,
        message: Option<String>,
    },
    /// Not a failure: the FMU discarded a step and asked to end the simulation at `time`
    /// (its last successful time); [`crate::system::System::advance`] ends the run there.
    #[error("instance '{instance}' asked to stop at t = {time:?} (fmi2Discard, then fmi2Terminated)")]
    StopRequested { instance: String, time: f64 },
    #[error("interrupted at t = {time:?}; the rows up to then are written")]
    Interrupted { time: f64 },
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// `at t = …`, or when no time applies yet, says so.
pub(crate) fn at_time(time: f64) -> String {
    if time.is_nan() {
        "before the experiment was set up".into()
    } else {
        format!("at t = {time:?}")
    }
}

fn last_message(message: &Option<String>) -> String {
    match message {
        Some(m) => format!("; the FMU's last log message: {m}"),
        None => String::new(),
    }
}

pub type Result<T> = std::result::Result<T, Error>;

/// A model description that does not read, with its position.
impl From<fmi2_model_description::ParseError> for Error {
    fn from(error: fmi2_model_description::ParseError) -> Error {
        Error::Description(error.into())
    }
}

/// An error of the system or the command line; the message names the culprit.
pub fn system(message: impl Into<String>) -> Error {
    system_description::error::system(message).into()
}

/// A file that cannot be read or written, named, with why.
pub fn file_error(path: &Path, message: impl Into<String>) -> Error {
    system_description::error::file_error(path.display().to_string(), message).into()
}
