//! `BalancingRobot`: the self-balancing robot of Aubakir, Kappassov, Saudabayev and
//! Shintemirov ("Practical implementation of a self-balancing robot using infrared
//! sensors") as an FMI 2.0 Co-Simulation FMU.
//!
//! The equations are in [`dynamics`] (cart-pendulum), [`drive`] (motors and backlash) and
//! [`sensors`] (IR rangefinders, encoders, noise); [`model`] holds the variable table and
//! the solver loop; the FMI functions come from the shared `fmi2-export` layer.

pub mod drive;
pub mod dynamics;
pub mod model;
pub mod sensors;

pub use model::Plant;

fmi2_export::export_fmu!(Plant, include_str!("documentation.html"));
