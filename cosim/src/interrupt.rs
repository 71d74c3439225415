//! Ctrl-C ends a run cleanly: the loop sees the flag (checked every 1024 steps), the FMUs
//! are terminated and the CSV is flushed, so every row computed before is kept. A second
//! Ctrl-C (the loop has not stopped: an FMU call hangs) ends the run at once, through
//! [`crate::emergency::die`].

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    if REQUESTED.swap(true, Ordering::Relaxed) {
        crate::emergency::die("interrupted twice (the call did not return)");
    }
}

/// Installs the SIGINT/SIGTERM handler (the CLI does; a library user may not want it).
pub fn install() {
    let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: the handler is an `extern "C" fn(c_int)` that swaps an atomic and, the
    // second time, calls `die`, which is written for signal context.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// Asks a running loop to stop, as Ctrl-C does (tests, embedding programs).
pub fn request() {
    REQUESTED.store(true, Ordering::Relaxed);
}

/// What a run checks every 1024 steps: the process's Ctrl-C flag and, for a caller that
/// stops its own runs (the Python package, on KeyboardInterrupt), a flag of its own.
#[derive(Clone, Debug, Default)]
pub struct StopFlag(Option<Arc<AtomicBool>>);

impl StopFlag {
    /// A flag of its own, besides the process's.
    pub fn new() -> StopFlag {
        StopFlag(Some(Arc::default()))
    }

    /// Asks the runs that check this flag to stop.
    pub fn request(&self) {
        if let Some(flag) = &self.0 {
            flag.store(true, Ordering::Relaxed);
        }
    }

    pub fn requested(&self) -> bool {
        requested() || self.0.as_ref().is_some_and(|flag| flag.load(Ordering::Relaxed))
    }
}
