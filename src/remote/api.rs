//! The functions a remote client calls: `zmqRemoteApi.*` (the client's
//! handshake), `sim.*` with CoppeliaSim's signatures and return shapes, and
//! safecell's own `safecell.*` (closest points, Jacobians, SSM, and batched
//! calls for a control cycle in one round trip).
//!
//! Frames and units as in CoppeliaSim: positions in m in the frame of the
//! `relative to` handle (`sim.handle_world` = −1 for the world, the robot's
//! base frame, Z up); quaternions `[x, y, z, w]`; Euler angles `[α, β, γ]`
//! with R = Rx(α)·Ry(β)·Rz(γ); matrices 3×4 row by row `[R | p]`; joint
//! values in rad or m.

use ciborium::Value;

use super::args::{Args, CallError, CallResult, int, list, map, num, text};
use super::cell::{ControllerMode, RemoteCell, SimulationState, Target};
use super::tree::{COWORKER, Object};
use crate::geometry::Proximity;
use crate::math::{DAffine3, DMat3, DQuat, DVec3, quat_of};
use crate::robot::{JointKind, point_jacobian};

/// `sim.handle_world`.
pub const HANDLE_WORLD: i64 = -1;

/// The functions of a module, for `zmqRemoteApi.info`.
const SIM_FUNCTIONS: &[&str] = &[
    "getObject",
    "getObjectAlias",
    "getObjectType",
    "startSimulation",
    "stopSimulation",
    "pauseSimulation",
    "getSimulationState",
    "getSimulationTime",
    "getSimulationTimeStep",
    "setStepping",
    "step",
    "getJointPosition",
    "getJointVelocity",
    "setJointTargetVelocity",
    "setJointTargetPosition",
    "setJointPosition",
    "getJointInterval",
    "getJointType",
    "getObjectPosition",
    "getObjectQuaternion",
    "getObjectOrientation",
    "getObjectMatrix",
    "checkDistance",
    "addLog",
    "quitSimulator",
];

/// `sim`'s constants.
const SIM_CONSTANTS: &[(&str, i64)] = &[
    ("handle_world", -1),
    ("handle_all", -2),
    ("handle_parent", -11),
    ("simulation_stopped", 0x00),
    ("simulation_paused", 0x08),
    ("simulation_advancing", 0x10),
    ("simulation_advancing_firstafterstop", 0x10),
    ("simulation_advancing_running", 0x11),
    ("simulation_advancing_lastbeforepause", 0x13),
    ("simulation_advancing_firstafterpause", 0x14),
    ("simulation_advancing_abouttostop", 0x15),
    ("simulation_advancing_lastbeforestop", 0x16),
    ("sceneobject_shape", 0),
    ("sceneobject_joint", 1),
    ("sceneobject_dummy", 4),
    ("object_shape_type", 0),
    ("object_joint_type", 1),
    ("object_dummy_type", 4),
    ("objecttype_collection", 115),
    ("joint_revolute", 10),
    ("joint_prismatic", 11),
    ("joint_revolute_subtype", 10),
    ("joint_prismatic_subtype", 11),
    ("verbosity_none", 100),
    ("verbosity_errors", 200),
    ("verbosity_warnings", 300),
    ("verbosity_loadinfos", 400),
    ("verbosity_scripterrors", 420),
    ("verbosity_scriptwarnings", 430),
    ("verbosity_scriptinfos", 450),
    ("verbosity_msgs", 450),
    ("verbosity_infos", 500),
    ("verbosity_debug", 600),
];

/// `safecell`'s functions.
const SAFECELL_FUNCTIONS: &[&str] = &[
    "getInfo",
    "getClosestPoints",
    "getToolJacobian",
    "getPointJacobian",
    "getSsm",
    "getJointPositions",
    "getJointVelocities",
    "setJointTargetVelocities",
    "getState",
    "stepWith",
];

/// What a call asks of the server besides its reply.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Effect {
    /// Nothing.
    None,
    /// `sim.quitSimulator`: stop serving after this reply.
    Quit,
}

impl RemoteCell {
    /// Call `func` with `args`; its return values, or CoppeliaSim's error
    /// text.
    pub fn call(&mut self, func: &str, args: &[Value]) -> (CallResult, Effect) {
        let a = Args::new(func, args);
        let mut effect = Effect::None;
        let result = match func {
            "zmqRemoteApi.require" => self.require(&a),
            "zmqRemoteApi.info" => info(&a),
            // The client's answers to callbacks and waits, which this
            // server never asks for.
            "_*executed*_" | "_*end*_" => Ok(Vec::new()),
            "sim.quitSimulator" => {
                effect = Effect::Quit;
                self.stop().map(|_| Vec::new()).map_err(|e| a.error(e))
            }
            _ => match func.split_once('.') {
                Some(("sim", name)) if SIM_FUNCTIONS.contains(&name) => self.sim(name, &a),
                Some(("safecell", name)) if SAFECELL_FUNCTIONS.contains(&name) => self.safecell(name, &a),
                _ => Err(CallError(format!("No such function: {func}"))),
            },
        };
        (result, effect)
    }

    fn require(&self, a: &Args<'_>) -> CallResult {
        match a.text(0, "module")? {
            "sim" | "safecell" => Ok(Vec::new()),
            other => {
                Err(a.error(format!("module '{other}' not found: safecell serves the modules 'sim' and 'safecell'")))
            }
        }
    }

    /// The tree entry of a handle argument.
    fn entry(&self, a: &Args<'_>, i: usize) -> Result<Object, CallError> {
        let h = a.int(i, "handle")?;
        self.tree.get(h).map(|e| e.object).ok_or_else(|| a.error("Object does not exist."))
    }

    /// The actuated joint of a handle argument.
    fn joint(&self, a: &Args<'_>, i: usize) -> Result<usize, CallError> {
        match self.entry(a, i)? {
            Object::Joint(j) => Ok(j),
            _ => Err(a.error("Object is not a joint.")),
        }
    }

    /// The world pose of an object (CoppeliaSim's "absolute" pose).
    fn pose(&mut self, object: Object) -> DAffine3 {
        let (base, tool) = (self.model.robot().base(), self.model.tool().0);
        let joints: Vec<(crate::robot::LinkId, DAffine3)> = self
            .model
            .robot()
            .dofs()
            .iter()
            .map(|j| {
                let joint = self.model.robot().joint(*j);
                (joint.parent, joint.origin)
            })
            .collect();
        let s = self.sensed();
        match object {
            Object::RobotBase | Object::RobotCollection => *s.kin.link_pose(base),
            Object::Link(l) => *s.kin.link_pose(l),
            Object::Joint(i) => *s.kin.link_pose(joints[i].0) * joints[i].1,
            Object::Tcp => {
                let r = s.kin.link_pose(tool).matrix3;
                DAffine3::from_mat3_translation(r, s.tcp)
            }
            // (The collection's frame is the first co-worker's.)
            Object::Coworker(_) | Object::CoworkerCollection => {
                let i = if let Object::Coworker(i) = object { i } else { 0 };
                let p = s.bodies[i].reference;
                let heading = DQuat::from_rotation_z(s.motions[i].heading);
                DAffine3::from_rotation_translation(heading, DVec3::new(p.x, p.y, 0.0))
            }
            Object::Part(i, part) => DAffine3::from_rotation_translation(
                DQuat::from_rotation_z(s.motions[i].heading),
                s.bodies[i].part(part).center(),
            ),
        }
    }

    /// The pose of argument `i`'s object in the frame of argument `j`'s
    /// (`sim.handle_world` by default).
    fn relative_pose(&mut self, a: &Args<'_>, i: usize, j: usize) -> Result<DAffine3, CallError> {
        let object = self.entry(a, i)?;
        let rel = a.int_or(j, "relative to", HANDLE_WORLD)?;
        let pose = self.pose(object);
        if rel == HANDLE_WORLD {
            return Ok(pose);
        }
        let frame = self.tree.get(rel).map(|e| e.object).ok_or_else(|| a.error("Object does not exist."))?;
        Ok(self.pose(frame).inverse() * pose)
    }

    fn sim(&mut self, name: &str, a: &Args<'_>) -> CallResult {
        let write = |e: crate::output::OutputError| a.error(e);
        match name {
            "getObject" => {
                let path = a.text(0, "path")?;
                let no_error = match a.value(1) {
                    Some(Value::Map(options)) => options
                        .iter()
                        .any(|(k, v)| matches!((k, v), (Value::Text(k), Value::Bool(true)) if k == "noError")),
                    _ => false,
                };
                match self.tree.find(path) {
                    Some(e) => Ok(vec![int(e.handle)]),
                    None if no_error => Ok(vec![int(-1)]),
                    None => Err(a.error("Object does not exist.")),
                }
            }
            "getObjectAlias" => {
                let h = a.int(0, "handle")?;
                let options = a.int_or(1, "options", -1)?;
                let e = self.tree.get(h).ok_or_else(|| a.error("Object does not exist."))?;
                // Options 0/−1: the alias; otherwise the full path.
                Ok(vec![text(if options <= 0 || options == 1 { e.alias.clone() } else { e.path.clone() })])
            }
            "getObjectType" => Ok(vec![int(match self.entry(a, 0)? {
                Object::Joint(_) => 1,
                Object::Tcp | Object::Coworker(_) => 4,
                Object::RobotCollection | Object::CoworkerCollection => 115,
                _ => 0,
            })]),
            "startSimulation" => self.start().map(|()| vec![int(1)]).map_err(write),
            "stopSimulation" => self.stop().map(|_| vec![int(1)]).map_err(write),
            "pauseSimulation" => {
                self.pause();
                Ok(vec![int(1)])
            }
            "getSimulationState" => Ok(vec![int(self.simulation.code())]),
            "getSimulationTime" => Ok(vec![num(self.time())]),
            "getSimulationTimeStep" => Ok(vec![num(self.model.dt())]),
            "setStepping" => {
                let enable = if a.has(0) { a.boolean(0, "enabled")? } else { true };
                let before = self.stepping;
                self.stepping = if enable { before + 1 } else { before.saturating_sub(1) };
                Ok(vec![int(i64::from(before))])
            }
            "step" => self.step().map(|()| Vec::new()).map_err(write),
            "getJointPosition" => {
                let j = self.joint(a, 0)?;
                Ok(vec![num(self.state.q()[j])])
            }
            "getJointVelocity" => {
                let j = self.joint(a, 0)?;
                Ok(vec![num(self.state.qd()[j])])
            }
            "setJointTargetVelocity" | "setJointTargetPosition" => {
                let j = self.joint(a, 0)?;
                let value = a.number(1, if name == "setJointTargetVelocity" { "velocity" } else { "position" })?;
                self.refuse_targets(a)?;
                self.targets[j] =
                    if name == "setJointTargetVelocity" { Target::Velocity(value) } else { Target::Position(value) };
                Ok(Vec::new())
            }
            "setJointPosition" => {
                let j = self.joint(a, 0)?;
                let p = a.number(1, "position")?;
                self.refuse_targets(a)?;
                let model = std::sync::Arc::clone(&self.model);
                self.state.set_joint_position(&model, j, p);
                self.invalidate();
                Ok(Vec::new())
            }
            "getJointInterval" => {
                let j = self.joint(a, 0)?;
                let robot = self.model.robot();
                let joint = robot.joint(robot.dofs()[j]);
                let (lo, hi) = (joint.limits.lower, joint.limits.upper);
                let cyclic = joint.kind == JointKind::Continuous;
                let interval =
                    if cyclic { list([-std::f64::consts::PI, std::f64::consts::TAU]) } else { list([lo, hi - lo]) };
                Ok(vec![Value::Bool(cyclic), interval])
            }
            "getJointType" => {
                let j = self.joint(a, 0)?;
                let robot = self.model.robot();
                Ok(vec![int(if robot.joint(robot.dofs()[j]).kind == JointKind::Prismatic { 11 } else { 10 })])
            }
            "getObjectPosition" => Ok(vec![list(self.relative_pose(a, 0, 1)?.translation.to_array())]),
            "getObjectQuaternion" => {
                let q = quat_of(&self.relative_pose(a, 0, 1)?);
                Ok(vec![list([q.x, q.y, q.z, q.w])])
            }
            "getObjectOrientation" => {
                let r = self.relative_pose(a, 0, 1)?.matrix3;
                Ok(vec![list(euler_xyz(&r))])
            }
            "getObjectMatrix" => {
                let p = self.relative_pose(a, 0, 1)?;
                let (r, t) = (p.matrix3, p.translation);
                Ok(vec![list([
                    r.x_axis.x, r.y_axis.x, r.z_axis.x, t.x, r.x_axis.y, r.y_axis.y, r.z_axis.y, t.y, r.x_axis.z,
                    r.y_axis.z, r.z_axis.z, t.z,
                ])])
            }
            "checkDistance" => self.check_distance(a),
            "addLog" => {
                let message = a.text(1, "message")?;
                eprintln!("[client] {message}");
                Ok(Vec::new())
            }
            _ => Err(CallError(format!("No such function: sim.{name}"))),
        }
    }

    fn refuse_targets(&self, a: &Args<'_>) -> Result<(), CallError> {
        match self.mode {
            ControllerMode::Client => Ok(()),
            ControllerMode::Builtin => Err(a.error(
                "joint commands are refused: this server runs safecell's own controller (--controller builtin)",
            )),
        }
    }

    /// `checkDistance(entity1, entity2, threshold)`: `result, [x1, y1, z1,
    /// x2, y2, z2, d], [h1, h2]`. One entity is the robot (its collection,
    /// its base or one link), the other the co-workers (their collection),
    /// one co-worker (`/Bill`, `/Bill[1]`) or one part of one. The whole
    /// robot against the collection is the trace's d_min exactly.
    fn check_distance(&mut self, a: &Args<'_>) -> CallResult {
        let (e1, e2) = (self.entry(a, 0)?, self.entry(a, 1)?);
        let threshold = a.number_or(2, "threshold", 0.0)?;
        let robot_side = |o: Object| match o {
            Object::RobotCollection | Object::RobotBase => Some(None),
            Object::Link(l) => Some(Some(l)),
            _ => None,
        };
        // (which co-worker, which part)
        let coworker_side = |o: Object| match o {
            Object::CoworkerCollection => Some((None, None)),
            Object::Coworker(i) => Some((Some(i), None)),
            Object::Part(i, p) => Some((Some(i), Some(p))),
            _ => None,
        };
        let (robot, coworker, swapped) = match (robot_side(e1), coworker_side(e2), robot_side(e2), coworker_side(e1)) {
            (Some(r), Some(c), _, _) => (r, c, false),
            (_, _, Some(r), Some(c)) => (r, c, true),
            _ => {
                return Err(a.error(
                    "safecell measures the distance between the robot (the collection 'robot', its base or a link) \
                     and a co-worker (the collection 'coworker', /Bill, /Bill[1], … or one of their parts)",
                ));
            }
        };
        let geometry = self.state.settings().geometry;
        let model = std::sync::Arc::clone(&self.model);
        let found: Option<(usize, Proximity)> = if robot.is_none() && coworker == (None, None) {
            let s = self.sensed();
            Some((s.truth.coworker, s.proximity))
        } else {
            let s = self.sensed().clone();
            self.query.set_level(geometry);
            let (person, part) = coworker;
            let people = person.map_or(0..s.bodies.len(), |i| i..i + 1);
            let mut best: Option<(usize, Proximity)> = None;
            for i in people {
                let p = self.query.between(model.geometry(), s.kin.link_poses(), &s.bodies[i], robot, part);
                if let Some(p) = p
                    && best.is_none_or(|(_, b)| p.distance < b.distance)
                {
                    best = Some((i, p));
                }
            }
            best
        };
        let Some((person, p)) = found else {
            return Err(a.error("the link has no collision geometry: no distance to measure"));
        };
        let (h_robot, h_part) = (self.tree.link(p.link), self.tree.part(person, p.part));
        let ((p1, h1), (p2, h2)) = if swapped {
            ((p.human_point, h_part), (p.robot_point, h_robot))
        } else {
            ((p.robot_point, h_robot), (p.human_point, h_part))
        };
        let within = threshold <= 0.0 || p.distance < threshold;
        Ok(vec![
            int(i64::from(within)),
            list([p1.x, p1.y, p1.z, p2.x, p2.y, p2.z, p.distance]),
            Value::Array(vec![int(h1), int(h2)]),
        ])
    }

    fn safecell(&mut self, name: &str, a: &Args<'_>) -> CallResult {
        let write = |e: crate::output::OutputError| a.error(e);
        match name {
            "getInfo" => {
                let robot = self.model.robot();
                let joints: Vec<Value> = (0..robot.dof()).map(|i| text(robot.dof_name(i))).collect();
                let handles: Vec<Value> = (0..robot.dof()).map(|i| int(self.tree.joint(i))).collect();
                Ok(vec![map(vec![
                    ("scenario", text(self.model.name())),
                    ("robot", text(robot.name.clone())),
                    ("coworker", text(format!("/{COWORKER}"))),
                    ("coworkers", int(self.model.humans().len() as i64)),
                    ("dof", int(robot.dof() as i64)),
                    ("jointNames", Value::Array(joints)),
                    ("jointHandles", Value::Array(handles)),
                    ("dt", num(self.model.dt())),
                    ("geometry", text(format!("{:?}", self.state.settings().geometry).to_lowercase())),
                    ("d0", num(self.state.settings().gains.d0)),
                    ("controller", text(if self.mode == ControllerMode::Client { "client" } else { "builtin" })),
                ])])
            }
            "getClosestPoints" => {
                let s = self.sensed();
                let (person, p) = (s.truth.coworker, s.proximity);
                Ok(vec![self.proximity_map(person, &p)])
            }
            "getToolJacobian" => {
                let s = self.sensed();
                Ok(vec![jacobian_rows(&s.tool_linear, Some(&s.tool_angular))])
            }
            "getPointJacobian" => {
                let link = match self.entry(a, 0)? {
                    Object::Link(l) => l,
                    _ => return Err(a.error("argument #1 must be a link's handle")),
                };
                let point = a.numbers(1, "point", Some(3))?;
                let model = std::sync::Arc::clone(&self.model);
                let s = self.sensed();
                let mut lin = vec![DVec3::ZERO; model.robot().dof()];
                point_jacobian(model.robot(), &s.kin, link, DVec3::new(point[0], point[1], point[2]), &mut lin);
                Ok(vec![jacobian_rows(&lin, None)])
            }
            "getSsm" => {
                let m = self.sensed().ssm;
                Ok(vec![map(vec![
                    ("protectiveDistance", num(m.s_p)),
                    ("margin", num(m.margin)),
                    ("robotSpeed", num(m.robot_speed)),
                    ("stopTime", num(m.stop_time)),
                ])])
            }
            "getJointPositions" => Ok(vec![list(self.state.q().to_vec())]),
            "getJointVelocities" => Ok(vec![list(self.state.qd().to_vec())]),
            "setJointTargetVelocities" => {
                let v = a.numbers(0, "velocities", Some(self.targets.len()))?;
                self.refuse_targets(a)?;
                self.targets.iter_mut().zip(v).for_each(|(t, v)| *t = Target::Velocity(v));
                Ok(Vec::new())
            }
            "getState" => Ok(vec![self.state_map()]),
            "stepWith" => {
                if a.has(0) {
                    let v = a.numbers(0, "velocities", Some(self.targets.len()))?;
                    self.refuse_targets(a)?;
                    self.targets.iter_mut().zip(v).for_each(|(t, v)| *t = Target::Velocity(v));
                }
                if self.simulation != SimulationState::Running {
                    return Err(a.error("the simulation is not running: call sim.startSimulation() first"));
                }
                self.step().map_err(write)?;
                Ok(vec![self.state_map()])
            }
            _ => Err(CallError(format!("No such function: safecell.{name}"))),
        }
    }

    /// A closest pair as a map; `person` is the co-worker it is to (the
    /// nearest on the true bodies: a perceived point's owner is unknown).
    fn proximity_map(&self, person: usize, p: &Proximity) -> Value {
        map(vec![
            ("distance", num(p.distance)),
            ("robotPoint", list(p.robot_point.to_array())),
            ("humanPoint", list(p.human_point.to_array())),
            ("direction", list(p.direction.to_array())),
            ("link", int(self.tree.link(p.link))),
            ("part", int(self.tree.part(person, p.part))),
            ("coworker", int(self.tree.part(person, None))),
            ("linkName", text(self.model.robot().link(p.link).name.clone())),
            ("partName", text(p.part.map_or("", |q| q.name()))),
        ])
    }

    /// Everything a control cycle reads, in one map: time, joints, the
    /// tool, the closest pair with the point Jacobian at P_r, SSM, task.
    fn state_map(&mut self) -> Value {
        let model = std::sync::Arc::clone(&self.model);
        let s = self.sensed().clone();
        let p = s.proximity;
        let mut pr = vec![DVec3::ZERO; model.robot().dof()];
        point_jacobian(model.robot(), &s.kin, p.link, p.robot_point, &mut pr);
        let q = quat_of(&s.tool_pose);
        // The limits at work: what the client asked of each joint (NaN where
        // safecell's controller commands it) beside what was applied.
        let targets = self.targets.iter().map(|t| match *t {
            Target::Velocity(v) => v,
            Target::Position(p) => p,
            Target::None => f64::NAN,
        });
        let speed_scale = self.state.frame(&model).speed_scale;
        map(vec![
            ("time", num(s.time)),
            ("q", list(self.state.q().to_vec())),
            ("qd", list(self.state.qd().to_vec())),
            ("targets", list(targets)),
            ("speedScale", num(speed_scale)),
            ("tcp", list(s.tcp.to_array())),
            ("tcpQuaternion", list([q.x, q.y, q.z, q.w])),
            ("toolJacobian", jacobian_rows(&s.tool_linear, Some(&s.tool_angular))),
            ("closest", self.proximity_map(s.truth.coworker, &p)),
            ("pointJacobian", jacobian_rows(&pr, None)),
            ("protectiveDistance", num(s.ssm.s_p)),
            ("margin", num(s.ssm.margin)),
            ("state", text(self.state.task().state().name())),
            ("cycles", int(i64::from(self.state.task().cycles()))),
        ])
    }
}

/// The rows of a Jacobian: 3 linear (and 3 angular) rows of n columns.
fn jacobian_rows(linear: &[DVec3], angular: Option<&[DVec3]>) -> Value {
    let row = |cols: &[DVec3], k: usize| list(cols.iter().map(|c| c[k]));
    let mut rows: Vec<Value> = (0..3).map(|k| row(linear, k)).collect();
    if let Some(angular) = angular {
        rows.extend((0..3).map(|k| row(angular, k)));
    }
    Value::Array(rows)
}

/// CoppeliaSim's Euler angles of a rotation: R = Rx(α)·Ry(β)·Rz(γ).
pub fn euler_xyz(r: &DMat3) -> [f64; 3] {
    // R[0][2] = sin β (row 0, column 2); the rest from the first row and
    // the last column.
    let (r02, r12, r22) = (r.z_axis.x, r.z_axis.y, r.z_axis.z);
    let (r00, r01) = (r.x_axis.x, r.y_axis.x);
    let beta = r02.clamp(-1.0, 1.0).asin();
    if r02.abs() < 1.0 - 1e-12 {
        [(-r12).atan2(r22), beta, (-r01).atan2(r00)]
    } else {
        // Gimbal lock: γ = 0, α from the rest.
        let (r10, r11) = (r.x_axis.y, r.y_axis.y);
        [r10.atan2(r11), beta, 0.0]
    }
}

fn info(a: &Args<'_>) -> CallResult {
    let module = a.text(0, "module")?;
    let func = |name: &str| (Value::Text(name.to_string()), map(vec![("func", Value::Map(Vec::new()))]));
    let entries: Vec<(Value, Value)> = match module {
        "sim" => SIM_FUNCTIONS
            .iter()
            .map(|f| func(f))
            .chain(SIM_CONSTANTS.iter().map(|(k, v)| (Value::Text(k.to_string()), map(vec![("const", int(*v))]))))
            .collect(),
        "safecell" => SAFECELL_FUNCTIONS.iter().map(|f| func(f)).collect(),
        other => return Err(a.error(format!("module '{other}' not found"))),
    };
    Ok(vec![Value::Map(entries)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_angles_recompose() {
        for (a, b, c) in [(0.3, -0.4, 1.2), (-2.0, 0.1, -0.7), (0.0, 0.0, 0.0)] {
            let r = DMat3::from_rotation_x(a) * DMat3::from_rotation_y(b) * DMat3::from_rotation_z(c);
            let [x, y, z] = euler_xyz(&r);
            let back = DMat3::from_rotation_x(x) * DMat3::from_rotation_y(y) * DMat3::from_rotation_z(z);
            assert!((back - r).abs_diff_eq(DMat3::ZERO, 1e-12), "{a} {b} {c} -> {x} {y} {z}");
        }
    }
}
