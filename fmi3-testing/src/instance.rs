//! Typed calls on an [`Instance`]: each sends one FMI 3.0 call with scalar arguments.

use crate::{FmuState, Instance, LogLine, Step};
use fmi3_export::types::*;

/// The value types a test reads and writes, each with its getter and setter.
pub trait Values: Copy + Default + std::fmt::Debug {
    /// `fmi3Get<Type>`.
    fn get(instance: &Instance, vr: &[fmi3ValueReference], values: &mut [Self]) -> fmi3Status;
    /// `fmi3Set<Type>`.
    fn set(instance: &Instance, vr: &[fmi3ValueReference], values: &[Self]) -> fmi3Status;
}

macro_rules! values {
    ($type:ty, $get:ident, $set:ident) => {
        impl Values for $type {
            fn get(instance: &Instance, vr: &[fmi3ValueReference], values: &mut [Self]) -> fmi3Status {
                // SAFETY: the instance is live; both arrays have the lengths passed.
                unsafe {
                    (instance.api.$get)(
                        instance.instance,
                        vr.as_ptr(),
                        vr.len(),
                        values.as_mut_ptr(),
                        values.len(),
                    )
                }
            }
            fn set(instance: &Instance, vr: &[fmi3ValueReference], values: &[Self]) -> fmi3Status {
                // SAFETY: the instance is live; both arrays have the lengths passed.
                unsafe {
                    (instance.api.$set)(
                        instance.instance,
                        vr.as_ptr(),
                        vr.len(),
                        values.as_ptr(),
                        values.len(),
                    )
                }
            }
        }
    };
}

values!(f64, get_float64, set_float64);
values!(i32, get_int32, set_int32);
values!(i64, get_int64, set_int64);
values!(bool, get_boolean, set_boolean);

impl Instance {
    pub fn vr(&self, name: &str) -> fmi3ValueReference {
        *self
            .value_references
            .get(name)
            .unwrap_or_else(|| panic!("no variable {name}"))
    }

    /// All log lines so far, and forgets them.
    pub fn take_log(&self) -> Vec<LogLine> {
        self.log.take()
    }

    /// The last message logged, for error assertions.
    pub fn last_message(&self) -> String {
        self.log.last_message()
    }

    /// `fmi3SetDebugLogging` with the given categories (empty: all).
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> fmi3Status {
        let names: Vec<std::ffi::CString> = categories.iter().map(|c| std::ffi::CString::new(*c).unwrap()).collect();
        let pointers: Vec<fmi3String> = names.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: the instance is live; the pointers are to locals of the length passed.
        unsafe { (self.api.set_debug_logging)(self.instance, on, pointers.len(), pointers.as_ptr()) }
    }

    /// `fmi3EnterInitializationMode(startTime = start, stopTime = stop)`.
    pub fn enter_init(&self, start: f64, stop: Option<f64>) -> fmi3Status {
        // SAFETY: the instance is live.
        unsafe {
            (self.api.enter_initialization_mode)(self.instance, false, 0.0, start, stop.is_some(), stop.unwrap_or(0.0))
        }
    }

    pub fn exit_init(&self) -> fmi3Status {
        // SAFETY: the instance is live.
        unsafe { (self.api.exit_initialization_mode)(self.instance) }
    }

    /// Enter (from 0, no stop time) and exit Initialization Mode; panics unless both answer OK.
    pub fn initialize(&self) {
        for status in [self.enter_init(0.0, None), self.exit_init()] {
            assert_eq!(status, FMI3_OK, "initialization failed: {:?}", self.take_log());
        }
    }

    /// `fmi3DoStep` and its out-arguments (NaN and `true`s where the FMU wrote nothing).
    pub fn do_step(&self, time: f64, step: f64) -> Step {
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        // SAFETY: the instance is live; the out-pointers are to locals.
        let status = unsafe {
            (self.api.do_step)(
                self.instance,
                time,
                step,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        Step {
            status,
            event_handling_needed: event,
            terminate_simulation: terminate,
            early_return: early,
            last_successful_time: last,
        }
    }

    /// The status of `fmi3DoStep`.
    pub fn step(&self, time: f64, step: f64) -> fmi3Status {
        self.do_step(time, step).status
    }

    /// The message of a step that must be refused.
    pub fn refused_step(&self, time: f64, step: f64) -> String {
        assert_eq!(self.step(time, step), FMI3_ERROR, "{:?}", self.take_log());
        self.last_message()
    }

    pub fn terminate(&self) -> fmi3Status {
        // SAFETY: the instance is live.
        unsafe { (self.api.terminate)(self.instance) }
    }

    pub fn reset(&self) -> fmi3Status {
        // SAFETY: the instance is live.
        unsafe { (self.api.reset)(self.instance) }
    }

    /// One value of `name`, or the status that refused it.
    pub fn try_get<T: Values>(&self, name: &str) -> Result<T, fmi3Status> {
        let mut value = [T::default()];
        match T::get(self, &[self.vr(name)], &mut value) {
            FMI3_OK => Ok(value[0]),
            status => Err(status),
        }
    }

    /// One value of `name`; panics unless the get answers OK.
    pub fn get<T: Values>(&self, name: &str) -> T {
        self.try_get(name)
            .unwrap_or_else(|s| panic!("get {name} answered {s}: {:?}", self.take_log()))
    }

    /// Sets one value of `name`.
    pub fn set<T: Values>(&self, name: &str, value: T) -> fmi3Status {
        T::set(self, &[self.vr(name)], &[value])
    }

    pub fn get_state(&self) -> FmuState {
        let mut state = std::ptr::null_mut();
        // SAFETY: the instance is live; the pointer is to a local.
        assert_eq!(unsafe { (self.api.get_fmu_state)(self.instance, &mut state) }, FMI3_OK);
        FmuState(state)
    }

    pub fn set_state(&self, state: &FmuState) -> fmi3Status {
        // SAFETY: the instance is live; the state is one of its library's.
        unsafe { (self.api.set_fmu_state)(self.instance, state.0) }
    }

    pub fn free_state(&self, mut state: FmuState) -> fmi3Status {
        // SAFETY: the instance is live; the state is one of its library's.
        unsafe { (self.api.free_fmu_state)(self.instance, &mut state.0) }
    }

    pub fn serialize(&self, state: &FmuState) -> Vec<u8> {
        let mut size = 0;
        // SAFETY: the instance is live; the pointers are to locals.
        assert_eq!(
            unsafe { (self.api.serialized_fmu_state_size)(self.instance, state.0, &mut size) },
            FMI3_OK
        );
        let mut bytes = vec![0u8; size];
        // SAFETY: the buffer has `size` bytes.
        let status = unsafe { (self.api.serialize_fmu_state)(self.instance, state.0, bytes.as_mut_ptr(), size) };
        assert_eq!(status, FMI3_OK);
        bytes
    }

    pub fn deserialize(&self, bytes: &[u8]) -> Result<FmuState, fmi3Status> {
        let mut state = std::ptr::null_mut();
        // SAFETY: the instance is live; the bytes have the length passed.
        match unsafe { (self.api.deserialize_fmu_state)(self.instance, bytes.as_ptr(), bytes.len(), &mut state) } {
            FMI3_OK => Ok(FmuState(state)),
            status => Err(status),
        }
    }

    /// `fmi3EnterEventMode`.
    pub fn enter_event_mode(&self) -> fmi3Status {
        // SAFETY: the instance is live.
        unsafe { (self.api.enter_event_mode)(self.instance) }
    }

    /// `fmi3EnterStepMode`.
    pub fn enter_step_mode(&self) -> fmi3Status {
        // SAFETY: the instance is live.
        unsafe { (self.api.enter_step_mode)(self.instance) }
    }

    /// `fmi3SetClock`.
    pub fn set_clock(&self, vr: &[fmi3ValueReference], values: &[fmi3Clock]) -> fmi3Status {
        assert_eq!(vr.len(), values.len());
        // SAFETY: the instance is live; both arrays have `vr.len()` elements.
        unsafe { (self.api.set_clock)(self.instance, vr.as_ptr(), vr.len(), values.as_ptr()) }
    }

    /// `fmi3UpdateDiscreteStates`: the status, and `terminateSimulation`.
    pub fn update_discrete_states(&self) -> (fmi3Status, bool) {
        let (mut update, mut terminate, mut nominals, mut values, mut defined) = (true, false, true, true, true);
        let mut next = -1.0;
        // SAFETY: the instance is live; every out-pointer is a local.
        let status = unsafe {
            (self.api.update_discrete_states)(
                self.instance,
                &mut update,
                &mut terminate,
                &mut nominals,
                &mut values,
                &mut defined,
                &mut next,
            )
        };
        if status == FMI3_OK {
            assert_eq!((update, nominals, values, defined), (false, false, false, false));
        }
        (status, terminate)
    }

    /// `fmi3GetIntervalDecimal` of one clock: status, interval, qualifier.
    pub fn interval(&self, vr: fmi3ValueReference) -> (fmi3Status, f64, fmi3IntervalQualifier) {
        let (mut interval, mut qualifier) = (0.0, 0);
        // SAFETY: the instance is live; the arrays are one-element locals.
        let status = unsafe { (self.api.get_interval_decimal)(self.instance, &vr, 1, &mut interval, &mut qualifier) };
        (status, interval, qualifier)
    }

    /// `fmi3GetShiftDecimal` of one clock: status, shift.
    pub fn shift(&self, vr: fmi3ValueReference) -> (fmi3Status, f64) {
        let mut shift = 0.0;
        // SAFETY: the instance is live; the arrays are one-element locals.
        let status = unsafe { (self.api.get_shift_decimal)(self.instance, &vr, 1, &mut shift) };
        (status, shift)
    }
}

impl fmi2_testing::Steps for Instance {
    fn step(&self, time: f64, size: f64) -> u32 {
        Instance::step(self, time, size)
    }
    fn refused_step(&self, time: f64, size: f64) -> String {
        Instance::refused_step(self, time, size)
    }
}
