//! `cosim.System`: a system stepped from Python. The library's [`System::start`],
//! [`System::advance`] and [`System::finish`] are the same calls `cosim run` makes, so the
//! rows of a system stepped to its stop time are those of `cosim.run()`.

use crate::errors::{IntoPy, with_partial};
use crate::run::Run;
use crate::{PySettings, SystemSource, configured};
use cosim::system::StateId;
use cosim::system_description::SystemDescription;
use cosim::{FmuSet, Options, Recording, System};
use pyo3::prelude::*;
use std::sync::Mutex;

/// Steps per call with the GIL released; signals are checked between them.
const CHUNK: u64 = 8192;

/// Where a stepped system is.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Phase {
    Instantiated,
    Running,
    Terminated,
}

struct Stepped {
    system: System,
    recording: Recording,
    phase: Phase,
    /// Per saved state: its id and the rows recorded when it was saved.
    states: Vec<(StateId, usize)>,
}

// SAFETY: FMI 2.0 lets an instance be called from any thread as long as no two calls run
// at once. `Stepped` is only reached through the `Mutex` of its `NativeSystem`, so one
// thread at a time calls into it (with or without the GIL).
unsafe impl Send for Stepped {}

#[pyclass(module = "cosim._native")]
pub struct NativeSystem {
    stepped: Mutex<Stepped>,
    description: SystemDescription,
    fmus: FmuSet,
}

impl NativeSystem {
    fn lock(&self) -> std::sync::MutexGuard<'_, Stepped> {
        self.stepped.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The rows so far, as a run.
    fn snapshot(&self, recording: &Recording) -> Run {
        Run {
            recording: recording.clone(),
            description: self.description.clone(),
            fmus: self.fmus.clone(),
        }
    }

    /// Ends the run after a failure (instances terminated, rows kept) and raises it.
    fn fail(&self, py: Python<'_>, stepped: &mut Stepped, error: cosim::Error) -> PyErr {
        let error = stepped.finish(Err(error)).unwrap_err();
        match Py::new(py, self.snapshot(&stepped.recording)) {
            Ok(partial) => with_partial(py, &error, partial.into_any()),
            Err(failed) => failed,
        }
    }

    fn refuse_terminated(stepped: &Stepped, call: &str) -> PyResult<()> {
        if stepped.phase == Phase::Terminated {
            return Err(crate::errors::Error::new_err(format!(
                "{call}: the system is terminated (make a new one)"
            )));
        }
        Ok(())
    }

    /// Initializes and records the first row, once.
    fn started(&self, py: Python<'_>, stepped: &mut Stepped) -> PyResult<()> {
        if stepped.phase != Phase::Instantiated {
            return Ok(());
        }
        let inner: &mut Stepped = stepped;
        match py.detach(move || inner.start()) {
            Ok(_) => {
                stepped.phase = Phase::Running;
                Ok(())
            }
            Err(error) => Err(self.fail(py, stepped, error)),
        }
    }
}

#[pymethods]
impl NativeSystem {
    #[new]
    fn new(py: Python<'_>, system: SystemSource, settings: PySettings) -> PyResult<NativeSystem> {
        let options = Options::default();
        let built = py.detach(|| {
            let description = configured(&system, settings)?;
            let fmus = FmuSet::load(&description)?;
            let system = System::new(&description, &fmus, options)?;
            Ok((Stepped::new(system), description, fmus))
        });
        let (stepped, description, fmus) = built.py_err()?;
        Ok(NativeSystem {
            stepped: Mutex::new(stepped),
            description,
            fmus,
        })
    }

    fn initialize(&self, py: Python<'_>) -> PyResult<()> {
        let mut stepped = self.lock();
        Self::refuse_terminated(&stepped, "initialize")?;
        self.started(py, &mut stepped)
    }

    /// Up to `n` base steps (never past the stop time); whether steps are left.
    fn step(&self, py: Python<'_>, n: u64) -> PyResult<bool> {
        let mut stepped = self.lock();
        Self::refuse_terminated(&stepped, "step")?;
        self.started(py, &mut stepped)?;
        let mut left = n;
        while left > 0 {
            let chunk = left.min(CHUNK);
            let inner: &mut Stepped = &mut stepped;
            let advanced = if chunk > 1 {
                py.detach(move || inner.advance(chunk))
            } else {
                inner.advance(1)
            };
            if let Err(error) = advanced {
                return Err(self.fail(py, &mut stepped, error));
            }
            left -= chunk;
            if left > 0
                && let Err(signal) = py.check_signals()
            {
                return Err(signal);
            }
            if stepped.system.at_stop_time() {
                break;
            }
        }
        Ok(!stepped.system.at_stop_time())
    }

    #[getter]
    fn time(&self) -> f64 {
        self.lock().system.time()
    }

    #[getter]
    fn stop_time(&self) -> f64 {
        let system = &self.lock().system;
        system.time_at(system.steps())
    }

    /// Reads a variable; initializes first (before, the FMUs have no values to give).
    fn get(&self, py: Python<'_>, name: &str) -> PyResult<f64> {
        let mut stepped = self.lock();
        if stepped.phase == Phase::Instantiated {
            self.started(py, &mut stepped)?;
        }
        stepped.system.get(name).py_err()
    }

    fn set(&self, name: &str, value: f64) -> PyResult<()> {
        let mut stepped = self.lock();
        Self::refuse_terminated(&stepped, "set")?;
        stepped.system.set(name, value).py_err()
    }

    /// Saves the state; the number names it for `restore_state`.
    fn save_state(&self, py: Python<'_>) -> PyResult<usize> {
        let mut stepped = self.lock();
        Self::refuse_terminated(&stepped, "save_state")?;
        self.started(py, &mut stepped)?;
        let id = stepped.system.save_state().py_err()?;
        let rows = stepped.recording.time.len();
        stepped.states.push((id, rows));
        Ok(stepped.states.len() - 1)
    }

    /// Back to a saved state: the recorded rows after it are dropped.
    fn restore_state(&self, state: usize) -> PyResult<()> {
        let mut stepped = self.lock();
        Self::refuse_terminated(&stepped, "restore_state")?;
        let (id, rows) = *stepped
            .states
            .get(state)
            .ok_or_else(|| crate::errors::Error::new_err("restore_state: that state belongs to another system"))?;
        stepped.system.restore_state(id).py_err()?;
        stepped.recording.truncate(rows);
        Ok(())
    }

    /// Terminates the instances (once; later calls do nothing).
    fn terminate(&self, py: Python<'_>) -> PyResult<()> {
        let mut stepped = self.lock();
        if stepped.phase == Phase::Terminated {
            return Ok(());
        }
        let inner: &mut Stepped = &mut stepped;
        py.detach(move || inner.finish(Ok(()))).py_err()
    }

    /// The rows recorded so far.
    fn result(&self) -> Run {
        self.snapshot(&self.lock().recording)
    }
}

impl Stepped {
    fn start(&mut self) -> cosim::Result<bool> {
        self.system.start(&mut [&mut self.recording])
    }

    fn advance(&mut self, steps: u64) -> cosim::Result<bool> {
        self.system.advance(steps, &mut [&mut self.recording])
    }

    /// Terminates the instances and finishes the recording; the system is done.
    fn finish(&mut self, result: cosim::Result<()>) -> cosim::Result<()> {
        self.phase = Phase::Terminated;
        self.system.finish(&mut [&mut self.recording], result)
    }

    fn new(system: System) -> Stepped {
        let recording = Recording::with_capacity(system.rows() as usize);
        Stepped {
            system,
            recording,
            phase: Phase::Instantiated,
            states: Vec::new(),
        }
    }
}
