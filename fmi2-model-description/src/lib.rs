//! FMI 2.0 `modelDescription.xml` as typed values, read and written by one crate; FMI 3.0
//! descriptions are read into the same values ([`ModelDescription::parse_fmi3`]), so the
//! master handles one shape of description whichever version an FMU implements.
//!
//! The export layer builds a [`ModelDescription`] from its variable table and writes it
//! with [`ModelDescription::to_xml`]; the master, the test caller and the packager read
//! one with [`ModelDescription::parse`]. Only roxmltree underneath: no bindgen, no `fmi`
//! crate, so whoever only needs the file format builds in seconds.

mod description;
mod enums;
mod read;
mod read_fmi3;
mod write;

pub use description::{
    Clock, CoSimulationCaps, DefaultExperiment, EnumerationItem, LogCategory, ModelDescription, ModelExchange,
    ModelStructure, ScalarVariable, SimpleType, Unit, Unknown, UnsupportedVariable,
};
pub use enums::{Causality, Initial, VarType, Variability};
pub use read::{ParseError, at_node, parse_xml};
pub use write::{escape, format_real};
