//! `cosim sweep` on the packed robot (docs/sweep.md): a 16-run study whose rows are the same
//! on 1 and 2 threads, in shards, and equal to 16 separate `cosim run`s with the metrics
//! recomputed from their CSVs; study files with a typo refused before any run, word for
//! word; the Dask driver on a LocalCluster giving the local rows.

use cosim::sweep::Study;
use cosim::sweep::output::SweepTable;
use cosim::unpack::Limits;
use packed_fmu_tests::cross_tool::{python, run};
use packed_fmu_tests::scratch;
use packed_fmu_tests::{cosim_command, root};
use std::path::{Path, PathBuf};

/// 4 tilt gains × 2 tilt-rate gains × 2 noise seeds, 2 s from 0.1 rad: some runs fall (k_tilt = 0).
const STUDY: &str = r#"{
  "system": "SYSTEM",
  "stop_time": 2.0,
  "parameters": { "plant.theta0": 0.1 },
  "design": {
    "kind": "grid",
    "parameters": [
      { "parameter": "controller.k_tilt", "values": [0, -2967.3, -6000, -12000] },
      { "parameter": "controller.k_tilt_rate", "from": -300, "to": -900, "count": 2 }
    ]
  },
  "seeds": { "parameter": "plant.noise_seed", "count": 2, "first": 7 },
  "metrics": [
    { "name": "fell", "kind": "any", "when": "plant.fallen" },
    { "name": "time_to_fall", "kind": "first_time", "when": "abs(plant.theta) > 0.2" },
    { "name": "rms_tilt", "kind": "rms", "variable": "plant.theta", "from": 0.5 },
    { "name": "max_tilt", "kind": "max_abs", "variable": "plant.theta", "from": 0.5, "to": 1.5 },
    { "name": "mean_p", "kind": "mean", "variable": "plant.p" },
    { "name": "final_p", "kind": "final", "variable": "plant.p" },
    { "name": "saturated", "kind": "fraction", "when": "abs(controller.motor_command) >= 127" },
    { "name": "settled", "kind": "settling_time", "variable": "plant.theta", "band": 0.03 }
  ],
  "stop_when": "plant.fallen",
  "best": { "metric": "rms_tilt" }
}"#;

/// Writes a study into `dir`, its base system the robot's; `edit` changes the JSON text.
fn study_file(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let system = root().join("systems/robot.json");
    let text = edit(STUDY.replace("SYSTEM", &system.display().to_string()));
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// `cosim sweep ARGS` in `dir`; panics unless it succeeds; its stdout.
fn sweep(dir: &Path, args: &[&str]) -> String {
    run(cosim_command().arg("sweep").args(args).current_dir(dir))
}

#[test]
fn rows_are_the_same_on_one_and_two_threads_and_in_shards() {
    let dir = scratch("sweep-threads");
    let study = study_file(&dir, "study.json", |s| s);
    let study = study.to_str().unwrap();
    let summary = sweep(&dir, &[study, "--jobs", "1", "-o", "one.csv"]);
    sweep(&dir, &[study, "--jobs", "2", "-o", "two.csv"]);
    let one = std::fs::read_to_string(dir.join("one.csv")).unwrap();
    assert_eq!(one, std::fs::read_to_string(dir.join("two.csv")).unwrap());
    let header = one.lines().next().unwrap();
    assert_eq!(
        header,
        "run,controller.k_tilt,controller.k_tilt_rate,plant.noise_seed,fell,time_to_fall,rms_tilt,max_tilt,\
         mean_p,final_p,saturated,settled,stopped_at,error"
    );
    assert_eq!(one.lines().count(), 17);
    let mut shards = String::from(header);
    shards.push('\n');
    for shard in ["1/3", "2/3", "3/3"] {
        let out = format!("shard{}.csv", &shard[..1]);
        sweep(&dir, &[study, "--jobs", "2", "--shard", shard, "-o", &out]);
        let text = std::fs::read_to_string(dir.join(&out)).unwrap();
        shards.extend(text.lines().skip(1).map(|l| format!("{l}\n")));
    }
    assert_eq!(shards, one, "the shards' rows, concatenated, are the study's");
    let fell = SweepTable::read(&dir.join("one.csv")).unwrap();
    let fallen = fell.column("fell").unwrap().iter().filter(|f| **f == 1.0).count();
    assert!((1..16).contains(&fallen), "some runs fall, not all: {fallen}");
    assert!(
        summary.contains(&format!("stopped early (plant.fallen): {fallen} of 16 runs\n")),
        "{summary}"
    );
    assert!(summary.contains("failed: 0 of 16 runs\n"), "{summary}");
    assert!(summary.contains("best by rms_tilt (min): run "), "{summary}");
}

/// One CSV's columns by name, the rows up to the first one at which `plant.fallen` holds.
struct Trajectory {
    table: cosim::csv::Table,
    rows: usize,
}

impl Trajectory {
    fn read(path: &Path) -> Trajectory {
        let table = cosim::csv::Table::read(path).unwrap();
        let fallen = table.column("plant.fallen").unwrap();
        let rows = fallen.iter().position(|f| *f != 0.0).map_or(fallen.len(), |i| i + 1);
        Trajectory { table, rows }
    }

    /// (time, value) of the rows with from ≤ t ≤ to.
    fn window(&self, name: &str, from: f64, to: f64) -> Vec<(f64, f64)> {
        let time = &self.table.columns[0][..self.rows];
        let values = self.table.column(name).unwrap();
        time.iter()
            .zip(values)
            .filter(|(t, _)| **t >= from - 1e-9 && **t <= to + 1e-9)
            .map(|(t, v)| (*t, *v))
            .collect()
    }

    /// The study's metrics, computed over the whole trajectory after the run.
    fn metrics(&self) -> Vec<Option<f64>> {
        let all = |name| self.window(name, 0.0, 2.0);
        let share = |rows: &[(f64, f64)], holds: fn(f64) -> bool| {
            rows.iter().filter(|(_, v)| holds(*v)).count() as f64 / rows.len() as f64
        };
        let tilt = self.window("plant.theta", 0.5, 2.0);
        let p = all("plant.p");
        let theta = all("plant.theta");
        let last_outside = theta.iter().rposition(|(_, v)| v.abs() > 0.03);
        let settled = match last_outside {
            None => Some(theta[0].0),
            Some(i) => theta.get(i + 1).map(|(t, _)| *t),
        };
        let first = |rows: &[(f64, f64)], holds: fn(f64) -> bool| rows.iter().find(|(_, v)| holds(*v)).map(|(t, _)| *t);
        let fell = all("plant.fallen").iter().any(|(_, v)| *v != 0.0);
        vec![
            Some(f64::from(u8::from(fell))),
            first(&theta, |v| v.abs() > 0.2),
            (!tilt.is_empty()).then(|| (tilt.iter().map(|(_, v)| v * v).sum::<f64>() / tilt.len() as f64).sqrt()),
            self.window("plant.theta", 0.5, 1.5)
                .iter()
                .map(|(_, v)| v.abs())
                .reduce(f64::max),
            Some(p.iter().map(|(_, v)| v).sum::<f64>() / p.len() as f64),
            p.last().map(|(_, v)| *v),
            Some(share(&all("controller.motor_command"), |v| v.abs() >= 127.0)),
            settled,
        ]
    }
}

#[test]
fn each_row_equals_a_separate_cosim_run_with_its_metrics_recomputed_from_the_csv() {
    let dir = scratch("sweep-runs");
    let study = study_file(&dir, "study.json", |s| s);
    sweep(&dir, &[study.to_str().unwrap(), "-o", "sweep.csv"]);
    let rows = SweepTable::read(&dir.join("sweep.csv")).unwrap();
    let column = |name: &str| rows.column(name).unwrap();
    let metric_names = [
        "fell",
        "time_to_fall",
        "rms_tilt",
        "max_tilt",
        "mean_p",
        "final_p",
        "saturated",
        "settled",
    ];
    for run in 0..16 {
        let params: Vec<String> = ["controller.k_tilt", "controller.k_tilt_rate", "plant.noise_seed"]
            .iter()
            .map(|p| format!("--param={p}={:?}", column(p)[run]))
            .collect();
        let csv = dir.join(format!("run{run}.csv"));
        run_cosim_run(&dir, &params, &csv);
        let trajectory = Trajectory::read(&csv);
        let expected = trajectory.metrics();
        for (name, expected) in metric_names.iter().zip(expected) {
            let got = column(name)[run];
            match expected {
                Some(x) => assert_eq!(got.to_bits(), x.to_bits(), "run {run}, {name}: {got} != {x}"),
                None => assert!(got.is_nan(), "run {run}, {name}: {got}, expected no value"),
            }
        }
        let stopped = trajectory.table.columns[0][trajectory.rows - 1];
        let fell = column("fell")[run] == 1.0;
        let stopped_at = column("stopped_at")[run];
        assert!(
            if fell {
                stopped_at == stopped
            } else {
                stopped_at.is_nan()
            },
            "run {run}"
        );
    }
}

fn run_cosim_run(dir: &Path, params: &[String], csv: &Path) {
    let system = root().join("systems/robot.json");
    run(cosim_command()
        .arg("run")
        .arg(system)
        .args(["--stop", "2", "--no-plot", "--param", "plant.theta0=0.1", "-o"])
        .arg(csv)
        .args(params)
        .current_dir(dir));
}

/// Ctrl-C (here its flag, set in process: no other test of this file steps in process)
/// stops the study; the rows of the runs finished before the first one missing are kept.
#[test]
fn an_interrupted_study_keeps_the_rows_before_the_first_missing_run() {
    let dir = scratch("sweep-interrupt");
    let study = Study::load(&study_file(&dir, "study.json", |s| s), Limits::default()).unwrap();
    let mut delivered = Vec::new();
    let threads = cosim::sweep::worker::Isolation::Threads;
    let result = cosim::sweep::pool::run(&study, 0..16, 2, cosim::Options::default(), &threads, &mut |outcome| {
        delivered.push(outcome.run);
        if delivered.len() == 3 {
            cosim::interrupt::request();
        }
        Ok(())
    });
    let kept = delivered.len();
    assert!((3..16).contains(&kept), "{delivered:?}");
    assert_eq!(delivered, (0..kept).collect::<Vec<_>>(), "in run order, none missing");
    assert_eq!(
        result.unwrap_err().to_string(),
        format!("interrupted: the rows of the first {kept} of 16 runs are written")
    );
}

/// The message `Study::load` gives for the study edited by `edit`.
fn refusal(dir: &Path, edit: impl Fn(String) -> String) -> String {
    let path = study_file(dir, "typo.json", edit);
    match Study::load(&path, Limits::default()) {
        Ok(_) => panic!("the study was accepted"),
        Err(error) => error.to_string().replace(&format!("{}: ", path.display()), "FILE: "),
    }
}

/// Each case: the text replaced in [`STUDY`], its replacement, and the message (the study
/// file's path written `FILE`).
type Typo = (&'static str, &'static str, String);

fn assert_refused(name: &str, cases: [Typo; 7]) {
    let dir = scratch(name);
    for (from, to, message) in cases {
        assert!(STUDY.contains(from), "{from}");
        assert_eq!(refusal(&dir, |s| s.replacen(from, to, 1)), message, "{from} -> {to}");
    }
}

#[test]
fn a_design_with_a_typo_is_refused_before_any_run_naming_the_culprit() {
    assert_refused(
        "sweep-design-typos",
        [
            (
                "\"controller.k_tilt\", \"values\"",
                "\"contrler.k_tilt\", \"values\"",
                "FILE: design: parameter 'contrler.k_tilt': no instance named 'contrler' (instances: plant, controller)".into(),
            ),
            (
                "\"controller.k_tilt_rate\"",
                "\"controller.k_tilt_rat\"",
                format!(
                    "FILE: design: parameter 'controller.k_tilt_rat': instance 'controller' ({}) has no variable 'k_tilt_rat'",
                    root().join("systems/../target/fmu/PDController.fmu").display()
                ),
            ),
            (
                "\"plant.noise_seed\"",
                "\"plant.theta\"",
                "FILE: seeds: 'plant.theta' is not a parameter (causality output)".into(),
            ),
            (
                "\"to\": -900",
                "\"to\": -300",
                "FILE: design: parameter 'controller.k_tilt_rate': empty range (from = to = -300)".into(),
            ),
            (
                "\"count\": 2 }\n    ]",
                "\"count\": 0 }\n    ]",
                "FILE: design: parameter 'controller.k_tilt_rate': count must be at least 1".into(),
            ),
            (
                "[0, -2967.3, -6000, -12000]",
                "[]",
                "FILE: design: parameter 'controller.k_tilt': no values".into(),
            ),
            (
                "\"count\": 2, \"first\"",
                "\"count\": 0, \"first\"",
                "FILE: seeds: count must be at least 1".into(),
            ),
        ],
    );
}

#[test]
fn a_metric_or_field_with_a_typo_is_refused_before_any_run_naming_the_culprit() {
    assert_refused(
        "sweep-metric-typos",
        [
            (
                "\"kind\": \"rms\"",
                "\"kind\": \"rsm\"",
                "FILE: metric 'rms_tilt': unknown kind 'rsm' (kinds: max_abs, rms, mean, min, max, final, any, first_time, fraction, settling_time)".into(),
            ),
            (
                "\"variable\": \"plant.p\" },",
                "\"variable\": \"plant.q\" },",
                format!(
                    "FILE: metric 'mean_p': instance 'plant' ({}) has no variable 'q'",
                    root().join("systems/../target/fmu/BalancingRobot.fmu").display()
                ),
            ),
            (
                "\"from\": 0.5, \"to\": 1.5",
                "\"from\": 0.5, \"to\": 2.5",
                "FILE: metric 'max_tilt': window 0.5 to 2.5 s is outside the run (0 to 2 s)".into(),
            ),
            (
                "\"stop_when\": \"plant.fallen\"",
                "\"stop_when\": \"plant.fallen >\"",
                "FILE: stop_when \"plant.fallen >\": expected instance.variable or abs(instance.variable), alone or followed by >, >=, <, <=, == or != and a number".into(),
            ),
            (
                "\"first\": 7",
                "\"first\": 2147483647",
                "FILE: parameter 'plant.noise_seed': 2147483648 is outside the range of an Integer variable (-2147483648 to 2147483647)".into(),
            ),
            (
                "\"stop_time\": 2.0",
                "\"stop_tme\": 2.0",
                "FILE: unknown field `stop_tme`, expected one of `system`, `start_time`, `stop_time`, `step_size`, \
                 `output_interval`, `parameters`, `design`, `seeds`, `metrics`, `stop_when`, `best`, `max_runs` at line 3 column 12 \
                 (line 3, column 12)"
                    .into(),
            ),
            (
                "[0, -2967.3, -6000, -12000]",
                "[0, true]",
                "FILE: parameter 'controller.k_tilt': a Real variable needs a number, not true/false".into(),
            ),
        ],
    );
}

/// A signal's field is varied like a parameter, named by the input the signal drives (the
/// push's time and amplitude in examples/push-limit*.json): each row is the `cosim run`
/// that the run's command (the sweep page's tooltip) makes with `--param`; a field the
/// signal's kind lacks is refused before any run.
#[test]
fn a_design_varies_a_signals_fields_as_the_run_command_sets_them() {
    let dir = scratch("sweep-signal");
    let study = format!(
        r#"{{ "system": "{}", "stop_time": 6.0,
  "design": {{ "kind": "grid", "parameters": [
    {{ "parameter": "plant.disturbance_force.time", "values": [4.0, 5.0] }},
    {{ "parameter": "plant.disturbance_force.amplitude", "values": [0.3, -20.0] }} ] }},
  "metrics": [{{ "name": "fell_at", "kind": "first_time", "when": "plant.fallen" }}],
  "stop_when": "plant.fallen" }}"#,
        root().join("systems/robot-push.json").display()
    );
    std::fs::write(dir.join("push.json"), &study).unwrap();
    sweep(&dir, &["push.json", "-o", "push.csv"]);
    let rows = SweepTable::read(&dir.join("push.csv")).unwrap();
    let fell_at = rows.column("fell_at").unwrap();
    // 0.3 N for 0.1 s is recovered; 20 N backwards (2 N·s) tips it over within 0.5 s.
    assert!(fell_at[0].is_nan() && fell_at[2].is_nan(), "{fell_at:?}");
    assert!(
        (4.0..4.5).contains(&fell_at[1]) && (5.0..5.5).contains(&fell_at[3]),
        "{fell_at:?}"
    );
    let loaded = Study::load(&dir.join("push.json"), Limits::default()).unwrap();
    for index in [1, 3] {
        let arguments = loaded.run_command(index);
        assert!(
            arguments.iter().any(|a| a.starts_with("plant.disturbance_force.time=")),
            "{arguments:?}"
        );
        let csv = dir.join(format!("run{index}.csv"));
        run(cosim_command()
            .arg("run")
            .args(&arguments)
            .args(["--no-plot", "-o"])
            .arg(&csv)
            .current_dir(&dir));
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let fallen = header.iter().position(|h| *h == "plant.fallen").unwrap();
        let first = lines
            .map(|line| line.split(',').collect::<Vec<_>>())
            .find(|row| row[fallen].parse::<f64>().unwrap() != 0.0)
            .map(|row| row[0].parse::<f64>().unwrap());
        assert_eq!(first, Some(fell_at[index]), "run {index}: {arguments:?}");
    }
    std::fs::write(dir.join("typo.json"), study.replace(".amplitude", ".amplitud")).unwrap();
    let refused = Study::load(&dir.join("typo.json"), Limits::default())
        .err()
        .unwrap()
        .to_string();
    assert_eq!(
        refused,
        format!(
            "{}: design: parameter 'plant.disturbance_force.amplitud': the pulse signal into plant.disturbance_force has no field 'amplitud' (fields: time, duration, amplitude, offset)",
            dir.join("typo.json").display()
        )
    );
}

#[test]
fn a_refused_study_writes_no_output_and_says_why() {
    let dir = scratch("sweep-refused");
    let study = study_file(&dir, "study.json", |s| {
        s.replace(
            "\"best\": { \"metric\": \"rms_tilt\" }",
            "\"best\": { \"metric\": \"rms\" }",
        )
    });
    let out = cosim_command()
        .args(["sweep", study.to_str().unwrap(), "-o", "out.csv"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr),
        format!(
            "cosim: error: {}: best: no metric 'rms' (metrics: fell, time_to_fall, rms_tilt, max_tilt, mean_p, final_p, saturated, settled)\n",
            study.display()
        )
    );
    assert!(!dir.join("out.csv").exists());
}

/// Any system, not only the robot: a gain of a constant input, one run of which fails.
#[test]
fn a_failed_run_is_a_row_with_its_error_and_the_others_go_on() {
    let dir = scratch("sweep-failing");
    let system = serde_json::json!({
        "fmus": [{ "path": packed_fmu_tests::master::gain(), "name": "g" }],
        "signals": [{ "to": "g.u", "kind": "constant", "value": 0.5 }],
        "stop_time": 1.0,
        "step_size": 0.1,
    });
    std::fs::write(dir.join("gain.json"), system.to_string()).unwrap();
    let study = r#"{ "system": "gain.json",
        "design": { "kind": "list", "parameters": ["g.error_time", "g.k"], "points": [[-1, 2], [0.25, 2], [-1, 3]] },
        "metrics": [{ "name": "y_final", "kind": "final", "variable": "g.y" },
                    { "name": "y_max", "kind": "max", "variable": "g.y", "to": 0.5 }] }"#;
    std::fs::write(dir.join("study.json"), study).unwrap();
    let summary = sweep(&dir, &["study.json", "--jobs", "2"]);
    let csv = std::fs::read_to_string(dir.join("study.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows[0], "run,g.error_time,g.k,y_final,y_max,error");
    assert_eq!(rows[1], "0,-1.0,2.0,1.0,1.0,");
    assert!(
        rows[2].starts_with("1,0.25,2.0,,,\"instance 'g': fmi2DoStep failed with Error at t = 0.2"),
        "{}",
        rows[2]
    );
    assert_eq!(rows[3], "2,-1.0,3.0,1.5,1.5,");
    assert!(
        summary.contains("failed: 1 of 3 runs\n  first failure, run 1: instance 'g': fmi2DoStep failed"),
        "{summary}"
    );
}

#[test]
fn plot_sweep_draws_a_heat_map_a_line_and_a_histogram() {
    let dir = scratch("sweep-plot");
    let study = study_file(&dir, "study.json", |s| s);
    sweep(&dir, &[study.to_str().unwrap(), "-o", "sweep.csv"]);
    let charts: [&[&str]; 3] = [
        &["--x", "controller.k_tilt", "--y", "controller.k_tilt_rate", "-o", "map"],
        &["--x", "controller.k_tilt", "-o", "line"],
        &["-o", "histogram"],
    ];
    for args in charts {
        run(cosim_command()
            .args(["plot-sweep", "sweep.csv", "--metric", "rms_tilt"])
            .args(args)
            .current_dir(&dir));
        let stem = args[args.len() - 1];
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[1..4], b"PNG", "{stem}");
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains("rms_tilt"), "{stem}");
    }
    let out = cosim_command()
        .args(["plot-sweep", "sweep.csv", "--metric", "rms", "-o", "x"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(
        String::from_utf8_lossy(&out.stderr).starts_with("cosim: error: sweep.csv: no column 'rms' (columns: run, "),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn dask_on_a_local_cluster_gives_the_local_rows_and_survives_a_failing_task() {
    let dir = scratch("sweep-dask");
    let study = study_file(&dir, "study.json", |s| s);
    run(std::process::Command::new(python())
        .arg(root().join("scripts/test_dask_sweep.py"))
        .arg("--cosim")
        .arg(packed_fmu_tests::cosim_binary())
        .arg("--study")
        .arg(&study)
        .arg("--dir")
        .arg(&dir));
}

/// The design of [`STUDY`] replaced by `design` (its JSON), with extra top-level `fields`.
fn with_design(design: &str, fields: &str) -> impl Fn(String) -> String {
    move |study: String| {
        let start = study.find("\"design\"").unwrap();
        let end = study.find("\"seeds\"").unwrap();
        format!("{}\"design\": {design},\n  {fields}{}", &study[..start], &study[end..])
    }
}

#[test]
fn a_design_is_counted_before_it_is_built_and_refused_above_the_limit() {
    let dir = scratch("sweep-design-limits");
    let axis = |name: &str| format!("{{ \"parameter\": \"{name}\", \"from\": 1, \"to\": 1000, \"count\": 1000 }}");
    let cube = format!(
        "{{ \"kind\": \"grid\", \"parameters\": [{}, {}, {}] }}",
        axis("plant.M"),
        axis("plant.m"),
        axis("plant.l")
    );
    assert_eq!(
        refusal(&dir, with_design(&cube, "")),
        "FILE: 2000000000 runs are more than the limit of 100000000 (set \"max_runs\" in the study to allow more)"
    );
    let allowed = study_file(
        &dir,
        "allowed.json",
        with_design(&cube, "\"max_runs\": 2000000000,\n  "),
    );
    let study = Study::load(&allowed, Limits::default()).unwrap();
    assert_eq!(study.runs(), 2_000_000_000);
    assert_eq!(study.values(1_999_999_999), [1000.0, 1000.0, 1000.0, 8.0]);
    assert_eq!(study.values(2 * 1_002_003 + 1), [2.0, 3.0, 4.0, 8.0]);
    let sample = |kind: &str, count: &str| {
        format!(
            "{{ \"kind\": \"{kind}\", \"count\": {count}, \"seed\": 1, \"parameters\": [{{ \"parameter\": \"plant.M\", \"from\": 0.1, \"to\": 1 }}] }}"
        )
    };
    assert_eq!(
        refusal(
            &dir,
            with_design(&sample("latin-hypercube", "18446744073709551615"), "")
        ),
        "FILE: design: a Latin hypercube of 18446744073709551615 points is more than the 10000000 it may have (it is built in memory; use several with different seeds)"
    );
    assert_eq!(
        refusal(&dir, with_design(&sample("random", "1000000000000"), "")),
        "FILE: 2000000000000 runs are more than the limit of 100000000 (set \"max_runs\" in the study to allow more)"
    );
    let huge = "{ \"kind\": \"grid\", \"parameters\": [{ \"parameter\": \"plant.M\", \"from\": -1.7e308, \"to\": 1.7e308, \"count\": 3 }] }";
    assert_eq!(
        refusal(&dir, with_design(huge, "")),
        "FILE: design: parameter 'plant.M': the range from -1.7e308 to 1.7e308 is wider than a number can hold"
    );
}
