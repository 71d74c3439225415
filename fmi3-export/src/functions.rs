//! The handlers of the FMI 3.0 functions: `extern "C"`, generic over the model, with the
//! standard's signatures, one per row of [`fmi3_functions!`](crate::fmi3_functions).
//! `export_fmu!` exports each under its C name; the test caller takes them as function
//! pointers for in-process tests.
//!
//! They are thin: the state machine, the checks of value references and values, the step,
//! the FMU state and the caught panics are the FMI 2.0 layer's ([`with_instance`] runs every
//! call, and FMI 2.0 and 3.0 number their statuses alike), so a refusal that both versions
//! make is worded the same. What is FMI 3.0's own is here: the instantiate functions, the
//! start and stop time given to `fmi3EnterInitializationMode`, `nValues`, the `time`
//! variable, `fmi3DoStep`'s out-arguments and the functions these FMUs refuse.

use crate::surface::CALLS;
use crate::types::*;
use crate::variables::{BooleanKind, Float64Kind, Int32Kind, Int64Kind};
use crate::xml::{TIME_VALUE_REFERENCE, model_description};
use crate::{FMI3, documentation};
use fmi2_export::functions::{
    admit, copy_text, debug_logging, drop_instance, refuse_instance, slice, slice_mut, with_instance,
};
use fmi2_export::instance::{Failure, State, Stepped};
use fmi2_export::logger::read_cstr;
use fmi2_export::quiet_panic::catch_quietly;
use fmi2_export::surface::Call;
use fmi2_export::variables::ValueKind;
use fmi2_export::{Instance, Logger, Model};

pub use crate::fmu_state::{
    deserialize_fmu_state, free_fmu_state, get_fmu_state, serialize_fmu_state, serialized_fmu_state_size, set_fmu_state,
};

/// # Safety
/// None; `unsafe` only to share the signature of the table's other functions.
pub unsafe extern "C" fn get_version<M: Model>() -> *const std::ffi::c_char {
    c"3.0".as_ptr()
}

/// # Safety
/// `instance` from `instantiate_co_simulation::<M>`; `categories` an array of `ncategories` C strings.
pub unsafe extern "C" fn set_debug_logging<M: Model>(
    instance: fmi3Instance,
    logging_on: fmi3Boolean,
    ncategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    // SAFETY: `categories` keeps `debug_logging`'s contract (this function's).
    let body = |instance: &mut Instance<M>| unsafe { debug_logging(instance, logging_on, ncategories, categories) };
    // SAFETY: `instance` comes from `instantiate_co_simulation::<M>` (this function's contract).
    unsafe { with_instance::<M>(instance, &CALLS.set_debug_logging, body) }
}

/// `fmi3InstantiateCoSimulation`. Event Mode and early return may be asked for: a model
/// without a clock has no events, so it never enters Event Mode, and no step returns early.
/// A clocked model needs Event Mode (FMI 3.0: an FMU with clocks requires
/// `eventModeUsed`). The resource path may be NULL (these FMUs read no resources).
///
/// # Safety
/// Pointer arguments as in the FMI 3.0 standard.
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn instantiate_co_simulation<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    early_return_allowed: fmi3Boolean,
    _required_intermediate: *const fmi3ValueReference,
    _nrequired_intermediate: usize,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let result = catch_quietly(|| {
        // SAFETY: the string arguments are NULL or NUL-terminated (FMI contract).
        let (name, token, path) = unsafe { (read_cstr(instance_name), read_cstr(token), read_cstr(resource_path)) };
        let logger = Logger::fmi3(log_message, environment, name.as_deref().unwrap_or(""), logging_on);
        let call = CALLS.instantiate_co_simulation.name;
        if name.is_none() {
            return refuse_instance(&logger, call, "instanceName is NULL");
        }
        if let Some(clock) = &M::CLOCK
            && !event_mode_used
        {
            let why = format!(
                "eventModeUsed is false, but this FMU's samples run at the ticks of its input clock \"{}\", which need Event Mode (FMI 3.0: an FMU with clocks requires eventModeUsed = true)",
                clock.name
            );
            return refuse_instance(&logger, call, &why);
        }
        let trace = || {
            format!(
                "{call}(resourcePath=\"{}\", eventModeUsed={event_mode_used}, earlyReturnAllowed={early_return_allowed})",
                path.as_deref().unwrap_or("NULL")
            )
        };
        admit::<M>(logger, call, token.as_deref(), &FMI3, trace)
    });
    result.unwrap_or(std::ptr::null_mut())
}

/// Model Exchange and Scheduled Execution: logged through the tool's logger, then NULL.
fn not_instantiated(
    call: &Call,
    log_message: fmi3LogMessageCallback,
    environment: fmi3InstanceEnvironment,
    interface: &str,
) -> fmi3Instance {
    let logger = Logger::fmi3(log_message, environment, "", false);
    let why = format!("not supported: {interface} is not implemented: Co-Simulation only");
    let _ = catch_quietly(|| refuse_instance(&logger, call.name, &why));
    std::ptr::null_mut()
}

/// # Safety
/// None beyond the FMI contract: only `logMessage` and `instanceEnvironment` are used.
pub unsafe extern "C" fn instantiate_model_exchange<M: Model>(
    _instance_name: fmi3String,
    _token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    _logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    not_instantiated(
        &CALLS.instantiate_model_exchange,
        log_message,
        environment,
        "Model Exchange",
    )
}

/// # Safety
/// None beyond the FMI contract: only `logMessage` and `instanceEnvironment` are used.
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn instantiate_scheduled_execution<M: Model>(
    _instance_name: fmi3String,
    _token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    _logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    _clock_update: fmi3ClockUpdateCallback,
    _lock_preemption: fmi3LockPreemptionCallback,
    _unlock_preemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let call = &CALLS.instantiate_scheduled_execution;
    not_instantiated(call, log_message, environment, "Scheduled Execution")
}

/// # Safety
/// `instance` NULL or from `instantiate_co_simulation::<M>`; it is invalid afterwards.
pub unsafe extern "C" fn free_instance<M: Model>(instance: fmi3Instance) {
    // SAFETY: this function's contract is `drop_instance`'s.
    unsafe { drop_instance::<M>(instance, CALLS.free_instance.name) }
}

/// `fmi3EnterInitializationMode` takes the experiment FMI 2.0 gave `fmi2SetupExperiment`:
/// the times are checked as there, and a refused call leaves them as they were.
///
/// # Safety
/// `instance` from `instantiate_co_simulation::<M>`.
pub unsafe extern "C" fn enter_initialization_mode<M: Model>(
    instance: fmi3Instance,
    _tolerance_defined: fmi3Boolean,
    _tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    let body = |instance: &mut Instance<M>| {
        instance.logger.call(|| {
            format!("fmi3EnterInitializationMode(startTime={start_time}, stopTimeDefined={stop_time_defined}, stopTime={stop_time})")
        });
        let before = (instance.saved.start_time, instance.saved.time, instance.saved.stop_time);
        instance.setup_experiment(start_time, stop_time_defined.then_some(stop_time))?;
        instance.enter_initialization_mode().inspect_err(|_| {
            (instance.saved.start_time, instance.saved.time, instance.saved.stop_time) = before;
        })
    };
    // SAFETY: `instance` comes from `instantiate_co_simulation::<M>` (this function's contract).
    unsafe { with_instance::<M>(instance, &CALLS.enter_initialization_mode, body) }
}

/// A function of the instance alone, which calls the instance method of the same name.
macro_rules! instance_call {
    ($handler:ident) => {
        /// # Safety
        /// `instance` from `instantiate_co_simulation::<M>`.
        pub unsafe extern "C" fn $handler<M: Model>(instance: fmi3Instance) -> fmi3Status {
            let call = &CALLS.$handler;
            let body = |instance: &mut Instance<M>| {
                instance.logger.call(|| format!("{}()", call.name));
                instance.$handler()
            };
            // SAFETY: `instance` comes from `instantiate_co_simulation::<M>` (this function's contract).
            unsafe { with_instance::<M>(instance, call, body) }
        }
    };
}

/// `fmi3ExitInitializationMode`: Step Mode, or for a clocked model Event Mode (FMI 3.0 with
/// `eventModeUsed`), where the importer runs the ticks due at the start time.
///
/// # Safety
/// `instance` from `instantiate_co_simulation::<M>`.
pub unsafe extern "C" fn exit_initialization_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    let call = &CALLS.exit_initialization_mode;
    let body = |instance: &mut Instance<M>| {
        instance.logger.call(|| format!("{}()", call.name));
        let status = instance.exit_initialization_mode()?;
        if M::CLOCK.is_some() {
            instance.saved.state = State::EventMode;
        }
        Ok(status)
    };
    // SAFETY: `instance` comes from `instantiate_co_simulation::<M>` (this function's contract).
    unsafe { with_instance::<M>(instance, call, body) }
}

instance_call!(terminate);
instance_call!(reset);

/// Every variable here is a scalar: `nValues` must equal `nValueReferences`.
#[inline]
fn scalars(nvr: usize, nvalues: usize) -> Result<(), Failure> {
    if nvr == nvalues {
        Ok(())
    } else {
        Err(not_scalars(nvr, nvalues))
    }
}

#[cold]
fn not_scalars(nvr: usize, nvalues: usize) -> Failure {
    Failure::Refused(format!(
        "nValues {nvalues} differs from nValueReferences {nvr}: every variable of this FMU is a scalar"
    ))
}

/// The requested `Float64` values with `time` among them: the table's values in one get
/// (all or none, as any get), the time where it is asked for.
fn get_with_time<M: Model>(
    instance: &mut Instance<M>,
    vr: &[fmi3ValueReference],
    values: &mut [f64],
) -> Result<(), Failure> {
    let rows: Vec<fmi3ValueReference> = vr.iter().copied().filter(|&v| v != TIME_VALUE_REFERENCE).collect();
    let mut read = vec![0.0; rows.len()];
    instance.get_values::<Float64Kind>(&rows, &mut read)?;
    let mut read = read.into_iter();
    for (&v, value) in vr.iter().zip(values) {
        *value = if v == TIME_VALUE_REFERENCE {
            instance.time()
        } else {
            read.next().unwrap_or_default()
        };
    }
    Ok(())
}

/// A getter's read: the table's values of kind `K`.
fn read<M: Model, K: ValueKind>(
    instance: &mut Instance<M>,
    vr: &[fmi3ValueReference],
    values: &mut [K::Value],
) -> Result<(), Failure> {
    instance.get_values::<K>(vr, values).map(drop)
}

/// `fmi3GetFloat64`'s read: the table's Float64 variables and the independent variable
/// `time`.
fn read_float64<M: Model>(
    instance: &mut Instance<M>,
    vr: &[fmi3ValueReference],
    values: &mut [f64],
) -> Result<(), Failure> {
    if vr.contains(&TIME_VALUE_REFERENCE) {
        get_with_time(instance, vr, values)
    } else {
        read::<M, Float64Kind>(instance, vr, values)
    }
}

macro_rules! getter {
    ($handler:ident, $type:ty, $read:expr) => {
        /// # Safety
        /// `instance` from `instantiate_co_simulation::<M>`; `vr` of `nvr`, `values` of `nvalues` elements.
        pub unsafe extern "C" fn $handler<M: Model>(
            instance: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            values: *mut $type,
            nvalues: usize,
        ) -> fmi3Status {
            let call = &CALLS.$handler;
            let body = |instance: &mut Instance<M>| {
                scalars(nvr, nvalues)?;
                // SAFETY: both arrays hold `nvr` elements (this function's contract).
                let (vr, values) = unsafe { (slice(vr, nvr)?, slice_mut(values, nvr)?) };
                $read(instance, vr, values)?;
                instance
                    .logger
                    .call(|| format!("{}(vr={vr:?}) -> {values:?}", call.name));
                Ok(FMI3_OK)
            };
            // SAFETY: `instance` comes from `instantiate_co_simulation::<M>` (this function's contract).
            unsafe { with_instance::<M>(instance, call, body) }
        }
    };
}

macro_rules! setter {
    ($handler:ident, $type:ty, $kind:ty) => {
        /// # Safety
        /// `instance` from `instantiate_co_simulation::<M>`; `vr` of `nvr`, `values` of `nvalues` elements.
        pub unsafe extern "C" fn $handler<M: Model>(
            instance: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            values: *const $type,
            nvalues: usize,
        ) -> fmi3Status {
            let call = &CALLS.$handler;
            let body = |instance: &mut Instance<M>| {
                scalars(nvr, nvalues)?;
                // SAFETY: both arrays hold `nvr` elements (this function's contract).
                let (vr, values) = unsafe { (slice(vr, nvr)?, slice(values, nvr)?) };
                instance
                    .logger
                    .call(|| format!("{}(vr={vr:?}, values={values:?})", call.name));
                instance.set_values::<$kind>(vr, values)
            };
            // SAFETY: `instance` comes from `instantiate_co_simulation::<M>` (this function's contract).
            unsafe { with_instance::<M>(instance, call, body) }
        }
    };
}

getter!(get_float64, fmi3Float64, read_float64::<M>);
getter!(get_int32, fmi3Int32, read::<M, Int32Kind>);
getter!(get_int64, fmi3Int64, read::<M, Int64Kind>);
getter!(get_boolean, fmi3Boolean, read::<M, BooleanKind>);
setter!(set_float64, fmi3Float64, Float64Kind);
setter!(set_int32, fmi3Int32, Int32Kind);
setter!(set_int64, fmi3Int64, Int64Kind);
setter!(set_boolean, fmi3Boolean, BooleanKind);

/// These models have no String variables: only empty requests succeed.
///
/// # Safety
/// `instance` from `instantiate_co_simulation::<M>`.
unsafe fn no_strings<M: Model>(instance: fmi3Instance, call: &Call, nvr: usize, nvalues: usize) -> fmi3Status {
    let body = |_: &mut Instance<M>| {
        scalars(nvr, nvalues)?;
        if nvr == 0 {
            Ok(FMI3_OK)
        } else {
            Err(Failure::Refused("this FMU has no String variables".into()))
        }
    };
    // SAFETY: `instance` comes from `instantiate_co_simulation::<M>` (this function's contract).
    unsafe { with_instance::<M>(instance, call, body) }
}

/// # Safety
/// `instance` from `instantiate_co_simulation::<M>`.
pub unsafe extern "C" fn get_string<M: Model>(
    instance: fmi3Instance,
    _vr: *const fmi3ValueReference,
    nvr: usize,
    _values: *mut fmi3String,
    nvalues: usize,
) -> fmi3Status {
    // SAFETY: `instance` comes from `instantiate_co_simulation::<M>` (this function's contract).
    unsafe { no_strings::<M>(instance, &CALLS.get_string, nvr, nvalues) }
}

/// # Safety
/// `instance` from `instantiate_co_simulation::<M>`.
pub unsafe extern "C" fn set_string<M: Model>(
    instance: fmi3Instance,
    _vr: *const fmi3ValueReference,
    nvr: usize,
    _values: *const fmi3String,
    nvalues: usize,
) -> fmi3Status {
    // SAFETY: `instance` comes from `instantiate_co_simulation::<M>` (this function's contract).
    unsafe { no_strings::<M>(instance, &CALLS.set_string, nvr, nvalues) }
}

/// `fmi3DoStep`'s out-arguments, checked before the step so that a NULL one refuses the
/// call before anything happens.
struct StepResults<'a> {
    event_handling_needed: &'a mut fmi3Boolean,
    terminate_simulation: &'a mut fmi3Boolean,
    early_return: &'a mut fmi3Boolean,
    last_successful_time: &'a mut fmi3Float64,
}

impl StepResults<'_> {
    /// No events and no early return here; the simulation ends if the model asked so.
    fn write(self, terminate: bool, time: f64) {
        (*self.event_handling_needed, *self.early_return) = (false, false);
        *self.terminate_simulation = terminate;
        *self.last_successful_time = time;
    }
}

/// # Safety
/// Each pointer NULL or valid for a write.
#[inline]
unsafe fn step_results<'a>(
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> Result<StepResults<'a>, Failure> {
    // SAFETY: each non-NULL pointer is writable (this function's contract).
    unsafe {
        Ok(StepResults {
            event_handling_needed: out_argument(event_handling_needed, "eventHandlingNeeded")?,
            terminate_simulation: out_argument(terminate_simulation, "terminateSimulation")?,
            early_return: out_argument(early_return, "earlyReturn")?,
            last_successful_time: out_argument(last_successful_time, "lastSuccessfulTime")?,
        })
    }
}

/// An out-argument, or the refusal that names it when it is NULL.
///
/// # Safety
/// `pointer` NULL or valid for a write for `'a`.
#[inline]
pub(crate) unsafe fn out_argument<'a, T>(pointer: *mut T, what: &str) -> Result<&'a mut T, Failure> {
    // SAFETY: a non-NULL pointer is writable (this function's contract).
    unsafe { pointer.as_mut() }.ok_or_else(|| Failure::Refused(format!("NULL {what} pointer")))
}

/// `fmi3DoStep`: the FMI 2.0 layer's step. A model's request to stop (FMI 2.0: fmi2Discard
/// and a status query) is `terminateSimulation = true` with `fmi3OK`; a discarded step
/// answers `fmi3Discard` with the time it reached as `lastSuccessfulTime`.
///
/// # Safety
/// `instance` from `instantiate_co_simulation::<M>`; the out-pointers writable.
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn do_step<M: Model>(
    instance: fmi3Instance,
    current_communication_point: fmi3Float64,
    communication_step_size: fmi3Float64,
    _no_set_fmu_state_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    let (current, step) = (current_communication_point, communication_step_size);
    let body = |instance: &mut Instance<M>| {
        instance
            .logger
            .call(|| format!("fmi3DoStep(currentCommunicationPoint={current}, communicationStepSize={step})"));
        // SAFETY: the out-pointers are NULL or writable (this function's contract).
        let results = unsafe {
            step_results(
                event_handling_needed,
                terminate_simulation,
                early_return,
                last_successful_time,
            )
        }?;
        match instance.step(current, step) {
            Ok(Stepped::Completed) => results.write(false, instance.time()),
            Ok(Stepped::Terminated(message)) => {
                instance.logger.event(&format!("fmi3DoStep: {message}"));
                results.write(true, instance.time());
            }
            Err(discard @ Failure::Discard(_)) => {
                results.write(false, instance.time());
                return Err(discard);
            }
            Err(other) => return Err(other),
        }
        Ok(FMI3_OK)
    };
    // SAFETY: `instance` comes from `instantiate_co_simulation::<M>` (this function's contract).
    unsafe { with_instance::<M>(instance, &CALLS.do_step, body) }
}

/// A function these FMUs do not offer (the capability flags say so): `fmi3Error`, logged.
///
/// # Safety
/// `instance` NULL or from `instantiate_co_simulation::<M>`.
pub unsafe fn refuse<M: Model>(instance: fmi3Instance, call: &Call, why: &str) -> fmi3Status {
    let body = |_: &mut Instance<M>| Err(Failure::Refused(format!("not supported: {why}")));
    // SAFETY: `instance` comes from `instantiate_co_simulation::<M>` (this function's contract).
    unsafe { with_instance::<M>(instance, call, body) }
}

/// A refused function's reason for model `M`: the clocked model's own (`clocked`, if the
/// row has one) or the common one.
pub fn reason<M: Model>(why: &'static str, clocked: &[&'static str]) -> &'static str {
    match (&M::CLOCK, clocked) {
        (Some(_), [clocked_why]) => clocked_why,
        _ => why,
    }
}

/// The handlers of the table's `refused` rows, one per function, named after it.
pub mod refused {
    use super::*;

    macro_rules! refused_handlers {
        ([]
         offered { $($offered:tt)* }
         refused { $($name:ident: $typedef:ident = $why:literal $(/ $clocked_why:literal)? (instance: fmi3Instance $(, $argument:ident: $type:ty)*) -> $return:ty;)* }
         clocked { $($clocked:tt)* }) => {
            $(
                /// Answers `fmi3Error`: the reason is logged.
                ///
                /// # Safety
                /// `instance` NULL or from `instantiate_co_simulation::<M>`.
                #[allow(non_snake_case)]
                pub unsafe extern "C" fn $name<M: Model>(instance: fmi3Instance $(, $argument: $type)*) -> $return {
                    $(let _ = $argument;)*
                    // SAFETY: `instance` keeps `refuse`'s contract (this function's).
                    unsafe { refuse::<M>(instance, &CALLS.$name, reason::<M>($why, &[$($clocked_why)?])) }
                }
            )*
        };
    }

    crate::fmi3_functions!(refused_handlers);
}

/// `fmi3exportModelDescription` (not part of FMI): the generated modelDescription.xml.
///
/// # Safety
/// `buffer` NULL or writable for `capacity` bytes.
pub unsafe extern "C" fn export_model_description<M: Model>(buffer: *mut u8, capacity: usize) -> usize {
    // SAFETY: the arguments keep this function's contract, which is `copy_text`'s.
    unsafe { copy_text(&model_description::<M>(), buffer, capacity) }
}

/// `fmi3exportDocumentation` (not part of FMI): `documentation/index.html` around `prose`.
///
/// # Safety
/// `buffer` NULL or writable for `capacity` bytes.
pub unsafe fn export_documentation<M: Model>(prose: &str, buffer: *mut u8, capacity: usize) -> usize {
    // SAFETY: the arguments keep this function's contract, which is `copy_text`'s.
    unsafe { copy_text(&documentation::<M>(prose), buffer, capacity) }
}
