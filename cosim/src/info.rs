//! `cosim info FMU`: what `fmpy info` shows, from our own reading of the model description.

use crate::fmu::Fmu;
use std::fmt::Write;

pub fn describe(fmu: &Fmu) -> String {
    let d = &fmu.description;
    let mut s = String::new();
    let yes = |b: bool| if b { "yes" } else { "no" };
    writeln!(s, "Model Info\n").unwrap();
    writeln!(s, "  FMU             {}", fmu.name).unwrap();
    writeln!(s, "  FMI Version     {}", d.fmi_version).unwrap();
    writeln!(
        s,
        "  FMI Type        {}",
        if d.model_exchange.is_some() {
            "Co-Simulation, Model Exchange"
        } else {
            "Co-Simulation"
        }
    )
    .unwrap();
    writeln!(s, "  Model Name      {}", d.model_name).unwrap();
    writeln!(s, "  Description     {}", d.description.as_deref().unwrap_or("")).unwrap();
    writeln!(s, "  GUID            {}", d.guid).unwrap();
    writeln!(s, "  Generation Tool {}", d.generation_tool.as_deref().unwrap_or("")).unwrap();
    writeln!(s, "  Platforms       linux64").unwrap();
    if let Some(experiment) = d.default_experiment {
        let f = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:?}"));
        writeln!(
            s,
            "\nDefault Experiment\n\n  Start Time      {}\n  Stop Time       {}\n  Step Size       {}",
            f(experiment.start_time),
            f(experiment.stop_time),
            f(experiment.step_size)
        )
        .unwrap();
    }
    if let Some(cs) = &d.co_simulation {
        writeln!(s, "\nCapabilities\n").unwrap();
        let rows = [
            ("Model Identifier", cs.model_identifier.clone()),
            (
                "canHandleVariableCommunicationStepSize",
                yes(cs.can_handle_variable_step).to_string(),
            ),
            ("canGetAndSetFMUstate", yes(cs.can_get_and_set_state).to_string()),
            ("canSerializeFMUstate", yes(cs.can_serialize_state).to_string()),
            ("canInterpolateInputs", yes(cs.can_interpolate_inputs).to_string()),
            (
                "canBeInstantiatedOnlyOncePerProcess",
                yes(cs.can_be_instantiated_only_once).to_string(),
            ),
            ("maxOutputDerivativeOrder", cs.max_output_derivative_order.to_string()),
        ];
        for (name, value) in rows {
            writeln!(s, "  {name:<39} {value}").unwrap();
        }
    }
    if !d.log_categories.is_empty() {
        let names: Vec<&str> = d.log_categories.iter().map(|c| c.name.as_str()).collect();
        writeln!(s, "\nLog Categories\n\n  {}", names.join(", ")).unwrap();
    }
    writeln!(s, "\nVariables (input, output, parameter)\n").unwrap();
    writeln!(
        s,
        "  {:<24} {:<11} {:<11} {:>5} {:<12} {:<8} Description",
        "Name", "Causality", "Type", "VR", "Start", "Unit"
    )
    .unwrap();
    for v in &d.variables {
        writeln!(
            s,
            "  {:<24} {:<11} {:<11} {:>5} {:<12} {:<8} {}",
            v.name,
            v.causality,
            v.var_type.name(),
            v.value_reference,
            v.start.as_deref().unwrap_or(""),
            d.unit_of(v).unwrap_or(""),
            v.description.as_deref().unwrap_or("")
        )
        .unwrap();
    }
    s
}
