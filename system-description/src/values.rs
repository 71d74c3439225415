//! A value given in a description, on the command line, in a parameter, study or CSV
//! file, as the number the variable's FMI type takes: one rule for every source.

use crate::Value;
use crate::error::{Result, system};
use fmi2_model_description::{ModelDescription, ScalarVariable, VarType};

/// `value` as the number `variable` takes; an Enumeration item may be given by its name
/// (the items of the variable's type in `model`), and a number for an Enumeration must be
/// one of its items when the type lists them. `context` heads the message of a refusal.
pub fn number_for(model: &ModelDescription, variable: &ScalarVariable, value: &Value, context: &str) -> Result<f64> {
    let bad = |why: &str| system(format!("{context}: {why}"));
    match (variable.var_type, value) {
        (VarType::Real, Value::Number(x)) => Ok(*x),
        (VarType::Enumeration, Value::Number(x)) if x.fract() == 0.0 => {
            item_of(model, variable, *x).map_err(|why| bad(&why))
        }
        (VarType::Integer, Value::Number(x))
            if x.fract() == 0.0 && (f64::from(i32::MIN)..=f64::from(i32::MAX)).contains(x) =>
        {
            Ok(*x)
        }
        (VarType::Integer, Value::Number(x)) if x.fract() == 0.0 => Err(bad(&format!(
            "{} is outside the range of an Integer variable ({} to {})",
            crate::error::number(*x),
            i32::MIN,
            i32::MAX
        ))),
        (VarType::Enumeration, Value::Text(name)) => item_value(model, variable, name).map_err(|why| bad(&why)),
        (VarType::Integer | VarType::Enumeration, _) => Err(bad("an Integer variable needs a whole number")),
        (VarType::Boolean, Value::Bool(b)) => Ok(f64::from(u8::from(*b))),
        (VarType::Boolean, Value::Number(x)) if *x == 0.0 || *x == 1.0 => Ok(*x),
        (VarType::Boolean, _) => Err(bad("a Boolean variable needs true or false")),
        (VarType::Real, Value::Bool(_)) => Err(bad("a Real variable needs a number, not true/false")),
        (VarType::Real, Value::Text(text)) => Err(bad(&format!("a Real variable needs a number, not '{text}'"))),
        (VarType::String, _) => Err(bad("String variables are not supported")),
    }
}

/// A number as a CSV field or a model description's start value writes it: `true` and
/// `false` (any case) are 1 and 0. (A value typed on the command line or in a file keeps
/// its kind instead: `cosim::settings::parse_value`.)
pub fn number_text(text: &str) -> Option<f64> {
    match text.to_ascii_lowercase().as_str() {
        "true" => Some(1.0),
        "false" => Some(0.0),
        t => t.parse().ok(),
    }
}

/// The items of an Enumeration variable's type as a message lists them.
fn items_text(kind: &fmi2_model_description::SimpleType) -> String {
    let items: Vec<String> = kind.items.iter().map(|i| format!("{} ({})", i.name, i.value)).collect();
    items.join(", ")
}

/// The value of the item `name` of an Enumeration variable's type, or why there is none.
fn item_value(model: &ModelDescription, variable: &ScalarVariable, name: &str) -> std::result::Result<f64, String> {
    let Some(kind) = model.declared_type_of(variable) else {
        return Err(format!(
            "'{name}' is not a number, and the variable's type names no items"
        ));
    };
    match kind.items.iter().find(|item| item.name == name) {
        Some(item) => Ok(f64::from(item.value)),
        None => Err(format!(
            "'{name}' is not an item of {} (items: {})",
            kind.name,
            items_text(kind)
        )),
    }
}

/// The name of the Enumeration item whose value is `value`, when `variable` is of a type
/// that lists it: how a value is shown wherever the tool prints one.
pub fn item_name<'a>(model: &'a ModelDescription, variable: &ScalarVariable, value: f64) -> Option<&'a str> {
    let kind = model.declared_type_of(variable)?;
    kind.items
        .iter()
        .find(|item| f64::from(item.value) == value)
        .map(|item| item.name.as_str())
}

/// A whole number for an Enumeration: one of its type's item values (any Integer when the
/// type lists none).
fn item_of(model: &ModelDescription, variable: &ScalarVariable, value: f64) -> std::result::Result<f64, String> {
    match model.declared_type_of(variable) {
        Some(kind) if !kind.items.is_empty() && item_name(model, variable, value).is_none() => Err(format!(
            "{} is not an item of {} (items: {})",
            crate::error::number(value),
            kind.name,
            items_text(kind)
        )),
        _ if (f64::from(i32::MIN)..=f64::from(i32::MAX)).contains(&value) => Ok(value),
        _ => Err(format!(
            "{} is outside the range of an Integer variable",
            crate::error::number(value)
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_models::gain;

    fn number(name: &str, value: Value) -> Result<f64> {
        let model = gain();
        number_for(&model, model.variable(name).unwrap(), &value, "start value")
    }

    #[test]
    fn values_must_fit_the_variable_type() {
        let fitting = [
            ("u", Value::Number(0.25), 0.25),
            ("ni", Value::Number(-3.0), -3.0),
            ("bi", Value::Bool(true), 1.0),
            ("bi", Value::Number(0.0), 0.0),
        ];
        for (name, value, number_set) in fitting {
            assert_eq!(number(name, value).unwrap(), number_set, "{name}");
        }
        let range = "outside the range of an Integer variable (-2147483648 to 2147483647)";
        let refused = [
            (
                "ni",
                Value::Number(1.5),
                "an Integer variable needs a whole number".into(),
            ),
            ("ni", Value::Number(3e9), format!("3000000000 is {range}")),
            ("ni", Value::Number(1e300), format!("1e300 is {range}")),
            (
                "bi",
                Value::Number(2.0),
                "a Boolean variable needs true or false".into(),
            ),
            (
                "u",
                Value::Bool(true),
                "a Real variable needs a number, not true/false".into(),
            ),
            ("label", Value::Number(1.0), "String variables are not supported".into()),
        ];
        for (name, value, message) in refused {
            assert_eq!(
                number(name, value).unwrap_err().to_string(),
                format!("start value: {message}")
            );
        }
    }

    #[test]
    fn an_enumeration_takes_its_items_by_name_or_value_and_nothing_else() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0"><TypeDefinitions>
            <SimpleType name="Choice"><Enumeration><Item name="one" value="1"/><Item name="two" value="2"/></Enumeration></SimpleType>
            </TypeDefinitions><ModelVariables>
            <ScalarVariable name="e" valueReference="0" causality="input"><Enumeration declaredType="Choice" start="1"/></ScalarVariable>
            </ModelVariables></fmiModelDescription>"#;
        let model = ModelDescription::parse("m.xml", xml).unwrap();
        let number =
            |value: Value| number_for(&model, model.variable("e").unwrap(), &value, "e").map_err(|e| e.to_string());
        assert_eq!(number(Value::Text("two".into())), Ok(2.0));
        assert_eq!(number(Value::Number(1.0)), Ok(1.0));
        let items = "is not an item of Choice (items: one (1), two (2))";
        assert_eq!(number(Value::Number(0.0)), Err(format!("e: 0 {items}")));
        assert_eq!(number(Value::Text("three".into())), Err(format!("e: 'three' {items}")));
        assert_eq!(
            number(Value::Number(1.5)),
            Err("e: an Integer variable needs a whole number".into())
        );
        // A type that lists no items takes any whole number an Integer can hold.
        let open = xml.replace(r#"<Item name="one" value="1"/><Item name="two" value="2"/>"#, "");
        let model = ModelDescription::parse("m.xml", &open).unwrap();
        let number =
            |value: Value| number_for(&model, model.variable("e").unwrap(), &value, "e").map_err(|e| e.to_string());
        assert_eq!(number(Value::Number(-7.0)), Ok(-7.0));
        assert_eq!(
            number(Value::Number(3e9)),
            Err("e: 3000000000 is outside the range of an Integer variable".into())
        );
    }
}
