//! `cosim`: an FMI 2.0 Co-Simulation master.
//!
//! Parts, from the bottom: [`fmu`] (one checked FMU file, and the set of a system's FMUs),
//! [`instance`] (one instance, FMI calls by value reference), [`system_description`] /
//! [`ssp`] (what to simulate), [`system`] (built in stages: names, connections, inputs,
//! memory layout, instances; and the Jacobi and Gauss-Seidel stepping), [`recorder`] (CSV,
//! memory, progress), [`plot`], [`info`].

pub mod csv;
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
pub mod system_description;

pub use error::{Error, Result};
pub use fmu::FmuSet;
pub use recorder::{CsvRecorder, MemoryRecorder, Observer};
pub use system::{Options, RunStats, System};
pub use system_description::{Algorithm, SystemDescription};

/// Loads the FMUs of a description and builds its system (one call for the common case).
pub fn build(description: &SystemDescription, options: Options) -> Result<System> {
    let fmus = FmuSet::load(description)?;
    System::new(description, &fmus, options)
}
