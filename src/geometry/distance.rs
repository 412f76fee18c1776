//! Minimum distance between the robot and the co-worker, with witness
//! points.
//!
//! Sign convention: the distance is **signed**: positive when the surfaces
//! are apart, zero at contact, negative by the penetration depth when they
//! overlap. It is never NaN. The repulsion direction `S` is a unit vector
//! pointing from the co-worker towards the robot (the paper's
//! `(P_r − P_o)/|P_r − P_o|` while apart, kept consistent when overlapping).

use parry3d_f64::query::{self, ClosestPoints};
use parry3d_f64::shape::Capsule as ParryCapsule;

use super::capsule::{Capsule, distance_capsule_capsule};
use super::mesh_tree::{MeshHit, MeshTree, PRUNE_SLACK};
use super::shapes::RobotGeometry;
use crate::human::{BODY_PARTS, Body, BodyPart};
use crate::math::{DAffine3, DVec3, ParryPose, to_parry};
use crate::robot::LinkId;

mod coherent;
pub use coherent::Coherence;

/// Which robot geometry the distance is computed on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GeometryLevel {
    /// Enclosing capsules, one per collision element (fast; the distance is
    /// a lower bound of the exact one).
    #[default]
    Capsules,
    /// The collision elements themselves (meshes as triangle meshes).
    Exact,
}

/// The closest pair of points between robot and co-worker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proximity {
    /// Signed surface distance d_min (m).
    pub distance: f64,
    /// P_r: the robot point closest to the co-worker (world, m).
    pub robot_point: DVec3,
    /// P_o: the co-worker point closest to the robot (world, m).
    pub human_point: DVec3,
    /// S: unit repulsion direction, from the co-worker towards the robot.
    pub direction: DVec3,
    /// The robot link that holds P_r.
    pub link: LinkId,
    /// The body part that holds P_o; `None` when P_o is a point of a
    /// perceived cloud (a depth camera does not know which part it saw).
    pub part: Option<BodyPart>,
    /// Index of the robot collision element (into
    /// [`RobotGeometry::elements`]).
    pub element: usize,
}

/// Reusable scratch space for distance queries (no allocation per query).
#[derive(Debug, Clone)]
pub struct DistanceQuery {
    level: GeometryLevel,
    world: Vec<Capsule>,
    /// Bounding spheres (centre, radius) of the robot elements in `world`.
    spheres: Vec<(DVec3, f64)>,
    /// Bounding spheres of the body parts.
    parts: [(DVec3, f64); BODY_PARTS],
    bounds: Vec<f64>,
    /// Element indices sorted by their lower bound.
    order: Vec<usize>,
    /// Per element: the slot of its link in [`DistanceQuery::per_link`].
    slot_of: Vec<usize>,
    /// Number of distinct links holding elements.
    slots: usize,
    /// Scratch of [`DistanceQuery::per_link`]: the best pair per slot.
    per_link_best: Vec<Best>,
    /// Exact level: the (lower bound, element × part) pairs still to
    /// search.
    pairs: Vec<(f64, usize)>,
    /// Exact level: the (element, part, triangle) of recent answers, tried
    /// first so the search starts from a tight bound (one per co-worker
    /// queried in turn, up to [`HINTS`]; the triangle is [`NO_TRIANGLE`]
    /// for a primitive shape). A hint only speeds the search: the answer
    /// is the minimum over every triangle whatever it holds.
    hints: [Option<(usize, usize, u32)>; HINTS],
    /// The slot the next new hint replaces.
    next_hint: usize,
}

/// Recent exact answers kept as starting points.
const HINTS: usize = 4;

/// [`Best::triangle`] of an answer that is not a mesh triangle.
const NO_TRIANGLE: u32 = u32::MAX;

impl DistanceQuery {
    /// Scratch space for `geometry` at `level`.
    pub fn new(geometry: &RobotGeometry, level: GeometryLevel) -> Self {
        let n = geometry.elements().len();
        let (links, slot_of) = geometry.link_slots();
        Self {
            level,
            world: vec![Capsule::sphere(DVec3::ZERO, 0.0); n],
            spheres: vec![(DVec3::ZERO, 0.0); n],
            parts: [(DVec3::ZERO, 0.0); BODY_PARTS],
            bounds: vec![0.0; n * BODY_PARTS],
            order: (0..n).collect(),
            slot_of,
            slots: links.len(),
            per_link_best: Vec::with_capacity(links.len()),
            pairs: Vec::with_capacity(n * BODY_PARTS),
            hints: [None; HINTS],
            next_hint: 0,
        }
    }

    /// The robot's elements as the last query placed them: one capsule per
    /// element of the geometry (its capsule proxy), world frame. What
    /// [`DistanceQuery::min_distances_coherent`] leaves here is the robot at
    /// that call's `link_poses`.
    pub fn placed(&self) -> &[Capsule] {
        &self.world
    }

    /// The geometry level in use.
    pub fn level(&self) -> GeometryLevel {
        self.level
    }

    /// Switch the geometry level (takes effect at the next query).
    pub fn set_level(&mut self, level: GeometryLevel) {
        self.level = level;
    }

    /// Minimum distance between the robot (links at `link_poses`, world
    /// frame) and the co-worker's body.
    pub fn min_distance(&mut self, geometry: &RobotGeometry, link_poses: &[DAffine3], body: &Body) -> Proximity {
        self.place(geometry, link_poses, body);
        match self.level {
            GeometryLevel::Capsules => self.capsules(geometry, body),
            GeometryLevel::Exact => self.exact(geometry, link_poses, body),
        }
    }

    /// [`DistanceQuery::min_distance`] at the exact level by the previous
    /// algorithm: every element × part pair whose capsule bound is below
    /// the best so far searched on its own through parry's trimesh query,
    /// with no shared bound across pairs and no starting point. Kept as
    /// the reference the tests and the `distance` benches compare the
    /// branch and bound against; the distance agrees to within parry's
    /// tolerance.
    pub fn min_distance_pairwise(
        &mut self,
        geometry: &RobotGeometry,
        link_poses: &[DAffine3],
        body: &Body,
    ) -> Proximity {
        self.place(geometry, link_poses, body);
        self.pairwise(geometry, link_poses, body)
    }

    /// The closest pair of every robot link (that holds collision
    /// geometry) nearer than `cutoff` (m) to the co-worker, appended to
    /// `out` in the order the links first appear in the geometry. Each is
    /// exact at the query's level, like [`DistanceQuery::min_distance`]; the
    /// smallest of them is that minimum whenever it is below `cutoff`.
    pub fn per_link(
        &mut self,
        geometry: &RobotGeometry,
        link_poses: &[DAffine3],
        body: &Body,
        cutoff: f64,
        out: &mut Vec<Proximity>,
    ) {
        self.place(geometry, link_poses, body);
        let mut best = std::mem::take(&mut self.per_link_best);
        best.clear();
        best.extend((0..self.slots).map(|_| Best { distance: cutoff, ..Best::new() }));
        match self.level {
            GeometryLevel::Capsules => {
                let (hc, hr) = self.body_sphere();
                for i in 0..self.world.len() {
                    let (c, r) = self.spheres[i];
                    let b = &mut best[self.slot_of[i]];
                    if (c - hc).length() - r - hr < b.distance {
                        self.capsule_element(i, body, b);
                    }
                }
            }
            GeometryLevel::Exact => {
                for i in 0..self.world.len() {
                    for j in 0..BODY_PARTS {
                        let b = &mut best[self.slot_of[i]];
                        let (lb, _, _) = distance_capsule_capsule(&self.world[i], &body.parts[j]);
                        if lb < b.distance {
                            self.search_pair(geometry, link_poses, body, i, j, None, b);
                        }
                    }
                }
            }
        }
        // A slot still at the cutoff found nothing nearer (its element index
        // is then never a real match: `Best::new` is replaced on a hit).
        out.extend(best.iter().filter(|b| b.distance < cutoff).map(|b| b.finish(geometry, &self.world, body)));
        self.per_link_best = best;
    }

    /// The closest pair between the robot elements on `link` (all of the
    /// robot's when `None`) and the body part `part` (the whole body when
    /// `None`), at the query's level, every pair of the two searched (no
    /// pruning: for occasional queries such as a remote client's
    /// `checkDistance`). `None` when `link` holds no collision geometry.
    pub fn between(
        &mut self,
        geometry: &RobotGeometry,
        link_poses: &[DAffine3],
        body: &Body,
        link: Option<LinkId>,
        part: Option<BodyPart>,
    ) -> Option<Proximity> {
        self.place(geometry, link_poses, body);
        let mut best = Best::new();
        let mut any = false;
        for (i, e) in geometry.elements().iter().enumerate() {
            if link.is_some_and(|l| e.link != l) {
                continue;
            }
            any = true;
            for j in (0..BODY_PARTS).filter(|j| part.is_none_or(|p| p.index() == *j)) {
                match self.level {
                    GeometryLevel::Capsules => {
                        let (d, p, q) = distance_capsule_capsule(&self.world[i], &body.parts[j]);
                        if d < best.distance {
                            best =
                                Best { distance: d, element: i, part: j, axis_robot: p, axis_human: q, ..Best::new() };
                        }
                    }
                    GeometryLevel::Exact => self.search_pair(geometry, link_poses, body, i, j, None, &mut best),
                }
            }
        }
        (any && best.distance < f64::INFINITY).then(|| best.finish(geometry, &self.world, body))
    }

    /// Place the robot elements and the body's parts, with their bounding
    /// spheres.
    fn place(&mut self, geometry: &RobotGeometry, link_poses: &[DAffine3], body: &Body) {
        self.place_robot(geometry, link_poses);
        self.place_body(body);
    }

    /// Place the robot elements and their bounding spheres.
    fn place_robot(&mut self, geometry: &RobotGeometry, link_poses: &[DAffine3]) {
        for ((w, s), e) in self.world.iter_mut().zip(self.spheres.iter_mut()).zip(geometry.elements()) {
            *w = e.proxy.transformed(&link_poses[e.link.0]);
            *s = (w.center(), w.bounding_radius());
        }
    }

    /// The body parts' bounding spheres.
    fn place_body(&mut self, body: &Body) {
        for (s, p) in self.parts.iter_mut().zip(body.parts.iter()) {
            *s = (p.center(), p.bounding_radius());
        }
    }

    /// One sphere around the whole body, from the parts' spheres.
    fn body_sphere(&self) -> (DVec3, f64) {
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for (c, r) in &self.parts {
            lo = lo.min(*c - *r);
            hi = hi.max(*c + *r);
        }
        let hc = (lo + hi) * 0.5;
        let hr = self.parts.iter().map(|(c, r)| (*c - hc).length() + r).fold(0.0, f64::max);
        (hc, hr)
    }

    fn capsules(&mut self, geometry: &RobotGeometry, body: &Body) -> Proximity {
        let (hc, hr) = self.body_sphere();
        for (i, (c, r)) in self.spheres.iter().enumerate() {
            self.bounds[i] = (*c - hc).length() - r - hr;
        }
        // Visit elements nearest the body first so the bound prunes early;
        // once an element's bound exceeds the best distance, all later ones
        // do too.
        let n = self.world.len();
        self.order_by_bounds();
        let mut best = Best::new();
        for k in 0..n {
            let i = self.order[k];
            if self.bounds[i] >= best.distance {
                break;
            }
            self.capsule_element(i, body, &mut best);
        }
        best.finish(geometry, &self.world, body)
    }

    /// `order` = the element indices by `bounds`, lowest first, from
    /// index order ([`sort_by_bounds`]).
    fn order_by_bounds(&mut self) {
        for (k, o) in self.order.iter_mut().enumerate() {
            *o = k;
        }
        sort_by_bounds(&mut self.order, &self.bounds);
    }

    #[inline]
    fn capsule_element(&self, i: usize, body: &Body, best: &mut Best) {
        let w = &self.world[i];
        let (wc, wr) = self.spheres[i];
        for (j, (part, (pc, pr))) in body.parts.iter().zip(&self.parts).enumerate() {
            let reach = best.distance + wr + pr;
            if reach <= 0.0 || (*pc - wc).length_squared() >= reach * reach {
                continue;
            }
            let (d, p, q) = distance_capsule_capsule(w, part);
            if d < best.distance {
                *best = Best { distance: d, element: i, part: j, axis_robot: p, axis_human: q, ..Best::new() };
            }
        }
    }

    /// The exact level: one branch and bound over every element × body
    /// part pair. The recent answers' triangles give a first bound; the
    /// pairs whose capsule bound is below it are searched nearest first,
    /// each through its mesh tree with the best distance so far as its
    /// limit, until the next pair's bound exceeds the best.
    fn exact(&mut self, geometry: &RobotGeometry, link_poses: &[DAffine3], body: &Body) -> Proximity {
        let mut best = Best::new();
        for (i, j, triangle) in self.hints.into_iter().flatten() {
            self.search_pair(geometry, link_poses, body, i, j, Some(triangle), &mut best);
        }
        let mut pairs = std::mem::take(&mut self.pairs);
        pairs.clear();
        for (i, w) in self.world.iter().enumerate() {
            let (c, r) = self.spheres[i];
            for (j, part) in body.parts.iter().enumerate() {
                let (pc, pr) = self.parts[j];
                if (c - pc).length() - r - pr > best.distance + PRUNE_SLACK {
                    continue;
                }
                let (lb, _, _) = distance_capsule_capsule(w, part);
                if lb <= best.distance + PRUNE_SLACK {
                    pairs.push((lb, i * BODY_PARTS + j));
                }
            }
        }
        // Nearest bound first, picked by a scan rather than a sort: few
        // pairs are searched before the best prunes the rest.
        loop {
            let cut = best.distance + PRUNE_SLACK;
            let mut pick: Option<(usize, f64, usize)> = None;
            for (n, &(lb, k)) in pairs.iter().enumerate() {
                if lb <= cut && pick.is_none_or(|(_, plb, pk)| lb < plb || (lb == plb && k < pk)) {
                    pick = Some((n, lb, k));
                }
            }
            let Some((n, _, k)) = pick else { break };
            pairs.swap_remove(n);
            self.search_pair(geometry, link_poses, body, k / BODY_PARTS, k % BODY_PARTS, None, &mut best);
        }
        self.pairs = pairs;
        if best.distance.is_finite() {
            let key = (best.element, best.part, best.triangle);
            if !self.hints.contains(&Some(key)) {
                self.hints[self.next_hint] = Some(key);
                self.next_hint = (self.next_hint + 1) % HINTS;
            }
        }
        best.finish(geometry, &self.world, body)
    }

    /// The previous exact algorithm (see
    /// [`DistanceQuery::min_distance_pairwise`]).
    fn pairwise(&mut self, geometry: &RobotGeometry, link_poses: &[DAffine3], body: &Body) -> Proximity {
        // Capsule distances of every pair: lower bounds of the exact ones.
        let mut first = (0, 0);
        let mut first_lb = f64::INFINITY;
        for (i, w) in self.world.iter().enumerate() {
            for (j, part) in body.parts.iter().enumerate() {
                let (d, _, _) = distance_capsule_capsule(w, part);
                self.bounds[i * BODY_PARTS + j] = d;
                if d < first_lb {
                    first_lb = d;
                    first = (i, j);
                }
            }
        }
        let mut best = Best::new();
        self.exact_pair(geometry, link_poses, body, first.0, first.1, &mut best);
        for i in 0..self.world.len() {
            for j in 0..BODY_PARTS {
                if (i, j) != first && self.bounds[i * BODY_PARTS + j] < best.distance {
                    self.exact_pair(geometry, link_poses, body, i, j, &mut best);
                }
            }
        }
        best.finish(geometry, &self.world, body)
    }

    /// The part's axis in the frame of element `i`'s mesh tree, with the
    /// tree and that frame's pose (world); `None` for an element without a
    /// tree (a primitive shape).
    fn in_mesh_frame<'g>(
        geometry: &'g RobotGeometry,
        link_poses: &[DAffine3],
        part: &Capsule,
        i: usize,
    ) -> Option<(&'g MeshTree, DAffine3, DVec3, DVec3)> {
        let e = &geometry.elements()[i];
        let tree = e.tree.as_deref()?;
        let pose = link_poses[e.link.0] * e.exact_origin;
        let inverse = pose.inverse();
        Some((tree, pose, inverse.transform_point3(part.a), inverse.transform_point3(part.b)))
    }

    /// Search the pair (element `i`, part `j`) for anything nearer than
    /// `best`: through the element's mesh tree when it has one, else
    /// through parry. A mesh the part's capsule overlaps goes to parry's
    /// contact query, for the penetration depth. With `hint`, a recent
    /// answer's triangle, only that triangle is measured (a contact is then
    /// left to the search proper).
    #[allow(clippy::too_many_arguments)]
    fn search_pair(
        &self,
        geometry: &RobotGeometry,
        link_poses: &[DAffine3],
        body: &Body,
        i: usize,
        j: usize,
        hint: Option<u32>,
        best: &mut Best,
    ) {
        let part = &body.parts[j];
        let Some((tree, pose, a, b)) = Self::in_mesh_frame(geometry, link_poses, part, i) else {
            self.exact_pair(geometry, link_poses, body, i, j, best);
            return;
        };
        let hit = match hint {
            Some(triangle) => tree.to_triangle(a, b, part.radius, triangle).filter(|h| h.surface > 0.0),
            None => tree.nearest(a, b, part.radius, best.distance),
        };
        match hit {
            Some(hit) if hit.surface > 0.0 => best.offer(mesh_candidate(&hit, &pose, part.radius, i, j)),
            Some(_) => self.exact_pair(geometry, link_poses, body, i, j, best),
            None => {}
        }
    }

    fn exact_pair(
        &self,
        geometry: &RobotGeometry,
        link_poses: &[DAffine3],
        body: &Body,
        i: usize,
        j: usize,
        best: &mut Best,
    ) {
        let e = &geometry.elements()[i];
        let pose = to_parry(&(link_poses[e.link.0] * e.exact_origin));
        let part = &body.parts[j];
        let capsule = ParryCapsule::new(part.a, part.b, part.radius);
        let identity = ParryPose::IDENTITY;
        let margin = if best.distance.is_finite() { best.distance.max(0.0) } else { f64::MAX };
        let Ok(result) = query::closest_points(&pose, e.exact.as_ref(), &identity, &capsule, margin) else {
            return;
        };
        let (d, pr, po, dir) = match result {
            ClosestPoints::WithinMargin(pr, po) => {
                let d = (pr - po).length();
                let dir = if d > 1e-12 { (pr - po) / d } else { fallback_direction(&self.world[i], part) };
                (d, pr, po, dir)
            }
            ClosestPoints::Intersecting => {
                match query::contact(&pose, e.exact.as_ref(), &identity, &capsule, 0.0) {
                    Ok(Some(c)) if c.dist.is_finite() => {
                        let dir = -c.normal1;
                        let dir = if dir.is_finite() && dir.length() > 0.5 {
                            dir.normalize()
                        } else {
                            fallback_direction(&self.world[i], part)
                        };
                        (c.dist.min(0.0), c.point1, c.point2, dir)
                    }
                    // The shapes overlap but parry cannot say by how much
                    // (e.g. deep inside a triangle mesh): still a contact.
                    // Use the enclosing capsules' axes for the points and
                    // the direction.
                    _ => {
                        let (_, p, q) = distance_capsule_capsule(&self.world[i], part);
                        let dir = if (p - q).length() > 1e-12 {
                            (p - q).normalize()
                        } else {
                            fallback_direction(&self.world[i], part)
                        };
                        (0.0, p, q, dir)
                    }
                }
            }
            ClosestPoints::Disjoint => return,
        };
        best.offer(Best {
            distance: d,
            element: i,
            part: j,
            axis_robot: pr,
            axis_human: po,
            exact: Some(dir),
            ..Best::new()
        });
    }
}

/// The candidate of a mesh triangle `hit` (mesh frame at `pose`) against a
/// body part of `radius` that it does not touch (`hit.surface > 0`).
fn mesh_candidate(hit: &MeshHit, pose: &DAffine3, radius: f64, element: usize, part: usize) -> Best {
    let robot = pose.transform_point3(hit.on_mesh);
    let axis = pose.transform_point3(hit.on_segment);
    let direction = (robot - axis) / hit.distance;
    Best {
        distance: hit.surface,
        element,
        part,
        axis_robot: robot,
        axis_human: axis + direction * radius,
        exact: Some(direction),
        triangle: hit.triangle,
    }
}

/// Direction from the co-worker part to the robot element when the witness
/// points coincide: between the shapes' centres, or straight up.
fn fallback_direction(robot: &Capsule, human: &Capsule) -> DVec3 {
    let d = robot.center() - human.center();
    if d.length() > 1e-12 { d.normalize() } else { DVec3::Z }
}

/// Sort the indices `order` (a permutation of `0..bounds.len()`) by
/// `(bounds[i], i)`, lowest first: insertion sort, so an order already
/// nearly sorted (last step's) costs about one pass. The order is a pure
/// function of the bounds, whatever permutation it starts from.
fn sort_by_bounds(order: &mut [usize], bounds: &[f64]) {
    let after = |x: usize, y: usize| bounds[x] > bounds[y] || (bounds[x] == bounds[y] && x > y);
    for k in 1..order.len() {
        let mut j = k;
        while j > 0 && after(order[j - 1], order[j]) {
            order.swap(j - 1, j);
            j -= 1;
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Best {
    distance: f64,
    element: usize,
    part: usize,
    /// Capsule level: closest points of the two axes. Exact level: the
    /// witness points themselves.
    axis_robot: DVec3,
    axis_human: DVec3,
    /// Exact level: the repulsion direction.
    exact: Option<DVec3>,
    /// Exact level: the mesh triangle that holds the robot point
    /// ([`NO_TRIANGLE`] for a primitive shape, or at the capsule level).
    triangle: u32,
}

impl Best {
    fn new() -> Self {
        Self {
            distance: f64::INFINITY,
            element: 0,
            part: 0,
            axis_robot: DVec3::ZERO,
            axis_human: DVec3::ZERO,
            exact: None,
            triangle: NO_TRIANGLE,
        }
    }

    /// Take `candidate` if it is nearer, or as near with a lower (element,
    /// part, triangle): the exact level's answer is then the same whatever
    /// order the pairs and triangles were searched in.
    #[inline]
    fn offer(&mut self, candidate: Best) {
        let key = |b: &Best| (b.element, b.part, b.triangle);
        if candidate.distance < self.distance || (candidate.distance == self.distance && key(&candidate) < key(self)) {
            *self = candidate;
        }
    }

    fn finish(&self, geometry: &RobotGeometry, world: &[Capsule], body: &Body) -> Proximity {
        let e = &geometry.elements()[self.element];
        let part = Some(BodyPart::ALL[self.part]);
        if let Some(direction) = self.exact {
            return Proximity {
                distance: self.distance,
                robot_point: self.axis_robot,
                human_point: self.axis_human,
                direction,
                link: e.link,
                part,
                element: self.element,
            };
        }
        let w = &world[self.element];
        let h = &body.parts[self.part];
        let axis = self.axis_robot - self.axis_human;
        let len = axis.length();
        let direction = if len > 1e-12 { axis / len } else { fallback_direction(w, h) };
        Proximity {
            distance: self.distance,
            robot_point: self.axis_robot - direction * w.radius,
            human_point: self.axis_human + direction * h.radius,
            direction,
            link: e.link,
            part,
            element: self.element,
        }
    }
}
