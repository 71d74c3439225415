//! Observers: what happens to recorded rows (CSV file, memory, progress bar).

use crate::error::{Error, Result};
use crate::system::Column;
use fmi2_model_description::VarType;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The current values, by flat array; a [`Column`]'s slot says where to look.
pub struct Row<'a> {
    pub real: &'a [f64],
    pub int: &'a [i32],
    pub boolean: &'a [i32],
}

impl Row<'_> {
    #[inline]
    pub fn value(&self, column: &Column) -> f64 {
        match column.slot.wire {
            VarType::Real => self.real[column.slot.index],
            VarType::Integer => f64::from(self.int[column.slot.index]),
            _ => f64::from(self.boolean[column.slot.index]),
        }
    }
}

pub trait Observer {
    fn start(&mut self, _columns: &[Column]) -> Result<()> {
        Ok(())
    }
    fn record(&mut self, time: f64, columns: &[Column], row: Row<'_>) -> Result<()>;
    /// Called every 1024 base steps.
    fn progress(&mut self, _tick: u64, _steps: u64) {}
    fn finish(&mut self) -> Result<()> {
        Ok(())
    }
}

/// Writes rows as they come (flushed every `flush_every` rows and at the end), so a
/// failed or interrupted run keeps every row computed before.
pub struct CsvRecorder {
    path: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
    /// Header names: `instance.variable`, or the plain variable (fmpy style) when set.
    plain_names: bool,
    rows: u64,
    pub flush_every: u64,
}

impl CsvRecorder {
    pub fn create(path: &Path, plain_names: bool) -> Result<CsvRecorder> {
        let file = std::fs::File::create(path).map_err(|e| Error::File {
            file: path.display().to_string(),
            message: format!("cannot create: {e}"),
        })?;
        Ok(CsvRecorder {
            path: path.into(),
            out: std::io::BufWriter::new(file),
            plain_names,
            rows: 0,
            flush_every: 100,
        })
    }

    fn io(&self, e: std::io::Error) -> Error {
        Error::File {
            file: self.path.display().to_string(),
            message: e.to_string(),
        }
    }
}

impl Observer for CsvRecorder {
    fn start(&mut self, columns: &[Column]) -> Result<()> {
        let mut header = String::from("time");
        for column in columns {
            let name = if self.plain_names {
                column.name.split_once('.').map_or(&*column.name, |p| p.1)
            } else {
                &column.name
            };
            header.push(',');
            header.push_str(&crate::csv::header_field(name));
        }
        writeln!(self.out, "{header}").map_err(|e| self.io(e))
    }

    fn record(&mut self, time: f64, columns: &[Column], row: Row<'_>) -> Result<()> {
        let mut write = || -> std::io::Result<()> {
            crate::csv::write_real(&mut self.out, time)?;
            for column in columns {
                match column.slot.wire {
                    VarType::Real => {
                        self.out.write_all(b",")?;
                        crate::csv::write_real(&mut self.out, row.real[column.slot.index])?;
                    }
                    VarType::Integer => write!(self.out, ",{}", row.int[column.slot.index])?,
                    _ => write!(self.out, ",{}", row.boolean[column.slot.index])?,
                }
            }
            self.out.write_all(b"\n")?;
            self.rows += 1;
            if self.rows.is_multiple_of(self.flush_every) {
                self.out.flush()?;
            }
            Ok(())
        };
        write().map_err(|e| self.io(e))
    }

    fn finish(&mut self) -> Result<()> {
        self.out.flush().map_err(|e| self.io(e))
    }
}

/// Keeps every row in memory (tests, sweeps).
#[derive(Default)]
pub struct MemoryRecorder {
    pub names: Vec<String>,
    pub time: Vec<f64>,
    pub rows: Vec<Vec<f64>>,
}

impl MemoryRecorder {
    /// The series of one column, by `instance.variable`.
    pub fn series(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.names.iter().position(|n| n == name)?;
        Some(self.rows.iter().map(|r| r[c]).collect())
    }
}

impl Observer for MemoryRecorder {
    fn start(&mut self, columns: &[Column]) -> Result<()> {
        self.names = columns.iter().map(|c| c.name.clone()).collect();
        Ok(())
    }
    fn record(&mut self, time: f64, columns: &[Column], row: Row<'_>) -> Result<()> {
        self.time.push(time);
        self.rows.push(columns.iter().map(|c| row.value(c)).collect());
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
