//! The FMI 2.0 Co-Simulation function surface, declared once.
//!
//! [`fmi2_functions!`](crate::fmi2_functions) holds one row per standard function: its C
//! name, its typedef in `fmi2FunctionTypes.h`, the generic handler in
//! [`functions`](crate::functions), the states it may be called in and its C signature.
//! Every other list of the functions is generated from it: the `#[no_mangle]` exports of
//! `export_fmu!`, the states and names the handlers check and log ([`CALLS`]), the test
//! caller's function table and the signature checks against `fmi-sys`.

use crate::instance::State;

/// The function table. `fmi2_functions!(callback extra...)` expands to
/// `callback! { [extra...] rows }`, one row per function:
///
/// `CName: CNameTYPE = handler [marks] (argument: Type, ...) -> Return;`
///
/// The six marks are the states of FMI 2.0 §4.2.4 (Table "allowed calls" for
/// Co-Simulation) that this layer can be in: `x` allowed, `-` answered with `fmi2Error`
/// ("illegal call sequence"). `StepInProgress` and `StepCanceled` never occur (every step
/// completes inside `fmi2DoStep`), and after `fmi2Fatal` every call answers `fmi2Fatal`.
/// `fmi2GetTypesPlatform`, `fmi2GetVersion`, `fmi2Instantiate` and `fmi2FreeInstance`
/// check no state: their marks are the standard's (`fmi2Instantiate` comes before any
/// instance exists, `fmi2FreeInstance` also frees a `Fatal` one).
#[macro_export]
macro_rules! fmi2_functions {
    ($callback:ident $($extra:tt)*) => {
        $callback! {
            [$($extra)*]
            //                                                                                 Instantiated
            //                                                                                 | Initialization
            //                                                                                 | | StepComplete
            //                                                                                 | | | StepFailed
            //                                                                                 | | | | Terminated
            //                                                                                 | | | | | Error
            fmi2GetTypesPlatform:         fmi2GetTypesPlatformTYPE         = get_types_platform         [x x x x x x] () -> fmi2String;
            fmi2GetVersion:               fmi2GetVersionTYPE               = get_version                [x x x x x x] () -> fmi2String;
            fmi2SetDebugLogging:          fmi2SetDebugLoggingTYPE          = set_debug_logging          [x x x x x x] (component: fmi2Component, logging_on: fmi2Boolean, ncategories: usize, categories: *const fmi2String) -> fmi2Status;
            fmi2Instantiate:              fmi2InstantiateTYPE              = instantiate                [- - - - - -] (instance_name: fmi2String, fmu_type: fmi2Type, fmu_guid: fmi2String, resource_location: fmi2String, functions: *const fmi2CallbackFunctions, visible: fmi2Boolean, logging_on: fmi2Boolean) -> fmi2Component;
            fmi2FreeInstance:             fmi2FreeInstanceTYPE             = free_instance              [x x x x x x] (component: fmi2Component);
            fmi2SetupExperiment:          fmi2SetupExperimentTYPE          = setup_experiment           [x - - - - -] (component: fmi2Component, tolerance_defined: fmi2Boolean, tolerance: fmi2Real, start_time: fmi2Real, stop_time_defined: fmi2Boolean, stop_time: fmi2Real) -> fmi2Status;
            fmi2EnterInitializationMode:  fmi2EnterInitializationModeTYPE  = enter_initialization_mode  [x - - - - -] (component: fmi2Component) -> fmi2Status;
            fmi2ExitInitializationMode:   fmi2ExitInitializationModeTYPE   = exit_initialization_mode   [- x - - - -] (component: fmi2Component) -> fmi2Status;
            fmi2Terminate:                fmi2TerminateTYPE                = terminate                  [- - x x - -] (component: fmi2Component) -> fmi2Status;
            fmi2Reset:                    fmi2ResetTYPE                    = reset                      [x x x x x x] (component: fmi2Component) -> fmi2Status;
            fmi2GetReal:                  fmi2GetRealTYPE                  = get_real                   [- x x x x x] (component: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, values: *mut fmi2Real) -> fmi2Status;
            fmi2GetInteger:               fmi2GetIntegerTYPE               = get_integer                [- x x x x x] (component: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, values: *mut fmi2Integer) -> fmi2Status;
            fmi2GetBoolean:               fmi2GetBooleanTYPE               = get_boolean                [- x x x x x] (component: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, values: *mut fmi2Boolean) -> fmi2Status;
            fmi2GetString:                fmi2GetStringTYPE                = get_string                 [- x x x x x] (component: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, values: *mut fmi2String) -> fmi2Status;
            fmi2SetReal:                  fmi2SetRealTYPE                  = set_real                   [x x x - - -] (component: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, values: *const fmi2Real) -> fmi2Status;
            fmi2SetInteger:               fmi2SetIntegerTYPE               = set_integer                [x x x - - -] (component: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, values: *const fmi2Integer) -> fmi2Status;
            fmi2SetBoolean:               fmi2SetBooleanTYPE               = set_boolean                [x x x - - -] (component: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, values: *const fmi2Boolean) -> fmi2Status;
            fmi2SetString:                fmi2SetStringTYPE                = set_string                 [x x x - - -] (component: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, values: *const fmi2String) -> fmi2Status;
            fmi2GetFMUstate:              fmi2GetFMUstateTYPE              = get_fmu_state              [x x x x x x] (component: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status;
            fmi2SetFMUstate:              fmi2SetFMUstateTYPE              = set_fmu_state              [x x x x x x] (component: fmi2Component, state: fmi2FMUstate) -> fmi2Status;
            fmi2FreeFMUstate:             fmi2FreeFMUstateTYPE             = free_fmu_state             [x x x x x x] (component: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status;
            fmi2SerializedFMUstateSize:   fmi2SerializedFMUstateSizeTYPE   = serialized_fmu_state_size  [x x x x x x] (component: fmi2Component, state: fmi2FMUstate, size: *mut usize) -> fmi2Status;
            fmi2SerializeFMUstate:        fmi2SerializeFMUstateTYPE        = serialize_fmu_state        [x x x x x x] (component: fmi2Component, state: fmi2FMUstate, bytes: *mut fmi2Byte, size: usize) -> fmi2Status;
            fmi2DeSerializeFMUstate:      fmi2DeSerializeFMUstateTYPE      = deserialize_fmu_state      [x x x x x x] (component: fmi2Component, bytes: *const fmi2Byte, size: usize, state: *mut fmi2FMUstate) -> fmi2Status;
            fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE = get_directional_derivative [x x x x x x] (component: fmi2Component, unknowns: *const fmi2ValueReference, nunknowns: usize, knowns: *const fmi2ValueReference, nknowns: usize, known_deltas: *const fmi2Real, unknown_deltas: *mut fmi2Real) -> fmi2Status;
            fmi2SetRealInputDerivatives:  fmi2SetRealInputDerivativesTYPE  = set_real_input_derivatives [x x x x x x] (component: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, orders: *const fmi2Integer, values: *const fmi2Real) -> fmi2Status;
            fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE = get_real_output_derivatives [x x x x x x] (component: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, orders: *const fmi2Integer, values: *mut fmi2Real) -> fmi2Status;
            fmi2DoStep:                   fmi2DoStepTYPE                   = do_step                    [- - x - - -] (component: fmi2Component, current_communication_point: fmi2Real, communication_step_size: fmi2Real, no_set_fmu_state_prior: fmi2Boolean) -> fmi2Status;
            fmi2CancelStep:               fmi2CancelStepTYPE               = cancel_step                [- - - - - -] (component: fmi2Component) -> fmi2Status;
            fmi2GetStatus:                fmi2GetStatusTYPE                = get_status                 [- - x x - -] (component: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status;
            fmi2GetRealStatus:            fmi2GetRealStatusTYPE            = get_real_status            [- - x x - -] (component: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status;
            fmi2GetIntegerStatus:         fmi2GetIntegerStatusTYPE         = get_integer_status         [- - x x - -] (component: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Integer) -> fmi2Status;
            fmi2GetBooleanStatus:         fmi2GetBooleanStatusTYPE         = get_boolean_status         [- - x x - -] (component: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status;
            fmi2GetStringStatus:          fmi2GetStringStatusTYPE          = get_string_status          [- - x x - -] (component: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2String) -> fmi2Status;
        }
    };
}

/// The `#[no_mangle]` exports of `export_fmu!`: each calls its handler for the model.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_exports {
    ([$model:ty] $($name:ident: $typedef:ident = $handler:ident [$($mark:tt)*] ($($argument:ident: $type:ty),*) $(-> $return:ty)?;)*) => {
        $(
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $name($($argument: $type),*) $(-> $return)? {
                // SAFETY: the caller keeps the FMI 2.0 contract of this function, which
                // is the one the handler requires.
                unsafe { $crate::functions::$handler::<$model>($($argument),*) }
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

/// What a handler needs from its row: the name it logs and the states it checks.
pub struct Call {
    pub name: &'static str,
    pub allowed: StateSet,
}

/// The states a function may be called in, in the table's column order.
#[derive(Clone, Copy, Debug)]
pub struct StateSet([bool; 7]);

impl StateSet {
    /// The states marked `true`, in the column order Instantiated, InitializationMode,
    /// StepComplete, StepFailed, Terminated, Error (the FMI 3.0 layer's table has the
    /// same six columns under its own names), then Event Mode, which only the FMI 3.0
    /// layer's clocked FMUs enter.
    pub const fn new(columns: [bool; 7]) -> Self {
        StateSet(columns)
    }

    pub fn contains(&self, state: State) -> bool {
        let column = match state {
            State::Instantiated => 0,
            State::InitializationMode => 1,
            State::StepComplete => 2,
            State::StepFailed => 3,
            State::Terminated => 4,
            State::Error => 5,
            State::EventMode => 6,
            State::Fatal => return false,
        };
        self.0[column]
    }
}

macro_rules! calls {
    ([] $($name:ident: $typedef:ident = $handler:ident [$($mark:tt)*] ($($argument:ident: $type:ty),*) $(-> $return:ty)?;)*) => {
        /// One [`Call`] per function of the table, named after its handler.
        pub struct Calls {
            $(pub $handler: Call,)*
        }

        /// The table's names and states, for the handlers.
        pub const CALLS: Calls = Calls {
            $($handler: Call {
                name: stringify!($name),
                allowed: StateSet([$(allowed!($mark),)* false]),
            },)*
        };
    };
}

fmi2_functions!(calls);
