//! [`World`]: the static cell (robot, geometry, co-worker, gains, task
//! layout) and the changing state, advanced by [`World::step`].
//!
//! `step` is a pure function of the world: no wall clock, no globals, time
//! is `step_index × dt`. The same scenario gives the same sequence of
//! frames, bit for bit.

use std::sync::Arc;

use crate::control::{
    AvoidSwitch, FieldInput, FieldParams, FieldTerms, Goal, Limits, PickPlaceConfig, PotentialField, SsmGate, Strategy,
    Task, TaskInput, TaskState, Tool, anticipate, limit_joint_velocity,
};
use crate::geometry::{DistanceQuery, GeometryLevel, Proximity, RobotGeometry};
use crate::human::{Body, Human, MotionSample, Trajectory};
use crate::math::{DVec3, quat_of};
use crate::robot::{JointKind, KinematicState, LinkId, RobotModel, forward_kinematics, point_jacobian};
use crate::safety::{SsmParams, SsmState, protective_distance};
use crate::scenario::schema::OneOrMany;
use crate::scenario::{HomePose, Scenario, TaskSpec};

use super::SimError;
use super::frame::Frame;

/// The simulated cell.
#[derive(Debug, Clone)]
pub struct World {
    // ---- static ----
    model: Arc<RobotModel>,
    geometry: Arc<RobotGeometry>,
    human: Human,
    /// Potential-field gains (may be changed between steps).
    pub params: FieldParams,
    dt: f64,
    tool_link: LinkId,
    tcp_offset: DVec3,
    home_q: Vec<f64>,
    drive_tau: f64,
    strategy: Strategy,
    ssm: SsmParams,
    // ---- dynamic ----
    step: u64,
    q: Vec<f64>,
    qd_prev: Vec<f64>,
    field: PotentialField,
    task: Task,
    distance: DistanceQuery,
    gate: SsmGate,
    /// Scratch: the repulsors of this step.
    repulsors: Vec<Proximity>,
    /// Scratch: the position Jacobian at P_r.
    pr_jacobian: Vec<DVec3>,
    /// Scratch: the closest pair of every link (`safety.monitor = "every_link"`).
    monitored: Vec<Proximity>,
    // ---- the last step's observation (what `frame()` shows) ----
    last: Observation,
}

#[derive(Debug, Clone)]
struct Observation {
    step: u64,
    q: Vec<f64>,
    qd: Vec<f64>,
    kin: KinematicState,
    body: Body,
    motion: MotionSample,
    proximity: Proximity,
    terms: FieldTerms,
    tcp: DVec3,
    tcp_velocity: DVec3,
    goal: DVec3,
    state: TaskState,
    speed_scale: f64,
    d0: f64,
    ssm: SsmState,
}

fn invalid(scenario: &Scenario, key: &str, value: Option<String>, reason: String) -> SimError {
    SimError::Scenario(scenario.invalid(key, value, reason))
}

impl World {
    /// Build the world a scenario describes: load the robot, check the
    /// robot-dependent keys, compile the co-worker's motion, set up the task.
    pub fn from_scenario(scenario: &Scenario) -> Result<Self, SimError> {
        let mut model = crate::robot::load(&scenario.robot.source, &scenario.base_dir)
            .map_err(|source| SimError::Robot { scenario: scenario.path.clone(), source: Box::new(source) })?;
        let n = model.dof();
        if n == 0 {
            return Err(invalid(
                scenario,
                "robot.model",
                Some(format!("\"{}\"", scenario.robot.source.model)),
                format!(
                    "the chain from \"{}\" to \"{}\" has no movable joint",
                    model.link(model.base()).name,
                    model.link(model.tip()).name
                ),
            ));
        }
        // Acceleration limits: the lower of the URDF's and the scenario's.
        let accel: Vec<f64> = match &scenario.robot.max_joint_accel {
            OneOrMany::One(a) => vec![*a; n],
            OneOrMany::Many(v) if v.len() == n => v.clone(),
            OneOrMany::Many(v) => {
                return Err(invalid(
                    scenario,
                    "robot.max_joint_accel",
                    None,
                    format!("has {} values, the robot has {n} actuated joints", v.len()),
                ));
            }
        };
        let accel: Vec<f64> = accel.iter().zip(model.acceleration_limits()).map(|(a, b)| a.min(*b)).collect();
        model.set_acceleration_limits(&accel);

        let home_q = home_pose(scenario, &model)?;
        let ssm = ssm_params(scenario, &accel)?;
        let geometry = RobotGeometry::new(&model)
            .map_err(|source| SimError::Geometry { scenario: scenario.path.clone(), source: Box::new(source) })?;
        let trajectory = Trajectory::compile(&scenario.human.motion, scenario.human.gait, scenario.duration);
        let human = Human::new(scenario.human.height, trajectory, scenario.human.gait);

        let tool_link = model.tip();
        let tcp_offset = scenario.robot.tcp_offset;
        let mut kin = KinematicState::new(&model);
        forward_kinematics(&model, &home_q, &mut kin);
        let tip = *kin.link_pose(tool_link);
        let home_tcp = tip.transform_point3(tcp_offset);
        let home_rot = quat_of(&tip);
        let task = match &scenario.task {
            TaskSpec::Hold { switch, .. } => Task::hold(
                Goal { position: home_tcp, velocity: DVec3::ZERO, orientation: home_rot },
                AvoidSwitch::new(switch.safety_distance, switch.hysteresis, switch.clear_time),
            ),
            TaskSpec::PickAndPlace { switch, layout, .. } => Task::pick_and_place(
                PickPlaceConfig {
                    conveyor_a: layout.conveyor_a,
                    conveyor_b: layout.conveyor_b,
                    object_size: layout.object_size,
                    pick_before_end: layout.pick_before_end,
                    place_after_start: layout.place_after_start,
                    approach_height: layout.approach_height,
                    via: layout.via.clone(),
                    tool_speed: layout.tool_speed,
                    tool_accel: layout.tool_accel,
                    pick_time: layout.pick_time,
                    place_time: layout.place_time,
                    tolerance: layout.tolerance,
                    home: home_tcp,
                    orientation: home_rot,
                },
                AvoidSwitch::new(switch.safety_distance, switch.hysteresis, switch.clear_time),
                home_tcp,
            ),
        };
        let distance = DistanceQuery::new(&geometry, scenario.geometry);
        let mut body = Body::empty();
        let motion = human.pose_at(0.0, &mut body);
        let mut dq = distance.clone();
        let proximity = dq.min_distance(&geometry, kin.link_poses(), &body);
        // At rest: S_p is the co-worker's travel during the reaction time
        // plus the constants.
        let initial_ssm = monitor(&model, &ssm, &vec![0.0; n], &mut vec![DVec3::ZERO; n], &kin, &proximity);
        let last = Observation {
            step: 0,
            q: home_q.clone(),
            qd: vec![0.0; n],
            kin,
            body,
            motion,
            proximity,
            terms: FieldTerms::default(),
            tcp: home_tcp,
            tcp_velocity: DVec3::ZERO,
            goal: home_tcp,
            state: task.state(),
            speed_scale: 1.0,
            d0: scenario.controller.d0,
            ssm: initial_ssm,
        };
        Ok(Self {
            field: PotentialField::new(n),
            params: scenario.controller,
            dt: scenario.dt,
            tool_link,
            tcp_offset,
            drive_tau: scenario.robot.drive_time_constant,
            q: home_q.clone(),
            qd_prev: vec![0.0; n],
            home_q,
            step: 0,
            task,
            distance,
            gate: SsmGate::default(),
            repulsors: Vec::new(),
            pr_jacobian: vec![DVec3::ZERO; n],
            monitored: Vec::new(),
            strategy: scenario.strategy,
            ssm,
            last,
            model: Arc::new(model),
            geometry: Arc::new(geometry),
            human,
        })
    }

    /// Advance one control step: observe the cell at `t = k·dt`, compute and
    /// apply the command, integrate to `k + 1`. Afterwards [`World::frame`]
    /// shows step `k`.
    pub fn step(&mut self) {
        let dt = self.dt;
        let k = self.step;
        let t = k as f64 * dt;
        let obs = &mut self.last;
        obs.step = k;
        obs.q.copy_from_slice(&self.q);
        obs.motion = self.human.pose_at(t, &mut obs.body);
        forward_kinematics(&self.model, &self.q, &mut obs.kin);
        let tip = *obs.kin.link_pose(self.tool_link);
        let tcp = tip.transform_point3(self.tcp_offset);
        obs.proximity = self.distance.min_distance(&self.geometry, obs.kin.link_poses(), &obs.body);
        obs.ssm = monitor(&self.model, &self.ssm, &self.qd_prev, &mut self.pr_jacobian, &obs.kin, &obs.proximity);
        if self.ssm.every_link {
            self.monitored.clear();
            self.distance.per_link(&self.geometry, obs.kin.link_poses(), &obs.body, f64::INFINITY, &mut self.monitored);
            for p in &self.monitored {
                let s = monitor(&self.model, &self.ssm, &self.qd_prev, &mut self.pr_jacobian, &obs.kin, p);
                if s.margin < obs.ssm.margin {
                    obs.ssm = s;
                }
            }
        }
        let scale = match &self.strategy {
            Strategy::SsmScaling(p) => self.gate.scale(p, obs.ssm.margin),
            _ => 1.0,
        };
        obs.ssm.scale = scale;
        self.repulsors.clear();
        match self.strategy {
            Strategy::Paper | Strategy::SsmScaling(_) => self.repulsors.push(obs.proximity),
            Strategy::MultiPoint => self.distance.per_link(
                &self.geometry,
                obs.kin.link_poses(),
                &obs.body,
                self.params.d0,
                &mut self.repulsors,
            ),
            Strategy::Predictive { predict_time } => {
                let v = obs.motion.velocity.extend(0.0);
                self.repulsors.push(anticipate(&obs.proximity, v, predict_time));
            }
        }
        let goal = self.task.update(&TaskInput {
            tcp,
            tool_z: tip.matrix3.z_axis,
            distance: obs.proximity.distance,
            dt,
            speed_scale: scale,
        });
        let input = FieldInput {
            model: &self.model,
            kinematics: &obs.kin,
            tool: Tool { link: self.tool_link, position: tcp, rotation: quat_of(&tip) },
            goal,
            repulsors: &self.repulsors,
            attraction_scale: scale,
            dt,
        };
        obs.terms = self.field.command(&self.params, &input, &mut obs.qd);
        if self.drive_tau > 0.0 {
            // First-order drive lag, discretised exactly for a constant command.
            let a = 1.0 - (-dt / self.drive_tau).exp();
            for (v, p) in obs.qd.iter_mut().zip(&self.qd_prev) {
                *v = p + (*v - p) * a;
            }
        }
        obs.speed_scale = limit_joint_velocity(&Limits::of(&self.model), &self.q, &mut obs.qd, &self.qd_prev, dt);
        obs.tcp_velocity = self.field.tool_jacobian_linear().iter().zip(&obs.qd).map(|(c, v)| *c * *v).sum::<DVec3>();
        obs.tcp = tcp;
        obs.d0 = self.params.d0;
        obs.goal = goal.position;
        obs.state = self.task.state();
        // Integrate, staying inside the position limits.
        let (lo, hi) = (self.model.lower_limits(), self.model.upper_limits());
        for i in 0..self.q.len() {
            self.q[i] = (self.q[i] + obs.qd[i] * dt).clamp(lo[i], hi[i]);
        }
        self.qd_prev.copy_from_slice(&obs.qd);
        self.step = k + 1;
    }

    /// The avoidance strategy.
    pub fn strategy(&self) -> Strategy {
        self.strategy
    }

    /// Change the avoidance strategy (takes effect at the next step; a
    /// protective stop in force is lifted).
    pub fn set_strategy(&mut self, strategy: Strategy) {
        self.strategy = strategy;
        self.gate = SsmGate::default();
    }

    /// The SSM parameters.
    pub fn ssm_params(&self) -> &SsmParams {
        &self.ssm
    }

    /// The last step's frame (step 0 before any step: the initial state).
    pub fn frame(&self) -> Frame<'_> {
        let o = &self.last;
        Frame {
            step: o.step,
            time: o.step as f64 * self.dt,
            q: &o.q,
            qd: &o.qd,
            link_poses: o.kin.link_poses(),
            tcp: o.tcp,
            tcp_velocity: o.tcp_velocity,
            goal: o.goal,
            body: &o.body,
            motion: o.motion,
            proximity: o.proximity,
            terms: o.terms,
            state: o.state,
            cycles: self.task.cycles(),
            objects: self.task.objects(),
            speed_scale: o.speed_scale,
            d0: o.d0,
            ssm: o.ssm,
        }
    }

    /// Steps taken so far.
    pub fn steps_taken(&self) -> u64 {
        self.step
    }

    /// Control period (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The robot model.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// The robot's collision geometry.
    pub fn geometry(&self) -> &RobotGeometry {
        &self.geometry
    }

    /// The co-worker.
    pub fn human(&self) -> &Human {
        &self.human
    }

    /// The task.
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// Current joint positions q_{k+1} (after the last step).
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// The resting/home joint positions.
    pub fn home_q(&self) -> &[f64] {
        &self.home_q
    }

    /// The TCP link and offset.
    pub fn tool(&self) -> (LinkId, DVec3) {
        (self.tool_link, self.tcp_offset)
    }

    /// Geometry level of the distance query.
    pub fn geometry_level(&self) -> GeometryLevel {
        self.distance.level()
    }

    /// Change the geometry level (takes effect at the next step).
    pub fn set_geometry_level(&mut self, level: GeometryLevel) {
        self.distance.set_level(level);
    }

    /// Time of the next step (s).
    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }

    /// Send the co-worker walking to `target` (floor, m) at `speed` (m/s)
    /// from where it is now; afterwards it stands there, or with
    /// `resume` walks back and carries on with its scenario motion.
    pub fn redirect_human(&mut self, target: crate::math::DVec2, speed: f64, resume: bool) {
        let t = self.time();
        self.human.redirect(t, target, speed, resume);
    }
}

/// ISO/TS 15066 monitoring of one step: S_p from the joint speeds the robot
/// moves at (the last command, q̇_{k−1}) and the bound on the speed of P_r
/// towards P_o, `v_r = Σ_i max(0, (J_i q̇_i) · (−S))` (see `safety::ssm`).
/// `jacobian` is scratch space.
fn monitor(
    model: &RobotModel,
    params: &SsmParams,
    qd: &[f64],
    jacobian: &mut [DVec3],
    kin: &KinematicState,
    p: &Proximity,
) -> SsmState {
    point_jacobian(model, kin, p.link, p.robot_point, jacobian);
    let towards = -p.direction;
    let robot_speed = jacobian.iter().zip(qd).map(|(c, q)| (*c * *q).dot(towards).max(0.0)).sum::<f64>();
    let s = protective_distance(params, qd, robot_speed);
    SsmState { s_p: s.total, margin: p.distance - s.total, robot_speed, stop_time: s.stop_time, scale: 1.0 }
}

/// The SSM parameters of a scenario for a robot whose acceleration limits
/// are `accel` (the default stop decelerations).
fn ssm_params(scenario: &Scenario, accel: &[f64]) -> Result<SsmParams, SimError> {
    let s = &scenario.safety;
    let n = accel.len();
    let stop_decel = match &s.stop_decel {
        None => accel.to_vec(),
        Some(OneOrMany::One(a)) => vec![*a; n],
        Some(OneOrMany::Many(v)) if v.len() == n => v.clone(),
        Some(OneOrMany::Many(v)) => {
            return Err(invalid(
                scenario,
                "safety.stop_decel",
                None,
                format!("has {} values, the robot has {n} actuated joints", v.len()),
            ));
        }
    };
    Ok(SsmParams {
        human_speed: s.human_speed,
        reaction_time: s.reaction_time,
        stop_decel,
        intrusion: s.intrusion,
        sensor_uncertainty: s.sensor_uncertainty,
        robot_uncertainty: s.robot_uncertainty,
        every_link: s.monitor == crate::scenario::schema::SsmMonitor::EveryLink,
    })
}

fn home_pose(scenario: &Scenario, model: &RobotModel) -> Result<Vec<f64>, SimError> {
    let n = model.dof();
    let (key, q) = match scenario.task.home() {
        HomePose::Zero => ("task.home_q", vec![0.0; n]),
        HomePose::Si(v) => ("task.home_q", v.clone()),
        HomePose::Degrees(v) => ("task.home_q_deg", v.iter().map(|d| d.to_radians()).collect()),
    };
    if q.len() != n {
        return Err(invalid(scenario, key, None, format!("has {} values, the robot has {n} actuated joints", q.len())));
    }
    let degrees = key.ends_with("_deg");
    for (i, jid) in model.dofs().iter().enumerate() {
        let joint = model.joint(*jid);
        if degrees && joint.kind == JointKind::Prismatic {
            return Err(invalid(
                scenario,
                key,
                None,
                format!("joint \"{}\" is prismatic: give task.home_q in rad and m instead", joint.name),
            ));
        }
        let (lo, hi) = (joint.limits.lower, joint.limits.upper);
        if q[i] < lo - 1e-9 || q[i] > hi + 1e-9 {
            let show = |v: f64| if degrees { format!("{:.1}", v.to_degrees()) } else { format!("{v}") };
            return Err(invalid(
                scenario,
                &format!("{key}[{i}]"),
                Some(show(q[i])),
                format!("outside joint \"{}\" limits [{}, {}]", joint.name, show(lo), show(hi)),
            ));
        }
    }
    Ok(q)
}
