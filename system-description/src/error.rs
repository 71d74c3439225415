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

/// A JSON file's contents (a system, a parameter file, a study), or the parse error with
/// its line and column: the one mapping from serde_json's errors.
pub fn parse_json<T: serde::de::DeserializeOwned>(file: &str, text: &str) -> Result<T> {
    serde_json::from_str(text).map_err(|e| Error::Parse {
        file: file.into(),
        line: e.line(),
        column: e.column(),
        message: e.to_string(),
    })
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

/// The text of a CSV file (an input, a run's results, a sweep's rows), or an error naming
/// it; under the cap of [`crate::read::CSV_FILE`].
pub fn read_text(path: &Path) -> Result<String> {
    crate::read::read_capped(path, crate::read::CSV_FILE)
}

/// A name as a message shows it: its control characters written as escapes (`\n`,
/// `\u{1b}`), so that a name given on the command line or found in a file cannot start a
/// forged line on stderr or send a terminal escape sequence.
pub fn shown(name: &str) -> std::borrow::Cow<'_, str> {
    match name.chars().any(char::is_control) {
        true => name
            .chars()
            .map(|c| match c.is_control() {
                true => c.escape_default().to_string(),
                false => c.to_string(),
            })
            .collect::<String>()
            .into(),
        false => name.into(),
    }
}

/// A number for a message: as Rust prints it, or in exponent form when that would be
/// long (`1e300`, not 301 digits).
pub fn number(value: f64) -> String {
    let plain = value.to_string();
    if plain.len() > 24 { format!("{value:e}") } else { plain }
}

#[cfg(test)]
mod tests {
    use super::number;

    /// Up to 24 characters a number is written as Rust prints it; beyond, in exponent form.
    #[test]
    fn a_number_longer_than_24_characters_is_written_with_an_exponent() {
        assert_eq!(number(1e23), "100000000000000000000000", "24 characters stay plain");
        assert_eq!(number(1e24), "1e24");
        assert_eq!(number(0.25), "0.25");
    }
}
