//! Pinhole cameras and depth images cast on the CPU.
//!
//! Frames: a camera's pose maps its **optical frame** (x right, y down, z
//! forward, as ROS's `*_optical_frame`) into the world. A depth image holds
//! for each pixel the z coordinate (m, along the optical axis, as RealSense
//! and Kinect report depth) of the first surface its centre ray meets, or 0
//! for no return.
//!
//! The cast is a pure function of the poses: rows are cast in parallel,
//! each pixel on its own, so the image is the same bit for bit with any
//! number of threads.

use rayon::prelude::*;

use super::ray;
use crate::geometry::{Capsule, Obb};
use crate::math::{DAffine3, DMat3, DVec3};

/// Pinhole intrinsics: focal lengths and principal point in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Image width (pixels).
    pub width: u32,
    /// Image height (pixels).
    pub height: u32,
    /// Focal length along x (pixels).
    pub fx: f64,
    /// Focal length along y (pixels).
    pub fy: f64,
    /// Principal point x (pixels, from the left edge).
    pub cx: f64,
    /// Principal point y (pixels, from the top edge).
    pub cy: f64,
}

impl Intrinsics {
    /// Square pixels, the principal point at the centre, `hfov_deg` the
    /// horizontal field of view.
    pub fn from_fov(width: u32, height: u32, hfov_deg: f64) -> Self {
        let fx = width as f64 * 0.5 / (hfov_deg.to_radians() * 0.5).tan();
        Self { width, height, fx, fy: fx, cx: width as f64 * 0.5, cy: height as f64 * 0.5 }
    }

    /// The direction through the centre of pixel (u, v) in the optical
    /// frame, scaled to z = 1.
    #[inline]
    pub fn ray(&self, u: u32, v: u32) -> DVec3 {
        DVec3::new((u as f64 + 0.5 - self.cx) / self.fx, (v as f64 + 0.5 - self.cy) / self.fy, 1.0)
    }

    /// The angle one pixel spans at the image centre (rad), the larger of
    /// the two axes'.
    pub fn pixel_angle(&self) -> f64 {
        (1.0 / self.fx.min(self.fy)).atan()
    }

    /// Horizontal and vertical fields of view (rad) of a centred camera.
    pub fn fov(&self) -> (f64, f64) {
        (2.0 * (self.width as f64 * 0.5 / self.fx).atan(), 2.0 * (self.height as f64 * 0.5 / self.fy).atan())
    }
}

/// The optical frame of a camera at `position` looking at `target` (both
/// in the same frame), with image up towards +Z of that frame (+X when
/// looking straight up or down). `None` when the two points coincide.
pub fn look_at(position: DVec3, target: DVec3) -> Option<DAffine3> {
    let z = (target - position).try_normalize()?;
    let up = if z.z.abs() > 0.999 { DVec3::X } else { DVec3::Z };
    let x = z.cross(up).normalize();
    let y = z.cross(x);
    Some(DAffine3::from_mat3_translation(DMat3::from_cols(x, y, z), position))
}

/// A depth image: z (m) per pixel, row-major from the top-left, 0 where
/// nothing was returned.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthImage {
    /// Width (pixels).
    pub width: u32,
    /// Height (pixels).
    pub height: u32,
    /// z per pixel (m).
    pub depth: Vec<f32>,
}

impl DepthImage {
    /// An image with no returns.
    pub fn new(width: u32, height: u32) -> Self {
        Self { width, height, depth: vec![0.0; width as usize * height as usize] }
    }

    /// Depth in millimetres as 16-bit values (0: no return; 65535 at and
    /// beyond 65.535 m), as RealSense tools write depth PNGs.
    pub fn millimetres(&self) -> Vec<u16> {
        self.depth.iter().map(|z| (f64::from(*z) * 1000.0).round().clamp(0.0, 65535.0) as u16).collect()
    }
}

/// What a fixed camera sees of the static scene, per pixel (row-major,
/// both the camera's width × height long): made once by
/// [`Caster::background`].
#[derive(Debug, Clone, PartialEq)]
pub struct Background {
    /// The distance (m, along the unit ray) from the camera to the static
    /// scene, `f32::INFINITY` where it sees nothing.
    pub ray: Vec<f32>,
    /// The depth image of the static scene alone: z (m) per pixel, 0
    /// where it sees nothing (what a cast gives where nothing that moves
    /// covers the pixel).
    pub depth: Vec<f32>,
}

/// One primitive the camera may see.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Primitive {
    /// A capsule (robot element, co-worker part).
    Capsule(Capsule),
    /// An upright box (the fixed cell).
    Box(Obb),
}

impl Primitive {
    /// Spheres whose union holds the primitive: a capsule's two end
    /// spheres (it is their convex hull, and so is its image the hull of
    /// theirs), a box's bounding sphere.
    fn spheres(&self) -> [(DVec3, f64); 2] {
        match self {
            Primitive::Capsule(c) => [(c.a, c.radius), (c.b, c.radius)],
            Primitive::Box(b) => [(b.center, b.bounding_radius()); 2],
        }
    }

    /// A lower bound on the entry of any ray from `origin` into the
    /// primitive (m): its distance from `origin` (0 inside), less 1 nm so
    /// that it stays below the entry a ray computes in floating point.
    fn nearest_entry(&self, origin: DVec3) -> f64 {
        let distance = match self {
            Primitive::Capsule(c) => {
                let ab = c.b - c.a;
                let l2 = ab.length_squared();
                let s = if l2 > 0.0 { ((origin - c.a).dot(ab) / l2).clamp(0.0, 1.0) } else { 0.0 };
                ((origin - (c.a + ab * s)).length() - c.radius).max(0.0)
            }
            Primitive::Box(b) => b.distance_to(origin),
        };
        distance - 1e-9
    }

    #[cfg(test)]
    fn hit(&self, origin: DVec3, dir: DVec3) -> Option<f64> {
        self.seen_from(origin).hit(dir)
    }

    /// The primitive seen from a camera at `origin`.
    fn seen_from(&self, origin: DVec3) -> Seen {
        match self {
            Primitive::Capsule(c) => Seen::Capsule(ray::CapsuleFrom::new(origin, c)),
            Primitive::Box(b) => Seen::Box(b.to_local(origin), *b),
        }
    }
}

/// A primitive seen from one ray origin: the terms of its entry test that
/// do not depend on the ray's direction, computed once per capture.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Seen {
    Capsule(ray::CapsuleFrom),
    /// The origin in the box's frame, and the box.
    Box(DVec3, Obb),
}

impl Seen {
    #[inline]
    fn hit(&self, dir: DVec3) -> Option<f64> {
        match self {
            Seen::Capsule(c) => c.hit(dir),
            Seen::Box(o, b) => ray::obb_from(*o, dir, b),
        }
    }
}

/// Side of the square tiles primitives are binned into (pixels).
const TILE: u32 = 8;

/// In [`Caster::hits`]: no primitive was entered (the floor, the
/// background or nothing).
pub const NO_HIT: u16 = u16::MAX;

/// A ray caster's reusable buffers: the primitives of one capture binned
/// into image tiles by their projected bounding spheres, so that a pixel
/// tests only the primitives that can cover it.
#[derive(Debug, Clone, Default)]
pub struct Caster {
    /// Per tile, its range in `items`.
    starts: Vec<u32>,
    items: Vec<u32>,
    rects: Vec<[u32; 4]>,
    fill: Vec<u32>,
    /// Per pixel, the unit direction of its centre ray in the optical
    /// frame, and the length of [`Intrinsics::ray`], for `rays_for`.
    units: Vec<DVec3>,
    norms: Vec<f64>,
    /// Per pixel, the primitive its ray entered first ([`Caster::hits`]).
    hits: Vec<u16>,
    rays_for: Option<Intrinsics>,
    /// The primitives of the capture seen from the camera, and a lower
    /// bound on each one's entry ([`Primitive::nearest_entry`]).
    seen: Vec<Seen>,
    near: Vec<f64>,
}

impl Caster {
    /// Cast `primitives` (world frame) and, unless `background` holds the
    /// fixed scene already ([`Caster::background`], for a fixed camera),
    /// the floor; into `out` (resized to the camera's image).
    pub fn cast(
        &mut self,
        intrinsics: &Intrinsics,
        pose: &DAffine3,
        primitives: &[Primitive],
        background: Option<&Background>,
        out: &mut DepthImage,
    ) {
        let (w, h) = (intrinsics.width, intrinsics.height);
        if self.rays_for != Some(*intrinsics) {
            (self.units, self.norms) = (0..h)
                .flat_map(|v| (0..w).map(move |u| (u, v)))
                .map(|(u, v)| {
                    let d = intrinsics.ray(u, v);
                    let n = d.length();
                    (d / n, n)
                })
                .unzip();
            self.rays_for = Some(*intrinsics);
        }
        self.seen.clear();
        self.seen.extend(primitives.iter().map(|p| p.seen_from(pose.translation)));
        self.near.clear();
        self.near.extend(primitives.iter().map(|p| p.nearest_entry(pose.translation)));
        self.bin(intrinsics, pose, primitives);
        out.width = w;
        out.height = h;
        out.depth.resize(w as usize * h as usize, 0.0);
        self.hits.resize(w as usize * h as usize, NO_HIT);
        // Indices past NO_HIT are not recorded.
        let label = |k: u32| u16::try_from(k).unwrap_or(NO_HIT);
        let tiles_x = w.div_ceil(TILE);
        let (starts, items, units, norms, seen, near) =
            (&self.starts, &self.items, &self.units, &self.norms, &self.seen, &self.near);
        let rows = out.depth.par_chunks_mut(w as usize).zip(self.hits.par_chunks_mut(w as usize));
        rows.enumerate().for_each(|(v, (row, hit_row))| {
            let v = v as u32;
            // Tile by tile along the row.
            let tiles = row.chunks_mut(TILE as usize).zip(hit_row.chunks_mut(TILE as usize));
            for (tx, (span, hits)) in tiles.enumerate() {
                let tile = ((v / TILE) * tiles_x) as usize + tx;
                let candidates = &items[starts[tile] as usize..starts[tile + 1] as usize];
                let first = (v * w) as usize + tx * TILE as usize;
                let pixels = first..first + span.len();
                if let (Some(bg), true) = (background, candidates.is_empty()) {
                    // Nothing that moves can cover this span.
                    span.copy_from_slice(&bg.depth[pixels]);
                    hits.fill(NO_HIT);
                    continue;
                }
                let rays = units[pixels.clone()].iter().zip(&norms[pixels]);
                for (j, ((z, hit), (unit, norm))) in span.iter_mut().zip(hits.iter_mut()).zip(rays).enumerate() {
                    let dir = pose.matrix3 * *unit;
                    let mut best = match background {
                        Some(bg) => f64::from(bg.ray[first + j]),
                        None => ray::floor(pose.translation, dir).unwrap_or(f64::INFINITY),
                    };
                    *hit = NO_HIT;
                    // Nearest first: a primitive that cannot be entered
                    // before the best entry so far ends the search, and so
                    // do all after it.
                    for &k in candidates {
                        if near[k as usize] >= best {
                            break;
                        }
                        if let Some(t) = seen[k as usize].hit(dir)
                            && t < best
                        {
                            best = t;
                            *hit = label(k);
                        }
                    }
                    *z = if best.is_finite() { (best / norm) as f32 } else { 0.0 };
                }
            }
        });
    }

    /// Per pixel (row-major), the index in the last [`Caster::cast`]'s
    /// primitives of the one its centre ray entered first, or [`NO_HIT`]
    /// (the floor, the background, nothing, or an index from `NO_HIT` on).
    pub fn hits(&self) -> &[u16] {
        &self.hits
    }

    /// Per pixel (row-major), the length of [`Intrinsics::ray`] (m of ray
    /// per m of depth), for the intrinsics of the last [`Caster::cast`].
    pub fn norms(&self) -> &[f64] {
        &self.norms
    }

    /// Per pixel (row-major), the unit direction of its centre ray in the
    /// optical frame, for the intrinsics of the last [`Caster::cast`].
    pub fn units(&self) -> &[DVec3] {
        &self.units
    }

    /// What a camera that never moves sees of the static scene (`statics`
    /// and the floor).
    pub fn background(&mut self, intrinsics: &Intrinsics, pose: &DAffine3, statics: &[Primitive]) -> Background {
        let mut image = DepthImage::new(intrinsics.width, intrinsics.height);
        self.cast(intrinsics, pose, statics, None, &mut image);
        // The cast's norms: what `Intrinsics::ray(u, v).length()` gives.
        let ray: Vec<f32> = image
            .depth
            .iter()
            .zip(&self.norms)
            .map(|(z, norm)| if *z > 0.0 { (f64::from(*z) * norm) as f32 } else { f32::INFINITY })
            .collect();
        // A cast's depth where nothing moves: the ray's length over the
        // pixel's norm, as the cast computes it.
        let depth = ray
            .iter()
            .zip(&self.norms)
            .map(|(bg, norm)| if bg.is_finite() { (f64::from(*bg) / norm) as f32 } else { 0.0 })
            .collect();
        Background { ray, depth }
    }

    /// Bin the primitives into tiles by the image rectangle that holds the
    /// projection of each one's bounding sphere (the whole image when the
    /// sphere reaches behind the camera's plane).
    fn bin(&mut self, k: &Intrinsics, pose: &DAffine3, primitives: &[Primitive]) {
        let (tiles_x, tiles_y) = (k.width.div_ceil(TILE), k.height.div_ceil(TILE));
        let inverse = pose.inverse();
        self.rects.clear();
        for p in primitives {
            let [first, second] = p.spheres().map(|(c, r)| sphere_bounds(k, &inverse, c, r));
            let bounds = match (first, second) {
                (Some(a), Some(b)) => Some([a[0].min(b[0]), a[1].min(b[1]), a[2].max(b[2]), a[3].max(b[3])]),
                _ => None,
            };
            self.rects.push(tiles_of(k, bounds, tiles_x, tiles_y).unwrap_or([1, 1, 0, 0]));
        }
        let tiles = (tiles_x * tiles_y) as usize;
        self.starts.clear();
        self.starts.resize(tiles + 1, 0);
        for [x0, y0, x1, y1] in &self.rects {
            for ty in *y0..=*y1 {
                for tx in *x0..=*x1 {
                    self.starts[(ty * tiles_x + tx) as usize + 1] += 1;
                }
            }
        }
        for t in 0..tiles {
            self.starts[t + 1] += self.starts[t];
        }
        self.items.clear();
        self.items.resize(self.starts[tiles] as usize, 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.starts);
        let fill = &mut self.fill;
        for (k, [x0, y0, x1, y1]) in self.rects.iter().enumerate() {
            for ty in *y0..=*y1 {
                for tx in *x0..=*x1 {
                    let slot = &mut fill[(ty * tiles_x + tx) as usize];
                    self.items[*slot as usize] = k as u32;
                    *slot += 1;
                }
            }
        }
        // Each tile's primitives nearest first (by index among equals).
        let near = &self.near;
        for t in 0..tiles {
            let list = &mut self.items[self.starts[t] as usize..self.starts[t + 1] as usize];
            list.sort_unstable_by(|a, b| near[*a as usize].total_cmp(&near[*b as usize]).then(a.cmp(b)));
        }
    }
}

/// The pixel rectangle (x0, y0, x1, y1, unclipped) that holds the image of
/// the sphere of `center` (world) and `r`; `None` when the sphere reaches
/// behind the camera's plane (its image is unbounded).
fn sphere_bounds(k: &Intrinsics, inverse: &DAffine3, center: DVec3, r: f64) -> Option<[f64; 4]> {
    let c = inverse.transform_point3(center);
    if c.z - r <= 1e-3 {
        return None;
    }
    // x/z over the sphere's bounding box (z > 0 throughout) is extreme at
    // the box's corners.
    let span = |lo: f64, hi: f64, f: f64, c0: f64| {
        let q = [lo / (c.z - r), lo / (c.z + r), hi / (c.z - r), hi / (c.z + r)];
        let (a, b) = q.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
        (f * a + c0, f * b + c0)
    };
    let (x0, x1) = span(c.x - r, c.x + r, k.fx, k.cx);
    let (y0, y1) = span(c.y - r, c.y + r, k.fy, k.cy);
    Some([x0, y0, x1, y1])
}

/// The tiles (first x, first y, last x, last y) that hold the pixel
/// rectangle `b` (the whole image for `None`), or `None` when it is off
/// the image.
fn tiles_of(k: &Intrinsics, b: Option<[f64; 4]>, tiles_x: u32, tiles_y: u32) -> Option<[u32; 4]> {
    let Some([x0, y0, x1, y1]) = b else { return Some([0, 0, tiles_x - 1, tiles_y - 1]) };
    let (w, h) = (k.width as f64, k.height as f64);
    if x1 < 0.0 || y1 < 0.0 || x0 >= w || y0 >= h {
        return None;
    }
    let tile = |v: f64, size: f64, tiles: u32| ((v.clamp(0.0, size - 1.0) as u32) / TILE).min(tiles - 1);
    Some([tile(x0, w, tiles_x), tile(y0, h, tiles_y), tile(x1, w, tiles_x), tile(y1, h, tiles_y)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_optical_frame_looks_at_its_target_with_the_image_upright() {
        let pose = look_at(DVec3::new(0.0, 0.0, 1.0), DVec3::new(2.0, 0.0, 1.0)).unwrap();
        assert!((pose.matrix3.z_axis - DVec3::X).length() < 1e-12, "z forward");
        assert!((pose.matrix3.y_axis + DVec3::Z).length() < 1e-12, "y down");
        assert!((pose.matrix3.x_axis + DVec3::Y).length() < 1e-12, "x right (−Y when looking along +X)");
        assert!(look_at(DVec3::ONE, DVec3::ONE).is_none());
        let down = look_at(DVec3::new(0.0, 0.0, 3.0), DVec3::ZERO).unwrap();
        assert!((down.matrix3.z_axis + DVec3::Z).length() < 1e-12);
    }

    /// Every pixel against every primitive, no tiles.
    fn brute(k: &Intrinsics, pose: &DAffine3, prims: &[Primitive]) -> Vec<f32> {
        let mut out = Vec::new();
        for v in 0..k.height {
            for u in 0..k.width {
                let d = k.ray(u, v);
                let dir = pose.matrix3 * (d / d.length());
                let mut best = ray::floor(pose.translation, dir).unwrap_or(f64::INFINITY);
                for p in prims {
                    if let Some(t) = p.hit(pose.translation, dir) {
                        best = best.min(t);
                    }
                }
                out.push(if best.is_finite() { (best / d.length()) as f32 } else { 0.0 });
            }
        }
        out
    }

    fn cell() -> (Intrinsics, DAffine3, Vec<Primitive>) {
        let k = Intrinsics::from_fov(96, 64, 87.0);
        let pose = look_at(DVec3::new(3.0, 2.0, 2.2), DVec3::new(0.5, 0.0, 0.8)).unwrap();
        let prims = vec![
            Primitive::Capsule(Capsule::new(DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.0, 0.0, 1.2), 0.25)),
            Primitive::Capsule(Capsule::new(DVec3::new(0.0, 0.0, 1.2), DVec3::new(1.0, 0.2, 1.3), 0.12)),
            Primitive::Capsule(Capsule::sphere(DVec3::new(1.5, 0.5, 1.6), 0.11)),
            Primitive::Box(Obb::new(DVec3::new(1.5, 1.0, 0.35), DVec3::new(1.5, 0.6, 0.7), 0.3)),
            // Behind the camera: never seen.
            Primitive::Capsule(Capsule::sphere(DVec3::new(5.0, 4.0, 3.0), 0.3)),
        ];
        (k, pose, prims)
    }

    #[test]
    fn tiles_change_nothing_against_brute_force() {
        let (k, pose, prims) = cell();
        let mut image = DepthImage::new(1, 1);
        Caster::default().cast(&k, &pose, &prims, None, &mut image);
        assert_eq!(image.depth, brute(&k, &pose, &prims));
        let returns = image.depth.iter().filter(|z| **z > 0.0).count();
        assert!(returns > image.depth.len() / 2 && returns < image.depth.len(), "floor below, sky above");
    }

    #[test]
    fn nearest_first_changes_nothing_in_a_crowd() {
        // Forty capsules overlapping in the image at every depth: the
        // search stops early in most pixels, and must give brute force's
        // image bit for bit.
        let (k, pose, mut prims) = cell();
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..40 {
            let a = DVec3::new(next() * 2.0 - 0.5, next() * 2.0 - 1.0, next() * 1.8);
            let b = a + DVec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 0.6;
            prims.push(Primitive::Capsule(Capsule::new(a, b, 0.03 + next() * 0.1)));
        }
        let mut image = DepthImage::new(1, 1);
        Caster::default().cast(&k, &pose, &prims, None, &mut image);
        assert_eq!(image.depth, brute(&k, &pose, &prims));
    }

    #[test]
    fn a_background_gives_the_image_of_the_whole_scene() {
        let (k, pose, prims) = cell();
        let mut caster = Caster::default();
        let background = caster.background(&k, &pose, &prims[3..4]);
        let mut with_bg = DepthImage::new(1, 1);
        // (Without the sphere behind the camera, whose image is unbounded,
        // most tiles hold nothing that moves: they take the background.)
        caster.cast(&k, &pose, &prims[..3], Some(&background), &mut with_bg);
        let whole = brute(&k, &pose, &prims[..4]);
        for (a, b) in with_bg.depth.iter().zip(&whole) {
            assert!((a - b).abs() <= 1e-6 * b.max(1.0), "{a} vs {b}");
        }
    }

    #[test]
    fn a_pixel_spans_the_angle_its_focal_length_says() {
        let k = Intrinsics::from_fov(320, 240, 90.0);
        assert!((k.fx - 160.0).abs() < 1e-9);
        assert!((k.fov().0 - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((k.pixel_angle() - (1.0f64 / 160.0).atan()).abs() < 1e-15);
        let image = DepthImage { width: 2, height: 1, depth: vec![1.2345, 70.0] };
        assert_eq!(image.millimetres(), vec![1235, 65535]);
    }
}
