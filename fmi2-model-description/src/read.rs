//! The reader: roxmltree, errors that say where (file, line, column) the file is wrong.

use crate::description::*;
use crate::enums::{Causality, Initial, VarType, Variability};
use roxmltree::Node;

/// What is wrong with an XML file, and where.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseError {
    pub file: String,
    pub line: usize,
    pub column: usize,
    pub message: String,
}

impl std::fmt::Display for ParseError {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "{}: {} (line {}, column {})",
            self.file, self.message, self.line, self.column
        )
    }
}

impl std::error::Error for ParseError {}

type Result<T> = std::result::Result<T, ParseError>;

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
        ParseError {
            file: file.into(),
            line: pos.row as usize,
            column: pos.col as usize,
            message: e.to_string(),
        }
    })
}

/// An error at a node of a parsed document (`text` is the document's source).
pub fn at_node(file: &str, text: &str, node: Node, message: impl Into<String>) -> ParseError {
    let (line, column) = position(text, node.range().start);
    ParseError {
        file: file.into(),
        line,
        column,
        message: message.into(),
    }
}

/// One document being read: its name and text, for the positions in errors.
pub(crate) struct Reader<'a> {
    pub(crate) file: &'a str,
    pub(crate) text: &'a str,
}

/// An attribute as an owned string.
pub(crate) fn owned(node: Node, name: &str) -> Option<String> {
    node.attribute(name).map(str::to_string)
}

pub(crate) fn flag(node: Node, name: &str) -> bool {
    node.attribute(name) == Some("true")
}

pub(crate) fn number<T: std::str::FromStr>(node: Node, name: &str) -> Option<T> {
    node.attribute(name).and_then(|v| v.parse().ok())
}

/// The whole numbers of an `<Unknown>`'s `dependencies` (FMI 2.0 indices, FMI 3.0 value
/// references); `None` where the attribute is left out, an error where one is no number.
pub(crate) fn dependencies(unknown: Node) -> std::result::Result<Option<Vec<u32>>, std::num::ParseIntError> {
    unknown
        .attribute("dependencies")
        .map(|list| list.split_whitespace().map(str::parse).collect())
        .transpose()
}

/// The first child element called `name`.
pub(crate) fn child<'a, 'input>(node: Node<'a, 'input>, name: &str) -> Option<Node<'a, 'input>> {
    node.children().find(|n| n.has_tag_name(name))
}

/// The child elements called `name` of `node`, none if there is no `node`.
pub(crate) fn elements<'a, 'input>(
    node: Option<Node<'a, 'input>>,
    name: &'a str,
) -> impl Iterator<Item = Node<'a, 'input>> {
    node.into_iter()
        .flat_map(move |n| n.children().filter(move |c| c.has_tag_name(name)))
}

impl Reader<'_> {
    pub(crate) fn error(&self, node: Node, message: impl Into<String>) -> ParseError {
        at_node(self.file, self.text, node, message)
    }

    /// The root element of `doc`, the document read, which FMI 2.0 and 3.0 both call
    /// `<fmiModelDescription>`.
    pub(crate) fn model_description_root<'a, 'input>(
        &self,
        doc: &'a roxmltree::Document<'input>,
    ) -> Result<Node<'a, 'input>> {
        let root = doc.root_element();
        if root.tag_name().name() != "fmiModelDescription" {
            return Err(self.error(root, "the root element is not <fmiModelDescription>"));
        }
        Ok(root)
    }

    /// Attribute `name` of variable `variable`, one word of a fixed list; `None` when missing.
    pub(crate) fn word<T>(
        &self,
        node: Node,
        variable: &str,
        name: &str,
        parse: fn(&str) -> Option<T>,
    ) -> Result<Option<T>> {
        node.attribute(name)
            .map(|value| {
                parse(value).ok_or_else(|| self.error(node, format!("variable {variable}: unknown {name} \"{value}\"")))
            })
            .transpose()
    }

    fn variable(&self, sv: Node) -> Result<ScalarVariable> {
        let name = sv
            .attribute("name")
            .ok_or_else(|| self.error(sv, "ScalarVariable without a name"))?;
        let value_reference = number(sv, "valueReference")
            .ok_or_else(|| self.error(sv, format!("variable {name}: missing or bad valueReference")))?;
        let element = sv
            .children()
            .find(|c| c.is_element() && !c.has_tag_name("Annotations"))
            .ok_or_else(|| self.error(sv, format!("variable {name} has no type element")))?;
        let tag = element.tag_name().name();
        let var_type =
            VarType::parse(tag).ok_or_else(|| self.error(element, format!("variable {name}: unknown type <{tag}>")))?;
        Ok(ScalarVariable {
            causality: self.word(sv, name, "causality", Causality::parse)?.unwrap_or_default(),
            variability: self
                .word(sv, name, "variability", Variability::parse)?
                .unwrap_or_default(),
            initial: self.word(sv, name, "initial", Initial::parse)?,
            description: owned(sv, "description"),
            declared_type: owned(element, "declaredType"),
            start: owned(element, "start"),
            unit: owned(element, "unit"),
            min: owned(element, "min"),
            max: owned(element, "max"),
            ..ScalarVariable::new(name, value_reference, var_type)
        })
    }

    fn unknowns(&self, structure: Option<Node>, list: &str) -> Result<Vec<Unknown>> {
        elements(structure.and_then(|s| child(s, list)), "Unknown")
            .map(|unknown| {
                let bad = || {
                    self.error(
                        unknown,
                        format!("{list}: the index and dependencies of an <Unknown> are whole numbers"),
                    )
                };
                let index = number(unknown, "index").ok_or_else(bad)?;
                let dependencies = dependencies(unknown).map_err(|_| bad())?;
                Ok(Unknown { index, dependencies })
            })
            .collect()
    }

    fn simple_type(&self, node: Node) -> Result<Option<SimpleType>> {
        let (Some(name), Some(element)) = (node.attribute("name"), node.children().find(|c| c.is_element())) else {
            return Ok(None);
        };
        let tag = element.tag_name().name();
        let var_type =
            VarType::parse(tag).ok_or_else(|| self.error(element, format!("type {name}: unknown type <{tag}>")))?;
        self.simple_type_of(name, var_type, element).map(Some)
    }

    /// The type `name` that `element` (FMI 2.0's `<Real>`…, FMI 3.0's `<Float64Type>`…)
    /// defines: its unit and its `<Item>`s.
    pub(crate) fn simple_type_of(&self, name: &str, var_type: VarType, element: Node) -> Result<SimpleType> {
        let items = elements(Some(element), "Item")
            .map(|item| {
                let (Some(item_name), Some(value)) = (item.attribute("name"), number(item, "value")) else {
                    return Err(self.error(
                        item,
                        format!("type {name}: an <Item> needs a name and a whole-number value"),
                    ));
                };
                Ok(EnumerationItem {
                    name: item_name.into(),
                    value,
                    description: owned(item, "description"),
                })
            })
            .collect::<Result<_>>()?;
        Ok(SimpleType {
            name: name.into(),
            var_type,
            unit: owned(element, "unit"),
            items,
        })
    }
}

fn co_simulation(cs: Node) -> CoSimulationCaps {
    CoSimulationCaps {
        model_identifier: cs.attribute("modelIdentifier").unwrap_or("").to_string(),
        needs_execution_tool: flag(cs, "needsExecutionTool"),
        can_handle_variable_step: flag(cs, "canHandleVariableCommunicationStepSize"),
        can_interpolate_inputs: flag(cs, "canInterpolateInputs"),
        max_output_derivative_order: number(cs, "maxOutputDerivativeOrder").unwrap_or(0),
        can_run_asynchronously: flag(cs, "canRunAsynchronuously"),
        can_be_instantiated_only_once: flag(cs, "canBeInstantiatedOnlyOncePerProcess"),
        can_not_use_memory_management_functions: flag(cs, "canNotUseMemoryManagementFunctions"),
        can_get_and_set_state: flag(cs, "canGetAndSetFMUstate"),
        can_serialize_state: flag(cs, "canSerializeFMUstate"),
        provides_directional_derivative: flag(cs, "providesDirectionalDerivative"),
    }
}

/// The named `<Category>`s, wherever they are (as the reader before this crate did).
pub(crate) fn log_categories(root: Node) -> Vec<LogCategory> {
    root.descendants()
        .filter(|n| n.has_tag_name("Category"))
        .filter_map(|n| {
            Some(LogCategory {
                name: owned(n, "name")?,
                description: owned(n, "description"),
            })
        })
        .collect()
}

/// The `<Unit>`s of `<UnitDefinitions>` (the same element in FMI 2.0 and 3.0).
pub(crate) fn unit_definitions(root: Node) -> Vec<Unit> {
    elements(child(root, "UnitDefinitions"), "Unit")
        .map(|unit| Unit {
            name: unit.attribute("name").unwrap_or("").to_string(),
        })
        .collect()
}

pub(crate) fn default_experiment(node: Node) -> DefaultExperiment {
    DefaultExperiment {
        start_time: number(node, "startTime"),
        stop_time: number(node, "stopTime"),
        tolerance: number(node, "tolerance"),
        step_size: number(node, "stepSize"),
    }
}

impl ModelDescription {
    /// Reads `text`; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<ModelDescription> {
        let doc = parse_xml(file, text)?;
        let reader = Reader { file, text };
        let root = reader.model_description_root(&doc)?;
        let attribute = |name: &str| root.attribute(name).unwrap_or("").to_string();
        let structure = child(root, "ModelStructure");
        Ok(ModelDescription {
            fmi_version: attribute("fmiVersion"),
            model_name: attribute("modelName"),
            guid: attribute("guid"),
            description: owned(root, "description"),
            generation_tool: owned(root, "generationTool"),
            variable_naming_convention: owned(root, "variableNamingConvention"),
            number_of_event_indicators: number(root, "numberOfEventIndicators"),
            model_exchange: child(root, "ModelExchange").map(|me| ModelExchange {
                model_identifier: me.attribute("modelIdentifier").unwrap_or("").to_string(),
            }),
            co_simulation: child(root, "CoSimulation").map(co_simulation),
            unit_definitions: unit_definitions(root),
            // Wherever they are, as the reader before this crate did.
            type_definitions: root
                .descendants()
                .filter(|n| n.has_tag_name("SimpleType"))
                .filter_map(|t| reader.simple_type(t).transpose())
                .collect::<Result<_>>()?,
            log_categories: log_categories(root),
            default_experiment: child(root, "DefaultExperiment").map(default_experiment),
            variables: elements(child(root, "ModelVariables"), "ScalarVariable")
                .map(|sv| reader.variable(sv))
                .collect::<Result<_>>()?,
            model_structure: ModelStructure {
                outputs: reader.unknowns(structure, "Outputs")?,
                derivatives: reader.unknowns(structure, "Derivatives")?,
                initial_unknowns: reader.unknowns(structure, "InitialUnknowns")?,
            },
            unsupported: Vec::new(),
            clocks: Vec::new(),
        })
    }
}
