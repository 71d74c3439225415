//! FMI 3.0 Event Mode for an FMU with a periodic input clock: the calls the master makes at
//! the clock's ticks (docs/master.md, "Clocked FMI 3.0 FMUs").

use super::*;
use fmi::fmi3::binding::Fmi3Binding;

/// The most `fmi3UpdateDiscreteStates` calls of one event: an FMU that still asks for
/// another after these does not settle.
const EVENT_ITERATIONS: usize = 100;

/// The FMI 3.0 binding: these calls are made to FMI 3.0 FMUs with a clock only.
fn fmi3(binding: &Binding) -> &Fmi3Binding {
    match binding {
        Binding::Fmi3(binding) => binding,
        Binding::Fmi2(_) => unreachable!("FMI 2.0 has no Event Mode"),
    }
}

impl FmuInstance {
    pub fn enter_event_mode(&mut self, time: f64) -> Result<()> {
        self.checked_call(
            Call::EnterEventMode,
            time,
            format_args!("fmi3EnterEventMode()"),
            // SAFETY: checked symbol, live component.
            |binding, component| unsafe { fmi3(binding).fmi3EnterEventMode(component) },
        )
    }

    pub fn enter_step_mode(&mut self, time: f64) -> Result<()> {
        self.checked_call(
            Call::EnterStepMode,
            time,
            format_args!("fmi3EnterStepMode()"),
            // SAFETY: checked symbol, live component.
            |binding, component| unsafe { fmi3(binding).fmi3EnterStepMode(component) },
        )
    }

    /// Activates the clock `vr` for this Event Mode.
    pub fn activate_clock(&mut self, vr: u32, time: f64) -> Result<()> {
        let active = true;
        self.checked_call(
            Call::SetClock,
            time,
            format_args!("fmi3SetClock(vr=[{vr}], values=[true])"),
            // SAFETY: checked symbol, live component; both arrays are one-element locals.
            |binding, component| unsafe { fmi3(binding).fmi3SetClock(component, &vr, 1, &active) },
        )
    }

    /// `fmi3UpdateDiscreteStates` until the FMU needs no more; its request to stop is
    /// [`Error::StopRequested`] at `time`.
    pub fn update_discrete_states(&mut self, time: f64) -> Result<()> {
        for _ in 0..EVENT_ITERATIONS {
            let (mut again, mut terminate, mut nominals, mut values, mut defined, mut next) =
                (false, false, false, false, false, 0.0);
            self.checked_call(
                Call::UpdateDiscreteStates,
                time,
                format_args!("fmi3UpdateDiscreteStates()"),
                // SAFETY: checked symbol, live component; every out-pointer is a local.
                |binding, component| unsafe {
                    fmi3(binding).fmi3UpdateDiscreteStates(
                        component,
                        &mut again,
                        &mut terminate,
                        &mut nominals,
                        &mut values,
                        &mut defined,
                        &mut next,
                    )
                },
            )?;
            if terminate {
                return Err(Error::StopRequested {
                    instance: self.name.clone(),
                    time,
                });
            }
            if !again {
                return Ok(());
            }
        }
        Err(system(format!(
            "instance '{}': fmi3UpdateDiscreteStates still asks for another update after {EVENT_ITERATIONS} {}",
            self.name,
            crate::error::at_time(time)
        )))
    }

    /// The interval and the shift (the first tick after the start) of the clock `vr`, as
    /// the FMU gives them in Initialization Mode.
    pub fn clock_timing(&mut self, vr: u32, time: f64) -> Result<(f64, f64)> {
        let (mut interval, mut qualifier, mut shift) = (f64::NAN, 0, f64::NAN);
        self.checked_call(
            Call::GetIntervalDecimal,
            time,
            format_args!("fmi3GetIntervalDecimal(vr=[{vr}])"),
            // SAFETY: checked symbol, live component; the arrays are one-element locals.
            |binding, component| unsafe {
                fmi3(binding).fmi3GetIntervalDecimal(component, &vr, 1, &mut interval, &mut qualifier)
            },
        )?;
        self.checked_call(
            Call::GetShiftDecimal,
            time,
            format_args!("fmi3GetShiftDecimal(vr=[{vr}])"),
            // SAFETY: checked symbol, live component; the array is a one-element local.
            |binding, component| unsafe { fmi3(binding).fmi3GetShiftDecimal(component, &vr, 1, &mut shift) },
        )?;
        Ok((interval, shift))
    }
}
