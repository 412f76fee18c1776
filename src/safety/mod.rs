//! Safety analysis beyond the paper.
//!
//! * [`ssm`]: ISO/TS 15066 speed and separation monitoring: the protective
//!   separation distance S_p of every step and the margin d_min − S_p.
//!
//! Everything here reads the state of a step and never changes it; the
//! `ssm_scaling` strategy (in `sim::world`) is the one place the margin
//! feeds back, and only when a scenario asks for it.

pub mod ssm;

pub use ssm::{SsmParams, SsmState, protective_distance};
