//! One Co-Simulation instance, called through the FMU's checked bindings
//! ([`crate::fmu::Fmu`]) with our own callbacks (the `fmi` crate's logger aborts on some
//! status values and reads NULL pointers; it cannot be replaced through its API). FMI calls
//! by value reference, each status turned into our error (instance, call, time, the FMU's
//! last log message), the optional `--log-fmi-calls` trace, and non-finite Reals caught.
//! No allocation on the success path.

use crate::emergency::{self, Call};
use crate::error::{Error, Result, system};
use crate::fmu::Fmu;
use crate::logging;
use fmi::fmi2::binding::{
    Fmi2Binding, fmi2CallbackFunctions, fmi2Component, fmi2FMUstate, fmi2Status, fmi2StatusKind_fmi2LastSuccessfulTime,
    fmi2StatusKind_fmi2Terminated,
};
use std::ffi::{CStr, CString, c_char};
use std::fmt::Debug;
use std::sync::Arc;

/// What a non-finite Real output answered with fmi2OK does (`--non-finite`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NonFinite {
    /// A warning once per variable; the run goes on.
    #[default]
    Warn,
    /// The run stops with an error naming the variable.
    Error,
}

pub struct FmuInstance {
    pub name: String,
    /// The name as handed to the FMU, and back to the logger as the component environment.
    c_name: CString,
    component: fmi2Component,
    /// The FMU keeps a pointer to these for the instance's lifetime.
    _callbacks: Box<fmi2CallbackFunctions>,
    pub fmu: Arc<Fmu>,
    pub log_calls: bool,
    non_finite: NonFinite,
    /// Value references already warned about (non-finite output).
    warned: Vec<u32>,
    initialized: bool,
    terminated: bool,
    failed: bool,
}

const DISCARD: fmi2Status = 2;

/// The name of a status value, any value.
fn status_name(status: fmi2Status) -> &'static str {
    match status {
        0 => "OK",
        1 => "Warning",
        2 => "Discard",
        3 => "Error",
        4 => "Fatal",
        5 => "Pending",
        _ => "an invalid status",
    }
}

/// `file:///…/resources`, with bytes outside the unreserved set percent-encoded.
fn resource_uri(folder: &std::path::Path) -> String {
    let mut uri = String::from("file://");
    for &byte in folder.join("resources").as_os_str().as_encoded_bytes() {
        if byte.is_ascii_alphanumeric() || b"/-._~".contains(&byte) {
            uri.push(byte as char);
        } else {
            uri.push_str(&format!("%{byte:02X}"));
        }
    }
    uri
}

/// A string the binary returns, NULL shown as such.
///
/// # Safety
/// `text` is NULL or a NUL-terminated string.
unsafe fn returned_text(text: *const c_char) -> String {
    if text.is_null() {
        "NULL".into()
    } else {
        // SAFETY: non-NULL and NUL-terminated, as the caller guarantees.
        unsafe { CStr::from_ptr(text) }.to_string_lossy().into_owned()
    }
}

impl FmuInstance {
    pub fn new(fmu: Arc<Fmu>, name: &str, logging_on: bool, log_calls: bool) -> Result<FmuInstance> {
        logging::install();
        logging::forget(name);
        let c_name = CString::new(name).map_err(|_| system(format!("instance name '{name}' contains NUL")))?;
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(logging::cosim_fmu_logger),
            allocateMemory: Some(libc::calloc),
            freeMemory: Some(libc::free),
            stepFinished: None,
            componentEnvironment: c_name.as_ptr().cast_mut().cast(),
        });
        let guid = CString::new(fmu.description.guid.as_str())
            .map_err(|_| system(format!("{}: the guid contains NUL", fmu.name)))?;
        let resources = CString::new(resource_uri(fmu.folder()))
            .map_err(|_| system(format!("{}: the folder name contains NUL", fmu.name)))?;
        emergency::enter(&c_name, Call::Instantiate, f64::NAN);
        // SAFETY: the binding's symbols were checked at load; the strings live through the
        // call, and the callbacks (boxed, so they do not move) as long as the instance.
        let component = unsafe {
            fmu.binding.fmi2Instantiate(
                c_name.as_ptr(),
                fmi::fmi2::binding::fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                resources.as_ptr(),
                &*callbacks,
                0,
                logging_on as i32,
            )
        };
        emergency::leave();
        if component.is_null() {
            return Err(Error::Instantiation {
                instance: name.into(),
                fmu: fmu.name.clone(),
                message: logging::last_message(name),
            });
        }
        if log_calls {
            eprintln!(
                "[{name}] fmi2Instantiate(instanceName=\"{name}\", fmuType=fmi2CoSimulation, loggingOn={logging_on}) -> OK"
            );
        }
        let instance = FmuInstance {
            name: name.into(),
            c_name,
            component,
            _callbacks: callbacks,
            fmu,
            log_calls,
            non_finite: NonFinite::Warn,
            warned: Vec::new(),
            initialized: false,
            terminated: false,
            failed: false,
        };
        instance.check_binary()?;
        Ok(instance)
    }

    /// Sets what a non-finite Real output does.
    pub fn set_non_finite(&mut self, non_finite: NonFinite) {
        self.non_finite = non_finite;
    }

    /// The version and platform strings: a mismatch means the binary is not the FMU described.
    fn check_binary(&self) -> Result<()> {
        emergency::enter(&self.c_name, Call::GetVersion, f64::NAN);
        // SAFETY: checked symbols without arguments; the strings they return are read at once.
        let (version, platform) = unsafe {
            (
                returned_text(self.fmu.binding.fmi2GetVersion()),
                returned_text(self.fmu.binding.fmi2GetTypesPlatform()),
            )
        };
        emergency::leave();
        if !version.starts_with("2.") || platform != "default" {
            return Err(Error::Capability {
                name: self.fmu.name.clone(),
                capability: format!(
                    "the binary reports fmi2GetVersion \"{version}\" and fmi2GetTypesPlatform \"{platform}\" (expected 2.x and default)"
                ),
            });
        }
        Ok(())
    }

    /// Turns a status into our error; OK and Warning are fine, anything else fails.
    #[inline(always)]
    fn check(&mut self, call: Call, time: f64, status: fmi2Status) -> Result<()> {
        if status <= 1 {
            return Ok(());
        }
        self.failure(call, time, status)
    }

    #[cold]
    fn failure(&mut self, call: Call, time: f64, status: fmi2Status) -> Result<()> {
        self.failed = true;
        let call = call.name();
        let message = if status == 5 {
            Some("asynchronous steps are not supported".into())
        } else {
            logging::last_message(&self.name)
        };
        let status = match status_name(status) {
            "an invalid status" => {
                return Err(system(format!(
                    "instance '{}': {call} returned the invalid status {status} {}",
                    self.name,
                    crate::error::at_time(time)
                )));
            }
            name => name,
        };
        Err(Error::Fmi {
            instance: self.name.clone(),
            call,
            status,
            time,
            message,
        })
    }

    /// Notes the call for the emergency paths (a crash or hang names it).
    #[inline(always)]
    fn enter(&self, call: Call, time: f64) {
        emergency::enter(&self.c_name, call, time);
    }

    /// A get or set call's result: traced with its values under `--log-fmi-calls`, checked.
    /// Always inlined: it is on the stepping loop's path, six times per instance and step.
    #[inline(always)]
    fn traced(&mut self, call: Call, vrs: &[u32], values: &dyn Debug, time: f64, status: fmi2Status) -> Result<()> {
        if self.log_calls {
            self.trace(call, vrs, values, status);
        }
        self.check(call, time, status)
    }

    #[cold]
    fn trace(&self, call: Call, vrs: &[u32], values: &dyn Debug, status: fmi2Status) {
        eprintln!(
            "[{}] {}(vr={vrs:?}, value={values:?}) -> {}",
            self.name,
            call.name(),
            status_name(status)
        );
    }

    #[cold]
    fn trace_call(&self, call: std::fmt::Arguments, status: fmi2Status) {
        eprintln!("[{}] {call} -> {}", self.name, status_name(status));
    }

    /// Every call but get and set: noted for the emergency paths, made, traced under
    /// `--log-fmi-calls` as `traced` shows it, its status checked.
    #[inline(always)]
    fn checked_call(
        &mut self,
        call: Call,
        time: f64,
        traced: std::fmt::Arguments,
        fmi: impl FnOnce(&Fmi2Binding, fmi2Component) -> fmi2Status,
    ) -> Result<()> {
        self.enter(call, time);
        let status = fmi(&self.fmu.binding, self.component);
        emergency::leave();
        if self.log_calls {
            self.trace_call(traced, status);
        }
        self.check(call, time, status)
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<()> {
        let texts: Vec<CString> = categories.iter().filter_map(|c| CString::new(*c).ok()).collect();
        let mut pointers: Vec<*const c_char> = texts.iter().map(|c| c.as_ptr()).collect();
        self.checked_call(
            Call::SetDebugLogging,
            f64::NAN,
            format_args!("fmi2SetDebugLogging(loggingOn={on}, categories={categories:?})"),
            // SAFETY: checked symbol, live component; the category strings outlive the call.
            |binding, component| unsafe {
                binding.fmi2SetDebugLogging(component, on as i32, pointers.len(), pointers.as_mut_ptr())
            },
        )
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<()> {
        let (stop_defined, stop) = (stop.is_some(), stop.unwrap_or(0.0));
        self.checked_call(
            Call::SetupExperiment,
            start,
            format_args!(
                "fmi2SetupExperiment(toleranceDefined=false, startTime={start:?}, stopTimeDefined={stop_defined}, stopTime={stop:?})"
            ),
            // SAFETY: checked symbol, live component.
            |binding, component| unsafe {
                binding.fmi2SetupExperiment(component, 0, 0.0, start, stop_defined as i32, stop)
            },
        )
    }

    pub fn enter_initialization_mode(&mut self, time: f64) -> Result<()> {
        self.checked_call(
            Call::EnterInitializationMode,
            time,
            format_args!("fmi2EnterInitializationMode()"),
            // SAFETY: checked symbol, live component.
            |binding, component| unsafe { binding.fmi2EnterInitializationMode(component) },
        )
    }

    pub fn exit_initialization_mode(&mut self, time: f64) -> Result<()> {
        self.checked_call(
            Call::ExitInitializationMode,
            time,
            format_args!("fmi2ExitInitializationMode()"),
            // SAFETY: checked symbol, live component.
            |binding, component| unsafe { binding.fmi2ExitInitializationMode(component) },
        )?;
        self.initialized = true;
        Ok(())
    }

    /// One step; a step the FMU discards because it asks to end the simulation
    /// (`fmi2Terminated`) is [`Error::StopRequested`], any other discard a failure.
    #[inline]
    pub fn do_step(&mut self, time: f64, step: f64) -> Result<()> {
        self.enter(Call::DoStep, time);
        // SAFETY: checked symbol, live component.
        let status = unsafe { self.fmu.binding.fmi2DoStep(self.component, time, step, 1) };
        emergency::leave();
        if self.log_calls {
            self.trace_call(
                format_args!(
                    "fmi2DoStep(currentCommunicationPoint={time:?}, communicationStepSize={step:?}, noSetFMUStatePriorToCurrentPoint=true)"
                ),
                status,
            );
        }
        if status == DISCARD {
            return self.discarded(time);
        }
        self.check(Call::DoStep, time, status)
    }

    /// FMI 2.0 §4.2.3: after a discarded step the master asks whether the FMU wants the
    /// simulation to end (`fmi2Terminated`) and where it got to (`fmi2LastSuccessfulTime`,
    /// else the step's start). An FMU that cannot answer did not ask.
    #[cold]
    fn discarded(&mut self, time: f64) -> Result<()> {
        let mut terminated = 0;
        let pointer: *mut i32 = &mut terminated;
        let asked = self.status_query(Call::GetBooleanStatus, time, "fmi2Terminated", |binding, component| {
            // SAFETY: checked symbol, live component, `pointer` to a local.
            unsafe { binding.fmi2GetBooleanStatus(component, fmi2StatusKind_fmi2Terminated, pointer) }
        });
        if !(asked && terminated != 0) {
            return self.failure(Call::DoStep, time, DISCARD);
        }
        let mut last = f64::NAN;
        let pointer: *mut f64 = &mut last;
        let answered = self.status_query(
            Call::GetRealStatus,
            time,
            "fmi2LastSuccessfulTime",
            |binding, component| {
                // SAFETY: checked symbol, live component, `pointer` to a local.
                unsafe { binding.fmi2GetRealStatus(component, fmi2StatusKind_fmi2LastSuccessfulTime, pointer) }
            },
        );
        Err(Error::StopRequested {
            instance: self.name.clone(),
            time: if answered && last.is_finite() { last } else { time },
        })
    }

    /// A status query after a discard: whether it answered fmi2OK (a failed query is no
    /// failure of the run: the discard is reported instead).
    fn status_query(
        &mut self,
        call: Call,
        time: f64,
        kind: &str,
        query: impl FnOnce(&Fmi2Binding, fmi2Component) -> fmi2Status,
    ) -> bool {
        self.enter(call, time);
        let status = query(&self.fmu.binding, self.component);
        emergency::leave();
        if self.log_calls {
            self.trace_call(format_args!("{}({kind})", call.name()), status);
        }
        status == 0
    }

    /// Terminates once, and only an instance that left Initialization Mode and has not
    /// failed (the standard allows fmi2Terminate in neither case; the instance is freed).
    pub fn terminate(&mut self, time: f64) -> Result<()> {
        if self.terminated || self.failed || !self.initialized {
            return Ok(());
        }
        self.terminated = true;
        self.checked_call(
            Call::Terminate,
            time,
            format_args!("fmi2Terminate()"),
            // SAFETY: checked symbol, live component.
            |binding, component| unsafe { binding.fmi2Terminate(component) },
        )
    }

    /// Saves the instance's state into `state` (a new one when it is NULL, else that one
    /// overwritten, as the standard allows); refused when the FMU says it cannot.
    pub(crate) fn get_fmu_state(&mut self, state: &mut fmi2FMUstate, time: f64) -> Result<()> {
        self.can_save_state()?;
        let pointer: *mut fmi2FMUstate = state;
        self.checked_call(
            Call::GetFmuState,
            time,
            format_args!("fmi2GetFMUstate()"),
            // SAFETY: checked symbol, live component; `pointer` is a live fmi2FMUstate slot.
            |binding, component| unsafe { binding.fmi2GetFMUstate(component, pointer) },
        )
    }

    /// Restores a state this instance saved.
    pub(crate) fn set_fmu_state(&mut self, state: fmi2FMUstate, time: f64) -> Result<()> {
        self.checked_call(
            Call::SetFmuState,
            time,
            format_args!("fmi2SetFMUstate()"),
            // SAFETY: checked symbol, live component; `state` came from this instance.
            |binding, component| unsafe { binding.fmi2SetFMUstate(component, state) },
        )
    }

    /// Frees a state this instance saved; `state` is NULL afterwards.
    pub(crate) fn free_fmu_state(&mut self, state: &mut fmi2FMUstate) -> Result<()> {
        if state.is_null() {
            return Ok(());
        }
        let pointer: *mut fmi2FMUstate = state;
        self.checked_call(
            Call::FreeFmuState,
            f64::NAN,
            format_args!("fmi2FreeFMUstate()"),
            // SAFETY: checked symbol, live component; the state came from this instance.
            |binding, component| unsafe { binding.fmi2FreeFMUstate(component, pointer) },
        )
    }

    fn can_save_state(&self) -> Result<()> {
        let able = self
            .fmu
            .description
            .co_simulation
            .as_ref()
            .is_some_and(|cs| cs.can_get_and_set_state);
        if able {
            return Ok(());
        }
        Err(Error::Capability {
            name: self.fmu.name.clone(),
            capability: format!(
                "instance '{}': the FMU cannot save its state (canGetAndSetFMUstate is not true)",
                self.name
            ),
        })
    }

    /// Every get and set call: none for no value, else noted, made with `vrs.len()`
    /// values, traced with them under `--log-fmi-calls`, checked.
    #[inline(always)]
    fn exchange<V: CallValues>(
        &mut self,
        call: Call,
        fmi: ValuesFn<V::Pointer>,
        vrs: &[u32],
        mut values: V,
        time: f64,
    ) -> Result<()> {
        if vrs.is_empty() {
            return Ok(());
        }
        assert_eq!(vrs.len(), values.len());
        self.enter(call, time);
        let pointer = values.pointer();
        // SAFETY: `fmi` is a symbol of the binding, checked at load; the component is live;
        // `vrs` and `pointer` both hold `vrs.len()` elements.
        let status = unsafe { fmi(&self.fmu.binding, self.component, vrs.as_ptr(), vrs.len(), pointer) };
        emergency::leave();
        self.traced(call, vrs, &values, time, status)
    }

    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64], time: f64) -> Result<()> {
        self.exchange(Call::GetReal, Fmi2Binding::fmi2GetReal, vrs, &mut *values, time)?;
        // Without an early exit, so that the check of n values vectorizes.
        if values.iter().fold(true, |finite, v| finite & v.is_finite()) {
            return Ok(());
        }
        self.non_finite_output(vrs, values, time)
    }

    /// A NaN or infinite Real answered with OK: warned once per variable, or an error.
    #[cold]
    fn non_finite_output(&mut self, vrs: &[u32], values: &[f64], time: f64) -> Result<()> {
        for (&vr, &value) in vrs.iter().zip(values).filter(|(_, v)| !v.is_finite()) {
            let variable = self
                .fmu
                .description
                .variables
                .iter()
                .find(|v| v.value_reference == vr && v.causality == fmi2_model_description::Causality::Output)
                .map_or_else(|| format!("value reference {vr}"), |v| v.name.clone());
            let what = format!(
                "instance '{}': fmi2GetReal returned {value:?} for '{variable}' {}",
                self.name,
                crate::error::at_time(time)
            );
            match self.non_finite {
                NonFinite::Error => return Err(system(format!("{what} (--non-finite error)"))),
                NonFinite::Warn if !self.warned.contains(&vr) => {
                    self.warned.push(vr);
                    log::warn!("{what} (warned once per variable)");
                }
                NonFinite::Warn => {}
            }
        }
        Ok(())
    }

    #[inline]
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32], time: f64) -> Result<()> {
        self.exchange(Call::GetInteger, Fmi2Binding::fmi2GetInteger, vrs, values, time)
    }

    #[inline]
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [i32], time: f64) -> Result<()> {
        self.exchange(Call::GetBoolean, Fmi2Binding::fmi2GetBoolean, vrs, values, time)
    }

    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64], time: f64) -> Result<()> {
        self.exchange(Call::SetReal, Fmi2Binding::fmi2SetReal, vrs, values, time)
    }

    #[inline]
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32], time: f64) -> Result<()> {
        self.exchange(Call::SetInteger, Fmi2Binding::fmi2SetInteger, vrs, values, time)
    }

    #[inline]
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32], time: f64) -> Result<()> {
        self.exchange(Call::SetBoolean, Fmi2Binding::fmi2SetBoolean, vrs, values, time)
    }
}

/// The signature every get and set function of the binding shares; `P` points at the
/// values (`*mut` for a get, `*const` for a set).
type ValuesFn<P> = unsafe fn(&Fmi2Binding, fmi2Component, *const u32, usize, P) -> fmi2Status;

/// The values of a get call (the FMU writes them) or a set call (it reads them).
trait CallValues: Debug {
    type Pointer;
    fn len(&self) -> usize;
    fn pointer(&mut self) -> Self::Pointer;
}

impl<T: Debug> CallValues for &mut [T] {
    type Pointer = *mut T;
    fn len(&self) -> usize {
        <[T]>::len(self)
    }
    fn pointer(&mut self) -> *mut T {
        self.as_mut_ptr()
    }
}

impl<T: Debug> CallValues for &[T] {
    type Pointer = *const T;
    fn len(&self) -> usize {
        <[T]>::len(self)
    }
    fn pointer(&mut self) -> *const T {
        self.as_ptr()
    }
}

impl Drop for FmuInstance {
    fn drop(&mut self) {
        if self.log_calls {
            eprintln!("[{}] fmi2FreeInstance()", self.name);
        }
        // SAFETY: checked symbol; the component is live and freed once, here.
        unsafe { self.fmu.binding.fmi2FreeInstance(self.component) };
        emergency::forget_instance(&self.c_name);
    }
}
