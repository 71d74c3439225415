//! The content-hash cache of unpacked FMUs: an FMU run again (a script's loop, a study)
//! is not unzipped again. Inflating the two robot FMUs is most of `cosim run`'s start-up
//! (docs/performance.md).
//!
//! - Where: `$COSIM_FMU_CACHE` if it is a path, else `$XDG_CACHE_HOME/cosim/fmu`, else
//!   `~/.cache/cosim/fmu`. `COSIM_FMU_CACHE=off` turns the cache off (every FMU is then
//!   unpacked into a private temporary folder, removed at the end, as before).
//! - Per user: the folder is created with mode 0700, and a folder that is not the user's
//!   own or that others may write to is not used (the FMU is unpacked privately instead).
//! - Key: the SHA-256 of the FMU file's bytes; the entry is `<cache>/<sha256>/`, the
//!   FMU's unpacked tree. A new entry is unpacked (with the same bounds and checks as
//!   ever, [`crate::unpack`]) into a staging folder next to it and renamed into place,
//!   so no process ever sees half an entry; of two processes unpacking the same FMU at
//!   once, one rename wins and the other uses its entry.
//! - Checked at every use: each file of the archive must be in the entry as a regular
//!   file with the archive's size and CRC-32 (a fraction of a millisecond; far less than
//!   inflating). An entry that differs (an FMU that wrote into its own folder, a damaged
//!   disk) is replaced by a fresh one.
//! - Never pruned: an entry is the size of the unpacked FMU; delete the folder at will.

use crate::unpack::{Limits, UnpackError, Unpacked, unpack_into};
use sha2::{Digest, Sha256};
use std::io::{Read, Seek};
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};

/// A usable cache folder.
pub struct Cache {
    root: PathBuf,
}

/// The cache folder the environment asks for: `None` when it is turned off or no home
/// is known.
fn configured_root(
    setting: Option<std::ffi::OsString>,
    xdg_cache_home: Option<std::ffi::OsString>,
    home: Option<std::ffi::OsString>,
) -> Option<PathBuf> {
    match setting {
        Some(value) if value == "off" => None,
        Some(value) if !value.is_empty() => Some(PathBuf::from(value)),
        _ => xdg_cache_home
            .filter(|x| !x.is_empty())
            .map(|x| PathBuf::from(x).join("cosim/fmu"))
            .or_else(|| {
                home.filter(|h| !h.is_empty())
                    .map(|h| PathBuf::from(h).join(".cache/cosim/fmu"))
            }),
    }
}

impl Cache {
    /// The cache of this process's environment, if it is on and usable.
    pub fn from_env() -> Option<Cache> {
        let root = configured_root(
            std::env::var_os("COSIM_FMU_CACHE"),
            std::env::var_os("XDG_CACHE_HOME"),
            std::env::var_os("HOME"),
        )?;
        Cache::at(&root)
    }

    /// The cache at `root`, created (mode 0700) if missing; `None` when it cannot be
    /// created or is not private to this user.
    pub fn at(root: &Path) -> Option<Cache> {
        if !root.exists() {
            std::fs::create_dir_all(root).ok()?;
            std::fs::set_permissions(root, std::fs::Permissions::from_mode(0o700)).ok()?;
        }
        let metadata = std::fs::symlink_metadata(root).ok()?;
        // SAFETY: geteuid has no preconditions and cannot fail.
        let user = unsafe { libc::geteuid() };
        let private = metadata.is_dir() && metadata.uid() == user && metadata.mode() & 0o022 == 0;
        private.then(|| Cache {
            root: root.to_path_buf(),
        })
    }

    /// The folder of the FMU whose file is `bytes` (and whose archive is `archive`):
    /// the checked entry, or a new one; `None` when the cache cannot take it (the caller
    /// unpacks privately). Errors are the archive's (a zip bomb, an escaping entry).
    pub fn unpack<R: Read + Seek>(
        &self,
        bytes: &[u8],
        archive: &mut zip::ZipArchive<R>,
        limits: Limits,
    ) -> Result<Option<PathBuf>, UnpackError> {
        let entry = self.root.join(hex(&Sha256::digest(bytes)));
        if matches(archive, &entry) {
            return Ok(Some(entry));
        }
        let Ok(staging) = tempfile::Builder::new().prefix(".staging-").tempdir_in(&self.root) else {
            return Ok(None);
        };
        match unpack_into(archive, limits, staging.path()) {
            // A full or read-only cache disk: the caller unpacks into a temporary folder.
            Err(UnpackError::Disk(_)) => return Ok(None),
            unpacked => unpacked?,
        }
        let staged = staging.keep();
        let placed = std::fs::rename(&staged, &entry).is_ok()
            // Another process put an entry there first, or the one there differs.
            || matches(archive, &entry)
            || self.replace(&entry, &staged);
        let _ = std::fs::remove_dir_all(&staged);
        Ok(placed.then_some(entry))
    }

    /// Puts `staged` in the place of the `entry` that differs from its archive.
    fn replace(&self, entry: &Path, staged: &Path) -> bool {
        let Ok(trash) = tempfile::Builder::new().prefix(".trash-").tempdir_in(&self.root) else {
            return false;
        };
        let old = trash.path().join("entry");
        std::fs::rename(entry, &old).is_ok() && std::fs::rename(staged, entry).is_ok()
    }
}

/// The FMU's folder: its cache entry when the cache is on and can take it, else a
/// private temporary folder.
pub fn unpack_fmu<R: Read + Seek>(
    bytes: &[u8],
    archive: &mut zip::ZipArchive<R>,
    limits: Limits,
) -> Result<Unpacked, UnpackError> {
    if let Some(cache) = Cache::from_env()
        && let Some(entry) = cache.unpack(bytes, archive, limits)?
    {
        return Ok(Unpacked::Cached(entry));
    }
    crate::unpack::unpack(archive, limits)
}

/// Whether `folder` holds every file of the archive, each a regular file with the
/// archive's size and CRC-32.
fn matches<R: Read + Seek>(archive: &mut zip::ZipArchive<R>, folder: &Path) -> bool {
    if !std::fs::symlink_metadata(folder).is_ok_and(|m| m.is_dir()) {
        return false;
    }
    (0..archive.len()).all(|index| {
        let Ok(file) = archive.by_index_raw(index) else {
            return false;
        };
        let Some(relative) = file.enclosed_name() else {
            return false;
        };
        file.is_dir()
            || (real_folders(folder, &relative) && same_file(&folder.join(relative), file.size(), file.crc32()))
    })
}

/// Whether every folder on the way from `folder` to `relative` is a folder of the entry,
/// not a symbolic link to one elsewhere (whose files could change under the entry).
fn real_folders(folder: &Path, relative: &Path) -> bool {
    let mut path = folder.to_path_buf();
    let parents = relative
        .parent()
        .map(|p| p.components().collect::<Vec<_>>())
        .unwrap_or_default();
    parents.into_iter().all(|component| {
        path.push(component);
        std::fs::symlink_metadata(&path).is_ok_and(|m| m.is_dir())
    })
}

/// Size and CRC-32 of a regular file, read in chunks (no buffer the size of a binary).
fn same_file(path: &Path, size: u64, crc32: u32) -> bool {
    let regular = std::fs::symlink_metadata(path).is_ok_and(|m| m.is_file() && m.len() == size);
    let Some(mut file) = regular.then(|| std::fs::File::open(path).ok()).flatten() else {
        return false;
    };
    let (mut hasher, mut chunk) = (crc32fast::Hasher::new(), [0u8; 1 << 16]);
    loop {
        match file.read(&mut chunk) {
            Ok(0) => return hasher.finalize() == crc32,
            Ok(n) => hasher.update(&chunk[..n]),
            Err(_) => return false,
        }
    }
}

fn hex(digest: &[u8]) -> String {
    digest.iter().map(|byte| format!("{byte:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn os(text: &str) -> Option<std::ffi::OsString> {
        Some(text.into())
    }

    #[test]
    fn the_environment_chooses_the_folder_or_turns_the_cache_off() {
        assert_eq!(configured_root(os("off"), os("/x"), os("/h")), None);
        assert_eq!(configured_root(os("/c"), os("/x"), os("/h")), Some("/c".into()));
        assert_eq!(configured_root(None, os("/x"), os("/h")), Some("/x/cosim/fmu".into()));
        assert_eq!(
            configured_root(os(""), os(""), os("/h")),
            Some("/h/.cache/cosim/fmu".into())
        );
        assert_eq!(configured_root(None, None, None), None);
    }

    /// A cache in a fresh folder and an FMU-like archive of two files, as bytes.
    fn cache_and_archive(entries: &[(&str, &[u8])]) -> (tempfile::TempDir, Cache, Vec<u8>) {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::at(&dir.path().join("cache")).unwrap();
        let path = dir.path().join("x.fmu");
        system_description::test_models::write_zip(&path, entries);
        let bytes = std::fs::read(path).unwrap();
        (dir, cache, bytes)
    }

    fn unpack(cache: &Cache, bytes: &[u8]) -> Result<Option<PathBuf>, UnpackError> {
        let mut archive = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
        cache.unpack(bytes, &mut archive, Limits::default())
    }

    const FILES: [(&str, &[u8]); 2] = [("modelDescription.xml", b"<x/>"), ("binaries/linux64/x.so", b"binary")];

    #[test]
    fn an_entry_is_made_once_and_found_again() {
        let (_dir, cache, bytes) = cache_and_archive(&FILES);
        let entry = unpack(&cache, &bytes).unwrap().unwrap();
        assert_eq!(entry, cache.root.join(hex(&Sha256::digest(&bytes))));
        assert_eq!(std::fs::read(entry.join("binaries/linux64/x.so")).unwrap(), b"binary");
        let made = std::fs::metadata(&entry).unwrap().modified().unwrap();
        assert_eq!(unpack(&cache, &bytes).unwrap(), Some(entry.clone()));
        assert_eq!(
            std::fs::metadata(&entry).unwrap().modified().unwrap(),
            made,
            "not made again"
        );
        let names: Vec<_> = std::fs::read_dir(&cache.root)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "no staging folder left: {names:?}");
    }

    #[test]
    fn an_entry_that_differs_from_its_archive_is_replaced() {
        let (_dir, cache, bytes) = cache_and_archive(&FILES);
        let entry = unpack(&cache, &bytes).unwrap().unwrap();
        let binary = entry.join("binaries/linux64/x.so");
        for tampered in [&b"binarY"[..], b"longer binary"] {
            std::fs::write(&binary, tampered).unwrap();
            assert_eq!(unpack(&cache, &bytes).unwrap(), Some(entry.clone()));
            assert_eq!(std::fs::read(&binary).unwrap(), b"binary");
        }
        std::fs::remove_file(entry.join("modelDescription.xml")).unwrap();
        assert_eq!(unpack(&cache, &bytes).unwrap(), Some(entry.clone()));
        assert!(entry.join("modelDescription.xml").is_file());
        assert_eq!(std::fs::read_dir(&cache.root).unwrap().count(), 1, "no trash left");
    }

    #[test]
    fn an_entry_with_a_symlinked_folder_is_replaced() {
        let (dir, cache, bytes) = cache_and_archive(&FILES);
        let entry = unpack(&cache, &bytes).unwrap().unwrap();
        let elsewhere = dir.path().join("elsewhere");
        std::fs::rename(entry.join("binaries"), &elsewhere).unwrap();
        std::os::unix::fs::symlink(&elsewhere, entry.join("binaries")).unwrap();
        assert_eq!(unpack(&cache, &bytes).unwrap(), Some(entry.clone()));
        let binaries = std::fs::symlink_metadata(entry.join("binaries")).unwrap();
        assert!(binaries.is_dir(), "a real folder again, not the link");
    }

    #[test]
    fn the_archive_is_checked_as_without_the_cache() {
        let (_dir, cache, bytes) = cache_and_archive(&[("../escape.so", b"x")]);
        assert_eq!(
            unpack(&cache, &bytes).unwrap_err(),
            UnpackError::Archive("entry '../escape.so' would be written outside the FMU's folder".into())
        );
        let names: Vec<_> = std::fs::read_dir(&cache.root).unwrap().collect();
        assert!(names.is_empty(), "nothing kept: {names:?}");
    }

    #[test]
    fn a_folder_others_may_write_to_is_not_used() {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path().join("cache");
        assert!(Cache::at(&root).is_some(), "created private");
        assert_eq!(std::fs::metadata(&root).unwrap().mode() & 0o777, 0o700);
        std::fs::set_permissions(&root, std::fs::Permissions::from_mode(0o777)).unwrap();
        assert!(Cache::at(&root).is_none());
    }
}
