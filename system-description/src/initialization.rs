//! The order in which Initialization Mode evaluates the instances (set an instance's
//! inputs, read its outputs) so that every consumer gets its producer's initial output,
//! whatever the declared order or the stepping algorithm.
//!
//! Before the pass the master reads every instance's outputs once (they are valid in
//! Initialization Mode, computed from the start values). An output whose initial value
//! depends on none of its instance's inputs (the `dependencies` of its `<InitialUnknowns>`
//! entry, or `initial="exact"`) is then final, so only the outputs that do depend on inputs
//! order the pass: their instance goes before the instances they feed. Where those
//! dependencies form a cycle (an algebraic loop at initialization) the pass is repeated
//! until the values settle.

use crate::connections::Connection;
use crate::names::{Names, VariableId};
use fmi2_model_description::{Causality, Initial, ModelDescription};

/// The evaluation order of Initialization Mode.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InitialOrder {
    /// Every instance once: the producers of input-dependent outputs before their consumers;
    /// otherwise, and to break a loop, the declared order.
    pub order: Vec<usize>,
    /// The instances of an algebraic loop (empty when there is none): the pass is repeated
    /// until their outputs settle.
    pub looped: Vec<usize>,
}

/// Whether the initial value of output `id` may depend on an input of its instance: yes
/// unless the model description says otherwise (no entry is no evidence).
pub fn depends_on_inputs(names: &Names, id: VariableId) -> bool {
    let model = names.model(id.instance);
    let variable = &model.variables[id.index];
    if variable.effective_initial() == Some(Initial::Exact) {
        return false;
    }
    let position = id.index as u32 + 1;
    let structure = &model.model_structure;
    let entry = structure
        .initial_unknowns
        .iter()
        .chain(&structure.outputs)
        .find(|unknown| unknown.index == position);
    match entry.map(|unknown| unknown.dependencies.as_deref()) {
        Some(Some(dependencies)) => dependencies.iter().any(|&d| is_input(model, d)),
        Some(None) | None => model.variables.iter().any(|v| v.causality == Causality::Input),
    }
}

fn is_input(model: &ModelDescription, position: u32) -> bool {
    let index = (position as usize).wrapping_sub(1);
    model
        .variables
        .get(index)
        .is_some_and(|v| v.causality == Causality::Input)
}

/// The order of the initialization pass over the instances connected by `connections`.
pub fn initial_order(names: &Names, connections: &[Connection]) -> InitialOrder {
    let count = names.count();
    let edges: Vec<(usize, usize)> = connections
        .iter()
        .filter(|c| c.from.instance != c.to.instance && depends_on_inputs(names, c.from))
        .map(|c| (c.from.instance, c.to.instance))
        .collect();
    let mut done = vec![false; count];
    let mut order = Vec::with_capacity(count);
    let mut looped = Vec::new();
    while order.len() < count {
        let ready = (0..count).find(|&i| !done[i] && edges.iter().all(|&(from, to)| to != i || done[from]));
        let next = ready.unwrap_or_else(|| {
            let first = (0..count).find(|&i| !done[i]).expect("one is left");
            looped.extend((0..count).filter(|&i| !done[i] && in_cycle(i, &edges, &done)));
            first
        });
        done[next] = true;
        order.push(next);
    }
    looped.sort_unstable();
    looped.dedup();
    InitialOrder { order, looped }
}

/// Whether `instance` lies on a cycle of `edges` among the instances not yet `done`.
fn in_cycle(instance: usize, edges: &[(usize, usize)], done: &[bool]) -> bool {
    let mut reached = vec![false; done.len()];
    let mut stack = vec![instance];
    while let Some(node) = stack.pop() {
        for &(from, to) in edges {
            if from == node && !done[to] && !reached[to] {
                reached[to] = true;
                stack.push(to);
            }
        }
    }
    reached[instance]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ConnectionSpec;
    use crate::connections::{InputSources, connect};
    use crate::test_models::{gain, names};

    fn order_of(instances: &[&str], model: &ModelDescription, connections: &[&str]) -> InitialOrder {
        let names = names(instances, model).unwrap();
        let specs: Vec<ConnectionSpec> = connections
            .iter()
            .map(|c| ConnectionSpec::Text(c.to_string()))
            .collect();
        let connections = connect(&specs, &names, &mut InputSources::default()).unwrap();
        initial_order(&names, &connections)
    }

    /// The order `order` with the instances `looped` on a loop.
    fn ordered(order: &[usize], looped: &[usize]) -> InitialOrder {
        InitialOrder {
            order: order.to_vec(),
            looped: looped.to_vec(),
        }
    }

    #[test]
    fn producers_go_before_their_consumers_whatever_the_declared_order() {
        // The test gain declares no ModelStructure: each output may depend on every input.
        let gain = gain();
        let chain = order_of(&["c", "b", "a"], &gain, &["a.y -> b.u", "b.y -> c.u"]);
        assert_eq!(chain, ordered(&[2, 1, 0], &[]));
    }

    #[test]
    fn a_loop_through_outputs_that_may_depend_on_inputs_is_iterated() {
        let gain = gain();
        let looped = order_of(&["a", "b", "c"], &gain, &["a.y -> b.u", "b.y -> a.u", "b.y -> c.u"]);
        assert_eq!(looped, ordered(&[0, 1, 2], &[0, 1]));
    }

    #[test]
    fn an_output_declared_independent_of_the_inputs_breaks_the_loop() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0"><ModelVariables>
            <ScalarVariable name="u" valueReference="0" causality="input"><Real start="0"/></ScalarVariable>
            <ScalarVariable name="y" valueReference="1" causality="output" initial="calculated"><Real/></ScalarVariable>
            <ScalarVariable name="z" valueReference="2" causality="output" initial="calculated"><Real/></ScalarVariable>
            </ModelVariables><ModelStructure><Outputs><Unknown index="2"/><Unknown index="3"/></Outputs>
            <InitialUnknowns><Unknown index="2" dependencies=""/><Unknown index="3" dependencies="1"/></InitialUnknowns>
            </ModelStructure></fmiModelDescription>"#;
        let model = ModelDescription::parse("m.xml", xml).unwrap();
        // b.y does not depend on b.u: a goes after b, and nothing loops.
        let broken = order_of(&["a", "b"], &model, &["a.z -> b.u", "b.y -> a.u"]);
        assert_eq!(broken, ordered(&[0, 1], &[]));
        let feedthrough = order_of(&["a", "b"], &model, &["a.y -> b.u", "b.z -> a.u"]);
        assert_eq!(feedthrough, ordered(&[1, 0], &[]));
    }

    /// An output whose declared dependencies are parameters only does not depend on an
    /// input: a loop through it is no loop.
    #[test]
    fn dependencies_on_parameters_alone_are_no_dependency_on_the_inputs() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0"><ModelVariables>
            <ScalarVariable name="u" valueReference="0" causality="input"><Real start="0"/></ScalarVariable>
            <ScalarVariable name="k" valueReference="1" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
            <ScalarVariable name="y" valueReference="2" causality="output" initial="calculated"><Real/></ScalarVariable>
            </ModelVariables><ModelStructure><Outputs><Unknown index="3"/></Outputs>
            <InitialUnknowns><Unknown index="3" dependencies="2"/></InitialUnknowns>
            </ModelStructure></fmiModelDescription>"#;
        let model = ModelDescription::parse("m.xml", xml).unwrap();
        let looped = order_of(&["a", "b"], &model, &["a.y -> b.u", "b.y -> a.u"]);
        assert_eq!(looped.looped, Vec::<usize>::new(), "y depends on the parameter k only");
        let with_input = xml.replace(r#"dependencies="2""#, r#"dependencies="2 1""#);
        let model = ModelDescription::parse("m.xml", &with_input).unwrap();
        let looped = order_of(&["a", "b"], &model, &["a.y -> b.u", "b.y -> a.u"]);
        assert_eq!(looped.looped, [0, 1], "with u among its dependencies it loops");
    }

    /// A model that says nothing about an output's dependencies may make it depend on any
    /// input it has, and on none if it has none.
    #[test]
    fn without_an_entry_an_output_depends_on_the_inputs_if_its_model_has_any() {
        let output = VariableId { instance: 0, index: 1 };
        let no_inputs = crate::test_models::model(&[("k", "parameter", "Real"), ("y", "output", "Real")]);
        assert!(!depends_on_inputs(
            &crate::test_models::names(&["a"], &no_inputs).unwrap(),
            output
        ));
        let an_input = crate::test_models::model(&[("u", "input", "Real"), ("y", "output", "Real")]);
        assert!(depends_on_inputs(
            &crate::test_models::names(&["a"], &an_input).unwrap(),
            output
        ));
    }

    /// An instance fed by one that no loop reaches, and feeding one with no way back, lies
    /// on no loop: a chain is ordered, not looped.
    #[test]
    fn a_chain_is_ordered_and_looped_nowhere() {
        let model = gain();
        let chain = order_of(&["a", "b", "c"], &model, &["c.y -> a.u", "a.y -> b.u"]);
        assert_eq!(chain, ordered(&[2, 0, 1], &[]));
    }
}
