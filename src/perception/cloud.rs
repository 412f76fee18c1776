//! Point clouds in the world frame, binned into a uniform grid, and the
//! robot's distance to them.
//!
//! A [`Cloud`] keeps its points sorted by grid cell. Each non-empty cell is
//! bounded by the sphere about its cube's centre, so a query prunes whole
//! cells by bounds: for a robot capsule at distance `dc` from a cell's
//! centre, every point of the cell lies between `dc − ρ − r` and
//! `dc + ρ − r` of the capsule's surface (ρ the cell's half-diagonal, r the
//! capsule's radius). The nearest point is searched only in cells whose
//! lower bound is below the best upper bound, and the result is the exact
//! minimum over the points (tested against brute force).

use crate::geometry::Capsule;
use crate::math::DVec3;

/// Default grid cell (m): about the size of a forearm's cross-section.
pub const CELL: f64 = 0.1;

#[derive(Debug, Clone, Copy, PartialEq)]
struct Cell {
    key: (i64, i64, i64),
    center: DVec3,
    start: u32,
    end: u32,
}

/// Scratch space of the nearest-point queries (no allocation per query
/// once grown).
#[derive(Debug, Clone, Default)]
pub struct NearScratch {
    bounds: Vec<f64>,
    upper: Vec<f64>,
    found: Vec<f64>,
    /// Capsules by their nearest chunk, and candidate cells by bound.
    order: Vec<(f64, usize)>,
    cells: Vec<(f64, u32)>,
}

/// Points (world frame, m) sorted into a uniform grid of cubes.
#[derive(Debug, Clone, PartialEq)]
pub struct Cloud {
    size: f64,
    points: Vec<DVec3>,
    cells: Vec<Cell>,
    /// The cells of each block of 2^[`BLOCK`] cells a side (contiguous in
    /// the cells' order), bounded by spheres: the first level of the
    /// nearest-point search.
    chunks: Vec<Chunk>,
}

/// Blocks are 2^BLOCK cells a side.
const BLOCK: u32 = 2;

/// The order cells are kept in: by block, then by cell, so that a block's
/// cells are one run.
fn order((x, y, z): (i64, i64, i64)) -> [i64; 6] {
    [x >> BLOCK, y >> BLOCK, z >> BLOCK, x, y, z]
}

/// The keys' [`order`] packed into 32-bit integers that sort the same way
/// (with each key's index): the block indices less their least over
/// `keys`, in as many bits as their spread needs, then the cell's place in
/// its block (`BLOCK` bits an axis). `None` when that needs more than 32
/// bits: a cloud more than about 2^(26/3) blocks (40 m) across.
fn packed_orders(keys: &[(i64, i64, i64)]) -> Option<Vec<(u32, u32)>> {
    let blocks = |k: &(i64, i64, i64)| [k.0 >> BLOCK, k.1 >> BLOCK, k.2 >> BLOCK];
    let (mut lo, mut hi) = ([i64::MAX; 3], [i64::MIN; 3]);
    for k in keys {
        for (axis, b) in blocks(k).into_iter().enumerate() {
            lo[axis] = lo[axis].min(b);
            hi[axis] = hi[axis].max(b);
        }
    }
    let bits = |axis: usize| (hi[axis].abs_diff(lo[axis])).checked_ilog2().map_or(0, |l| l + 1);
    let (bx, by, bz) = (bits(0), bits(1), bits(2));
    if bx + by + bz + 3 * BLOCK > 32 {
        return None;
    }
    let low = |v: i64| (v & ((1 << BLOCK) - 1)) as u32;
    Some(
        keys.iter()
            .enumerate()
            .map(|(i, k)| {
                let [x, y, z] = blocks(k);
                let block = |v: i64, axis: usize| v.abs_diff(lo[axis]) as u32;
                let packed = (((block(x, 0) << by | block(y, 1)) << bz | block(z, 2)) << (3 * BLOCK))
                    | (low(k.0) << (2 * BLOCK))
                    | (low(k.1) << BLOCK)
                    | low(k.2);
                (packed, i as u32)
            })
            .collect(),
    )
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Chunk {
    center: DVec3,
    /// Holds every point of its cells.
    radius: f64,
    first: u32,
    end: u32,
}

impl Default for Cloud {
    fn default() -> Self {
        Self { size: CELL, points: Vec::new(), cells: Vec::new(), chunks: Vec::new() }
    }
}

/// The nearest cloud point to one of a set of capsules.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearestPoint {
    /// Signed distance from the capsule's surface to the point (m;
    /// negative inside).
    pub distance: f64,
    /// Index of the capsule.
    pub capsule: usize,
    /// The point.
    pub point: DVec3,
    /// The capsule axis' point nearest it.
    pub axis: DVec3,
}

/// The point of the segment `a`–`b` nearest `p`.
#[inline]
pub(crate) fn segment_point(a: DVec3, b: DVec3, p: DVec3) -> DVec3 {
    let ab = b - a;
    let l2 = ab.length_squared();
    if l2 <= 0.0 {
        return a;
    }
    a + ab * ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
}

impl Cloud {
    /// The cloud of `points` in cubes of `size` (m, > 0).
    pub fn new(points: Vec<DVec3>, size: f64) -> Self {
        let mut cloud = Self { size, points, cells: Vec::new(), chunks: Vec::new() };
        cloud.index();
        cloud
    }

    /// The points, grouped by cell (cells by block of cells).
    pub fn points(&self) -> &[DVec3] {
        &self.points
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the cloud has no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Non-empty cells.
    pub fn cells(&self) -> usize {
        self.cells.len()
    }

    fn key(&self, p: DVec3) -> (i64, i64, i64) {
        // floor(v / size) without libm's `floor` (a call on baseline
        // x86-64): truncate, then step down for negative fractions
        // (saturating: `as` saturates, beyond ±9.2e17 m).
        let k = |v: f64| {
            let q = v / self.size;
            let t = q as i64;
            if (t as f64) > q { t.saturating_sub(1) } else { t }
        };
        (k(p.x), k(p.y), k(p.z))
    }

    /// Sort the points by cell (a stable sort: equal cells keep their
    /// order) and find the cells.
    fn index(&mut self) {
        let keys: Vec<(i64, i64, i64)> = self.points.iter().map(|p| self.key(*p)).collect();
        let permutation: Vec<u32> = match packed_orders(&keys) {
            // A stable radix sort: points of a cell keep their order.
            Some(mut packed) => {
                radsort::sort_by_key(&mut packed, |(key, _)| *key);
                packed.into_iter().map(|(_, i)| i).collect()
            }
            // A cloud too wide to pack (only absurd coordinates): compare
            // the keys themselves.
            None => {
                let mut permutation: Vec<u32> = (0..keys.len() as u32).collect();
                permutation.sort_by_key(|i| order(keys[*i as usize]));
                permutation
            }
        };
        let points: Vec<DVec3> = permutation.iter().map(|i| self.points[*i as usize]).collect();
        self.points = points;
        self.find_cells();
    }

    /// The cells of points already sorted by cell.
    fn find_cells(&mut self) {
        self.cells.clear();
        self.chunks.clear();
        let mut last: Option<(i64, i64, i64)> = None;
        for (i, p) in self.points.iter().enumerate() {
            let k = self.key(*p);
            if last != Some(k) {
                let c = DVec3::new(k.0 as f64 + 0.5, k.1 as f64 + 0.5, k.2 as f64 + 0.5) * self.size;
                self.cells.push(Cell { key: k, center: c, start: i as u32, end: i as u32 });
                last = Some(k);
            }
            if let Some(cell) = self.cells.last_mut() {
                cell.end = i as u32 + 1;
            }
        }
        self.find_chunks();
    }

    /// The blocks of the cells.
    fn find_chunks(&mut self) {
        let rho = self.half_diagonal();
        self.chunks.clear();
        let mut first = 0;
        while first < self.cells.len() {
            let block = &order(self.cells[first].key)[..3];
            let end = first + self.cells[first..].iter().take_while(|c| &order(c.key)[..3] == block).count();
            let run = &self.cells[first..end];
            let center = run.iter().map(|c| c.center).sum::<DVec3>() / run.len() as f64;
            let radius = run.iter().map(|c| (c.center - center).length()).fold(0.0, f64::max) + rho;
            self.chunks.push(Chunk { center, radius, first: first as u32, end: end as u32 });
            first = end;
        }
    }

    fn half_diagonal(&self) -> f64 {
        self.size * 3f64.sqrt() * 0.5
    }

    /// Remove every point within `margin` (m) of any of `capsules` (the
    /// robot's self-filter): returns how many were removed.
    pub fn remove_near(&mut self, capsules: &[Capsule], margin: f64) -> usize {
        self.remove_near_each(capsules, margin, |_| margin)
    }

    /// [`Cloud::remove_near`] with a margin per point, `margin_of(p)`, from
    /// 0 to `max_margin` (m): e.g. wider where a camera's depth noise is.
    pub fn remove_near_each(
        &mut self,
        capsules: &[Capsule],
        max_margin: f64,
        margin_of: impl Fn(DVec3) -> f64,
    ) -> usize {
        let rho = self.half_diagonal();
        let mut keep = vec![true; self.points.len()];
        let mut removed = 0;
        for c in capsules {
            let reach = c.radius + max_margin;
            for chunk in &self.chunks {
                if (chunk.center - segment_point(c.a, c.b, chunk.center)).length() - chunk.radius > reach {
                    continue;
                }
                for cell in &self.cells[chunk.first as usize..chunk.end as usize] {
                    let dc = (cell.center - segment_point(c.a, c.b, cell.center)).length();
                    if dc - rho > reach {
                        continue;
                    }
                    let range = cell.start as usize..cell.end as usize;
                    if dc + rho <= c.radius {
                        // The whole cell is inside the capsule.
                        for k in &mut keep[range] {
                            removed += usize::from(*k);
                            *k = false;
                        }
                        continue;
                    }
                    for (p, k) in self.points[range.clone()].iter().zip(&mut keep[range]) {
                        let reach = c.radius + margin_of(*p);
                        if *k && (*p - segment_point(c.a, c.b, *p)).length_squared() <= reach * reach {
                            *k = false;
                            removed += 1;
                        }
                    }
                }
            }
        }
        self.retain(&keep, removed)
    }

    /// Remove every point with fewer than `min_neighbors` other points
    /// within `radius` (m, at most the cell size): isolated returns, as
    /// depth noise leaves them, are not a body. Returns how many were
    /// removed.
    pub fn remove_isolated(&mut self, radius: f64, min_neighbors: usize) -> usize {
        if min_neighbors == 0 || self.points.is_empty() {
            return 0;
        }
        let radius = radius.min(self.size);
        let r2 = radius * radius;
        let mut keep = vec![true; self.points.len()];
        let mut removed = 0;
        let mut near: Vec<usize> = Vec::with_capacity(27);
        for (own, cell) in self.cells.iter().enumerate() {
            // The neighbouring cells, found when a point needs them: most
            // points have their neighbours in their own cell.
            let mut found = false;
            let range = cell.start as usize..cell.end as usize;
            for (i, (p, kept)) in self.points[range.clone()].iter().zip(&mut keep[range]).enumerate() {
                let (i, p) = (cell.start as usize + i, *p);
                let count_in = |c: &Cell, count: &mut usize| {
                    for (k, q) in self.points[c.start as usize..c.end as usize].iter().enumerate() {
                        if c.start as usize + k != i && (*q - p).length_squared() <= r2 {
                            *count += 1;
                            if *count >= min_neighbors {
                                return;
                            }
                        }
                    }
                };
                let mut count = 0;
                count_in(cell, &mut count);
                if count < min_neighbors && !found {
                    near.clear();
                    let (x, y, z) = cell.key;
                    for dx in -1..=1 {
                        for dy in -1..=1 {
                            for dz in -1..=1 {
                                let key = (x + dx, y + dy, z + dz);
                                if key != cell.key
                                    && let Ok(j) = self.cells.binary_search_by_key(&order(key), |c| order(c.key))
                                {
                                    near.push(j);
                                }
                            }
                        }
                    }
                    found = true;
                }
                if count < min_neighbors {
                    for &j in &near {
                        debug_assert_ne!(j, own);
                        count_in(&self.cells[j], &mut count);
                        if count >= min_neighbors {
                            break;
                        }
                    }
                }
                if count < min_neighbors {
                    *kept = false;
                    removed += 1;
                }
            }
        }
        self.retain(&keep, removed)
    }

    /// Keep the points `keep` says; they stay sorted by cell, and the
    /// cells are recounted without recomputing a key.
    fn retain(&mut self, keep: &[bool], removed: usize) -> usize {
        if removed == 0 {
            return 0;
        }
        let mut i = 0;
        self.points.retain(|_| {
            i += 1;
            keep[i - 1]
        });
        let mut start = 0u32;
        self.cells.retain_mut(|cell| {
            let kept = keep[cell.start as usize..cell.end as usize].iter().filter(|k| **k).count() as u32;
            (cell.start, cell.end) = (start, start + kept);
            start += kept;
            kept > 0
        });
        self.find_chunks();
        removed
    }

    /// Remove every point for which `drop` says so.
    pub fn remove_where(&mut self, drop: impl Fn(DVec3) -> bool) -> usize {
        let keep: Vec<bool> = self.points.iter().map(|p| !drop(*p)).collect();
        let removed = keep.iter().filter(|k| !**k).count();
        self.retain(&keep, removed)
    }

    /// Add the points of `other` (same cell size).
    pub fn extend(&mut self, other: &Cloud) {
        self.points.extend_from_slice(&other.points);
        self.index();
    }

    /// The nearest point to any of `capsules`, each capsule's surface
    /// measured; `None` for an empty cloud or no capsules. The result is a
    /// pure function of the points and capsules: of equal distances, the
    /// one found first is kept, capsules taken by their lower bound (then
    /// index), cells by theirs (then order), points in cell order.
    pub fn nearest(&self, capsules: &[Capsule], scratch: &mut NearScratch) -> Option<NearestPoint> {
        let mut best = [None];
        self.nearest_each(capsules, |_| 0, f64::INFINITY, scratch, &mut best);
        best[0]
    }

    /// The nearest point to each group of `capsules` (capsule i in group
    /// `group(i)`, which must be below `best.len()`), only where nearer
    /// than `cutoff` (m): `best[g]` is `None` when nothing is.
    pub fn nearest_each(
        &self,
        capsules: &[Capsule],
        group: impl Fn(usize) -> usize,
        cutoff: f64,
        scratch: &mut NearScratch,
        best: &mut [Option<NearestPoint>],
    ) {
        let NearScratch { bounds, upper, found, order, cells } = scratch;
        best.iter_mut().for_each(|b| *b = None);
        if self.cells.is_empty() {
            return;
        }
        let rho = self.half_diagonal();
        let n = self.chunks.len();
        bounds.clear();
        bounds.resize(capsules.len() * n, 0.0);
        // Per group, the best upper bound (a distance some point is within):
        // first from the chunks' spheres.
        upper.clear();
        upper.resize(best.len(), cutoff);
        order.clear();
        for (i, c) in capsules.iter().enumerate() {
            let g = group(i);
            let mut nearest = f64::INFINITY;
            for (q, chunk) in self.chunks.iter().enumerate() {
                let dc = (chunk.center - segment_point(c.a, c.b, chunk.center)).length();
                bounds[i * n + q] = dc - chunk.radius - c.radius;
                nearest = nearest.min(bounds[i * n + q]);
                upper[g] = upper[g].min(dc + chunk.radius - c.radius);
            }
            order.push((nearest, i));
        }
        // Nearest capsules first, and in each the cells by their bound, so
        // that the best distance found prunes early. (Sorted from index
        // order every time: the result is a pure function of the input.)
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        found.clear();
        found.resize(best.len(), f64::INFINITY);
        for &(_, i) in order.iter() {
            let (c, g) = (&capsules[i], group(i));
            cells.clear();
            for (q, chunk) in self.chunks.iter().enumerate() {
                if bounds[i * n + q] > upper[g].min(found[g]) {
                    continue;
                }
                for j in chunk.first..chunk.end {
                    let cell = &self.cells[j as usize];
                    let dc = (cell.center - segment_point(c.a, c.b, cell.center)).length();
                    let lb = dc - rho - c.radius;
                    upper[g] = upper[g].min(dc + rho - c.radius);
                    if lb <= upper[g] && lb < found[g] {
                        cells.push((lb, j));
                    }
                }
            }
            cells.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for &(lb, j) in cells.iter() {
                if lb > upper[g] || lb >= found[g] {
                    break;
                }
                let cell = &self.cells[j as usize];
                for p in &self.points[cell.start as usize..cell.end as usize] {
                    let axis = segment_point(c.a, c.b, *p);
                    let d = (*p - axis).length() - c.radius;
                    if d < found[g] && d < cutoff {
                        found[g] = d;
                        best[g] = Some(NearestPoint { distance: d, capsule: i, point: *p, axis });
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud_and_capsules() -> (Vec<DVec3>, Vec<Capsule>) {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let points: Vec<DVec3> =
            (0..3000).map(|_| DVec3::new(1.5 + next() * 0.6, -0.3 + next() * 0.6, next() * 1.8)).collect();
        let capsules = vec![
            Capsule::new(DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.0, 0.0, 0.8), 0.3),
            Capsule::new(DVec3::new(0.0, 0.0, 0.8), DVec3::new(1.1, 0.1, 1.4), 0.15),
            Capsule::new(DVec3::new(1.1, 0.1, 1.4), DVec3::new(1.4, 0.0, 1.2), 0.08),
        ];
        (points, capsules)
    }

    #[test]
    fn the_nearest_point_is_the_brute_force_minimum() {
        let (points, capsules) = cloud_and_capsules();
        let brute = points
            .iter()
            .flat_map(|p| capsules.iter().map(move |c| (*p - segment_point(c.a, c.b, *p)).length() - c.radius))
            .fold(f64::INFINITY, f64::min);
        for size in [0.05, 0.1, 0.4] {
            let cloud = Cloud::new(points.clone(), size);
            let near = cloud.nearest(&capsules, &mut NearScratch::default()).unwrap();
            assert_eq!(near.distance, brute, "cell {size}");
            assert_eq!(near.capsule, 2);
        }
        assert!(Cloud::default().nearest(&capsules, &mut NearScratch::default()).is_none());
    }

    #[test]
    fn each_group_gets_its_own_nearest_within_the_cutoff() {
        let (points, capsules) = cloud_and_capsules();
        let cloud = Cloud::new(points.clone(), CELL);
        let mut best = [None; 2];
        // Group 0: the column; group 1: the arm and the tool.
        cloud.nearest_each(&capsules, |i| usize::from(i > 0), 10.0, &mut NearScratch::default(), &mut best);
        let column = points.iter().map(|p| (*p - segment_point(capsules[0].a, capsules[0].b, *p)).length() - 0.3);
        assert_eq!(best[0].unwrap().distance, column.fold(f64::INFINITY, f64::min));
        assert_eq!(best[1].unwrap().capsule, 2);
        cloud.nearest_each(&capsules, |i| usize::from(i > 0), 0.5, &mut NearScratch::default(), &mut best);
        assert!(best[0].is_none(), "the column is farther than 0.5 m");
    }

    #[test]
    fn isolated_points_go_and_clusters_stay() {
        // A 5 cm grid of 2 cm spacing (every point has neighbours) and three
        // lone points.
        let mut points: Vec<DVec3> =
            (0..3).flat_map(|i| (0..3).map(move |j| DVec3::new(1.0 + 0.02 * i as f64, 0.02 * j as f64, 1.0))).collect();
        points.extend([DVec3::new(3.0, 0.0, 0.0), DVec3::new(3.0, 0.04, 0.0), DVec3::new(-1.0, 2.0, 0.5)]);
        let mut cloud = Cloud::new(points, CELL);
        assert_eq!(cloud.remove_isolated(0.03, 2), 3, "the pair 4 cm apart has one neighbour each");
        assert_eq!(cloud.len(), 9);
        assert!(cloud.points().iter().all(|p| p.x < 2.0 && p.x > 0.0));
        assert_eq!(cloud.remove_isolated(0.03, 0), 0, "0 disables it");
    }

    /// A deterministic stream in [0, 1).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut x = seed;
        move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn the_isolated_points_are_those_brute_force_finds() {
        // Sparse enough that many points lack neighbours, across many cells
        // and blocks (negative coordinates included).
        let mut next = uniform(0x2545_f491_4f6c_dd1d);
        let points: Vec<DVec3> =
            (0..1500).map(|_| DVec3::new(next() - 0.3, next() * 0.8 - 0.4, next() * 0.6 + 0.2)).collect();
        let (radius, min) = (0.05, 3);
        let expected: Vec<DVec3> = points
            .iter()
            .enumerate()
            .filter(|(i, p)| {
                points
                    .iter()
                    .enumerate()
                    .filter(|(j, q)| j != i && (**q - **p).length_squared() <= radius * radius)
                    .count()
                    >= min
            })
            .map(|(_, p)| *p)
            .collect();
        let mut cloud = Cloud::new(points.clone(), CELL);
        let removed = cloud.remove_isolated(radius, min);
        assert!(removed > 100 && removed < 1400, "a test with both outcomes ({removed})");
        let mut kept = cloud.points().to_vec();
        let mut expected = expected;
        let by = |a: &DVec3, b: &DVec3| a.to_array().partial_cmp(&b.to_array()).unwrap();
        kept.sort_by(by);
        expected.sort_by(by);
        assert_eq!(kept, expected);
    }

    #[test]
    fn the_packed_cell_order_sorts_as_the_keys_do() {
        let mut next = uniform(0x9e37_79b9_7f4a_7c15);
        let mut keys: Vec<(i64, i64, i64)> = (0..400)
            .map(|_| {
                let mut k = || (next() * 80.0 - 40.0) as i64;
                (k(), k(), k())
            })
            .collect();
        keys.extend([(0, 0, 0), (-1, -1, -1), (3, 4, -4), (39, -40, 7)]);
        let packed = packed_orders(&keys).expect("20 blocks a side pack");
        for (a, pa) in keys.iter().zip(&packed) {
            for (b, pb) in keys.iter().zip(&packed) {
                assert_eq!(pa.0.cmp(&pb.0), order(*a).cmp(&order(*b)), "{a:?} {b:?}");
            }
        }
        assert!(packed_orders(&[(0, 0, 0), (1 << 12, 1 << 12, 1 << 12)]).is_none(), "too wide to pack");
        assert!(packed_orders(&[(i64::MIN, 0, 0), (i64::MAX, 0, 0)]).is_none());
        // Such clouds still sort, by the keys themselves.
        let far = Cloud::new(vec![DVec3::new(1e300, 0.0, 0.0), DVec3::ZERO, DVec3::new(-1e300, 0.0, 0.0)], CELL);
        assert_eq!(far.points()[0].x, -1e300);
        assert_eq!(far.cells(), 3);
        // Equal cells keep their points' order (the sort is stable).
        let pair = Cloud::new(vec![DVec3::new(0.05, 0.0, 0.0), DVec3::new(0.01, 0.0, 0.0)], CELL);
        assert_eq!(pair.points()[0].x, 0.05);
    }

    #[test]
    fn the_self_filter_removes_exactly_the_points_within_the_margin() {
        let (points, capsules) = cloud_and_capsules();
        let mut cloud = Cloud::new(points.clone(), CELL);
        let removed = cloud.remove_near(&capsules[2..], 0.2);
        let near = |p: &DVec3| (*p - segment_point(capsules[2].a, capsules[2].b, *p)).length() <= 0.28;
        assert_eq!(removed, points.iter().filter(|p| near(p)).count());
        assert!(removed > 0);
        assert!(cloud.points().iter().all(|p| !near(p)));
        assert_eq!(cloud.len(), points.len() - removed);
    }
}
