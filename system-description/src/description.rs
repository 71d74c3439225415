//! The system description: what a JSON system file (or an SSP's
//! `SystemStructure.ssd`) says to simulate, with `extends` merged in (see docs/master.md).
//!
//! Plain data, `Clone + Send`: a parallel sweep builds one system per worker
//! from one description, changing parameters in each copy.

use crate::error::{Result, file_error, parse_json, system};
use crate::read::{SYSTEM_FILE, read_capped};
use crate::ssp::SspArchive;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemDescription {
    pub fmus: Vec<FmuSpec>,
    #[serde(default)]
    pub connections: Vec<ConnectionSpec>,
    #[serde(default)]
    pub signals: Vec<SignalSpec>,
    /// A CSV file (fmpy format) whose columns `instance.variable` drive inputs.
    #[serde(default)]
    pub input_csv: Option<String>,
    /// Variables to record as `instance.variable` (or `instance` for all its outputs);
    /// empty: every output of every instance.
    #[serde(default)]
    pub record: Vec<String>,
    #[serde(default)]
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
    /// Seconds between recorded rows; a multiple of `step_size` (default: every step).
    #[serde(default)]
    pub output_interval: Option<f64>,
    #[serde(default)]
    pub algorithm: Algorithm,
    /// Gauss-Seidel order (instance names); empty: derived from the connections.
    #[serde(default)]
    pub order: Vec<String>,
    /// Propagate the connections during initialization (default). `false`: every
    /// connected input keeps its start value until its source has stepped once, as in
    /// fmpy.ssp and other simple masters (docs/master.md, "Initialization").
    #[serde(default = "yes")]
    pub initial_exchange: bool,
    /// Parameter files (see `parameter_file`) applied in order, under this file's own
    /// `parameters`; relative to this file.
    #[serde(default)]
    pub parameter_files: Vec<String>,
    /// Where relative paths are looked up; not part of the JSON.
    #[serde(skip)]
    pub base: Base,
    /// `cosim simulate`: input CSV columns are plain variable names of this instance.
    #[serde(skip)]
    pub plain_input_instance: Option<String>,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    Jacobi,
    #[default]
    GaussSeidel,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuSpec {
    pub path: String,
    pub name: String,
    /// Values for variables of causality "parameter".
    #[serde(default)]
    pub parameters: BTreeMap<String, Value>,
    /// Start values for any other variable that has one (inputs, for instance).
    #[serde(default)]
    pub start: BTreeMap<String, Value>,
    /// This instance steps every `step_multiple` base steps, with step `step_multiple * h`.
    #[serde(default = "one")]
    pub step_multiple: u64,
    /// Passes loggingOn = true and enables every log category.
    #[serde(default)]
    pub logging: bool,
}

fn one() -> u64 {
    1
}

fn yes() -> bool {
    true
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Value {
    Bool(bool),
    Number(f64),
    /// An Enumeration item by its name (`"lqr"`), as the model description spells it.
    Text(String),
}

/// `"a.x -> b.u"`, `"a -> b"` (all same-named outputs to inputs), or `{"from", "to"}`.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum ConnectionSpec {
    Text(String),
    Pair { from: String, to: String },
}

impl ConnectionSpec {
    pub fn ends(&self) -> Result<(String, String)> {
        match self {
            ConnectionSpec::Pair { from, to } => Ok((from.trim().into(), to.trim().into())),
            ConnectionSpec::Text(text) => match text.split_once("->") {
                Some((a, b)) => Ok((a.trim().into(), b.trim().into())),
                None => Err(system(format!(
                    "connection \"{text}\": expected \"source -> destination\""
                ))),
            },
        }
    }
}

#[derive(Clone, Debug, Deserialize)]
pub struct SignalSpec {
    /// `instance.variable` of an input.
    pub to: String,
    #[serde(flatten)]
    pub shape: Shape,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Shape {
    Constant {
        value: f64,
    },
    /// `before` until `time`, then `after` (from `time` on).
    Step {
        time: f64,
        #[serde(default)]
        before: f64,
        after: f64,
    },
    /// `offset + amplitude` from `time` for `duration` seconds, `offset` (default 0)
    /// otherwise: a push of `amplitude * duration` newton-seconds on a force input, or a
    /// gain changed for a while.
    Pulse {
        time: f64,
        duration: f64,
        amplitude: f64,
        #[serde(default)]
        offset: f64,
    },
    /// `offset` until `start`, then `offset + slope * (t - start)`.
    Ramp {
        #[serde(default)]
        start: f64,
        slope: f64,
        #[serde(default)]
        offset: f64,
    },
}

impl Shape {
    /// The values the shape takes, when they are a few levels (a ramp that rises takes a
    /// continuum: `None`).
    pub fn levels(&self) -> Option<Vec<f64>> {
        match *self {
            Shape::Constant { value } => Some(vec![value]),
            Shape::Step { before, after, .. } => Some(vec![before, after]),
            Shape::Pulse { amplitude, offset, .. } => Some(vec![offset, offset + amplitude]),
            Shape::Ramp { slope, offset, .. } => (slope == 0.0).then(|| vec![offset]),
        }
    }

    /// The times at which the value jumps (a ramp's kink is no jump).
    pub fn jumps(&self) -> Vec<f64> {
        match *self {
            Shape::Step { time, before, after } if before != after => vec![time],
            Shape::Pulse {
                time,
                duration,
                amplitude,
                ..
            } if amplitude != 0.0 => vec![time, time + duration],
            _ => Vec::new(),
        }
    }

    /// The kind's name and its numeric fields, as a system file writes them.
    pub fn fields(&self) -> (&'static str, &'static [&'static str]) {
        match self {
            Shape::Constant { .. } => ("constant", &["value"]),
            Shape::Step { .. } => ("step", &["time", "before", "after"]),
            Shape::Pulse { .. } => ("pulse", &["time", "duration", "amplitude", "offset"]),
            Shape::Ramp { .. } => ("ramp", &["start", "slope", "offset"]),
        }
    }

    /// The numeric field `name`, to change it; `None` if the kind has no field of that name.
    pub fn field_mut(&mut self, name: &str) -> Option<&mut f64> {
        match (self, name) {
            (Shape::Constant { value }, "value") => Some(value),
            (Shape::Step { time, .. } | Shape::Pulse { time, .. }, "time") => Some(time),
            (Shape::Step { before, .. }, "before") => Some(before),
            (Shape::Step { after, .. }, "after") => Some(after),
            (Shape::Pulse { duration, .. }, "duration") => Some(duration),
            (Shape::Pulse { amplitude, .. }, "amplitude") => Some(amplitude),
            (Shape::Pulse { offset, .. } | Shape::Ramp { offset, .. }, "offset") => Some(offset),
            (Shape::Ramp { start, .. }, "start") => Some(start),
            (Shape::Ramp { slope, .. }, "slope") => Some(slope),
            _ => None,
        }
    }

    /// The numeric field `name`, if the kind has one of that name.
    pub fn field(&self, name: &str) -> Option<f64> {
        self.clone().field_mut(name).copied()
    }

    pub fn at(&self, now: f64) -> f64 {
        match *self {
            Shape::Constant { value } => value,
            Shape::Step { time, before, after } => {
                if now >= time {
                    after
                } else {
                    before
                }
            }
            Shape::Pulse {
                time,
                duration,
                amplitude,
                offset,
            } => {
                if now >= time && now < time + duration {
                    offset + amplitude
                } else {
                    offset
                }
            }
            Shape::Ramp { start, slope, offset } => {
                if now <= start {
                    offset
                } else {
                    offset + slope * (now - start)
                }
            }
        }
    }
}

/// Where the files a description names live.
#[derive(Clone, Debug, Default)]
pub enum Base {
    /// Relative to the current directory (the embedded default system).
    #[default]
    CurrentDir,
    Dir(PathBuf),
    /// Inside an SSP archive, opened once.
    Archive(SspArchive),
}

impl SystemDescription {
    /// The instance named `name`, or the names of every instance (`a, b`) for the refusal.
    pub fn instance_mut(&mut self, name: &str) -> std::result::Result<&mut FmuSpec, String> {
        match self.fmus.iter().position(|f| f.name == name) {
            Some(index) => Ok(&mut self.fmus[index]),
            None => Err(self.fmus.iter().map(|f| f.name.as_str()).collect::<Vec<_>>().join(", ")),
        }
    }

    pub fn from_json(file: &str, text: &str, base: Base) -> Result<SystemDescription> {
        let mut description: SystemDescription = parse_json(file, text)?;
        description.base = base;
        description.apply_parameter_files()?;
        Ok(description)
    }

    /// The signal field that `instance.input.field` names (the field of the signal into
    /// `instance.input`, set like a parameter: `--param plant.disturbance_force.time=12`):
    /// the signal's index and the field. `Ok(None)` when no signal drives `instance.input`
    /// (the name is a variable's); the reason when that signal's kind has no such field.
    pub fn signal_field(&self, qualified: &str) -> std::result::Result<Option<(usize, &'static str)>, String> {
        let Some((to, field)) = qualified.rsplit_once('.') else {
            return Ok(None);
        };
        let Some(index) = self.signals.iter().position(|signal| signal.to.trim() == to) else {
            return Ok(None);
        };
        let (kind, fields) = self.signals[index].shape.fields();
        match fields.iter().find(|known| **known == field) {
            Some(known) => Ok(Some((index, known))),
            None => Err(format!(
                "the {kind} signal into {to} has no field '{field}' (fields: {})",
                fields.join(", ")
            )),
        }
    }

    /// Reads a JSON system file, with the file it `extends` (if any) merged in.
    pub fn from_json_file(path: &Path) -> Result<SystemDescription> {
        let file = path.display().to_string();
        let text = read_capped(path, SYSTEM_FILE)?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let value: serde_json::Value = parse_json(&file, &text)?;
        if value.get("extends").is_none() {
            return SystemDescription::from_json(&file, &text, Base::Dir(dir));
        }
        let merged = extended(path, value, 0)?;
        let mut description: SystemDescription = serde_json::from_value(merged)
            .map_err(|e| file_error(&file, format!("{e} (in the system merged with the files it extends)")))?;
        description.base = Base::Dir(dir);
        description.apply_parameter_files()?;
        Ok(description)
    }

    /// Rewrites every relative file path (FMUs, input CSV) as seen from `dir`.
    pub fn rebase_paths(&mut self, dir: &Path) {
        for fmu in &mut self.fmus {
            fmu.path = rebase(dir, &fmu.path);
        }
        if let Some(csv) = &mut self.input_csv {
            *csv = rebase(dir, csv);
        }
    }

    /// Loads `.json`, `.ssp` or `.ssd` by extension.
    pub fn load(path: &Path) -> Result<SystemDescription> {
        match path.extension().and_then(|e| e.to_str()) {
            Some("ssp") => crate::ssp::load_ssp(path),
            Some("ssd") => crate::ssp::load_ssd(path),
            _ => SystemDescription::from_json_file(path),
        }
    }

    /// Resolves a file named in the description.
    pub fn resolve(&self, file: &str) -> PathBuf {
        match &self.base {
            Base::Dir(dir) => dir.join(file),
            _ => PathBuf::from(file),
        }
    }
}

/// How deep `extends` may chain before it is taken for a cycle.
const MAX_EXTENDS: usize = 8;

/// `value` (read from `path`) merged onto the system it extends, recursively, with the
/// base's relative paths rewritten to be relative to `path`'s folder.
fn extended(path: &Path, mut value: serde_json::Value, depth: usize) -> Result<serde_json::Value> {
    let Some(extends) = value.as_object_mut().and_then(|o| o.remove("extends")) else {
        return Ok(value);
    };
    let bad = |message: String| file_error(path.display().to_string(), message);
    let relative = extends
        .as_str()
        .ok_or_else(|| bad("\"extends\" must be the path of a system file".into()))?;
    if depth >= MAX_EXTENDS {
        return Err(bad(format!(
            "\"extends\" chains more than {MAX_EXTENDS} files (a cycle?)"
        )));
    }
    let base_path = path.parent().unwrap_or(Path::new("")).join(relative);
    let text = read_capped(&base_path, SYSTEM_FILE)?;
    let base = extended(
        &base_path,
        parse_json(&base_path.display().to_string(), &text)?,
        depth + 1,
    )?;
    let base_dir = Path::new(relative).parent().unwrap_or(Path::new(""));
    Ok(merge(rebase_value(base, base_dir), value))
}

/// Rewrites the relative paths of a system's JSON value as seen from `dir`.
fn rebase_value(mut value: serde_json::Value, dir: &Path) -> serde_json::Value {
    if let Some(fmus) = value.get_mut("fmus").and_then(|f| f.as_array_mut()) {
        for path in fmus.iter_mut().filter_map(|f| f.get_mut("path")) {
            if let Some(text) = path.as_str() {
                *path = rebase(dir, text).into();
            }
        }
    }
    if let Some(csv) = value.get_mut("input_csv")
        && let Some(text) = csv.as_str()
    {
        *csv = rebase(dir, text).into();
    }
    if let Some(files) = value.get_mut("parameter_files").and_then(|f| f.as_array_mut()) {
        for file in files.iter_mut() {
            if let Some(text) = file.as_str() {
                *file = rebase(dir, text).into();
            }
        }
    }
    value
}

/// `dir/path` with `..` resolved lexically, so the result need not exist on the way;
/// absolute paths stay as they are.
fn rebase(dir: &Path, path: &str) -> String {
    use std::path::Component;
    if Path::new(path).is_absolute() {
        return path.to_string();
    }
    let joined = dir.join(path);
    let mut parts: Vec<Component> = Vec::new();
    for part in joined.components() {
        match (part, parts.last()) {
            (Component::CurDir, _) => {}
            (Component::ParentDir, Some(Component::Normal(_))) => {
                parts.pop();
            }
            _ => parts.push(part),
        }
    }
    parts.iter().collect::<PathBuf>().display().to_string()
}

/// A system extended by `child`: instances of the same name merge (their `parameters` and
/// `start` maps key by key, other fields replaced), new instances, connections, signals and
/// parameter files are added, any other field of the child replaces the base's.
fn merge(mut base: serde_json::Value, child: serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    let (Value::Object(target), Value::Object(child)) = (&mut base, child) else {
        return base;
    };
    for (key, value) in child {
        match (key.as_str(), target.get_mut(&key), value) {
            ("fmus", Some(Value::Array(fmus)), Value::Array(more)) => {
                for fmu in more {
                    merge_instance(fmus, fmu);
                }
            }
            ("connections" | "signals" | "parameter_files", Some(Value::Array(list)), Value::Array(more)) => {
                list.extend(more)
            }
            (_, _, value) => {
                target.insert(key, value);
            }
        }
    }
    base
}

fn merge_instance(fmus: &mut Vec<serde_json::Value>, fmu: serde_json::Value) {
    use serde_json::Value;
    let same = fmus
        .iter_mut()
        .find(|f| f.get("name").is_some() && f.get("name") == fmu.get("name"));
    let (Some(Value::Object(existing)), Value::Object(changes)) = (same, &fmu) else {
        fmus.push(fmu);
        return;
    };
    for (key, value) in changes {
        match (key.as_str(), existing.get_mut(key), value) {
            ("parameters" | "start", Some(Value::Object(map)), Value::Object(more)) => {
                map.extend(more.clone());
            }
            _ => {
                existing.insert(key.clone(), value.clone());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One shape of each kind with a jump or a level to see, a rising ramp, and two shapes
    /// that stay put (a step to the same value, a pulse of amplitude 0).
    fn sample_shapes() -> [Shape; 7] {
        [
            Shape::Constant { value: 2.5 },
            Shape::Step {
                time: 1.0,
                before: -1.0,
                after: 3.0,
            },
            Shape::Pulse {
                time: 1.0,
                duration: 0.5,
                amplitude: 4.0,
                offset: 1.0,
            },
            Shape::Ramp {
                start: 1.0,
                slope: 0.0,
                offset: 0.7,
            },
            Shape::Ramp {
                start: 1.0,
                slope: 0.5,
                offset: 0.0,
            },
            Shape::Step {
                time: 2.0,
                before: 1.0,
                after: 1.0,
            },
            Shape::Pulse {
                time: 2.0,
                duration: 1.0,
                amplitude: 0.0,
                offset: 0.3,
            },
        ]
    }

    /// Every 10 ms over 5 s.
    fn sample_times() -> impl Iterator<Item = f64> {
        (0..500).map(|k| f64::from(k) * 0.01)
    }

    /// A shape's levels are the values it takes (what a Boolean or Integer input may be
    /// fed): sampled every 10 ms, each sample is one of them and each of them is met; a ramp
    /// that rises takes a new value at every sample and has none.
    #[test]
    fn a_shapes_levels_are_the_values_it_takes() {
        for shape in sample_shapes() {
            let taken: Vec<f64> = sample_times().map(|t| shape.at(t)).collect();
            let Some(levels) = shape.levels() else {
                assert!(taken.windows(2).skip(101).all(|w| w[0] != w[1]), "{shape:?}");
                continue;
            };
            assert!(taken.iter().all(|v| levels.contains(v)), "{shape:?}: {levels:?}");
            assert!(levels.iter().all(|l| taken.contains(l)), "{shape:?}: {levels:?}");
        }
    }

    /// A shape jumps where its value changes by more than a ramp's 5 mV in 10 ms: each jump
    /// lies in the 10 ms before the first sample that shows it, and a step to the same value
    /// or a pulse of amplitude 0 has none.
    #[test]
    fn a_shapes_jumps_are_where_its_value_changes() {
        for shape in sample_shapes() {
            let samples: Vec<(f64, f64)> = sample_times().map(|t| (t, shape.at(t))).collect();
            let seen: Vec<f64> = samples
                .windows(2)
                .filter(|w| (w[1].1 - w[0].1).abs() > 0.1)
                .map(|w| w[1].0)
                .collect();
            let jumps = shape.jumps();
            assert_eq!(jumps.len(), seen.len(), "{shape:?}: {jumps:?}, seen {seen:?}");
            for (jump, t) in jumps.iter().zip(&seen) {
                assert!(*jump > t - 0.01 && *jump <= *t, "{shape:?}: {jump} seen at {t}");
            }
        }
    }

    fn write(path: &Path, text: &str) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    }

    #[test]
    fn extends_merges_instances_key_by_key_and_rebases_paths() {
        let dir = std::env::temp_dir().join(format!("system-description-extends-{}", std::process::id()));
        write(
            &dir.join("base/base.json"),
            r#"{ "fmus": [{ "path": "../fmu/a.fmu", "name": "a", "parameters": { "k": 1, "m": 2 } }],
                 "connections": ["a.y -> a.u"], "stop_time": 1, "step_size": 0.1 }"#,
        );
        write(
            &dir.join("child.json"),
            r#"{ "extends": "base/base.json",
                 "fmus": [{ "name": "a", "parameters": { "k": 5 } }, { "path": "b.fmu", "name": "b" }],
                 "connections": ["a.y -> b.u"], "stop_time": 3 }"#,
        );
        let description = SystemDescription::from_json_file(&dir.join("child.json")).unwrap();
        let paths: Vec<&str> = description.fmus.iter().map(|f| f.path.as_str()).collect();
        assert_eq!(paths, ["fmu/a.fmu", "b.fmu"]);
        let parameters = &description.fmus[0].parameters;
        assert_eq!(
            (parameters["k"].clone(), parameters["m"].clone()),
            (Value::Number(5.0), Value::Number(2.0))
        );
        assert_eq!(description.connections.len(), 2);
        assert_eq!((description.stop_time, description.step_size), (3.0, 0.1));
        assert_eq!(description.resolve("fmu/a.fmu"), dir.join("fmu/a.fmu"));
        write(&dir.join("loop.json"), r#"{ "extends": "loop.json" }"#);
        let error = SystemDescription::from_json_file(&dir.join("loop.json"))
            .unwrap_err()
            .to_string();
        assert!(
            error.ends_with("\"extends\" chains more than 8 files (a cycle?)"),
            "{error}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Three files, each in its own folder: the grandparent's paths are rebased through the
    /// parent's folder to the child's, and every level's parameters, connections and fields
    /// merge with the nearer file winning.
    #[test]
    fn a_three_file_extends_chain_merges_every_level() {
        let dir = std::env::temp_dir().join(format!("system-description-chain-{}", std::process::id()));
        write(
            &dir.join("lib/robot/grand.json"),
            r#"{ "fmus": [{ "path": "fmu/a.fmu", "name": "a", "parameters": { "k": 1, "m": 2, "n": 3 } }],
                 "connections": ["a.y -> a.u"], "stop_time": 1, "step_size": 0.1, "input_csv": "in.csv" }"#,
        );
        write(
            &dir.join("lib/parent.json"),
            r#"{ "extends": "robot/grand.json", "fmus": [{ "name": "a", "parameters": { "m": 20 } }],
                 "connections": ["a.y -> a.v"], "stop_time": 2 }"#,
        );
        write(
            &dir.join("child.json"),
            r#"{ "extends": "lib/parent.json", "fmus": [{ "name": "a", "parameters": { "n": 300 } }],
                 "connections": ["a.y -> a.w"] }"#,
        );
        let description = SystemDescription::from_json_file(&dir.join("child.json")).unwrap();
        assert_eq!(description.fmus.len(), 1);
        assert_eq!(description.fmus[0].path, "lib/robot/fmu/a.fmu");
        assert_eq!(description.input_csv.as_deref(), Some("lib/robot/in.csv"));
        let parameters = &description.fmus[0].parameters;
        assert_eq!(
            [&parameters["k"], &parameters["m"], &parameters["n"]],
            [&Value::Number(1.0), &Value::Number(20.0), &Value::Number(300.0)]
        );
        let connections: Vec<(String, String)> = description.connections.iter().map(|c| c.ends().unwrap()).collect();
        let to: Vec<&str> = connections.iter().map(|(_, to)| to.as_str()).collect();
        assert_eq!(to, ["a.u", "a.v", "a.w"]);
        assert_eq!((description.stop_time, description.step_size), (2.0, 0.1));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// `MAX_EXTENDS` extends in a row are accepted; one more is taken for a cycle.
    #[test]
    fn the_extends_chain_may_be_as_deep_as_the_limit() {
        let dir = std::env::temp_dir().join(format!("system-description-depth-{}", std::process::id()));
        let chain = |links: usize| {
            write(
                &dir.join(format!("f{links}.json")),
                r#"{ "fmus": [], "stop_time": 4, "step_size": 0.5 }"#,
            );
            for i in 0..links {
                write(
                    &dir.join(format!("f{i}.json")),
                    &format!(r#"{{ "extends": "f{}.json" }}"#, i + 1),
                );
            }
            let result = SystemDescription::from_json_file(&dir.join("f0.json"));
            std::fs::remove_dir_all(&dir).unwrap();
            result
        };
        assert_eq!(chain(MAX_EXTENDS).unwrap().stop_time, 4.0);
        let error = chain(MAX_EXTENDS + 1).unwrap_err().to_string();
        assert!(
            error.ends_with("\"extends\" chains more than 8 files (a cycle?)"),
            "{error}"
        );
    }

    /// Lexical: `.` dropped, `..` cancels the folder before it (a leading one stays), an
    /// absolute path is left alone; `rebase_paths` applies it to the FMUs and the input CSV.
    #[test]
    fn paths_are_rebased_lexically() {
        for (dir, path, expected) in [
            (".", "a.fmu", "a.fmu"),
            ("lib", "./a.fmu", "lib/a.fmu"),
            ("lib", "../fmu/a.fmu", "fmu/a.fmu"),
            ("lib/sub", "../../a.fmu", "a.fmu"),
            ("..", "a.fmu", "../a.fmu"),
            ("lib", "/abs/a.fmu", "/abs/a.fmu"),
        ] {
            assert_eq!(rebase(Path::new(dir), path), expected, "{dir} + {path}");
        }
        let mut description: SystemDescription = serde_json::from_str(
            r#"{ "fmus": [{ "path": "a.fmu", "name": "a" }, { "path": "/abs/b.fmu", "name": "b" }],
                 "input_csv": "in.csv", "stop_time": 1, "step_size": 0.1 }"#,
        )
        .unwrap();
        description.rebase_paths(Path::new("systems"));
        let paths: Vec<&str> = description.fmus.iter().map(|f| f.path.as_str()).collect();
        assert_eq!(paths, ["systems/a.fmu", "/abs/b.fmu"]);
        assert_eq!(description.input_csv.as_deref(), Some("systems/in.csv"));
    }

    /// What a file leaves out: no connections, signals or records, from time 0, every
    /// step recorded, connections exchanged in initialization (docs/master.md).
    #[test]
    fn a_minimal_file_gets_the_documented_defaults() {
        let minimal = r#"{ "fmus": [{ "path": "a.fmu", "name": "a" }], "stop_time": 1, "step_size": 0.1 }"#;
        let description: SystemDescription = serde_json::from_str(minimal).unwrap();
        assert!(description.connections.is_empty() && description.signals.is_empty());
        assert!(description.record.is_empty() && description.input_csv.is_none());
        assert_eq!((description.start_time, description.output_interval), (0.0, None));
        assert!(description.initial_exchange);
        let without = minimal.replace(r#""step_size": 0.1"#, r#""step_size": 0.1, "initial_exchange": false"#);
        let description: SystemDescription = serde_json::from_str(&without).unwrap();
        assert!(!description.initial_exchange);
    }

    #[test]
    fn connections_are_written_two_ways() {
        let text = ConnectionSpec::Text(" a.y ->b.u ".into());
        assert_eq!(text.ends().unwrap(), ("a.y".to_string(), "b.u".to_string()));
        let pair = ConnectionSpec::Pair {
            from: "a".into(),
            to: "b".into(),
        };
        assert_eq!(pair.ends().unwrap(), ("a".to_string(), "b".to_string()));
    }

    #[test]
    fn a_signals_field_is_named_by_the_input_it_drives() {
        let mut description: SystemDescription = serde_json::from_str(
            r#"{ "fmus": [{ "path": "a.fmu", "name": "a" }], "stop_time": 1, "step_size": 0.1,
                 "signals": [{ "to": "a.u", "kind": "step", "time": 0.5, "after": 2 },
                             { "to": "a.f", "kind": "pulse", "time": 0.2, "duration": 0.1, "amplitude": 3 }] }"#,
        )
        .unwrap();
        assert_eq!(description.signal_field("a.f.amplitude"), Ok(Some((1, "amplitude"))));
        assert_eq!(description.signal_field("a.u.time"), Ok(Some((0, "time"))));
        assert_eq!(description.signal_field("a.k"), Ok(None), "a variable's name");
        assert_eq!(description.signal_field("a.v.time"), Ok(None), "no signal into a.v");
        assert_eq!(
            description.signal_field("a.f.amplitud"),
            Err("the pulse signal into a.f has no field 'amplitud' (fields: time, duration, amplitude, offset)".into())
        );
        *description.signals[1].shape.field_mut("time").unwrap() = 0.7;
        let pulse = &description.signals[1].shape;
        assert_eq!((pulse.field("time"), pulse.field("after")), (Some(0.7), None));
        assert_eq!((pulse.at(0.65), pulse.at(0.75), pulse.at(0.85)), (0.0, 3.0, 0.0));
        for (shape, fields) in [
            (r#"{ "kind": "constant", "value": 1 }"#, vec!["value"]),
            (
                r#"{ "kind": "step", "time": 1, "after": 2 }"#,
                vec!["time", "before", "after"],
            ),
            (r#"{ "kind": "ramp", "slope": 1 }"#, vec!["start", "slope", "offset"]),
            (
                r#"{ "kind": "pulse", "time": 1, "duration": 1, "amplitude": 1 }"#,
                vec!["time", "duration", "amplitude", "offset"],
            ),
        ] {
            let mut shape: Shape = serde_json::from_str(shape).unwrap();
            for (n, field) in fields.iter().enumerate() {
                *shape.field_mut(field).unwrap() = n as f64 + 10.0;
            }
            let read: Vec<Option<f64>> = fields.iter().map(|field| shape.field(field)).collect();
            assert_eq!(
                read,
                (0..fields.len()).map(|n| Some(n as f64 + 10.0)).collect::<Vec<_>>()
            );
            assert_eq!(shape.fields().1, fields.as_slice());
        }
    }
}
