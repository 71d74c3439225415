//! `cosim info FMU`: what `fmpy info` shows, from our own reading of the model description.

use crate::fmu::{FmiVersion, Fmu};
use fmi2_model_description::{CoSimulationCaps, ModelDescription, ScalarVariable, VarType};
use std::fmt::Write;

pub fn describe(fmu: &Fmu) -> String {
    let mut text = String::new();
    model_info(&mut text, fmu).expect("writing to a String does not fail");
    text
}

/// Every section, in the order `fmpy info` prints them.
fn model_info(text: &mut String, fmu: &Fmu) -> std::fmt::Result {
    let model = &fmu.description;
    let kind = if model.model_exchange.is_some() {
        "Co-Simulation, Model Exchange"
    } else {
        "Co-Simulation"
    };
    writeln!(text, "Model Info\n")?;
    writeln!(text, "  FMU             {}", fmu.name)?;
    writeln!(text, "  FMI Version     {}", model.fmi_version)?;
    writeln!(text, "  FMI Type        {kind}")?;
    writeln!(text, "  Model Name      {}", model.model_name)?;
    writeln!(text, "  Description     {}", model.description.as_deref().unwrap_or(""))?;
    writeln!(text, "  GUID            {}", model.guid)?;
    writeln!(
        text,
        "  Generation Tool {}",
        model.generation_tool.as_deref().unwrap_or("")
    )?;
    writeln!(text, "  Platforms       {}", fmu.version.binary_folder())?;
    if let Some(experiment) = model.default_experiment {
        let time = |value: Option<f64>| value.map_or("-".to_string(), |x| format!("{x:?}"));
        writeln!(
            text,
            "\nDefault Experiment\n\n  Start Time      {}\n  Stop Time       {}\n  Step Size       {}",
            time(experiment.start_time),
            time(experiment.stop_time),
            time(experiment.step_size)
        )?;
    }
    if let Some(capabilities) = &model.co_simulation {
        write_capabilities(text, capabilities)?;
    }
    if !model.log_categories.is_empty() {
        let names: Vec<&str> = model.log_categories.iter().map(|c| c.name.as_str()).collect();
        writeln!(text, "\nLog Categories\n\n  {}", names.join(", "))?;
    }
    write_clocks(text, model)?;
    write_variables(text, model, fmu.version)
}

/// FMI 3.0's clocks: how each ticks and how many variables it clocks.
fn write_clocks(text: &mut String, model: &ModelDescription) -> std::fmt::Result {
    if model.clocks.is_empty() {
        return Ok(());
    }
    writeln!(text, "\nClocks\n")?;
    for clock in &model.clocks {
        let seconds = |value: Option<f64>, unknown: &str| value.map_or(unknown.to_string(), |x| format!("{x:?} s"));
        writeln!(
            text,
            "  {} (value reference {}): {} {}, interval {}, shift {}, clocks {} variables",
            clock.name,
            clock.value_reference,
            clock.causality,
            clock.interval_variability,
            seconds(clock.interval, "given in Initialization Mode"),
            seconds(
                clock.shift,
                if clock.interval.is_some() {
                    "0.0 s"
                } else {
                    "given in Initialization Mode"
                }
            ),
            clock.clocked.len()
        )?;
    }
    Ok(())
}

fn write_capabilities(text: &mut String, capabilities: &CoSimulationCaps) -> std::fmt::Result {
    let yes = |flag: bool| if flag { "yes" } else { "no" }.to_string();
    writeln!(text, "\nCapabilities\n")?;
    let rows = [
        ("Model Identifier", capabilities.model_identifier.clone()),
        (
            "canHandleVariableCommunicationStepSize",
            yes(capabilities.can_handle_variable_step),
        ),
        ("canGetAndSetFMUstate", yes(capabilities.can_get_and_set_state)),
        ("canSerializeFMUstate", yes(capabilities.can_serialize_state)),
        ("canInterpolateInputs", yes(capabilities.can_interpolate_inputs)),
        (
            "canBeInstantiatedOnlyOncePerProcess",
            yes(capabilities.can_be_instantiated_only_once),
        ),
        (
            "maxOutputDerivativeOrder",
            capabilities.max_output_derivative_order.to_string(),
        ),
    ];
    for (name, value) in rows {
        writeln!(text, "  {name:<39} {value}")?;
    }
    Ok(())
}

/// The name of a variable's type in its FMU's version (an FMI 3.0 description's types
/// are read as the FMI 2.0 ones they travel as).
fn type_name(var_type: VarType, version: FmiVersion) -> &'static str {
    match (version, var_type) {
        (FmiVersion::Fmi3, VarType::Real) => "Float64",
        (FmiVersion::Fmi3, VarType::Integer) => "Int32",
        _ => var_type.name(),
    }
}

fn write_variables(text: &mut String, model: &ModelDescription, version: FmiVersion) -> std::fmt::Result {
    writeln!(text, "\nVariables (input, output, parameter)\n")?;
    writeln!(
        text,
        "  {:<24} {:<11} {:<11} {:>5} {:<12} {:<8} Description",
        "Name", "Causality", "Type", "VR", "Start", "Unit"
    )?;
    for variable in &model.variables {
        writeln!(
            text,
            "  {:<24} {:<11} {:<11} {:>5} {:<12} {:<8} {}",
            variable.name,
            variable.causality,
            type_name(variable.var_type, version),
            variable.value_reference,
            start_text(model, variable),
            model.unit_of(variable).unwrap_or(""),
            variable.description.as_deref().unwrap_or("")
        )?;
    }
    Ok(())
}

/// A start value as written; an Enumeration's with its item's name (`lqr (3)`), the name
/// that `--param` and system files take.
fn start_text(model: &ModelDescription, variable: &ScalarVariable) -> String {
    let start = variable.start.as_deref().unwrap_or("");
    let item = start
        .parse()
        .ok()
        .and_then(|value| system_description::values::item_name(model, variable, value));
    match item {
        Some(name) => format!("{name} ({start})"),
        None => start.to_string(),
    }
}
