//! The master's test systems: the packed test FMUs and small systems built from JSON.

pub use crate::{cosim_command, root};
use cosim::system_description::{Base, SystemDescription};
use cosim::{Options, Recording, Result, System};
use std::path::Path;

/// A packed FMU under target/fmu/ as a path string for system files.
pub fn fmu(relative: &str) -> String {
    crate::packed_path(relative).display().to_string()
}

pub fn gain() -> String {
    fmu("test/Gain.fmu")
}

pub fn integrator() -> String {
    fmu("test/Integrator.fmu")
}

/// A description from JSON text; `{gain}` and `{integrator}` are replaced by the FMU paths.
pub fn description(json: &str) -> SystemDescription {
    let json = json.replace("{gain}", &gain()).replace("{integrator}", &integrator());
    SystemDescription::from_json("test.json", &json, Base::CurrentDir).expect("test JSON parses")
}

pub fn try_run(json: &str) -> Result<(System, Recording)> {
    let mut system = cosim::build(&description(json), Options::default())?;
    let mut memory = Recording::default();
    system.run(&mut [&mut memory])?;
    Ok((system, memory))
}

pub fn run(json: &str) -> (System, Recording) {
    try_run(json).unwrap_or_else(|e| panic!("run failed: {e}"))
}

pub fn error_of(json: &str) -> String {
    match try_run(json) {
        Ok(_) => panic!("expected an error"),
        Err(error) => error.to_string(),
    }
}

/// Runs `cosim` with `args` in `dir`: whether it succeeded, its stdout and its stderr.
pub fn run_cosim(args: &[&str], dir: &Path) -> (bool, String, String) {
    let out = cosim_command()
        .args(args)
        .current_dir(dir)
        .output()
        .expect("cosim starts");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A variant of a packed FMU, `fmu`: `change` edits its entries (name and bytes), and the
/// archive is written to a fresh folder named after `name`. The folder, which holds the
/// file as long as it lives, and the file.
pub fn variant_of(
    fmu: &str,
    name: &str,
    change: impl FnOnce(&mut Vec<(String, Vec<u8>)>),
) -> (crate::Scratch, std::path::PathBuf) {
    let dir = crate::scratch(&format!("{name}-fmu"));
    let path = dir.join("variant.fmu");
    write_variant(fmu.as_ref(), &path, change);
    (dir, path)
}

/// The packed FMU `fmu` written to `path` with its entries (name and bytes) changed by
/// `change`.
pub fn write_variant(fmu: &Path, path: &Path, change: impl FnOnce(&mut Vec<(String, Vec<u8>)>)) {
    use std::io::Read;
    let mut archive = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut entries: Vec<(String, Vec<u8>)> = (0..archive.len())
        .map(|i| {
            let mut entry = archive.by_index(i).unwrap();
            let mut bytes = Vec::new();
            entry.read_to_end(&mut bytes).unwrap();
            (entry.name().to_string(), bytes)
        })
        .collect();
    change(&mut entries);
    let entries: Vec<(&str, &[u8])> = entries
        .iter()
        .map(|(entry, bytes)| (entry.as_str(), &bytes[..]))
        .collect();
    system_description::test_models::write_zip(path, &entries);
}

/// The packed FMU `fmu` written to `path` with its `modelDescription.xml` rewritten by
/// `edit`, which must change it (the binary as packed).
pub fn write_edited_description(fmu: &Path, path: &Path, edit: impl FnOnce(&str) -> String) {
    write_variant(fmu, path, |entries| {
        let (_, xml) = (entries.iter_mut())
            .find(|(name, _)| name == "modelDescription.xml")
            .expect("an FMU has a modelDescription.xml");
        let text = String::from_utf8(xml.clone()).unwrap();
        let edited = edit(&text);
        assert_ne!(edited, text, "{}: the edit changed nothing", path.display());
        *xml = edited.into_bytes();
    });
}

pub fn misbehaving() -> String {
    fmu("test/Misbehaving.fmu")
}

/// What a `cosim` run left: exit code, stderr, the CSV (empty if none) and the entries
/// left in its private TMPDIR (the unpacked FMU folders that were not removed).
pub struct Outcome {
    pub code: Option<i32>,
    pub stderr: String,
    pub csv: String,
    pub left_behind: Vec<String>,
}

impl Outcome {
    /// Exit status 1, `message` in stderr, nothing left in TMPDIR.
    pub fn assert_failed_cleanly_with(&self, message: &str) {
        assert_eq!(self.code, Some(1), "{}", self.stderr);
        assert_mentions(&self.stderr, &[message]);
        assert!(self.left_behind.is_empty(), "left behind: {:?}", self.left_behind);
    }
}

/// Panics, showing `text`, unless it contains every one of `parts`.
pub fn assert_mentions(text: &str, parts: &[&str]) {
    for part in parts {
        assert!(text.contains(part), "expected «{part}» in:\n{text}");
    }
}

/// Runs `cosim` with `args` and `-o <dir>/out.csv`, TMPDIR set to a fresh folder.
pub fn cosim_in_fresh_tmpdir(name: &str, args: &[&str]) -> Outcome {
    let dir = crate::scratch(name);
    let tmp = dir.join("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    let csv = dir.join("out.csv");
    let out = cosim_command()
        .args(args)
        .arg("-o")
        .arg(&csv)
        .env("TMPDIR", &tmp)
        .output()
        .unwrap();
    let left_behind = std::fs::read_dir(&tmp)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    Outcome {
        code: out.status.code(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        csv: std::fs::read_to_string(&csv).unwrap_or_default(),
        left_behind,
    }
}

/// The times of a results CSV's rows.
pub fn row_times(csv: &str) -> Vec<String> {
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap_or("").to_string())
        .collect()
}

/// Limits the files `command`'s process may write to `bytes` each (RLIMIT_FSIZE): a
/// write past it fails as on a full disk, without needing one.
pub fn limit_file_size(command: &mut std::process::Command, bytes: u64) {
    // SAFETY: setrlimit is async-signal-safe, as pre_exec requires.
    unsafe {
        std::os::unix::process::CommandExt::pre_exec(command, move || {
            let limit = libc::rlimit {
                rlim_cur: bytes,
                rlim_max: bytes,
            };
            libc::setrlimit(libc::RLIMIT_FSIZE, &limit);
            Ok(())
        });
    }
}

/// The options of `--log-fmi-calls`: every FMI call traced on stderr (read it with
/// [`stderr_of`]).
pub fn tracing_calls() -> Options {
    Options {
        log_calls: true,
        ..Options::default()
    }
}

/// Set in the child process of a test that reads its own stderr ([`stderr_of`]).
const CHILD: &str = "COSIM_TEST_STDERR_CHILD";

/// Runs `body` in a child process (this test binary, running only the test `name`) and
/// returns what it wrote to stderr (the FMI call trace, the log's warnings); in the child
/// itself, runs `body` and returns `None`.
pub fn stderr_of(name: &str, body: impl FnOnce()) -> Option<String> {
    if std::env::var_os(CHILD).is_some() {
        body();
        return None;
    }
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", name, "--nocapture"])
        .env(CHILD, "1")
        .output()
        .expect("the test binary runs itself");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{stderr}");
    Some(stderr)
}
