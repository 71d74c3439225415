//! Every file the master reads whole, read under a cap of its own: a 2 GiB model
//! description inside a small FMU, `/dev/zero` given as a parameter file or a FIFO as the
//! system an `extends` names would otherwise fill the memory or block for ever. A file is
//! refused before it is read when it is not a regular file (a folder, a FIFO, a device)
//! or is larger than its cap; the bytes actually read are capped too (a file that grows,
//! a zip entry that lies about its size). The caps are far above any real file of the
//! kind (docs/reliability.md, "Hostile input").

use crate::error::{Result, file_error};
use std::io::Read;
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::Path;

/// The most bytes a kind of file may have, and the kind's name for messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cap {
    pub bytes: u64,
    pub what: &'static str,
}

impl Cap {
    const fn mib(mib: u64, what: &'static str) -> Cap {
        Cap { bytes: mib << 20, what }
    }
}

/// A JSON system file, and each file it `extends` (a study's `system` too).
pub const SYSTEM_FILE: Cap = Cap::mib(16, "a system file");
/// A parameter file (`--params`, `"parameter_files"`, an SSP's `.ssv`).
pub const PARAMETER_FILE: Cap = Cap::mib(16, "a parameter file");
/// A study file (`cosim sweep`).
pub const STUDY_FILE: Cap = Cap::mib(16, "a study file");
/// `SystemStructure.ssd`, in an SSP or alone.
pub const SSD: Cap = Cap::mib(64, "a SystemStructure.ssd");
/// `modelDescription.xml` inside an FMU: the robot's are 40 kB; one of 100,000 variables
/// is about 30 MB.
pub const MODEL_DESCRIPTION: Cap = Cap::mib(64, "a modelDescription.xml");
/// An SSP archive, read into memory with its FMUs (each inflated under `--max-entry-mib`).
pub const SSP_FILE: Cap = Cap::mib(4096, "an SSP archive");
/// A CSV file read back: an input CSV, a run's results (`cosim view`, `plot`), a sweep's
/// rows. A run of 10⁶ rows of 100 columns is about 2 GB.
pub const CSV_FILE: Cap = Cap::mib(4096, "a CSV file");

/// The text of the file at `path`, if it is a regular file within `cap`; a UTF-8
/// byte-order mark at its start is dropped (editors on Windows write one).
pub fn read_capped(path: &Path, cap: Cap) -> Result<String> {
    text(read_bytes_capped(path, cap)?).map_err(|e| file_error(path.display().to_string(), e))
}

/// The bytes of the file at `path`, if it is a regular file within `cap`.
pub fn read_bytes_capped(path: &Path, cap: Cap) -> Result<Vec<u8>> {
    let refuse = |message: String| file_error(path.display().to_string(), message);
    let kind = std::fs::metadata(path).map_err(|e| refuse(e.to_string()))?.file_type();
    if let Some(kind) = not_regular(kind) {
        return Err(refuse(format!(
            "is {kind}, not a regular file ({} must be one)",
            cap.what
        )));
    }
    // Non-blocking, so that a FIFO put in its place since the check cannot block the open.
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| refuse(e.to_string()))?;
    let metadata = file.metadata().map_err(|e| refuse(e.to_string()))?;
    if let Some(kind) = not_regular(metadata.file_type()) {
        return Err(refuse(format!(
            "is {kind}, not a regular file ({} must be one)",
            cap.what
        )));
    }
    check_size(metadata.len(), cap).map_err(refuse)?;
    read_within(file, cap).map_err(refuse)
}

/// The text of a zip entry within `cap` (the caller names the entry): its declared size
/// is checked before it is inflated, the inflated bytes while it is.
pub fn read_entry_capped(
    entry: &mut zip::read::ZipFile<'_, impl Read>,
    cap: Cap,
) -> std::result::Result<String, String> {
    check_size(entry.size(), cap)?;
    read_within(entry, cap).and_then(text)
}

/// What a file is when it is not a regular one.
fn not_regular(kind: std::fs::FileType) -> Option<&'static str> {
    match () {
        _ if kind.is_file() => None,
        _ if kind.is_dir() => Some("a folder"),
        _ if kind.is_fifo() => Some("a FIFO"),
        _ if kind.is_char_device() => Some("a character device"),
        _ if kind.is_block_device() => Some("a block device"),
        _ if kind.is_socket() => Some("a socket"),
        _ => Some("not a file"),
    }
}

fn check_size(size: u64, cap: Cap) -> std::result::Result<(), String> {
    match size > cap.bytes {
        true => Err(format!(
            "{size} bytes, more than the {} bytes allowed for {}",
            cap.bytes, cap.what
        )),
        false => Ok(()),
    }
}

/// Reads at most `cap` bytes (one more tells that there were more).
fn read_within(source: impl Read, cap: Cap) -> std::result::Result<Vec<u8>, String> {
    let mut bytes = Vec::new();
    source
        .take(cap.bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > cap.bytes {
        return Err(format!("more than the {} bytes allowed for {}", cap.bytes, cap.what));
    }
    Ok(bytes)
}

/// UTF-8 text without a leading byte-order mark.
fn text(mut bytes: Vec<u8>) -> std::result::Result<String, String> {
    if bytes.starts_with("\u{feff}".as_bytes()) {
        bytes.drain(..3);
    }
    String::from_utf8(bytes).map_err(|_| "stream did not contain valid UTF-8".to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: Cap = Cap {
        bytes: 10,
        what: "a test file",
    };

    fn refusal(path: &Path, cap: Cap) -> String {
        read_capped(path, cap).unwrap_err().to_string()
    }

    #[test]
    fn files_larger_than_their_cap_are_refused_with_both_sizes() {
        let (_dir, path) = test_file("big.json", "01234567890");
        assert_eq!(
            refusal(&path, SMALL),
            format!(
                "{}: 11 bytes, more than the 10 bytes allowed for a test file",
                path.display()
            )
        );
        std::fs::write(&path, "0123456789").unwrap();
        assert_eq!(read_capped(&path, SMALL).unwrap(), "0123456789");
    }

    #[test]
    fn devices_fifos_and_folders_are_refused_before_reading() {
        let dir = tempfile::tempdir().unwrap();
        let dir = dir.path();
        let fifo = dir.join("fifo");
        let name = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: a valid NUL-terminated path; mkfifo only creates the node.
        assert_eq!(unsafe { libc::mkfifo(name.as_ptr(), 0o600) }, 0);
        let socket = dir.join("socket");
        let _listener = std::os::unix::net::UnixListener::bind(&socket).unwrap();
        for (path, kind) in [
            (Path::new("/dev/zero"), "a character device"),
            (fifo.as_path(), "a FIFO"),
            (dir, "a folder"),
            (socket.as_path(), "a socket"),
        ] {
            assert_eq!(
                refusal(path, SYSTEM_FILE),
                format!(
                    "{}: is {kind}, not a regular file (a system file must be one)",
                    path.display()
                )
            );
        }
    }

    #[test]
    fn a_byte_order_mark_is_dropped() {
        let (_dir, path) = test_file("s.json", "\u{feff}{}");
        assert_eq!(read_capped(&path, SMALL).unwrap(), "{}");
    }

    #[test]
    fn a_zip_entry_is_capped_by_its_declared_and_its_inflated_size() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.zip");
        crate::test_models::write_zip(&path, &[("x.xml", b"01234567890")]);
        let mut archive = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap();
        let mut entry = archive.by_name("x.xml").unwrap();
        assert_eq!(
            read_entry_capped(&mut entry, SMALL).unwrap_err(),
            "11 bytes, more than the 10 bytes allowed for a test file"
        );
    }

    /// The file `file` with `contents` in a fresh folder, which lives as long as the guard.
    fn test_file(file: &str, contents: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(file);
        std::fs::write(&path, contents).unwrap();
        (dir, path)
    }
}
