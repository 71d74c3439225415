//! The FMI 3.0 function surface, declared once.
//!
//! [`fmi3_functions!`](crate::fmi3_functions) holds one row per function of
//! `fmi3Functions.h`, all 75 of them, since the standard requires every one in the binary
//! whatever the FMU offers. Two sections: `offered`, the functions these Co-Simulation FMUs
//! implement, each with its handler in [`functions`](crate::functions) and the states it
//! may be called in; `refused`, the rest (Model Exchange, Scheduled Execution, Event Mode,
//! clocks, Configuration Mode, the types no table has), each with the reason it answers
//! `fmi3Error`. Every other list of the functions is generated from it: the `#[no_mangle]`
//! exports of `export_fmu!`, the handlers' state checks and names ([`CALLS`]), the refused
//! handlers, the test caller's function table and the signature checks against `fmi-sys`.

use fmi2_export::surface::{Call, StateSet};

/// The function table. `fmi3_functions!(callback extra...)` expands to
/// `callback! { [extra...] offered { rows } refused { rows } clocked { rows } }`:
///
/// `offered`: `CName: CNameTYPE = handler [marks] (argument: Type, ...) -> Return;`
/// `refused`: `CName: CNameTYPE = "why" [/ "why, for a clocked model"] (instance: fmi3Instance, argument: Type, ...) -> fmi3Status;`
/// `clocked`: `CName: CNameTYPE = handler "why, for a model without a clock" [marks] (argument: Type, ...) -> fmi3Status;`
///
/// The seven marks are the FMI 3.0 Co-Simulation states this layer can be in (FMI 3.0
/// §5.1): `x` allowed, `-` answered with `fmi3Error` ("illegal call sequence"). Step
/// Discarded is the state after a step answered `fmi3Discard`, as in the Reference FMUs;
/// Event Mode is entered only by a clocked model ([`fmi2_export::Clocked`]), whose
/// `clocked` functions are its handlers in [`clocks`](crate::clocks); for every other
/// model they answer `fmi3Error` with their reason, as a refused function does.
/// Configuration Mode and Intermediate Update Mode never occur (no step returns early).
/// After `fmi3Fatal` every call answers `fmi3Fatal`. A refused function is allowed in every
/// state, so that it always explains itself. The instantiate functions and
/// `fmi3FreeInstance` check no state.
#[macro_export]
macro_rules! fmi3_functions {
    ($callback:ident $($extra:tt)*) => {
        $callback! {
            [$($extra)*]
            offered {
                //                                                                                 Instantiated
                //                                                                                 | InitializationMode
                //                                                                                 | | StepMode
                //                                                                                 | | | StepDiscarded
                //                                                                                 | | | | Terminated
                //                                                                                 | | | | | Error
                //                                                                                 | | | | | | EventMode
                fmi3GetVersion:                    fmi3GetVersionTYPE                    = get_version                      [x x x x x x x] () -> *const ::std::ffi::c_char;
                fmi3SetDebugLogging:               fmi3SetDebugLoggingTYPE               = set_debug_logging                [x x x x x x x] (instance: fmi3Instance, logging_on: fmi3Boolean, ncategories: usize, categories: *const fmi3String) -> fmi3Status;
                fmi3InstantiateModelExchange:      fmi3InstantiateModelExchangeTYPE      = instantiate_model_exchange       [- - - - - - -] (instance_name: fmi3String, token: fmi3String, resource_path: fmi3String, visible: fmi3Boolean, logging_on: fmi3Boolean, environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback) -> fmi3Instance;
                fmi3InstantiateCoSimulation:       fmi3InstantiateCoSimulationTYPE       = instantiate_co_simulation        [- - - - - - -] (instance_name: fmi3String, token: fmi3String, resource_path: fmi3String, visible: fmi3Boolean, logging_on: fmi3Boolean, event_mode_used: fmi3Boolean, early_return_allowed: fmi3Boolean, required_intermediate: *const fmi3ValueReference, nrequired_intermediate: usize, environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback, intermediate_update: fmi3IntermediateUpdateCallback) -> fmi3Instance;
                fmi3InstantiateScheduledExecution: fmi3InstantiateScheduledExecutionTYPE = instantiate_scheduled_execution  [- - - - - - -] (instance_name: fmi3String, token: fmi3String, resource_path: fmi3String, visible: fmi3Boolean, logging_on: fmi3Boolean, environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback, clock_update: fmi3ClockUpdateCallback, lock_preemption: fmi3LockPreemptionCallback, unlock_preemption: fmi3UnlockPreemptionCallback) -> fmi3Instance;
                fmi3FreeInstance:                  fmi3FreeInstanceTYPE                  = free_instance                    [x x x x x x x] (instance: fmi3Instance);
                fmi3EnterInitializationMode:       fmi3EnterInitializationModeTYPE       = enter_initialization_mode        [x - - - - - -] (instance: fmi3Instance, tolerance_defined: fmi3Boolean, tolerance: fmi3Float64, start_time: fmi3Float64, stop_time_defined: fmi3Boolean, stop_time: fmi3Float64) -> fmi3Status;
                fmi3ExitInitializationMode:        fmi3ExitInitializationModeTYPE        = exit_initialization_mode         [- x - - - - -] (instance: fmi3Instance) -> fmi3Status;
                fmi3Terminate:                     fmi3TerminateTYPE                     = terminate                        [- - x x - - x] (instance: fmi3Instance) -> fmi3Status;
                fmi3Reset:                         fmi3ResetTYPE                         = reset                            [x x x x x x x] (instance: fmi3Instance) -> fmi3Status;
                fmi3GetFloat64:                    fmi3GetFloat64TYPE                    = get_float64                      [- x x x x x x] (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Float64, nvalues: usize) -> fmi3Status;
                fmi3GetInt32:                      fmi3GetInt32TYPE                      = get_int32                        [- x x x x x x] (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int32, nvalues: usize) -> fmi3Status;
                fmi3GetInt64:                      fmi3GetInt64TYPE                      = get_int64                        [- x x x x x x] (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int64, nvalues: usize) -> fmi3Status;
                fmi3GetBoolean:                    fmi3GetBooleanTYPE                    = get_boolean                      [- x x x x x x] (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Boolean, nvalues: usize) -> fmi3Status;
                fmi3GetString:                     fmi3GetStringTYPE                     = get_string                       [- x x x x x x] (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3String, nvalues: usize) -> fmi3Status;
                fmi3SetFloat64:                    fmi3SetFloat64TYPE                    = set_float64                      [x x x - - - x] (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Float64, nvalues: usize) -> fmi3Status;
                fmi3SetInt32:                      fmi3SetInt32TYPE                      = set_int32                        [x x x - - - x] (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int32, nvalues: usize) -> fmi3Status;
                fmi3SetInt64:                      fmi3SetInt64TYPE                      = set_int64                        [x x x - - - x] (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int64, nvalues: usize) -> fmi3Status;
                fmi3SetBoolean:                    fmi3SetBooleanTYPE                    = set_boolean                      [x x x - - - x] (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Boolean, nvalues: usize) -> fmi3Status;
                fmi3SetString:                     fmi3SetStringTYPE                     = set_string                       [x x x - - - x] (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3String, nvalues: usize) -> fmi3Status;
                fmi3GetFMUState:                   fmi3GetFMUStateTYPE                   = get_fmu_state                    [x x x x x x x] (instance: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status;
                fmi3SetFMUState:                   fmi3SetFMUStateTYPE                   = set_fmu_state                    [x x x x x x x] (instance: fmi3Instance, state: fmi3FMUState) -> fmi3Status;
                fmi3FreeFMUState:                  fmi3FreeFMUStateTYPE                  = free_fmu_state                   [x x x x x x x] (instance: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status;
                fmi3SerializedFMUStateSize:        fmi3SerializedFMUStateSizeTYPE        = serialized_fmu_state_size        [x x x x x x x] (instance: fmi3Instance, state: fmi3FMUState, size: *mut usize) -> fmi3Status;
                fmi3SerializeFMUState:             fmi3SerializeFMUStateTYPE             = serialize_fmu_state              [x x x x x x x] (instance: fmi3Instance, state: fmi3FMUState, bytes: *mut fmi3Byte, size: usize) -> fmi3Status;
                fmi3DeserializeFMUState:           fmi3DeserializeFMUStateTYPE           = deserialize_fmu_state            [x x x x x x x] (instance: fmi3Instance, bytes: *const fmi3Byte, size: usize, state: *mut fmi3FMUState) -> fmi3Status;
                fmi3DoStep:                        fmi3DoStepTYPE                        = do_step                          [- - x - - - -] (instance: fmi3Instance, current_communication_point: fmi3Float64, communication_step_size: fmi3Float64, no_set_fmu_state_prior: fmi3Boolean, event_handling_needed: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean, early_return: *mut fmi3Boolean, last_successful_time: *mut fmi3Float64) -> fmi3Status;
            }
            refused {
                fmi3GetFloat32:                      fmi3GetFloat32TYPE                      = "this FMU has no Float32 variables" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Float32, nvalues: usize) -> fmi3Status;
                fmi3GetInt8:                         fmi3GetInt8TYPE                         = "this FMU has no Int8 variables" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int8, nvalues: usize) -> fmi3Status;
                fmi3GetUInt8:                        fmi3GetUInt8TYPE                        = "this FMU has no UInt8 variables" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt8, nvalues: usize) -> fmi3Status;
                fmi3GetInt16:                        fmi3GetInt16TYPE                        = "this FMU has no Int16 variables" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int16, nvalues: usize) -> fmi3Status;
                fmi3GetUInt16:                       fmi3GetUInt16TYPE                       = "this FMU has no UInt16 variables" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt16, nvalues: usize) -> fmi3Status;
                fmi3GetUInt32:                       fmi3GetUInt32TYPE                       = "this FMU has no UInt32 variables" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt32, nvalues: usize) -> fmi3Status;
                fmi3GetUInt64:                       fmi3GetUInt64TYPE                       = "this FMU has no UInt64 variables" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt64, nvalues: usize) -> fmi3Status;
                fmi3GetBinary:                       fmi3GetBinaryTYPE                       = "this FMU has no Binary variables" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, sizes: *mut usize, values: *mut fmi3Binary, nvalues: usize) -> fmi3Status;
                fmi3SetFloat32:                      fmi3SetFloat32TYPE                      = "this FMU has no Float32 variables" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Float32, nvalues: usize) -> fmi3Status;
                fmi3SetInt8:                         fmi3SetInt8TYPE                         = "this FMU has no Int8 variables" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int8, nvalues: usize) -> fmi3Status;
                fmi3SetUInt8:                        fmi3SetUInt8TYPE                        = "this FMU has no UInt8 variables" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt8, nvalues: usize) -> fmi3Status;
                fmi3SetInt16:                        fmi3SetInt16TYPE                        = "this FMU has no Int16 variables" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int16, nvalues: usize) -> fmi3Status;
                fmi3SetUInt16:                       fmi3SetUInt16TYPE                       = "this FMU has no UInt16 variables" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt16, nvalues: usize) -> fmi3Status;
                fmi3SetUInt32:                       fmi3SetUInt32TYPE                       = "this FMU has no UInt32 variables" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt32, nvalues: usize) -> fmi3Status;
                fmi3SetUInt64:                       fmi3SetUInt64TYPE                       = "this FMU has no UInt64 variables" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt64, nvalues: usize) -> fmi3Status;
                fmi3SetBinary:                       fmi3SetBinaryTYPE                       = "this FMU has no Binary variables" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, sizes: *const usize, values: *const fmi3Binary, nvalues: usize) -> fmi3Status;
                fmi3GetNumberOfVariableDependencies: fmi3GetNumberOfVariableDependenciesTYPE = "providesPerElementDependencies is false: the dependencies are those of modelDescription.xml" (instance: fmi3Instance, vr: fmi3ValueReference, count: *mut usize) -> fmi3Status;
                fmi3GetVariableDependencies:         fmi3GetVariableDependenciesTYPE         = "providesPerElementDependencies is false: the dependencies are those of modelDescription.xml" (instance: fmi3Instance, dependent: fmi3ValueReference, element_of_dependent: *mut usize, independents: *mut fmi3ValueReference, element_of_independents: *mut usize, kinds: *mut fmi3DependencyKind, count: usize) -> fmi3Status;
                fmi3GetDirectionalDerivative:        fmi3GetDirectionalDerivativeTYPE        = "providesDirectionalDerivatives is false" (instance: fmi3Instance, unknowns: *const fmi3ValueReference, nunknowns: usize, knowns: *const fmi3ValueReference, nknowns: usize, seed: *const fmi3Float64, nseed: usize, sensitivity: *mut fmi3Float64, nsensitivity: usize) -> fmi3Status;
                fmi3GetAdjointDerivative:            fmi3GetAdjointDerivativeTYPE            = "providesAdjointDerivatives is false" (instance: fmi3Instance, unknowns: *const fmi3ValueReference, nunknowns: usize, knowns: *const fmi3ValueReference, nknowns: usize, seed: *const fmi3Float64, nseed: usize, sensitivity: *mut fmi3Float64, nsensitivity: usize) -> fmi3Status;
                fmi3EnterConfigurationMode:          fmi3EnterConfigurationModeTYPE          = "this FMU has no structural parameters" (instance: fmi3Instance) -> fmi3Status;
                fmi3ExitConfigurationMode:           fmi3ExitConfigurationModeTYPE           = "this FMU has no structural parameters" (instance: fmi3Instance) -> fmi3Status;
                fmi3EvaluateDiscreteStates:          fmi3EvaluateDiscreteStatesTYPE          = "providesEvaluateDiscreteStates is false" (instance: fmi3Instance) -> fmi3Status;
                fmi3EnterContinuousTimeMode:         fmi3EnterContinuousTimeModeTYPE         = "Model Exchange is not implemented: Co-Simulation only" (instance: fmi3Instance) -> fmi3Status;
                fmi3CompletedIntegratorStep:         fmi3CompletedIntegratorStepTYPE         = "Model Exchange is not implemented: Co-Simulation only" (instance: fmi3Instance, no_set_fmu_state_prior: fmi3Boolean, enter_event_mode: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean) -> fmi3Status;
                fmi3SetTime:                         fmi3SetTimeTYPE                         = "Model Exchange is not implemented: Co-Simulation only" (instance: fmi3Instance, time: fmi3Float64) -> fmi3Status;
                fmi3SetContinuousStates:             fmi3SetContinuousStatesTYPE             = "Model Exchange is not implemented: Co-Simulation only" (instance: fmi3Instance, states: *const fmi3Float64, nstates: usize) -> fmi3Status;
                fmi3GetContinuousStateDerivatives:   fmi3GetContinuousStateDerivativesTYPE   = "Model Exchange is not implemented: Co-Simulation only" (instance: fmi3Instance, derivatives: *mut fmi3Float64, nstates: usize) -> fmi3Status;
                fmi3GetEventIndicators:              fmi3GetEventIndicatorsTYPE              = "Model Exchange is not implemented: Co-Simulation only" (instance: fmi3Instance, indicators: *mut fmi3Float64, nindicators: usize) -> fmi3Status;
                fmi3GetContinuousStates:             fmi3GetContinuousStatesTYPE             = "Model Exchange is not implemented: Co-Simulation only" (instance: fmi3Instance, states: *mut fmi3Float64, nstates: usize) -> fmi3Status;
                fmi3GetNominalsOfContinuousStates:   fmi3GetNominalsOfContinuousStatesTYPE   = "Model Exchange is not implemented: Co-Simulation only" (instance: fmi3Instance, nominals: *mut fmi3Float64, nstates: usize) -> fmi3Status;
                fmi3GetNumberOfEventIndicators:      fmi3GetNumberOfEventIndicatorsTYPE      = "Model Exchange is not implemented: Co-Simulation only" (instance: fmi3Instance, count: *mut usize) -> fmi3Status;
                fmi3GetNumberOfContinuousStates:     fmi3GetNumberOfContinuousStatesTYPE     = "Model Exchange is not implemented: Co-Simulation only" (instance: fmi3Instance, count: *mut usize) -> fmi3Status;
                fmi3GetOutputDerivatives:            fmi3GetOutputDerivativesTYPE            = "maxOutputDerivativeOrder is 0" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, orders: *const fmi3Int32, values: *mut fmi3Float64, nvalues: usize) -> fmi3Status;
                fmi3ActivateModelPartition:          fmi3ActivateModelPartitionTYPE          = "Scheduled Execution is not implemented: Co-Simulation only" (instance: fmi3Instance, clock: fmi3ValueReference, activation_time: fmi3Float64) -> fmi3Status;
                fmi3GetClock:                        fmi3GetClockTYPE                        = "this FMU has no clocks" / "the FMU's clock is an input clock: the importer activates it with fmi3SetClock" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Clock) -> fmi3Status;
                fmi3GetIntervalFraction:             fmi3GetIntervalFractionTYPE             = "this FMU has no clocks" / "supportsFraction is false: fmi3GetIntervalDecimal gives the interval" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status;
                fmi3GetShiftFraction:                fmi3GetShiftFractionTYPE                = "this FMU has no clocks" / "supportsFraction is false: fmi3GetShiftDecimal gives the shift" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64) -> fmi3Status;
                fmi3SetIntervalDecimal:              fmi3SetIntervalDecimalTYPE              = "this FMU has no clocks" / "the clock's interval is fixed by the FMU's parameters (intervalVariability fixed without intervalDecimal): fmi3GetIntervalDecimal gives it" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, intervals: *const fmi3Float64) -> fmi3Status;
                fmi3SetIntervalFraction:             fmi3SetIntervalFractionTYPE             = "this FMU has no clocks" / "the clock's interval is fixed by the FMU's parameters (intervalVariability fixed without intervalDecimal): fmi3GetIntervalDecimal gives it" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64) -> fmi3Status;
                fmi3SetShiftDecimal:                 fmi3SetShiftDecimalTYPE                 = "this FMU has no clocks" / "the clock's shift is fixed by the FMU's parameters: fmi3GetShiftDecimal gives it" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, shifts: *const fmi3Float64) -> fmi3Status;
                fmi3SetShiftFraction:                fmi3SetShiftFractionTYPE                = "this FMU has no clocks" / "the clock's shift is fixed by the FMU's parameters: fmi3GetShiftDecimal gives it" (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64) -> fmi3Status;
            }
            clocked {
                fmi3EnterEventMode:                  fmi3EnterEventModeTYPE                  = enter_event_mode "this FMU has no Event Mode (hasEventMode is false)" [- - x - - - -] (instance: fmi3Instance) -> fmi3Status;
                fmi3SetClock:                        fmi3SetClockTYPE                        = set_clock "this FMU has no clocks" [- - - - - - x] (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Clock) -> fmi3Status;
                fmi3GetIntervalDecimal:              fmi3GetIntervalDecimalTYPE              = get_interval_decimal "this FMU has no clocks" [- x - - - - x] (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status;
                fmi3GetShiftDecimal:                 fmi3GetShiftDecimalTYPE                 = get_shift_decimal "this FMU has no clocks" [- x - - - - x] (instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, shifts: *mut fmi3Float64) -> fmi3Status;
                fmi3UpdateDiscreteStates:            fmi3UpdateDiscreteStatesTYPE            = update_discrete_states "this FMU has no Event Mode (hasEventMode is false)" [- - - - - - x] (instance: fmi3Instance, discrete_states_need_update: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean, nominals_changed: *mut fmi3Boolean, values_changed: *mut fmi3Boolean, next_event_time_defined: *mut fmi3Boolean, next_event_time: *mut fmi3Float64) -> fmi3Status;
                fmi3EnterStepMode:                   fmi3EnterStepModeTYPE                   = enter_step_mode "this FMU has no Event Mode (hasEventMode is false): fmi3ExitInitializationMode enters Step Mode" [- - - - - - x] (instance: fmi3Instance) -> fmi3Status;
            }
        }
    };
}

/// The `#[no_mangle]` exports of `export_fmu!`: each calls its handler for the model.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_exports {
    ([$model:ty]
     offered { $($name:ident: $typedef:ident = $handler:ident [$($mark:tt)*] ($($argument:ident: $type:ty),*) $(-> $return:ty)?;)* }
     refused { $($refused:ident: $refused_typedef:ident = $why:literal $(/ $clocked_why:literal)? ($($refused_argument:ident: $refused_type:ty),*) -> $refused_return:ty;)* }
     clocked { $($clocked:ident: $clocked_typedef:ident = $clocked_handler:ident $unclocked_why:literal [$($clocked_mark:tt)*] ($($clocked_argument:ident: $clocked_type:ty),*) -> $clocked_return:ty;)* }) => {
        $(
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $name($($argument: $type),*) $(-> $return)? {
                // SAFETY: the caller keeps the FMI 3.0 contract of this function, which
                // is the one the handler requires.
                unsafe { $crate::functions::$handler::<$model>($($argument),*) }
            }
        )*
        $(
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $refused($($refused_argument: $refused_type),*) -> $refused_return {
                // SAFETY: as above; the handler reads only the instance.
                unsafe { $crate::functions::refused::$refused::<$model>($($refused_argument),*) }
            }
        )*
        $(
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $clocked($($clocked_argument: $clocked_type),*) -> $clocked_return {
                // SAFETY: as above.
                unsafe { $crate::clocks::$clocked_handler::<$model>($($clocked_argument),*) }
            }
        )*
    };
}

/// `x` or `-` in the table.
macro_rules! allowed {
    (x) => {
        true
    };
    (-) => {
        false
    };
}

macro_rules! calls {
    ([]
     offered { $($name:ident: $typedef:ident = $handler:ident [$($mark:tt)*] ($($argument:ident: $type:ty),*) $(-> $return:ty)?;)* }
     refused { $($refused:ident: $refused_typedef:ident = $why:literal $(/ $clocked_why:literal)? ($($refused_argument:ident: $refused_type:ty),*) -> $refused_return:ty;)* }
     clocked { $($clocked:ident: $clocked_typedef:ident = $clocked_handler:ident $unclocked_why:literal [$($clocked_mark:tt)*] ($($clocked_argument:ident: $clocked_type:ty),*) -> $clocked_return:ty;)* }) => {
        /// One [`Call`] per function of the table: an offered one named after its handler,
        /// a refused one after its C name.
        #[allow(non_snake_case)]
        pub struct Calls {
            $(pub $handler: Call,)*
            $(pub $refused: Call,)*
            $(pub $clocked_handler: Call,)*
        }

        /// The table's names and states, for the handlers.
        pub const CALLS: Calls = Calls {
            $($handler: Call {
                name: stringify!($name),
                allowed: StateSet::new([$(allowed!($mark)),*]),
            },)*
            $($refused: Call {
                name: stringify!($refused),
                allowed: StateSet::new([true; 7]),
            },)*
            $($clocked_handler: Call {
                name: stringify!($clocked),
                allowed: StateSet::new([$(allowed!($clocked_mark)),*]),
            },)*
        };

        /// What each function of the `clocked` section answers for a model without a clock.
        pub const UNCLOCKED_REFUSALS: &[(&str, &str)] = &[$((stringify!($clocked), $unclocked_why)),*];
    };
}

fmi3_functions!(calls);
