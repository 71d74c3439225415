//! The view in a real browser: Debian's headless Chromium, driven by
//! `scripts/view_browser.py` over WebDriver, opens the page of a robot run with no network,
//! and these tests check what a person would: no console errors and nothing fetched; an
//! upright robot at t = 0; the drawn body at the CSV's θ after a seek; play advances the
//! time; a plot click, the buttons and the keys move it; a fallen run looks fallen; the screenshots
//! (kept under `target/view-browser/` as CI artefacts) are not empty. Without chromium
//! and chromedriver the tests fail and say how to install them.

use packed_fmu_tests::view::{ViewedRun, robot_run, sweep_page_data, swept_study};
use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

/// `target/view-browser/` (under `CARGO_TARGET_DIR` when set): the screenshots.
fn screenshot_dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| packed_fmu_tests::root().join("target"));
    let dir = target.join("view-browser");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Opens the run's page, seeks to `seek` s; the script's report, screenshots `<name>.png`
/// (after the seek) and `<name>-end.png` (at the end).
fn in_browser(run: &ViewedRun, seek: f64, name: &str) -> Value {
    let page = run.dir.join("run.html");
    browse(
        "view_browser.py",
        &[page.to_str().unwrap(), "--seek", &seek.to_string()],
        name,
    )
}

/// `python3 scripts/SCRIPT ARGS --screenshot <name>.png`: its report, checked for an
/// empty console and nothing fetched.
fn browse(script: &str, args: &[&str], name: &str) -> Value {
    let script = packed_fmu_tests::root().join("scripts").join(script);
    let screenshot = screenshot_dir().join(format!("{name}.png"));
    let out = Command::new("python3")
        .arg(&script)
        .args(args)
        .arg("--screenshot")
        .arg(&screenshot)
        .output()
        .expect("python3 starts");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{} failed:\n{stderr}", script.display());
    let report: Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {stderr}"));
    assert_eq!(report["console"], serde_json::json!([]), "the browser's console");
    assert_eq!(report["resources"], serde_json::json!([]), "the page fetched nothing");
    report
}

fn number(state: &Value, key: &str) -> f64 {
    state[key].as_f64().unwrap_or_else(|| panic!("{key} in {state}"))
}

/// An RGB screenshot: width, height, pixels.
struct Screenshot {
    width: usize,
    height: usize,
    rgb: Vec<[u8; 3]>,
}

fn screenshot(name: &str) -> Screenshot {
    let file = std::fs::File::open(screenshot_dir().join(name)).expect("the screenshot was saved");
    let mut reader = png::Decoder::new(file).read_info().expect("a PNG");
    let mut buffer = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buffer).expect("one frame");
    let channels = info.color_type.samples();
    assert!(channels >= 3 && info.bit_depth == png::BitDepth::Eight, "{info:?}");
    let rgb = buffer[..info.buffer_size()]
        .chunks(channels)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    Screenshot {
        width: info.width as usize,
        height: info.height as usize,
        rgb,
    }
}

impl Screenshot {
    /// The pixel at a point of the window given in CSS pixels (the browser draws at 1:1).
    fn at(&self, point: &Value) -> [u8; 3] {
        let (x, y) = (number(point, "x") as usize, number(point, "y") as usize);
        self.rgb[y * self.width + x]
    }

    fn distinct_colours(&self) -> usize {
        let mut colours = self.rgb.clone();
        colours.sort_unstable();
        colours.dedup();
        colours.len()
    }
}

/// `#rrggbb` as RGB.
fn colour(hex: &Value) -> [u8; 3] {
    let hex = hex.as_str().expect("a colour");
    let byte = |i: usize| u8::from_str_radix(&hex[1 + 2 * i..3 + 2 * i], 16).unwrap();
    [byte(0), byte(1), byte(2)]
}

/// The page drew the body where state() says, in the body's colour, on the sky's.
fn assert_drawn(shot: &Screenshot, state: &Value) {
    assert_not_empty(shot);
    assert_eq!(
        shot.at(&state["bodyProbe"]),
        colour(&state["bodyColour"]),
        "inside the body"
    );
    assert_eq!(shot.at(&state["skyProbe"]), colour(&state["skyColour"]), "the sky");
}

/// A full window with more than a few colours in it.
fn assert_not_empty(shot: &Screenshot) {
    assert!(
        shot.width >= 1000 && shot.height >= 900,
        "{}x{}",
        shot.width,
        shot.height
    );
    assert!(
        shot.distinct_colours() > 50,
        "{} colours: an empty page?",
        shot.distinct_colours()
    );
}

#[test]
fn the_default_run_plays_seeks_and_is_drawn_to_scale() {
    let run = robot_run("browser-default", &[]);
    let peak = run.peak_tilt_row();
    let (time, theta) = (run.column("time"), run.column("plant.theta"));
    let report = in_browser(&run, time[peak], "default");
    let start = &report["start"];
    assert_eq!((number(start, "time"), start["fallen"].as_bool()), (0.0, Some(false)));
    assert_eq!(theta[0], 0.0);
    assert!(number(start, "bodyAngle").abs() < 1e-12, "upright at t = 0: {start}");
    // The largest tilt of the run (a peak the decimation keeps), drawn at its angle and
    // with the centre of mass l from the axle.
    let seeked = &report["afterSeek"];
    assert_eq!(number(seeked, "theta"), theta[peak]);
    assert!((number(seeked, "bodyAngle") - theta[peak]).abs() < 1e-9, "{seeked}");
    assert!((number(seeked, "axleToCentreOfMass") - 0.3).abs() < 1e-9, "{seeked}");
    assert!(
        number(seeked, "frames") < number(seeked, "rows"),
        "a 10 s run at 1 ms is decimated"
    );
    assert_drawn(&screenshot("default.png"), seeked);
    // Play for 0.6 s at 1x: the time moves on, and stays where the pause left it.
    let (playing, paused) = (&report["playing"], &report["paused"]);
    assert_eq!(playing["playing"].as_bool(), Some(true));
    assert!(number(playing, "time") > 0.2, "{playing}");
    assert_eq!(paused["playing"].as_bool(), Some(false));
    assert!(number(paused, "time") >= number(playing, "time"));
    // A click in the middle of the first plot goes to the middle of the run.
    let clicked = number(&report["afterPlotClick"], "time");
    assert!((3.0..7.0).contains(&clicked), "{clicked}");
    let frames = number(seeked, "frames");
    assert_eq!(number(&report["afterEnd"], "frame"), frames - 1.0);
    assert_eq!(number(&report["afterArrowLeft"], "frame"), frames - 2.0);
    assert_eq!(number(&report["afterForward"], "frame"), frames - 1.0);
    assert_eq!(number(&report["afterFaster"], "speed"), 2.0, "] from 1x");
}

#[test]
fn a_fallen_run_shows_its_tilt_and_looks_fallen() {
    let run = robot_run(
        "browser-fallen",
        &[
            "--stop",
            "1.5",
            "--param",
            "plant.motor_enabled=false",
            "--param",
            "plant.theta0=0.05",
        ],
    );
    let (time, theta) = (run.column("time"), run.column("plant.theta"));
    let row = (0..theta.len())
        .min_by(|&a, &b| (theta[a] - 0.3).abs().total_cmp(&(theta[b] - 0.3).abs()))
        .unwrap();
    assert!(
        (theta[row] - 0.3).abs() < 0.01,
        "the run passes 0.3 rad: {}",
        theta[row]
    );
    let report = in_browser(&run, time[row], "fallen");
    let seeked = &report["afterSeek"];
    assert!((number(seeked, "bodyAngle") - theta[row]).abs() < 1e-9, "{seeked}");
    assert_eq!(seeked["fallen"].as_bool(), Some(false));
    let end = &report["afterEnd"];
    assert_eq!(end["fallen"].as_bool(), Some(true), "{end}");
    assert_eq!(end["fallenBannerShown"].as_bool(), Some(true), "{end}");
    assert_ne!(
        end["bodyColour"], seeked["bodyColour"],
        "a fallen body has its own colour"
    );
    let fell_at = run
        .column("plant.fallen")
        .iter()
        .position(|&f| f != 0.0)
        .map(|r| time[r]);
    assert_eq!(end["headline"]["fellAt"].as_f64(), fell_at);
    // θ is frozen from the fall on: its largest value is first reached then.
    assert_eq!(end["headline"]["maxAbsThetaAt"].as_f64(), fell_at);
    assert_drawn(&screenshot("fallen-end.png"), end);
}

#[test]
fn a_sweeps_view_draws_every_run_and_its_tooltip_gives_the_command() {
    let swept = swept_study("browser-sweep", &["--runs", "5"]);
    let page = swept.dir.join("s.html");
    let report = browse("sweep_browser.py", &[page.to_str().unwrap(), "--hover", "5"], "sweep");
    let data = sweep_page_data(&swept.html);
    let (start, hovered) = (&report["start"], &report["hovered"]);
    let runs = swept.rows.column("run").unwrap();
    assert_eq!(number(start, "runs"), runs.len() as f64);
    assert_eq!(number(start, "cells"), runs.len() as f64, "one drawn cell per run");
    let cells = start["drawnCells"].as_array().unwrap();
    let mut drawn: Vec<f64> = cells.iter().map(|c| number(c, "run")).collect();
    drawn.sort_by(f64::total_cmp);
    assert_eq!(drawn, runs, "every run drawn once");
    let fallen = swept
        .rows
        .column("stopped_at")
        .unwrap()
        .iter()
        .filter(|s| s.is_finite())
        .count();
    assert_eq!(
        cells.iter().filter(|c| c["fallen"] == Value::Bool(true)).count(),
        fallen
    );
    assert!(fallen > 0, "the study has runs that fall");
    assert_eq!(start["tooltip"]["shown"], Value::Bool(false));
    // The mouse on run 5's cell: its tooltip, with the command the page has for run 5.
    let tooltip = &hovered["tooltip"];
    assert_eq!(
        (tooltip["shown"].as_bool(), tooltip["run"].as_f64()),
        (Some(true), Some(5.0)),
        "{tooltip}"
    );
    let command = data["runs"][5]["command"].as_str().unwrap();
    assert!(command.ends_with("--no-plot --view -o s-runs/run-5.csv"), "{command}");
    assert_eq!(tooltip["command"].as_str(), Some(command));
    assert!(
        tooltip["text"].as_str().unwrap().contains("s-runs/run-5.html"),
        "{tooltip}"
    );
    // Each cell the tooltip leaves visible is drawn in its colour.
    let shot = screenshot("sweep.png");
    assert_not_empty(&shot);
    let covered = |p: &Value| {
        let b = &tooltip["box"];
        let (x, y) = (number(p, "x"), number(p, "y"));
        number(b, "left") <= x && x <= number(b, "right") && number(b, "top") <= y && y <= number(b, "bottom")
    };
    let visible: Vec<&Value> = cells.iter().filter(|c| !covered(&c["probe"])).collect();
    assert!(
        visible.len() >= cells.len() / 2,
        "{} of {} cells visible",
        visible.len(),
        cells.len()
    );
    for cell in visible {
        assert_eq!(shot.at(&cell["probe"]), colour(&cell["colour"]), "{cell}");
    }
    // A click opens the run's view, which --runs 5 wrote.
    let opened = &report["opened"];
    assert!(
        opened["url"].as_str().unwrap().ends_with("/s-runs/run-5.html"),
        "{opened}"
    );
    assert!(number(opened, "rows") > 1000.0, "{opened}");
    assert_eq!(report["openedConsole"], serde_json::json!([]));
}

/// Names that run script if a page puts them in as HTML (each sets `window.pwned` to
/// say which one did), or blank the page if they end or comment out its data element.
const IMG: &str = r#"<img src=x onerror="document['title']='PWNED';window['pwned']='instance'">"#;
const SVG: &str = "<svg onload=window['pwned']='controller'>";
const VARIABLE: &str = "<img src=y onerror=window['pwned']='variable'>";
const METRIC: &str = "<img src=z onerror=window['pwned']='metric'>";
const COMMENT: &str = "<!--<script>";

/// The plant FMU with its parameter `noise_seed` renamed to [`VARIABLE`] (the FMU checks
/// only the GUID, so it runs as before).
fn plant_with_a_hostile_parameter(dir: &std::path::Path) -> PathBuf {
    use std::io::Read;
    let packed = packed_fmu_tests::packed_path("BalancingRobot.fmu");
    let mut archive = zip::ZipArchive::new(std::fs::File::open(packed).unwrap()).unwrap();
    let mut entries = Vec::new();
    for index in 0..archive.len() {
        let mut entry = archive.by_index(index).unwrap();
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes).unwrap();
        entries.push((entry.name().to_string(), bytes));
    }
    let xml = &mut entries
        .iter_mut()
        .find(|(name, _)| name == "modelDescription.xml")
        .unwrap()
        .1;
    let text = String::from_utf8(xml.clone()).unwrap();
    let escaped = VARIABLE.replace('<', "&lt;").replace('>', "&gt;");
    *xml = text
        .replace("name=\"noise_seed\"", &format!("name=\"{escaped}\""))
        .into_bytes();
    let path = dir.join("hostile.fmu");
    let entries: Vec<(&str, &[u8])> = entries.iter().map(|(n, b)| (n.as_str(), &b[..])).collect();
    system_description::test_models::write_zip(&path, &entries);
    path
}

/// The robot's system with the plant named [`IMG`], the controller [`SVG`] and the plant's
/// FMU [`plant_with_a_hostile_parameter`], in `dir/system.json`.
fn hostile_system(dir: &std::path::Path) -> PathBuf {
    let system = serde_json::json!({
        "fmus": [
            { "path": plant_with_a_hostile_parameter(dir), "name": IMG },
            { "path": packed_fmu_tests::packed_path("PDController.fmu"), "name": SVG },
        ],
        "connections": [
            { "from": IMG, "to": SVG },
            { "from": format!("{SVG}.motor_command"), "to": format!("{IMG}.motor_command") },
        ],
        "stop_time": 0.5,
        "step_size": 0.001,
        "algorithm": "gauss-seidel",
        "order": [IMG, SVG],
    });
    let path = dir.join("system.json");
    std::fs::write(&path, system.to_string()).unwrap();
    path
}

/// `hostile_browser.py` on `page`: the page's script ran (its view object is `view`),
/// nothing of the data ran as script or made an element; the page's text.
fn assert_inert(page: &std::path::Path, view: &str, name: &str) -> Value {
    let report = browse("hostile_browser.py", &[page.to_str().unwrap(), "--wait", "0.5"], name);
    assert_eq!(report["view"].as_str(), Some(view), "the page's script ran: {report}");
    assert_eq!(report["pwned"], Value::Null, "a name ran as script: {report}");
    assert!(!report["title"].as_str().unwrap().contains("PWNED"), "{report}");
    assert_eq!(
        report["elements"].as_u64(),
        Some(0),
        "a name became an element: {report}"
    );
    assert_not_empty(&screenshot(&format!("{name}.png")));
    report
}

#[test]
fn hostile_names_are_shown_as_text_and_never_run() {
    let dir = packed_fmu_tests::master::temp_dir("browser-hostile");
    let system = hostile_system(&dir);
    let csv = format!("{COMMENT}run.csv");
    let (ok, _, stderr) = packed_fmu_tests::master::run_cosim(
        &["run", system.to_str().unwrap(), "--view", "--no-plot", "-o", &csv],
        &dir,
    );
    assert!(ok, "{stderr}");
    let report = assert_inert(&dir.join(format!("{COMMENT}run.html")), "run", "hostile-run");
    let text = report["text"].as_str().unwrap();
    for shown in [
        csv.as_str(),
        &format!("plant ({IMG})"),
        &format!("controller ({SVG})"),
        VARIABLE,
    ] {
        assert!(text.contains(shown), "{shown} is on the page as text: {text}");
    }
    assert_eq!(report["title"].as_str(), Some(format!("cosim view: {csv}").as_str()));

    let study = serde_json::json!({
        "system": system,
        "stop_time": 0.2,
        "design": { "kind": "list", "parameters": [format!("{SVG}.k_tilt")], "points": [[-2967.3], [-6000]] },
        "metrics": [
            { "name": METRIC, "kind": "max_abs", "variable": format!("{IMG}.theta") },
            { "name": COMMENT, "kind": "final", "variable": format!("{IMG}.p") },
        ],
    });
    let study_file = format!("{COMMENT}study.json");
    std::fs::write(dir.join(&study_file), study.to_string()).unwrap();
    for args in [
        vec!["sweep", study_file.as_str(), "-o", "s.csv", "--jobs", "1"],
        vec!["view-sweep", "s.csv", "--study", study_file.as_str()],
    ] {
        let (ok, _, stderr) = packed_fmu_tests::master::run_cosim(&args, &dir);
        assert!(ok, "{args:?}: {stderr}");
    }
    let report = assert_inert(&dir.join("s.html"), "sweep", "hostile-sweep");
    assert!(report["text"].as_str().unwrap().contains(&study_file), "{report}");
    let tooltip = report["tooltip"]["text"].as_str().unwrap();
    for shown in [METRIC, COMMENT, &format!("{SVG}.k_tilt")] {
        assert!(tooltip.contains(shown), "{shown} in the tooltip: {tooltip}");
    }
}
