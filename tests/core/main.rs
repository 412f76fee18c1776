//! The library without a GPU or the binary: kinematics and Jacobians,
//! distances, SSM, scenarios and robots, perception, determinism and the stored trace
//! digests, the controller seam and the layers of `src/`.
//!
//! One test binary per family: each links the whole library (wgpu and
//! plotters included), so fewer binaries link faster.

#[path = "../common/mod.rs"]
mod common;

mod controller;
mod coworkers;
mod determinism;
mod digests;
mod distance;
mod kinematics;
mod layers;
mod perception;
mod real_mesh;
mod safety;
mod scenario_errors;
mod urdf;
