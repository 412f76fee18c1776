//! # safecell
//!
//! A simulator for human–robot collision avoidance in industrial cells. It
//! reproduces Safeea & Neto, "Human-Robot Collision Avoidance for
//! Industrial Robots: A V-REP Based Solution": a 6-DOF FANUC M-710iC/50
//! keeps clear of a walking co-worker with a potential field (PI attraction
//! at the tool through damped least squares, repulsion at the robot point
//! closest to the human through that point's Jacobian).
//!
//! ## Data flow
//!
//! ```text
//! scenario.toml ─▶ Scenario ─▶ World ─▶ step() ─▶ Frame ─▶ sinks (trace.csv, summary.json, frames, video)
//!                                                   trace.csv ─▶ plots ─▶ report
//! ```
//!
//! * [`scenario`]: TOML schema, defaults, validation.
//! * [`robot`]: URDF / built-in robots, forward kinematics, Jacobians.
//! * [`human`]: capsule mannequin, walking gait, motions.
//! * [`geometry`]: capsules, collision shapes, minimum distance.
//! * [`control`]: potential field, DLS, joint limits, task state machine.
//! * [`perception`]: simulated depth cameras and body trackers, ray cast on
//!   the CPU; the co-worker as perceived.
//! * [`sim`]: the world, the fixed-step loop, frames, the summary.
//! * [`output`]: atomic files, the trace writer, PNG frames, ffmpeg video,
//!   image comparison.
//! * [`render`]: the offscreen wgpu renderer.
//! * [`recording`]: rendering a run (frame schedule, cameras, outputs).
//! * [`plots`]: figures from a trace.
//! * [`report`]: `safecell paper`, the report against the paper.
//! * [`safety`]: ISO/TS 15066 speed and separation monitoring.
//! * [`sweep`]: Monte Carlo sweeps, shards and their merge.
//! * [`runner`]: one scenario end to end.
//! * [`session`]: a world under interactive control (commands, pacing,
//!   history), used by the viewer and testable without a window.
//! * [`remote`]: `safecell serve`, CoppeliaSim's ZeroMQ remote API.
//! * `viewer` (cargo feature `viewer`, on by default): `safecell view`, the
//!   window with winit + egui.
//!
//! ## Conventions
//!
//! World frame = robot base frame, Z up; metres, seconds, radians; `f64`
//! everywhere. Time is `step × dt`. Same scenario ⇒ same trace, bit for bit.
//!
//! ## Limitations
//!
//! * On a machine without a GPU, rendering runs on Mesa's software
//!   rasterisers at about 15 frames/s for 1280×720 with 4× MSAA (lavapipe;
//!   12 on llvmpipe).
//! * Distances are between the robot and the co-worker only: the conveyors,
//!   the carried object and the robot itself (self-collision) are not
//!   obstacles.
//! * At the `exact` level, meshes are surfaces: a body part entirely inside
//!   a closed mesh is not detected as penetrating.
//! * Movable joints off the controlled chain are held at 0; mimic joints on
//!   the chain are rejected.
//! * Perception: the robot is cast, self-filtered and measured against
//!   the perceived co-worker with its enclosing capsules, whatever
//!   `controller.geometry` says; the remote API's and Python's reads
//!   between steps (`sim::sense`) give the true distance, not the
//!   perceived one the controller acts on; a sweep's runs share each
//!   sensor's noise seed (they differ by the co-worker's walk).

#![warn(missing_docs)]

pub mod control;
pub mod error;
pub mod falsify;
pub mod geometry;
pub mod human;
pub mod math;
pub mod output;
pub mod perception;
pub mod plots;
pub mod recording;
pub mod remote;
pub mod render;
pub mod report;
pub mod robot;
pub mod runner;
pub mod safety;
pub mod scenario;
pub mod session;
pub mod sim;
pub mod sweep;
#[cfg(feature = "viewer")]
pub mod viewer;
