//! The BalancingRobot FMU: the model crate `balancing-robot` (variable table and equations) behind the shared
//! FMI 2.0 export layer. `cargo xtask package` packs this library.

fmi2_export::export_fmu!(balancing_robot::BalancingRobot, balancing_robot::DOCUMENTATION);
