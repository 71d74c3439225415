//! The CSV writer per value, and the start-up of `cosim run` on the SSP by phase.

use crate::tools::process_seconds;
use crate::{SSP, Settings, Table, per, seconds, times};
use cosim::cache::Cache;
use cosim::system_description::{Base, SystemDescription};
use cosim::unpack::Limits;
use cosim::{CsvRecorder, FmuSet, Observer, Options, Recording, System};
use std::io::Write;
use std::path::Path;
use std::process::Command;

fn description() -> SystemDescription {
    SystemDescription::load(Path::new(SSP)).unwrap_or_else(|e| panic!("{e}"))
}

fn system(description: &SystemDescription, fmus: &FmuSet) -> System {
    System::new(description, fmus, Options::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// Seconds of one whole run of the robot (initialization included) with `observers`.
fn run_seconds(description: &SystemDescription, fmus: &FmuSet, observers: &mut [&mut dyn Observer]) -> f64 {
    let mut system = system(description, fmus);
    seconds(|| {
        system.run(observers).unwrap_or_else(|e| panic!("{e}"));
    })
}

/// Seconds per value of `format` over every recorded value of a robot run.
fn format_cost(rows: &[Vec<f64>], mut format: impl FnMut(&mut Vec<u8>, f64)) -> f64 {
    let mut out = Vec::with_capacity(1 << 16);
    let values: usize = rows.iter().map(Vec::len).sum();
    let elapsed = seconds(|| {
        for row in rows {
            out.clear();
            for &value in row {
                format(&mut out, value);
            }
            std::hint::black_box(&out);
        }
    });
    elapsed / values as f64
}

/// The number formatter per value (the robot's own values), the old `{:?}` beside it, and
/// the whole CSV recorder per value (a run with it, less a run without).
pub fn csv(settings: &Settings, table: &mut Table) {
    let mut description = description();
    description.stop_time = description.start_time + settings.stop();
    let fmus = FmuSet::load(&description).unwrap_or_else(|e| panic!("{e}"));
    let mut memory = Recording::default();
    run_seconds(&description, &fmus, &mut [&mut memory]);
    let rows: Vec<Vec<f64>> = (0..memory.time.len())
        .map(|row| memory.values.iter().map(|series| series[row]).collect())
        .collect();
    let shortest = settings.best(|| {
        format_cost(&rows, |out, value| {
            cosim::csv::write_real(out, value).expect("a Vec takes every byte");
        })
    });
    let debug = settings.best(|| {
        format_cost(&rows, |out, value| {
            write!(out, "{value:?}").expect("a Vec takes every byte")
        })
    });
    table.add(
        "CSV",
        "a Real, zmij shortest round trip",
        per(shortest, "value"),
        format!("`{{:?}}`: {} ({} zmij)", per(debug, "value"), times(debug, shortest)),
    );
    let path = settings.scratch.path().join("recorder.csv");
    let bare = settings.best(|| run_seconds(&description, &fmus, &mut []));
    let recorded = settings.best(|| {
        let mut recorder = CsvRecorder::create(&path, false).unwrap_or_else(|e| panic!("{e}"));
        run_seconds(&description, &fmus, &mut [&mut recorder])
    });
    let values = (memory.time.len() * (memory.columns.len() + 1)) as f64;
    let bytes = std::fs::metadata(&path).map_or(0, |m| m.len());
    table.add(
        "CSV",
        "CsvRecorder, every step to a file",
        per((recorded - bare) / values, "value"),
        format!(
            "{:.1} ms for {:.1} MB, {} the loop",
            (recorded - bare) * 1e3,
            bytes as f64 / 1e6,
            times(recorded - bare, bare)
        ),
    );
}

/// What start-up costs: the process itself, reading the SSP, unzipping (or finding in the
/// cache) and loading the FMUs, instantiating and initializing; the whole process of one
/// step with the cache and without.
pub fn phases(settings: &Settings, table: &mut Table) {
    let exec = process_seconds(settings, || cosim_command(settings, &["--version"]));
    table.add(
        "start-up",
        "process (cosim --version)",
        ms(exec),
        "exec, dynamic linking".into(),
    );
    let open = settings.best(|| seconds(|| drop(description())));
    table.add("start-up", "read the .ssp, parse the SSD", ms(open), String::new());
    let description = description();
    let unzip = settings.best(|| seconds(|| each_fmu(&description, unzip)));
    table.add(
        "start-up",
        "unzip both FMUs",
        ms(unzip),
        "into temporary folders (COSIM_FMU_CACHE=off)".into(),
    );
    let Some(cache) = Cache::from_env() else {
        let reason = "COSIM_FMU_CACHE=off, or no private cache folder";
        table.add("start-up", "find both in the cache", "off".into(), reason.into());
        return;
    };
    let checked = settings.best(|| seconds(|| each_fmu(&description, |bytes, zip| find(&cache, bytes, zip))));
    table.add(
        "start-up",
        "find both in the cache",
        ms(checked),
        format!("SHA-256 and CRC-32 checks: {} unzipping", times(checked, unzip)),
    );
    let load = settings.best(|| seconds(|| drop(FmuSet::load(&description).unwrap_or_else(|e| panic!("{e}")))));
    table.add(
        "start-up",
        "load both FMUs (cache on)",
        ms(load),
        format!(
            "{} of it besides the cache: model descriptions, dlopen, symbols",
            ms(load - checked)
        ),
    );
    let fmus = FmuSet::load(&description).unwrap_or_else(|e| panic!("{e}"));
    let instantiate = settings.best(|| {
        seconds(|| {
            let mut system = system(&description, &fmus);
            system.initialize().unwrap_or_else(|e| panic!("{e}"));
        })
    });
    table.add("start-up", "instantiate and initialize", ms(instantiate), String::new());
}

/// The whole process of one step, with the cache and without.
pub fn one_step(settings: &Settings, table: &mut Table) {
    let output = settings.scratch.path().join("one.csv");
    let one_step = |cache: &str| {
        let mut command = cosim_command(settings, &["run", SSP, "--no-plot", "--stop", "0.001", "-o"]);
        command.arg(&output);
        if cache == "off" {
            command.env("COSIM_FMU_CACHE", "off");
        }
        command
    };
    let cached = process_seconds(settings, || one_step("on"));
    let uncached = process_seconds(settings, || one_step("off"));
    table.add(
        "start-up",
        "cosim run of one step, cache on",
        ms(cached),
        "the whole process".into(),
    );
    table.add(
        "start-up",
        "cosim run of one step, cache off",
        ms(uncached),
        format!("{} with the cache", times(uncached, cached)),
    );
}

fn ms(seconds: f64) -> String {
    format!("{:.2} ms", seconds * 1e3)
}

fn cosim_command(settings: &Settings, args: &[&str]) -> Command {
    let mut command = Command::new(&settings.cosim);
    command.args(args);
    command
}

type Archive = zip::ZipArchive<std::io::Cursor<Vec<u8>>>;

/// Runs `phase` on the bytes and the opened archive of every FMU of the SSP.
fn each_fmu(description: &SystemDescription, mut phase: impl FnMut(&[u8], &mut Archive)) {
    let Base::Archive(archive) = &description.base else {
        panic!("{SSP} is an archive");
    };
    for spec in &description.fmus {
        let (_, bytes) = archive
            .file(&spec.path, Limits::default().entry)
            .unwrap_or_else(|e| panic!("{e}"));
        let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes.clone())).expect("a zip archive");
        phase(&bytes, &mut zip);
    }
}

/// Unzips into a temporary folder, removed at once.
fn unzip(_: &[u8], zip: &mut Archive) {
    drop(cosim::unpack::unpack(zip, Limits::default()).expect("unpacks"));
}

fn find(cache: &Cache, bytes: &[u8], zip: &mut Archive) {
    let entry = cache.unpack(bytes, zip, Limits::default()).expect("unpacks");
    assert!(entry.is_some(), "the cache takes the robot's FMUs");
}
