//! The system description: what `examples/robot.json` holds (see docs/master.md).
//!
//! Plain data, `Clone + Send`: a parallel sweep builds one [`crate::system::System`] per worker
//! from one description, changing parameters in each copy.

use crate::error::{Error, Result, system};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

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

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Value {
    Bool(bool),
    Number(f64),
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
    /// `amplitude` from `time` for `duration` seconds, 0 otherwise: a push of
    /// `amplitude * duration` newton-seconds on a force input.
    Pulse {
        time: f64,
        duration: f64,
        amplitude: f64,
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
    pub fn at(&self, t: f64) -> f64 {
        match *self {
            Shape::Constant { value } => value,
            Shape::Step { time, before, after } => {
                if t >= time {
                    after
                } else {
                    before
                }
            }
            Shape::Pulse {
                time,
                duration,
                amplitude,
            } => {
                if t >= time && t < time + duration {
                    amplitude
                } else {
                    0.0
                }
            }
            Shape::Ramp { start, slope, offset } => {
                if t <= start {
                    offset
                } else {
                    offset + slope * (t - start)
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
    /// Inside an SSP archive (the archive's bytes; its name for messages).
    Archive {
        name: String,
        bytes: Arc<Vec<u8>>,
    },
}

impl SystemDescription {
    pub fn from_json(file: &str, text: &str, base: Base) -> Result<SystemDescription> {
        let mut description: SystemDescription = serde_json::from_str(text).map_err(|e| Error::Parse {
            file: file.into(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })?;
        description.base = base;
        Ok(description)
    }

    pub fn from_json_file(path: &Path) -> Result<SystemDescription> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::File {
            file: path.display().to_string(),
            message: e.to_string(),
        })?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        SystemDescription::from_json(&path.display().to_string(), &text, Base::Dir(dir))
    }

    /// The robot closed loop that `cosim run` runs without a file. Its FMU paths
    /// (`target/fmu/…`) are taken from the current directory when they exist there, else
    /// from the workspace the `cosim` binary was built in (`<workspace>/target/<profile>/cosim`),
    /// so the binary also works when started from elsewhere.
    pub fn default_robot() -> SystemDescription {
        let mut description = SystemDescription::from_json("default system", DEFAULT_SYSTEM, Base::CurrentDir)
            .expect("the embedded system parses");
        let first = description
            .fmus
            .first()
            .map(|f| PathBuf::from(&f.path))
            .unwrap_or_default();
        if !first.exists() {
            let workspace = std::env::current_exe()
                .ok()
                .and_then(|exe| Some(exe.parent()?.parent()?.parent()?.to_path_buf()));
            if let Some(workspace) = workspace.filter(|w| w.join(&first).exists()) {
                description.base = Base::Dir(workspace);
            }
        }
        description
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

/// The default system, embedded so `cosim run` works from the workspace root.
pub const DEFAULT_SYSTEM: &str = include_str!("default_system.json");
