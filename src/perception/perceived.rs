//! The co-worker as the sensors report it, and the robot's distance to it.
//!
//! [`PerceivedCoworker`] is its own type, never a [`crate::human::Body`]:
//! the controller is given what is perceived, safety is judged on the true
//! body, and no function takes one for the other.

use std::sync::Arc;

use super::cloud::{Cloud, NearScratch, NearestPoint};
use crate::geometry::{Capsule, Proximity, RobotGeometry, distance_capsule_capsule};
use crate::human::BodyPart;
use crate::math::{DAffine3, DVec3};
use crate::robot::LinkId;

/// What one capture of one sensor saw of the co-worker (world frame).
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// The sensor's index.
    pub sensor: usize,
    /// The step of capture.
    pub captured: u64,
    /// The sensor's optical frame at capture (world).
    pub pose: DAffine3,
    /// Points on the co-worker (depth cameras; empty for trackers).
    pub cloud: Cloud,
    /// Body parts seen (trackers; empty for depth cameras).
    pub parts: Vec<(BodyPart, Capsule)>,
}

impl Observation {
    /// Whether it saw nothing of the co-worker.
    pub fn is_empty(&self) -> bool {
        self.cloud.is_empty() && self.parts.is_empty()
    }
}

/// The co-worker as perceived: the newest observation of every sensor,
/// fused in the world frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PerceivedCoworker {
    /// The fused points (m).
    pub cloud: Cloud,
    /// The fused body parts.
    pub parts: Vec<(BodyPart, Capsule)>,
    /// The step of the newest capture fused, if any.
    pub captured: Option<u64>,
}

impl PerceivedCoworker {
    /// Fuse the newest observations of the sensors.
    pub fn fuse<'a>(observations: impl Iterator<Item = &'a Arc<Observation>>) -> Self {
        let mut out = Self::default();
        let mut points = Vec::new();
        for o in observations {
            points.extend_from_slice(o.cloud.points());
            out.parts.extend_from_slice(&o.parts);
            out.captured = out.captured.max(Some(o.captured));
        }
        out.cloud = Cloud::new(points, super::cloud::CELL);
        out
    }

    /// Whether nothing of the co-worker is perceived.
    pub fn is_empty(&self) -> bool {
        self.cloud.is_empty() && self.parts.is_empty()
    }

    /// The centre of what is perceived (m): the mean of the points and the
    /// parts' centres. `None` when empty.
    pub fn centroid(&self) -> Option<DVec3> {
        let n = self.cloud.len() + self.parts.len();
        (n > 0).then(|| {
            let sum: DVec3 = self.cloud.points().iter().copied().sum::<DVec3>()
                + self.parts.iter().map(|(_, c)| c.center()).sum::<DVec3>();
            sum / n as f64
        })
    }
}

/// The robot's distance to a [`PerceivedCoworker`], on the robot's
/// enclosing capsules: reusable buffers.
#[derive(Debug, Clone)]
pub struct PerceivedQuery {
    world: Vec<Capsule>,
    links: Vec<LinkId>,
    slot_of: Vec<usize>,
    near: NearScratch,
    best: Vec<Option<NearestPoint>>,
    result: Vec<Option<Proximity>>,
}

fn point_proximity(n: &NearestPoint, grown: f64, world: &[Capsule], link: LinkId) -> Proximity {
    let w = &world[n.capsule];
    let s = (n.axis - n.point).try_normalize().unwrap_or(DVec3::Z);
    Proximity {
        distance: n.distance - grown,
        robot_point: n.axis - s * w.radius,
        human_point: n.point + s * grown,
        direction: s,
        link,
        part: None,
        element: n.capsule,
    }
}

impl PerceivedQuery {
    /// Buffers for `geometry`.
    pub fn new(geometry: &RobotGeometry) -> Self {
        let (links, slot_of) = geometry.link_slots();
        Self { world: Vec::new(), links, slot_of, near: NearScratch::default(), best: Vec::new(), result: Vec::new() }
    }

    /// The robot's enclosing capsules with the links at `link_poses`
    /// (world).
    pub fn place<'a>(&'a mut self, geometry: &RobotGeometry, link_poses: &[DAffine3]) -> &'a [Capsule] {
        self.world.clear();
        self.world.extend(geometry.elements().iter().map(|e| e.proxy.transformed(&link_poses[e.link.0])));
        &self.world
    }

    /// The closest pair between the robot (links at `link_poses`) and what
    /// is perceived, every point and part grown by `grown` (m); the
    /// distance is infinite when nothing is perceived.
    pub fn min_distance(
        &mut self,
        geometry: &RobotGeometry,
        link_poses: &[DAffine3],
        seen: &PerceivedCoworker,
        grown: f64,
    ) -> Proximity {
        self.closest(geometry, link_poses, seen, grown, f64::INFINITY, false);
        self.result[0].unwrap_or(Proximity {
            distance: f64::INFINITY,
            robot_point: DVec3::ZERO,
            human_point: DVec3::ZERO,
            direction: DVec3::Z,
            link: geometry.elements().first().map_or(LinkId(0), |e| e.link),
            part: None,
            element: 0,
        })
    }

    /// The closest pair of every link nearer than `cutoff` (m) to what is
    /// perceived, appended to `out` in the order the links first appear in
    /// the geometry (as [`crate::geometry::DistanceQuery::per_link`]).
    pub fn per_link(
        &mut self,
        geometry: &RobotGeometry,
        link_poses: &[DAffine3],
        seen: &PerceivedCoworker,
        grown: f64,
        cutoff: f64,
        out: &mut Vec<Proximity>,
    ) {
        self.closest(geometry, link_poses, seen, grown, cutoff, true);
        out.extend(self.result.iter().flatten());
    }

    fn closest(
        &mut self,
        geometry: &RobotGeometry,
        link_poses: &[DAffine3],
        seen: &PerceivedCoworker,
        grown: f64,
        cutoff: f64,
        each_link: bool,
    ) {
        self.place(geometry, link_poses);
        let slots = if each_link { self.links.len() } else { 1 };
        let slot_of = &self.slot_of;
        let group = |i: usize| if each_link { slot_of[i] } else { 0 };
        self.best.clear();
        self.best.resize(slots, None);
        // Points: the cloud's distance is to the capsules' surfaces, less
        // the growth.
        seen.cloud.nearest_each(&self.world, group, cutoff + grown, &mut self.near, &mut self.best);
        let (world, result) = (&self.world, &mut self.result);
        result.clear();
        result.extend(
            self.best.iter().map(|b| b.map(|n| point_proximity(&n, grown, world, geometry.elements()[n.capsule].link))),
        );
        // Parts: capsule against capsule.
        for (i, w) in world.iter().enumerate() {
            let slot = &mut result[group(i)];
            for (part, c) in &seen.parts {
                let (d, pa, pb) = distance_capsule_capsule(w, &Capsule { radius: c.radius + grown, ..*c });
                if d < cutoff && slot.is_none_or(|s| d < s.distance) {
                    let s = (pa - pb).try_normalize().unwrap_or(DVec3::Z);
                    *slot = Some(Proximity {
                        distance: d,
                        robot_point: pa - s * w.radius,
                        human_point: pb + s * (c.radius + grown),
                        direction: s,
                        link: geometry.elements()[i].link,
                        part: Some(*part),
                        element: i,
                    });
                }
            }
        }
    }
}
