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

/// A posture in the body's own frame (X forward, Y left, Z up, origin on
/// the floor under the pelvis): what a pose is before it is placed at the
/// co-worker's position and heading.
#[derive(Debug, Clone, Copy)]
struct Posture {
    parts: [Capsule; super::body::BODY_PARTS],
    /// The paper's reference point (the middle of the torso's axis).
    reference: DVec3,
}

impl Posture {
    /// Every part collapsed at the origin (before the first posture).
    const EMPTY: Self =
        Self { parts: [Capsule::sphere(DVec3::ZERO, 0.0); super::body::BODY_PARTS], reference: DVec3::ZERO };
}

/// The posture at `speed` (m/s) after walking `distance` (m), written into
/// `out` (in place: a memo's posture is not copied).
fn posture(m: &Mannequin, speed: f64, distance: f64, out: &mut Posture) {
    let s = m.s;
    let alpha = smoothstep(speed / FULL_SWING_SPEED);
    let phi = std::f64::consts::TAU * distance / (CYCLE_LENGTH * s);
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
    let local = &mut out.parts;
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

    out.reference = z(0.30);
}

/// Place `posture` at the sample's position and heading, writing
/// world-frame capsules.
fn place(posture: &Posture, sample: &MotionSample, body: &mut Body) {
    let (sh, ch) = sample.heading.sin_cos();
    let origin = DVec3::new(sample.position.x, sample.position.y, 0.0);
    let to_world = |v: DVec3| origin + DVec3::new(ch * v.x - sh * v.y, sh * v.x + ch * v.y, v.z);
    for (dst, src) in body.parts.iter_mut().zip(posture.parts.iter()) {
        *dst = Capsule::new(to_world(src.a), to_world(src.b), src.radius);
    }
    body.reference = to_world(posture.reference);
    body.ground = origin;
    body.heading = sample.heading;
}

/// Pose the mannequin for one motion sample, writing world-frame capsules.
pub fn pose_body(m: &Mannequin, sample: &MotionSample, body: &mut Body) {
    let mut p = Posture::EMPTY;
    posture(m, sample.speed, sample.distance, &mut p);
    place(&p, sample, body);
}

/// One co-worker's last posture, to place it again without working it out
/// while the co-worker neither walks nor changes speed (standing or turning
/// on the spot: most of a typical cell's steps). A posture is a function of
/// the mannequin, the speed and the distance walked alone, so where those
/// are the same bits so is the posture, and [`PoseMemo::pose`] gives the
/// body [`pose_body`] gives, bit for bit: a memo changes no pose, only its
/// cost.
#[derive(Debug, Clone)]
pub struct PoseMemo {
    /// The inputs of `posture`: the mannequin's scale (all its lengths
    /// follow from it), the speed and the distance (bits); `None` before
    /// the first.
    key: Option<[u64; 3]>,
    posture: Posture,
}

impl Default for PoseMemo {
    fn default() -> Self {
        Self { key: None, posture: Posture::EMPTY }
    }
}

impl PoseMemo {
    /// Pose `body` as [`pose_body`] does, reusing the last posture when its
    /// inputs (the mannequin's scale, the speed, the distance) were the
    /// same.
    pub fn pose(&mut self, m: &Mannequin, sample: &MotionSample, body: &mut Body) {
        let key = [m.s.to_bits(), sample.speed.to_bits(), sample.distance.to_bits()];
        if self.key != Some(key) {
            posture(m, sample.speed, sample.distance, &mut self.posture);
            self.key = Some(key);
        }
        place(&self.posture, sample, body);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::DVec2;

    /// Every coordinate's bits, so that a sign of zero counts too.
    fn bits(body: &Body) -> Vec<u64> {
        let mut out: Vec<u64> = body
            .parts
            .iter()
            .flat_map(|c| [c.a, c.b].into_iter().flat_map(|p| p.to_array()))
            .map(f64::to_bits)
            .collect();
        out.extend(body.parts.iter().map(|c| c.radius.to_bits()));
        out.extend(body.reference.to_array().into_iter().chain(body.ground.to_array()).map(f64::to_bits));
        out.push(body.heading.to_bits());
        out
    }

    fn sample(x: f64, heading: f64, speed: f64, distance: f64) -> MotionSample {
        MotionSample { position: DVec2::new(x, 0.3), heading, speed, velocity: DVec2::ZERO, distance }
    }

    /// Through a memo, a co-worker who walks, stops, turns on the spot,
    /// stands, walks on and changes size is posed as [`pose_body`] poses
    /// them, bit for bit, at every sample.
    #[test]
    fn a_memo_poses_as_pose_body_does() {
        let (tall, short) = (Mannequin::new(1.9), Mannequin::new(1.6));
        let mut samples = Vec::new();
        for k in 0..20 {
            let t = k as f64 * 0.05;
            samples.push((tall, sample(1.0 + 0.4 * t, 0.2, 0.4, 0.4 * t)));
        }
        // Stopped: the same posture, turning and then still.
        for k in 0..10 {
            samples.push((tall, sample(1.4, 0.2 + 0.1 * k as f64, 0.0, 0.4)));
        }
        samples.extend([(tall, sample(1.4, 1.1, 0.0, 0.4)); 3]);
        // The signs of zero of a heading are inputs too.
        samples.extend([(tall, sample(1.4, -0.0, 0.0, 0.4)), (tall, sample(1.4, 0.0, 0.0, 0.4))]);
        // Speeding up on the spot (the posture changes with speed alone).
        samples.extend([(tall, sample(1.4, 1.1, 0.1, 0.4)), (tall, sample(1.4, 1.1, 0.2, 0.4))]);
        // Another mannequin with the same motion.
        samples.extend([(short, sample(1.4, 1.1, 0.2, 0.4)), (tall, sample(1.4, 1.1, 0.2, 0.4))]);
        let mut memo = PoseMemo::default();
        let (mut memoised, mut direct) = (Body::empty(), Body::empty());
        for (i, (m, s)) in samples.iter().enumerate() {
            memo.pose(m, s, &mut memoised);
            pose_body(m, s, &mut direct);
            assert_eq!(bits(&memoised), bits(&direct), "sample {i}: {s:?}");
        }
    }
}
