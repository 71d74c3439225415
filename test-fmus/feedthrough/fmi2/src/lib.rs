//! The Feedthrough test FMU: the model crate `test-feedthrough` (variable table and equations) behind the shared
//! FMI 2.0 export layer. `cargo xtask package` packs this library.

fmi2_export::export_fmu!(test_feedthrough::Feedthrough, test_feedthrough::DOCUMENTATION);
