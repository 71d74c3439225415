//! `cosim view-sweep` (docs/view.md, the view of a sweep): a small study's page is
//! self-contained, draws every row, links each run to `s-runs/run-N.html` and shows the
//! `cosim run` command that writes it; that command, run as shown, reproduces the row's
//! metrics, and `--runs` / `--best` run exactly the runs asked for. Bad input is refused
//! word for word.

use cosim::csv::Table;
use packed_fmu_tests::master::run_cosim;
use packed_fmu_tests::view::{SweptStudy, sweep_page_data, swept_study};
use serde_json::Value;

/// The metrics of the study (`max_abs` of θ, `first_time` |θ| > 0.2, `final` p) from a
/// run's CSV, up to the row where the sweep stopped it.
fn metrics_of(run: &Table, stopped_at: f64) -> [f64; 3] {
    let column = |name: &str| run.column(name).unwrap_or_else(|| panic!("no column {name}"));
    let (time, theta, p) = (column("time"), column("plant.theta"), column("plant.p"));
    let rows = if stopped_at.is_nan() {
        time.len()
    } else {
        time.iter()
            .position(|&t| t == stopped_at)
            .expect("the stop is a row of the run")
            + 1
    };
    let max_tilt = theta[..rows].iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let time_to_tilt = (0..rows).find(|&r| theta[r].abs() > 0.2).map_or(f64::NAN, |r| time[r]);
    [max_tilt, time_to_tilt, p[rows - 1]]
}

/// Run `run`'s row equals the metrics recomputed from `s-runs/run-<run>.csv`, bit for bit.
fn assert_reproduced(swept: &SweptStudy, run: usize) {
    let csv = swept.dir.join(format!("s-runs/run-{run}.csv"));
    let table = Table::read(&csv).unwrap_or_else(|e| panic!("{e}"));
    let row = |name: &str| swept.rows.column(name).unwrap()[run];
    let written = [row("max_tilt"), row("time_to_tilt"), row("final_p")];
    let recomputed = metrics_of(&table, row("stopped_at"));
    assert_eq!(
        recomputed.map(f64::to_bits),
        written.map(f64::to_bits),
        "run {run}: {recomputed:?} {written:?}"
    );
    assert!(csv.with_extension("html").is_file(), "the run's view beside its CSV");
}

/// Every run's link, its re-run command, and whether its view was written (run 3 and the best).
fn assert_links_and_commands(swept: &SweptStudy, runs: &[Value], best: usize) {
    let column = |name: &str| swept.rows.column(name).unwrap();
    for (index, run) in runs.iter().enumerate() {
        assert_eq!(run["run"].as_u64(), Some(index as u64));
        assert_eq!(run["href"].as_str(), Some(format!("s-runs/run-{index}.html").as_str()));
        let varied = ["controller.k_tilt", "controller.k_tilt_rate", "plant.noise_seed"]
            .map(|name| format!("--param {name}={}", column(name)[index]));
        let command = format!(
            "cosim run {} --stop 2 --param plant.theta0=0.1 {} --no-plot --view -o s-runs/run-{index}.csv",
            swept.system.display(),
            varied.join(" ")
        );
        assert_eq!(run["command"].as_str(), Some(command.as_str()));
        let viewed = index == 3 || index == best;
        assert_eq!(run["viewed"], Value::Bool(viewed), "run {index}");
        assert_eq!(
            swept.dir.join(format!("s-runs/run-{index}.html")).exists(),
            viewed,
            "run {index}"
        );
        let stopped = column("stopped_at")[index];
        assert_eq!(run["stoppedAt"].as_f64(), stopped.is_finite().then_some(stopped));
    }
}

#[test]
fn the_page_links_every_run_to_its_view_and_the_command_that_writes_it() {
    let swept = swept_study("sweep-view", &["--runs", "3", "--best", "1"]);
    // Self-contained: no file or address is fetched.
    for outside in ["http:", "https:", "src=", "<link rel=\"stylesheet", "import "] {
        assert!(!swept.html.contains(outside), "the page mentions {outside}");
    }
    let data = sweep_page_data(&swept.html);
    let runs = data["runs"].as_array().unwrap();
    let column = |name: &str| swept.rows.column(name).unwrap();
    assert_eq!(runs.len(), column("run").len());
    assert_eq!(runs.len(), 12, "3 × 2 gains × 2 seeds");
    assert_eq!(
        (data["metric"].as_str(), data["x"].as_str()),
        (Some("max_tilt"), Some("controller.k_tilt"))
    );
    assert_eq!(
        data["y"].as_str(),
        Some("controller.k_tilt_rate"),
        "the design's second parameter, not the seed"
    );
    let best = (0..runs.len())
        .min_by(|&a, &b| column("max_tilt")[a].total_cmp(&column("max_tilt")[b]))
        .unwrap();
    assert_links_and_commands(&swept, runs, best);
    assert!(
        swept
            .stderr
            .contains(&format!("run 3: {}", runs[3]["command"].as_str().unwrap())),
        "{}",
        swept.stderr
    );
    assert_reproduced(&swept, 3);
    assert_reproduced(&swept, best);
    // The tooltip's command, run as shown, writes the run's view and reproduces its row;
    // pick a run that fell, if one did (its metrics end at the fall).
    let other = (0..runs.len())
        .find(|&r| column("stopped_at")[r].is_finite())
        .unwrap_or(0);
    let other = if other == 3 || other == best { 11 } else { other };
    let shown = runs[other]["command"].as_str().unwrap();
    let words: Vec<&str> = shown.split(' ').collect();
    assert_eq!(words[0], "cosim");
    let (ok, _, stderr) = run_cosim(&words[1..], &swept.dir);
    assert!(ok, "{shown}: {stderr}");
    assert_reproduced(&swept, other);
    // --x alone: a line plot over it, as with `cosim plot-sweep`.
    let (ok, _, stderr) = run_cosim(
        &[
            "view-sweep",
            "s.csv",
            "--study",
            "study.json",
            "--x",
            "controller.k_tilt_rate",
            "-o",
            "line.html",
        ],
        &swept.dir,
    );
    assert!(ok, "{stderr}");
    let line = sweep_page_data(&std::fs::read_to_string(swept.dir.join("line.html")).unwrap());
    assert_eq!(
        (line["x"].as_str(), &line["y"]),
        (Some("controller.k_tilt_rate"), &Value::Null)
    );
    assert_eq!(
        line["runs"][3]["href"].as_str(),
        Some("line-runs/run-3.html"),
        "the page's own folder"
    );
}

/// `cosim view-sweep ARGS` in the sweep's folder: its error message.
fn refused(swept: &SweptStudy, args: &[&str]) -> String {
    let (ok, _, stderr) = run_cosim(args, &swept.dir);
    assert!(!ok, "{args:?} succeeded");
    stderr.trim_end().to_string()
}

#[test]
fn a_csv_that_is_not_the_sweeps_and_unknown_names_are_refused_word_for_word() {
    let swept = swept_study("sweep-view-errors", &["--runs", "0"]);
    let view = |extra: &[&str]| {
        let mut args = vec!["view-sweep", "s.csv", "--study", "study.json"];
        args.extend_from_slice(extra);
        refused(&swept, &args)
    };
    assert_eq!(
        refused(&swept, &["view-sweep", "s-runs/run-0.csv", "--study", "study.json"]),
        "cosim: error: s-runs/run-0.csv: not a sweep output: the first column must be \"run\""
    );
    assert_eq!(
        view(&["--metric", "rms_tilt"]),
        "cosim: error: --metric rms_tilt: not a metric of s.csv (metrics: max_tilt, time_to_tilt, final_p)"
    );
    assert_eq!(
        view(&["--x", "plant.l"]),
        "cosim: error: --x plant.l: not a varied parameter of s.csv (varied: controller.k_tilt, controller.k_tilt_rate, plant.noise_seed)"
    );
    assert_eq!(
        view(&["--y", "controller.k_tilt"]),
        "cosim: error: --y controller.k_tilt: the parameter along x too"
    );
    assert_eq!(view(&["--runs", "12"]), "cosim: error: --runs 12: s.csv has no run 12");
    let study = std::fs::read_to_string(swept.dir.join("study.json")).unwrap();
    let write = |name: &str, text: String| std::fs::write(swept.dir.join(name), text).unwrap();
    write("renamed.json", study.replace("\"max_tilt\"", "\"max_theta\""));
    let header = "run, controller.k_tilt, controller.k_tilt_rate, plant.noise_seed, NAME, time_to_tilt, final_p, stopped_at, error";
    assert_eq!(
        refused(&swept, &["view-sweep", "s.csv", "--study", "renamed.json"]),
        format!(
            "cosim: error: s.csv: not the output of renamed.json: its columns are {}; the study writes {}",
            header.replace("NAME", "max_tilt"),
            header.replace("NAME", "max_theta")
        )
    );
    write("moved.json", study.replace("-2967.3", "-2967.4"));
    assert_eq!(
        refused(&swept, &["view-sweep", "s.csv", "--study", "moved.json"]),
        "cosim: error: s.csv: row 5: run 4 has controller.k_tilt = -2967.3 where moved.json has -2967.4"
    );
    write(
        "unranked.json",
        study.replace(",\n  \"best\": { \"metric\": \"max_tilt\" }", ""),
    );
    assert_eq!(
        refused(
            &swept,
            &[
                "view-sweep",
                "s.csv",
                "--study",
                "unranked.json",
                "--runs",
                "1",
                "--best",
                "2"
            ]
        ),
        "cosim: error: --best 2: unranked.json has no \"best\" to rank its runs by"
    );
    assert!(
        !swept.dir.join("s-runs/run-1.csv").exists(),
        "a refused view runs nothing"
    );
}

#[test]
fn a_runs_command_works_as_printed_without_runs_or_best() {
    let swept = swept_study("sweep-view-plain", &[]);
    let data = sweep_page_data(&swept.html);
    let command = data["runs"][1]["command"].as_str().unwrap();
    let words: Vec<&str> = command.split(' ').collect();
    assert_eq!(words[..2], ["cosim", "run"], "{command}");
    assert!(
        !swept.dir.join("s-runs").exists(),
        "the command makes the folder it writes to"
    );
    let (ok, _, stderr) = run_cosim(&words[1..], &swept.dir);
    assert!(ok, "{command}: {stderr}");
    assert!(swept.dir.join("s-runs/run-1.html").is_file());
}

#[test]
fn sweep_with_view_writes_the_page_view_sweep_writes() {
    let swept = swept_study("sweep-view-same-command", &[]);
    let (ok, _, stderr) = run_cosim(
        &["sweep", "study.json", "-o", "t.csv", "--jobs", "1", "--view"],
        &swept.dir,
    );
    assert!(ok, "{stderr}");
    assert!(stderr.contains("wrote the sweep's view t.html"), "{stderr}");
    let written = std::fs::read_to_string(swept.dir.join("t.html")).unwrap();
    let (ok, _, stderr) = run_cosim(&["view-sweep", "t.csv", "--study", "study.json"], &swept.dir);
    assert!(ok, "{stderr}");
    let again = std::fs::read_to_string(swept.dir.join("t.html")).unwrap();
    assert_eq!(sweep_page_data(&written), sweep_page_data(&again));
    assert_eq!(sweep_page_data(&written)["runs"].as_array().unwrap().len(), 12);
}
