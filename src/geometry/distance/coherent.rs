//! The capsule query of a step that repeats it every step: a lower bound
//! on the distance of each robot element to each of the co-worker's body
//! parts is carried from one query to the next, less how far the element
//! and the body have moved since, so that only the elements, and within
//! them the parts, that may hold the minimum are measured again.
//!
//! Why it holds: a capsule whose endpoints move by at most δ (and whose
//! radius changes by at most |Δr|) moves every point of its surface by at
//! most δ + |Δr|, since its axis points are convex combinations of the
//! endpoints. The signed distance between two capsules thus changes by at
//! most the sum of the two motions, and an element's distance to the body
//! (the least over its parts) by at most its own motion plus the largest
//! part's. Summing each query's motions into odometers, a bound `lb`
//! found when the odometers read `o_e` and `o_b` is still a bound when
//! they read `o_e'` and `o_b'`: `lb − (o_e' − o_e) − (o_b' − o_b)`. So
//! each pair keeps `lb + o_e + o_b` as its key, and an element the least
//! of its parts' keys, and a bound now is a key less the odometers now.
//!
//! The answer is the minimum over every element and part, as
//! [`DistanceQuery::min_distance`] gives: an element, or a pair, is
//! skipped only when its bound (less a nanometre for rounding) is at
//! least the best distance found. Between pairs at exactly equal
//! distances the witness may differ from a query without the carried
//! bounds.

use super::{Best, DistanceQuery, GeometryLevel, Proximity};
use crate::geometry::{Capsule, RobotGeometry};
use crate::human::{BODY_PARTS, Body};
use crate::math::DAffine3;

/// Rounding slack of the carried bounds (m).
const SLACK: f64 = 1e-9;

/// What a step's queries carry from one to the next for the robot and
/// each co-worker (see the module documentation). A new one, or one
/// given other co-workers or another robot, measures every element once.
#[derive(Debug, Clone, Default)]
pub struct Coherence {
    /// Per element: its capsule at the last query (world frame).
    last: Vec<Capsule>,
    /// Per element: the motion of its capsule summed over queries (m).
    odometer: Vec<f64>,
    /// Per co-worker.
    bodies: Vec<BodyTrack>,
}

/// A co-worker's part of [`Coherence`].
#[derive(Debug, Clone)]
struct BodyTrack {
    /// The parts at the last query.
    last: [Capsule; BODY_PARTS],
    /// The largest part's motion per query, summed (m).
    odometer: f64,
    /// Per element and part: a lower bound on their distance when last
    /// measured, plus both odometers then (m).
    pair: Vec<[f64; BODY_PARTS]>,
    /// Per element: the least of its `pair` keys, which is the same for
    /// the element as a whole (m).
    key: Vec<f64>,
    /// The elements by bound at the last query, lowest first.
    order: Vec<usize>,
}

/// The most any surface point of any of the parts moved (m): at least
/// [`Capsule::displacement_bound`] of each, with one square root.
#[inline]
fn body_motion(from: &[Capsule; BODY_PARTS], to: &[Capsule; BODY_PARTS]) -> f64 {
    // Plain comparisons: the values are finite, and `f64::max`'s NaN rule
    // costs several instructions each.
    let (mut sq, mut dr) = (0.0f64, 0.0f64);
    for (f, t) in from.iter().zip(to) {
        let (da, db, r) = ((f.a - t.a).length_squared(), (f.b - t.b).length_squared(), (f.radius - t.radius).abs());
        sq = if da > sq { da } else { sq };
        sq = if db > sq { db } else { sq };
        dr = if r > dr { r } else { dr };
    }
    sq.sqrt() + dr
}

impl Coherence {
    /// Bring the odometers to the elements' and the bodies' poses now,
    /// starting over when the element or the co-worker count changed.
    fn advance(&mut self, world: &[Capsule], bodies: &[Body]) {
        if self.last.len() != world.len() || self.bodies.len() != bodies.len() {
            self.last = world.to_vec();
            self.odometer = vec![0.0; world.len()];
            self.bodies = bodies
                .iter()
                .map(|b| BodyTrack {
                    last: b.parts,
                    odometer: 0.0,
                    pair: vec![[f64::NEG_INFINITY; BODY_PARTS]; world.len()],
                    key: vec![f64::NEG_INFINITY; world.len()],
                    order: (0..world.len()).collect(),
                })
                .collect();
            return;
        }
        for ((last, now), odometer) in self.last.iter_mut().zip(world).zip(&mut self.odometer) {
            *odometer += last.displacement_bound(now);
            *last = *now;
        }
        for (track, body) in self.bodies.iter_mut().zip(bodies) {
            track.odometer += body_motion(&track.last, &body.parts);
            track.last = body.parts;
        }
    }
}

impl DistanceQuery {
    /// [`DistanceQuery::min_distance`] to each of `bodies`, for queries
    /// repeated every step, with what `coherence` carries from the last
    /// ones: `each(i, proximity)` for body `i`, in order. At the exact
    /// level it is `min_distance` to each, and `coherence` is reset.
    /// Afterwards [`DistanceQuery::placed`] holds the robot's elements at
    /// `link_poses`, at either level and with any number of bodies.
    pub fn min_distances_coherent(
        &mut self,
        geometry: &RobotGeometry,
        link_poses: &[DAffine3],
        bodies: &[Body],
        coherence: &mut Coherence,
        mut each: impl FnMut(usize, Proximity),
    ) {
        self.place_robot(geometry, link_poses);
        if self.level != GeometryLevel::Capsules {
            *coherence = Coherence::default();
            for (i, body) in bodies.iter().enumerate() {
                each(i, self.min_distance(geometry, link_poses, body));
            }
            return;
        }
        coherence.advance(&self.world, bodies);
        let n = self.world.len();
        for (b, body) in bodies.iter().enumerate() {
            let track = &mut coherence.bodies[b];
            for i in 0..n {
                self.bounds[i] = track.key[i] - coherence.odometer[i] - track.odometer - SLACK;
            }
            // Lowest bound first, until a bound reaches the best distance
            // (sorted from the last query's order, which is nearly so).
            super::sort_by_bounds(&mut track.order, &self.bounds);
            let mut best = Best::new();
            for k in 0..n {
                let i = track.order[k];
                if self.bounds[i] >= best.distance {
                    break;
                }
                let moved = coherence.odometer[i] + track.odometer;
                track.key[i] = self.capsule_element_carried(i, body, moved, &mut track.pair[i], &mut best);
            }
            each(b, best.finish(geometry, &self.world, body));
        }
    }

    /// [`DistanceQuery::capsule_element`] over the parts whose carried
    /// bound (`keys[j] − moved`, `moved` the two odometers' sum now) is
    /// below the best distance (the parts' spheres are not placed): each
    /// part measured gets the fresh lower
    /// bound on its distance, the bounding spheres' gap or the distance
    /// itself, as its new key. Returns the least key, the element's.
    #[inline]
    fn capsule_element_carried(
        &self,
        i: usize,
        body: &Body,
        moved: f64,
        keys: &mut [f64; BODY_PARTS],
        best: &mut Best,
    ) -> f64 {
        let w = &self.world[i];
        let (wc, wr) = self.spheres[i];
        let mut least = f64::INFINITY;
        for (j, (part, key)) in body.parts.iter().zip(keys.iter_mut()).enumerate() {
            let carried = *key - moved;
            if carried - SLACK >= best.distance {
                least = least.min(*key);
                continue;
            }
            // The part's bounding sphere, only for the parts that get here.
            let gap = (part.center() - wc).length() - wr - part.bounding_radius();
            if gap - SLACK >= best.distance {
                *key = gap.max(carried) + moved;
                least = least.min(*key);
                continue;
            }
            let (d, p, q) = super::distance_capsule_capsule(w, part);
            *key = d + moved;
            least = least.min(*key);
            if d < best.distance {
                *best = Best { distance: d, element: i, part: j, axis_robot: p, axis_human: q, ..Best::new() };
            }
        }
        least
    }
}

#[cfg(test)]
mod tests {
    /// The order by `(bound, index)` is the same from any starting
    /// permutation, ties included: what lets each co-worker's order start
    /// from the last step's.
    #[test]
    fn the_order_by_bounds_does_not_depend_on_where_it_starts() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(5);
        let mut next = || rng.random::<u64>();
        for n in [1usize, 2, 5, 14, 30] {
            for _ in 0..100 {
                // Few distinct values, so that ties are common.
                let bounds: Vec<f64> = (0..n).map(|_| (next() % 4) as f64 * 0.1).collect();
                let mut from_index: Vec<usize> = (0..n).collect();
                super::super::sort_by_bounds(&mut from_index, &bounds);
                let mut shuffled: Vec<usize> = (0..n).collect();
                for i in (1..n).rev() {
                    shuffled.swap(i, (next() % (i as u64 + 1)) as usize);
                }
                super::super::sort_by_bounds(&mut shuffled, &bounds);
                assert_eq!(shuffled, from_index);
                let mut expect: Vec<usize> = (0..n).collect();
                expect.sort_by(|a, b| bounds[*a].total_cmp(&bounds[*b]).then(a.cmp(b)));
                assert_eq!(from_index, expect);
            }
        }
    }
}
