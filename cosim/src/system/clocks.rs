//! FMI 3.0 FMUs with a periodic input clock (docs/master.md, "Clocked FMI 3.0 FMUs"): which
//! instances have one, checked when the system is built, and their ticks as whole numbers
//! of base steps, fixed in initialization.
//!
//! The master runs an instance's ticks at the ends of its steps, so a clock must tick on the
//! instance's communication points: its interval and shift whole multiples of the
//! instance's step. Such an instance's inputs and outputs are exchanged at the ticks only
//! (FMI 3.0 allows a clocked variable to be set or read only while its clock is active), so
//! each of them must be clocked.

use super::layout::Layout;
use crate::error::{Result, system};
use crate::instance::FmuInstance;
use fmi2_model_description::{Causality, Clock};
use system_description::error::number;
use system_description::names::Names;

/// An instance's clock as the system runs it.
#[derive(Debug)]
pub struct InstanceClock {
    pub value_reference: u32,
    name: String,
    /// The interval and shift the model description writes, or `None`: the FMU gives
    /// them in Initialization Mode (`fixed` without `intervalDecimal`).
    declared: Option<(f64, f64)>,
    /// Known once initialized.
    schedule: Option<Schedule>,
}

/// The ticks in base steps: `first`, `first + every`, …
#[derive(Clone, Copy, Debug)]
struct Schedule {
    first: u64,
    every: u64,
}

/// How close to a whole number of steps an interval or shift must be: masters and FMUs
/// compute times in floating point.
const STEP_TOLERANCE: f64 = 1e-9;

impl InstanceClock {
    /// Whether the clock ticks at base step `tick` (once initialized).
    #[inline]
    pub fn ticks_at(&self, tick: u64) -> bool {
        self.schedule
            .is_some_and(|s| tick >= s.first && (tick - s.first).is_multiple_of(s.every))
    }

    /// Learns the ticks (asking the FMU if its description does not write them) and
    /// checks that they fall on the instance's communication points, `step` apart, where
    /// the instance steps every `multiple` base steps.
    pub fn schedule(&mut self, instance: &mut FmuInstance, multiple: u64, step: f64, time: f64) -> Result<()> {
        let (interval, shift) = match self.declared {
            Some(declared) => declared,
            None => instance.clock_timing(self.value_reference, time)?,
        };
        let steps = |seconds: f64| {
            let count = (seconds / step).round();
            ((seconds - count * step).abs() <= STEP_TOLERANCE * step.max(seconds.abs()) && count >= 0.0)
                .then_some(count as u64)
        };
        match (interval.is_finite() && interval > 0.0, steps(interval), steps(shift)) {
            (true, Some(every), Some(first)) if every > 0 => {
                self.schedule = Some(Schedule {
                    first: first * multiple,
                    every: every * multiple,
                });
                Ok(())
            }
            _ => Err(system(format!(
                "instance '{}': clock '{}' ticks every {} s from {} s after the start, not on the instance's communication points (every {} s): choose a step that divides its interval and shift",
                instance.name,
                self.name,
                number(interval),
                number(shift),
                number(step)
            ))),
        }
    }
}

/// Each instance's clock, or `None`; an error for a clock the master cannot run or an
/// exchanged input or output it does not clock.
pub fn clocks_of(names: &Names, layout: &Layout) -> Result<Vec<Option<InstanceClock>>> {
    (0..names.count())
        .map(|instance| {
            let model = names.model(instance);
            let name = names.instance_name(instance);
            match model.clocks.as_slice() {
                [] => Ok(None),
                [clock] => {
                    check_clocked(name, clock, model, instance, layout)?;
                    runnable(name, clock).map(Some)
                }
                clocks => Err(system(format!(
                    "instance '{name}': the FMU has {} clocks ({}); cosim runs FMUs with one periodic input clock",
                    clocks.len(),
                    clocks.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ")
                ))),
            }
        })
        .collect()
}

/// A periodic input clock with a constant or fixed interval.
fn runnable(instance: &str, clock: &Clock) -> Result<InstanceClock> {
    let refuse = |what: String| {
        Err(system(format!(
            "instance '{instance}': clock '{}' is {what}; cosim runs periodic input clocks whose interval is constant or fixed",
            clock.name
        )))
    };
    if clock.causality != Causality::Input {
        return refuse(format!("an {} clock", clock.causality.name()));
    }
    let declared = match (clock.interval_variability.as_str(), clock.interval) {
        ("constant" | "fixed", Some(interval)) => Some((interval, clock.shift.unwrap_or(0.0))),
        ("fixed", None) => None,
        ("constant", None) => return refuse("constant without an intervalDecimal".into()),
        (other, _) => return refuse(format!("a {other} clock")),
    };
    Ok(InstanceClock {
        value_reference: clock.value_reference,
        name: clock.name.clone(),
        declared,
        schedule: None,
    })
}

/// Every input and output of the instance that the system exchanges is clocked by `clock`.
fn check_clocked(
    instance_name: &str,
    clock: &Clock,
    model: &fmi2_model_description::ModelDescription,
    instance: usize,
    layout: &Layout,
) -> Result<()> {
    let exchanged = model.variables.iter().filter(|v| {
        matches!(v.causality, Causality::Input | Causality::Output)
            && (layout.inputs.holds(instance, v) || layout.outputs.holds(instance, v))
    });
    match exchanged
        .into_iter()
        .find(|v| !clock.clocked.contains(&v.value_reference))
    {
        None => Ok(()),
        Some(variable) => Err(system(format!(
            "instance '{instance_name}': {} '{}' is not clocked by clock '{}': cosim exchanges a clocked FMU's inputs and outputs at its clock's ticks only",
            variable.causality.name(),
            variable.name,
            clock.name
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clock(causality: Causality, variability: &str, interval: Option<f64>) -> Clock {
        Clock {
            name: "tick".into(),
            value_reference: 9,
            causality,
            interval_variability: variability.into(),
            interval,
            shift: None,
            clocked: vec![1],
        }
    }

    fn refusal(clock: &Clock) -> String {
        runnable("c", clock).unwrap_err().to_string()
    }

    #[test]
    fn periodic_input_clocks_run_and_others_are_refused_by_kind() {
        let constant = runnable("c", &clock(Causality::Input, "constant", Some(0.01))).unwrap();
        assert_eq!(constant.declared, Some((0.01, 0.0)), "shiftDecimal defaults to 0");
        let fixed = runnable("c", &clock(Causality::Input, "fixed", None)).unwrap();
        assert_eq!(fixed.declared, None, "asked in Initialization Mode");
        let tail = "; cosim runs periodic input clocks whose interval is constant or fixed";
        for (clock, what) in [
            (clock(Causality::Output, "triggered", None), "an output clock"),
            (clock(Causality::Input, "triggered", None), "a triggered clock"),
            (clock(Causality::Input, "countdown", None), "a countdown clock"),
            (clock(Causality::Input, "tunable", Some(0.01)), "a tunable clock"),
            (
                clock(Causality::Input, "constant", None),
                "constant without an intervalDecimal",
            ),
        ] {
            assert_eq!(refusal(&clock), format!("instance 'c': clock 'tick' is {what}{tail}"));
        }
    }

    #[test]
    fn ticks_fall_every_interval_from_the_shift_in_base_steps() {
        let mut clock = runnable("c", &clock(Causality::Input, "fixed", None)).unwrap();
        assert!(!clock.ticks_at(0), "no ticks before the schedule is known");
        // A first tick that is no multiple of the interval (nor half of one).
        clock.schedule = Some(Schedule { first: 5, every: 4 });
        let ticks: Vec<u64> = (0..20).filter(|&tick| clock.ticks_at(tick)).collect();
        assert_eq!(ticks, [5, 9, 13, 17]);
    }
}
