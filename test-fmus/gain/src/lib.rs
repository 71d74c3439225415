//! `Gain`: a test FMU for the master, `y = k*u` with a one-step delay.
//!
//! Exact semantics (chosen so master tests can predict every value): `y` is computed in
//! `fmi2DoStep` from the input held during the step, so `y(t+h) = k*u(t)`; at
//! initialization `y(t0) = k*u(t0)`. The Integer and Boolean pairs are copied the same way
//! (`no(t+h) = ni(t)`, `bo(t+h) = bi(t)`) so the master's type handling can be tested.
//! `error_time`/`discard_time` (disabled when negative) make a step that would end after
//! them fail with `fmi2Error`/`fmi2Discard`, to test the master's failure reporting.

use fmi2_export::{Logger, Model, StepError, Variable};
use serde::{Deserialize, Serialize};

#[derive(Clone, Default, Serialize, Deserialize)]
pub struct Gain {
    input: f64,
    factor: f64,
    output: f64,
    ni: i32,
    no: i32,
    bi: bool,
    bo: bool,
    error_time: f64,
    discard_time: f64,
}

type Var = Variable<Gain>;

static VARIABLES: [Var; 9] = [
    Var::real_input("u", |m| &mut m.input, 0.0).unit("1").describe("Input"),
    Var::real_parameter("k", |m| &mut m.factor, 1.0)
        .tunable()
        .unit("1")
        .describe("Gain factor"),
    Var::real_output("y", |m| &mut m.output)
        .unit("1")
        .describe("k times the input held during the last step")
        .initial_dependencies(&["u", "k"]),
    Var::integer_input("ni", |m| &mut m.ni, 0).describe("Integer input, copied to no at the end of each step"),
    Var::integer_output("no", |m| &mut m.no)
        .describe("The Integer input held during the last step")
        .initial_dependencies(&["ni"]),
    Var::boolean_input("bi", |m| &mut m.bi, false).describe("Boolean input, copied to bo at the end of each step"),
    Var::boolean_output("bo", |m| &mut m.bo)
        .describe("The Boolean input held during the last step")
        .initial_dependencies(&["bi"]),
    Var::real_parameter("error_time", |m| &mut m.error_time, -1.0)
        .unit("s")
        .describe("A step ending after this time fails with fmi2Error (negative: never)"),
    Var::real_parameter("discard_time", |m| &mut m.discard_time, -1.0)
        .unit("s")
        .describe("A step ending after this time answers fmi2Discard (negative: never)"),
];

impl Model for Gain {
    const MODEL_IDENTIFIER: &'static str = "Gain";
    const DESCRIPTION: &'static str = "y = k*u with a one-step delay (test FMU)";

    fn variables() -> &'static [Variable<Self>] {
        &VARIABLES
    }

    fn validate(&self) -> Result<(), String> {
        overflow_check(self.factor * self.input)
    }

    fn initialize(&mut self, _start_time: f64) {
        self.output = self.factor * self.input;
        self.no = self.ni;
        self.bo = self.bi;
    }

    fn do_step(&mut self, time: f64, step: f64, logger: &Logger) -> Result<(), StepError> {
        let end = time + step;
        if self.error_time >= 0.0 && end > self.error_time {
            logger.event(&format!("error_time {} reached", self.error_time));
            return Err(StepError::Error(format!(
                "gain failed on purpose at t = {end:?} (error_time)"
            )));
        }
        if self.discard_time >= 0.0 && end > self.discard_time {
            return Err(StepError::Discard(format!(
                "gain discarded on purpose at t = {end:?} (discard_time)"
            )));
        }
        overflow_check(self.factor * self.input).map_err(StepError::Error)?;
        self.output = self.factor * self.input;
        self.no = self.ni;
        self.bo = self.bi;
        Ok(())
    }
}

/// Refuses a `y` that overflowed to infinity: an output must stay a number.
fn overflow_check(output: f64) -> Result<(), String> {
    if output.is_finite() {
        Ok(())
    } else {
        Err(format!("y = k*u overflows to {output}"))
    }
}

/// The prose of the FMU's `documentation/index.html`, which the export crate
/// (`test-fmus/gain/fmi2`) hands to the layer with the table.
pub const DOCUMENTATION: &str = "<p>Test FMU: <code>y(t+h) = k*u(t)</code>, Integer and Boolean copies.</p>";

#[cfg(test)]
mod tests {
    use fmi2_export::types::FMI2_OK;

    #[test]
    fn an_output_that_overflows_to_infinity_is_refused() {
        let slave = fmi2_testing::Api::in_process::<super::Gain>().instantiate("overflow");
        assert_eq!(slave.set_real("u", 1e300), FMI2_OK);
        assert_eq!(slave.set_real("k", 1e10), FMI2_OK);
        assert_eq!(
            slave.refused_init(),
            "fmi2EnterInitializationMode: y = k*u overflows to inf"
        );
        assert_eq!(slave.set_real("k", 1.0), FMI2_OK);
        slave.initialize();
        assert_eq!(slave.set_real("k", 1e10), FMI2_OK);
        assert_eq!(slave.refused_step(0.0, 0.1), "fmi2DoStep: y = k*u overflows to inf");
    }
}
