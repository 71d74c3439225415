//! `modelDescription.xml` in the FMI 3.0 schema, generated from the same variable table as
//! the FMI 2.0 one: the same value references (the rows' positions), names, units, ranges,
//! start values, Enumeration types and dependencies, with the 3.0 elements (`Float64`,
//! `Int32`, `Boolean`, `Enumeration`), an `instantiationToken` that is the FMI 2.0 GUID,
//! the independent variable `time`, and a `ModelStructure` whose dependencies are value
//! references (in 2.0 they are 1-based indices).

use crate::variables::type_name;
use fmi2_export::logger::LOG_CATEGORIES;
use fmi2_export::{Causality, Model, VarType, Variable, guid};
use fmi2_model_description::{escape, format_real};
use std::fmt::Write;

/// The value reference of the independent variable `time`, which FMI 3.0 requires and the
/// table does not hold. The rows' value references are their positions 0, 1, …, so any
/// fixed number above every table's length is free; one million is the same for every
/// model and build (a master may rely on it), far above any table here (a table that
/// reaches it is a [`table_problems`](crate::table_problems) finding), and small enough for tools that keep value references in a
/// signed 32-bit integer or size a lookup by the largest one.
pub const TIME_VALUE_REFERENCE: u32 = 1_000_000;

/// The value reference of a clocked model's input clock ([`fmi2_export::Model::CLOCK`]):
/// like `time`'s, fixed above every row.
pub const CLOCK_VALUE_REFERENCE: u32 = TIME_VALUE_REFERENCE + 1;

/// Whether a row of a clocked model is one of its clock's variables: its inputs and outputs
/// are read and computed at the ticks.
fn clocked<M: Model>(v: &Variable<M>) -> bool {
    M::CLOCK.is_some() && matches!(v.causality, Causality::Input | Causality::Output)
}

/// ` name="value"` for each attribute that has a value, escaped.
fn attributes(pairs: &[(&str, Option<String>)]) -> String {
    pairs
        .iter()
        .filter_map(|(name, value)| value.as_ref().map(|value| format!(" {name}=\"{}\"", escape(value))))
        .collect()
}

/// The FMI 3.0 element of a row's type.
fn element_name(var_type: VarType) -> &'static str {
    match var_type {
        VarType::Enumeration => "Enumeration",
        other => type_name(other),
    }
}

/// A row of the table as its FMI 3.0 variable element; a clocked variable is `discrete`
/// (FMI 3.0 allows no other for it) and names its clock.
fn variable_element<M: Model>(value_reference: u32, v: &Variable<M>) -> String {
    let bound = |b: f64| {
        if v.var_type() == VarType::Real {
            format_real(b)
        } else {
            format!("{}", b as i64)
        }
    };
    let text = |s: &str| Some(s.to_string());
    let element = element_name(v.var_type());
    let attributes = attributes(&[
        ("name", text(v.name)),
        ("valueReference", Some(value_reference.to_string())),
        ("description", text(v.description)),
        ("causality", text(v.causality.name())),
        (
            "variability",
            text(if clocked(v) { "discrete" } else { v.variability.name() }),
        ),
        ("clocks", clocked(v).then(|| CLOCK_VALUE_REFERENCE.to_string())),
        ("declaredType", v.enumeration.map(|of| of.name.to_string())),
        ("unit", v.unit.map(String::from)),
        ("min", v.min.map(bound)),
        ("max", v.max.map(bound)),
        ("start", v.has_start().then(|| v.start_text())),
    ]);
    format!("    <{element}{attributes}/>\n")
}

/// The capabilities: what the FMI 2.0 layer offers, in FMI 3.0's attributes. Event Mode
/// only for a clocked model; no early return, no derivatives of any kind.
fn co_simulation<M: Model>() -> String {
    let yes = |name: &'static str| (name, Some("true".to_string()));
    let no = |name: &'static str| (name, Some("false".to_string()));
    let attributes = attributes(&[
        ("modelIdentifier", Some(M::MODEL_IDENTIFIER.to_string())),
        yes("canHandleVariableCommunicationStepSize"),
        yes("canGetAndSetFMUState"),
        yes("canSerializeFMUState"),
        no("canBeInstantiatedOnlyOncePerProcess"),
        no("providesDirectionalDerivatives"),
        no("providesAdjointDerivatives"),
        no("providesPerElementDependencies"),
        ("hasEventMode", Some(M::CLOCK.is_some().to_string())),
        no("providesIntermediateUpdate"),
        no("mightReturnEarlyFromDoStep"),
        no("providesEvaluateDiscreteStates"),
        ("maxOutputDerivativeOrder", Some("0".to_string())),
    ]);
    format!("  <CoSimulation{attributes}/>\n")
}

/// Units, Enumeration types and log categories: the FMI 2.0 description's, in 3.0 elements.
fn definitions<M: Model>(out: &mut String) {
    let variables = M::variables();
    let mut units: Vec<&str> = variables.iter().filter_map(|v| v.unit).collect();
    units.sort_unstable();
    units.dedup();
    out.push_str("  <UnitDefinitions>\n");
    for unit in units {
        writeln!(out, "    <Unit name=\"{}\"/>", escape(unit)).unwrap();
    }
    out.push_str("  </UnitDefinitions>\n");
    let mut types: Vec<&fmi2_export::EnumerationType> = Vec::new();
    for of in variables.iter().filter_map(|v| v.enumeration) {
        if types.iter().all(|known| known.name != of.name) {
            types.push(of);
        }
    }
    if !types.is_empty() {
        out.push_str("  <TypeDefinitions>\n");
        for of in types {
            writeln!(out, "    <EnumerationType name=\"{}\">", escape(of.name)).unwrap();
            for (value, (name, description)) in (1..).zip(of.items) {
                let item = attributes(&[
                    ("name", Some(name.to_string())),
                    ("value", Some(format!("{value}"))),
                    ("description", Some(description.to_string())),
                ]);
                writeln!(out, "      <Item{item}/>").unwrap();
            }
            out.push_str("    </EnumerationType>\n");
        }
        out.push_str("  </TypeDefinitions>\n");
    }
    out.push_str("  <LogCategories>\n");
    for (name, description) in LOG_CATEGORIES {
        // The categories' descriptions name FMI 2.0's statuses; these are FMI 3.0's.
        let category = attributes(&[
            ("name", Some(name.to_string())),
            ("description", Some(description.replace("fmi2", "fmi3"))),
        ]);
        writeln!(out, "    <Category{category}/>").unwrap();
    }
    out.push_str("  </LogCategories>\n");
}

/// `<DefaultExperiment>`: the model's, as in FMI 2.0.
fn default_experiment<M: Model>() -> String {
    let experiment = M::DEFAULT_EXPERIMENT;
    let attributes = attributes(&[
        ("startTime", experiment.start_time.map(format_real)),
        ("stopTime", experiment.stop_time.map(format_real)),
        ("tolerance", experiment.tolerance.map(format_real)),
        ("stepSize", experiment.step_size.map(format_real)),
    ]);
    format!("  <DefaultExperiment{attributes}/>\n")
}

/// `<ModelStructure>`, with the FMI 2.0 layer's reasoning: during stepping no output depends
/// directly on an input (`dependencies=""`: no algebraic loop through this FMU); in
/// Initialization Mode each output depends on the inputs and parameters its row declares,
/// by value reference. A clocked output is computed at its clock's tick from the inputs
/// set in that Event Mode: it depends on the clock and on every input, and is not listed
/// as an initial unknown.
fn model_structure<M: Model>(variables: &[Variable<M>]) -> String {
    let outputs = (0..).zip(variables).filter(|(_, v)| v.causality == Causality::Output);
    let mut out = String::from("  <ModelStructure>\n");
    let at_ticks = M::CLOCK.is_some().then(|| {
        let inputs = (0..).zip(variables).filter(|(_, v)| v.causality == Causality::Input);
        let vrs = std::iter::once(CLOCK_VALUE_REFERENCE).chain(inputs.map(|(vr, _): (u32, _)| vr));
        vrs.map(|vr| vr.to_string()).collect::<Vec<_>>().join(" ")
    });
    for (vr, _) in outputs.clone() {
        let dependencies = at_ticks.as_deref().unwrap_or("");
        writeln!(
            out,
            "    <Output valueReference=\"{vr}\" dependencies=\"{dependencies}\"/>"
        )
        .unwrap();
    }
    // A clocked output is an InitialUnknown only if the FMU says it initializes it, which
    // FMI 3.0 leaves optional; fmpy's validation wants none.
    for (vr, v) in outputs.filter(|(_, v)| !clocked(v)) {
        let dependencies = v.initial_dependencies.map(|names| {
            let vrs: Vec<String> = (0..)
                .zip(variables)
                .filter(|(_, row)| names.contains(&row.name))
                .map(|(known, _): (u32, _)| known.to_string())
                .collect();
            vrs.join(" ")
        });
        let attributes = attributes(&[("valueReference", Some(vr.to_string())), ("dependencies", dependencies)]);
        writeln!(out, "    <InitialUnknown{attributes}/>").unwrap();
    }
    out.push_str("  </ModelStructure>\n");
    out
}

/// The complete FMI 3.0 `modelDescription.xml` of model `M`.
pub fn model_description<M: Model>() -> String {
    let variables = M::variables();
    let header = attributes(&[
        ("fmiVersion", Some("3.0".into())),
        ("modelName", Some(M::MODEL_IDENTIFIER.into())),
        ("instantiationToken", Some(guid::<M>())),
        ("description", Some(M::DESCRIPTION.into())),
        (
            "generationTool",
            Some(format!("fmi3-export {} (Rust)", env!("CARGO_PKG_VERSION"))),
        ),
        ("variableNamingConvention", Some("flat".into())),
    ]);
    let mut out = format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription{header}>\n");
    out.push_str(&co_simulation::<M>());
    definitions::<M>(&mut out);
    out.push_str(&default_experiment::<M>());
    out.push_str("  <ModelVariables>\n");
    let time = attributes(&[
        ("name", Some("time".into())),
        ("valueReference", Some(TIME_VALUE_REFERENCE.to_string())),
        ("description", Some("Simulation time".into())),
        ("causality", Some("independent".into())),
        ("variability", Some("continuous".into())),
        (
            "unit",
            variables.iter().any(|v| v.unit == Some("s")).then(|| "s".into()),
        ),
    ]);
    writeln!(out, "    <Float64{time}/>").unwrap();
    for (vr, v) in (0..).zip(variables) {
        out.push_str(&variable_element(vr, v));
    }
    if let Some(clock) = &M::CLOCK {
        out.push_str(&clock_element(clock.name, clock.description));
    }
    out.push_str("  </ModelVariables>\n");
    out.push_str(&model_structure(variables));
    out.push_str("</fmiModelDescription>\n");
    out
}

/// A clocked model's input clock: periodic, its interval and first tick known only once the
/// parameters are (`fixed` without `intervalDecimal`: the importer asks
/// `fmi3GetIntervalDecimal` and `fmi3GetShiftDecimal` in Initialization Mode).
fn clock_element(name: &str, description: &str) -> String {
    let clock = attributes(&[
        ("name", Some(name.into())),
        ("valueReference", Some(CLOCK_VALUE_REFERENCE.to_string())),
        ("description", Some(description.into())),
        ("causality", Some("input".into())),
        ("variability", Some("discrete".into())),
        ("intervalVariability", Some("fixed".into())),
    ]);
    format!("    <Clock{clock}/>\n")
}
