//! [`Frame`]: an immutable view of one control step, handed to sinks (the
//! trace writer, the summary, later the renderer). Sinks never feed back
//! into the simulation.

use crate::control::{FieldTerms, Object, TaskState};
use crate::geometry::Proximity;
use crate::human::{Body, MotionSample};
use crate::math::{DAffine3, DVec3};
use crate::safety::SsmState;

/// The state at step `k` (time `t = k · dt`) and the command applied from
/// `t` to `t + dt`. All positions in the world (robot base) frame, m; joint
/// values in rad or m.
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    /// Step index k.
    pub step: u64,
    /// Time t = k · dt (s).
    pub time: f64,
    /// Joint positions q_k.
    pub q: &'a [f64],
    /// Joint velocities q̇_k applied over the step (after limits).
    pub qd: &'a [f64],
    /// Pose of every link at q_k, indexed by `LinkId`.
    pub link_poses: &'a [DAffine3],
    /// TCP position (m).
    pub tcp: DVec3,
    /// TCP linear velocity J(q_k) q̇_k (m/s).
    pub tcp_velocity: DVec3,
    /// The attraction goal p_goal (m).
    pub goal: DVec3,
    /// The co-worker's body.
    pub body: &'a Body,
    /// The co-worker's motion sample.
    pub motion: MotionSample,
    /// Closest robot–co-worker pair.
    pub proximity: Proximity,
    /// Controller terms.
    pub terms: FieldTerms,
    /// Task state reported for this step.
    pub state: TaskState,
    /// Completed pick-and-place cycles so far.
    pub cycles: u32,
    /// Objects in the cell.
    pub objects: &'a [Option<Object>],
    /// Speed-limit scale factor applied to q̇ (1 = unscaled).
    pub speed_scale: f64,
    /// The repulsion activation distance d0 in effect (m).
    pub d0: f64,
    /// ISO/TS 15066 speed and separation monitoring of this step.
    pub ssm: SsmState,
}

/// Something that consumes frames (a trace file, a summary, a renderer).
pub trait FrameSink {
    /// The error a sink may report.
    type Error;
    /// Consume one frame.
    fn record(&mut self, frame: &Frame<'_>) -> Result<(), Self::Error>;
}
