//! A system built from a description in stages, each doing one thing and each testable
//! on hand-written model descriptions. The first four need only model descriptions and
//! live in the `system-description` crate:
//!
//! 1. [`system_description::timing`]: start, stop, step and output interval as whole
//!    numbers of base steps;
//! 2. [`system_description::names`]: instance names checked, `instance.variable` resolved
//!    to a variable id;
//! 3. [`system_description::connections`]: shorthand expanded, causality and types
//!    checked, one source per input;
//! 4. [`system_description::inputs`]: signals and CSV columns into inputs, and the
//!    recorded variables;
//!
//! and here:
//!
//! 5. `layout`: every value read or set gets a [`Port`] in a flat array of its type;
//! 6. `start_values`: instantiation, parameters and start values.
//!
//! Every name is looked up here, once; the stepping loop (`algorithm`) uses only ports.

mod access;
mod algorithm;
mod clocks;
mod layout;
mod start_values;

pub use access::{Setter, StateId};
pub use algorithm::RunStats;
pub use layout::{Column, Port, PortSet};
pub(crate) use system_description::values::number_for;

use crate::error::Result;
use crate::fmu::FmuSet;
use crate::instance::{FmuInstance, NonFinite};
use access::SavedState;
use clocks::InstanceClock;
pub(crate) use layout::Layout;
use layout::{External, Links};
use system_description::connections::{self, Connection, InputSources};
use system_description::initialization::{self, InitialOrder};
use system_description::names::{self, NamedInstance, Names};
use system_description::timing::Timing;
use system_description::{Algorithm, SystemDescription, inputs};

/// How a system talks to its FMUs, from the command line's global options.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// `--log-fmi-calls`: print every FMI call with arguments and status.
    pub log_calls: bool,
    /// loggingOn for every instance (also per instance with `"logging": true`).
    pub fmu_logging: bool,
    /// `--non-finite`: what a NaN or infinite Real output answered with fmi2OK does.
    pub non_finite: NonFinite,
    /// Checked every 1024 steps: set, the run ends as at Ctrl-C.
    pub stop: crate::interrupt::StopFlag,
}

/// A system ready to run: its instances, and every name resolved to array positions.
pub struct System {
    instances: Vec<FmuInstance>,
    algorithm: Algorithm,
    /// Stepping order: declared order for Jacobi, the Gauss-Seidel order otherwise.
    order: Vec<usize>,
    /// The order of the initial exchange, whatever the algorithm: the data flow's.
    initial: InitialOrder,
    /// Each instance's step as a multiple of the base step.
    multiples: Vec<u64>,
    /// Each instance's periodic input clock, if its FMU has one (FMI 3.0).
    clocks: Vec<Option<InstanceClock>>,
    timing: Timing,
    /// Base steps done so far: the time is `timing.time_at(tick)`.
    tick: u64,
    /// Every value read from the instances (connected outputs, recorded variables).
    outputs: PortSet,
    /// Every value set into the instances (connected and driven inputs).
    inputs: PortSet,
    links_into: Vec<Links>,
    externals_into: Vec<Vec<External>>,
    columns: Vec<Column>,
    /// The connections as written, expanded: for [`System::connections`].
    connections: Vec<Connection>,
    initialized: bool,
    /// The description's `initial_exchange`: connections propagated in initialization.
    initial_exchange: bool,
    /// Without the initial exchange: per instance, whether its outputs were read after a
    /// step of its own (only then do its links carry values).
    stepped: Vec<bool>,
    /// Without the initial exchange, until every instance has stepped once: links are
    /// copied through [`Links::copy_stepped`].
    awaiting_first_outputs: bool,
    /// Checked every 1024 steps.
    stop: crate::interrupt::StopFlag,
    /// Between [`System::start`] and [`System::finish`]: the observers get each row.
    recording: bool,
    /// States saved by [`System::save_state`], `None` once freed.
    saved: Vec<Option<SavedState>>,
    /// The time at which an instance asked to end the run ([`crate::error::Error::StopRequested`]).
    ended_at: Option<f64>,
}

impl Drop for System {
    fn drop(&mut self) {
        self.free_saved_states();
    }
}

impl System {
    /// Checks the description against the FMUs, instantiates, and sets parameters and
    /// start values.
    pub fn new(description: &SystemDescription, fmus: &FmuSet, options: Options) -> Result<System> {
        let timing = Timing::check(description)?;
        let loaded = fmus.for_instances(&description.fmus)?;
        let names = Names::new(
            description
                .fmus
                .iter()
                .zip(&loaded)
                .map(|(spec, fmu)| NamedInstance {
                    name: &spec.name,
                    fmu: &fmu.name,
                    model: &fmu.description,
                })
                .collect(),
        )?;
        let mut sources = InputSources::default();
        let connections = connections::connect(&description.connections, &names, &mut sources)?;
        let externals = inputs::external_inputs(description, &names, &mut sources)?;
        let recorded = inputs::recorded(&description.record, &names)?;
        let warnings = inputs::warnings(description, &names, &sources, &externals, &timing);
        let layout = Layout::new(&names, &connections, externals, &recorded);
        let clocks = clocks::clocks_of(&names, &layout)?;
        let order = match description.algorithm {
            Algorithm::Jacobi => (0..names.count()).collect(),
            Algorithm::GaussSeidel => algorithm::gauss_seidel_order(&names, &description.order, &connections)?,
        };
        let instances = start_values::instantiate(&description.fmus, &loaded, &options, timing.start_time)?;
        warn_of_a_long_run(&timing);
        if !warnings.is_empty() {
            crate::logging::install();
            warnings.iter().for_each(|warning| log::warn!("{warning}"));
        }
        Ok(System {
            instances,
            algorithm: description.algorithm,
            order,
            initial: initialization::initial_order(&names, &connections),
            multiples: description.fmus.iter().map(|f| f.step_multiple).collect(),
            clocks,
            timing,
            tick: 0,
            outputs: layout.outputs,
            inputs: layout.inputs,
            links_into: layout.links_into,
            externals_into: layout.externals_into,
            columns: layout.columns,
            connections,
            initialized: false,
            initial_exchange: description.initial_exchange,
            stepped: vec![false; names.count()],
            awaiting_first_outputs: !description.initial_exchange,
            stop: options.stop,
            recording: false,
            saved: Vec::new(),
            ended_at: None,
        })
    }

    /// Time of a tick, computed from the count so it never drifts.
    #[inline]
    pub fn time_at(&self, tick: u64) -> f64 {
        self.timing.time_at(tick)
    }

    /// The current time: the tick's, or where an instance asked the run to end.
    pub fn time(&self) -> f64 {
        self.ended_at.unwrap_or_else(|| self.time_at(self.tick))
    }

    /// Base steps done so far.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Base steps from start to stop.
    pub fn steps(&self) -> u64 {
        self.timing.steps
    }

    /// The rows a run to the stop time records.
    pub fn rows(&self) -> u64 {
        self.timing.steps / self.timing.decimation + 1
    }

    /// The recorded variables, in column order.
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    /// The current value of a recorded column, as f64.
    pub fn value(&self, column: &str) -> Option<f64> {
        self.columns
            .iter()
            .find(|c| c.name == column)
            .map(|c| self.outputs.value(c.port))
    }

    /// Every connection, shorthand expanded, as `(instance.output, instance.input)`.
    pub fn connections(&self) -> Vec<(String, String)> {
        let name = |id: names::VariableId| {
            let instance = &self.instances[id.instance];
            format!(
                "{}.{}",
                instance.name, instance.fmu.description.variables[id.index].name
            )
        };
        self.connections.iter().map(|c| (name(c.from), name(c.to))).collect()
    }

    /// The instance names in the order they step.
    pub fn stepping_order(&self) -> Vec<&str> {
        self.order.iter().map(|&i| self.instances[i].name.as_str()).collect()
    }

    /// FMI calls of a base step in which every instance is due: one fmi2DoStep each, and
    /// one get or set call per instance and type that has values (for benchmarks).
    pub fn fmi_calls_per_step(&self) -> usize {
        self.instances.len() + self.outputs.calls() + self.inputs.calls()
    }
}

/// More base steps than this get a warning: at a microsecond per step, a quarter of an hour.
const LONG_RUN_STEPS: u64 = 1_000_000_000;

/// Says so before a run that will take very long (a stop time or step size off by powers
/// of ten looks like a hang otherwise).
fn warn_of_a_long_run(timing: &Timing) {
    if timing.steps > LONG_RUN_STEPS {
        crate::logging::install();
        log::warn!(
            "{} base steps of {} s from t = {} to {}: this run will take very long (Ctrl-C ends it and keeps the rows)",
            timing.steps,
            system_description::error::number(timing.step_size),
            system_description::error::number(timing.start_time),
            system_description::error::number(timing.stop_time)
        );
    }
}
