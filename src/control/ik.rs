//! Inverse kinematics: the joint positions that put the TCP at a pose,
//! solved by damped least squares from a seed posture (what
//! `task.home_tcp` is turned into).
//!
//! Each iteration takes the TCP's position error e_p (m, base frame) and
//! its rotation error e_r (the rotation vector from the current to the
//! target orientation, rad, base frame), solves
//! Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ [e_p; e_r] with the 6×n tool Jacobian (3×n and
//! e_p alone when no orientation is asked for), scales Δq so that no joint
//! moves more than 0.2 rad (m) at once, and clamps q into the joint limits.
//!
//! [`solve_clear`] runs that from the seed and from [`STARTS`] more
//! postures spread over the joint ranges (a Halton sequence over the
//! middle 80 % of each range), and keeps, of the postures that reach the
//! pose, the one nearest the middle of its ranges: the smallest
//! Σ ((q_i − m_i) / (upper_i − lower_i))², m_i the middle of joint i's
//! range (the joint-limit cost the controller's null space descends). A
//! redundant arm has many postures for one pose, and DLS from a singular
//! seed (a cobot's straight-up zero) easily lands on one at a limit.

use crate::math::{DQuat, DVec3, quat_of, rotation_error};
use crate::robot::{KinematicState, LinkId, RobotModel, forward_kinematics, frame_jacobian};

use super::dls::{solve3, solve6};

/// Most iterations.
const ITERATIONS: usize = 2000;
/// Damping λ.
const LAMBDA: f64 = 0.02;
/// Largest joint step per iteration (rad or m).
const MAX_STEP: f64 = 0.2;
/// A solution is within these of the target (m, rad).
pub const POSITION_TOLERANCE: f64 = 1e-5;
/// See [`POSITION_TOLERANCE`].
pub const ROTATION_TOLERANCE: f64 = 1e-4;

/// Postures tried by [`solve_clear`] beyond the seed.
pub const STARTS: usize = 24;

/// Why no solution was found: how close the solver came.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unreachable {
    /// Remaining position error (m).
    pub position_m: f64,
    /// Remaining rotation error (rad).
    pub rotation_rad: f64,
}

/// The joint positions (within the limits) that put the point `offset` of
/// `link` (in that link's frame) at `position` (base frame, m) with the
/// link's orientation `orientation` (when given), starting from `seed`.
pub fn solve(
    model: &RobotModel,
    link: LinkId,
    offset: DVec3,
    position: DVec3,
    orientation: Option<DQuat>,
    seed: &[f64],
) -> Result<Vec<f64>, Unreachable> {
    let n = model.dof();
    let (lower, upper) = (model.lower_limits(), model.upper_limits());
    let mut q: Vec<f64> = seed.iter().enumerate().map(|(i, v)| v.clamp(lower[i], upper[i])).collect();
    let mut kin = KinematicState::new(model);
    let (mut linear, mut angular, mut dq) = (vec![DVec3::ZERO; n], vec![DVec3::ZERO; n], vec![0.0; n]);
    let mut closest = Unreachable { position_m: f64::INFINITY, rotation_rad: f64::INFINITY };
    for _ in 0..ITERATIONS {
        forward_kinematics(model, &q, &mut kin);
        let pose = *kin.link_pose(link);
        let tcp = pose.transform_point3(offset);
        let e_p = position - tcp;
        let e_r = orientation.map_or(DVec3::ZERO, |o| rotation_error(o, quat_of(&pose)));
        let error = Unreachable { position_m: e_p.length(), rotation_rad: e_r.length() };
        // Rotation errors weigh as their arc at 1 m.
        if error.position_m + error.rotation_rad < closest.position_m + closest.rotation_rad {
            closest = error;
        }
        if error.position_m <= POSITION_TOLERANCE && error.rotation_rad <= ROTATION_TOLERANCE {
            return Ok(q);
        }
        frame_jacobian(model, &kin, link, tcp, &mut linear, &mut angular);
        match orientation {
            Some(_) => solve6(&linear, &angular, LAMBDA, e_p, e_r, &mut dq),
            None => solve3(&linear, LAMBDA, e_p, &mut dq),
        }
        let largest = dq.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let scale = if largest > MAX_STEP { MAX_STEP / largest } else { 1.0 };
        for i in 0..n {
            q[i] = (q[i] + dq[i] * scale).clamp(lower[i], upper[i]);
        }
    }
    Err(closest)
}

/// [`solve`] from `seed` and from [`STARTS`] postures spread over the
/// joint ranges; of the postures that reach the pose, the one nearest the
/// middle of the ranges (see the module's notes; the earliest of equals).
/// Deterministic. Fails with the closest approach of all when
/// none reaches it.
pub fn solve_clear(
    model: &RobotModel,
    link: LinkId,
    offset: DVec3,
    position: DVec3,
    orientation: Option<DQuat>,
    seed: &[f64],
) -> Result<Vec<f64>, Unreachable> {
    let (lower, upper) = (model.lower_limits(), model.upper_limits());
    // (Joints without finite limits count nothing.)
    let cost = |q: &[f64]| {
        q.iter()
            .enumerate()
            .map(|(i, v)| {
                let span = upper[i] - lower[i];
                if span.is_finite() && span > 0.0 { ((v - 0.5 * (lower[i] + upper[i])) / span).powi(2) } else { 0.0 }
            })
            .sum::<f64>()
    };
    let mut best: Option<(f64, Vec<f64>)> = None;
    let mut closest = Unreachable { position_m: f64::INFINITY, rotation_rad: f64::INFINITY };
    for k in 0..=STARTS {
        let start: Vec<f64> = if k == 0 {
            seed.to_vec()
        } else {
            (0..model.dof())
                .map(|i| {
                    let (lo, hi) = (lower[i].max(-std::f64::consts::PI), upper[i].min(std::f64::consts::PI));
                    lo + (hi - lo) * (0.1 + 0.8 * halton(k, PRIMES[i % PRIMES.len()]))
                })
                .collect()
        };
        match solve(model, link, offset, position, orientation, &start) {
            Ok(q) => {
                let c = cost(&q);
                if best.as_ref().is_none_or(|(b, _)| c < *b) {
                    best = Some((c, q));
                }
            }
            Err(e) => {
                if e.position_m + e.rotation_rad < closest.position_m + closest.rotation_rad {
                    closest = e;
                }
            }
        }
    }
    best.map(|(_, q)| q).ok_or(closest)
}

/// Bases of the Halton sequence, one per joint.
const PRIMES: [u32; 12] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37];

/// The `k`-th element of the Halton sequence in `base`, in (0, 1).
fn halton(mut k: usize, base: u32) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    let b = base as usize;
    while k > 0 {
        f /= base as f64;
        r += f * (k % b) as f64;
        k /= b;
    }
    r
}
