//! One FMU instance: the model plus the FMI 2.0 state machine around it.

use crate::logger::Logger;
use crate::model::{Model, StepError};
use crate::types::*;
use crate::variables::{KIND_SLOTS, Phase, ValueKind, ValueProblem, VarType, Variable, format_real};
use serde::{Deserialize, Serialize};

/// The Co-Simulation states of FMI 2.0 (§4.2.4). `StepInProgress` never occurs: every
/// step here runs to its end inside `fmi2DoStep`. `EventMode` is FMI 3.0's, entered only
/// by the FMI 3.0 layer's clocked FMUs ([`crate::model::Clocked`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
    EventMode,
}

/// What the messages of the shared state machine say differently in each FMI version.
pub struct Dialect {
    /// The name of each [`State`], in the order of its variants: FMI 3.0 calls
    /// `StepComplete` Step Mode and `StepFailed` Step Discarded.
    pub state_names: [&'static str; 8],
    /// The call that gave the stop time a step may not pass.
    pub stop_time_call: &'static str,
    /// What the model-description hash is called (FMI 2.0 GUID, FMI 3.0 instantiation token).
    pub token_name: &'static str,
    /// A variable type's name in the documentation (FMI 3.0 says Float64 for Real).
    pub type_name: fn(VarType) -> &'static str,
}

/// FMI 2.0's words: the states' own names.
pub const FMI2: Dialect = Dialect {
    state_names: [
        "Instantiated",
        "InitializationMode",
        "StepComplete",
        "StepFailed",
        "Terminated",
        "Error",
        "Fatal",
        // Never entered through the FMI 2.0 layer.
        "EventMode",
    ],
    stop_time_call: "fmi2SetupExperiment",
    token_name: "GUID",
    type_name: VarType::name,
};

/// How a call failed, which decides the status returned and the state afterwards.
#[derive(Debug)]
pub enum Failure {
    /// The call was refused (bad argument, illegal sequence); nothing changed.
    Refused(String),
    /// The model cannot go on (answers `fmi2Error`, state `Error`).
    ModelError(String),
    /// The step was not completed (answers `fmi2Discard`, state `StepFailed`).
    Discard(String),
}

pub type CallResult = Result<fmi2Status, Failure>;

/// Everything an FMU state snapshot holds: the model and the instance's own bookkeeping.
#[derive(Clone, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Saved<M: Model> {
    pub model: M,
    pub state: State,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub dirty: bool,
    /// The model asked to end the simulation ([`StepError::Terminate`]).
    #[serde(default)]
    pub terminated: bool,
    /// FMI 3.0 clocked models: the importer activated the clock in this Event Mode, and
    /// its tick has not run yet.
    #[serde(default)]
    pub clock_active: bool,
}

pub struct Instance<M: Model> {
    pub logger: Logger,
    pub saved: Saved<M>,
    /// The FMI version's words in messages.
    pub dialect: &'static Dialect,
    /// The value references of the last get and set of each type that passed their checks.
    checked: CheckedSets<M>,
}

/// Whether a call gets or sets values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Direction {
    Get,
    Set,
}

/// The value references of one call that passed the checks that depend on them alone
/// (that each exists and has the call's type; for a set, that it may be set in `phase`),
/// and their rows. A master sends the same sets every step: a call with the same value
/// references (and, for a set, in the same phase) needs only the checks of its values.
struct CheckedSet<M: 'static> {
    vrs: Vec<fmi2ValueReference>,
    rows: Vec<&'static Variable<M>>,
    phase: Phase,
}

impl<M> Default for CheckedSet<M> {
    fn default() -> Self {
        CheckedSet {
            vrs: Vec::new(),
            rows: Vec::new(),
            phase: Phase::BeforeInitialization,
        }
    }
}

/// One [`CheckedSet`] per direction and value kind (FMI 2.0: Real, Integer, Boolean).
struct CheckedSets<M: 'static> {
    sets: [[CheckedSet<M>; KIND_SLOTS]; 2],
}

impl<M> Default for CheckedSets<M> {
    fn default() -> Self {
        CheckedSets {
            sets: Default::default(),
        }
    }
}

impl<M> CheckedSets<M> {
    fn of<K: ValueKind>(&mut self, direction: Direction) -> &mut CheckedSet<M> {
        &mut self.sets[direction as usize][K::SLOT]
    }
}

impl<M> CheckedSet<M> {
    /// The rows of `vrs` if they were checked for `phase` (gets hold in every phase).
    fn rows(&self, vrs: &[fmi2ValueReference], phase: Phase, direction: Direction) -> Option<&[&'static Variable<M>]> {
        (self.vrs == vrs && (direction == Direction::Get || self.phase == phase)).then_some(&self.rows[..])
    }

    /// Remembers `vrs` and their rows as checked in `phase` (no allocation once the
    /// vectors have grown to the call's size).
    fn remember(&mut self, vrs: &[fmi2ValueReference], rows: impl Iterator<Item = &'static Variable<M>>, phase: Phase) {
        self.vrs.clear();
        self.vrs.extend_from_slice(vrs);
        self.rows.clear();
        self.rows.extend(rows);
        self.phase = phase;
    }
}

/// Relative tolerance on communication points: masters accumulate time in floating point.
const TIME_TOLERANCE: f64 = 1e-9;

fn times_match(one: f64, other: f64) -> bool {
    (one - other).abs() <= TIME_TOLERANCE * (1.0 + one.abs().max(other.abs()))
}

impl<M: Model> Saved<M> {
    pub fn fresh() -> Self {
        let mut model = M::default();
        for variable in M::variables() {
            variable.apply_start(&mut model);
        }
        Saved {
            model,
            state: State::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            dirty: true,
            terminated: false,
            clock_active: false,
        }
    }

    /// Checks every start-valued variable against its row once more, before
    /// initialization and on a restored FMU state (which was never checked value by value).
    fn check_rows(&mut self) -> Result<(), String> {
        for variable in M::variables().iter().filter(|variable| variable.has_start()) {
            let Some(value) = variable.numeric_value(&mut self.model) else {
                continue;
            };
            let name = variable.name;
            let message = match variable.value_problem(value) {
                None => continue,
                Some(ValueProblem::NotPositive) => format!("parameter {name} must be greater than 0, got {value}"),
                Some(ValueProblem::NotFinite | ValueProblem::OutOfRange) => {
                    format!("variable {name} = {}: {}", format_real(value), variable.range_text())
                }
            };
            return Err(message);
        }
        Ok(())
    }

    /// Checks a state restored by `fmi2SetFMUstate` or `fmi2DeSerializeFMUstate` as
    /// parameters are checked before initialization: it may have been tampered with, and
    /// the model would run on whatever it holds.
    pub fn check_restored(&mut self) -> Result<(), Failure> {
        let refused = |why: String| Failure::Refused(format!("the FMU state is refused: {why}"));
        if self.state == State::Fatal {
            return Err(refused("it was saved in state Fatal".into()));
        }
        self.check_rows().map_err(refused)?;
        // Rules between parameters hold once initialization has checked them, until a
        // set in Initialization Mode is checked again.
        let unchecked = match self.state {
            State::Instantiated => true,
            State::InitializationMode => self.dirty,
            _ => false,
        };
        if !unchecked {
            self.model.validate().map_err(refused)?;
        }
        Ok(())
    }
}

/// How a step that passed its checks ended.
#[derive(Debug, PartialEq, Eq)]
pub enum Stepped {
    Completed,
    /// The model completed the step and asks to end the simulation ([`StepError::Terminate`]).
    Terminated(String),
}

impl<M: Model> Instance<M> {
    pub fn new(logger: Logger) -> Self {
        Self::with_dialect(logger, &FMI2)
    }

    /// An instance whose messages use `dialect`'s words.
    pub fn with_dialect(logger: Logger, dialect: &'static Dialect) -> Self {
        Instance {
            logger,
            saved: Saved::fresh(),
            dialect,
            checked: CheckedSets::default(),
        }
    }

    pub fn state(&self) -> State {
        self.saved.state
    }

    /// The current state as the instance's FMI version names it.
    pub fn state_name(&self) -> &'static str {
        self.dialect.state_names[self.saved.state as usize]
    }

    pub fn time(&self) -> f64 {
        self.saved.time
    }

    /// Whether the model asked to end the simulation (`fmi2Terminated`).
    pub fn terminated(&self) -> bool {
        self.saved.terminated
    }

    fn phase(&self) -> Phase {
        match self.saved.state {
            State::Instantiated => Phase::BeforeInitialization,
            State::InitializationMode => Phase::Initialization,
            _ => Phase::Stepping,
        }
    }

    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> CallResult {
        if !start_time.is_finite() {
            return Err(Failure::Refused(format!("startTime must be finite, got {start_time}")));
        }
        if let Some(stop) = stop_time
            && !(stop.is_finite() && stop >= start_time)
        {
            return Err(Failure::Refused(format!(
                "stopTime {stop} must be finite and not before startTime {start_time}"
            )));
        }
        self.saved.start_time = start_time;
        self.saved.time = start_time;
        self.saved.stop_time = stop_time;
        Ok(FMI2_OK)
    }

    /// Validates the parameters and (re)computes the initial state and outputs.
    fn initialize_model(&mut self) -> Result<(), Failure> {
        self.saved.check_rows().map_err(Failure::Refused)?;
        self.saved.model.validate().map_err(Failure::Refused)?;
        let start_time = self.saved.start_time;
        self.saved.model.initialize(start_time);
        self.saved.dirty = false;
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.initialize_model()?;
        self.saved.state = State::InitializationMode;
        Ok(FMI2_OK)
    }

    pub fn exit_initialization_mode(&mut self) -> CallResult {
        if self.saved.dirty {
            self.initialize_model()?;
        }
        self.saved.state = State::StepComplete;
        Ok(FMI2_OK)
    }

    pub fn do_step(&mut self, current: f64, step: f64) -> CallResult {
        match self.step(current, step)? {
            Stepped::Completed => Ok(FMI2_OK),
            // FMI 2.0 §4.2.3: fmi2Discard, then fmi2Terminated answers true.
            Stepped::Terminated(message) => Err(Failure::Discard(message)),
        }
    }

    /// Checks a step's arguments and takes it: the part of `DoStep` both FMI versions share.
    pub fn step(&mut self, current: f64, step: f64) -> Result<Stepped, Failure> {
        if !(step.is_finite() && step > 0.0) {
            return Err(Failure::Refused(format!(
                "communicationStepSize must be positive and finite, got {step}"
            )));
        }
        if !times_match(current, self.saved.time) {
            return Err(Failure::Refused(format!(
                "currentCommunicationPoint {} does not match the FMU's time {}",
                format_real(current),
                format_real(self.saved.time)
            )));
        }
        if let Some(stop) = self.saved.stop_time
            && current + step > stop
            && !times_match(current + step, stop)
        {
            return Err(Failure::Refused(format!(
                "a step to {} goes past the stopTime {} given to {}",
                format_real(current + step),
                format_real(stop),
                self.dialect.stop_time_call
            )));
        }
        match self.saved.model.do_step(current, step, &self.logger) {
            Ok(()) => {
                self.saved.time = current + step;
                Ok(Stepped::Completed)
            }
            Err(StepError::Discard(message)) => Err(Failure::Discard(message)),
            Err(StepError::Error(message)) => Err(Failure::ModelError(message)),
            Err(StepError::Terminate(message)) => {
                self.saved.time = current + step;
                self.saved.terminated = true;
                Ok(Stepped::Terminated(message))
            }
        }
    }

    pub fn terminate(&mut self) -> CallResult {
        self.saved.state = State::Terminated;
        Ok(FMI2_OK)
    }

    pub fn reset(&mut self) -> CallResult {
        self.saved = Saved::fresh();
        Ok(FMI2_OK)
    }

    fn variable<K: ValueKind>(&self, vr: fmi2ValueReference) -> Result<&'static Variable<M>, Failure> {
        let variable = M::variables()
            .get(vr as usize)
            .ok_or_else(|| Failure::Refused(format!("value reference {vr} does not exist")))?;
        if !K::carries(variable.var_type()) {
            return Err(Failure::Refused(format!(
                "value reference {vr} is the {} variable \"{}\", not a {} variable",
                K::type_name(variable.var_type()),
                variable.name,
                K::NAME
            )));
        }
        Ok(variable)
    }

    /// Outputs read in Initialization Mode reflect every value set so far.
    fn refresh_before_get(&mut self) -> Result<(), Failure> {
        if self.saved.state == State::InitializationMode && self.saved.dirty {
            self.initialize_model()?;
        }
        Ok(())
    }

    /// Reads all values or, if a value reference is refused, none. The checks of the
    /// value references are made once for a set the master repeats ([`CheckedSet`]).
    pub fn get_values<K: ValueKind>(&mut self, vrs: &[fmi2ValueReference], values: &mut [K::Value]) -> CallResult {
        self.refresh_before_get()?;
        let phase = self.phase();
        if self
            .checked
            .of::<K>(Direction::Get)
            .rows(vrs, phase, Direction::Get)
            .is_none()
        {
            for vr in vrs {
                self.variable::<K>(*vr)?;
            }
            let rows = vrs.iter().map(|vr| &M::variables()[*vr as usize]);
            self.checked.of::<K>(Direction::Get).remember(vrs, rows, phase);
        }
        let rows = &self.checked.sets[Direction::Get as usize][K::SLOT].rows;
        for (row, value) in rows.iter().zip(values) {
            if let Some(current) = K::get(&row.field, &mut self.saved.model) {
                *value = current;
            }
        }
        Ok(FMI2_OK)
    }

    /// Checks that `variable` may take `value` now; refuses before anything is written.
    fn check_set(&self, variable: &Variable<M>, value: f64) -> Result<(), Failure> {
        if !variable.settable_in(self.phase()) {
            return Err(Failure::Refused(format!(
                "variable \"{}\" ({:?}, {:?}) cannot be set in state {}",
                variable.name,
                variable.causality,
                variable.variability,
                self.state_name()
            )));
        }
        Self::check_value(variable, value)
    }

    /// Checks that `value` fits the row of `variable` (finite, in range).
    #[inline]
    fn check_value(variable: &Variable<M>, value: f64) -> Result<(), Failure> {
        match variable.value_problem(value) {
            None => Ok(()),
            Some(problem) => Err(Self::refused_value(variable, value, problem)),
        }
    }

    #[cold]
    fn refused_value(variable: &Variable<M>, value: f64, problem: ValueProblem) -> Failure {
        let name = variable.name;
        let message = match problem {
            ValueProblem::NotFinite => {
                format!("variable \"{name}\" cannot be set to {value}: not a finite number")
            }
            ValueProblem::OutOfRange => format!(
                "variable \"{name}\" cannot be set to {}: {}",
                format_real(value),
                variable.range_text()
            ),
            ValueProblem::NotPositive => format!(
                "variable \"{name}\" cannot be set to {}: it must be greater than 0",
                format_real(value)
            ),
        };
        Failure::Refused(message)
    }

    /// Sets all values or, if one is refused, none. For a set of value references the
    /// master repeats, only the values are checked again ([`CheckedSet`]): the first
    /// refusal, and its message, are those of the full check.
    pub fn set_values<K: ValueKind>(&mut self, vrs: &[fmi2ValueReference], values: &[K::Value]) -> CallResult {
        let phase = self.phase();
        match self.checked.of::<K>(Direction::Set).rows(vrs, phase, Direction::Set) {
            Some(rows) => {
                for (row, value) in rows.iter().zip(values) {
                    Self::check_value(row, K::number(*value))?;
                }
            }
            None => {
                for (vr, value) in vrs.iter().zip(values) {
                    self.check_set(self.variable::<K>(*vr)?, K::number(*value))?;
                }
                let rows = vrs.iter().map(|vr| &M::variables()[*vr as usize]);
                self.checked.of::<K>(Direction::Set).remember(vrs, rows, phase);
            }
        }
        let rows = &self.checked.sets[Direction::Set as usize][K::SLOT].rows;
        for (row, value) in rows.iter().zip(values) {
            K::set(&row.field, &mut self.saved.model, *value);
        }
        self.saved.dirty = true;
        Ok(FMI2_OK)
    }
}
