//! How reading or checking a system description fails, each message naming its culprit.

use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A system that does not fit together (names, connections, times).
    #[error("{0}")]
    System(String),
    #[error("{file}: {message} (line {line}, column {column})")]
    Parse {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{file}: {message}")]
    File { file: String, message: String },
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

pub type Result<T> = std::result::Result<T, Error>;

/// An SSD or SSV file that does not read, with its position.
impl From<fmi2_model_description::ParseError> for Error {
    fn from(error: fmi2_model_description::ParseError) -> Error {
        Error::Parse {
            file: error.file,
            line: error.line,
            column: error.column,
            message: error.message,
        }
    }
}

/// A system-description error; the message names the culprit.
pub fn system(message: impl Into<String>) -> Error {
    Error::System(message.into())
}

/// A file that cannot be read or written, or does not hold what it should: named, with why.
pub fn file_error(file: impl Into<String>, message: impl Into<String>) -> Error {
    Error::File {
        file: file.into(),
        message: message.into(),
    }
}

/// The text of a file, or an error naming it.
pub fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| file_error(path.display().to_string(), e.to_string()))
}

/// A number for a message: as Rust prints it, or in exponent form when that would be
/// long (`1e300`, not 301 digits).
pub fn number(value: f64) -> String {
    let plain = value.to_string();
    if plain.len() > 24 { format!("{value:e}") } else { plain }
}
