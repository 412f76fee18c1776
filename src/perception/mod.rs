//! Perception: the co-worker as the cell's sensors see it.
//!
//! A cell with `[[sensor]]` entries gives its controller the co-worker as
//! perceived — late, noisy, sampled, occluded — while safety is still
//! judged on the true body. Without sensors, perception is the identity
//! and nothing of this module runs.
//!
//! * [`sensor`]: depth cameras and body trackers, their mounts and
//!   schedules;
//! * [`camera`]: pinhole intrinsics and depth images ray cast on the CPU
//!   (deterministic, parallel rows);
//! * [`ray`]: rays against capsules, boxes and the floor;
//! * [`capture`]: one capture, from true poses to an observation (noise,
//!   dropout, range, the fixed-cell and self-filters, occlusion);
//! * [`cloud`]: point clouds in a grid, and the nearest point to capsules;
//! * [`perceived`]: the perceived co-worker (its own type) and the robot's
//!   distance to it;
//! * [`pipeline`]: captures on their schedules, latency queues, fusion and
//!   the policy when nothing is seen.
//!
//! Frames: the world frame (the robot base's, Z up, m). A sensor's pose
//! maps its optical frame (x right, y down, z forward) into the world.

pub mod camera;
pub mod capture;
pub mod cloud;
pub mod perceived;
pub mod pipeline;
pub mod ray;
pub mod sensor;

pub use camera::{Background, Caster, DepthImage, Intrinsics, look_at};
pub use capture::Filters;
pub use cloud::Cloud;
pub use perceived::{Observation, PerceivedCoworker, PerceivedQuery};
pub use pipeline::{Percept, Perception, PerceptionScratch, PerceptionState, Unseen, update};
pub use sensor::{BodyTracker, DepthCamera, Mount, Schedule, Sensor, SensorKind};
