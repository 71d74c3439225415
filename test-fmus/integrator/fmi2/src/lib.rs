//! The Integrator test FMU: the model crate `test-integrator` (variable table and equations) behind the shared
//! FMI 2.0 export layer. `cargo xtask package` packs this library.

fmi2_export::export_fmu!(test_integrator::Integrator, test_integrator::DOCUMENTATION);
