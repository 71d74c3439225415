//! Messages from the FMU to the importing tool, through its `fmi2CallbackLogger`.

use crate::types::*;
use std::ffi::{CStr, CString, c_char, c_uint, c_void};

/// Log categories this layer offers (`<LogCategories>`), with their descriptions.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    ("logEvents", "Model events, such as the robot falling over"),
    ("logStatusWarning", "Messages sent with status fmi2Warning"),
    (
        "logStatusError",
        "Messages sent with status fmi2Error, fmi2Discard or fmi2Fatal",
    ),
    ("logCalls", "Every FMI function call with its arguments"),
];

/// FMI 3.0's `fmi3LogMessageCallback(instanceEnvironment, status, category, message)`:
/// not variadic and without the instance name, which the environment stands for. Declared
/// here so that one [`Logger`], which every model's `do_step` receives, serves both layers.
pub type LogMessageCallback = Option<unsafe extern "C" fn(*mut c_void, c_uint, *const c_char, *const c_char)>;

/// The tool's callback, as the FMI version of the instance calls it. Both versions number
/// the statuses OK, Warning, Discard, Error, Fatal alike (0 to 4), so a status passes
/// through unchanged.
#[derive(Clone, Copy)]
enum Callback {
    Fmi2(fmi2CallbackLogger),
    Fmi3(LogMessageCallback),
}

/// The copied callbacks and the logging settings of one instance.
pub struct Logger {
    callback: Callback,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    logging_on: bool,
    /// One flag per entry of `LOG_CATEGORIES`.
    enabled: [bool; LOG_CATEGORIES.len()],
}

// The environment pointer is owned by the tool, which promises it stays valid; we only
// hand it back to the tool's own callback.
unsafe impl Send for Logger {}

impl Logger {
    pub fn new(callbacks: &fmi2CallbackFunctions, instance_name: &str, logging_on: bool) -> Self {
        Logger {
            callback: Callback::Fmi2(callbacks.logger),
            environment: callbacks.componentEnvironment,
            instance_name: to_cstring(instance_name),
            logging_on,
            enabled: [true; LOG_CATEGORIES.len()],
        }
    }

    /// A logger without a callback, whose messages go nowhere: for a model run outside a
    /// tool (unit tests of a model, an instance driven in process).
    pub fn discarding(instance_name: &str) -> Self {
        let callbacks = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        Logger::new(&callbacks, instance_name, false)
    }

    /// The logger of an FMI 3.0 instance: `logMessage` with `instanceEnvironment`.
    pub fn fmi3(
        log_message: LogMessageCallback,
        environment: *mut c_void,
        instance_name: &str,
        logging_on: bool,
    ) -> Self {
        Logger {
            callback: Callback::Fmi3(log_message),
            environment,
            instance_name: to_cstring(instance_name),
            logging_on,
            enabled: [true; LOG_CATEGORIES.len()],
        }
    }

    /// `fmi2SetDebugLogging`: an empty list means all categories.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        let mut enabled = [categories.is_empty(); LOG_CATEGORIES.len()];
        for category in categories {
            match LOG_CATEGORIES.iter().position(|(name, _)| name == category) {
                Some(index) => enabled[index] = true,
                None => return Err(format!("unknown log category \"{category}\"")),
            }
        }
        self.logging_on = on;
        self.enabled = enabled;
        Ok(())
    }

    #[inline]
    fn category_on(&self, category: &str) -> bool {
        self.logging_on
            && LOG_CATEGORIES
                .iter()
                .zip(self.enabled)
                .any(|((name, _), on)| on && *name == category)
    }

    /// Model events: sent only when logging is on for `logEvents`.
    #[inline]
    pub fn event(&self, message: &str) {
        if self.category_on("logEvents") {
            self.send(FMI2_OK, "logEvents", message);
        }
    }

    /// A call trace line: sent only when logging is on for `logCalls`.
    #[inline]
    pub fn call(&self, message: impl FnOnce() -> String) {
        if self.category_on("logCalls") {
            self.send(FMI2_OK, "logCalls", &message());
        }
    }

    /// Warnings and errors always reach the tool: they explain a status it receives.
    pub fn status(&self, status: fmi2Status, message: &str) {
        let category = if status == FMI2_WARNING {
            "logStatusWarning"
        } else {
            "logStatusError"
        };
        self.send(status, category, message);
    }

    fn send(&self, status: fmi2Status, category: &str, message: &str) {
        let category = to_cstring(category);
        let message = to_cstring(message);
        match self.callback {
            // "%s" keeps a '%' in the message from being read as a format directive.
            Callback::Fmi2(Some(callback)) => unsafe {
                callback(
                    self.environment,
                    self.instance_name.as_ptr(),
                    status,
                    category.as_ptr(),
                    c"%s".as_ptr(),
                    message.as_ptr(),
                )
            },
            // SAFETY: the tool's callback, with the environment it gave for it.
            Callback::Fmi3(Some(callback)) => unsafe {
                callback(self.environment, status, category.as_ptr(), message.as_ptr())
            },
            Callback::Fmi2(None) | Callback::Fmi3(None) => {}
        }
    }
}

/// A C string of `text`, with any interior NUL replaced so nothing is lost silently.
pub fn to_cstring(text: &str) -> CString {
    CString::new(text.replace('\0', "\u{FFFD}")).unwrap_or_default()
}

/// Reads a C string argument; `None` for NULL.
///
/// # Safety
/// `ptr` must be NULL or point to a NUL-terminated string.
pub unsafe fn read_cstr<'a>(ptr: fmi2String) -> Option<std::borrow::Cow<'a, str>> {
    if ptr.is_null() {
        None
    } else {
        Some(unsafe { CStr::from_ptr(ptr) }.to_string_lossy())
    }
}
