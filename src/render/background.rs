//! The fixed part of a view, rendered once per camera and reused.
//!
//! A recorded run looks at the cell from fixed cameras, and most of each
//! frame does not move: the floor, the conveyor frames, the tables
//! ([`Pass::is_background`]). For such a camera the renderer draws that part
//! once into a colour and a depth texture of the target's size and sample
//! count, shaded against a shadow map of the fixed casters only, and starts
//! every later frame by copying them into the target instead of clearing it.
//! What moves is drawn over them as before.
//!
//! Moving casters (robot, co-worker, objects: [`Pass::moves`]) throw moving
//! shadows onto the fixed surfaces. After what moves is drawn, those
//! surfaces are drawn again, shaded against the full shadow map with depth
//! test `Equal` (so only where they are still the visible surface), inside
//! screen rectangles that bound every point a moving caster can darken:
//! each caster's world box, grown by a margin for the shadow filter, swept
//! away from the key light through the heights the fixed surfaces occupy
//! (from the bottom of the lowest fixed box to the top of the highest) and
//! projected ([`shadow_rects`]). A frame
//! made so equals the one drawn from scratch, sample for sample
//! (tests/snapshots.rs).
//!
//! Not on wgpu's GL backend, where copies into a multisampled target and
//! the `Equal` re-draw both fail (see `backgrounds_supported` in
//! render/mod.rs): there every frame is drawn from scratch.
//!
//! A background is built the second time a camera is seen with the same
//! fixed content (a hash of the fixed instances, so anything declared fixed
//! that moves after all only costs the cache, never a wrong pixel), so
//! single frames and a camera being dragged in the viewer never pay for one.

use glam::{Mat4, Vec3, Vec4Swizzles};

use super::Camera;
use super::mesh::MeshId;
use super::scene::{InstanceRaw, Pass};
use super::target::BackgroundTextures;

/// Cameras whose backgrounds are kept (a run with more cameras than this
/// draws the extra ones from scratch).
pub const CAPACITY: usize = 4;

/// World margin around each moving caster's box (m): covers the shadow
/// filter's footprint (±1.5 texels of 6.5 mm) and the normal offset (1 cm)
/// several times over.
const MARGIN: f32 = 0.05;

/// What a background depends on: the camera, and the fixed instances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Key {
    /// The camera.
    pub camera: Camera,
    /// [`content_hash`] of the frame's instances.
    pub content: u64,
}

/// A hash of the fixed instances ([`Pass::is_background`]) among `items`.
pub fn content_hash(items: &[(Pass, MeshId, InstanceRaw)]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for (pass, mesh, instance) in items.iter().filter(|(p, _, _)| p.is_background()) {
        (*pass, mesh.0).hash(&mut h);
        bytemuck::bytes_of(instance).hash(&mut h);
    }
    h.finish()
}

/// A hash of the placements of the casters that do not move ([`Pass::casts`]
/// and not [`Pass::moves`]: what a [`super::pipelines::FixedShadow`] holds).
pub fn caster_hash(items: &[(Pass, MeshId, InstanceRaw)]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for (pass, mesh, instance) in items.iter().filter(|(p, _, _)| p.casts() && !p.moves()) {
        (*pass, mesh.0).hash(&mut h);
        bytemuck::bytes_of(&instance.model().to_cols_array()).hash(&mut h);
    }
    h.finish()
}

/// A view's background: what it was drawn for, and its textures.
#[derive(Debug)]
pub struct Background {
    /// The camera and content it was drawn for.
    pub key: Key,
    /// Colour and depth (the target's format and sample count), and the
    /// colour resolved by [`super::resolve`] when the renderer resolves so.
    pub textures: BackgroundTextures,
}

/// What to do for a view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lookup {
    /// Draw from scratch.
    Draw,
    /// Build the background now, then draw over it.
    Build,
    /// Draw over background `i`.
    Use(usize),
}

/// Backgrounds by camera, and the cameras seen recently.
#[derive(Debug, Default)]
pub struct BackgroundCache {
    entries: Vec<Background>,
    seen: Vec<Key>,
    disabled: bool,
    reuses: u64,
}

impl BackgroundCache {
    /// Turn caching off (every frame drawn from scratch) or back on.
    pub fn set_enabled(&mut self, on: bool) {
        self.disabled = !on;
        if !on {
            self.clear();
        }
    }

    /// Forget every background (size or scene changed).
    pub fn clear(&mut self) {
        self.entries.clear();
        self.seen.clear();
    }

    /// Decide for a view, and remember having seen it.
    pub fn lookup(&mut self, key: &Key) -> Lookup {
        if self.disabled {
            return Lookup::Draw;
        }
        if let Some(i) = self.entries.iter().position(|b| b.key == *key) {
            self.reuses += 1;
            return Lookup::Use(i);
        }
        if self.seen.contains(key) {
            return Lookup::Build;
        }
        self.seen.push(*key);
        if self.seen.len() > CAPACITY {
            self.seen.remove(0);
        }
        Lookup::Draw
    }

    /// Lookups answered with a kept background so far.
    pub fn reuses(&self) -> u64 {
        self.reuses
    }

    /// Keep a freshly built background; returns its index.
    pub fn insert(&mut self, background: Background) -> usize {
        if self.entries.len() == CAPACITY {
            self.entries.remove(0);
        }
        self.entries.push(background);
        self.entries.len() - 1
    }

    /// Number of backgrounds kept.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// No background kept.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Background `i`.
    pub fn get(&self, i: usize) -> &Background {
        &self.entries[i]
    }
}

/// A scissor rectangle in pixels: x, y (from the top left), width, height.
pub type Rect = [u32; 4];

/// The screen rectangles, for an image of `size` pixels seen through
/// `view_proj` (world → clip), outside which no moving caster among `items`
/// can shade a fixed surface under a key light from direction `to_light`
/// (unit, towards the light). `bounds` are the meshes' own boxes by
/// [`MeshId`]. Each caster's box is swept away from the light only through
/// the heights where fixed surfaces are (from the bottom of the lowest
/// fixed box, the floor's z = 0 in the built-in cells, to the top of the
/// highest): what a tall caster has above them can shadow none of them. Rectangles are merged where that draws no more pixels; when
/// a swept box reaches behind the camera, or the light is too low to bound
/// the sweep, the whole image is one rectangle; with no fixed surface there
/// is none.
pub fn shadow_rects(
    items: &[(Pass, MeshId, InstanceRaw)],
    bounds: &[(Vec3, Vec3)],
    view_proj: Mat4,
    to_light: Vec3,
    size: [u32; 2],
) -> Vec<Rect> {
    let full = vec![[0, 0, size[0], size[1]]];
    let (mut bottom, mut top) = (f32::INFINITY, f32::NEG_INFINITY);
    for (_, mesh, instance) in items.iter().filter(|(p, _, _)| p.is_background()) {
        let Some((lo, hi)) = world_box(bounds, *mesh, instance) else { return full };
        bottom = bottom.min(lo.z);
        top = top.max(hi.z);
    }
    if top == f32::NEG_INFINITY {
        return Vec::new();
    }
    if !(bottom.is_finite() && top.is_finite()) || bottom > top {
        return full;
    }
    if to_light.z < 0.05 {
        return full;
    }
    let mut rects: Vec<[f32; 4]> = Vec::new();
    for (pass, mesh, instance) in items {
        if !pass.moves() {
            continue;
        }
        let Some((lo, hi)) = world_box(bounds, *mesh, instance) else { return full };
        // A transform gone NaN or infinite: no bound, all of it.
        if !(lo.cmple(hi).all() && lo.is_finite() && hi.is_finite()) {
            return full;
        }
        let margin = Vec3::splat(MARGIN);
        match project_points(shadow_points(lo - margin, hi + margin, to_light, [bottom, top]), view_proj, size) {
            Some(Some(r)) => rects.push(r),
            Some(None) => {}
            None => return full,
        }
    }
    merge(rects, size)
}

/// The screen rectangles, for an image of `size` pixels seen through
/// `view_proj`, outside which a frame drawn over its background leaves
/// every sample as the background had it: the boxes of every instance
/// drawn over the background (everything but [`Pass::is_background`]) and
/// the re-shaded `shadows` rectangles, each grown by `margin` px (the
/// reach of a resolve that reads around a pixel, [`super::resolve`]) and
/// merged like [`shadow_rects`]. This is where [`super::resolve`] resolves
/// (the envelope is drawn after the resolve, over the resolved image). The
/// whole image when a box reaches behind the camera.
pub fn drawn_rects(
    items: &[(Pass, MeshId, InstanceRaw)],
    bounds: &[(Vec3, Vec3)],
    shadows: &[Rect],
    margin: u32,
    view_proj: Mat4,
    size: [u32; 2],
) -> Vec<Rect> {
    let full = vec![[0, 0, size[0], size[1]]];
    let mut rects: Vec<[f32; 4]> =
        shadows.iter().map(|r| [r[0] as f32, r[1] as f32, (r[0] + r[2]) as f32, (r[1] + r[3]) as f32]).collect();
    for (pass, mesh, instance) in items {
        if pass.is_background() {
            continue;
        }
        let Some((lo, hi)) = world_box(bounds, *mesh, instance) else { return full };
        match project_box(lo, hi, view_proj, size) {
            Some(Some(r)) => rects.push(r),
            Some(None) => {}
            None => return full,
        }
    }
    let m = margin as f32;
    // Grown beyond the image, a rectangle is clamped to it by `merge`.
    merge(rects.into_iter().map(|r| [r[0] - m, r[1] - m, r[2] + m, r[3] + m]).collect(), size)
}

/// The world box of an instance of `mesh` (its own box transformed); `None`
/// for a mesh without bounds.
fn world_box(bounds: &[(Vec3, Vec3)], mesh: MeshId, instance: &InstanceRaw) -> Option<(Vec3, Vec3)> {
    let &(lo, hi) = bounds.get(mesh.0)?;
    let model = instance.model();
    let (mut wlo, mut whi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
    for k in 0..8 {
        let p = model.transform_point3(corner(lo, hi, k));
        wlo = wlo.min(p);
        whi = whi.max(p);
    }
    Some((wlo, whi))
}

fn corner(lo: Vec3, hi: Vec3, k: usize) -> Vec3 {
    Vec3::new(
        if k & 1 == 0 { lo.x } else { hi.x },
        if k & 2 == 0 { lo.y } else { hi.y },
        if k & 4 == 0 { lo.z } else { hi.z },
    )
}

/// The pixel bounds (x0, y0, x1, y1), a pixel of slack for the rasteriser's
/// rounding and clamped to the image, of the world box `lo`–`hi`.
/// `Some(None)`: wholly off the image; `None`: the box reaches behind the
/// camera.
fn project_box(lo: Vec3, hi: Vec3, view_proj: Mat4, size: [u32; 2]) -> Option<Option<[f32; 4]>> {
    project_points((0..8).map(|k| corner(lo, hi, k)), view_proj, size)
}

/// Points (world) whose convex hull holds every point at a height within
/// `slab` (bottom, top; m) that the box `lo`–`hi` shadows under a light
/// from `to_light` (unit, z > 0): the sweep of the box away from the light,
/// cut to that slab. They are the corners of the box's part below the top,
/// those of its part above carried down to the top along the light, and
/// where the light through each of them meets the bottom.
fn shadow_points(lo: Vec3, hi: Vec3, to_light: Vec3, slab: [f32; 2]) -> impl Iterator<Item = Vec3> {
    let [bottom, top] = slab;
    let down_to = move |p: Vec3, z: f32| if p.z > z { p - to_light * ((p.z - z) / to_light.z) } else { p };
    let heights = [lo.z, hi.z, top.max(lo.z).min(hi.z)];
    (0..4).flat_map(move |k| {
        let c = corner(lo, hi, k);
        heights.into_iter().flat_map(move |z| {
            let p = down_to(Vec3::new(c.x, c.y, z), top);
            [p, down_to(p, bottom)]
        })
    })
}

/// The pixel bounds of `points` (world), as [`project_box`] gives them.
fn project_points(points: impl Iterator<Item = Vec3>, view_proj: Mat4, size: [u32; 2]) -> Option<Option<[f32; 4]>> {
    let (w, h) = (size[0] as f32, size[1] as f32);
    let mut r = [f32::INFINITY, f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY];
    for p in points {
        let clip = view_proj * p.extend(1.0);
        if clip.w < 1e-3 {
            return None;
        }
        let ndc = clip.xy() / clip.w;
        let (x, y) = ((ndc.x + 1.0) * 0.5 * w, (1.0 - ndc.y) * 0.5 * h);
        r = [r[0].min(x), r[1].min(y), r[2].max(x), r[3].max(y)];
    }
    let r = [(r[0] - 1.0).max(0.0), (r[1] - 1.0).max(0.0), (r[2] + 1.0).min(w), (r[3] + 1.0).min(h)];
    Some((r[0] < r[2] && r[1] < r[3]).then_some(r))
}

/// Merge two rectangles wherever their bounding rectangle is no larger than
/// the two drawn apart (overlaps would be drawn twice), until no such pair
/// is left; then round outwards to whole pixels.
fn merge(mut rects: Vec<[f32; 4]>, size: [u32; 2]) -> Vec<Rect> {
    let area = |r: [f32; 4]| (r[2] - r[0]) * (r[3] - r[1]);
    let mut merged = true;
    while merged {
        merged = false;
        'outer: for i in 0..rects.len() {
            for j in i + 1..rects.len() {
                let (a, b) = (rects[i], rects[j]);
                let union = [a[0].min(b[0]), a[1].min(b[1]), a[2].max(b[2]), a[3].max(b[3])];
                if area(union) <= area(a) + area(b) {
                    rects[i] = union;
                    rects.swap_remove(j);
                    merged = true;
                    break 'outer;
                }
            }
        }
    }
    rects
        .into_iter()
        .map(|r| {
            let (x0, y0) = (r[0].floor() as u32, r[1].floor() as u32);
            let (x1, y1) = ((r[2].ceil() as u32).min(size[0]), (r[3].ceil() as u32).min(size[1]));
            [x0, y0, x1.saturating_sub(x0), y1.saturating_sub(y0)]
        })
        .filter(|r| r[2] > 0 && r[3] > 0)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::camera::Preset;
    use crate::render::scene::Material;

    fn camera() -> Camera {
        Camera::preset(Preset::Iso)
    }

    fn cube_at(pass: Pass, centre: Vec3, size: f32) -> (Pass, MeshId, InstanceRaw) {
        let model = Mat4::from_scale_rotation_translation(Vec3::splat(size), glam::Quat::IDENTITY, centre);
        (pass, MeshId(0), InstanceRaw::new(model, [1.0; 4], Material::Lit))
    }

    const UNIT: [(Vec3, Vec3); 1] = [(Vec3::splat(-0.5), Vec3::splat(0.5))];

    /// The floor: a flat fixed receiver at z = 0 (1 mm thick, below).
    fn floor() -> (Pass, MeshId, InstanceRaw) {
        let model = Mat4::from_scale_rotation_translation(
            Vec3::new(10.0, 10.0, 1e-3),
            glam::Quat::IDENTITY,
            Vec3::new(0.0, 0.0, -5e-4),
        );
        (Pass::Receiver, MeshId(0), InstanceRaw::new(model, [1.0; 4], Material::Lit))
    }

    fn inside(r: &Rect, x: f32, y: f32) -> bool {
        x >= r[0] as f32 && y >= r[1] as f32 && x <= (r[0] + r[2]) as f32 && y <= (r[1] + r[3]) as f32
    }

    #[test]
    fn the_rectangle_holds_the_caster_and_its_shadow_on_the_floor() {
        let size = [640, 360];
        let vp = camera().view_projection(640.0 / 360.0);
        let light = Vec3::new(0.38, -0.42, 0.82).normalize();
        let centre = Vec3::new(1.5, 0.5, 1.2);
        // A fixed pillar taller than the caster: any point of the sweep can
        // be on a fixed surface.
        let pillar = cube_at(Pass::Fixed, Vec3::new(-2.0, -2.0, 1.0), 2.0);
        let rects = shadow_rects(&[cube_at(Pass::Caster, centre, 0.3), floor(), pillar], &UNIT, vp, light, size);
        assert_eq!(rects.len(), 1);
        let project = |p: Vec3| {
            let c = vp * p.extend(1.0);
            ((c.x / c.w + 1.0) * 0.5 * 640.0, (1.0 - c.y / c.w) * 0.5 * 360.0)
        };
        // Every corner of the cube, and where the light through each meets
        // the floor, is inside.
        for k in 0..8 {
            let p = centre
                + Vec3::new(
                    if k & 1 == 0 { -0.15 } else { 0.15 },
                    if k & 2 == 0 { -0.15 } else { 0.15 },
                    if k & 4 == 0 { -0.15 } else { 0.15 },
                );
            let floor = p - light * (p.z / light.z);
            for q in [p, floor] {
                let (x, y) = project(q);
                assert!(inside(&rects[0], x, y), "{q} at ({x}, {y}) outside {:?}", rects[0]);
            }
        }
        // And it is far from the whole image.
        assert!(rects[0][2] * rects[0][3] < 640 * 360 / 4, "{:?}", rects[0]);
    }

    #[test]
    fn above_every_fixed_surface_only_the_shadow_counts() {
        let size = [640, 360];
        let vp = camera().view_projection(640.0 / 360.0);
        let light = Vec3::new(0.38, -0.42, 0.82).normalize();
        let caster = cube_at(Pass::Caster, Vec3::new(1.5, 0.5, 1.2), 0.3);
        let project = |p: Vec3| {
            let c = vp * p.extend(1.0);
            ((c.x / c.w + 1.0) * 0.5 * 640.0, (1.0 - c.y / c.w) * 0.5 * 360.0)
        };
        // A table whose top (z = 0.8) is below the caster: the rectangle
        // holds where the light through each corner meets the table top's
        // height and the floor, and is smaller than the whole sweep's.
        let table = cube_at(Pass::Fixed, Vec3::new(-2.0, -2.0, 0.4), 0.8);
        let cut = shadow_rects(&[caster, floor(), table], &UNIT, vp, light, size);
        let pillar = cube_at(Pass::Fixed, Vec3::new(-2.0, -2.0, 1.0), 2.0);
        let whole = shadow_rects(&[caster, floor(), pillar], &UNIT, vp, light, size);
        assert_eq!((cut.len(), whole.len()), (1, 1));
        for k in 0..8 {
            let p = Vec3::new(1.5, 0.5, 1.2)
                + Vec3::new(
                    if k & 1 == 0 { -0.15 } else { 0.15 },
                    if k & 2 == 0 { -0.15 } else { 0.15 },
                    if k & 4 == 0 { -0.15 } else { 0.15 },
                );
            for z in [0.8, 0.4, 0.0] {
                let (x, y) = project(p - light * ((p.z - z) / light.z));
                assert!(inside(&cut[0], x, y), "{p} down to z = {z} at ({x}, {y}) outside {:?}", cut[0]);
            }
        }
        assert!(cut[0][2] * cut[0][3] < whole[0][2] * whole[0][3] * 3 / 4, "{cut:?} against {whole:?}");
        // Without a fixed surface nothing is shaded again.
        assert!(shadow_rects(&[caster], &UNIT, vp, light, size).is_empty());
        // A fixed surface below the floor (a pit to z = -0.5) is reached too.
        let pit = cube_at(Pass::Fixed, Vec3::new(-2.0, -2.0, -0.25), 0.5);
        let deep = shadow_rects(&[caster, floor(), table, pit], &UNIT, vp, light, size);
        let p = Vec3::new(1.35, 0.35, 1.05);
        let (x, y) = project(p - light * ((p.z + 0.5) / light.z));
        assert!(deep.iter().any(|r| inside(r, x, y)), "({x}, {y}) outside {deep:?}");
    }

    #[test]
    fn a_caster_whose_transform_broke_redraws_everything() {
        let size = [640, 360];
        let vp = camera().view_projection(640.0 / 360.0);
        let light = Vec3::new(0.38, -0.42, 0.82).normalize();
        let mut broken = cube_at(Pass::Caster, Vec3::new(1.0, 0.0, 1.0), 0.2);
        broken.2 = InstanceRaw::new(Mat4::from_translation(Vec3::splat(f32::NAN)), [1.0; 4], Material::Lit);
        assert_eq!(shadow_rects(&[broken, floor()], &UNIT, vp, light, size), vec![[0, 0, 640, 360]]);
    }

    #[test]
    fn fixed_geometry_needs_no_rectangle_and_overlaps_merge() {
        let size = [640, 360];
        let vp = camera().view_projection(640.0 / 360.0);
        let light = Vec3::new(0.38, -0.42, 0.82).normalize();
        let fixed = [cube_at(Pass::Fixed, Vec3::new(1.0, 0.0, 0.5), 0.5), cube_at(Pass::Belt, Vec3::ZERO, 0.5)];
        assert!(shadow_rects(&fixed, &UNIT, vp, light, size).is_empty());
        let two = [
            cube_at(Pass::Caster, Vec3::new(1.0, 0.0, 1.0), 0.2),
            cube_at(Pass::MeshCaster, Vec3::new(1.1, 0.05, 1.05), 0.2),
            floor(),
        ];
        assert_eq!(shadow_rects(&two, &UNIT, vp, light, size).len(), 1);
        let apart = [
            cube_at(Pass::Caster, Vec3::new(0.0, 2.0, 0.2), 0.1),
            cube_at(Pass::Caster, Vec3::new(2.5, -2.0, 0.2), 0.1),
            floor(),
        ];
        assert_eq!(shadow_rects(&apart, &UNIT, vp, light, size).len(), 2);
    }

    #[test]
    fn a_caster_behind_the_camera_or_a_grazing_light_redraws_everything() {
        let size = [640, 360];
        let cam = camera();
        let vp = cam.view_projection(640.0 / 360.0);
        let behind = cam.eye + (cam.eye - cam.target).normalize() * 0.5;
        let light = Vec3::new(0.38, -0.42, 0.82).normalize();
        let full = vec![[0, 0, 640, 360]];
        // (Behind the camera and below the top of a fixed surface: a tower.)
        let tower = cube_at(Pass::Fixed, Vec3::new(-3.0, -3.0, 20.0), 40.0);
        assert_eq!(shadow_rects(&[cube_at(Pass::Caster, behind, 0.2), tower], &UNIT, vp, light, size), full);
        let low = Vec3::new(1.0, 0.0, 0.01).normalize();
        let caster = cube_at(Pass::Caster, Vec3::new(1.0, 0.0, 1.0), 0.2);
        assert_eq!(shadow_rects(&[caster, floor()], &UNIT, vp, low, size), full);
    }

    #[test]
    fn the_resolved_rectangles_hold_what_is_drawn_and_the_shadows_only() {
        let size = [640, 360];
        let cam = camera();
        let vp = cam.view_projection(640.0 / 360.0);
        let project = |p: Vec3| {
            let c = vp * p.extend(1.0);
            ((c.x / c.w + 1.0) * 0.5 * 640.0, (1.0 - c.y / c.w) * 0.5 * 360.0)
        };
        let robot = cube_at(Pass::MeshCaster, Vec3::new(0.0, 0.0, 1.0), 0.4);
        let line = cube_at(Pass::Overlay, Vec3::new(1.5, 1.0, 0.5), 0.1);
        let floor = cube_at(Pass::Receiver, Vec3::ZERO, 8.0);
        let shadows = [[10, 300, 20, 20]];
        let rects = drawn_rects(&[robot, line, floor], &UNIT, &shadows, 0, vp, size);
        let covered = |x: f32, y: f32| rects.iter().any(|r| inside(r, x, y));
        for (centre, half) in [(Vec3::new(0.0, 0.0, 1.0), 0.2), (Vec3::new(1.5, 1.0, 0.5), 0.05)] {
            for k in 0..8 {
                let (x, y) = project(centre + (corner(Vec3::splat(-half), Vec3::splat(half), k)));
                assert!(covered(x, y), "corner {k} of the box at {centre} at ({x}, {y}) outside {rects:?}");
            }
        }
        assert!(covered(15.0, 305.0), "{rects:?}");
        // The floor, wider than the image, adds nothing.
        let area: u32 = rects.iter().map(|r| r[2] * r[3]).sum();
        assert!(area < 640 * 360 / 2, "{rects:?}");
        // Something drawn behind the camera: all of it.
        let behind = cube_at(Pass::Caster, cam.eye + (cam.eye - cam.target).normalize() * 0.5, 0.2);
        assert_eq!(drawn_rects(&[behind], &UNIT, &[], 0, vp, size), vec![[0, 0, 640, 360]]);
        // Nothing drawn over the background: nothing to resolve.
        assert!(drawn_rects(&[floor], &UNIT, &[], 5, vp, size).is_empty());
        // A margin grows each rectangle by as much on every side, within
        // the image.
        let one = drawn_rects(&[line], &UNIT, &[], 0, vp, size);
        let grown = drawn_rects(&[line], &UNIT, &[], 5, vp, size);
        assert_eq!(one.len(), 1);
        let [x, y, w, h] = one[0];
        assert_eq!(grown, vec![[x - 5, y - 5, w + 10, h + 10]]);
        assert_eq!(drawn_rects(&[], &UNIT, &[[0, 0, 20, 20]], 5, vp, size), vec![[0, 0, 25, 25]]);
    }

    #[test]
    fn a_view_gets_a_background_the_second_time_it_is_seen() {
        let mut cache = BackgroundCache::default();
        let a = Key { camera: camera(), content: 1 };
        let mut b = a;
        b.camera.eye.x += 0.1;
        let moved = Key { content: 2, ..a };
        assert_eq!(cache.lookup(&a), Lookup::Draw);
        assert_eq!(cache.lookup(&b), Lookup::Draw);
        assert_eq!(cache.lookup(&moved), Lookup::Draw);
        assert_eq!(cache.lookup(&a), Lookup::Build);
        cache.set_enabled(false);
        assert_eq!(cache.lookup(&a), Lookup::Draw);
        assert_eq!(cache.lookup(&a), Lookup::Draw);
    }

    #[test]
    fn the_content_hash_sees_fixed_instances_only() {
        let base = [cube_at(Pass::Fixed, Vec3::ZERO, 1.0), cube_at(Pass::Caster, Vec3::ZERO, 1.0)];
        let robot_moved = [base[0], cube_at(Pass::Caster, Vec3::X, 1.0)];
        let table_moved = [cube_at(Pass::Fixed, Vec3::X, 1.0), base[1]];
        assert_eq!(content_hash(&base), content_hash(&robot_moved));
        assert_ne!(content_hash(&base), content_hash(&table_moved));
    }

    #[test]
    fn the_caster_hash_sees_where_fixed_casters_are_and_nothing_else() {
        let belt = |offset: f32, at: Vec3| {
            let model = Mat4::from_scale_rotation_translation(Vec3::new(2.0, 0.5, 0.04), glam::Quat::IDENTITY, at);
            (Pass::Belt, MeshId(0), InstanceRaw::new(model, [0.2; 4], Material::Belt { ribs: 16.0, offset }))
        };
        let base =
            [cube_at(Pass::Fixed, Vec3::ZERO, 1.0), belt(0.1, Vec3::X), cube_at(Pass::Caster, Vec3::Y, 1.0), floor()];
        let h = caster_hash(&base);
        // The belt's ribs move, the robot moves, the floor (a receiver) is
        // elsewhere: the fixed casters' shadow is the same.
        assert_eq!(h, caster_hash(&[base[0], belt(0.7, Vec3::X), cube_at(Pass::Caster, Vec3::Z, 1.0), base[3]]));
        assert_eq!(h, caster_hash(&[base[0], base[1], base[2], cube_at(Pass::Receiver, Vec3::X, 8.0)]));
        // A table or a belt moved is another shadow.
        assert_ne!(h, caster_hash(&[cube_at(Pass::Fixed, Vec3::X, 1.0), base[1], base[2], base[3]]));
        assert_ne!(h, caster_hash(&[base[0], belt(0.1, Vec3::Y), base[2], base[3]]));
    }
}
