//! The d0 safety envelope as one convex mesh: the convex hull of a set of
//! spheres, sampled through its support function.
//!
//! For a unit direction u, the hull of spheres (c_j, r_j) touches its
//! supporting plane at c_j + r_j·u, where j maximises c_j·u + r_j. Sampling
//! u over an icosphere gives one hull point per direction, with the
//! icosphere's triangles as connectivity and u itself as the exact surface
//! normal there. The result is closed and convex (up to tessellation), so
//! drawn with back faces culled it covers each pixel exactly once: the
//! translucent shell is one blended layer, with no depth pre-pass and no
//! double blending where the spheres overlap.
//!
//! Positions are world coordinates (m); triangles are wound
//! counter-clockwise seen from outside.

use glam::Vec3;

use super::mesh::Vertex;

/// The fixed part of the envelope mesh: sample directions and triangles.
#[derive(Debug, Clone)]
pub struct ShellMesh {
    directions: Vec<Vec3>,
    indices: Vec<u32>,
}

impl ShellMesh {
    /// An icosphere of `subdivisions` levels (3: 642 directions, 1280
    /// triangles, ≈ 8° between neighbours).
    pub fn new(subdivisions: u32) -> Self {
        let t = (1.0 + 5f32.sqrt()) / 2.0;
        let mut directions: Vec<Vec3> = [
            (-1.0, t, 0.0),
            (1.0, t, 0.0),
            (-1.0, -t, 0.0),
            (1.0, -t, 0.0),
            (0.0, -1.0, t),
            (0.0, 1.0, t),
            (0.0, -1.0, -t),
            (0.0, 1.0, -t),
            (t, 0.0, -1.0),
            (t, 0.0, 1.0),
            (-t, 0.0, -1.0),
            (-t, 0.0, 1.0),
        ]
        .iter()
        .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
        .collect();
        let mut faces: Vec<[u32; 3]> = vec![
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ];
        for _ in 0..subdivisions {
            let mut midpoints = std::collections::HashMap::new();
            let mut midpoint = |a: u32, b: u32, dirs: &mut Vec<Vec3>| {
                *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    dirs.push((dirs[a as usize] + dirs[b as usize]).normalize());
                    (dirs.len() - 1) as u32
                })
            };
            let mut next = Vec::with_capacity(faces.len() * 4);
            for [a, b, c] in faces {
                let ab = midpoint(a, b, &mut directions);
                let bc = midpoint(b, c, &mut directions);
                let ca = midpoint(c, a, &mut directions);
                next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
            }
            faces = next;
        }
        Self { directions, indices: faces.into_iter().flatten().collect() }
    }

    /// Triangle indices into the vertices of [`ShellMesh::vertices`].
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }

    /// Number of vertices [`ShellMesh::vertices`] writes.
    pub fn vertex_count(&self) -> usize {
        self.directions.len()
    }

    /// The hull of `spheres` (centre, radius; world, m) as vertices: one
    /// support point per direction, its normal the direction. Writes
    /// nothing when `spheres` is empty.
    pub fn vertices(&self, spheres: &[(Vec3, f32)], out: &mut Vec<Vertex>) {
        out.clear();
        if spheres.is_empty() {
            return;
        }
        out.extend(self.directions.iter().map(|&u| {
            let (c, r) = spheres
                .iter()
                .copied()
                .max_by(|(a, ra), (b, rb)| (a.dot(u) + ra).total_cmp(&(b.dot(u) + rb)))
                .unwrap_or((Vec3::ZERO, 0.0));
            Vertex { position: (c + u * r).to_array(), normal: u.to_array() }
        }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn support(spheres: &[(Vec3, f32)], u: Vec3) -> f32 {
        spheres.iter().map(|(c, r)| c.dot(u) + r).fold(f32::MIN, f32::max)
    }

    fn hull(spheres: &[(Vec3, f32)]) -> (ShellMesh, Vec<Vertex>) {
        let mesh = ShellMesh::new(3);
        let mut v = Vec::new();
        mesh.vertices(spheres, &mut v);
        (mesh, v)
    }

    #[test]
    fn icosphere_has_the_expected_size_and_unit_directions() {
        let m = ShellMesh::new(3);
        assert_eq!(m.vertex_count(), 642);
        assert_eq!(m.indices().len(), 1280 * 3);
        assert!(m.directions.iter().all(|d| (d.length() - 1.0).abs() < 1e-6));
    }

    #[test]
    fn one_sphere_gives_points_on_that_sphere() {
        let c = Vec3::new(1.0, -2.0, 0.5);
        let (_, v) = hull(&[(c, 0.8)]);
        for p in &v {
            assert!(((Vec3::from(p.position) - c).length() - 0.8).abs() < 1e-5);
        }
    }

    #[test]
    fn two_equal_spheres_give_their_capsule() {
        let (a, b, r) = (Vec3::new(0.0, 0.0, 0.2), Vec3::new(0.3, 0.1, 1.6), 1.0);
        let (_, v) = hull(&[(a, r), (b, r)]);
        for p in &v {
            let p = Vec3::from(p.position);
            let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
            let d = (p - (a + (b - a) * t)).length();
            assert!((d - r).abs() < 1e-4, "{p} is {d} m from the axis");
        }
    }

    #[test]
    fn triangles_face_outwards_and_the_hull_matches_the_support_function() {
        let spheres = [
            (Vec3::new(0.0, 0.0, 0.9), 1.25),
            (Vec3::new(0.0, 0.0, 1.6), 1.1),
            (Vec3::new(0.4, 0.2, 1.3), 1.05),
            (Vec3::new(-0.2, 0.3, 0.1), 1.08),
            (Vec3::new(0.1, -0.25, 0.05), 1.08),
        ];
        let (mesh, v) = hull(&spheres);
        let centroid: Vec3 = spheres.iter().map(|(c, _)| *c).sum::<Vec3>() / spheres.len() as f32;
        for t in mesh.indices().chunks(3) {
            let p: Vec<Vec3> = t.iter().map(|&i| Vec3::from(v[i as usize].position)).collect();
            let face = (p[1] - p[0]).cross(p[2] - p[0]);
            // Degenerate (zero-area) triangles are allowed; none may face in.
            assert!(face.dot(p[0] - centroid) >= -1e-6, "inward triangle {t:?}");
        }
        // In any direction, the mesh reaches the true hull's supporting plane
        // to within the tessellation error and never beyond it.
        let mut state = 12345u32;
        let mut rnd = || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 8) as f32 / (1 << 24) as f32 * 2.0 - 1.0
        };
        for _ in 0..500 {
            let u = Vec3::new(rnd(), rnd(), rnd()).normalize_or(Vec3::Z);
            let reach = v.iter().map(|p| Vec3::from(p.position).dot(u)).fold(f32::MIN, f32::max);
            let h = support(&spheres, u);
            assert!(reach <= h + 1e-4, "mesh pokes out of the hull: {reach} > {h}");
            assert!(reach >= h - 0.015, "mesh falls short of the hull by {} m", h - reach);
        }
    }

    #[test]
    fn no_spheres_no_vertices() {
        let (_, v) = hull(&[]);
        assert!(v.is_empty());
    }
}
