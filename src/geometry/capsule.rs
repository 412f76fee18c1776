//! Capsules (segment + radius), the proxy shape of both the co-worker and,
//! at the `capsules` geometry level, the robot.

use parry3d_f64::query::details::closest_points_segment_segment_with_locations_nD;
use parry3d_f64::shape::SegmentPointLocation;

use crate::math::{DAffine3, DVec3};

/// A capsule: every point within `radius` of the segment `a`–`b` (metres,
/// in whatever frame the endpoints are given). A sphere is a capsule with
/// `a == b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    /// First endpoint of the axis segment.
    pub a: DVec3,
    /// Second endpoint of the axis segment.
    pub b: DVec3,
    /// Radius (≥ 0).
    pub radius: f64,
}

impl Capsule {
    /// A capsule from its axis endpoints and radius.
    pub const fn new(a: DVec3, b: DVec3, radius: f64) -> Self {
        Self { a, b, radius }
    }

    /// A sphere.
    pub const fn sphere(center: DVec3, radius: f64) -> Self {
        Self { a: center, b: center, radius }
    }

    /// The capsule moved by a rigid transform.
    #[inline]
    pub fn transformed(&self, pose: &DAffine3) -> Self {
        Self { a: pose.transform_point3(self.a), b: pose.transform_point3(self.b), radius: self.radius }
    }

    /// Centre of the axis segment.
    #[inline]
    pub fn center(&self) -> DVec3 {
        (self.a + self.b) * 0.5
    }

    /// Radius of the smallest sphere about [`Capsule::center`] that holds
    /// the capsule.
    #[inline]
    pub fn bounding_radius(&self) -> f64 {
        (self.b - self.a).length() * 0.5 + self.radius
    }

    /// The farthest any point of this capsule's surface is from the
    /// capsule `to` (m): the larger endpoint displacement plus the change
    /// of radius. Its axis points are convex combinations of the
    /// endpoints, so none moves farther than the endpoints do, and the
    /// distance from `to` to anything changes by at most this much.
    #[inline]
    pub fn displacement_bound(&self, to: &Capsule) -> f64 {
        (self.a - to.a).length_squared().max((self.b - to.b).length_squared()).sqrt() + (self.radius - to.radius).abs()
    }
}

/// Closest points between two segments: `(p, q)` with `p` on `a0–a1` and `q`
/// on `b0–b1` (parry's segment–segment routine).
#[inline]
pub fn closest_points_segment_segment(a0: DVec3, a1: DVec3, b0: DVec3, b1: DVec3) -> (DVec3, DVec3) {
    let (la, lb) = closest_points_segment_segment_with_locations_nD((&a0, &a1), (&b0, &b1));
    (point_at(a0, a1, la), point_at(b0, b1, lb))
}

#[inline]
fn point_at(a: DVec3, b: DVec3, loc: SegmentPointLocation) -> DVec3 {
    match loc {
        SegmentPointLocation::OnVertex(0) => a,
        SegmentPointLocation::OnVertex(_) => b,
        SegmentPointLocation::OnEdge(w) => a * w[0] + b * w[1],
    }
}

/// Signed distance between two capsules' surfaces (negative when they
/// overlap) and the closest points of their axes `(p on first, q on second)`.
#[inline]
pub fn distance_capsule_capsule(c1: &Capsule, c2: &Capsule) -> (f64, DVec3, DVec3) {
    let (p, q) = closest_points_segment_segment(c1.a, c1.b, c2.a, c2.b);
    ((q - p).length() - c1.radius - c2.radius, p, q)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_capsules() {
        let c1 = Capsule::new(DVec3::ZERO, DVec3::X, 0.1);
        let c2 = Capsule::new(DVec3::new(0.0, 1.0, 0.0), DVec3::new(1.0, 1.0, 0.0), 0.2);
        let (d, p, q) = distance_capsule_capsule(&c1, &c2);
        assert!((d - 0.7).abs() < 1e-12);
        assert!((q - p - DVec3::Y).length() < 1e-12);
    }

    #[test]
    fn crossing_segments_overlap() {
        let c1 = Capsule::new(DVec3::new(-1.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0), 0.1);
        let c2 = Capsule::new(DVec3::new(0.0, -1.0, 0.05), DVec3::new(0.0, 1.0, 0.05), 0.1);
        let (d, _, _) = distance_capsule_capsule(&c1, &c2);
        assert!((d + 0.15).abs() < 1e-12);
    }

    #[test]
    fn a_capsule_moved_moves_no_point_further_than_its_displacement_bound() {
        let from = Capsule::new(DVec3::new(0.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0), 0.1);
        let to = Capsule::new(DVec3::new(0.0, 0.1, 0.0), DVec3::new(1.0, 0.3, 0.0), 0.12);
        let m = from.displacement_bound(&to);
        assert!((m - (0.3 + 0.02)).abs() < 1e-12, "{m}");
        for k in 0..=10 {
            let s = k as f64 / 10.0;
            let (p, q) = (from.a + (from.b - from.a) * s, to.a + (to.b - to.a) * s);
            assert!((p - q).length() <= m - 0.02 + 1e-12);
        }
        // The distance to any other capsule changes by at most the bound.
        for k in 0..200 {
            let t = k as f64;
            let other = Capsule::new(
                DVec3::new((t * 0.37).sin() * 2.0, (t * 0.71).cos() * 2.0, (t * 0.13).sin()),
                DVec3::new((t * 0.53).cos() * 2.0, (t * 0.29).sin() * 2.0, (t * 0.91).cos()),
                0.05 + 0.1 * (t * 0.17).sin().abs(),
            );
            let (d0, _, _) = distance_capsule_capsule(&from, &other);
            let (d1, _, _) = distance_capsule_capsule(&to, &other);
            assert!((d0 - d1).abs() <= m + 1e-12, "{d0} {d1} {m}");
        }
    }

    #[test]
    fn sphere_to_segment_end() {
        let c1 = Capsule::sphere(DVec3::new(3.0, 0.0, 0.0), 0.5);
        let c2 = Capsule::new(DVec3::ZERO, DVec3::X, 0.5);
        let (d, _, q) = distance_capsule_capsule(&c1, &c2);
        assert!((d - 1.0).abs() < 1e-12);
        assert!((q - DVec3::X).length() < 1e-12);
    }
}
