//! The study file (docs/sweep.md): a base system, what to vary and how, the metrics and the
//! stop condition. [`Study::load`] reads it and checks all of it against the FMUs' model
//! descriptions before any run, each message naming the file and the culprit.

use super::design::{self, Points, Range, Scale};
use super::metrics::{Condition, Kind, KindName, Metric};
use crate::error::{Result, file_error};
use crate::fmu::FmuSet;
use crate::unpack::Limits;
use fmi2_model_description::{Causality, ScalarVariable, VarType};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use system_description::names::{NamedInstance, Names, split_name};
use system_description::timing::Timing;
use system_description::{SystemDescription, Value};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    /// The base system file, relative to the study file.
    system: String,
    start_time: Option<f64>,
    stop_time: Option<f64>,
    step_size: Option<f64>,
    output_interval: Option<f64>,
    /// Parameters set in every run, `instance.name` → value.
    #[serde(default)]
    parameters: BTreeMap<String, Value>,
    design: Option<DesignFile>,
    seeds: Option<SeedsFile>,
    metrics: Vec<MetricFile>,
    stop_when: Option<String>,
    best: Option<BestFile>,
    /// Runs allowed at most (default [`design::MAX_RUNS`]).
    max_runs: Option<u64>,
}

/// A design as its file gives it, before its parameters are looked up.
enum RawDesign {
    Axes(Vec<Vec<Value>>),
    Ranges(Vec<Range>),
    Points(Vec<Vec<Value>>),
}

/// One parameter's checked part of a design: its values, or its sampled range and
/// whether its samples are rounded.
enum Checked {
    Values(Vec<f64>),
    Range(Range, bool),
}

impl Checked {
    fn values(self) -> Option<Vec<f64>> {
        match self {
            Checked::Values(values) => Some(values),
            Checked::Range(..) => None,
        }
    }

    fn range(self) -> Option<(Range, bool)> {
        match self {
            Checked::Range(range, whole) => Some((range, whole)),
            Checked::Values(_) => None,
        }
    }
}

#[derive(Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
enum DesignFile {
    Grid {
        parameters: Vec<AxisFile>,
    },
    Random {
        count: usize,
        seed: u64,
        parameters: Vec<RangeFile>,
    },
    LatinHypercube {
        count: usize,
        seed: u64,
        parameters: Vec<RangeFile>,
    },
    List {
        parameters: Vec<String>,
        points: Vec<Vec<Value>>,
    },
}

/// A grid axis: its values, or `count` values from `from` to `to`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisFile {
    parameter: String,
    values: Option<Vec<Value>>,
    from: Option<f64>,
    to: Option<f64>,
    count: Option<usize>,
    #[serde(default)]
    scale: Scale,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeFile {
    parameter: String,
    from: f64,
    to: f64,
    #[serde(default)]
    scale: Scale,
}

/// Monte Carlo: every design point runs once per seed, `first`, `first + 1`, ...
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SeedsFile {
    parameter: String,
    count: usize,
    #[serde(default = "one")]
    first: i64,
}

fn one() -> i64 {
    1
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MetricFile {
    name: String,
    kind: String,
    variable: Option<String>,
    when: Option<String>,
    #[serde(default)]
    target: f64,
    band: Option<f64>,
    from: Option<f64>,
    to: Option<f64>,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Goal {
    #[default]
    Min,
    Max,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BestFile {
    metric: String,
    #[serde(default)]
    goal: Goal,
}

/// A varied parameter (or a signal's field): its column name, and where it goes in the
/// description.
#[derive(Clone, Debug)]
pub struct Varied {
    pub name: String,
    target: Target,
}

#[derive(Clone, Debug)]
enum Target {
    /// A parameter of an instance.
    Parameter { instance: usize, parameter: String },
    /// A field of a signal of the base system (`instance.input.field`): its time, its amplitude, ...
    Signal { signal: usize, field: &'static str },
}

/// The metric that picks the best run in the summary.
#[derive(Clone, Copy, Debug)]
pub struct Best {
    pub metric: usize,
    pub goal: Goal,
}

/// A checked study: run `r` is design point `r / seeds`, seed `first + r % seeds`.
pub struct Study {
    /// The study file, for messages.
    pub file: String,
    /// The base system with the study's times, fixed parameters and recorded variables.
    pub description: SystemDescription,
    pub fmus: FmuSet,
    /// The design's parameters, then the seed parameter (the output's columns).
    pub varied: Vec<Varied>,
    points: Points,
    /// The first seed and how many (1 and no seed parameter without Monte Carlo).
    seeds: (i64, usize),
    pub metrics: Vec<Metric>,
    pub stop_when: Option<Condition>,
    pub best: Option<Best>,
    /// The arguments of `cosim run` that make every run of the study before its varied
    /// `--param`s: the base system, the study's times, its fixed parameters.
    pub run_arguments: Vec<String>,
}

impl Study {
    /// Reads and checks a study; loads the base system's FMUs once.
    pub fn load(path: &Path, limits: Limits) -> Result<Study> {
        let text = system_description::read::read_capped(path, system_description::read::STUDY_FILE)?;
        let dir = path.parent().unwrap_or(Path::new(""));
        Study::from_json(&path.display().to_string(), &text, dir, limits)
    }

    /// A study from its JSON text: `file` names it in messages, `dir` is where its
    /// `system` path is relative to.
    pub fn from_json(file: &str, text: &str, dir: &Path, limits: Limits) -> Result<Study> {
        let file = file.to_string();
        let study: StudyFile = system_description::error::parse_json(&file, text)?;
        let base = dir.join(&study.system);
        let mut description = SystemDescription::load(&base)?;
        let run_arguments = run_arguments(&base, &study);
        override_times(&mut description, &study)?;
        Timing::check(&description).map_err(|e| file_error(Path::new(&file), format!("{e}")))?;
        let fmus = FmuSet::load_with(&description, limits)?;
        let loaded = fmus.for_instances(&description.fmus)?;
        let named = description.fmus.iter().zip(&loaded).map(|(spec, fmu)| NamedInstance {
            name: &spec.name,
            fmu: &fmu.name,
            model: &fmu.description,
        });
        let check = Check {
            file: &file,
            names: Names::new(named.collect())?,
            description: &description,
        };
        let fixed = check.fixed_parameters(&study.parameters)?;
        let (mut varied, points) = check.design(study.design.as_ref())?;
        let max_runs = study.max_runs.unwrap_or(design::MAX_RUNS);
        let seeds = match &study.seeds {
            Some(seeds) => {
                let (target, variable) = check.parameter(&seeds.parameter, "seeds")?;
                if seeds.count == 0 {
                    return Err(check.error("seeds: count must be at least 1"));
                }
                let last = seeds.first.saturating_add(seeds.count as i64 - 1);
                for seed in [seeds.first, last] {
                    check.value(variable, &seeds.parameter, &Value::Number(seed as f64))?;
                }
                varied.push(target);
                (seeds.first, seeds.count)
            }
            None => (1, 1),
        };
        check.distinct(&varied)?;
        check.within_limit(points.count().saturating_mul(seeds.1 as u64), max_runs)?;
        let metrics = check.metrics(&study.metrics, &description, &varied)?;
        let stop_when = study
            .stop_when
            .as_deref()
            .map(|text| check.condition(text, "stop_when"))
            .transpose()?;
        let best = study.best.as_ref().map(|best| check.best(best, &metrics)).transpose()?;
        drop(check);
        for (target, value) in fixed {
            set(&mut description, &target, value);
        }
        description.record = recorded(&metrics, stop_when.as_ref());
        Ok(Study {
            file,
            description,
            fmus,
            varied,
            points,
            seeds,
            metrics,
            stop_when,
            best,
            run_arguments,
        })
    }

    /// The varied parameters that are the design's, not the seed's.
    pub fn design_parameters(&self) -> &[Varied] {
        let seeded = self.varied.len() > self.points.dimensions();
        &self.varied[..self.varied.len() - usize::from(seeded)]
    }

    /// The arguments of `cosim run` (after `run`) that repeat run `run` as one run of the
    /// system: the study's, then every varied value (shortest round-trip digits).
    pub fn run_command(&self, run: usize) -> Vec<String> {
        let mut arguments = self.run_arguments.clone();
        for (varied, value) in self.varied.iter().zip(self.values(run)) {
            arguments.extend(["--param".to_string(), format!("{}={value}", varied.name)]);
        }
        arguments
    }

    /// Every run: design points × seeds.
    pub fn runs(&self) -> usize {
        // At most the study's `max_runs`: checked at load.
        self.points.count() as usize * self.seeds.1
    }

    /// The varied values of a run, in column order.
    pub fn values(&self, run: usize) -> Vec<f64> {
        let (first, count) = self.seeds;
        let mut values = self.points.point(run / count);
        if self.varied.len() > values.len() {
            values.push((first + (run % count) as i64) as f64);
        }
        values
    }

    /// Whether the design's points fill a grid of their values (a grid, or no design):
    /// the sweep's page draws a heat map of those, a scatter of the others.
    pub fn is_grid(&self) -> bool {
        matches!(self.points, Points::Grid(_) | Points::Single)
    }

    /// A varied parameter's value in the base system, before the study varies it: the
    /// system's (or the study's fixed parameters'), else the model description's start.
    pub fn base_value(&self, varied: &Varied) -> Option<f64> {
        let (instance, parameter) = match &varied.target {
            Target::Parameter { instance, parameter } => (*instance, parameter),
            Target::Signal { signal, field } => return self.description.signals[*signal].shape.field(field),
        };
        let spec = &self.description.fmus[instance];
        let model = &self.fmus.get(&spec.path)?.description;
        let variable = model.variable(parameter)?;
        match spec.parameters.get(parameter) {
            Some(value) => crate::system::number_for(model, variable, value, "").ok(),
            None => variable
                .start
                .as_deref()
                .and_then(system_description::values::number_text),
        }
    }

    /// The system of one run: the base with its varied values set.
    pub fn description_of(&self, values: &[f64]) -> SystemDescription {
        let mut description = self.description.clone();
        for (varied, value) in self.varied.iter().zip(values) {
            set(&mut description, &varied.target, Value::Number(*value));
        }
        description
    }
}

/// Sets a parameter, or a signal's field (a number: checked at load).
fn set(description: &mut SystemDescription, target: &Target, value: Value) {
    match (target, value) {
        (Target::Parameter { instance, parameter }, value) => {
            description.fmus[*instance].parameters.insert(parameter.clone(), value);
        }
        (Target::Signal { signal, field }, Value::Number(x)) => {
            if let Some(slot) = description.signals[*signal].shape.field_mut(field) {
                *slot = x;
            }
        }
        (Target::Signal { .. }, _) => unreachable!("a signal's field takes a number: checked at load"),
    }
}

/// `cosim run BASE [--start S] [--stop S] [--step S] [--output-interval S] [--param ...]`:
/// the base system with what the study sets in every run.
fn run_arguments(base: &Path, study: &StudyFile) -> Vec<String> {
    let mut arguments = vec![base.display().to_string()];
    let times = [
        ("--start", study.start_time),
        ("--stop", study.stop_time),
        ("--step", study.step_size),
        ("--output-interval", study.output_interval),
    ];
    for (option, value) in times {
        if let Some(value) = value {
            arguments.extend([option.to_string(), value.to_string()]);
        }
    }
    for (name, value) in &study.parameters {
        let value = match value {
            Value::Bool(b) => b.to_string(),
            Value::Text(item) => item.clone(),
            Value::Number(x) => x.to_string(),
        };
        arguments.extend(["--param".to_string(), format!("{name}={value}")]);
    }
    arguments
}

/// The study's times over the base system's.
fn override_times(description: &mut SystemDescription, study: &StudyFile) -> Result<()> {
    let settings = crate::settings::Settings {
        start_time: study.start_time,
        stop_time: study.stop_time,
        step_size: study.step_size,
        output_interval: study.output_interval,
        ..Default::default()
    };
    settings.apply(description)
}

/// The variables the metrics and the stop condition read, each once.
fn recorded(metrics: &[Metric], stop_when: Option<&Condition>) -> Vec<String> {
    let mut record: Vec<String> = Vec::new();
    for variable in metrics
        .iter()
        .map(|m| &m.variable)
        .chain(stop_when.map(|c| &c.variable))
    {
        if !record.contains(variable) {
            record.push(variable.clone());
        }
    }
    record
}

/// The checks of one study against its system's names and model descriptions.
struct Check<'a> {
    file: &'a str,
    names: Names<'a>,
    /// The base system, for its signals.
    description: &'a SystemDescription,
}

impl Check<'_> {
    fn error(&self, message: impl std::fmt::Display) -> crate::Error {
        file_error(Path::new(self.file), message.to_string())
    }

    /// `instance.name` of a parameter: where it goes, and its variable.
    fn parameter(&self, qualified: &str, context: &str) -> Result<(Varied, &ScalarVariable)> {
        let id = self
            .names
            .variable(qualified, &format!("{}: {context}: parameter '{qualified}'", self.file))?;
        let variable = self.names.get(id);
        if variable.causality != Causality::Parameter {
            return Err(self.error(format!(
                "{context}: '{qualified}' is not a parameter (causality {})",
                variable.causality
            )));
        }
        let varied = Varied {
            name: qualified.to_string(),
            target: Target::Parameter {
                instance: id.instance,
                parameter: variable.name.clone(),
            },
        };
        Ok((varied, variable))
    }

    /// What a design or the fixed parameters may set: a parameter `instance.name`, or the
    /// field of the base system's signal into `instance.input` (`instance.input.field`,
    /// no variable).
    fn settable(&self, qualified: &str, context: &str) -> Result<(Varied, Option<&ScalarVariable>)> {
        match self.description.signal_field(qualified) {
            Ok(Some((signal, field))) => Ok((
                Varied {
                    name: qualified.to_string(),
                    target: Target::Signal { signal, field },
                },
                None,
            )),
            Ok(None) => self
                .parameter(qualified, context)
                .map(|(varied, variable)| (varied, Some(variable))),
            Err(why) => Err(self.error(format!("{context}: parameter '{qualified}': {why}"))),
        }
    }

    /// A value of a parameter (of its type, within its range) or of a signal's field (a
    /// finite number).
    fn settable_value(&self, variable: Option<&ScalarVariable>, qualified: &str, value: &Value) -> Result<f64> {
        match (variable, value) {
            (Some(variable), _) => self.value(variable, qualified, value),
            (None, Value::Number(x)) if x.is_finite() => Ok(*x),
            (None, _) => Err(self.error(format!(
                "parameter '{qualified}': a signal's field takes a finite number"
            ))),
        }
    }

    /// A value the variable takes: of its type, within its min and max.
    fn value(&self, variable: &ScalarVariable, qualified: &str, value: &Value) -> Result<f64> {
        let context = format!("{}: parameter '{qualified}'", self.file);
        let model = split_name(qualified)
            .and_then(|(instance, _)| self.names.instance(instance, &context).ok())
            .map(|instance| self.names.model(instance))
            .ok_or_else(|| self.error(format!("parameter '{qualified}': no such instance")))?;
        let x = crate::system::number_for(model, variable, value, &context)?;
        let bound = |text: &Option<String>| text.as_deref().and_then(|t| t.trim().parse::<f64>().ok());
        let number = system_description::error::number;
        if let Some(min) = bound(&variable.min).filter(|min| x < *min) {
            return Err(self.error(format!(
                "parameter '{qualified}': {} is below its min {}",
                number(x),
                number(min)
            )));
        }
        if let Some(max) = bound(&variable.max).filter(|max| x > *max) {
            return Err(self.error(format!(
                "parameter '{qualified}': {} is above its max {}",
                number(x),
                number(max)
            )));
        }
        Ok(x)
    }

    fn fixed_parameters(&self, parameters: &BTreeMap<String, Value>) -> Result<Vec<(Target, Value)>> {
        let mut fixed = Vec::new();
        for (qualified, value) in parameters {
            let (varied, variable) = self.settable(qualified, "parameters")?;
            self.settable_value(variable, qualified, value)?;
            fixed.push((varied.target, value.clone()));
        }
        Ok(fixed)
    }

    /// The design's parameters and points (one empty point without a design), every
    /// value checked, the points counted against the limit before any is made.
    fn design(&self, design: Option<&DesignFile>) -> Result<(Vec<Varied>, Points)> {
        let Some(design) = design else {
            return Ok((Vec::new(), Points::Single));
        };
        let raw = self.raw_design(design)?;
        let names: Vec<&str> = match design {
            DesignFile::Grid { parameters } => parameters.iter().map(|a| a.parameter.as_str()).collect(),
            DesignFile::Random { parameters, .. } | DesignFile::LatinHypercube { parameters, .. } => {
                parameters.iter().map(|r| r.parameter.as_str()).collect()
            }
            DesignFile::List { parameters, .. } => parameters.iter().map(String::as_str).collect(),
        };
        if names.is_empty() {
            return Err(self.error("design: no parameters"));
        }
        let mut varied = Vec::with_capacity(names.len());
        let mut checked = Vec::with_capacity(names.len());
        for (position, name) in names.iter().enumerate() {
            let (target, variable) = self.settable(name, "design")?;
            checked.push(self.checked_values(&raw, position, variable, name)?);
            varied.push(target);
        }
        Ok((varied, self.points(design, raw, checked)?))
    }

    /// What a design's file gives before its parameters are known: the grid's axes, the
    /// sample's ranges, the list's points (each checked for its form).
    fn raw_design(&self, design: &DesignFile) -> Result<RawDesign> {
        Ok(match design {
            DesignFile::Grid { parameters } => {
                RawDesign::Axes(parameters.iter().map(|axis| self.axis(axis)).collect::<Result<_>>()?)
            }
            DesignFile::Random { count, parameters, .. } | DesignFile::LatinHypercube { count, parameters, .. } => {
                if *count == 0 {
                    return Err(self.error("design: count must be at least 1"));
                }
                let ranges = parameters
                    .iter()
                    .map(|r| self.range(&r.parameter, Some(r.from), Some(r.to), r.scale, 2))
                    .collect::<Result<Vec<Range>>>()?;
                RawDesign::Ranges(ranges)
            }
            DesignFile::List { parameters, points } => {
                self.list_shape(parameters.len(), points)?;
                RawDesign::Points(points.clone())
            }
        })
    }

    /// The values of parameter `position`, each checked against its variable (a signal's
    /// field has none): a grid's axis, a list's column, or a sample's two ends (rounded
    /// for an Integer parameter, whose samples are rounded to the nearest whole number).
    fn checked_values(
        &self,
        raw: &RawDesign,
        position: usize,
        variable: Option<&ScalarVariable>,
        name: &str,
    ) -> Result<Checked> {
        let check = |value: &Value| self.settable_value(variable, name, value);
        Ok(match raw {
            RawDesign::Axes(axes) => Checked::Values(axes[position].iter().map(check).collect::<Result<_>>()?),
            RawDesign::Points(points) => {
                Checked::Values(points.iter().map(|p| check(&p[position])).collect::<Result<_>>()?)
            }
            RawDesign::Ranges(ranges) => {
                let whole = variable.is_some_and(|variable| variable.var_type != VarType::Real);
                let range = ranges[position];
                for end in [range.from, range.to] {
                    check(&Value::Number(if whole { end.round() } else { end }))?;
                }
                Checked::Range(range, whole)
            }
        })
    }

    /// The points of a checked design.
    fn points(&self, design: &DesignFile, raw: RawDesign, checked: Vec<Checked>) -> Result<Points> {
        let values = |checked: Vec<Checked>| checked.into_iter().filter_map(Checked::values).collect::<Vec<_>>();
        Ok(match design {
            DesignFile::Grid { .. } => Points::Grid(values(checked)),
            DesignFile::List { .. } => {
                let columns = values(checked);
                let rows = columns.first().map_or(0, Vec::len);
                Points::Table((0..rows).map(|row| columns.iter().map(|c| c[row]).collect()).collect())
            }
            DesignFile::Random { count, seed, .. } => {
                let (ranges, whole) = checked.into_iter().filter_map(Checked::range).unzip();
                Points::Random {
                    ranges,
                    whole,
                    count: *count,
                    seed: *seed,
                }
            }
            DesignFile::LatinHypercube { count, seed, .. } => {
                if *count > design::MAX_LATIN_HYPERCUBE {
                    return Err(self.error(format!(
                        "design: a Latin hypercube of {count} points is more than the {} it may have (it is built in memory; use several with different seeds)",
                        design::MAX_LATIN_HYPERCUBE
                    )));
                }
                let RawDesign::Ranges(ranges) = raw else {
                    unreachable!("a sample has ranges")
                };
                let whole: Vec<bool> = checked.into_iter().filter_map(Checked::range).map(|(_, w)| w).collect();
                let mut points = design::latin_hypercube(&ranges, *count, *seed);
                for point in &mut points {
                    for (value, _) in point.iter_mut().zip(&whole).filter(|(_, whole)| **whole) {
                        *value = value.round();
                    }
                }
                Points::Table(points)
            }
        })
    }

    /// Refuses more runs than `max_runs` before any is made.
    fn within_limit(&self, runs: u64, max_runs: u64) -> Result<()> {
        if runs <= max_runs {
            return Ok(());
        }
        let count = if runs == u64::MAX {
            "more than 18446744073709551614".to_string()
        } else {
            runs.to_string()
        };
        Err(self.error(format!(
            "{count} runs are more than the limit of {max_runs} (set \"max_runs\" in the study to allow more)"
        )))
    }

    fn axis(&self, axis: &AxisFile) -> Result<Vec<Value>> {
        let context = format!("design: parameter '{}'", axis.parameter);
        match (&axis.values, axis.count) {
            (Some(values), None) if axis.from.is_none() && axis.to.is_none() => {
                if values.is_empty() {
                    return Err(self.error(format!("{context}: no values")));
                }
                Ok(values.clone())
            }
            (None, Some(count)) => {
                let range = self.range(&axis.parameter, axis.from, axis.to, axis.scale, count)?;
                Ok(range.values(count).into_iter().map(Value::Number).collect())
            }
            _ => Err(self.error(format!("{context}: expected values, or from, to and count"))),
        }
    }

    /// A range of `count` values, checked: finite ends, not empty, a log scale of one sign.
    fn range(&self, parameter: &str, from: Option<f64>, to: Option<f64>, scale: Scale, count: usize) -> Result<Range> {
        let context = format!("design: parameter '{parameter}'");
        let (Some(from), Some(to)) = (from, to) else {
            return Err(self.error(format!("{context}: expected values, or from, to and count")));
        };
        if count == 0 {
            return Err(self.error(format!("{context}: count must be at least 1")));
        }
        if !(from.is_finite() && to.is_finite()) {
            return Err(self.error(format!("{context}: from and to must be finite numbers")));
        }
        if !(to - from).is_finite() {
            return Err(self.error(format!(
                "{context}: the range from {from:e} to {to:e} is wider than a number can hold"
            )));
        }
        if from == to && count > 1 {
            return Err(self.error(format!(
                "{context}: empty range (from = to = {})",
                system_description::error::number(from)
            )));
        }
        if scale == Scale::Log && from * to <= 0.0 {
            return Err(self.error(format!("{context}: a log scale needs from and to of one sign, not 0")));
        }
        Ok(Range { from, to, scale })
    }

    fn list_shape(&self, parameters: usize, points: &[Vec<Value>]) -> Result<()> {
        if points.is_empty() {
            return Err(self.error("design: no points"));
        }
        match points.iter().position(|p| p.len() != parameters) {
            Some(bad) => Err(self.error(format!(
                "design: point {bad} has {} values for {parameters} parameters",
                points[bad].len()
            ))),
            None => Ok(()),
        }
    }

    fn distinct(&self, varied: &[Varied]) -> Result<()> {
        for (position, parameter) in varied.iter().enumerate() {
            if varied[..position].iter().any(|earlier| earlier.name == parameter.name) {
                return Err(self.error(format!("parameter '{}' is varied twice", parameter.name)));
            }
        }
        Ok(())
    }

    fn condition(&self, text: &str, context: &str) -> Result<Condition> {
        let condition = Condition::parse(text).map_err(|why| self.error(format!("{context} {why}")))?;
        self.number_variable(&condition.variable, &format!("{context} \"{text}\""))?;
        Ok(condition)
    }

    /// A variable a metric can read: one that exists and is a number (not a String).
    fn number_variable(&self, qualified: &str, context: &str) -> Result<()> {
        let id = self.names.variable(qualified, &format!("{}: {context}", self.file))?;
        if self.names.get(id).var_type == VarType::String {
            return Err(self.error(format!("{context}: '{qualified}' is a String variable, not a number")));
        }
        Ok(())
    }

    fn metrics(&self, files: &[MetricFile], description: &SystemDescription, varied: &[Varied]) -> Result<Vec<Metric>> {
        if files.is_empty() {
            return Err(self.error("metrics: none declared (a study computes at least one)"));
        }
        let mut metrics: Vec<Metric> = Vec::with_capacity(files.len());
        for file in files {
            let taken = crate::sweep::output::Columns::OWN.contains(&file.name.as_str())
                || varied.iter().any(|v| v.name == file.name);
            if file.name.chars().any(char::is_control) {
                return Err(self.error(format!(
                    "metric '{}': the name contains a control character (a column name is one line)",
                    file.name.escape_debug()
                )));
            }
            if file.name.is_empty() || taken {
                return Err(self.error(format!(
                    "metric '{}': the name is empty or taken by another column of the output",
                    file.name
                )));
            }
            if metrics.iter().any(|m| m.name == file.name) {
                return Err(self.error(format!("metric '{}' is declared twice", file.name)));
            }
            metrics.push(self.metric(file, description)?);
        }
        Ok(metrics)
    }

    fn metric(&self, file: &MetricFile, description: &SystemDescription) -> Result<Metric> {
        let context = format!("metric '{}'", file.name);
        let needs = |what: &str| self.error(format!("{context}: kind {} needs {what}", file.kind));
        let when = || {
            let text = file.when.as_deref().ok_or_else(|| needs("a condition (\"when\")"))?;
            self.condition(text, &context)
        };
        let name = KindName::parse(&file.kind)
            .map_err(|kinds| self.error(format!("{context}: unknown kind '{}' (kinds: {kinds})", file.kind)))?;
        let kind = match name {
            KindName::MaxAbs => Kind::MaxAbs,
            KindName::Rms => Kind::Rms,
            KindName::Mean => Kind::Mean,
            KindName::Min => Kind::Min,
            KindName::Max => Kind::Max,
            KindName::Final => Kind::Final,
            KindName::Any => Kind::Any(when()?),
            KindName::FirstTime => Kind::FirstTime(when()?),
            KindName::Fraction => Kind::Fraction(when()?),
            KindName::SettlingTime => match file.band {
                Some(band) if band > 0.0 && file.target.is_finite() => Kind::SettlingTime {
                    target: file.target,
                    band,
                },
                _ => return Err(needs("a band > 0 (and a finite target)")),
            },
        };
        let variable = match &kind {
            Kind::Any(c) | Kind::FirstTime(c) | Kind::Fraction(c) => c.variable.clone(),
            _ => {
                let variable = file.variable.as_deref().ok_or_else(|| needs("a variable"))?;
                self.number_variable(variable, &context)?;
                variable.to_string()
            }
        };
        let (start, stop) = (description.start_time, description.stop_time);
        let (from, to) = (file.from.unwrap_or(start), file.to.unwrap_or(stop));
        let number = system_description::error::number;
        if from > to {
            return Err(self.error(format!(
                "{context}: window from {} to {} s is empty",
                number(from),
                number(to)
            )));
        }
        let slack = description.step_size * 1e-6;
        if !(from >= start - slack && to <= stop + slack) {
            return Err(self.error(format!(
                "{context}: window {} to {} s is outside the run ({} to {} s)",
                number(from),
                number(to),
                number(start),
                number(stop)
            )));
        }
        Ok(Metric {
            name: file.name.clone(),
            kind,
            variable,
            from,
            to,
        })
    }

    fn best(&self, best: &BestFile, metrics: &[Metric]) -> Result<Best> {
        match metrics.iter().position(|m| m.name == best.metric) {
            Some(metric) => Ok(Best {
                metric,
                goal: best.goal,
            }),
            None => {
                let known: Vec<&str> = metrics.iter().map(|m| m.name.as_str()).collect();
                Err(self.error(format!(
                    "best: no metric '{}' (metrics: {})",
                    best.metric,
                    known.join(", ")
                )))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_model_description::ModelDescription;
    use system_description::test_models::{gain, names};

    /// A system of one instance `a` with a pulse into `a.u`.
    fn description() -> SystemDescription {
        SystemDescription::from_json(
            "s.json",
            r#"{ "fmus": [{ "path": "gain.fmu", "name": "a" }], "stop_time": 1, "step_size": 0.1,
                 "signals": [{ "to": "a.u", "kind": "pulse", "time": 0.5, "duration": 0.1, "amplitude": 2 }] }"#,
            Default::default(),
        )
        .unwrap()
    }

    /// The checks of `s.json` over `description`, whose instance `a` is `model`.
    fn checks_of<'a>(model: &'a ModelDescription, description: &'a SystemDescription) -> Check<'a> {
        Check {
            file: "s.json",
            names: names(&["a"], model).unwrap(),
            description,
        }
    }

    #[test]
    fn a_metric_name_is_one_line() {
        let (model, description) = (gain(), description());
        let check = checks_of(&model, &description);
        let files: Vec<MetricFile> =
            serde_json::from_str(r#"[{ "name": "max\ny", "kind": "final", "variable": "a.y" }]"#).unwrap();
        assert_eq!(
            check.metrics(&files, &description, &[]).unwrap_err().to_string(),
            "s.json: metric 'max\\ny': the name contains a control character (a column name is one line)"
        );
    }

    #[test]
    fn metrics_read_numbers_only() {
        let (model, description) = (gain(), description());
        let check = checks_of(&model, &description);
        assert!(check.number_variable("a.y", "metric 'm'").is_ok());
        assert_eq!(
            check.number_variable("a.label", "metric 'm'").unwrap_err().to_string(),
            "s.json: metric 'm': 'a.label' is a String variable, not a number"
        );
    }

    #[test]
    fn a_design_sets_parameters_and_the_fields_of_signals() {
        let (model, mut base) = (gain(), description());
        let check = checks_of(&model, &base);
        let (push, variable) = check.settable("a.u.amplitude", "design").unwrap();
        assert!(variable.is_none(), "a signal's field has no variable");
        let (gain, variable) = check.settable("a.k", "design").unwrap();
        assert_eq!(variable.map(|v| v.name.as_str()), Some("k"));
        assert_eq!(
            check.settable("a.u.size", "design").unwrap_err().to_string(),
            "s.json: design: parameter 'a.u.size': the pulse signal into a.u has no field 'size' (fields: time, duration, amplitude, offset)"
        );
        assert_eq!(
            check
                .settable_value(None, "a.u.time", &Value::Bool(true))
                .unwrap_err()
                .to_string(),
            "s.json: parameter 'a.u.time': a signal's field takes a finite number"
        );
        drop(check);
        set(&mut base, &push.target, Value::Number(-3.0));
        set(&mut base, &gain.target, Value::Number(0.0));
        assert_eq!(base.signals[0].shape.field("amplitude"), Some(-3.0));
        assert_eq!(base.fmus[0].parameters["k"], Value::Number(0.0));
    }
}
