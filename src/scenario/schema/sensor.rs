//! `[[sensor]]` and `[perception]`: the cell's simulated sensors and what
//! the pipeline does with their observations (`scenarios/README.md`,
//! "Sensors").

use serde::{Deserialize, Serialize};

/// What a sensor measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SensorKindEntry {
    /// A depth camera.
    #[default]
    Depth,
    /// A body (skeleton) tracker.
    Skeleton,
}

/// Pinhole intrinsics (pixels).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntrinsicsEntry {
    /// Focal length along x (pixels).
    pub fx: f64,
    /// Focal length along y (pixels).
    pub fy: f64,
    /// Principal point x (pixels). Default: the image's centre.
    #[serde(default)]
    pub cx: Option<f64>,
    /// Principal point y (pixels). Default: the image's centre.
    #[serde(default)]
    pub cy: Option<f64>,
}

/// One `[[sensor]]`. Keys that one kind does not use are errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorEntry {
    /// Name (default `sensorN`, N its index).
    #[serde(default)]
    pub name: Option<String>,
    /// `depth` (default) or `skeleton`.
    #[serde(default)]
    pub kind: SensorKindEntry,
    /// The sensor's position (m): in the world, or in `link`'s frame.
    pub position: [f64; 3],
    /// The point it looks at, in the same frame (m).
    pub look_at: [f64; 3],
    /// Mount it on this robot link (default: fixed in the cell).
    #[serde(default)]
    pub link: Option<String>,
    /// Captures per second (Hz). Default 30.
    #[serde(default = "default_rate")]
    pub rate: f64,
    /// Capture to delivery (s). Default 0.
    #[serde(default)]
    pub latency: f64,
    /// Seed of its noise and dropout (default: its index).
    #[serde(default)]
    pub seed: Option<u64>,
    /// Probability that a pixel (depth) or a keypoint (skeleton) is lost.
    /// Default 0.
    #[serde(default)]
    pub dropout: f64,
    /// Depth: image width (pixels). Default 320.
    #[serde(default)]
    pub width: Option<u32>,
    /// Depth: image height (pixels). Default 240.
    #[serde(default)]
    pub height: Option<u32>,
    /// Horizontal field of view (deg). Default 87 (depth), 70 (skeleton).
    #[serde(default)]
    pub fov_deg: Option<f64>,
    /// Skeleton: vertical field of view (deg). Default 60.
    #[serde(default)]
    pub vfov_deg: Option<f64>,
    /// Depth: intrinsics instead of `fov_deg`.
    #[serde(default)]
    pub intrinsics: Option<IntrinsicsEntry>,
    /// Depth: nearest return (m, z). Default 0.3.
    #[serde(default)]
    pub range_min: Option<f64>,
    /// Farthest return (m). Default 6 (depth, z) and 4.5 (skeleton,
    /// distance).
    #[serde(default)]
    pub range_max: Option<f64>,
    /// Depth: σ(z) = noise_a + noise_b·z², the constant term (m). Default 0.
    #[serde(default)]
    pub noise_a: Option<f64>,
    /// Depth: the quadratic term (1/m). Default 0.
    #[serde(default)]
    pub noise_b: Option<f64>,
    /// Skeleton: σ of each keypoint coordinate (m). Default 0.
    #[serde(default)]
    pub noise: Option<f64>,
}

fn default_rate() -> f64 {
    30.0
}

/// What the controller is given while nothing is seen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum UnseenEntry {
    /// The last perception that saw the co-worker.
    #[default]
    HoldLast,
    /// That perception grown at `safety.human_speed`.
    Grow,
    /// A protective stop.
    Stop,
}

/// `[perception]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PerceptionSection {
    /// Points within this distance of the robot (at its pose of capture) or
    /// of the fixed cell are filtered out (m). Default 0.05.
    pub margin: f64,
    /// The margins widen by this many σ(z) of each camera's depth noise.
    /// Default 3.
    pub noise_sigmas: f64,
    /// A depth point is kept only with this many others within
    /// `neighbor_radius` (0: keep every point). Default 3.
    pub min_neighbors: u32,
    /// See `min_neighbors` (m, at most 0.1). Default 0.05.
    pub neighbor_radius: f64,
    /// While nothing is seen: `hold_last` (default), `grow` or `stop`.
    pub unseen: UnseenEntry,
}

impl Default for PerceptionSection {
    fn default() -> Self {
        Self { margin: 0.05, noise_sigmas: 3.0, min_neighbors: 3, neighbor_radius: 0.05, unseen: UnseenEntry::HoldLast }
    }
}
