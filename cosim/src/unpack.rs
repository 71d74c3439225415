//! Unzipping an FMU into a temporary folder, bounded and contained: every entry must stay
//! inside the folder (no absolute path, no `..`), symlink entries are refused, and the
//! uncompressed sizes are capped per entry and in total before anything is written
//! (a zip bomb is refused with the entry's name, not unpacked until the disk is full).

use crate::emergency;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Caps on what one FMU may unpack to, in bytes (`--max-unpacked-mib`, `--max-entry-mib`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    pub total: u64,
    pub entry: u64,
}

impl Default for Limits {
    /// 1 GiB per FMU and 512 MiB per file: far above any real FMU, far below a full disk.
    fn default() -> Limits {
        Limits {
            total: 1 << 30,
            entry: 512 << 20,
        }
    }
}

/// An unpacked FMU: a private temporary folder, removed on drop and by the emergency exit
/// paths (a crash, `exit()` or a hang inside the FMU) while it exists; or a folder of the
/// content-hash cache ([`crate::cache`]), shared by every run of the same bytes and kept.
pub enum Unpacked {
    Temporary {
        dir: tempfile::TempDir,
        registration: emergency::Registration,
    },
    Cached(PathBuf),
}

impl Unpacked {
    pub fn path(&self) -> &Path {
        match self {
            Unpacked::Temporary { dir, .. } => dir.path(),
            Unpacked::Cached(path) => path,
        }
    }
}

impl Drop for Unpacked {
    fn drop(&mut self) {
        if let Unpacked::Temporary { registration, .. } = self {
            emergency::forget_folder(registration);
        }
    }
}

/// Why unpacking failed, as plain reasons (the caller names the FMU): the archive's fault
/// (a zip bomb, an escaping entry, a corrupt stream), or the disk's (full, read-only, a
/// size limit), which says nothing about the FMU.
#[derive(Debug, PartialEq, Eq)]
pub enum UnpackError {
    Archive(String),
    Disk(String),
}

impl From<String> for UnpackError {
    fn from(reason: String) -> UnpackError {
        UnpackError::Archive(reason)
    }
}

/// An I/O error of writing `what`: the disk's kind of failure, or else the archive's (a
/// stream that does not inflate).
fn write_error(what: String, error: std::io::Error) -> UnpackError {
    use std::io::ErrorKind::*;
    match error.kind() {
        StorageFull | FileTooLarge | ReadOnlyFilesystem | QuotaExceeded | PermissionDenied => {
            UnpackError::Disk(format!("cannot write {what} ({error})"))
        }
        _ => UnpackError::Archive(format!("cannot unpack {what} ({error})")),
    }
}

/// Unpacks every entry of an archive already opened into a private temporary folder.
pub fn unpack<R: Read + std::io::Seek>(
    archive: &mut zip::ZipArchive<R>,
    limits: Limits,
) -> Result<Unpacked, UnpackError> {
    let dir = tempfile::Builder::new()
        .prefix("cosim-fmu-")
        .tempdir()
        .map_err(|e| UnpackError::Disk(format!("cannot create a temporary folder ({e})")))?;
    let registration = emergency::remember_folder(dir.path());
    let unpacked = Unpacked::Temporary { dir, registration };
    unpack_into(archive, limits, unpacked.path())?;
    Ok(unpacked)
}

/// Unpacks every entry into `folder`, which exists and is empty.
pub(crate) fn unpack_into<R: Read + std::io::Seek>(
    archive: &mut zip::ZipArchive<R>,
    limits: Limits,
    folder: &Path,
) -> Result<(), UnpackError> {
    let mut total = 0u64;
    for index in 0..archive.len() {
        let mut entry = archive
            .by_index(index)
            .map_err(|e| format!("cannot read entry {index} ({e})"))?;
        let name = entry.name().to_string();
        if entry.is_symlink() {
            return Err(format!("entry '{name}' is a symbolic link (refused)").into());
        }
        // The zip crate would take `/x` for `x`: an absolute entry is refused, not moved.
        let relative = entry
            .enclosed_name()
            .filter(|_| !name.starts_with('/'))
            .ok_or_else(|| format!("entry '{name}' would be written outside the FMU's folder"))?;
        let target = folder.join(relative);
        if entry.is_dir() {
            create_dir(&target)?;
            continue;
        }
        let allowed = limits.entry.min(limits.total - total);
        check_size(&name, entry.size(), allowed, limits, total)?;
        let written = copy_capped(&mut entry, &target, allowed).map_err(|e| write_error(format!("'{name}'"), e))?;
        check_size(&name, written, allowed, limits, total)?;
        total += written;
    }
    Ok(())
}

fn create_dir(path: &PathBuf) -> Result<(), UnpackError> {
    std::fs::create_dir_all(path).map_err(|e| UnpackError::Disk(format!("cannot create {} ({e})", path.display())))
}

/// Refuses an entry whose size (declared, or found while copying) exceeds what is left.
fn check_size(name: &str, size: u64, allowed: u64, limits: Limits, total: u64) -> Result<(), String> {
    if size <= allowed {
        return Ok(());
    }
    if size > limits.entry {
        Err(format!(
            "entry '{name}' unpacks to more than {} bytes (the limit per entry, --max-entry-mib)",
            limits.entry
        ))
    } else {
        Err(format!(
            "entry '{name}' would bring the unpacked FMU past {} bytes ({total} so far; the limit, --max-unpacked-mib)",
            limits.total
        ))
    }
}

/// Copies at most `allowed + 1` bytes (so an entry that lies about its size is caught)
/// and returns how many were written.
fn copy_capped(entry: &mut impl Read, target: &Path, allowed: u64) -> std::io::Result<u64> {
    if let Some(parent) = target.parent() {
        std::fs::create_dir_all(parent)?;
    }
    let mut file = std::fs::File::create(target)?;
    let written = std::io::copy(&mut entry.take(allowed.saturating_add(1)), &mut file)?;
    file.flush()?;
    Ok(written)
}
