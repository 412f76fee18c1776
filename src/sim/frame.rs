//! [`Frame`]: an immutable view of one control step, handed to sinks (the
//! trace writer, the summary, later the renderer). Sinks never feed back
//! into the simulation.

use std::sync::Arc;

use crate::control::{FieldTerms, Object, TaskState};
use crate::geometry::Proximity;
use crate::human::{Body, MotionSample};
use crate::math::{DAffine3, DVec3};
use crate::perception::{Observation, PerceivedCoworker};
use crate::safety::SsmState;

/// The robot–co-worker separation on the co-worker's **true** body, at
/// the step's start: what safety is judged on (the summary's distances
/// and ISO/TS 15066 figures). Without sensors the controller acts on
/// the same numbers; with sensors it acts on [`Frame::proximity`], the
/// perceived ones, and never sees these.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundTruth {
    /// The closest pair between the robot and the true body.
    pub proximity: Proximity,
    /// SSM judged on the true distance (`scale` is 1: the gate acts on
    /// what is perceived).
    pub ssm: SsmState,
    /// The co-worker `proximity` is to (index in the scenario's order).
    pub coworker: usize,
}

/// What perception gave a step (cells with sensors only).
#[derive(Debug, Clone, PartialEq)]
pub struct PerceptionFrame {
    /// The co-worker as the controller saw it: the newest observations
    /// fused, or under the `unseen` policy the last that saw it.
    pub coworker: Arc<PerceivedCoworker>,
    /// Growth of every point and part under the `grow` policy (m).
    pub grown: f64,
    /// Whether the newest fusion saw the co-worker.
    pub seen: bool,
    /// Whether the `stop` policy held the robot.
    pub stop: bool,
    /// Time since the newest capture fused (s); `None` before any.
    pub age: Option<f64>,
    /// Points in the newest fusion.
    pub points: usize,
    /// The newest observation of each sensor that delivered one, in sensor
    /// order (what the renderer colours by sensor).
    pub observations: Arc<[Arc<Observation>]>,
}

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
    /// Every co-worker's body, in the scenario's order.
    pub bodies: &'a [Body],
    /// Every co-worker's motion sample.
    pub motions: &'a [MotionSample],
    /// d_min to each co-worker's true body (m).
    pub distances: &'a [f64],
    /// The closest robot–co-worker pair the controller acted on: on the
    /// perceived co-worker in a cell with sensors, else on the true body.
    pub proximity: Proximity,
    /// The separation on the true body (equal to `proximity` and `ssm`
    /// without sensors).
    pub truth: GroundTruth,
    /// What perception gave the step (`None` without sensors).
    pub perception: Option<&'a PerceptionFrame>,
    /// The robot's clearance to the fixed cell (m) and the link nearest it;
    /// `None` without fixtures (see `Sensed::fixture`).
    pub fixture: Option<(f64, crate::robot::LinkId)>,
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
    /// ISO/TS 15066 speed and separation monitoring of this step, on the
    /// distance the controller acted on (see `truth` for the true one).
    pub ssm: SsmState,
}

impl Frame<'_> {
    /// A copy that owns its data, to hand to another thread.
    pub fn to_owned_frame(&self) -> OwnedFrame {
        OwnedFrame {
            step: self.step,
            time: self.time,
            q: self.q.to_vec(),
            qd: self.qd.to_vec(),
            link_poses: self.link_poses.to_vec(),
            tcp: self.tcp,
            tcp_velocity: self.tcp_velocity,
            goal: self.goal,
            bodies: self.bodies.to_vec(),
            motions: self.motions.to_vec(),
            distances: self.distances.to_vec(),
            proximity: self.proximity,
            truth: self.truth,
            perception: self.perception.cloned(),
            fixture: self.fixture,
            terms: self.terms,
            state: self.state,
            cycles: self.cycles,
            objects: self.objects.to_vec(),
            speed_scale: self.speed_scale,
            d0: self.d0,
            ssm: self.ssm,
        }
    }
}

/// A [`Frame`] that owns its data ([`Frame::to_owned_frame`]); the same
/// fields, viewed again as a [`Frame`] by [`OwnedFrame::view`].
#[derive(Debug, Clone)]
pub struct OwnedFrame {
    step: u64,
    time: f64,
    q: Vec<f64>,
    qd: Vec<f64>,
    link_poses: Vec<DAffine3>,
    tcp: DVec3,
    tcp_velocity: DVec3,
    goal: DVec3,
    bodies: Vec<Body>,
    motions: Vec<MotionSample>,
    distances: Vec<f64>,
    proximity: Proximity,
    truth: GroundTruth,
    perception: Option<PerceptionFrame>,
    fixture: Option<(f64, crate::robot::LinkId)>,
    terms: FieldTerms,
    state: TaskState,
    cycles: u32,
    objects: Vec<Option<Object>>,
    speed_scale: f64,
    d0: f64,
    ssm: SsmState,
}

impl OwnedFrame {
    /// The frame this was copied from.
    pub fn view(&self) -> Frame<'_> {
        Frame {
            step: self.step,
            time: self.time,
            q: &self.q,
            qd: &self.qd,
            link_poses: &self.link_poses,
            tcp: self.tcp,
            tcp_velocity: self.tcp_velocity,
            goal: self.goal,
            bodies: &self.bodies,
            motions: &self.motions,
            distances: &self.distances,
            proximity: self.proximity,
            truth: self.truth,
            perception: self.perception.as_ref(),
            fixture: self.fixture,
            terms: self.terms,
            state: self.state,
            cycles: self.cycles,
            objects: &self.objects,
            speed_scale: self.speed_scale,
            d0: self.d0,
            ssm: self.ssm,
        }
    }
}

/// Something that consumes frames (a trace file, a summary, a renderer).
pub trait FrameSink {
    /// The error a sink may report.
    type Error;
    /// Consume one frame.
    fn record(&mut self, frame: &Frame<'_>) -> Result<(), Self::Error>;
}
