//! The sensors of a cell: what each is, where it is mounted, when it
//! captures and how its measurements err.

use crate::math::DAffine3;
use crate::robot::LinkId;

use super::camera::Intrinsics;

/// Where a sensor sits. Its pose maps the sensor's optical frame (x right,
/// y down, z forward) into the world (fixed) or into a link's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mount {
    /// Fixed in the cell: the optical frame in the world.
    Fixed(DAffine3),
    /// On a robot link: the optical frame in the link's frame; the sensor
    /// moves with the link.
    Link {
        /// The link.
        link: LinkId,
        /// The optical frame in the link's frame.
        offset: DAffine3,
    },
}

impl Mount {
    /// The optical frame in the world, with the links at `link_poses`.
    pub fn pose(&self, link_poses: &[DAffine3]) -> DAffine3 {
        match self {
            Mount::Fixed(p) => *p,
            Mount::Link { link, offset } => link_poses[link.0] * *offset,
        }
    }
}

/// A depth camera: a pinhole image of z per pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthCamera {
    /// Image size and focal lengths.
    pub intrinsics: Intrinsics,
    /// Returns nearer than this are dropped (m, z).
    pub range_min: f64,
    /// Returns farther than this are dropped (m, z).
    pub range_max: f64,
    /// Depth noise σ(z) = `noise_a` + `noise_b`·z² (m; Khoshelham &
    /// Elberink's model for structured light), Gaussian, added to z.
    pub noise_a: f64,
    /// See `noise_a` (1/m).
    pub noise_b: f64,
    /// Probability that a pixel returns nothing.
    pub dropout: f64,
}

/// A body tracker: the co-worker's keypoints (each body part's two axis
/// endpoints; joints shared by two parts are one keypoint), each seen when
/// its line of sight from the sensor is clear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyTracker {
    /// Horizontal and vertical fields of view (rad) about the optical axis.
    pub fov: (f64, f64),
    /// Keypoints farther than this are not seen (m).
    pub range_max: f64,
    /// σ of the Gaussian noise on each coordinate of a keypoint (m).
    pub noise: f64,
    /// Probability that a keypoint is not reported.
    pub dropout: f64,
}

/// What a sensor measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SensorKind {
    /// A depth camera.
    Depth(DepthCamera),
    /// A skeleton tracker.
    Skeleton(BodyTracker),
}

/// One sensor of the cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensor {
    /// Name (the `frames/NAME/` folder of its depth images).
    pub name: String,
    /// What it measures.
    pub kind: SensorKind,
    /// Where it sits.
    pub mount: Mount,
    /// Captures per second (Hz).
    pub rate: f64,
    /// From capture to delivery (s).
    pub latency: f64,
    /// The seed of its noise and dropout.
    pub seed: u64,
}

/// When a sensor captures and delivers, in control steps of `dt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    /// Steps between captures (1/(rate·dt), at least 1).
    pub period: f64,
    /// Steps from capture to delivery, round(latency/dt).
    pub latency: u64,
}

impl Schedule {
    /// The schedule of `sensor` at control period `dt` (s).
    pub fn new(sensor: &Sensor, dt: f64) -> Self {
        Self { period: (1.0 / (sensor.rate * dt)).max(1.0), latency: (sensor.latency / dt).round() as u64 }
    }

    /// The step of capture `m` (0, 1, …): round(m · period).
    pub fn capture_step(&self, m: u64) -> u64 {
        (m as f64 * self.period).round() as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_30_hz_camera_captures_every_33_or_34_ms() {
        let sensor = Sensor {
            name: "cam".into(),
            kind: SensorKind::Skeleton(BodyTracker { fov: (1.0, 1.0), range_max: 5.0, noise: 0.0, dropout: 0.0 }),
            mount: Mount::Fixed(DAffine3::IDENTITY),
            rate: 30.0,
            latency: 0.05,
            seed: 0,
        };
        let s = Schedule::new(&sensor, 0.001);
        assert_eq!(s.latency, 50);
        let steps: Vec<u64> = (0..4).map(|m| s.capture_step(m)).collect();
        assert_eq!(steps, vec![0, 33, 67, 100]);
        assert_eq!(s.capture_step(30), 1000, "30 captures a second, no drift");
        let fast = Schedule::new(&Sensor { rate: 5000.0, latency: 0.0004, ..sensor }, 0.001);
        assert_eq!((fast.period, fast.latency), (1.0, 0), "at most one capture a step; latency rounds");
    }
}
