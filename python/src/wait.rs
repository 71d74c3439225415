//! Long work off the GIL, with Ctrl-C heard: the work runs on a thread of its own while the
//! calling thread, every [`POLL`], takes the GIL to let Python run its signal handlers
//! (and to report progress). A KeyboardInterrupt, or any exception a handler raises,
//! requests the work's [`StopFlag`]; the work then ends at its next check (every 1024
//! steps of a run) and keeps what it computed.

use cosim::interrupt::StopFlag;
use pyo3::prelude::*;
use std::sync::{Condvar, Mutex};
use std::time::Duration;

/// How often signals are checked: Ctrl-C stops a run well within 0.2 s.
const POLL: Duration = Duration::from_millis(20);

/// Runs `work` to its end with the GIL released; `tick` is called with the GIL after every
/// poll. The exception a signal handler raised, if one did, comes back beside the result.
pub fn off_the_gil<T: Send>(
    py: Python<'_>,
    stop: &StopFlag,
    mut tick: impl FnMut(Python<'_>),
    work: impl FnOnce() -> T + Send,
) -> PyResult<(T, Option<PyErr>)> {
    let finished = (Mutex::new(false), Condvar::new());
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            // Set even when `work` panics, so the wait below ends.
            let _done = Done(&finished);
            work()
        });
        let mut signalled = None;
        loop {
            let over = py.detach(|| {
                let (done, changed) = &finished;
                let guard = done.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
                let (guard, _) = changed
                    .wait_timeout_while(guard, POLL, |done| !*done)
                    .unwrap_or_else(std::sync::PoisonError::into_inner);
                *guard
            });
            tick(py);
            if over {
                break;
            }
            if let Err(exception) = py.check_signals() {
                stop.request();
                signalled.get_or_insert(exception);
            }
        }
        let result = py.detach(|| worker.join()).map_err(|panic| {
            let what = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("a panic");
            crate::errors::Error::new_err(format!("internal error (please report it): {what}"))
        })?;
        Ok((result, signalled))
    })
}

/// Marks the work done when dropped, and wakes the waiting thread.
struct Done<'a>(&'a (Mutex<bool>, Condvar));

impl Drop for Done<'_> {
    fn drop(&mut self) {
        let (done, changed) = self.0;
        *done.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = true;
        changed.notify_all();
    }
}
