//! Joint limits applied to a commanded joint velocity.
//!
//! Order: (1) no joint may cross a position limit within the step; (2) the
//! whole vector is scaled by one factor so that every joint respects its
//! speed limit (the direction of motion is kept); (3) the change from the
//! previous step's velocity is scaled as a whole so that every joint
//! respects its acceleration limit (a drive cannot jump speed); (4) the
//! position limits once more, since (3) blends in the previous velocity,
//! which may point into a limit the joint has reached. Steps (3) and (4)
//! keep the result inside the speed limits: (3) blends two vectors that both
//! respect them, (4) only shrinks components. At a position limit (4) wins
//! over (3): a joint that reaches its end stop stops.

use crate::robot::RobotModel;

/// The limits of every actuated joint (rad, rad/s, rad/s² or m, m/s, m/s²).
#[derive(Debug, Clone, Copy)]
pub struct Limits<'a> {
    /// Lower position limits.
    pub lower: &'a [f64],
    /// Upper position limits.
    pub upper: &'a [f64],
    /// Speed limits.
    pub velocity: &'a [f64],
    /// Acceleration limits (∞ for none).
    pub acceleration: &'a [f64],
}

impl<'a> Limits<'a> {
    /// The limits of a robot model.
    pub fn of(model: &'a RobotModel) -> Self {
        Self {
            lower: model.lower_limits(),
            upper: model.upper_limits(),
            velocity: model.velocity_limits(),
            acceleration: model.acceleration_limits(),
        }
    }
}

/// Apply the limits in place. `qd` is the command (rad/s or m/s), `q` the
/// current positions, `qd_prev` the velocity applied at the previous step.
/// Returns the speed scale factor used in step (2) (1 when no joint was at
/// its speed limit).
pub fn limit_joint_velocity(limits: &Limits<'_>, q: &[f64], qd: &mut [f64], qd_prev: &[f64], dt: f64) -> f64 {
    let Limits { lower, upper, velocity, acceleration } = *limits;
    let clip_to_positions = |qd: &mut [f64]| {
        for i in 0..qd.len() {
            let hi = (upper[i] - q[i]) / dt;
            let lo = (lower[i] - q[i]) / dt;
            qd[i] = qd[i].min(hi.max(0.0)).max(lo.min(0.0));
        }
    };
    clip_to_positions(qd);
    let mut scale: f64 = 1.0;
    for (v, lim) in qd.iter().zip(velocity) {
        if v.abs() > *lim {
            scale = scale.min(lim / v.abs());
        }
    }
    if scale < 1.0 {
        qd.iter_mut().for_each(|v| *v *= scale);
    }
    let mut blend: f64 = 1.0;
    for ((v, p), a) in qd.iter().zip(qd_prev).zip(acceleration) {
        let change = (v - p).abs();
        let allowed = a * dt;
        if change > allowed {
            blend = blend.min(allowed / change);
        }
    }
    if blend < 1.0 {
        for (v, p) in qd.iter_mut().zip(qd_prev) {
            *v = p + (*v - p) * blend;
        }
        clip_to_positions(qd);
    }
    scale
}

#[cfg(test)]
mod tests {
    use super::*;

    const INF: f64 = f64::INFINITY;

    fn lim<'a>(lower: &'a [f64], upper: &'a [f64], velocity: &'a [f64], acceleration: &'a [f64]) -> Limits<'a> {
        Limits { lower, upper, velocity, acceleration }
    }

    #[test]
    fn speed_scaling_keeps_direction() {
        let mut qd = [4.0, -1.0];
        let s = limit_joint_velocity(
            &lim(&[-INF; 2], &[INF; 2], &[2.0, 2.0], &[INF; 2]),
            &[0.0; 2],
            &mut qd,
            &[0.0; 2],
            0.001,
        );
        assert_eq!(s, 0.5);
        assert_eq!(qd, [2.0, -0.5]);
    }

    #[test]
    fn position_limit_stops_at_the_bound() {
        let mut qd = [10.0];
        limit_joint_velocity(&lim(&[-1.0], &[1.0], &[100.0], &[INF]), &[0.995], &mut qd, &[0.0], 0.001);
        assert!((0.995 + qd[0] * 0.001 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_joint_at_its_limit_stops_even_when_it_was_moving() {
        // At the upper limit, moving up at 1 rad/s; the command is to keep going.
        let mut qd = [1.0, 0.0];
        limit_joint_velocity(
            &lim(&[-1.0; 2], &[1.0; 2], &[10.0; 2], &[2.0; 2]),
            &[1.0, 0.0],
            &mut qd,
            &[1.0, 0.0],
            0.01,
        );
        assert_eq!(qd[0], 0.0);
    }

    #[test]
    fn acceleration_limit_blends_from_previous() {
        let mut qd = [1.0, 0.5];
        limit_joint_velocity(
            &lim(&[-INF; 2], &[INF; 2], &[10.0; 2], &[2.0, 100.0]),
            &[0.0; 2],
            &mut qd,
            &[0.0; 2],
            0.01,
        );
        assert!((qd[0] - 0.02).abs() < 1e-12);
        assert!((qd[1] - 0.01).abs() < 1e-12);
    }
}
