//! `Feedthrough`: a test FMU with an input and an output of each kind a master must treat
//! differently — continuous Real, discrete Real, Integer, Boolean and Enumeration — and a
//! model that asks the master to stop, as FMUs of other tools (the Reference-FMUs'
//! Feedthrough and Stair) do.
//!
//! Exact semantics, so that tests can predict every value: in Initialization Mode each
//! output is its input (`y(t0) = u(t0)`, declared as its only initial dependency); each
//! step copies the inputs held during it, so `y(t+h) = u(t)`. A step that ends at or after
//! `stop_at` (disabled when negative) completes and asks to end the simulation there:
//! `fmi2Discard`, then `fmi2Terminated` true and `fmi2LastSuccessfulTime` its end.

use fmi2_export::{EnumerationType, Logger, Model, StepError, Variable};
use serde::{Deserialize, Serialize};

#[derive(Clone, Default, Serialize, Deserialize)]
pub struct Feedthrough {
    real_in: f64,
    real_out: f64,
    discrete_in: f64,
    discrete_out: f64,
    integer_in: i32,
    integer_out: i32,
    boolean_in: bool,
    boolean_out: bool,
    choice_in: i32,
    choice_out: i32,
    stop_at: f64,
}

/// The Enumeration of `choice_in` and `choice_out`.
pub static CHOICE: EnumerationType = EnumerationType {
    name: "Choice",
    items: &[
        ("one", "The first item"),
        ("two", "The second item"),
        ("three", "The third item"),
    ],
};

type Var = Variable<Feedthrough>;

static VARIABLES: [Var; 11] = [
    Var::real_input("real_in", |m| &mut m.real_in, 0.0)
        .unit("1")
        .describe("Continuous Real input: a master interpolates it between table rows"),
    Var::real_output("real_out", |m| &mut m.real_out)
        .unit("1")
        .describe("real_in held during the last step")
        .initial_dependencies(&["real_in"]),
    Var::real_input("discrete_in", |m| &mut m.discrete_in, 0.0)
        .discrete()
        .unit("1")
        .describe("Discrete Real input: a master holds it between table rows"),
    Var::real_output("discrete_out", |m| &mut m.discrete_out)
        .discrete()
        .unit("1")
        .describe("discrete_in held during the last step")
        .initial_dependencies(&["discrete_in"]),
    Var::integer_input("integer_in", |m| &mut m.integer_in, 0).describe("Integer input"),
    Var::integer_output("integer_out", |m| &mut m.integer_out)
        .describe("integer_in held during the last step")
        .initial_dependencies(&["integer_in"]),
    Var::boolean_input("boolean_in", |m| &mut m.boolean_in, false).describe("Boolean input"),
    Var::boolean_output("boolean_out", |m| &mut m.boolean_out)
        .describe("boolean_in held during the last step")
        .initial_dependencies(&["boolean_in"]),
    Var::enumeration_input("choice_in", |m| &mut m.choice_in, &CHOICE, 1).describe("Enumeration input"),
    Var::enumeration_output("choice_out", |m| &mut m.choice_out, &CHOICE)
        .describe("choice_in held during the last step")
        .initial_dependencies(&["choice_in"]),
    Var::real_parameter("stop_at", |m| &mut m.stop_at, -1.0)
        .unit("s")
        .describe("A step ending at or after this time asks the master to stop (negative: never)"),
];

impl Feedthrough {
    fn copy_inputs(&mut self) {
        self.real_out = self.real_in;
        self.discrete_out = self.discrete_in;
        self.integer_out = self.integer_in;
        self.boolean_out = self.boolean_in;
        self.choice_out = self.choice_in;
    }
}

impl Model for Feedthrough {
    const MODEL_IDENTIFIER: &'static str = "Feedthrough";
    const DESCRIPTION: &'static str = "Each output is its input held during the last step (test FMU)";

    fn variables() -> &'static [Variable<Self>] {
        &VARIABLES
    }

    fn initialize(&mut self, _start_time: f64) {
        self.copy_inputs();
    }

    fn do_step(&mut self, time: f64, step: f64, _logger: &Logger) -> Result<(), StepError> {
        self.copy_inputs();
        let end = time + step;
        // The master's grid is a count of steps times h: allow for its rounding.
        if self.stop_at >= 0.0 && end >= self.stop_at - 1e-9 * (1.0 + self.stop_at) {
            return Err(StepError::Terminate(format!(
                "stop_at {:?} reached at t = {end:?}",
                self.stop_at
            )));
        }
        Ok(())
    }
}

/// The prose of the FMU's `documentation/index.html`, which the export crate
/// (`test-fmus/feedthrough/fmi2`) hands to the layer with the table.
pub const DOCUMENTATION: &str = "<p>Test FMU: each output is its input held during the last step; <code>stop_at</code> asks the master to stop.</p>";

#[cfg(test)]
mod tests {
    use fmi2_export::types::{FMI2_DISCARD, FMI2_OK, FMI2_TRUE};

    #[test]
    fn a_step_reaching_stop_at_completes_and_asks_to_stop() {
        let slave = fmi2_testing::Api::in_process::<super::Feedthrough>().instantiate("stop");
        assert_eq!(slave.set_real("stop_at", 0.2), FMI2_OK);
        assert_eq!(slave.set_real("real_in", 3.0), FMI2_OK);
        slave.initialize();
        assert_eq!(slave.step(0.0, 0.1), FMI2_OK);
        assert_eq!(slave.terminated(), Some(0));
        assert_eq!(slave.step(0.1, 0.1), FMI2_DISCARD);
        assert_eq!(slave.last_message(), "fmi2DoStep: stop_at 0.2 reached at t = 0.2");
        assert_eq!(slave.terminated(), Some(FMI2_TRUE));
        assert_eq!(slave.last_successful_time(), Some(0.2));
        assert_eq!(slave.real("real_out"), 3.0);
    }
}
