//! `cosim`: an FMI 2.0 Co-Simulation master.
//!
//! Parts, from the bottom: [`unpack`] (an FMU archive unzipped, bounded and contained),
//! [`cache`] (unpacked FMUs kept by content hash, so a rerun does not unzip again),
//! [`fmu`] (one checked FMU file with its loaded library, and the set of a system's FMUs),
//! [`instance`] (one instance, FMI calls by value reference), [`system_description`] (what
//! to simulate, and the stages that check it against model descriptions: timing, names,
//! connections, inputs), [`system`] (the memory layout and the instances built on those
//! stages; the Jacobi and Gauss-Seidel stepping), [`recorder`] (CSV, memory, progress),
//! [`plot`], [`info`], [`sweep`] (parameter studies over threads), [`settings`] (what a
//! caller changes on a system), [`view`] (the HTML pages of a run and a study); [`emergency`] keeps the rows and removes the unpacked folders when
//! an FMU crashes, exits or hangs.

pub mod cache;
pub mod emergency;
pub mod error;
pub mod fmu;
pub mod info;
pub mod instance;
pub mod interrupt;
pub mod logging;
pub mod plot;
pub mod recorder;
pub mod row_file;
pub mod settings;
pub mod sweep;
pub mod system;
pub mod unpack;
pub mod view;

/// What to simulate, read and checked without FMI calls: its own crate.
pub use system_description::{self, csv, signals, ssp};

pub use error::{Error, Result};
pub use fmu::FmuSet;
pub use recorder::{CsvRecorder, Observer, Recording};
pub use system::{Options, RunStats, System};
pub use system_description::{Algorithm, SystemDescription};

/// Loads the FMUs of a description and builds its system (one call for the common case).
pub fn build(description: &SystemDescription, options: Options) -> Result<System> {
    let fmus = FmuSet::load(description)?;
    System::new(description, &fmus, options)
}
