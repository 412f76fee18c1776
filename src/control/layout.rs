//! The pick-and-place cell: conveyors, objects, the layout and the nominal
//! route of the tool through it.
//!
//! The route is cut into legs ([`Leg`]); the task follows one leg at a
//! time, and the renderer draws them all joined ([`PickPlaceConfig::route`]),
//! so the path drawn is the path followed. Positions are in the world frame
//! (m).

use crate::math::{DQuat, DVec2, DVec3};

pub use super::path::MAX_PATH_POINTS;

/// Most via points between the pick and the place approach: a carry leg is
/// grasp, lift, the via points, the place approach and the place.
pub const MAX_VIA_POINTS: usize = MAX_PATH_POINTS - 4;

/// A conveyor belt: the top surface runs from `start` to `end` at `height`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conveyor {
    /// Upstream end of the belt's centre line (m, floor XY).
    pub start: DVec2,
    /// Downstream end (m).
    pub end: DVec2,
    /// Height of the belt surface (m).
    pub height: f64,
    /// Belt width (m).
    pub width: f64,
    /// Belt speed (m/s).
    pub speed: f64,
}

impl Conveyor {
    /// Unit direction of travel.
    pub fn direction(&self) -> DVec2 {
        (self.end - self.start).normalize_or_zero()
    }

    /// Belt length (m).
    pub fn length(&self) -> f64 {
        (self.end - self.start).length()
    }

    /// Point on the belt surface at `s` metres from the start.
    pub fn point(&self, s: f64) -> DVec3 {
        let p = self.start + self.direction() * s;
        DVec3::new(p.x, p.y, self.height)
    }
}

/// Where an object is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjectState {
    /// Travelling on conveyor A towards the pick point.
    OnConveyorA,
    /// Stopped at the pick point.
    Waiting,
    /// Held by the gripper.
    Carried,
    /// Travelling away on conveyor B.
    OnConveyorB,
}

/// One object (a box of the configured size).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Object {
    /// Centre of the box (m, world).
    pub position: DVec3,
    /// Distance travelled along its current belt (m).
    pub belt_s: f64,
    /// Where it is.
    pub state: ObjectState,
}

/// The pick-and-place cell as a scenario describes it: everything but
/// where the robot's home puts the tool.
#[derive(Debug, Clone, PartialEq)]
pub struct PickPlaceLayout {
    /// Supply belt.
    pub conveyor_a: Conveyor,
    /// Take-away belt.
    pub conveyor_b: Conveyor,
    /// Object size (m).
    pub object_size: DVec3,
    /// The object stops this far before conveyor A's end (centre, m).
    pub pick_before_end: f64,
    /// Objects are placed this far after conveyor B's start (centre, m).
    pub place_after_start: f64,
    /// Height of the approach points above grasp and place (m).
    pub approach_height: f64,
    /// Via points between the pick approach and the place approach (m), at
    /// most [`MAX_VIA_POINTS`].
    pub via: Vec<DVec3>,
    /// Cruise speed of the nominal trajectory (m/s).
    pub tool_speed: f64,
    /// Acceleration of the nominal trajectory (m/s²).
    pub tool_accel: f64,
    /// Dwell at the pick (s).
    pub pick_time: f64,
    /// Dwell at the place (s).
    pub place_time: f64,
    /// How close the TCP must come to a path's end to call it reached (m).
    pub tolerance: f64,
}

/// The layout with the robot's home: what the task runs.
#[derive(Debug, Clone, PartialEq)]
pub struct PickPlaceConfig {
    /// The cell.
    pub layout: PickPlaceLayout,
    /// Home TCP position (m).
    pub home: DVec3,
    /// Tool orientation held throughout.
    pub orientation: DQuat,
}

/// The legs of the nominal route, in the order the task follows them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Leg {
    /// Home to above the grasp point.
    Approach,
    /// Down onto the waiting object.
    Descend,
    /// Lift, the via points, down onto the place point.
    Carry,
    /// Up from the place point and back home.
    Return,
}

impl Leg {
    /// Every leg, in order.
    pub const ALL: [Leg; 4] = [Leg::Approach, Leg::Descend, Leg::Carry, Leg::Return];
}

/// A short polyline (at most [`MAX_PATH_POINTS`] points), without
/// allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polyline {
    points: [DVec3; MAX_PATH_POINTS],
    len: usize,
}

impl Polyline {
    fn new() -> Self {
        Self { points: [DVec3::ZERO; MAX_PATH_POINTS], len: 0 }
    }

    fn push(&mut self, p: DVec3) {
        if self.len < MAX_PATH_POINTS {
            self.points[self.len] = p;
            self.len += 1;
        }
    }

    /// The points.
    pub fn points(&self) -> &[DVec3] {
        &self.points[..self.len]
    }
}

impl PickPlaceConfig {
    /// Where the TCP touches the top of an object waiting at the pick point.
    pub fn grasp_point(&self) -> DVec3 {
        let l = &self.layout;
        l.conveyor_a.point(l.conveyor_a.length() - l.pick_before_end) + DVec3::Z * l.object_size.z
    }

    /// Where the TCP releases an object on conveyor B.
    pub fn place_point(&self) -> DVec3 {
        let l = &self.layout;
        l.conveyor_b.point(l.place_after_start) + DVec3::Z * l.object_size.z
    }

    /// The points of one leg of the nominal route, from its start to its
    /// end.
    pub fn leg(&self, leg: Leg) -> Polyline {
        let up = DVec3::Z * self.layout.approach_height;
        let (grasp, place) = (self.grasp_point(), self.place_point());
        let mut p = Polyline::new();
        match leg {
            Leg::Approach => [self.home, grasp + up].into_iter().for_each(|q| p.push(q)),
            Leg::Descend => [grasp + up, grasp].into_iter().for_each(|q| p.push(q)),
            Leg::Carry => {
                p.push(grasp);
                p.push(grasp + up);
                self.layout.via.iter().take(MAX_VIA_POINTS).for_each(|q| p.push(*q));
                p.push(place + up);
                p.push(place);
            }
            Leg::Return => [place, place + up, self.home].into_iter().for_each(|q| p.push(q)),
        }
        p
    }

    /// The whole nominal route, home to home: the legs joined (each leg
    /// starts where the one before ends).
    pub fn route(&self) -> Vec<DVec3> {
        let mut route = vec![self.home];
        for leg in Leg::ALL {
            route.extend_from_slice(&self.leg(leg).points()[1..]);
        }
        route
    }
}
