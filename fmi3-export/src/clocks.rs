//! Event Mode and the input clock of a clocked model ([`fmi2_export::Clocked`]): the
//! handlers of the table's `clocked` section. For a model without a clock each answers
//! `fmi3Error` in every state with its reason (`UNCLOCKED_REFUSALS`), as a refused
//! function does.
//!
//! The clock is periodic and `fixed` without `intervalDecimal`: in Initialization Mode the
//! importer asks [`get_interval_decimal`] and [`get_shift_decimal`] (both the model's
//! sample period: the first tick falls one period after the start, as the unclocked
//! model's first sample). At each tick it enters Event Mode ([`enter_event_mode`]),
//! activates the clock ([`set_clock`]), sets the inputs, and [`update_discrete_states`]
//! runs the sample; the outputs are then read and [`enter_step_mode`] returns to stepping,
//! where `fmi3DoStep` only advances time. Reads and writes of clocked variables outside
//! their clock's activation are not refused: a value set between ticks is read at the next
//! one, an output read between ticks is the last tick's.

use crate::functions::{out_argument, refuse};
use crate::surface::{CALLS, UNCLOCKED_REFUSALS};
use crate::types::*;
use crate::xml::CLOCK_VALUE_REFERENCE;
use fmi2_export::functions::{slice, slice_mut, with_instance};
use fmi2_export::instance::{CallResult, Failure, State};
use fmi2_export::surface::{Call, StateSet};
use fmi2_export::{Instance, Model, StepError};

/// `fmi3IntervalUnchanged` and `fmi3IntervalChanged` of `fmi3IntervalQualifier`.
const INTERVAL_UNCHANGED: fmi3IntervalQualifier = 1;
const INTERVAL_CHANGED: fmi3IntervalQualifier = 2;

/// Runs `body` for a clocked model; any other model answers `fmi3Error` with the row's
/// reason, in every state.
///
/// # Safety
/// `instance` NULL or from `instantiate_co_simulation::<M>`.
unsafe fn with_clocked<M: Model>(
    instance: fmi3Instance,
    call: &Call,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi3Status {
    if M::CLOCK.is_none() {
        let why = UNCLOCKED_REFUSALS
            .iter()
            .find(|(name, _)| *name == call.name)
            .map_or("", |(_, why)| why);
        let anywhere = Call {
            name: call.name,
            allowed: StateSet::new([true; 7]),
        };
        // SAFETY: `instance` keeps `refuse`'s contract (this function's).
        return unsafe { refuse::<M>(instance, &anywhere, why) };
    }
    // SAFETY: `instance` comes from `instantiate_co_simulation::<M>` (this function's contract).
    unsafe { with_instance::<M>(instance, call, body) }
}

/// Every value reference of a clock call must be the clock's.
fn check_clock_references<M: Model>(vrs: &[fmi3ValueReference]) -> Result<(), Failure> {
    let clock = M::CLOCK.as_ref().map_or("", |clock| clock.name);
    match vrs.iter().find(|&&vr| vr != CLOCK_VALUE_REFERENCE) {
        None => Ok(()),
        Some(vr) => Err(Failure::Refused(format!(
            "value reference {vr} is not a clock: this FMU's one clock is \"{clock}\", value reference {CLOCK_VALUE_REFERENCE}"
        ))),
    }
}

/// `fmi3EnterEventMode`, from Step Mode: the importer is at a tick.
///
/// # Safety
/// `instance` NULL or from `instantiate_co_simulation::<M>`.
pub unsafe extern "C" fn enter_event_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    let call = &CALLS.enter_event_mode;
    let body = |instance: &mut Instance<M>| {
        instance.logger.call(|| format!("{}()", call.name));
        instance.saved.state = State::EventMode;
        Ok(FMI3_OK)
    };
    // SAFETY: this function's contract is `with_clocked`'s.
    unsafe { with_clocked::<M>(instance, call, body) }
}

/// `fmi3EnterStepMode`: back to stepping; an activation whose tick did not run is dropped.
///
/// # Safety
/// `instance` NULL or from `instantiate_co_simulation::<M>`.
pub unsafe extern "C" fn enter_step_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    let call = &CALLS.enter_step_mode;
    let body = |instance: &mut Instance<M>| {
        instance.logger.call(|| format!("{}()", call.name));
        instance.saved.clock_active = false;
        instance.saved.state = State::StepComplete;
        Ok(FMI3_OK)
    };
    // SAFETY: this function's contract is `with_clocked`'s.
    unsafe { with_clocked::<M>(instance, call, body) }
}

/// `fmi3SetClock` in Event Mode: `true` activates the clock, so that the next
/// `fmi3UpdateDiscreteStates` runs its tick; `false` takes the activation back.
///
/// # Safety
/// `instance` NULL or from `instantiate_co_simulation::<M>`; `vr` and `values` of `nvr`
/// elements.
pub unsafe extern "C" fn set_clock<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Clock,
) -> fmi3Status {
    let call = &CALLS.set_clock;
    let body = |instance: &mut Instance<M>| {
        // SAFETY: both arrays hold `nvr` elements (this function's contract).
        let (vr, values) = unsafe { (slice(vr, nvr)?, slice(values, nvr)?) };
        instance
            .logger
            .call(|| format!("{}(vr={vr:?}, values={values:?})", call.name));
        check_clock_references::<M>(vr)?;
        if let Some(&active) = values.last() {
            instance.saved.clock_active = active;
        }
        Ok(FMI3_OK)
    };
    // SAFETY: this function's contract is `with_clocked`'s.
    unsafe { with_clocked::<M>(instance, call, body) }
}

/// `fmi3UpdateDiscreteStates`' out-arguments.
struct Updated<'a> {
    discrete_states_need_update: &'a mut fmi3Boolean,
    terminate_simulation: &'a mut fmi3Boolean,
    nominals_changed: &'a mut fmi3Boolean,
    values_changed: &'a mut fmi3Boolean,
    next_event_time_defined: &'a mut fmi3Boolean,
    next_event_time: &'a mut fmi3Float64,
}

impl Updated<'_> {
    /// One pass settles everything; there are no continuous states and no time events
    /// besides the clock's ticks, which the importer schedules itself.
    fn write(self, terminate: bool) {
        *self.discrete_states_need_update = false;
        *self.terminate_simulation = terminate;
        (*self.nominals_changed, *self.values_changed) = (false, false);
        (*self.next_event_time_defined, *self.next_event_time) = (false, 0.0);
    }
}

/// Runs the tick if the clock is active (once per activation); whether the model asks to
/// end the simulation.
fn run_tick<M: Model>(instance: &mut Instance<M>) -> Result<bool, Failure> {
    let Some(clock) = &M::CLOCK else {
        return Ok(false);
    };
    if !std::mem::take(&mut instance.saved.clock_active) {
        return Ok(false);
    }
    match (clock.tick)(&mut instance.saved.model, &instance.logger) {
        Ok(()) => Ok(false),
        Err(StepError::Terminate(message)) => {
            instance.logger.event(&format!("fmi3UpdateDiscreteStates: {message}"));
            instance.saved.terminated = true;
            Ok(true)
        }
        Err(StepError::Discard(message) | StepError::Error(message)) => Err(Failure::ModelError(message)),
    }
}

/// `fmi3UpdateDiscreteStates` in Event Mode: the tick of an activated clock.
///
/// # Safety
/// `instance` NULL or from `instantiate_co_simulation::<M>`; each out-pointer NULL or
/// writable.
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn update_discrete_states<M: Model>(
    instance: fmi3Instance,
    discrete_states_need_update: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_event_time_defined: *mut fmi3Boolean,
    next_event_time: *mut fmi3Float64,
) -> fmi3Status {
    let call = &CALLS.update_discrete_states;
    let body = |instance: &mut Instance<M>| {
        instance.logger.call(|| format!("{}()", call.name));
        // SAFETY: each non-NULL pointer is writable (this function's contract).
        let updated = unsafe {
            Updated {
                discrete_states_need_update: out_argument(discrete_states_need_update, "discreteStatesNeedUpdate")?,
                terminate_simulation: out_argument(terminate_simulation, "terminateSimulation")?,
                nominals_changed: out_argument(nominals_changed, "nominalsOfContinuousStatesChanged")?,
                values_changed: out_argument(values_changed, "valuesOfContinuousStatesChanged")?,
                next_event_time_defined: out_argument(next_event_time_defined, "nextEventTimeDefined")?,
                next_event_time: out_argument(next_event_time, "nextEventTime")?,
            }
        };
        updated.write(run_tick(instance)?);
        Ok(FMI3_OK)
    };
    // SAFETY: this function's contract is `with_clocked`'s.
    unsafe { with_clocked::<M>(instance, call, body) }
}

/// The clock's period for each value reference (all the clock's) into `out`.
fn periods<M: Model>(instance: &Instance<M>, vr: &[fmi3ValueReference], out: &mut [f64]) -> Result<(), Failure> {
    check_clock_references::<M>(vr)?;
    let period = M::CLOCK
        .as_ref()
        .map_or(0.0, |clock| (clock.period)(&instance.saved.model));
    out.fill(period);
    Ok(())
}

/// `fmi3GetIntervalDecimal`: the sample period; "changed" in Initialization Mode (where the
/// importer learns it), "unchanged" at the ticks.
///
/// # Safety
/// `instance` NULL or from `instantiate_co_simulation::<M>`; the arrays of `nvr` elements.
pub unsafe extern "C" fn get_interval_decimal<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    intervals: *mut fmi3Float64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    let call = &CALLS.get_interval_decimal;
    let body = |instance: &mut Instance<M>| {
        // SAFETY: the arrays hold `nvr` elements (this function's contract).
        let (vr, intervals, qualifiers) =
            unsafe { (slice(vr, nvr)?, slice_mut(intervals, nvr)?, slice_mut(qualifiers, nvr)?) };
        periods(instance, vr, intervals)?;
        let initializing = instance.state() == State::InitializationMode;
        qualifiers.fill(if initializing {
            INTERVAL_CHANGED
        } else {
            INTERVAL_UNCHANGED
        });
        instance
            .logger
            .call(|| format!("{}(vr={vr:?}) -> {intervals:?}, {qualifiers:?}", call.name));
        Ok(FMI3_OK)
    };
    // SAFETY: this function's contract is `with_clocked`'s.
    unsafe { with_clocked::<M>(instance, call, body) }
}

/// `fmi3GetShiftDecimal`: the first tick is one period after the start time.
///
/// # Safety
/// `instance` NULL or from `instantiate_co_simulation::<M>`; the arrays of `nvr` elements.
pub unsafe extern "C" fn get_shift_decimal<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    shifts: *mut fmi3Float64,
) -> fmi3Status {
    let call = &CALLS.get_shift_decimal;
    let body = |instance: &mut Instance<M>| {
        // SAFETY: the arrays hold `nvr` elements (this function's contract).
        let (vr, shifts) = unsafe { (slice(vr, nvr)?, slice_mut(shifts, nvr)?) };
        periods(instance, vr, shifts)?;
        instance
            .logger
            .call(|| format!("{}(vr={vr:?}) -> {shifts:?}", call.name));
        Ok(FMI3_OK)
    };
    // SAFETY: this function's contract is `with_clocked`'s.
    unsafe { with_clocked::<M>(instance, call, body) }
}
