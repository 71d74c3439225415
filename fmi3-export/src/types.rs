//! The C types of the FMI 3.0 standard (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`).
//!
//! Written by hand rather than taken from `fmi-sys`, for the reasons of the FMI 2.0 layer
//! (no libclang to build an FMU, no foreign symbols in it); this crate's tests assign every
//! export to `fmi-sys`'s typedef of the same name, which compiles only if they agree.
#![allow(non_camel_case_types, non_snake_case)]

use std::ffi::{c_char, c_uint, c_void};

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
/// C's `bool`: one byte, 0 or 1.
pub type fmi3Boolean = bool;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
pub type fmi3Clock = bool;

/// `fmi3Status` and the other C enums: an unsigned int on this platform (as bindgen renders them).
pub type fmi3Status = c_uint;
pub const FMI3_OK: fmi3Status = 0;
pub const FMI3_WARNING: fmi3Status = 1;
pub const FMI3_DISCARD: fmi3Status = 2;
pub const FMI3_ERROR: fmi3Status = 3;
pub const FMI3_FATAL: fmi3Status = 4;

pub type fmi3DependencyKind = c_uint;
pub type fmi3IntervalQualifier = c_uint;

/// The logger: not variadic in FMI 3.0 (the layer's [`Logger`](fmi2_export::Logger) calls it).
pub type fmi3LogMessageCallback = fmi2_export::logger::LogMessageCallback;
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

/// Status names as the standard spells them, for log messages.
pub fn status_name(status: fmi3Status) -> &'static str {
    match status {
        FMI3_OK => "fmi3OK",
        FMI3_WARNING => "fmi3Warning",
        FMI3_DISCARD => "fmi3Discard",
        FMI3_ERROR => "fmi3Error",
        FMI3_FATAL => "fmi3Fatal",
        _ => "unknown status",
    }
}
