//! The variable table: the one place where a model declares its variables.
//!
//! Each entry names a variable, says how tools may use it (causality, variability), gives
//! its unit, range, start value and description, and points at the model field that holds
//! its value. Value references are the entries' positions in the table, so they cannot
//! collide. `modelDescription.xml`, the GUID, the start values of a fresh instance and
//! every get/set go through this table.

pub use fmi2_model_description::{Causality, VarType, Variability, format_real};
use std::convert::identity;

/// Where a variable's value lives in the model, and its start value.
pub enum Field<M> {
    Real(fn(&mut M) -> &mut f64, f64),
    Integer(fn(&mut M) -> &mut i32, i32),
    Boolean(fn(&mut M) -> &mut bool, bool),
}

/// One FMI value type as `fmi2Get…`/`fmi2Set…` (or, in the FMI 3.0 layer, `fmi3Get…`/
/// `fmi3Set…`) pass it, and its access through a [`Field`].
pub trait ValueKind {
    type Value: Copy + std::fmt::Debug;
    const TYPE: VarType;
    /// The type as the call names it in messages ("not a Real variable").
    const NAME: &'static str;
    /// The position of this kind among the kinds of one layer (FMI 2.0: Real, Integer,
    /// Boolean; FMI 3.0 adds Int64), below [`KIND_SLOTS`].
    const SLOT: usize;
    /// The value `field` holds in `model`; `None` if the field is of another type.
    fn get<M>(field: &Field<M>, model: &mut M) -> Option<Self::Value>;
    /// Writes `value` into `model` if `field` is of this type.
    fn set<M>(field: &Field<M>, model: &mut M, value: Self::Value);
    /// The value as a number for the range checks (Booleans: 0, they have no range).
    fn number(value: Self::Value) -> f64;
    /// Whether a variable of `var_type` is read and written through this kind: in FMI 2.0
    /// an Enumeration travels as an Integer.
    fn carries(var_type: VarType) -> bool {
        var_type.wire() == Self::TYPE
    }
    /// A variable's type as this kind's FMI version names it in messages.
    fn type_name(var_type: VarType) -> &'static str {
        var_type.name()
    }
}

/// How many kinds a layer may have: the size of the instance's cache of checked sets.
pub const KIND_SLOTS: usize = 4;

/// `fmi2Real`.
pub enum RealKind {}
/// `fmi2Integer`.
pub enum IntegerKind {}
/// `fmi2Boolean`, an `int` in C, a `bool` in the model.
pub enum BooleanKind {}

/// One [`ValueKind`]: the [`Field`] variant it reads and writes, and how the model's value
/// becomes the C value (`to_c`), the C value the model's (`from_c`), and a number for the
/// range checks. Exported for the FMI 3.0 layer, whose kinds differ in their C types.
#[doc(hidden)]
#[macro_export]
macro_rules! value_kind {
    ($kind:ident, $variant:ident, $var_type:ident, $name:literal, $slot:literal, $value:ty, to_c: $to_c:path, from_c: $from_c:path, number: $number:path $(, $extra:item)*) => {
        impl $crate::variables::ValueKind for $kind {
            type Value = $value;
            const TYPE: $crate::VarType = $crate::VarType::$var_type;
            const NAME: &'static str = $name;
            const SLOT: usize = $slot;
            fn get<M>(field: &$crate::Field<M>, model: &mut M) -> Option<$value> {
                if let $crate::Field::$variant(access, _) = field {
                    Some($to_c(*access(model)))
                } else {
                    None
                }
            }
            fn set<M>(field: &$crate::Field<M>, model: &mut M, value: $value) {
                if let $crate::Field::$variant(access, _) = field {
                    *access(model) = $from_c(value);
                }
            }
            fn number(value: $value) -> f64 {
                $number(value)
            }
            $($extra)*
        }
    };
}

/// A Boolean as C passes it: anything but 0 is true.
fn is_true(value: i32) -> bool {
    value != 0
}

/// Booleans have no range: every one passes the range checks as 0.
fn no_range(_: i32) -> f64 {
    0.0
}

value_kind!(RealKind, Real, Real, "Real", 0, f64, to_c: identity, from_c: identity, number: identity);
value_kind!(IntegerKind, Integer, Integer, "Integer", 1, i32, to_c: identity, from_c: identity, number: f64::from);
value_kind!(BooleanKind, Boolean, Boolean, "Boolean", 2, i32, to_c: i32::from, from_c: is_true, number: no_range);

/// An FMI Enumeration type (`<SimpleType>` with `<Item>`s): named values 1, 2, … in the
/// order of `items`. A variable of this type is an Integer in the model and on the wire
/// (`fmi2GetInteger`/`fmi2SetInteger`), with the range 1..=items.len().
pub struct EnumerationType {
    /// The type's name in `<TypeDefinitions>`, the variable's `declaredType`.
    pub name: &'static str,
    /// (name, description) of the values 1, 2, …
    pub items: &'static [(&'static str, &'static str)],
}

impl EnumerationType {
    /// The value named `name`, if it is one of the items.
    pub fn value_of(&self, name: &str) -> Option<i32> {
        (1..)
            .zip(self.items)
            .find(|(_, item)| item.0 == name)
            .map(|(value, _)| value)
    }

    /// The name of `value`, if it is one of the items.
    pub fn name_of(&self, value: i32) -> Option<&'static str> {
        let index = usize::try_from(value).ok()?.checked_sub(1)?;
        self.items.get(index).map(|item| item.0)
    }
}

/// One row of the variable table.
pub struct Variable<M> {
    pub name: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub field: Field<M>,
    pub unit: Option<&'static str>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// Strictly above `min` = 0, which an FMI `min` (always inclusive) cannot say.
    pub positive: bool,
    pub description: &'static str,
    /// For an output: the inputs and parameters its value depends on in Initialization
    /// Mode, by name (`None`: not declared, a table problem).
    pub initial_dependencies: Option<&'static [&'static str]>,
    /// For an Integer field: the Enumeration type whose values it takes.
    pub enumeration: Option<&'static EnumerationType>,
}

/// Why a value does not fit a variable's row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueProblem {
    NotFinite,
    OutOfRange,
    NotPositive,
}

impl<M> Variable<M> {
    const fn new(name: &'static str, causality: Causality, variability: Variability, field: Field<M>) -> Self {
        Variable {
            name,
            causality,
            variability,
            field,
            unit: None,
            min: None,
            max: None,
            positive: false,
            description: "",
            initial_dependencies: None,
            enumeration: None,
        }
    }

    /// A Real input, continuous, with its start value.
    pub const fn real_input(name: &'static str, field: fn(&mut M) -> &mut f64, start: f64) -> Self {
        Self::new(
            name,
            Causality::Input,
            Variability::Continuous,
            Field::Real(field, start),
        )
    }
    /// A Real output, continuous, calculated by the model.
    pub const fn real_output(name: &'static str, field: fn(&mut M) -> &mut f64) -> Self {
        Self::new(
            name,
            Causality::Output,
            Variability::Continuous,
            Field::Real(field, 0.0),
        )
    }
    /// A Real parameter, fixed after initialization.
    pub const fn real_parameter(name: &'static str, field: fn(&mut M) -> &mut f64, start: f64) -> Self {
        Self::new(
            name,
            Causality::Parameter,
            Variability::Fixed,
            Field::Real(field, start),
        )
    }
    /// An Integer input (discrete).
    pub const fn integer_input(name: &'static str, field: fn(&mut M) -> &mut i32, start: i32) -> Self {
        Self::new(
            name,
            Causality::Input,
            Variability::Discrete,
            Field::Integer(field, start),
        )
    }
    /// An Integer output (discrete), calculated by the model.
    pub const fn integer_output(name: &'static str, field: fn(&mut M) -> &mut i32) -> Self {
        Self::new(name, Causality::Output, Variability::Discrete, Field::Integer(field, 0))
    }
    /// An Integer parameter, fixed after initialization.
    pub const fn integer_parameter(name: &'static str, field: fn(&mut M) -> &mut i32, start: i32) -> Self {
        Self::new(
            name,
            Causality::Parameter,
            Variability::Fixed,
            Field::Integer(field, start),
        )
    }
    /// An Enumeration parameter of type `of`, fixed after initialization: an Integer field
    /// whose range is the type's values.
    pub const fn enumeration_parameter(
        name: &'static str,
        field: fn(&mut M) -> &mut i32,
        of: &'static EnumerationType,
        start: i32,
    ) -> Self {
        Self::new(
            name,
            Causality::Parameter,
            Variability::Fixed,
            Field::Integer(field, start),
        )
        .of_enumeration(of)
    }
    /// An Enumeration input of type `of` (discrete): an Integer field whose range is the
    /// type's values.
    pub const fn enumeration_input(
        name: &'static str,
        field: fn(&mut M) -> &mut i32,
        of: &'static EnumerationType,
        start: i32,
    ) -> Self {
        Self::integer_input(name, field, start).of_enumeration(of)
    }
    /// An Enumeration output of type `of` (discrete), calculated by the model.
    pub const fn enumeration_output(
        name: &'static str,
        field: fn(&mut M) -> &mut i32,
        of: &'static EnumerationType,
    ) -> Self {
        // Its first item until the model computes it: 0 is no value of the type.
        Self::new(name, Causality::Output, Variability::Discrete, Field::Integer(field, 1)).of_enumeration(of)
    }
    const fn of_enumeration(self, of: &'static EnumerationType) -> Self {
        let mut variable = self.range(1.0, of.items.len() as f64);
        variable.enumeration = Some(of);
        variable
    }
    /// A Boolean input (discrete).
    pub const fn boolean_input(name: &'static str, field: fn(&mut M) -> &mut bool, start: bool) -> Self {
        Self::new(
            name,
            Causality::Input,
            Variability::Discrete,
            Field::Boolean(field, start),
        )
    }
    /// A Boolean output (discrete), calculated by the model.
    pub const fn boolean_output(name: &'static str, field: fn(&mut M) -> &mut bool) -> Self {
        Self::new(
            name,
            Causality::Output,
            Variability::Discrete,
            Field::Boolean(field, false),
        )
    }
    /// A Boolean parameter, fixed after initialization.
    pub const fn boolean_parameter(name: &'static str, field: fn(&mut M) -> &mut bool, start: bool) -> Self {
        Self::new(
            name,
            Causality::Parameter,
            Variability::Fixed,
            Field::Boolean(field, start),
        )
    }

    /// Makes a parameter tunable: it may be set between steps.
    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }
    /// Makes a Real input or output discrete: it changes only at communication points, so
    /// a master holds it between them instead of interpolating.
    pub const fn discrete(mut self) -> Self {
        self.variability = Variability::Discrete;
        self
    }
    pub const fn unit(mut self, unit: &'static str) -> Self {
        self.unit = Some(unit);
        self
    }
    /// Inclusive range; a set outside it is refused with `fmi2Error`.
    pub const fn range(mut self, min: f64, max: f64) -> Self {
        self.min = Some(min);
        self.max = Some(max);
        self
    }
    pub const fn min(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }
    /// Strictly positive: a set to 0 or below is refused. Declares `min = 0` unless a
    /// range is given, since that is what the model description can say.
    pub const fn positive(mut self) -> Self {
        if self.min.is_none() {
            self.min = Some(0.0);
        }
        self.positive = true;
        self
    }
    pub const fn describe(mut self, description: &'static str) -> Self {
        self.description = description;
        self
    }
    /// Declares, for an output, exactly the inputs and parameters its value depends on in
    /// Initialization Mode (`&[]`: none), written as the `dependencies` of its
    /// `<InitialUnknowns>` entry. Without them a tool must assume every known, which
    /// OMSimulator reads as an algebraic loop. A name that is not an input or parameter of
    /// the table is a table problem.
    pub const fn initial_dependencies(mut self, names: &'static [&'static str]) -> Self {
        self.initial_dependencies = Some(names);
        self
    }

    pub fn var_type(&self) -> VarType {
        match self.field {
            Field::Real(..) => VarType::Real,
            Field::Integer(..) if self.enumeration.is_some() => VarType::Enumeration,
            Field::Integer(..) => VarType::Integer,
            Field::Boolean(..) => VarType::Boolean,
        }
    }

    /// FMI 2.0 `initial`: parameters and inputs are `exact` (their start value is used),
    /// outputs are `calculated` (they carry no start attribute).
    pub fn has_start(&self) -> bool {
        self.causality != Causality::Output
    }

    /// Whether a set is allowed in the given phase of the instance's life.
    pub fn settable_in(&self, phase: Phase) -> bool {
        match (self.causality, phase) {
            (Causality::Output | Causality::Local | Causality::CalculatedParameter | Causality::Independent, _) => {
                false
            }
            (_, Phase::BeforeInitialization | Phase::Initialization) => true,
            (Causality::Input, Phase::Stepping) => true,
            (Causality::Parameter, Phase::Stepping) => self.variability == Variability::Tunable,
        }
    }

    /// The start value, as written in `modelDescription.xml`.
    pub fn start_text(&self) -> String {
        match self.field {
            Field::Real(_, start) => format_real(start),
            Field::Integer(_, start) => start.to_string(),
            Field::Boolean(_, start) => start.to_string(),
        }
    }

    /// What is wrong with `value` for this row, if anything (Booleans pass as 0).
    #[inline]
    pub fn value_problem(&self, value: f64) -> Option<ValueProblem> {
        if !value.is_finite() {
            Some(ValueProblem::NotFinite)
        } else if self.min.is_some_and(|min| value < min) || self.max.is_some_and(|max| value > max) {
            Some(ValueProblem::OutOfRange)
        } else if self.positive && value <= 0.0 {
            Some(ValueProblem::NotPositive)
        } else {
            None
        }
    }

    /// The declared range, as the refusal messages quote it.
    pub fn range_text(&self) -> String {
        let bound = |bound: Option<f64>| bound.map_or("-".to_string(), format_real);
        format!("allowed range is [{}, {}]", bound(self.min), bound(self.max))
    }

    /// The numeric value this variable holds in `model`; `None` for a Boolean.
    pub fn numeric_value(&self, model: &mut M) -> Option<f64> {
        match self.field {
            Field::Real(access, _) => Some(*access(model)),
            Field::Integer(access, _) => Some(f64::from(*access(model))),
            Field::Boolean(..) => None,
        }
    }

    /// Writes this variable's start value into a model.
    pub fn apply_start(&self, model: &mut M) {
        match self.field {
            Field::Real(field, start) => *field(model) = start,
            Field::Integer(field, start) => *field(model) = start,
            Field::Boolean(field, start) => *field(model) = start,
        }
    }
}

/// The phases that decide which variables may be set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    BeforeInitialization,
    Initialization,
    Stepping,
}

/// Problems that make a table unusable; checked by each model's tests.
pub fn table_problems<M>(table: &[Variable<M>]) -> Vec<String> {
    let mut problems = Vec::new();
    for (position, variable) in table.iter().enumerate() {
        if variable.name.is_empty() || variable.description.is_empty() {
            problems.push(format!(
                "variable {position} ({}) needs a name and a description",
                variable.name
            ));
        }
        if table[..position].iter().any(|earlier| earlier.name == variable.name) {
            problems.push(format!("variable name {} appears twice", variable.name));
        }
        if variable.var_type() == VarType::Real && variable.unit.is_none() {
            problems.push(format!("Real variable {} has no unit", variable.name));
        }
        if variable.var_type() != VarType::Real && variable.unit.is_some() {
            problems.push(format!(
                "variable {}: only Real variables carry a unit in FMI 2.0",
                variable.name
            ));
        }
        let start = match variable.field {
            Field::Real(_, start) => start,
            Field::Integer(_, start) => f64::from(start),
            Field::Boolean(..) => 0.0,
        };
        if variable.enumeration.is_some_and(|of| of.items.is_empty()) {
            problems.push(format!("variable {}: its Enumeration type has no items", variable.name));
        }
        if variable.var_type() != VarType::Boolean && variable.value_problem(start).is_some() {
            problems.push(format!("start value of {} lies outside its range", variable.name));
        }
        let legal = matches!(
            (variable.causality, variable.variability),
            (Causality::Parameter, Variability::Fixed | Variability::Tunable)
                | (
                    Causality::Input | Causality::Output | Causality::Local,
                    Variability::Discrete
                )
                | (
                    Causality::Input | Causality::Output | Causality::Local,
                    Variability::Continuous
                )
        );
        let unsupported = matches!(
            variable.causality,
            Causality::CalculatedParameter | Causality::Independent
        ) || variable.variability == Variability::Constant;
        if unsupported {
            problems.push(format!(
                "variable {}: {} with {} is beyond this layer (parameter, input, output, local; fixed, tunable, discrete, continuous)",
                variable.name,
                variable.causality.name(),
                variable.variability.name()
            ));
        } else if !legal || (variable.variability == Variability::Continuous && variable.var_type() != VarType::Real) {
            problems.push(format!(
                "variable {}: {:?} with {:?} is not allowed",
                variable.name, variable.causality, variable.variability
            ));
        } else {
            problems.extend(initial_dependency_problems(table, variable));
        }
    }
    problems
}

/// Every output declares its initial dependencies, each an input or a parameter of the
/// table, named once; no other row declares any.
fn initial_dependency_problems<M>(table: &[Variable<M>], variable: &Variable<M>) -> Vec<String> {
    let name = variable.name;
    let Some(names) = variable.initial_dependencies else {
        return match variable.causality {
            Causality::Output => vec![format!(
                "output {name} declares no initial dependencies (.initial_dependencies(&[]) if it depends on none)"
            )],
            _ => Vec::new(),
        };
    };
    if variable.causality != Causality::Output {
        return vec![format!("variable {name}: only outputs declare initial dependencies")];
    }
    let mut problems = Vec::new();
    for (position, known) in names.iter().enumerate() {
        match table.iter().find(|row| row.name == *known) {
            None => problems.push(format!("output {name} depends on {known}, which is not in the table")),
            Some(row) if !matches!(row.causality, Causality::Input | Causality::Parameter) => problems.push(format!(
                "output {name} depends on {known}, which is neither an input nor a parameter"
            )),
            Some(_) if names[..position].contains(known) => problems.push(format!(
                "output {name} names {known} twice among its initial dependencies"
            )),
            Some(_) => {}
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An `fmi2Boolean` is a C int: 0 is false, anything else true, as in C.
    #[test]
    fn every_nonzero_boolean_is_true() {
        assert_eq!([0, 1, 2, -1].map(is_true), [false, true, true, true]);
    }

    static MODE: EnumerationType = EnumerationType {
        name: "Mode",
        items: &[("off", "motor off"), ("on", "motor on")],
    };
    static EMPTY: EnumerationType = EnumerationType {
        name: "Empty",
        items: &[],
    };

    struct Model {
        mode: i32,
    }

    #[test]
    fn an_enumeration_is_an_integer_field_with_named_values_from_1() {
        assert_eq!((MODE.value_of("on"), MODE.value_of("auto")), (Some(2), None));
        assert_eq!(
            (MODE.name_of(1), MODE.name_of(0), MODE.name_of(3)),
            (Some("off"), None, None)
        );
        let row = Variable::<Model>::enumeration_parameter("mode", |m| &mut m.mode, &MODE, 2).describe("the mode");
        assert_eq!(
            (row.var_type(), row.var_type().wire()),
            (VarType::Enumeration, VarType::Integer)
        );
        assert_eq!((row.min, row.max), (Some(1.0), Some(2.0)));
        assert_eq!(row.value_problem(3.0), Some(ValueProblem::OutOfRange));
        assert!(table_problems(&[row]).is_empty());
        let empty = Variable::<Model>::enumeration_parameter("mode", |m| &mut m.mode, &EMPTY, 1).describe("no values");
        let problems = table_problems(&[empty]);
        assert!(
            problems.contains(&"variable mode: its Enumeration type has no items".to_string()),
            "{problems:?}"
        );
    }
}
