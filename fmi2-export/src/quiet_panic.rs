//! A panic inside an FMI call is caught at the C ABI and logged through the tool's logger
//! (`fmi2Fatal`); the default panic hook would also print it, with a backtrace hint, on the
//! host's stderr, which is not ours to write to. A hook installed once per library stays
//! silent while a call of this layer runs on the thread and passes every other panic on to
//! the hook it replaced (in an FMU library that is only the layer's own code; in a test
//! that links a model, the test harness's panics still print).

use std::cell::Cell;
use std::panic::{AssertUnwindSafe, PanicHookInfo, catch_unwind};
use std::sync::{Once, OnceLock};

type Hook = Box<dyn Fn(&PanicHookInfo<'_>) + Sync + Send + 'static>;

thread_local! {
    /// Whether this thread runs a call of this layer. `const` and without a destructor, so
    /// nothing of it outlives an unloaded library.
    static IN_CALL: Cell<bool> = const { Cell::new(false) };
}

/// The hook that was in place before ours. Kept in a static rather than captured, so that
/// our hook is a zero-sized closure: installing it allocates nothing that an unloaded
/// library would leak.
static PREVIOUS: OnceLock<Hook> = OnceLock::new();

#[inline]
fn install() {
    static INSTALL: Once = Once::new();
    INSTALL.call_once(|| {
        let _ = PREVIOUS.set(std::panic::take_hook());
        std::panic::set_hook(Box::new(|info| {
            if !IN_CALL.with(Cell::get)
                && let Some(previous) = PREVIOUS.get()
            {
                previous(info);
            }
        }));
    });
}

/// `catch_unwind(body)`, with a panic of `body` kept off the host's stderr.
pub fn catch_quietly<T>(body: impl FnOnce() -> T) -> std::thread::Result<T> {
    install();
    // One look-up of the thread's flag for both ends of the call (in a loaded library
    // each look-up of a thread-local is a call into the dynamic linker).
    IN_CALL.with(|flag| {
        let outer = flag.replace(true);
        let result = catch_unwind(AssertUnwindSafe(body));
        flag.set(outer);
        result
    })
}
