//! Exact distance from a segment (a capsule's axis) to a triangle mesh, by
//! branch and bound over a tree of oriented boxes.
//!
//! All points are in the mesh's own frame (m). The distance is the
//! Euclidean distance between the segment and the nearest triangle,
//! computed in closed form per triangle (the segment's end points against
//! the triangle, the segment against the triangle's edges, and the
//! segment through the triangle), so it is the distance to the triangles as
//! given, not an approximation. A capsule's surface distance is this minus
//! its radius.
//!
//! The tree's nodes are oriented bounding boxes: each node's axes are the
//! principal axes of its triangles' vertices (or the mesh frame's, when
//! that box is smaller). On a curved surface an oriented box is thin
//! (its thickness is the surface's sagitta over the node), so its distance
//! to the segment is close to the triangles' own. Measured on a real arm
//! (BENCHMARKS.md, issue 25), the same tree with axis-aligned boxes was
//! 15–35 % slower. A node's bound is the exact segment–box distance (a
//! convex piecewise quadratic, minimised in closed form), after a cheaper
//! bounding-sphere test.

use crate::math::{DMat3, DVec3};

use super::capsule::closest_points_segment_segment;

/// Triangles per leaf. Measured on a 41 000-triangle arm (the
/// `distance/xarm7_*` benches): 2 and 4 within noise of each other, 8 up
/// to 25 % slower.
const LEAF: usize = 4;

/// Slack (m) added to every pruning bound, so that rounding in a bound can
/// never prune a triangle that would have won: the result is the minimum
/// over every triangle whatever the search visited first.
pub(crate) const PRUNE_SLACK: f64 = 1e-9;

/// The nearest triangle to a capsule (a segment and a radius).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshHit {
    /// Distance between the segment and the triangle (m, ≥ 0).
    pub distance: f64,
    /// The capsule's surface distance: `distance` less the radius (m,
    /// negative when the capsule overlaps the triangle). Hits are ranked
    /// by this value, so that two triangles whose segment distances differ
    /// by less than its rounding rank as their caller ranks them.
    pub surface: f64,
    /// Index of the triangle in the mesh.
    pub triangle: u32,
    /// The closest point of the triangle (mesh frame, m).
    pub on_mesh: DVec3,
    /// The closest point of the segment (mesh frame, m).
    pub on_segment: DVec3,
}

impl MeshHit {
    /// Whether `self` beats `other`: nearer, or as near with a lower
    /// triangle index (so ties resolve the same way whatever the order).
    #[inline]
    fn beats(&self, other: &Option<MeshHit>) -> bool {
        match other {
            None => true,
            Some(o) => self.surface < o.surface || (self.surface == o.surface && self.triangle < o.triangle),
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Node {
    /// Box centre (mesh frame, m).
    center: DVec3,
    /// Box axes as the matrix's rows: `axes * (p − center)` is `p` in the
    /// box frame.
    axes: DMat3,
    /// Half extents along the box axes (m).
    half: DVec3,
    /// Radius of the sphere around the box (m).
    radius: f64,
    /// Leaf: first triangle in [`MeshTree::triangles`]; inner: first child
    /// (the second is `first + 1`).
    first: u32,
    /// Triangles of a leaf; 0 for an inner node.
    count: u32,
}

/// An oriented-box tree over a triangle mesh's triangles.
#[derive(Debug, Clone)]
pub struct MeshTree {
    nodes: Vec<Node>,
    /// Triangle vertices in leaf order (mesh frame, m).
    triangles: Vec<[DVec3; 3]>,
    /// Each leaf-ordered triangle's index in the mesh.
    ids: Vec<u32>,
    /// Each mesh triangle's place in leaf order (the inverse of `ids`).
    rank: Vec<u32>,
}

impl MeshTree {
    /// The tree of a mesh given as vertices (m) and triangles (vertex
    /// indices, each below `vertices.len()`). `None` without triangles.
    pub fn new(vertices: &[DVec3], triangles: &[[u32; 3]]) -> Option<Self> {
        if triangles.is_empty() {
            return None;
        }
        let tris: Vec<[DVec3; 3]> = triangles
            .iter()
            .map(|t| [vertices[t[0] as usize], vertices[t[1] as usize], vertices[t[2] as usize]])
            .collect();
        let mut order: Vec<u32> = (0..tris.len() as u32).collect();
        let mut nodes = vec![fit(&tris, &order)];
        // Breadth-first, so that a node's two children are adjacent.
        let mut queue = std::collections::VecDeque::from([(0usize, 0usize, order.len())]);
        while let Some((node, lo, hi)) = queue.pop_front() {
            if hi - lo <= LEAF {
                nodes[node].first = lo as u32;
                nodes[node].count = (hi - lo) as u32;
                continue;
            }
            // Split at the median of the centroids along the box's longest
            // axis.
            let n = nodes[node];
            let k = if n.half.x >= n.half.y && n.half.x >= n.half.z {
                0
            } else if n.half.y >= n.half.z {
                1
            } else {
                2
            };
            let axis = n.axes.row(k);
            let key = |i: &u32| {
                let t = &tris[*i as usize];
                (t[0] + t[1] + t[2]).dot(axis)
            };
            let mid = lo + (hi - lo) / 2;
            order[lo..hi].select_nth_unstable_by(mid - lo, |a, b| key(a).total_cmp(&key(b)).then(a.cmp(b)));
            let first = nodes.len();
            nodes[node].first = first as u32;
            nodes.push(fit(&tris, &order[lo..mid]));
            nodes.push(fit(&tris, &order[mid..hi]));
            queue.push_back((first, lo, mid));
            queue.push_back((first + 1, mid, hi));
        }
        let triangles = order.iter().map(|i| tris[*i as usize]).collect();
        let mut rank = vec![0; order.len()];
        for (k, i) in order.iter().enumerate() {
            rank[*i as usize] = k as u32;
        }
        Some(Self { nodes, triangles, ids: order, rank })
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// Whether the tree holds no triangle (never: [`MeshTree::new`] refuses
    /// an empty mesh).
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The nearest triangle to the capsule of axis `a`–`b` (mesh frame)
    /// and `radius` (m), among those whose surface distance is at most
    /// `limit` (m); `None` when none is. Ties go to the lower triangle
    /// index.
    pub fn nearest(&self, a: DVec3, b: DVec3, radius: f64, limit: f64) -> Option<MeshHit> {
        let mut best: Option<MeshHit> = None;
        // The bound on the segment distance.
        let mut bound = limit + radius;
        // Depth-first: the stack holds at most one entry per level plus
        // one, and median splits keep the depth below 32 for any u32 count.
        let mut stack: [(u32, f64); 64] = [(0, 0.0); 64];
        let root = segment_node(a, b, &self.nodes[0], bound + PRUNE_SLACK);
        if root > bound + PRUNE_SLACK {
            return None;
        }
        stack[0] = (0, root);
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (index, lb) = stack[top];
            if lb > bound + PRUNE_SLACK {
                continue;
            }
            let node = &self.nodes[index as usize];
            if node.count > 0 {
                let (lo, hi) = (node.first as usize, (node.first + node.count) as usize);
                for (tri, id) in self.triangles[lo..hi].iter().zip(&self.ids[lo..hi]) {
                    let (d2, on_segment, on_mesh) = segment_triangle(a, b, tri);
                    let distance = d2.sqrt();
                    let hit = MeshHit { distance, surface: distance - radius, triangle: *id, on_mesh, on_segment };
                    if hit.surface <= limit && hit.beats(&best) {
                        bound = bound.min(distance);
                        best = Some(hit);
                    }
                }
                continue;
            }
            let c = node.first;
            let cut = bound + PRUNE_SLACK;
            let l0 = segment_node(a, b, &self.nodes[c as usize], cut);
            let l1 = segment_node(a, b, &self.nodes[c as usize + 1], cut);
            // Push the farther first, so the nearer is searched first.
            let (near, far) = if l0 <= l1 { ((c, l0), (c + 1, l1)) } else { ((c + 1, l1), (c, l0)) };
            for (child, lb) in [far, near] {
                if lb <= cut {
                    stack[top] = (child, lb);
                    top += 1;
                }
            }
        }
        best
    }

    /// The capsule's distance to one triangle (by its mesh index), as
    /// [`MeshTree::nearest`] would report it.
    pub fn to_triangle(&self, a: DVec3, b: DVec3, radius: f64, triangle: u32) -> Option<MeshHit> {
        let k = *self.rank.get(triangle as usize)? as usize;
        let (d2, on_segment, on_mesh) = segment_triangle(a, b, &self.triangles[k]);
        let distance = d2.sqrt();
        Some(MeshHit { distance, surface: distance - radius, triangle, on_mesh, on_segment })
    }
}

/// The oriented box around the triangles `order` (indices into `tris`).
fn fit(tris: &[[DVec3; 3]], order: &[u32]) -> Node {
    let points = || order.iter().flat_map(|i| tris[*i as usize].iter().copied());
    let n = (order.len() * 3) as f64;
    let mean = points().sum::<DVec3>() / n;
    let mut cov = nalgebra::Matrix3::<f64>::zeros();
    for p in points() {
        let d = nalgebra::Vector3::new(p.x - mean.x, p.y - mean.y, p.z - mean.z);
        cov += d * d.transpose();
    }
    let eigen = cov.symmetric_eigen();
    let e = eigen.eigenvectors;
    let pca = DMat3::from_cols(
        DVec3::new(e[(0, 0)], e[(1, 0)], e[(2, 0)]),
        DVec3::new(e[(0, 1)], e[(1, 1)], e[(2, 1)]),
        DVec3::new(e[(0, 2)], e[(1, 2)], e[(2, 2)]),
    )
    .transpose();
    let boxed = |axes: DMat3| {
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for p in points() {
            let q = axes * p;
            lo = lo.min(q);
            hi = hi.max(q);
        }
        (axes, lo, hi)
    };
    let volume = |(_, lo, hi): &(DMat3, DVec3, DVec3)| {
        let e = *hi - *lo;
        // The surface area breaks ties between flat boxes (volume 0).
        e.x * e.y * e.z + 1e-3 * (e.x * e.y + e.y * e.z + e.z * e.x)
    };
    let oriented = boxed(pca);
    let aligned = boxed(DMat3::IDENTITY);
    let (axes, lo, hi) = if pca.is_finite() && volume(&oriented) < volume(&aligned) { oriented } else { aligned };
    // A hair of margin against rounding, so the box truly encloses.
    let half = (hi - lo) * 0.5 + DVec3::splat(1e-12);
    let center = axes.transpose() * ((lo + hi) * 0.5);
    Node { center, axes, half, radius: half.length(), first: 0, count: 0 }
}

/// A lower bound of the distance between the segment `a`–`b` and the
/// node's box: the exact distance, or (cheaply) the sphere's when that
/// already exceeds `cut`.
#[inline]
fn segment_node(a: DVec3, b: DVec3, node: &Node, cut: f64) -> f64 {
    let sphere = point_segment(node.center, a, b) - node.radius;
    if sphere > cut {
        return sphere;
    }
    let p = node.axes * (a - node.center);
    let d = node.axes * (b - a);
    segment_box_sq(p, d, node.half).sqrt()
}

/// Distance from a point to a segment.
#[inline]
fn point_segment(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let l2 = ab.length_squared();
    let t = if l2 > 0.0 { ((p - a).dot(ab) / l2).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).length()
}

/// Squared distance between the segment `p + t·d`, t ∈ [0, 1], and the box
/// `[−h, h]` (box frame). The squared distance along the segment is convex
/// and quadratic between the parameters where the segment crosses a face
/// plane; it is minimised in closed form on each such piece.
pub(crate) fn segment_box_sq(p: DVec3, d: DVec3, h: DVec3) -> f64 {
    let mut ts = [0.0f64; 8];
    ts[1] = 1.0;
    let mut n = 2;
    for k in 0..3 {
        if d[k] != 0.0 {
            for s in [-h[k], h[k]] {
                let t = (s - p[k]) / d[k];
                if t > 0.0 && t < 1.0 {
                    ts[n] = t;
                    n += 1;
                }
            }
        }
    }
    let ts = &mut ts[..n];
    ts.sort_unstable_by(f64::total_cmp);
    let excess = |t: f64| {
        let x = p + d * t;
        (x.abs() - h).max(DVec3::ZERO).length_squared()
    };
    let mut best = f64::INFINITY;
    for w in ts.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        let tm = 0.5 * (t0 + t1);
        let (mut qa, mut qb) = (0.0, 0.0);
        for k in 0..3 {
            let x = p[k] + d[k] * tm;
            let face = if x > h[k] {
                h[k]
            } else if x < -h[k] {
                -h[k]
            } else {
                continue;
            };
            qa += d[k] * d[k];
            qb += d[k] * (p[k] - face);
        }
        let t = if qa > 0.0 { (-qb / qa).clamp(t0, t1) } else { t0 };
        best = best.min(excess(t));
        if best == 0.0 {
            break;
        }
    }
    best
}

/// Closest points between the segment `a`–`b` and a triangle:
/// (squared distance, point on the segment, point on the triangle).
#[inline]
pub(crate) fn segment_triangle(a: DVec3, b: DVec3, t: &[DVec3; 3]) -> (f64, DVec3, DVec3) {
    if let Some(p) = segment_through_triangle(a, b, t) {
        return (0.0, p, p);
    }
    // Apart, the closest pair has an end point of the segment or a point
    // of an edge of the triangle.
    let mut best = {
        let q = closest_on_triangle(a, t);
        ((a - q).length_squared(), a, q)
    };
    let mut consider = |p: DVec3, q: DVec3| {
        let d2 = (p - q).length_squared();
        if d2 < best.0 {
            best = (d2, p, q);
        }
    };
    consider(b, closest_on_triangle(b, t));
    for k in 0..3 {
        let (p, q) = closest_points_segment_segment(a, b, t[k], t[(k + 1) % 3]);
        consider(p, q);
    }
    best
}

/// Where the segment crosses the triangle, if it does (Möller–Trumbore).
#[inline]
fn segment_through_triangle(a: DVec3, b: DVec3, t: &[DVec3; 3]) -> Option<DVec3> {
    let d = b - a;
    let e1 = t[1] - t[0];
    let e2 = t[2] - t[0];
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-300 {
        return None;
    }
    let inv = 1.0 / det;
    let s = a - t[0];
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let s = e2.dot(q) * inv;
    (0.0..=1.0).contains(&s).then(|| a + d * s)
}

/// The point of a triangle closest to `p` (Ericson, Real-Time Collision
/// Detection, 5.1.5), by the Voronoi region `p` lies in.
#[inline]
fn closest_on_triangle(p: DVec3, t: &[DVec3; 3]) -> DVec3 {
    let (a, b, c) = (t[0], t[1], t[2]);
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = va + vb + vc;
    if denom.abs() < 1e-300 {
        // A sliver: its nearest point is on an edge.
        return [(a, b), (b, c), (c, a)]
            .into_iter()
            .map(|(u, w)| closest_points_segment_segment(u, w, p, p).0)
            .min_by(|x, y| (*x - p).length_squared().total_cmp(&(*y - p).length_squared()))
            .unwrap_or(a);
    }
    let v = vb / denom;
    let w = vc / denom;
    a + ab * v + ac * w
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic pseudo-random stream in [−1, 1).
    fn stream(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    fn v3(r: &mut impl FnMut() -> f64) -> DVec3 {
        DVec3::new(r(), r(), r())
    }

    /// Dense sampling of the segment against the triangle: an upper bound
    /// within the sample spacing.
    fn sampled(a: DVec3, b: DVec3, t: &[DVec3; 3]) -> f64 {
        let n = 120;
        let mut best = f64::INFINITY;
        for i in 0..=n {
            let p = a + (b - a) * (i as f64 / n as f64);
            for j in 0..=n {
                for k in 0..=(n - j) {
                    let (u, v) = (j as f64 / n as f64, k as f64 / n as f64);
                    let q = t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v;
                    best = best.min((p - q).length());
                }
            }
        }
        best
    }

    #[test]
    fn segment_triangle_matches_parry_and_sampling() {
        use parry3d_f64::query;
        use parry3d_f64::shape::{Segment, Triangle};
        let mut r = stream(7);
        for case in 0..400 {
            let t = [v3(&mut r), v3(&mut r), v3(&mut r)];
            let (a, b) = (v3(&mut r) * 1.5, v3(&mut r) * 1.5);
            let (d2, p, q) = segment_triangle(a, b, &t);
            let d = d2.sqrt();
            let parry = query::distance(
                &Default::default(),
                &Triangle::new(t[0], t[1], t[2]),
                &Default::default(),
                &Segment::new(a, b),
            )
            .unwrap()
            .distance;
            assert!((d - parry).abs() < 1e-9, "case {case}: {d} against parry's {parry}");
            assert!(((p - q).length() - d).abs() < 1e-12, "case {case}: the witnesses are {d} apart");
            if case < 12 {
                let s = sampled(a, b, &t);
                assert!(d <= s + 1e-12 && s - d < 0.05, "case {case}: {d} against sampled {s}");
            }
        }
    }

    #[test]
    fn a_segment_through_a_triangle_touches_it() {
        let t = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let (d2, p, _) = segment_triangle(DVec3::new(0.2, 0.2, -1.0), DVec3::new(0.2, 0.2, 1.0), &t);
        assert_eq!(d2, 0.0);
        assert!((p - DVec3::new(0.2, 0.2, 0.0)).length() < 1e-15);
    }

    #[test]
    fn segment_box_distance_matches_sampling() {
        let mut r = stream(11);
        for case in 0..300 {
            let h = DVec3::new(r().abs(), r().abs(), r().abs()) * 0.5;
            let p = v3(&mut r) * 2.0;
            let d = v3(&mut r) * 2.0;
            let exact = segment_box_sq(p, d, h).sqrt();
            let n = 4000;
            let sampled = (0..=n)
                .map(|i| {
                    let x = p + d * (i as f64 / n as f64);
                    (x.abs() - h).max(DVec3::ZERO).length()
                })
                .fold(f64::INFINITY, f64::min);
            assert!(exact <= sampled + 1e-12, "case {case}: {exact} above the sampled {sampled}");
            assert!(sampled - exact < 2e-3, "case {case}: {exact} far below the sampled {sampled}");
        }
    }

    #[test]
    fn the_tree_finds_the_brute_force_nearest_triangle() {
        // A bumpy sphere of 2 000 triangles.
        let (rings, sectors) = (25usize, 40usize);
        let mut vertices = Vec::new();
        for i in 0..=rings {
            let th = std::f64::consts::PI * i as f64 / rings as f64;
            for j in 0..sectors {
                let ph = std::f64::consts::TAU * j as f64 / sectors as f64;
                let rad = 0.3 + 0.02 * (5.0 * ph).sin() * (3.0 * th).cos();
                vertices.push(DVec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()) * rad);
            }
        }
        let mut triangles = Vec::new();
        for i in 0..rings {
            for j in 0..sectors {
                let k = |i: usize, j: usize| (i * sectors + j % sectors) as u32;
                triangles.push([k(i, j), k(i + 1, j), k(i + 1, j + 1)]);
                triangles.push([k(i, j), k(i + 1, j + 1), k(i, j + 1)]);
            }
        }
        let tree = MeshTree::new(&vertices, &triangles).unwrap();
        assert_eq!(tree.len(), triangles.len());
        let mut r = stream(3);
        for case in 0..200 {
            let scale = [0.2, 0.5, 1.5, 4.0][case % 4];
            let (a, b) = (v3(&mut r) * scale, v3(&mut r) * scale);
            let brute = triangles
                .iter()
                .enumerate()
                .map(|(i, t)| {
                    let t = [vertices[t[0] as usize], vertices[t[1] as usize], vertices[t[2] as usize]];
                    (segment_triangle(a, b, &t).0.sqrt(), i as u32)
                })
                .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)))
                .unwrap();
            let hit = tree.nearest(a, b, 0.0, f64::INFINITY).unwrap();
            assert_eq!((hit.distance, hit.triangle), brute, "case {case}");
            // With a bound below the answer nothing is found; at it, the same.
            assert_eq!(tree.nearest(a, b, 0.0, brute.0 - 1e-6), None, "case {case}");
            assert_eq!(tree.nearest(a, b, 0.0, brute.0).map(|h| h.triangle), Some(brute.1), "case {case}");
            assert_eq!(tree.to_triangle(a, b, 0.0, brute.1), Some(hit));
            // A radius shifts the surface distance (ranked after rounding:
            // the lowest triangle of those equally near).
            let fat = tree.nearest(a, b, 0.05, f64::INFINITY).unwrap();
            assert_eq!(fat.surface, hit.distance - 0.05, "case {case}");
            assert!(fat.triangle <= hit.triangle, "case {case}");
        }
    }
}
