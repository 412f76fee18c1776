//! [`CellModel`]: everything a run does not change — the robot and its
//! collision geometry, the co-worker and its compiled motion, the task's
//! layout, the gains the run starts with, the safety parameters — built
//! once from a [`Scenario`] and shared (`Arc`) by every episode, session
//! snapshot and thread that runs it.

use std::path::PathBuf;
use std::sync::Arc;

use crate::control::{FieldParams, Goal, PickPlaceConfig, Strategy, StrategyParams, Task};
use crate::geometry::{GeometryLevel, RobotGeometry};
use crate::human::{Human, MotionSpec, Trajectory};
use crate::math::{DVec3, quat_of};
use crate::perception::Perception;
use crate::robot::{JointKind, KinematicState, LinkId, RobotModel, forward_kinematics};
use crate::safety::SsmParams;
use crate::scenario::{HomePose, HumanSpec, Scenario, TaskSpec};

use super::SimError;

/// What the user may change between steps (the viewer's panels, a remote
/// client): the gains, the strategy and the distance geometry. A run starts
/// with the scenario's ([`CellModel::initial_settings`]); the settings in
/// force are part of the state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Potential-field gains.
    pub gains: FieldParams,
    /// Avoidance strategy.
    pub strategy: Strategy,
    /// Distance geometry.
    pub geometry: GeometryLevel,
}

/// The fixed part of a simulated cell.
#[derive(Debug, Clone)]
pub struct CellModel {
    name: String,
    file: PathBuf,
    robot: Arc<RobotModel>,
    geometry: Arc<RobotGeometry>,
    /// The co-workers (at least one), in the scenario's order.
    humans: Vec<Human>,
    human_specs: Vec<HumanSpec>,
    /// How far ahead the co-worker's motion is planned (s).
    horizon: f64,
    dt: f64,
    steps: u64,
    tool_link: LinkId,
    tcp_offset: DVec3,
    home_q: Vec<f64>,
    drive_tau: f64,
    max_tcp_accel: Option<f64>,
    ssm: SsmParams,
    task: Task,
    strategies: StrategyParams,
    initial: Settings,
    /// The sensors' pipeline (`None`: the controller knows the co-worker
    /// exactly).
    perception: Option<Arc<Perception>>,
    /// The fixed cell (conveyors, tables) as boxes, world frame.
    fixtures: Arc<[crate::geometry::Obb]>,
    /// The collision elements on links some joint moves (those the
    /// fixture clearance is measured from).
    moving: Arc<[usize]>,
}

fn invalid(scenario: &Scenario, key: &str, value: Option<String>, reason: String) -> SimError {
    SimError::Scenario(scenario.invalid(key, value, reason))
}

impl CellModel {
    /// Build the cell a scenario describes: load the robot, check the
    /// robot-dependent keys, compile the co-worker's motion, lay out the
    /// task.
    pub fn from_scenario(scenario: &Scenario) -> Result<Self, SimError> {
        Self::build(scenario, false)
    }

    /// [`CellModel::from_scenario`] for work that draws nothing (a sweep,
    /// a headless episode): the robot's visual meshes are not read where it
    /// has collision geometry, so its visuals are its collision shapes. The
    /// simulation is the same, bit for bit.
    pub fn headless(scenario: &Scenario) -> Result<Self, SimError> {
        Self::build(scenario, true)
    }

    fn build(scenario: &Scenario, collision_only: bool) -> Result<Self, SimError> {
        let mut robot = crate::robot::load_as(&scenario.robot.source, &scenario.base_dir, collision_only)
            .map_err(|source| SimError::Robot { scenario: scenario.path.clone(), source: Box::new(source) })?;
        robot.set_placement(scenario.robot.base);
        if let Some((height, radius)) = scenario.robot.pedestal {
            robot.add_pedestal(height, radius);
        }
        let n = robot.dof();
        if n == 0 {
            return Err(invalid(
                scenario,
                "robot.model",
                Some(format!("\"{}\"", scenario.robot.source.model)),
                format!(
                    "the chain from \"{}\" to \"{}\" has no movable joint",
                    robot.link(robot.base()).name,
                    robot.link(robot.tip()).name
                ),
            ));
        }
        let count = |key: &str, given: usize| {
            invalid(scenario, key, None, format!("has {given} values, the robot has {n} actuated joints"))
        };
        // Acceleration limits: the lower of the URDF's and the scenario's.
        let accel = scenario.robot.max_joint_accel.resolve(n).map_err(|given| count("robot.max_joint_accel", given))?;
        let accel: Vec<f64> = accel.iter().zip(robot.acceleration_limits()).map(|(a, b)| a.min(*b)).collect();
        robot.set_acceleration_limits(&accel);

        let home_q = home_pose(scenario, &robot)?;
        let s = &scenario.safety;
        let stop_decel = match &s.stop_decel {
            None => accel.clone(),
            Some(v) => v.resolve(n).map_err(|given| count("safety.stop_decel", given))?,
        };
        let ssm = SsmParams {
            human_speed: s.human_speed,
            reaction_time: s.reaction_time,
            stop_decel,
            intrusion: s.intrusion,
            sensor_uncertainty: s.sensor_uncertainty,
            robot_uncertainty: s.robot_uncertainty,
            every_link: s.every_link,
        };
        let geometry = RobotGeometry::new(&robot)
            .map_err(|source| SimError::Geometry { scenario: scenario.path.clone(), source: Box::new(source) })?;
        let humans = scenario.humans.iter().map(|h| compile(h, scenario.duration)).collect();

        let tool_link = robot.tip();
        let tcp_offset = scenario.robot.tcp_offset;
        let mut kin = KinematicState::new(&robot);
        forward_kinematics(&robot, &home_q, &mut kin);
        let tip = *kin.link_pose(tool_link);
        let home_tcp = tip.transform_point3(tcp_offset);
        let perception = super::sensors::perception(scenario, &robot, &geometry, kin.link_poses())?.map(Arc::new);
        let fixtures = super::sensors::fixtures(scenario).into();
        let moving =
            (0..geometry.elements().len()).filter(|i| robot.dof_mask(geometry.elements()[*i].link) != 0).collect();
        let home_rot = quat_of(&tip);
        let task = match &scenario.task {
            TaskSpec::Hold { switch, .. } => Task::Hold {
                goal: Goal { position: home_tcp, velocity: DVec3::ZERO, orientation: home_rot },
                switch: *switch,
            },
            TaskSpec::PickAndPlace { switch, layout, .. } => {
                let config = PickPlaceConfig { layout: (**layout).clone(), home: home_tcp, orientation: home_rot };
                check_reach(scenario, &robot, &config, &home_q)?;
                Task::PickAndPlace { config: Box::new(config), switch: *switch }
            }
        };
        Ok(Self {
            name: scenario.name.clone(),
            file: scenario.path.clone(),
            robot: Arc::new(robot),
            geometry: Arc::new(geometry),
            humans,
            human_specs: scenario.humans.clone(),
            horizon: scenario.duration,
            dt: scenario.dt,
            steps: scenario.steps,
            tool_link,
            tcp_offset,
            home_q,
            drive_tau: scenario.robot.drive_time_constant,
            max_tcp_accel: scenario.robot.max_tcp_accel,
            ssm,
            task,
            strategies: scenario.strategies,
            initial: Settings {
                gains: FieldParams {
                    null_space_gain: scenario.null_space_gain.unwrap_or(if n > 6 { 1.0 } else { 0.0 }),
                    ..scenario.controller
                },
                strategy: scenario.strategy(),
                geometry: scenario.geometry,
            },
            perception,
            fixtures,
            moving,
        })
    }

    /// The same cell with the co-workers' random walks drawn from `seed`:
    /// co-worker i walks [`crate::human::coworker_seed`]`(seed, i)` in place
    /// of its `human.seed` (the first walks `seed` itself). The robot, its
    /// geometry and the rest are shared, only the walks are compiled again;
    /// a motion that is not random is kept as it is.
    pub fn with_walk_seed(&self, seed: u64) -> Self {
        if !self.random_walk() {
            return self.clone();
        }
        let mut out = self.clone();
        for (i, (spec, human)) in out.human_specs.iter_mut().zip(out.humans.iter_mut()).enumerate() {
            if let MotionSpec::Random(walk) = &spec.motion {
                spec.motion = MotionSpec::Random(crate::human::RandomWalk {
                    seed: crate::human::coworker_seed(seed, i),
                    ..*walk
                });
                *human = compile(spec, self.horizon);
            }
        }
        out
    }

    /// The same cell with the first co-worker walking `motion` under `gait`
    /// (its size kept; the others as they were): the robot, its geometry
    /// and the rest are shared, only that motion is compiled, over the
    /// run's duration. A scenario whose first co-worker says the same gives
    /// the same run, bit for bit (`safecell falsify` replays its worst case
    /// so).
    pub fn with_motion(&self, motion: MotionSpec, gait: crate::human::Gait) -> Self {
        let mut out = self.clone();
        let spec = &mut out.human_specs[0];
        spec.motion = motion;
        spec.gait = gait;
        out.humans[0] = compile(spec, self.horizon);
        out
    }

    /// The same cell undisturbed: every co-worker standing 1 km away and no
    /// sensors, so that the robot follows its nominal path (what `check`
    /// measures the fixture clearance of).
    pub fn nominal(&self) -> Self {
        let mut out = self.clone();
        let far = MotionSpec::Stand { at: crate::math::DVec2::splat(1000.0), heading: 0.0 };
        for (spec, human) in out.human_specs.iter_mut().zip(out.humans.iter_mut()) {
            spec.motion = far.clone();
            *human = compile(spec, self.horizon);
        }
        out.perception = None;
        out
    }

    /// The first co-worker as the scenario gives it: size, gait and motion.
    pub fn human_spec(&self) -> &HumanSpec {
        &self.human_specs[0]
    }

    /// Every co-worker as the scenario gives it, in its order.
    pub fn human_specs(&self) -> &[HumanSpec] {
        &self.human_specs
    }

    /// Whether any co-worker's motion is a seeded random walk.
    pub fn random_walk(&self) -> bool {
        self.human_specs.iter().any(|h| matches!(h.motion, MotionSpec::Random(_)))
    }

    /// The scenario's display name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The scenario file the cell came from.
    pub fn file(&self) -> &std::path::Path {
        &self.file
    }

    /// The robot.
    pub fn robot(&self) -> &RobotModel {
        &self.robot
    }

    /// The robot's collision geometry.
    pub fn geometry(&self) -> &RobotGeometry {
        &self.geometry
    }

    /// The first co-worker: the one a detour (the viewer's drag, a remote
    /// client's move) redirects.
    pub fn human(&self) -> &Human {
        &self.humans[0]
    }

    /// Every co-worker, in the scenario's order (at least one).
    pub fn humans(&self) -> &[Human] {
        &self.humans
    }

    /// Control period dt (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Steps of a run, `round(sim.duration / dt)`.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The TCP's link and its offset in that link's frame (m).
    pub fn tool(&self) -> (LinkId, DVec3) {
        (self.tool_link, self.tcp_offset)
    }

    /// The home (resting) joint positions.
    pub fn home_q(&self) -> &[f64] {
        &self.home_q
    }

    /// Time constant of the first-order drive lag (s; 0 = ideal drives).
    pub fn drive_time_constant(&self) -> f64 {
        self.drive_tau
    }

    /// The TCP's largest acceleration (`robot.max_tcp_accel`, m/s²), if
    /// limited.
    pub fn max_tcp_accel(&self) -> Option<f64> {
        self.max_tcp_accel
    }

    /// The SSM parameters.
    pub fn ssm_params(&self) -> &SsmParams {
        &self.ssm
    }

    /// The task.
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// The parameters of every strategy (to switch strategies between
    /// steps with the scenario's values).
    pub fn strategies(&self) -> &StrategyParams {
        &self.strategies
    }

    /// The settings a run starts with: the scenario's.
    pub fn initial_settings(&self) -> Settings {
        self.initial
    }

    /// The fixed cell as boxes (the task's conveyors, `[[cell.tables]]`;
    /// world frame).
    pub fn fixtures(&self) -> &[crate::geometry::Obb] {
        &self.fixtures
    }

    /// Indices of the collision elements on links that a joint moves: the
    /// robot's part whose clearance to the fixtures is measured (the base
    /// and a pedestal stand on or beside them by design).
    pub fn moving_elements(&self) -> &[usize] {
        &self.moving
    }

    /// The sensors' pipeline; `None` when the cell has no sensors (the
    /// controller then acts on the true body).
    pub fn perception(&self) -> Option<&Perception> {
        self.perception.as_deref()
    }
}

/// Every pose of the pick-and-place route (grasp, place, their approach
/// points and the via points, with the home orientation held) must be
/// reachable within the joint limits: solved by the inverse kinematics
/// that solves `task.home_tcp`, first from the home posture alone, then
/// from the spread postures of [`crate::control::ik::solve_clear`].
/// The first pose out of reach is an error naming its keys.
fn check_reach(
    scenario: &Scenario,
    robot: &RobotModel,
    config: &PickPlaceConfig,
    home_q: &[f64],
) -> Result<(), SimError> {
    use crate::control::ik;
    let up = DVec3::Z * config.layout.approach_height;
    let (grasp, place) = (config.grasp_point(), config.place_point());
    let mut poses = vec![
        ("the grasp point", "task.conveyor_a, task.pick_before_end, task.object_size", grasp),
        ("the pick approach", "task.conveyor_a, task.approach_height", grasp + up),
        ("the place point", "task.conveyor_b, task.place_after_start, task.object_size", place),
        ("the place approach", "task.conveyor_b, task.approach_height", place + up),
    ];
    for p in &config.layout.via {
        poses.push(("a via point", "task.via", *p));
    }
    let (tip, offset, rot) = (robot.tip(), scenario.robot.tcp_offset, Some(config.orientation));
    for (what, keys, p) in poses {
        if ik::solve(robot, tip, offset, p, rot, home_q).is_ok() {
            continue;
        }
        if let Err(e) = ik::solve_clear(robot, tip, offset, p, rot, home_q) {
            return Err(invalid(
                scenario,
                "task",
                None,
                format!(
                    "{what} ({:.3}, {:.3}, {:.3}) m is out of reach of {} with the home orientation: the closest \
                     posture within the joint limits is {:.3} m and {:.1} deg away; move it with {keys} (or the \
                     robot with robot.base)",
                    p.x,
                    p.y,
                    p.z,
                    robot.name,
                    e.position_m,
                    e.rotation_rad.to_degrees()
                ),
            ));
        }
    }
    Ok(())
}

/// A co-worker's motion compiled over `horizon` seconds.
fn compile(h: &HumanSpec, horizon: f64) -> Human {
    Human::new(h.height, Trajectory::compile(&h.motion, h.gait, horizon), h.gait)
}

fn home_pose(scenario: &Scenario, model: &RobotModel) -> Result<Vec<f64>, SimError> {
    let n = model.dof();
    let (key, q) = match scenario.task.home() {
        HomePose::Tcp { position, orientation } => {
            let q = crate::control::ik::solve_clear(
                model,
                model.tip(),
                scenario.robot.tcp_offset,
                *position,
                *orientation,
                &vec![0.0; n],
            )
            .map_err(|e| {
                invalid(
                    scenario,
                    "task.home_tcp",
                    None,
                    format!(
                        "is out of reach: the closest posture within the joint limits is {:.3} m and {:.1} deg \
                         away (damped least squares from the zero posture and {} more); move the target or give \
                         task.home_q",
                        e.position_m,
                        e.rotation_rad.to_degrees(),
                        crate::control::ik::STARTS
                    ),
                )
            })?;
            return Ok(q);
        }
        HomePose::Zero => ("task.home_q", vec![0.0; n]),
        HomePose::Si(v) => ("task.home_q", v.clone()),
        HomePose::Degrees(v) => ("task.home_q_deg", v.iter().map(|d| d.to_radians()).collect()),
    };
    if q.len() != n {
        return Err(invalid(scenario, key, None, format!("has {} values, the robot has {n} actuated joints", q.len())));
    }
    let degrees = key.ends_with("_deg");
    let show = |v: f64| if degrees { format!("{:.1}", v.to_degrees()) } else { format!("{v}") };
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
        if let Some(out) = model.limit_violation(i, q[i]) {
            return Err(invalid(
                scenario,
                &format!("{key}[{i}]"),
                Some(show(out.value)),
                format!("outside joint \"{}\" limits [{}, {}]", out.joint, show(out.lower), show(out.upper)),
            ));
        }
    }
    Ok(q)
}
