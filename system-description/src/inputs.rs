//! Inputs from outside the system (signals, CSV columns) and the recorded variables.

use crate::SystemDescription;
use crate::connections::InputSources;
use crate::error::{Result, system};
use crate::names::{Names, VariableId, split_name};
use crate::signals::Source;
use fmi2_model_description::{Causality, VarType};
use std::sync::Arc;

/// An input driven by a signal or a CSV column.
pub struct ExternalInput {
    pub to: VariableId,
    pub source: Source,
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
        inputs.push(external(names, sources, &signal.to, source, "signal")?);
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
        let variable = names.variable(name, &format!("input file {}", path.display()))?;
        let source = Source::Table {
            time: time.clone(),
            values: Arc::new(column.clone()),
            interpolate: names.get(variable).var_type == VarType::Real,
            cursor: 0,
        };
        let what = format!("{} column {name}", path.display());
        inputs.push(external(names, sources, name, source, &what)?);
    }
    Ok(inputs)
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
    if variable.causality != Causality::Input {
        return Err(system(format!(
            "{context}: '{name}' is not an input (causality {})",
            variable.causality
        )));
    }
    if variable.var_type == VarType::String {
        return Err(system(format!("{context}: String inputs are not supported")));
    }
    sources.claim(names, to, what)?;
    Ok(ExternalInput { to, source })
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
            recorded.push(names.variable(name, "record")?);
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
        let dir = std::env::temp_dir().join(format!("cosim-inputs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let csv = dir.join("in.csv");
        std::fs::write(&csv, "time,a.ni,b.u\n0,1,2\n").unwrap();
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
    }
}
