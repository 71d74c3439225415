//! The FMI 2.0 Co-Simulation export layer, written once and shared by every FMU here.
//!
//! A model implements [`Model`] (equations and variable table, no FMI code); one line,
//! `fmi2_export::export_fmu!(MyModel, "<p>prose</p>");`, then exports every FMI 2.0 CS
//! function with the standard's name and C signature. Those that these FMUs do not offer
//! (directional derivatives, input derivatives, asynchronous steps) are exported too and
//! answer `fmi2Error` with a log message, as the capability flags announce.
//!
//! Beside the standard functions, two functions let the packaging tool read the
//! generated `modelDescription.xml` and documentation out of the built library, so the
//! Rust variable table is the only source of both:
//! `fmi2exportModelDescription(buffer, capacity)` and `fmi2exportDocumentation(buffer, capacity)`,
//! each returning the size it needs (NUL included).
//!
//! The function surface is declared once, in [`surface`]: one row per function with its
//! allowed states and its handler in [`functions`]. Tests call the same handlers through
//! the dev crate `fmi2-testing`, which the shipped libraries do not link.

pub mod fmu_state;
pub mod functions;
pub mod instance;
pub mod logger;
pub mod model;
#[doc(hidden)]
pub mod quiet_panic;
pub mod surface;
pub mod types;
pub mod variables;
pub mod xml;

pub use instance::{Dialect, Instance, State};
pub use logger::Logger;
pub use model::{Clocked, DefaultExperiment, Model, SampleClock, Sampled, StepError};
pub use variables::{
    Causality, EnumerationType, Field, Phase, ValueProblem, VarType, Variability, Variable, table_problems,
};
pub use xml::{documentation, guid, model_description};

/// Exports the FMI 2.0 Co-Simulation C API for `$model`, one `#[no_mangle]` function per
/// row of [`fmi2_functions!`], and the two packaging functions; `$prose` is HTML for the
/// model's `documentation/index.html`.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty, $prose:expr) => {
        mod fmi2_exports {
            use super::*;
            use $crate::__fmi2_exports;
            use $crate::types::*;

            $crate::fmi2_functions!(__fmi2_exports $model);

            /// Not part of FMI: lets the packaging tool read the generated modelDescription.xml.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2exportModelDescription(buffer: *mut u8, capacity: usize) -> usize {
                // SAFETY: the packaging tool passes NULL or a buffer of `capacity` bytes.
                unsafe { $crate::functions::export_model_description::<$model>(buffer, capacity) }
            }

            /// Not part of FMI: lets the packaging tool read the generated documentation.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2exportDocumentation(buffer: *mut u8, capacity: usize) -> usize {
                // SAFETY: the packaging tool passes NULL or a buffer of `capacity` bytes.
                unsafe { $crate::functions::export_documentation::<$model>($prose, buffer, capacity) }
            }
        }
        pub use fmi2_exports::*;
    };
}
