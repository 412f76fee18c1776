//! Joint limits applied to a commanded joint velocity.
//!
//! Order: (1) no joint may cross a position limit within the step, nor move
//! towards one faster than it can still brake for at its acceleration limit
//! a (`braking_speed`: |q̇| ≤ a·(√((1.5 dt)² + 2 d/a) − 1.5 dt) with d the
//! distance left to the limit, the discrete form of |q̇| ≤ √(2 a d)); (2) the
//! whole vector is scaled by one factor so that every joint respects its
//! speed limit (the direction of motion is kept); (3) the change from the
//! previous step's velocity is scaled as a whole so that every joint
//! respects its acceleration limit (a drive cannot jump speed); (4) the
//! position limits once more, since (3) blends in the previous velocity,
//! which may point into a limit the joint has reached. Steps (3) and (4)
//! keep the result inside the speed limits: (3) blends two vectors that both
//! respect them, (4) only shrinks components. At a position limit (4) wins
//! over (3): a joint that reaches its end stop stops.
//!
//! With a TCP acceleration limit (`robot.max_tcp_accel`,
//! [`limit_tcp_acceleration`]), the step's change is then scaled once more
//! so that the TCP's velocity J(q_k) q̇_k differs from the last step's by
//! at most a_tcp·dt, and the position limits are applied again: a long arm
//! within its joints' accelerations can still accelerate its tool faster
//! than a cell allows.

use crate::math::DVec3;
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
            let (up, down) = ((upper[i] - q[i]).max(0.0), (q[i] - lower[i]).max(0.0));
            let hi = (up / dt).min(braking_speed(up, acceleration[i], dt));
            let lo = -(down / dt).min(braking_speed(down, acceleration[i], dt));
            qd[i] = qd[i].min(hi).max(lo);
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

/// The TCP's acceleration limit at one step.
#[derive(Debug, Clone, Copy)]
pub struct TcpLimit<'a> {
    /// The tool's linear Jacobian columns at q_k (world).
    pub jacobian: &'a [DVec3],
    /// The TCP's velocity at the previous step (world, m/s).
    pub previous: DVec3,
    /// The largest acceleration (m/s²).
    pub max: f64,
}

/// Scale the change from `qd_prev` to `qd` by one factor k ∈ [0, 1],
/// the largest for which the TCP velocity `J qd` is within `max · dt` of
/// the previous step's (`tcp`), then apply the position limits again.
/// k = 0 when even `qd_prev` is too far from it (a joint was set from
/// outside). Returns k.
pub fn limit_tcp_acceleration(
    limits: &Limits<'_>,
    tcp: &TcpLimit<'_>,
    q: &[f64],
    qd: &mut [f64],
    qd_prev: &[f64],
    dt: f64,
) -> f64 {
    let (tool_linear, tcp_prev, max) = (tcp.jacobian, tcp.previous, tcp.max);
    let jv = |v: &mut dyn Iterator<Item = f64>| tool_linear.iter().zip(v).map(|(c, x)| *c * x).sum::<DVec3>();
    // |c + k d| ≤ r, with c = J qd_prev − v_prev and d = J (qd − qd_prev).
    let c = jv(&mut qd_prev.iter().copied()) - tcp_prev;
    let d = jv(&mut qd.iter().zip(qd_prev).map(|(v, p)| v - p));
    let r = max * dt;
    if (c + d).length() <= r {
        return 1.0;
    }
    let (a, b, e) = (d.dot(d), 2.0 * c.dot(d), c.dot(c) - r * r);
    let k = if a <= 0.0 || e > 0.0 {
        0.0
    } else {
        ((-b + (b * b - 4.0 * a * e).max(0.0).sqrt()) / (2.0 * a)).clamp(0.0, 1.0)
    };
    for (v, p) in qd.iter_mut().zip(qd_prev) {
        *v = p + (*v - p) * k;
    }
    let Limits { lower, upper, acceleration, .. } = *limits;
    for i in 0..qd.len() {
        let (up, down) = ((upper[i] - q[i]).max(0.0), (q[i] - lower[i]).max(0.0));
        let hi = (up / dt).min(braking_speed(up, acceleration[i], dt));
        let lo = -(down / dt).min(braking_speed(down, acceleration[i], dt));
        qd[i] = qd[i].min(hi).max(lo);
    }
    k
}

/// The fastest speed (≥ 0) at which a joint `d` (≥ 0) from its limit may
/// move towards it during the next step of `dt` and still stop before the
/// limit, braking at `accel` in the steps after: v dt + v²/(2a) + v dt/2 ≤ d,
/// so v = a (√((1.5 dt)² + 2 d / a) − 1.5 dt). Infinite without an
/// acceleration limit. A joint that respected this bound at the previous
/// step can respect it at this one within its acceleration limit.
pub fn braking_speed(d: f64, accel: f64, dt: f64) -> f64 {
    if !accel.is_finite() {
        return f64::INFINITY;
    }
    let h = 1.5 * dt;
    accel * ((h * h + 2.0 * d / accel).sqrt() - h)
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
    fn the_tcp_acceleration_limit_scales_the_change() {
        let l = lim(&[-INF; 2], &[INF; 2], &[10.0; 2], &[INF; 2]);
        let jacobian = [DVec3::X, DVec3::X * 2.0];
        // From rest, a command of 1 and 1 rad/s moves the TCP at 3 m/s:
        // at 10 m/s^2 and 1 ms, 0.01 m/s is allowed.
        let mut qd = [1.0, 1.0];
        let tcp = TcpLimit { jacobian: &jacobian, previous: DVec3::ZERO, max: 10.0 };
        let k = limit_tcp_acceleration(&l, &tcp, &[0.0; 2], &mut qd, &[0.0; 2], 0.001);
        assert!((k - 0.01 / 3.0).abs() < 1e-12, "{k}");
        let v: f64 = qd[0] + 2.0 * qd[1];
        assert!((v - 0.01).abs() < 1e-12, "{v}");
        // Within the limit: unchanged.
        let mut qd = [0.001, 0.001];
        assert_eq!(limit_tcp_acceleration(&l, &tcp, &[0.0; 2], &mut qd, &[0.0; 2], 0.001), 1.0);
        assert_eq!(qd, [0.001, 0.001]);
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
    fn a_joint_driven_into_its_limit_brakes_within_its_acceleration_limit() {
        // Commanded at full speed towards the upper limit, from rest and from
        // full speed, at several steps: the joint brakes in time, never
        // decelerates faster than its limit and never passes the limit.
        for dt in [0.001, 0.004, 0.01] {
            for v0 in [0.0, 1.5] {
                let (a, limit) = (4.0, 0.5);
                let (mut q, mut prev) = (0.0f64, [v0]);
                let mut stopped_at = None;
                for k in 0..20_000 {
                    let mut qd = [2.0];
                    limit_joint_velocity(&lim(&[-1.0], &[limit], &[2.0], &[a]), &[q], &mut qd, &prev, dt);
                    assert!(
                        (qd[0] - prev[0]).abs() <= a * dt * (1.0 + 1e-9),
                        "dt {dt} v0 {v0} step {k}: {} -> {}",
                        prev[0],
                        qd[0]
                    );
                    q += qd[0] * dt;
                    assert!(q <= limit + 1e-12, "passed the limit: {q}");
                    prev = qd;
                    if qd[0] == 0.0 && stopped_at.is_none() {
                        stopped_at = Some(q);
                    }
                }
                let at = stopped_at.expect("stops");
                assert!(limit - at < 0.01, "dt {dt} v0 {v0}: stopped {} short of the limit", limit - at);
            }
        }
    }

    #[test]
    fn braking_speed_is_the_discrete_sqrt_2ad() {
        assert_eq!(braking_speed(0.0, 4.0, 0.001), 0.0);
        assert_eq!(braking_speed(1.0, f64::INFINITY, 0.001), f64::INFINITY);
        let v = braking_speed(0.5, 4.0, 0.001);
        assert!((v - (2.0f64 * 4.0 * 0.5).sqrt()).abs() < 0.01, "{v}");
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
