//! Geometry: capsules, robot collision shapes and the robot–co-worker
//! minimum distance.
//!
//! * [`capsule`]: the capsule type and capsule–capsule distance.
//! * [`shapes`]: robot collision elements as enclosing capsules and as exact
//!   parry shapes.
//! * [`distance`]: the minimum distance query with witness points.
//! * [`mesh_tree`]: exact segment–triangle-mesh distance over an
//!   oriented-box tree (the `exact` level's meshes).
//! * [`fixture`]: the fixed cell (conveyors, tables) as boxes.

pub mod capsule;
pub mod distance;
pub mod fixture;
pub mod mesh_tree;
pub mod shapes;

pub use capsule::{Capsule, distance_capsule_capsule};
pub use distance::{Coherence, DistanceQuery, GeometryLevel, Proximity};
pub use fixture::{ClearanceCache, Obb, clearance, conveyor_boxes, table_boxes};
pub use shapes::{Element, RobotGeometry};

/// Errors while preparing collision geometry.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// The robot has no collision (or visual) geometry at all.
    #[error("robot \"{robot}\" has no collision or visual geometry: its distance to the co-worker is undefined")]
    NoCollisionGeometry {
        /// Robot name.
        robot: String,
    },
    /// A collision element could not be turned into a shape.
    #[error("link \"{link}\" collision {index}: {message}")]
    BadShape {
        /// Link name.
        link: String,
        /// Element index within the link.
        index: usize,
        /// What went wrong.
        message: String,
    },
}

impl crate::error::Kind for GeometryError {
    fn kind(&self) -> crate::error::ErrorKind {
        crate::error::ErrorKind::Input
    }
}
