//! The FMI 2.0 Co-Simulation functions, generic over the model. `export_fmu!` wraps each
//! in a `#[no_mangle] extern "C"` function of the standard's name and signature.
//!
//! Every function checks its pointer arguments and the state machine, runs its body under
//! `catch_unwind` (a panic answers `fmi2Fatal` with a log message and never unwinds into
//! C), and logs why it refused a call.

use crate::instance::{CallResult, Failure, Instance, Saved, State};
use crate::logger::{Logger, read_cstr};
use crate::model::Model;
use crate::types::*;
use crate::xml::guid;
use std::ffi::c_void;
use std::panic::{AssertUnwindSafe, catch_unwind};

use State::*;

// The states each function is allowed in (FMI 2.0, §4.2.4, table of allowed calls).
const ANY: &[State] = &[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
];
const INSTANTIATED: &[State] = &[Instantiated];
const INITIALIZATION: &[State] = &[InitializationMode];
const STEP_COMPLETE: &[State] = &[StepComplete];
const AFTER_STEP: &[State] = &[StepComplete, StepFailed];
const SET_ANY: &[State] = &[Instantiated, InitializationMode, StepComplete];
const GET_ANY: &[State] = &[InitializationMode, StepComplete, StepFailed, Terminated, Error];
const TERMINATE: &[State] = &[StepComplete, StepFailed];
const NOWHERE: &[State] = &[];

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `body` on the instance behind `c` if `function` is allowed in its state.
///
/// # Safety
/// `c` must be NULL or a pointer returned by `instantiate::<M>` and not yet freed.
unsafe fn with_instance<M: Model>(
    c: fmi2Component,
    function: &str,
    allowed: &[State],
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    if c.is_null() {
        return FMI2_ERROR;
    }
    let instance = unsafe { &mut *(c as *mut Instance<M>) };
    if instance.state() == Fatal {
        return FMI2_FATAL;
    }
    if !allowed.contains(&instance.state()) {
        instance.logger.status(
            FMI2_ERROR,
            &format!(
                "{function}: illegal call sequence: not allowed in state {:?}",
                instance.state()
            ),
        );
        return FMI2_ERROR;
    }
    match catch_unwind(AssertUnwindSafe(|| body(&mut *instance))) {
        Ok(Ok(status)) => status,
        Ok(Err(Failure::Refused(message))) => {
            instance.logger.status(FMI2_ERROR, &format!("{function}: {message}"));
            FMI2_ERROR
        }
        Ok(Err(Failure::ModelError(message))) => {
            instance.logger.status(FMI2_ERROR, &format!("{function}: {message}"));
            instance.saved.state = Error;
            FMI2_ERROR
        }
        Ok(Err(Failure::Discard(message))) => {
            instance.logger.status(FMI2_DISCARD, &format!("{function}: {message}"));
            instance.saved.state = StepFailed;
            FMI2_DISCARD
        }
        Err(payload) => {
            instance.saved.state = Fatal;
            instance.logger.status(
                FMI2_FATAL,
                &format!("{function}: internal error (panic): {}", panic_text(payload.as_ref())),
            );
            FMI2_FATAL
        }
    }
}

/// A slice from a C array; a NULL array is refused unless it is empty.
unsafe fn slice<'a, T>(ptr: *const T, len: usize) -> Result<&'a [T], Failure> {
    if len == 0 {
        Ok(&[])
    } else if ptr.is_null() {
        Err(Failure::Refused("NULL array with a non-zero length".into()))
    } else {
        Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
    }
}

unsafe fn slice_mut<'a, T>(ptr: *mut T, len: usize) -> Result<&'a mut [T], Failure> {
    if len == 0 {
        Ok(&mut [])
    } else if ptr.is_null() {
        Err(Failure::Refused("NULL array with a non-zero length".into()))
    } else {
        Ok(unsafe { std::slice::from_raw_parts_mut(ptr, len) })
    }
}

/// # Safety
/// Pointer arguments as in the FMI 2.0 standard.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    let callbacks = unsafe { *functions };
    let result = catch_unwind(AssertUnwindSafe(|| {
        let name = unsafe { read_cstr(instance_name) };
        let logger = Logger::new(&callbacks, name.as_deref().unwrap_or(""), logging_on != FMI2_FALSE);
        let refuse = |message: String| {
            logger.status(FMI2_ERROR, &format!("fmi2Instantiate: {message}"));
            std::ptr::null_mut()
        };
        if name.is_none() {
            return refuse("instanceName is NULL".into());
        }
        if fmu_type != FMI2_CO_SIMULATION {
            return refuse(format!(
                "{} implements Co-Simulation only (fmuType {fmu_type})",
                M::MODEL_IDENTIFIER
            ));
        }
        let expected = guid::<M>();
        match unsafe { read_cstr(fmu_guid) } {
            Some(given) if given == expected => {}
            given => {
                return refuse(format!(
                    "GUID {} does not match this FMU's {expected}: the modelDescription.xml belongs to another build",
                    given.as_deref().unwrap_or("NULL")
                ));
            }
        }
        let location = unsafe { read_cstr(resource_location) };
        logger.call(|| {
            format!(
                "fmi2Instantiate(fmuResourceLocation=\"{}\")",
                location.as_deref().unwrap_or("NULL")
            )
        });
        Box::into_raw(Box::new(Instance::<M>::new(logger))) as fmi2Component
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` must be NULL or come from `instantiate::<M>`; it is invalid afterwards.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    if !c.is_null() {
        let instance = unsafe { Box::from_raw(c as *mut Instance<M>) };
        instance.logger.call(|| "fmi2FreeInstance()".into());
        let _ = catch_unwind(AssertUnwindSafe(|| drop(instance)));
    }
}

/// # Safety
/// `c` from `instantiate::<M>`; `categories` an array of `n` C strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetDebugLogging", ANY, |inst| {
            let names: Vec<String> = slice(categories, n)?
                .iter()
                .map(|&p| {
                    read_cstr(p)
                        .map(|s| s.into_owned())
                        .ok_or(Failure::Refused("NULL category".into()))
                })
                .collect::<Result<_, _>>()?;
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            inst.logger
                .set_debug_logging(logging_on != FMI2_FALSE, &names)
                .map_err(Failure::Refused)?;
            Ok(FMI2_OK)
        })
    }
}

/// # Safety
/// `c` from `instantiate::<M>`.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: fmi2Boolean,
    stop_time: f64,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetupExperiment", INSTANTIATED, |inst| {
            inst.logger.call(|| format!("fmi2SetupExperiment(startTime={start_time}, stopTimeDefined={stop_time_defined}, stopTime={stop_time})"));
            inst.setup_experiment(start_time, (stop_time_defined != FMI2_FALSE).then_some(stop_time))
        })
    }
}

macro_rules! simple_call {
    ($(#[$doc:meta])* $name:ident, $fmi:literal, $allowed:expr, $method:ident) => {
        $(#[$doc])*
        /// # Safety
        /// `c` from `instantiate::<M>`.
        pub unsafe fn $name<M: Model>(c: fmi2Component) -> fmi2Status {
            unsafe {
                with_instance::<M>(c, $fmi, $allowed, |inst| {
                    inst.logger.call(|| concat!($fmi, "()").into());
                    inst.$method()
                })
            }
        }
    };
}

simple_call!(
    enter_initialization_mode,
    "fmi2EnterInitializationMode",
    INSTANTIATED,
    enter_initialization_mode
);
simple_call!(
    exit_initialization_mode,
    "fmi2ExitInitializationMode",
    INITIALIZATION,
    exit_initialization_mode
);
simple_call!(terminate, "fmi2Terminate", TERMINATE, terminate);
simple_call!(reset, "fmi2Reset", ANY, reset);

/// # Safety
/// `c` from `instantiate::<M>`.
pub unsafe fn do_step<M: Model>(c: fmi2Component, current: f64, step: f64, _no_set_prior: fmi2Boolean) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2DoStep", STEP_COMPLETE, |inst| {
            inst.logger
                .call(|| format!("fmi2DoStep(currentCommunicationPoint={current}, communicationStepSize={step})"));
            inst.do_step(current, step)
        })
    }
}

macro_rules! getter {
    ($name:ident, $fmi:literal, $t:ty, $method:ident) => {
        /// # Safety
        /// `c` from `instantiate::<M>`; arrays of `n` elements.
        pub unsafe fn $name<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            n: usize,
            values: *mut $t,
        ) -> fmi2Status {
            unsafe {
                with_instance::<M>(c, $fmi, GET_ANY, |inst| {
                    let (vr, values) = (slice(vr, n)?, slice_mut(values, n)?);
                    inst.$method(vr, values)?;
                    inst.logger
                        .call(|| format!(concat!($fmi, "(vr={:?}) -> {:?}"), vr, values));
                    Ok(FMI2_OK)
                })
            }
        }
    };
}

macro_rules! setter {
    ($name:ident, $fmi:literal, $t:ty, $method:ident) => {
        /// # Safety
        /// `c` from `instantiate::<M>`; arrays of `n` elements.
        pub unsafe fn $name<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            n: usize,
            values: *const $t,
        ) -> fmi2Status {
            unsafe {
                with_instance::<M>(c, $fmi, SET_ANY, |inst| {
                    let (vr, values) = (slice(vr, n)?, slice(values, n)?);
                    inst.logger
                        .call(|| format!(concat!($fmi, "(vr={:?}, values={:?})"), vr, values));
                    inst.$method(vr, values)
                })
            }
        }
    };
}

getter!(get_real, "fmi2GetReal", fmi2Real, get_reals);
getter!(get_integer, "fmi2GetInteger", fmi2Integer, get_integers);
getter!(get_boolean, "fmi2GetBoolean", fmi2Boolean, get_booleans);
setter!(set_real, "fmi2SetReal", fmi2Real, set_reals);
setter!(set_integer, "fmi2SetInteger", fmi2Integer, set_integers);
setter!(set_boolean, "fmi2SetBoolean", fmi2Boolean, set_booleans);

/// These models have no String variables: only empty requests succeed.
///
/// # Safety
/// `c` from `instantiate::<M>`.
pub unsafe fn no_strings<M: Model>(c: fmi2Component, function: &str, allowed: &[State], n: usize) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, function, allowed, |_| {
            if n == 0 {
                Ok(FMI2_OK)
            } else {
                Err(Failure::Refused("this FMU has no String variables".into()))
            }
        })
    }
}

pub fn get_string_states() -> &'static [State] {
    GET_ANY
}
pub fn set_string_states() -> &'static [State] {
    SET_ANY
}

/// A function this FMU does not provide (its capability flag says so): `fmi2Error`.
///
/// # Safety
/// `c` from `instantiate::<M>`.
pub unsafe fn unsupported<M: Model>(c: fmi2Component, function: &str, why: &str) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, function, ANY, |_| {
            Err(Failure::Refused(format!("not supported: {why}")))
        })
    }
}

/// `fmi2CancelStep`: only legal while an asynchronous step runs, which never happens here.
///
/// # Safety
/// `c` from `instantiate::<M>`.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2CancelStep", NOWHERE, |_| Ok(FMI2_OK)) }
}

/// # Safety
/// `c` from `instantiate::<M>`; `value` writable.
pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    function: &str,
    kind: fmi2StatusKind,
    value: *mut c_void,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, function, AFTER_STEP, |inst| {
            if value.is_null() {
                return Err(Failure::Refused("NULL value pointer".into()));
            }
            match (function, kind) {
                ("fmi2GetRealStatus", FMI2_LAST_SUCCESSFUL_TIME) => *(value as *mut f64) = inst.time(),
                ("fmi2GetBooleanStatus", FMI2_TERMINATED) => *(value as *mut fmi2Boolean) = FMI2_FALSE,
                _ => {
                    inst.logger.status(
                        FMI2_DISCARD,
                        &format!("{function}: status kind {kind} is not available: steps never run asynchronously"),
                    );
                    return Ok(FMI2_DISCARD);
                }
            }
            Ok(FMI2_OK)
        })
    }
}

/// An FMU state: a tag that identifies the model, then the saved instance.
#[repr(C)]
struct TaggedState<M: Model> {
    tag: u64,
    saved: Saved<M>,
}

fn state_tag<M: Model>() -> u64 {
    crate::xml::fnv1a(guid::<M>().as_bytes(), 0xcbf2_9ce4_8422_2325)
}

/// The saved instance behind a state pointer, if it belongs to this model.
unsafe fn saved_state<'a, M: Model>(state: fmi2FMUstate) -> Result<&'a mut TaggedState<M>, Failure> {
    if state.is_null() {
        return Err(Failure::Refused("NULL FMU state".into()));
    }
    // The tag is the first field of a repr(C) struct, so reading it is sound for any state
    // this layer made, whatever its model.
    if unsafe { *(state as *const u64) } != state_tag::<M>() {
        return Err(Failure::Refused(format!(
            "the FMU state was not made by {}",
            M::MODEL_IDENTIFIER
        )));
    }
    Ok(unsafe { &mut *(state as *mut TaggedState<M>) })
}

/// # Safety
/// `c` from `instantiate::<M>`; `state` writable.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2GetFMUstate", ANY, |inst| {
            if state.is_null() {
                return Err(Failure::Refused("NULL state pointer".into()));
            }
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(TaggedState {
                    tag: state_tag::<M>(),
                    saved: inst.saved.clone(),
                })) as fmi2FMUstate;
            } else {
                saved_state::<M>(*state)?.saved = inst.saved.clone();
            }
            Ok(FMI2_OK)
        })
    }
}

/// # Safety
/// `c` from `instantiate::<M>`; `state` from `get_fmu_state::<M>` or `deserialize_fmu_state::<M>`.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetFMUstate", ANY, |inst| {
            inst.saved = saved_state::<M>(state)?.saved.clone();
            Ok(FMI2_OK)
        })
    }
}

/// # Safety
/// `c` from `instantiate::<M>`; `*state` a state of this model or NULL; it is invalid afterwards.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2FreeFMUstate", ANY, |_| {
            if state.is_null() || (*state).is_null() {
                return Ok(FMI2_OK);
            }
            saved_state::<M>(*state)?;
            drop(Box::from_raw(*state as *mut TaggedState<M>));
            *state = std::ptr::null_mut();
            Ok(FMI2_OK)
        })
    }
}

/// The serialized form: the GUID first, so a state of another model or build is refused.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(bound = "")]
struct Serialized<M: Model> {
    guid: String,
    saved: Saved<M>,
}

fn serialize<M: Model>(saved: &Saved<M>) -> Result<Vec<u8>, Failure> {
    serde_json::to_vec(&Serialized {
        guid: guid::<M>(),
        saved: saved.clone(),
    })
    .map_err(|e| Failure::Refused(format!("cannot serialize the FMU state: {e}")))
}

/// # Safety
/// `c` from `instantiate::<M>`; `state` a state of this model; `size` writable.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SerializedFMUstateSize", ANY, |_| {
            if size.is_null() {
                return Err(Failure::Refused("NULL size pointer".into()));
            }
            *size = serialize(&saved_state::<M>(state)?.saved)?.len();
            Ok(FMI2_OK)
        })
    }
}

/// # Safety
/// `c` from `instantiate::<M>`; `state` a state of this model; `bytes` writable for `size`.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SerializeFMUstate", ANY, |_| {
            let data = serialize(&saved_state::<M>(state)?.saved)?;
            if data.len() > size {
                return Err(Failure::Refused(format!(
                    "buffer of {size} bytes is too small: {} needed",
                    data.len()
                )));
            }
            slice_mut(bytes as *mut u8, data.len())?.copy_from_slice(&data);
            Ok(FMI2_OK)
        })
    }
}

/// # Safety
/// `c` from `instantiate::<M>`; `bytes` readable for `size`; `state` writable.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2DeSerializeFMUstate", ANY, |_| {
            if state.is_null() {
                return Err(Failure::Refused("NULL state pointer".into()));
            }
            let data = slice(bytes as *const u8, size)?;
            let parsed: Serialized<M> = serde_json::from_slice(data)
                .map_err(|e| Failure::Refused(format!("not a serialized state of {}: {e}", M::MODEL_IDENTIFIER)))?;
            if parsed.guid != guid::<M>() {
                return Err(Failure::Refused(format!(
                    "serialized state has GUID {}, this FMU is {}",
                    parsed.guid,
                    guid::<M>()
                )));
            }
            if !(*state).is_null() {
                saved_state::<M>(*state)?;
                drop(Box::from_raw(*state as *mut TaggedState<M>));
            }
            *state = Box::into_raw(Box::new(TaggedState {
                tag: state_tag::<M>(),
                saved: parsed.saved,
            })) as fmi2FMUstate;
            Ok(FMI2_OK)
        })
    }
}

/// Copies `text` into a caller's buffer (NUL-terminated) and returns the size it needs.
///
/// # Safety
/// `buffer` NULL or writable for `capacity` bytes.
pub unsafe fn copy_text(text: &str, buffer: *mut u8, capacity: usize) -> usize {
    let needed = text.len() + 1;
    if !buffer.is_null() && capacity >= needed {
        let out = unsafe { std::slice::from_raw_parts_mut(buffer, needed) };
        out[..text.len()].copy_from_slice(text.as_bytes());
        out[text.len()] = 0;
    }
    needed
}
