//! The handlers of the FMI 2.0 Co-Simulation functions: `extern "C"`, generic over the
//! model, with the standard's signatures, one per row of
//! [`fmi2_functions!`](crate::fmi2_functions). `export_fmu!` exports each under its C
//! name; the test caller takes them as function pointers for in-process tests.
//!
//! Every handler checks its pointer arguments and the state machine, runs its body under
//! `catch_unwind` (a panic answers `fmi2Fatal` with a log message, never unwinds into C
//! and prints nothing on the host's stderr: [`quiet_panic`](crate::quiet_panic)), and logs
//! why it refused a call.

use crate::instance::{CallResult, Dialect, FMI2, Failure, Instance};
use crate::logger::{Logger, read_cstr};
use crate::model::Model;
use crate::quiet_panic::catch_quietly;
use crate::surface::{CALLS, Call};
use crate::types::*;
use crate::variables::{BooleanKind, IntegerKind, RealKind};
use crate::xml::{documentation, guid, model_description};

pub use crate::fmu_state::{
    deserialize_fmu_state, free_fmu_state, get_fmu_state, serialize_fmu_state, serialized_fmu_state_size, set_fmu_state,
};

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|text| text.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `body` on the instance behind `component` if `call` is allowed in its state. The
/// FMI 3.0 layer runs its calls through it too: both versions number their statuses alike.
///
/// # Safety
/// `component` must be NULL or a pointer to a live `Instance<M>` (made by `instantiate::<M>`
/// or the FMI 3.0 layer's instantiate) and not yet freed.
pub unsafe fn with_instance<M: Model>(
    component: fmi2Component,
    call: &Call,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    // SAFETY: a non-NULL component is a live `Instance<M>` (this function's contract).
    let Some(instance) = (unsafe { component.cast::<Instance<M>>().as_mut() }) else {
        return FMI2_ERROR;
    };
    let function = call.name;
    if instance.state() == crate::State::Fatal {
        return FMI2_FATAL;
    }
    if !call.allowed.contains(instance.state()) {
        instance.logger.status(
            FMI2_ERROR,
            &format!(
                "{function}: illegal call sequence: not allowed in state {}",
                instance.state_name()
            ),
        );
        return FMI2_ERROR;
    }
    match catch_quietly(|| body(&mut *instance)) {
        Ok(Ok(status)) => status,
        Ok(Err(Failure::Refused(message))) => {
            instance.logger.status(FMI2_ERROR, &format!("{function}: {message}"));
            FMI2_ERROR
        }
        Ok(Err(Failure::ModelError(message))) => {
            instance.logger.status(FMI2_ERROR, &format!("{function}: {message}"));
            instance.saved.state = crate::State::Error;
            FMI2_ERROR
        }
        Ok(Err(Failure::Discard(message))) => {
            instance.logger.status(FMI2_DISCARD, &format!("{function}: {message}"));
            instance.saved.state = crate::State::StepFailed;
            FMI2_DISCARD
        }
        Err(payload) => {
            instance.saved.state = crate::State::Fatal;
            instance.logger.status(
                FMI2_FATAL,
                &format!("{function}: internal error (panic): {}", panic_text(payload.as_ref())),
            );
            FMI2_FATAL
        }
    }
}

/// A slice from a C array; a NULL array is refused unless it is empty.
///
/// # Safety
/// A non-NULL `pointer` must point to `length` readable elements.
pub unsafe fn slice<'a, T>(pointer: *const T, length: usize) -> Result<&'a [T], Failure> {
    if length == 0 {
        Ok(&[])
    } else if pointer.is_null() {
        Err(Failure::Refused("NULL array with a non-zero length".into()))
    } else {
        // SAFETY: non-NULL, and `length` elements are readable (this function's contract).
        Ok(unsafe { std::slice::from_raw_parts(pointer, length) })
    }
}

/// # Safety
/// A non-NULL `pointer` must point to `length` writable elements.
pub unsafe fn slice_mut<'a, T>(pointer: *mut T, length: usize) -> Result<&'a mut [T], Failure> {
    if length == 0 {
        Ok(&mut [])
    } else if pointer.is_null() {
        Err(Failure::Refused("NULL array with a non-zero length".into()))
    } else {
        // SAFETY: non-NULL, and `length` elements are writable (this function's contract).
        Ok(unsafe { std::slice::from_raw_parts_mut(pointer, length) })
    }
}

/// # Safety
/// None; `unsafe` only to share the signature of the table's other functions.
pub unsafe extern "C" fn get_types_platform<M: Model>() -> fmi2String {
    c"default".as_ptr()
}

/// # Safety
/// None; `unsafe` only to share the signature of the table's other functions.
pub unsafe extern "C" fn get_version<M: Model>() -> fmi2String {
    c"2.0".as_ptr()
}

/// # Safety
/// Pointer arguments as in the FMI 2.0 standard.
pub unsafe extern "C" fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: a non-NULL `functions` points to the tool's callback struct (FMI contract).
    let Some(callbacks) = (unsafe { functions.as_ref() }).copied() else {
        return std::ptr::null_mut();
    };
    let result = catch_quietly(|| {
        // SAFETY: the string arguments are NULL or NUL-terminated (FMI contract).
        let (name, given_guid, location) = unsafe {
            (
                read_cstr(instance_name),
                read_cstr(fmu_guid),
                read_cstr(resource_location),
            )
        };
        let logger = Logger::new(&callbacks, name.as_deref().unwrap_or(""), logging_on != FMI2_FALSE);
        let call = CALLS.instantiate.name;
        if name.is_none() {
            return refuse_instance(&logger, call, "instanceName is NULL");
        }
        if fmu_type != FMI2_CO_SIMULATION {
            let why = format!(
                "{} implements Co-Simulation only (fmuType {fmu_type})",
                M::MODEL_IDENTIFIER
            );
            return refuse_instance(&logger, call, &why);
        }
        let trace = || {
            format!(
                "{call}(fmuResourceLocation=\"{}\")",
                location.as_deref().unwrap_or("NULL")
            )
        };
        admit::<M>(logger, call, given_guid.as_deref(), &FMI2, trace)
    });
    result.unwrap_or(std::ptr::null_mut())
}

/// Logs why `call` made no instance; NULL.
pub fn refuse_instance(logger: &Logger, call: &str, why: &str) -> fmi2Component {
    logger.status(FMI2_ERROR, &format!("{call}: {why}"));
    std::ptr::null_mut()
}

/// The last check of both versions' instantiate, the model-description hash (FMI 2.0
/// GUID, FMI 3.0 instantiation token, the same hash), then the new instance: boxed, its
/// pointer the component the tool holds.
pub fn admit<M: Model>(
    logger: Logger,
    call: &str,
    given: Option<&str>,
    dialect: &'static Dialect,
    trace: impl FnOnce() -> String,
) -> fmi2Component {
    let expected = guid::<M>();
    if given != Some(expected.as_str()) {
        let why = format!(
            "{} {} does not match this FMU's {expected}: the modelDescription.xml belongs to another build",
            dialect.token_name,
            given.unwrap_or("NULL")
        );
        return refuse_instance(&logger, call, &why);
    }
    logger.call(trace);
    Box::into_raw(Box::new(Instance::<M>::with_dialect(logger, dialect))).cast()
}

/// # Safety
/// `component` must be NULL or come from `instantiate::<M>`; it is invalid afterwards.
pub unsafe extern "C" fn free_instance<M: Model>(component: fmi2Component) {
    // SAFETY: this function's contract is `drop_instance`'s.
    unsafe { drop_instance::<M>(component, CALLS.free_instance.name) }
}

/// Frees an instance of either version's layer; NULL is no instance.
///
/// # Safety
/// `component` must be NULL or a live `Instance<M>` of this layer; it is invalid afterwards.
pub unsafe fn drop_instance<M: Model>(component: fmi2Component, call: &str) {
    if component.is_null() {
        return;
    }
    // SAFETY: the instance was made with `Box::into_raw` (`admit`); the tool frees it once.
    let instance = unsafe { Box::from_raw(component.cast::<Instance<M>>()) };
    instance.logger.call(|| format!("{call}()"));
    let _ = catch_quietly(|| drop(instance));
}

/// # Safety
/// `component` from `instantiate::<M>`; `categories` an array of `ncategories` C strings.
pub unsafe extern "C" fn set_debug_logging<M: Model>(
    component: fmi2Component,
    logging_on: fmi2Boolean,
    ncategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `categories` keeps `debug_logging`'s contract (this function's).
    let body = |instance: &mut Instance<M>| unsafe {
        debug_logging(instance, logging_on != FMI2_FALSE, ncategories, categories)
    };
    // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
    unsafe { with_instance::<M>(component, &CALLS.set_debug_logging, body) }
}

/// `SetDebugLogging` of both versions: logging on or off for the named categories (none: all).
///
/// # Safety
/// `categories` NULL or an array of `ncategories` pointers, each NULL or NUL-terminated.
pub unsafe fn debug_logging<M: Model>(
    instance: &mut Instance<M>,
    logging_on: bool,
    ncategories: usize,
    categories: *const fmi2String,
) -> CallResult {
    // SAFETY: `categories` holds `ncategories` pointers (this function's contract).
    let pointers = unsafe { slice(categories, ncategories) }?;
    let mut names = Vec::with_capacity(pointers.len());
    for &pointer in pointers {
        // SAFETY: each category is NULL or NUL-terminated (this function's contract).
        let name = unsafe { read_cstr(pointer) }.ok_or(Failure::Refused("NULL category".into()))?;
        names.push(name.into_owned());
    }
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    instance
        .logger
        .set_debug_logging(logging_on, &names)
        .map_err(Failure::Refused)?;
    Ok(FMI2_OK)
}

/// # Safety
/// `component` from `instantiate::<M>`.
pub unsafe extern "C" fn setup_experiment<M: Model>(
    component: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let body = |instance: &mut Instance<M>| {
        instance.logger.call(|| {
            format!(
                "fmi2SetupExperiment(startTime={start_time}, stopTimeDefined={stop_time_defined}, stopTime={stop_time})"
            )
        });
        instance.setup_experiment(start_time, (stop_time_defined != FMI2_FALSE).then_some(stop_time))
    };
    // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
    unsafe { with_instance::<M>(component, &CALLS.setup_experiment, body) }
}

/// A function of the component alone, which calls the instance method of the same name.
macro_rules! instance_call {
    ($handler:ident) => {
        /// # Safety
        /// `component` from `instantiate::<M>`.
        pub unsafe extern "C" fn $handler<M: Model>(component: fmi2Component) -> fmi2Status {
            let call = &CALLS.$handler;
            let body = |instance: &mut Instance<M>| {
                instance.logger.call(|| format!("{}()", call.name));
                instance.$handler()
            };
            // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
            unsafe { with_instance::<M>(component, call, body) }
        }
    };
}

instance_call!(enter_initialization_mode);
instance_call!(exit_initialization_mode);
instance_call!(terminate);
instance_call!(reset);

/// # Safety
/// `component` from `instantiate::<M>`.
pub unsafe extern "C" fn do_step<M: Model>(
    component: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    let (current, step) = (current_communication_point, communication_step_size);
    let body = |instance: &mut Instance<M>| {
        instance
            .logger
            .call(|| format!("fmi2DoStep(currentCommunicationPoint={current}, communicationStepSize={step})"));
        instance.do_step(current, step)
    };
    // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
    unsafe { with_instance::<M>(component, &CALLS.do_step, body) }
}

macro_rules! getter {
    ($handler:ident, $type:ty, $kind:ty) => {
        /// # Safety
        /// `component` from `instantiate::<M>`; `vr` and `values` arrays of `nvr` elements.
        pub unsafe extern "C" fn $handler<M: Model>(
            component: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            values: *mut $type,
        ) -> fmi2Status {
            let call = &CALLS.$handler;
            let body = |instance: &mut Instance<M>| {
                // SAFETY: both arrays hold `nvr` elements (this function's contract).
                let (vr, values) = unsafe { (slice(vr, nvr)?, slice_mut(values, nvr)?) };
                instance.get_values::<$kind>(vr, values)?;
                instance
                    .logger
                    .call(|| format!("{}(vr={:?}) -> {:?}", call.name, vr, values));
                Ok(FMI2_OK)
            };
            // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
            unsafe { with_instance::<M>(component, call, body) }
        }
    };
}

macro_rules! setter {
    ($handler:ident, $type:ty, $kind:ty) => {
        /// # Safety
        /// `component` from `instantiate::<M>`; `vr` and `values` arrays of `nvr` elements.
        pub unsafe extern "C" fn $handler<M: Model>(
            component: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            values: *const $type,
        ) -> fmi2Status {
            let call = &CALLS.$handler;
            let body = |instance: &mut Instance<M>| {
                // SAFETY: both arrays hold `nvr` elements (this function's contract).
                let (vr, values) = unsafe { (slice(vr, nvr)?, slice(values, nvr)?) };
                instance
                    .logger
                    .call(|| format!("{}(vr={:?}, values={:?})", call.name, vr, values));
                instance.set_values::<$kind>(vr, values)
            };
            // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
            unsafe { with_instance::<M>(component, call, body) }
        }
    };
}

getter!(get_real, fmi2Real, RealKind);
getter!(get_integer, fmi2Integer, IntegerKind);
getter!(get_boolean, fmi2Boolean, BooleanKind);
setter!(set_real, fmi2Real, RealKind);
setter!(set_integer, fmi2Integer, IntegerKind);
setter!(set_boolean, fmi2Boolean, BooleanKind);

/// These models have no String variables: only empty requests succeed.
///
/// # Safety
/// `component` from `instantiate::<M>`.
unsafe fn no_strings<M: Model>(component: fmi2Component, call: &Call, nvr: usize) -> fmi2Status {
    let body = |_: &mut Instance<M>| {
        if nvr == 0 {
            Ok(FMI2_OK)
        } else {
            Err(Failure::Refused("this FMU has no String variables".into()))
        }
    };
    // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
    unsafe { with_instance::<M>(component, call, body) }
}

/// # Safety
/// `component` from `instantiate::<M>`.
pub unsafe extern "C" fn get_string<M: Model>(
    component: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _values: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
    unsafe { no_strings::<M>(component, &CALLS.get_string, nvr) }
}

/// # Safety
/// `component` from `instantiate::<M>`.
pub unsafe extern "C" fn set_string<M: Model>(
    component: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _values: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
    unsafe { no_strings::<M>(component, &CALLS.set_string, nvr) }
}

/// A function this FMU does not provide, `$why` the capability flag that says so: it
/// answers `fmi2Error` with that reason.
macro_rules! unsupported {
    ($handler:ident, $why:literal, ($($argument:ident: $type:ty),*)) => {
        /// # Safety
        /// `component` from `instantiate::<M>`.
        pub unsafe extern "C" fn $handler<M: Model>(component: fmi2Component, $($argument: $type),*) -> fmi2Status {
            let body = |_: &mut Instance<M>| Err(Failure::Refused(format!("not supported: {}", $why)));
            // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
            unsafe { with_instance::<M>(component, &CALLS.$handler, body) }
        }
    };
}

unsupported!(get_directional_derivative, "providesDirectionalDerivative is false", (
    _unknowns: *const fmi2ValueReference, _nunknowns: usize, _knowns: *const fmi2ValueReference, _nknowns: usize,
    _known_deltas: *const fmi2Real, _unknown_deltas: *mut fmi2Real
));
unsupported!(set_real_input_derivatives, "canInterpolateInputs is false", (
    _vr: *const fmi2ValueReference, _nvr: usize, _orders: *const fmi2Integer, _values: *const fmi2Real
));
unsupported!(get_real_output_derivatives, "maxOutputDerivativeOrder is 0", (
    _vr: *const fmi2ValueReference, _nvr: usize, _orders: *const fmi2Integer, _values: *mut fmi2Real
));

/// `fmi2CancelStep`: only legal while an asynchronous step runs, which never happens here.
///
/// # Safety
/// `component` from `instantiate::<M>`.
pub unsafe extern "C" fn cancel_step<M: Model>(component: fmi2Component) -> fmi2Status {
    // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
    unsafe { with_instance::<M>(component, &CALLS.cancel_step, |_| Ok(FMI2_OK)) }
}

/// The status functions: `answer` gives the value of a kind this FMU knows; any other
/// kind is discarded, since steps never run asynchronously.
///
/// # Safety
/// `component` from `instantiate::<M>`; `value` NULL or writable.
unsafe fn status_query<M: Model, T>(
    component: fmi2Component,
    call: &Call,
    kind: fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&Instance<M>, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    let body = |instance: &mut Instance<M>| {
        if value.is_null() {
            return Err(Failure::Refused("NULL value pointer".into()));
        }
        let Some(known) = answer(instance, kind) else {
            instance.logger.status(
                FMI2_DISCARD,
                &format!(
                    "{}: status kind {kind} is not available: steps never run asynchronously",
                    call.name
                ),
            );
            return Ok(FMI2_DISCARD);
        };
        // SAFETY: `value` is not NULL and writable (this function's contract).
        unsafe { value.write(known) };
        Ok(FMI2_OK)
    };
    // SAFETY: `component` comes from `instantiate::<M>` (this function's contract).
    unsafe { with_instance::<M>(component, call, body) }
}

/// # Safety
/// `component` from `instantiate::<M>`; `value` writable.
pub unsafe extern "C" fn get_status<M: Model>(
    component: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    // SAFETY: the arguments keep this function's contract, which is `status_query`'s.
    unsafe { status_query::<M, _>(component, &CALLS.get_status, kind, value, |_, _| None) }
}

/// # Safety
/// `component` from `instantiate::<M>`; `value` writable.
pub unsafe extern "C" fn get_real_status<M: Model>(
    component: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    let answer = |instance: &Instance<M>, kind| (kind == FMI2_LAST_SUCCESSFUL_TIME).then(|| instance.time());
    // SAFETY: the arguments keep this function's contract, which is `status_query`'s.
    unsafe { status_query::<M, _>(component, &CALLS.get_real_status, kind, value, answer) }
}

/// # Safety
/// `component` from `instantiate::<M>`; `value` writable.
pub unsafe extern "C" fn get_integer_status<M: Model>(
    component: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: the arguments keep this function's contract, which is `status_query`'s.
    unsafe { status_query::<M, _>(component, &CALLS.get_integer_status, kind, value, |_, _| None) }
}

/// # Safety
/// `component` from `instantiate::<M>`; `value` writable.
pub unsafe extern "C" fn get_boolean_status<M: Model>(
    component: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    let answer =
        |instance: &Instance<M>, kind| (kind == FMI2_TERMINATED).then_some(fmi2Boolean::from(instance.terminated()));
    // SAFETY: the arguments keep this function's contract, which is `status_query`'s.
    unsafe { status_query::<M, _>(component, &CALLS.get_boolean_status, kind, value, answer) }
}

/// # Safety
/// `component` from `instantiate::<M>`; `value` writable.
pub unsafe extern "C" fn get_string_status<M: Model>(
    component: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: the arguments keep this function's contract, which is `status_query`'s.
    unsafe { status_query::<M, _>(component, &CALLS.get_string_status, kind, value, |_, _| None) }
}

/// Copies `text` into a caller's buffer (NUL-terminated) and returns the size it needs.
///
/// # Safety
/// `buffer` NULL or writable for `capacity` bytes.
pub unsafe fn copy_text(text: &str, buffer: *mut u8, capacity: usize) -> usize {
    let needed = text.len() + 1;
    if !buffer.is_null() && capacity >= needed {
        // SAFETY: `buffer` is writable for `capacity >= needed` bytes (this function's contract).
        let out = unsafe { std::slice::from_raw_parts_mut(buffer, needed) };
        out[..text.len()].copy_from_slice(text.as_bytes());
        out[text.len()] = 0;
    }
    needed
}

/// `fmi2exportModelDescription` (not part of FMI): the generated modelDescription.xml.
///
/// # Safety
/// `buffer` NULL or writable for `capacity` bytes.
pub unsafe extern "C" fn export_model_description<M: Model>(buffer: *mut u8, capacity: usize) -> usize {
    // SAFETY: the arguments keep this function's contract, which is `copy_text`'s.
    unsafe { copy_text(&model_description::<M>(), buffer, capacity) }
}

/// `fmi2exportDocumentation` (not part of FMI): `documentation/index.html` around `prose`.
///
/// # Safety
/// `buffer` NULL or writable for `capacity` bytes.
pub unsafe fn export_documentation<M: Model>(prose: &str, buffer: *mut u8, capacity: usize) -> usize {
    // SAFETY: the arguments keep this function's contract, which is `copy_text`'s.
    unsafe { copy_text(&documentation::<M>(prose), buffer, capacity) }
}
