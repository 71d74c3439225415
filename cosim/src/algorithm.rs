//! The fixed-step stepping loop. Exact order of calls (docs/master.md explains it):
//!
//! Initialization (both algorithms): `fmi2SetupExperiment(start, stop)`,
//! `fmi2EnterInitializationMode`; then one pass over the instances in stepping order, each
//! getting its inputs set (connections from the outputs read so far, outside inputs at the
//! start time) and its outputs read; `fmi2ExitInitializationMode` for all; every output
//! read again; the row at the start time is recorded.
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

use crate::description::Algorithm;
use crate::error::{Error, Result};
use crate::recorder::{Observer, Row};
use crate::system::System;
use fmi2_model_description::VarType;

impl System {
    /// Copies links and outside inputs into instance `i`'s set arrays and sets them.
    #[inline]
    fn set_inputs(&mut self, i: usize, time: f64) -> Result<()> {
        for link in &self.links_into[i] {
            match link.wire {
                VarType::Real => self.set_real.values[link.to] = self.get_real.values[link.from],
                VarType::Integer => self.set_int.values[link.to] = self.get_int.values[link.from],
                _ => self.set_bool.values[link.to] = self.get_bool.values[link.from],
            }
        }
        for external in &mut self.externals_into[i] {
            let value = external.source.at(time);
            match external.slot.wire {
                VarType::Real => self.set_real.values[external.slot.index] = value,
                VarType::Integer => self.set_int.values[external.slot.index] = value.round() as i32,
                _ => self.set_bool.values[external.slot.index] = i32::from(value != 0.0),
            }
        }
        let instance = &mut self.instances[i];
        let r = self.set_real.ranges[i].clone();
        instance.set_real(&self.set_real.vrs[r.clone()], &self.set_real.values[r], time)?;
        let r = self.set_int.ranges[i].clone();
        instance.set_integer(&self.set_int.vrs[r.clone()], &self.set_int.values[r], time)?;
        let r = self.set_bool.ranges[i].clone();
        instance.set_boolean(&self.set_bool.vrs[r.clone()], &self.set_bool.values[r], time)
    }

    #[inline]
    fn get_outputs(&mut self, i: usize, time: f64) -> Result<()> {
        let instance = &mut self.instances[i];
        let r = self.get_real.ranges[i].clone();
        instance.get_real(&self.get_real.vrs[r.clone()], &mut self.get_real.values[r], time)?;
        let r = self.get_int.ranges[i].clone();
        instance.get_integer(&self.get_int.vrs[r.clone()], &mut self.get_int.values[r], time)?;
        let r = self.get_bool.ranges[i].clone();
        instance.get_boolean(&self.get_bool.vrs[r.clone()], &mut self.get_bool.values[r], time)
    }

    /// Runs the initialization sequence; afterwards the outputs at the start time are known.
    pub fn initialize(&mut self) -> Result<()> {
        let (start, stop) = (self.start_time, self.stop_time);
        for instance in &mut self.instances {
            instance.setup_experiment(start, Some(stop))?;
        }
        for instance in &mut self.instances {
            instance.enter_initialization_mode(start)?;
        }
        for p in 0..self.order.len() {
            let i = self.order[p];
            self.set_inputs(i, start)?;
            self.get_outputs(i, start)?;
        }
        for instance in &mut self.instances {
            instance.exit_initialization_mode(start)?;
        }
        for i in 0..self.instances.len() {
            self.get_outputs(i, start)?;
        }
        self.initialized = true;
        Ok(())
    }

    /// One base step, from `tick` to `tick + 1`.
    pub fn step(&mut self) -> Result<()> {
        let k = self.tick;
        let t = self.time_at(k);
        match self.algorithm {
            Algorithm::Jacobi => {
                for p in 0..self.order.len() {
                    let i = self.order[p];
                    let m = self.multiples[i];
                    if k.is_multiple_of(m) {
                        self.set_inputs(i, t)?;
                        self.instances[i].do_step(t, m as f64 * self.step_size)?;
                    }
                }
                let end = self.time_at(k + 1);
                for p in 0..self.order.len() {
                    let i = self.order[p];
                    if (k + 1).is_multiple_of(self.multiples[i]) {
                        self.get_outputs(i, end)?;
                    }
                }
            }
            Algorithm::GaussSeidel => {
                for p in 0..self.order.len() {
                    let i = self.order[p];
                    let m = self.multiples[i];
                    if k.is_multiple_of(m) {
                        self.set_inputs(i, t)?;
                        self.instances[i].do_step(t, m as f64 * self.step_size)?;
                        let end = self.time_at(k + m);
                        self.get_outputs(i, end)?;
                    }
                }
            }
        }
        self.tick = k + 1;
        Ok(())
    }

    fn row(&self) -> Row<'_> {
        Row {
            real: &self.get_real.values,
            int: &self.get_int.values,
            boolean: &self.get_bool.values,
        }
    }

    /// Initializes (if not yet), steps to the stop time, records every `decimation` steps,
    /// and terminates. On a failure the other instances are terminated, the observers
    /// finish (so every row computed so far is kept) and the error names the instance.
    pub fn run(&mut self, observers: &mut [&mut dyn Observer]) -> Result<RunStats> {
        let started = std::time::Instant::now();
        let result = self.run_inner(observers);
        let end = self.time();
        for instance in &mut self.instances {
            let terminated = instance.terminate(end);
            if result.is_ok() {
                terminated?;
            }
        }
        for observer in observers.iter_mut() {
            let finished = observer.finish();
            if result.is_ok() {
                finished?;
            }
        }
        result?;
        Ok(RunStats {
            steps: self.tick,
            final_time: self.time(),
            seconds: started.elapsed().as_secs_f64(),
        })
    }

    fn run_inner(&mut self, observers: &mut [&mut dyn Observer]) -> Result<()> {
        for observer in observers.iter_mut() {
            observer.start(&self.columns)?;
        }
        if !self.initialized {
            self.initialize()?;
        }
        let time = self.time();
        for observer in observers.iter_mut() {
            observer.record(time, &self.columns, self.row())?;
        }
        while self.tick < self.steps {
            self.step()?;
            if self.tick.is_multiple_of(self.decimation) {
                let time = self.time();
                for observer in observers.iter_mut() {
                    observer.record(time, &self.columns, self.row())?;
                }
            }
            if self.tick.is_multiple_of(1024) {
                for observer in observers.iter_mut() {
                    observer.progress(self.tick, self.steps);
                }
                if crate::interrupt::requested() {
                    return Err(Error::Interrupted { time: self.time() });
                }
            }
        }
        Ok(())
    }
}

/// What a run did, for reports and benchmarks.
#[derive(Clone, Copy, Debug)]
pub struct RunStats {
    pub steps: u64,
    pub final_time: f64,
    pub seconds: f64,
}
