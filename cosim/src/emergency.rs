//! What is saved when a run cannot end normally: an FMU that crashes (SIGSEGV, SIGBUS,
//! SIGILL, SIGFPE, SIGABRT), calls `exit()`, or hangs (`--step-timeout`, or a second
//! Ctrl-C). The main thread is then stuck in or lost to the FMU's code, so the way out is
//! a signal handler, an `atexit` hook or the monitor thread. Each prints one
//! `cosim: error: ...` line naming the instance, the call and the time, writes the CSV rows
//! not yet on disk, removes the unpacked FMU folders, and ends the process with status 1.
//!
//! Everything those paths read is in atomics set ahead of time: the FMI call in progress
//! ([`enter`], a few stores per call, no allocation), the CSV's pending rows
//! ([`publish_rows`], a few stores per row) and the unpacked folders ([`remember_folder`]). The activity is
//! kept per thread (a sweep steps runs on several): a crash or `exit()` names the call of
//! the thread it happened on, a hang the call that does not return.

use crate::fmu::FmiVersion;
use std::ffi::{CStr, CString, c_char};
use std::fmt::Write as _;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicI32, AtomicPtr, AtomicU8, AtomicU64, AtomicUsize, Ordering::Relaxed};
use std::time::Duration;

/// The FMI calls the master makes, as [`enter`] stores them, whichever the version.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Call {
    Instantiate,
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    DoStep,
    Terminate,
    GetReal,
    GetInteger,
    GetBoolean,
    SetReal,
    SetInteger,
    SetBoolean,
    GetVersion,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    GetBooleanStatus,
    GetRealStatus,
    /// FMI 3.0's Enumeration get and set (FMI 2.0 exchanges them as Integer).
    GetInt64,
    SetInt64,
    /// FMI 3.0's Event Mode, for an FMU with an input clock (FMI 2.0 has none).
    EnterEventMode,
    SetClock,
    UpdateDiscreteStates,
    EnterStepMode,
    GetIntervalDecimal,
    GetShiftDecimal,
}

/// Each call's name in FMI 2.0 and in FMI 3.0. FMI 3.0 has no experiment setup (its
/// fmi3EnterInitializationMode takes the times) and no status queries (fmi3DoStep
/// answers them): those rows name the call that does their job. FMI 2.0 has no Event Mode:
/// its rows name the FMI 3.0 calls, which are made to FMI 3.0 FMUs only.
const CALL_NAMES: [[&str; 2]; 27] = [
    ["fmi2Instantiate", "fmi3InstantiateCoSimulation"],
    ["fmi2SetDebugLogging", "fmi3SetDebugLogging"],
    ["fmi2SetupExperiment", "fmi3EnterInitializationMode"],
    ["fmi2EnterInitializationMode", "fmi3EnterInitializationMode"],
    ["fmi2ExitInitializationMode", "fmi3ExitInitializationMode"],
    ["fmi2DoStep", "fmi3DoStep"],
    ["fmi2Terminate", "fmi3Terminate"],
    ["fmi2GetReal", "fmi3GetFloat64"],
    ["fmi2GetInteger", "fmi3GetInt32"],
    ["fmi2GetBoolean", "fmi3GetBoolean"],
    ["fmi2SetReal", "fmi3SetFloat64"],
    ["fmi2SetInteger", "fmi3SetInt32"],
    ["fmi2SetBoolean", "fmi3SetBoolean"],
    ["fmi2GetVersion", "fmi3GetVersion"],
    ["fmi2GetFMUstate", "fmi3GetFMUState"],
    ["fmi2SetFMUstate", "fmi3SetFMUState"],
    ["fmi2FreeFMUstate", "fmi3FreeFMUState"],
    ["fmi2GetBooleanStatus", "fmi3DoStep"],
    ["fmi2GetRealStatus", "fmi3DoStep"],
    ["fmi2GetInteger", "fmi3GetInt64"],
    ["fmi2SetInteger", "fmi3SetInt64"],
    ["fmi3EnterEventMode", "fmi3EnterEventMode"],
    ["fmi3SetClock", "fmi3SetClock"],
    ["fmi3UpdateDiscreteStates", "fmi3UpdateDiscreteStates"],
    ["fmi3EnterStepMode", "fmi3EnterStepMode"],
    ["fmi3GetIntervalDecimal", "fmi3GetIntervalDecimal"],
    ["fmi3GetShiftDecimal", "fmi3GetShiftDecimal"],
];

impl Call {
    /// The function's name in the FMI version of the FMU it is made to.
    pub const fn name(self, version: FmiVersion) -> &'static str {
        CALL_NAMES[self as usize][version as usize]
    }

    /// What [`enter`] stores: the call and the version in one byte.
    const fn code(self, version: FmiVersion) -> u8 {
        self as u8 + (version as u8) * CALL_NAMES.len() as u8
    }
}

/// The name of the call that [`Call::code`] stored.
fn name_of_code(code: u8) -> &'static str {
    let (call, version) = (code as usize % CALL_NAMES.len(), code as usize / CALL_NAMES.len());
    CALL_NAMES
        .get(call)
        .and_then(|names| names.get(version))
        .copied()
        .unwrap_or("?")
}

/// One thread's FMI activity: the call in progress, a count of calls (so the monitor sees
/// one that does not return), and whether it is stepping a run (an `exit()` then comes
/// from an FMU). Each thread writes its own, on its own cache lines: threads of a sweep
/// that wrote one shared record would pass its line between cores at every call (that
/// cost the second core half its speed).
#[repr(align(128))]
struct Activity {
    instance: AtomicPtr<c_char>,
    call: AtomicU8,
    time: AtomicU64,
    calls: AtomicU64,
    running: AtomicBool,
}

impl Activity {
    const fn new() -> Activity {
        Activity {
            instance: AtomicPtr::new(std::ptr::null_mut()),
            call: AtomicU8::new(NO_CALL),
            time: AtomicU64::new(0),
            calls: AtomicU64::new(0),
            running: AtomicBool::new(false),
        }
    }
}

/// Records for this many threads; later threads share them (only their messages mix).
const THREADS: usize = 64;
static ACTIVITY: [Activity; THREADS] = [const { Activity::new() }; THREADS];
static THREADS_SEEN: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// This thread's record, chosen at its first FMI call (a const thread-local: readable
    /// in a signal handler).
    static SLOT: std::cell::Cell<usize> = const { std::cell::Cell::new(usize::MAX) };
}

/// This thread's activity record.
#[inline(always)]
fn own_slot() -> usize {
    SLOT.with(|slot| match slot.get() {
        usize::MAX => {
            let chosen = THREADS_SEEN.fetch_add(1, Relaxed) % THREADS;
            slot.set(chosen);
            chosen
        }
        chosen => chosen,
    })
}

/// Notes the FMI call about to be made (the instance name must outlive the call).
#[inline(always)]
pub fn enter(instance: &CStr, call: Call, version: FmiVersion, time: f64) {
    let activity = &ACTIVITY[own_slot()];
    activity.instance.store(instance.as_ptr().cast_mut(), Relaxed);
    activity.call.store(call.code(version), Relaxed);
    activity.time.store(time.to_bits(), Relaxed);
    activity
        .calls
        .store(activity.calls.load(Relaxed).wrapping_add(1), Relaxed);
}

/// `call` of a thread that is in no FMU call.
const NO_CALL: u8 = u8::MAX;

/// Notes that the call noted by [`enter`] has returned: a crash from here on is cosim's
/// own, and the watchdog leaves the thread alone.
#[inline(always)]
pub fn leave() {
    ACTIVITY[own_slot()].call.store(NO_CALL, Relaxed);
}

/// Whether this thread is inside an FMU call.
fn in_fmu_call() -> bool {
    ACTIVITY[own_slot()].call.load(Relaxed) != NO_CALL
}

/// Forgets an instance that is going away, wherever its call was the last noted.
pub fn forget_instance(instance: &CStr) {
    for activity in &ACTIVITY {
        let _ =
            activity
                .instance
                .compare_exchange(instance.as_ptr().cast_mut(), std::ptr::null_mut(), Relaxed, Relaxed);
    }
}

/// Marks the stepping of a run on this thread (started or ended).
pub fn set_running(running: bool) {
    ACTIVITY[own_slot()].running.store(running, Relaxed);
}

static CSV_FD: AtomicI32 = AtomicI32::new(-1);
static CSV_ROWS: AtomicPtr<u8> = AtomicPtr::new(std::ptr::null_mut());
static CSV_PENDING: AtomicUsize = AtomicUsize::new(0);
static CSV_ON_DISK: AtomicU64 = AtomicU64::new(0);
static FLUSH_DUE: AtomicBool = AtomicBool::new(false);

/// Publishes a CSV recorder's state: its file, its row buffer (fixed capacity, never
/// reallocated), the bytes of complete rows in it, and the bytes of complete rows on disk.
#[inline(always)]
pub fn publish_rows(fd: i32, rows: *const u8, pending: usize, on_disk: u64) {
    CSV_FD.store(fd, Relaxed);
    CSV_ROWS.store(rows.cast_mut(), Relaxed);
    CSV_ON_DISK.store(on_disk, Relaxed);
    CSV_PENDING.store(pending, Relaxed);
}

/// Withdraws a recorder's file (it is closing).
pub fn withdraw_rows(fd: i32) {
    if CSV_FD.load(Relaxed) == fd {
        CSV_FD.store(-1, Relaxed);
    }
}

/// True when the monitor asks for the rows to go to disk (every 100 ms); clears the request.
#[inline(always)]
pub fn flush_due() -> bool {
    FLUSH_DUE.load(Relaxed) && FLUSH_DUE.swap(false, Relaxed)
}

const FOLDER_SLOTS: usize = 64;
static FOLDERS: [AtomicPtr<c_char>; FOLDER_SLOTS] = [const { AtomicPtr::new(std::ptr::null_mut()) }; FOLDER_SLOTS];

/// A folder to remove in an emergency (a slot of the folder table, if one was free).
pub struct Registration(Option<usize>);

pub fn remember_folder(path: &Path) -> Registration {
    let Ok(text) = CString::new(path.as_os_str().as_encoded_bytes()) else {
        return Registration(None);
    };
    let text = text.into_raw();
    for (slot, folder) in FOLDERS.iter().enumerate() {
        if folder
            .compare_exchange(std::ptr::null_mut(), text, Relaxed, Relaxed)
            .is_ok()
        {
            return Registration(Some(slot));
        }
    }
    // SAFETY: `text` came from `CString::into_raw` above and was not stored anywhere.
    drop(unsafe { CString::from_raw(text) });
    Registration(None)
}

pub fn forget_folder(registration: &Registration) {
    if let Some(slot) = registration.0 {
        let text = FOLDERS[slot].swap(std::ptr::null_mut(), Relaxed);
        if !text.is_null() {
            // SAFETY: every pointer in FOLDERS came from `CString::into_raw`, and the swap
            // took it out, so it is freed once.
            drop(unsafe { CString::from_raw(text) });
        }
    }
}

/// A message built without allocating (signal handlers), cut at its capacity.
struct Line {
    bytes: [u8; 1024],
    len: usize,
}

impl std::fmt::Write for Line {
    fn write_str(&mut self, text: &str) -> std::fmt::Result {
        let take = text.len().min(self.bytes.len() - self.len);
        self.bytes[self.len..self.len + take].copy_from_slice(&text.as_bytes()[..take]);
        self.len += take;
        Ok(())
    }
}

/// Prints `cosim: error: instance 'x': <what> in <call> at t = <time>; ...` for this
/// thread's call, saves the rows, removes the folders and exits with status 1.
/// Allocation-free.
pub fn die(what: &str) -> ! {
    die_in(own_slot(), what)
}

/// [`die`] naming the call of the thread of activity record `slot`.
fn die_in(slot: usize, what: &str) -> ! {
    let mut line = Line {
        bytes: [0; 1024],
        len: 0,
    };
    let activity = &ACTIVITY[slot];
    let instance = activity.instance.load(Relaxed);
    let call = name_of_code(activity.call.load(Relaxed));
    let time = f64::from_bits(activity.time.load(Relaxed));
    let _ = if instance.is_null() || activity.call.load(Relaxed) == NO_CALL {
        write!(line, "cosim: error: {what}")
    } else {
        // SAFETY: `instance` points at the NUL-terminated name of a live instance (set by
        // `enter`, owned by the instance whose call is in progress).
        let name = unsafe { CStr::from_ptr(instance) }.to_str().unwrap_or("?");
        write!(
            line,
            "cosim: error: instance '{name}': {what} in {call} at t = {time:?}"
        )
    };
    if CSV_FD.load(Relaxed) >= 0 {
        let _ = write!(line, "; the rows computed before are written");
    }
    let _ = writeln!(line);
    // SAFETY: alarm(2) is async-signal-safe; its default action ends the process should
    // the cleanup below block (it allocates, and the FMU may have died holding a lock).
    unsafe { libc::alarm(5) };
    // SAFETY: writes a buffer we own to stderr; write(2) is async-signal-safe.
    unsafe { libc::write(2, line.bytes.as_ptr().cast(), line.len) };
    save_rows();
    remove_folders();
    // SAFETY: _exit(2) ends the process at once, which is the point here.
    unsafe { libc::_exit(1) }
}

/// Cuts the file back to its complete rows on disk and appends the pending ones.
fn save_rows() {
    let fd = CSV_FD.load(Relaxed);
    let rows = CSV_ROWS.load(Relaxed);
    if fd < 0 || rows.is_null() {
        return;
    }
    let on_disk = CSV_ON_DISK.load(Relaxed) as libc::off_t;
    let pending = CSV_PENDING.load(Relaxed);
    // SAFETY: fd is the recorder's open file and `rows` its live buffer of at least
    // `pending` bytes (published by the recorder, which is not running now).
    unsafe {
        libc::ftruncate(fd, on_disk);
        libc::pwrite(fd, rows.cast(), pending, on_disk);
    }
}

fn remove_folders() {
    for folder in &FOLDERS {
        let text = folder.load(Relaxed);
        if !text.is_null() {
            // SAFETY: a pointer from `remember_folder`, alive until `forget_folder`.
            let path = unsafe { CStr::from_ptr(text) };
            let path = <std::ffi::OsStr as std::os::unix::ffi::OsStrExt>::from_bytes(path.to_bytes());
            let _ = std::fs::remove_dir_all(path);
        }
    }
}

extern "C" fn on_crash(signal: libc::c_int) {
    if !in_fmu_call() {
        die(match signal {
            libc::SIGABRT => "cosim itself aborted (SIGABRT) outside any FMU call: out of memory, or an internal error",
            _ => "cosim itself crashed outside any FMU call (an internal error: please report it)",
        })
    }
    let what = match signal {
        libc::SIGSEGV => "the FMU crashed (SIGSEGV)",
        libc::SIGBUS => "the FMU crashed (SIGBUS)",
        libc::SIGILL => "the FMU crashed (SIGILL)",
        libc::SIGFPE => "the FMU crashed (SIGFPE)",
        _ => "the FMU aborted (SIGABRT)",
    };
    die(what)
}

extern "C" fn on_exit() {
    if ACTIVITY[own_slot()].running.load(Relaxed) {
        die("the FMU called exit()")
    }
}

const ALTERNATE_STACK: usize = 64 * 1024;

/// Installs the crash handlers (on an alternate stack, so a stack overflow is caught too),
/// the `atexit` hook, SIGXFSZ ignored (a file-size limit becomes a write error naming the
/// file), and the monitor thread: it asks for the CSV rows to be flushed every 100 ms and,
/// with a `step_timeout`, ends a call that has not returned in time. The CLI calls this; a
/// library user may not want it.
///
/// Once per process: a later call (`view-sweep --runs` runs several systems) changes
/// nothing and returns false, so monitor threads, alternate stacks and `atexit` hooks do
/// not pile up; the first call's `step_timeout` holds.
pub fn install(step_timeout: Option<Duration>) -> bool {
    static INSTALLED: AtomicBool = AtomicBool::new(false);
    if INSTALLED.swap(true, Relaxed) {
        return false;
    }
    let stack = Box::leak(vec![0u8; ALTERNATE_STACK].into_boxed_slice());
    let alternate = libc::stack_t {
        ss_sp: stack.as_mut_ptr().cast(),
        ss_flags: 0,
        ss_size: ALTERNATE_STACK,
    };
    // SAFETY: the stack is leaked (lives as long as the process); the handlers only call
    // `die`, which is written for signal context; `on_exit` is an `extern "C" fn()`.
    unsafe {
        libc::sigaltstack(&alternate, std::ptr::null_mut());
        for signal in [libc::SIGSEGV, libc::SIGBUS, libc::SIGILL, libc::SIGFPE, libc::SIGABRT] {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_crash as extern "C" fn(libc::c_int) as libc::sighandler_t;
            action.sa_flags = libc::SA_ONSTACK | libc::SA_RESETHAND;
            libc::sigaction(signal, &action, std::ptr::null_mut());
        }
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
        libc::atexit(on_exit);
    }
    std::thread::spawn(move || monitor(step_timeout));
    true
}

/// Every 100 ms: a flush request, and the watchdog's look at each thread's call in progress.
fn monitor(step_timeout: Option<Duration>) {
    let tick = Duration::from_millis(100);
    let mut last_calls = [0u64; THREADS];
    let mut still = [Duration::ZERO; THREADS];
    loop {
        std::thread::sleep(tick);
        FLUSH_DUE.store(true, Relaxed);
        for (slot, activity) in ACTIVITY
            .iter()
            .enumerate()
            .take(THREADS_SEEN.load(Relaxed).min(THREADS))
        {
            let calls = activity.calls.load(Relaxed);
            let in_call = activity.call.load(Relaxed) != NO_CALL;
            if calls != last_calls[slot] || !activity.running.load(Relaxed) || !in_call {
                last_calls[slot] = calls;
                still[slot] = Duration::ZERO;
                continue;
            }
            still[slot] += tick;
            if let Some(timeout) = step_timeout
                && still[slot] >= timeout
            {
                let mut what = Line {
                    bytes: [0; 1024],
                    len: 0,
                };
                let _ = write!(what, "no answer within {} s (--step-timeout)", timeout.as_secs_f64());
                die_in(
                    slot,
                    std::str::from_utf8(&what.bytes[..what.len]).unwrap_or("no answer (--step-timeout)"),
                )
            }
        }
    }
}
