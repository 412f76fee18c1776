//! The cell's extent: the sampled balls a camera preset should hold in view
//! (`render::Camera::framed`).
//!
//! World frame, metres. It is the union of
//! * the fixtures (conveyors and tables, as the perception's boxes);
//! * every co-worker's body over the run, sampled every
//!   [`HUMAN_SAMPLE_S`] along its compiled motion (its path or walk area);
//! * the robot's collision capsules (its pedestal included) along its
//!   **nominal** path ([`CellModel::nominal`]: the co-workers far away),
//!   sampled every [`ROBOT_SAMPLE_S`] over at most [`ROBOT_HORIZON_S`] of
//!   the run, plus the home posture.
//!
//! Avoidance moves the robot off that path; in the shipped cells it stays
//! near the nominal sweep, and the framing's margin takes the rest.
//! Nothing here feeds back into a run: the extent only places cameras.

use std::sync::Arc;

use crate::geometry::Capsule;
use crate::human::Body;
use crate::math::{DAffine3, DVec3};

use super::{CellModel, World};

/// Interval at which co-workers' bodies are sampled (s).
pub const HUMAN_SAMPLE_S: f64 = 0.1;
/// Interval at which the robot's nominal sweep is sampled (s).
pub const ROBOT_SAMPLE_S: f64 = 0.02;
/// The longest stretch of the nominal path swept (s): a cyclic task has
/// repeated itself by then, and the sweep stays under a second.
pub const ROBOT_HORIZON_S: f64 = 60.0;

/// What a camera should hold in view: balls in the world frame (m), each
/// a sampled point of a fixture, a co-worker or the robot with the radius
/// about it that the thing fills. Balls near each other are merged on a
/// [`GRID_M`] grid (the larger radius kept, grown by the cell's half
/// diagonal), so a long sweep stays a few thousand balls.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Extent {
    cells: std::collections::BTreeMap<(i64, i64, i64), (DVec3, f64)>,
}

/// The grid on which nearby balls merge (m).
pub const GRID_M: f64 = 0.05;

impl Extent {
    /// Whether nothing was added.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Grow to hold the ball of `radius` about `p`.
    pub fn add_ball(&mut self, p: DVec3, radius: f64) {
        let key = (p / GRID_M).floor().as_i64vec3();
        let centre = (key.as_dvec3() + DVec3::splat(0.5)) * GRID_M;
        let r = radius + (p - centre).length();
        let slot = self.cells.entry((key.x, key.y, key.z)).or_insert((centre, r));
        slot.1 = slot.1.max(r);
    }

    /// Grow to hold a capsule (its ends and its axis' middle).
    pub fn add_capsule(&mut self, c: &Capsule) {
        self.add_ball(c.a, c.radius);
        self.add_ball((c.a + c.b) * 0.5, c.radius);
        self.add_ball(c.b, c.radius);
    }

    /// The balls (centre, radius), in a fixed order.
    pub fn balls(&self) -> impl Iterator<Item = (DVec3, f64)> + '_ {
        self.cells.values().copied()
    }

    /// The axis-aligned box that holds every ball (`None` when empty).
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        self.balls().fold(None, |acc, (p, r)| {
            let (lo, hi) = (p - DVec3::splat(r), p + DVec3::splat(r));
            Some(match acc {
                None => (lo, hi),
                Some((a, b)) => (a.min(lo), b.max(hi)),
            })
        })
    }
}

/// The cell's extent (see the module's documentation). Deterministic: the
/// same model gives the same balls.
pub fn cell_extent(model: &CellModel) -> Extent {
    let mut e = Extent::default();
    for b in model.fixtures() {
        let (c, s) = (b.axis.x, b.axis.y);
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                let (x, y) = (sx * b.half.x, sy * b.half.y);
                let p = b.center + DVec3::new(c * x - s * y, s * x + c * y, 0.0);
                e.add_ball(p + DVec3::Z * b.half.z, 0.0);
                e.add_ball(p - DVec3::Z * b.half.z, 0.0);
            }
        }
    }
    let horizon = model.steps() as f64 * model.dt();
    let mut body = Body::empty();
    for human in model.humans() {
        let samples = (horizon / HUMAN_SAMPLE_S).ceil() as u64;
        for k in 0..=samples {
            human.pose_at(None, (k as f64 * HUMAN_SAMPLE_S).min(horizon), &mut body);
            for part in &body.parts {
                e.add_capsule(part);
            }
        }
    }
    let nominal = Arc::new(model.nominal());
    let mut world = World::new(Arc::clone(&nominal));
    let every = ((ROBOT_SAMPLE_S / model.dt()).round() as u64).max(1);
    let steps = nominal.steps().min((ROBOT_HORIZON_S / model.dt()).round() as u64);
    add_robot(&mut e, model, world.frame().link_poses);
    for k in 1..=steps {
        world.step();
        if k % every == 0 {
            add_robot(&mut e, model, world.frame().link_poses);
        }
    }
    e
}

fn add_robot(e: &mut Extent, model: &CellModel, poses: &[DAffine3]) {
    for element in model.geometry().elements() {
        e.add_capsule(&element.proxy.transformed(&poses[element.link.0]));
    }
}
