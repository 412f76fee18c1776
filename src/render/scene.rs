//! From a [`Frame`] to a draw list: the instances of every mesh, with their
//! colours and materials, grouped by pass.
//!
//! The static part of the cell (robot visuals, conveyor layout, nominal
//! trajectory, colours) is prepared once in [`SceneStatic`]; each frame
//! only places it. Positions arrive in f64 world coordinates and leave as
//! f32 matrices.

use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Quat, Vec3};

use super::lod::{Extent, Round};
use super::mesh::{self, MeshData, MeshId};
use super::overlays::{OverlayState, Overlays};
use super::primitives::{Primitives, capsule_parts, cylinder_between};
use super::props;
use super::shell::ShellMesh;
use crate::control::{Conveyor, ObjectState, PickPlaceConfig};
use crate::geometry::{Capsule, RobotGeometry};
use crate::math::{DAffine3, DVec3};
use crate::robot::{Geometry, LinkId, RobotModel};
use crate::sim::{CellModel, Frame};

/// Per-instance data (locations 2–10).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct InstanceRaw {
    model: [[f32; 4]; 4],
    normal: [[f32; 4]; 3],
    color: [f32; 4],
    material: [f32; 4],
}

impl InstanceRaw {
    /// The placement (mesh frame → world).
    pub fn model(&self) -> Mat4 {
        Mat4::from_cols_array_2d(&self.model)
    }

    /// The fragment shader this instance is drawn with, from its material
    /// kind (the envelope, [`Material::Shell`], is never in a draw list's
    /// items; it would read as lit).
    pub fn shading(&self) -> Shading {
        Shading::ALL.get(self.material[0] as usize).copied().unwrap_or(Shading::Lit)
    }

    /// The instance buffer layout.
    pub const LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<InstanceRaw>() as wgpu::BufferAddress,
        step_mode: wgpu::VertexStepMode::Instance,
        attributes: &wgpu::vertex_attr_array![
            2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4,
            6 => Float32x4, 7 => Float32x4, 8 => Float32x4,
            9 => Float32x4, 10 => Float32x4
        ],
    };

    pub(crate) fn new(model: Mat4, color: [f32; 4], material: Material) -> Self {
        let n = Mat3::from_mat4(model).inverse().transpose();
        let col = |v: Vec3| [v.x, v.y, v.z, 0.0];
        Self {
            model: model.to_cols_array_2d(),
            normal: [col(n.x_axis), col(n.y_axis), col(n.z_axis)],
            color,
            material: material.raw(),
        }
    }
}

/// How a surface is shaded (see `shaders/scene.wgsl`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Material {
    /// Lit, shadowed.
    Lit,
    /// A conveyor belt: `ribs` across the unit X extent, moved by `offset` ribs.
    Belt {
        /// Ribs per unit of local X.
        ribs: f32,
        /// Travel of the belt in ribs.
        offset: f32,
    },
    /// The floor with grid lines every `minor` and `major` metres.
    Floor {
        /// Minor spacing (m).
        minor: f32,
        /// Major spacing (m).
        major: f32,
    },
    /// Unlit colour (overlays).
    Unlit,
    /// Translucent rim-lit shell.
    Shell,
}

impl Material {
    /// The instance's `material` attribute: x its kind, the index of its
    /// [`Shading`] in [`Shading::ALL`] (one past the end for the shell),
    /// read back by [`InstanceRaw::shading`] on the CPU (the shaders never
    /// read it); y, z its parameters.
    fn raw(self) -> [f32; 4] {
        let kind = |s: Shading| s.index() as f32;
        match self {
            Material::Lit => [kind(Shading::Lit), 0.0, 0.0, 0.0],
            Material::Belt { ribs, offset } => [kind(Shading::Belt), ribs, offset, 0.0],
            Material::Floor { minor, major } => [kind(Shading::Floor), minor, major, 0.0],
            Material::Unlit => [kind(Shading::Unlit), 0.0, 0.0, 0.0],
            Material::Shell => [Shading::ALL.len() as f32, 0.0, 0.0, 0.0],
        }
    }
}

/// The fragment shader an opaque surface is drawn with: one entry point of
/// `shaders/scene.wgsl` per [`Material`] of the draw list (the envelope has
/// its own pipelines). A software rasteriser runs every branch of a shader
/// for every pixel, masked, so one shader that chose the material per pixel
/// would cost the robot the floor's grid and the belts' ribs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Shading {
    /// [`Material::Lit`]: `fs_lit`.
    Lit,
    /// [`Material::Belt`]: `fs_belt`.
    Belt,
    /// [`Material::Floor`]: `fs_floor`.
    Floor,
    /// [`Material::Unlit`]: `fs_unlit`.
    Unlit,
}

impl Shading {
    /// Every shading, in the order of [`Shading::index`].
    pub const ALL: [Shading; 4] = [Shading::Lit, Shading::Belt, Shading::Floor, Shading::Unlit];

    /// Position in [`Shading::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The fragment entry point of `shaders/scene.wgsl`.
    pub fn entry_point(self) -> &'static str {
        match self {
            Shading::Lit => "fs_lit",
            Shading::Belt => "fs_belt",
            Shading::Floor => "fs_floor",
            Shading::Unlit => "fs_unlit",
        }
    }
}

/// Which pass an instance belongs to. The order is the drawing order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Pass {
    /// Fixed lit geometry that casts a shadow (conveyor frames, rollers,
    /// furniture): part of a view's cached background.
    Fixed,
    /// Fixed lit geometry that receives but does not cast (the floor): part
    /// of the cached background.
    Receiver,
    /// Fixed geometry whose surface moves (conveyor belts): its shadow never
    /// changes, but it is drawn every frame.
    Belt,
    /// Moving lit geometry that casts a shadow (robot primitives, the
    /// co-worker, objects).
    Caster,
    /// Moving lit robot meshes: drawn without back-face culling, since URDF
    /// meshes are often open or inconsistently wound.
    MeshCaster,
    /// Unlit overlays drawn over the lit scene.
    Overlay,
}

impl Pass {
    /// Drawn into the shadow map.
    pub fn casts(self) -> bool {
        !matches!(self, Pass::Receiver | Pass::Overlay)
    }

    /// Part of the fixed background of a view.
    pub fn is_background(self) -> bool {
        matches!(self, Pass::Fixed | Pass::Receiver)
    }

    /// Moves, and with it its shadow.
    pub fn moves(self) -> bool {
        matches!(self, Pass::Caster | Pass::MeshCaster)
    }
}

/// Linear RGBA from sRGB components.
pub fn srgb(r: f32, g: f32, b: f32, a: f32) -> [f32; 4] {
    let lin = |c: f32| if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) };
    [lin(r), lin(g), lin(b), a]
}

/// A table or stand: a top of `size` (length, width, height above the
/// floor) centred over `position`, rotated by `yaw` (rad) about Z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table {
    /// Centre on the floor (m).
    pub position: glam::Vec2,
    /// Length, width, height (m).
    pub size: Vec3,
    /// Rotation about Z (rad).
    pub yaw: f32,
}

#[derive(Debug, Clone)]
struct Part {
    link: LinkId,
    mesh: MeshId,
    local: Mat4,
    color: [f32; 4],
    pass: Pass,
    /// For a capsule's parts: the capsule's extent in the link frame.
    extent: Option<Extent>,
}

/// Everything about the cell that does not change during a run.
#[derive(Debug, Clone)]
pub struct SceneStatic {
    pub(super) prims: Primitives,
    robot: Vec<Part>,
    conveyors: Vec<Conveyor>,
    object_size: Vec3,
    object_yaw: f32,
    pub(super) trajectory: Vec<Vec3>,
    tables: Vec<Table>,
    pub(super) d0: f32,
    pub(super) shell: ShellMesh,
    /// Each collision element's capsule proxy, in its link's frame.
    pub(super) proxies: Vec<(LinkId, Capsule)>,
    /// The cell's sensors (the perception overlay).
    pub(super) sensors: Vec<super::sensed::SensorView>,
}

fn to_mat4(p: &DAffine3) -> Mat4 {
    Mat4::from(p.as_affine3a())
}

use super::sensed::SensorView;

pub(super) fn v3(p: DVec3) -> Vec3 {
    p.as_vec3()
}

impl SceneStatic {
    /// Prepare the static scene; returns it with the list of meshes to
    /// upload (`MeshId(i)` is entry `i`). `geometry` is the robot's
    /// collision geometry, whose capsule proxies the `proxies` overlay draws.
    pub fn new(
        model: &RobotModel,
        geometry: &RobotGeometry,
        pick_place: Option<&PickPlaceConfig>,
        tables: &[Table],
        d0: f64,
    ) -> (Self, Vec<MeshData>) {
        let mut meshes = Vec::new();
        let prims = Primitives::new(&mut meshes);
        let mut robot = Vec::new();
        let mut uploaded: Vec<((*const crate::robot::model::TriangleMesh, usize), MeshId)> = Vec::new();
        for (li, link) in model.links().iter().enumerate() {
            for visual in &link.visuals {
                let color = visual
                    .rgba
                    .map_or(srgb(0.7, 0.7, 0.72, 1.0), |c| srgb(c[0] as f32, c[1] as f32, c[2] as f32, c[3] as f32));
                let origin = to_mat4(&visual.shape.origin);
                let push = |robot: &mut Vec<Part>, mesh, local| {
                    robot.push(Part { link: LinkId(li), mesh, local, color, pass: Pass::Caster, extent: None })
                };
                match &visual.shape.geometry {
                    Geometry::Box { half_extents } => {
                        push(&mut robot, prims.cube, origin * Mat4::from_scale(v3(*half_extents * 2.0)))
                    }
                    Geometry::Cylinder { radius, length } => push(
                        &mut robot,
                        prims.cylinder,
                        origin * Mat4::from_scale(Vec3::new(*radius as f32, *radius as f32, *length as f32)),
                    ),
                    Geometry::Sphere { radius } => {
                        push(&mut robot, prims.sphere, origin * Mat4::from_scale(Vec3::splat(*radius as f32)))
                    }
                    Geometry::Capsule { radius, length } => {
                        let half = Vec3::Z * (0.5 * *length as f32);
                        let extent = Extent::capsule(-half, half, *radius as f32).placed(origin);
                        for (mesh, local) in capsule_parts(&prims, -half, half, *radius as f32) {
                            robot.push(Part {
                                link: LinkId(li),
                                mesh,
                                local: origin * local,
                                color,
                                pass: Pass::Caster,
                                extent: Some(extent),
                            });
                        }
                    }
                    Geometry::Mesh(m) => {
                        // The URDF colour wins; otherwise each of the file's
                        // material groups keeps its own colour.
                        let whole = [(0, m.triangles.len(), None)];
                        let groups: Vec<(usize, usize, Option<[f64; 4]>)> = if visual.rgba.is_some() {
                            whole.to_vec()
                        } else {
                            m.groups.iter().map(|g| (g.first, g.count, g.rgba)).collect()
                        };
                        for (gi, (first, count, rgba)) in groups.into_iter().enumerate() {
                            let key = (std::sync::Arc::as_ptr(m), if visual.rgba.is_some() { usize::MAX } else { gi });
                            let id = match uploaded.iter().find(|(k, _)| *k == key) {
                                Some((_, id)) => *id,
                                None => {
                                    meshes.push(mesh::from_triangle_mesh(m, first..first + count));
                                    let id = MeshId(meshes.len() - 1);
                                    uploaded.push((key, id));
                                    id
                                }
                            };
                            let color = match (visual.rgba, rgba) {
                                (None, Some(c)) => srgb(c[0] as f32, c[1] as f32, c[2] as f32, c[3] as f32),
                                _ => color,
                            };
                            robot.push(Part {
                                link: LinkId(li),
                                mesh: id,
                                local: origin,
                                color,
                                pass: Pass::MeshCaster,
                                extent: None,
                            });
                        }
                    }
                }
            }
        }
        let (conveyors, object_size, object_yaw, trajectory) = match pick_place {
            Some(c) => {
                let l = &c.layout;
                let dir = l.conveyor_a.direction();
                (
                    vec![l.conveyor_a, l.conveyor_b],
                    v3(l.object_size),
                    dir.y.atan2(dir.x) as f32,
                    c.route().into_iter().map(v3).collect(),
                )
            }
            None => (Vec::new(), Vec3::ZERO, 0.0, Vec::new()),
        };
        (
            Self {
                prims,
                robot,
                conveyors,
                object_size,
                object_yaw,
                trajectory,
                tables: tables.to_vec(),
                d0: d0 as f32,
                shell: ShellMesh::new(3),
                proxies: geometry.elements().iter().map(|e| (e.link, e.proxy)).collect(),
                sensors: Vec::new(),
            },
            meshes,
        )
    }

    /// The static scene of a cell: its robot (visuals and collision
    /// capsules), its task's conveyors and path, the activation distance
    /// `d0` (m) the envelope shows, and `tables`.
    pub fn for_cell(cell: &CellModel, d0: f64, tables: &[Table]) -> (Self, Vec<MeshData>) {
        let (mut scene, meshes) = Self::new(cell.robot(), cell.geometry(), cell.task().pick_place_config(), tables, d0);
        scene.sensors = cell.perception().map_or_else(Vec::new, |p| p.sensors().iter().map(SensorView::new).collect());
        (scene, meshes)
    }

    /// The primitive meshes, with the levels of detail of the round ones.
    pub fn primitives(&self) -> &Primitives {
        &self.prims
    }

    /// The activation distance d0 shown by the overlays (m).
    pub fn d0(&self) -> f32 {
        self.d0
    }

    /// The fixed directions and triangles of the d0 envelope mesh.
    pub fn shell(&self) -> &ShellMesh {
        &self.shell
    }

    /// Set d0 (for live tuning).
    pub fn set_d0(&mut self, d0: f64) {
        self.d0 = d0 as f32;
    }
}

/// A draw list: instances with their mesh and pass, in any order, and the
/// d0 envelope when it is drawn.
#[derive(Debug, Default, Clone)]
pub struct DrawList {
    /// `(pass, mesh, instance)`.
    pub items: Vec<(Pass, MeshId, InstanceRaw)>,
    /// By item: the extent that sets a round instance's level of detail
    /// when it is not its own (a capsule's parts share the capsule's).
    extents: Vec<Option<Extent>>,
    /// The envelope's vertices this frame (world, m), over the triangles of
    /// [`SceneStatic::shell`]; empty when it is not drawn.
    pub shell_vertices: Vec<mesh::Vertex>,
    /// The envelope's colour and material (identity placement).
    pub shell: Option<InstanceRaw>,
}

impl DrawList {
    pub(super) fn add(&mut self, pass: Pass, mesh: MeshId, model: Mat4, color: [f32; 4], material: Material) {
        self.push(pass, mesh, InstanceRaw::new(model, color, material), None);
    }

    fn push(&mut self, pass: Pass, mesh: MeshId, instance: InstanceRaw, extent: Option<Extent>) {
        self.items.push((pass, mesh, instance));
        self.extents.push(extent);
    }

    fn clear(&mut self) {
        self.items.clear();
        self.extents.clear();
        self.shell_vertices.clear();
        self.shell = None;
    }

    /// A capsule ([`capsule_parts`]), all parts with the same look and the
    /// capsule's extent.
    pub(super) fn capsule(&mut self, prims: &Primitives, pass: Pass, c: (Vec3, Vec3, f32), look: ([f32; 4], Material)) {
        let (a, b, r) = c;
        let (color, material) = look;
        let extent = Extent::capsule(a, b, r);
        for (mesh, model) in capsule_parts(prims, a, b, r) {
            self.push(pass, mesh, InstanceRaw::new(model, color, material), Some(extent));
        }
    }

    pub(super) fn line(&mut self, prims: &Primitives, a: Vec3, b: Vec3, r: f32, color: [f32; 4]) {
        if (b - a).length() > 1e-6 {
            self.add(Pass::Overlay, prims.cylinder, cylinder_between(a, b, r), color, Material::Unlit);
        }
    }

    /// Sort the items by `key` (stably), their extents with them.
    pub(super) fn sort_by_key<K: Ord>(&mut self, key: impl Fn(&(Pass, MeshId, InstanceRaw)) -> K) {
        let mut order: Vec<usize> = (0..self.items.len()).collect();
        order.sort_by_key(|&i| key(&self.items[i]));
        self.items = order.iter().map(|&i| self.items[i]).collect();
        self.extents = order.iter().map(|&i| self.extents[i]).collect();
    }

    /// The extent that sets item `i`'s level of detail, as a `round`
    /// primitive: its own shared one, or its mesh's under its placement.
    pub(super) fn extent(&self, i: usize, round: Round) -> Extent {
        match self.extents.get(i).copied().flatten() {
            Some(e) => e,
            None => Extent::of(round, self.items[i].2.model()),
        }
    }
}

/// Build the draw list of one frame.
pub fn build(scene: &SceneStatic, frame: &Frame<'_>, overlays: &Overlays, state: &OverlayState, list: &mut DrawList) {
    list.clear();
    let p = &scene.prims;
    // Floor with its grid.
    list.add(
        Pass::Receiver,
        p.quad,
        Mat4::from_scale_rotation_translation(Vec3::new(24.0, 24.0, 1.0), Quat::IDENTITY, Vec3::new(1.0, 0.0, 0.0)),
        srgb(0.56, 0.57, 0.58, 1.0),
        Material::Floor { minor: 0.5, major: 1.0 },
    );
    // Robot.
    for part in &scene.robot {
        let pose = to_mat4(&frame.link_poses[part.link.0]);
        let instance = InstanceRaw::new(pose * part.local, part.color, Material::Lit);
        list.push(part.pass, part.mesh, instance, part.extent.map(|e| e.placed(pose)));
    }
    // Co-workers.
    for (i, body) in frame.bodies.iter().enumerate() {
        props::body(list, p, body, i);
    }
    // Conveyors and objects.
    let t = frame.time as f32;
    for c in &scene.conveyors {
        props::conveyor(list, p, c, t);
    }
    for table in &scene.tables {
        props::furniture(list, p, table);
    }
    for obj in frame.objects.iter().flatten() {
        let model = Mat4::from_scale_rotation_translation(
            scene.object_size,
            Quat::from_rotation_z(scene.object_yaw),
            v3(obj.position),
        );
        let shade = if obj.state == ObjectState::Carried { 0.9 } else { 1.0 };
        list.add(Pass::Caster, p.cube, model, srgb(0.74 * shade, 0.55 * shade, 0.33 * shade, 1.0), Material::Lit);
    }
    super::overlays::draw(scene, frame, overlays, state, list);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_material_is_drawn_with_its_own_shading() {
        let shading = |m: Material| InstanceRaw::new(Mat4::IDENTITY, [1.0; 4], m).shading();
        assert_eq!(shading(Material::Lit), Shading::Lit);
        assert_eq!(shading(Material::Belt { ribs: 12.0, offset: 0.5 }), Shading::Belt);
        assert_eq!(shading(Material::Floor { minor: 0.5, major: 1.0 }), Shading::Floor);
        assert_eq!(shading(Material::Unlit), Shading::Unlit);
        // The envelope has pipelines of its own; in a draw list it would
        // read as lit.
        assert_eq!(shading(Material::Shell), Shading::Lit);
        // The shaders read a belt's and a floor's parameters from y and z.
        let raw = InstanceRaw::new(Mat4::IDENTITY, [1.0; 4], Material::Belt { ribs: 12.0, offset: 0.5 });
        assert_eq!(raw.material[1..3], [12.0, 0.5]);
    }
}
