//! Where the co-worker walks: motion specifications compiled into a
//! timeline of walks, turns and pauses that is sampled as a pure function of
//! time.
//!
//! Every walk accelerates from rest, cruises and decelerates back to rest
//! with the same acceleration (a trapezoidal speed profile), and every change
//! of direction is a turn on the spot at a bounded rate, so position, heading
//! and speed are continuous. Positions are on the floor (world XY, m),
//! headings are rad from +X towards +Y, times are seconds from the start of
//! the run.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

use crate::math::{DVec2, smoothstep, wrap_angle};

/// The co-worker's motion at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionSample {
    /// Ground position (m).
    pub position: DVec2,
    /// Facing direction (rad).
    pub heading: f64,
    /// Walking speed (m/s, ≥ 0).
    pub speed: f64,
    /// Ground velocity (m/s).
    pub velocity: DVec2,
    /// Total distance walked since the start (m): drives the gait phase.
    pub distance: f64,
}

/// One waypoint of a `waypoints` motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    /// Where to walk (m).
    pub at: DVec2,
    /// Cruise speed on the way there (m/s).
    pub speed: f64,
    /// Time to stand there after arriving (s).
    pub pause: f64,
}

/// Seeded random walk parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomWalk {
    /// Start position (m).
    pub start: DVec2,
    /// Lower corner of the rectangle the walk stays in (m).
    pub area_min: DVec2,
    /// Upper corner of the rectangle (m).
    pub area_max: DVec2,
    /// Cruise speeds, drawn uniformly per leg (m/s).
    pub speed_range: (f64, f64),
    /// Leg lengths, drawn uniformly (m).
    pub leg_range: (f64, f64),
    /// Largest heading change between legs (rad).
    pub max_turn: f64,
    /// Probability of a pause after a leg.
    pub pause_probability: f64,
    /// Pause durations, drawn uniformly (s).
    pub pause_range: (f64, f64),
    /// Seed of the walk.
    pub seed: u64,
}

/// What the co-worker does.
#[derive(Debug, Clone, PartialEq)]
pub enum MotionSpec {
    /// Stand at a point, facing a heading.
    Stand {
        /// Position (m).
        at: DVec2,
        /// Heading (rad).
        heading: f64,
    },
    /// Walk from `from` to `to` and back, `cycles` times (forever when
    /// `None`), turning on the spot at each end.
    Oscillate {
        /// Start and far turn-around point (m).
        from: DVec2,
        /// Near turn-around point (m).
        to: DVec2,
        /// Cruise speed (m/s).
        speed: f64,
        /// Number of there-and-back cycles; then stand at `from`.
        cycles: Option<u32>,
    },
    /// Walk from `from` to `to`, stand for `pause`, then walk back to `from`
    /// when `retreat_speed` is given.
    Approach {
        /// Start (m).
        from: DVec2,
        /// Target (m).
        to: DVec2,
        /// Cruise speed towards the target (m/s).
        speed: f64,
        /// Time at the target (s).
        pause: f64,
        /// Cruise speed of the retreat, or no retreat (m/s).
        retreat_speed: Option<f64>,
    },
    /// Walk through a list of points.
    Waypoints {
        /// Start (m).
        start: DVec2,
        /// The points, in order.
        points: Vec<Waypoint>,
        /// Start over from the first point after the last (forever).
        repeat: bool,
    },
    /// Seeded random walk inside a rectangle.
    Random(RandomWalk),
}

impl MotionSpec {
    /// The motion's name in scenarios (`human.motion`).
    pub fn name(&self) -> &'static str {
        match self {
            MotionSpec::Stand { .. } => "stand",
            MotionSpec::Oscillate { .. } => "oscillate",
            MotionSpec::Approach { .. } => "approach",
            MotionSpec::Waypoints { .. } => "waypoints",
            MotionSpec::Random(_) => "random",
        }
    }

    /// The one cruise speed the motion walks at (m/s), when it has one: the
    /// speed of an oscillation or approach, the common speed of waypoints
    /// that all share it; `None` for standing, a random walk, or waypoints
    /// at several speeds.
    pub fn cruise_speed(&self) -> Option<f64> {
        match self {
            MotionSpec::Oscillate { speed, .. } | MotionSpec::Approach { speed, .. } => Some(*speed),
            MotionSpec::Waypoints { points, .. } => {
                let first = points.first()?.speed;
                points.iter().all(|p| p.speed == first).then_some(first)
            }
            MotionSpec::Stand { .. } | MotionSpec::Random(_) => None,
        }
    }
}

/// Limits of the walker shared by all motions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gait {
    /// Acceleration and deceleration (m/s², > 0).
    pub accel: f64,
    /// Turning rate when changing direction (rad/s, > 0).
    pub turn_rate: f64,
    /// Standing time before the motion starts (s).
    pub start_delay: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Segment {
    Walk { from: DVec2, dir: DVec2, length: f64, v: f64, accel: f64 },
    Turn { heading: f64, delta: f64 },
    Stand,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Phase {
    t0: f64,
    duration: f64,
    /// Position and heading at the start of the phase.
    at: DVec2,
    heading: f64,
    /// Distance walked before the phase.
    s0: f64,
    segment: Segment,
}

/// A compiled motion: a timeline sampled with [`Trajectory::sample`].
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    phases: Vec<Phase>,
    end: MotionSample,
}

struct Builder {
    gait: Gait,
    t: f64,
    s: f64,
    at: DVec2,
    heading: f64,
    phases: Vec<Phase>,
}

impl Builder {
    fn new(gait: Gait, at: DVec2, heading: f64) -> Self {
        let mut b = Self { gait, t: 0.0, s: 0.0, at, heading, phases: Vec::new() };
        b.pause(gait.start_delay);
        b
    }

    /// Continue from a motion sample (standing there), no start delay.
    fn from_sample(gait: Gait, from: &MotionSample) -> Self {
        Self { gait, t: 0.0, s: from.distance, at: from.position, heading: from.heading, phases: Vec::new() }
    }

    fn push(&mut self, duration: f64, segment: Segment) {
        if duration > 0.0 {
            self.phases.push(Phase { t0: self.t, duration, at: self.at, heading: self.heading, s0: self.s, segment });
            self.t += duration;
        }
    }

    /// Come to rest from `from`'s speed along its heading. The deceleration
    /// is the second half of a triangular profile whose peak is `from`: the
    /// phase starts half a profile before time 0, so at time 0 it is at
    /// `from`'s position and speed.
    fn brake(&mut self, from: &MotionSample) {
        if from.speed <= 0.0 {
            return;
        }
        let a = self.gait.accel;
        let stop = from.speed * from.speed / (2.0 * a);
        let half = from.speed / a;
        let dir = DVec2::new(from.heading.cos(), from.heading.sin());
        self.phases.push(Phase {
            t0: self.t - half,
            duration: 2.0 * half,
            at: from.position - dir * stop,
            heading: from.heading,
            s0: self.s - stop,
            segment: Segment::Walk {
                from: from.position - dir * stop,
                dir,
                length: 2.0 * stop,
                v: from.speed,
                accel: a,
            },
        });
        self.t += half;
        self.at = from.position + dir * stop;
        self.s += stop;
    }

    fn pause(&mut self, duration: f64) {
        self.push(duration, Segment::Stand);
    }

    fn turn_to(&mut self, heading: f64) {
        let delta = wrap_angle(heading - self.heading);
        if delta.abs() > 1e-9 {
            // A smoothstep turn peaks at 1.5× the mean rate: size it so the
            // peak stays at the turn rate.
            self.push(1.5 * delta.abs() / self.gait.turn_rate, Segment::Turn { heading: self.heading, delta });
        }
        self.heading += delta;
    }

    fn walk_to(&mut self, target: DVec2, speed: f64) {
        let d = target - self.at;
        let length = d.length();
        if length < 1e-9 {
            return;
        }
        let dir = d / length;
        self.turn_to(dir.y.atan2(dir.x));
        let a = self.gait.accel;
        let v = speed.min((a * length).sqrt());
        let duration = v / a + length / v;
        self.push(duration, Segment::Walk { from: self.at, dir, length, v, accel: a });
        self.at = target;
        self.s += length;
    }

    fn finish(self) -> Trajectory {
        let end = MotionSample {
            position: self.at,
            heading: self.heading,
            speed: 0.0,
            velocity: DVec2::ZERO,
            distance: self.s,
        };
        Trajectory { phases: self.phases, end }
    }
}

fn heading_towards(from: DVec2, to: DVec2) -> f64 {
    let d = to - from;
    if d.length() < 1e-12 { 0.0 } else { d.y.atan2(d.x) }
}

/// Distance along a trapezoidal profile (rest → `v` → rest over `length`,
/// acceleration `a`) after time `tau`, and the speed then.
fn trapezoid(length: f64, v: f64, a: f64, tau: f64) -> (f64, f64) {
    let t_acc = v / a;
    let total = t_acc + length / v;
    if tau <= 0.0 {
        (0.0, 0.0)
    } else if tau < t_acc {
        (0.5 * a * tau * tau, a * tau)
    } else if tau < total - t_acc {
        (0.5 * v * t_acc + v * (tau - t_acc), v)
    } else if tau < total {
        let r = total - tau;
        (length - 0.5 * a * r * r, a * r)
    } else {
        (length, 0.0)
    }
}

impl Trajectory {
    /// Compile a motion. Motions that repeat forever (and random walks) are
    /// laid out until `horizon` seconds; after the end of the timeline the
    /// co-worker stands where it stopped.
    pub fn compile(spec: &MotionSpec, gait: Gait, horizon: f64) -> Self {
        match spec {
            MotionSpec::Stand { at, heading } => Builder::new(gait, *at, *heading).finish(),
            MotionSpec::Oscillate { from, to, speed, cycles } => {
                let mut b = Builder::new(gait, *from, heading_towards(*from, *to));
                let mut n = 0;
                while cycles.is_none_or(|c| n < c) && b.t <= horizon {
                    b.walk_to(*to, *speed);
                    b.walk_to(*from, *speed);
                    n += 1;
                }
                b.finish()
            }
            MotionSpec::Approach { from, to, speed, pause, retreat_speed } => {
                let mut b = Builder::new(gait, *from, heading_towards(*from, *to));
                b.walk_to(*to, *speed);
                b.pause(*pause);
                if let Some(v) = retreat_speed {
                    b.walk_to(*from, *v);
                }
                b.finish()
            }
            MotionSpec::Waypoints { start, points, repeat } => {
                let first = points.first().map_or(*start, |p| p.at);
                let mut b = Builder::new(gait, *start, heading_towards(*start, first));
                loop {
                    let before = b.t;
                    for p in points {
                        b.walk_to(p.at, p.speed);
                        b.pause(p.pause);
                    }
                    // A pass that takes no time (one point, no pause) would
                    // repeat forever: stand there instead.
                    if !*repeat || b.t > horizon || b.t == before {
                        break;
                    }
                }
                b.finish()
            }
            MotionSpec::Random(w) => random_walk(w, gait, horizon),
        }
    }

    /// A detour from `from` (the co-worker's state now; time 0 of the
    /// result): walk to `target` at `speed`, then, when `back` (a position
    /// and a heading, rad) is given, walk there and turn on the spot to
    /// face that heading, so that the motion it rejoins starts facing the
    /// right way. The walk starts from rest, so a detour that begins while
    /// walking brings the co-worker to a stop first (half a second at most).
    pub fn detour(from: &MotionSample, target: DVec2, speed: f64, back: Option<(DVec2, f64)>, gait: Gait) -> Self {
        let mut b = Builder::from_sample(gait, from);
        b.brake(from);
        b.walk_to(target, speed);
        if let Some((p, heading)) = back {
            b.walk_to(p, speed);
            b.turn_to(heading);
        }
        b.finish()
    }

    /// The motion at time `t` (s). A pure function of `t`.
    pub fn sample(&self, t: f64) -> MotionSample {
        let i = self.phases.partition_point(|p| p.t0 <= t);
        let Some(phase) = i.checked_sub(1).map(|k| &self.phases[k]) else {
            return self.phases.first().map_or(self.end, |p| MotionSample {
                position: p.at,
                heading: p.heading,
                speed: 0.0,
                velocity: DVec2::ZERO,
                distance: 0.0,
            });
        };
        let tau = t - phase.t0;
        if tau >= phase.duration && i == self.phases.len() {
            return self.end;
        }
        let tau = tau.min(phase.duration);
        match phase.segment {
            Segment::Walk { from, dir, length, v, accel } => {
                let (s, speed) = trapezoid(length, v, accel, tau);
                MotionSample {
                    position: from + dir * s,
                    heading: phase.heading,
                    speed,
                    velocity: dir * speed,
                    distance: phase.s0 + s,
                }
            }
            Segment::Turn { heading, delta } => MotionSample {
                position: phase.at,
                heading: wrap_angle(heading + delta * smoothstep(tau / phase.duration)),
                speed: 0.0,
                velocity: DVec2::ZERO,
                distance: phase.s0,
            },
            Segment::Stand => MotionSample {
                position: phase.at,
                heading: wrap_angle(phase.heading),
                speed: 0.0,
                velocity: DVec2::ZERO,
                distance: phase.s0,
            },
        }
    }

    /// Time at which the timeline ends (s); the co-worker stands after it.
    pub fn end_time(&self) -> f64 {
        self.phases.last().map_or(0.0, |p| p.t0 + p.duration)
    }
}

fn random_walk(w: &RandomWalk, gait: Gait, horizon: f64) -> Trajectory {
    let mut rng = Pcg64::seed_from_u64(w.seed);
    let inside = |p: DVec2| p.cmpge(w.area_min).all() && p.cmple(w.area_max).all();
    let uniform = |rng: &mut Pcg64, (lo, hi): (f64, f64)| if hi > lo { rng.random_range(lo..hi) } else { lo };
    let heading0 = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    let mut b = Builder::new(gait, w.start, heading0);
    while b.t <= horizon {
        let mut target = None;
        for _ in 0..16 {
            let h = b.heading + uniform(&mut rng, (-w.max_turn, w.max_turn));
            let len = uniform(&mut rng, w.leg_range);
            let p = b.at + DVec2::new(h.cos(), h.sin()) * len;
            if inside(p) {
                target = Some(p);
                break;
            }
        }
        let target = target.unwrap_or_else(|| {
            DVec2::new(uniform(&mut rng, (w.area_min.x, w.area_max.x)), uniform(&mut rng, (w.area_min.y, w.area_max.y)))
        });
        let speed = uniform(&mut rng, w.speed_range);
        let before = b.t;
        b.walk_to(target, speed);
        if rng.random::<f64>() < w.pause_probability {
            b.pause(uniform(&mut rng, w.pause_range));
        }
        if b.t == before {
            // Degenerate draw (zero-length leg and no pause): stand a moment
            // so the loop always advances.
            b.pause(0.5);
        }
    }
    b.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    const GAIT: Gait = Gait { accel: 0.5, turn_rate: 2.0, start_delay: 0.0 };

    #[test]
    fn oscillation_is_continuous_and_returns() {
        let spec =
            MotionSpec::Oscillate { from: DVec2::new(3.0, 0.0), to: DVec2::new(1.5, 0.0), speed: 0.3, cycles: Some(2) };
        let traj = Trajectory::compile(&spec, GAIT, 100.0);
        let dt = 0.001;
        let mut prev = traj.sample(0.0);
        let mut min_x = f64::INFINITY;
        for k in 1..=(traj.end_time() / dt) as usize + 1000 {
            let s = traj.sample(k as f64 * dt);
            assert!((s.position - prev.position).length() <= 0.3 * dt + 1e-9, "position jump at step {k}");
            assert!((s.speed - prev.speed).abs() <= GAIT.accel * dt + 1e-9, "speed jump at step {k}");
            assert!(wrap_angle(s.heading - prev.heading).abs() <= 1.5 * GAIT.turn_rate * dt + 1e-9);
            min_x = min_x.min(s.position.x);
            prev = s;
        }
        assert!((min_x - 1.5).abs() < 1e-9);
        assert!((prev.position - DVec2::new(3.0, 0.0)).length() < 1e-9);
        assert!((prev.distance - 6.0).abs() < 1e-9);
    }

    #[test]
    fn a_detour_brakes_smoothly_then_walks_to_the_target() {
        let walk =
            MotionSpec::Oscillate { from: DVec2::new(3.0, 0.0), to: DVec2::new(0.0, 0.0), speed: 0.4, cycles: None };
        let traj = Trajectory::compile(&walk, GAIT, 100.0);
        let now = traj.sample(4.0);
        assert!(now.speed > 0.3, "walking at the time of the detour");
        let d = Trajectory::detour(&now, DVec2::new(1.0, 2.0), 0.5, None, GAIT);
        let start = d.sample(0.0);
        assert!((start.position - now.position).length() < 1e-9 && (start.speed - now.speed).abs() < 1e-9);
        assert!((start.distance - now.distance).abs() < 1e-9);
        let mut prev = start;
        for k in 1..40_000 {
            let s = d.sample(k as f64 * 0.001);
            assert!((s.position - prev.position).length() <= 0.5 * 0.001 + 1e-9, "jump at {k}");
            assert!(s.distance >= prev.distance - 1e-12);
            prev = s;
        }
        assert!((prev.position - DVec2::new(1.0, 2.0)).length() < 1e-9);
    }

    #[test]
    fn repeating_a_motionless_waypoint_list_terminates() {
        let spec = MotionSpec::Waypoints {
            start: DVec2::ZERO,
            points: vec![Waypoint { at: DVec2::ZERO, speed: 0.5, pause: 0.0 }],
            repeat: true,
        };
        let traj = Trajectory::compile(&spec, GAIT, 100.0);
        assert_eq!(traj.sample(50.0).position, DVec2::ZERO);
        let spec = MotionSpec::Waypoints {
            start: DVec2::ZERO,
            points: vec![Waypoint { at: DVec2::X, speed: 0.5, pause: 1.0 }],
            repeat: true,
        };
        // Later passes only pause at the point; the timeline still ends at the horizon.
        let traj = Trajectory::compile(&spec, GAIT, 100.0);
        assert_eq!(traj.sample(99.0).position, DVec2::X);
    }

    #[test]
    fn random_walk_stays_in_area_and_is_seeded() {
        let w = RandomWalk {
            start: DVec2::new(2.0, 0.0),
            area_min: DVec2::new(1.0, -1.0),
            area_max: DVec2::new(3.0, 1.0),
            speed_range: (0.2, 0.6),
            leg_range: (0.3, 1.5),
            max_turn: 2.0,
            pause_probability: 0.3,
            pause_range: (0.5, 2.0),
            seed: 42,
        };
        let a = Trajectory::compile(&MotionSpec::Random(w), GAIT, 60.0);
        let b = Trajectory::compile(&MotionSpec::Random(w), GAIT, 60.0);
        assert_eq!(a, b);
        let c = Trajectory::compile(&MotionSpec::Random(RandomWalk { seed: 43, ..w }), GAIT, 60.0);
        assert_ne!(a, c);
        for k in 0..6000 {
            let p = a.sample(k as f64 * 0.01).position;
            assert!(p.x >= 1.0 - 1e-9 && p.x <= 3.0 + 1e-9 && p.y >= -1.0 - 1e-9 && p.y <= 1.0 + 1e-9);
        }
        assert!(a.end_time() >= 60.0);
    }
}
