//! Name resolution: the instance names are checked once, and `instance.variable` becomes a
//! [`VariableId`] (which instance, which of its model's variables). Later stages work on
//! ids only and turn them back into names for their messages.

use crate::error::{Result, shown, system};
use fmi2_model_description::{Causality, ModelDescription, ScalarVariable};

/// A variable of one instance: the instance's position in the system and the variable's
/// position in that instance's model description.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct VariableId {
    pub instance: usize,
    pub index: usize,
}

/// One instance as names see it: its name, its FMU (for messages) and its model description.
pub struct NamedInstance<'a> {
    pub name: &'a str,
    pub fmu: &'a str,
    pub model: &'a ModelDescription,
}

/// The instances of a system, in declared order.
pub struct Names<'a> {
    instances: Vec<NamedInstance<'a>>,
}

/// Splits `instance.variable` at the first dot (instance names have none).
pub fn split_name(text: &str) -> Option<(&str, &str)> {
    text.split_once('.')
}

impl<'a> Names<'a> {
    /// Checks that the names are usable in the C API and in `instance.variable` and unique.
    pub fn new(instances: Vec<NamedInstance<'a>>) -> Result<Names<'a>> {
        if instances.is_empty() {
            return Err(system("the system has no FMUs"));
        }
        for (position, instance) in instances.iter().enumerate() {
            let name = instance.name;
            if name.is_empty() || name.contains('.') || name.chars().any(char::is_control) {
                return Err(system(format!(
                    "instance name '{}' must be non-empty and contain no '.' or control characters",
                    name.escape_debug()
                )));
            }
            if instances[..position].iter().any(|earlier| earlier.name == name) {
                return Err(system(format!("two instances are named '{name}'")));
            }
        }
        Ok(Names { instances })
    }

    /// How many instances there are (at least one: `new` refuses none).
    pub fn count(&self) -> usize {
        self.instances.len()
    }

    pub fn instance_name(&self, instance: usize) -> &'a str {
        self.instances[instance].name
    }

    /// The instance of this name.
    pub fn instance(&self, name: &str, context: &str) -> Result<usize> {
        self.instances.iter().position(|i| i.name == name).ok_or_else(|| {
            let known: Vec<&str> = self.instances.iter().map(|i| i.name).collect();
            system(format!(
                "{context}: no instance named '{}' (instances: {})",
                shown(name),
                known.join(", ")
            ))
        })
    }

    /// The variable `instance.variable`; `context` starts the error message.
    pub fn variable(&self, qualified: &str, context: &str) -> Result<VariableId> {
        let (instance_name, variable) = split_name(qualified).ok_or_else(|| {
            system(format!(
                "{context}: \"{}\" is not of the form instance.variable",
                shown(qualified)
            ))
        })?;
        let instance = self.instance(instance_name, context)?;
        self.find(instance, variable).ok_or_else(|| {
            system(format!(
                "{context}: instance '{instance_name}' ({}) {}",
                self.instances[instance].fmu,
                self.instances[instance].model.missing_variable(&shown(variable))
            ))
        })
    }

    /// A variable of an instance by its plain name.
    pub fn find(&self, instance: usize, variable: &str) -> Option<VariableId> {
        let index = self.instances[instance]
            .model
            .variables
            .iter()
            .position(|v| v.name == variable)?;
        Some(VariableId { instance, index })
    }

    /// The model description of an instance.
    pub fn model(&self, instance: usize) -> &'a ModelDescription {
        self.instances[instance].model
    }

    pub fn get(&self, id: VariableId) -> &'a ScalarVariable {
        &self.instances[id.instance].model.variables[id.index]
    }

    /// A variable's unit, from the variable or its declared type.
    pub fn unit(&self, id: VariableId) -> Option<&'a str> {
        self.instances[id.instance].model.unit_of(self.get(id))
    }

    /// `instance.variable`.
    pub fn qualified(&self, id: VariableId) -> String {
        format!("{}.{}", self.instance_name(id.instance), self.get(id).name)
    }

    /// Every output of an instance, in model-description order.
    pub fn outputs_of(&self, instance: usize) -> impl Iterator<Item = VariableId> + '_ {
        let variables = &self.instances[instance].model.variables;
        (0..variables.len())
            .filter(move |&index| variables[index].causality == Causality::Output)
            .map(move |index| VariableId { instance, index })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_models::{gain, names};

    #[test]
    fn qualified_names_resolve_to_instance_and_variable() {
        let model = gain();
        let names = names(&["a", "b"], &model).unwrap();
        let id = names.variable("b.no", "here").unwrap();
        assert_eq!(id, VariableId { instance: 1, index: 4 });
        assert_eq!(names.qualified(id), "b.no");
        let outputs: Vec<String> = names.outputs_of(0).map(|id| names.qualified(id)).collect();
        assert_eq!(outputs, ["a.y", "a.no", "a.bo", "a.label"]);
    }

    /// A unit is the variable's own, or else its declared type's (FMI 2.0 §2.2.7).
    #[test]
    fn a_unit_comes_from_the_variable_or_its_declared_type() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0"><TypeDefinitions>
            <SimpleType name="Angle"><Real unit="rad"/></SimpleType></TypeDefinitions><ModelVariables>
            <ScalarVariable name="v" valueReference="0" causality="output"><Real unit="m/s"/></ScalarVariable>
            <ScalarVariable name="theta" valueReference="1" causality="output"><Real declaredType="Angle"/></ScalarVariable>
            <ScalarVariable name="n" valueReference="2" causality="output"><Integer/></ScalarVariable>
            </ModelVariables></fmiModelDescription>"#;
        let model = fmi2_model_description::ModelDescription::parse("m.xml", xml).unwrap();
        let names = names(&["a"], &model).unwrap();
        let units: Vec<Option<&str>> = (0..3)
            .map(|index| names.unit(VariableId { instance: 0, index }))
            .collect();
        assert_eq!(units, [Some("m/s"), Some("rad"), None]);
    }

    #[test]
    fn unknown_names_are_named_with_what_exists() {
        let model = gain();
        let names = names(&["a", "b"], &model).unwrap();
        let error = |qualified: &str| names.variable(qualified, "record").unwrap_err().to_string();
        assert_eq!(error("c.y"), "record: no instance named 'c' (instances: a, b)");
        assert_eq!(error("a.z"), "record: instance 'a' (gain.fmu) has no variable 'z'");
        assert_eq!(error("a"), "record: \"a\" is not of the form instance.variable");
        // A newline in a name would start a forged line on stderr.
        assert_eq!(
            error("c\ncosim: error: forged.y"),
            "record: no instance named 'c\\ncosim: error: forged' (instances: a, b)"
        );
        assert_eq!(
            error("a.z\u{1b}[2J"),
            "record: instance 'a' (gain.fmu) has no variable 'z\\u{1b}[2J'"
        );
        assert_eq!(error("a\r"), "record: \"a\\r\" is not of the form instance.variable");
    }

    #[test]
    fn a_variable_the_master_cannot_exchange_is_named_with_the_reason() {
        let mut model = gain();
        model.unsupported.push(fmi2_model_description::UnsupportedVariable {
            name: "f".into(),
            kind: "a Float32 variable".into(),
        });
        let names = names(&["a"], &model).unwrap();
        assert_eq!(
            names.variable("a.f", "connection").unwrap_err().to_string(),
            "connection: instance 'a' (gain.fmu) has variable 'f', a Float32 variable, which cosim does not support (it exchanges scalar Float64, Int32, Boolean and Enumeration variables)"
        );
    }

    #[test]
    fn instance_names_must_be_unique_and_fit_the_c_api() {
        let model = gain();
        let error = |instances: &[&str]| names(instances, &model).err().expect("refused").to_string();
        assert_eq!(error(&["a", "a"]), "two instances are named 'a'");
        assert_eq!(
            error(&["a.b"]),
            "instance name 'a.b' must be non-empty and contain no '.' or control characters"
        );
        assert!(error(&["a\u{0}"]).starts_with("instance name 'a\\0'"));
        assert_eq!(error(&[]), "the system has no FMUs");
    }
}
