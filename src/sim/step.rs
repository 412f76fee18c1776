//! One control step: `step(&model, &mut state, &mut scratch, source)`.
//!
//! The step is a pure function of the model, the state and the command
//! source: no wall clock, no globals, time is `k × dt`. In order, at
//! t = k·dt:
//!
//! 1. every co-worker's body at t (its motion; the first's detour);
//! 2. forward kinematics at q_k, the TCP and the tool's 6×n Jacobian;
//! 3. d_min: the closest robot–co-worker pair at the settings' geometry,
//!    over every co-worker (the nearest is [`GroundTruth::coworker`]);
//! 4. ISO/TS 15066 SSM: S_p from q̇_{k−1} at P_r (or every link's closest
//!    point); 3 and 4 are the ground truth ([`GroundTruth`]);
//! 5. in a cell with sensors, perception: captures due at k, deliveries,
//!    fusion, the `unseen` policy; d_min, P_r/P_o and SSM again on the
//!    perceived co-worker (on the robot's capsules), which is what the
//!    controller, the task and the gate act on from here. Without sensors
//!    they act on the truth, unchanged;
//! 6. the `ssm_scaling` gate's speed scale s;
//! 7. the task's goal, its clock scaled by s (paused in Avoid);
//! 8. the controller's command q̇_cmd ([`Controller::command`]), zero
//!    while the `stop` policy holds;
//! 9. the drive lag, then the joint limits (position, speed, acceleration)
//!    and the TCP's acceleration limit — after any controller;
//! 10. integration: q_{k+1} = clamp(q_k + q̇ dt) within the position limits.

use crate::control::{
    Controller, FieldController, FieldTerms, Limits, PotentialField, StepInputs, Strategy, TaskInput, TcpLimit, Tool,
    limit_joint_velocity, limit_tcp_acceleration,
};
use crate::geometry::{Coherence, DistanceQuery, GeometryLevel, Proximity};
use crate::human::{Body, Detour, MotionSample};
use crate::math::{DAffine3, DVec3, quat_of};
use crate::perception::{PerceivedQuery, PerceptionScratch};
use crate::robot::{KinematicState, RobotModel, frame_jacobian, point_jacobian};
use crate::safety::{SsmParams, SsmState, protective_distance};

use super::frame::{GroundTruth, PerceptionFrame};
use super::model::CellModel;
use super::state::CellState;

/// Who commands the joints this step.
pub enum CommandSource<'a> {
    /// safecell's own controller: the potential field with the strategy of
    /// the state's settings.
    Builtin,
    /// A controller of the caller's (an external program's commands, a
    /// controller under test).
    External(&'a mut dyn Controller),
    /// The built-in controller, with the joints that have `Some(q̇)` here
    /// commanded at that velocity instead (rad/s or m/s; one entry per
    /// actuated joint): a remote client commanding some joints.
    BuiltinExcept(&'a [Option<f64>]),
}

impl std::fmt::Debug for CommandSource<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CommandSource::Builtin => f.write_str("Builtin"),
            CommandSource::External(_) => f.write_str("External"),
            CommandSource::BuiltinExcept(o) => f.debug_tuple("BuiltinExcept").field(o).finish(),
        }
    }
}

/// What a step measures before it commands: the cell at t = k·dt with the
/// robot at q_k. [`sense`] computes it for a state without stepping (what a
/// remote client reads between steps); the step computes the same numbers,
/// bit for bit, for its frame.
#[derive(Debug, Clone)]
pub struct Sensed {
    /// Step index k.
    pub step: u64,
    /// t = k·dt (s).
    pub time: f64,
    /// Every link's pose at q_k (world).
    pub kin: KinematicState,
    /// Every co-worker's body at t, in the scenario's order.
    pub bodies: Vec<Body>,
    /// Every co-worker's motion at t.
    pub motions: Vec<MotionSample>,
    /// d_min to each co-worker's true body at the settings' geometry (m).
    pub distances: Vec<f64>,
    /// The tool link's pose (world).
    pub tool_pose: DAffine3,
    /// The TCP (world, m).
    pub tcp: DVec3,
    /// Linear columns of the tool's 6×n Jacobian at the TCP (world).
    pub tool_linear: Vec<DVec3>,
    /// Angular columns of the tool's Jacobian (world).
    pub tool_angular: Vec<DVec3>,
    /// The closest robot–co-worker pair at the settings' geometry.
    pub proximity: Proximity,
    /// ISO/TS 15066 monitoring from q̇_{k−1} (`scale` is 1: the gate is
    /// the step's).
    pub ssm: SsmState,
    /// The separation on the true body. Equal to `proximity` and `ssm`
    /// unless the step replaced those by the perceived ones.
    pub truth: GroundTruth,
    /// The robot's clearance to the fixed cell: the smallest distance from
    /// the enclosing capsules of its moving links to the conveyors' and
    /// tables' boxes (m, 0 at contact) and the link of that capsule;
    /// `None` in a cell without fixtures.
    pub fixture: Option<(f64, crate::robot::LinkId)>,
}

impl Sensed {
    /// The cell at the start of a run of `model` (its initial state).
    pub fn new(model: &CellModel) -> Self {
        let robot = model.robot();
        let n = robot.dof();
        // Nothing measured yet: no co-worker near, S_p 0.
        let proximity = Proximity {
            distance: f64::INFINITY,
            robot_point: DVec3::ZERO,
            human_point: DVec3::ZERO,
            direction: DVec3::X,
            link: robot.base(),
            part: Some(crate::human::BodyPart::ALL[0]),
            element: 0,
        };
        let people = model.humans().len();
        let ssm = SsmState { s_p: 0.0, margin: f64::INFINITY, robot_speed: 0.0, stop_time: 0.0, scale: 1.0 };
        let mut out = Self {
            step: 0,
            time: 0.0,
            kin: KinematicState::new(robot),
            bodies: vec![Body::empty(); people],
            motions: model.humans().iter().map(|h| h.sample(None, 0.0)).collect(),
            distances: vec![f64::INFINITY; people],
            tool_pose: DAffine3::IDENTITY,
            tcp: DVec3::ZERO,
            tool_linear: vec![DVec3::ZERO; n],
            tool_angular: vec![DVec3::ZERO; n],
            proximity,
            ssm,
            truth: GroundTruth { proximity, ssm, coworker: 0 },
            fixture: None,
        };
        let rest = vec![0.0; n];
        let inputs = SenseInputs {
            step: 0,
            q: model.home_q(),
            qd_prev: &rest,
            detour: None,
            geometry: model.initial_settings().geometry,
        };
        sense_into(model, &inputs, &mut Scratch::new(model), &mut out);
        out
    }
}

/// The cell as the next step of `state` will measure it (see [`Sensed`]).
pub fn sense(model: &CellModel, state: &CellState, scratch: &mut Scratch, out: &mut Sensed) {
    let inputs = SenseInputs {
        step: state.step,
        q: &state.q,
        qd_prev: &state.qd_prev,
        detour: state.detour.as_ref(),
        geometry: state.settings.geometry,
    };
    sense_into(model, &inputs, scratch, out);
}

/// What of the state the first stages of a step read.
struct SenseInputs<'a> {
    step: u64,
    q: &'a [f64],
    qd_prev: &'a [f64],
    detour: Option<&'a Detour>,
    geometry: GeometryLevel,
}

/// Stages 1–4 of the step, but the gate.
fn sense_into(model: &CellModel, s: &SenseInputs<'_>, scratch: &mut Scratch, out: &mut Sensed) {
    let robot = model.robot();
    let geometry = model.geometry();
    out.step = s.step;
    out.time = s.step as f64 * model.dt();
    // (A scratch made for another model still poses every co-worker.)
    scratch.poses.resize_with(model.humans().len(), Default::default);
    let people = model.humans().iter().zip(out.bodies.iter_mut()).zip(scratch.poses.iter_mut());
    for (i, ((h, body), memo)) in people.enumerate() {
        out.motions[i] = h.pose_at_memo(if i == 0 { s.detour } else { None }, out.time, memo, body);
    }
    crate::robot::forward_kinematics(robot, s.q, &mut out.kin);
    let (tool_link, tcp_offset) = model.tool();
    out.tool_pose = *out.kin.link_pose(tool_link);
    out.tcp = out.tool_pose.transform_point3(tcp_offset);
    frame_jacobian(robot, &out.kin, tool_link, out.tcp, &mut out.tool_linear, &mut out.tool_angular);
    scratch.distance.set_level(s.geometry);
    // The nearest co-worker (the first of equals).
    let mut nearest = 0;
    let (distances, proximity) = (&mut out.distances, &mut out.proximity);
    let poses = out.kin.link_poses();
    scratch.distance.min_distances_coherent(geometry, poses, &out.bodies, &mut scratch.coherence, |i, p| {
        distances[i] = p.distance;
        if i == 0 || p.distance < proximity.distance {
            *proximity = p;
            nearest = i;
        }
    });
    // Safety: S_p from the speeds the robot moves at now.
    let ssm = model.ssm_params();
    out.ssm = monitor(robot, ssm, s.qd_prev, &mut scratch.pr_jacobian, &out.kin, &out.proximity);
    if ssm.every_link {
        scratch.monitored.clear();
        for body in &out.bodies {
            scratch.distance.per_link(geometry, out.kin.link_poses(), body, f64::INFINITY, &mut scratch.monitored);
        }
        for p in &scratch.monitored {
            let m = monitor(robot, ssm, s.qd_prev, &mut scratch.pr_jacobian, &out.kin, p);
            if m.margin < out.ssm.margin {
                out.ssm = m;
            }
        }
    }
    out.truth = GroundTruth { proximity: out.proximity, ssm: out.ssm, coworker: nearest };
    out.fixture = (!model.fixtures().is_empty()).then(|| {
        let elements = geometry.elements();
        // The moving elements' capsules as the distance query placed them.
        let placed = scratch.distance.placed();
        scratch.fixture_capsules.clear();
        scratch.fixture_capsules.extend(model.moving_elements().iter().map(|i| placed[*i]));
        let (d, k) =
            crate::geometry::clearance(&scratch.fixture_capsules, model.fixtures(), &mut scratch.fixture_cache);
        (d, model.moving_elements().get(k).map_or(robot.base(), |i| elements[*i].link))
    });
}

/// Buffers a step reuses, so that it allocates nothing. Holds no state:
/// it can be dropped and made again between any two steps.
#[derive(Debug, Clone)]
pub struct Scratch {
    distance: DistanceQuery,
    /// The bounds the step's distance queries carry.
    coherence: Coherence,
    field: PotentialField,
    pr_jacobian: Vec<DVec3>,
    /// The closest pair of every link, for the `every_link` monitor.
    monitored: Vec<Proximity>,
    /// The closest pair of every link within the controller's cutoff.
    per_link: Vec<Proximity>,
    repulsors: Vec<Proximity>,
    /// The robot's distance to the perceived co-worker.
    perceived: PerceivedQuery,
    /// Perception's images and casters.
    perception: PerceptionScratch,
    /// The moving links' capsules, for the fixture clearance.
    fixture_capsules: Vec<crate::geometry::Capsule>,
    /// Its bounds from the last step (a speed-up only: the clearance is
    /// exact without them).
    fixture_cache: crate::geometry::ClearanceCache,
    /// Each co-worker's last posture (a speed-up only: the same bodies
    /// without it).
    poses: Vec<crate::human::gait::PoseMemo>,
}

impl Scratch {
    /// The depth images the last step captured: (sensor index, capture
    /// index, image); for the `frames/SENSOR/` sink.
    pub fn captures(&self) -> impl Iterator<Item = (usize, u64, &crate::perception::DepthImage)> {
        self.perception.captures()
    }

    /// Buffers for `model`.
    pub fn new(model: &CellModel) -> Self {
        let n = model.robot().dof();
        Self {
            distance: DistanceQuery::new(model.geometry(), model.initial_settings().geometry),
            coherence: Coherence::default(),
            field: PotentialField::new(n),
            pr_jacobian: vec![DVec3::ZERO; n],
            monitored: Vec::new(),
            per_link: Vec::new(),
            repulsors: Vec::new(),
            perceived: PerceivedQuery::new(model.geometry()),
            perception: PerceptionScratch::default(),
            fixture_capsules: Vec::with_capacity(model.moving_elements().len()),
            fixture_cache: Default::default(),
            poses: vec![Default::default(); model.humans().len()],
        }
    }
}

/// Advance `state` by one control step: observe the cell at t = k·dt,
/// command, limit and integrate to k + 1. Afterwards
/// [`CellState::frame`] shows step k.
pub fn step(model: &CellModel, state: &mut CellState, scratch: &mut Scratch, source: CommandSource<'_>) {
    let robot = model.robot();
    let geometry = model.geometry();
    let dt = model.dt();
    let k = state.step;
    let t = k as f64 * dt;
    let settings = state.settings;
    let obs = &mut state.last;
    obs.q.copy_from_slice(&state.q);
    let inputs = SenseInputs {
        step: k,
        q: &state.q,
        qd_prev: &state.qd_prev,
        detour: state.detour.as_ref(),
        geometry: settings.geometry,
    };
    sense_into(model, &inputs, scratch, &mut obs.sensed);
    let sensed = &mut obs.sensed;
    // Perception: from here on the step acts on the co-worker as seen.
    let mut coworker_velocity = sensed.motions[sensed.truth.coworker].velocity.extend(0.0);
    let mut percept = None;
    if let (Some(p), Some(ps)) = (model.perception(), state.perception.as_mut()) {
        let poses = sensed.kin.link_poses();
        let robot_now = scratch.perceived.place(geometry, poses);
        let seen = crate::perception::update(p, ps, &mut scratch.perception, k, poses, robot_now, &sensed.bodies);
        sensed.proximity = scratch.perceived.min_distance(geometry, poses, &seen.coworker, seen.grown);
        let ssm = model.ssm_params();
        sensed.ssm = monitor(robot, ssm, &state.qd_prev, &mut scratch.pr_jacobian, &sensed.kin, &sensed.proximity);
        if ssm.every_link {
            scratch.monitored.clear();
            let (coworker, grown) = (&seen.coworker, seen.grown);
            scratch.perceived.per_link(geometry, poses, coworker, grown, f64::INFINITY, &mut scratch.monitored);
            for pl in &scratch.monitored {
                let m = monitor(robot, ssm, &state.qd_prev, &mut scratch.pr_jacobian, &sensed.kin, pl);
                if m.margin < sensed.ssm.margin {
                    sensed.ssm = m;
                }
            }
        }
        coworker_velocity = seen.velocity;
        obs.perception = Some(PerceptionFrame {
            coworker: std::sync::Arc::clone(&seen.coworker),
            grown: seen.grown,
            seen: seen.seen,
            stop: seen.stop,
            age: seen.age,
            points: seen.points,
            observations: std::sync::Arc::clone(&seen.observations),
        });
        percept = Some(seen);
    }
    let (tool_link, _) = model.tool();
    let (tip, tcp) = (sensed.tool_pose, sensed.tcp);
    let scale = match &settings.strategy {
        Strategy::SsmScaling(p) => state.gate.scale(p, sensed.ssm.margin),
        _ => 1.0,
    };
    sensed.ssm.scale = scale;

    let goal = model.task().update(
        &mut state.task,
        &TaskInput { tcp, tool_z: tip.matrix3.z_axis, distance: sensed.proximity.distance, dt, speed_scale: scale },
    );

    // The command.
    let (mut builtin, mut excepted);
    let controller: &mut dyn Controller = match source {
        CommandSource::Builtin => {
            builtin = FieldController {
                strategy: settings.strategy,
                integral: &mut state.integral,
                field: &mut scratch.field,
                repulsors: &mut scratch.repulsors,
            };
            &mut builtin
        }
        CommandSource::External(c) => c,
        CommandSource::BuiltinExcept(overrides) => {
            excepted = Excepting {
                builtin: FieldController {
                    strategy: settings.strategy,
                    integral: &mut state.integral,
                    field: &mut scratch.field,
                    repulsors: &mut scratch.repulsors,
                },
                overrides,
            };
            &mut excepted
        }
    };
    scratch.per_link.clear();
    if let Some(cutoff) = controller.per_link_cutoff(&settings.gains) {
        match &percept {
            None => {
                for body in &sensed.bodies {
                    scratch.distance.per_link(geometry, sensed.kin.link_poses(), body, cutoff, &mut scratch.per_link);
                }
            }
            Some(seen) => scratch.perceived.per_link(
                geometry,
                sensed.kin.link_poses(),
                &seen.coworker,
                seen.grown,
                cutoff,
                &mut scratch.per_link,
            ),
        }
    }
    let inputs = StepInputs {
        time: t,
        dt,
        robot,
        q: &state.q,
        qd_prev: &state.qd_prev,
        kinematics: &sensed.kin,
        tool: Tool { link: tool_link, position: tcp, rotation: quat_of(&tip) },
        tool_linear: &sensed.tool_linear,
        tool_angular: &sensed.tool_angular,
        goal,
        proximity: sensed.proximity,
        per_link: &scratch.per_link,
        coworker_velocity,
        ssm: sensed.ssm,
        gains: &settings.gains,
    };
    obs.terms = controller.command(&inputs, &mut obs.qd);
    if percept.as_ref().is_some_and(|p| p.stop) {
        // The `stop` policy: nothing seen, so come to rest (the limits
        // below brake within the joints' deceleration).
        obs.qd.fill(0.0);
    }
    if !obs.qd.iter().all(|v| v.is_finite()) {
        // A controller's NaN or infinity must not reach the state: hold.
        obs.qd.fill(0.0);
        obs.terms = FieldTerms::default();
    }

    // The drive, then the limits.
    let tau = model.drive_time_constant();
    if tau > 0.0 {
        // First-order drive lag, discretised exactly for a constant command.
        let a = 1.0 - (-dt / tau).exp();
        for (v, p) in obs.qd.iter_mut().zip(&state.qd_prev) {
            *v = p + (*v - p) * a;
        }
    }
    let limits = Limits::of(robot);
    obs.speed_scale = limit_joint_velocity(&limits, &state.q, &mut obs.qd, &state.qd_prev, dt);
    if let Some(a) = model.max_tcp_accel() {
        // (`obs.tcp_velocity` is still the last step's.)
        let tcp = TcpLimit { jacobian: &obs.sensed.tool_linear, previous: obs.tcp_velocity, max: a };
        limit_tcp_acceleration(&limits, &tcp, &state.q, &mut obs.qd, &state.qd_prev, dt);
    }
    obs.tcp_velocity = obs.sensed.tool_linear.iter().zip(&obs.qd).map(|(c, v)| *c * *v).sum::<DVec3>();
    obs.d0 = settings.gains.d0;
    obs.goal = goal.position;
    obs.state = state.task.state();

    // Integrate, staying inside the position limits.
    let (lo, hi) = (robot.lower_limits(), robot.upper_limits());
    for i in 0..state.q.len() {
        state.q[i] = (state.q[i] + obs.qd[i] * dt).clamp(lo[i], hi[i]);
    }
    state.qd_prev.copy_from_slice(&obs.qd);
    state.step = k + 1;
}

/// The built-in controller with some joints commanded from outside.
struct Excepting<'a, 's> {
    builtin: FieldController<'s>,
    overrides: &'a [Option<f64>],
}

impl Controller for Excepting<'_, '_> {
    fn per_link_cutoff(&self, gains: &crate::control::FieldParams) -> Option<f64> {
        self.builtin.per_link_cutoff(gains)
    }

    fn command(&mut self, inputs: &StepInputs<'_>, qd: &mut [f64]) -> FieldTerms {
        let terms = self.builtin.command(inputs, qd);
        for (v, o) in qd.iter_mut().zip(self.overrides) {
            if let Some(o) = o {
                *v = *o;
            }
        }
        terms
    }
}

/// ISO/TS 15066 monitoring of one step: S_p from the joint speeds the robot
/// moves at (the last command, q̇_{k−1}) and the bound on the speed of P_r
/// towards P_o, `v_r = Σ_i max(0, (J_i q̇_i) · (−S))` (see `safety::ssm`).
/// `jacobian` is scratch space.
pub(super) fn monitor(
    robot: &RobotModel,
    params: &SsmParams,
    qd: &[f64],
    jacobian: &mut [DVec3],
    kin: &KinematicState,
    p: &Proximity,
) -> SsmState {
    point_jacobian(robot, kin, p.link, p.robot_point, jacobian);
    let towards = -p.direction;
    let robot_speed = jacobian.iter().zip(qd).map(|(c, q)| (*c * *q).dot(towards).max(0.0)).sum::<f64>();
    let s = protective_distance(params, qd, robot_speed);
    SsmState { s_p: s.total, margin: p.distance - s.total, robot_speed, stop_time: s.stop_time, scale: 1.0 }
}
