//! The table's types as FMI 3.0 passes them (FMI 3.0 §2.4.7): Real rows are `Float64`,
//! Integer rows `Int32`, Boolean rows `Boolean` (C `bool`, one byte), and an Enumeration
//! row, an `i32` in the model, is read and written with `fmi3GetInt64`/`fmi3SetInt64`, as
//! the standard requires of every Enumeration. The range checks are the table's: a value
//! outside an Enumeration's items is refused before it is narrowed to the model's `i32`.

use fmi2_export::VarType;
use std::convert::identity;

/// `fmi3Float64` on a Real row.
pub enum Float64Kind {}
/// `fmi3Int32` on an Integer row (not an Enumeration: that one is Int64 here).
pub enum Int32Kind {}
/// `fmi3Int64` on an Enumeration row.
pub enum Int64Kind {}
/// `fmi3Boolean` on a Boolean row.
pub enum BooleanKind {}

/// A table type's FMI 3.0 name.
pub fn type_name(var_type: VarType) -> &'static str {
    match var_type {
        VarType::Real => "Float64",
        VarType::Integer => "Int32",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
        VarType::Enumeration => "Enumeration",
    }
}

/// Booleans have no range: every one passes the range checks as 0.
fn no_range(_: bool) -> f64 {
    0.0
}

/// An Int64 value the range check has accepted for an Enumeration, whose items are numbered
/// from 1 within `i32`; the fallback is never reached.
fn narrow(value: i64) -> i32 {
    i32::try_from(value).unwrap_or(i32::MIN)
}

/// An Int64 as a number for the range checks (exact within an Enumeration's range).
fn int64_number(value: i64) -> f64 {
    value as f64
}

/// A kind of this layer: the table type it carries is exactly its own (no FMI 2.0 wire
/// type), and messages name types as FMI 3.0 does.
macro_rules! fmi3_kind {
    ($($arguments:tt)*) => {
        fmi2_export::value_kind!($($arguments)*,
            fn carries(var_type: VarType) -> bool { var_type == Self::TYPE },
            fn type_name(var_type: VarType) -> &'static str { type_name(var_type) });
    };
}

fmi3_kind!(Float64Kind, Real, Real, "Float64", 0, f64, to_c: identity, from_c: identity, number: identity);
fmi3_kind!(Int32Kind, Integer, Integer, "Int32", 1, i32, to_c: identity, from_c: identity, number: f64::from);
fmi3_kind!(BooleanKind, Boolean, Boolean, "Boolean", 2, bool, to_c: identity, from_c: identity, number: no_range);
fmi3_kind!(Int64Kind, Integer, Enumeration, "Int64", 3, i64, to_c: i64::from, from_c: narrow, number: int64_number);
