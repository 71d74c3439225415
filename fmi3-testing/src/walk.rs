//! The seeded random walk of `fmi2-testing` over the FMI 3.0 functions: the same driver,
//! draws and arguments ([`fmi2_testing::walk`]), FMI 3.0's calls.

use crate::{Api, FmuState, Instance, Values};
use fmi2_testing::WalkStats;
use fmi2_testing::walk::{
    INTEGERS, REALS, SavedStates, StateCalls, Walker, drawn_categories, drawn_step, drawn_value_reference,
    start_experiment, walk,
};
use fmi3_export::types::*;

/// Random FMI 3.0 call sequences against one FMU: `sequences` instances, `calls` calls
/// each, drawn from every offered function (and a few refused ones) with good and bad
/// arguments: wrong states, wrong, backwards and large times, NaN, unknown value
/// references, values of every type the FMU exchanges, corrupt and tampered FMU states.
/// `fmi3Fatal` (a panic caught at the C ABI), another status than OK, Warning, Discard or
/// Error, or a call that works longer than [`fmi2_testing::walk::CALL_CPU_LIMIT`] fails.
pub fn random_call_sequences(api: &Api, seed: u64, sequences: usize, calls: usize) -> Result<WalkStats, String> {
    let mut value_references: Vec<fmi3ValueReference> = crate::value_references(&api.model_description_text())
        .into_values()
        .collect();
    value_references.sort_unstable();
    walk(seed, sequences, calls, |sequence| Walk {
        instance: api.instantiate(&format!("random {sequence}")),
        value_references: &value_references,
        time: 0.0,
        saved: SavedStates::default(),
    })
}

/// One FMI 3.0 instance on its walk: the time it should be at and the states saved on the way.
struct Walk<'a> {
    instance: Instance,
    value_references: &'a [fmi3ValueReference],
    time: f64,
    saved: SavedStates<FmuState>,
}

impl Walker for Walk<'_> {
    /// One call chosen by `pick`, weighted as the FMI 2.0 walk is (initialization and
    /// steps often), with FMI 3.0's start and stop time in fmi3EnterInitializationMode.
    fn call(&mut self, pick: u64, stats: &mut WalkStats) -> fmi3Status {
        match (pick >> 32) % 24 {
            0..=2 => start_experiment(pick, &mut self.time, |start, stop| {
                self.instance.enter_init(start, stop)
            }),
            3 | 4 => self.instance.exit_init(),
            5..=11 => drawn_step(pick, &mut self.time, stats, |from, size| self.instance.step(from, size)),
            12..=16 => self.get_or_set(pick),
            17 => self.end(pick),
            18 | 19 => self.saved.save_or_restore(&self.instance, pick, &mut self.time),
            20 => self.saved.serialize_round_trip(&self.instance, pick, &mut self.time),
            _ => {
                let categories = drawn_categories(pick, &["logEvents", "logStatusError"]);
                self.instance.set_debug_logging(pick % 2 == 0, categories)
            }
        }
    }

    fn take_last_log(&mut self) -> Option<String> {
        self.instance.take_log().pop().map(|line| format!("{line:?}"))
    }

    fn status_name(status: u32) -> &'static str {
        status_name(status)
    }

    fn free_saved(&mut self) -> Result<(), String> {
        self.saved.free_all(&self.instance, "fmi3FreeFMUState")
    }
}

impl Walk<'_> {
    /// A get or set of one variable as any offered type, now and then an unknown one.
    fn get_or_set(&mut self, pick: u64) -> fmi3Status {
        let vr = [drawn_value_reference(pick, self.value_references)];
        let real = REALS[(pick >> 16) as usize % REALS.len()];
        let integer = INTEGERS[(pick >> 20) as usize % INTEGERS.len()];
        let instance = &self.instance;
        match ((pick >> 32) % 24, pick % 4) {
            (12, _) => f64::set(instance, &vr, &[real]),
            (13, _) => f64::get(instance, &vr, &mut [0.0]),
            (14, 0 | 1) => i32::set(instance, &vr, &[integer]),
            (14, _) => i64::set(instance, &vr, &[i64::from(integer)]),
            (15, 0 | 1) => i32::get(instance, &vr, &mut [0]),
            (15, _) => i64::get(instance, &vr, &mut [0]),
            (_, 0) => bool::set(instance, &vr, &[pick % 8 == 0]),
            (_, 1) => self.get_string(&vr),
            _ => bool::get(instance, &vr, &mut [false]),
        }
    }

    fn get_string(&self, vr: &[fmi3ValueReference; 1]) -> fmi3Status {
        let mut value: [fmi3String; 1] = [std::ptr::null()];
        // SAFETY: the instance is live; both arrays have one element.
        unsafe { (self.instance.api.get_string)(self.instance.instance, vr.as_ptr(), 1, value.as_mut_ptr(), 1) }
    }

    /// fmi3Terminate, fmi3Reset, the Event Mode functions (offered only by a clocked
    /// FMU, refused by the others, a refusal changing nothing), or Configuration Mode,
    /// which every FMU here refuses.
    fn end(&mut self, pick: u64) -> fmi3Status {
        let (api, instance) = (&self.instance.api, self.instance.instance);
        match pick % 7 {
            0 => self.instance.terminate(),
            1 => {
                self.time = 0.0;
                self.instance.reset()
            }
            2 => self
                .instance
                .set_clock(&[fmi3_export::CLOCK_VALUE_REFERENCE], &[pick % 2 == 0]),
            3 => self.instance.update_discrete_states().0,
            // SAFETY (all three): the instance is live.
            4 => unsafe { (api.enter_event_mode)(instance) },
            5 => unsafe { (api.enter_step_mode)(instance) },
            _ => unsafe { (api.fmi3EnterConfigurationMode)(instance) },
        }
    }
}

impl StateCalls for Instance {
    type State = FmuState;
    fn save(&self) -> (u32, Option<FmuState>) {
        let mut state = std::ptr::null_mut();
        // SAFETY: the instance is live; `state` is a local NULL state pointer.
        let status = unsafe { (self.api.get_fmu_state)(self.instance, &mut state) };
        (status, (status == FMI3_OK).then_some(FmuState(state)))
    }
    fn restore(&self, state: &FmuState) -> u32 {
        self.set_state(state)
    }
    fn free(&self, state: FmuState) -> u32 {
        self.free_state(state)
    }
    fn serialize(&self, state: &FmuState) -> Vec<u8> {
        Instance::serialize(self, state)
    }
    fn deserialize(&self, bytes: &[u8]) -> Result<FmuState, u32> {
        Instance::deserialize(self, bytes)
    }
}
