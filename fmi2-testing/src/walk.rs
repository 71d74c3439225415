//! A seeded random walk over every FMI function, with good and bad arguments.

use crate::{Api, FmuState, Slave, parse};
use fmi2_export::types::*;

/// What a random walk of FMI calls achieved.
#[derive(Clone, Copy, Debug, Default)]
pub struct WalkStats {
    /// Calls that answered `fmi2OK`.
    pub ok: usize,
    /// Of them, completed `fmi2DoStep` calls.
    pub steps: usize,
}

/// Random FMI call sequences against one FMU: `sequences` instances, `calls` calls each,
/// drawn from every function with good and bad arguments (wrong states, wrong, backwards
/// and large times, NaN, unknown value references, corrupt and tampered FMU states).
/// Every answer must be a status a sound FMU may give, within [`CALL_CPU_LIMIT`];
/// `fmi2Fatal` (a panic caught at the C ABI here), a slower call or anything else fails.
/// Returns what the walk achieved, so a caller can check it got somewhere.
pub fn random_call_sequences(api: &Api, seed: u64, sequences: usize, calls: usize) -> Result<WalkStats, String> {
    let value_references: Vec<fmi2ValueReference> = parse(&api.model_description_text())
        .variables
        .iter()
        .map(|v| v.value_reference)
        .collect();
    walk(seed, sequences, calls, |sequence| Walk {
        slave: api.instantiate(&format!("random {sequence}")),
        value_references: &value_references,
        time: 0.0,
        saved: SavedStates::default(),
    })
}

/// One instance on a random walk, for [`walk`]: the FMI 2.0 and the FMI 3.0 walkers differ
/// in the calls they make, not in how a walk is driven and judged.
pub trait Walker {
    /// One call chosen by `pick`, and its status (FMI 2.0 and 3.0 number OK to Fatal
    /// alike, 0 to 4).
    fn call(&mut self, pick: u64, stats: &mut WalkStats) -> u32;
    /// The last line logged since the previous call, and forgets the lines.
    fn take_last_log(&mut self) -> Option<String>;
    /// The standard's name of a status.
    fn status_name(status: u32) -> &'static str;
    /// Frees the FMU states saved on the way; an error names what failed.
    fn free_saved(&mut self) -> Result<(), String>;
}

/// Drives `sequences` walkers (`start(sequence)` makes each) through `calls` calls drawn
/// from `seed`, and judges every answer: OK, Warning, Discard and Error are what a sound
/// FMU may answer; Fatal, another status or a call over [`CALL_CPU_LIMIT`] fails the walk.
pub fn walk<W: Walker>(
    seed: u64,
    sequences: usize,
    calls: usize,
    mut start: impl FnMut(usize) -> W,
) -> Result<WalkStats, String> {
    let mut draws = XorShift(seed | 1);
    let mut stats = WalkStats::default();
    for sequence in 0..sequences {
        let mut walker = start(sequence);
        for call in 0..calls {
            let pick = draws.next();
            let began = thread_cpu_time();
            let status = walker.call(pick, &mut stats);
            let spent = thread_cpu_time() - began;
            if spent > CALL_CPU_LIMIT {
                return Err(format!(
                    "sequence {sequence}, call {call} (draw {pick:#x}) took {spent:.3} s of CPU time"
                ));
            }
            match status {
                FMI2_OK => stats.ok += 1,
                FMI2_WARNING | FMI2_DISCARD | FMI2_ERROR => {}
                other => {
                    return Err(format!(
                        "sequence {sequence}, call {call} (draw {pick:#x}) answered {}: {:?}",
                        W::status_name(other),
                        walker.take_last_log()
                    ));
                }
            }
            walker.take_last_log();
        }
        walker.free_saved().map_err(|e| format!("sequence {sequence}: {e}"))?;
    }
    Ok(stats)
}

/// How many random call sequences a test walks per FMU: 10,000 in CI, more with the
/// environment variable `FMI2_WALK_SEQUENCES` (e.g. 1000000 for a long soak).
pub fn walk_sequences() -> usize {
    std::env::var("FMI2_WALK_SEQUENCES")
        .ok()
        .and_then(|count| count.parse().ok())
        .unwrap_or(10_000)
}

/// The most CPU time one call may take, s: a call that works longer counts as a hang. CPU
/// time of this thread, not the wall clock: on a loaded machine a long random step waits
/// for a core (one failure under a load of 6 was that), which is not a hang.
pub const CALL_CPU_LIMIT: f64 = 2.0;

/// The CPU time this thread has used, s.
fn thread_cpu_time() -> f64 {
    let mut now = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `now` is a valid, writable timespec for the call's duration.
    let status = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut now) };
    assert_eq!(status, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    now.tv_sec as f64 + now.tv_nsec as f64 * 1e-9
}

/// Marsaglia's xorshift64: the same seed gives the same walk.
struct XorShift(u64);

impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

pub const REALS: [f64; 9] = [0.0, 1.0, -1.0, 0.1, 127.0, -1e9, 1e300, f64::NAN, f64::INFINITY];
pub const INTEGERS: [i32; 8] = [0, 1, -1, 12, 360, 5000, i32::MAX, i32::MIN];
pub const STEP_SIZES: [f64; 9] = [0.001, 0.01, 0.002, 0.0, -0.001, 1e-13, f64::NAN, 1e4, 1e300];
pub const START_TIMES: [f64; 6] = [0.5, 0.5, 1e7, 1e8, 1e10, 1e300];
/// Numbers written over one number of a serialized FMU state.
pub const TAMPERED: [&str; 6] = ["1e300", "-1", "0", "1e-300", "-1e300", "4294967296"];

/// One instance on its walk: the time it should be at and the states saved on the way.
struct Walk<'a> {
    slave: Slave,
    value_references: &'a [fmi2ValueReference],
    time: f64,
    saved: SavedStates<FmuState>,
}

impl Walker for Walk<'_> {
    /// One call chosen by `pick`, weighted so that a walk often gets through
    /// initialization and steps.
    fn call(&mut self, pick: u64, stats: &mut WalkStats) -> fmi2Status {
        match (pick >> 32) % 24 {
            0 => start_experiment(pick, &mut self.time, |start, stop| self.slave.setup(start, stop)),
            1 | 2 => self.slave.enter_init(),
            3 | 4 => self.slave.exit_init(),
            5..=11 => drawn_step(pick, &mut self.time, stats, |from, size| self.slave.step(from, size)),
            12..=16 => self.get_or_set(pick),
            17 => self.end(pick),
            18 | 19 => self.saved.save_or_restore(&self.slave, pick, &mut self.time),
            20 => self.saved.serialize_round_trip(&self.slave, pick, &mut self.time),
            _ => {
                let categories = drawn_categories(pick, &["logEvents", "logCalls"]);
                self.slave.set_debug_logging(pick % 2 == 0, categories)
            }
        }
    }

    fn take_last_log(&mut self) -> Option<String> {
        self.slave.take_log().pop().map(|line| format!("{line:?}"))
    }

    fn status_name(status: u32) -> &'static str {
        status_name(status)
    }

    fn free_saved(&mut self) -> Result<(), String> {
        self.saved.free_all(&self.slave, "fmi2FreeFMUstate")
    }
}

impl Walk<'_> {
    /// A get or set of one variable of any type, now and then an unknown one.
    fn get_or_set(&mut self, pick: u64) -> fmi2Status {
        let vr = drawn_value_reference(pick, self.value_references);
        let real = REALS[(pick >> 16) as usize % REALS.len()];
        let integer = INTEGERS[(pick >> 20) as usize % INTEGERS.len()];
        let boolean = (pick % 2) as fmi2Boolean;
        let (api, component) = (&self.slave.api, self.slave.component);
        let (mut real_out, mut integer_out) = (0.0, 0);
        // SAFETY: the component is live; every pointer is to a local of one element.
        unsafe {
            match (pick >> 32) % 24 {
                12 => (api.set_real)(component, &vr, 1, &real),
                13 => (api.get_real)(component, &vr, 1, &mut real_out),
                14 => (api.set_integer)(component, &vr, 1, &integer),
                15 => (api.get_integer)(component, &vr, 1, &mut integer_out),
                _ if pick % 3 == 0 => (api.set_boolean)(component, &vr, 1, &boolean),
                _ => (api.get_boolean)(component, &vr, 1, &mut integer_out),
            }
        }
    }

    fn end(&mut self, pick: u64) -> fmi2Status {
        match pick % 4 {
            0 => self.slave.terminate(),
            1 => {
                self.time = 0.0;
                self.slave.reset()
            }
            // SAFETY: the component is live.
            _ => unsafe { (self.slave.api.cancel_step)(self.slave.component) },
        }
    }
}

/// Starts the experiment, `enter(start, stop)`, at a drawn start time and one time in
/// three with a stop time 2 s later; on OK the walk's `time` is the start. The FMI 2.0 walk
/// enters with fmi2SetupExperiment, the FMI 3.0 walk with fmi3EnterInitializationMode.
pub fn start_experiment(pick: u64, time: &mut f64, enter: impl FnOnce(f64, Option<f64>) -> u32) -> u32 {
    let start = START_TIMES[(pick >> 12) as usize % START_TIMES.len()];
    let status = enter(start, (pick % 3 == 0).then_some(start + 2.0));
    if status == FMI2_OK {
        *time = start;
    }
    status
}

/// Takes `step(from, size)`, a step of a drawn size from the walk's `time`, now and then
/// from a wrong (later or earlier) communication point; on OK `time` is the step's end.
pub fn drawn_step(pick: u64, time: &mut f64, stats: &mut WalkStats, step: impl FnOnce(f64, f64) -> u32) -> u32 {
    let size = STEP_SIZES[(pick >> 24) as usize % STEP_SIZES.len()];
    let from = match pick % 11 {
        0 => *time + 0.5,
        1 => *time - 0.5,
        _ => *time,
    };
    let status = step(from, size);
    if status == FMI2_OK {
        *time = from + size;
        stats.steps += 1;
    }
    status
}

/// One of the FMU's `value_references`, now and then (one draw in seven) an unknown one.
pub fn drawn_value_reference(pick: u64, value_references: &[u32]) -> u32 {
    if pick % 7 == 0 {
        9999
    } else {
        value_references[(pick >> 8) as usize % value_references.len()]
    }
}

/// The categories of a drawn set-debug-logging call: none (all), two that the FMU
/// knows (`known`), or one it does not.
pub fn drawn_categories<'a>(pick: u64, known: &'a [&'a str; 2]) -> &'a [&'a str] {
    match pick % 3 {
        0 => &[],
        1 => known,
        _ => &["noSuchCategory"],
    }
}

/// The FMU-state calls of an instance under test, for the walks' save, restore and
/// serialize draws (FMI 2.0's and FMI 3.0's take the same arguments).
pub trait StateCalls {
    type State;
    /// Gets a new FMU state: the status, and the state when it is OK.
    fn save(&self) -> (u32, Option<Self::State>);
    fn restore(&self, state: &Self::State) -> u32;
    fn free(&self, state: Self::State) -> u32;
    fn serialize(&self, state: &Self::State) -> Vec<u8>;
    fn deserialize(&self, bytes: &[u8]) -> Result<Self::State, u32>;
}

/// The FMU states a walk saved, each with the time the instance was at.
pub struct SavedStates<S>(Vec<(S, f64)>);

impl<S> Default for SavedStates<S> {
    fn default() -> Self {
        SavedStates(Vec::new())
    }
}

impl<S> SavedStates<S> {
    /// Saves a new state, or restores a saved one (and the walk's `time` with it).
    pub fn save_or_restore(&mut self, calls: &impl StateCalls<State = S>, pick: u64, time: &mut f64) -> u32 {
        if self.0.is_empty() || pick % 2 == 0 {
            let (status, state) = calls.save();
            if let Some(state) = state {
                self.0.push((state, *time));
            }
            status
        } else {
            let (state, at) = &self.0[pick as usize % self.0.len()];
            let status = calls.restore(state);
            if status == FMI2_OK {
                *time = *at;
            }
            status
        }
    }

    /// Serializes the last saved state and reads it back, now and then truncated or with
    /// one number tampered with.
    pub fn serialize_round_trip(&mut self, calls: &impl StateCalls<State = S>, pick: u64, time: &mut f64) -> u32 {
        let Some((state, at)) = self.0.last() else {
            return FMI2_OK;
        };
        let at = *at;
        let mut bytes = calls.serialize(state);
        let cut = bytes.len() * ((pick >> 40) as usize % 4) / 4;
        let tampered = pick % 4 == 1;
        match pick % 4 {
            0 => bytes.truncate(cut.max(1)),
            1 => bytes = tamper(&bytes, pick),
            _ => {}
        }
        let copy = match calls.deserialize(&bytes) {
            Ok(copy) => copy,
            Err(status) => return status,
        };
        // A tampered state that got in is restored at once, so the next calls run on it.
        let status = if tampered { calls.restore(&copy) } else { FMI2_OK };
        if status == FMI2_OK && tampered {
            *time = at;
        }
        self.0.push((copy, at));
        status
    }

    /// Frees every saved state; `what` names the free function for the error.
    pub fn free_all(&mut self, calls: &impl StateCalls<State = S>, what: &str) -> Result<(), String> {
        for (state, _) in self.0.drain(..) {
            if calls.free(state) != FMI2_OK {
                return Err(format!("{what} failed"));
            }
        }
        Ok(())
    }
}

impl StateCalls for Slave {
    type State = FmuState;
    fn save(&self) -> (u32, Option<FmuState>) {
        let mut state = std::ptr::null_mut();
        // SAFETY: the component is live; `state` is a local NULL state pointer.
        let status = unsafe { (self.api.get_fmu_state)(self.component, &mut state) };
        (status, (status == FMI2_OK).then_some(FmuState(state)))
    }
    fn restore(&self, state: &FmuState) -> u32 {
        self.set_state(state)
    }
    fn free(&self, state: FmuState) -> u32 {
        self.free_state(state)
    }
    fn serialize(&self, state: &FmuState) -> Vec<u8> {
        Slave::serialize(self, state)
    }
    fn deserialize(&self, bytes: &[u8]) -> Result<FmuState, u32> {
        Slave::deserialize(self, bytes)
    }
}

/// `bytes` (a JSON FMU state) with one of its numbers, chosen by `pick`, replaced by one of
/// [`TAMPERED`]: still well-formed, so only the FMU's own checks can refuse it.
fn tamper(bytes: &[u8], pick: u64) -> Vec<u8> {
    let text = String::from_utf8_lossy(bytes);
    let numbers: Vec<usize> = text
        .match_indices(':')
        .map(|(at, _)| at + 1)
        .filter(|&at| text[at..].starts_with(|c: char| c == '-' || c.is_ascii_digit()))
        .collect();
    if numbers.is_empty() {
        return bytes.to_vec();
    }
    let start = numbers[(pick >> 44) as usize % numbers.len()];
    let length = text[start..].find([',', '}', ']']).unwrap_or(text.len() - start);
    let value = TAMPERED[(pick >> 52) as usize % TAMPERED.len()];
    format!("{}{value}{}", &text[..start], &text[start + length..]).into_bytes()
}
