//! The robot's design tool (`cargo robot design`, `robot analyze`): the plant's own
//! equations linearised at upright for the given parameters, LQR gains (through the
//! controller crate's Riccati solvers and ZOH), the check of each law in the loop as it is sampled, the gains as a parameter
//! file that `cosim run --params` applies; and the analysis of a loop of given gains (poles,
//! margins, Bode and Nyquist). Robot-specific, so apart from the generic master.

pub mod analysis;
pub mod analyze;
pub mod design;
pub mod loop_plot;
pub mod output;
pub mod setup;
