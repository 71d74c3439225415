//! What a model provides to the export layer: its identity, its variable table and its
//! equations. Nothing about the FMI calling conventions leaks in here.

use crate::logger::Logger;
use crate::variables::Variable;
use serde::{Serialize, de::DeserializeOwned};

/// The values a tool shows as the default experiment: the model-description type itself.
pub use fmi2_model_description::DefaultExperiment;

/// Why a step did not complete.
#[derive(Debug)]
pub enum StepError {
    /// The step could not be completed but the instance is sound; the master may retry
    /// from a saved FMU state (answers `fmi2Discard`).
    Discard(String),
    /// The model is in an unusable state (answers `fmi2Error`).
    Error(String),
    /// The step completed and the model asks the master to end the simulation at its end
    /// (FMI 2.0 §4.2.3: answers `fmi2Discard`, then `fmi2GetBooleanStatus(fmi2Terminated)`
    /// answers true and `fmi2GetRealStatus(fmi2LastSuccessfulTime)` the step's end).
    Terminate(String),
}

/// A Co-Simulation model. `Clone` and serde give the FMU state functions for free:
/// the whole model value *is* the FMU state.
pub trait Model: Clone + Default + Send + Serialize + DeserializeOwned + 'static {
    /// `modelIdentifier`: also the name of the shared library in `binaries/linux64/`.
    const MODEL_IDENTIFIER: &'static str;
    const DESCRIPTION: &'static str;
    /// One second in steps of 0.1 s unless the model proposes its own, enough for a test model.
    const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment::from_zero(1.0, 0.1);

    /// The variable table; value references are the positions in it.
    fn variables() -> &'static [Variable<Self>];

    /// Checks the rules between parameters (each row's own range is checked by the
    /// layer); the message names the culprits and says what is allowed.
    fn validate(&self) -> Result<(), String> {
        Ok(())
    }

    /// Sets the initial state from the parameters and computes every output, so that
    /// outputs are valid in Initialization Mode.
    fn initialize(&mut self, start_time: f64);

    /// Advances the model from `time` to `time + step` and updates the outputs.
    fn do_step(&mut self, time: f64, step: f64, logger: &Logger) -> Result<(), StepError>;
}
