//! FMU log messages: our logger callback (`fmu_logger.c` formats, `cosim_fmu_message`
//! decodes) sends each one to the `log` crate with the instance name as target. This
//! logger prints them (with the instance name) and keeps the last one per instance, so a
//! failure report can quote it.
//!
//! The callback trusts no pointer: a NULL instance name falls back to the name the master
//! gave (the component environment), a NULL category or message is shown as such, bytes
//! that are not UTF-8 are decoded lossily, any status value becomes a level, and a message
//! is cut at 4 KiB (the rest is counted, not echoed).
//!
//! The memory is thread-local: FMU callbacks run on the thread that made the FMI call, and
//! each worker of a parallel sweep owns its own instances (which may share names).

use fmi::fmi2::binding::fmi2Status;
use std::cell::RefCell;
use std::collections::HashMap;
use std::ffi::{CStr, c_char, c_int, c_void};
use std::sync::OnceLock;

thread_local! {
    static LAST: RefCell<HashMap<String, String>> = RefCell::new(HashMap::new());
}

struct Capture {
    level: log::LevelFilter,
}

impl log::Log for Capture {
    fn enabled(&self, metadata: &log::Metadata) -> bool {
        metadata.level() <= self.level
    }

    fn log(&self, record: &log::Record) {
        // Our callback (`cosim_fmu_message`) marks FMU messages with module path "logger".
        let from_fmu = record.module_path() == Some("logger");
        if from_fmu {
            let message = record.args().to_string();
            LAST.with(|last| last.borrow_mut().insert(record.target().to_string(), message.clone()));
            if self.enabled(record.metadata()) || record.level() <= log::Level::Warn {
                let name = system_description::error::shown(record.target());
                eprintln!("[{name}] {}: {message}", record.level());
            }
        } else if self.enabled(record.metadata()) && !record.target().starts_with("fmi") {
            eprintln!("{}: {}", record.level(), record.args());
        }
    }

    fn flush(&self) {}
}

static INSTALLED: OnceLock<bool> = OnceLock::new();

/// Installs the capturing logger once per process. `RUST_LOG=info` (or `debug`, `trace`)
/// shows every FMU message; warnings and errors are always shown.
pub fn install() {
    INSTALLED.get_or_init(|| {
        let level = match std::env::var("RUST_LOG").unwrap_or_default().to_lowercase().as_str() {
            "trace" => log::LevelFilter::Trace,
            "debug" => log::LevelFilter::Debug,
            "info" => log::LevelFilter::Info,
            "error" => log::LevelFilter::Error,
            "off" => log::LevelFilter::Off,
            _ => log::LevelFilter::Warn,
        };
        let ok = log::set_boxed_logger(Box::new(Capture { level })).is_ok();
        log::set_max_level(log::LevelFilter::Trace);
        ok
    });
}

/// The last message an instance logged on this thread, if any.
pub fn last_message(instance: &str) -> Option<String> {
    LAST.with(|last| last.borrow().get(instance).cloned())
}

/// Forgets an instance's messages (a new instance of the same name starts clean).
pub fn forget(instance: &str) {
    LAST.with(|last| last.borrow_mut().remove(instance));
}

unsafe extern "C" {
    /// In `fmu_logger.c`: formats the message and calls `cosim_fmu_message`.
    pub fn cosim_fmu_logger(
        environment: *mut c_void,
        instance_name: *const c_char,
        status: fmi2Status,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

/// The `fmi3LogMessageCallback` given to every FMI 3.0 instance: the message comes
/// formatted, and the instance environment is the instance's name (`FmuInstance::new`).
/// Never unwinds into the FMU.
///
/// # Safety
/// Called by the FMU with NULL or NUL-terminated strings, as FMI 3.0 requires.
pub unsafe extern "C" fn cosim_fmi3_logger(
    environment: *mut c_void,
    status: fmi2Status,
    category: *const c_char,
    message: *const c_char,
) {
    let length = if message.is_null() {
        0
    } else {
        // SAFETY: `message` is NUL-terminated, as FMI 3.0 requires.
        unsafe { CStr::from_ptr(message) }.to_bytes().len()
    };
    cosim_fmu_message(
        environment,
        std::ptr::null(),
        status as c_int,
        category,
        message,
        length,
    );
}

/// A C string from an FMU, or `None` for NULL; invalid UTF-8 decoded lossily.
///
/// # Safety
/// `text` is NULL or points at a NUL-terminated string.
unsafe fn text<'a>(text: *const c_char) -> Option<std::borrow::Cow<'a, str>> {
    // SAFETY: non-NULL and NUL-terminated, as the caller guarantees.
    (!text.is_null()).then(|| unsafe { CStr::from_ptr(text) }.to_string_lossy())
}

/// The level of an FMI status as a log call carries it (any value, not just the six).
fn level(status: c_int) -> (log::Level, Option<c_int>) {
    match status {
        0 | 5 => (log::Level::Info, None),
        1 => (log::Level::Warn, None),
        // fmi2Discard: the FMU says why it could not do what was asked; always shown.
        2 => (log::Level::Warn, None),
        3 | 4 => (log::Level::Error, None),
        other => (log::Level::Warn, Some(other)),
    }
}

/// The bytes of a message shown, its NUL included (`COSIM_MESSAGE_CAPACITY` in `fmu_logger.c`).
const MESSAGE_CAPACITY: usize = 4096;

/// Called by `cosim_fmu_logger` with the formatted (possibly cut) message and its full
/// length. Never unwinds into the FMU.
#[unsafe(no_mangle)]
extern "C" fn cosim_fmu_message(
    environment: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
    length: usize,
) {
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: each pointer is NULL or a NUL-terminated string: the FMU's (the standard
        // says so), the environment being the instance's own name (`FmuInstance::new`),
        // and the message the buffer `cosim_fmu_logger` formatted.
        let (name, category, message) = unsafe {
            (
                text(instance_name).or_else(|| text(environment.cast())),
                text(category),
                text(message),
            )
        };
        let name = name.unwrap_or("?".into());
        let mut message = message.map_or_else(|| "(NULL message)".to_string(), |m| m.into_owned());
        if length >= MESSAGE_CAPACITY {
            // FMI 2.0's messages come cut already (`fmu_logger.c`); FMI 3.0's come whole.
            let mut end = MESSAGE_CAPACITY - 1;
            while !message.is_char_boundary(end.min(message.len())) {
                end -= 1;
            }
            message.truncate(end);
            message.push_str(&format!(" [... cut: {length} bytes in all]"));
        }
        if category.is_none() {
            message.push_str(" (NULL category)");
        }
        let (level, odd_status) = level(status);
        if let Some(status) = odd_status {
            message = format!("(status {status}) {message}");
        }
        log::logger().log(
            &log::Record::builder()
                .args(format_args!("{message}"))
                .level(level)
                .module_path(Some("logger"))
                .target(&name)
                .build(),
        );
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_discard_is_a_warning_which_is_always_shown() {
        assert_eq!(level(2), (log::Level::Warn, None));
        assert_eq!(level(1), (log::Level::Warn, None));
        assert_eq!(level(3), (log::Level::Error, None));
        assert_eq!(level(42), (log::Level::Warn, Some(42)));
    }
}
