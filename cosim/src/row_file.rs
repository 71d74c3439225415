//! A CSV file that only ever holds complete rows: the run's CSV ([`crate::CsvRecorder`])
//! and the sweep's ([`crate::sweep::output::SweepCsv`]) are both written through it.
//!
//! Rows go to a buffer of fixed capacity and reach the file every [`FLUSH_ROWS`] rows, at
//! least every 100 ms under the CLI (its monitor thread asks, [`crate::emergency::flush_due`]),
//! when the buffer is full, and at the end. The buffer is published to the emergency paths,
//! which write it when an FMU crashes, exits or hangs. A write that fails (a full disk, a
//! file-size limit) cuts the file back to its last complete row, and the error says how
//! many rows it keeps.

use crate::error::{Result, file_error};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Rows at most between two writes: a killed process loses fewer than these.
pub const FLUSH_ROWS: u64 = 100;
/// Room kept in the buffer for one more row; past it the rows go to disk first.
const ROW_ROOM: usize = 16 * 1024;
/// 128 KiB: as fast as 64 KiB in the measurements, fewer writes; 256 KiB and 1 MiB were
/// slower (new pages to fault in, a buffer beyond the cache; docs/performance.md).
const BUFFER: usize = 128 * 1024;

pub struct RowFile {
    path: PathBuf,
    file: std::fs::File,
    /// Complete rows not yet on disk (never reallocated: the emergency paths read it).
    pending: Vec<u8>,
    /// Bytes, and rows, of complete rows on disk.
    on_disk: u64,
    rows_on_disk: u64,
    /// Set by a failed write: nothing more is written.
    broken: bool,
    rows: u64,
}

impl RowFile {
    pub fn create(path: &Path) -> Result<RowFile> {
        let file = std::fs::File::create(path).map_err(|e| file_error(path, format!("cannot create: {e}")))?;
        Ok(RowFile {
            path: path.into(),
            file,
            pending: Vec::with_capacity(BUFFER),
            on_disk: 0,
            rows_on_disk: 0,
            broken: false,
            rows: 0,
        })
    }

    /// Writes the header line at once.
    pub fn header(&mut self, line: &[u8]) -> Result<()> {
        self.pending.extend_from_slice(line);
        self.write_pending()
    }

    /// Adds one row that `write` writes whole (its line end included).
    #[inline]
    pub fn row(&mut self, write: impl FnOnce(&mut Vec<u8>) -> std::io::Result<()>) -> Result<()> {
        if self.pending.len() > BUFFER - ROW_ROOM {
            self.write_pending()?;
        }
        write(&mut self.pending).map_err(|e| file_error(&self.path, e.to_string()))?;
        self.rows += 1;
        self.publish();
        if self.rows.is_multiple_of(FLUSH_ROWS) || crate::emergency::flush_due() {
            self.write_pending()?;
        }
        Ok(())
    }

    /// Writes what is pending.
    pub fn finish(&mut self) -> Result<()> {
        self.write_pending()
    }

    /// Complete rows in the file.
    pub fn rows_on_disk(&self) -> u64 {
        self.rows_on_disk
    }

    fn fd(&self) -> i32 {
        std::os::fd::AsRawFd::as_raw_fd(&self.file)
    }

    /// Tells the emergency paths where the rows not yet on disk are.
    #[inline]
    fn publish(&self) {
        crate::emergency::publish_rows(self.fd(), self.pending.as_ptr(), self.pending.len(), self.on_disk);
    }

    /// Writes the pending rows; on failure cuts the file back to its complete rows.
    fn write_pending(&mut self) -> Result<()> {
        if self.broken || self.pending.is_empty() {
            return Ok(());
        }
        if let Err(error) = self.file.write_all(&self.pending) {
            self.broken = true;
            let _ = self.file.set_len(self.on_disk);
            crate::emergency::withdraw_rows(self.fd());
            return Err(file_error(
                &self.path,
                format!(
                    "cannot write ({error}); the file keeps the {} complete rows written before",
                    self.rows_on_disk
                ),
            ));
        }
        self.on_disk += self.pending.len() as u64;
        self.rows_on_disk = self.rows;
        self.pending.clear();
        self.publish();
        Ok(())
    }
}

impl Drop for RowFile {
    fn drop(&mut self) {
        crate::emergency::withdraw_rows(self.fd());
    }
}
