//! The content of a `modelDescription.xml`, attribute by attribute as written: optional
//! attributes are `Option`s (the writer leaves out what is `None`), except causality and
//! variability, whose FMI 2.0 defaults the reader fills in.

use crate::enums::{Causality, Initial, VarType, Variability};

/// `<fmiModelDescription>`: the whole file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    pub description: Option<String>,
    pub generation_tool: Option<String>,
    pub variable_naming_convention: Option<String>,
    pub number_of_event_indicators: Option<u32>,
    pub model_exchange: Option<ModelExchange>,
    pub co_simulation: Option<CoSimulationCaps>,
    pub unit_definitions: Vec<Unit>,
    pub type_definitions: Vec<SimpleType>,
    pub log_categories: Vec<LogCategory>,
    pub default_experiment: Option<DefaultExperiment>,
    pub variables: Vec<ScalarVariable>,
    pub model_structure: ModelStructure,
    /// Variables of an FMI 3.0 description that the master cannot exchange (other types,
    /// arrays, structural parameters), kept so that a reference to one says why.
    pub unsupported: Vec<UnsupportedVariable>,
    /// FMI 3.0's `<Clock>` variables (also listed in `unsupported`: a clock is activated,
    /// not exchanged), with the variables each clocks.
    pub clocks: Vec<Clock>,
}

/// An FMI 3.0 `<Clock>`, as written.
#[derive(Clone, Debug, PartialEq)]
pub struct Clock {
    pub name: String,
    pub value_reference: u32,
    pub causality: Causality,
    /// `constant`, `fixed`, `tunable`, `changing`, `countdown` or `triggered`.
    pub interval_variability: String,
    /// `intervalDecimal`, s.
    pub interval: Option<f64>,
    /// `shiftDecimal`, s (FMI 3.0's default is 0).
    pub shift: Option<f64>,
    /// The value references of the variables whose `clocks` attribute names this clock.
    pub clocked: Vec<u32>,
}

/// A variable left out of [`ModelDescription::variables`], and why.
#[derive(Clone, Debug, PartialEq)]
pub struct UnsupportedVariable {
    pub name: String,
    /// What it is, as a message continues "… is …": e.g. "a Float32 variable".
    pub kind: String,
}

/// `<ModelExchange>`: only its identifier (the master refuses Model Exchange-only FMUs).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelExchange {
    pub model_identifier: String,
}

/// `<CoSimulation>`: the identifier and the capability flags (missing flags are false).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CoSimulationCaps {
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub can_handle_variable_step: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_run_asynchronously: bool,
    pub can_be_instantiated_only_once: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_state: bool,
    pub can_serialize_state: bool,
    pub provides_directional_derivative: bool,
}

/// `<Unit>` of `<UnitDefinitions>`, by name only.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Unit {
    pub name: String,
}

/// `<SimpleType>` of `<TypeDefinitions>`: a named type, the unit it gives its variables
/// and, for an Enumeration, its named values.
#[derive(Clone, Debug, PartialEq)]
pub struct SimpleType {
    pub name: String,
    pub var_type: VarType,
    pub unit: Option<String>,
    /// The `<Item>`s of an `<Enumeration>` (empty for the other types).
    pub items: Vec<EnumerationItem>,
}

/// `<Item>` of an `<Enumeration>` type: a named value.
#[derive(Clone, Debug, PartialEq)]
pub struct EnumerationItem {
    pub name: String,
    pub value: i32,
    pub description: Option<String>,
}

/// `<Category>` of `<LogCategories>`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LogCategory {
    pub name: String,
    pub description: Option<String>,
}

/// `<DefaultExperiment>`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

impl DefaultExperiment {
    /// From time 0 to `stop_time` in steps of `step_size`, no tolerance: what every model
    /// of this workspace proposes.
    pub const fn from_zero(stop_time: f64, step_size: f64) -> Self {
        DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(stop_time),
            tolerance: None,
            step_size: Some(step_size),
        }
    }
}

/// `<ScalarVariable>` with the attributes of its type element.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub causality: Causality,
    pub variability: Variability,
    /// As written; [`ScalarVariable::effective_initial`] applies the standard's default.
    pub initial: Option<Initial>,
    pub description: Option<String>,
    pub var_type: VarType,
    pub declared_type: Option<String>,
    /// Values as written, so that a start value reads back exactly as the tool wrote it.
    pub start: Option<String>,
    /// The unit written on the variable itself; [`ModelDescription::unit_of`] also looks
    /// at its declared type.
    pub unit: Option<String>,
    pub min: Option<String>,
    pub max: Option<String>,
}

/// `<Unknown>` of `<ModelStructure>`: a 1-based index into the variables and, when
/// written, the indices it depends on (`Some(vec![])`: on none; `None`: on all).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Unknown {
    pub index: u32,
    pub dependencies: Option<Vec<u32>>,
}

/// `<ModelStructure>`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelStructure {
    pub outputs: Vec<Unknown>,
    pub derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
}

impl ScalarVariable {
    /// A variable with the FMI 2.0 defaults: local, continuous, nothing else written.
    pub fn new(name: &str, value_reference: u32, var_type: VarType) -> ScalarVariable {
        ScalarVariable {
            name: name.into(),
            value_reference,
            causality: Causality::default(),
            variability: Variability::default(),
            initial: None,
            description: None,
            var_type,
            declared_type: None,
            start: None,
            unit: None,
            min: None,
            max: None,
        }
    }

    /// `initial` as written or, when missing, as the standard's table implies.
    pub fn effective_initial(&self) -> Option<Initial> {
        self.initial
            .or_else(|| Initial::default_for(self.causality, self.variability))
    }
}

impl ModelDescription {
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// Why `name` is not among the variables, as a message continues "instance 'a' (x.fmu) …":
    /// "has no variable 'z'", or what the variable is and that cosim cannot exchange it.
    pub fn missing_variable(&self, name: &str) -> String {
        match self.unsupported.iter().find(|v| v.name == name) {
            Some(variable) => format!(
                "has variable '{name}', {}, which cosim does not support (it exchanges scalar Float64, Int32, Boolean and Enumeration variables)",
                variable.kind
            ),
            None => format!("has no variable '{name}'"),
        }
    }

    /// The declared type of a variable, if it names one of the type definitions.
    pub fn declared_type_of(&self, variable: &ScalarVariable) -> Option<&SimpleType> {
        let declared = variable.declared_type.as_deref()?;
        self.type_definitions.iter().find(|t| t.name == declared)
    }

    /// The unit of a variable: its own, else that of its declared type.
    pub fn unit_of<'a>(&'a self, variable: &'a ScalarVariable) -> Option<&'a str> {
        variable
            .unit
            .as_deref()
            .or_else(|| self.declared_type_of(variable)?.unit.as_deref())
    }
}
