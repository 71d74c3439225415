//! The PDController FMU: the model crate `pd-controller` (variable table and equations) behind the shared
//! FMI 2.0 export layer. `cargo xtask package` packs this library.

fmi2_export::export_fmu!(pd_controller::PdController, pd_controller::DOCUMENTATION);
