//! Rays against the primitives a sensor sees: capsules (the robot's
//! enclosing capsules and the co-worker's parts), upright boxes (the fixed
//! cell) and the floor (z = 0).
//!
//! Every function takes a ray `origin + t·dir` with `dir` a unit vector
//! (world frame, m) and returns the smallest `t ≥ 0` at which the ray
//! enters the shape, or `None` when it misses it or starts inside it (a
//! sensor inside a shape does not see that shape's surface).

use crate::geometry::{Capsule, Obb};
use crate::math::DVec3;

/// Entry into the sphere of `center` and `radius`.
#[inline]
pub fn sphere(origin: DVec3, dir: DVec3, center: DVec3, radius: f64) -> Option<f64> {
    SphereFrom::new(origin, center, radius).hit(dir)
}

/// A sphere seen from a fixed ray origin: the part of the entry test that
/// does not depend on the ray's direction, computed once for a bundle of
/// rays (a camera's pixels).
#[derive(Debug, Clone, Copy, PartialEq)]
struct SphereFrom {
    /// The origin less the centre (m).
    oc: DVec3,
    /// |oc|² − radius² (m²; ≤ 0 with the origin inside).
    c: f64,
}

impl SphereFrom {
    #[inline]
    fn new(origin: DVec3, center: DVec3, radius: f64) -> Self {
        let oc = origin - center;
        Self { oc, c: oc.length_squared() - radius * radius }
    }

    #[inline]
    fn hit(&self, dir: DVec3) -> Option<f64> {
        if self.c <= 0.0 {
            return None;
        }
        let b = self.oc.dot(dir);
        let h = b * b - self.c;
        if h < 0.0 || b > 0.0 {
            return None;
        }
        Some(-b - h.sqrt())
    }
}

/// Entry into a capsule: the nearest of its cylinder's side (where the
/// foot of the hit on the axis lies between the endpoints) and its two end
/// spheres.
#[inline]
pub fn capsule(origin: DVec3, dir: DVec3, c: &Capsule) -> Option<f64> {
    CapsuleFrom::new(origin, c).hit(dir)
}

/// A capsule seen from a fixed ray origin: every term of [`capsule`] that
/// does not depend on the ray's direction, computed once for a bundle of
/// rays. [`CapsuleFrom::hit`] gives what [`capsule`] gives, bit for bit
/// (it *is* `capsule`, with the terms hoisted).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CapsuleFrom {
    /// The origin is inside the capsule: no ray enters it.
    inside: bool,
    /// The capsule's bounding sphere (about the axis' midpoint).
    bound: SphereFrom,
    /// The axis, b − a (m), and its squared length (m²).
    ba: DVec3,
    baba: f64,
    /// The origin less a (m), and ba·oa (m²).
    oa: DVec3,
    baoa: f64,
    /// The side's quadratic's constant: baba·|oa|² − baoa² − r²·baba (m⁴).
    side: f64,
    /// The end spheres about b and about a.
    ends: [SphereFrom; 2],
}

impl CapsuleFrom {
    /// `c` seen from `origin` (world frame, m).
    #[inline]
    pub fn new(origin: DVec3, c: &Capsule) -> Self {
        let r2 = c.radius * c.radius;
        let ba = c.b - c.a;
        let baba = ba.length_squared();
        let half = 0.5 * baba.sqrt() + c.radius;
        let bound = SphereFrom::new(origin, (c.a + c.b) * 0.5, half);
        let oa = origin - c.a;
        let baoa = ba.dot(oa);
        // Inside: the origin's distance to the axis segment below the radius.
        let s = if baba > 0.0 { (baoa / baba).clamp(0.0, 1.0) } else { 0.0 };
        let inside = (oa - ba * s).length_squared() <= r2;
        let side = baba * oa.length_squared() - baoa * baoa - r2 * baba;
        let ends = [SphereFrom::new(origin, c.b, c.radius), SphereFrom::new(origin, c.a, c.radius)];
        Self { inside, bound, ba, baba, oa, baoa, side, ends }
    }

    /// The entry along the unit direction `dir` (world), as [`capsule`].
    #[inline]
    pub fn hit(&self, dir: DVec3) -> Option<f64> {
        // Most rays miss the capsule's bounding sphere: reject them first.
        let (b, cc) = (self.bound.oc.dot(dir), self.bound.c);
        if cc > 0.0 && (b > 0.0 || b * b < cc) {
            return None;
        }
        if self.inside {
            return None;
        }
        let (ba, baba, baoa) = (self.ba, self.baba, self.baoa);
        let mut best: Option<f64> = None;
        let mut keep = |t: f64| {
            if t >= 0.0 && best.is_none_or(|b| t < b) {
                best = Some(t);
            }
        };
        if baba > 0.0 {
            let bard = ba.dot(dir);
            let rdoa = dir.dot(self.oa);
            let a = baba - bard * bard;
            // Not along the axis (then only the end spheres can be met first).
            if a > 1e-12 * baba {
                let b = baba * rdoa - baoa * bard;
                let h = b * b - a * self.side;
                if h >= 0.0 {
                    let t = (-b - h.sqrt()) / a;
                    let y = baoa + t * bard;
                    if y > 0.0 && y < baba {
                        keep(t);
                    }
                }
            }
            if let Some(t) = self.ends[0].hit(dir) {
                keep(t);
            }
        }
        if let Some(t) = self.ends[1].hit(dir) {
            keep(t);
        }
        best
    }
}

/// Entry into an upright box (the slab test in the box's frame).
#[inline]
pub fn obb(origin: DVec3, dir: DVec3, b: &Obb) -> Option<f64> {
    obb_from(b.to_local(origin), dir, b)
}

/// [`obb`] with the origin already in the box's frame (`o`), for a bundle
/// of rays from one origin.
#[inline]
pub fn obb_from(o: DVec3, dir: DVec3, b: &Obb) -> Option<f64> {
    let d = b.rotate_in(dir);
    let (mut enter, mut exit) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..3 {
        let (ok, dk, hk) = (o[k], d[k], b.half[k]);
        if dk.abs() < 1e-300 {
            if ok.abs() > hk {
                return None;
            }
            continue;
        }
        let inv = 1.0 / dk;
        let (t0, t1) = ((-hk - ok) * inv, (hk - ok) * inv);
        let (t0, t1) = if t0 < t1 { (t0, t1) } else { (t1, t0) };
        enter = enter.max(t0);
        exit = exit.min(t1);
        if enter > exit {
            return None;
        }
    }
    (enter >= 0.0 && enter <= exit).then_some(enter)
}

/// Entry into the floor, the plane z = 0 seen from above.
#[inline]
pub fn floor(origin: DVec3, dir: DVec3) -> Option<f64> {
    (origin.z > 0.0 && dir.z < 0.0).then(|| -origin.z / dir.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The entry by marching: the first t on a fine grid inside the shape.
    fn marched(origin: DVec3, dir: DVec3, inside: impl Fn(DVec3) -> bool) -> Option<f64> {
        (0..200_000).map(|i| i as f64 * 5e-5).find(|t| inside(origin + dir * *t))
    }

    fn rays() -> Vec<(DVec3, DVec3)> {
        let mut out = Vec::new();
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..300 {
            let o = DVec3::new(next() * 3.0, next() * 3.0, 1.0 + next().abs() * 2.0);
            let target = DVec3::new(next() * 0.5, next() * 0.5, 0.8 + next() * 0.5);
            out.push((o, (target - o).normalize()));
        }
        out
    }

    #[test]
    fn capsule_entries_agree_with_marching() {
        let c = Capsule::new(DVec3::new(-0.3, 0.1, 0.7), DVec3::new(0.4, -0.2, 1.1), 0.2);
        let inside = |p: DVec3| {
            let (ab, ap) = (c.b - c.a, p - c.a);
            let s = (ap.dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
            (ap - ab * s).length() <= c.radius
        };
        let mut hits = 0;
        for (o, d) in rays() {
            let (exact, march) = (capsule(o, d, &c), marched(o, d, inside));
            match (exact, march) {
                (Some(t), Some(m)) => {
                    hits += 1;
                    assert!(t <= m + 1e-9 && m - t < 1e-4, "{t} vs {m}");
                }
                (None, None) => {}
                // A grazing ray may slip between the march's samples.
                (Some(t), None) => assert!(inside(o + d * t) || (o + d * t - c.center()).length() < 1.0),
                (None, Some(m)) => panic!("missed a hit at {m}"),
            }
        }
        assert!(hits > 30, "the test rays hit the capsule ({hits})");
        // A sphere (a == b) and a ray along the axis.
        let s = Capsule::sphere(DVec3::new(0.0, 0.0, 1.0), 0.5);
        assert_eq!(capsule(DVec3::new(0.0, 0.0, 3.0), -DVec3::Z, &s), Some(1.5));
        let along = Capsule::new(DVec3::new(0.0, 0.0, 0.5), DVec3::new(0.0, 0.0, 1.5), 0.1);
        let t = capsule(DVec3::new(0.0, 0.0, 3.0), -DVec3::Z, &along).unwrap();
        assert!((t - 1.4).abs() < 1e-12);
        assert_eq!(capsule(DVec3::new(0.0, 0.0, 1.0), DVec3::X, &along), None, "from inside");
    }

    #[test]
    fn box_entries_agree_with_marching() {
        let b = Obb::new(DVec3::new(0.1, 0.2, 1.0), DVec3::new(0.8, 0.4, 0.6), 0.7);
        let inside = |p: DVec3| b.distance_to(p) == 0.0;
        let mut hits = 0;
        for (o, d) in rays().into_iter().filter(|(o, _)| !inside(*o)) {
            match (obb(o, d, &b), marched(o, d, inside)) {
                (Some(t), Some(m)) => {
                    hits += 1;
                    assert!(t <= m + 1e-9 && m - t < 1e-4, "{t} vs {m}");
                }
                (None, None) | (Some(_), None) => {}
                (None, Some(m)) => panic!("missed a hit at {m}"),
            }
        }
        assert!(hits > 30, "{hits}");
    }

    #[test]
    fn the_floor_is_seen_from_above_only() {
        let d = DVec3::new(1.0, 0.0, -1.0).normalize();
        let t = floor(DVec3::new(0.0, 0.0, 2.0), d).unwrap();
        assert!(((DVec3::new(0.0, 0.0, 2.0) + d * t).z).abs() < 1e-12);
        assert_eq!(floor(DVec3::new(0.0, 0.0, 2.0), DVec3::Z), None);
        assert_eq!(floor(DVec3::new(0.0, 0.0, -1.0), -DVec3::Z), None);
    }
}
