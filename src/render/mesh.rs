//! Triangle meshes for the GPU: unit primitives (scaled per instance) and
//! the robot's own meshes, packed into one vertex and one index buffer.

use bytemuck::{Pod, Zeroable};

use crate::robot::model::TriangleMesh;

/// One vertex: position and normal in the mesh's frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Vertex {
    /// Position (m, or unit size for primitives).
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
}

impl Vertex {
    /// The vertex buffer layout (locations 0 and 1).
    pub const LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<Vertex>() as wgpu::BufferAddress,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
    };
}

/// A mesh on the CPU.
#[derive(Debug, Clone, Default)]
pub struct MeshData {
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Counter-clockwise triangles.
    pub indices: Vec<u32>,
}

impl MeshData {
    fn push(&mut self, p: [f32; 3], n: [f32; 3]) -> u32 {
        self.vertices.push(Vertex { position: p, normal: n });
        (self.vertices.len() - 1) as u32
    }

    /// Number of triangles.
    pub fn triangles(&self) -> usize {
        self.indices.len() / 3
    }
}

/// The cube [−0.5, 0.5]³ with flat faces.
pub fn unit_box() -> MeshData {
    let mut m = MeshData::default();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let mut n = [0.0; 3];
            n[axis] = sign;
            let corner = |a: f32, b: f32| {
                let mut p = [0.0; 3];
                p[axis] = 0.5 * sign;
                p[u] = a;
                p[v] = b;
                p
            };
            let i0 = m.push(corner(-0.5, -0.5), n);
            let i1 = m.push(corner(0.5, -0.5), n);
            let i2 = m.push(corner(0.5, 0.5), n);
            let i3 = m.push(corner(-0.5, 0.5), n);
            if sign > 0.0 {
                m.indices.extend([i0, i1, i2, i0, i2, i3]);
            } else {
                m.indices.extend([i0, i2, i1, i0, i3, i2]);
            }
        }
    }
    m
}

/// A square [−0.5, 0.5]² in the XY plane facing +Z.
pub fn unit_quad() -> MeshData {
    let mut m = MeshData::default();
    let n = [0.0, 0.0, 1.0];
    let i0 = m.push([-0.5, -0.5, 0.0], n);
    let i1 = m.push([0.5, -0.5, 0.0], n);
    let i2 = m.push([0.5, 0.5, 0.0], n);
    let i3 = m.push([-0.5, 0.5, 0.0], n);
    m.indices.extend([i0, i1, i2, i0, i2, i3]);
    m
}

/// A cylinder of radius 1 along Z from −0.5 to 0.5, with caps.
pub fn unit_cylinder(segments: u32) -> MeshData {
    let mut m = MeshData::default();
    let ring = |k: u32| {
        let a = std::f32::consts::TAU * k as f32 / segments as f32;
        (a.cos(), a.sin())
    };
    for k in 0..segments {
        let (c0, s0) = ring(k);
        let (c1, s1) = ring(k + 1);
        let a = m.push([c0, s0, -0.5], [c0, s0, 0.0]);
        let b = m.push([c1, s1, -0.5], [c1, s1, 0.0]);
        let c = m.push([c1, s1, 0.5], [c1, s1, 0.0]);
        let d = m.push([c0, s0, 0.5], [c0, s0, 0.0]);
        m.indices.extend([a, b, c, a, c, d]);
    }
    for (z, nz) in [(-0.5f32, -1.0f32), (0.5, 1.0)] {
        let centre = m.push([0.0, 0.0, z], [0.0, 0.0, nz]);
        for k in 0..segments {
            let (c0, s0) = ring(k);
            let (c1, s1) = ring(k + 1);
            let a = m.push([c0, s0, z], [0.0, 0.0, nz]);
            let b = m.push([c1, s1, z], [0.0, 0.0, nz]);
            if nz > 0.0 {
                m.indices.extend([centre, a, b]);
            } else {
                m.indices.extend([centre, b, a]);
            }
        }
    }
    m
}

/// The side of [`unit_cylinder`] alone (radius 1, Z from −0.5 to 0.5, no
/// caps): the middle of a capsule.
pub fn unit_tube(segments: u32) -> MeshData {
    let mut m = MeshData::default();
    for k in 0..=segments {
        let a = std::f32::consts::TAU * k as f32 / segments as f32;
        let (c, s) = (a.cos(), a.sin());
        m.push([c, s, -0.5], [c, s, 0.0]);
        m.push([c, s, 0.5], [c, s, 0.0]);
    }
    for k in 0..segments {
        let (a, d) = (2 * k, 2 * k + 1);
        let (b, c) = (a + 2, d + 2);
        m.indices.extend([a, b, c, a, c, d]);
    }
    m
}

/// The upper half (z ≥ 0) of [`unit_sphere`], open at the equator: a
/// capsule's end. `rings` counts the rings from the pole to the equator.
pub fn unit_hemisphere(segments: u32, rings: u32) -> MeshData {
    sphere_zone(segments, rings, std::f32::consts::FRAC_PI_2)
}

/// A UV sphere of radius 1.
pub fn unit_sphere(segments: u32, rings: u32) -> MeshData {
    sphere_zone(segments, rings, std::f32::consts::PI)
}

/// The part of the unit sphere from the +Z pole down to polar angle
/// `theta_max` (π: the whole sphere, closed at the −Z pole; less: open at
/// its last ring), in `rings` rings of `segments` quads.
fn sphere_zone(segments: u32, rings: u32, theta_max: f32) -> MeshData {
    let mut m = MeshData::default();
    for r in 0..=rings {
        let theta = theta_max * r as f32 / rings as f32;
        let (st, ct) = theta.sin_cos();
        for k in 0..=segments {
            let phi = std::f32::consts::TAU * k as f32 / segments as f32;
            let p = [st * phi.cos(), st * phi.sin(), ct];
            m.push(p, p);
        }
    }
    // The first and, for the whole sphere, the last ring are poles: their
    // quads are single triangles.
    let closed = theta_max >= std::f32::consts::PI;
    let row = segments + 1;
    for r in 0..rings {
        for k in 0..segments {
            let a = r * row + k;
            let b = a + row;
            if r > 0 {
                m.indices.extend([a, b, a + 1]);
            }
            if !closed || r + 1 < rings {
                m.indices.extend([a + 1, b, b + 1]);
            }
        }
    }
    m
}

/// A robot mesh (or the triangles `range` of it) with flat (per-triangle)
/// normals.
pub fn from_triangle_mesh(mesh: &TriangleMesh, range: std::ops::Range<usize>) -> MeshData {
    let mut m = MeshData::default();
    for t in &mesh.triangles[range] {
        let p = t.map(|i| mesh.vertices[i as usize].as_vec3());
        let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero().to_array();
        for v in p {
            let i = m.push(v.to_array(), n);
            m.indices.push(i);
        }
    }
    m
}

/// Where a mesh lives in the shared buffers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MeshRange {
    /// Added to every index.
    pub base_vertex: i32,
    /// First index.
    pub first_index: u32,
    /// Number of indices.
    pub index_count: u32,
}

/// Index of a mesh in a [`MeshLibrary`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MeshId(pub usize);

/// Every mesh of a scene, uploaded once.
#[derive(Debug)]
pub struct MeshLibrary {
    /// The shared vertex buffer.
    pub vertices: wgpu::Buffer,
    /// The shared index buffer.
    pub indices: wgpu::Buffer,
    /// Ranges by [`MeshId`].
    pub ranges: Vec<MeshRange>,
    /// Axis-aligned bounds (min, max) in each mesh's own frame, by [`MeshId`].
    pub bounds: Vec<(glam::Vec3, glam::Vec3)>,
    /// Total triangles (for statistics).
    pub triangles: usize,
}

impl MeshLibrary {
    /// Pack and upload meshes; `MeshId(i)` is `meshes[i]`.
    pub fn new(device: &wgpu::Device, meshes: &[MeshData]) -> Self {
        use wgpu::util::DeviceExt;
        let mut vertices = Vec::new();
        let mut indices = Vec::new();
        let mut ranges = Vec::with_capacity(meshes.len());
        for m in meshes {
            ranges.push(MeshRange {
                base_vertex: vertices.len() as i32,
                first_index: indices.len() as u32,
                index_count: m.indices.len() as u32,
            });
            vertices.extend_from_slice(&m.vertices);
            indices.extend_from_slice(&m.indices);
        }
        let bounds = meshes
            .iter()
            .map(|m| {
                m.vertices.iter().fold((glam::Vec3::INFINITY, glam::Vec3::NEG_INFINITY), |(lo, hi), v| {
                    let p = glam::Vec3::from(v.position);
                    (lo.min(p), hi.max(p))
                })
            })
            .collect();
        let triangles = indices.len() / 3;
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("mesh vertices"),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("mesh indices"),
            contents: bytemuck::cast_slice(&indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        Self { vertices, indices, ranges, bounds, triangles }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn closed_and_outward(m: &MeshData) {
        // Every triangle's winding agrees with its vertex normals.
        for t in m.indices.chunks(3) {
            let p: Vec<glam::Vec3> = t.iter().map(|&i| glam::Vec3::from(m.vertices[i as usize].position)).collect();
            let n: glam::Vec3 = t.iter().map(|&i| glam::Vec3::from(m.vertices[i as usize].normal)).sum();
            let face = (p[1] - p[0]).cross(p[2] - p[0]);
            assert!(face.dot(n) > 0.0, "inward-wound triangle {t:?}");
        }
    }

    #[test]
    fn primitives_are_wound_outwards() {
        closed_and_outward(&unit_box());
        closed_and_outward(&unit_cylinder(16));
        closed_and_outward(&unit_sphere(16, 8));
        closed_and_outward(&unit_quad());
        closed_and_outward(&unit_tube(16));
        closed_and_outward(&unit_hemisphere(16, 4));
    }

    /// A capsule assembled as the renderer does (a tube and two
    /// hemispheres of the same segment count) is closed: after welding
    /// coincident positions, every directed edge has exactly one opposite.
    #[test]
    fn tube_and_hemispheres_close_a_capsule() {
        use glam::{Mat4, Quat, Vec3};
        let segments = 20;
        let parts = [
            (unit_tube(segments), Mat4::from_scale(Vec3::new(1.0, 1.0, 2.0))),
            (unit_hemisphere(segments, 6), Mat4::from_translation(Vec3::Z)),
            (
                unit_hemisphere(segments, 6),
                Mat4::from_rotation_translation(Quat::from_rotation_x(std::f32::consts::PI), -Vec3::Z),
            ),
        ];
        let mut welded: Vec<[i64; 3]> = Vec::new();
        let mut id = |p: Vec3| {
            let key = (p * 1e4).round().as_i64vec3().to_array();
            welded.iter().position(|k| *k == key).unwrap_or_else(|| {
                welded.push(key);
                welded.len() - 1
            })
        };
        let mut edges = std::collections::HashMap::<(usize, usize), i32>::new();
        let mut triangles = 0;
        for (mesh, place) in &parts {
            for t in mesh.indices.chunks(3) {
                let v: Vec<usize> =
                    t.iter().map(|&i| id(place.transform_point3(mesh.vertices[i as usize].position.into()))).collect();
                assert!(v[0] != v[1] && v[1] != v[2] && v[2] != v[0], "degenerate triangle {t:?}");
                triangles += 1;
                for k in 0..3 {
                    *edges.entry((v[k], v[(k + 1) % 3])).or_default() += 1;
                }
            }
        }
        for (&(a, b), &n) in &edges {
            assert_eq!(n, 1, "edge {a}->{b} used {n} times");
            assert_eq!(edges.get(&(b, a)), Some(&1), "edge {a}->{b} has no opposite: a hole");
        }
        // Half the triangles of a capped cylinder and two whole spheres.
        let old = unit_cylinder(segments).triangles() + 2 * unit_sphere(segments, 12).triangles();
        assert!(2 * triangles <= old + 100, "{triangles} triangles vs {old}");
    }
}
