//! The output of a sweep: one CSV row per run (`run`, every varied value, every metric,
//! `stopped_at` with a stop condition, `error`), numbers that read back bit for bit, an
//! empty field where a value is missing; and the summary printed at the end.

use super::Outcome;
use super::study::{Goal, Study};
use crate::error::{Result, file_error, system};
use crate::row_file::RowFile;
use std::io::Write;
use std::path::Path;

/// The columns of a study's output, in order.
pub fn header(study: &Study) -> Vec<String> {
    let mut names = vec!["run".to_string()];
    names.extend(study.varied.iter().map(|v| v.name.clone()));
    names.extend(study.metrics.iter().map(|m| m.name.clone()));
    if study.stop_when.is_some() {
        names.push("stopped_at".into());
    }
    names.push("error".into());
    names
}

/// Writes the rows as they come (the pool hands them over in run order) through a
/// [`RowFile`]: every 100 rows or 100 ms, only complete rows, cut back to the last complete
/// row when a write fails.
pub struct SweepCsv {
    file: RowFile,
    stop_column: bool,
}

impl SweepCsv {
    pub fn create(path: &Path, study: &Study) -> Result<SweepCsv> {
        let mut csv = SweepCsv {
            file: RowFile::create(path)?,
            stop_column: study.stop_when.is_some(),
        };
        let names: Vec<String> = header(study).iter().map(|n| crate::csv::header_field(n)).collect();
        csv.file.header(format!("{}\n", names.join(",")).as_bytes())?;
        Ok(csv)
    }

    /// Adds the row of a run; a failed write names the run.
    pub fn write(&mut self, outcome: &Outcome) -> Result<()> {
        let stop_column = self.stop_column;
        self.file
            .row(|out| write_row(out, outcome, stop_column))
            .map_err(|e| system(format!("{e} (at the row of run {})", outcome.run)))
    }

    pub fn finish(&mut self) -> Result<()> {
        self.file.finish()
    }

    /// Complete rows in the file.
    pub fn rows_on_disk(&self) -> u64 {
        self.file.rows_on_disk()
    }
}

fn write_row(out: &mut Vec<u8>, outcome: &Outcome, stop_column: bool) -> std::io::Result<()> {
    write!(out, "{}", outcome.run)?;
    for value in &outcome.values {
        out.write_all(b",")?;
        crate::csv::write_real(out, *value)?;
    }
    let stopped = stop_column.then_some(outcome.stopped_at);
    for value in outcome.metrics.iter().chain(stopped.as_ref()) {
        out.write_all(b",")?;
        if let Some(value) = value {
            crate::csv::write_real(out, *value)?;
        }
    }
    out.write_all(b",")?;
    if let Some(error) = &outcome.error {
        write!(out, "\"{}\"", one_line(error).replace('"', "\"\""))?;
    }
    out.write_all(b"\n")
}

/// An error as the `error` column holds it: on one line.
pub fn one_line(error: &str) -> String {
    error.replace(['\n', '\r'], " ")
}

/// A sweep CSV read back: every column as numbers, NaN where a field is empty or text.
pub struct SweepTable {
    pub names: Vec<String>,
    pub columns: Vec<Vec<f64>>,
}

impl SweepTable {
    pub fn read(path: &Path) -> Result<SweepTable> {
        let text = system_description::error::read_text(path)?;
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let names = crate::csv::fields(lines.next().unwrap_or_default());
        if names.first().map(String::as_str) != Some("run") {
            return Err(file_error(path, "not a sweep output: the first column must be \"run\""));
        }
        let mut columns = vec![Vec::new(); names.len()];
        for (number, line) in lines.enumerate() {
            let fields = crate::csv::fields(line);
            if fields.len() != names.len() {
                return Err(file_error(
                    path,
                    format!(
                        "row {}: {} fields, the header has {}",
                        number + 1,
                        fields.len(),
                        names.len()
                    ),
                ));
            }
            for (column, field) in columns.iter_mut().zip(&fields) {
                column.push(field.parse().unwrap_or(f64::NAN));
            }
        }
        Ok(SweepTable { names, columns })
    }

    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let position = self.names.iter().position(|n| n == name)?;
        Some(&self.columns[position])
    }

    /// The named column, or an error naming the file and the columns there are.
    pub fn require(&self, name: &str, file: &Path) -> Result<&[f64]> {
        self.column(name)
            .ok_or_else(|| file_error(file, format!("no column '{name}' (columns: {})", self.names.join(", "))))
    }
}

/// What the terminal shows at the end: counts, each metric's spread, the best run.
pub struct Summary {
    runs: usize,
    stopped: usize,
    failed: Vec<(usize, String)>,
    /// Per metric: runs with a value, min, sum, max.
    spread: Vec<(usize, f64, f64, f64)>,
    best: Option<(f64, usize, Vec<f64>)>,
}

impl Summary {
    pub fn new(study: &Study) -> Summary {
        Summary {
            runs: 0,
            stopped: 0,
            failed: Vec::new(),
            spread: vec![(0, f64::INFINITY, 0.0, f64::NEG_INFINITY); study.metrics.len()],
            best: None,
        }
    }

    pub fn add(&mut self, study: &Study, outcome: &Outcome) {
        self.runs += 1;
        self.stopped += usize::from(outcome.stopped_at.is_some());
        if let Some(error) = &outcome.error {
            self.failed.push((outcome.run, error.clone()));
        }
        for (spread, value) in self.spread.iter_mut().zip(&outcome.metrics) {
            if let Some(x) = value.filter(|x| x.is_finite()) {
                *spread = (spread.0 + 1, spread.1.min(x), spread.2 + x, spread.3.max(x));
            }
        }
        if let Some(best) = study.best
            && let Some(x) = outcome.metrics[best.metric].filter(|x| x.is_finite())
        {
            let better = match (&self.best, best.goal) {
                (None, _) => true,
                (Some((y, ..)), Goal::Min) => x < *y,
                (Some((y, ..)), Goal::Max) => x > *y,
            };
            if better {
                self.best = Some((x, outcome.run, outcome.values.clone()));
            }
        }
    }

    /// The summary as text, one fact a line.
    pub fn report(&self, study: &Study) -> String {
        let mut text = String::new();
        if let Some(condition) = &study.stop_when {
            text += &format!(
                "stopped early ({}): {} of {} runs\n",
                condition.variable, self.stopped, self.runs
            );
        }
        text += &format!("failed: {} of {} runs\n", self.failed.len(), self.runs);
        if let Some((run, error)) = self.failed.first() {
            text += &format!("  first failure, run {run}: {error}\n");
        }
        text += &format!(
            "{:<24} {:>6} {:>12} {:>12} {:>12}\n",
            "metric", "runs", "min", "mean", "max"
        );
        for (metric, (n, min, sum, max)) in study.metrics.iter().zip(&self.spread) {
            let cell = |x: f64| if *n == 0 { "-".to_string() } else { format!("{x:.6}") };
            text += &format!(
                "{:<24} {:>6} {:>12} {:>12} {:>12}\n",
                metric.name,
                n,
                cell(*min),
                cell(sum / *n as f64),
                cell(*max)
            );
        }
        if let (Some(best), Some((x, run, values))) = (study.best, &self.best) {
            let point: Vec<String> = study
                .varied
                .iter()
                .zip(values)
                .map(|(v, x)| format!("{} = {x}", v.name))
                .collect();
            let goal = if best.goal == Goal::Min { "min" } else { "max" };
            text += &format!(
                "best by {} ({goal}): run {run} ({}): {x}\n",
                study.metrics[best.metric].name,
                point.join(", ")
            );
        }
        text
    }
}
