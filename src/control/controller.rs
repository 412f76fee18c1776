//! The controller seam: each step asks a [`Controller`] for the joint
//! velocity command, given what the step has measured ([`StepInputs`]).
//!
//! The four built-in strategies are one controller, [`FieldController`]
//! (the potential field of eq. 1–8 with the strategy's repulsors). A
//! command that comes from outside — a script over the remote API, a
//! Python learner — is [`JointVelocities`]. Whatever the controller, the
//! step applies the drive lag and the joint limits after it, and integrates
//! the same way: no controller can move the robot past a limit.
//!
//! Frames and units: everything is in the world frame (the robot base's,
//! Z up), metres, seconds, radians; joint values in rad or m, their rates
//! in rad/s or m/s, one per actuated joint in `q1..qn` order.

use super::potential_field::{FieldInput, FieldParams, FieldTerms, Goal, PotentialField, Tool};
use super::strategy::{Strategy, anticipate};
use crate::geometry::Proximity;
use crate::math::DVec3;
use crate::robot::{KinematicState, RobotModel};
use crate::safety::SsmState;

/// What a controller sees at step k (time t = k·dt), all measured before
/// the command: the robot at q_k, the co-worker at t, the task's goal.
#[derive(Debug, Clone, Copy)]
pub struct StepInputs<'a> {
    /// t = k·dt (s).
    pub time: f64,
    /// Control period dt (s): the command is held from t to t + dt.
    pub dt: f64,
    /// The robot.
    pub robot: &'a RobotModel,
    /// Joint positions q_k (rad or m).
    pub q: &'a [f64],
    /// The joint velocities applied over the previous step, q̇_{k−1}
    /// (after limits; zero at k = 0).
    pub qd_prev: &'a [f64],
    /// Forward kinematics at q_k: every link's pose in the world frame.
    pub kinematics: &'a KinematicState,
    /// The tool: its link, TCP position and orientation (world).
    pub tool: Tool,
    /// Linear columns of the 6×n tool Jacobian at the TCP (world).
    pub tool_linear: &'a [DVec3],
    /// Angular columns of the tool Jacobian (world).
    pub tool_angular: &'a [DVec3],
    /// The task's goal for the TCP at this step (position, velocity fed
    /// forward, orientation).
    pub goal: Goal,
    /// The closest robot–co-worker pair (d_min, P_r, P_o, S, link, part),
    /// over every co-worker.
    pub proximity: Proximity,
    /// The closest pair of every link nearer than
    /// [`Controller::per_link_cutoff`], in the order the links first appear
    /// in the geometry, for each co-worker in turn (a link near two
    /// co-workers has a pair for each); empty when the controller asks for
    /// none. With sensors, the perceived co-workers are one point set.
    pub per_link: &'a [Proximity],
    /// The nearest co-worker's floor velocity (world, m/s; z = 0); with
    /// sensors, the perceived set's centroid velocity.
    pub coworker_velocity: DVec3,
    /// ISO/TS 15066 monitoring of this step, S_p from q̇_{k−1}; `scale` is
    /// the `ssm_scaling` gate's speed scale s (1 under other strategies),
    /// already applied to the task's clock.
    pub ssm: SsmState,
    /// The potential field's gains in effect.
    pub gains: &'a FieldParams,
}

/// Something that commands the joints each step.
pub trait Controller {
    /// The distance below which this controller wants each link's closest
    /// pair in [`StepInputs::per_link`] (m), or `None` for none (the
    /// default: the per-link query costs a second distance search).
    fn per_link_cutoff(&self, gains: &FieldParams) -> Option<f64> {
        let _ = gains;
        None
    }

    /// Write the joint velocity command q̇_cmd (one per actuated joint,
    /// rad/s or m/s) into `qd`, and return the terms to log (the potential
    /// field's; zero where a controller has none).
    fn command(&mut self, inputs: &StepInputs<'_>, qd: &mut [f64]) -> FieldTerms;
}

/// The built-in controller: the potential field of eq. 1–8, with the
/// repulsors of `strategy` (see [`crate::control::strategy`]). Its state,
/// the attraction's integral, and its scratch are borrowed from the
/// caller, so that the state lives with the rest of the cell's.
#[derive(Debug)]
pub struct FieldController<'s> {
    /// Which points repel.
    pub strategy: Strategy,
    /// ∫e dt (m·s), the PI attraction's integral.
    pub integral: &'s mut DVec3,
    /// The field's scratch.
    pub field: &'s mut PotentialField,
    /// Scratch: this step's repulsors.
    pub repulsors: &'s mut Vec<Proximity>,
}

impl Controller for FieldController<'_> {
    fn per_link_cutoff(&self, gains: &FieldParams) -> Option<f64> {
        (self.strategy == Strategy::MultiPoint).then_some(gains.d0)
    }

    fn command(&mut self, inputs: &StepInputs<'_>, qd: &mut [f64]) -> FieldTerms {
        self.repulsors.clear();
        match self.strategy {
            Strategy::Paper | Strategy::SsmScaling(_) => self.repulsors.push(inputs.proximity),
            Strategy::MultiPoint => self.repulsors.extend_from_slice(inputs.per_link),
            Strategy::Predictive { predict_time } => {
                self.repulsors.push(anticipate(&inputs.proximity, inputs.coworker_velocity, predict_time))
            }
        }
        let input = FieldInput {
            model: inputs.robot,
            q: inputs.q,
            kinematics: inputs.kinematics,
            tool: inputs.tool,
            tool_linear: inputs.tool_linear,
            tool_angular: inputs.tool_angular,
            goal: inputs.goal,
            repulsors: self.repulsors,
            attraction_scale: inputs.ssm.scale,
            dt: inputs.dt,
        };
        self.field.command(inputs.gains, self.integral, &input, qd)
    }
}

/// A command from outside: these joint velocities (rad/s or m/s, one per
/// actuated joint), whatever the step measured. The step still applies the
/// drive lag and the limits to them.
#[derive(Debug, Clone, Copy)]
pub struct JointVelocities<'a>(pub &'a [f64]);

impl Controller for JointVelocities<'_> {
    fn command(&mut self, _inputs: &StepInputs<'_>, qd: &mut [f64]) -> FieldTerms {
        for (out, v) in qd.iter_mut().zip(self.0.iter().chain(std::iter::repeat(&0.0))) {
            *out = *v;
        }
        FieldTerms::default()
    }
}
