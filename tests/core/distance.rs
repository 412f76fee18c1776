//! Minimum distances against brute force.
//!
//! The brute force samples the robot's surfaces densely (boxes, cylinders,
//! spheres, capsules, mesh triangles) and measures each sample's distance to
//! the co-worker's capsules analytically. Its minimum over-estimates the
//! true distance by at most about the sample spacing, so the query must lie
//! within [brute − spacing, brute].

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use crate::common::{Rng, fanuc, fixture};
use safecell::geometry::{Capsule, DistanceQuery, GeometryLevel, RobotGeometry};
use safecell::human::gait::pose_body;
use safecell::human::{Body, Mannequin, MotionSample};
use safecell::math::{DAffine3, DVec2, DVec3};
use safecell::robot::{Geometry, KinematicState, PackageMap, RobotModel, RobotSource, forward_kinematics};

const SPACING: f64 = 0.004;
/// parry's GJK on curved support maps (cylinders) converges to within a few
/// micrometres of the true distance.
const GJK_TOL: f64 = 2e-5;

fn point_segment(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 { ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).length()
}

fn to_body(p: DVec3, body: &Body) -> f64 {
    body.parts.iter().map(|c| point_segment(p, c.a, c.b) - c.radius).fold(f64::INFINITY, f64::min)
}

/// |distance| of `p` from the surface of one body part.
fn on_part(p: DVec3, body: &Body, part: safecell::human::BodyPart) -> f64 {
    let c = body.part(part);
    (point_segment(p, c.a, c.b) - c.radius).abs()
}

/// Orthonormal basis with `w` as third axis.
fn basis(w: DVec3) -> (DVec3, DVec3) {
    let u = w.any_orthonormal_vector();
    (u, w.cross(u))
}

fn sample_disc(center: DVec3, normal: DVec3, r: f64, out: &mut Vec<DVec3>) {
    let (u, v) = basis(normal);
    let rings = (r / SPACING).ceil() as usize;
    out.push(center);
    for i in 1..=rings {
        let rr = r * i as f64 / rings as f64;
        let n = ((TAU * rr / SPACING).ceil() as usize).max(6);
        for k in 0..n {
            let a = TAU * k as f64 / n as f64;
            out.push(center + (u * a.cos() + v * a.sin()) * rr);
        }
    }
}

fn sample_tube(a: DVec3, b: DVec3, r: f64, out: &mut Vec<DVec3>) {
    let axis = b - a;
    let len = axis.length();
    let w = if len > 0.0 { axis / len } else { DVec3::Z };
    let (u, v) = basis(w);
    let rows = ((len / SPACING).ceil() as usize).max(1);
    let n = ((TAU * r / SPACING).ceil() as usize).max(6);
    for i in 0..=rows {
        let c = a + axis * (i as f64 / rows as f64);
        for k in 0..n {
            let t = TAU * k as f64 / n as f64;
            out.push(c + (u * t.cos() + v * t.sin()) * r);
        }
    }
}

fn sample_sphere(c: DVec3, r: f64, out: &mut Vec<DVec3>) {
    let n = ((4.0 * PI * r * r) / (SPACING * SPACING) * 1.5).ceil() as usize + 20;
    let golden = PI * (3.0 - 5f64.sqrt());
    for i in 0..n {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
        let rho = (1.0 - z * z).sqrt();
        let t = golden * i as f64;
        out.push(c + DVec3::new(rho * t.cos(), rho * t.sin(), z) * r);
    }
}

fn sample_capsule(c: &Capsule, out: &mut Vec<DVec3>) {
    sample_tube(c.a, c.b, c.radius, out);
    sample_sphere(c.a, c.radius, out);
    sample_sphere(c.b, c.radius, out);
}

fn sample_triangle(a: DVec3, b: DVec3, c: DVec3, out: &mut Vec<DVec3>) {
    let n = (((b - a).length().max((c - a).length()).max((c - b).length())) / SPACING).ceil() as usize + 1;
    for i in 0..=n {
        for j in 0..=(n - i) {
            let (s, t) = (i as f64 / n as f64, j as f64 / n as f64);
            out.push(a + (b - a) * s + (c - a) * t);
        }
    }
}

fn sample_exact(pose: &DAffine3, g: &Geometry, out: &mut Vec<DVec3>) {
    let start = out.len();
    match g {
        Geometry::Box { half_extents: h } => {
            for axis in 0..3 {
                let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
                let (ni, nj) = ((2.0 * h[i] / SPACING).ceil() as usize, (2.0 * h[j] / SPACING).ceil() as usize);
                for side in [-1.0, 1.0] {
                    for a in 0..=ni {
                        for b in 0..=nj {
                            let mut p = DVec3::ZERO;
                            p[axis] = side * h[axis];
                            p[i] = -h[i] + 2.0 * h[i] * a as f64 / ni as f64;
                            p[j] = -h[j] + 2.0 * h[j] * b as f64 / nj as f64;
                            out.push(p);
                        }
                    }
                }
            }
        }
        Geometry::Cylinder { radius, length } => {
            let (a, b) = (DVec3::new(0.0, 0.0, -length / 2.0), DVec3::new(0.0, 0.0, length / 2.0));
            sample_tube(a, b, *radius, out);
            sample_disc(a, DVec3::Z, *radius, out);
            sample_disc(b, DVec3::Z, *radius, out);
        }
        Geometry::Capsule { radius, length } => sample_capsule(
            &Capsule::new(DVec3::new(0.0, 0.0, -length / 2.0), DVec3::new(0.0, 0.0, length / 2.0), *radius),
            out,
        ),
        Geometry::Sphere { radius } => sample_sphere(DVec3::ZERO, *radius, out),
        Geometry::Mesh(mesh) => {
            for t in &mesh.triangles {
                let v = |k: usize| mesh.vertices[t[k] as usize];
                sample_triangle(v(0), v(1), v(2), out);
            }
        }
    }
    for p in &mut out[start..] {
        *p = pose.transform_point3(*p);
    }
}

struct Scene {
    model: RobotModel,
    geometry: RobotGeometry,
    kin: KinematicState,
}

impl Scene {
    fn new(model: RobotModel) -> Self {
        let geometry = RobotGeometry::new(&model).expect("geometry");
        let kin = KinematicState::new(&model);
        Self { model, geometry, kin }
    }

    fn brute_exact(&self, body: &Body) -> f64 {
        let mut pts = Vec::new();
        for e in self.geometry.elements() {
            let shape = &self.model.link(e.link).collisions[e.index];
            let pose = *self.kin.link_pose(e.link) * shape.origin;
            sample_exact(&pose, &shape.geometry, &mut pts);
        }
        pts.iter().map(|p| to_body(*p, body)).fold(f64::INFINITY, f64::min)
    }

    fn brute_capsules(&self, body: &Body) -> f64 {
        let mut pts = Vec::new();
        for e in self.geometry.elements() {
            sample_capsule(&e.proxy.transformed(self.kin.link_pose(e.link)), &mut pts);
        }
        pts.iter().map(|p| to_body(*p, body)).fold(f64::INFINITY, f64::min)
    }
}

fn random_body(rng: &mut Rng, center: DVec2, spread: f64) -> Body {
    let mut body = Body::empty();
    let sample = MotionSample {
        position: center + DVec2::new(rng.uniform(-spread, spread), rng.uniform(-spread, spread)),
        heading: rng.uniform(-PI, PI),
        speed: rng.uniform(0.0, 0.8),
        velocity: DVec2::ZERO,
        distance: rng.uniform(0.0, 10.0),
    };
    pose_body(&Mannequin::new(rng.uniform(1.6, 1.9)), &sample, &mut body);
    body
}

fn check_scene(scene: &mut Scene, q: &[f64], body: &Body, label: &str) -> f64 {
    forward_kinematics(&scene.model, q, &mut scene.kin);
    let mut capsules = DistanceQuery::new(&scene.geometry, GeometryLevel::Capsules);
    let mut exact = DistanceQuery::new(&scene.geometry, GeometryLevel::Exact);
    let pc = capsules.min_distance(&scene.geometry, scene.kin.link_poses(), body);
    let pe = exact.min_distance(&scene.geometry, scene.kin.link_poses(), body);
    assert!(pc.distance.is_finite() && pe.distance.is_finite(), "{label}: non-finite distance");
    assert!(
        pc.distance <= pe.distance + GJK_TOL,
        "{label}: capsule proxy {} exceeds exact {}",
        pc.distance,
        pe.distance
    );
    if pe.distance > 0.0 {
        let be = scene.brute_exact(body);
        assert!(
            pe.distance <= be + GJK_TOL && be - pe.distance <= SPACING,
            "{label}: exact {} vs brute force {be}",
            pe.distance
        );
        // Witness points: |P_r − P_o| = d, S is unit and points from P_o to P_r.
        assert!(((pe.robot_point - pe.human_point).length() - pe.distance).abs() < 1e-9, "{label}: witnesses");
        assert!((pe.direction.length() - 1.0).abs() < 1e-9);
        assert!(
            on_part(pe.human_point, body, pe.part.expect("a body part")) < GJK_TOL,
            "{label}: P_o off its body part"
        );
        assert!((to_body(pe.robot_point, body) - pe.distance).abs() < GJK_TOL, "{label}: P_r not at d");
    }
    if pc.distance > 0.0 {
        let bc = scene.brute_capsules(body);
        assert!(
            pc.distance <= bc + 1e-9 && bc - pc.distance <= SPACING,
            "{label}: capsules {} vs brute force {bc}",
            pc.distance
        );
        assert!(((pc.robot_point - pc.human_point).length() - pc.distance).abs() < 1e-9, "{label}: witnesses");
        assert!(on_part(pc.human_point, body, pc.part.expect("a body part")) < 1e-9, "{label}: P_o off its body part");
    }
    pe.distance
}

/// The scenes must exercise near, separated configurations, not only far
/// or overlapping ones.
fn assert_informative(distances: &[f64]) {
    let near = distances.iter().filter(|d| **d > 0.0 && **d < 0.5).count();
    assert!(near * 2 >= distances.len(), "too few near scenes: {distances:?}");
}

#[test]
fn fanuc_distances_match_brute_force() {
    let mut scene = Scene::new(fanuc());
    let mut rng = Rng(2024);
    let mut distances = Vec::new();
    for i in 0..12 {
        let q: Vec<f64> = (0..6).map(|j| rng.uniform(-0.6, 0.6) + if j == 4 { -1.2 } else { 0.0 }).collect();
        let body = random_body(&mut rng, DVec2::new(1.45, 0.0), 0.4);
        distances.push(check_scene(&mut scene, &q, &body, &format!("fanuc scene {i}")));
    }
    assert_informative(&distances);
}

fn mesh_arm() -> RobotModel {
    let mut packages = PackageMap::new();
    packages.insert("mesh_arm", fixture("urdf/mesh_arm"));
    safecell::robot::load(
        &RobotSource {
            model: fixture("urdf/mesh_arm/mesh_arm.urdf").display().to_string(),
            packages,
            ..Default::default()
        },
        std::path::Path::new(""),
    )
    .expect("mesh arm loads")
}

#[test]
fn mesh_distances_use_the_triangles_and_match_brute_force() {
    let model = mesh_arm();
    // STL, OBJ and DAE all loaded, with the DAE scaled by (1, 2, 2).
    let hand = model.link(model.link_id("hand").unwrap());
    let Geometry::Mesh(mesh) = &hand.collisions[0].geometry else { panic!("hand is a mesh") };
    let ymax = mesh.vertices.iter().map(|v| v.y).fold(f64::MIN, f64::max);
    assert!((ymax - 0.06).abs() < 1e-6, "scale applied: {ymax}");
    let mut scene = Scene::new(model);
    let mut rng = Rng(99);
    let mut distances = Vec::new();
    for i in 0..12 {
        let q = [rng.uniform(-3.0, 3.0), rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5)];
        let body = random_body(&mut rng, DVec2::new(0.5, 0.0), 0.3);
        distances.push(check_scene(&mut scene, &q, &body, &format!("mesh scene {i}")));
    }
    assert_informative(&distances);
}

#[test]
fn concave_meshes_are_not_convex_hulls() {
    let model = safecell::robot::load(
        &RobotSource { model: fixture("urdf/gate/gate.urdf").display().to_string(), ..Default::default() },
        std::path::Path::new(""),
    )
    .expect("gate loads");
    let mut scene = Scene::new(model);
    let mut rng = Rng(5);
    for i in 0..6 {
        // Standing (or slowly walking) inside the gate, facing along ±X.
        let mut body = Body::empty();
        let sample = MotionSample {
            position: DVec2::new(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05)),
            heading: if i % 2 == 0 { 0.0 } else { PI },
            speed: rng.uniform(0.0, 0.2),
            velocity: DVec2::ZERO,
            distance: rng.uniform(0.0, 2.0),
        };
        pose_body(&Mannequin::new(1.75), &sample, &mut body);
        let d = check_scene(&mut scene, &[0.0], &body, &format!("gate scene {i}"));
        // Shoulders and hands reach about 0.3 m to each side: the posts (inner
        // faces at |y| = 0.6) are well clear, the hull would not be.
        assert!(d > 0.15, "gate scene {i}: {d}");
    }
}

#[test]
fn penetration_gives_a_negative_distance_never_nan() {
    let mut scene = Scene::new(fanuc());
    let q = [0.0, 0.0, 0.0, 0.0, -FRAC_PI_2, 0.0];
    forward_kinematics(&scene.model, &q, &mut scene.kin);
    // Stand the co-worker where the gripper is (x = 1.166).
    let mut body = Body::empty();
    let sample =
        MotionSample { position: DVec2::new(1.2, 0.0), heading: PI, speed: 0.0, velocity: DVec2::ZERO, distance: 0.0 };
    pose_body(&Mannequin::new(1.75), &sample, &mut body);
    for level in [GeometryLevel::Capsules, GeometryLevel::Exact] {
        let mut query = DistanceQuery::new(&scene.geometry, level);
        let p = query.min_distance(&scene.geometry, scene.kin.link_poses(), &body);
        assert!(p.distance < 0.0, "{level:?}: {}", p.distance);
        assert!(p.distance.is_finite() && p.direction.is_finite() && p.robot_point.is_finite());
        assert!((p.direction.length() - 1.0).abs() < 1e-9);
    }
}

#[test]
fn per_link_distances_match_brute_force_per_link() {
    // Each link's closest pair is the brute-force minimum over that link's
    // own surfaces; links beyond the cutoff are left out; the smallest of
    // them is the global minimum.
    let mut scene = Scene::new(fanuc());
    let mut rng = Rng(77);
    let cutoff = 0.8;
    let mut reported = 0;
    for i in 0..8 {
        let q: Vec<f64> = (0..6).map(|j| rng.uniform(-0.6, 0.6) + if j == 4 { -1.2 } else { 0.0 }).collect();
        let body = random_body(&mut rng, DVec2::new(1.45, 0.0), 0.4);
        forward_kinematics(&scene.model, &q, &mut scene.kin);
        for level in [GeometryLevel::Capsules, GeometryLevel::Exact] {
            let mut query = DistanceQuery::new(&scene.geometry, level);
            let global = query.min_distance(&scene.geometry, scene.kin.link_poses(), &body);
            let mut links = Vec::new();
            query.per_link(&scene.geometry, scene.kin.link_poses(), &body, cutoff, &mut links);
            let label = format!("scene {i} {level:?}");
            let mut seen: Vec<_> = scene.geometry.elements().iter().map(|e| e.link).collect();
            seen.dedup();
            for link in seen {
                let mut pts = Vec::new();
                for e in scene.geometry.elements().iter().filter(|e| e.link == link) {
                    match level {
                        GeometryLevel::Capsules => {
                            sample_capsule(&e.proxy.transformed(scene.kin.link_pose(e.link)), &mut pts)
                        }
                        GeometryLevel::Exact => {
                            let shape = &scene.model.link(e.link).collisions[e.index];
                            sample_exact(&(*scene.kin.link_pose(e.link) * shape.origin), &shape.geometry, &mut pts);
                        }
                    }
                }
                let brute = pts.iter().map(|p| to_body(*p, &body)).fold(f64::INFINITY, f64::min);
                let found = links.iter().find(|p| p.link == link);
                match found {
                    Some(p) => {
                        assert!(p.distance < cutoff, "{label}: beyond the cutoff");
                        if p.distance > 0.0 {
                            assert!(
                                p.distance <= brute + GJK_TOL && brute - p.distance <= SPACING,
                                "{label}: link {link:?} {} vs brute force {brute}",
                                p.distance
                            );
                        }
                        reported += 1;
                    }
                    None => assert!(brute >= cutoff - GJK_TOL, "{label}: link {link:?} at {brute} left out"),
                }
            }
            if global.distance < cutoff {
                let least = links.iter().map(|p| p.distance).fold(f64::INFINITY, f64::min);
                assert!((least - global.distance).abs() < 1e-9, "{label}: {least} vs {}", global.distance);
            }
        }
    }
    assert!(reported >= 16, "too few links near the co-worker: {reported}");
}

#[test]
fn carried_bounds_give_the_fresh_minimum_every_step() {
    // A smooth joint trajectory and two co-workers walking (one of them
    // through the robot), 1 ms apart for 3 s, then a jump: every step the
    // query that carries its bounds gives what a fresh query gives, bit for
    // bit, for each co-worker.
    use safecell::geometry::Coherence;
    let mut scene = Scene::new(fanuc());
    let mannequin = Mannequin::new(1.75);
    let mut coherent = DistanceQuery::new(&scene.geometry, GeometryLevel::Capsules);
    let mut coherence = Coherence::default();
    let mut bodies = [Body::empty(), Body::empty()];
    let (mut checked, mut nearest) = (0, f64::INFINITY);
    for step in 0..3001 {
        let t = if step == 3000 { 20.0 } else { step as f64 * 1e-3 };
        let q: Vec<f64> =
            (0..6).map(|j| 0.7 * (0.9 * t + j as f64).sin() + if j == 4 { -FRAC_PI_2 } else { 0.0 }).collect();
        forward_kinematics(&scene.model, &q, &mut scene.kin);
        for (k, body) in bodies.iter_mut().enumerate() {
            let (start, heading) =
                if k == 0 { (DVec2::new(2.4, -0.3), PI) } else { (DVec2::new(0.3, 1.8), -FRAC_PI_2) };
            let velocity = DVec2::from_angle(heading) * 0.6;
            let sample =
                MotionSample { position: start + velocity * t, heading, speed: 0.6, velocity, distance: 0.6 * t };
            pose_body(&mannequin, &sample, body);
        }
        let poses = scene.kin.link_poses();
        coherent.min_distances_coherent(&scene.geometry, poses, &bodies, &mut coherence, |i, p| {
            let fresh = DistanceQuery::new(&scene.geometry, GeometryLevel::Capsules).min_distance(
                &scene.geometry,
                poses,
                &bodies[i],
            );
            assert_eq!(p, fresh, "step {step}, co-worker {i}");
            checked += 1;
            nearest = nearest.min(p.distance);
        });
    }
    assert_eq!(checked, 6002);
    assert!(nearest < 0.0, "the first co-worker walks into the robot ({nearest} m)");
    // The exact level takes no carried bounds and answers as min_distance.
    coherent.set_level(GeometryLevel::Exact);
    let poses = scene.kin.link_poses();
    coherent.min_distances_coherent(&scene.geometry, poses, &bodies, &mut coherence, |i, p| {
        let fresh =
            DistanceQuery::new(&scene.geometry, GeometryLevel::Exact).min_distance(&scene.geometry, poses, &bodies[i]);
        assert_eq!(p.distance, fresh.distance, "exact, co-worker {i}");
    });
}
