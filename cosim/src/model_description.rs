//! `modelDescription.xml`, read with roxmltree. Ours rather than `fmi-schema`'s because that
//! one drops `unit` and does not say *where* a file is wrong.

use crate::error::{Error, Result};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    /// Exchanged as Integer (fmi2GetInteger), as the standard says.
    Enumeration,
}

impl VarType {
    pub fn name(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Enumeration => "Enumeration",
        }
    }
    /// The get/set family used on the wire; Enumeration travels as Integer.
    pub fn wire(self) -> VarType {
        if self == VarType::Enumeration {
            VarType::Integer
        } else {
            self
        }
    }
}

#[derive(Clone, Debug)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub var_type: VarType,
    /// FMI 2.0 default is "local".
    pub causality: String,
    pub variability: String,
    pub initial: Option<String>,
    pub start: Option<String>,
    pub unit: Option<String>,
    pub description: String,
}

#[derive(Clone, Debug, Default)]
pub struct CoSimulationCaps {
    pub model_identifier: String,
    pub can_handle_variable_step: bool,
    pub can_get_and_set_state: bool,
    pub can_serialize_state: bool,
    pub can_interpolate_inputs: bool,
    pub can_be_instantiated_only_once: bool,
    pub needs_execution_tool: bool,
    pub max_output_derivative_order: u32,
}

#[derive(Clone, Debug)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    pub description: String,
    pub generation_tool: String,
    pub co_simulation: Option<CoSimulationCaps>,
    pub model_exchange: bool,
    pub log_categories: Vec<String>,
    pub default_experiment: Option<(Option<f64>, Option<f64>, Option<f64>)>,
    pub variables: Vec<ScalarVariable>,
}

fn position(text: &str, pos: usize) -> (usize, usize) {
    let before = &text[..pos.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, column)
}

/// Parses an XML text into a tree; errors carry line and column.
pub fn parse_xml<'a>(file: &str, text: &'a str) -> Result<roxmltree::Document<'a>> {
    roxmltree::Document::parse(text).map_err(|e| {
        let pos = e.pos();
        Error::Parse {
            file: file.into(),
            line: pos.row as usize,
            column: pos.col as usize,
            message: e.to_string(),
        }
    })
}

/// An error at a node of a parsed document.
pub fn at_node(file: &str, text: &str, node: roxmltree::Node, message: impl Into<String>) -> Error {
    let (line, column) = position(text, node.range().start);
    Error::Parse {
        file: file.into(),
        line,
        column,
        message: message.into(),
    }
}

fn flag(node: roxmltree::Node, name: &str) -> bool {
    node.attribute(name) == Some("true")
}

impl ModelDescription {
    pub fn parse(file: &str, text: &str) -> Result<Self> {
        let doc = parse_xml(file, text)?;
        let root = doc.root_element();
        if root.tag_name().name() != "fmiModelDescription" {
            return Err(at_node(
                file,
                text,
                root,
                "the root element is not <fmiModelDescription>",
            ));
        }
        let attr = |n: &str| root.attribute(n).unwrap_or("").to_string();
        // Units can come from a declared type.
        let mut type_units = std::collections::HashMap::new();
        for t in root.descendants().filter(|n| n.has_tag_name("SimpleType")) {
            if let (Some(name), Some(unit)) = (
                t.attribute("name"),
                t.children().find(|c| c.is_element()).and_then(|c| c.attribute("unit")),
            ) {
                type_units.insert(name.to_string(), unit.to_string());
            }
        }
        let mut variables = Vec::new();
        if let Some(list) = root.children().find(|n| n.has_tag_name("ModelVariables")) {
            for sv in list.children().filter(|n| n.has_tag_name("ScalarVariable")) {
                let name = sv
                    .attribute("name")
                    .ok_or_else(|| at_node(file, text, sv, "ScalarVariable without a name"))?;
                let vr = sv
                    .attribute("valueReference")
                    .and_then(|v| v.parse().ok())
                    .ok_or_else(|| {
                        at_node(
                            file,
                            text,
                            sv,
                            format!("variable {name}: missing or bad valueReference"),
                        )
                    })?;
                let element = sv
                    .children()
                    .find(|c| c.is_element() && !c.has_tag_name("Annotations"))
                    .ok_or_else(|| at_node(file, text, sv, format!("variable {name} has no type element")))?;
                let var_type = match element.tag_name().name() {
                    "Real" => VarType::Real,
                    "Integer" => VarType::Integer,
                    "Boolean" => VarType::Boolean,
                    "String" => VarType::String,
                    "Enumeration" => VarType::Enumeration,
                    other => {
                        return Err(at_node(
                            file,
                            text,
                            element,
                            format!("variable {name}: unknown type <{other}>"),
                        ));
                    }
                };
                let unit = element.attribute("unit").map(str::to_string).or_else(|| {
                    element
                        .attribute("declaredType")
                        .and_then(|t| type_units.get(t).cloned())
                });
                variables.push(ScalarVariable {
                    name: name.to_string(),
                    value_reference: vr,
                    var_type,
                    causality: sv.attribute("causality").unwrap_or("local").to_string(),
                    variability: sv.attribute("variability").unwrap_or("continuous").to_string(),
                    initial: sv.attribute("initial").map(str::to_string),
                    start: element.attribute("start").map(str::to_string),
                    unit,
                    description: sv.attribute("description").unwrap_or("").to_string(),
                });
            }
        }
        let co_simulation = root
            .children()
            .find(|n| n.has_tag_name("CoSimulation"))
            .map(|cs| CoSimulationCaps {
                model_identifier: cs.attribute("modelIdentifier").unwrap_or("").to_string(),
                can_handle_variable_step: flag(cs, "canHandleVariableCommunicationStepSize"),
                can_get_and_set_state: flag(cs, "canGetAndSetFMUstate"),
                can_serialize_state: flag(cs, "canSerializeFMUstate"),
                can_interpolate_inputs: flag(cs, "canInterpolateInputs"),
                can_be_instantiated_only_once: flag(cs, "canBeInstantiatedOnlyOncePerProcess"),
                needs_execution_tool: flag(cs, "needsExecutionTool"),
                max_output_derivative_order: cs
                    .attribute("maxOutputDerivativeOrder")
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(0),
            });
        let log_categories = root
            .descendants()
            .filter(|n| n.has_tag_name("Category"))
            .filter_map(|n| n.attribute("name").map(str::to_string))
            .collect();
        let default_experiment = root.children().find(|n| n.has_tag_name("DefaultExperiment")).map(|d| {
            let f = |n: &str| d.attribute(n).and_then(|v| v.parse().ok());
            (f("startTime"), f("stopTime"), f("stepSize"))
        });
        Ok(ModelDescription {
            fmi_version: attr("fmiVersion"),
            model_name: attr("modelName"),
            guid: attr("guid"),
            description: attr("description"),
            generation_tool: attr("generationTool"),
            co_simulation,
            model_exchange: root.children().any(|n| n.has_tag_name("ModelExchange")),
            log_categories,
            default_experiment,
            variables,
        })
    }

    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }
}
