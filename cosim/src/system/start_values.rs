//! The last stage: instantiate each FMU, then set the description's parameters and start
//! values (right after instantiation, as libcosim does).

use super::Options;
use crate::error::{Result, system};
use crate::fmu::Fmu;
use crate::instance::FmuInstance;
use fmi2_model_description::{Causality, Initial, ModelDescription, ScalarVariable, VarType};
use std::sync::Arc;
use system_description::FmuSpec;
use system_description::values::number_for;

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
        .ok_or_else(|| system(format!("{context}: {fmu} {}", model.missing_variable(name))))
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
