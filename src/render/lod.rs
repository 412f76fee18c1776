//! Levels of detail for the round primitives (spheres, hemispheres, tubes,
//! cylinders).
//!
//! Each round primitive is tessellated at several segment counts
//! ([`SEGMENTS`]). A view draws each instance with the fewest segments
//! whose silhouette stays within [`MAX_ERROR_PX`] of the true circle: a
//! regular n-gon inscribed in a circle of radius r pixels misses it by at
//! most r·(1 − cos(π/n)). A software rasteriser pays for every triangle
//! (setup, binning and the partly covered blocks along its edges) in the
//! view and again in the shadow map, so a limb 8 pixels across needs no
//! more than a dozen segments, and a close-up still gets 64.
//!
//! The level is a pure function of the instance and the view, so frames
//! stay deterministic and a fixed surface drawn again over its own depth
//! (the re-shade of render/background.rs) is drawn with the same triangles.
//! The parts of one capsule (a tube and two hemispheres) share one
//! [`Extent`] and so one level: their rims meet vertex for vertex.

use glam::{Mat4, Vec3};

use super::camera::Camera;
use super::mesh::{self, MeshData, MeshId};

/// Segments around the axis, coarse to fine. Multiples of four, so that
/// every level has vertices on the axes and the same bounds as the finest.
pub const SEGMENTS: [u32; 8] = [4, 8, 12, 16, 24, 32, 48, 64];

/// Levels per round primitive.
pub const LEVELS: usize = SEGMENTS.len();

/// The largest distance (pixels of the view, texels of the shadow map)
/// between a drawn silhouette and the true one. At half a pixel the facets
/// of a sleeve's end showed in a 4× enlargement; at a third they do not, for
/// the same CPU per frame within the noise (render bench frame, 2026-12-15).
pub const MAX_ERROR_PX: f32 = 0.35;

/// A round primitive with levels of detail. Unit meshes: radius 1 about
/// the Z axis (spheres about the origin).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Round {
    /// [`mesh::unit_sphere`], n/2 rings.
    Sphere,
    /// [`mesh::unit_hemisphere`] (z ≥ 0), n/4 rings.
    Hemisphere,
    /// [`mesh::unit_tube`], Z from −0.5 to 0.5.
    Tube,
    /// [`mesh::unit_cylinder`] with caps, Z from −0.5 to 0.5.
    Cylinder,
}

impl Round {
    /// Every round primitive.
    pub const ALL: [Round; 4] = [Round::Sphere, Round::Hemisphere, Round::Tube, Round::Cylinder];

    /// The unit mesh with `segments` around the axis (a multiple of 4);
    /// rings along the meridian are as far apart as segments around it.
    pub fn mesh(self, segments: u32) -> MeshData {
        match self {
            Round::Sphere => mesh::unit_sphere(segments, segments / 2),
            Round::Hemisphere => mesh::unit_hemisphere(segments, (segments / 4).max(1)),
            Round::Tube => mesh::unit_tube(segments),
            Round::Cylinder => mesh::unit_cylinder(segments),
        }
    }
}

/// One round primitive at every level: `meshes[i]` has [`SEGMENTS`]`[i]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Chain {
    /// Which primitive.
    pub round: Round,
    /// Its meshes, coarse to fine.
    pub meshes: [MeshId; LEVELS],
}

impl Chain {
    /// The finest level: what a draw list names, and whose bounds it uses.
    pub fn finest(&self) -> MeshId {
        self.meshes[LEVELS - 1]
    }

    /// The mesh to draw an instance of `radius_px` pixels (see [`level`]).
    pub fn mesh_for(&self, radius_px: f32) -> MeshId {
        self.meshes[level(radius_px)]
    }
}

/// The coarsest level whose silhouette error for a circle of `radius_px`
/// stays within [`MAX_ERROR_PX`]; the finest for anything larger (and for
/// NaN or infinity: an instance at or behind the eye).
pub fn level(radius_px: f32) -> usize {
    SEGMENTS
        .iter()
        .position(|&n| radius_px * (1.0 - (std::f32::consts::PI / n as f32).cos()) <= MAX_ERROR_PX)
        .unwrap_or(LEVELS - 1)
}

/// What a view needs to choose a round instance's level (world, m): the
/// radius of its cross-section and a sphere that holds it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extent {
    /// Centre of the bounding sphere.
    pub centre: Vec3,
    /// Radius of the bounding sphere.
    pub bound: f32,
    /// Radius of the circle the segments approximate.
    pub radius: f32,
}

impl Extent {
    /// The extent of the unit `round` mesh placed by `model` (scaled
    /// unevenly, the largest radius counts).
    pub fn of(round: Round, model: Mat4) -> Self {
        let (x, y, z) =
            (model.x_axis.truncate().length(), model.y_axis.truncate().length(), model.z_axis.truncate().length());
        let centre = model.transform_point3(Vec3::ZERO);
        match round {
            Round::Sphere | Round::Hemisphere => {
                let r = x.max(y).max(z);
                Extent { centre, bound: r, radius: r }
            }
            Round::Tube | Round::Cylinder => {
                let r = x.max(y);
                Extent { centre, bound: (r * r + 0.25 * z * z).sqrt(), radius: r }
            }
        }
    }

    /// The extent of the capsule of axis `a`–`b` and radius `r`, shared by
    /// its parts.
    pub fn capsule(a: Vec3, b: Vec3, r: f32) -> Self {
        Extent { centre: (a + b) * 0.5, bound: 0.5 * (b - a).length() + r, radius: r }
    }

    /// This extent moved by the rigid placement `pose`.
    pub fn placed(self, pose: Mat4) -> Self {
        Extent { centre: pose.transform_point3(self.centre), ..self }
    }
}

/// How large a world length looks in a view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scale {
    /// A pinhole camera: pixels per metre at unit depth, with the eye and
    /// the unit view direction.
    Perspective {
        /// Eye (world, m).
        eye: Vec3,
        /// Unit direction looked along.
        forward: Vec3,
        /// Focal length (pixels).
        focal_px: f32,
    },
    /// A parallel projection (the key light's shadow map): pixels per metre.
    Orthographic {
        /// Pixels (texels) per metre.
        px_per_m: f32,
    },
}

impl Scale {
    /// The scale of `camera` over an image `height` pixels high.
    pub fn of_camera(camera: &Camera, height: u32) -> Self {
        Scale::Perspective {
            eye: camera.eye,
            forward: (camera.target - camera.eye).normalize_or(Vec3::NEG_Z),
            focal_px: 0.5 * height as f32 / (0.5 * camera.fov_y).tan(),
        }
    }

    /// The largest radius in pixels `extent` can have in this view: at the
    /// nearest depth of its bounding sphere (infinite when that sphere
    /// reaches the eye's plane).
    pub fn radius_px(&self, extent: &Extent) -> f32 {
        match *self {
            Scale::Perspective { eye, forward, focal_px } => {
                let depth = (extent.centre - eye).dot(forward) - extent.bound;
                if depth > 1e-3 { extent.radius * focal_px / depth } else { f32::INFINITY }
            }
            Scale::Orthographic { px_per_m } => extent.radius * px_per_m,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::camera::Preset;

    #[test]
    fn the_chosen_level_keeps_the_silhouette_within_the_error_and_no_coarser_one_would() {
        for r in [0.1f32, 0.7, 1.7, 3.0, 8.0, 16.0, 25.0, 60.0, 200.0, 400.0] {
            let i = level(r);
            let error = |n: u32| r * (1.0 - (std::f32::consts::PI / n as f32).cos());
            assert!(error(SEGMENTS[i]) <= MAX_ERROR_PX || i == LEVELS - 1, "r = {r}: {} segments", SEGMENTS[i]);
            if i > 0 {
                assert!(error(SEGMENTS[i - 1]) > MAX_ERROR_PX, "r = {r}: {} would do", SEGMENTS[i - 1]);
            }
        }
        assert_eq!(level(1e6), LEVELS - 1);
        assert_eq!(level(f32::INFINITY), LEVELS - 1);
        assert_eq!(level(f32::NAN), LEVELS - 1);
    }

    #[test]
    fn an_instance_projects_larger_when_nearer_and_reaching_the_eye_gets_the_finest() {
        let camera = Camera::preset(Preset::Iso);
        let scale = Scale::of_camera(&camera, 720);
        let forward = (camera.target - camera.eye).normalize();
        let at = |d: f32| Extent { centre: camera.eye + forward * d, bound: 0.1, radius: 0.1 };
        let (far, near) = (scale.radius_px(&at(8.0)), scale.radius_px(&at(2.0)));
        assert!(near > 3.9 * far, "{near} vs {far}");
        // 720 px over 40° at 7.9 m: a 0.1 m radius is about 12.5 px.
        assert!((far - 0.1 * 360.0 / (20f32.to_radians().tan() * 7.9)).abs() < 1e-3, "{far}");
        assert_eq!(scale.radius_px(&at(0.05)), f32::INFINITY);
        assert_eq!(level(scale.radius_px(&at(-3.0))), LEVELS - 1);
    }

    #[test]
    fn every_level_has_the_bounds_of_the_finest() {
        let bounds = |m: &MeshData| {
            m.vertices.iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), v| {
                let p = Vec3::from(v.position);
                (lo.min(p), hi.max(p))
            })
        };
        for round in Round::ALL {
            let finest = bounds(&round.mesh(SEGMENTS[LEVELS - 1]));
            for n in SEGMENTS {
                let (lo, hi) = bounds(&round.mesh(n));
                assert!(lo.abs_diff_eq(finest.0, 1e-6) && hi.abs_diff_eq(finest.1, 1e-6), "{round:?} at {n}");
            }
        }
    }

    #[test]
    fn a_placed_extent_holds_its_mesh() {
        let model = Mat4::from_scale_rotation_translation(
            Vec3::new(0.05, 0.05, 0.8),
            glam::Quat::from_rotation_x(0.7),
            Vec3::new(1.0, 2.0, 0.5),
        );
        for round in Round::ALL {
            let e = Extent::of(round, model);
            let expected = if matches!(round, Round::Tube | Round::Cylinder) { 0.05 } else { 0.8 };
            assert!((e.radius - expected).abs() < 1e-6, "{round:?}: radius {}", e.radius);
            for v in round.mesh(16).vertices {
                let p = model.transform_point3(Vec3::from(v.position));
                assert!(p.distance(e.centre) <= e.bound + 1e-5, "{round:?}: {p} outside");
            }
        }
        let (a, b) = (Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.3, 0.4, 1.0));
        let c = Extent::capsule(a, b, 0.1);
        assert_eq!((c.centre, c.bound, c.radius), ((a + b) * 0.5, 0.35, 0.1));
    }
}
