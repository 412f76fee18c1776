//! The plain, validated parts of a [`super::Scenario`]: what the rest of
//! safecell reads instead of the file's raw sections (`schema`). Values
//! that need the robot to be checked (per-joint lists, home poses) stay as
//! written here and are matched to the robot when the cell model is built.

use crate::human::{Gait, MotionSpec};
use crate::math::DVec3;
use crate::robot::RobotSource;

/// One value for every actuated joint, or one per joint (as written; the
/// count is checked against the robot).
#[derive(Debug, Clone, PartialEq)]
pub enum PerJoint {
    /// The same value for every joint.
    All(f64),
    /// One value per joint, in `q1..qn` order.
    Each(Vec<f64>),
}

impl PerJoint {
    /// The values for a robot of `n` actuated joints, or the count given
    /// when it is not `n`.
    pub fn resolve(&self, n: usize) -> Result<Vec<f64>, usize> {
        match self {
            PerJoint::All(v) => Ok(vec![*v; n]),
            PerJoint::Each(v) if v.len() == n => Ok(v.clone()),
            PerJoint::Each(v) => Err(v.len()),
        }
    }
}

/// The robot part of a scenario (checked against the model when the cell
/// is built).
#[derive(Debug, Clone, PartialEq)]
pub struct RobotSpec {
    /// Which robot and chain.
    pub source: RobotSource,
    /// TCP offset in the tip link frame (m).
    pub tcp_offset: DVec3,
    /// Acceleration limits (rad/s² or m/s²).
    pub max_joint_accel: PerJoint,
    /// First-order lag of the joint drives (s; 0 = ideal).
    pub drive_time_constant: f64,
    /// The robot's base frame in the world frame (`robot.base`; identity
    /// by default: the robot at the world's origin).
    pub base: crate::math::DAffine3,
    /// `robot.pedestal`: (height, radius) of a cylinder under the base
    /// frame's origin, down along the world's −Z (m).
    pub pedestal: Option<(f64, f64)>,
    /// `robot.max_tcp_accel`: the TCP's largest acceleration (m/s²).
    pub max_tcp_accel: Option<f64>,
}

/// The co-worker part of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct HumanSpec {
    /// Height (m).
    pub height: f64,
    /// Where it walks.
    pub motion: MotionSpec,
    /// Walking limits.
    pub gait: Gait,
}

/// `[safety]`: the ISO/TS 15066 speed and separation monitoring
/// parameters (see `safety::ssm`).
#[derive(Debug, Clone, PartialEq)]
pub struct SafetySpec {
    /// v_h (m/s).
    pub human_speed: f64,
    /// T_r (s).
    pub reaction_time: f64,
    /// Stop decelerations (rad/s² or m/s²); `None`: the robot's
    /// acceleration limits.
    pub stop_decel: Option<PerJoint>,
    /// C (m).
    pub intrusion: f64,
    /// Z_d (m).
    pub sensor_uncertainty: f64,
    /// Z_r (m).
    pub robot_uncertainty: f64,
    /// Monitor the closest point of every link (`safety.monitor =
    /// "every_link"`), not only P_r.
    pub every_link: bool,
}

/// Home (or resting) joint positions as written.
#[derive(Debug, Clone, PartialEq)]
pub enum HomePose {
    /// Not given: all joints at 0.
    Zero,
    /// `home_q` (rad or m).
    Si(Vec<f64>),
    /// `home_q_deg` (deg).
    Degrees(Vec<f64>),
    /// `home_tcp`: a TCP pose, solved by inverse kinematics when the robot
    /// is loaded.
    Tcp {
        /// TCP position (m, base frame).
        position: crate::math::DVec3,
        /// The tip link's orientation (base frame), or free.
        orientation: Option<crate::math::DQuat>,
    },
}

/// The task part of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum TaskSpec {
    /// Keep the resting pose.
    Hold {
        /// Resting pose.
        home: HomePose,
        /// Avoid labelling.
        switch: crate::control::AvoidSwitch,
    },
    /// Pick and place.
    PickAndPlace {
        /// Home pose.
        home: HomePose,
        /// Avoid switching.
        switch: crate::control::AvoidSwitch,
        /// Cell layout.
        layout: Box<crate::control::PickPlaceLayout>,
    },
}

impl TaskSpec {
    /// The home pose as written.
    pub fn home(&self) -> &HomePose {
        match self {
            TaskSpec::Hold { home, .. } | TaskSpec::PickAndPlace { home, .. } => home,
        }
    }

    /// The Avoid switch.
    pub fn switch(&self) -> &crate::control::AvoidSwitch {
        match self {
            TaskSpec::Hold { switch, .. } | TaskSpec::PickAndPlace { switch, .. } => switch,
        }
    }
}

/// A sensor as the scenario gives it (`[[sensor]]`); its mount is resolved
/// against the robot when the cell model is built.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorSpec {
    /// Name (unique; a folder name).
    pub name: String,
    /// What it measures, with its errors.
    pub kind: crate::perception::SensorKind,
    /// Position (m): in the world, or in `link`'s frame.
    pub position: DVec3,
    /// The point it looks at, in the same frame (m).
    pub look_at: DVec3,
    /// The robot link it is mounted on (`None`: fixed in the cell).
    pub link: Option<String>,
    /// Captures per second (Hz, > 0).
    pub rate: f64,
    /// Capture to delivery (s, ≥ 0).
    pub latency: f64,
    /// Seed of its noise and dropout.
    pub seed: u64,
}

/// `[perception]`: the pipeline's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerceptionSpec {
    /// The fixed-cell and self-filters' margin (m).
    pub margin: f64,
    /// The margins widen by this many σ(z) of a camera's depth noise.
    pub noise_sigmas: f64,
    /// A depth point needs this many others within `neighbor_radius` to
    /// be kept (0: keep all).
    pub min_neighbors: usize,
    /// See `min_neighbors` (m).
    pub neighbor_radius: f64,
    /// What the controller is given while nothing is seen.
    pub unseen: crate::perception::Unseen,
}
