//! One capture of one sensor: from the cell's true poses at the capture's
//! instant to an observation of the co-worker.
//!
//! * Depth: cast the image (robot capsules, the co-worker's parts, the
//!   fixed cell, the floor), add noise and dropouts, drop returns out of
//!   range, back-project to world points, drop the points on the fixed cell
//!   (within the margin of its background, or of its boxes and the floor
//!   for a moving camera), then the points within the margin of the robot
//!   at its pose of capture (the self-filter), then isolated points (fewer
//!   than `min_neighbors` within `neighbor_radius`). Both margins widen
//!   with the camera's noise: `margin + sigmas·σ(z)`. What remains is the
//!   co-worker as seen — and anything else unexpected in the cell.
//! * Skeleton: each keypoint whose line of sight is clear (no robot
//!   capsule, box or other body part in between), within range and field
//!   of view, not dropped, with Gaussian noise; a body part is seen when
//!   both its keypoints are.
//!
//! Randomness comes from the sensor's seed, the capture's index and the
//! image row (or keypoint), so a capture is the same whatever the threads.

use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64Mcg;
use rayon::prelude::*;

use super::camera::{Background, Caster, DepthImage, Primitive};
use super::cloud::{CELL, Cloud, segment_point};
use super::ray;
use super::sensor::{BodyTracker, DepthCamera};
use crate::geometry::{Capsule, Obb};
use crate::human::{BODY_PARTS, Body, BodyPart};
use crate::math::{DAffine3, DVec3};

/// The generator of one sensor's capture `m`, stream `k` (an image row, or
/// 0 for a tracker).
fn rng(seed: u64, m: u64, k: u64) -> Pcg64Mcg {
    // SplitMix64 finaliser over the three, so neighbouring streams differ.
    let mut z = seed ^ m.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ k.wrapping_mul(0xc2b2_ae3d_27d4_eb4f);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    Pcg64Mcg::seed_from_u64(z ^ (z >> 31))
}

/// The truth a capture sees: the robot's capsules and the co-workers'
/// bodies at the instant of capture, and the fixed cell.
#[derive(Debug, Clone, Copy)]
pub struct Truth<'a> {
    /// The robot's enclosing capsules at its pose of capture (world).
    pub robot: &'a [Capsule],
    /// The co-workers' true bodies (each occludes the others).
    pub bodies: &'a [Body],
    /// The fixed cell's boxes.
    pub fixtures: &'a [Obb],
}

/// How a depth capture's points are filtered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Filters {
    /// Points this close to the robot or the fixed cell are theirs (m).
    pub margin: f64,
    /// The margin grows by this many σ(z) of the camera's noise.
    pub sigmas: f64,
    /// A point needs this many others within `neighbor_radius` (0: keep
    /// every point).
    pub min_neighbors: usize,
    /// See `min_neighbors` (m).
    pub neighbor_radius: f64,
}

/// Buffers of depth captures.
#[derive(Debug, Clone, Default)]
pub struct DepthScratch {
    caster: Caster,
    primitives: Vec<Primitive>,
}

/// Capture `m` of a depth camera at `pose`: its (noisy) image and the
/// co-worker's points as seen. `background` is what the camera sees of the
/// fixed cell when it is fixed ([`Caster::background`]).
#[allow(clippy::too_many_arguments)]
pub fn depth(
    camera: &DepthCamera,
    pose: &DAffine3,
    background: Option<&Background>,
    truth: &Truth<'_>,
    filters: &Filters,
    seed: u64,
    m: u64,
    scratch: &mut DepthScratch,
    image: &mut DepthImage,
) -> Cloud {
    depth_with(camera, pose, background, truth, filters, (seed, m), scratch, image, true)
}

/// [`depth`]; `early` tests each point against the robot capsule its ray
/// entered before the cloud is made (a speed-up only: the test compares
/// the two).
#[allow(clippy::too_many_arguments)]
fn depth_with(
    camera: &DepthCamera,
    pose: &DAffine3,
    background: Option<&Background>,
    truth: &Truth<'_>,
    filters: &Filters,
    (seed, m): (u64, u64),
    scratch: &mut DepthScratch,
    image: &mut DepthImage,
    early: bool,
) -> Cloud {
    let k = &camera.intrinsics;
    scratch.primitives.clear();
    scratch.primitives.extend(truth.robot.iter().map(|c| Primitive::Capsule(*c)));
    scratch.primitives.extend(truth.bodies.iter().flat_map(|b| b.parts.iter()).map(|c| Primitive::Capsule(*c)));
    if background.is_none() {
        scratch.primitives.extend(truth.fixtures.iter().map(|b| Primitive::Box(*b)));
    }
    scratch.caster.cast(k, pose, &scratch.primitives, background, image);
    let w = k.width as usize;
    let noisy = camera.noise_a > 0.0 || camera.noise_b > 0.0 || camera.dropout > 0.0;
    let sigma = |z: f64| camera.noise_a + camera.noise_b * z * z;
    let margin_at = |z: f64| filters.margin + filters.sigmas * sigma(z);
    let (units, norms, hits) = (scratch.caster.units(), scratch.caster.norms(), scratch.caster.hits());
    let (origin, axis) = (pose.translation, pose.matrix3.z_axis);
    // The self-filter's margin at a point, as `Cloud::remove_near_each`
    // is given it below.
    let margin_of = |p: DVec3| margin_at((p - origin).dot(axis));
    let rows: Vec<Vec<DVec3>> = image
        .depth
        .par_chunks_mut(w)
        .enumerate()
        .map(|(v, row)| {
            let mut rng = noisy.then(|| rng(seed, m, v as u64));
            let mut points = Vec::new();
            for (u, z) in row.iter_mut().enumerate() {
                if *z <= 0.0 {
                    continue;
                }
                let mut zf = f64::from(*z);
                if let Some(rng) = rng.as_mut() {
                    // Both draws every pixel, so that one pixel's dropout
                    // does not shift its neighbours' noise.
                    let drop: f64 = rng.random();
                    let n: f64 = rng.sample(StandardNormal);
                    if drop < camera.dropout {
                        *z = 0.0;
                        continue;
                    }
                    zf += (camera.noise_a + camera.noise_b * zf * zf) * n;
                }
                if zf < camera.range_min || zf > camera.range_max {
                    *z = 0.0;
                    continue;
                }
                *z = zf as f32;
                // Along the ray: `norm` m per metre of depth.
                let norm = norms[v * w + u];
                let margin = margin_at(zf);
                // Within the margin of the fixed cell's background: tested
                // before the point is placed, as most pixels are.
                if background.is_some_and(|bg| (zf + margin) * norm >= f64::from(bg.ray[v * w + u])) {
                    continue;
                }
                let p = pose.transform_point3(units[v * w + u] * (norm * zf));
                if background.is_none() && (p.z <= margin || truth.fixtures.iter().any(|b| b.distance_to(p) <= margin))
                {
                    continue;
                }
                // The self-filter's test against the robot capsule the
                // ray entered, before the cloud is sorted: most points on
                // the robot end here. (The filter below removes what is
                // within the margin of any capsule, its cell bounds only
                // sparing it the test of points that cannot be; a point
                // removed here is one of those, and filtering before the
                // stable sort by cell leaves the cloud as filtering after
                // it.)
                if let Some(c) = truth.robot.get(usize::from(hits[v * w + u])).filter(|_| early) {
                    let reach = c.radius + margin_of(p);
                    if (p - segment_point(c.a, c.b, p)).length_squared() <= reach * reach {
                        continue;
                    }
                }
                points.push(p);
            }
            points
        })
        .collect();
    let mut cloud = Cloud::new(rows.concat(), CELL);
    let widest = margin_at(camera.range_max);
    cloud.remove_near_each(truth.robot, widest, margin_of);
    cloud.remove_isolated(filters.neighbor_radius, filters.min_neighbors);
    cloud
}

/// The keypoints of a body: each part's axis endpoints, a joint two parts
/// share counted once. `index[part]` gives the keypoints of its `a` and
/// `b` ends.
pub fn keypoints(body: &Body, points: &mut Vec<DVec3>, index: &mut [[usize; 2]; BODY_PARTS]) {
    points.clear();
    for (j, part) in body.parts.iter().enumerate() {
        for (e, p) in [part.a, part.b].into_iter().enumerate() {
            let k = match points.iter().position(|q| *q == p) {
                Some(k) => k,
                None => {
                    points.push(p);
                    points.len() - 1
                }
            };
            index[j][e] = k;
        }
    }
}

/// Capture `m` of a body tracker at `pose`: the body parts it sees of
/// every co-worker, as capsules between the measured keypoints with the
/// parts' radii (the first co-worker's keypoints draw the first random
/// numbers, so a second co-worker does not change what is seen of the
/// first).
pub fn skeleton(
    tracker: &BodyTracker,
    pose: &DAffine3,
    truth: &Truth<'_>,
    seed: u64,
    m: u64,
    parts: &mut Vec<(BodyPart, Capsule)>,
) {
    let mut points = Vec::with_capacity(2 * BODY_PARTS);
    let mut index = [[0; 2]; BODY_PARTS];
    let mut rng = rng(seed, m, 0);
    let origin = pose.translation;
    let inverse = pose.inverse();
    parts.clear();
    for body in truth.bodies {
        keypoints(body, &mut points, &mut index);
        let measured: Vec<Option<DVec3>> = points
            .iter()
            .map(|p| {
                let drop: f64 = rng.random();
                let n = DVec3::new(rng.sample(StandardNormal), rng.sample(StandardNormal), rng.sample(StandardNormal));
                let local = inverse.transform_point3(*p);
                let (h, v) = (local.x.atan2(local.z).abs(), local.y.atan2(local.z).abs());
                let length = (*p - origin).length();
                let seen = local.z > 0.0
                    && h <= tracker.fov.0 * 0.5
                    && v <= tracker.fov.1 * 0.5
                    && length <= tracker.range_max
                    && drop >= tracker.dropout
                    && clear(origin, *p, truth);
                seen.then(|| *p + n * tracker.noise)
            })
            .collect();
        for (j, [ka, kb]) in index.iter().enumerate() {
            if let (Some(a), Some(b)) = (measured[*ka], measured[*kb]) {
                parts.push((BodyPart::ALL[j], Capsule::new(a, b, body.parts[j].radius)));
            }
        }
    }
}

/// Whether the segment from `origin` to `target` is clear of the robot,
/// the fixed cell, the floor and every co-worker's body part that does
/// not hold `target`.
fn clear(origin: DVec3, target: DVec3, truth: &Truth<'_>) -> bool {
    let along = target - origin;
    let length = along.length();
    if length <= 0.0 {
        return true;
    }
    let dir = along / length;
    let before = |t: Option<f64>| t.is_some_and(|t| t < length * (1.0 - 1e-9));
    let holds = |c: &Capsule| {
        let ab = c.b - c.a;
        let s = if ab.length_squared() > 0.0 {
            ((target - c.a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (target - (c.a + ab * s)).length() <= c.radius
    };
    !(before(ray::floor(origin, dir))
        || truth.robot.iter().any(|c| before(ray::capsule(origin, dir, c)))
        || truth.fixtures.iter().any(|b| before(ray::obb(origin, dir, b)))
        || truth.bodies.iter().flat_map(|b| b.parts.iter()).any(|c| !holds(c) && before(ray::capsule(origin, dir, c))))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::perception::camera::{Intrinsics, look_at};

    /// A six-capsule arm reaching towards +X, its joints turned by `t`.
    fn arm(t: f64) -> Vec<Capsule> {
        let mut points = vec![DVec3::ZERO, DVec3::new(0.0, 0.0, 0.6)];
        let (mut at, mut dir) = (points[1], DVec3::new(0.4, 0.1 * t.sin(), 0.3).normalize());
        for i in 0..4 {
            let turn = 0.5 * (t * (1.0 + i as f64 * 0.3)).sin();
            dir = (dir + DVec3::new(0.1, turn, -0.2 - 0.1 * i as f64)).normalize();
            at += dir * 0.35;
            points.push(at);
        }
        points.windows(2).enumerate().map(|(i, w)| Capsule::new(w[0], w[1], 0.18 - 0.02 * i as f64)).collect()
    }

    /// A standing figure of capsules at `x` m along X, arms reaching out.
    fn body(x: f64) -> Body {
        let mut body = Body::empty();
        let at = |dx: f64, dy: f64, z: f64| DVec3::new(x + dx, 0.2 + dy, z);
        for (i, part) in body.parts.iter_mut().enumerate() {
            let side = if i % 2 == 0 { -1.0 } else { 1.0 };
            *part = match i {
                0 => Capsule::new(at(0.0, 0.0, 1.0), at(0.0, 0.0, 1.45), 0.16),
                1 => Capsule::sphere(at(0.0, 0.0, 1.65), 0.11),
                2..=5 => Capsule::new(
                    at(0.0, side * 0.1, 0.05 + 0.45 * (i / 4) as f64),
                    at(0.0, side * 0.1, 0.5 + 0.45 * (i / 4) as f64),
                    0.07,
                ),
                6..=9 => Capsule::new(
                    at(-0.2 * (i / 8) as f64, side * 0.22, 1.4 - 0.1 * (i / 8) as f64),
                    at(-0.2 - 0.25 * (i / 8) as f64, side * 0.25, 1.25),
                    0.05,
                ),
                _ => Capsule::sphere(at(-0.45, side * 0.25, 1.25 - 0.01 * i as f64), 0.045),
            };
        }
        body
    }

    #[test]
    fn the_early_self_filter_changes_no_capture() {
        // A camera high on a corner, an arm moving and a co-worker
        // walking up to it, a conveyor behind: 40 captures, the last with
        // the co-worker's hands at the arm.
        let camera = DepthCamera {
            intrinsics: Intrinsics::from_fov(192, 144, 87.0),
            range_min: 0.3,
            range_max: 6.0,
            noise_a: 0.001,
            noise_b: 0.0016,
            dropout: 0.01,
        };
        let pose = look_at(DVec3::new(0.0, 2.4, 2.8), DVec3::new(1.5, 0.0, 0.9)).expect("pose");
        let fixtures = [Obb::new(DVec3::new(1.6, -1.0, 0.4), DVec3::new(1.5, 0.5, 0.8), 0.0)];
        let statics: Vec<_> = fixtures.iter().map(|b| Primitive::Box(*b)).collect();
        let background = Caster::default().background(&camera.intrinsics, &pose, &statics);
        let filters = Filters { margin: 0.05, sigmas: 3.0, min_neighbors: 3, neighbor_radius: 0.05 };
        let (mut scratch, mut image, mut plain) =
            (DepthScratch::default(), DepthImage::new(0, 0), DepthImage::new(0, 0));
        let (mut robot_pixels, mut points) = (0, 0);
        for m in 0..40u64 {
            let robot = arm(m as f64 * 0.15);
            let bodies = [body(2.6 - 0.03 * m as f64)];
            let truth = Truth { robot: &robot, bodies: &bodies, fixtures: &fixtures };
            let bg = Some(&background);
            let early = depth_with(&camera, &pose, bg, &truth, &filters, (7, m), &mut scratch, &mut image, true);
            robot_pixels += scratch.caster.hits().iter().filter(|h| usize::from(**h) < robot.len()).count();
            let late = depth_with(&camera, &pose, bg, &truth, &filters, (7, m), &mut scratch, &mut plain, false);
            assert_eq!(early, late, "capture {m}");
            assert_eq!(image, plain);
            points += early.len();
        }
        assert!(robot_pixels > 20_000, "the arm is in view ({robot_pixels} pixels)");
        assert!(points > 10_000, "the co-worker is seen ({points} points)");
    }
}
