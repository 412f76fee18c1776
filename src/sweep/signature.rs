//! The robot's signature in `sweep.json`: what of the robot decides a
//! sweep's results, so that shards and resumed runs made with a different
//! robot (an edited URDF or mesh) are refused rather than mixed in.

use super::plan;
use crate::sim::CellModel;

/// A digest of what of the robot decides the results: joint limits, link
/// poses at two configurations (so joint origins and axes) and the
/// collision geometry ([`geometry_signature`]), rounded to 1e-9 so that
/// last-bit differences of the maths library between machines do not
/// count.
pub(super) fn robot_signature(cell: &CellModel) -> String {
    let model = cell.robot();
    let mut text = String::new();
    // Each number as an integer count of 1e-9 (what `{:.9}` would print,
    // without formatting millions of mesh coordinates as decimals).
    let mut buffer = itoa::Buffer::new();
    let mut put = |x: f64| {
        text.push_str(buffer.format((x * 1e9).round() as i64));
        text.push(',');
    };
    for limits in [model.lower_limits(), model.upper_limits(), model.velocity_limits(), model.acceleration_limits()] {
        limits.iter().for_each(|x| put(*x));
    }
    let mut kin = crate::robot::KinematicState::new(model);
    for offset in [0.0, 0.3] {
        let q: Vec<f64> = cell.home_q().iter().map(|q| q + offset).collect();
        crate::robot::forward_kinematics(model, &q, &mut kin);
        for pose in kin.link_poses() {
            pose.to_cols_array().iter().for_each(|x| put(*x));
        }
    }
    geometry_signature(cell.geometry().elements(), &mut put);
    plan::fingerprint(&text)
}

/// The collision geometry into a signature, number by number: each
/// element's link, capsule proxy and exact shape (its kind, pose, bounds
/// and, for a triangle mesh, every vertex and triangle), so that a mesh
/// edited where its proxy does not change still counts (what
/// `distance.geometry = "exact"` measures against).
fn geometry_signature(elements: &[crate::geometry::Element], put: &mut impl FnMut(f64)) {
    for e in elements {
        let c = e.proxy;
        [c.a.to_array(), c.b.to_array()].iter().flatten().for_each(|x| put(*x));
        put(c.radius);
        put(e.link.0 as f64);
        put(e.exact.shape_type() as u8 as f64);
        e.exact_origin.to_cols_array().iter().for_each(|x| put(*x));
        let aabb = e.exact.compute_local_aabb();
        [aabb.mins.to_array(), aabb.maxs.to_array()].iter().flatten().for_each(|x| put(*x));
        if let Some(mesh) = e.exact.as_trimesh() {
            mesh.vertices().iter().flat_map(|v| v.to_array()).for_each(&mut *put);
            mesh.indices().iter().flatten().for_each(|i| put(f64::from(*i)));
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::{DAffine3, DVec3};
    use parry3d_f64::shape::SharedShape;

    use super::geometry_signature;
    use crate::geometry::{Capsule, Element};
    use crate::robot::LinkId;

    /// A tetrahedron with one more vertex `inner` inside it, as a mesh
    /// element under a fixed proxy.
    fn element(inner: DVec3) -> Element {
        let vertices = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
            inner,
        ];
        let triangles = vec![[0, 2, 1], [0, 1, 4], [1, 2, 4], [2, 0, 4], [0, 1, 3], [1, 2, 3], [2, 0, 3]];
        Element {
            link: LinkId(1),
            index: 0,
            proxy: Capsule::new(DVec3::ZERO, DVec3::X, 1.0),
            exact_origin: DAffine3::IDENTITY,
            exact: SharedShape::trimesh(vertices, triangles).expect("mesh"),
            tree: None,
        }
    }

    fn signature(e: &Element) -> String {
        let mut text = String::new();
        geometry_signature(std::slice::from_ref(e), &mut |x| text.push_str(&format!("{x:.9},")));
        text
    }

    #[test]
    fn an_edited_mesh_changes_the_signature_though_its_proxy_and_bounds_do_not() {
        let a = element(DVec3::splat(0.2));
        let b = element(DVec3::splat(0.21));
        assert_eq!(a.proxy, b.proxy);
        assert_eq!(a.exact.compute_local_aabb(), b.exact.compute_local_aabb());
        assert_eq!(signature(&a), signature(&element(DVec3::splat(0.2))));
        assert_ne!(signature(&a), signature(&b));
        // A primitive of another kind with the same bounds differs too.
        let mut ball = element(DVec3::splat(0.2));
        ball.exact = SharedShape::ball(0.5);
        let mut cube = element(DVec3::splat(0.2));
        cube.exact = SharedShape::cuboid(0.5, 0.5, 0.5);
        assert_ne!(signature(&ball), signature(&cube));
    }
}
