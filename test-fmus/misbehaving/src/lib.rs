//! `Misbehaving`: a test FMU that breaks the FMI contract on purpose, so the master's
//! failure handling can be tested on a real binary. It implements the C API by hand: the
//! shared export layer (`fmi2-export`) cannot misbehave like this.
//!
//! One output, `y`: the time at the end of the last step (so every row is predictable).
//! Parameter `mode` picks the misbehaviour, `at` when: in the `fmi2DoStep` that would end
//! after `at`, or, with `at` negative, in `fmi2ExitInitializationMode`.
//!
//! | mode | misbehaviour |
//! |---|---|
//! | 0 | none |
//! | 1, 2, 3 | returns fmi2Error, fmi2Discard, fmi2Fatal (logging why first) |
//! | 4 | returns fmi2Pending (an asynchronous step nobody asked for) |
//! | 5, 6, 7 | SIGSEGV, `abort()`, `exit(3)` |
//! | 8 | hangs (sleeps forever) |
//! | 9, 10 | `y` becomes NaN, +inf; the call answers fmi2OK |
//! | 11 | logs with status fmi2Pending, then fails with fmi2Error |
//! | 12 | logs with the out-of-range status 42, then fails |
//! | 13, 14, 15 | logs with a NULL instance name, NULL category, NULL message, then fails |
//! | 16 | logs bytes that are not UTF-8, then fails |
//! | 17 | logs a 1 MB message, then fails |
//! | 18 | logs a printf format with arguments (`%d`, `%s`), then fails |
//! | 19 | panics (which cannot unwind out of an `extern "C"` function: the process aborts) |
//! | 20 | discards and asks to stop (`fmi2Terminated` true), but answers `fmi2LastSuccessfulTime` with fmi2OK and NaN |
//! | 21 | returns fmi2Warning (logging why first): the step is done |

use std::ffi::{CStr, CString, c_char, c_int, c_void};

type Component = *mut c_void;
type Status = c_int;
type Logger = unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

const OK: Status = 0;
const WARNING: Status = 1;
const DISCARD: Status = 2;
const ERROR: Status = 3;
const FATAL: Status = 4;
const PENDING: Status = 5;

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct Callbacks {
    logger: Option<Logger>,
    allocate: *const c_void,
    free: *const c_void,
    step_finished: *const c_void,
    environment: *mut c_void,
}

struct Instance {
    name: CString,
    logger: Option<Logger>,
    environment: *mut c_void,
    mode: i32,
    at: f64,
    y: f64,
}

const VR_Y: u32 = 0;
const VR_MODE: u32 = 1;
const VR_AT: u32 = 2;

impl Instance {
    /// Logs through the master's callback with whatever pointers and status are given.
    fn log(&self, name: *const c_char, status: Status, category: *const c_char, message: *const c_char) {
        if let Some(logger) = self.logger {
            // SAFETY: the master's logger, called with the pointers under test.
            unsafe { logger(self.environment, name, status, category, message) };
        }
    }

    /// Logs a plain message: the format is the message, each `%` in it doubled.
    fn say(&self, status: Status, message: &str) {
        let format = CString::new(message.replace('%', "%%")).unwrap_or_default();
        self.log(self.name.as_ptr(), status, c"logStatusError".as_ptr(), format.as_ptr());
    }

    /// Does what `mode` says; `where_` names the call for the messages.
    fn misbehave(&mut self, where_: &str) -> Status {
        match self.mode {
            1 => self.fail(ERROR, where_, "fails on purpose"),
            2 => self.fail(DISCARD, where_, "discards on purpose"),
            3 => self.fail(FATAL, where_, "fatal on purpose"),
            4 => PENDING,
            // SAFETY: raising a signal is the point of these modes.
            5 => unsafe { libc::raise(libc::SIGSEGV) },
            6 => std::process::abort(),
            7 => std::process::exit(3),
            8 => {
                // Said first, so that a test knows when the hang has begun.
                self.say(WARNING, &format!("{where_} hangs from now on"));
                loop {
                    std::thread::sleep(std::time::Duration::from_secs(1));
                }
            }
            9 => {
                self.y = f64::NAN;
                OK
            }
            10 => {
                self.y = f64::INFINITY;
                OK
            }
            11..=18 => self.bad_log_call(),
            19 => panic!("misbehaving panics on purpose in {where_}"),
            20 => self.fail(DISCARD, where_, "discards and asks to stop"),
            21 => self.fail(WARNING, where_, "warns on purpose"),
            _ => OK,
        }
    }

    /// Modes 11 to 18: a log call the master must survive, then fmi2Error.
    fn bad_log_call(&self) -> Status {
        let category = c"logStatusError".as_ptr();
        match self.mode {
            11 => self.log_then_fail(
                self.name.as_ptr(),
                PENDING,
                category,
                c"logged with status Pending".as_ptr(),
            ),
            12 => self.log_then_fail(self.name.as_ptr(), 42, category, c"logged with status 42".as_ptr()),
            13 => self.log_then_fail(
                std::ptr::null(),
                ERROR,
                category,
                c"logged without an instance name".as_ptr(),
            ),
            14 => self.log_then_fail(
                self.name.as_ptr(),
                ERROR,
                std::ptr::null(),
                c"logged without a category".as_ptr(),
            ),
            15 => self.log_then_fail(self.name.as_ptr(), ERROR, category, std::ptr::null()),
            16 => self.log_then_fail(self.name.as_ptr(), ERROR, category, c"caf\xe9 \xff latin-1".as_ptr()),
            17 => {
                let huge = CString::new(vec![b'x'; 1 << 20]).unwrap_or_default();
                self.log_then_fail(self.name.as_ptr(), ERROR, category, huge.as_ptr())
            }
            18 => {
                if let Some(logger) = self.logger {
                    // SAFETY: the master's logger with a format and matching arguments.
                    unsafe {
                        logger(
                            self.environment,
                            self.name.as_ptr(),
                            ERROR,
                            category,
                            c"%d of %s".as_ptr(),
                            7 as c_int,
                            c"seven".as_ptr(),
                        )
                    };
                }
                ERROR
            }
            _ => ERROR,
        }
    }

    fn fail(&self, status: Status, where_: &str, what: &str) -> Status {
        self.say(status, &format!("{where_}: misbehaving {what} (mode {})", self.mode));
        status
    }

    fn log_then_fail(
        &self,
        name: *const c_char,
        status: Status,
        category: *const c_char,
        message: *const c_char,
    ) -> Status {
        self.log(name, status, category, message);
        ERROR
    }

    /// The Real variable `vr`: `y` or `at`.
    fn real(&self, vr: u32) -> Option<f64> {
        match vr {
            VR_Y => Some(self.y),
            VR_AT => Some(self.at),
            _ => None,
        }
    }

    /// Sets the Real parameter `at`; false for any other reference.
    fn set_real(&mut self, vr: u32, value: f64) -> bool {
        let settable = vr == VR_AT;
        if settable {
            self.at = value;
        }
        settable
    }

    /// The Integer variable `vr`: `mode`.
    fn integer(&self, vr: u32) -> Option<c_int> {
        (vr == VR_MODE).then_some(self.mode)
    }

    /// Sets the Integer parameter `mode`; false for any other reference.
    fn set_integer(&mut self, vr: u32, value: c_int) -> bool {
        let settable = vr == VR_MODE;
        if settable {
            self.mode = value;
        }
        settable
    }
}

/// The instance behind a component pointer.
///
/// # Safety
/// `c` is a pointer returned by `fmi2Instantiate` and not yet freed.
unsafe fn instance<'a>(c: Component) -> &'a mut Instance {
    // SAFETY: as the caller guarantees, `c` is our boxed Instance.
    unsafe { &mut *c.cast::<Instance>() }
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// FMI 2.0: valid strings and callbacks.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    name: *const c_char,
    _kind: c_int,
    _guid: *const c_char,
    _resources: *const c_char,
    callbacks: *const Callbacks,
    _visible: c_int,
    _logging_on: c_int,
) -> Component {
    if name.is_null() || callbacks.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-NULL, and valid per the standard.
    let (name, callbacks) = unsafe { (CStr::from_ptr(name).to_owned(), &*callbacks) };
    let instance = Instance {
        name,
        logger: callbacks.logger,
        environment: callbacks.environment,
        mode: 0,
        at: 0.5,
        y: 0.0,
    };
    Box::into_raw(Box::new(instance)).cast()
}

/// # Safety
/// `c` from `fmi2Instantiate`, freed once.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
    if !c.is_null() {
        // SAFETY: our box, freed once.
        drop(unsafe { Box::from_raw(c.cast::<Instance>()) });
    }
}

/// # Safety
/// `c` from `fmi2Instantiate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(c: Component, _: c_int, _: f64, start: f64, _: c_int, _: f64) -> Status {
    // SAFETY: as the caller guarantees.
    unsafe { instance(c) }.y = start;
    OK
}

/// # Safety
/// `c` from `fmi2Instantiate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> Status {
    // SAFETY: as the caller guarantees.
    let instance = unsafe { instance(c) };
    if instance.at < 0.0 {
        instance.misbehave("fmi2ExitInitializationMode")
    } else {
        OK
    }
}

/// # Safety
/// `c` from `fmi2Instantiate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(c: Component, time: f64, step: f64, _: c_int) -> Status {
    // SAFETY: as the caller guarantees.
    let instance = unsafe { instance(c) };
    let end = time + step;
    instance.y = end;
    if instance.at >= 0.0 && end > instance.at {
        return instance.misbehave("fmi2DoStep");
    }
    OK
}

/// A get call: each value from `read`; fmi2Error at the first reference it has none for.
///
/// # Safety
/// `c` from `fmi2Instantiate`; `vr` and `values` hold `n` elements.
unsafe fn get<T>(
    c: Component,
    vr: *const u32,
    n: usize,
    values: *mut T,
    read: fn(&Instance, u32) -> Option<T>,
) -> Status {
    // SAFETY: as the caller guarantees.
    let (instance, vr, values) = unsafe {
        (
            instance(c),
            std::slice::from_raw_parts(vr, n),
            std::slice::from_raw_parts_mut(values, n),
        )
    };
    let answered = vr
        .iter()
        .zip(values)
        .all(|(&vr, value)| read(instance, vr).map(|answer| *value = answer).is_some());
    if answered { OK } else { ERROR }
}

/// A set call: each value stored by `write`; fmi2Error at the first reference it refuses.
///
/// # Safety
/// `c` from `fmi2Instantiate`; `vr` and `values` hold `n` elements.
unsafe fn set<T: Copy>(
    c: Component,
    vr: *const u32,
    n: usize,
    values: *const T,
    write: fn(&mut Instance, u32, T) -> bool,
) -> Status {
    // SAFETY: as the caller guarantees.
    let (instance, vr, values) = unsafe {
        (
            instance(c),
            std::slice::from_raw_parts(vr, n),
            std::slice::from_raw_parts(values, n),
        )
    };
    if vr.iter().zip(values).all(|(&vr, &value)| write(instance, vr, value)) {
        OK
    } else {
        ERROR
    }
}

/// The get and set functions of the variables: `$helper` over `$accessor`, one row each.
macro_rules! exchange {
    ($($name:ident($values:ty) => $helper:ident($accessor:path);)*) => {$(
        /// # Safety
        /// `c` from `fmi2Instantiate`; `vr` and `values` hold `n` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: Component, vr: *const u32, n: usize, values: $values) -> Status {
            // SAFETY: as the caller guarantees.
            unsafe { $helper(c, vr, n, values, $accessor) }
        }
    )*};
}

exchange! {
    fmi2GetReal(*mut f64) => get(Instance::real);
    fmi2SetReal(*const f64) => set(Instance::set_real);
    fmi2GetInteger(*mut c_int) => get(Instance::integer);
    fmi2SetInteger(*const c_int) => set(Instance::set_integer);
}

/// Functions this FMU has but does not need: each answers `$status`.
macro_rules! answer {
    ($status:expr => $($name:ident($($arg:ty),*);)*) => {$(
        #[unsafe(no_mangle)]
        pub extern "C" fn $name($(_: $arg),*) -> Status {
            $status
        }
    )*};
}

answer! { OK =>
    fmi2SetDebugLogging(Component, c_int, usize, *const *const c_char);
    fmi2EnterInitializationMode(Component);
    fmi2Terminate(Component);
    fmi2Reset(Component);
    fmi2GetBoolean(Component, *const u32, usize, *mut c_int);
    fmi2SetBoolean(Component, *const u32, usize, *const c_int);
}

answer! { ERROR =>
    fmi2GetString(Component, *const u32, usize, *mut *const c_char);
    fmi2SetString(Component, *const u32, usize, *const *const c_char);
    fmi2GetFMUstate(Component, *mut *mut c_void);
    fmi2SetFMUstate(Component, *mut c_void);
    fmi2FreeFMUstate(Component, *mut *mut c_void);
    fmi2SerializedFMUstateSize(Component, *mut c_void, *mut usize);
    fmi2SerializeFMUstate(Component, *mut c_void, *mut c_char, usize);
    fmi2DeSerializeFMUstate(Component, *const c_char, usize, *mut *mut c_void);
    fmi2GetDirectionalDerivative(Component, *const u32, usize, *const u32, usize, *const f64, *mut f64);
    fmi2SetRealInputDerivatives(Component, *const u32, usize, *const c_int, *const f64);
    fmi2GetRealOutputDerivatives(Component, *const u32, usize, *const c_int, *mut f64);
    fmi2CancelStep(Component);
    fmi2GetStatus(Component, c_int, *mut c_int);
    fmi2GetIntegerStatus(Component, c_int, *mut c_int);
    fmi2GetStringStatus(Component, c_int, *mut *const c_char);
}

/// `fmi2StatusKind`'s values for the two queries mode 20 answers.
const LAST_SUCCESSFUL_TIME: c_int = 2;
const TERMINATED: c_int = 3;

/// Mode 20, after its discard: fmi2Terminated is true. Every other query or mode: fmi2Error.
///
/// # Safety
/// `c` from `fmi2Instantiate`; `value` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: Component, kind: c_int, value: *mut c_int) -> Status {
    // SAFETY: as the caller guarantees.
    let instance = unsafe { instance(c) };
    if instance.mode != 20 || kind != TERMINATED {
        return ERROR;
    }
    // SAFETY: as the caller guarantees.
    unsafe { *value = 1 };
    OK
}

/// Mode 20, after its discard: fmi2LastSuccessfulTime answered fmi2OK, with NaN. Every
/// other query or mode: fmi2Error.
///
/// # Safety
/// `c` from `fmi2Instantiate`; `value` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: Component, kind: c_int, value: *mut f64) -> Status {
    // SAFETY: as the caller guarantees.
    let instance = unsafe { instance(c) };
    if instance.mode != 20 || kind != LAST_SUCCESSFUL_TIME {
        return ERROR;
    }
    // SAFETY: as the caller guarantees.
    unsafe { *value = f64::NAN };
    OK
}

const MODEL_DESCRIPTION: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Misbehaving" guid="{6d0c1b7e-misbehaving-test-fmu}" description="Breaks the FMI contract on purpose (test FMU; see test-fmus/misbehaving)" generationTool="hand-written" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Misbehaving" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true"/>
  <LogCategories>
    <Category name="logStatusError" description="Messages sent with status fmi2Error, fmi2Discard or fmi2Fatal"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="y" valueReference="0" causality="output" variability="continuous" initial="calculated" description="The time at the end of the last step">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="mode" valueReference="1" causality="parameter" variability="fixed" description="The misbehaviour (table in test-fmus/misbehaving)">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="at" valueReference="2" causality="parameter" variability="fixed" description="Misbehave in the step ending after this time (negative: in fmi2ExitInitializationMode)">
      <Real start="0.5" unit="s"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#;

const DOCUMENTATION: &str = "<html><body><p>Misbehaving: a test FMU that breaks the FMI contract on purpose; the modes are listed in test-fmus/misbehaving/src/lib.rs.</p></body></html>\n";

/// Copies a text with its NUL into `buffer` if it fits; returns the size needed.
///
/// # Safety
/// `buffer` holds `capacity` bytes (or is NULL with capacity 0).
unsafe fn copy_text(text: &str, buffer: *mut u8, capacity: usize) -> usize {
    let needed = text.len() + 1;
    if !buffer.is_null() && capacity >= needed {
        // SAFETY: `buffer` holds at least `needed` bytes, as checked.
        unsafe {
            std::ptr::copy_nonoverlapping(text.as_ptr(), buffer, text.len());
            *buffer.add(text.len()) = 0;
        }
    }
    needed
}

/// Not part of FMI: lets the packaging tool read modelDescription.xml.
///
/// # Safety
/// `buffer` holds `capacity` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2exportModelDescription(buffer: *mut u8, capacity: usize) -> usize {
    // SAFETY: as the caller guarantees.
    unsafe { copy_text(MODEL_DESCRIPTION, buffer, capacity) }
}

/// Not part of FMI: lets the packaging tool read the documentation.
///
/// # Safety
/// `buffer` holds `capacity` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2exportDocumentation(buffer: *mut u8, capacity: usize) -> usize {
    // SAFETY: as the caller guarantees.
    unsafe { copy_text(DOCUMENTATION, buffer, capacity) }
}
