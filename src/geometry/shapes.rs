//! Robot collision geometry at two levels of detail.
//!
//! * **Capsule proxies**: one capsule per collision element, fitted to
//!   *enclose* it, so the proxy distance never exceeds the true distance
//!   (a conservative lower bound). Boxes get a capsule along their longest
//!   axis whose radius is the half diagonal of the cross-section; cylinders
//!   and capsules map exactly onto their axis; meshes get a capsule along
//!   their principal axis, shrunk as far as every vertex allows.
//! * **Exact shapes**: the element itself as a parry shape; meshes become
//!   triangle meshes with their bounding-volume hierarchy (not convex
//!   hulls).
//!
//! All shapes are given in their link's frame (m).

use std::sync::Arc;

use parry3d_f64::shape::{SharedShape, TriMeshFlags};

use super::mesh_tree::MeshTree;
use super::{Capsule, GeometryError};
use crate::math::{DAffine3, DMat3, DVec3};
use crate::robot::model::TriangleMesh;
use crate::robot::{Geometry, LinkId, RobotModel};

/// One collision element of the robot: its link, its enclosing capsule
/// and its exact shape.
#[derive(Debug, Clone)]
pub struct Element {
    /// The link that carries the element.
    pub link: LinkId,
    /// Index of the element among the link's collision elements.
    pub index: usize,
    /// Enclosing capsule in the link frame.
    pub proxy: Capsule,
    /// Pose of `exact` in the link frame (parry's cylinders run along Y,
    /// URDF's along Z: the pose includes that rotation).
    pub exact_origin: DAffine3,
    /// The exact shape.
    pub exact: SharedShape,
    /// For a triangle mesh: its oriented-box tree (in the frame of
    /// `exact_origin`), over the same triangles as `exact`.
    pub tree: Option<Arc<MeshTree>>,
}

/// The collision geometry of a whole robot.
#[derive(Debug, Clone)]
pub struct RobotGeometry {
    elements: Vec<Element>,
}

impl RobotGeometry {
    /// Build the capsule proxies and exact shapes of every collision element.
    pub fn new(model: &RobotModel) -> Result<Self, GeometryError> {
        let mut elements = Vec::new();
        for (li, link) in model.links().iter().enumerate() {
            for (index, shape) in link.collisions.iter().enumerate() {
                let (proxy, exact_origin, exact) = fit(&shape.origin, &shape.geometry)
                    .map_err(|message| GeometryError::BadShape { link: link.name.clone(), index, message })?;
                let tree = exact.as_trimesh().and_then(|m| MeshTree::new(m.vertices(), m.indices())).map(Arc::new);
                elements.push(Element { link: LinkId(li), index, proxy, exact_origin, exact, tree });
            }
        }
        if elements.is_empty() {
            return Err(GeometryError::NoCollisionGeometry { robot: model.name.clone() });
        }
        Ok(Self { elements })
    }

    /// The elements, in link order.
    pub fn elements(&self) -> &[Element] {
        &self.elements
    }

    /// The links that hold elements, in the order they first appear, and
    /// per element the index of its link among them (its per-link slot).
    pub fn link_slots(&self) -> (Vec<LinkId>, Vec<usize>) {
        let mut links: Vec<LinkId> = Vec::new();
        let slot_of = self
            .elements
            .iter()
            .map(|e| match links.iter().position(|l| *l == e.link) {
                Some(k) => k,
                None => {
                    links.push(e.link);
                    links.len() - 1
                }
            })
            .collect();
        (links, slot_of)
    }
}

fn fit(origin: &DAffine3, geometry: &Geometry) -> Result<(Capsule, DAffine3, SharedShape), String> {
    let along_z = |half: f64, radius: f64| {
        Capsule::new(
            origin.transform_point3(DVec3::new(0.0, 0.0, -half)),
            origin.transform_point3(DVec3::new(0.0, 0.0, half)),
            radius,
        )
    };
    let y_to_z = *origin * DAffine3::from_rotation_x(std::f64::consts::FRAC_PI_2);
    Ok(match geometry {
        Geometry::Sphere { radius } => {
            (Capsule::sphere(origin.translation, *radius), *origin, SharedShape::ball(*radius))
        }
        Geometry::Capsule { radius, length } => {
            (along_z(length / 2.0, *radius), y_to_z, SharedShape::capsule_y(length / 2.0, *radius))
        }
        Geometry::Cylinder { radius, length } => {
            (along_z(length / 2.0, *radius), y_to_z, SharedShape::cylinder(length / 2.0, *radius))
        }
        Geometry::Box { half_extents: h } => {
            let axis = if h.x >= h.y && h.x >= h.z {
                0
            } else if h.y >= h.z {
                1
            } else {
                2
            };
            let mut dir = DVec3::ZERO;
            dir[axis] = h[axis];
            let mut cross = *h;
            cross[axis] = 0.0;
            let capsule = Capsule::new(origin.transform_point3(-dir), origin.transform_point3(dir), cross.length());
            (capsule, *origin, SharedShape::cuboid(h.x, h.y, h.z))
        }
        Geometry::Mesh(mesh) => {
            let capsule = fit_mesh(mesh).transformed(origin);
            let shape = trimesh(mesh)?;
            (capsule, *origin, shape)
        }
    })
}

fn trimesh(mesh: &Arc<TriangleMesh>) -> Result<SharedShape, String> {
    SharedShape::trimesh_with_flags(
        mesh.vertices.clone(),
        mesh.triangles.clone(),
        TriMeshFlags::MERGE_DUPLICATE_VERTICES | TriMeshFlags::DELETE_DEGENERATE_TRIANGLES,
    )
    .map_err(|e| format!("mesh {}: {e:?}", mesh.source))
}

/// The enclosing capsule of a vertex cloud: axis along the principal
/// direction of the vertices, radius the largest distance from that axis,
/// and the axis segment shortened as far as the end vertices allow.
pub fn fit_mesh(mesh: &TriangleMesh) -> Capsule {
    fit_points(&mesh.vertices)
}

/// [`fit_mesh`] for any point set (empty → a zero sphere at the origin).
pub fn fit_points(points: &[DVec3]) -> Capsule {
    if points.is_empty() {
        return Capsule::sphere(DVec3::ZERO, 0.0);
    }
    let n = points.len() as f64;
    let mean = points.iter().copied().sum::<DVec3>() / n;
    let mut cov = DMat3::ZERO;
    for p in points {
        let d = *p - mean;
        cov += DMat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    let axis = principal_axis(cov / n);
    let mut radius: f64 = 0.0;
    for p in points {
        let d = *p - mean;
        radius = radius.max((d - axis * d.dot(axis)).length());
    }
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for p in points {
        let d = *p - mean;
        let t = d.dot(axis);
        let rho = (d - axis * t).length();
        let slack = (radius * radius - rho * rho).max(0.0).sqrt();
        hi = hi.max(t - slack);
        lo = lo.min(t + slack);
    }
    if lo > hi {
        let mid = 0.5 * (lo + hi);
        lo = mid;
        hi = mid;
    }
    // A hair of margin against rounding, so the proxy truly encloses.
    Capsule::new(mean + axis * lo, mean + axis * hi, radius * (1.0 + 1e-9) + 1e-12)
}

/// Dominant eigenvector of a symmetric 3×3 matrix by power iteration.
fn principal_axis(m: DMat3) -> DVec3 {
    let mut v = DVec3::new(1.0, 0.7, 0.3).normalize();
    // Start along the largest diagonal entry, so a diagonal matrix converges
    // at once.
    let diag = DVec3::new(m.x_axis.x, m.y_axis.y, m.z_axis.z);
    if diag.max_element() > 0.0 {
        let i = if diag.x >= diag.y && diag.x >= diag.z {
            0
        } else if diag.y >= diag.z {
            1
        } else {
            2
        };
        let mut e = DVec3::splat(0.05);
        e[i] = 1.0;
        v = e.normalize();
    }
    for _ in 0..64 {
        let w = m * v;
        let len = w.length();
        if len < 1e-300 {
            return DVec3::Z;
        }
        v = w / len;
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_proxy_encloses_corners() {
        let origin = DAffine3::from_translation(DVec3::new(0.1, 0.2, 0.3)) * DAffine3::from_rotation_z(0.4);
        let h = DVec3::new(0.3, 0.1, 0.05);
        let (cap, _, _) = fit(&origin, &Geometry::Box { half_extents: h }).unwrap();
        for i in 0..8 {
            let c = DVec3::new(
                if i & 1 == 0 { -h.x } else { h.x },
                if i & 2 == 0 { -h.y } else { h.y },
                if i & 4 == 0 { -h.z } else { h.z },
            );
            let p = origin.transform_point3(c);
            let (q, _) = super::super::capsule::closest_points_segment_segment(cap.a, cap.b, p, p);
            assert!((p - q).length() <= cap.radius + 1e-12);
        }
    }

    #[test]
    fn point_fit_encloses_and_is_tight_for_a_rod() {
        let pts: Vec<DVec3> = (0..=20)
            .flat_map(|i| {
                let x = i as f64 * 0.05;
                (0..8).map(move |k| {
                    let a = k as f64 * std::f64::consts::TAU / 8.0;
                    DVec3::new(x, 0.1 * a.cos(), 0.1 * a.sin())
                })
            })
            .collect();
        let cap = fit_points(&pts);
        for p in &pts {
            let (q, _) = super::super::capsule::closest_points_segment_segment(cap.a, cap.b, *p, *p);
            assert!((*p - q).length() <= cap.radius + 1e-9);
        }
        assert!((cap.radius - 0.1).abs() < 1e-6);
        assert!(((cap.b - cap.a).length() - 1.0).abs() < 1e-6);
    }
}
