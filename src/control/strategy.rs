//! Avoidance strategies (`controller.strategy`): which points the
//! repulsion of eq. 4–7 acts on, at which distance, and how fast the task
//! may move.
//!
//! * `paper`: one repulsor, the closest pair (P_r, P_o), at d_min (eq. 1–8
//!   unchanged).
//! * `multi_point`: one repulsor per robot link closer than d0 to the
//!   co-worker, each at its own closest pair; the joint speeds of all add:
//!   `q̇ = q̇_att + Σ_l DLS(J_{P_r,l}, f_rep(d_l) S_l)`.
//! * `ssm_scaling`: the paper's repulsor, and the task scaled by the ISO/TS
//!   15066 separation margin m = d_min − S_p (see [`SsmGate`]).
//! * `predictive`: the paper's repulsor at a distance shortened by the
//!   co-worker's approach, `d' = d_min − max(0, v_c · S) · τ` with v_c the
//!   co-worker's floor velocity, S the unit direction from P_o to P_r and
//!   τ = `controller.predict_time`: the repulsion starts earlier and is
//!   stronger when the co-worker walks towards the robot, and is unchanged
//!   when it walks away or stands.
//!
//! Units: m, s.

use serde::{Deserialize, Serialize};

use crate::geometry::Proximity;
use crate::math::DVec3;

/// `controller.strategy`: how the controller avoids the co-worker.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum StrategyKind {
    /// The paper's single closest-point repulsion (eq. 1–8).
    #[default]
    Paper,
    /// Repulsion at the closest point of every link, summed.
    MultiPoint,
    /// The paper's law with the task's speed scaled by the SSM margin and
    /// a protective stop below it.
    SsmScaling,
    /// The paper's law on a distance shortened by the co-worker's approach.
    Predictive,
}

impl StrategyKind {
    /// Every strategy, in documentation order.
    pub const ALL: [StrategyKind; 4] =
        [StrategyKind::Paper, StrategyKind::MultiPoint, StrategyKind::SsmScaling, StrategyKind::Predictive];

    /// The name used in scenarios and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            StrategyKind::Paper => "paper",
            StrategyKind::MultiPoint => "multi_point",
            StrategyKind::SsmScaling => "ssm_scaling",
            StrategyKind::Predictive => "predictive",
        }
    }

    /// The kind of that [`StrategyKind::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// The parameters of every strategy (each scenario has them all, so the
/// strategy can change between steps): what turns a [`StrategyKind`] into
/// a [`Strategy`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrategyParams {
    /// `ssm_scaling`'s band and resume margin.
    pub ssm_scaling: SsmScaling,
    /// `predictive`'s τ (s).
    pub predict_time: f64,
}

impl StrategyParams {
    /// The strategy of `kind` with these parameters.
    pub fn strategy(&self, kind: StrategyKind) -> Strategy {
        match kind {
            StrategyKind::Paper => Strategy::Paper,
            StrategyKind::MultiPoint => Strategy::MultiPoint,
            StrategyKind::SsmScaling => Strategy::SsmScaling(self.ssm_scaling),
            StrategyKind::Predictive => Strategy::Predictive { predict_time: self.predict_time },
        }
    }
}

/// A strategy with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Strategy {
    /// The paper's single closest-point repulsion.
    Paper,
    /// Repulsion at the closest point of every link.
    MultiPoint,
    /// The paper's law with SSM speed scaling.
    SsmScaling(SsmScaling),
    /// The paper's law on an anticipated distance.
    Predictive {
        /// τ: anticipation time (s).
        predict_time: f64,
    },
}

impl Strategy {
    /// Its kind (the name in scenarios).
    pub fn kind(&self) -> StrategyKind {
        match self {
            Strategy::Paper => StrategyKind::Paper,
            Strategy::MultiPoint => StrategyKind::MultiPoint,
            Strategy::SsmScaling(_) => StrategyKind::SsmScaling,
            Strategy::Predictive { .. } => StrategyKind::Predictive,
        }
    }
}

/// The parameters of `ssm_scaling`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SsmScaling {
    /// Margin (m) at and above which the task runs at full speed.
    pub slow_band: f64,
    /// Margin (m) to regain after a protective stop before resuming.
    pub resume_margin: f64,
}

/// The speed scale of `ssm_scaling`, with the protective stop's memory.
///
/// With m = d_min − S_p the SSM margin:
///
/// ```text
/// s = clamp(m / slow_band, 0, 1)      while running
/// s = 0 (protective stop)             from m ≤ 0 until m ≥ resume_margin
/// ```
///
/// s scales the task's clock (the goal moves s times as fast) and the
/// attraction's joint speeds; the repulsion is not scaled, so in a
/// protective stop the robot only moves to get away from the co-worker,
/// which lowers the speed towards the co-worker in S_p. The integral of
/// the attraction is frozen while s < 1.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SsmGate {
    stopped: bool,
}

impl SsmGate {
    /// The scale for this step's margin (m).
    pub fn scale(&mut self, p: &SsmScaling, margin: f64) -> f64 {
        if margin <= 0.0 {
            self.stopped = true;
        } else if self.stopped && margin >= p.resume_margin {
            self.stopped = false;
        }
        if self.stopped { 0.0 } else { (margin / p.slow_band).clamp(0.0, 1.0) }
    }

    /// Whether a protective stop is in force.
    pub fn stopped(&self) -> bool {
        self.stopped
    }
}

/// `predictive`: the closest pair with its distance shortened by the
/// co-worker's approach speed along S over `predict_time` (s).
/// `human_velocity` is the co-worker's velocity (m/s, world).
pub fn anticipate(p: &Proximity, human_velocity: DVec3, predict_time: f64) -> Proximity {
    let approach = human_velocity.dot(p.direction).max(0.0);
    Proximity { distance: p.distance - approach * predict_time, ..*p }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::human::BodyPart;
    use crate::robot::LinkId;

    #[test]
    fn the_gate_slows_stops_and_resumes_with_hysteresis() {
        let p = SsmScaling { slow_band: 0.5, resume_margin: 0.1 };
        let mut g = SsmGate::default();
        assert_eq!(g.scale(&p, 1.0), 1.0);
        assert!((g.scale(&p, 0.25) - 0.5).abs() < 1e-12);
        assert_eq!(g.scale(&p, -0.01), 0.0);
        assert!(g.stopped());
        // Clear, but not by the resume margin: still stopped.
        assert_eq!(g.scale(&p, 0.05), 0.0);
        // Resumes at the resume margin, at the scale of that margin.
        assert!((g.scale(&p, 0.1) - 0.2).abs() < 1e-12);
        assert!(!g.stopped());
        assert!((g.scale(&p, 0.05) - 0.1).abs() < 1e-12);
    }

    #[test]
    fn anticipation_counts_only_the_approach() {
        let p = Proximity {
            distance: 1.0,
            robot_point: DVec3::new(1.0, 0.0, 1.0),
            human_point: DVec3::new(0.0, 0.0, 1.0),
            direction: DVec3::X,
            link: LinkId(3),
            part: Some(BodyPart::ALL[0]),
            element: 0,
        };
        // Walking towards the robot at 0.8 m/s, seen 0.5 s ahead.
        assert!((anticipate(&p, DVec3::new(0.8, 0.6, 0.0), 0.5).distance - 0.6).abs() < 1e-12);
        // Walking away: unchanged.
        assert_eq!(anticipate(&p, DVec3::new(-0.8, 0.0, 0.0), 0.5).distance, 1.0);
    }
}
