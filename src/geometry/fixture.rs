//! The fixed cell as boxes: conveyors and tables, in the world frame.
//!
//! Sensors see them and are occluded by them (`perception`). The boxes
//! follow the shapes the renderer draws (`render::props`): a conveyor is
//! its belt-and-rails slab and four legs, a table its top and four legs.

use super::capsule::Capsule;
use crate::math::{DVec2, DVec3};

/// An upright box: `center` ± `half` in a frame turned by `yaw` about Z
/// (world frame, m, rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obb {
    /// Centre (world, m).
    pub center: DVec3,
    /// Half extents along the box's own x, y, z (m).
    pub half: DVec3,
    /// cos(yaw), sin(yaw): the box's x axis in the world is (cos, sin, 0).
    pub axis: DVec2,
}

impl Obb {
    /// A box from its centre, full size and yaw (rad).
    pub fn new(center: DVec3, size: DVec3, yaw: f64) -> Self {
        Self { center, half: size * 0.5, axis: DVec2::new(yaw.cos(), yaw.sin()) }
    }

    /// `p` (world) in the box's frame, relative to its centre.
    #[inline]
    pub fn to_local(&self, p: DVec3) -> DVec3 {
        let d = p - self.center;
        self.rotate_in(d)
    }

    /// A world direction in the box's frame.
    #[inline]
    pub fn rotate_in(&self, d: DVec3) -> DVec3 {
        let (c, s) = (self.axis.x, self.axis.y);
        DVec3::new(c * d.x + s * d.y, -s * d.x + c * d.y, d.z)
    }

    /// Distance from `p` (world) to the box (0 inside).
    pub fn distance_to(&self, p: DVec3) -> f64 {
        let q = self.to_local(p).abs() - self.half;
        q.max(DVec3::ZERO).length()
    }

    /// Radius of the sphere about the centre that holds the box.
    pub fn bounding_radius(&self) -> f64 {
        self.half.length()
    }

    /// Distance from a capsule to the box (m; 0 when they touch or
    /// overlap): the exact distance from its axis segment, in the box's
    /// frame, to the box (in closed form, [`super::mesh_tree`]), less its
    /// radius.
    pub fn distance_to_capsule(&self, c: &Capsule) -> f64 {
        let a = self.to_local(c.a);
        let d = self.rotate_in(c.b - c.a);
        (super::mesh_tree::segment_box_sq(a, d, self.half).sqrt() - c.radius).max(0.0)
    }
}

/// The smallest distance from any of `capsules` to any of `boxes` (m; 0
/// at contact, ∞ with no boxes), with the index of that capsule.
///
/// What `cache` carries from the last calls makes most pairs cheap. The
/// pair nearest at the last call is measured first. Every other pair is
/// measured only if its lower bound is below the best so far: the larger
/// of its carried bound and the box's distance to the capsule's centre
/// less the capsule's bounding radius. A carried bound is the pair's last
/// measured distance (or bound) less how far its capsule has moved since,
/// summed over calls ([`Capsule::displacement_bound`]: the boxes do not
/// move); a capsule whose least carried bound is at least the best so far
/// is passed over whole. The result is exact whatever the cache holds: a
/// fresh one only makes the call slower.
pub fn clearance(capsules: &[Capsule], boxes: &[Obb], cache: &mut ClearanceCache) -> (f64, usize) {
    /// Rounding slack of the carried bounds (m).
    const SLACK: f64 = 1e-9;
    let (n, m) = (capsules.len(), boxes.len());
    if cache.previous.len() != n || cache.keys.len() != n * m {
        cache.previous.clear();
        cache.previous.extend_from_slice(capsules);
        cache.odometer.clear();
        cache.odometer.resize(n, 0.0);
        cache.keys.clear();
        cache.keys.resize(n * m, f64::NEG_INFINITY);
        cache.least.clear();
        cache.least.resize(n, f64::NEG_INFINITY);
        cache.nearest = None;
    }
    for ((c, before), odometer) in capsules.iter().zip(cache.previous.iter_mut()).zip(cache.odometer.iter_mut()) {
        *odometer += before.displacement_bound(c);
        *before = *c;
    }
    let mut best = (f64::INFINITY, 0);
    if let Some(p) = cache.nearest.filter(|p| *p < n * m) {
        let i = p / m;
        let d = boxes[p % m].distance_to_capsule(&capsules[i]);
        cache.keys[p] = d + cache.odometer[i];
        cache.least[i] = cache.least[i].min(cache.keys[p]);
        best = (d, i);
    }
    let mut nearest = cache.nearest;
    for (i, c) in capsules.iter().enumerate() {
        let moved = cache.odometer[i];
        if cache.least[i] - moved - SLACK >= best.0 {
            continue;
        }
        let keys = &mut cache.keys[i * m..(i + 1) * m];
        let (centre, radius) = (c.center(), c.bounding_radius());
        for (j, (b, key)) in boxes.iter().zip(keys.iter_mut()).enumerate() {
            let p = i * m + j;
            let carried = *key - moved;
            if carried - SLACK >= best.0 || Some(p) == cache.nearest {
                continue;
            }
            let lower = b.distance_to(centre) - radius;
            if lower - SLACK >= best.0 {
                *key = lower.max(carried) + moved;
                continue;
            }
            let d = b.distance_to_capsule(c);
            *key = d + moved;
            if d < best.0 || (d == best.0 && i < best.1) {
                best = (d, i);
                nearest = Some(p);
            }
        }
        cache.least[i] = keys.iter().copied().fold(f64::INFINITY, f64::min);
    }
    cache.nearest = nearest.or(Some(0)).filter(|_| n * m > 0);
    best
}

/// What [`clearance`] carries between calls: the capsules of the last
/// call, each capsule's motion summed over calls, and a lower bound for
/// every capsule–box pair. Only a speed-up: dropping it changes no result.
#[derive(Debug, Clone, Default)]
pub struct ClearanceCache {
    previous: Vec<Capsule>,
    /// Per capsule: how far it has moved, summed over calls (m).
    odometer: Vec<f64>,
    /// Per pair (capsule × boxes + box): a lower bound on its distance
    /// when last measured plus the capsule's odometer then (m).
    keys: Vec<f64>,
    /// Per capsule: the least of its pairs' keys.
    least: Vec<f64>,
    /// The pair nearest at the last call.
    nearest: Option<usize>,
}

/// The boxes of a conveyor whose belt runs from `start` to `end` (floor,
/// m) at `height` (its top), `width` wide.
pub fn conveyor_boxes(start: DVec2, end: DVec2, height: f64, width: f64, out: &mut Vec<Obb>) {
    let along = end - start;
    let len = along.length();
    if len <= 0.0 {
        return;
    }
    let dir = along / len;
    let yaw = dir.y.atan2(dir.x);
    let at = |x: f64, y: f64, z: f64| {
        let p = start + dir * x + DVec2::new(-dir.y, dir.x) * y;
        DVec3::new(p.x, p.y, z)
    };
    // Belt and rails: one slab 0.13 m deep under the belt's top.
    out.push(Obb::new(at(len * 0.5, 0.0, height - 0.065), DVec3::new(len + 0.1, width + 0.1, 0.13), yaw));
    let leg = height - 0.1;
    if leg > 0.0 {
        for side in [-1.0, 1.0] {
            for x in [0.12, len - 0.12] {
                out.push(Obb::new(at(x, side * (width * 0.5 - 0.02), leg * 0.5), DVec3::new(0.06, 0.06, leg), yaw));
            }
        }
    }
}

/// The boxes of a table of `size` (length, width, height; m) centred over
/// `position` (floor, m) and turned by `yaw` (rad).
pub fn table_boxes(position: DVec2, size: DVec3, yaw: f64, out: &mut Vec<Obb>) {
    let (l, w, h) = (size.x, size.y, size.z);
    let top = 0.04f64.min(h * 0.5);
    out.push(Obb::new(DVec3::new(position.x, position.y, h - top * 0.5), DVec3::new(l, w, top), yaw));
    let leg = 0.05f64.min(l * 0.25).min(w * 0.25);
    let (c, s) = (yaw.cos(), yaw.sin());
    for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
        let (x, y) = (sx * (l * 0.5 - leg), sy * (w * 0.5 - leg));
        let centre = DVec3::new(position.x + c * x - s * y, position.y + s * x + c * y, (h - top) * 0.5);
        out.push(Obb::new(centre, DVec3::new(leg, leg, h - top), yaw));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_measures_distance_in_its_own_frame() {
        let b = Obb::new(DVec3::new(1.0, 0.0, 0.5), DVec3::new(2.0, 1.0, 1.0), std::f64::consts::FRAC_PI_2);
        // A capsule above the box's top (z = 1), along its short side: 0.3 m
        // over it, minus its radius.
        let c = Capsule::new(DVec3::new(0.8, -0.5, 1.4), DVec3::new(1.2, 0.5, 1.4), 0.1);
        assert!((b.distance_to_capsule(&c) - 0.3).abs() < 1e-9, "{}", b.distance_to_capsule(&c));
        // Beside its long side (x = 1 ± 0.5 after the turn), brute force
        // over points of the segment.
        let c = Capsule::new(DVec3::new(2.0, -0.3, 0.2), DVec3::new(1.8, 0.4, 1.7), 0.05);
        let brute =
            (0..=10_000).map(|k| b.distance_to(c.a.lerp(c.b, k as f64 / 10_000.0))).fold(f64::INFINITY, f64::min)
                - 0.05;
        assert!((b.distance_to_capsule(&c) - brute).abs() < 1e-6, "{} {brute}", b.distance_to_capsule(&c));
        let far = Capsule::new(DVec3::splat(9.0), DVec3::splat(9.0), 0.1);
        let mut cache = ClearanceCache::default();
        let (d, i) = clearance(&[far, c], &[b], &mut cache);
        assert_eq!((d, i), (b.distance_to_capsule(&c), 1));
        // With what the cache remembers, after a move: the same as afresh.
        let moved = Capsule::new(c.a + DVec3::new(-0.3, 0.1, 0.0), c.b + DVec3::new(-0.25, 0.0, 0.05), 0.05);
        let fresh = clearance(&[far, moved], &[b], &mut ClearanceCache::default());
        assert_eq!(clearance(&[far, moved], &[b], &mut cache), fresh);
        assert_eq!(fresh.0, b.distance_to_capsule(&moved));
        // Touching: 0.
        let inside = Capsule::new(DVec3::new(1.0, 0.0, 0.5), DVec3::new(1.0, 0.0, 0.6), 0.1);
        assert_eq!(b.distance_to_capsule(&inside), 0.0);
        // Turned a quarter: its 2 m length now runs along world Y.
        assert!(b.distance_to(DVec3::new(1.0, 0.99, 0.5)) == 0.0);
        assert!((b.distance_to(DVec3::new(1.6, 0.0, 0.5)) - 0.1).abs() < 1e-12);
    }

    /// The closed form against parry's GJK between the cuboid and the
    /// capsule (what it replaced), on turned boxes and capsules all around
    /// them: apart, touching and through; and against sampling.
    #[test]
    fn the_closed_form_agrees_with_parry() {
        use crate::math::{DQuat, ParryPose};
        use parry3d_f64::query;
        use parry3d_f64::shape::{Capsule as ParryCapsule, Cuboid};
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
        let mut apart = 0;
        for _ in 0..2000 {
            let mut v = |lo: f64, hi: f64| {
                DVec3::new(rng.random_range(lo..hi), rng.random_range(lo..hi), rng.random_range(lo..hi))
            };
            let (center, size) = (v(-1.0, 1.0), v(0.05, 1.5));
            let (a, b) = (v(-2.0, 2.0), v(-2.0, 2.0));
            let yaw: f64 = rng.random_range(-3.2..3.2);
            let radius: f64 = rng.random_range(0.0..0.3);
            let obb = Obb::new(center, size, yaw);
            let pose = ParryPose::from_parts(center, DQuat::from_rotation_z(yaw));
            let gjk = query::distance(
                &pose,
                &Cuboid::new(size * 0.5),
                &ParryPose::IDENTITY,
                &ParryCapsule::new(a, b, radius),
            )
            .expect("distance")
            .distance;
            let d = obb.distance_to_capsule(&Capsule::new(a, b, radius));
            // GJK stops within its tolerance, at points no nearer than the
            // true pair: never below the exact distance, and up to ~1e-5
            // over it (sampling, below, sides with the closed form).
            assert!(
                d <= gjk + 1e-12 && gjk - d < 1e-4,
                "{d} against {gjk}: box {center} {size} {yaw}, capsule {a} {b} {radius}"
            );
            apart += usize::from(d > 0.0);
            if d > 0.0 {
                let n = 20_000;
                let brute =
                    (0..=n).map(|k| obb.distance_to(a.lerp(b, k as f64 / n as f64))).fold(f64::INFINITY, f64::min)
                        - radius;
                // Sampling only ever finds a point as near or farther.
                assert!(d <= brute + 1e-12 && brute - d < 2e-4, "{d} against sampled {brute}");
            }
        }
        assert!(apart > 1000 && apart < 2000, "{apart} of 2000 apart");
    }

    /// Three capsules wandering among a conveyor and a table for many
    /// calls, with what the cache carries: every answer equals one from a
    /// fresh cache, and brute force over the pairs.
    #[test]
    fn the_carried_bounds_give_the_fresh_clearance_every_call() {
        let mut boxes = Vec::new();
        conveyor_boxes(DVec2::new(1.0, 0.4), DVec2::new(0.2, 0.4), 0.75, 0.3, &mut boxes);
        table_boxes(DVec2::new(0.6, -0.5), DVec3::new(0.8, 0.5, 0.7), 0.3, &mut boxes);
        let mut cache = ClearanceCache::default();
        let mut contacts = 0;
        for k in 0..3000 {
            let t = k as f64 * 0.004;
            let capsules: Vec<Capsule> = (0..3)
                .map(|i| {
                    let f = i as f64 + 1.0;
                    let a =
                        DVec3::new(0.6 + 0.7 * (t * f).sin(), 0.6 * (t * 0.7 * f).cos(), 0.9 + 0.3 * (t * 1.3).sin());
                    Capsule::new(a, a + DVec3::new(0.2, 0.1 * f, -0.15), 0.04 + 0.01 * f)
                })
                .collect();
            let carried = clearance(&capsules, &boxes, &mut cache);
            assert_eq!(carried, clearance(&capsules, &boxes, &mut ClearanceCache::default()), "call {k}");
            let brute = capsules
                .iter()
                .map(|c| boxes.iter().map(|b| b.distance_to_capsule(c)).fold(f64::INFINITY, f64::min))
                .fold(f64::INFINITY, f64::min);
            assert_eq!(carried.0, brute, "call {k}");
            contacts += usize::from(carried.0 == 0.0);
        }
        assert!(contacts > 0 && contacts < 3000, "{contacts} calls in contact");
    }

    #[test]
    fn a_conveyor_is_a_slab_on_four_legs() {
        let mut boxes = Vec::new();
        conveyor_boxes(DVec2::new(2.4, 1.0), DVec2::new(0.9, 1.0), 0.75, 0.5, &mut boxes);
        assert_eq!(boxes.len(), 5);
        let slab = boxes[0];
        assert!((slab.center.z + slab.half.z - 0.75).abs() < 1e-12, "the top is the belt");
        assert!(boxes[1..].iter().all(|l| (l.center.z - l.half.z).abs() < 1e-12), "legs stand on the floor");
    }
}
