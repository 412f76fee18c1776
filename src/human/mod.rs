//! The human co-worker: a capsule mannequin, its walking gait and where it
//! walks.

pub mod body;
pub mod gait;
pub mod motion;

pub use body::{BODY_PARTS, Body, BodyPart, Mannequin};
pub use motion::{Gait, MotionSample, MotionSpec, RandomWalk, Trajectory, Waypoint};

/// A co-worker: its body dimensions and its compiled motion, possibly
/// redirected at run time (a detour, e.g. dragged in the viewer).
#[derive(Debug, Clone)]
pub struct Human {
    /// Body dimensions.
    pub mannequin: Mannequin,
    /// Where it walks.
    pub trajectory: Trajectory,
    gait: Gait,
    detour: Option<Detour>,
}

/// A walk that replaces the scenario motion from `start` on.
#[derive(Debug, Clone)]
struct Detour {
    /// Simulated time the detour begins (s).
    start: f64,
    /// The detour, in time since `start`.
    path: Trajectory,
    /// Resume the scenario motion afterwards at this time of its own
    /// timeline, or stand at the end of the detour.
    resume_at: Option<f64>,
}

impl Human {
    /// A co-worker of `height` metres following `trajectory` with `gait`.
    pub fn new(height: f64, trajectory: Trajectory, gait: Gait) -> Self {
        Self { mannequin: Mannequin::new(height), trajectory, gait, detour: None }
    }

    /// The motion at time `t` (s): a pure function of `t` and of the
    /// detours given so far.
    pub fn sample(&self, t: f64) -> MotionSample {
        let Some(d) = self.detour.as_ref().filter(|d| t >= d.start) else { return self.trajectory.sample(t) };
        let local = t - d.start;
        let end = d.path.end_time();
        match d.resume_at {
            Some(resume) if local >= end => {
                // Back on the scenario's path: its timeline resumes where it
                // was left, and the distance walked keeps counting.
                let mut s = self.trajectory.sample(resume + (local - end));
                s.distance += d.path.sample(end).distance - self.trajectory.sample(resume).distance;
                s
            }
            _ => d.path.sample(local),
        }
    }

    /// Pose the body at time `t` (s). Returns the motion sample used.
    pub fn pose_at(&self, t: f64, body: &mut Body) -> MotionSample {
        let sample = self.sample(t);
        gait::pose_body(&self.mannequin, &sample, body);
        sample
    }

    /// From time `t`, walk to `target` at `speed`; then stand there, or
    /// (`resume`) walk back to where the scenario motion was left and
    /// continue it.
    pub fn redirect(&mut self, t: f64, target: crate::math::DVec2, speed: f64, resume: bool) {
        let now = self.sample(t);
        // The scenario timeline resumes where the first detour left it.
        let resume_time = self.detour.as_ref().and_then(|d| d.resume_at).unwrap_or(t);
        let back = resume.then(|| self.trajectory.sample(resume_time).position);
        let path = Trajectory::detour(&now, target, speed, back, self.gait);
        self.detour = Some(Detour { start: t, path, resume_at: resume.then_some(resume_time) });
    }
}
