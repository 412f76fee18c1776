//! The human co-worker: a capsule mannequin, its walking gait and where it
//! walks.

pub mod body;
pub mod gait;
pub mod motion;

pub use body::{BODY_PARTS, Body, BodyPart, Mannequin};
pub use motion::{Gait, MotionSample, MotionSpec, RandomWalk, Trajectory, Waypoint};

/// A co-worker: its body dimensions and its compiled motion.
#[derive(Debug, Clone)]
pub struct Human {
    /// Body dimensions.
    pub mannequin: Mannequin,
    /// Where it walks.
    pub trajectory: Trajectory,
}

impl Human {
    /// A co-worker of `height` metres following `trajectory`.
    pub fn new(height: f64, trajectory: Trajectory) -> Self {
        Self { mannequin: Mannequin::new(height), trajectory }
    }

    /// Pose the body at time `t` (s). Returns the motion sample used.
    pub fn pose_at(&self, t: f64, body: &mut Body) -> MotionSample {
        let sample = self.trajectory.sample(t);
        gait::pose_body(&self.mannequin, &sample, body);
        sample
    }
}
