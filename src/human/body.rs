//! The co-worker's body: 16 capsules and spheres, sized from the height.

use crate::geometry::capsule::Capsule;
use crate::math::DVec3;

/// The parts of the mannequin, in the order of [`Body::parts`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub enum BodyPart {
    Head,
    Neck,
    Torso,
    Pelvis,
    UpperArmLeft,
    UpperArmRight,
    ForearmLeft,
    ForearmRight,
    HandLeft,
    HandRight,
    ThighLeft,
    ThighRight,
    ShinLeft,
    ShinRight,
    FootLeft,
    FootRight,
}

/// Number of body parts.
pub const BODY_PARTS: usize = 16;

impl BodyPart {
    /// Every part, in index order.
    pub const ALL: [BodyPart; BODY_PARTS] = [
        BodyPart::Head,
        BodyPart::Neck,
        BodyPart::Torso,
        BodyPart::Pelvis,
        BodyPart::UpperArmLeft,
        BodyPart::UpperArmRight,
        BodyPart::ForearmLeft,
        BodyPart::ForearmRight,
        BodyPart::HandLeft,
        BodyPart::HandRight,
        BodyPart::ThighLeft,
        BodyPart::ThighRight,
        BodyPart::ShinLeft,
        BodyPart::ShinRight,
        BodyPart::FootLeft,
        BodyPart::FootRight,
    ];

    /// Index into [`Body::parts`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// snake_case name, as written in traces.
    pub fn name(self) -> &'static str {
        match self {
            BodyPart::Head => "head",
            BodyPart::Neck => "neck",
            BodyPart::Torso => "torso",
            BodyPart::Pelvis => "pelvis",
            BodyPart::UpperArmLeft => "upper_arm_left",
            BodyPart::UpperArmRight => "upper_arm_right",
            BodyPart::ForearmLeft => "forearm_left",
            BodyPart::ForearmRight => "forearm_right",
            BodyPart::HandLeft => "hand_left",
            BodyPart::HandRight => "hand_right",
            BodyPart::ThighLeft => "thigh_left",
            BodyPart::ThighRight => "thigh_right",
            BodyPart::ShinLeft => "shin_left",
            BodyPart::ShinRight => "shin_right",
            BodyPart::FootLeft => "foot_left",
            BodyPart::FootRight => "foot_right",
        }
    }
}

/// Segment lengths and radii of the mannequin (m), for a person of the
/// given height. The proportions are those of a 1.75 m adult scaled
/// uniformly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mannequin {
    /// Standing height, floor to the top of the head (m).
    pub height: f64,
    pub(crate) s: f64,
}

/// The height the proportions are drawn for (m).
pub const NOMINAL_HEIGHT: f64 = 1.75;

impl Mannequin {
    /// A mannequin of the given height (m, > 0).
    pub fn new(height: f64) -> Self {
        Self { height, s: height / NOMINAL_HEIGHT }
    }

    /// Thigh length, hip to knee.
    pub fn thigh(&self) -> f64 {
        0.43 * self.s
    }
    /// Shin length, knee to ankle.
    pub fn shin(&self) -> f64 {
        0.43 * self.s
    }
    /// Upper-arm length, shoulder to elbow.
    pub fn upper_arm(&self) -> f64 {
        0.29 * self.s
    }
    /// Forearm length, elbow to wrist.
    pub fn forearm(&self) -> f64 {
        0.26 * self.s
    }
    /// Height of the top of the head above the hip joints.
    pub fn head_top_above_hip(&self) -> f64 {
        0.82 * self.s
    }
}

/// The co-worker's body at one instant, in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// The parts, indexed by [`BodyPart::index`].
    pub parts: [Capsule; BODY_PARTS],
    /// The reference point the paper logs: the middle of the torso's axis
    /// (about 1.23 m above the floor for a 1.75 m person).
    pub reference: DVec3,
    /// Ground point under the pelvis.
    pub ground: DVec3,
    /// Facing direction, rad from +X towards +Y.
    pub heading: f64,
}

impl Body {
    /// A body with every part collapsed at the origin (before the first
    /// pose).
    pub fn empty() -> Self {
        Self {
            parts: [Capsule::sphere(DVec3::ZERO, 0.0); BODY_PARTS],
            reference: DVec3::ZERO,
            ground: DVec3::ZERO,
            heading: 0.0,
        }
    }

    /// One part.
    pub fn part(&self, part: BodyPart) -> &Capsule {
        &self.parts[part.index()]
    }
}
