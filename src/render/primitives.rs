//! The primitive meshes every scene draws (a cube, the floor's quad and the
//! round primitives at every level of detail, render/lod.rs), and the
//! placements that make cylinders and capsules of them.
//!
//! Unit meshes: the cube is 1 m on a side about the origin; round ones
//! have radius 1 about Z (tubes and cylinders from z = −0.5 to 0.5).

use glam::{Mat4, Quat, Vec3};

use super::lod::{Chain, Round, SEGMENTS};
use super::mesh::{self, MeshData, MeshId};

/// The fixed primitive meshes every scene has. The round ones name the
/// finest level of their [`Chain`]; each view draws them at its own level
/// (render/lod.rs).
#[derive(Debug, Clone, Copy)]
pub struct Primitives {
    /// Unit cube.
    pub cube: MeshId,
    /// Unit quad (floor).
    pub quad: MeshId,
    /// Unit cylinder with caps.
    pub cylinder: MeshId,
    /// Unit sphere.
    pub sphere: MeshId,
    /// Unit tube (a cylinder's side): a capsule's middle.
    pub tube: MeshId,
    /// Unit hemisphere (z ≥ 0): a capsule's end.
    pub hemisphere: MeshId,
    /// The levels of the round primitives, in [`Round::ALL`] order.
    chains: [Chain; 4],
}

impl Primitives {
    /// Append the primitive meshes to `meshes` (`MeshId(i)` is entry `i`)
    /// and name them.
    pub fn new(meshes: &mut Vec<MeshData>) -> Self {
        let mut push = |m: MeshData| {
            meshes.push(m);
            MeshId(meshes.len() - 1)
        };
        let (cube, quad) = (push(mesh::unit_box()), push(mesh::unit_quad()));
        let chains = Round::ALL.map(|round| Chain { round, meshes: SEGMENTS.map(|n| push(round.mesh(n))) });
        // In `Round::ALL` order (a test holds them together).
        let [sphere, hemisphere, tube, cylinder] = chains.map(|c| c.finest());
        Primitives { cube, quad, cylinder, sphere, tube, hemisphere, chains }
    }

    /// The levels of detail of `mesh`, when it is a round primitive.
    pub fn chain(&self, mesh: MeshId) -> Option<&Chain> {
        self.chains.iter().find(|c| c.finest() == mesh)
    }
}

/// How far a capsule's tube reaches into each hemisphere, as a fraction of
/// the radius: the two meshes overlap instead of meeting at one rim, where
/// rounding in their separate transforms could open pinholes. The tube's
/// rim then stands proud of the sphere by 5·10⁻⁷ r.
const TUBE_OVERLAP: f32 = 1e-3;

/// Placement of a unit cylinder (radius 1, length 1 along Z) between `a`
/// and `b` with radius `r`.
pub(super) fn cylinder_between(a: Vec3, b: Vec3, r: f32) -> Mat4 {
    let d = b - a;
    let len = d.length();
    let rot = if len > 1e-9 { Quat::from_rotation_arc(Vec3::Z, d / len) } else { Quat::IDENTITY };
    Mat4::from_scale_rotation_translation(Vec3::new(r, r, len.max(1e-6)), rot, (a + b) * 0.5)
}

/// The meshes and placements that draw the capsule of axis `a`–`b` and
/// radius `r`: a tube and a hemisphere at each end (about half the
/// triangles of a capped cylinder and two spheres, which the software
/// rasteriser's single-threaded vertex stage pays for twice a frame, once
/// for the shadow map), or one sphere when the axis is a point.
pub(super) fn capsule_parts(prims: &Primitives, a: Vec3, b: Vec3, r: f32) -> Vec<(MeshId, Mat4)> {
    let d = b - a;
    let len = d.length();
    if len <= 1e-6 {
        return vec![(prims.sphere, Mat4::from_scale_rotation_translation(Vec3::splat(r), Quat::IDENTITY, a))];
    }
    let axis = d / len;
    let overlap = axis * (TUBE_OVERLAP * r);
    // The ends turn with the tube (the rotation `cylinder_between` uses), so
    // that their rims' vertices sit at the tube's: the end at `a` is the one
    // at `b` turned half round X, which maps the angle φ of a rim vertex to
    // −φ, another of the rim's angles.
    let turn = Quat::from_rotation_arc(Vec3::Z, axis);
    let end = |c: Vec3, rot: Quat| Mat4::from_scale_rotation_translation(Vec3::splat(r), rot, c);
    vec![
        (prims.tube, cylinder_between(a - overlap, b + overlap, r)),
        (prims.hemisphere, end(b, turn)),
        (prims.hemisphere, end(a, turn * Quat::from_rotation_x(std::f32::consts::PI))),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The world positions of every vertex of a capsule's parts, by part.
    fn parts(a: Vec3, b: Vec3, r: f32, level: usize) -> Vec<Vec<Vec3>> {
        let mut meshes = Vec::new();
        let prims = Primitives::new(&mut meshes);
        capsule_parts(&prims, a, b, r)
            .into_iter()
            .map(|(id, model)| {
                let chain = prims.chain(id).expect("round part");
                let m = &meshes[chain.meshes[level].0];
                m.vertices.iter().map(|v| model.transform_point3(Vec3::from(v.position))).collect()
            })
            .collect()
    }

    #[test]
    fn each_round_primitive_names_the_finest_level_of_its_own_chain() {
        let prims = Primitives::new(&mut Vec::new());
        for (mesh, round) in [
            (prims.sphere, Round::Sphere),
            (prims.hemisphere, Round::Hemisphere),
            (prims.tube, Round::Tube),
            (prims.cylinder, Round::Cylinder),
        ] {
            assert_eq!(prims.chain(mesh).map(|c| c.round), Some(round));
        }
        assert!(prims.chain(prims.cube).is_none() && prims.chain(prims.quad).is_none());
    }

    #[test]
    fn a_capsules_ends_meet_its_tube_vertex_for_vertex_at_every_level_and_axis() {
        let axes = [Vec3::X, Vec3::Z, -Vec3::Z, Vec3::new(0.3, -0.8, 0.52), Vec3::new(-1.0, 0.0, -1e-4)];
        for axis in axes {
            let (a, b, r) = (Vec3::new(0.4, -0.2, 1.1), Vec3::new(0.4, -0.2, 1.1) + axis.normalize() * 0.35, 0.06);
            for level in 0..crate::render::lod::LEVELS {
                let p = parts(a, b, r, level);
                let (tube, ends) = (&p[0], &p[1..]);
                // Each end's rim: its vertices in the plane of its centre.
                for (end, centre) in ends.iter().zip([b, a]) {
                    let rim: Vec<&Vec3> =
                        end.iter().filter(|v| (**v - centre).dot(axis.normalize()).abs() < 1e-5).collect();
                    assert!(rim.len() >= 4, "axis {axis}, level {level}: no rim");
                    for v in rim {
                        // The tube's rim vertex nearest it lies on the same ray
                        // from the axis (the tube reaches TUBE_OVERLAP · r past it).
                        let nearest = tube.iter().map(|t| t.distance(*v)).fold(f32::INFINITY, f32::min);
                        assert!(nearest < 2.0 * TUBE_OVERLAP * r, "axis {axis}, level {level}: gap {nearest} m at {v}");
                    }
                }
            }
        }
    }
}
