//! One Co-Simulation instance, called through the FMU's checked bindings
//! ([`crate::fmu::Fmu`]) with our own callbacks (the `fmi` crate's logger aborts on some
//! status values and reads NULL pointers; it cannot be replaced through its API). FMI calls
//! by value reference, each status turned into our error (instance, call, time, the FMU's
//! last log message), the optional `--log-fmi-calls` trace, and non-finite Reals caught.
//! No allocation on the success path.
//!
//! An FMI 3.0 FMU is called through its own functions with the same meaning
//! ([`crate::emergency::Call`] names each in both versions): `fmi3EnterInitializationMode`
//! takes the experiment's times, `fmi3DoStep` says itself whether the FMU asks to stop,
//! Booleans travel as C `bool`, and Enumerations through `fmi3Get/SetInt64` (FMI 2.0
//! exchanges them as Integer).

use crate::emergency::{self, Call};
use crate::error::{Error, Result, system};
use crate::fmu::{Binding, FmiVersion, Fmu};
use crate::logging;
use fmi::fmi2::binding::{
    fmi2CallbackFunctions, fmi2Status, fmi2StatusKind_fmi2LastSuccessfulTime, fmi2StatusKind_fmi2Terminated,
};
use fmi2_model_description::VarType;
use std::ffi::{CStr, CString, c_char, c_void};
use std::fmt::Debug;
use std::sync::Arc;

mod events;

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
    /// The `fmi2Component` or `fmi3Instance`.
    component: *mut c_void,
    /// FMI 2.0: the FMU keeps a pointer to these for the instance's lifetime.
    _callbacks: Option<Box<fmi2CallbackFunctions>>,
    pub fmu: Arc<Fmu>,
    pub log_calls: bool,
    non_finite: NonFinite,
    /// Value references already warned about (non-finite output).
    warned: Vec<u32>,
    /// FMI 3.0: the start and stop time, which `fmi3EnterInitializationMode` takes.
    experiment: (f64, Option<f64>),
    /// FMI 3.0: the value references of the Enumeration variables.
    enumerations: EnumerationReferences,
    /// FMI 3.0: Booleans as the C `bool`s it exchanges, kept so a call does not allocate.
    booleans: Vec<bool>,
    initialized: bool,
    terminated: bool,
    failed: bool,
}

/// A status of either version: both are C `unsigned int` with the same values.
type Status = fmi2Status;

/// An FMU state of either version: both are `void*`.
pub(crate) type FmuState = *mut c_void;

const DISCARD: Status = 2;

/// The name of a status value, any value.
fn status_name(status: Status) -> &'static str {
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

/// A text for the FMU, refused when it holds a NUL.
fn c_text(text: &str, what: impl FnOnce() -> String) -> Result<CString> {
    CString::new(text).map_err(|_| system(format!("{} contains NUL", what())))
}

/// What instantiation hands on to the instance: the component and the FMI 2.0 callbacks.
type Instantiated = (*mut c_void, Option<Box<fmi2CallbackFunctions>>);

/// `fmi2Instantiate` with our callbacks; the component environment is the instance name.
fn instantiate_fmi2(fmu: &Fmu, c_name: &CString, logging_on: bool) -> Result<Instantiated> {
    let Binding::Fmi2(binding) = &fmu.binding else {
        unreachable!("called for FMI 2.0 FMUs only")
    };
    let callbacks = Box::new(fmi2CallbackFunctions {
        logger: Some(logging::cosim_fmu_logger),
        allocateMemory: Some(libc::calloc),
        freeMemory: Some(libc::free),
        stepFinished: None,
        componentEnvironment: c_name.as_ptr().cast_mut().cast(),
    });
    let guid = c_text(&fmu.description.guid, || format!("{}: the guid", fmu.name))?;
    let resources = c_text(&resource_uri(fmu.folder()), || format!("{}: the folder name", fmu.name))?;
    // SAFETY: the binding's symbols were checked at load; the strings live through the
    // call, and the callbacks (boxed, so they do not move) as long as the instance.
    let component = unsafe {
        binding.fmi2Instantiate(
            c_name.as_ptr(),
            fmi::fmi2::binding::fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            resources.as_ptr(),
            &*callbacks,
            0,
            logging_on as i32,
        )
    };
    Ok((component, Some(callbacks)))
}

/// `fmi3InstantiateCoSimulation` without early return: the master steps from
/// communication point to communication point, as with FMI 2.0. Event Mode only for an
/// FMU with a clock, whose ticks the master runs in it ([`events`]). The instance
/// environment is the instance name, for our logger.
fn instantiate_fmi3(fmu: &Fmu, c_name: &CString, logging_on: bool) -> Result<Instantiated> {
    let Binding::Fmi3(binding) = &fmu.binding else {
        unreachable!("called for FMI 3.0 FMUs only")
    };
    let token = c_text(&fmu.description.guid, || {
        format!("{}: the instantiation token", fmu.name)
    })?;
    // FMI 3.0 §2.3.1: an absolute path with a trailing separator, not a URI.
    let mut resources = fmu.folder().join("resources").into_os_string();
    resources.push("/");
    let resources = c_text(&resources.to_string_lossy(), || {
        format!("{}: the folder name", fmu.name)
    })?;
    // SAFETY: the binding's symbols were checked at load; the strings live through the
    // call; the instance environment is the instance's name, which outlives it.
    let component = unsafe {
        binding.fmi3InstantiateCoSimulation(
            c_name.as_ptr(),
            token.as_ptr(),
            resources.as_ptr(),
            false,
            logging_on,
            !fmu.description.clocks.is_empty(),
            false,
            std::ptr::null(),
            0,
            c_name.as_ptr().cast_mut().cast(),
            Some(logging::cosim_fmi3_logger),
            None,
        )
    };
    Ok((component, None))
}

impl FmuInstance {
    pub fn new(fmu: Arc<Fmu>, name: &str, logging_on: bool, log_calls: bool) -> Result<FmuInstance> {
        logging::install();
        logging::forget(name);
        let c_name = c_text(name, || format!("instance name '{name}'"))?;
        let version = fmu.version;
        emergency::enter(&c_name, Call::Instantiate, version, f64::NAN);
        let instantiated = match version {
            FmiVersion::Fmi2 => instantiate_fmi2(&fmu, &c_name, logging_on),
            FmiVersion::Fmi3 => instantiate_fmi3(&fmu, &c_name, logging_on),
        };
        emergency::leave();
        let (component, callbacks) = instantiated?;
        if component.is_null() {
            return Err(Error::Instantiation {
                instance: name.into(),
                fmu: fmu.name.clone(),
                message: logging::last_message(name),
            });
        }
        if log_calls {
            let what = match version {
                FmiVersion::Fmi2 => "fmuType=fmi2CoSimulation, ",
                FmiVersion::Fmi3 => "",
            };
            let call = Call::Instantiate.name(version);
            eprintln!("[{name}] {call}(instanceName=\"{name}\", {what}loggingOn={logging_on}) -> OK");
        }
        let enumerations = match version {
            FmiVersion::Fmi2 => EnumerationReferences::None,
            FmiVersion::Fmi3 => EnumerationReferences::of(&fmu),
        };
        let instance = FmuInstance {
            name: name.into(),
            c_name,
            component,
            _callbacks: callbacks,
            fmu,
            log_calls,
            non_finite: NonFinite::Warn,
            warned: Vec::new(),
            experiment: (0.0, None),
            enumerations,
            booleans: Vec::new(),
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

    /// The version (and FMI 2.0's platform) strings: a mismatch means the binary is not
    /// the FMU described.
    fn check_binary(&self) -> Result<()> {
        self.enter(Call::GetVersion, f64::NAN);
        // SAFETY: checked symbols without arguments; the strings they return are read at once.
        let (version, platform) = unsafe {
            match &self.fmu.binding {
                Binding::Fmi2(binding) => (
                    returned_text(binding.fmi2GetVersion()),
                    returned_text(binding.fmi2GetTypesPlatform()),
                ),
                Binding::Fmi3(binding) => (returned_text(binding.fmi3GetVersion()), String::new()),
            }
        };
        emergency::leave();
        let problem = match self.fmu.version {
            FmiVersion::Fmi2 if !version.starts_with("2.") || platform != "default" => format!(
                "the binary reports fmi2GetVersion \"{version}\" and fmi2GetTypesPlatform \"{platform}\" (expected 2.x and default)"
            ),
            FmiVersion::Fmi3 if !version.starts_with("3.") => {
                format!("the binary reports fmi3GetVersion \"{version}\" (expected 3.x)")
            }
            _ => return Ok(()),
        };
        Err(Error::Capability {
            name: self.fmu.name.clone(),
            capability: problem,
        })
    }

    /// Turns a status into our error; OK and Warning are fine, anything else fails.
    #[inline(always)]
    fn check(&mut self, call: Call, time: f64, status: Status) -> Result<()> {
        if status <= 1 {
            return Ok(());
        }
        self.failure(call, time, status)
    }

    #[cold]
    fn failure(&mut self, call: Call, time: f64, status: Status) -> Result<()> {
        self.failed = true;
        let call = call.name(self.fmu.version);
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
        emergency::enter(&self.c_name, call, self.fmu.version, time);
    }

    /// A get or set call's result: traced with its values under `--log-fmi-calls`, checked.
    /// Always inlined: it is on the stepping loop's path, six times per instance and step.
    #[inline(always)]
    fn traced(&mut self, call: Call, vrs: &[u32], values: &dyn Debug, time: f64, status: Status) -> Result<()> {
        if self.log_calls {
            self.trace(call, vrs, values, status);
        }
        self.check(call, time, status)
    }

    #[cold]
    fn trace(&self, call: Call, vrs: &[u32], values: &dyn Debug, status: Status) {
        eprintln!(
            "[{}] {}(vr={vrs:?}, value={values:?}) -> {}",
            self.name,
            call.name(self.fmu.version),
            status_name(status)
        );
    }

    #[cold]
    fn trace_call(&self, call: std::fmt::Arguments, status: Status) {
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
        fmi: impl FnOnce(&Binding, *mut c_void) -> Status,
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
        let call = Call::SetDebugLogging.name(self.fmu.version);
        self.checked_call(
            Call::SetDebugLogging,
            f64::NAN,
            format_args!("{call}(loggingOn={on}, categories={categories:?})"),
            // SAFETY: checked symbol, live component; the category strings outlive the call.
            |binding, component| unsafe {
                match binding {
                    Binding::Fmi2(b) => {
                        b.fmi2SetDebugLogging(component, on as i32, pointers.len(), pointers.as_mut_ptr())
                    }
                    Binding::Fmi3(b) => b.fmi3SetDebugLogging(component, on, pointers.len(), pointers.as_ptr()),
                }
            },
        )
    }

    /// The experiment's times: `fmi2SetupExperiment`, or kept for FMI 3.0's
    /// `fmi3EnterInitializationMode`, which takes them.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<()> {
        let Binding::Fmi2(_) = self.fmu.binding else {
            self.experiment = (start, stop);
            return Ok(());
        };
        let (stop_defined, stop) = (stop.is_some(), stop.unwrap_or(0.0));
        self.checked_call(
            Call::SetupExperiment,
            start,
            format_args!(
                "fmi2SetupExperiment(toleranceDefined=false, startTime={start:?}, stopTimeDefined={stop_defined}, stopTime={stop:?})"
            ),
            // SAFETY: checked symbol, live component.
            |binding, component| unsafe {
                match binding {
                    Binding::Fmi2(b) => b.fmi2SetupExperiment(component, 0, 0.0, start, stop_defined as i32, stop),
                    Binding::Fmi3(_) => unreachable!("FMI 3.0 has no experiment setup"),
                }
            },
        )
    }

    pub fn enter_initialization_mode(&mut self, time: f64) -> Result<()> {
        let (start, stop) = self.experiment;
        let (stop_defined, stop) = (stop.is_some(), stop.unwrap_or(0.0));
        let arguments = match self.fmu.version {
            FmiVersion::Fmi2 => String::new(),
            FmiVersion::Fmi3 => format!(
                "toleranceDefined=false, startTime={start:?}, stopTimeDefined={stop_defined}, stopTime={stop:?}"
            ),
        };
        let call = Call::EnterInitializationMode.name(self.fmu.version);
        self.checked_call(
            Call::EnterInitializationMode,
            time,
            format_args!("{call}({arguments})"),
            // SAFETY: checked symbol, live component.
            |binding, component| unsafe {
                match binding {
                    Binding::Fmi2(b) => b.fmi2EnterInitializationMode(component),
                    Binding::Fmi3(b) => b.fmi3EnterInitializationMode(component, false, 0.0, start, stop_defined, stop),
                }
            },
        )
    }

    pub fn exit_initialization_mode(&mut self, time: f64) -> Result<()> {
        let call = Call::ExitInitializationMode.name(self.fmu.version);
        self.checked_call(
            Call::ExitInitializationMode,
            time,
            format_args!("{call}()"),
            // SAFETY: checked symbol, live component.
            |binding, component| unsafe {
                match binding {
                    Binding::Fmi2(b) => b.fmi2ExitInitializationMode(component),
                    Binding::Fmi3(b) => b.fmi3ExitInitializationMode(component),
                }
            },
        )?;
        self.initialized = true;
        Ok(())
    }

    /// One step; a step after which the FMU asks to end the simulation (FMI 2.0: a
    /// discard with `fmi2Terminated`; FMI 3.0: `terminateSimulation`) is
    /// [`Error::StopRequested`], any other discard a failure.
    #[inline]
    pub fn do_step(&mut self, time: f64, step: f64) -> Result<()> {
        let mut reply = StepReply::default();
        self.enter(Call::DoStep, time);
        // SAFETY: checked symbol, live component; the reply's fields outlive the call.
        let status = unsafe {
            match &self.fmu.binding {
                Binding::Fmi2(b) => b.fmi2DoStep(self.component, time, step, 1),
                Binding::Fmi3(b) => b.fmi3DoStep(
                    self.component,
                    time,
                    step,
                    true,
                    &mut reply.event_handling_needed,
                    &mut reply.terminate_simulation,
                    &mut reply.early_return,
                    &mut reply.last_successful_time,
                ),
            }
        };
        emergency::leave();
        if self.log_calls {
            self.trace_step(time, step, &reply, status);
        }
        match self.fmu.version {
            FmiVersion::Fmi2 if status == DISCARD => self.discarded(time),
            FmiVersion::Fmi3 if reply.terminate_simulation && status <= DISCARD => Err(Error::StopRequested {
                instance: self.name.clone(),
                time: reply.stopped_at(time),
            }),
            _ => self.check(Call::DoStep, time, status),
        }
    }

    #[cold]
    fn trace_step(&self, time: f64, step: f64, reply: &StepReply, status: Status) {
        let call = Call::DoStep.name(self.fmu.version);
        let replied = match self.fmu.version {
            FmiVersion::Fmi2 => String::new(),
            FmiVersion::Fmi3 => format!(
                " (terminateSimulation={}, lastSuccessfulTime={:?})",
                reply.terminate_simulation, reply.last_successful_time
            ),
        };
        self.trace_call(
            format_args!(
                "{call}(currentCommunicationPoint={time:?}, communicationStepSize={step:?}, noSetFMUStatePriorToCurrentPoint=true){replied}"
            ),
            status,
        );
    }

    /// FMI 2.0 §4.2.3: after a discarded step the master asks whether the FMU wants the
    /// simulation to end (`fmi2Terminated`) and where it got to (`fmi2LastSuccessfulTime`,
    /// else the step's start). An FMU that cannot answer did not ask.
    #[cold]
    fn discarded(&mut self, time: f64) -> Result<()> {
        let component = self.component;
        let mut terminated = 0;
        let pointer: *mut i32 = &mut terminated;
        let asked = self.status_query(Call::GetBooleanStatus, time, "fmi2Terminated", |binding| {
            // SAFETY: checked symbol, live component, `pointer` to a local.
            unsafe { binding.fmi2GetBooleanStatus(component, fmi2StatusKind_fmi2Terminated, pointer) }
        });
        if !(asked && terminated != 0) {
            return self.failure(Call::DoStep, time, DISCARD);
        }
        let mut last = f64::NAN;
        let pointer: *mut f64 = &mut last;
        let answered = self.status_query(Call::GetRealStatus, time, "fmi2LastSuccessfulTime", |binding| {
            // SAFETY: checked symbol, live component, `pointer` to a local.
            unsafe { binding.fmi2GetRealStatus(component, fmi2StatusKind_fmi2LastSuccessfulTime, pointer) }
        });
        Err(Error::StopRequested {
            instance: self.name.clone(),
            time: if answered && last.is_finite() { last } else { time },
        })
    }

    /// An FMI 2.0 status query after a discard: whether it answered fmi2OK (a failed
    /// query is no failure of the run: the discard is reported instead).
    fn status_query(
        &mut self,
        call: Call,
        time: f64,
        kind: &str,
        query: impl FnOnce(&fmi::fmi2::binding::Fmi2Binding) -> Status,
    ) -> bool {
        let Binding::Fmi2(binding) = &self.fmu.binding else {
            unreachable!("FMI 3.0's fmi3DoStep answers these itself")
        };
        self.enter(call, time);
        let status = query(binding);
        emergency::leave();
        if self.log_calls {
            self.trace_call(format_args!("{}({kind})", call.name(FmiVersion::Fmi2)), status);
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
        let call = Call::Terminate.name(self.fmu.version);
        self.checked_call(
            Call::Terminate,
            time,
            format_args!("{call}()"),
            // SAFETY: checked symbol, live component.
            |binding, component| unsafe {
                match binding {
                    Binding::Fmi2(b) => b.fmi2Terminate(component),
                    Binding::Fmi3(b) => b.fmi3Terminate(component),
                }
            },
        )
    }

    /// Saves the instance's state into `state` (a new one when it is NULL, else that one
    /// overwritten, as the standard allows); refused when the FMU says it cannot.
    pub(crate) fn get_fmu_state(&mut self, state: &mut FmuState, time: f64) -> Result<()> {
        self.can_save_state()?;
        let pointer: *mut FmuState = state;
        let call = Call::GetFmuState.name(self.fmu.version);
        self.checked_call(
            Call::GetFmuState,
            time,
            format_args!("{call}()"),
            // SAFETY: checked symbol, live component; `pointer` is a live FMU state slot.
            |binding, component| unsafe {
                match binding {
                    Binding::Fmi2(b) => b.fmi2GetFMUstate(component, pointer),
                    Binding::Fmi3(b) => b.fmi3GetFMUState(component, pointer),
                }
            },
        )
    }

    /// Restores a state this instance saved.
    pub(crate) fn set_fmu_state(&mut self, state: FmuState, time: f64) -> Result<()> {
        let call = Call::SetFmuState.name(self.fmu.version);
        self.checked_call(
            Call::SetFmuState,
            time,
            format_args!("{call}()"),
            // SAFETY: checked symbol, live component; `state` came from this instance.
            |binding, component| unsafe {
                match binding {
                    Binding::Fmi2(b) => b.fmi2SetFMUstate(component, state),
                    Binding::Fmi3(b) => b.fmi3SetFMUState(component, state),
                }
            },
        )
    }

    /// Frees a state this instance saved; `state` is NULL afterwards.
    pub(crate) fn free_fmu_state(&mut self, state: &mut FmuState) -> Result<()> {
        if state.is_null() {
            return Ok(());
        }
        let pointer: *mut FmuState = state;
        let call = Call::FreeFmuState.name(self.fmu.version);
        self.checked_call(
            Call::FreeFmuState,
            f64::NAN,
            format_args!("{call}()"),
            // SAFETY: checked symbol, live component; the state came from this instance.
            |binding, component| unsafe {
                match binding {
                    Binding::Fmi2(b) => b.fmi2FreeFMUstate(component, pointer),
                    Binding::Fmi3(b) => b.fmi3FreeFMUState(component, pointer),
                }
            },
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
                "instance '{}': the FMU cannot save its state ({} is not true)",
                self.name,
                match self.fmu.version {
                    FmiVersion::Fmi2 => "canGetAndSetFMUstate",
                    FmiVersion::Fmi3 => "canGetAndSetFMUState",
                }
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
        self.exchange(Call::GetReal, get_float64, vrs, &mut *values, time)?;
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
                "instance '{}': {} returned {value:?} for '{variable}' {}",
                self.name,
                Call::GetReal.name(self.fmu.version),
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

    /// Whether an FMI 3.0 Integer call holds an Enumeration, which needs fmi3Get/SetInt64.
    #[inline(always)]
    fn holds_enumeration(&self, vrs: &[u32]) -> bool {
        self.enumerations.any(vrs)
    }

    /// Integer and Enumeration values; an FMI 3.0 call that holds an Enumeration goes
    /// value by value (Enumerations are parameters: no stepping loop sends them).
    #[inline]
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32], time: f64) -> Result<()> {
        let holds_enumeration = self.holds_enumeration(vrs);
        self.get_integer_laid_out(vrs, values, time, holds_enumeration)
    }

    /// [`FmuInstance::get_integer`] for a caller that knows whether `vrs` holds an
    /// Enumeration (the system's layout, once for the whole run).
    #[inline]
    pub fn get_integer_laid_out(
        &mut self,
        vrs: &[u32],
        values: &mut [i32],
        time: f64,
        holds_enumeration: bool,
    ) -> Result<()> {
        if !holds_enumeration || self.fmu.version == FmiVersion::Fmi2 {
            return self.exchange(Call::GetInteger, get_int32, vrs, values, time);
        }
        for (vr, value) in vrs.iter().zip(values) {
            let vr = std::slice::from_ref(vr);
            if !self.holds_enumeration(vr) {
                self.exchange(Call::GetInteger, get_int32, vr, std::slice::from_mut(value), time)?;
                continue;
            }
            let mut wide = [0_i64];
            self.exchange(Call::GetInt64, get_int64, vr, &mut wide[..], time)?;
            *value = i32::try_from(wide[0]).map_err(|_| {
                system(format!(
                    "instance '{}': fmi3GetInt64 returned {} for the Enumeration of value reference {}, beyond the 32-bit range the master exchanges {}",
                    self.name,
                    wide[0],
                    vr[0],
                    crate::error::at_time(time)
                ))
            })?;
        }
        Ok(())
    }

    #[inline]
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [i32], time: f64) -> Result<()> {
        if self.fmu.version == FmiVersion::Fmi2 {
            return self.exchange(Call::GetBoolean, get_fmi2_boolean, vrs, values, time);
        }
        self.with_booleans(vrs.len(), |instance, booleans| {
            let result = instance.exchange(Call::GetBoolean, get_fmi3_boolean, vrs, &mut *booleans, time);
            for (value, &boolean) in values.iter_mut().zip(&*booleans) {
                *value = boolean as i32;
            }
            result
        })
    }

    /// Lends `exchange` `n` C `bool`s for an FMI 3.0 Boolean call: on the stack when there
    /// are few (every call of the stepping loop), else the instance's reused vector.
    #[inline(always)]
    fn with_booleans<T>(&mut self, n: usize, exchange: impl FnOnce(&mut Self, &mut [bool]) -> T) -> T {
        const ON_THE_STACK: usize = 32;
        if n <= ON_THE_STACK {
            return exchange(self, &mut [false; ON_THE_STACK][..n]);
        }
        let mut booleans = std::mem::take(&mut self.booleans);
        booleans.clear();
        booleans.resize(n, false);
        let result = exchange(self, &mut booleans);
        self.booleans = booleans;
        result
    }

    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64], time: f64) -> Result<()> {
        self.exchange(Call::SetReal, set_float64, vrs, values, time)
    }

    /// As [`FmuInstance::get_integer`].
    #[inline]
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32], time: f64) -> Result<()> {
        let holds_enumeration = self.holds_enumeration(vrs);
        self.set_integer_laid_out(vrs, values, time, holds_enumeration)
    }

    /// [`FmuInstance::set_integer`] for a caller that knows whether `vrs` holds an
    /// Enumeration.
    #[inline]
    pub fn set_integer_laid_out(
        &mut self,
        vrs: &[u32],
        values: &[i32],
        time: f64,
        holds_enumeration: bool,
    ) -> Result<()> {
        if !holds_enumeration || self.fmu.version == FmiVersion::Fmi2 {
            return self.exchange(Call::SetInteger, set_int32, vrs, values, time);
        }
        for (vr, value) in vrs.iter().zip(values) {
            let vr = std::slice::from_ref(vr);
            if self.holds_enumeration(vr) {
                self.exchange(Call::SetInt64, set_int64, vr, &[i64::from(*value)][..], time)?;
            } else {
                self.exchange(Call::SetInteger, set_int32, vr, std::slice::from_ref(value), time)?;
            }
        }
        Ok(())
    }

    #[inline]
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32], time: f64) -> Result<()> {
        if self.fmu.version == FmiVersion::Fmi2 {
            return self.exchange(Call::SetBoolean, set_fmi2_boolean, vrs, values, time);
        }
        self.with_booleans(vrs.len(), |instance, booleans| {
            for (boolean, &value) in booleans.iter_mut().zip(values) {
                *boolean = value != 0;
            }
            instance.exchange(Call::SetBoolean, set_fmi3_boolean, vrs, &*booleans, time)
        })
    }
}

/// The value references of an FMI 3.0 FMU's Enumeration variables, sorted.
/// The value references of an FMI 3.0 FMU's Enumerations, which need fmi3Get/SetInt64.
/// Asked of every Integer call in the stepping loop, so one bit per value reference when
/// they are small (the usual case: a load and a test per value reference), else sorted.
enum EnumerationReferences {
    None,
    Bits(Vec<u64>),
    Sorted(Vec<u32>),
}

impl EnumerationReferences {
    /// Value references up to this many bits are kept as bits (128 KiB at the most).
    const MOST_BITS: u32 = 1 << 20;

    fn of(fmu: &Fmu) -> EnumerationReferences {
        Self::from_references(
            (fmu.description.variables.iter())
                .filter(|v| v.var_type == VarType::Enumeration)
                .map(|v| v.value_reference)
                .collect(),
        )
    }

    fn from_references(mut references: Vec<u32>) -> EnumerationReferences {
        references.sort_unstable();
        references.dedup();
        match references.last() {
            None => EnumerationReferences::None,
            Some(&last) if last < Self::MOST_BITS => {
                let mut bits = vec![0_u64; last as usize / 64 + 1];
                for vr in references {
                    bits[vr as usize / 64] |= 1 << (vr % 64);
                }
                EnumerationReferences::Bits(bits)
            }
            Some(_) => EnumerationReferences::Sorted(references),
        }
    }

    #[inline(always)]
    fn any(&self, vrs: &[u32]) -> bool {
        match self {
            EnumerationReferences::None => false,
            EnumerationReferences::Bits(bits) => vrs.iter().any(|&vr| {
                bits.get(vr as usize / 64)
                    .is_some_and(|word| word & (1 << (vr % 64)) != 0)
            }),
            EnumerationReferences::Sorted(sorted) => vrs.iter().any(|vr| sorted.binary_search(vr).is_ok()),
        }
    }
}

/// What `fmi3DoStep` answers besides its status (FMI 2.0 answers none of it).
struct StepReply {
    /// Meaningful only in event mode, which the master does not ask for.
    event_handling_needed: bool,
    terminate_simulation: bool,
    /// Never true: the master does not allow early returns.
    early_return: bool,
    last_successful_time: f64,
}

impl Default for StepReply {
    fn default() -> Self {
        StepReply {
            event_handling_needed: false,
            terminate_simulation: false,
            early_return: false,
            last_successful_time: f64::NAN,
        }
    }
}

impl StepReply {
    /// Where the FMU got to when it asks to stop: its last successful time, else the step's start.
    fn stopped_at(&self, time: f64) -> f64 {
        if self.last_successful_time.is_finite() {
            self.last_successful_time
        } else {
            time
        }
    }
}

/// The signature every get and set function of both versions is called through; `P`
/// points at the values (`*mut` for a get, `*const` for a set).
type ValuesFn<P> = unsafe fn(&Binding, *mut c_void, *const u32, usize, P) -> Status;

/// A [`ValuesFn`] over the functions of both versions that exchange the same C type, or
/// (with `only`) over one version's function.
macro_rules! values_fn {
    ($name:ident: $pointer:ty = $fmi2:ident | $fmi3:ident) => {
        /// # Safety
        /// A live instance of the binding; `vrs` and `values` hold `n` elements.
        unsafe fn $name(binding: &Binding, instance: *mut c_void, vrs: *const u32, n: usize, values: $pointer) -> Status {
            // SAFETY: as the caller guarantees.
            unsafe {
                match binding {
                    Binding::Fmi2(b) => b.$fmi2(instance, vrs, n, values),
                    Binding::Fmi3(b) => b.$fmi3(instance, vrs, n, values, n),
                }
            }
        }
    };
    ($name:ident: $pointer:ty = only Fmi2 $function:ident) => {
        values_fn!(@only $name: $pointer = Fmi2 $function(vrs, n, values));
    };
    ($name:ident: $pointer:ty = only Fmi3 $function:ident) => {
        values_fn!(@only $name: $pointer = Fmi3 $function(vrs, n, values, n));
    };
    (@only $name:ident: $pointer:ty = $version:ident $function:ident($vrs:ident, $n:ident, $values:ident $(, $count:ident)?)) => {
        /// # Safety
        /// A live instance of the binding; `vrs` and `values` hold `n` elements.
        unsafe fn $name(binding: &Binding, instance: *mut c_void, $vrs: *const u32, $n: usize, $values: $pointer) -> Status {
            let Binding::$version(b) = binding else {
                unreachable!("{} is called on {:?} FMUs only", stringify!($function), FmiVersion::$version)
            };
            // SAFETY: as the caller guarantees.
            unsafe { b.$function(instance, $vrs, $n, $values $(, $count)?) }
        }
    };
}

values_fn!(get_float64: *mut f64 = fmi2GetReal | fmi3GetFloat64);
values_fn!(set_float64: *const f64 = fmi2SetReal | fmi3SetFloat64);
values_fn!(get_int32: *mut i32 = fmi2GetInteger | fmi3GetInt32);
values_fn!(set_int32: *const i32 = fmi2SetInteger | fmi3SetInt32);
values_fn!(get_int64: *mut i64 = only Fmi3 fmi3GetInt64);
values_fn!(set_int64: *const i64 = only Fmi3 fmi3SetInt64);
values_fn!(get_fmi2_boolean: *mut i32 = only Fmi2 fmi2GetBoolean);
values_fn!(set_fmi2_boolean: *const i32 = only Fmi2 fmi2SetBoolean);
values_fn!(get_fmi3_boolean: *mut bool = only Fmi3 fmi3GetBoolean);
values_fn!(set_fmi3_boolean: *const bool = only Fmi3 fmi3SetBoolean);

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
            let version = match self.fmu.version {
                FmiVersion::Fmi2 => 2,
                FmiVersion::Fmi3 => 3,
            };
            eprintln!("[{}] fmi{version}FreeInstance()", self.name);
        }
        // SAFETY: checked symbol; the component is live and freed once, here.
        unsafe {
            match &self.fmu.binding {
                Binding::Fmi2(b) => b.fmi2FreeInstance(self.component),
                Binding::Fmi3(b) => b.fmi3FreeInstance(self.component),
            }
        };
        emergency::forget_instance(&self.c_name);
    }
}

#[cfg(test)]
mod tests {
    use super::{EnumerationReferences, resource_uri};

    /// RFC 3986: the unreserved characters as they are, every other byte of the path
    /// (here a space, `%`, `#` and the two UTF-8 bytes of `ü`) percent-encoded.
    #[test]
    fn the_resource_uri_encodes_every_byte_outside_the_unreserved_set() {
        assert_eq!(
            resource_uri(std::path::Path::new("/tmp/a b%#ü/Az09-._~")),
            "file:///tmp/a%20b%25%23%C3%BC/Az09-._~/resources"
        );
    }

    /// Small value references as bits, large ones sorted: both find exactly the
    /// Enumerations among a call's value references.
    #[test]
    fn enumerations_are_found_among_a_calls_value_references() {
        let small = EnumerationReferences::from_references(vec![70, 3, 64]);
        let large = EnumerationReferences::from_references(vec![3, 1 << 30, 64, 70]);
        assert!(matches!(small, EnumerationReferences::Bits(_)));
        assert!(matches!(large, EnumerationReferences::Sorted(_)));
        for references in [&small, &large] {
            assert!(references.any(&[0, 1, 3]));
            assert!(references.any(&[64]) && references.any(&[5, 70]));
            assert!(!references.any(&[0, 1, 2, 4, 63, 65, 71, 1 << 20, u32::MAX]));
            assert!(!references.any(&[]));
        }
        assert!(large.any(&[1 << 30]) && !small.any(&[1 << 30]));
        let none = EnumerationReferences::from_references(Vec::new());
        assert!(matches!(none, EnumerationReferences::None) && !none.any(&[0, 3]));
    }
}
