//! The view in a real browser: Debian's headless Chromium, driven by
//! `scripts/view_browser.py` over WebDriver, opens the page of a robot run with no network,
//! and these tests check what a person would: no console errors and nothing fetched; an
//! upright robot at t = 0; the drawn body at the CSV's θ after a seek; play advances the
//! time; a plot click, the buttons and the keys move it; a fallen run looks fallen; the screenshots
//! (kept under `target/view-browser/` as CI artefacts) are not empty. Without chromium
//! and chromedriver the tests fail and say how to install them.

use packed_fmu_tests::view::{ViewedRun, numbers, robot_run, sweep_page_data, swept_study, swept_study_of};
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
    let value = match key.parse::<usize>() {
        Ok(index) => &state[index],
        Err(_) => &state[key],
    };
    value.as_f64().unwrap_or_else(|| panic!("{key} in {state}"))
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
    // The exports: a PNG of the frame and a WebM of a second of playing.
    let (png, video) = (&report["png"], &report["video"]);
    assert_eq!(png["type"].as_str(), Some("image/png"), "{png}");
    assert_eq!(
        png["head"],
        serde_json::json!([137, 80, 78, 71, 13, 10, 26, 10]),
        "a PNG's signature"
    );
    assert!(number(png, "size") > 10_000.0, "{png}");
    assert_eq!(report["recording"]["recording"].as_bool(), Some(true));
    assert!(video["type"].as_str().unwrap().starts_with("video/webm"), "{video}");
    assert_eq!(
        numbers(&video["head"])[..4],
        [26.0, 69.0, 223.0, 163.0],
        "WebM's EBML header 1A 45 DF A3: {video}"
    );
    // More than its header: at least the first frame (a loaded machine encodes fewer).
    assert!(number(video, "size") > 2_000.0, "{video}");
    // Every plot's axes, the tilt's ±0.04 rad included, have 3 to 7 labelled ticks.
    for plot in seeked["plots"].as_array().unwrap() {
        for labels in [&plot["ticks"]["y"], &plot["ticks"]["time"]] {
            assert_labels(labels, &format!("{plot}"));
        }
    }
    let tilt = &seeked["plots"][0];
    assert_eq!(tilt["title"].as_str(), Some("tilt θ, rad"));
    assert!(tilt["ticks"]["y"].as_array().unwrap().len() >= 3, "{tilt}");
    let ranges = report["ticks"].as_array().unwrap();
    assert_eq!(ranges.len(), 11 * 5 * 4, "every range was asked for");
    for entry in ranges {
        assert_nice_ticks(entry);
    }
}

/// 3 to 7 labels, each a number, distinct, equally spaced, none of them "-0".
fn assert_labels(labels: &Value, context: &str) -> Vec<f64> {
    let labels: Vec<&str> = labels.as_array().unwrap().iter().map(|l| l.as_str().unwrap()).collect();
    assert!((3..=7).contains(&labels.len()), "{labels:?}: {context}");
    let values: Vec<f64> = labels
        .iter()
        .map(|l| {
            l.trim_end_matches(" s")
                .parse()
                .unwrap_or_else(|_| panic!("{l:?} is a number: {context}"))
        })
        .collect();
    let step = values[1] - values[0];
    for (pair, label) in values.windows(2).zip(&labels[1..]) {
        assert!(((pair[1] - pair[0]) / step - 1.0).abs() < 1e-6, "{labels:?}: {context}");
        assert!(*label != "-0", "{labels:?}");
    }
    values
}

/// The ticks of one range: 3 to 7 inside it, at the multiples of a step of 1, 2, 2.5 or 5
/// times a power of ten, each label reading back as its value.
fn assert_nice_ticks(entry: &Value) {
    let (low, high) = (number(&entry["range"], "0"), number(&entry["range"], "1"));
    let ticks = &entry["ticks"];
    let step = number(ticks, "step");
    let values = numbers(&ticks["values"]);
    let mantissa = step / 10f64.powf(step.log10().floor());
    assert!(
        [1.0, 2.0, 2.5, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9),
        "{step}: {entry}"
    );
    let parsed = assert_labels(&ticks["labels"], &entry.to_string());
    assert_eq!(parsed.len(), values.len());
    for (value, read) in values.iter().zip(&parsed) {
        assert!(*value >= low - 1e-9 * step && *value <= high + 1e-9 * step, "{entry}");
        assert!(
            ((value / step).round() - value / step).abs() < 1e-6,
            "a multiple of the step: {entry}"
        );
        assert!((read - value).abs() <= 1e-6 * step, "{read} reads as {value}: {entry}");
    }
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
    assert_eq!(
        end["readout"].as_str(),
        Some(fall_readout(&run, fell_at.unwrap()).as_str())
    );
    assert_eq!(seeked["readout"].as_str(), Some(""), "no readout before the fall");
}

/// The readout of the run's last row, from the CSV and the plant's and controller's
/// default parameters (GP2D120 curve, 12-bit ADC at 5 V, command limit 127).
fn fall_readout(run: &ViewedRun, fell_at: f64) -> String {
    let last = |name: &str| *run.column(name).last().unwrap();
    let distance = |counts: f64| {
        let volts = counts * 5.0 / 4095.0;
        if volts > 0.055 {
            0.1038 / (volts - 0.055)
        } else {
            f64::INFINITY
        }
    };
    let out: Vec<&str> = ["front_left", "front_right", "back_left", "back_right"]
        .into_iter()
        .filter(|side| distance(last(&format!("plant.ir_{side}"))) > 1.0)
        .collect();
    assert_eq!(out.len(), 4, "the fallen robot's sensors see past the floor");
    let command = last("controller.motor_command");
    let limit = if command.abs() >= 127.0 {
        ", at its limit ±127"
    } else {
        ""
    };
    format!(
        "Fallen at t = {fell_at:.3} s: the robot lies on the floor. IR sensors out of range (beyond 1 m, read as 1 m by \
         the controller): front left, front right, back left, back right. The controller still runs: estimate {:.4} rad, \
         command {}{command:.1}{limit}; with every IR sensor out of range, front − back is 0, so the IR tilt is 0 and the \
         command comes from the controller's other terms (position, speed, integrals, inertial sensors).",
        last("controller.tilt_estimate"),
        if command > 0.0 { "+" } else { "" },
    )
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
    let ring = &start["defaultPoint"];
    let on_ring = |p: &Value| {
        (number(p, "x") - number(ring, "x")).hypot(number(p, "y") - number(ring, "y")) <= number(ring, "radius") + 4.0
    };
    let visible: Vec<&Value> = cells
        .iter()
        .filter(|c| !covered(&c["probe"]) && !on_ring(&c["probe"]))
        .collect();
    assert!(
        visible.len() >= cells.len() / 2,
        "{} of {} cells visible",
        visible.len(),
        cells.len()
    );
    for cell in visible {
        assert_eq!(shot.at(&cell["probe"]), colour(&cell["colour"]), "{cell}");
    }
    assert_colours(&swept, start, &report["log"]);
    assert_line_to_scale(&swept, &report["line"]);
    assert_default_point(start, &["controller.k_tilt", "controller.k_tilt_rate"]);
    assert_pinned_copied_and_opened(&swept, &report, command);
}

/// A click pins the tooltip; its button copies the command, which runs as printed (its
/// folder made anew); its link opens the run's view, which --runs 5 wrote and which links
/// back to the sweep's page.
fn assert_pinned_copied_and_opened(swept: &packed_fmu_tests::view::SweptStudy, report: &Value, command: &str) {
    let pinned = &report["pinned"]["tooltip"];
    assert_eq!(
        (pinned["pinned"].as_bool(), pinned["run"].as_f64()),
        (Some(true), Some(5.0)),
        "{pinned}"
    );
    let copied = &report["copied"];
    assert_eq!(
        (copied["text"].as_str(), copied["result"].as_str()),
        (Some(command), Some("copied")),
        "{copied}"
    );
    let opened = &report["opened"];
    assert!(
        opened["url"].as_str().unwrap().ends_with("/s-runs/run-5.html"),
        "{opened}"
    );
    assert!(number(opened, "rows") > 1000.0, "{opened}");
    assert_eq!(opened["sweepLink"].as_str(), Some("../s.html"));
    assert_eq!(report["openedConsole"], serde_json::json!([]));
    std::fs::remove_dir_all(swept.dir.join("s-runs")).unwrap();
    let cosim = packed_fmu_tests::cosim_binary();
    let path = std::env::join_paths(
        std::iter::once(cosim.parent().unwrap().to_path_buf())
            .chain(std::env::split_paths(&std::env::var_os("PATH").unwrap())),
    )
    .unwrap();
    let out = Command::new("sh")
        .args(["-c", copied["text"].as_str().unwrap()])
        .env("PATH", path)
        .current_dir(&swept.dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let rerun = cosim::csv::Table::read(&swept.dir.join("s-runs/run-5.csv")).unwrap_or_else(|e| panic!("{e}"));
    assert!(rerun.columns[0].len() > 1000);
    assert!(swept.dir.join("s-runs/run-5.html").is_file());
}

/// The start value of a parameter in a packed FMU's model description.
fn start_value(fmu: &str, name: &str) -> f64 {
    let fmu = cosim::fmu::Fmu::open(&packed_fmu_tests::packed_path(fmu)).unwrap();
    let variable = fmu.description.variable(name).unwrap_or_else(|| panic!("{name}"));
    variable.start.as_deref().unwrap().parse().unwrap()
}

#[test]
fn two_runs_are_compared_and_the_base_is_magnified() {
    let first = robot_run("browser-compare-a", &["--stop", "2"]);
    let second = robot_run(
        "browser-compare-b",
        &["--stop", "2", "--param", "controller.k_tilt=-5000"],
    );
    let other = second.dir.join("run.csv");
    let args = [
        "view",
        "run.csv",
        other.to_str().unwrap(),
        "--param-of",
        "2:controller.k_tilt=-5000",
        "-o",
        "compare.html",
    ];
    let (ok, _, stderr) = packed_fmu_tests::master::run_cosim(&args, &first.dir);
    assert!(ok, "{stderr}");
    let page = first.dir.join("compare.html");
    let report = browse(
        "compare_browser.py",
        &[page.to_str().unwrap(), "--seek", "1"],
        "compare",
    );
    let (seeked, zoomed) = (&report["afterSeek"], &report["zoomed"]);
    // The legend names what differs: the tilt gain, the system's default for the first run.
    let default = start_value("PDController.fmu", "k_tilt");
    let labels = serde_json::json!([
        format!("run.csv: controller.k_tilt = {default}"),
        format!("{}: controller.k_tilt = -5000 (translucent robot)", other.display()),
    ]);
    assert_eq!(seeked["runLabels"], labels);
    // The second robot is drawn at its own θ at the same time.
    let compared = &seeked["compared"][0];
    let (time, theta) = (second.column("time"), second.column("plant.theta"));
    let row = time.iter().rposition(|&t| t <= 1.0).unwrap();
    assert_eq!(number(compared, "theta"), theta[row], "{compared}");
    assert_ne!(theta[row], first.column("plant.theta")[row], "the runs differ");
    // The inset: the base at a larger scale, on the axle, at the body's angle, its sensors
    // 2·ir_sensor_distance apart and drawn in their colour.
    let inset = &seeked["inset"];
    let magnified = number(inset, "pixelsPerMetre") / number(seeked, "pixelsPerMetre");
    assert!(magnified > 2.5, "{magnified}");
    assert_eq!(
        number(&inset["axle"], "x"),
        number(&inset["centre"], "x"),
        "the inset follows the robot"
    );
    assert!(
        (number(inset, "bodyAngle") - number(seeked, "theta")).abs() < 1e-9,
        "{inset}"
    );
    let (front, back) = (&inset["sensors"]["front"], &inset["sensors"]["back"]);
    let apart = (number(front, "x") - number(back, "x")).hypot(number(front, "y") - number(back, "y"));
    let expected = 2.0 * start_value("BalancingRobot.fmu", "ir_sensor_distance") * number(inset, "pixelsPerMetre");
    assert!((apart - expected).abs() < 1e-6, "{apart} px, {expected} expected");
    assert_eq!(inset["backlashShown"].as_bool(), Some(true));
    let shot = screenshot("compare.png");
    assert_not_empty(&shot);
    for sensor in [front, back] {
        // Inside the sensor's 10 × 8 px box, below the bar drawn through its middle.
        let probe = serde_json::json!({ "x": number(sensor, "x"), "y": number(sensor, "y") + 3.5 });
        assert_eq!(shot.at(&probe), colour(&inset["sensorColour"]), "{sensor}");
    }
    // Zoomed in twice: twice the pixels per metre, the body still at its angle.
    assert_eq!(number(zoomed, "zoom"), 2.0);
    assert!((number(zoomed, "pixelsPerMetre") / number(seeked, "pixelsPerMetre") - 2.0).abs() < 1e-12);
    assert!(
        (number(zoomed, "bodyAngle") - number(seeked, "theta")).abs() < 1e-9,
        "{zoomed}"
    );
}

/// The runs that stayed up span the whole ramp (its two ends: the least and the greatest
/// metric); the fallen ones have their own colour, none of the ramp's; the log scale moves
/// the colours in between, not the ends.
fn assert_colours(swept: &packed_fmu_tests::view::SweptStudy, linear: &Value, log: &Value) {
    let (runs, metric) = (
        swept.rows.column("run").unwrap(),
        swept.rows.column("max_tilt").unwrap(),
    );
    let stopped = swept.rows.column("stopped_at").unwrap();
    let up: Vec<usize> = (0..runs.len()).filter(|&r| stopped[r].is_nan()).collect();
    assert!(
        up.len() >= 4 && up.len() < runs.len(),
        "runs that stayed up and that fell"
    );
    let least = *up.iter().min_by(|&&a, &&b| metric[a].total_cmp(&metric[b])).unwrap();
    let most = *up.iter().max_by(|&&a, &&b| metric[a].total_cmp(&metric[b])).unwrap();
    let scale = &linear["colourScale"];
    assert_eq!(
        (number(scale, "min"), number(scale, "max")),
        (metric[least], metric[most])
    );
    assert_eq!(log["colourScale"]["log"].as_bool(), Some(true));
    let colour_of = |state: &Value, row: usize| {
        let cells = state["drawnCells"].as_array().unwrap();
        cells.iter().find(|c| number(c, "run") == runs[row]).unwrap()["colour"].clone()
    };
    let fallen = &linear["fallenColour"];
    for row in 0..runs.len() {
        let colour = colour_of(linear, row);
        assert_eq!(
            colour == *fallen,
            stopped[row].is_finite(),
            "run {}: {colour}",
            runs[row]
        );
    }
    for state in [linear, log] {
        assert_eq!(colour_of(state, least), "#440154");
        assert_eq!(colour_of(state, most), "#fde725");
    }
    assert!(
        up.iter().any(|&row| colour_of(linear, row) != colour_of(log, row)),
        "the log scale moves the colours in between"
    );
}

/// A line plot's dots are to scale along x: the gains 0, -2967.3 and -6000 are unevenly
/// spaced, and so are their dots.
fn assert_line_to_scale(swept: &packed_fmu_tests::view::SweptStudy, line: &Value) {
    assert_eq!(line["kind"].as_str(), Some("line"));
    let (runs, gains) = (
        swept.rows.column("run").unwrap(),
        swept.rows.column("controller.k_tilt").unwrap(),
    );
    let cells = line["drawnCells"].as_array().unwrap();
    let x_of = |gain: f64| {
        let row = (0..runs.len()).find(|&r| gains[r] == gain).unwrap();
        let cell = cells.iter().find(|c| number(c, "run") == runs[row]).unwrap();
        number(&cell["centre"], "x")
    };
    let share = (x_of(-2967.3) - x_of(-6000.0)) / (x_of(0.0) - x_of(-6000.0));
    assert!((share - 3032.7 / 6000.0).abs() < 0.002, "{share}");
    for labels in [&line["ticks"]["x"], &line["ticks"]["y"]] {
        assert_labels(labels, &line["ticks"].to_string());
    }
}

/// The system's default of the parameters drawn is marked: the model description's start
/// values of the controller's gains.
fn assert_default_point(state: &Value, names: &[&str]) {
    let start = |name: &str| start_value("PDController.fmu", name.split_once('.').unwrap().1);
    let marked = &state["defaultPoint"];
    let expected: Vec<Value> = names.iter().map(|n| Value::from(start(n))).collect();
    assert_eq!(marked["values"], Value::Array(expected), "{marked}");
    assert_eq!(marked["shown"].as_bool(), Some(true), "{marked}");
}

/// 10 random points of the two gains, 0.3 s each.
const RANDOM_STUDY: &str = r#"{
  "system": "SYSTEM",
  "stop_time": 0.3,
  "parameters": { "plant.theta0": 0.05 },
  "design": {
    "kind": "random", "count": 10, "seed": 4,
    "parameters": [
      { "parameter": "controller.k_tilt", "from": -6000, "to": -1000 },
      { "parameter": "controller.k_tilt_rate", "from": -900, "to": -200 }
    ]
  },
  "metrics": [{ "name": "max_tilt", "kind": "max_abs", "variable": "plant.theta" }]
}"#;

#[test]
fn a_random_design_is_a_scatter_of_its_points_to_scale() {
    let swept = swept_study_of("browser-scatter", RANDOM_STUDY, &[]);
    let page = swept.dir.join("s.html");
    let report = browse(
        "sweep_browser.py",
        &[page.to_str().unwrap(), "--hover", "-1"],
        "scatter",
    );
    let start = &report["start"];
    assert_eq!(start["kind"].as_str(), Some("scatter"));
    let cells = start["drawnCells"].as_array().unwrap();
    assert_eq!(cells.len(), 10);
    let runs = swept.rows.column("run").unwrap();
    // Each axis maps the values linearly: fitted on two runs, every other dot on the line.
    for (axis, column) in [("x", "controller.k_tilt"), ("y", "controller.k_tilt_rate")] {
        let values = swept.rows.column(column).unwrap();
        let at = |run: f64| {
            let cell = cells.iter().find(|c| number(c, "run") == run).unwrap();
            number(&cell["centre"], axis)
        };
        let (a, b) = (0, 1);
        let slope = (at(runs[b]) - at(runs[a])) / (values[b] - values[a]);
        let line = |v: f64| at(runs[a]) + slope * (v - values[a]);
        for row in 0..runs.len() {
            assert!(
                (at(runs[row]) - line(values[row])).abs() < 1.5,
                "{axis} of run {}",
                runs[row]
            );
        }
        let ring = &start["defaultPoint"];
        let default = number(&ring["values"], if axis == "x" { "0" } else { "1" });
        assert!((number(ring, axis) - line(default)).abs() < 1.5, "{ring}");
        assert_labels(&start["ticks"][axis], &start["ticks"].to_string());
    }
    assert_default_point(start, &["controller.k_tilt", "controller.k_tilt_rate"]);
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
    let path = dir.join("hostile.fmu");
    let escaped = VARIABLE.replace('<', "&lt;").replace('>', "&gt;");
    packed_fmu_tests::master::write_edited_description(
        &packed_fmu_tests::packed_path("BalancingRobot.fmu"),
        &path,
        |text| text.replace("name=\"noise_seed\"", &format!("name=\"{escaped}\"")),
    );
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
    let dir = packed_fmu_tests::scratch("browser-hostile");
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
