//! The clocked PDController FMU (FMI 3.0 Co-Simulation with Event Mode): the model crate
//! `pd-controller` as [`fmi2_export::Clocked`], whose samples run at the ticks of the input
//! clock `sample` instead of inside `fmi3DoStep`. `cargo xtask package` packs this library
//! into `target/fmu/fmi3/clocked/` (docs/fmi3.md, "The clocked controller").

fmi3_export::export_fmu!(
    fmi2_export::Clocked<pd_controller::PdController>,
    pd_controller::DOCUMENTATION
);
