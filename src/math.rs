//! The one place where math types meet.
//!
//! safecell computes in `f64` throughout. Poses are [`glam::DAffine3`] (a
//! rotation matrix plus a translation, metres), points and vectors are
//! [`glam::DVec3`]. parry's shapes take its own pose type and nalgebra's small
//! matrices carry the damped-least-squares algebra; the conversions to both
//! live here and nowhere else. `f32` appears only at the GPU boundary.
//!
//! Frames: the world frame is the robot's base frame, Z up, metres. Rotations
//! follow the right-hand rule.

pub use glam::{DAffine3, DMat3, DQuat, DVec2, DVec3};

/// Rotation matrix from URDF roll-pitch-yaw angles (rad).
///
/// URDF's convention is extrinsic X-Y-Z (roll about X, then pitch about Y,
/// then yaw about Z, all about the fixed axes), i.e. `R = Rz(yaw) · Ry(pitch) ·
/// Rx(roll)`.
pub fn rotation_from_rpy(rpy: [f64; 3]) -> DMat3 {
    let [roll, pitch, yaw] = rpy;
    DMat3::from_rotation_z(yaw) * DMat3::from_rotation_y(pitch) * DMat3::from_rotation_x(roll)
}

/// Pose from a URDF `origin` (translation in m, rpy in rad).
pub fn pose_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> DAffine3 {
    DAffine3::from_mat3_translation(rotation_from_rpy(rpy), DVec3::from_array(xyz))
}

/// Unit quaternion of a pose's rotation part (the matrix is assumed
/// orthonormal, as every pose safecell builds is).
pub fn quat_of(pose: &DAffine3) -> DQuat {
    DQuat::from_mat3(&pose.matrix3).normalize()
}

/// parry's pose type (rotation quaternion + translation).
pub type ParryPose = parry3d_f64::math::Pose;

/// Convert a pose to parry's representation.
pub fn to_parry(pose: &DAffine3) -> ParryPose {
    ParryPose::from_parts(pose.translation, quat_of(pose))
}

/// 3-vector as a nalgebra column.
pub fn na3(v: DVec3) -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(v.x, v.y, v.z)
}

/// 6-vector `[linear; angular]` as a nalgebra column.
pub fn na6(lin: DVec3, ang: DVec3) -> nalgebra::Vector6<f64> {
    nalgebra::Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
}

/// Rotation vector (axis × angle, rad) that takes `from` onto `to`, expressed
/// in the world frame: `to = exp([w]×) · from`. Its angle lies in [0, π].
pub fn rotation_error(to: DQuat, from: DQuat) -> DVec3 {
    let mut dq = to * from.conjugate();
    if dq.w < 0.0 {
        dq = -dq;
    }
    let (axis, angle) = dq.to_axis_angle();
    if angle.abs() < 1e-12 { DVec3::ZERO } else { axis * angle }
}

/// `x` mapped to [−π, π).
pub fn wrap_angle(x: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    (x + std::f64::consts::PI).rem_euclid(two_pi) - std::f64::consts::PI
}

/// Smoothstep 3t² − 2t³ on [0, 1] (C¹, clamped outside).
pub fn smoothstep(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn rpy_is_extrinsic_xyz() {
        // Roll 90° then yaw 90° about the fixed axes: X stays X after roll,
        // then yaw turns it into Y; Y becomes Z after roll and stays Z.
        let r = rotation_from_rpy([FRAC_PI_2, 0.0, FRAC_PI_2]);
        assert!((r * DVec3::X - DVec3::Y).length() < 1e-12);
        assert!((r * DVec3::Y - DVec3::Z).length() < 1e-12);
        assert!((r * DVec3::Z - DVec3::X).length() < 1e-12);
    }

    #[test]
    fn rotation_error_recovers_a_small_rotation() {
        let from = DQuat::from_rotation_y(0.3);
        let w = DVec3::new(0.01, -0.02, 0.015);
        let to = DQuat::from_scaled_axis(w) * from;
        assert!((rotation_error(to, from) - w).length() < 1e-12);
    }

    #[test]
    fn wrap_angle_range() {
        for x in [-10.0, -3.5, 0.0, 3.2, 7.0] {
            let w = wrap_angle(x);
            assert!((-std::f64::consts::PI..std::f64::consts::PI).contains(&w));
            assert!(((x - w) / std::f64::consts::TAU).fract().abs() < 1e-9);
        }
    }
}
