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

pub mod functions;
pub mod instance;
pub mod logger;
pub mod model;
pub mod testing;
pub mod types;
pub mod variables;
pub mod xml;

pub use instance::{Instance, State};
pub use logger::Logger;
pub use model::{DefaultExperiment, Model, StepError};
pub use variables::{Causality, Field, Phase, ValueProblem, VarType, Variability, Variable, table_problems};
pub use xml::{documentation, guid, model_description};

/// Exports the FMI 2.0 Co-Simulation C API for `$model`; `$prose` is HTML for the
/// model's `documentation/index.html`.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty, $prose:expr) => {
        mod fmi2_exports {
            use super::*;
            use $crate::functions as f;
            use $crate::types::*;
            type M = $model;

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> fmi2String {
                c"default".as_ptr()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> fmi2String {
                c"2.0".as_ptr()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                categories: *const fmi2String,
            ) -> fmi2Status {
                unsafe { f::set_debug_logging::<M>(c, on, n, categories) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                fmu_type: fmi2Type,
                guid: fmi2String,
                resources: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                unsafe { f::instantiate::<M>(name, fmu_type, guid, resources, functions, visible, logging_on) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { f::free_instance::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tol_defined: fmi2Boolean,
                tol: fmi2Real,
                start: fmi2Real,
                stop_defined: fmi2Boolean,
                stop: fmi2Real,
            ) -> fmi2Status {
                unsafe { f::setup_experiment::<M>(c, tol_defined, tol, start, stop_defined, stop) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { f::enter_initialization_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { f::exit_initialization_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { f::terminate::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { f::reset::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { f::get_real::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { f::get_integer::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { f::get_boolean::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                n: usize,
                _v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { f::no_strings::<M>(c, "fmi2GetString", f::get_string_states(), n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { f::set_real::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Integer,
            ) -> fmi2Status {
                unsafe { f::set_integer::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status {
                unsafe { f::set_boolean::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                n: usize,
                _v: *const fmi2String,
            ) -> fmi2Status {
                unsafe { f::no_strings::<M>(c, "fmi2SetString", f::set_string_states(), n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { f::get_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
                unsafe { f::set_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { f::free_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                unsafe { f::serialized_fmu_state_size::<M>(c, s, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                bytes: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                unsafe { f::serialize_fmu_state::<M>(c, s, bytes, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                bytes: *const fmi2Byte,
                size: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { f::deserialize_fmu_state::<M>(c, bytes, size, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                _unknowns: *const fmi2ValueReference,
                _n_unknowns: usize,
                _knowns: *const fmi2ValueReference,
                _n_knowns: usize,
                _dv_known: *const fmi2Real,
                _dv_unknown: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    f::unsupported::<M>(
                        c,
                        "fmi2GetDirectionalDerivative",
                        "providesDirectionalDerivative is false",
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _order: *const fmi2Integer,
                _v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { f::unsupported::<M>(c, "fmi2SetRealInputDerivatives", "canInterpolateInputs is false") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _order: *const fmi2Integer,
                _v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { f::unsupported::<M>(c, "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder is 0") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: fmi2Real,
                h: fmi2Real,
                no_set_prior: fmi2Boolean,
            ) -> fmi2Status {
                unsafe { f::do_step::<M>(c, t, h, no_set_prior) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                unsafe { f::cancel_step::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                v: *mut fmi2Status,
            ) -> fmi2Status {
                unsafe { f::get_status::<M>(c, "fmi2GetStatus", kind, v.cast()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { f::get_status::<M>(c, "fmi2GetRealStatus", kind, v.cast()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { f::get_status::<M>(c, "fmi2GetIntegerStatus", kind, v.cast()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { f::get_status::<M>(c, "fmi2GetBooleanStatus", kind, v.cast()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { f::get_status::<M>(c, "fmi2GetStringStatus", kind, v.cast()) }
            }
            /// Not part of FMI: lets the packaging tool read the generated modelDescription.xml.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2exportModelDescription(buffer: *mut u8, capacity: usize) -> usize {
                unsafe { f::copy_text(&$crate::model_description::<M>(), buffer, capacity) }
            }
            /// Not part of FMI: lets the packaging tool read the generated documentation.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2exportDocumentation(buffer: *mut u8, capacity: usize) -> usize {
                unsafe { f::copy_text(&$crate::documentation::<M>($prose), buffer, capacity) }
            }
        }
        pub use fmi2_exports::*;

        /// The exported functions as a table, for in-process tests.
        pub fn fmi2_api() -> $crate::testing::Api {
            $crate::testing::Api {
                instantiate: fmi2Instantiate,
                free_instance: fmi2FreeInstance,
                set_debug_logging: fmi2SetDebugLogging,
                setup_experiment: fmi2SetupExperiment,
                enter_initialization_mode: fmi2EnterInitializationMode,
                exit_initialization_mode: fmi2ExitInitializationMode,
                terminate: fmi2Terminate,
                reset: fmi2Reset,
                cancel_step: fmi2CancelStep,
                get_real: fmi2GetReal,
                get_integer: fmi2GetInteger,
                get_boolean: fmi2GetBoolean,
                set_real: fmi2SetReal,
                set_integer: fmi2SetInteger,
                set_boolean: fmi2SetBoolean,
                do_step: fmi2DoStep,
                get_fmu_state: fmi2GetFMUstate,
                set_fmu_state: fmi2SetFMUstate,
                free_fmu_state: fmi2FreeFMUstate,
                serialized_fmu_state_size: fmi2SerializedFMUstateSize,
                serialize_fmu_state: fmi2SerializeFMUstate,
                deserialize_fmu_state: fmi2DeSerializeFMUstate,
                get_real_output_derivatives: fmi2GetRealOutputDerivatives,
                model_description: fmi2exportModelDescription,
            }
        }
    };
}
