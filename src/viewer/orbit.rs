//! An orbit camera for interactive use, and picking points on the floor.
//!
//! World frame as everywhere: X forward, Y left, Z up, metres. The orbit
//! camera circles `target` at `distance`; `yaw` is the azimuth of the eye
//! about +Z measured from +X (rad, counter-clockwise seen from above) and
//! `pitch` its elevation above the floor plane (rad, positive = above).

use glam::{Vec2, Vec3, Vec4};

use crate::render::Camera;

/// Highest elevation (rad): just short of straight down, where the view's
/// up direction would be undefined.
pub const MAX_PITCH: f32 = 1.5533; // 89°
/// Lowest elevation (rad): slightly below the floor plane.
pub const MIN_PITCH: f32 = -0.35;
/// Closest and farthest eye distance (m).
pub const DISTANCE_RANGE: (f32, f32) = (0.4, 40.0);
/// Radians of orbit per pixel of mouse motion.
const ORBIT_RATE: f32 = 0.008;

/// A camera that orbits, pans and zooms about a target point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    /// Point orbited and looked at (m).
    pub target: Vec3,
    /// Azimuth of the eye about +Z from +X (rad).
    pub yaw: f32,
    /// Elevation of the eye above the floor plane (rad).
    pub pitch: f32,
    /// Eye–target distance (m).
    pub distance: f32,
    /// Vertical field of view (rad).
    pub fov_y: f32,
}

impl OrbitCamera {
    /// The orbit camera that sees what `camera` sees (pitch limited to
    /// [`MAX_PITCH`]; a camera looking straight down keeps its image's up
    /// direction through the yaw).
    pub fn from_camera(camera: &Camera) -> Self {
        let offset = camera.eye - camera.target;
        let distance = offset.length().clamp(DISTANCE_RANGE.0, DISTANCE_RANGE.1);
        let horizontal = Vec2::new(offset.x, offset.y);
        let yaw = if horizontal.length() > 1e-4 * distance {
            horizontal.y.atan2(horizontal.x)
        } else {
            // Seen from straight above, the image's up is −(cos yaw, sin yaw).
            (-camera.up.y).atan2(-camera.up.x)
        };
        let pitch = (offset.z / offset.length().max(1e-6)).clamp(-1.0, 1.0).asin().clamp(MIN_PITCH, MAX_PITCH);
        Self { target: camera.target, yaw, pitch, distance, fov_y: camera.fov_y }
    }

    /// The eye position (m).
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + self.distance * Vec3::new(cp * cy, cp * sy, sp)
    }

    /// As a pinhole camera (up = +Z).
    pub fn camera(&self) -> Camera {
        Camera { eye: self.eye(), target: self.target, up: Vec3::Z, fov_y: self.fov_y }
    }

    /// Orbit by a mouse motion of `delta` pixels: right turns the view to
    /// the right (the eye moves left about the target), down lowers the eye.
    pub fn orbit(&mut self, delta: Vec2) {
        self.yaw = (self.yaw - delta.x * ORBIT_RATE).rem_euclid(std::f32::consts::TAU);
        self.pitch = (self.pitch + delta.y * ORBIT_RATE).clamp(MIN_PITCH, MAX_PITCH);
    }

    /// Pan by a mouse motion of `delta` pixels in a view `height` pixels
    /// tall: the point under the cursor follows the cursor (at the target's
    /// depth).
    pub fn pan(&mut self, delta: Vec2, height: f32) {
        let forward = (self.target - self.eye()).normalize_or_zero();
        let right = forward.cross(Vec3::Z).normalize_or(Vec3::X);
        let up = right.cross(forward);
        let metres_per_pixel = 2.0 * self.distance * (self.fov_y / 2.0).tan() / height.max(1.0);
        self.target += (-delta.x * right + delta.y * up) * metres_per_pixel;
    }

    /// Zoom by `steps` notches (positive = closer), 10 % per notch.
    pub fn zoom(&mut self, steps: f32) {
        self.distance = (self.distance * 0.9f32.powf(steps)).clamp(DISTANCE_RANGE.0, DISTANCE_RANGE.1);
    }
}

/// Where the ray through pixel `pixel` (from the top-left corner of a view
/// of `size` pixels) meets the floor plane z = 0, or `None` when it points
/// away from the floor or meets it farther than 100 m.
pub fn floor_point(camera: &Camera, pixel: Vec2, size: Vec2) -> Option<Vec3> {
    if size.x <= 0.0 || size.y <= 0.0 {
        return None;
    }
    let inverse = camera.view_projection(size.x / size.y).inverse();
    let ndc = Vec2::new(2.0 * pixel.x / size.x - 1.0, 1.0 - 2.0 * pixel.y / size.y);
    let unproject = |z: f32| {
        let p = inverse * Vec4::new(ndc.x, ndc.y, z, 1.0);
        p.truncate() / p.w
    };
    let (near, far) = (unproject(0.0), unproject(1.0));
    let dir = far - near;
    if dir.z.abs() < 1e-9 {
        return None;
    }
    let s = -near.z / dir.z;
    let hit = near + dir * s;
    (s > 0.0 && (hit - camera.eye).length() < 100.0).then_some(hit)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::camera::Preset;

    fn project(camera: &Camera, p: Vec3, size: Vec2) -> Vec2 {
        let clip = camera.view_projection(size.x / size.y) * p.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        Vec2::new((ndc.x + 1.0) / 2.0 * size.x, (1.0 - ndc.y) / 2.0 * size.y)
    }

    #[test]
    fn a_preset_round_trips_through_the_orbit_camera() {
        for preset in [Preset::Iso, Preset::Front, Preset::Side] {
            let c = Camera::preset(preset);
            let o = OrbitCamera::from_camera(&c);
            assert!((o.eye() - c.eye).length() < 1e-4, "{preset:?}: {:?} vs {:?}", o.eye(), c.eye);
        }
        // Straight down: the eye moves by at most the 1° pitch limit, and
        // the image keeps +Y up.
        let top = Camera::preset(Preset::Top);
        let o = OrbitCamera::from_camera(&top);
        assert!((o.eye() - top.eye).length() < 0.2);
        let size = Vec2::new(800.0, 600.0);
        let a = project(&o.camera(), Vec3::new(1.5, 0.0, 0.0), size);
        let b = project(&o.camera(), Vec3::new(1.5, 1.0, 0.0), size);
        assert!(b.y < a.y - 50.0 && (b.x - a.x).abs() < 5.0, "{a} {b}");
    }

    #[test]
    fn floor_picking_inverts_projection() {
        let size = Vec2::new(960.0, 540.0);
        for camera in [Camera::preset(Preset::Iso), Camera::preset(Preset::Top)] {
            for p in [Vec3::new(1.0, 0.5, 0.0), Vec3::new(3.0, -1.2, 0.0), Vec3::new(0.2, 2.0, 0.0)] {
                let px = project(&camera, p, size);
                let hit = floor_point(&camera, px, size).unwrap();
                assert!((hit - p).length() < 2e-3, "{p} → {px} → {hit}");
            }
        }
        // Above the horizon there is no floor.
        let side = Camera::preset(Preset::Side);
        assert!(floor_point(&side, Vec2::new(480.0, 0.0), size).is_none());
    }

    #[test]
    fn orbit_pan_and_zoom_move_the_eye_as_expected() {
        let mut o = OrbitCamera::from_camera(&Camera::preset(Preset::Iso));
        let (d, t) = (o.distance, o.target);
        o.orbit(Vec2::new(100.0, 0.0));
        assert!((o.distance - d).abs() < 1e-6 && (o.target - t).length() < 1e-6);
        assert!(((o.eye() - o.target).length() - d).abs() < 1e-4);
        o.orbit(Vec2::new(0.0, 10_000.0));
        assert_eq!(o.pitch, MAX_PITCH);
        o.zoom(1.0);
        assert!((o.distance - 0.9 * d).abs() < 1e-4);
        o.zoom(-1000.0);
        assert_eq!(o.distance, DISTANCE_RANGE.1);
        // Panning right by the view's height moves the target by the
        // visible height at the target's depth.
        let mut o = OrbitCamera::from_camera(&Camera::preset(Preset::Front));
        let before = o.target;
        o.pan(Vec2::new(0.0, 600.0), 600.0);
        let moved = (o.target - before).length();
        let visible = 2.0 * o.distance * (o.fov_y / 2.0).tan();
        assert!((moved - visible).abs() < 1e-3, "{moved} vs {visible}");
    }
}
