//! Memory layout: every value the master reads (outputs, recorded variables) and every
//! value it sets (connected and driven inputs) gets a [`Port`], a position in a flat array
//! of its FMI type. Per instance and type the value references are sorted and contiguous,
//! so the stepping loop makes one get or set call per instance and type, and a connection
//! is a copy between two array positions.

use crate::error::Result;
use crate::instance::FmuInstance;
use crate::signals::Source;
use fmi2_model_description::VarType;
use std::collections::{BTreeSet, HashMap};
use std::ops::Range;
use system_description::connections::Connection;
use system_description::inputs::ExternalInput;
use system_description::names::{Names, VariableId};

/// Where a value lives: the array of its FMI type (Enumeration travels as Integer) and
/// the position in it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Port {
    Real(usize),
    Integer(usize),
    Boolean(usize),
}

impl Port {
    /// Writes a value of this port's type as CSV text: reals so that they read back bit
    /// for bit, Integer and Boolean values as whole numbers.
    pub fn write_number(self, value: f64, out: &mut impl std::io::Write) -> std::io::Result<()> {
        match self {
            Port::Real(_) => crate::csv::write_real(out, value),
            Port::Integer(_) | Port::Boolean(_) => crate::csv::write_integer(out, value as i32),
        }
    }

    /// The port family of a variable type; String variables have none.
    fn new(var_type: VarType, index: usize) -> Port {
        match var_type.wire() {
            VarType::Real => Port::Real(index),
            VarType::Integer => Port::Integer(index),
            VarType::Boolean => Port::Boolean(index),
            VarType::String | VarType::Enumeration => unreachable!("earlier stages leave String variables out"),
        }
    }
}

/// Values of one FMI type, flat over all instances, with each instance's range.
#[derive(Clone, Debug)]
struct Values<T> {
    vrs: Vec<u32>,
    values: Vec<T>,
    ranges: Vec<Range<usize>>,
}

impl<T: Copy + Default> Values<T> {
    /// The ports of `wire` type of each instance, by value reference; `positions` learns
    /// where each landed.
    fn lay_out(
        wire: VarType,
        per_instance: &[BTreeSet<(VarType, u32)>],
        positions: &mut HashMap<(usize, VarType, u32), usize>,
    ) -> Values<T> {
        let mut vrs = Vec::new();
        let mut ranges = Vec::with_capacity(per_instance.len());
        for (instance, ports) in per_instance.iter().enumerate() {
            let begin = vrs.len();
            for &(_, vr) in ports.iter().filter(|(kind, _)| *kind == wire) {
                positions.insert((instance, wire, vr), vrs.len());
                vrs.push(vr);
            }
            ranges.push(begin..vrs.len());
        }
        Values {
            values: vec![T::default(); vrs.len()],
            vrs,
            ranges,
        }
    }

    fn of(&self, instance: usize) -> (&[u32], &[T]) {
        let range = self.ranges[instance].clone();
        (&self.vrs[range.clone()], &self.values[range])
    }

    fn of_mut(&mut self, instance: usize) -> (&[u32], &mut [T]) {
        let range = self.ranges[instance].clone();
        (&self.vrs[range.clone()], &mut self.values[range])
    }

    fn calls(&self) -> usize {
        self.ranges.iter().filter(|range| !range.is_empty()).count()
    }

    /// The instance whose range holds `position`.
    fn owner(&self, position: usize) -> usize {
        self.ranges
            .iter()
            .position(|range| range.contains(&position))
            .expect("every port belongs to an instance")
    }
}

/// The ports of one direction: everything the master reads, or everything it sets.
#[derive(Clone, Debug)]
pub struct PortSet {
    real: Values<f64>,
    integer: Values<i32>,
    boolean: Values<i32>,
    /// Per instance, whether its Integer ports hold an Enumeration: known here once, so
    /// that the stepping loop's FMI 3.0 calls need not ask (see `FmuInstance::set_integer`).
    integer_holds_enumeration: Vec<bool>,
    positions: HashMap<(usize, VarType, u32), usize>,
}

impl PortSet {
    /// Ports for these variables (duplicates share one), sorted per instance and type.
    fn new(names: &Names, variables: impl IntoIterator<Item = VariableId>) -> PortSet {
        let mut per_instance = vec![BTreeSet::new(); names.count()];
        let mut integer_holds_enumeration = vec![false; names.count()];
        for id in variables {
            let variable = names.get(id);
            per_instance[id.instance].insert((variable.var_type.wire(), variable.value_reference));
            integer_holds_enumeration[id.instance] |= variable.var_type == VarType::Enumeration;
        }
        let mut positions = HashMap::new();
        PortSet {
            real: Values::lay_out(VarType::Real, &per_instance, &mut positions),
            integer: Values::lay_out(VarType::Integer, &per_instance, &mut positions),
            boolean: Values::lay_out(VarType::Boolean, &per_instance, &mut positions),
            integer_holds_enumeration,
            positions,
        }
    }

    /// The port of a variable laid out in this set.
    fn port(&self, names: &Names, id: VariableId) -> Port {
        let variable = names.get(id);
        let wire = variable.var_type.wire();
        Port::new(wire, self.positions[&(id.instance, wire, variable.value_reference)])
    }

    /// Whether the variable of instance `instance` has a port here.
    pub fn holds(&self, instance: usize, variable: &fmi2_model_description::ScalarVariable) -> bool {
        let wire = variable.var_type.wire();
        self.positions.contains_key(&(instance, wire, variable.value_reference))
    }

    /// The value at a port as a number (Integer and Boolean exactly).
    #[inline]
    pub fn value(&self, port: Port) -> f64 {
        match port {
            Port::Real(index) => self.real.values[index],
            Port::Integer(index) => f64::from(self.integer.values[index]),
            Port::Boolean(index) => f64::from(self.boolean.values[index]),
        }
    }

    /// Stores a number at a port: rounded for Integer, non-zero is true for Boolean.
    #[inline]
    pub fn set(&mut self, port: Port, value: f64) {
        match port {
            Port::Real(index) => self.real.values[index] = value,
            Port::Integer(index) => self.integer.values[index] = value.round() as i32,
            Port::Boolean(index) => self.boolean.values[index] = i32::from(value != 0.0),
        }
    }

    /// Writes the value at a port as CSV text ([`Port::write_number`]).
    pub fn write_text(&self, port: Port, out: &mut impl std::io::Write) -> std::io::Result<()> {
        port.write_number(self.value(port), out)
    }

    // get_from and set_into mirror each other (get into `&mut`, set from `&`): one generic
    // over both directions would hide which way the values move.

    /// Reads every port of `instance` from it: one get call per FMI type.
    #[inline]
    pub fn get_from(&mut self, instance: &mut FmuInstance, position: usize, time: f64) -> Result<()> {
        let (vrs, values) = self.real.of_mut(position);
        instance.get_real(vrs, values, time)?;
        let (vrs, values) = self.integer.of_mut(position);
        instance.get_integer_laid_out(vrs, values, time, self.integer_holds_enumeration[position])?;
        let (vrs, values) = self.boolean.of_mut(position);
        instance.get_boolean(vrs, values, time)
    }

    /// Sets every port of `instance` into it: one set call per FMI type.
    #[inline]
    pub fn set_into(&self, instance: &mut FmuInstance, position: usize, time: f64) -> Result<()> {
        let (vrs, values) = self.real.of(position);
        instance.set_real(vrs, values, time)?;
        let (vrs, values) = self.integer.of(position);
        instance.set_integer_laid_out(vrs, values, time, self.integer_holds_enumeration[position])?;
        let (vrs, values) = self.boolean.of(position);
        instance.set_boolean(vrs, values, time)
    }

    /// Whether every value equals `other`'s, bit for bit (a NaN equals itself): whether
    /// an initialization pass changed nothing.
    pub fn same_values(&self, other: &PortSet) -> bool {
        let reals = self.real.values.iter().zip(&other.real.values);
        reals.into_iter().all(|(a, b)| a.to_bits() == b.to_bits())
            && self.integer.values == other.integer.values
            && self.boolean.values == other.boolean.values
    }

    /// Get or set calls that move values for all instances at once.
    pub fn calls(&self) -> usize {
        self.real.calls() + self.integer.calls() + self.boolean.calls()
    }
}

/// The connections into one instance, per type: (output position, input position).
#[derive(Debug, Default)]
pub struct Links {
    real: Vec<(usize, usize)>,
    integer: Vec<(usize, usize)>,
    boolean: Vec<(usize, usize)>,
}

fn copy<T: Copy>(pairs: &[(usize, usize)], from: &[T], to: &mut [T]) {
    for &(output, input) in pairs {
        to[input] = from[output];
    }
}

/// [`copy`] of the links whose source instance has `stepped`; the others keep their value.
fn copy_stepped<T: Copy + Default>(pairs: &[(usize, usize)], from: &Values<T>, to: &mut [T], stepped: &[bool]) {
    for &(output, input) in pairs {
        if stepped[from.owner(output)] {
            to[input] = from.values[output];
        }
    }
}

impl Links {
    fn push(&mut self, from: Port, to: Port) {
        match (from, to) {
            (Port::Real(output), Port::Real(input)) => self.real.push((output, input)),
            (Port::Integer(output), Port::Integer(input)) => self.integer.push((output, input)),
            (Port::Boolean(output), Port::Boolean(input)) => self.boolean.push((output, input)),
            _ => unreachable!("the connection stage refuses links between types"),
        }
    }

    /// Copies each connected output into its input.
    #[inline]
    pub fn copy(&self, outputs: &PortSet, inputs: &mut PortSet) {
        copy(&self.real, &outputs.real.values, &mut inputs.real.values);
        copy(&self.integer, &outputs.integer.values, &mut inputs.integer.values);
        copy(&self.boolean, &outputs.boolean.values, &mut inputs.boolean.values);
    }

    /// Copies the connected outputs of the instances that have `stepped` (indexed by
    /// instance); an input fed by any other keeps its value. For the first steps without
    /// an initial exchange only: it looks up each link's source.
    pub fn copy_stepped(&self, outputs: &PortSet, inputs: &mut PortSet, stepped: &[bool]) {
        copy_stepped(&self.real, &outputs.real, &mut inputs.real.values, stepped);
        copy_stepped(&self.integer, &outputs.integer, &mut inputs.integer.values, stepped);
        copy_stepped(&self.boolean, &outputs.boolean, &mut inputs.boolean.values, stepped);
    }
}

/// An outside source and the input port it drives.
pub struct External {
    pub port: Port,
    pub source: Source,
}

/// One recorded variable.
#[derive(Clone, Debug)]
pub struct Column {
    /// `instance.variable`.
    pub name: String,
    pub unit: Option<String>,
    pub port: Port,
}

/// Everything the stepping loop touches, laid out once.
pub struct Layout {
    pub outputs: PortSet,
    pub inputs: PortSet,
    /// Connections into each instance.
    pub links_into: Vec<Links>,
    /// Outside sources into each instance's inputs.
    pub externals_into: Vec<Vec<External>>,
    pub columns: Vec<Column>,
}

impl Layout {
    pub fn new(
        names: &Names,
        connections: &[Connection],
        externals: Vec<ExternalInput>,
        recorded: &[VariableId],
    ) -> Layout {
        let read = connections.iter().map(|c| c.from).chain(recorded.iter().copied());
        let outputs = PortSet::new(names, read);
        let set = connections.iter().map(|c| c.to).chain(externals.iter().map(|e| e.to));
        let inputs = PortSet::new(names, set);
        let mut links_into: Vec<Links> = (0..names.count()).map(|_| Links::default()).collect();
        for connection in connections {
            let (from, to) = (outputs.port(names, connection.from), inputs.port(names, connection.to));
            links_into[connection.to.instance].push(from, to);
        }
        let mut externals_into: Vec<Vec<External>> = (0..names.count()).map(|_| Vec::new()).collect();
        for external in externals {
            let port = inputs.port(names, external.to);
            externals_into[external.to.instance].push(External {
                port,
                source: external.source,
            });
        }
        let mut seen = std::collections::HashSet::new();
        let columns = recorded
            .iter()
            .map(|&id| (id, outputs.port(names, id)))
            .filter(|&(id, port)| seen.insert((id.instance, port)))
            .map(|(id, port)| Column {
                name: names.qualified(id),
                unit: names.unit(id).map(str::to_string),
                port,
            })
            .collect();
        Layout {
            outputs,
            inputs,
            links_into,
            externals_into,
            columns,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use system_description::connections::{InputSources, connect};
    use system_description::test_models::{gain, names};
    use system_description::{ConnectionSpec, Shape};

    fn layout(connections: &[&str], recorded: &[&str], driven: &[&str]) -> Layout {
        let model = gain();
        let names = names(&["a", "b"], &model).unwrap();
        let specs: Vec<ConnectionSpec> = connections
            .iter()
            .map(|c| ConnectionSpec::Text(c.to_string()))
            .collect();
        let connections = connect(&specs, &names, &mut InputSources::default()).unwrap();
        let externals = driven
            .iter()
            .map(|name| ExternalInput {
                to: names.variable(name, "test").unwrap(),
                source: Source::Shape(Shape::Constant { value: 2.6 }),
                what: "signal".into(),
            })
            .collect();
        let recorded: Vec<VariableId> = recorded.iter().map(|r| names.variable(r, "test").unwrap()).collect();
        Layout::new(&names, &connections, externals, &recorded)
    }

    #[test]
    fn ports_are_sorted_per_instance_and_type() {
        let layout = layout(
            &["a.bo -> b.bi", "b.y -> a.u", "a.y -> b.u"],
            &["b.no", "a.y", "a.no"],
            &[],
        );
        // Reads: a.y (vr 2), a.no (4), a.bo (6), b.y (2), b.no (4).
        assert_eq!(layout.outputs.real.vrs, [2, 2]);
        assert_eq!(layout.outputs.real.ranges, [0..1, 1..2]);
        assert_eq!(layout.outputs.integer.vrs, [4, 4]);
        assert_eq!(layout.outputs.boolean.ranges, [0..1, 1..1]);
        assert_eq!(layout.outputs.calls(), 5);
        assert_eq!(layout.inputs.real.vrs, [0, 0]);
        assert_eq!(layout.links_into[1].real, [(0, 1)]);
        assert_eq!(layout.links_into[1].boolean, [(0, 0)]);
        assert_eq!(layout.links_into[0].real, [(1, 0)]);
        let columns: Vec<(&str, Port)> = layout.columns.iter().map(|c| (c.name.as_str(), c.port)).collect();
        assert_eq!(
            columns,
            [
                ("b.no", Port::Integer(1)),
                ("a.y", Port::Real(0)),
                ("a.no", Port::Integer(0))
            ]
        );
    }

    #[test]
    fn copy_stepped_carries_only_the_links_of_instances_that_stepped() {
        let mut layout = layout(&["a.y -> b.u", "b.y -> a.u"], &[], &[]);
        layout.outputs.set(Port::Real(0), 1.5); // a.y
        layout.outputs.set(Port::Real(1), 2.5); // b.y
        layout.inputs.set(Port::Real(0), 7.0); // a.u
        layout.inputs.set(Port::Real(1), 7.0); // b.u
        layout.links_into[0].copy_stepped(&layout.outputs, &mut layout.inputs, &[true, false]);
        layout.links_into[1].copy_stepped(&layout.outputs, &mut layout.inputs, &[true, false]);
        assert_eq!(
            layout.inputs.value(Port::Real(0)),
            7.0,
            "b has not stepped: a.u keeps its value"
        );
        assert_eq!(layout.inputs.value(Port::Real(1)), 1.5, "a has stepped: b.u = a.y");
    }

    #[test]
    fn one_port_per_value_and_a_copy_per_link() {
        let mut layout = layout(
            &["a.no -> b.ni", "a.y -> b.u"],
            &["a.y", "a.y", "b.y"],
            &["a.ni", "a.bi"],
        );
        assert_eq!(layout.columns.len(), 2, "a recorded twice is one column");
        layout.outputs.set(Port::Real(0), 1.5);
        layout.outputs.set(Port::Integer(0), 7.4);
        layout.links_into[1].copy(&layout.outputs, &mut layout.inputs);
        let port_of = |ports: &PortSet, instance, wire, vr| Port::new(wire, ports.positions[&(instance, wire, vr)]);
        let (b_u, b_ni) = (
            port_of(&layout.inputs, 1, VarType::Real, 0),
            port_of(&layout.inputs, 1, VarType::Integer, 3),
        );
        assert_eq!((layout.inputs.value(b_u), layout.inputs.value(b_ni)), (1.5, 7.0));
        let (ni, bi) = (&layout.externals_into[0][0], &layout.externals_into[0][1]);
        assert_eq!((ni.port, bi.port), (Port::Integer(0), Port::Boolean(0)));
        layout.inputs.set(ni.port, 2.6);
        layout.inputs.set(bi.port, 2.6);
        assert_eq!((layout.inputs.value(ni.port), layout.inputs.value(bi.port)), (3.0, 1.0));
        let mut text = Vec::new();
        for port in [Port::Real(0), Port::Integer(0)] {
            layout.outputs.write_text(port, &mut text).unwrap();
            text.push(b' ');
        }
        assert_eq!(String::from_utf8(text).unwrap(), "1.5 7 ");
    }
}
