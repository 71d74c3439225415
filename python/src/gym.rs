//! `cosim.gym`'s native part: the plant FMU stepped through the master, one env step per
//! call, the agent's command in and the observed outputs, reward and flags out.
//! [`NativeEnv`] is one robot; [`NativeVector`] steps many robots in one call, spread over
//! worker threads ([`Gang`]). Each episode is a new [`System`] of the plant (its parameters
//! and noise seed are fixed at instantiation); the stepping allocates nothing.

use crate::errors::{IntoPy, to_py};
use crate::run::Run;
use crate::{PySettings, SystemSource, configured};
use cosim::error::system;
use cosim::recorder::Row;
use cosim::settings::Settings;
use cosim::system::{Column, Setter};
use cosim::system_description::SystemDescription;
use cosim::{FmuSet, Observer, Options, Recording, System};
use pyo3::prelude::*;
use pyo3::types::PyByteArray;
use std::sync::atomic::Ordering::SeqCst;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

/// The variable the agent's command sets.
const COMMAND: &str = "plant.motor_command";
/// The reward's scales (docs/gym.md): the tilt and the distance from the reference at
/// which their penalties are whole, and the command's full scale.
const TILT_SCALE: f64 = 0.2;
const POSITION_SCALE: f64 = 0.5;
const COMMAND_SCALE: f64 = 127.0;

/// The reward of a step: 1 upright at the reference with no command, less three capped
/// penalties (tilt 0.5, distance from the reference 0.3, command 0.2), so that it stays in
/// [0, 1] and staying up always pays more than falling.
fn reward(theta: f64, offset: f64, command: f64) -> f64 {
    let penalty = |x: f64, scale: f64| (x / scale).powi(2).min(1.0);
    1.0 - 0.5 * penalty(theta, TILT_SCALE)
        - 0.3 * penalty(offset, POSITION_SCALE)
        - 0.2 * penalty(command, COMMAND_SCALE)
}

/// Where a robot's row holds what the env reads besides the observation.
#[derive(Clone, Copy)]
struct Reading {
    /// The observation is the row's first `observed` values.
    observed: usize,
    theta: usize,
    p: usize,
    fallen: usize,
    reference: f64,
}

/// What every robot of an env is built from: the plant's system (recording the observed
/// columns first), its FMUs, and where its row holds what the env reads.
struct Plant {
    description: SystemDescription,
    fmus: FmuSet,
    reading: Reading,
}

impl Plant {
    fn new(source: &SystemSource, settings: PySettings, observed: usize, reference: f64) -> cosim::Result<Plant> {
        let description = configured(source, settings)?;
        let fmus = FmuSet::load(&description)?;
        let position = |name: &str| {
            description
                .record
                .iter()
                .position(|r| r == name)
                .ok_or_else(|| system(format!("the env's system must record {name}")))
        };
        if observed > description.record.len() {
            return Err(system("the env observes more columns than its system records"));
        }
        let reading = Reading {
            observed,
            theta: position("plant.theta")?,
            p: position("plant.p")?,
            fallen: position("plant.fallen")?,
            reference,
        };
        Ok(Plant {
            description,
            fmus,
            reading,
        })
    }

    /// The declared minimum and maximum of an `instance.variable` of the plant's system.
    fn limits(&self, name: &str) -> cosim::Result<(Option<f64>, Option<f64>)> {
        let unknown = || system(format!("no variable {name} in the env's system"));
        let (instance, variable) = name.split_once('.').ok_or_else(unknown)?;
        let loaded = self.fmus.for_instances(&self.description.fmus)?;
        let position = self.description.fmus.iter().position(|f| f.name == instance);
        let variable = position
            .and_then(|p| loaded[p].variable(variable))
            .ok_or_else(unknown)?;
        let number = |text: &Option<String>| text.as_deref().and_then(|t| t.parse().ok());
        Ok((number(&variable.min), number(&variable.max)))
    }
}

/// The last recorded row: the robot's outputs now.
struct Latest(Vec<f64>);

impl Observer for Latest {
    fn record(&mut self, _time: f64, columns: &[Column], row: Row<'_>) -> cosim::Result<()> {
        for (value, column) in self.0.iter_mut().zip(columns) {
            *value = row.value(column);
        }
        Ok(())
    }
}

/// What one env step gave.
#[derive(Clone, Copy, Default)]
struct Outcome {
    reward: f64,
    terminated: bool,
    truncated: bool,
}

/// One episode of one robot.
struct Robot {
    system: System,
    latest: Latest,
    command: Setter,
    /// The episode's rows and system, when they are kept (for the view).
    episode: Option<(Recording, SystemDescription)>,
    /// Between the reset and the end of the episode (or a failure).
    running: bool,
}

// SAFETY: FMI 2.0 lets an instance be called from any thread as long as no two calls run
// at once. A `Robot` is only reached through a `Mutex` (of its `NativeEnv` or its
// `Gang` chunk), so one thread at a time calls into it.
unsafe impl Send for Robot {}

impl Robot {
    /// A new episode: the plant instantiated with `params` over the env's, initialized,
    /// its first row read.
    fn new(plant: &Plant, params: &[String], keep: bool) -> cosim::Result<Robot> {
        let mut description = plant.description.clone();
        let settings = Settings {
            params: params.to_vec(),
            ..Settings::default()
        };
        settings.apply(&mut description)?;
        let system = System::new(&description, &plant.fmus, Options::default())?;
        let command = system.setter(COMMAND)?;
        let episode = keep.then(|| (Recording::with_capacity(system.rows() as usize), description));
        let mut robot = Robot {
            latest: Latest(vec![0.0; system.columns().len()]),
            system,
            command,
            episode,
            running: true,
        };
        match robot.observed(|system, observers| system.start(observers)) {
            Ok(_) => Ok(robot),
            Err(error) => Err(robot.failed(error)),
        }
    }

    /// Calls the system with its observers: the latest row, and the episode's rows if kept.
    fn observed<T>(&mut self, call: impl FnOnce(&mut System, &mut [&mut dyn Observer]) -> T) -> T {
        match &mut self.episode {
            Some((recording, _)) => call(&mut self.system, &mut [&mut self.latest, recording]),
            None => call(&mut self.system, &mut [&mut self.latest]),
        }
    }

    /// Ends the episode after a failure (instances terminated, rows kept); the error.
    fn failed(&mut self, error: cosim::Error) -> cosim::Error {
        self.running = false;
        self.observed(|system, observers| system.finish::<()>(observers, Err(error)))
            .expect_err("finish gives back the failure")
    }

    /// One env step with `command`; the episode ends (instances terminated) when the plant
    /// has fallen or the time limit is reached.
    fn step(&mut self, reading: Reading, command: f64) -> cosim::Result<Outcome> {
        if !self.running {
            return Err(system("step: the episode is over (reset first)"));
        }
        self.system.set_with(&self.command, command)?;
        if let Err(error) = self.observed(|system, observers| system.advance(1, observers)) {
            return Err(self.failed(error));
        }
        let row = &self.latest.0;
        let terminated = row[reading.fallen] != 0.0;
        let truncated = !terminated && self.system.at_stop_time();
        let outcome = Outcome {
            reward: reward(row[reading.theta], row[reading.p] - reading.reference, command),
            terminated,
            truncated,
        };
        if terminated || truncated {
            self.running = false;
            self.observed(|system, observers| system.finish(observers, Ok(())))?;
        }
        Ok(outcome)
    }

    fn observation(&self, reading: Reading) -> &[f64] {
        &self.latest.0[..reading.observed]
    }

    /// The episode so far as a run (for the view), if its rows are kept.
    fn run(&self, fmus: &FmuSet) -> Option<Run> {
        self.episode.as_ref().map(|(recording, description)| Run {
            recording: recording.clone(),
            description: description.clone(),
            fmus: fmus.clone(),
        })
    }
}

impl Drop for Robot {
    fn drop(&mut self) {
        if self.running {
            self.running = false;
            if let Err(error) = self.observed(|system, observers| system.finish(observers, Ok(()))) {
                log::warn!("{error}");
            }
        }
    }
}

/// Values as the bytes of a bytearray (NumPy reads it as a writable float64 array).
fn float_array<'py>(py: Python<'py>, values: &[f64]) -> PyResult<Bound<'py, PyByteArray>> {
    PyByteArray::new_with(py, values.len() * 8, |bytes| {
        for (chunk, value) in bytes.chunks_exact_mut(8).zip(values) {
            chunk.copy_from_slice(&value.to_ne_bytes());
        }
        Ok(())
    })
}

fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex.lock().unwrap_or_else(PoisonError::into_inner)
}

/// One robot, stepped from Python (`cosim.gym.BalancingRobotEnv`).
#[pyclass(module = "cosim._native")]
pub struct NativeEnv {
    plant: Plant,
    robot: Mutex<Option<Robot>>,
}

impl NativeEnv {
    fn with_robot<T>(&self, call: impl FnOnce(&mut Robot) -> PyResult<T>) -> PyResult<T> {
        match lock(&self.robot).as_mut() {
            Some(robot) => call(robot),
            None => Err(crate::errors::Error::new_err("the env has no episode (reset first)")),
        }
    }
}

#[pymethods]
impl NativeEnv {
    /// `system` records the observed columns first; `observed` says how many they are.
    #[new]
    fn new(
        py: Python<'_>,
        system: SystemSource,
        settings: PySettings,
        observed: usize,
        reference: f64,
    ) -> PyResult<NativeEnv> {
        let plant = py
            .detach(|| Plant::new(&system, settings, observed, reference))
            .py_err()?;
        Ok(NativeEnv {
            plant,
            robot: Mutex::new(None),
        })
    }

    /// A new episode with `params` (the CLI's `instance.name=value` texts); its first
    /// observation. `keep` keeps its rows for [`NativeEnv::episode`].
    fn reset<'py>(&self, py: Python<'py>, params: Vec<String>, keep: bool) -> PyResult<Bound<'py, PyByteArray>> {
        let mut slot = lock(&self.robot);
        *slot = None;
        let robot = py.detach(|| Robot::new(&self.plant, &params, keep)).py_err()?;
        let observation = float_array(py, robot.observation(self.plant.reading));
        *slot = Some(robot);
        observation
    }

    /// One env step: the observation, the reward, terminated, truncated.
    fn step<'py>(&self, py: Python<'py>, command: f64) -> PyResult<(Bound<'py, PyByteArray>, f64, bool, bool)> {
        let reading = self.plant.reading;
        self.with_robot(|robot| {
            let outcome = robot.step(reading, command).py_err()?;
            let observation = float_array(py, robot.observation(reading))?;
            Ok((observation, outcome.reward, outcome.terminated, outcome.truncated))
        })
    }

    /// A variable of the episode's plant now (e.g. a parameter such as `plant.adc_bits`).
    fn get(&self, name: &str) -> PyResult<f64> {
        self.with_robot(|robot| robot.system.get(name).py_err())
    }

    /// The declared (min, max) of a variable of the plant.
    fn limits(&self, name: &str) -> PyResult<(Option<f64>, Option<f64>)> {
        self.plant.limits(name).py_err()
    }

    /// Every recorded column's value now (the observation first).
    fn row<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyByteArray>> {
        self.with_robot(|robot| float_array(py, &robot.latest.0))
    }

    /// The episode's rows, if they are kept.
    fn episode(&self) -> PyResult<Option<Run>> {
        Ok(lock(&self.robot).as_ref().and_then(|robot| robot.run(&self.plant.fmus)))
    }

    /// Ends the episode (instances terminated and freed).
    fn close(&self) {
        *lock(&self.robot) = None;
    }
}

/// A contiguous share of a vector env's robots, with its inputs and outputs of one step.
struct Chunk {
    /// Where its robots start among the env's.
    first: usize,
    robots: Vec<Option<Robot>>,
    commands: Vec<f64>,
    /// Robots reset just before this step: not stepped (reward 0, not done).
    skip: Vec<bool>,
    observations: Vec<f64>,
    outcomes: Vec<Outcome>,
    /// The first robot that failed in this step, with the error.
    failure: Option<(usize, cosim::Error)>,
}

impl Chunk {
    fn step_all(&mut self, reading: Reading) {
        self.failure = None;
        let width = reading.observed;
        for (index, slot) in self.robots.iter_mut().enumerate() {
            let outcome = match slot {
                Some(_) if self.skip[index] => Ok(Outcome::default()),
                Some(robot) => robot.step(reading, self.commands[index]),
                None => Err(system("step: the robot has no episode (reset first)")),
            };
            match outcome {
                Ok(outcome) => self.outcomes[index] = outcome,
                Err(error) => {
                    self.failure.get_or_insert((self.first + index, error));
                    continue;
                }
            }
            if let Some(robot) = slot {
                self.observations[index * width..(index + 1) * width].copy_from_slice(robot.observation(reading));
            }
        }
    }
}

/// A chunk and the handshake with its worker: steps asked and steps done, counted, and a
/// condition to sleep on when a wait is long (`sleepers` counts who sleeps on it, so that
/// a signal with nobody asleep costs no system call). Every access is `SeqCst`: a waiter
/// counts itself and then reads the counts, a signaller writes the counts and then reads
/// `sleepers`, and one of the two sees the other's write.
struct Shared {
    chunk: Mutex<Chunk>,
    asked: AtomicU64,
    done: AtomicU64,
    quit: AtomicBool,
    sleepers: AtomicUsize,
    park: Mutex<()>,
    wake: Condvar,
}

/// How long a wait spins before it sleeps. A chunk's step takes tens of µs, and so does
/// waking a sleeping thread: sleeping at every step made two threads slower than one
/// (docs/performance.md). Between an agent's steps longer than this, the worker sleeps.
const SPIN: Duration = Duration::from_micros(200);

impl Shared {
    /// Returns once `ready` holds: spinning first, then asleep until [`Shared::signal`].
    fn wait_until(&self, ready: impl Fn(&Shared) -> bool) {
        let started = Instant::now();
        while !ready(self) {
            if started.elapsed() > SPIN {
                let mut parked = lock(&self.park);
                self.sleepers.fetch_add(1, SeqCst);
                while !ready(self) {
                    parked = self.wake.wait(parked).unwrap_or_else(PoisonError::into_inner);
                }
                self.sleepers.fetch_sub(1, SeqCst);
                return;
            }
            std::hint::spin_loop();
        }
    }

    /// Wakes a sleeping waiter. Taking `park` first means a waiter that saw the old counts
    /// is asleep on `wake` by now, so it cannot miss this.
    fn signal(&self) {
        if self.sleepers.load(SeqCst) > 0 {
            drop(lock(&self.park));
            self.wake.notify_all();
        }
    }
}

/// The worker of a chunk: waits for a step, steps the chunk's robots, says it is done.
fn work(shared: &Shared, reading: Reading) {
    let mut seen = 0;
    loop {
        shared.wait_until(|s| s.asked.load(SeqCst) != seen || s.quit.load(SeqCst));
        if shared.quit.load(SeqCst) {
            return;
        }
        seen = shared.asked.load(SeqCst);
        let mut chunk = lock(&shared.chunk);
        let stepped = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| chunk.step_all(reading)));
        if stepped.is_err() {
            let first = chunk.first;
            chunk.failure = Some((first, system("a robot's step panicked")));
        }
        drop(chunk);
        shared.done.store(seen, SeqCst);
        shared.signal();
    }
}

/// The robots of a vector env on threads: chunk 0 on the calling thread, every other on a
/// worker thread of its own that waits between steps ([`Shared::wait_until`]).
struct Gang {
    chunks: Vec<Arc<Shared>>,
    workers: Vec<std::thread::JoinHandle<()>>,
}

impl Gang {
    fn new(robots: usize, threads: usize, reading: Reading) -> PyResult<Gang> {
        let threads = threads.clamp(1, robots.max(1));
        let mut chunks = Vec::with_capacity(threads);
        for thread in 0..threads {
            let (first, end) = (robots * thread / threads, robots * (thread + 1) / threads);
            let count = end - first;
            let chunk = Chunk {
                first,
                robots: (0..count).map(|_| None).collect(),
                commands: vec![0.0; count],
                skip: vec![false; count],
                observations: vec![0.0; count * reading.observed],
                outcomes: vec![Outcome::default(); count],
                failure: None,
            };
            chunks.push(Arc::new(Shared {
                chunk: Mutex::new(chunk),
                asked: AtomicU64::new(0),
                done: AtomicU64::new(0),
                quit: AtomicBool::new(false),
                sleepers: AtomicUsize::new(0),
                park: Mutex::new(()),
                wake: Condvar::new(),
            }));
        }
        let mut workers = Vec::with_capacity(threads - 1);
        for shared in &chunks[1..] {
            let shared = Arc::clone(shared);
            let worker = std::thread::Builder::new()
                .name("cosim-gym".into())
                .spawn(move || work(&shared, reading))
                .map_err(|e| crate::errors::Error::new_err(format!("cannot start a worker thread: {e}")))?;
            workers.push(worker);
        }
        Ok(Gang { chunks, workers })
    }

    /// The chunk of robot `index`, and the robot's place in it.
    fn chunk_of(&self, index: usize) -> Option<(&Shared, usize)> {
        self.chunks.iter().find_map(|shared| {
            let chunk = lock(&shared.chunk);
            let place = index.checked_sub(chunk.first).filter(|&p| p < chunk.robots.len());
            place.map(|place| (&**shared, place))
        })
    }

    /// Steps every chunk (the workers' and this thread's) and waits for all of them.
    fn step(&self, reading: Reading) {
        for shared in &self.chunks[1..] {
            shared.asked.fetch_add(1, SeqCst);
            shared.signal();
        }
        lock(&self.chunks[0].chunk).step_all(reading);
        for shared in &self.chunks[1..] {
            shared.wait_until(|s| s.done.load(SeqCst) == s.asked.load(SeqCst));
        }
    }
}

impl Drop for Gang {
    fn drop(&mut self) {
        for shared in &self.chunks[1..] {
            shared.quit.store(true, SeqCst);
            shared.signal();
        }
        for worker in self.workers.drain(..) {
            let _ = worker.join();
        }
    }
}

/// Many robots stepped in one call (`cosim.gym.BalancingRobotVectorEnv`).
#[pyclass(module = "cosim._native")]
pub struct NativeVector {
    plant: Plant,
    gang: Gang,
    robots: usize,
}

#[pymethods]
impl NativeVector {
    #[new]
    fn new(
        py: Python<'_>,
        system: SystemSource,
        settings: PySettings,
        observed: usize,
        reference: f64,
        robots: usize,
        threads: usize,
    ) -> PyResult<NativeVector> {
        let plant = py
            .detach(|| Plant::new(&system, settings, observed, reference))
            .py_err()?;
        let gang = Gang::new(robots, threads, plant.reading)?;
        Ok(NativeVector { plant, gang, robots })
    }

    /// A new episode of robot `index` with `params`; its first observation. The next
    /// [`NativeVector::step`] does not step it when its `skip` says so.
    fn reset<'py>(&self, py: Python<'py>, index: usize, params: Vec<String>) -> PyResult<Bound<'py, PyByteArray>> {
        let (shared, place) = self.gang.chunk_of(index).ok_or_else(|| {
            pyo3::exceptions::PyIndexError::new_err(format!("no robot {index} (there are {})", self.robots))
        })?;
        let mut chunk = lock(&shared.chunk);
        chunk.robots[place] = None;
        let robot = py.detach(|| Robot::new(&self.plant, &params, false)).py_err()?;
        let observation = float_array(py, robot.observation(self.plant.reading));
        chunk.robots[place] = Some(robot);
        observation
    }

    /// One step of every robot: `commands` one f64 each, `skip` one byte each (1: just
    /// reset, not stepped). The observations (robot by robot), rewards, terminated and
    /// truncated (one byte each) as bytearrays.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        commands: &[u8],
        skip: &[u8],
    ) -> PyResult<(
        Bound<'py, PyByteArray>,
        Bound<'py, PyByteArray>,
        Bound<'py, PyByteArray>,
        Bound<'py, PyByteArray>,
    )> {
        if commands.len() != self.robots * 8 || skip.len() != self.robots {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "step: {} commands and skip flags are needed",
                self.robots
            )));
        }
        for shared in &self.gang.chunks {
            let mut chunk = lock(&shared.chunk);
            let first = chunk.first;
            for (index, command) in chunk.commands.iter_mut().enumerate() {
                let at = (first + index) * 8;
                *command = f64::from_ne_bytes(commands[at..at + 8].try_into().expect("8 bytes"));
            }
            for (index, skipped) in chunk.skip.iter_mut().enumerate() {
                *skipped = skip[first + index] != 0;
            }
        }
        let reading = self.plant.reading;
        py.detach(|| self.gang.step(reading));
        self.results(py)
    }

    fn limits(&self, name: &str) -> PyResult<(Option<f64>, Option<f64>)> {
        self.plant.limits(name).py_err()
    }
}

impl NativeVector {
    /// The step's outputs of every chunk, in robot order; the first failure raised.
    #[allow(clippy::type_complexity)]
    fn results<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyByteArray>,
        Bound<'py, PyByteArray>,
        Bound<'py, PyByteArray>,
        Bound<'py, PyByteArray>,
    )> {
        for shared in &self.gang.chunks {
            if let Some((robot, error)) = &lock(&shared.chunk).failure {
                let exception = to_py(error);
                exception.value(py).setattr("robot", *robot)?;
                return Err(exception);
            }
        }
        let observed = self.plant.reading.observed;
        let observations = self.gather(py, observed * 8, |chunk, out| {
            for (bytes, value) in out.chunks_exact_mut(8).zip(&chunk.observations) {
                bytes.copy_from_slice(&value.to_ne_bytes());
            }
        })?;
        let rewards = self.gather(py, 8, |chunk, out| {
            for (bytes, outcome) in out.chunks_exact_mut(8).zip(&chunk.outcomes) {
                bytes.copy_from_slice(&outcome.reward.to_ne_bytes());
            }
        })?;
        let flags = |flag: fn(&Outcome) -> bool| {
            self.gather(py, 1, move |chunk, out| {
                for (byte, outcome) in out.iter_mut().zip(&chunk.outcomes) {
                    *byte = u8::from(flag(outcome));
                }
            })
        };
        Ok((observations, rewards, flags(|o| o.terminated)?, flags(|o| o.truncated)?))
    }

    /// A bytearray of `width` bytes per robot, each chunk writing its robots' share.
    fn gather<'py>(
        &self,
        py: Python<'py>,
        width: usize,
        write: impl Fn(&Chunk, &mut [u8]),
    ) -> PyResult<Bound<'py, PyByteArray>> {
        PyByteArray::new_with(py, self.robots * width, |bytes| {
            for shared in &self.gang.chunks {
                let chunk = lock(&shared.chunk);
                let (start, end) = (chunk.first * width, (chunk.first + chunk.robots.len()) * width);
                write(&chunk, &mut bytes[start..end]);
            }
            Ok(())
        })
    }
}
