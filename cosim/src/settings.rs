//! What a caller changes on a system before it runs: parameter files, `instance.name=value`
//! parameters, times, the algorithm. `cosim run` and the Python package both build a
//! [`Settings`] and apply it here, so a parameter means the same, and is refused with the
//! same words, from either.

use crate::error::{Result, system};
use std::path::PathBuf;
use system_description::{Algorithm, ParameterFile, SignalSpec, SystemDescription, Value};

/// The changes, each `None` or empty where the system's own value stays.
#[derive(Clone, Debug, Default)]
pub struct Settings {
    /// Parameter files applied in order over the system's values (later files win).
    pub parameter_files: Vec<PathBuf>,
    /// `instance.name=value`, as `--param` takes them, applied after the files.
    pub params: Vec<String>,
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub step_size: Option<f64>,
    pub output_interval: Option<f64>,
    pub algorithm: Option<Algorithm>,
    /// `Some(false)`: no exchange in initialization (`--no-initial-exchange`).
    pub initial_exchange: Option<bool>,
    /// The variables to record instead of the system's list.
    pub record: Option<Vec<String>>,
    /// Signals added to the system's own.
    pub signals: Vec<SignalSpec>,
}

impl Settings {
    /// Applies every change; the system checks later that each variable exists and is a
    /// parameter.
    pub fn apply(&self, description: &mut SystemDescription) -> Result<()> {
        for file in &self.parameter_files {
            ParameterFile::load(file)?.apply(description)?;
        }
        description.signals.extend(self.signals.iter().cloned());
        for param in &self.params {
            set_instance_parameter(description, param)?;
        }
        let times = [
            (self.start_time, &mut description.start_time),
            (self.stop_time, &mut description.stop_time),
            (self.step_size, &mut description.step_size),
        ];
        for (value, field) in times {
            if let Some(value) = value {
                *field = value;
            }
        }
        if let Some(interval) = self.output_interval {
            description.output_interval = Some(interval);
        }
        if let Some(algorithm) = self.algorithm {
            description.algorithm = algorithm;
        }
        if let Some(initial_exchange) = self.initial_exchange {
            description.initial_exchange = initial_exchange;
        }
        if let Some(record) = &self.record {
            description.record = record.clone();
        }
        Ok(())
    }
}

/// `jacobi`, or `gauss-seidel` (`gs`).
pub fn parse_algorithm(text: &str) -> std::result::Result<Algorithm, String> {
    match text {
        "jacobi" => Ok(Algorithm::Jacobi),
        "gauss-seidel" | "gs" => Ok(Algorithm::GaussSeidel),
        _ => Err(format!("unknown algorithm '{text}': use jacobi or gauss-seidel")),
    }
}

/// A value as the command line writes it: `true`, `false`, a number, or a name (an
/// Enumeration item, checked against the variable's type later).
pub fn parse_value(text: &str) -> Option<Value> {
    let name = |t: &str| {
        let mut chars = t.chars();
        chars.next().is_some_and(|c| c.is_alphabetic() || c == '_')
            && chars.all(|c| c.is_alphanumeric() || c == '_' || c == '-')
    };
    match text {
        "true" => Some(Value::Bool(true)),
        "false" => Some(Value::Bool(false)),
        t => t
            .parse()
            .ok()
            .map(Value::Number)
            .or_else(|| name(t).then(|| Value::Text(t.into()))),
    }
}

/// `instance.name=value` as `--param` takes it: the instance, the name and the value (the
/// design tool reads its `--param` here too).
pub fn parse_param(param: &str) -> Result<(&str, &str, Value)> {
    let bad = |why: &str| system(format!("--param {param}: {why}"));
    let (key, value) = param
        .split_once('=')
        .ok_or_else(|| bad("expected instance.name=value"))?;
    let (instance, name) = key.split_once('.').ok_or_else(|| bad("expected instance.name=value"))?;
    let value =
        parse_value(value).ok_or_else(|| bad(&format!("'{value}' is not a number, true/false or an item name")))?;
    Ok((instance, name, value))
}

/// Applies `instance.name=value` to the system description, or `instance.input.field=value`
/// to the field of the signal into `instance.input` (its `time`, `amplitude`, ...).
pub fn set_instance_parameter(description: &mut SystemDescription, param: &str) -> Result<()> {
    let bad = |why: &str| system(format!("--param {param}: {why}"));
    let (key, value) = param
        .split_once('=')
        .ok_or_else(|| bad("expected instance.name=value"))?;
    if let Some((signal, field)) = description.signal_field(key).map_err(|why| bad(&why))? {
        let Some(Value::Number(number)) = parse_value(value) else {
            return Err(bad(&format!("'{value}' is not a number (a signal's {field})")));
        };
        if let Some(slot) = description.signals[signal].shape.field_mut(field) {
            *slot = number;
        }
        return Ok(());
    }
    let (instance, name, value) = parse_param(param)?;
    let fmu = description
        .instance_mut(instance)
        .map_err(|known| bad(&format!("no instance '{instance}' (instances: {known})")))?;
    fmu.parameters.insert(name.to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use system_description::Base;

    fn robot() -> SystemDescription {
        let text = r#"{"fmus": [{"path": "p.fmu", "name": "plant"}, {"path": "c.fmu", "name": "controller"}],
                       "stop_time": 10, "step_size": 0.001}"#;
        SystemDescription::from_json("s.json", text, Base::CurrentDir).unwrap()
    }

    #[test]
    fn settings_change_only_what_they_name() {
        let mut description = robot();
        let settings = Settings {
            params: vec!["controller.k_tilt=-3000".into(), "plant.noise=false".into()],
            stop_time: Some(2.0),
            initial_exchange: Some(false),
            record: Some(vec!["plant.theta".into()]),
            ..Settings::default()
        };
        settings.apply(&mut description).unwrap();
        assert_eq!(description.fmus[1].parameters["k_tilt"], Value::Number(-3000.0));
        assert_eq!(description.fmus[0].parameters["noise"], Value::Bool(false));
        set_instance_parameter(&mut description, "controller.mode=lqr").unwrap();
        assert_eq!(
            description.fmus[1].parameters["mode"],
            Value::Text("lqr".into()),
            "an item, by name"
        );
        assert_eq!(
            (description.start_time, description.stop_time, description.step_size),
            (0.0, 2.0, 0.001)
        );
        assert!(!description.initial_exchange);
        assert_eq!(description.record, ["plant.theta"]);
    }

    #[test]
    fn a_signals_field_is_set_like_a_parameter() {
        let mut description = robot();
        let push =
            r#"{ "to": "plant.disturbance_force", "kind": "pulse", "time": 10, "duration": 0.1, "amplitude": 0.5 }"#;
        let settings = Settings {
            params: vec![
                "plant.disturbance_force.time=12.5".into(),
                "plant.disturbance_force.amplitude=-0.8".into(),
            ],
            signals: vec![serde_json::from_str(push).unwrap()],
            ..Settings::default()
        };
        settings.apply(&mut description).unwrap();
        let shape = &description.signals[0].shape;
        assert_eq!(
            (shape.field("time"), shape.field("amplitude"), shape.field("duration")),
            (Some(12.5), Some(-0.8), Some(0.1))
        );
        assert!(description.fmus[0].parameters.is_empty(), "no parameter of that name");
        let error = |param: &str| {
            set_instance_parameter(&mut description.clone(), param)
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            error("plant.disturbance_force.size=1"),
            "--param plant.disturbance_force.size=1: the pulse signal into plant.disturbance_force has no field 'size' (fields: time, duration, amplitude, offset)"
        );
        assert_eq!(
            error("plant.disturbance_force.time=late"),
            "--param plant.disturbance_force.time=late: 'late' is not a number (a signal's time)"
        );
    }

    #[test]
    fn a_bad_parameter_is_refused_with_what_was_written() {
        let error = |param: &str| set_instance_parameter(&mut robot(), param).unwrap_err().to_string();
        assert_eq!(error("k_tilt"), "--param k_tilt: expected instance.name=value");
        assert_eq!(error("k_tilt=1"), "--param k_tilt=1: expected instance.name=value");
        assert_eq!(
            error("controller.k_tilt=fast?"),
            "--param controller.k_tilt=fast?: 'fast?' is not a number, true/false or an item name"
        );
        assert_eq!(
            error("robot.k_tilt=1"),
            "--param robot.k_tilt=1: no instance 'robot' (instances: plant, controller)"
        );
    }
}
