//! One control step: `step(&model, &mut state, &mut scratch, source)`.
//!
//! The step is a pure function of the model, the state and the command
//! source: no wall clock, no globals, time is `k × dt`. In order, at
//! t = k·dt:
//!
//! 1. the co-worker's body at t (its motion, or its detour);
//! 2. forward kinematics at q_k, the TCP and the tool's 6×n Jacobian;
//! 3. d_min: the closest robot–co-worker pair at the settings' geometry;
//! 4. ISO/TS 15066 SSM: S_p from q̇_{k−1} at P_r (or every link's closest
//!    point), then the `ssm_scaling` gate's speed scale s;
//! 5. the task's goal, its clock scaled by s (paused in Avoid);
//! 6. the controller's command q̇_cmd ([`Controller::command`]);
//! 7. the drive lag, then the joint limits (position, speed, acceleration)
//!    — after any controller;
//! 8. integration: q_{k+1} = clamp(q_k + q̇ dt) within the position limits.

use crate::control::{
    Controller, FieldController, FieldTerms, Limits, PotentialField, StepInputs, Strategy, TaskInput, Tool,
    limit_joint_velocity,
};
use crate::geometry::{DistanceQuery, Proximity};
use crate::math::{DVec3, quat_of};
use crate::robot::{KinematicState, RobotModel, frame_jacobian, point_jacobian};
use crate::safety::{SsmParams, SsmState, protective_distance};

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
}

impl std::fmt::Debug for CommandSource<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            CommandSource::Builtin => "Builtin",
            CommandSource::External(_) => "External",
        })
    }
}

/// Buffers a step reuses, so that it allocates nothing. Holds no state:
/// it can be dropped and made again between any two steps.
#[derive(Debug, Clone)]
pub struct Scratch {
    distance: DistanceQuery,
    field: PotentialField,
    tool_linear: Vec<DVec3>,
    tool_angular: Vec<DVec3>,
    pr_jacobian: Vec<DVec3>,
    /// The closest pair of every link, for the `every_link` monitor.
    monitored: Vec<Proximity>,
    /// The closest pair of every link within the controller's cutoff.
    per_link: Vec<Proximity>,
    repulsors: Vec<Proximity>,
}

impl Scratch {
    /// Buffers for `model`.
    pub fn new(model: &CellModel) -> Self {
        let n = model.robot().dof();
        Self {
            distance: DistanceQuery::new(model.geometry(), model.initial_settings().geometry),
            field: PotentialField::new(n),
            tool_linear: vec![DVec3::ZERO; n],
            tool_angular: vec![DVec3::ZERO; n],
            pr_jacobian: vec![DVec3::ZERO; n],
            monitored: Vec::new(),
            per_link: Vec::new(),
            repulsors: Vec::new(),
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
    obs.step = k;
    obs.q.copy_from_slice(&state.q);
    obs.motion = model.human().pose_at(state.detour.as_ref(), t, &mut obs.body);
    crate::robot::forward_kinematics(robot, &state.q, &mut obs.kin);
    let (tool_link, tcp_offset) = model.tool();
    let tip = *obs.kin.link_pose(tool_link);
    let tcp = tip.transform_point3(tcp_offset);
    frame_jacobian(robot, &obs.kin, tool_link, tcp, &mut scratch.tool_linear, &mut scratch.tool_angular);
    scratch.distance.set_level(settings.geometry);
    obs.proximity = scratch.distance.min_distance(geometry, obs.kin.link_poses(), &obs.body);

    // Safety: S_p from the speeds the robot moves at now.
    let ssm = model.ssm_params();
    obs.ssm = monitor(robot, ssm, &state.qd_prev, &mut scratch.pr_jacobian, &obs.kin, &obs.proximity);
    if ssm.every_link {
        scratch.monitored.clear();
        scratch.distance.per_link(geometry, obs.kin.link_poses(), &obs.body, f64::INFINITY, &mut scratch.monitored);
        for p in &scratch.monitored {
            let s = monitor(robot, ssm, &state.qd_prev, &mut scratch.pr_jacobian, &obs.kin, p);
            if s.margin < obs.ssm.margin {
                obs.ssm = s;
            }
        }
    }
    let scale = match &settings.strategy {
        Strategy::SsmScaling(p) => state.gate.scale(p, obs.ssm.margin),
        _ => 1.0,
    };
    obs.ssm.scale = scale;

    let goal = model.task().update(
        &mut state.task,
        &TaskInput { tcp, tool_z: tip.matrix3.z_axis, distance: obs.proximity.distance, dt, speed_scale: scale },
    );

    // The command.
    let mut builtin;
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
    };
    scratch.per_link.clear();
    if let Some(cutoff) = controller.per_link_cutoff(&settings.gains) {
        scratch.distance.per_link(geometry, obs.kin.link_poses(), &obs.body, cutoff, &mut scratch.per_link);
    }
    let inputs = StepInputs {
        time: t,
        dt,
        robot,
        q: &state.q,
        qd_prev: &state.qd_prev,
        kinematics: &obs.kin,
        tool: Tool { link: tool_link, position: tcp, rotation: quat_of(&tip) },
        tool_linear: &scratch.tool_linear,
        tool_angular: &scratch.tool_angular,
        goal,
        proximity: obs.proximity,
        per_link: &scratch.per_link,
        coworker_velocity: obs.motion.velocity.extend(0.0),
        ssm: obs.ssm,
        gains: &settings.gains,
    };
    obs.terms = controller.command(&inputs, &mut obs.qd);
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
    obs.speed_scale = limit_joint_velocity(&Limits::of(robot), &state.q, &mut obs.qd, &state.qd_prev, dt);
    obs.tcp_velocity = scratch.tool_linear.iter().zip(&obs.qd).map(|(c, v)| *c * *v).sum::<DVec3>();
    obs.tcp = tcp;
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
