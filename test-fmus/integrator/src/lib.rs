//! `Integrator`: a test FMU for the master, forward Euler `x(t+h) = x(t) + h*u(t)`.
//!
//! Exact in the sense the tests need: each step adds `h*u` with `u` the input held during
//! the step, so expected values can be computed in the test with the same operations.

use fmi2_export::{Logger, Model, StepError, Variable};
use serde::{Deserialize, Serialize};

#[derive(Clone, Default, Serialize, Deserialize)]
pub struct Integrator {
    rate: f64,
    initial_value: f64,
    value: f64,
    steps: i32,
}

type Var = Variable<Integrator>;

static VARIABLES: [Var; 4] = [
    Var::real_input("u", |m| &mut m.rate, 0.0)
        .unit("1/s")
        .describe("Rate of change"),
    Var::real_parameter("x0", |m| &mut m.initial_value, 0.0)
        .unit("1")
        .describe("Initial value of x"),
    Var::real_output("x", |m| &mut m.value)
        .unit("1")
        .describe("Integral of u, forward Euler")
        .initial_dependencies(&["x0"]),
    Var::integer_output("steps", |m| &mut m.steps)
        .describe("Number of completed steps")
        .initial_dependencies(&[]),
];

impl Model for Integrator {
    const MODEL_IDENTIFIER: &'static str = "Integrator";
    const DESCRIPTION: &'static str = "Forward Euler integrator (test FMU)";

    fn variables() -> &'static [Variable<Self>] {
        &VARIABLES
    }

    fn initialize(&mut self, _start_time: f64) {
        self.value = self.initial_value;
        self.steps = 0;
    }

    fn do_step(&mut self, _time: f64, step: f64, _logger: &Logger) -> Result<(), StepError> {
        let value = self.value + step * self.rate;
        if !value.is_finite() {
            return Err(StepError::Error(format!("x overflows to {value}")));
        }
        self.value = value;
        self.steps += 1;
        Ok(())
    }
}

/// The prose of the FMU's `documentation/index.html`, which the export crate
/// (`test-fmus/integrator/fmi2`) hands to the layer with the table.
pub const DOCUMENTATION: &str = "<p>Test FMU: forward Euler <code>x(t+h) = x(t) + h*u(t)</code>.</p>";

#[cfg(test)]
mod tests {
    use fmi2_export::types::FMI2_OK;

    #[test]
    fn a_value_that_overflows_to_infinity_is_refused() {
        let slave = fmi2_testing::Api::in_process::<super::Integrator>().instantiate("overflow");
        assert_eq!(slave.set_real("x0", 1e308), FMI2_OK);
        slave.initialize();
        assert_eq!(slave.set_real("u", 1e308), FMI2_OK);
        assert_eq!(slave.refused_step(0.0, 1.0), "fmi2DoStep: x overflows to inf");
        assert_eq!(slave.real("x"), 1e308, "the value before the step is kept");
    }
}
