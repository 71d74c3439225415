//! What the view's tests share (`view.rs`, `view_browser.rs`): a robot run with its page,
//! the page's data and the CSV's columns.

use crate::master::run_cosim;
use crate::{Scratch, scratch};
use cosim::csv::Table;
use serde_json::Value;
use std::path::PathBuf;

/// A `cosim run --view` of the robot in a fresh folder: the folder, the CSV's table and
/// the page's text.
pub struct ViewedRun {
    pub dir: Scratch,
    pub stderr: String,
    pub table: Table,
    pub html: String,
}

/// `cosim run --view --no-plot -o run.csv ARGS` in a fresh folder named `name`.
pub fn robot_run(name: &str, args: &[&str]) -> ViewedRun {
    let dir = scratch(name);
    let mut all = vec!["run", "--view", "--no-plot", "-o", "run.csv"];
    all.extend_from_slice(args);
    let (ok, _, stderr) = run_cosim(&all, &dir);
    assert!(ok, "{stderr}");
    let table = Table::read(&dir.join("run.csv")).unwrap_or_else(|e| panic!("{e}"));
    let html = std::fs::read_to_string(dir.join("run.html")).expect("cosim run --view writes run.html");
    ViewedRun {
        dir,
        stderr,
        table,
        html,
    }
}

impl ViewedRun {
    pub fn column(&self, name: &str) -> &[f64] {
        self.table.column(name).unwrap_or_else(|| panic!("no column {name}"))
    }

    /// The row of the largest |plant.theta| (the first of them).
    pub fn peak_tilt_row(&self) -> usize {
        let theta = self.column("plant.theta");
        (0..theta.len()).fold(0, |best, row| {
            if theta[row].abs() > theta[best].abs() {
                row
            } else {
                best
            }
        })
    }
}

/// The JSON the page carries (the element `run-data`).
pub fn page_data(html: &str) -> Value {
    data_element(html, "run-data")
}

/// The JSON a sweep's page carries (the element `sweep-data`).
pub fn sweep_page_data(html: &str) -> Value {
    data_element(html, "sweep-data")
}

/// The JSON element `id` of a page.
fn data_element(html: &str, id: &str) -> Value {
    let open = format!(r#"<script type="application/json" id="{id}">"#);
    let start = html.find(&open).expect("the page has its data element") + open.len();
    let end = start + html[start..].find("</script>").expect("the data element is closed");
    serde_json::from_str(&html[start..end]).unwrap_or_else(|e| panic!("the page's data is JSON: {e}"))
}

/// A series of the page's data as numbers.
pub fn numbers(value: &Value) -> Vec<f64> {
    value
        .as_array()
        .expect("an array")
        .iter()
        .map(|v| v.as_f64().expect("a number"))
        .collect()
}

/// 3 tilt gains × 2 rate gains × 2 seeds, 2 s from 0.1 rad: the runs with k_tilt = 0 fall.
const SWEEP_STUDY: &str = r#"{
  "system": "SYSTEM",
  "stop_time": 2.0,
  "parameters": { "plant.theta0": 0.1 },
  "design": {
    "kind": "grid",
    "parameters": [
      { "parameter": "controller.k_tilt", "values": [0, -2967.3, -6000] },
      { "parameter": "controller.k_tilt_rate", "from": -300, "to": -900, "count": 2 }
    ]
  },
  "seeds": { "parameter": "plant.noise_seed", "count": 2, "first": 7 },
  "metrics": [
    { "name": "max_tilt", "kind": "max_abs", "variable": "plant.theta" },
    { "name": "time_to_tilt", "kind": "first_time", "when": "abs(plant.theta) > 0.2" },
    { "name": "final_p", "kind": "final", "variable": "plant.p" }
  ],
  "stop_when": "plant.fallen",
  "best": { "metric": "max_tilt" }
}"#;

/// A small sweep (`study.json` → `s.csv`) and its view (`s.html`, run views in `s-runs/`).
pub struct SweptStudy {
    pub dir: Scratch,
    /// The robot system the study varies (absolute).
    pub system: PathBuf,
    pub rows: cosim::sweep::output::SweepTable,
    pub html: String,
    pub stderr: String,
}

/// `cosim sweep study.json -o s.csv`, then `cosim view-sweep s.csv --study study.json ARGS`,
/// in a fresh folder named `name`.
pub fn swept_study(name: &str, args: &[&str]) -> SweptStudy {
    swept_study_of(name, SWEEP_STUDY, args)
}

/// [`swept_study`] of another study: its JSON with `SYSTEM` for the robot system's path.
pub fn swept_study_of(name: &str, study: &str, args: &[&str]) -> SweptStudy {
    let dir = scratch(name);
    let system = crate::root().join("systems/robot.json");
    let study = study.replace("SYSTEM", &system.display().to_string());
    std::fs::write(dir.join("study.json"), study).unwrap();
    let (ok, _, stderr) = run_cosim(&["sweep", "study.json", "-o", "s.csv", "--jobs", "1"], &dir);
    assert!(ok, "{stderr}");
    let mut all = vec!["view-sweep", "s.csv", "--study", "study.json"];
    all.extend_from_slice(args);
    let (ok, _, stderr) = run_cosim(&all, &dir);
    assert!(ok, "{stderr}");
    let rows = cosim::sweep::output::SweepTable::read(&dir.join("s.csv")).unwrap_or_else(|e| panic!("{e}"));
    let html = std::fs::read_to_string(dir.join("s.html")).expect("cosim view-sweep writes s.html");
    SweptStudy {
        dir,
        system,
        rows,
        html,
        stderr,
    }
}
