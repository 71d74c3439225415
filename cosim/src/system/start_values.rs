//! The last stage: instantiate each FMU, then set the description's parameters and start
//! values (right after instantiation, as libcosim does).

use super::Options;
use crate::error::{Result, system};
use crate::fmu::Fmu;
use crate::instance::FmuInstance;
use fmi2_model_description::{Causality, Initial, ModelDescription, ScalarVariable, VarType};
use std::sync::Arc;
use system_description::{FmuSpec, Value};

/// One instance per spec, with its parameters and start values set.
pub fn instantiate(specs: &[FmuSpec], fmus: &[Arc<Fmu>], options: &Options, time: f64) -> Result<Vec<FmuInstance>> {
    let mut instances = Vec::with_capacity(specs.len());
    for (spec, fmu) in specs.iter().zip(fmus) {
        let logging = options.fmu_logging || spec.logging;
        let mut instance = FmuInstance::new(fmu.clone(), &spec.name, logging, options.log_calls)?;
        instance.set_non_finite(options.non_finite);
        if logging {
            instance.set_debug_logging(true, &[])?;
        }
        for (name, value) in &spec.parameters {
            let context = format!("instance '{}': parameter '{name}'", spec.name);
            let variable = parameter(&fmu.description, &fmu.name, name, &context)?;
            let number = number_for(&fmu.description, variable, value, &context)?;
            set_number(&mut instance, variable, number, time)?;
        }
        for (name, value) in &spec.start {
            let context = format!("instance '{}': start value of '{name}'", spec.name);
            let variable = start_variable(&fmu.description, &fmu.name, name, &context)?;
            let number = number_for(&fmu.description, variable, value, &context)?;
            set_number(&mut instance, variable, number, time)?;
        }
        instances.push(instance);
    }
    Ok(instances)
}

fn lookup<'a>(model: &'a ModelDescription, fmu: &str, name: &str, context: &str) -> Result<&'a ScalarVariable> {
    model
        .variable(name)
        .ok_or_else(|| system(format!("{context}: {fmu} has no variable '{name}'")))
}

/// The variable `name` if it is a parameter.
fn parameter<'a>(model: &'a ModelDescription, fmu: &str, name: &str, context: &str) -> Result<&'a ScalarVariable> {
    let variable = lookup(model, fmu, name, context)?;
    if variable.causality != Causality::Parameter {
        return Err(system(format!(
            "{context}: '{name}' is not a parameter (causality {})",
            variable.causality
        )));
    }
    Ok(variable)
}

/// The variable `name` if the standard lets a start value be set on it.
fn start_variable<'a>(model: &'a ModelDescription, fmu: &str, name: &str, context: &str) -> Result<&'a ScalarVariable> {
    let variable = lookup(model, fmu, name, context)?;
    if !matches!(
        variable.causality,
        Causality::Input | Causality::Local | Causality::Parameter
    ) || variable.initial == Some(Initial::Calculated)
    {
        return Err(system(format!(
            "{context}: '{name}' has no settable start value (causality {})",
            variable.causality
        )));
    }
    Ok(variable)
}

/// A description's value as the number the variable's type takes; an Enumeration item
/// may be given by its name (the items of the variable's type in `model`).
pub(crate) fn number_for(
    model: &ModelDescription,
    variable: &ScalarVariable,
    value: &Value,
    context: &str,
) -> Result<f64> {
    let bad = |why: &str| system(format!("{context}: {why}"));
    match (variable.var_type, value) {
        (VarType::Real, Value::Number(x)) => Ok(*x),
        (VarType::Integer | VarType::Enumeration, Value::Number(x))
            if x.fract() == 0.0 && (f64::from(i32::MIN)..=f64::from(i32::MAX)).contains(x) =>
        {
            Ok(*x)
        }
        (VarType::Integer | VarType::Enumeration, Value::Number(x)) if x.fract() == 0.0 => Err(bad(&format!(
            "{} is outside the range of an Integer variable ({} to {})",
            system_description::error::number(*x),
            i32::MIN,
            i32::MAX
        ))),
        (VarType::Enumeration, Value::Text(name)) => item_value(model, variable, name).map_err(|why| bad(&why)),
        (VarType::Integer | VarType::Enumeration, _) => Err(bad("an Integer variable needs a whole number")),
        (VarType::Boolean, Value::Bool(b)) => Ok(f64::from(u8::from(*b))),
        (VarType::Boolean, Value::Number(x)) if *x == 0.0 || *x == 1.0 => Ok(*x),
        (VarType::Boolean, _) => Err(bad("a Boolean variable needs true or false")),
        (VarType::Real, Value::Bool(_)) => Err(bad("a Real variable needs a number, not true/false")),
        (VarType::Real, Value::Text(text)) => Err(bad(&format!("a Real variable needs a number, not '{text}'"))),
        (VarType::String, _) => Err(bad("String variables are not supported")),
    }
}

/// The value of the item `name` of an Enumeration variable's type, or why there is none.
fn item_value(model: &ModelDescription, variable: &ScalarVariable, name: &str) -> std::result::Result<f64, String> {
    let Some(kind) = model.declared_type_of(variable) else {
        return Err(format!(
            "'{name}' is not a number, and the variable's type names no items"
        ));
    };
    match kind.items.iter().find(|item| item.name == name) {
        Some(item) => Ok(f64::from(item.value)),
        None => {
            let items: Vec<String> = kind.items.iter().map(|i| format!("{} ({})", i.name, i.value)).collect();
            Err(format!(
                "'{name}' is not an item of {} (items: {})",
                kind.name,
                items.join(", ")
            ))
        }
    }
}

/// One value set by the variable's FMI type (outside the stepping loop's ports).
pub(super) fn set_number(instance: &mut FmuInstance, variable: &ScalarVariable, value: f64, time: f64) -> Result<()> {
    let vr = [variable.value_reference];
    match variable.var_type.wire() {
        VarType::Real => instance.set_real(&vr, &[value], time),
        VarType::Integer => instance.set_integer(&vr, &[value as i32], time),
        _ => instance.set_boolean(&vr, &[value as i32], time),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use system_description::test_models::{gain, model};

    fn number(name: &str, value: Value) -> Result<f64> {
        let model = gain();
        number_for(&model, model.variable(name).unwrap(), &value, "start value")
    }

    #[test]
    fn values_must_fit_the_variable_type() {
        let fitting = [
            ("u", Value::Number(0.25), 0.25),
            ("ni", Value::Number(-3.0), -3.0),
            ("bi", Value::Bool(true), 1.0),
            ("bi", Value::Number(0.0), 0.0),
        ];
        for (name, value, number_set) in fitting {
            assert_eq!(number(name, value).unwrap(), number_set, "{name}");
        }
        let range = "outside the range of an Integer variable (-2147483648 to 2147483647)";
        let refused = [
            (
                "ni",
                Value::Number(1.5),
                "an Integer variable needs a whole number".into(),
            ),
            ("ni", Value::Number(3e9), format!("3000000000 is {range}")),
            ("ni", Value::Number(1e300), format!("1e300 is {range}")),
            (
                "bi",
                Value::Number(2.0),
                "a Boolean variable needs true or false".into(),
            ),
            (
                "u",
                Value::Bool(true),
                "a Real variable needs a number, not true/false".into(),
            ),
            ("label", Value::Number(1.0), "String variables are not supported".into()),
        ];
        for (name, value, message) in refused {
            assert_eq!(
                number(name, value).unwrap_err().to_string(),
                format!("start value: {message}")
            );
        }
    }

    #[test]
    fn parameters_and_start_values_go_where_the_standard_allows() {
        let gain = gain();
        assert_eq!(parameter(&gain, "gain.fmu", "k", "p").unwrap().name, "k");
        assert_eq!(
            parameter(&gain, "gain.fmu", "y", "p").unwrap_err().to_string(),
            "p: 'y' is not a parameter (causality output)"
        );
        assert_eq!(
            parameter(&gain, "gain.fmu", "kk", "p").unwrap_err().to_string(),
            "p: gain.fmu has no variable 'kk'"
        );
        assert_eq!(start_variable(&gain, "gain.fmu", "u", "s").unwrap().name, "u");
        assert_eq!(
            start_variable(&gain, "gain.fmu", "y", "s").unwrap_err().to_string(),
            "s: 'y' has no settable start value (causality output)"
        );
        let locals = model(&[("x", "local", "Real")]);
        assert_eq!(start_variable(&locals, "m.fmu", "x", "s").unwrap().name, "x");
        let xml = r#"<fmiModelDescription fmiVersion="2.0"><ModelVariables>
            <ScalarVariable name="x" valueReference="0" causality="local" initial="calculated"><Real/></ScalarVariable>
            </ModelVariables></fmiModelDescription>"#;
        let calculated = ModelDescription::parse("m.xml", xml).unwrap();
        assert_eq!(
            start_variable(&calculated, "m.fmu", "x", "s").unwrap_err().to_string(),
            "s: 'x' has no settable start value (causality local)"
        );
    }
}
