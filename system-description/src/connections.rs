//! Connections: the shorthand `a -> b` expanded to every same-named output/input pair,
//! then each connection checked (an output into an input of the same wire type) and each
//! input given at most one source, whether a connection, a signal or a CSV column.

use crate::ConnectionSpec;
use crate::error::{Result, system};
use crate::names::{Names, VariableId, split_name};
use fmi2_model_description::{Causality, VarType};
use std::collections::HashMap;

/// An output of one instance copied into an input of another before each step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Connection {
    pub from: VariableId,
    pub to: VariableId,
}

/// The one source of each input, by instance and value reference (two names of one value
/// reference are one input).
#[derive(Default)]
pub struct InputSources {
    sources: HashMap<(usize, u32), String>,
}

impl InputSources {
    /// Records `source` as the source of `input`; a second source is an error.
    pub fn claim(&mut self, names: &Names, input: VariableId, source: &str) -> Result<()> {
        let key = (input.instance, names.get(input).value_reference);
        match self.sources.insert(key, source.to_string()) {
            Some(first) => Err(system(format!(
                "input '{}' has two sources: '{first}' and '{source}'",
                names.qualified(input)
            ))),
            None => Ok(()),
        }
    }

    /// Whether the input with value reference `vr` of `instance` has a source.
    pub fn holds(&self, instance: usize, vr: u32) -> bool {
        self.sources.contains_key(&(instance, vr))
    }
}

/// Whether a value of `source` may be copied into `destination`.
fn wire_compatible(source: VarType, destination: VarType) -> bool {
    source.wire() == destination.wire()
}

/// Every connection of the description, expanded and checked, in the order written.
pub fn connect(specs: &[ConnectionSpec], names: &Names, sources: &mut InputSources) -> Result<Vec<Connection>> {
    let mut connections = Vec::new();
    for spec in specs {
        connections.extend(expand(spec, names)?);
    }
    for connection in &connections {
        check(*connection, names, sources)?;
    }
    Ok(connections)
}

/// One written connection as the variable pairs it stands for.
fn expand(spec: &ConnectionSpec, names: &Names) -> Result<Vec<Connection>> {
    let (from, to) = spec.ends()?;
    let context = format!("connection {from} -> {to}");
    match (split_name(&from), split_name(&to)) {
        (None, None) => {
            let (source, destination) = (names.instance(&from, &context)?, names.instance(&to, &context)?);
            let same_named: Vec<Connection> = names
                .outputs_of(source)
                .filter_map(|output| {
                    let input = names.find(destination, &names.get(output).name)?;
                    (names.get(input).causality == Causality::Input).then_some(Connection {
                        from: output,
                        to: input,
                    })
                })
                .collect();
            if same_named.is_empty() {
                return Err(system(format!(
                    "{context}: no output of '{from}' has the name of an input of '{to}'"
                )));
            }
            Ok(same_named)
        }
        (Some(_), Some(_)) => Ok(vec![Connection {
            from: names.variable(&from, &context)?,
            to: names.variable(&to, &context)?,
        }]),
        _ => Err(system(format!(
            "{context}: connect instance.variable to instance.variable, or instance to instance"
        ))),
    }
}

fn check(connection: Connection, names: &Names, sources: &mut InputSources) -> Result<()> {
    let (output, input) = (names.get(connection.from), names.get(connection.to));
    let (from, to) = (names.qualified(connection.from), names.qualified(connection.to));
    let context = format!("connection {from} -> {to}");
    if output.causality != Causality::Output {
        return Err(system(format!(
            "{context}: '{from}' is not an output (causality {})",
            output.causality
        )));
    }
    if input.causality != Causality::Input {
        return Err(system(format!(
            "{context}: '{to}' is not an input (causality {})",
            input.causality
        )));
    }
    if output.var_type == VarType::String || input.var_type == VarType::String {
        return Err(system(format!(
            "{context}: String connections are not supported (cosim moves numbers only)"
        )));
    }
    if !wire_compatible(output.var_type, input.var_type) {
        return Err(system(format!(
            "{context}: type mismatch: '{from}' is {}, '{to}' is {}",
            output.var_type.name(),
            input.var_type.name()
        )));
    }
    sources.claim(names, connection.to, &from)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_models::{gain, model, names};

    fn connections(written: &[&str]) -> Result<Vec<String>> {
        let model = gain();
        let names = names(&["a", "b"], &model)?;
        let specs: Vec<ConnectionSpec> = written.iter().map(|w| ConnectionSpec::Text(w.to_string())).collect();
        let connections = connect(&specs, &names, &mut InputSources::default())?;
        Ok(connections
            .iter()
            .map(|c| format!("{} -> {}", names.qualified(c.from), names.qualified(c.to)))
            .collect())
    }

    fn error(written: &[&str]) -> String {
        connections(written).expect_err("refused").to_string()
    }

    #[test]
    fn the_shorthand_connects_every_same_named_output_to_an_input() {
        let tank = model(&[
            ("x", "output", "Real"),
            ("n", "output", "Integer"),
            ("u", "input", "Real"),
        ]);
        let valve = model(&[
            ("n", "input", "Integer"),
            ("x", "input", "Real"),
            ("u", "output", "Real"),
        ]);
        let names = Names::new(vec![
            crate::names::NamedInstance {
                name: "tank",
                fmu: "tank.fmu",
                model: &tank,
            },
            crate::names::NamedInstance {
                name: "valve",
                fmu: "valve.fmu",
                model: &valve,
            },
        ])
        .unwrap();
        let specs = [
            ConnectionSpec::Text("tank -> valve".into()),
            ConnectionSpec::Text("valve -> tank".into()),
        ];
        let mut sources = InputSources::default();
        let wired: Vec<String> = connect(&specs, &names, &mut sources)
            .unwrap()
            .iter()
            .map(|c| format!("{} -> {}", names.qualified(c.from), names.qualified(c.to)))
            .collect();
        assert_eq!(wired, ["tank.x -> valve.x", "tank.n -> valve.n", "valve.u -> tank.u"]);
        // The connected inputs have a source (instance, value reference): tank.u, valve.n
        // and valve.x; no output does.
        let every = (0..2).flat_map(|instance| (0..3).map(move |vr| (instance, vr)));
        let held: Vec<(usize, u32)> = every.filter(|&(instance, vr)| sources.holds(instance, vr)).collect();
        assert_eq!(held, [(0, 2), (1, 0), (1, 1)]);
    }

    #[test]
    fn explicit_connections_keep_their_order() {
        assert_eq!(
            connections(&["a.y -> b.u", "b.no -> a.ni"]).unwrap(),
            ["a.y -> b.u", "b.no -> a.ni"]
        );
    }

    #[test]
    fn causality_type_and_sources_are_checked() {
        // One row per refusal, word for word.
        #[rustfmt::skip]
        let refused: [(&[&str], &str); 8] = [
            (&["a.u -> b.u"], "connection a.u -> b.u: 'a.u' is not an output (causality input)"),
            (&["a.y -> b.k"], "connection a.y -> b.k: 'b.k' is not an input (causality parameter)"),
            (&["a.no -> b.u"], "connection a.no -> b.u: type mismatch: 'a.no' is Integer, 'b.u' is Real"),
            (&["a.label -> b.u"], "connection a.label -> b.u: String connections are not supported (cosim moves numbers only)"),
            (&["a.y -> b.u", "b.y -> b.u"], "input 'b.u' has two sources: 'a.y' and 'b.y'"),
            (&["a -> b.u"], "connection a -> b.u: connect instance.variable to instance.variable, or instance to instance"),
            (&["a -> b"], "connection a -> b: no output of 'a' has the name of an input of 'b'"),
            (&["a.y b.u"], "connection \"a.y b.u\": expected \"source -> destination\""),
        ];
        for (connections, message) in refused {
            assert_eq!(error(connections), message, "{connections:?}");
        }
    }
}
