//! ISO/TS 15066 speed and separation monitoring (SSM).
//!
//! The protective separation distance (ISO/TS 15066:2016, 5.5.4, eq. 1):
//!
//! ```text
//! S_p = S_h + S_r + S_s + C + Z_d + Z_r
//! S_h = v_h (T_r + T_s)      the co-worker's travel while the robot reacts and stops
//! S_r = v_r T_r              the robot's travel during its reaction time
//! S_s = v_r T_s / 2          the robot's stopping distance (constant deceleration)
//! ```
//!
//! with v_h the co-worker's speed towards the robot (1.6 m/s when not
//! measured: ISO 13855's approach speed for a walking body, which
//! prescribes 2.0 m/s where the separation is below 0.5 m — set
//! `safety.human_speed = 2.0` for such cells), T_r the robot's reaction
//! time, T_s its stopping time under the stopping model — every joint
//! decelerating at its limit from its current speed, `T_s = max_i |q̇_i| /
//! a_i` (the drive lag, `robot.drive_time_constant`, is not added) — C the
//! intrusion distance and Z_d, Z_r the position uncertainties of the
//! co-worker's sensing and of the robot.
//!
//! v_r is the speed of the robot point closest to the co-worker (P_r)
//! towards the co-worker, bounded from above so that it also covers the
//! stop: with `c_i = (J_i q̇_i) · (−S)` the part joint i contributes along
//! the direction from P_r to P_o, `v_r = Σ_i max(0, c_i)`. (The net speed
//! Σ c_i can be smaller than what the robot reaches while stopping, when a
//! joint moving P_r away stops before one moving it closer.) By default
//! only P_r is monitored; with `safety.monitor = "every_link"` the closest
//! point of every link is, each with its own v_r, and the smallest margin
//! counts (a far but fast link can then be the binding one).
//!
//! The separation is safe while `d_min ≥ S_p`; the margin `d_min − S_p` is
//! negative when the robot must slow or stop.
//!
//! Units: m, s, m/s; joint speeds rad/s (revolute) or m/s (prismatic) and
//! decelerations rad/s² or m/s².

/// The parameters of S_p (`[safety]` in a scenario).
#[derive(Debug, Clone, PartialEq)]
pub struct SsmParams {
    /// v_h: the co-worker's speed towards the robot (m/s). ISO/TS 15066
    /// default 1.6.
    pub human_speed: f64,
    /// T_r: the robot system's reaction time (s): sensing, processing and
    /// the controller noticing that the separation is too small.
    pub reaction_time: f64,
    /// a_i: the deceleration of each actuated joint in a stop (rad/s² or
    /// m/s²).
    pub stop_decel: Vec<f64>,
    /// C: the intrusion distance (m): how far a body part can reach past
    /// the point the sensing places it.
    pub intrusion: f64,
    /// Z_d: position uncertainty of the co-worker's sensing (m).
    pub sensor_uncertainty: f64,
    /// Z_r: position uncertainty of the robot (m).
    pub robot_uncertainty: f64,
    /// Monitor the closest point of every link, not only P_r.
    pub every_link: bool,
}

/// The SSM figures of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SsmState {
    /// S_p (m).
    pub s_p: f64,
    /// d_min − S_p (m); negative: the separation is too small.
    pub margin: f64,
    /// v_r: the bound on the speed of P_r towards the co-worker (m/s, ≥ 0;
    /// see the module documentation).
    pub robot_speed: f64,
    /// T_s: stopping time under the stopping model (s).
    pub stop_time: f64,
    /// The speed scale the `ssm_scaling` strategy applied (1 otherwise).
    pub scale: f64,
}

/// The terms of S_p, for tests and reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProtectiveDistance {
    /// S_h (m).
    pub s_h: f64,
    /// S_r (m).
    pub s_r: f64,
    /// S_s (m).
    pub s_s: f64,
    /// T_s (s).
    pub stop_time: f64,
    /// S_p = S_h + S_r + S_s + C + Z_d + Z_r (m).
    pub total: f64,
}

/// S_p for joint speeds `qd` and a closest-point speed towards the
/// co-worker `robot_speed` (m/s; negative values count as 0: moving away
/// adds no distance).
pub fn protective_distance(p: &SsmParams, qd: &[f64], robot_speed: f64) -> ProtectiveDistance {
    let stop_time =
        qd.iter().zip(&p.stop_decel).map(|(v, a)| if *a > 0.0 { v.abs() / a } else { 0.0 }).fold(0.0, f64::max);
    let v_r = robot_speed.max(0.0);
    let s_h = p.human_speed * (p.reaction_time + stop_time);
    let s_r = v_r * p.reaction_time;
    let s_s = 0.5 * v_r * stop_time;
    let total = s_h + s_r + s_s + p.intrusion + p.sensor_uncertainty + p.robot_uncertainty;
    ProtectiveDistance { s_h, s_r, s_s, stop_time, total }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> SsmParams {
        SsmParams {
            human_speed: 1.6,
            reaction_time: 0.1,
            stop_decel: vec![4.0, 4.0, 2.0],
            intrusion: 0.2,
            sensor_uncertainty: 0.05,
            robot_uncertainty: 0.02,
            every_link: false,
        }
    }

    #[test]
    fn at_rest_only_the_human_reaction_and_the_constants_count() {
        let s = protective_distance(&params(), &[0.0, 0.0, 0.0], 0.0);
        // 1.6 · 0.1 + 0.2 + 0.05 + 0.02
        assert!((s.total - 0.43).abs() < 1e-12, "{s:?}");
        assert_eq!((s.s_r, s.s_s, s.stop_time), (0.0, 0.0, 0.0));
    }

    #[test]
    fn a_moving_robot_adds_its_reaction_travel_and_stopping_distance() {
        // Joint 3 at 0.5 rad/s with 2 rad/s² is the slowest to stop: 0.25 s.
        let s = protective_distance(&params(), &[0.4, -0.8, 0.5], 0.6);
        assert!((s.stop_time - 0.25).abs() < 1e-12);
        // S_h = 1.6 (0.1 + 0.25) = 0.56; S_r = 0.6 · 0.1 = 0.06;
        // S_s = 0.6 · 0.25 / 2 = 0.075; + 0.27.
        assert!((s.s_h - 0.56).abs() < 1e-12 && (s.s_r - 0.06).abs() < 1e-12 && (s.s_s - 0.075).abs() < 1e-12);
        assert!((s.total - 0.965).abs() < 1e-12, "{s:?}");
        // Moving away from the co-worker: no robot travel terms.
        let away = protective_distance(&params(), &[0.4, -0.8, 0.5], -0.6);
        assert!((away.total - (0.56 + 0.27)).abs() < 1e-12);
    }
}
