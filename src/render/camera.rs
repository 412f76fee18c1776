//! Cameras: the presets and custom ones from the scenario.
//!
//! World frame: X forward from the robot towards the co-worker's usual
//! side, Y left, Z up, metres. Matrices are f32 (the GPU boundary), WebGPU
//! depth range 0..1.

use glam::{Mat4, Vec3};

/// Where a framed preset puts the cell's extent, in normalised device
/// coordinates (−1 … 1, y up): within [`FILL`] of the half-width and of the
/// lower half-height, and below [`FILL_TOP`], which leaves a band at the top
/// for the HUD (it covers about a quarter of the height at the left).
pub const FILL: f32 = 0.92;
/// The top of the framed window in normalised device coordinates.
pub const FILL_TOP: f32 = 0.62;

/// A pinhole camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position (m).
    pub eye: Vec3,
    /// Point looked at (m).
    pub target: Vec3,
    /// Up direction for the image.
    pub up: Vec3,
    /// Vertical field of view (rad).
    pub fov_y: f32,
}

/// The preset poses (their names are the scenario's: `scenario::CameraPreset`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// Three-quarter view of the whole cell.
    Iso,
    /// Looking along −X at the robot.
    Front,
    /// Looking along +Y.
    Side,
    /// Straight down, X to the right.
    Top,
}

impl Camera {
    /// A preset's pose.
    pub fn preset(preset: Preset) -> Self {
        let c = |eye: [f32; 3], target: [f32; 3], up: [f32; 3], fov_deg: f32| Camera {
            eye: Vec3::from(eye),
            target: Vec3::from(target),
            up: Vec3::from(up),
            fov_y: fov_deg.to_radians(),
        };
        match preset {
            Preset::Iso => c([5.4, -4.3, 3.5], [1.25, 0.0, 0.75], [0.0, 0.0, 1.0], 40.0),
            Preset::Front => c([6.6, 0.0, 3.1], [1.0, 0.0, 0.85], [0.0, 0.0, 1.0], 38.0),
            Preset::Side => c([1.3, -6.5, 1.6], [1.3, 0.0, 0.95], [0.0, 0.0, 1.0], 38.0),
            Preset::Top => c([1.5, 0.0, 8.5], [1.5, 0.0, 0.0], [0.0, 1.0, 0.0], 36.0),
        }
    }

    /// A preset's direction and field of view, placed to frame `extent`
    /// in an image of aspect `aspect` (width / height): the camera looks
    /// along the preset's direction, and its target and distance are the
    /// nearest for which every ball of the extent lies within the window
    /// `±FILL` × `−FILL … FILL_TOP` of normalised device coordinates,
    /// centred in it. An empty extent gives the preset as it stands.
    pub fn framed(preset: Preset, extent: &crate::sim::Extent, aspect: f32) -> Self {
        let base = Self::preset(preset);
        let Some((lo, hi)) = extent.bounds() else {
            return base;
        };
        let dir = (base.target - base.eye).normalize();
        let right = dir.cross(base.up).normalize();
        let up = right.cross(dir);
        // tan of the half angles; the window's edges as slopes from the axis.
        let ty = (base.fov_y * 0.5).tan();
        let tx = ty * aspect;
        let (side, top, bottom) = (tx * FILL, ty * FILL_TOP, ty * FILL);
        let centre = ty * (FILL_TOP - FILL) * 0.5;
        let balls: Vec<(Vec3, f32)> = extent.balls().map(|(p, r)| (p.as_vec3(), r as f32)).collect();
        let mut target = ((lo + hi) * 0.5).as_vec3();
        // The distance that holds every ball about `target`: a ball of
        // radius r whose centre is x to the side and z deep has no point
        // farther than x + r to the side or nearer than z − r, so it is
        // inside when (x + r) / (z − r) is within the window's slope.
        let fit = |target: Vec3| {
            balls
                .iter()
                .map(|&(c, r)| {
                    let v = c - target;
                    let (x, y) = (v.dot(right), v.dot(up));
                    let need = ((x.abs() + r) / side).max((y + r) / top).max((r - y) / bottom);
                    need - (v.dot(dir) - r)
                })
                .fold(0.0f32, f32::max)
        };
        // Each pass moves the target so that the balls' projection from the
        // fitting distance is centred in the window; a few passes settle it
        // to well under a pixel, and the distance is fitted again about the
        // last target.
        for _ in 0..8 {
            let distance = fit(target);
            // The corners of the balls' projection, as slopes from the axis.
            let (mut low, mut high) = (glam::Vec2::splat(f32::INFINITY), glam::Vec2::splat(f32::NEG_INFINITY));
            for &(c, r) in &balls {
                let v = c - target;
                let z = distance + v.dot(dir) - r;
                let p = glam::Vec2::new(v.dot(right), v.dot(up));
                low = low.min((p - glam::Vec2::splat(r)) / z);
                high = high.max((p + glam::Vec2::splat(r)) / z);
            }
            let off = (low + high) * 0.5 - glam::Vec2::new(0.0, centre);
            target += (right * off.x + up * off.y) * distance;
        }
        let distance = fit(target);
        Camera { eye: target - dir * distance, target, up: base.up, fov_y: base.fov_y }
    }

    /// View matrix (world → camera, right-handed).
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up)
    }

    /// Projection matrix for an image of the given aspect ratio.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        glam::camera::rh::proj::directx::perspective(self.fov_y, aspect, 0.05, 60.0)
    }

    /// World → clip.
    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::DVec3;
    use crate::sim::Extent;

    fn ndc(camera: &Camera, aspect: f32, p: Vec3) -> Vec3 {
        camera.view_projection(aspect).project_point3(p)
    }

    fn cell() -> Extent {
        let mut e = Extent::default();
        // A small bench: a 0.8 m arm on a pedestal, a table, a walk area.
        for p in
            [[0.0, 0.0, 0.0], [0.0, 0.0, 1.6], [0.8, 0.4, 0.9], [0.9, -0.5, 0.0], [2.0, 0.6, 1.8], [2.1, -0.7, 0.0]]
        {
            e.add_ball(DVec3::from(p), 0.1);
        }
        e
    }

    #[test]
    fn a_framed_preset_holds_every_ball_and_touches_an_edge() {
        let e = cell();
        for preset in [Preset::Iso, Preset::Front, Preset::Side, Preset::Top] {
            for aspect in [16.0 / 9.0, 4.0 / 3.0, 1.0] {
                let c = Camera::framed(preset, &e, aspect);
                let base = Camera::preset(preset);
                let dir = (c.target - c.eye).normalize();
                assert!(dir.dot((base.target - base.eye).normalize()) > 0.99999, "{preset:?}: the direction is kept");
                let mut edge = 0.0f32;
                for (p, r) in e.balls() {
                    for d in [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z] {
                        let q = ndc(&c, aspect, p.as_vec3() + d * r as f32);
                        assert!(q.x.abs() <= FILL + 1e-3, "{preset:?} {aspect}: {q:?}");
                        assert!((-FILL - 1e-3..=FILL_TOP + 1e-3).contains(&q.y), "{preset:?} {aspect}: {q:?}");
                        assert!((0.0..1.0).contains(&q.z), "{preset:?}: in front of the camera");
                        edge = edge.max(q.x.abs() / FILL).max(q.y / FILL_TOP).max(-q.y / FILL);
                    }
                }
                assert!(edge > 0.94, "{preset:?} {aspect}: the cell fills the frame ({edge})");
            }
        }
    }

    #[test]
    fn framing_follows_the_cell_and_an_empty_cell_keeps_the_preset() {
        let e = cell();
        let mut far = Extent::default();
        let shift = DVec3::new(5.0, -3.0, 0.0);
        for (p, r) in e.balls() {
            far.add_ball(p + shift, r);
        }
        let (a, b) = (Camera::framed(Preset::Iso, &e, 1.5), Camera::framed(Preset::Iso, &far, 1.5));
        assert!((b.eye - a.eye - shift.as_vec3()).length() < 0.08, "a moved cell moves the camera with it");
        assert_eq!(Camera::framed(Preset::Side, &Extent::default(), 1.5), Camera::preset(Preset::Side));
    }
}
