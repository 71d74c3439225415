//! `cosim`: an FMI 2.0 Co-Simulation master.
//!
//! Parts, from the bottom: [`fmu`] (one checked FMU file), [`instance`] (one instance, FMI
//! calls by value reference), [`description`] / [`ssp`] (what to simulate), [`system`]
//! (instances plus connections resolved to array positions), [`algorithm`] (Jacobi and
//! Gauss-Seidel), [`recorder`] (CSV, memory, progress), [`plot`], [`info`].

pub mod algorithm;
pub mod csv;
pub mod description;
pub mod error;
pub mod fmu;
pub mod info;
pub mod instance;
pub mod interrupt;
pub mod logging;
pub mod plot;
pub mod recorder;
pub mod signals;
pub mod ssp;
pub mod system;

pub use algorithm::RunStats;
pub use description::{Algorithm, SystemDescription};
pub use error::{Error, Result};
pub use recorder::{CsvRecorder, MemoryRecorder, Observer};
pub use system::{FmuSet, Options, System};

/// Loads the FMUs of a description and builds its system (one call for the common case).
pub fn build(description: &SystemDescription, options: Options) -> Result<System> {
    let fmus = FmuSet::load(description)?;
    System::new(description, &fmus, options)
}
