//! The `cosim` binary: info, simulate (checked against fmpy), run (JSON, SSP, SSD), plot.

use packed_fmu_tests::master::*;
use packed_fmu_tests::{Scratch, scratch};
use std::process::Command;
use system_description::test_models::write_zip;

fn python() -> std::path::PathBuf {
    let python = root().join(".venv/bin/python");
    assert!(
        python.is_file(),
        "{} not found: run `cargo xtask test` (or scripts/setup-venv.sh) first",
        python.display()
    );
    python
}

#[test]
fn info_lists_variables_with_causality_type_unit_start() {
    let (ok, out, err) = run_cosim(&["info", &gain()], &root());
    assert!(ok, "{err}");
    assert!(out.contains("Model Name      Gain"), "{out}");
    assert!(out.contains("canGetAndSetFMUstate                    yes"), "{out}");
    let gain_line = out
        .lines()
        .find(|l| l.trim_start().starts_with("k "))
        .expect("a line for k");
    for word in ["parameter", "Real", "1.0", "Gain factor"] {
        assert!(gain_line.contains(word), "{gain_line}");
    }
    let (ok, _, err) = run_cosim(&["info", "target/fmu/test/Missing.fmu"], &root());
    assert!(
        !ok && err.contains("target/fmu/test/Missing.fmu: not found: run `cargo xtask package`"),
        "{err}"
    );
}

#[test]
fn simulate_matches_fmpy_and_writes_a_csv_fmpy_reads() {
    let dir = scratch("simulate");
    std::fs::write(dir.join("in.csv"), "time,u\n0.0,0.5\n0.5,0.5\n0.5,-1.0\n1.0,-1.0\n").unwrap();
    let (ok, _, err) = run_cosim(
        &[
            "simulate",
            &integrator(),
            "--input",
            "in.csv",
            "--stop",
            "1",
            "--step",
            "0.1",
            "--param",
            "x0=1",
            "-o",
            "ours.csv",
        ],
        &dir,
    );
    assert!(ok, "{err}");
    let ours = std::fs::read_to_string(dir.join("ours.csv")).unwrap();
    assert!(ours.starts_with("time,x,steps\n0.0,1.0,0\n"), "{ours}");
    let script = format!(
        r#"
import numpy as np
from fmpy import simulate_fmu
from fmpy.util import read_csv
ours = read_csv('ours.csv')
inp = read_csv('in.csv')
ref = simulate_fmu(r'{}', start_values={{'x0': 1.0}}, input=inp, stop_time=1.0, step_size=0.1, output_interval=0.1, output=['x', 'steps'])
assert list(ours.dtype.names) == ['time', 'x', 'steps'], ours.dtype.names
assert len(ours) == len(ref), (len(ours), len(ref))
assert np.array_equal(ours['time'], ref['time']), (ours['time'], ref['time'])
assert np.allclose(ours['x'], ref['x'], rtol=0, atol=1e-12), (ours['x'], ref['x'])
print('fmpy agrees')
"#,
        integrator()
    );
    let out = Command::new(python())
        .arg("-c")
        .arg(script)
        .current_dir(&dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && stdout.contains("fmpy agrees"),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A fresh folder with `sys.json`: the gain FMU (k = 0.5) driven by u = 3, steps of 0.1 s.
fn gain_system(name: &str, stop_time: f64) -> Scratch {
    let dir = scratch(name);
    let json = format!(
        r#"{{ "fmus": [{{ "path": "{}", "name": "g", "parameters": {{ "k": 0.5 }} }}],
             "signals": [{{ "to": "g.u", "kind": "constant", "value": 3 }}], "stop_time": {stop_time}, "step_size": 0.1 }}"#,
        gain()
    );
    std::fs::write(dir.join("sys.json"), json).unwrap();
    dir
}

#[test]
fn run_json_writes_csv_png_svg_and_reports() {
    let dir = gain_system("runjson", 0.5);
    let (ok, _, err) = run_cosim(&["run", "sys.json", "-o", "r.csv"], &dir);
    assert!(ok, "{err}");
    assert!(err.contains("5 steps to t = 0.5"), "{err}");
    let csv = std::fs::read_to_string(dir.join("r.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some("time,g.y,g.no,g.bo"));
    assert_eq!(csv.lines().nth(1), Some("0.0,1.5,0,0"));
    assert!(std::fs::read(dir.join("r.png")).unwrap().starts_with(b"\x89PNG"));
    assert!(std::fs::read_to_string(dir.join("r.svg")).unwrap().contains("<svg"));
    let (ok, _, err) = run_cosim(&["run", "sys.json", "--step", "0", "--no-plot"], &dir);
    assert!(
        !ok && err.contains("step_size must be positive and finite, got 0"),
        "{err}"
    );
    let (ok, _, err) = run_cosim(
        &["--log-fmi-calls", "run", "sys.json", "--no-plot", "-o", "r2.csv"],
        &dir,
    );
    assert!(ok, "{err}");
    assert!(err.contains("[g] fmi2SetReal(vr=[0], value=[3.0]) -> OK"), "{err}");
    assert!(
        err.contains("[g] fmi2DoStep(currentCommunicationPoint=0.4, communicationStepSize=0.1"),
        "{err}"
    );
}

#[test]
fn parameter_files_apply_over_the_system_and_under_param() {
    let dir = gain_system("paramfiles", 0.1);
    std::fs::write(dir.join("set.json"), r#"{ "parameters": { "g": { "k": 2 } } }"#).unwrap();
    std::fs::write(dir.join("typo.json"), r#"{ "parameters": { "g": { "kk": 2 } } }"#).unwrap();
    let first_row = |args: &[&str]| {
        let (ok, _, err) = run_cosim(&[&["run", "sys.json", "--no-plot", "-o", "r.csv"], args].concat(), &dir);
        assert!(ok, "{err}");
        std::fs::read_to_string(dir.join("r.csv"))
            .unwrap()
            .lines()
            .nth(1)
            .unwrap()
            .to_string()
    };
    assert_eq!(first_row(&["--params", "set.json"]), "0.0,6.0,0,0");
    assert_eq!(first_row(&["--params", "set.json", "--param", "g.k=3"]), "0.0,9.0,0,0");
    let (ok, _, err) = run_cosim(&["run", "sys.json", "--no-plot", "--params", "typo.json"], &dir);
    let message = format!(
        "cosim: error: instance 'g': parameter 'kk': {} has no variable 'kk'\n",
        gain()
    );
    assert!(!ok && err == message, "{err}");
    let (ok, _, err) = run_cosim(&["run", "sys.json", "--no-plot", "--params", "none.json"], &dir);
    assert!(!ok && err.contains("none.json: No such file or directory"), "{err}");
}

// Test data: every SSD repeats the format's skeleton (the duplicate scan pairs it with system-description's SSP test).
const SSD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="chain"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon">
  <ssd:System name="chain">
    <ssd:Elements>
      <ssd:Component name="gain" type="application/x-fmu-sharedlibrary" source="resources/Gain.fmu">
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="p">
                <ssv:Parameters>
                  <ssv:Parameter name="k"><ssv:Real value="4"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="integrator" type="application/x-fmu-sharedlibrary" source="resources/Integrator.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="integrator" startConnector="x" endElement="gain" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="0.4"/>
</ssd:SystemStructureDescription>
"#;

#[test]
fn run_ssp_archive_and_bare_ssd() {
    let dir = scratch("ssp");
    let (gain_fmu, integrator_fmu) = (std::fs::read(gain()).unwrap(), std::fs::read(integrator()).unwrap());
    write_zip(
        &dir.join("chain.ssp"),
        &[
            ("SystemStructure.ssd", SSD.as_bytes()),
            ("resources/Gain.fmu", &gain_fmu),
            ("resources/Integrator.fmu", &integrator_fmu),
        ],
    );
    let (ok, _, err) = run_cosim(
        &["run", "chain.ssp", "--step", "0.1", "-o", "ssp.csv", "--no-plot"],
        &dir,
    );
    assert!(ok, "{err}");
    let csv = std::fs::read_to_string(dir.join("ssp.csv")).unwrap();
    assert!(
        csv.starts_with("time,gain.y,gain.no,gain.bo,integrator.x,integrator.steps\n"),
        "{csv}"
    );
    assert_eq!(csv.lines().count(), 6);

    std::fs::create_dir_all(dir.join("bare/resources")).unwrap();
    std::fs::write(dir.join("bare/SystemStructure.ssd"), SSD).unwrap();
    std::fs::copy(gain(), dir.join("bare/resources/Gain.fmu")).unwrap();
    std::fs::copy(integrator(), dir.join("bare/resources/Integrator.fmu")).unwrap();
    let (ok, _, err) = run_cosim(
        &[
            "run",
            "bare/SystemStructure.ssd",
            "--step",
            "0.1",
            "-o",
            "ssd.csv",
            "--no-plot",
        ],
        &dir,
    );
    assert!(ok, "{err}");
    assert_eq!(std::fs::read_to_string(dir.join("ssd.csv")).unwrap(), csv);
}

#[test]
fn plot_draws_chosen_columns_and_names_unknown_ones() {
    let dir = scratch("plot");
    std::fs::write(dir.join("r.csv"), "time,a.x,a.y\n0,0,1\n1,1,0\n2,4,1\n").unwrap();
    let (ok, _, err) = run_cosim(&["plot", "r.csv", "--group", "a.x,a.y"], &dir);
    assert!(ok, "{err}");
    assert!(dir.join("r.png").is_file() && dir.join("r.svg").is_file());
    let (ok, _, err) = run_cosim(&["plot", "r.csv", "--vars", "a.z"], &dir);
    assert!(!ok && err.contains("r.csv: no column 'a.z'"), "{err}");
}

#[test]
fn ctrl_c_stops_cleanly_and_keeps_every_row() {
    let dir = scratch("interrupt");
    let json = format!(
        r#"{{ "fmus": [{{ "path": "{}", "name": "i" }}],
             "signals": [{{ "to": "i.u", "kind": "constant", "value": 1 }}],
             "stop_time": 100000, "step_size": 0.001, "output_interval": 0.01 }}"#,
        integrator()
    );
    std::fs::write(dir.join("long.json"), json).unwrap();
    let child = packed_fmu_tests::cosim_command()
        .args(["run", "long.json", "-o", "long.csv", "--no-plot"])
        .current_dir(&dir)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(400));
    // SAFETY: kill takes plain integers; the pid is our own child, still running.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("interrupted at t = "), "{err}");
    let csv = std::fs::read_to_string(dir.join("long.csv")).unwrap();
    assert!(csv.ends_with('\n'));
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert!(rows.len() > 10, "{} rows", rows.len());
    for (j, row) in rows.iter().enumerate() {
        let fields: Vec<&str> = row.split(',').collect();
        assert_eq!(fields.len(), 3, "row {j}: {row}");
        assert_eq!(fields[2], (j * 10).to_string(), "row {j}: {row}");
    }
}

#[test]
fn ssd_parameter_values_from_an_ssv_file() {
    let dir = scratch("ssv");
    let ssd = SSD.replace(
        r#"<ssd:Component name="integrator" type="application/x-fmu-sharedlibrary" source="resources/Integrator.fmu"/>"#,
        r#"<ssd:Component name="integrator" type="application/x-fmu-sharedlibrary" source="resources/Integrator.fmu">
        <ssd:ParameterBindings><ssd:ParameterBinding source="start.ssv" prefix="integrator."/></ssd:ParameterBindings>
      </ssd:Component>"#,
    );
    std::fs::create_dir_all(dir.join("resources")).unwrap();
    std::fs::write(dir.join("system.ssd"), ssd).unwrap();
    std::fs::write(
        dir.join("start.ssv"),
        r#"<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="s">
  <ssv:Parameters><ssv:Parameter name="integrator.x0"><ssv:Real value="2"/></ssv:Parameter></ssv:Parameters>
</ssv:ParameterSet>"#,
    )
    .unwrap();
    std::fs::copy(gain(), dir.join("resources/Gain.fmu")).unwrap();
    std::fs::copy(integrator(), dir.join("resources/Integrator.fmu")).unwrap();
    let (ok, _, err) = run_cosim(
        &["run", "system.ssd", "--step", "0.1", "-o", "out.csv", "--no-plot"],
        &dir,
    );
    assert!(ok, "{err}");
    let csv = std::fs::read_to_string(dir.join("out.csv")).unwrap();
    assert_eq!(csv.lines().nth(1), Some("0.0,8.0,0,0,2.0,0"), "{csv}");
    std::fs::remove_file(dir.join("start.ssv")).unwrap();
    let (ok, _, err) = run_cosim(&["run", "system.ssd", "--no-plot"], &dir);
    assert!(
        !ok && err.contains("system.ssd: component integrator:") && err.contains("start.ssv"),
        "{err}"
    );
}

#[test]
fn the_example_chain_runs_from_the_workspace_root() {
    let dir = scratch("chain");
    let csv = dir.join("chain.csv");
    let (ok, _, err) = run_cosim(
        &[
            "run",
            "cosim/examples/chain.json",
            "--no-plot",
            "-o",
            csv.to_str().unwrap(),
        ],
        &root(),
    );
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("time,"), "{text}");
    assert!(err.contains("steps to t = 2.0"), "{err}");
}

#[test]
fn no_initial_exchange_keeps_a_connected_input_at_its_start_value() {
    let dir = scratch("no_initial_exchange");
    let json = format!(
        r#"{{ "fmus": [{{ "path": "{gain}", "name": "g1", "parameters": {{ "k": 2.0 }} }},
                      {{ "path": "{gain}", "name": "g2", "parameters": {{ "k": 3.0 }}, "start": {{ "u": 5.0 }} }}],
             "connections": ["g1.y -> g2.u"], "signals": [{{ "to": "g1.u", "kind": "constant", "value": 1 }}],
             "record": ["g2.y"], "stop_time": 0.3, "step_size": 0.1, "algorithm": "jacobi" }}"#,
        gain = gain()
    );
    std::fs::write(dir.join("sys.json"), json).unwrap();
    let g2_rows = |extra: &[&str]| {
        let (ok, _, err) = run_cosim(
            &[&["run", "sys.json", "--no-plot", "-o", "r.csv"], extra].concat(),
            &dir,
        );
        assert!(ok, "{err}");
        let csv = std::fs::read_to_string(dir.join("r.csv")).unwrap();
        csv.lines()
            .skip(1)
            .map(|row| row.split_once(',').unwrap().1.to_string())
            .collect::<Vec<_>>()
    };
    assert_eq!(g2_rows(&[]), ["6.0", "6.0", "6.0", "6.0"]);
    assert_eq!(g2_rows(&["--no-initial-exchange"]), ["15.0", "15.0", "6.0", "6.0"]);
}

#[test]
fn enumeration_items_are_taken_by_name_and_a_wrong_one_lists_the_items() {
    let dir = scratch("enumeration-names");
    let run = |param: &str, csv: &str| {
        cosim_command()
            .args(["run", "--stop", "1", "--no-plot", "--param", param, "-o"])
            .arg(dir.join(csv))
            .output()
            .unwrap()
    };
    assert!(run("controller.mode=lqr", "named.csv").status.success());
    assert!(run("controller.mode=3", "numbered.csv").status.success());
    assert_eq!(
        std::fs::read(dir.join("named.csv")).unwrap(),
        std::fs::read(dir.join("numbered.csv")).unwrap(),
        "lqr is item 3"
    );
    let refused = |param: &str| {
        String::from_utf8_lossy(&run(param, "refused.csv").stderr)
            .trim_end()
            .to_string()
    };
    assert_eq!(
        refused("controller.mode=lqrr"),
        "cosim: error: instance 'controller': parameter 'mode': 'lqrr' is not an item of ControllerMode (items: pd (1), pid (2), lqr (3))"
    );
    assert_eq!(
        refused("controller.k_tilt=fast"),
        "cosim: error: instance 'controller': parameter 'k_tilt': a Real variable needs a number, not 'fast'"
    );
}
