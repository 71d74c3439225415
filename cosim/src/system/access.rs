//! What a caller that steps the system itself needs besides [`System::advance`]: any
//! variable read or set by `instance.variable` between steps, and the whole system's state
//! (every FMU's, and the master's own) saved and restored. The Python package's `System`
//! is built on these; the stepping loop never uses them.

use super::System;
use super::layout::PortSet;
use super::start_values::set_number;
use crate::error::{Result, system};
use crate::instance::FmuInstance;
use crate::instance::FmuState;
use crate::signals::Source;
use fmi2_model_description::{Causality, ScalarVariable, VarType, Variability};
use system_description::Value;
use system_description::values::number_for;

/// A saved state: one FMU state per instance and the master's values and counters.
pub(super) struct SavedState {
    fmu_states: Vec<FmuState>,
    tick: u64,
    outputs: PortSet,
    inputs: PortSet,
    sources: Vec<Vec<Source>>,
    stepped: Vec<bool>,
    awaiting_first_outputs: bool,
}

/// A variable of one system resolved and checked by [`System::setter`].
pub struct Setter {
    instance: usize,
    variable: ScalarVariable,
    /// `set instance.variable`, the start of its error messages.
    context: String,
}

/// Which of a system's saved states: valid until [`System::free_state`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateId(usize);

impl System {
    /// The instance and variable of `instance.variable`.
    fn lookup(&self, name: &str, context: &str) -> Result<(usize, &ScalarVariable)> {
        let (instance, variable) = name
            .split_once('.')
            .ok_or_else(|| system(format!("{context}: \"{name}\" is not of the form instance.variable")))?;
        let position = self.instances.iter().position(|i| i.name == instance).ok_or_else(|| {
            let known: Vec<&str> = self.instances.iter().map(|i| i.name.as_str()).collect();
            system(format!(
                "{context}: no instance named '{instance}' (instances: {})",
                known.join(", ")
            ))
        })?;
        let fmu = &self.instances[position].fmu;
        let found = fmu.description.variable(variable).ok_or_else(|| {
            system(format!(
                "{context}: instance '{instance}' ({}) {}",
                fmu.name,
                fmu.description.missing_variable(variable)
            ))
        })?;
        if found.var_type == VarType::String {
            return Err(system(format!("{context}: String variables are not supported")));
        }
        Ok((position, found))
    }

    /// The current value of any variable (Integer, Enumeration and Boolean as numbers),
    /// asked of its FMU now.
    pub fn get(&mut self, name: &str) -> Result<f64> {
        let context = format!("get {name}");
        let (position, variable) = self.lookup(name, &context)?;
        let (vr, wire) = ([variable.value_reference], variable.var_type.wire());
        let time = self.time();
        let instance = &mut self.instances[position];
        match wire {
            VarType::Real => {
                let mut value = [0.0];
                instance.get_real(&vr, &mut value, time)?;
                Ok(value[0])
            }
            VarType::Integer => get_whole(instance, |i, v| i.get_integer(&vr, v, time)),
            _ => get_whole(instance, |i, v| i.get_boolean(&vr, v, time)),
        }
    }

    /// Sets an input that nothing in the system drives, or a parameter: any before
    /// [`System::initialize`], a tunable one after. The value must suit the variable's type.
    pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
        let setter = self.setter(name)?;
        self.set_with(&setter, value)
    }

    /// Resolves and checks `instance.variable` once for [`System::set_with`], for a caller
    /// that sets it at every step (an agent's command): the checks of [`System::set`].
    pub fn setter(&self, name: &str) -> Result<Setter> {
        let context = format!("set {name}");
        let (position, variable) = self.lookup(name, &context)?;
        let refuse = |why: String| Err(system(format!("{context}: {why}")));
        match variable.causality {
            Causality::Input if self.inputs.holds(position, variable) => {
                return refuse("the system sets this input at every step (a connection or a signal drives it)".into());
            }
            Causality::Input => {}
            Causality::Parameter if !self.initialized || variable.variability == Variability::Tunable => {}
            Causality::Parameter => {
                return refuse(format!(
                    "a {} parameter cannot change after initialization (only tunable ones can)",
                    variable.variability
                ));
            }
            other => return refuse(format!("only inputs and parameters can be set (causality {other})")),
        }
        Ok(Setter {
            instance: position,
            variable: variable.clone(),
            context,
        })
    }

    /// Sets the variable of a [`Setter`] of this system; allocates nothing unless it fails.
    pub fn set_with(&mut self, setter: &Setter, value: f64) -> Result<()> {
        let context = &setter.context;
        if !value.is_finite() {
            return Err(system(format!("{context}: {value} is not a finite number")));
        }
        let model = &self.instances[setter.instance].fmu.description;
        let number = number_for(model, &setter.variable, &Value::Number(value), context)?;
        let time = self.time();
        set_number(&mut self.instances[setter.instance], &setter.variable, number, time)
    }

    /// Saves every instance's FMU state and the master's own (time, exchanged values,
    /// signal positions); restore it with [`System::restore_state`].
    pub fn save_state(&mut self) -> Result<StateId> {
        let time = self.time();
        let mut fmu_states = Vec::with_capacity(self.instances.len());
        for instance in &mut self.instances {
            let mut state: FmuState = std::ptr::null_mut();
            if let Err(error) = instance.get_fmu_state(&mut state, time) {
                self.free_fmu_states(&mut fmu_states);
                return Err(error);
            }
            fmu_states.push(state);
        }
        self.saved.push(Some(SavedState {
            fmu_states,
            tick: self.tick,
            outputs: self.outputs.clone(),
            inputs: self.inputs.clone(),
            sources: self.sources(),
            stepped: self.stepped.clone(),
            awaiting_first_outputs: self.awaiting_first_outputs,
        }));
        Ok(StateId(self.saved.len() - 1))
    }

    /// Puts the system back where [`System::save_state`] found it; the state stays saved.
    pub fn restore_state(&mut self, id: StateId) -> Result<()> {
        let time = self.time();
        let saved = self.saved.get(id.0).and_then(Option::as_ref).ok_or_else(freed)?;
        for (instance, &state) in self.instances.iter_mut().zip(&saved.fmu_states) {
            instance.set_fmu_state(state, time)?;
        }
        self.tick = saved.tick;
        self.outputs = saved.outputs.clone();
        self.inputs = saved.inputs.clone();
        for (externals, sources) in self.externals_into.iter_mut().zip(&saved.sources) {
            for (external, source) in externals.iter_mut().zip(sources) {
                external.source = source.clone();
            }
        }
        self.stepped = saved.stepped.clone();
        self.awaiting_first_outputs = saved.awaiting_first_outputs;
        Ok(())
    }

    /// Frees a saved state's FMU states; the id is no longer valid.
    pub fn free_state(&mut self, id: StateId) -> Result<()> {
        let mut saved = self.saved.get_mut(id.0).and_then(Option::take).ok_or_else(freed)?;
        self.free_fmu_states(&mut saved.fmu_states);
        Ok(())
    }

    fn sources(&self) -> Vec<Vec<Source>> {
        let of = |externals: &Vec<super::External>| externals.iter().map(|e| e.source.clone()).collect();
        self.externals_into.iter().map(of).collect()
    }

    /// Frees FMU states, one per instance in order (errors are logged: nothing to undo).
    fn free_fmu_states(&mut self, states: &mut [FmuState]) {
        for (instance, state) in self.instances.iter_mut().zip(states) {
            if let Err(error) = instance.free_fmu_state(state) {
                log::warn!("{error}");
            }
        }
    }

    /// Frees every saved state (the instances free theirs before they go).
    pub(super) fn free_saved_states(&mut self) {
        for mut saved in std::mem::take(&mut self.saved).into_iter().flatten() {
            self.free_fmu_states(&mut saved.fmu_states);
        }
    }
}

fn freed() -> crate::Error {
    system("restore_state: that state was freed or belongs to another system")
}

/// An Integer or Boolean read as a number.
fn get_whole(instance: &mut FmuInstance, get: impl FnOnce(&mut FmuInstance, &mut [i32]) -> Result<()>) -> Result<f64> {
    let mut value = [0];
    get(instance, &mut value)?;
    Ok(f64::from(value[0]))
}
