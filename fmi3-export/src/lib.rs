//! The FMI 3.0 Co-Simulation export layer: the models of this workspace, written once
//! against [`fmi2_export::Model`] and its variable table, behind the FMI 3.0 C API.
//!
//! One line, `fmi3_export::export_fmu!(MyModel, "<p>prose</p>");`, in a `cdylib` crate
//! exports all 75 functions of `fmi3Functions.h` (the standard requires every one in the
//! binary): the Co-Simulation ones these FMUs offer, and the rest (Model Exchange,
//! Scheduled Execution, Event Mode, clocks, Configuration Mode, the types no table has),
//! which answer `fmi3Error` with a log message, their instantiate functions NULL. Beside
//! them, `fmi3exportModelDescription` and `fmi3exportDocumentation` let the packaging tool
//! read the generated `modelDescription.xml` and documentation out of the built library.
//!
//! What is shared with FMI 2.0 is not repeated: the state machine, the checks of value
//! references and values (and their messages), the step, the FMU state and its JSON, the
//! caught panics and the instantiation token (the FMI 2.0 GUID) are `fmi2-export`'s. This
//! crate maps the table's types onto FMI 3.0's ([`variables`]), declares the function
//! surface ([`surface`]), its handlers ([`functions`]) and the 3.0 model description
//! ([`xml`]). docs/fmi3.md has the mapping decisions.

pub mod clocks;
mod fmu_state;
pub mod functions;
pub mod surface;
pub mod types;
pub mod variables;
pub mod xml;

use fmi2_export::instance::Dialect;
pub use xml::{CLOCK_VALUE_REFERENCE, TIME_VALUE_REFERENCE, model_description};

/// FMI 3.0's words in the shared state machine's messages: the Co-Simulation states of
/// FMI 3.0 (Step Mode, and Step Discarded as the Reference FMUs call the state after
/// `fmi3Discard`), the call that takes the stop time, and the instantiation token.
pub const FMI3: Dialect = Dialect {
    state_names: [
        "Instantiated",
        "InitializationMode",
        "StepMode",
        "StepDiscarded",
        "Terminated",
        "Error",
        "Fatal",
        "EventMode",
    ],
    stop_time_call: "fmi3EnterInitializationMode",
    token_name: "instantiationToken",
    type_name: variables::type_name,
};

/// The FMI 2.0 layer's table problems, and the one rule FMI 3.0 adds: no row may have the
/// value reference of `time`, [`TIME_VALUE_REFERENCE`].
pub fn table_problems<M>(variables: &[fmi2_export::Variable<M>]) -> Vec<String> {
    let mut problems = fmi2_export::table_problems(variables);
    problems.extend(time_reference_problem(variables.len()));
    problems
}

/// A table of `rows` rows gives its rows the value references 0 to `rows` − 1: more than
/// [`TIME_VALUE_REFERENCE`] rows would give one `time`'s.
fn time_reference_problem(rows: usize) -> Option<String> {
    (rows > TIME_VALUE_REFERENCE as usize)
        .then(|| format!("{rows} rows: value reference {TIME_VALUE_REFERENCE} is the FMI 3.0 time variable's"))
}

/// `documentation/index.html` in FMI 3.0's words (type names, instantiation token).
pub fn documentation<M: fmi2_export::Model>(prose_html: &str) -> String {
    fmi2_export::xml::documentation_in::<M>(prose_html, &FMI3)
}

/// Exports the FMI 3.0 C API for `$model`, one `#[no_mangle]` function per row of
/// [`fmi3_functions!`], and the two packaging functions; `$prose` is HTML for the
/// model's `documentation/index.html`.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty, $prose:expr) => {
        mod fmi3_exports {
            use super::*;
            use $crate::__fmi3_exports;
            use $crate::types::*;

            $crate::fmi3_functions!(__fmi3_exports $model);

            /// Not part of FMI: lets the packaging tool read the generated modelDescription.xml.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3exportModelDescription(buffer: *mut u8, capacity: usize) -> usize {
                // SAFETY: the packaging tool passes NULL or a buffer of `capacity` bytes.
                unsafe { $crate::functions::export_model_description::<$model>(buffer, capacity) }
            }

            /// Not part of FMI: lets the packaging tool read the generated documentation.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3exportDocumentation(buffer: *mut u8, capacity: usize) -> usize {
                // SAFETY: the packaging tool passes NULL or a buffer of `capacity` bytes.
                unsafe { $crate::functions::export_documentation::<$model>($prose, buffer, capacity) }
            }
        }
        pub use fmi3_exports::*;
    };
}

#[cfg(test)]
mod tests {
    use super::{TIME_VALUE_REFERENCE, time_reference_problem};

    #[test]
    fn only_a_table_that_reaches_times_value_reference_is_a_problem() {
        let most = TIME_VALUE_REFERENCE as usize;
        assert_eq!(time_reference_problem(0), None);
        assert_eq!(
            time_reference_problem(most),
            None,
            "the last row has value reference 999999"
        );
        assert_eq!(
            time_reference_problem(most + 1).as_deref(),
            Some("1000001 rows: value reference 1000000 is the FMI 3.0 time variable's")
        );
    }
}
