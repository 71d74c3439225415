//! The CSV writer (cosim/src/recorder.rs, shortest round-trip reals, integers as
//! integers) loses nothing: a run's file reads back bit for bit as the values the run
//! computed, and fmpy's and pandas's readers read it (docs/performance.md).

use cosim::system_description::SystemDescription;
use cosim::{CsvRecorder, FmuSet, Observer, Options, Recording, System};
use packed_fmu_tests::cross_tool::{python, run};
use packed_fmu_tests::root;
use packed_fmu_tests::scratch;

/// Runs the realistic golden system (noise, IR hold, backlash: Reals, Integers and a
/// Boolean of every size) into memory and into `csv` in the same run.
fn run_into(csv: &std::path::Path) -> Recording {
    let description = SystemDescription::load(&root().join("systems/golden/realistic.json")).unwrap();
    let fmus = FmuSet::load(&description).unwrap();
    let mut system = System::new(&description, &fmus, Options::default()).unwrap();
    let (mut memory, mut file) = (Recording::default(), CsvRecorder::create(csv, false).unwrap());
    system.run(&mut [&mut memory as &mut dyn Observer, &mut file]).unwrap();
    memory
}

#[test]
fn every_value_reads_back_bit_for_bit() {
    let dir = scratch("csv_bits");
    let csv = dir.join("run.csv");
    let memory = run_into(&csv);
    let table = cosim::csv::Table::read(&csv).unwrap();
    let names: Vec<&str> = memory.columns.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(table.names[1..], names[..]);
    assert!(memory.time.len() > 1000, "{} rows", memory.time.len());
    let bits = |values: &[f64]| values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&table.columns[0]), bits(&memory.time));
    for (index, name) in names.iter().enumerate() {
        assert_eq!(
            bits(&table.columns[index + 1]),
            bits(&memory.values[index]),
            "column {name}"
        );
    }
}

#[test]
fn a_recording_writes_the_bytes_of_the_csv_recorder() {
    let dir = scratch("csv_recording");
    let csv = dir.join("run.csv");
    let memory = run_into(&csv);
    let mut written = Vec::new();
    memory.write_csv(&mut written, false).unwrap();
    assert!(
        written == std::fs::read(&csv).unwrap(),
        "Recording::write_csv differs from the CsvRecorder's file"
    );
}

/// fmpy.util.read_csv and Python's float() give the same numbers; pandas gives them
/// exactly with `float_precision="round_trip"`, and by default (its fast parser, not
/// correctly rounded) the very numbers it gives for Python's own `repr` of the values;
/// Integer and Boolean columns read as integers.
const READERS: &str = r#"
import csv, sys
import numpy as np, pandas as pd
from fmpy.util import read_csv
path, python_path = sys.argv[1], sys.argv[2]
with open(path) as f:
    rows = list(csv.reader(f))
names, text = rows[0], rows[1:]
exact = np.array([[float(x) for x in row] for row in text])
with open(python_path, "w") as f:
    f.write(",".join(names) + "\n")
    for row in text:
        f.write(",".join(x if "." not in x and "e" not in x else repr(float(x)) for x in row) + "\n")
fmpy = read_csv(path)
assert list(fmpy.dtype.names) == names, fmpy.dtype.names
for i, name in enumerate(names):
    assert np.array_equal(fmpy[name], exact[:, i]), "fmpy: " + name
exactly, default, of_repr = (pd.read_csv(p, float_precision=f) for p, f in ((path, "round_trip"), (path, None), (python_path, None)))
for frame in (exactly, default):
    assert list(frame.columns) == names, list(frame.columns)
for i, name in enumerate(names):
    assert np.array_equal(exactly[name].to_numpy(), exact[:, i]), "pandas round_trip: " + name
    assert np.array_equal(default[name].to_numpy(), of_repr[name].to_numpy()), "pandas default: " + name
    integral = all("." not in x and "e" not in x for x in (row[i] for row in text))
    assert (default[name].dtype.kind == "i") == integral, "pandas dtype %s: %s" % (default[name].dtype, name)
print(len(text), "rows", len(names), "columns")
"#;

#[test]
fn fmpy_and_pandas_read_the_file() {
    let dir = scratch("csv_readers");
    let memory = run_into(&dir.join("run.csv"));
    let out = run(std::process::Command::new(python())
        .args(["-c", READERS])
        .arg(dir.join("run.csv"))
        .arg(dir.join("repr.csv")));
    assert!(
        out.contains(&format!(
            "{} rows {} columns",
            memory.time.len(),
            memory.columns.len() + 1
        )),
        "{out}"
    );
}
