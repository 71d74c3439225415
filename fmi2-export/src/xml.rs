//! `modelDescription.xml` and `documentation/index.html`, generated from the variable table.

use crate::logger::LOG_CATEGORIES;
use crate::model::Model;
use crate::variables::{Causality, Variability, Variable, format_real};
use std::fmt::Write;

pub fn fnv1a(bytes: &[u8], seed: u64) -> u64 {
    bytes.iter().fold(seed, |hash, &b| {
        (hash ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The GUID is a hash of everything a tool relies on (identifier and variable table), so
/// it changes exactly when the interface does.
pub fn guid<M: Model>() -> String {
    let mut text = M::MODEL_IDENTIFIER.to_string();
    for (vr, v) in M::variables().iter().enumerate() {
        write!(
            text,
            "|{vr}:{}:{}:{:?}:{:?}:{}",
            v.name,
            v.var_type().name(),
            v.causality,
            v.variability,
            v.start_text()
        )
        .unwrap();
    }
    let a = fnv1a(text.as_bytes(), 0xcbf2_9ce4_8422_2325);
    let b = fnv1a(text.as_bytes(), 0x6c62_272e_07bb_0142);
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn type_element<M>(v: &Variable<M>) -> String {
    let mut attributes = String::new();
    if v.has_start() {
        write!(attributes, " start=\"{}\"", v.start_text()).unwrap();
    }
    if let Some(unit) = v.unit {
        write!(attributes, " unit=\"{}\"", escape(unit)).unwrap();
    }
    let bound = |b: f64| {
        if v.var_type() == crate::VarType::Real {
            format_real(b)
        } else {
            format!("{}", b as i64)
        }
    };
    if let Some(min) = v.min {
        write!(attributes, " min=\"{}\"", bound(min)).unwrap();
    }
    if let Some(max) = v.max {
        write!(attributes, " max=\"{}\"", bound(max)).unwrap();
    }
    format!("<{}{attributes}/>", v.var_type().name())
}

/// The complete `modelDescription.xml` of model `M`.
pub fn model_description<M: Model>() -> String {
    let variables = M::variables();
    let mut xml = String::new();
    let x = &mut xml;
    writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#).unwrap();
    writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{id}" guid="{guid}" description="{desc}" generationTool="fmi2-export {version} (Rust)" variableNamingConvention="flat" numberOfEventIndicators="0">"#,
        id = M::MODEL_IDENTIFIER,
        guid = guid::<M>(),
        desc = escape(M::DESCRIPTION),
        version = env!("CARGO_PKG_VERSION"),
    )
    .unwrap();
    writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#,
        M::MODEL_IDENTIFIER
    )
    .unwrap();
    let mut units: Vec<&str> = variables.iter().filter_map(|v| v.unit).collect();
    units.sort_unstable();
    units.dedup();
    if !units.is_empty() {
        writeln!(x, "  <UnitDefinitions>").unwrap();
        for unit in units {
            writeln!(x, r#"    <Unit name="{}"/>"#, escape(unit)).unwrap();
        }
        writeln!(x, "  </UnitDefinitions>").unwrap();
    }
    writeln!(x, "  <LogCategories>").unwrap();
    for (name, description) in LOG_CATEGORIES {
        writeln!(
            x,
            r#"    <Category name="{name}" description="{}"/>"#,
            escape(description)
        )
        .unwrap();
    }
    writeln!(x, "  </LogCategories>").unwrap();
    let e = M::DEFAULT_EXPERIMENT;
    writeln!(
        x,
        r#"  <DefaultExperiment startTime="{}" stopTime="{}" stepSize="{}"/>"#,
        format_real(e.start_time),
        format_real(e.stop_time),
        format_real(e.step_size)
    )
    .unwrap();
    writeln!(x, "  <ModelVariables>").unwrap();
    for (vr, v) in variables.iter().enumerate() {
        writeln!(x, "    <!-- index {} -->", vr + 1).unwrap();
        writeln!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{vr}" causality="{}" variability="{}" description="{}">"#,
            escape(v.name),
            causality_name(v.causality),
            variability_name(v.variability),
            escape(v.description)
        )
        .unwrap();
        writeln!(x, "      {}", type_element(v)).unwrap();
        writeln!(x, "    </ScalarVariable>").unwrap();
    }
    writeln!(x, "  </ModelVariables>").unwrap();
    // Outputs depend on the state only, never directly on an input: `dependencies=""`
    // tells tools there is no algebraic loop through this FMU. Initial values depend on
    // the parameters, so InitialUnknowns omit `dependencies` (meaning: depends on all).
    let outputs: Vec<usize> = (0..variables.len())
        .filter(|&i| variables[i].causality == Causality::Output)
        .collect();
    writeln!(x, "  <ModelStructure>").unwrap();
    if !outputs.is_empty() {
        writeln!(x, "    <Outputs>").unwrap();
        for i in &outputs {
            writeln!(x, r#"      <Unknown index="{}" dependencies=""/>"#, i + 1).unwrap();
        }
        writeln!(x, "    </Outputs>").unwrap();
        writeln!(x, "    <InitialUnknowns>").unwrap();
        for i in &outputs {
            writeln!(x, r#"      <Unknown index="{}"/>"#, i + 1).unwrap();
        }
        writeln!(x, "    </InitialUnknowns>").unwrap();
    }
    writeln!(x, "  </ModelStructure>").unwrap();
    writeln!(x, "</fmiModelDescription>").unwrap();
    xml
}

/// `documentation/index.html`: the model's own prose (HTML) followed by its variable table.
pub fn documentation<M: Model>(prose_html: &str) -> String {
    let mut html = String::new();
    let h = &mut html;
    writeln!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{id}</title>",
        id = M::MODEL_IDENTIFIER
    )
    .unwrap();
    writeln!(h, "<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto}}table{{border-collapse:collapse}}td,th{{border:1px solid #bbb;padding:2px 6px;text-align:left}}</style></head><body>").unwrap();
    writeln!(h, "<h1>{}</h1>\n<p>{}</p>", M::MODEL_IDENTIFIER, escape(M::DESCRIPTION)).unwrap();
    writeln!(h, "{prose_html}").unwrap();
    writeln!(h, "<h2>Variables</h2>\n<table><tr><th>name</th><th>vr</th><th>causality</th><th>variability</th><th>type</th><th>start</th><th>unit</th><th>range</th><th>description</th></tr>").unwrap();
    for (vr, v) in M::variables().iter().enumerate() {
        let range = match (v.min, v.max) {
            (None, None) => String::new(),
            (min, max) => format!(
                "[{}, {}]",
                min.map_or("-".into(), format_real),
                max.map_or("-".into(), format_real)
            ),
        };
        writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{vr}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{range}</td><td>{}</td></tr>",
            escape(v.name),
            causality_name(v.causality),
            variability_name(v.variability),
            v.var_type().name(),
            if v.has_start() { v.start_text() } else { String::new() },
            v.unit.map(escape).unwrap_or_default(),
            escape(v.description)
        )
        .unwrap();
    }
    writeln!(
        h,
        "</table>\n<p>Generated from the model's variable table, GUID <code>{}</code>.</p>\n</body></html>",
        guid::<M>()
    )
    .unwrap();
    html
}
