//! The derivation of the default gains (docs/controller.md).
