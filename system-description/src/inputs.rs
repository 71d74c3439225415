//! Inputs from outside the system (signals, CSV columns) and the recorded variables.

use crate::SystemDescription;
use crate::Value;
use crate::connections::InputSources;
use crate::error::{Result, system};
use crate::names::{Names, VariableId, split_name};
use crate::signals::Source;
use crate::timing::Timing;
use crate::values::number_for;
use fmi2_model_description::{Causality, ScalarVariable, VarType, Variability};
use std::sync::Arc;

/// An input driven by a signal or a CSV column.
pub struct ExternalInput {
    pub to: VariableId,
    pub source: Source,
    /// The source as messages name it (`signal`, `in.csv column a.u`).
    pub what: String,
}

/// The signals, then the CSV columns, of a description; each input gets one source.
pub fn external_inputs(
    description: &SystemDescription,
    names: &Names,
    sources: &mut InputSources,
) -> Result<Vec<ExternalInput>> {
    let mut inputs = Vec::new();
    for signal in &description.signals {
        let source = Source::Shape(signal.shape.clone());
        let input = external(names, sources, &signal.to, source, "signal")?;
        if names.get(input.to).var_type != VarType::Real {
            let levels = signal.shape.levels().ok_or_else(|| {
                system(format!(
                    "signal into {}: a ramp takes values between whole numbers: only a Real input can follow it",
                    signal.to
                ))
            })?;
            check_members(names, input.to, &levels, |_| format!("signal into {}", signal.to))?;
        }
        inputs.push(input);
    }
    let Some(csv) = &description.input_csv else {
        return Ok(inputs);
    };
    let path = description.resolve(csv);
    let table = crate::csv::Table::read(&path)?;
    let time = Arc::new(table.columns[0].clone());
    for (plain, column) in table.names.iter().zip(&table.columns).skip(1) {
        let name = match &description.plain_input_instance {
            Some(instance) => &format!("{instance}.{plain}"),
            None => plain,
        };
        let id = names.variable(name, &format!("input file {}", path.display()))?;
        let variable = names.get(id);
        if variable.var_type != VarType::Real {
            check_members(names, id, column, |row| {
                format!("{}: line {}, column {plain}", path.display(), table.lines[row])
            })?;
        }
        let source = Source::Table {
            time: time.clone(),
            values: Arc::new(column.clone()),
            interpolate: interpolated(variable),
            cursor: 0,
        };
        let what = format!("{} column {name}", path.display());
        inputs.push(external(names, sources, name, source, &what)?);
    }
    Ok(inputs)
}

/// Whether a table column into `variable` is interpolated between rows: only a continuous
/// Real; a discrete Real, Integer, Boolean or Enumeration holds each row's value until the
/// next row's time, as fmpy and fmusim do.
pub fn interpolated(variable: &ScalarVariable) -> bool {
    variable.var_type == VarType::Real && variable.variability == Variability::Continuous
}

/// Refuses a value that is no member of the input's type (a fraction or an out-of-range
/// number for an Integer, anything but 0 or 1 for a Boolean, a number that is no item of
/// an Enumeration), naming where it came from: nothing is rounded or saturated.
fn check_members(names: &Names, id: VariableId, values: &[f64], place: impl Fn(usize) -> String) -> Result<()> {
    let (model, variable) = (names.model(id.instance), names.get(id));
    for (row, value) in values.iter().enumerate() {
        // The place is written only for the refusal, not for each of a long file's rows.
        if number_for(model, variable, &Value::Number(*value), "").is_err() {
            number_for(model, variable, &Value::Number(*value), &place(row))?;
        }
    }
    Ok(())
}

/// One outside source into the input `name`; `what` names the source in messages.
fn external(
    names: &Names,
    sources: &mut InputSources,
    name: &str,
    source: Source,
    what: &str,
) -> Result<ExternalInput> {
    let context = format!("{what} into {name}");
    let to = names.variable(name, &context)?;
    let variable = names.get(to);
    match (variable.causality, variable.variability) {
        // FMI 2.0 lets a master set a tunable parameter between steps (§2.2.7).
        (Causality::Input, _) | (Causality::Parameter, Variability::Tunable) => {}
        (Causality::Parameter, variability) => {
            return Err(system(format!(
                "{context}: '{name}' is a {variability} parameter: it keeps its value through a run (only inputs and tunable parameters can follow a signal)"
            )));
        }
        (causality, _) => {
            return Err(system(format!(
                "{context}: '{name}' is not an input (causality {causality})"
            )));
        }
    }
    if variable.var_type == VarType::String {
        return Err(system(format!("{context}: String inputs are not supported")));
    }
    sources.claim(names, to, what)?;
    Ok(ExternalInput {
        to,
        source,
        what: what.to_string(),
    })
}

/// What a user should know about the outside inputs before a run: the inputs of an
/// instance that the input file drives but leaves out (they keep their start values, as
/// fmpy warns), and a jump between the communication points of the instance it drives
/// (the fixed grid delays it to the next point; fmpy would add a point there).
pub fn warnings(
    description: &SystemDescription,
    names: &Names,
    sources: &InputSources,
    inputs: &[ExternalInput],
    timing: &Timing,
) -> Vec<String> {
    let mut warnings = Vec::new();
    if let Some(csv) = &description.input_csv {
        let mut driven: Vec<usize> = inputs
            .iter()
            .filter(|input| matches!(input.source, Source::Table { .. }))
            .map(|input| input.to.instance)
            .collect();
        driven.extend(
            description
                .plain_input_instance
                .iter()
                .filter_map(|i| names.instance(i, "").ok()),
        );
        driven.sort_unstable();
        driven.dedup();
        for instance in driven {
            let left_out: Vec<&str> = names
                .model(instance)
                .variables
                .iter()
                .filter(|v| v.causality == Causality::Input && !sources.holds(instance, v.value_reference))
                .map(|v| v.name.as_str())
                .collect();
            if !left_out.is_empty() {
                warnings.push(format!(
                    "input file {}: no column for input{} {} of '{}': {}",
                    description.resolve(csv).display(),
                    if left_out.len() == 1 { "" } else { "s" },
                    left_out.join(", "),
                    names.instance_name(instance),
                    if left_out.len() == 1 {
                        "it keeps its start value"
                    } else {
                        "they keep their start values"
                    }
                ));
            }
        }
    }
    let unrecorded = string_outputs_left_out(&description.record, names);
    if !unrecorded.is_empty() {
        warnings.push(format!(
            "String outputs are not recorded (cosim records numbers only): {}",
            unrecorded.join(", ")
        ));
    }
    for input in inputs {
        let period = timing.step_size * description.fmus[input.to.instance].step_multiple as f64;
        let off_grid = jumps(&input.source)
            .into_iter()
            .filter(|t| *t > timing.start_time && *t < timing.stop_time)
            .find_map(|t| between_points(t, timing.start_time, period).map(|points| (t, points)));
        if let Some((t, (before, after))) = off_grid {
            let source = match input.source {
                Source::Table { .. } => input.what.clone(),
                Source::Shape(_) => format!("signal into {}", names.qualified(input.to)),
            };
            warnings.push(format!(
                "{source}: the value jumps at t = {t:?}, between the communication points {before:?} and {after:?} of instance '{}': it takes effect at {after:?} (docs/master.md, \"FMUs from other tools\")",
                names.instance_name(input.to.instance)
            ));
        }
    }
    warnings
}

/// The String outputs that recording every output of an instance leaves out.
fn string_outputs_left_out(record: &[String], names: &Names) -> Vec<String> {
    let instances: Vec<usize> = match record.is_empty() {
        true => (0..names.count()).collect(),
        false => record.iter().filter_map(|r| names.instance(r, "").ok()).collect(),
    };
    instances
        .into_iter()
        .flat_map(|instance| {
            names
                .model(instance)
                .variables
                .iter()
                .enumerate()
                .filter(|(_, v)| v.causality == Causality::Output && v.var_type == VarType::String)
                .map(move |(index, _)| names.qualified(VariableId { instance, index }))
        })
        .collect()
}

/// The times at which a source jumps: a shape's steps, a table's repeated times with a
/// new value, and, where it is held rather than interpolated, each change of value.
fn jumps(source: &Source) -> Vec<f64> {
    match source {
        Source::Shape(shape) => shape.jumps(),
        Source::Table {
            time,
            values,
            interpolate,
            ..
        } => (1..time.len())
            .filter(|&i| values[i] != values[i - 1] && (!interpolate || time[i] == time[i - 1]))
            .map(|i| time[i])
            .collect(),
    }
}

/// The communication points around `t` when it falls strictly between two of them.
fn between_points(t: f64, start: f64, period: f64) -> Option<(f64, f64)> {
    let count = (t - start) / period;
    let nearest = count.round();
    if (count - nearest).abs() <= 1e-9 * nearest.abs().max(1.0) {
        return None;
    }
    let before = count.floor();
    Some((start + before * period, start + (before + 1.0) * period))
}

/// The recorded variables: each `instance.variable`, every output of each `instance`, or
/// every output of every instance when `record` is empty; String variables are left out.
pub fn recorded(record: &[String], names: &Names) -> Result<Vec<VariableId>> {
    let mut recorded: Vec<VariableId> = Vec::new();
    if record.is_empty() {
        recorded.extend((0..names.count()).flat_map(|instance| names.outputs_of(instance)));
    }
    for name in record {
        if split_name(name).is_none() {
            recorded.extend(names.outputs_of(names.instance(name, "record")?));
        } else {
            let id = names.variable(name, "record")?;
            if names.get(id).var_type == VarType::String {
                return Err(system(format!(
                    "record: '{name}' is a String variable: cosim records numbers only"
                )));
            }
            recorded.push(id);
        }
    }
    recorded.retain(|id| names.get(*id).var_type != VarType::String);
    Ok(recorded)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Base;
    use crate::test_models::{gain, names};

    fn description(fields: &str) -> SystemDescription {
        let json = format!(
            r#"{{ "fmus": [{{ "path": "g.fmu", "name": "a" }}, {{ "path": "g.fmu", "name": "b" }}],
                  "stop_time": 1, "step_size": 0.1 {fields} }}"#
        );
        SystemDescription::from_json("t.json", &json, Base::CurrentDir).unwrap()
    }

    /// A folder of its own, `cosim-<folder>-<pid>` in the temporary folder, holding an
    /// `in.csv` with `text`: the folder and the file.
    fn input_csv(folder: &str, text: &str) -> (std::path::PathBuf, std::path::PathBuf) {
        let dir = std::env::temp_dir().join(format!("cosim-{folder}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let csv = dir.join("in.csv");
        std::fs::write(&csv, text).unwrap();
        (dir, csv)
    }

    fn inputs(fields: &str) -> Result<Vec<String>> {
        let model = gain();
        let names = names(&["a", "b"], &model)?;
        let inputs = external_inputs(&description(fields), &names, &mut InputSources::default())?;
        Ok(inputs.iter().map(|input| names.qualified(input.to)).collect())
    }

    fn recorded_names(record: &[&str]) -> Result<Vec<String>> {
        let model = gain();
        let names = names(&["a", "b"], &model)?;
        let record: Vec<String> = record.iter().map(|r| r.to_string()).collect();
        Ok(recorded(&record, &names)?
            .iter()
            .map(|id| names.qualified(*id))
            .collect())
    }

    #[test]
    fn signals_and_csv_columns_drive_inputs() {
        let (dir, csv) = input_csv("inputs", "time,a.ni,b.u\n0,1,2\n");
        let fields = format!(
            r#", "signals": [{{ "to": "a.u", "kind": "constant", "value": 1 }}], "input_csv": "{}""#,
            csv.display()
        );
        assert_eq!(inputs(&fields).unwrap(), ["a.u", "a.ni", "b.u"]);
        let error = inputs(&format!(
            r#", "signals": [{{ "to": "b.u", "kind": "constant", "value": 1 }}], "input_csv": "{}""#,
            csv.display()
        ))
        .unwrap_err()
        .to_string();
        assert_eq!(
            error,
            format!(
                "input 'b.u' has two sources: 'signal' and '{} column b.u'",
                csv.display()
            )
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn only_inputs_of_a_number_type_take_signals() {
        let signal = |to: &str| format!(r#", "signals": [{{ "to": "{to}", "kind": "constant", "value": 1 }}]"#);
        assert_eq!(
            inputs(&signal("a.y")).unwrap_err().to_string(),
            "signal into a.y: 'a.y' is not an input (causality output)"
        );
        assert_eq!(
            inputs(&signal("a.q")).unwrap_err().to_string(),
            "signal into a.q: instance 'a' (gain.fmu) has no variable 'q'"
        );
    }

    #[test]
    fn tunable_parameters_take_signals_and_fixed_ones_are_refused_with_the_reason() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0"><ModelVariables>
            <ScalarVariable name="gain" valueReference="0" causality="parameter" variability="tunable"><Real start="1"/></ScalarVariable>
            <ScalarVariable name="mass" valueReference="1" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
            </ModelVariables></fmiModelDescription>"#;
        let model = fmi2_model_description::ModelDescription::parse("m.xml", xml).unwrap();
        let names = names(&["a", "b"], &model).unwrap();
        let drive = |to: &str| {
            let fields = format!(r#", "signals": [{{ "to": "{to}", "kind": "step", "time": 0.5, "after": 2 }}]"#);
            external_inputs(&description(&fields), &names, &mut InputSources::default())
                .map(|inputs| names.qualified(inputs[0].to))
                .map_err(|e| e.to_string())
        };
        assert_eq!(drive("a.gain"), Ok("a.gain".into()));
        assert_eq!(
            drive("a.mass"),
            Err("signal into a.mass: 'a.mass' is a fixed parameter: it keeps its value through a run (only inputs and tunable parameters can follow a signal)".into())
        );
    }

    #[test]
    fn recording_defaults_to_every_output_but_strings() {
        assert_eq!(
            recorded_names(&[]).unwrap(),
            ["a.y", "a.no", "a.bo", "b.y", "b.no", "b.bo"]
        );
        assert_eq!(recorded_names(&["b", "a.u"]).unwrap(), ["b.y", "b.no", "b.bo", "a.u"]);
        assert_eq!(
            recorded_names(&["c"]).unwrap_err().to_string(),
            "record: no instance named 'c' (instances: a, b)"
        );
        assert_eq!(
            recorded_names(&["a.label"]).unwrap_err().to_string(),
            "record: 'a.label' is a String variable: cosim records numbers only"
        );
    }

    #[test]
    fn string_outputs_left_out_of_the_recording_are_named() {
        let model = gain();
        let names = names(&["a", "b"], &model).unwrap();
        let warned = |fields: &str| {
            let description = description(fields);
            let timing = Timing::check(&description).unwrap();
            warnings(&description, &names, &InputSources::default(), &[], &timing)
        };
        let unrecorded = "String outputs are not recorded (cosim records numbers only)";
        assert_eq!(warned(""), [format!("{unrecorded}: a.label, b.label")]);
        assert_eq!(
            warned(r#", "record": ["b", "a.y"]"#),
            [format!("{unrecorded}: b.label")]
        );
        assert!(warned(r#", "record": ["a.y"]"#).is_empty());
    }

    /// Only a continuous Real input is interpolated between a table's rows.
    #[test]
    fn only_continuous_reals_are_interpolated() {
        let model = gain();
        let names = names(&["a"], &model).unwrap();
        let variable = |name: &str| names.get(names.variable(&format!("a.{name}"), "test").unwrap());
        assert!(interpolated(variable("u")), "a continuous Real");
        assert!(!interpolated(variable("ni")), "an Integer");
        assert!(!interpolated(variable("bi")), "a Boolean");
    }

    /// A CSV value that is no member of an Integer input's type is refused with its row.
    #[test]
    fn a_csv_value_that_is_no_integer_is_refused_with_its_row() {
        let (dir, csv) = input_csv("members", "time,a.ni\n0,1\n0.5,1.5\n");
        let error = inputs(&format!(r#", "input_csv": "{}""#, csv.display()))
            .unwrap_err()
            .to_string();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(
            error,
            format!(
                "{}: line 3, column a.ni: an Integer variable needs a whole number",
                csv.display()
            )
        );
    }

    /// The communication points around a time strictly between two of them; none for a
    /// time on the grid, within rounding (relative 1e-9).
    #[test]
    fn a_time_between_communication_points_names_both() {
        assert_eq!(between_points(1.75, 1.0, 0.5), Some((1.5, 2.0)));
        assert_eq!(between_points(1.25, 1.0, 0.5), Some((1.0, 1.5)));
        assert_eq!(between_points(2.0, 1.0, 0.5), None);
        assert_eq!(
            between_points(0.3, 0.0, 0.1),
            None,
            "three steps of 0.1, within rounding"
        );
        assert_eq!(
            between_points(1000.0 + 1e-7, 0.0, 1.0),
            None,
            "within rounding at 1000 s"
        );
        assert_eq!(between_points(1000.25, 0.0, 1.0), Some((1000.0, 1001.0)));
    }

    /// A held table jumps at each change of value, an interpolated one only at a repeated
    /// time with a new value; a shape where it steps.
    #[test]
    fn a_source_jumps_where_its_value_changes_at_once() {
        let table = |interpolate: bool| Source::Table {
            time: std::sync::Arc::new(vec![0.0, 1.0, 1.0, 2.0, 3.0, 3.0]),
            values: std::sync::Arc::new(vec![0.0, 1.0, 2.0, 2.0, 5.0, 5.0]),
            interpolate,
            cursor: 0,
        };
        assert_eq!(jumps(&table(false)), [1.0, 1.0, 3.0]);
        assert_eq!(jumps(&table(true)), [1.0]);
        let step: crate::Shape = serde_json::from_str(r#"{ "kind": "step", "time": 0.5, "after": 2 }"#).unwrap();
        assert_eq!(jumps(&Source::Shape(step)), [0.5]);
    }

    /// A jump inside the run between the points of the instance it drives (its own step,
    /// `step_multiple` base steps) is named with both points; one on that grid or after the
    /// stop is not. Inputs of an instance the file drives but leaves out are named too.
    #[test]
    fn warnings_name_late_jumps_and_inputs_the_file_leaves_out() {
        let model = gain();
        let names = names(&["a", "b"], &model).unwrap();
        let dir = std::env::temp_dir().join(format!("cosim-warnings-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("in.csv"), "time,a.u,a.ni\n0,0,1\n0.5,1,1\n0.7,1,2\n").unwrap();
        let json = format!(
            r#"{{ "fmus": [{{ "path": "g.fmu", "name": "a", "step_multiple": 2 }}, {{ "path": "g.fmu", "name": "b" }}],
                  "stop_time": 1, "step_size": 0.1, "record": ["a.y"], "input_csv": "{}",
                  "signals": [{{ "to": "a.bi", "kind": "step", "time": 0.3, "after": 1 }},
                              {{ "to": "b.u", "kind": "step", "time": 0.3, "after": 1 }},
                              {{ "to": "b.ni", "kind": "pulse", "time": 1.05, "duration": 0.1, "amplitude": 1 }}] }}"#,
            dir.join("in.csv").display()
        );
        let warned = |json: &str| {
            let description = SystemDescription::from_json("t.json", json, Base::CurrentDir).unwrap();
            let mut sources = InputSources::default();
            let inputs = external_inputs(&description, &names, &mut sources).unwrap();
            warnings(
                &description,
                &names,
                &sources,
                &inputs,
                &Timing::check(&description).unwrap(),
            )
        };
        let late = |source: String, t: &str, points: (&str, &str)| {
            format!(
                "{source}: the value jumps at t = {t}, between the communication points {} and {} of instance 'a': it takes effect at {} (docs/master.md, \"FMUs from other tools\")",
                points.0, points.1, points.1
            )
        };
        let csv = dir.join("in.csv").display().to_string();
        assert_eq!(
            warned(&json),
            [
                late("signal into a.bi".into(), "0.3", ("0.2", "0.4")),
                late(format!("{csv} column a.ni"), "0.7", ("0.6000000000000001", "0.8"))
            ]
        );
        let fewer_columns = json.replace(r#""to": "a.bi""#, r#""to": "b.bi""#);
        std::fs::write(dir.join("in.csv"), "time,a.u\n0,0\n").unwrap();
        assert_eq!(
            warned(&fewer_columns),
            [format!(
                "input file {csv}: no column for inputs ni, bi of 'a': they keep their start values"
            )]
        );
        std::fs::write(dir.join("in.csv"), "time,a.u,a.ni\n0,0,1\n").unwrap();
        assert_eq!(
            warned(&fewer_columns),
            [format!(
                "input file {csv}: no column for input bi of 'a': it keeps its start value"
            )]
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A ramp takes every value between its ends: only a Real input follows it.
    #[test]
    fn a_ramp_drives_a_real_input_only() {
        let ramp = |to: &str| format!(r#", "signals": [{{ "to": "{to}", "kind": "ramp", "slope": 1 }}]"#);
        assert_eq!(inputs(&ramp("a.u")).unwrap(), ["a.u"]);
        assert_eq!(
            inputs(&ramp("a.ni")).unwrap_err().to_string(),
            "signal into a.ni: a ramp takes values between whole numbers: only a Real input can follow it"
        );
    }
}
