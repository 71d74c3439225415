//! The model behind the export layers' own tests. Each test exports it with its layer's
//! `export_fmu!`, so the one model is checked behind FMI 2.0 and FMI 3.0 alike.

use fmi2_export::{EnumerationType, Logger, Model, StepError, Variable};
use serde::{Deserialize, Serialize};

/// Counts steps; `fail_at` makes the step with that number panic (1), discard (2), fail (3)
/// or complete and ask to stop (4). `y` follows `u` times the mode, at the step's end.
#[derive(Clone, Default, Serialize, Deserialize)]
pub struct Probe {
    pub steps: i32,
    pub fail_at: i32,
    pub failure: i32,
    pub period: f64,
    pub mode: i32,
    pub flag: bool,
    pub u: f64,
    pub y: f64,
}

static MODE: EnumerationType = EnumerationType {
    name: "ProbeMode",
    items: &[("single", "y = u"), ("double", "y = 2 u")],
};

/// A row of the probe's table.
pub type Var = Variable<Probe>;
pub static VARIABLES: &[Var] = &[
    Var::integer_output("steps", |m| &mut m.steps)
        .describe("Steps taken")
        .initial_dependencies(&[]),
    Var::integer_parameter("fail_at", |m| &mut m.fail_at, -1).describe("Step that fails"),
    Var::integer_parameter("failure", |m| &mut m.failure, 1)
        .describe("1 panic, 2 discard, 3 error, 4 terminate")
        .tunable(),
    Var::real_parameter("period", |m| &mut m.period, 1.0)
        .unit("s")
        .positive()
        .describe("A strictly positive parameter"),
    Var::enumeration_parameter("mode", |m| &mut m.mode, &MODE, 1).describe("The gain, by name"),
    Var::boolean_input("flag", |m| &mut m.flag, true).describe("A Boolean input"),
    Var::real_input("u", |m| &mut m.u, 0.0).unit("1").describe("An input"),
    Var::real_output("y", |m| &mut m.y)
        .unit("1")
        .describe("u times the mode")
        .initial_dependencies(&["mode", "u"]),
];

impl Model for Probe {
    const MODEL_IDENTIFIER: &'static str = "Probe";
    const DESCRIPTION: &'static str = "Test model";
    fn variables() -> &'static [Variable<Self>] {
        VARIABLES
    }
    fn validate(&self) -> Result<(), String> {
        if self.steps < 0 {
            return Err(format!("steps = {} is negative", self.steps));
        }
        if self.period > 100.0 {
            return Err(format!("period = {} is longer than 100 s", self.period));
        }
        Ok(())
    }
    fn initialize(&mut self, _start_time: f64) {
        self.steps = 0;
        self.y = self.u * f64::from(self.mode);
    }
    fn do_step(&mut self, _time: f64, _step: f64, _logger: &Logger) -> Result<(), StepError> {
        if self.steps == self.fail_at {
            match self.failure {
                1 => panic!("probe panics at step {} with 100% certainty", self.steps),
                2 => return Err(StepError::Discard("probe discards".into())),
                4 => {
                    self.steps += 1;
                    return Err(StepError::Terminate("probe asks to stop".into()));
                }
                _ => return Err(StepError::Error("probe fails".into())),
            }
        }
        self.steps += 1;
        self.y = self.u * f64::from(self.mode);
        Ok(())
    }
}
