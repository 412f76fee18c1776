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
    let mut best = (f64::INFINITY, q.clone(), Unreachable { position_m: f64::INFINITY, rotation_rad: f64::INFINITY });
    for _ in 0..ITERATIONS {
        forward_kinematics(model, &q, &mut kin);
        let pose = *kin.link_pose(link);
        let tcp = pose.transform_point3(offset);
        let e_p = position - tcp;
        let e_r = orientation.map_or(DVec3::ZERO, |o| rotation_error(o, quat_of(&pose)));
        let error = Unreachable { position_m: e_p.length(), rotation_rad: e_r.length() };
        // Rotation errors weigh as their arc at 1 m.
        let cost = error.position_m + error.rotation_rad;
        if cost < best.0 {
            best = (cost, q.clone(), error);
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
    let (_, _, error) = best;
    Err(error)
}
