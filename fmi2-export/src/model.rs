//! What a model provides to the export layer: its identity, its variable table and its
//! equations. Nothing about the FMI calling conventions leaks in here.

use crate::logger::Logger;
use crate::variables::Variable;
use serde::{Deserialize, Serialize, de::DeserializeOwned};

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
    /// The input clock whose ticks run the model's samples: only [`Clocked`] models have
    /// one (the FMI 3.0 layer then offers Event Mode and declares the clock).
    const CLOCK: Option<SampleClock<Self>> = None;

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

/// A periodic input clock (FMI 3.0 `<Clock intervalVariability="fixed">`) whose every tick
/// runs one sample of the model; the importer learns its interval and first tick from the
/// model in Initialization Mode, since they follow a parameter.
pub struct SampleClock<M> {
    pub name: &'static str,
    pub description: &'static str,
    /// The time between ticks, and from the start time to the first tick.
    pub period: fn(&M) -> f64,
    /// Runs the sample of a tick, on the inputs set so far.
    pub tick: fn(&mut M, &Logger) -> Result<(), StepError>,
}

/// A discrete-time model whose samples an importer may run at the ticks of an input clock
/// instead of the model running them inside its steps: [`Clocked`] is that variant.
pub trait Sampled: Model {
    const CLOCK_NAME: &'static str;
    const CLOCK_DESCRIPTION: &'static str;
    /// The model's own variable table, for the clocked variant (the same rows: the
    /// table is written once, for both types).
    fn clocked_variables() -> &'static [Variable<Clocked<Self>>];
    /// The time between samples; the first falls one period after the start time.
    fn sample_period(&self) -> f64;
    /// Runs one sample, as the model's own step would at its next grid point.
    fn sample(&mut self, logger: &Logger) -> Result<(), StepError>;
}

/// The clocked variant of a [`Sampled`] model: the same variables and equations, but its
/// samples run only at the ticks of [`Model::CLOCK`] (in FMI 3.0 Event Mode); a step only
/// advances time. Its FMU state is the model's own JSON.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Clocked<M>(pub M);

impl<M> std::ops::Deref for Clocked<M> {
    type Target = M;
    fn deref(&self) -> &M {
        &self.0
    }
}

impl<M> std::ops::DerefMut for Clocked<M> {
    fn deref_mut(&mut self) -> &mut M {
        &mut self.0
    }
}

impl<M: Sampled> Model for Clocked<M> {
    const MODEL_IDENTIFIER: &'static str = M::MODEL_IDENTIFIER;
    const DESCRIPTION: &'static str = M::DESCRIPTION;
    const DEFAULT_EXPERIMENT: DefaultExperiment = M::DEFAULT_EXPERIMENT;
    const CLOCK: Option<SampleClock<Self>> = Some(SampleClock {
        name: M::CLOCK_NAME,
        description: M::CLOCK_DESCRIPTION,
        period: |clocked| clocked.0.sample_period(),
        tick: |clocked, logger| clocked.0.sample(logger),
    });

    fn variables() -> &'static [Variable<Self>] {
        M::clocked_variables()
    }

    fn validate(&self) -> Result<(), String> {
        self.0.validate()
    }

    fn initialize(&mut self, start_time: f64) {
        self.0.initialize(start_time);
    }

    /// Samples run at the clock's ticks, not in steps.
    fn do_step(&mut self, _time: f64, _step: f64, _logger: &Logger) -> Result<(), StepError> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Samples count ticks; `started` and the rule on `period` show what reaches the model.
    #[derive(Clone, Default, Serialize, Deserialize)]
    struct Ticker {
        period: f64,
        started: f64,
        ticks: i32,
    }

    static PLAIN: &[Variable<Ticker>] = &[Variable::integer_output("ticks", |m: &mut Ticker| &mut m.ticks)];
    static CLOCKED: &[Variable<Clocked<Ticker>>] = &[Variable::integer_output("ticks", |m: &mut Clocked<Ticker>| {
        &mut m.0.ticks
    })];

    impl Model for Ticker {
        const MODEL_IDENTIFIER: &'static str = "Ticker";
        const DESCRIPTION: &'static str = "Counts ticks";
        fn variables() -> &'static [Variable<Self>] {
            PLAIN
        }
        fn validate(&self) -> Result<(), String> {
            match self.period > 0.0 {
                true => Ok(()),
                false => Err(format!("period = {} is not positive", self.period)),
            }
        }
        fn initialize(&mut self, start_time: f64) {
            self.started = start_time;
        }
        fn do_step(&mut self, _time: f64, _step: f64, logger: &Logger) -> Result<(), StepError> {
            self.sample(logger)
        }
    }

    impl Sampled for Ticker {
        const CLOCK_NAME: &'static str = "tick";
        const CLOCK_DESCRIPTION: &'static str = "Runs a sample";
        fn clocked_variables() -> &'static [Variable<Clocked<Self>>] {
            CLOCKED
        }
        fn sample_period(&self) -> f64 {
            self.period
        }
        fn sample(&mut self, _logger: &Logger) -> Result<(), StepError> {
            self.ticks += 1;
            Ok(())
        }
    }

    /// The clocked variant is the model behind its clock: the same table, rules and start;
    /// its samples run at ticks only, never in a step.
    #[test]
    fn a_clocked_model_is_its_model_sampled_at_the_ticks_only() {
        let logger = Logger::discarding("ticker");
        assert!(Ticker::CLOCK.is_none());
        let names = |table: &[Variable<Clocked<Ticker>>]| table.iter().map(|v| v.name).collect::<Vec<_>>();
        assert_eq!(names(Clocked::<Ticker>::variables()), ["ticks"]);
        // The trait's own methods, not the model's reached through `Deref`.
        type Variant = Clocked<Ticker>;
        let mut clocked = Clocked(Ticker::default());
        assert_eq!(
            <Variant as Model>::validate(&clocked).unwrap_err(),
            "period = 0 is not positive"
        );
        clocked.period = 0.25;
        assert_eq!(<Variant as Model>::validate(&clocked), Ok(()));
        <Variant as Model>::initialize(&mut clocked, 3.0);
        assert_eq!(clocked.started, 3.0);
        <Variant as Model>::do_step(&mut clocked, 3.0, 1.0, &logger).unwrap();
        assert_eq!(clocked.ticks, 0, "a step runs no sample");
        let clock = Clocked::<Ticker>::CLOCK.unwrap();
        assert_eq!((clock.name, clock.description), ("tick", "Runs a sample"));
        assert_eq!((clock.period)(&clocked), 0.25);
        (clock.tick)(&mut clocked, &logger).unwrap();
        assert_eq!(clocked.ticks, 1);
    }
}
