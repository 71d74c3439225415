//! A system built from a description: instances, resolved connections and inputs.
//!
//! Every name is looked up here, once. What the stepping loop uses are flat value arrays
//! per type with the value references beside them (one get and one set call per instance
//! and type), and links as pairs of array positions; see `algorithm.rs`.

use crate::description::{Algorithm, Base, SystemDescription, Value};
use crate::error::{Error, Result, system};
use crate::fmu::Fmu;
use crate::instance::FmuInstance;
use crate::signals::Source;
use fmi2_model_description::{Causality, Initial, ScalarVariable, VarType};
use std::collections::{BTreeMap, HashMap};
use std::io::Read;
use std::ops::Range;
use std::sync::Arc;

/// The FMUs of a description, loaded once; `Send + Sync`, so one set serves many workers.
#[derive(Clone, Default)]
pub struct FmuSet {
    pub fmus: HashMap<String, Arc<Fmu>>,
}

impl FmuSet {
    pub fn load(description: &SystemDescription) -> Result<FmuSet> {
        let mut set = FmuSet::default();
        for spec in &description.fmus {
            if set.fmus.contains_key(&spec.path) {
                continue;
            }
            let fmu = match &description.base {
                Base::Archive { name, bytes } => {
                    let entry_name = format!("{name}!{}", spec.path);
                    let mut archive = zip::ZipArchive::new(std::io::Cursor::new(bytes.as_slice())).map_err(|e| {
                        Error::CorruptFmu {
                            name: name.clone(),
                            reason: e.to_string(),
                        }
                    })?;
                    let mut entry = archive.by_name(&spec.path).map_err(|_| Error::File {
                        file: name.clone(),
                        message: format!("no {} inside", spec.path),
                    })?;
                    let mut data = Vec::new();
                    entry.read_to_end(&mut data)?;
                    Fmu::from_bytes(&entry_name, data)?
                }
                _ => Fmu::open(&description.resolve(&spec.path))?,
            };
            set.fmus.insert(spec.path.clone(), Arc::new(fmu));
        }
        Ok(set)
    }
}

/// Values of one wire type, flat over all instances, with each instance's range.
#[derive(Default)]
pub struct Batch<T> {
    pub vrs: Vec<u32>,
    pub values: Vec<T>,
    pub ranges: Vec<Range<usize>>,
}

impl<T: Copy + Default> Batch<T> {
    fn new(instances: usize) -> Self {
        Batch {
            vrs: Vec::new(),
            values: Vec::new(),
            ranges: vec![0..0; instances],
        }
    }
}

/// A variable's place in the flat arrays: its wire type and position.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Slot {
    pub wire: VarType,
    pub index: usize,
}

/// One recorded variable.
#[derive(Clone, Debug)]
pub struct Column {
    /// `instance.variable`.
    pub name: String,
    pub unit: Option<String>,
    pub slot: Slot,
}

/// Copies a get-array position to a set-array position of the same wire type.
#[derive(Clone, Copy, Debug)]
pub struct Link {
    pub wire: VarType,
    pub from: usize,
    pub to: usize,
}

pub struct External {
    pub slot: Slot,
    pub source: Source,
}

#[derive(Clone, Copy, Debug, Default)]
pub struct Options {
    /// `--log-fmi-calls`: print every FMI call with arguments and status.
    pub log_calls: bool,
    /// loggingOn for every instance (also per instance with `"logging": true`).
    pub fmu_logging: bool,
}

pub struct System {
    pub instances: Vec<FmuInstance>,
    pub algorithm: Algorithm,
    /// Stepping order: declared order for Jacobi, the Gauss-Seidel order otherwise.
    pub order: Vec<usize>,
    /// Each instance's step as a multiple of the base step.
    pub multiples: Vec<u64>,
    pub start_time: f64,
    pub step_size: f64,
    pub stop_time: f64,
    /// Number of base steps from start to stop.
    pub steps: u64,
    /// Record every `decimation` base steps.
    pub decimation: u64,
    /// Base steps done so far: the time is `start_time + tick as f64 * step_size`.
    pub tick: u64,
    pub get_real: Batch<f64>,
    pub get_int: Batch<i32>,
    pub get_bool: Batch<i32>,
    pub set_real: Batch<f64>,
    pub set_int: Batch<i32>,
    pub set_bool: Batch<i32>,
    /// Links into each instance's inputs.
    pub links_into: Vec<Vec<Link>>,
    /// Outside sources into each instance's inputs.
    pub externals_into: Vec<Vec<External>>,
    pub columns: Vec<Column>,
    pub(crate) initialized: bool,
}

fn split_name(text: &str) -> Option<(&str, &str)> {
    text.split_once('.')
}

/// Whether a value of `source` may be copied into `destination`.
fn wire_compatible(source: VarType, destination: VarType) -> bool {
    source != VarType::String && source.wire() == destination.wire()
}

struct Builder<'a> {
    names: Vec<String>,
    fmus: Vec<Arc<Fmu>>,
    get: HashMap<(usize, u32, VarType), usize>,
    set: HashMap<(usize, u32, VarType), usize>,
    get_lists: Vec<BTreeMap<(VarType, u32), ()>>,
    set_lists: Vec<BTreeMap<(VarType, u32), ()>>,
    _description: &'a SystemDescription,
}

impl Builder<'_> {
    fn instance(&self, name: &str, context: &str) -> Result<usize> {
        self.names.iter().position(|n| n == name).ok_or_else(|| {
            system(format!(
                "{context}: no instance named '{name}' (instances: {})",
                self.names.join(", ")
            ))
        })
    }

    fn variable(&self, qualified: &str, context: &str) -> Result<(usize, ScalarVariable)> {
        let (instance, variable) = split_name(qualified).ok_or_else(|| {
            system(format!(
                "{context}: \"{qualified}\" is not of the form instance.variable"
            ))
        })?;
        let i = self.instance(instance, context)?;
        let v = self.fmus[i].variable(variable).ok_or_else(|| {
            system(format!(
                "{context}: instance '{instance}' ({}) has no variable '{variable}'",
                self.fmus[i].name
            ))
        })?;
        Ok((i, v.clone()))
    }
}

fn number_for(variable: &ScalarVariable, value: &Value, context: &str) -> Result<f64> {
    let bad = |why: &str| system(format!("{context}: {why}"));
    match (variable.var_type, value) {
        (VarType::Real, Value::Number(x)) => Ok(*x),
        (VarType::Integer | VarType::Enumeration, Value::Number(x)) if x.fract() == 0.0 && x.abs() < 2.2e9 => Ok(*x),
        (VarType::Integer | VarType::Enumeration, _) => Err(bad("an Integer variable needs a whole number")),
        (VarType::Boolean, Value::Bool(b)) => Ok(f64::from(u8::from(*b))),
        (VarType::Boolean, Value::Number(x)) if *x == 0.0 || *x == 1.0 => Ok(*x),
        (VarType::Boolean, _) => Err(bad("a Boolean variable needs true or false")),
        (VarType::Real, Value::Bool(_)) => Err(bad("a Real variable needs a number, not true/false")),
        (VarType::String, _) => Err(bad("String variables are not supported")),
    }
}

fn set_one(instance: &mut FmuInstance, variable: &ScalarVariable, value: f64, time: f64) -> Result<()> {
    let vr = [variable.value_reference];
    match variable.var_type.wire() {
        VarType::Real => instance.set_real(&vr, &[value], time),
        VarType::Integer => instance.set_integer(&vr, &[value as i32], time),
        _ => instance.set_boolean(&vr, &[value as i32], time),
    }
}

impl System {
    /// Checks the description against the FMUs, instantiates, and sets parameters and
    /// start values (right after instantiation, as libcosim does).
    pub fn new(description: &SystemDescription, fmus: &FmuSet, options: Options) -> Result<System> {
        let d = description;
        if !(d.step_size.is_finite() && d.step_size > 0.0) {
            return Err(system(format!(
                "step_size must be positive and finite, got {}",
                d.step_size
            )));
        }
        if !(d.start_time.is_finite() && d.stop_time.is_finite() && d.stop_time > d.start_time) {
            return Err(system(format!(
                "stop_time {} must be finite and after start_time {}",
                d.stop_time, d.start_time
            )));
        }
        let ratio = (d.stop_time - d.start_time) / d.step_size;
        let steps = ratio.round();
        if (ratio - steps).abs() > 1e-6 || steps < 1.0 {
            return Err(system(format!(
                "stop_time - start_time = {} is not a whole multiple of step_size {}",
                d.stop_time - d.start_time,
                d.step_size
            )));
        }
        let steps = steps as u64;
        let decimation = match d.output_interval {
            None => 1,
            Some(interval) => {
                let r = interval / d.step_size;
                if interval.is_nan() || interval <= 0.0 || (r - r.round()).abs() > 1e-6 || r.round() < 1.0 {
                    return Err(system(format!(
                        "output_interval {interval} is not a positive multiple of step_size {}",
                        d.step_size
                    )));
                }
                r.round() as u64
            }
        };
        if d.fmus.is_empty() {
            return Err(system("the system has no FMUs"));
        }
        let mut names: Vec<String> = Vec::new();
        let mut loaded = Vec::new();
        for spec in &d.fmus {
            if spec.name.is_empty() || spec.name.contains('.') || spec.name.chars().any(char::is_control) {
                return Err(system(format!(
                    "instance name '{}' must be non-empty and contain no '.' or control characters",
                    spec.name.escape_debug()
                )));
            }
            if names.contains(&spec.name) {
                return Err(system(format!("two instances are named '{}'", spec.name)));
            }
            if spec.step_multiple == 0 || !steps.is_multiple_of(spec.step_multiple) {
                return Err(system(format!(
                    "instance '{}': step_multiple {} must be at least 1 and divide the {steps} base steps",
                    spec.name, spec.step_multiple
                )));
            }
            let fmu = fmus
                .fmus
                .get(&spec.path)
                .cloned()
                .ok_or_else(|| system(format!("FMU {} was not loaded", spec.path)))?;
            let caps = fmu.description.co_simulation.clone().unwrap_or_default();
            if caps.can_be_instantiated_only_once && loaded.iter().any(|f: &Arc<Fmu>| Arc::ptr_eq(f, &fmu)) {
                return Err(system(format!(
                    "instance '{}': {} can be instantiated only once per process (canBeInstantiatedOnlyOncePerProcess)",
                    spec.name, fmu.name
                )));
            }
            names.push(spec.name.clone());
            loaded.push(fmu);
        }
        let n = names.len();
        let mut b = Builder {
            names,
            fmus: loaded,
            get: HashMap::new(),
            set: HashMap::new(),
            get_lists: vec![BTreeMap::new(); n],
            set_lists: vec![BTreeMap::new(); n],
            _description: d,
        };

        // Connections, with the shorthand expanded.
        let mut pairs: Vec<(usize, ScalarVariable, usize, ScalarVariable)> = Vec::new();
        for connection in &d.connections {
            let (from, to) = connection.ends()?;
            let context = format!("connection {from} -> {to}");
            match (split_name(&from), split_name(&to)) {
                (None, None) => {
                    let (a, c) = (b.instance(&from, &context)?, b.instance(&to, &context)?);
                    let mut found = 0;
                    for out in b.fmus[a]
                        .description
                        .variables
                        .iter()
                        .filter(|v| v.causality == Causality::Output)
                    {
                        if let Some(input) = b.fmus[c]
                            .variable(&out.name)
                            .filter(|v| v.causality == Causality::Input)
                        {
                            pairs.push((a, out.clone(), c, input.clone()));
                            found += 1;
                        }
                    }
                    if found == 0 {
                        return Err(system(format!(
                            "{context}: no output of '{from}' has the name of an input of '{to}'"
                        )));
                    }
                }
                (Some(_), Some(_)) => {
                    let (a, out) = b.variable(&from, &context)?;
                    let (c, input) = b.variable(&to, &context)?;
                    pairs.push((a, out, c, input));
                }
                _ => {
                    return Err(system(format!(
                        "{context}: connect instance.variable to instance.variable, or instance to instance"
                    )));
                }
            }
        }
        let mut sources: HashMap<(usize, u32), String> = HashMap::new();
        let mut links: Vec<(usize, Link)> = Vec::new();
        let mut link_ends = Vec::new();
        for (a, out, c, input) in &pairs {
            let from = format!("{}.{}", b.names[*a], out.name);
            let to = format!("{}.{}", b.names[*c], input.name);
            let context = format!("connection {from} -> {to}");
            if out.causality != Causality::Output {
                return Err(system(format!(
                    "{context}: '{from}' is not an output (causality {})",
                    out.causality
                )));
            }
            if input.causality != Causality::Input {
                return Err(system(format!(
                    "{context}: '{to}' is not an input (causality {})",
                    input.causality
                )));
            }
            if !wire_compatible(out.var_type, input.var_type) {
                return Err(system(format!(
                    "{context}: type mismatch: '{from}' is {}, '{to}' is {}",
                    out.var_type.name(),
                    input.var_type.name()
                )));
            }
            if let Some(first) = sources.insert((*c, input.value_reference), from.clone()) {
                return Err(system(format!("input '{to}' has two sources: '{first}' and '{from}'")));
            }
            link_ends.push((*a, out.clone(), *c, input.clone()));
        }
        // Signals and CSV columns.
        let mut externals: Vec<(usize, ScalarVariable, Source)> = Vec::new();
        let mut add_external = |b: &Builder, name: &str, source: Source, what: &str| -> Result<()> {
            let context = format!("{what} into {name}");
            let (i, v) = b.variable(name, &context)?;
            if v.causality != Causality::Input {
                return Err(system(format!(
                    "{context}: '{name}' is not an input (causality {})",
                    v.causality
                )));
            }
            if v.var_type == VarType::String {
                return Err(system(format!("{context}: String inputs are not supported")));
            }
            if let Some(first) = sources.insert((i, v.value_reference), what.to_string()) {
                return Err(system(format!(
                    "input '{name}' has two sources: '{first}' and '{what}'"
                )));
            }
            externals.push((i, v, source));
            Ok(())
        };
        for signal in &d.signals {
            add_external(&b, &signal.to, Source::Shape(signal.shape.clone()), "signal")?;
        }
        if let Some(csv) = &d.input_csv {
            let path = d.resolve(csv);
            let table = crate::csv::Table::read(&path)?;
            let time = Arc::new(table.columns[0].clone());
            for (plain, column) in table.names.iter().zip(&table.columns).skip(1) {
                let name = match &d.plain_input_instance {
                    Some(instance) => &format!("{instance}.{plain}"),
                    None => plain,
                };
                let interpolate =
                    b.variable(name, &format!("input file {}", path.display()))?.1.var_type == VarType::Real;
                let source = Source::Table {
                    time: time.clone(),
                    values: Arc::new(column.clone()),
                    interpolate,
                    cursor: 0,
                };
                add_external(&b, name, source, &format!("{} column {name}", path.display()))?;
            }
        }

        // Recorded variables: by default every output of every instance.
        let mut recorded: Vec<(usize, ScalarVariable)> = Vec::new();
        if d.record.is_empty() {
            for i in 0..n {
                for v in b.fmus[i]
                    .description
                    .variables
                    .iter()
                    .filter(|v| v.causality == Causality::Output)
                {
                    recorded.push((i, v.clone()));
                }
            }
        }
        for name in &d.record {
            if split_name(name).is_none() {
                let i = b.instance(name, "record")?;
                recorded.extend(
                    b.fmus[i]
                        .description
                        .variables
                        .iter()
                        .filter(|v| v.causality == Causality::Output)
                        .map(|v| (i, v.clone())),
                );
            } else {
                recorded.push(b.variable(name, "record")?);
            }
        }
        recorded.retain(|(_, v)| v.var_type != VarType::String);

        // Lay out the flat arrays: per instance, per wire type, sorted by value reference.
        for (a, out, c, input) in &link_ends {
            b.get_lists[*a].insert((out.var_type.wire(), out.value_reference), ());
            b.set_lists[*c].insert((input.var_type.wire(), input.value_reference), ());
        }
        for (i, v) in &recorded {
            b.get_lists[*i].insert((v.var_type.wire(), v.value_reference), ());
        }
        for (i, v, _) in &externals {
            b.set_lists[*i].insert((v.var_type.wire(), v.value_reference), ());
        }
        let mut get_real = Batch::new(n);
        let mut get_int = Batch::new(n);
        let mut get_bool = Batch::new(n);
        let mut set_real = Batch::new(n);
        let mut set_int = Batch::new(n);
        let mut set_bool = Batch::new(n);
        fn lay<T: Copy + Default>(
            batch: &mut Batch<T>,
            wire: VarType,
            i: usize,
            list: &BTreeMap<(VarType, u32), ()>,
            map: &mut HashMap<(usize, u32, VarType), usize>,
        ) {
            let begin = batch.vrs.len();
            for (w, vr) in list.keys() {
                if *w == wire {
                    map.insert((i, *vr, wire), batch.vrs.len());
                    batch.vrs.push(*vr);
                    batch.values.push(T::default());
                }
            }
            batch.ranges[i] = begin..batch.vrs.len();
        }
        for i in 0..n {
            lay(&mut get_real, VarType::Real, i, &b.get_lists[i], &mut b.get);
            lay(&mut get_int, VarType::Integer, i, &b.get_lists[i], &mut b.get);
            lay(&mut get_bool, VarType::Boolean, i, &b.get_lists[i], &mut b.get);
            lay(&mut set_real, VarType::Real, i, &b.set_lists[i], &mut b.set);
            lay(&mut set_int, VarType::Integer, i, &b.set_lists[i], &mut b.set);
            lay(&mut set_bool, VarType::Boolean, i, &b.set_lists[i], &mut b.set);
        }
        let slot_get = |b: &Builder, i: usize, v: &ScalarVariable| {
            let wire = v.var_type.wire();
            Slot {
                wire,
                index: b.get[&(i, v.value_reference, wire)],
            }
        };
        let slot_set = |b: &Builder, i: usize, v: &ScalarVariable| {
            let wire = v.var_type.wire();
            Slot {
                wire,
                index: b.set[&(i, v.value_reference, wire)],
            }
        };
        for (a, out, c, input) in &link_ends {
            let from = slot_get(&b, *a, out);
            let to = slot_set(&b, *c, input);
            links.push((
                *c,
                Link {
                    wire: from.wire,
                    from: from.index,
                    to: to.index,
                },
            ));
        }
        let mut links_into: Vec<Vec<Link>> = vec![Vec::new(); n];
        for (c, link) in links {
            links_into[c].push(link);
        }
        let mut externals_into: Vec<Vec<External>> = (0..n).map(|_| Vec::new()).collect();
        for (i, v, source) in externals {
            let slot = slot_set(&b, i, &v);
            externals_into[i].push(External { slot, source });
        }
        let mut seen = std::collections::HashSet::new();
        let columns: Vec<Column> = recorded
            .iter()
            .filter(|(i, v)| seen.insert((*i, v.value_reference, v.var_type.wire())))
            .map(|(i, v)| Column {
                name: format!("{}.{}", b.names[*i], v.name),
                unit: b.fmus[*i].description.unit_of(v).map(str::to_string),
                slot: slot_get(&b, *i, v),
            })
            .collect();

        let order = match d.algorithm {
            Algorithm::Jacobi => (0..n).collect(),
            Algorithm::GaussSeidel => gauss_seidel_order(&b.names, &d.order, &link_ends)?,
        };

        // Instantiate, then parameters and start values.
        let mut instances = Vec::with_capacity(n);
        for (i, spec) in d.fmus.iter().enumerate() {
            let logging = options.fmu_logging || spec.logging;
            let mut instance = FmuInstance::new(b.fmus[i].clone(), &spec.name, logging, options.log_calls)?;
            if logging {
                instance.set_debug_logging(true, &[])?;
            }
            for (name, value) in &spec.parameters {
                let context = format!("instance '{}': parameter '{name}'", spec.name);
                let v = b.fmus[i]
                    .variable(name)
                    .ok_or_else(|| system(format!("{context}: {} has no variable '{name}'", b.fmus[i].name)))?;
                if v.causality != Causality::Parameter {
                    return Err(system(format!(
                        "{context}: '{name}' is not a parameter (causality {})",
                        v.causality
                    )));
                }
                set_one(&mut instance, v, number_for(v, value, &context)?, d.start_time)?;
            }
            for (name, value) in &spec.start {
                let context = format!("instance '{}': start value of '{name}'", spec.name);
                let v = b.fmus[i]
                    .variable(name)
                    .ok_or_else(|| system(format!("{context}: {} has no variable '{name}'", b.fmus[i].name)))?;
                if !matches!(v.causality, Causality::Input | Causality::Local | Causality::Parameter)
                    || v.initial == Some(Initial::Calculated)
                {
                    return Err(system(format!(
                        "{context}: '{name}' has no settable start value (causality {})",
                        v.causality
                    )));
                }
                set_one(&mut instance, v, number_for(v, value, &context)?, d.start_time)?;
            }
            instances.push(instance);
        }

        Ok(System {
            instances,
            algorithm: d.algorithm,
            order,
            multiples: d.fmus.iter().map(|f| f.step_multiple).collect(),
            start_time: d.start_time,
            step_size: d.step_size,
            stop_time: d.stop_time,
            steps,
            decimation,
            tick: 0,
            get_real,
            get_int,
            get_bool,
            set_real,
            set_int,
            set_bool,
            links_into,
            externals_into,
            columns,
            initialized: false,
        })
    }

    /// Time of tick `k`, computed from the count so it never drifts.
    #[inline]
    pub fn time_at(&self, k: u64) -> f64 {
        self.start_time + k as f64 * self.step_size
    }

    pub fn time(&self) -> f64 {
        self.time_at(self.tick)
    }

    pub fn names(&self) -> Vec<&str> {
        self.instances.iter().map(|i| i.name.as_str()).collect()
    }

    /// The current value of a recorded column, as f64.
    pub fn value(&self, column: &str) -> Option<f64> {
        self.columns
            .iter()
            .find(|c| c.name == column)
            .map(|c| self.slot_value(c.slot))
    }

    #[inline]
    pub fn slot_value(&self, slot: Slot) -> f64 {
        match slot.wire {
            VarType::Real => self.get_real.values[slot.index],
            VarType::Integer => f64::from(self.get_int.values[slot.index]),
            _ => f64::from(self.get_bool.values[slot.index]),
        }
    }
}

/// The declared order if given (checked), else sources before the instances they feed;
/// in a loop the instance declared first goes first.
fn gauss_seidel_order(
    names: &[String],
    declared: &[String],
    links: &[(usize, ScalarVariable, usize, ScalarVariable)],
) -> Result<Vec<usize>> {
    let n = names.len();
    if !declared.is_empty() {
        let mut order = Vec::new();
        for name in declared {
            let i = names
                .iter()
                .position(|x| x == name)
                .ok_or_else(|| system(format!("order: no instance named '{name}'")))?;
            if order.contains(&i) {
                return Err(system(format!("order: '{name}' appears twice")));
            }
            order.push(i);
        }
        if let Some(missing) = (0..n).find(|i| !order.contains(i)) {
            return Err(system(format!("order: instance '{}' is missing", names[missing])));
        }
        return Ok(order);
    }
    let mut done = vec![false; n];
    let mut order = Vec::new();
    while order.len() < n {
        let ready = (0..n).find(|&c| !done[c] && links.iter().all(|(a, _, to, _)| *to != c || done[*a] || *a == c));
        let next = ready.unwrap_or_else(|| (0..n).find(|&c| !done[c]).expect("one is left"));
        done[next] = true;
        order.push(next);
    }
    Ok(order)
}
