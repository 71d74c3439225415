//! The fixed-step stepping loop. Exact order of calls (docs/master.md explains it):
//!
//! Initialization (both algorithms): `fmi2SetupExperiment(start, stop)`,
//! `fmi2EnterInitializationMode`; then one pass over the instances in stepping order, each
//! getting its inputs set (connections from the outputs read so far, outside inputs at the
//! start time) and its outputs read; `fmi2ExitInitializationMode` for all; every output
//! read again; the row at the start time is recorded.
//!
//! Without the initial exchange (`"initial_exchange": false`, `--no-initial-exchange`), the
//! pass reads each instance's input ports from it (their start values) instead of copying
//! the connections, and sets only the outside inputs over them; until an instance's
//! outputs have been read after a step of its own, the inputs it feeds keep those values.
//!
//! Base step `k` (from `t_k = start + k*h`), for each instance `i` due (`k % m_i == 0`),
//! stepping `t_k -> t_k + m_i*h`:
//! - Jacobi: for every due instance: set inputs (from the outputs published at or before
//!   `t_k`), `fmi2DoStep`. Then, after *all* steps, read the outputs of the instances whose
//!   step ends at `t_{k+1}`. A change travels one macro step per instance down a chain.
//! - Gauss-Seidel: for every due instance in order: set inputs, `fmi2DoStep`, read its
//!   outputs at once, so instances later in the order see them in this same step.
//!
//! The hot loop uses only the flat arrays built by `System::new`: no allocation, no names.

use super::System;
use crate::error::{Error, Result, system};
use crate::recorder::{Observer, Row};
use system_description::Algorithm;
use system_description::connections::Connection;
use system_description::names::Names;

impl System {
    /// Copies links and outside inputs into an instance's input ports.
    #[inline]
    fn copy_inputs(&mut self, instance: usize, time: f64) {
        if self.awaiting_first_outputs {
            self.links_into[instance].copy_stepped(&self.outputs, &mut self.inputs, &self.stepped);
        } else {
            self.links_into[instance].copy(&self.outputs, &mut self.inputs);
        }
        for external in &mut self.externals_into[instance] {
            self.inputs.set(external.port, external.source.at(time));
        }
    }

    /// Copies links and outside inputs into an instance's input ports and sets them.
    #[inline]
    fn set_inputs(&mut self, instance: usize, time: f64) -> Result<()> {
        self.copy_inputs(instance, time);
        self.inputs.set_into(&mut self.instances[instance], instance, time)
    }

    /// Sets an instance's inputs and steps it from `time` over its multiple of the base
    /// step. A clocked instance's inputs are only copied: they are set at its next tick.
    #[inline]
    fn step_instance(&mut self, instance: usize, time: f64) -> Result<()> {
        if self.clocks[instance].is_some() {
            self.copy_inputs(instance, time);
        } else {
            self.set_inputs(instance, time)?;
        }
        let step = self.multiples[instance] as f64 * self.timing.step_size;
        self.instances[instance].do_step(time, step)
    }

    /// After an instance's step to base step `tick` at `time`: its outputs read, or for a
    /// clocked instance its tick run if the clock ticks there (between ticks its outputs
    /// hold the last tick's values).
    #[inline]
    fn after_step(&mut self, instance: usize, tick: u64, time: f64) -> Result<()> {
        match &self.clocks[instance] {
            None => self.get_stepped_outputs(instance, time),
            Some(clock) => {
                if clock.ticks_at(tick) {
                    self.run_tick(instance, time)?;
                }
                self.mark_stepped(instance);
                Ok(())
            }
        }
    }

    /// One tick of a clocked instance: Event Mode, then [`System::tick_in_event_mode`], then
    /// Step Mode.
    #[cold]
    fn run_tick(&mut self, instance: usize, time: f64) -> Result<()> {
        self.instances[instance].enter_event_mode(time)?;
        self.tick_in_event_mode(instance, time)?;
        self.instances[instance].enter_step_mode(time)
    }

    /// In Event Mode: the clock activated, the inputs held over the step that reached the
    /// tick set, the discrete states updated (the sample runs), the outputs read.
    fn tick_in_event_mode(&mut self, instance: usize, time: f64) -> Result<()> {
        let clock = self.clocks[instance].as_ref().map_or(0, |clock| clock.value_reference);
        self.instances[instance].activate_clock(clock, time)?;
        self.inputs.set_into(&mut self.instances[instance], instance, time)?;
        self.instances[instance].update_discrete_states(time)?;
        self.get_outputs(instance, time)
    }

    #[inline]
    fn get_outputs(&mut self, instance: usize, time: f64) -> Result<()> {
        self.outputs.get_from(&mut self.instances[instance], instance, time)
    }

    /// Reads an instance's outputs after its step; without the initial exchange, notes that
    /// its links now carry values.
    #[inline]
    fn get_stepped_outputs(&mut self, instance: usize, time: f64) -> Result<()> {
        self.get_outputs(instance, time)?;
        self.mark_stepped(instance);
        Ok(())
    }

    /// Without the initial exchange: the instance's links now carry values.
    #[inline]
    fn mark_stepped(&mut self, instance: usize) {
        if self.awaiting_first_outputs {
            self.stepped[instance] = true;
            self.awaiting_first_outputs = !self.stepped.iter().all(|&stepped| stepped);
        }
    }

    /// In Initialization Mode: each clock's ticks (the FMU may give them only now).
    fn schedule_clocks(&mut self, start: f64) -> Result<()> {
        for instance in 0..self.instances.len() {
            if let Some(clock) = &mut self.clocks[instance] {
                let multiple = self.multiples[instance];
                let step = multiple as f64 * self.timing.step_size;
                clock.schedule(&mut self.instances[instance], multiple, step, start)?;
            }
        }
        Ok(())
    }

    /// After `fmi3ExitInitializationMode` a clocked instance is in Event Mode: the tick at
    /// the start time if its clock has one, then Step Mode.
    fn leave_initial_event_mode(&mut self, start: f64) -> Result<()> {
        for instance in 0..self.instances.len() {
            let Some(clock) = &self.clocks[instance] else {
                continue;
            };
            if clock.ticks_at(0) {
                self.tick_in_event_mode(instance, start)?;
            } else {
                self.instances[instance].update_discrete_states(start)?;
            }
            self.instances[instance].enter_step_mode(start)?;
        }
        Ok(())
    }

    /// Runs the initialization sequence; afterwards the outputs at the start time are known.
    pub fn initialize(&mut self) -> Result<()> {
        let (start, stop) = (self.timing.start_time, self.timing.stop_time);
        for instance in &mut self.instances {
            instance.setup_experiment(start, Some(stop))?;
        }
        for instance in &mut self.instances {
            instance.enter_initialization_mode(start)?;
        }
        if self.initial_exchange {
            self.exchange_initial_values(start)?;
        } else {
            for position in 0..self.order.len() {
                let instance = self.order[position];
                self.inputs.get_from(&mut self.instances[instance], instance, start)?;
                self.set_inputs(instance, start)?;
                self.get_outputs(instance, start)?;
            }
        }
        self.schedule_clocks(start)?;
        for instance in &mut self.instances {
            instance.exit_initialization_mode(start)?;
        }
        self.leave_initial_event_mode(start)?;
        // A clocked instance's outputs hold their values until its next tick.
        for instance in 0..self.instances.len() {
            if self.clocks[instance].is_none() {
                self.get_outputs(instance, start)?;
            }
        }
        self.initialized = true;
        Ok(())
    }

    /// The initial exchange: every output read once (from the start values), then each
    /// instance in data-flow order ([`system_description::initialization`]) gets its
    /// inputs set and its outputs read, so every consumer sees its producer's initial
    /// output; with an algebraic loop the pass is repeated until the outputs settle.
    fn exchange_initial_values(&mut self, start: f64) -> Result<()> {
        for instance in 0..self.instances.len() {
            self.get_outputs(instance, start)?;
        }
        for pass in 1..=INITIAL_PASSES {
            let before = (!self.initial.looped.is_empty()).then(|| self.outputs.clone());
            for position in 0..self.initial.order.len() {
                let instance = self.initial.order[position];
                self.set_inputs(instance, start)?;
                self.get_outputs(instance, start)?;
            }
            match before {
                Some(before) if !before.same_values(&self.outputs) && pass == INITIAL_PASSES => {
                    let names: Vec<String> = self
                        .initial
                        .looped
                        .iter()
                        .map(|&i| format!("'{}'", self.instances[i].name))
                        .collect();
                    return Err(system(format!(
                        "initialization: the algebraic loop through {} does not settle in {INITIAL_PASSES} passes (its connected outputs still change); break it with a delay, or set \"initial_exchange\": false",
                        names.join(", ")
                    )));
                }
                Some(before) if !before.same_values(&self.outputs) => {}
                _ => return Ok(()),
            }
        }
        Ok(())
    }

    /// One base step, from `tick` to `tick + 1`.
    pub fn step(&mut self) -> Result<()> {
        let tick = self.tick;
        let time = self.time_at(tick);
        match self.algorithm {
            Algorithm::Jacobi => {
                for position in 0..self.order.len() {
                    let instance = self.order[position];
                    if tick.is_multiple_of(self.multiples[instance]) {
                        self.step_instance(instance, time)?;
                    }
                }
                let end = self.time_at(tick + 1);
                for position in 0..self.order.len() {
                    let instance = self.order[position];
                    if (tick + 1).is_multiple_of(self.multiples[instance]) {
                        self.after_step(instance, tick + 1, end)?;
                    }
                }
            }
            Algorithm::GaussSeidel => {
                for position in 0..self.order.len() {
                    let instance = self.order[position];
                    let multiple = self.multiples[instance];
                    if tick.is_multiple_of(multiple) {
                        self.step_instance(instance, time)?;
                        let end = self.time_at(tick + multiple);
                        self.after_step(instance, tick + multiple, end)?;
                    }
                }
            }
        }
        self.tick = tick + 1;
        Ok(())
    }

    fn row(&self) -> Row<'_> {
        Row::new(&self.outputs)
    }

    /// Initializes (if not yet), steps to the stop time (or until an observer asks to
    /// stop), records every `decimation` steps, and terminates. On a failure the other
    /// instances are terminated, the observers finish (so every row computed so far is
    /// kept) and the error names the instance.
    pub fn run(&mut self, observers: &mut [&mut dyn Observer]) -> Result<RunStats> {
        let started = std::time::Instant::now();
        let result = self.start(observers).and_then(|stopped| match stopped {
            true => Ok(true),
            false => self.advance(u64::MAX, observers),
        });
        self.finish(observers, result)?;
        Ok(RunStats {
            steps: self.tick,
            final_time: self.time(),
            seconds: started.elapsed().as_secs_f64(),
        })
    }

    /// Starts the observers, initializes (if not yet) and records the row at the start
    /// time; whether an observer asks to stop there. A run step by step is `start`, then
    /// [`System::advance`] as often as wanted, then [`System::finish`].
    pub fn start(&mut self, observers: &mut [&mut dyn Observer]) -> Result<bool> {
        crate::emergency::set_running(true);
        self.recording = true;
        for observer in observers.iter_mut() {
            observer.start(&self.columns)?;
        }
        if !self.initialized {
            self.initialize()?;
        }
        self.record(observers)
    }

    /// Up to `steps` base steps, never past the stop time, recording every `decimation`
    /// steps; whether an observer asked to stop. Ends with [`Error::Interrupted`] when
    /// Ctrl-C or the options' stop flag asks.
    pub fn advance(&mut self, steps: u64, observers: &mut [&mut dyn Observer]) -> Result<bool> {
        let end = self.tick.saturating_add(steps).min(self.timing.steps);
        while self.tick < end && self.ended_at.is_none() {
            match self.step() {
                Ok(()) => {}
                Err(Error::StopRequested { instance, time }) => return self.end_early(&instance, time, observers),
                Err(error) => return Err(error),
            }
            if self.tick.is_multiple_of(self.timing.decimation) && self.record(observers)? {
                return Ok(true);
            }
            if self.tick.is_multiple_of(1024) {
                for observer in observers.iter_mut() {
                    observer.progress(self.tick, self.timing.steps);
                }
                if self.stop.requested() {
                    return Err(Error::Interrupted { time: self.time() });
                }
            }
        }
        Ok(false)
    }

    /// An instance asked to end the simulation at `time`: its outputs are read there, the
    /// row at `time` is recorded (the other instances' values as last read) and the run
    /// ends normally, as fmpy and fmusim end it (docs/master.md, "FMUs from other tools").
    /// A stop at the start of the step that asked, where a row was recorded already, adds
    /// no second row at the same time.
    #[cold]
    fn end_early(&mut self, instance: &str, time: f64, observers: &mut [&mut dyn Observer]) -> Result<bool> {
        let index = self
            .instances
            .iter()
            .position(|i| i.name == instance)
            .expect("the instance that stopped is one of the system's");
        self.get_outputs(index, time)?;
        self.ended_at = Some(time);
        crate::logging::install();
        let how = match self.instances[index].fmu.version {
            crate::fmu::FmiVersion::Fmi2 => "fmi2Discard with fmi2Terminated",
            crate::fmu::FmiVersion::Fmi3 => "fmi3DoStep's terminateSimulation",
        };
        log::warn!("instance '{instance}' asked to stop at t = {time:?} ({how}): the run ends there");
        let recorded_there = time == self.time_at(self.tick) && self.tick.is_multiple_of(self.timing.decimation);
        if !recorded_there {
            self.record(observers)?;
        }
        Ok(true)
    }

    /// Terminates every instance and finishes the observers, whatever `result` is (so
    /// every row computed so far is kept); the first error, `result`'s before any other.
    pub fn finish<T>(&mut self, observers: &mut [&mut dyn Observer], result: Result<T>) -> Result<T> {
        let end = self.time();
        for instance in &mut self.instances {
            let terminated = instance.terminate(end);
            if result.is_ok() {
                terminated.inspect_err(|_| crate::emergency::set_running(false))?;
            }
        }
        crate::emergency::set_running(false);
        if std::mem::take(&mut self.recording) {
            for observer in observers.iter_mut() {
                let finished = observer.finish();
                if result.is_ok() {
                    finished?;
                }
            }
        }
        result
    }

    /// Whether every base step up to the stop time is done.
    pub fn at_stop_time(&self) -> bool {
        self.tick >= self.timing.steps || self.ended_at.is_some()
    }

    /// Hands the current row to every observer; whether one of them asks to stop.
    #[inline]
    fn record(&self, observers: &mut [&mut dyn Observer]) -> Result<bool> {
        let time = self.time();
        for observer in observers.iter_mut() {
            observer.record(time, &self.columns, self.row())?;
        }
        Ok(observers.iter().any(|observer| observer.stop_requested()))
    }
}

/// Passes of the initial exchange through an algebraic loop before it counts as not
/// settling: a loop that converges at all does so in far fewer.
const INITIAL_PASSES: usize = 100;

/// What a run did, for reports and benchmarks.
#[derive(Clone, Copy, Debug)]
pub struct RunStats {
    pub steps: u64,
    pub final_time: f64,
    pub seconds: f64,
}

/// The declared order if given (checked), else sources before the instances they feed;
/// in a loop the instance declared first goes first.
pub(super) fn gauss_seidel_order(names: &Names, declared: &[String], connections: &[Connection]) -> Result<Vec<usize>> {
    let count = names.count();
    if !declared.is_empty() {
        let mut order = Vec::new();
        for name in declared {
            let instance = (0..count)
                .find(|&i| names.instance_name(i) == name)
                .ok_or_else(|| system(format!("order: no instance named '{name}'")))?;
            if order.contains(&instance) {
                return Err(system(format!("order: '{name}' appears twice")));
            }
            order.push(instance);
        }
        if let Some(missing) = (0..count).find(|i| !order.contains(i)) {
            return Err(system(format!(
                "order: instance '{}' is missing",
                names.instance_name(missing)
            )));
        }
        return Ok(order);
    }
    let mut done = vec![false; count];
    let mut order = Vec::new();
    let fed_by_done = |done: &[bool], instance: usize| {
        connections.iter().all(|c| {
            let (from, to) = (c.from.instance, c.to.instance);
            to != instance || done[from] || from == instance
        })
    };
    while order.len() < count {
        let ready = (0..count).find(|&i| !done[i] && fed_by_done(&done, i));
        let next = ready.unwrap_or_else(|| (0..count).find(|&i| !done[i]).expect("one is left"));
        done[next] = true;
        order.push(next);
    }
    Ok(order)
}

#[cfg(test)]
mod tests {
    use super::*;
    use system_description::ConnectionSpec;
    use system_description::connections::{InputSources, connect};
    use system_description::test_models::{gain, names};

    fn order(declared: &[&str], connections: &[&str]) -> Result<Vec<&'static str>> {
        let model = gain();
        let instances = ["a", "b", "c"];
        let names = names(&instances, &model)?;
        let specs: Vec<ConnectionSpec> = connections
            .iter()
            .map(|c| ConnectionSpec::Text(c.to_string()))
            .collect();
        let connections = connect(&specs, &names, &mut InputSources::default())?;
        let declared: Vec<String> = declared.iter().map(|d| d.to_string()).collect();
        let order = gauss_seidel_order(&names, &declared, &connections)?;
        Ok(order.iter().map(|&i| instances[i]).collect())
    }

    #[test]
    fn sources_step_before_the_instances_they_feed() {
        assert_eq!(order(&[], &["c.y -> b.u", "b.y -> a.u"]).unwrap(), ["c", "b", "a"]);
        assert_eq!(order(&[], &[]).unwrap(), ["a", "b", "c"]);
    }

    #[test]
    fn in_a_loop_the_instance_declared_first_goes_first() {
        assert_eq!(
            order(&[], &["a.y -> b.u", "b.y -> a.u", "c.no -> b.ni"]).unwrap(),
            ["c", "a", "b"]
        );
    }

    #[test]
    fn a_declared_order_names_every_instance_once() {
        assert_eq!(order(&["b", "c", "a"], &["a.y -> b.u"]).unwrap(), ["b", "c", "a"]);
        let error = |declared: &[&str]| order(declared, &[]).unwrap_err().to_string();
        assert_eq!(error(&["a", "b", "x"]), "order: no instance named 'x'");
        assert_eq!(error(&["a", "b", "a"]), "order: 'a' appears twice");
        assert_eq!(error(&["a", "b"]), "order: instance 'c' is missing");
    }
}
