//! The output of a sweep: one CSV row per run (`run`, every varied value, every metric,
//! `stopped_at` with a stop condition, `error`), numbers that read back bit for bit, an
//! empty field where a value is missing; and the summary printed at the end.

use super::Outcome;
use super::study::{Goal, Study};
use crate::error::{Result, file_error, system};
use crate::row_file::RowFile;
use std::io::Write;
use std::path::Path;

/// The columns of a study's output, in order: `run`, every varied value, every metric,
/// `stopped_at` with a stop condition, `error`. Built once from the study; the writer, the
/// view and the Python package find a column's place and meaning here, never by counting.
#[derive(Clone, Debug, PartialEq)]
pub struct Columns {
    names: Vec<String>,
    varied: usize,
    metrics: usize,
    stop_column: bool,
}

/// What a column of the output holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    Run,
    /// The value of the varied parameter of this index.
    Varied(usize),
    /// The value of the metric of this index.
    Metric(usize),
    StoppedAt,
    Error,
}

impl Columns {
    pub const RUN: &str = "run";
    pub const STOPPED_AT: &str = "stopped_at";
    pub const ERROR: &str = "error";
    /// The names the output gives its own columns: no metric may take one.
    pub const OWN: [&str; 3] = [Columns::RUN, Columns::STOPPED_AT, Columns::ERROR];

    pub fn of(study: &Study) -> Columns {
        let mut names = vec![Columns::RUN.to_string()];
        names.extend(study.varied.iter().map(|v| v.name.clone()));
        names.extend(study.metrics.iter().map(|m| m.name.clone()));
        let stop_column = study.stop_when.is_some();
        if stop_column {
            names.push(Columns::STOPPED_AT.into());
        }
        names.push(Columns::ERROR.into());
        Columns {
            names,
            varied: study.varied.len(),
            metrics: study.metrics.len(),
            stop_column,
        }
    }

    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// What column `column` holds.
    pub fn field(&self, column: usize) -> Field {
        let first_metric = 1 + self.varied;
        let stop = first_metric + self.metrics;
        match column {
            0 => Field::Run,
            c if c < first_metric => Field::Varied(c - 1),
            c if c < stop => Field::Metric(c - first_metric),
            c if c == stop && self.stop_column => Field::StoppedAt,
            _ => Field::Error,
        }
    }

    /// The column of the varied parameter `index`.
    pub fn varied(&self, index: usize) -> usize {
        1 + index
    }

    /// The column of the metric `index`.
    pub fn metric(&self, index: usize) -> usize {
        1 + self.varied + index
    }

    /// The number a numeric column holds for `outcome` (none where the field is empty).
    pub fn number(&self, column: usize, outcome: &Outcome) -> Option<f64> {
        match self.field(column) {
            Field::Run => Some(outcome.run as f64),
            Field::Varied(i) => Some(outcome.values[i]),
            Field::Metric(i) => outcome.metrics[i],
            Field::StoppedAt => outcome.stopped_at,
            Field::Error => None,
        }
    }
}

/// Writes the rows as they come (the pool hands them over in run order) through a
/// [`RowFile`]: every 100 rows or 100 ms, only complete rows, cut back to the last complete
/// row when a write fails.
pub struct SweepCsv {
    file: RowFile,
    columns: Columns,
}

impl SweepCsv {
    pub fn create(path: &Path, study: &Study) -> Result<SweepCsv> {
        let mut csv = SweepCsv {
            file: RowFile::create(path)?,
            columns: Columns::of(study),
        };
        let names: Vec<String> = csv
            .columns
            .names()
            .iter()
            .map(|n| crate::csv::header_field(n))
            .collect();
        csv.file.header(format!("{}\n", names.join(",")).as_bytes())?;
        Ok(csv)
    }

    /// Adds the row of a run; a failed write names the run.
    pub fn write(&mut self, outcome: &Outcome) -> Result<()> {
        let columns = &self.columns;
        self.file
            .row(|out| write_row(out, outcome, columns))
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

fn write_row(out: &mut Vec<u8>, outcome: &Outcome, columns: &Columns) -> std::io::Result<()> {
    write!(out, "{}", outcome.run)?;
    for column in 1..columns.names().len() {
        out.write_all(b",")?;
        match columns.field(column) {
            Field::Error => {
                if let Some(error) = &outcome.error {
                    write!(out, "\"{}\"", one_line(error).replace('"', "\"\""))?;
                }
            }
            _ => {
                if let Some(value) = columns.number(column, outcome) {
                    crate::csv::write_real(out, value)?;
                }
            }
        }
    }
    out.write_all(b"\n")
}

/// An error as the `error` column holds it: on one line.
pub fn one_line(error: &str) -> String {
    error.replace(['\n', '\r'], " ")
}

/// A sweep CSV read back: every column as numbers (NaN where a field is empty or text)
/// and as the text it was written as (the `error` column's message).
pub struct SweepTable {
    pub names: Vec<String>,
    pub columns: Vec<Vec<f64>>,
    texts: Vec<Vec<String>>,
}

impl SweepTable {
    pub fn read(path: &Path) -> Result<SweepTable> {
        let text = system_description::error::read_text(path)?;
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let names = crate::csv::fields(lines.next().unwrap_or_default());
        if names.first().map(String::as_str) != Some(Columns::RUN) {
            return Err(file_error(path, "not a sweep output: the first column must be \"run\""));
        }
        let mut columns = vec![Vec::new(); names.len()];
        let mut texts = vec![Vec::new(); names.len()];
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
            for ((column, text), field) in columns.iter_mut().zip(&mut texts).zip(fields) {
                column.push(field.parse().unwrap_or(f64::NAN));
                text.push(field);
            }
        }
        Ok(SweepTable { names, columns, texts })
    }

    /// The field of `column` in row `row` as written.
    pub fn text(&self, column: usize, row: usize) -> &str {
        &self.texts[column][row]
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
    /// How many runs failed, and the first of them: its run and error.
    failed: usize,
    first_failure: Option<(usize, String)>,
    spread: Vec<Spread>,
    best: Option<BestRun>,
}

/// The finite values of one metric over the runs so far.
#[derive(Clone, Copy)]
struct Spread {
    runs: usize,
    min: f64,
    sum: f64,
    max: f64,
}

impl Spread {
    const NONE: Spread = Spread {
        runs: 0,
        min: f64::INFINITY,
        sum: 0.0,
        max: f64::NEG_INFINITY,
    };

    fn add(&mut self, x: f64) {
        *self = Spread {
            runs: self.runs + 1,
            min: self.min.min(x),
            sum: self.sum + x,
            max: self.max.max(x),
        };
    }
}

/// The best run by the study's `best` metric so far.
struct BestRun {
    metric: f64,
    run: usize,
    values: Vec<f64>,
}

impl Summary {
    pub fn new(study: &Study) -> Summary {
        Summary {
            runs: 0,
            stopped: 0,
            failed: 0,
            first_failure: None,
            spread: vec![Spread::NONE; study.metrics.len()],
            best: None,
        }
    }

    pub fn add(&mut self, study: &Study, outcome: &Outcome) {
        self.runs += 1;
        self.stopped += usize::from(outcome.stopped_at.is_some());
        if let Some(error) = &outcome.error {
            self.failed += 1;
            self.first_failure.get_or_insert_with(|| (outcome.run, error.clone()));
        }
        for (spread, value) in self.spread.iter_mut().zip(&outcome.metrics) {
            if let Some(x) = value.filter(|x| x.is_finite()) {
                spread.add(x);
            }
        }
        if let Some(best) = study.best
            && let Some(x) = outcome.metrics[best.metric].filter(|x| x.is_finite())
        {
            let better = match (&self.best, best.goal) {
                (None, _) => true,
                (Some(so_far), Goal::Min) => x < so_far.metric,
                (Some(so_far), Goal::Max) => x > so_far.metric,
            };
            if better {
                self.best = Some(BestRun {
                    metric: x,
                    run: outcome.run,
                    values: outcome.values.clone(),
                });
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
        text += &format!("failed: {} of {} runs\n", self.failed, self.runs);
        if let Some((run, error)) = &self.first_failure {
            text += &format!("  first failure, run {run}: {error}\n");
        }
        text += &format!(
            "{:<24} {:>6} {:>12} {:>12} {:>12}\n",
            "metric", "runs", "min", "mean", "max"
        );
        for (metric, spread) in study.metrics.iter().zip(&self.spread) {
            let n = spread.runs;
            let cell = |x: f64| if n == 0 { "-".to_string() } else { format!("{x:.6}") };
            text += &format!(
                "{:<24} {:>6} {:>12} {:>12} {:>12}\n",
                metric.name,
                n,
                cell(spread.min),
                cell(spread.sum / n as f64),
                cell(spread.max)
            );
        }
        if let (Some(best), Some(BestRun { metric: x, run, values })) = (study.best, &self.best) {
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
