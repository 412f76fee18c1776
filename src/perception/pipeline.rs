//! The perception pipeline of a step:
//!
//! ```text
//! schedule (rate) ─▶ capture at step k_c (true poses) ─▶ queue until k_c + latency
//!   ─▶ newest observation per sensor ─▶ fused ─▶ perceived co-worker
//!   ─▶ nothing seen? the `unseen` policy (hold_last | grow | stop)
//! ```
//!
//! [`Perception`] is the fixed part (in the cell model), [`PerceptionState`]
//! the changing part (in the cell state: queues and the newest
//! observations, shared by `Arc` between copies of a state), and
//! [`PerceptionScratch`] the buffers (images, casters).

use std::collections::VecDeque;
use std::sync::Arc;

use rayon::prelude::*;

use super::camera::{Background, Caster, DepthImage};
use super::capture::{self, DepthScratch, Filters, Truth};
use super::perceived::{Observation, PerceivedCoworker};
use super::sensor::{Schedule, Sensor, SensorKind};
use crate::geometry::{Capsule, Obb};
use crate::human::Body;
use crate::math::{DAffine3, DVec3};

/// What the controller is given while nothing of the co-worker is
/// perceived (before the first observation too).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Unseen {
    /// The last perception that saw the co-worker, as it was.
    #[default]
    HoldLast,
    /// The last perception that saw the co-worker, every point and part
    /// grown by v_h × the time since its capture (v_h:
    /// `safety.human_speed`): where the co-worker may have got to.
    Grow,
    /// A protective stop: the robot is commanded to rest (braking within
    /// its limits) until the co-worker is seen again.
    Stop,
}

/// A cell's sensors and what their pipeline needs, fixed for a run.
#[derive(Debug, Clone)]
pub struct Perception {
    sensors: Vec<Sensor>,
    schedules: Vec<Schedule>,
    /// Per sensor: for a fixed depth camera, what it sees of the fixed
    /// cell.
    backgrounds: Vec<Option<Arc<Background>>>,
    fixtures: Vec<Obb>,
    filters: Filters,
    unseen: Unseen,
    human_speed: f64,
    dt: f64,
}

impl Perception {
    /// The pipeline of `sensors` in a cell of `fixtures`, at control
    /// period `dt` (s), depth points filtered by `filters`; `unseen`
    /// applies when nothing is perceived, `human_speed` (m/s) for its
    /// growth.
    pub fn new(
        sensors: Vec<Sensor>,
        fixtures: Vec<Obb>,
        filters: Filters,
        unseen: Unseen,
        human_speed: f64,
        dt: f64,
    ) -> Self {
        let schedules = sensors.iter().map(|s| Schedule::new(s, dt)).collect();
        let mut caster = Caster::default();
        let statics: Vec<_> = fixtures.iter().map(|b| super::camera::Primitive::Box(*b)).collect();
        let backgrounds = sensors
            .iter()
            .map(|s| match (&s.kind, &s.mount) {
                (SensorKind::Depth(d), super::sensor::Mount::Fixed(pose)) => {
                    Some(Arc::new(caster.background(&d.intrinsics, pose, &statics)))
                }
                _ => None,
            })
            .collect();
        Self { sensors, schedules, backgrounds, fixtures, filters, unseen, human_speed, dt }
    }

    /// The sensors.
    pub fn sensors(&self) -> &[Sensor] {
        &self.sensors
    }

    /// Each sensor's schedule in steps.
    pub fn schedules(&self) -> &[Schedule] {
        &self.schedules
    }

    /// The fixed cell's boxes.
    pub fn fixtures(&self) -> &[Obb] {
        &self.fixtures
    }

    /// How depth points are filtered.
    pub fn filters(&self) -> &Filters {
        &self.filters
    }

    /// The policy while nothing is seen.
    pub fn unseen(&self) -> Unseen {
        self.unseen
    }
}

/// Perception's part of a cell's state.
#[derive(Debug, Clone)]
pub struct PerceptionState {
    /// Per sensor, the index of its next capture.
    next: Vec<u64>,
    /// Captures on their way, by step of delivery (then sensor).
    pending: VecDeque<(u64, Arc<Observation>)>,
    /// Per sensor, its newest delivered observation.
    latest: Vec<Option<Arc<Observation>>>,
    /// The same, without the sensors that delivered none yet (shared with
    /// the frames until the next delivery).
    delivered: Arc<[Arc<Observation>]>,
    /// The newest observations fused.
    fused: Arc<PerceivedCoworker>,
    /// The newest fusion that saw the co-worker.
    last_seen: Option<Arc<PerceivedCoworker>>,
    /// The centroid of the newest two fusions that saw the co-worker, with
    /// their capture steps: the co-worker's perceived velocity.
    centroids: [Option<(u64, DVec3)>; 2],
}

impl PerceptionState {
    /// Nothing captured yet.
    pub fn new(p: &Perception) -> Self {
        Self {
            next: vec![0; p.sensors.len()],
            pending: VecDeque::new(),
            latest: vec![None; p.sensors.len()],
            delivered: Arc::new([]),
            fused: Arc::new(PerceivedCoworker::default()),
            last_seen: None,
            centroids: [None; 2],
        }
    }
}

/// One sensor's buffers: its caster and its last depth image.
#[derive(Debug, Clone)]
struct SensorSlot {
    depth: DepthScratch,
    image: DepthImage,
    /// The capture index the image holds when the sensor captured in the
    /// last step.
    captured: Option<u64>,
    /// The capture due at this step, if any.
    due: Option<u64>,
}

impl Default for SensorSlot {
    fn default() -> Self {
        Self { depth: DepthScratch::default(), image: DepthImage::new(0, 0), captured: None, due: None }
    }
}

/// Buffers of the pipeline: per sensor, its caster and depth image.
#[derive(Debug, Clone, Default)]
pub struct PerceptionScratch {
    slots: Vec<SensorSlot>,
}

impl PerceptionScratch {
    /// The depth images the last step captured: (sensor, capture index,
    /// image).
    pub fn captures(&self) -> impl Iterator<Item = (usize, u64, &DepthImage)> {
        self.slots.iter().enumerate().filter_map(|(i, s)| s.captured.map(|m| (i, m, &s.image)))
    }
}

/// Capture `m` of sensor `i` at step `k`.
fn capture_one(
    p: &Perception,
    i: usize,
    m: u64,
    k: u64,
    link_poses: &[DAffine3],
    truth: &Truth<'_>,
    slot: &mut SensorSlot,
) -> Observation {
    let sensor = &p.sensors[i];
    let pose = sensor.mount.pose(link_poses);
    let mut observation = Observation { sensor: i, captured: k, pose, cloud: Default::default(), parts: Vec::new() };
    match &sensor.kind {
        SensorKind::Depth(camera) => {
            let background = p.backgrounds[i].as_deref();
            observation.cloud = capture::depth(
                camera,
                &pose,
                background,
                truth,
                &p.filters,
                sensor.seed,
                m,
                &mut slot.depth,
                &mut slot.image,
            );
            slot.captured = Some(m);
        }
        SensorKind::Skeleton(tracker) => {
            capture::skeleton(tracker, &pose, truth, sensor.seed, m, &mut observation.parts);
        }
    }
    observation
}

/// What perception gives the step.
#[derive(Debug, Clone)]
pub struct Percept {
    /// The co-worker as the controller sees it (the fusion, or under the
    /// `unseen` policy the last that saw it).
    pub coworker: Arc<PerceivedCoworker>,
    /// Growth of every point and part (m; the `grow` policy).
    pub grown: f64,
    /// Whether the newest fusion sees the co-worker.
    pub seen: bool,
    /// Whether the `stop` policy holds the robot.
    pub stop: bool,
    /// Time since the newest capture fused (s); `None` before any.
    pub age: Option<f64>,
    /// The newest observation of each sensor that delivered one, in sensor
    /// order: what was fused, sensor by sensor.
    pub observations: Arc<[Arc<Observation>]>,
    /// Points in the newest fusion.
    pub points: usize,
    /// The co-worker's floor velocity from the centroids of the last two
    /// fusions that saw it (m/s; zero until there are two).
    pub velocity: DVec3,
}

/// Step `k` of perception: capture what is due (the robot's capsules
/// `robot` and the co-workers' `bodies` at t_k, true, with the links at
/// `link_poses`), deliver what has arrived, fuse, and apply the policy.
pub fn update(
    p: &Perception,
    state: &mut PerceptionState,
    scratch: &mut PerceptionScratch,
    k: u64,
    link_poses: &[DAffine3],
    robot: &[Capsule],
    bodies: &[Body],
) -> Percept {
    let n = p.sensors.len();
    scratch.slots.resize_with(n, Default::default);
    let truth = Truth { robot, bodies, fixtures: &p.fixtures };
    // The sensors due now capture in parallel (each into its own buffers),
    // and queue in sensor order: the same whatever the threads.
    let mut captures = 0;
    for (i, slot) in scratch.slots.iter_mut().enumerate() {
        let m = state.next[i];
        slot.captured = None;
        slot.due = (p.schedules[i].capture_step(m) == k).then_some(m);
        if slot.due.is_some() {
            state.next[i] = m + 1;
            captures += 1;
        }
    }
    let capture =
        |(i, slot): (usize, &mut SensorSlot)| slot.due.map(|m| capture_one(p, i, m, k, link_poses, &truth, slot));
    let observations: Vec<Observation> = match captures {
        0 => Vec::new(),
        // (One capture: no pool to wake.)
        1 => scratch.slots.iter_mut().enumerate().filter_map(capture).collect(),
        _ => scratch.slots.par_iter_mut().enumerate().filter_map(capture).collect(),
    };
    for observation in observations {
        let i = observation.sensor;
        let at_step = k + p.schedules[i].latency;
        // Keep the queue ordered by delivery, then sensor.
        let at = state.pending.partition_point(|(d, o)| (*d, o.sensor) <= (at_step, i));
        state.pending.insert(at, (at_step, Arc::new(observation)));
    }
    let mut delivered = false;
    while state.pending.front().is_some_and(|(d, _)| *d <= k) {
        if let Some((_, o)) = state.pending.pop_front() {
            let i = o.sensor;
            state.latest[i] = Some(o);
            delivered = true;
        }
    }
    if delivered {
        state.delivered = state.latest.iter().flatten().cloned().collect();
        let fused = PerceivedCoworker::fuse(state.latest.iter().flatten());
        if let (Some(c), Some(step)) = (fused.centroid(), fused.captured)
            && state.centroids[1].is_none_or(|(s, _)| s != step)
        {
            state.centroids = [state.centroids[1], Some((step, c))];
        }
        state.fused = Arc::new(fused);
        if !state.fused.is_empty() {
            state.last_seen = Some(Arc::clone(&state.fused));
        }
    }
    let t = k as f64 * p.dt;
    let age = state.fused.captured.map(|c| t - c as f64 * p.dt);
    let seen = !state.fused.is_empty();
    let velocity = match state.centroids {
        [Some((s0, c0)), Some((s1, c1))] if s1 > s0 => {
            let v = (c1 - c0) / ((s1 - s0) as f64 * p.dt);
            DVec3::new(v.x, v.y, 0.0)
        }
        _ => DVec3::ZERO,
    };
    let (coworker, grown) = match (&state.last_seen, seen) {
        (_, true) | (None, false) => (Arc::clone(&state.fused), 0.0),
        (Some(last), false) => {
            let grown = match p.unseen {
                Unseen::Grow => last.captured.map_or(0.0, |c| p.human_speed * (t - c as f64 * p.dt)),
                _ => 0.0,
            };
            (Arc::clone(last), grown)
        }
    };
    Percept {
        coworker,
        grown,
        seen,
        stop: !seen && p.unseen == Unseen::Stop,
        age,
        observations: Arc::clone(&state.delivered),
        points: state.fused.cloud.len(),
        velocity,
    }
}
