//! What a co-simulation runs, read and checked without running it: no FMI calls, no `fmi`
//! import, so a packager or a linter can use it as the master does.
//!
//! [`SystemDescription`] is the system file (JSON with `extends` merged, or [`ssp`]); the
//! stages the master builds a system with, in order: [`timing`] (whole numbers of base
//! steps), [`names`] (`instance.variable` to a [`names::VariableId`] against the
//! instances' model descriptions), [`connections`] (shorthand expanded, causality and
//! types checked, one source per input) and [`inputs`] (signals, [`csv`] columns, the
//! recorded variables).

pub mod connections;
pub mod csv;
mod description;
pub mod error;
pub mod initialization;
pub mod inputs;
pub mod names;
pub mod parameter_file;
pub mod read;
pub mod signals;
pub mod ssp;
#[cfg(any(test, feature = "test-models"))]
pub mod test_models;
pub mod timing;
pub mod values;

pub use description::{Algorithm, Base, ConnectionSpec, FmuSpec, Shape, SignalSpec, SystemDescription, Value};
pub use error::{Error, Result};
pub use parameter_file::ParameterFile;
