//! FMU log messages: the `fmi` crate's logger callback sends each one to the `log` crate
//! with the instance name as target. This logger prints them (with the instance name) and
//! keeps the last one per instance, so a failure report can quote it.
//!
//! The memory is thread-local: FMU callbacks run on the thread that made the FMI call, and
//! each worker of a parallel sweep owns its own instances (which may share names).

use std::cell::RefCell;
use std::collections::HashMap;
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
        // The fmi-sys callback marks FMU messages with module path "logger".
        let from_fmu = record.module_path() == Some("logger");
        if from_fmu {
            let message = record.args().to_string();
            LAST.with(|last| last.borrow_mut().insert(record.target().to_string(), message.clone()));
            if self.enabled(record.metadata()) || record.level() <= log::Level::Warn {
                eprintln!("[{}] {}: {message}", record.target(), record.level());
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
