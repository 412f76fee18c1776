//! Walking animation: joint angles from the distance walked and the speed.
//!
//! The gait phase is `φ = 2π · distance / cycle_length`, so the legs never
//! slide: the body moves exactly as far as its steps carry it. Swing
//! amplitudes grow smoothly with speed and vanish when the co-worker stands,
//! so the posture is continuous in time whenever speed is (the motion
//! planner ramps speed, see [`super::motion`]). The pelvis height is set so
//! that the lower foot rests on the floor.
//!
//! Local body frame: X forward (the heading), Y to the left, Z up, origin on
//! the floor under the pelvis. Angles are in radians; a positive hip or
//! shoulder angle swings the limb forward.

use super::body::{Body, BodyPart, Mannequin};
use super::motion::MotionSample;
use crate::geometry::capsule::Capsule;
use crate::math::{DVec3, smoothstep};

/// Distance walked in one full gait cycle (two steps) for a 1.75 m person (m).
pub const CYCLE_LENGTH: f64 = 0.9;
/// Speed at which the swing reaches full amplitude (m/s).
pub const FULL_SWING_SPEED: f64 = 0.45;

const HIP_SWING: f64 = 24.0 * std::f64::consts::PI / 180.0;
const KNEE_BASE: f64 = 5.0 * std::f64::consts::PI / 180.0;
const KNEE_SWING: f64 = 45.0 * std::f64::consts::PI / 180.0;
const SHOULDER_SWING: f64 = 20.0 * std::f64::consts::PI / 180.0;
const ELBOW_BASE: f64 = 12.0 * std::f64::consts::PI / 180.0;
const ELBOW_SWING: f64 = 18.0 * std::f64::consts::PI / 180.0;
const ARM_ABDUCTION: f64 = 6.0 * std::f64::consts::PI / 180.0;

struct Leg {
    hip: DVec3,
    knee: DVec3,
    ankle: DVec3,
    heel: DVec3,
    toe: DVec3,
    /// Height of the lowest foot point below the hip joint.
    drop: f64,
}

fn leg(m: &Mannequin, side: f64, hip_angle: f64, knee_flex: f64) -> Leg {
    let s = m.s;
    let hip = DVec3::new(0.0, side * 0.09 * s, 0.0);
    let (sh, ch) = hip_angle.sin_cos();
    let knee = hip + DVec3::new(sh, 0.0, -ch) * m.thigh();
    let (ss, cs) = (hip_angle - knee_flex).sin_cos();
    let ankle = knee + DVec3::new(ss, 0.0, -cs) * m.shin();
    let heel = ankle + DVec3::new(-0.04, 0.0, -0.045) * s;
    let toe = ankle + DVec3::new(0.16, 0.0, -0.045) * s;
    let drop = -(heel.z.min(toe.z)) + FOOT_RADIUS * s;
    Leg { hip, knee, ankle, heel, toe, drop }
}

const FOOT_RADIUS: f64 = 0.04;

fn arm(m: &Mannequin, side: f64, shoulder_z: f64, swing: f64, elbow_flex: f64) -> [Capsule; 3] {
    let s = m.s;
    let shoulder = DVec3::new(0.0, side * 0.20 * s, shoulder_z);
    let (sa, ca) = ARM_ABDUCTION.sin_cos();
    let dir = |angle: f64| {
        let (sn, cn) = angle.sin_cos();
        DVec3::new(sn * ca, side * sa, -cn * ca)
    };
    let upper = dir(swing);
    let elbow = shoulder + upper * m.upper_arm();
    let lower = dir(swing + elbow_flex);
    let wrist = elbow + lower * m.forearm();
    let hand = wrist + lower * 0.07 * s;
    [Capsule::new(shoulder, elbow, 0.05 * s), Capsule::new(elbow, wrist, 0.043 * s), Capsule::sphere(hand, 0.05 * s)]
}

/// Pose the mannequin for one motion sample, writing world-frame capsules.
pub fn pose_body(m: &Mannequin, sample: &MotionSample, body: &mut Body) {
    let s = m.s;
    let alpha = smoothstep(sample.speed / FULL_SWING_SPEED);
    let phi = std::f64::consts::TAU * sample.distance / (CYCLE_LENGTH * s);
    let (sp, cp) = phi.sin_cos();

    let hip_l = alpha * HIP_SWING * sp;
    let knee_l = KNEE_BASE + alpha * KNEE_SWING * cp.max(0.0).powi(2);
    let knee_r = KNEE_BASE + alpha * KNEE_SWING * (-cp).max(0.0).powi(2);
    let left = leg(m, 1.0, hip_l, knee_l);
    let right = leg(m, -1.0, -hip_l, knee_r);
    let hip_z = left.drop.max(right.drop);

    let shoulder_l = -alpha * SHOULDER_SWING * sp;
    let elbow_l = ELBOW_BASE + alpha * ELBOW_SWING * (0.5 - 0.5 * sp);
    let elbow_r = ELBOW_BASE + alpha * ELBOW_SWING * (0.5 + 0.5 * sp);
    let shoulder_z = hip_z + 0.50 * s;
    let arm_l = arm(m, 1.0, shoulder_z, shoulder_l, elbow_l);
    let arm_r = arm(m, -1.0, shoulder_z, -shoulder_l, elbow_r);

    let up = |v: DVec3| v + DVec3::new(0.0, 0.0, hip_z);
    let z = |h: f64| DVec3::new(0.0, 0.0, hip_z + h * s);
    let mut local = [Capsule::sphere(DVec3::ZERO, 0.0); super::body::BODY_PARTS];
    local[BodyPart::Head.index()] = Capsule::sphere(z(0.71) + DVec3::new(0.01 * s, 0.0, 0.0), 0.11 * s);
    local[BodyPart::Neck.index()] = Capsule::new(z(0.56), z(0.66), 0.055 * s);
    local[BodyPart::Torso.index()] = Capsule::new(z(0.17), z(0.43), 0.15 * s);
    local[BodyPart::Pelvis.index()] =
        Capsule::new(z(0.02) - DVec3::new(0.0, 0.08 * s, 0.0), z(0.02) + DVec3::new(0.0, 0.08 * s, 0.0), 0.12 * s);
    local[BodyPart::UpperArmLeft.index()] = arm_l[0];
    local[BodyPart::ForearmLeft.index()] = arm_l[1];
    local[BodyPart::HandLeft.index()] = arm_l[2];
    local[BodyPart::UpperArmRight.index()] = arm_r[0];
    local[BodyPart::ForearmRight.index()] = arm_r[1];
    local[BodyPart::HandRight.index()] = arm_r[2];
    for (l, thigh, shin, foot) in [
        (&left, BodyPart::ThighLeft, BodyPart::ShinLeft, BodyPart::FootLeft),
        (&right, BodyPart::ThighRight, BodyPart::ShinRight, BodyPart::FootRight),
    ] {
        local[thigh.index()] = Capsule::new(up(l.hip), up(l.knee), 0.075 * s);
        local[shin.index()] = Capsule::new(up(l.knee), up(l.ankle), 0.055 * s);
        local[foot.index()] = Capsule::new(up(l.heel), up(l.toe), FOOT_RADIUS * s);
    }

    let (sh, ch) = sample.heading.sin_cos();
    let origin = DVec3::new(sample.position.x, sample.position.y, 0.0);
    let to_world = |v: DVec3| origin + DVec3::new(ch * v.x - sh * v.y, sh * v.x + ch * v.y, v.z);
    for (dst, src) in body.parts.iter_mut().zip(local.iter()) {
        *dst = Capsule::new(to_world(src.a), to_world(src.b), src.radius);
    }
    body.reference = to_world(z(0.30));
    body.ground = origin;
    body.heading = sample.heading;
}
