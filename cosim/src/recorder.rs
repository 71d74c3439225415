//! Observers: what happens to recorded rows (CSV file, memory, progress bar).

use crate::error::Result;
use crate::row_file::RowFile;
use crate::system::{Column, PortSet};
use std::io::Write;
use std::path::Path;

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

/// Writes rows as they come: the header at once, the rows every [`FLUSH_ROWS`] rows, every
/// 100 ms under the CLI (its monitor thread asks), when the buffer is full, and at the end
/// ([`RowFile`]). The rows not yet on disk are published to the emergency paths, which
/// write them when an FMU crashes, exits or hangs ([`crate::emergency`]), so a failed run
/// keeps every row computed before. A write that fails (a full disk, a file-size limit)
/// cuts the file back to its last complete row and ends the run with an error naming the
/// file.
pub struct CsvRecorder {
    file: RowFile,
    /// Header names: `instance.variable`, or the plain variable (fmpy style) when set.
    plain_names: bool,
}

impl CsvRecorder {
    pub fn create(path: &Path, plain_names: bool) -> Result<CsvRecorder> {
        Ok(CsvRecorder {
            file: RowFile::create(path)?,
            plain_names,
        })
    }
}

impl Observer for CsvRecorder {
    fn start(&mut self, columns: &[Column]) -> Result<()> {
        self.file.header(header(columns, self.plain_names).as_bytes())
    }

    fn record(&mut self, time: f64, columns: &[Column], row: Row<'_>) -> Result<()> {
        self.file.row(|out| {
            crate::csv::write_real(out, time)?;
            for column in columns {
                out.write_all(b",")?;
                row.write_text(column, out)?;
            }
            out.write_all(b"\n")
        })
    }

    fn finish(&mut self) -> Result<()> {
        self.file.finish()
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
