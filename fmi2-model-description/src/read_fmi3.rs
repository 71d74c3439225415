//! The FMI 3.0 reader: a 3.0 `modelDescription.xml` into the same [`ModelDescription`]
//! as a 2.0 one, so that the master, the system description and the studies see one shape.
//!
//! The mapping (FMI 3.0 §2.4): `Float64` → Real, `Int32` → Integer, `Boolean`, `String`
//! and `Enumeration` as they are; `instantiationToken` → `guid`; `ModelStructure`'s value
//! references → the 1-based indices that FMI 2.0 uses. Variables the master cannot
//! exchange (other numeric types, `Binary`, `Clock`, arrays, structural parameters) go to
//! [`ModelDescription::unsupported`], so a reference to one says why. An `<Alias>` is one
//! more variable with the same value reference.

use crate::description::*;
use crate::enums::{Causality, Initial, VarType, Variability};
use crate::read::{
    ParseError, Reader, child, default_experiment, dependencies, elements, flag, log_categories, number, owned,
    parse_xml, unit_definitions,
};
use roxmltree::Node;

type Result<T> = std::result::Result<T, ParseError>;

/// The 3.0 type elements the master exchanges, as the 2.0 types they travel as.
fn exchanged_type(tag: &str) -> Option<VarType> {
    match tag {
        "Float64" => Some(VarType::Real),
        "Int32" => Some(VarType::Integer),
        "Boolean" => Some(VarType::Boolean),
        "String" => Some(VarType::String),
        "Enumeration" => Some(VarType::Enumeration),
        _ => None,
    }
}

/// Every type element of FMI 3.0's `<ModelVariables>`.
const TYPE_ELEMENTS: [&str; 15] = [
    "Float32",
    "Float64",
    "Int8",
    "UInt8",
    "Int16",
    "UInt16",
    "Int32",
    "UInt32",
    "Int64",
    "UInt64",
    "Boolean",
    "String",
    "Binary",
    "Enumeration",
    "Clock",
];

/// One element of `<ModelVariables>`: variables (the variable and its aliases) or the
/// reason it is left out.
enum Read {
    Exchanged(Vec<ScalarVariable>),
    Unsupported(UnsupportedVariable),
}

impl Reader<'_> {
    fn variable_fmi3(&self, element: Node) -> Result<Read> {
        let tag = element.tag_name().name();
        let name = element
            .attribute("name")
            .ok_or_else(|| self.error(element, format!("a <{tag}> variable without a name")))?;
        let value_reference = number(element, "valueReference")
            .ok_or_else(|| self.error(element, format!("variable {name}: missing or bad valueReference")))?;
        let causality = element.attribute("causality");
        let unsupported = |kind: String| {
            Ok(Read::Unsupported(UnsupportedVariable {
                name: name.into(),
                kind,
            }))
        };
        let Some(var_type) = exchanged_type(tag) else {
            return unsupported(format!("a {tag} variable"));
        };
        if child(element, "Dimension").is_some() {
            return unsupported(format!("an array of {tag}"));
        }
        if causality == Some("structuralParameter") {
            return unsupported("a structural parameter (set in Configuration Mode, which cosim does not use)".into());
        }
        // FMI 3.0 §2.4.7.4: only Float variables default to continuous.
        let default_variability = if var_type == VarType::Real {
            Variability::Continuous
        } else {
            Variability::Discrete
        };
        let variable = ScalarVariable {
            causality: self
                .word(element, name, "causality", Causality::parse)?
                .unwrap_or_default(),
            variability: self
                .word(element, name, "variability", Variability::parse)?
                .unwrap_or(default_variability),
            initial: self.word(element, name, "initial", Initial::parse)?,
            description: owned(element, "description"),
            declared_type: owned(element, "declaredType"),
            // A String's start is a <Start value=…/> child.
            start: owned(element, "start").or_else(|| child(element, "Start").and_then(|s| owned(s, "value"))),
            unit: owned(element, "unit"),
            min: owned(element, "min"),
            max: owned(element, "max"),
            ..ScalarVariable::new(name, value_reference, var_type)
        };
        let aliases = elements(Some(element), "Alias").filter_map(|alias| {
            Some(ScalarVariable {
                name: owned(alias, "name")?,
                description: owned(alias, "description"),
                ..variable.clone()
            })
        });
        Ok(Read::Exchanged(
            std::iter::once(variable.clone()).chain(aliases).collect(),
        ))
    }

    /// `<Output>`, `<InitialUnknown>`, … of a 3.0 `<ModelStructure>`, by index into
    /// `variables` as FMI 2.0 writes them; unknowns and dependencies on variables the
    /// master left out are dropped (it can neither read nor set those).
    fn unknowns_fmi3(
        &self,
        structure: Option<Node>,
        element: &str,
        variables: &[ScalarVariable],
    ) -> Result<Vec<Unknown>> {
        let index_of = |vr: u32| {
            variables
                .iter()
                .position(|v| v.value_reference == vr)
                .map(|i| i as u32 + 1)
        };
        let mut unknowns = Vec::new();
        for unknown in elements(structure, element) {
            let bad = || {
                self.error(
                    unknown,
                    format!("<{element}>: the valueReference and dependencies are whole numbers"),
                )
            };
            let vr = number(unknown, "valueReference").ok_or_else(bad)?;
            let dependencies = dependencies(unknown)
                .map_err(|_| bad())?
                .map(|vrs| vrs.into_iter().filter_map(&index_of).collect());
            if let Some(index) = index_of(vr) {
                unknowns.push(Unknown { index, dependencies });
            }
        }
        Ok(unknowns)
    }

    /// A `<Float64Type>`, `<EnumerationType>`, … of `<TypeDefinitions>`; `None` for the
    /// types of variables the master leaves out.
    fn type_definition(&self, node: Node) -> Result<Option<SimpleType>> {
        let tag = node.tag_name().name();
        let (Some(name), Some(var_type)) = (
            node.attribute("name"),
            tag.strip_suffix("Type").and_then(exchanged_type),
        ) else {
            return Ok(None);
        };
        self.simple_type_of(name, var_type, node).map(Some)
    }
}

/// `<CoSimulation>` of FMI 3.0 (whose spellings differ from 2.0's: `FMUState`, plural
/// `Derivatives`; asynchronous steps are gone).
fn co_simulation(cs: Node) -> CoSimulationCaps {
    CoSimulationCaps {
        model_identifier: cs.attribute("modelIdentifier").unwrap_or("").to_string(),
        needs_execution_tool: flag(cs, "needsExecutionTool"),
        can_handle_variable_step: flag(cs, "canHandleVariableCommunicationStepSize"),
        can_interpolate_inputs: false,
        max_output_derivative_order: number(cs, "maxOutputDerivativeOrder").unwrap_or(0),
        can_run_asynchronously: false,
        can_be_instantiated_only_once: flag(cs, "canBeInstantiatedOnlyOncePerProcess"),
        // FMI 3.0 has no memory callbacks at all.
        can_not_use_memory_management_functions: true,
        can_get_and_set_state: flag(cs, "canGetAndSetFMUState"),
        can_serialize_state: flag(cs, "canSerializeFMUState"),
        provides_directional_derivative: flag(cs, "providesDirectionalDerivatives"),
    }
}

/// The variable elements of `<ModelVariables>`.
fn model_variables_of<'a, 'input: 'a>(root: Node<'a, 'input>) -> Vec<Node<'a, 'input>> {
    child(root, "ModelVariables")
        .into_iter()
        .flat_map(|list| list.children())
        .filter(|n| TYPE_ELEMENTS.contains(&n.tag_name().name()))
        .collect()
}

impl Reader<'_> {
    /// The `<Clock>`s among `variables`, each with the value references that name it in
    /// their `clocks` attribute.
    fn clocks(&self, variables: &[Node]) -> Result<Vec<Clock>> {
        let mut clocks = Vec::new();
        for &element in variables.iter().filter(|n| n.has_tag_name("Clock")) {
            let name = element.attribute("name").unwrap_or_default();
            let value_reference = number(element, "valueReference")
                .ok_or_else(|| self.error(element, format!("clock {name}: missing or bad valueReference")))?;
            let decimal = |attribute: &str| {
                element
                    .attribute(attribute)
                    .map(|text| {
                        text.trim().parse::<f64>().map_err(|_| {
                            self.error(element, format!("clock {name}: {attribute} \"{text}\" is not a number"))
                        })
                    })
                    .transpose()
            };
            let clocked = variables.iter().filter(|v| {
                v.attribute("clocks")
                    .is_some_and(|list| list.split_whitespace().any(|c| c.parse() == Ok(value_reference)))
            });
            clocks.push(Clock {
                name: name.into(),
                value_reference,
                causality: self
                    .word(element, name, "causality", Causality::parse)?
                    .unwrap_or_default(),
                interval_variability: element.attribute("intervalVariability").unwrap_or_default().into(),
                interval: decimal("intervalDecimal")?,
                shift: decimal("shiftDecimal")?,
                clocked: clocked.filter_map(|&v| number(v, "valueReference")).collect(),
            });
        }
        Ok(clocks)
    }
}

impl ModelDescription {
    /// Reads an FMI 3.0 `text` into the values of a 2.0 description (see the module's
    /// mapping); `file` names it in errors.
    pub fn parse_fmi3(file: &str, text: &str) -> Result<ModelDescription> {
        let doc = parse_xml(file, text)?;
        let reader = Reader { file, text };
        let root = reader.model_description_root(&doc)?;
        let (mut variables, mut unsupported) = (Vec::new(), Vec::new());
        for element in model_variables_of(root) {
            match reader.variable_fmi3(element)? {
                Read::Exchanged(read) => variables.extend(read),
                Read::Unsupported(variable) => unsupported.push(variable),
            }
        }
        let structure = child(root, "ModelStructure");
        let attribute = |name: &str| root.attribute(name).unwrap_or("").to_string();
        Ok(ModelDescription {
            fmi_version: attribute("fmiVersion"),
            model_name: attribute("modelName"),
            guid: attribute("instantiationToken"),
            description: owned(root, "description"),
            generation_tool: owned(root, "generationTool"),
            variable_naming_convention: owned(root, "variableNamingConvention"),
            number_of_event_indicators: None,
            model_exchange: child(root, "ModelExchange").map(|me| ModelExchange {
                model_identifier: me.attribute("modelIdentifier").unwrap_or("").to_string(),
            }),
            co_simulation: child(root, "CoSimulation").map(co_simulation),
            unit_definitions: unit_definitions(root),
            type_definitions: child(root, "TypeDefinitions")
                .into_iter()
                .flat_map(|list| list.children().filter(Node::is_element))
                .filter_map(|t| reader.type_definition(t).transpose())
                .collect::<Result<_>>()?,
            log_categories: log_categories(root),
            default_experiment: child(root, "DefaultExperiment").map(default_experiment),
            model_structure: ModelStructure {
                outputs: reader.unknowns_fmi3(structure, "Output", &variables)?,
                derivatives: reader.unknowns_fmi3(structure, "ContinuousStateDerivative", &variables)?,
                initial_unknowns: reader.unknowns_fmi3(structure, "InitialUnknown", &variables)?,
            },
            clocks: reader.clocks(&model_variables_of(root))?,
            variables,
            unsupported,
        })
    }
}
