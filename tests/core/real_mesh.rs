//! Exact distances on a public arm's real collision meshes against brute
//! force (issue 25): example-robot-data's xArm7, 41 096 triangles.
//!
//! The arm comes from PyPI (tests/python/requirements.txt pins
//! example-robot-data); `SAFECELL_ROBOT_DATA` names its share folder (CI
//! sets it). Without it the test says SKIPPED; with a folder that does not
//! hold the arm it fails.

use std::path::PathBuf;

use crate::common::{root, scenario_file};
use parry3d_f64::query;
use parry3d_f64::shape::{Capsule as ParryCapsule, Triangle};
use safecell::geometry::{DistanceQuery, GeometryLevel, RobotGeometry};
use safecell::human::Body;
use safecell::math::{DAffine3, DVec3, ParryPose, to_parry};
use safecell::scenario::Scenario;
use safecell::sim::World;

/// example-robot-data's share folder, or `None` (with a note) when the
/// environment does not name one.
fn robot_data() -> Option<PathBuf> {
    let Some(dir) = std::env::var_os("SAFECELL_ROBOT_DATA") else {
        eprintln!(
            "SKIPPED: SAFECELL_ROBOT_DATA is unset (example-robot-data's share folder, from \
             `pip install -r tests/python/requirements.txt`: \
             <site-packages>/cmeel.prefix/share/example-robot-data)"
        );
        return None;
    };
    let dir = PathBuf::from(dir);
    let urdf = dir.join("robots/xarm_description/urdf/xarm7.urdf");
    assert!(urdf.is_file(), "SAFECELL_ROBOT_DATA={} holds no {}", dir.display(), urdf.display());
    Some(dir)
}

/// The approach scenario of tests/fixtures/xarm7_approach.toml.in.
fn approach(data: &std::path::Path) -> (tempfile::TempDir, Scenario) {
    let template = std::fs::read_to_string(root().join("tests/fixtures/xarm7_approach.toml.in")).unwrap();
    let (dir, path) = scenario_file(&template.replace("@ERD@", &data.display().to_string()));
    let scenario = Scenario::load(&path, &[]).unwrap();
    (dir, scenario)
}

/// The distance between the robot and `body`, every triangle of every
/// mesh (and every primitive shape) against every body part through
/// parry's own pairwise queries. A triangle is skipped only when its
/// bounding sphere is already farther than `beyond` from the part's axis
/// (it cannot then be the nearest, so the minimum is unchanged).
fn brute_force(geometry: &RobotGeometry, poses: &[DAffine3], body: &Body, beyond: f64) -> f64 {
    let identity = ParryPose::IDENTITY;
    let mut best = f64::INFINITY;
    for e in geometry.elements() {
        let pose = poses[e.link.0] * e.exact_origin;
        let Some(mesh) = e.exact.as_trimesh() else {
            for part in &body.parts {
                let capsule = ParryCapsule::new(part.a, part.b, part.radius);
                let d = query::distance(&to_parry(&pose), e.exact.as_ref(), &identity, &capsule).unwrap().distance;
                best = best.min(d);
            }
            continue;
        };
        let world: Vec<DVec3> = mesh.vertices().iter().map(|v| pose.transform_point3(*v)).collect();
        for t in mesh.indices() {
            let [a, b, c] = t.map(|i| world[i as usize]);
            let centre = (a + b + c) / 3.0;
            let radius = [a, b, c].iter().map(|v| (*v - centre).length()).fold(0.0, f64::max);
            for part in &body.parts {
                if point_segment(centre, part.a, part.b) - radius - part.radius > beyond {
                    continue;
                }
                let capsule = ParryCapsule::new(part.a, part.b, part.radius);
                let d = query::distance(&identity, &Triangle::new(a, b, c), &identity, &capsule).unwrap().distance;
                best = best.min(d);
            }
        }
    }
    best
}

fn point_segment(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-300)).clamp(0.0, 1.0);
    (p - (a + ab * t)).length()
}

#[test]
fn exact_distance_on_a_public_arm_matches_brute_force_over_an_approach() {
    let Some(data) = robot_data() else { return };
    let (_dir, scenario) = approach(&data);
    let mut world = World::from_scenario(&scenario).unwrap();
    let model = world.shared_model().clone();
    let geometry = model.geometry();
    let triangles: usize = geometry.elements().iter().filter_map(|e| e.tree.as_ref()).map(|t| t.len()).sum();
    assert!(triangles >= 10_000, "the xArm7's collision meshes hold {triangles} triangles");

    // Every step's answer, and the poses to check it at.
    let mut steps = Vec::with_capacity(scenario.steps as usize);
    for _ in 0..scenario.steps {
        world.step();
        let f = world.frame();
        steps.push((f.proximity, f.link_poses.to_vec(), f.bodies[0]));
    }
    assert_eq!(steps.len(), 20_000);
    // Every 100th step, and the 20 closest.
    let mut sampled: Vec<usize> = (0..steps.len()).step_by(100).collect();
    let mut by_distance: Vec<usize> = (0..steps.len()).collect();
    by_distance.sort_by(|a, b| steps[*a].0.distance.total_cmp(&steps[*b].0.distance));
    sampled.extend(&by_distance[..20]);
    sampled.sort_unstable();
    sampled.dedup();
    assert!(sampled.len() >= 200);
    let mut on_meshes = 0;
    let mut pairwise = DistanceQuery::new(geometry, GeometryLevel::Exact);
    for &k in &sampled {
        let (p, poses, body) = &steps[k];
        assert!(p.distance > 0.0, "step {k}: the co-worker touches the arm ({} m)", p.distance);
        let brute = brute_force(geometry, poses, body, p.distance + 1e-3);
        assert!((p.distance - brute).abs() <= 1e-6, "step {k}: d_min {} against brute force {brute}", p.distance);
        // The answer is a function of the poses alone: a fresh query (no
        // recent answers to start from) gives it bit for bit, and the
        // witnesses are d_min apart on the surfaces.
        let fresh = DistanceQuery::new(geometry, GeometryLevel::Exact).min_distance(geometry, poses, body);
        assert_eq!(&fresh, p, "step {k}");
        assert!(((p.robot_point - p.human_point).length() - p.distance).abs() < 1e-9, "step {k}");
        // The previous algorithm (each pair through parry) agrees.
        let old = pairwise.min_distance_pairwise(geometry, poses, body);
        assert!((old.distance - p.distance).abs() <= 1e-6, "step {k}: {} by parry pair by pair", old.distance);
        if geometry.elements()[p.element].tree.is_some() {
            on_meshes += 1;
        }
    }
    eprintln!("{} steps checked, the nearest element a mesh at {on_meshes}", sampled.len());
    // Both kinds of nearest element were checked: meshes, and the pedestal.
    assert!(on_meshes >= 100 && on_meshes < sampled.len(), "{on_meshes} of {} on meshes", sampled.len());
    let closest = steps[by_distance[0]].0.distance;
    assert!(closest < 0.2, "the co-worker came no nearer than {closest} m");
}
