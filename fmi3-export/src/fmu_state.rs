//! The FMU state functions: the FMI 2.0 layer's operations ([`fmi2_export::fmu_state`]),
//! run under the FMI 3.0 calls' state checks. A state is the saved instance; serialized, it
//! is the same JSON, headed by the instantiation token (the FMI 2.0 GUID's hash).

use crate::types::*;

fmi2_export::fmu_state_handlers!(fmi3Instance, fmi3FMUState, fmi3Byte, fmi3Status, crate::surface::CALLS);
