//! The human co-worker: a capsule mannequin, its walking gait and where it
//! walks.

pub mod body;
pub mod gait;
pub mod motion;

pub use body::{BODY_PARTS, Body, BodyPart, Mannequin};
pub use motion::{Gait, MotionSample, MotionSpec, RandomWalk, Trajectory, Waypoint};

/// The random-walk seed of co-worker `index` (0-based, file order) in a
/// run seeded `seed`: co-worker 0 walks `seed` itself (a one-person cell
/// walks as it always has), every other co-worker a stream of its own,
/// `splitmix64(seed + index · 0x9E37_79B9_7F4A_7C15)`, so that no two
/// co-workers of one run, nor co-worker i of seed s and co-worker j of seed
/// s + 1, walk the same. The default `human[i].seed` is
/// `coworker_seed(1, i)`; a sweep's episode seed s gives each co-worker
/// `coworker_seed(s, i)`.
pub fn coworker_seed(seed: u64, index: usize) -> u64 {
    if index == 0 {
        return seed;
    }
    let mut z = seed.wrapping_add((index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A co-worker: its body dimensions and its compiled motion. What changes
/// at run time — a detour, e.g. dragged in the viewer — is a [`Detour`],
/// kept by the caller and passed in.
#[derive(Debug, Clone)]
pub struct Human {
    /// Body dimensions.
    pub mannequin: Mannequin,
    /// Where it walks.
    pub trajectory: Trajectory,
    gait: Gait,
}

/// A walk that replaces the scenario motion from its start on (the
/// co-worker's only run-time state).
#[derive(Debug, Clone, PartialEq)]
pub struct Detour {
    /// Simulated time the detour begins (s).
    start: f64,
    /// The detour, in time since `start`.
    path: Trajectory,
    /// Resume the scenario motion afterwards at this time of its own
    /// timeline, or stand at the end of the detour.
    resume_at: Option<f64>,
    /// Time (s) to get back up to the resumed motion's speed, v / accel.
    ramp: f64,
}

impl Detour {
    /// How far the scenario's timeline has run `u` seconds after the
    /// detour ends: it starts at rest and speeds up at a constant rate over
    /// `ramp`, `τ(u) = u² / (2 ramp)`, then runs at real time (`u − ramp/2`),
    /// so the co-worker does not jump from standing to walking speed. Also
    /// returns the rate dτ/du.
    fn warp(&self, u: f64) -> (f64, f64) {
        if u >= self.ramp { (u - 0.5 * self.ramp, 1.0) } else { (u * u / (2.0 * self.ramp), u / self.ramp) }
    }
}

impl Human {
    /// A co-worker of `height` metres following `trajectory` with `gait`.
    pub fn new(height: f64, trajectory: Trajectory, gait: Gait) -> Self {
        Self { mannequin: Mannequin::new(height), trajectory, gait }
    }

    /// The walking limits.
    pub fn gait(&self) -> Gait {
        self.gait
    }

    /// The motion at time `t` (s): a pure function of `t` and of the
    /// detour in force.
    pub fn sample(&self, detour: Option<&Detour>, t: f64) -> MotionSample {
        let Some(d) = detour.filter(|d| t >= d.start) else { return self.trajectory.sample(t) };
        let local = t - d.start;
        let end = d.path.end_time();
        match d.resume_at {
            Some(resume) if local >= end => {
                // Back on the scenario's path: its timeline resumes where it
                // was left (speeding up from rest), and the distance walked
                // keeps counting.
                let (tau, rate) = d.warp(local - end);
                let mut s = self.trajectory.sample(resume + tau);
                s.distance += d.path.sample(end).distance - self.trajectory.sample(resume).distance;
                s.speed *= rate;
                s.velocity *= rate;
                s
            }
            _ => d.path.sample(local),
        }
    }

    /// Where on the scenario's own timeline the co-worker is (or left it)
    /// at time `t`: the timeline stands still while a detour lasts, and runs
    /// on once the co-worker is back on its path.
    fn timeline_at(detour: Option<&Detour>, t: f64) -> f64 {
        match detour {
            Some(d) if t >= d.start => {
                let end = d.start + d.path.end_time();
                match d.resume_at {
                    Some(r) if t >= end => r + d.warp(t - end).0,
                    Some(r) => r,
                    // It stood wherever it was dragged: the path was left
                    // when that detour began.
                    None => d.start.min(t),
                }
            }
            Some(d) => d.resume_at.unwrap_or(t),
            None => t,
        }
    }

    /// Pose the body at time `t` (s) under `detour`. Returns the motion
    /// sample used.
    pub fn pose_at(&self, detour: Option<&Detour>, t: f64, body: &mut Body) -> MotionSample {
        let sample = self.sample(detour, t);
        gait::pose_body(&self.mannequin, &sample, body);
        sample
    }

    /// As [`Self::pose_at`], through `memo`: the same body, bit for bit,
    /// without working out its posture again while the co-worker neither
    /// walks on nor changes speed ([`gait::PoseMemo`]).
    pub fn pose_at_memo(
        &self,
        detour: Option<&Detour>,
        t: f64,
        memo: &mut gait::PoseMemo,
        body: &mut Body,
    ) -> MotionSample {
        let sample = self.sample(detour, t);
        memo.pose(&self.mannequin, &sample, body);
        sample
    }

    /// The detour that, from time `t` on (with `current` in force until
    /// then), walks to `target` at `speed`; then stands there, or
    /// (`resume`) walks back to where the scenario motion was left and
    /// continues it.
    pub fn redirect(
        &self,
        current: Option<&Detour>,
        t: f64,
        target: crate::math::DVec2,
        speed: f64,
        resume: bool,
    ) -> Detour {
        let now = self.sample(current, t);
        let resume_time = Self::timeline_at(current, t);
        let rejoin = self.trajectory.sample(resume_time);
        let back = resume.then_some((rejoin.position, rejoin.heading));
        let path = Trajectory::detour(&now, target, speed, back, self.gait);
        let ramp = if resume && self.gait.accel > 0.0 { rejoin.speed / self.gait.accel } else { 0.0 };
        Detour { start: t, path, resume_at: resume.then_some(resume_time), ramp }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::DVec2;

    const GAIT: Gait = Gait { accel: 0.5, turn_rate: 2.0, start_delay: 0.0 };

    fn walker() -> Human {
        let spec =
            MotionSpec::Oscillate { from: DVec2::new(3.0, 0.0), to: DVec2::new(0.0, 0.0), speed: 0.4, cycles: None };
        Human::new(1.75, Trajectory::compile(&spec, GAIT, 400.0), GAIT)
    }

    /// A co-worker with its detour, as the simulation keeps them.
    struct Walker {
        human: Human,
        detour: Option<Detour>,
    }

    impl Walker {
        fn sample(&self, t: f64) -> MotionSample {
            self.human.sample(self.detour.as_ref(), t)
        }
        fn redirect(&mut self, t: f64, target: DVec2, speed: f64, resume: bool) {
            self.detour = Some(self.human.redirect(self.detour.as_ref(), t, target, speed, resume));
        }
    }

    #[test]
    fn continuing_after_a_drag_resumes_the_path_where_it_was_left() {
        let mut h = Walker { human: walker(), detour: None };
        let left_at = h.human.trajectory.sample(4.0).position;
        h.redirect(4.0, DVec2::new(2.0, 2.0), 0.5, true);
        let end1 = 4.0 + h.detour.as_ref().unwrap().path.end_time();
        // Back where it left the path, facing along it, and the path's
        // timeline went on from 4 s.
        assert!((h.sample(end1).position - left_at).length() < 1e-9);
        let heading = h.human.trajectory.sample(4.0).heading;
        assert!(crate::math::wrap_angle(h.sample(end1).heading - heading).abs() < 1e-9);
        // No heading jump where the path is rejoined (turns take time).
        let steps: Vec<f64> = (0..2000).map(|k| h.sample(end1 - 1.0 + k as f64 * 1e-3).heading).collect();
        let jump = steps.windows(2).map(|w| crate::math::wrap_angle(w[1] - w[0]).abs()).fold(0.0, f64::max);
        assert!(jump < 0.01, "heading jumps by {jump} rad in 1 ms");
        // Nor a speed jump: it speeds up from rest to the path's speed.
        let speeds: Vec<f64> = (0..4000).map(|k| h.sample(end1 - 1.0 + k as f64 * 1e-3).speed).collect();
        let dv = speeds.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max);
        assert!(dv <= GAIT.accel * 1e-3 + 1e-9, "speed jumps by {dv} m/s in 1 ms");
        let ramp1 = h.detour.as_ref().unwrap().ramp;
        assert!(ramp1 > 0.1, "it left the path walking: {ramp1}");
        let later = end1 + 3.0;
        assert!((h.sample(later).position - h.human.trajectory.sample(7.0 - ramp1 / 2.0).position).length() < 1e-9);
        assert!(h.sample(later).speed > 0.1, "walking its path again");

        // A second drag from the path: it comes back to where *that* drag
        // took it off the path, not to where the first one did.
        let on_path = h.sample(later).position;
        h.redirect(later, DVec2::new(1.0, -2.0), 0.5, true);
        let end2 = later + h.detour.as_ref().unwrap().path.end_time();
        assert!((h.sample(end2).position - on_path).length() < 1e-9, "rewound to the first drag");
        let d2 = h.detour.as_ref().unwrap();
        let at = 7.0 - ramp1 / 2.0 + d2.warp(1.0).0;
        assert!((h.sample(end2 + 1.0).position - h.human.trajectory.sample(at).position).length() < 1e-9);
    }

    #[test]
    fn after_a_stay_drag_continuing_returns_to_where_the_path_was_left() {
        let mut h = Walker { human: walker(), detour: None };
        let left_at = h.human.trajectory.sample(5.0).position;
        h.redirect(5.0, DVec2::new(2.0, 2.0), 0.5, false);
        // Standing at the target long after.
        assert!((h.sample(60.0).position - DVec2::new(2.0, 2.0)).length() < 1e-9);
        h.redirect(60.0, DVec2::new(2.5, 1.0), 0.5, true);
        let end = 60.0 + h.detour.as_ref().unwrap().path.end_time();
        assert!((h.sample(end).position - left_at).length() < 1e-9);
    }
}
