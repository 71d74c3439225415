//! `cosim view-sweep`: the view of a sweep (docs/view.md): one self-contained HTML page with
//! the heat map of a metric over two varied parameters (a line plot over one), drawn by
//! `sweep.js` from the rows of the sweep's CSV, checked against its study. A sweep keeps no
//! trajectories, so each run links to `<page>-runs/run-N.html`, the view a `cosim run` of
//! that run writes: the page shows the command, and `--runs` / `--best` run it for a few.

use super::fill;
use crate::Result;
use crate::error::{file_error, system};
use crate::sweep::Study;
use crate::sweep::output::{Columns, Field, SweepTable};
use crate::sweep::study::Goal;
use serde_json::{Value as Json, json};
use std::path::{Path, PathBuf};

const TEMPLATE: &str = include_str!("sweep.html");
const STYLE: &str = include_str!("sweep.css");
const SCRIPT: &str = include_str!("sweep.js");

/// A sweep's CSV, read back and checked against its study: the same columns, and every
/// row a run of the study with the study's values.
pub struct Sweep<'a> {
    csv: &'a Path,
    study: &'a Study,
    columns: Columns,
    table: SweepTable,
    /// The run index of each row.
    runs: Vec<usize>,
}

impl<'a> Sweep<'a> {
    pub fn read(csv: &'a Path, study: &'a Study) -> Result<Sweep<'a>> {
        let table = SweepTable::read(csv)?;
        let columns = Columns::of(study);
        if table.names != columns.names() {
            return Err(file_error(
                csv,
                format!(
                    "not the output of {}: its columns are {}; the study writes {}",
                    study.file,
                    table.names.join(", "),
                    columns.names().join(", ")
                ),
            ));
        }
        let mut runs = Vec::with_capacity(table.columns[0].len());
        for (row, &index) in table.columns[0].iter().enumerate() {
            let run = index as usize;
            if index < 0.0 || index.fract() != 0.0 || run >= study.runs() {
                return Err(file_error(
                    csv,
                    format!(
                        "row {}: run {index} is not a run of {} (runs 0 to {})",
                        row + 1,
                        study.file,
                        study.runs().saturating_sub(1)
                    ),
                ));
            }
            let values = study.values(run);
            for (column, (varied, value)) in study.varied.iter().zip(&values).enumerate() {
                let written = table.columns[columns.varied(column)][row];
                if written.to_bits() != value.to_bits() {
                    return Err(file_error(
                        csv,
                        format!(
                            "row {}: run {run} has {} = {written} where {} has {value}",
                            row + 1,
                            varied.name,
                            study.file
                        ),
                    ));
                }
            }
            runs.push(run);
        }
        Ok(Sweep {
            csv,
            study,
            columns,
            table,
            runs,
        })
    }

    /// The metric (default: the study's `best`, else its first) and the parameters along x
    /// and y (default: the design's first two, else the seed; none along y when only `--x`
    /// is given), checked.
    pub fn choose(&self, metric: Option<&str>, x: Option<&str>, y: Option<&str>) -> Result<Chosen> {
        let study = self.study;
        let metrics: Vec<&str> = study.metrics.iter().map(|m| m.name.as_str()).collect();
        let varied: Vec<&str> = study.varied.iter().map(|v| v.name.as_str()).collect();
        let design: Vec<&str> = study.design_parameters().iter().map(|v| v.name.as_str()).collect();
        let metric = metric.unwrap_or(metrics[study.best.map_or(0, |b| b.metric)]);
        if !metrics.contains(&metric) {
            return Err(system(format!(
                "--metric {metric}: not a metric of {} (metrics: {})",
                self.csv.display(),
                metrics.join(", ")
            )));
        }
        let axis = |option: &str, name: &str| -> Result<String> {
            match varied.contains(&name) {
                true => Ok(name.to_string()),
                false => Err(system(format!(
                    "{option} {name}: not a varied parameter of {} (varied: {})",
                    self.csv.display(),
                    if varied.is_empty() {
                        "none".to_string()
                    } else {
                        varied.join(", ")
                    }
                ))),
            }
        };
        let default_x = design.first().or(varied.first()).copied().unwrap_or("none");
        // `--x` alone asks for a line plot, as in `cosim plot-sweep`.
        let default_y = design.get(1).copied().filter(|_| x.is_none());
        let x = axis("--x", x.unwrap_or(default_x))?;
        let y = match y.or(default_y) {
            Some(y) if y == x => return Err(system(format!("--y {y}: the parameter along x too"))),
            Some(y) => Some(axis("--y", y)?),
            None => None,
        };
        Ok(Chosen {
            metric: metric.to_string(),
            x,
            y,
        })
    }

    /// The runs `--runs` names and the `--best K` by the study's `best`, each once, in order.
    pub fn selected(&self, runs: &[usize], best: Option<usize>) -> Result<Vec<usize>> {
        let mut selected = Vec::new();
        for &run in runs {
            if !self.runs.contains(&run) {
                return Err(system(format!("--runs {run}: {} has no run {run}", self.csv.display())));
            }
            selected.push(run);
        }
        if let Some(count) = best {
            let Some(best) = self.study.best else {
                return Err(system(format!(
                    "--best {count}: {} has no \"best\" to rank its runs by",
                    self.study.file
                )));
            };
            let values = &self.table.columns[self.columns.metric(best.metric)];
            let mut ranked: Vec<usize> = (0..self.runs.len()).filter(|&row| values[row].is_finite()).collect();
            ranked.sort_by(|&a, &b| match best.goal {
                Goal::Min => values[a].total_cmp(&values[b]),
                Goal::Max => values[b].total_cmp(&values[a]),
            });
            selected.extend(ranked.iter().take(count).map(|&row| self.runs[row]));
        }
        selected.sort_unstable();
        selected.dedup();
        Ok(selected)
    }

    /// Writes the page of `chosen` to `page`; a run whose view exists is marked so.
    pub fn write(&self, chosen: &Chosen, page: &Path) -> Result<()> {
        let html = fill(TEMPLATE, STYLE, SCRIPT, &self.data(chosen, page));
        std::fs::write(page, html).map_err(|e| file_error(page, format!("cannot write the sweep's view ({e})")))
    }

    fn data(&self, chosen: &Chosen, page: &Path) -> Json {
        let study = self.study;
        let number = |x: f64| x.is_finite().then_some(x);
        let runs: Vec<Json> = (0..self.runs.len())
            .map(|row| {
                let run = self.runs[row];
                let mut values = Vec::with_capacity(study.varied.len());
                let mut metrics = Vec::with_capacity(study.metrics.len());
                let (mut stopped_at, mut error) = (None, None);
                for column in 1..self.columns.names().len() {
                    let x = number(self.table.columns[column][row]);
                    match self.columns.field(column) {
                        Field::Run => {}
                        Field::Varied(_) => values.push(x),
                        Field::Metric(_) => metrics.push(x),
                        Field::StoppedAt => stopped_at = x,
                        Field::Error => error = Some(self.table.text(column, row)).filter(|e| !e.is_empty()),
                    }
                }
                json!({
                    "run": run,
                    "values": values,
                    "metrics": metrics,
                    "stoppedAt": stopped_at,
                    "error": error,
                    "href": format!("{}/run-{run}.html", runs_dir_name(page)),
                    "command": shell_line(&rerun_arguments(study, page, run)),
                    "viewed": run_csv(page, run).with_extension("html").exists(),
                })
            })
            .collect();
        json!({
            "title": self.csv.display().to_string(),
            "study": study.file,
            "metric": chosen.metric,
            "x": chosen.x,
            "y": chosen.y,
            "varied": study.varied.iter().map(|v| &v.name).collect::<Vec<_>>(),
            "metrics": study.metrics.iter().map(|m| &m.name).collect::<Vec<_>>(),
            "best": study.best.map(|b| json!({
                "metric": study.metrics[b.metric].name,
                "goal": if b.goal == Goal::Min { "min" } else { "max" },
            })),
            "stopWhen": study.stop_when.as_ref().map(|c| &c.variable),
            "grid": study.is_grid(),
            "defaults": study.varied.iter().map(|v| study.base_value(v)).collect::<Vec<_>>(),
            "studyRuns": study.runs(),
            "runs": runs,
        })
    }
}

/// What the page draws first (the page's menus change it).
pub struct Chosen {
    pub metric: String,
    pub x: String,
    pub y: Option<String>,
}

/// The folder of the run views of `page`: `<page stem>-runs`, beside it.
fn runs_dir_name(page: &Path) -> String {
    format!("{}-runs", page.file_stem().unwrap_or_default().to_string_lossy())
}

/// The sweep page a run's CSV belongs to, relative to the run's view: `../NAME.html` for
/// `NAME-runs/run-N.csv` (where `view-sweep` puts it), else none.
pub fn page_of_run(csv: &Path) -> Option<String> {
    let folder = csv.parent()?.file_name()?.to_str()?;
    let stem = csv.file_stem()?.to_str()?;
    let run = stem.strip_prefix("run-")?;
    let name = folder.strip_suffix("-runs").filter(|n| !n.is_empty())?;
    (!run.is_empty() && run.bytes().all(|b| b.is_ascii_digit())).then(|| format!("../{name}.html"))
}

/// Where run `run`'s CSV (and its view, `.html`) goes.
pub fn run_csv(page: &Path, run: usize) -> PathBuf {
    page.with_file_name(runs_dir_name(page)).join(format!("run-{run}.csv"))
}

/// The arguments after `cosim run` that write run `run`'s CSV and view (no plots).
pub fn rerun_arguments(study: &Study, page: &Path, run: usize) -> Vec<String> {
    let mut arguments = study.run_command(run);
    arguments.extend(["--no-plot", "--view", "-o"].map(String::from));
    arguments.push(run_csv(page, run).display().to_string());
    arguments
}

/// `cosim run ARGS` as one shell line, a word quoted only where the shell needs it.
pub fn shell_line(arguments: &[String]) -> String {
    let quoted = arguments.iter().map(|word| {
        let plain = !word.is_empty()
            && word
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-+=.,/:@%".contains(c));
        match plain {
            true => word.clone(),
            false => format!("'{}'", word.replace('\'', "'\\''")),
        }
    });
    std::iter::once("cosim run".to_string())
        .chain(quoted)
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_command_is_quoted_only_where_the_shell_needs_it() {
        let words = ["systems/robot.json", "--param", "plant.theta0=-0.1", "my runs/it's.csv"].map(String::from);
        assert_eq!(
            shell_line(&words),
            r"cosim run systems/robot.json --param plant.theta0=-0.1 'my runs/it'\''s.csv'"
        );
    }

    #[test]
    fn run_views_go_in_a_folder_named_after_the_page() {
        let page = Path::new("out/pd-gains.html");
        assert_eq!(run_csv(page, 17), Path::new("out/pd-gains-runs/run-17.csv"));
        assert_eq!(runs_dir_name(page), "pd-gains-runs");
        assert_eq!(page_of_run(&run_csv(page, 17)).as_deref(), Some("../pd-gains.html"));
        assert_eq!(page_of_run(Path::new("out/results.csv")), None);
        assert_eq!(page_of_run(Path::new("-runs/run-1.csv")), None);
    }
}
