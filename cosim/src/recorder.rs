//! Observers: what happens to recorded rows (CSV file, memory, progress bar).

use crate::error::{Result, file_error};
use crate::system::{Column, PortSet};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The current values; a [`Column`]'s port says where to look.
#[derive(Clone, Copy)]
pub struct Row<'a> {
    outputs: &'a PortSet,
}

impl<'a> Row<'a> {
    pub(crate) fn new(outputs: &'a PortSet) -> Row<'a> {
        Row { outputs }
    }

    #[inline]
    pub fn value(&self, column: &Column) -> f64 {
        self.outputs.value(column.port)
    }

    /// The value as CSV text: reals read back bit for bit, Integer and Boolean as integers.
    pub fn write_text(&self, column: &Column, out: &mut impl Write) -> std::io::Result<()> {
        self.outputs.write_text(column.port, out)
    }
}

pub trait Observer {
    fn start(&mut self, _columns: &[Column]) -> Result<()> {
        Ok(())
    }
    fn record(&mut self, time: f64, columns: &[Column], row: Row<'_>) -> Result<()>;
    /// Asked after each recorded row: `true` ends the run there, as if at its stop time
    /// (a sweep's stop condition, such as a fallen robot).
    fn stop_requested(&self) -> bool {
        false
    }
    /// Called every 1024 base steps.
    fn progress(&mut self, _tick: u64, _steps: u64) {}
    fn finish(&mut self) -> Result<()> {
        Ok(())
    }
}

/// Room kept in the row buffer for one more row; past it the rows go to disk first.
const ROW_ROOM: usize = 16 * 1024;
/// 128 KiB: as fast as 64 KiB in the measurements, fewer writes; 256 KiB and 1 MiB were
/// slower (new pages to fault in, a buffer beyond the cache; docs/performance.md).
const BUFFER: usize = 128 * 1024;

/// Writes rows as they come: the header at once, the rows when the buffer is full or every
/// `flush_every` rows (4096: the buffer is usually full first), every
/// 100 ms under the CLI (its monitor thread asks), and at the end. The rows not yet on
/// disk sit in a buffer of fixed capacity that the emergency paths write out when an FMU
/// crashes, exits or hangs ([`crate::emergency`]), so a failed run keeps every row computed
/// before. A write that fails (a full disk, a file-size limit) cuts the file back to its
/// last complete row and ends the run with an error naming the file.
pub struct CsvRecorder {
    path: PathBuf,
    file: std::fs::File,
    /// Complete rows not yet on disk.
    pending: Vec<u8>,
    /// Bytes, and rows, of complete rows on disk.
    on_disk: u64,
    rows_on_disk: u64,
    /// Set by a failed write: nothing more is written.
    broken: bool,
    /// Header names: `instance.variable`, or the plain variable (fmpy style) when set.
    plain_names: bool,
    rows: u64,
    pub flush_every: u64,
}

impl CsvRecorder {
    pub fn create(path: &Path, plain_names: bool) -> Result<CsvRecorder> {
        let file = std::fs::File::create(path).map_err(|e| file_error(path, format!("cannot create: {e}")))?;
        Ok(CsvRecorder {
            path: path.into(),
            file,
            pending: Vec::with_capacity(BUFFER),
            on_disk: 0,
            rows_on_disk: 0,
            broken: false,
            plain_names,
            rows: 0,
            flush_every: 4096,
        })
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

impl Drop for CsvRecorder {
    fn drop(&mut self) {
        crate::emergency::withdraw_rows(self.fd());
    }
}

impl Observer for CsvRecorder {
    fn start(&mut self, columns: &[Column]) -> Result<()> {
        self.pending
            .extend_from_slice(header(columns, self.plain_names).as_bytes());
        self.write_pending()
    }

    fn record(&mut self, time: f64, columns: &[Column], row: Row<'_>) -> Result<()> {
        if self.pending.len() > BUFFER - ROW_ROOM {
            self.write_pending()?;
        }
        let out = &mut self.pending;
        let mut write = || -> std::io::Result<()> {
            crate::csv::write_real(out, time)?;
            for column in columns {
                out.write_all(b",")?;
                row.write_text(column, out)?;
            }
            out.write_all(b"\n")
        };
        write().map_err(|e| file_error(&self.path, e.to_string()))?;
        self.rows += 1;
        self.publish();
        if self.rows.is_multiple_of(self.flush_every) || crate::emergency::flush_due() {
            self.write_pending()?;
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<()> {
        self.write_pending()
    }
}

/// The CSV header line: `time`, then `instance.variable`, or the plain variable (fmpy
/// style) when `plain_names` is set.
fn header(columns: &[Column], plain_names: bool) -> String {
    let mut header = String::from("time");
    for column in columns {
        let name = if plain_names {
            column.name.split_once('.').map_or(&*column.name, |p| p.1)
        } else {
            &column.name
        };
        header.push(',');
        header.push_str(&crate::csv::header_field(name));
    }
    header.push('\n');
    header
}

/// Every recorded value kept in memory, column by column, and written on demand as the
/// same CSV bytes as [`CsvRecorder`] writes (the Python package's results).
#[derive(Clone, Debug, Default)]
pub struct Recording {
    pub columns: Vec<Column>,
    pub time: Vec<f64>,
    /// One series per column, in column order.
    pub values: Vec<Vec<f64>>,
    /// Rows to make room for at the start.
    capacity: usize,
}

impl Recording {
    /// A recording that expects `rows` rows (it grows past them if need be).
    pub fn with_capacity(rows: usize) -> Recording {
        Recording {
            capacity: rows,
            ..Recording::default()
        }
    }

    /// The series of a column, by `instance.variable`.
    pub fn series(&self, name: &str) -> Option<&[f64]> {
        let position = self.columns.iter().position(|c| c.name == name)?;
        Some(&self.values[position])
    }

    /// Keeps the first `rows` rows.
    pub fn truncate(&mut self, rows: usize) {
        self.time.truncate(rows);
        for series in &mut self.values {
            series.truncate(rows);
        }
    }

    /// The rows as `cosim run` writes them.
    pub fn write_csv(&self, out: &mut impl Write, plain_names: bool) -> std::io::Result<()> {
        out.write_all(header(&self.columns, plain_names).as_bytes())?;
        for (row, &time) in self.time.iter().enumerate() {
            crate::csv::write_real(out, time)?;
            for (column, series) in self.columns.iter().zip(&self.values) {
                out.write_all(b",")?;
                column.port.write_number(series[row], out)?;
            }
            out.write_all(b"\n")?;
        }
        Ok(())
    }
}

impl Observer for Recording {
    fn start(&mut self, columns: &[Column]) -> Result<()> {
        self.columns = columns.to_vec();
        self.time = Vec::with_capacity(self.capacity);
        self.values = vec![Vec::with_capacity(self.capacity); columns.len()];
        Ok(())
    }

    fn record(&mut self, time: f64, columns: &[Column], row: Row<'_>) -> Result<()> {
        self.time.push(time);
        for (series, column) in self.values.iter_mut().zip(columns) {
            series.push(row.value(column));
        }
        Ok(())
    }
}

/// An indicatif bar, shown once a run has taken a second, never when stderr is not a terminal.
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    started: std::time::Instant,
    enabled: bool,
}

impl Progress {
    pub fn new() -> Progress {
        use std::io::IsTerminal;
        Progress {
            bar: None,
            started: std::time::Instant::now(),
            enabled: std::io::stderr().is_terminal(),
        }
    }
}

impl Default for Progress {
    fn default() -> Self {
        Progress::new()
    }
}

impl Observer for Progress {
    fn record(&mut self, _: f64, _: &[Column], _: Row<'_>) -> Result<()> {
        Ok(())
    }
    fn progress(&mut self, tick: u64, steps: u64) {
        if !self.enabled {
            return;
        }
        if self.bar.is_none() && self.started.elapsed().as_secs_f64() > 1.0 {
            let bar = indicatif::ProgressBar::new(steps);
            if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:40} {percent:>3}% {elapsed} left {eta}") {
                bar.set_style(style);
            }
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            bar.set_position(tick);
        }
    }
    fn finish(&mut self) -> Result<()> {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
        Ok(())
    }
}
