//! Nominal paths: polylines followed segment by segment, each with a
//! trapezoidal speed profile (rest to rest at every via point).

use crate::math::DVec3;

/// Most points in one nominal path (start, via points, end).
pub const MAX_PATH_POINTS: usize = 16;

/// A polyline followed segment by segment with trapezoidal timing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Path {
    points: [DVec3; MAX_PATH_POINTS],
    len: usize,
    segment: usize,
    clock: f64,
}

impl Path {
    pub(crate) fn new(points: &[DVec3]) -> Self {
        let mut p = [DVec3::ZERO; MAX_PATH_POINTS];
        let len = points.len().min(MAX_PATH_POINTS);
        p[..len].copy_from_slice(&points[..len]);
        Self { points: p, len, segment: 0, clock: 0.0 }
    }

    pub(crate) fn end(&self) -> DVec3 {
        self.points[self.len.saturating_sub(1)]
    }

    pub(crate) fn done(&self) -> bool {
        self.segment + 1 >= self.len
    }

    fn segment_timing(&self, speed: f64, accel: f64) -> (DVec3, DVec3, f64, f64, f64) {
        let a = self.points[self.segment];
        let b = self.points[self.segment + 1];
        let length = (b - a).length();
        let v = speed.min((accel * length).sqrt());
        let duration = if length > 0.0 { v / accel + length / v } else { 0.0 };
        (a, b, length, v, duration)
    }

    /// Advance the clock by `dt_eff` (s of trajectory time).
    pub(crate) fn advance(&mut self, dt_eff: f64, speed: f64, accel: f64) {
        self.clock += dt_eff;
        while !self.done() {
            let (_, _, _, _, duration) = self.segment_timing(speed, accel);
            if self.clock < duration {
                break;
            }
            self.clock -= duration;
            self.segment += 1;
        }
        if self.done() {
            self.clock = 0.0;
        }
    }

    /// Position and velocity (per unit of trajectory time) of the goal.
    pub(crate) fn sample(&self, speed: f64, accel: f64) -> (DVec3, DVec3) {
        if self.done() {
            return (self.end(), DVec3::ZERO);
        }
        let (a, b, length, v, duration) = self.segment_timing(speed, accel);
        if length <= 0.0 {
            return (a, DVec3::ZERO);
        }
        let dir = (b - a) / length;
        let t_acc = v / accel;
        let tau = self.clock;
        let (s, ds) = if tau < t_acc {
            (0.5 * accel * tau * tau, accel * tau)
        } else if tau < duration - t_acc {
            (0.5 * v * t_acc + v * (tau - t_acc), v)
        } else {
            let r = (duration - tau).max(0.0);
            (length - 0.5 * accel * r * r, accel * r)
        };
        (a + dir * s, dir * ds)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_timing_is_trapezoidal_and_continuous() {
        let mut p = Path::new(&[DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0)]);
        let (speed, accel, dt) = (0.5, 1.0, 0.001);
        let mut prev = p.sample(speed, accel);
        let mut steps = 0;
        while !p.done() {
            p.advance(dt, speed, accel);
            let cur = p.sample(speed, accel);
            assert!((cur.0 - prev.0).length() <= speed * dt + 1e-9);
            assert!((cur.1 - prev.1).length() <= accel * dt * 1.5 + 1e-9);
            prev = cur;
            steps += 1;
        }
        // Two 1 m segments at 0.5 m/s with 1 m/s²: 2 × (0.5 + 2) s.
        assert!((steps as f64 * dt - 5.0).abs() < 0.01);
        assert_eq!(prev.0, DVec3::new(1.0, 1.0, 0.0));
    }
}
