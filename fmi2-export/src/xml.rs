//! `modelDescription.xml` and `documentation/index.html`, generated from the variable table.

use crate::instance::{Dialect, FMI2};
use crate::logger::LOG_CATEGORIES;
use crate::model::Model;
use crate::variables::{Causality, VarType, Variable, format_real};
use fmi2_model_description::{
    CoSimulationCaps, EnumerationItem, LogCategory, ModelDescription, ModelStructure, ScalarVariable, SimpleType, Unit,
    Unknown, escape,
};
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
    // A clocked variant is another interface over the same rows.
    if let Some(clock) = &M::CLOCK {
        write!(text, "|clock:{}", clock.name).unwrap();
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

/// A row of the variable table as a `<ScalarVariable>`.
fn scalar_variable<M>(value_reference: u32, v: &Variable<M>) -> ScalarVariable {
    let bound = |b: f64| {
        if v.var_type() == VarType::Real {
            format_real(b)
        } else {
            format!("{}", b as i64)
        }
    };
    ScalarVariable {
        causality: v.causality,
        variability: v.variability,
        description: Some(v.description.into()),
        start: v.has_start().then(|| v.start_text()),
        unit: v.unit.map(Into::into),
        min: v.min.map(bound),
        max: v.max.map(bound),
        declared_type: v.enumeration.map(|of| of.name.into()),
        ..ScalarVariable::new(v.name, value_reference, v.var_type())
    }
}

/// What this layer offers every model: variable step sizes, FMU state get/set and
/// serialization, no memory callbacks, no derivatives, no asynchronous steps.
fn co_simulation<M: Model>() -> CoSimulationCaps {
    CoSimulationCaps {
        model_identifier: M::MODEL_IDENTIFIER.into(),
        can_handle_variable_step: true,
        can_not_use_memory_management_functions: true,
        can_get_and_set_state: true,
        can_serialize_state: true,
        ..CoSimulationCaps::default()
    }
}

/// The layer computes outputs only in `initialize` and `do_step`, so during stepping no
/// output depends directly on an input: `dependencies=""` tells tools there is no
/// algebraic loop through this FMU. In Initialization Mode each output depends on the
/// inputs and parameters its row declares (`dependencies` omitted, i.e. on every known,
/// only for an undeclared row, which `table_problems` reports).
fn model_structure<M>(variables: &[Variable<M>]) -> ModelStructure {
    let outputs = (1..).zip(variables).filter(|(_, v)| v.causality == Causality::Output);
    ModelStructure {
        outputs: outputs
            .clone()
            .map(|(index, _)| Unknown {
                index,
                dependencies: Some(Vec::new()),
            })
            .collect(),
        derivatives: Vec::new(),
        initial_unknowns: outputs
            .map(|(index, v)| Unknown {
                index,
                dependencies: v.initial_dependencies.map(|names| indices_of(variables, names)),
            })
            .collect(),
    }
}

/// The 1-based indices of the rows named in `names`, in table order (as FMI lists them).
fn indices_of<M>(variables: &[Variable<M>], names: &[&str]) -> Vec<u32> {
    (1..)
        .zip(variables)
        .filter(|(_, v)| names.contains(&v.name))
        .map(|(index, _)| index)
        .collect()
}

/// The Enumeration types of the table's rows, once each, in the order they first appear.
fn type_definitions<M>(variables: &[Variable<M>]) -> Vec<SimpleType> {
    let mut types: Vec<SimpleType> = Vec::new();
    for of in variables.iter().filter_map(|v| v.enumeration) {
        if types.iter().all(|known| known.name != of.name) {
            types.push(SimpleType {
                name: of.name.into(),
                var_type: VarType::Enumeration,
                unit: None,
                items: (1..)
                    .zip(of.items)
                    .map(|(value, (name, description))| EnumerationItem {
                        name: (*name).into(),
                        value,
                        description: Some((*description).into()),
                    })
                    .collect(),
            });
        }
    }
    types
}

/// The model description of model `M`, built from its variable table.
pub fn description<M: Model>() -> ModelDescription {
    let variables = M::variables();
    let mut units: Vec<&str> = variables.iter().filter_map(|v| v.unit).collect();
    units.sort_unstable();
    units.dedup();
    ModelDescription {
        fmi_version: "2.0".into(),
        model_name: M::MODEL_IDENTIFIER.into(),
        guid: guid::<M>(),
        description: Some(M::DESCRIPTION.into()),
        generation_tool: Some(format!("fmi2-export {} (Rust)", env!("CARGO_PKG_VERSION"))),
        variable_naming_convention: Some("flat".into()),
        number_of_event_indicators: Some(0),
        model_exchange: None,
        co_simulation: Some(co_simulation::<M>()),
        unit_definitions: units.into_iter().map(|name| Unit { name: name.into() }).collect(),
        type_definitions: type_definitions(variables),
        log_categories: LOG_CATEGORIES
            .iter()
            .map(|(name, description)| LogCategory {
                name: (*name).into(),
                description: Some((*description).into()),
            })
            .collect(),
        default_experiment: Some(M::DEFAULT_EXPERIMENT),
        variables: (0..).zip(variables).map(|(vr, v)| scalar_variable(vr, v)).collect(),
        model_structure: model_structure(variables),
        unsupported: Vec::new(),
        clocks: Vec::new(),
    }
}

/// The complete `modelDescription.xml` of model `M`.
pub fn model_description<M: Model>() -> String {
    description::<M>().to_xml()
}

/// The type column of the documentation: an Enumeration with its values.
fn type_text<M>(v: &Variable<M>, dialect: &Dialect) -> String {
    let Some(of) = v.enumeration else {
        return (dialect.type_name)(v.var_type()).into();
    };
    let values: Vec<String> = (1..)
        .zip(of.items)
        .map(|(value, (name, _))| format!("{value} {name}"))
        .collect();
    escape(&format!("Enumeration {} ({})", of.name, values.join(", ")))
}

/// `documentation/index.html`: the model's own prose (HTML) followed by its variable table.
pub fn documentation<M: Model>(prose_html: &str) -> String {
    documentation_in::<M>(prose_html, &FMI2)
}

/// The documentation in the words of `dialect`'s FMI version (its type names and the name
/// of the hash), for the FMI 3.0 layer.
pub fn documentation_in<M: Model>(prose_html: &str, dialect: &Dialect) -> String {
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
            v.causality.name(),
            v.variability.name(),
            type_text(v, dialect),
            if v.has_start() { v.start_text() } else { String::new() },
            v.unit.map(escape).unwrap_or_default(),
            escape(v.description)
        )
        .unwrap();
    }
    writeln!(
        h,
        "</table>\n<p>Generated from the model's variable table, {} <code>{}</code>.</p>\n</body></html>",
        dialect.token_name,
        guid::<M>()
    )
    .unwrap();
    html
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::logger::Logger;
    use crate::model::StepError;
    use serde::{Deserialize, Serialize};

    /// The published FNV-1a 64-bit test vectors (offset basis 0xcbf29ce484222325).
    #[test]
    fn fnv1a_matches_the_reference_vectors() {
        let basis = 0xcbf2_9ce4_8422_2325;
        assert_eq!(fnv1a(b"", basis), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a", basis), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar", basis), 0x8594_4171_f739_67e8);
    }

    #[derive(Clone, Default, Serialize, Deserialize)]
    struct Fields {
        gain: f64,
        count: i32,
        on: bool,
    }

    /// A model whose only content is its identifier and table, one type per table.
    macro_rules! table_model {
        ($model:ident, $id:literal, [$($row:expr),* $(,)?]) => {
            #[derive(Clone, Default, Serialize, Deserialize)]
            struct $model(Fields);
            impl Model for $model {
                const MODEL_IDENTIFIER: &'static str = $id;
                const DESCRIPTION: &'static str = "a table for the GUID";
                fn variables() -> &'static [Variable<Self>] {
                    // The rows name `V`, the row type of this model.
                    type V = Variable<$model>;
                    static TABLE: &[Variable<$model>] = &[$($row),*];
                    TABLE
                }
                fn initialize(&mut self, _start_time: f64) {}
                fn do_step(&mut self, _time: f64, _step: f64, _logger: &Logger) -> Result<(), StepError> {
                    Ok(())
                }
            }
        };
    }

    /// Base's first row; with a name, start and description, the same row with those changed.
    macro_rules! gain {
        () => {
            gain!("gain", 1.0, "a gain")
        };
        ($name:literal, $start:literal, $description:literal) => {
            V::real_parameter($name, |m| &mut m.0.gain, $start)
                .unit("1")
                .describe($description)
        };
    }
    /// Base's second row; with a description, the same row described otherwise.
    macro_rules! count {
        () => {
            count!("a count")
        };
        ($description:literal) => {
            V::integer_output("count", |m| &mut m.0.count)
                .describe($description)
                .initial_dependencies(&[])
        };
    }

    // Test data: each table is Base's with one change.
    table_model!(Base, "M", [gain!(), count!()]);
    table_model!(
        OtherProse,
        "M",
        [gain!("gain", 1.0, "the gain, reworded"), count!("how many")]
    );
    table_model!(OtherIdentifier, "N", [gain!(), count!()]);
    table_model!(OtherName, "M", [gain!("gain2", 1.0, "a gain"), count!()]);
    table_model!(OtherStart, "M", [gain!("gain", 2.0, "a gain"), count!()]);
    table_model!(OtherVariability, "M", [gain!().tunable(), count!()]);
    table_model!(
        OtherCausality,
        "M",
        [
            gain!(),
            V::integer_input("count", |m| &mut m.0.count, 0).describe("a count")
        ]
    );
    table_model!(
        OtherType,
        "M",
        [
            gain!(),
            V::boolean_output("count", |m| &mut m.0.on)
                .describe("a count")
                .initial_dependencies(&[]),
        ]
    );
    table_model!(OtherOrder, "M", [count!(), gain!()]);
    table_model!(OneMoreRow, "M", [gain!(), count!(), gain!("offset", 0.0, "an offset")]);

    static MODES: crate::variables::EnumerationType = crate::variables::EnumerationType {
        name: "Modes",
        items: &[("off", "off"), ("on", "on")],
    };
    table_model!(
        Ranged,
        "R",
        [
            V::enumeration_parameter("mode", |m| &mut m.0.count, &MODES, 2).describe("a mode"),
            V::real_parameter("gain", |m| &mut m.0.gain, 1.0)
                .unit("1")
                .range(-2.0, 3.5)
                .describe("a gain")
        ]
    );

    /// FMI 2.0 §2.2.7: an Enumeration variable names its type (`declaredType`) and takes
    /// the values 1..n of its items; a declared range is written as min and max.
    #[test]
    fn a_row_declares_its_type_and_its_range() {
        let rows = description::<Ranged>().variables;
        let declared = |row: &ScalarVariable| {
            (
                row.declared_type.clone(),
                row.min.clone(),
                row.max.clone(),
                row.start.clone(),
            )
        };
        let text = |s: &str| Some(s.to_string());
        assert_eq!(declared(&rows[0]), (text("Modes"), text("1"), text("2"), text("2")));
        assert_eq!(declared(&rows[1]), (None, text("-2.0"), text("3.5"), text("1.0")));
    }

    /// The five groups of `{8-4-4-4-12}` lowercase hex digits.
    fn groups(guid: &str) -> Vec<&str> {
        let inner = guid
            .strip_prefix('{')
            .and_then(|g| g.strip_suffix('}'))
            .unwrap_or_else(|| panic!("{guid}: not in braces"));
        let groups: Vec<&str> = inner.split('-').collect();
        let lengths: Vec<usize> = groups.iter().map(|g| g.len()).collect();
        assert_eq!(lengths, [8, 4, 4, 4, 12], "{guid}");
        assert!(
            inner
                .chars()
                .all(|c| c == '-' || c.is_ascii_digit() || ('a'..='f').contains(&c)),
            "{guid}"
        );
        groups
    }

    /// The GUID is a hash of the interface: the same for the same identifier and table
    /// (descriptions are prose, no part of it), and different in every group of digits when
    /// anything a tool binds to changes: the identifier, a row's name, type, causality,
    /// variability, start value, its value reference (the order) or the number of rows.
    #[test]
    fn the_guid_changes_with_the_interface_and_only_with_it() {
        let base = guid::<Base>();
        assert_eq!(groups(&base).len(), 5);
        assert_eq!(guid::<Base>(), base, "the same table, the same GUID");
        assert_eq!(guid::<OtherProse>(), base, "descriptions are no part of the interface");
        let changed = [
            ("identifier", guid::<OtherIdentifier>()),
            ("name", guid::<OtherName>()),
            ("start", guid::<OtherStart>()),
            ("variability", guid::<OtherVariability>()),
            ("causality", guid::<OtherCausality>()),
            ("type", guid::<OtherType>()),
            ("order", guid::<OtherOrder>()),
            ("rows", guid::<OneMoreRow>()),
        ];
        for (what, other) in &changed {
            for (position, (a, b)) in groups(&base).iter().zip(groups(other)).enumerate() {
                assert_ne!(*a, b, "{what} changed but group {position} did not: {base} {other}");
            }
        }
    }
}
