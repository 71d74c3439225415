//! `BalancingRobot`: the self-balancing robot of Aubakir, Kappassov, Saudabayev and
//! Shintemirov ("Practical implementation of a self-balancing robot using infrared
//! sensors") as an FMI 2.0 Co-Simulation FMU.
//!
//! The equations live in the `robot-physics` crate (cart-pendulum, motors and backlash, IR
//! rangefinders, encoders, noise), re-exported here; [`model`] holds the variable table and
//! the solver loop; the FMI functions come from the shared `fmi2-export` layer.

pub mod model;

pub use robot_physics::{drive, dynamics, robot, sensors};

pub use model::BalancingRobot;

fmi2_export::export_fmu!(BalancingRobot, include_str!("documentation.html"));
