//! The BalancingRobot FMU as FMI 3.0 Co-Simulation: the model crate `balancing-robot` (variable table and
//! equations, the same as the FMI 2.0 FMU's) behind the FMI 3.0 export layer. `cargo xtask
//! package` packs this library into `target/fmu/fmi3/`.

fmi3_export::export_fmu!(balancing_robot::BalancingRobot, balancing_robot::DOCUMENTATION);
