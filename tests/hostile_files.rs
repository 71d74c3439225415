//! Hostile files given to `cosim` (docs/reliability.md, hostile input): every file read
//! whole is capped and must be a regular file, so `/dev/zero`, a FIFO or a folder given as
//! a system, an `extends`, a parameter file, a study or a study's `system` is refused at
//! once, and a file above its cap is refused with its size and the cap. The files are made
//! here, in fresh folders.

use packed_fmu_tests::scratch;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::{Duration, Instant};

/// `cosim ARGS` in `dir`, killed if it has not ended within 20 s (a read that blocks).
fn cosim_within(args: &[&str], dir: &Path) -> Output {
    let mut child = packed_fmu_tests::cosim_command()
        .args(args)
        .current_dir(dir)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("cosim starts");
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > Duration::from_secs(20) {
            child.kill().unwrap();
            panic!("cosim {args:?} did not end within 20 s (blocked on a read?)");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// `cosim ARGS` in `dir` fails with exit status 1 and exactly `message` as its error.
fn assert_refused(args: &[&str], dir: &Path, message: &str) {
    let out = cosim_within(args, dir);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
    assert!(
        stderr.contains(&format!("cosim: error: {message}\n")),
        "{args:?}: expected «{message}» in:\n{stderr}"
    );
}

fn fifo(path: &Path) -> PathBuf {
    let name = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path; mkfifo only creates the node.
    assert_eq!(unsafe { libc::mkfifo(name.as_ptr(), 0o600) }, 0, "mkfifo");
    path.to_path_buf()
}

/// The robot's system, extended from a file in a test folder.
fn robot() -> String {
    packed_fmu_tests::root()
        .join("systems/robot.json")
        .display()
        .to_string()
}

const STUDY: &str = r#"{ "system": "SYSTEM", "stop_time": 0.01,
  "metrics": [{ "name": "m", "kind": "final", "variable": "plant.p" }] }"#;

#[test]
fn devices_fifos_and_folders_are_refused_before_they_are_read() {
    let dir = scratch("files-kinds");
    let fifo = fifo(&dir.join("fifo.json"));
    let fifo = fifo.to_str().unwrap();
    let device = "/dev/zero: is a character device, not a regular file";
    let fifo_refused = format!("{fifo}: is a FIFO, not a regular file");
    std::fs::write(dir.join("zero.json"), r#"{ "extends": "/dev/zero" }"#).unwrap();
    std::fs::write(dir.join("fifo-base.json"), r#"{ "extends": "fifo.json" }"#).unwrap();
    std::fs::write(dir.join("study.json"), STUDY.replace("SYSTEM", "/dev/zero")).unwrap();
    let folder = format!(
        "{}: is a folder, not a regular file (a system file must be one)",
        dir.display()
    );
    let cases: [(&[&str], String); 7] = [
        (&["run", "zero.json"], format!("{device} (a system file must be one)")),
        (
            &["run", "fifo-base.json"],
            "fifo.json: is a FIFO, not a regular file (a system file must be one)".into(),
        ),
        (&["run", fifo], format!("{fifo_refused} (a system file must be one)")),
        (&["run", dir.to_str().unwrap()], folder),
        (
            &["run", "--params", "/dev/zero"],
            format!("{device} (a parameter file must be one)"),
        ),
        (
            &["sweep", "study.json"],
            format!("{device} (a system file must be one)"),
        ),
        (&["sweep", fifo], format!("{fifo_refused} (a study file must be one)")),
    ];
    for (args, message) in cases {
        assert_refused(args, &dir, &message);
    }
}

#[test]
fn files_above_their_cap_are_refused_with_their_size() {
    let dir = scratch("files-caps");
    let padding = " ".repeat(16 << 20);
    let big = |name: &str, text: &str| {
        std::fs::write(dir.join(name), format!("{padding}{text}")).unwrap();
        (16 << 20) + text.len()
    };
    let system = big("system.json", "{}");
    let params = big("params.json", r#"{ "parameters": {} }"#);
    let study = big("study.json", &STUDY.replace("SYSTEM", &robot()));
    std::fs::write(dir.join("child.json"), r#"{ "extends": "system.json" }"#).unwrap();
    let cap = "more than the 16777216 bytes allowed for";
    assert_refused(
        &["run", "system.json"],
        &dir,
        &format!("system.json: {system} bytes, {cap} a system file"),
    );
    assert_refused(
        &["run", "child.json"],
        &dir,
        &format!("system.json: {system} bytes, {cap} a system file"),
    );
    assert_refused(
        &["run", "--params", "params.json"],
        &dir,
        &format!("params.json: {params} bytes, {cap} a parameter file"),
    );
    assert_refused(
        &["sweep", "study.json"],
        &dir,
        &format!("study.json: {study} bytes, {cap} a study file"),
    );
}

#[test]
fn a_byte_order_mark_does_not_stop_a_json_file() {
    let dir = scratch("files-bom");
    let system = format!("\u{feff}{{ \"extends\": \"{}\", \"stop_time\": 0.01 }}", robot());
    std::fs::write(dir.join("s.json"), system).unwrap();
    std::fs::write(
        dir.join("p.json"),
        "\u{feff}{ \"parameters\": { \"plant\": { \"theta0\": 0.05 } } }",
    )
    .unwrap();
    let out = cosim_within(
        &["run", "s.json", "--params", "p.json", "--no-plot", "-o", "s.csv"],
        &dir,
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = cosim::csv::Table::read(&dir.join("s.csv")).unwrap();
    assert_eq!(csv.column("plant.theta").unwrap()[0], 0.05);
}
