//! The static robot model: links and joints as flat arrays in topological
//! order, addressed by [`LinkId`] and [`JointId`].
//!
//! A model is built once (from a URDF, see [`crate::robot::urdf`], or from a
//! bundled description) and never changes during a run; the changing state
//! (joint positions, link poses) lives elsewhere. Frames and units follow
//! URDF: metres, radians, each link's frame is its parent joint's frame.

use std::sync::Arc;

use crate::math::{DAffine3, DVec3};

/// Index of a link in [`RobotModel::links`] (topological order: a parent
/// always comes before its children; the root is `LinkId(0)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LinkId(pub usize);

/// Index of a joint in [`RobotModel::joints`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JointId(pub usize);

/// The joint types safecell simulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about `axis` within position limits (rad).
    Revolute,
    /// Rotation about `axis` without position limits.
    Continuous,
    /// Translation along `axis` within position limits (m).
    Prismatic,
    /// No motion.
    Fixed,
}

impl JointKind {
    /// Whether the joint has a degree of freedom.
    pub fn is_movable(self) -> bool {
        !matches!(self, JointKind::Fixed)
    }
}

/// Position, speed and acceleration limits of one joint, in the joint's
/// units (rad, rad/s, rad/s² for rotations; m, m/s, m/s² for prismatic
/// joints). Unlimited bounds are ±∞.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest position.
    pub lower: f64,
    /// Highest position.
    pub upper: f64,
    /// Largest |speed| (> 0, finite for movable joints).
    pub velocity: f64,
    /// Largest |acceleration| (> 0; ∞ when the description gives none).
    pub acceleration: f64,
}

/// One joint: the transform from its parent link's frame to its child link's
/// frame is `origin · motion(q)`.
#[derive(Debug, Clone)]
pub struct Joint {
    /// Name from the description.
    pub name: String,
    /// Joint type.
    pub kind: JointKind,
    /// Parent link.
    pub parent: LinkId,
    /// Child link.
    pub child: LinkId,
    /// Pose of the joint frame in the parent link's frame.
    pub origin: DAffine3,
    /// Unit axis in the joint frame (rotation axis by the right-hand rule, or
    /// translation direction). Unused for fixed joints.
    pub axis: DVec3,
    /// Limits (meaningful for movable joints).
    pub limits: JointLimits,
    /// Index into the joint-position vector `q` when this joint is actuated
    /// (a movable joint on the base→tip chain); `None` otherwise. Movable
    /// joints off the chain are held at position 0.
    pub dof: Option<usize>,
}

/// A triangle mesh in its own frame (already scaled), metres.
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleMesh {
    /// Where the mesh came from (a path or URI), for messages.
    pub source: String,
    /// Vertex positions.
    pub vertices: Vec<DVec3>,
    /// Counter-clockwise triangles, indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
    /// The file's sub-meshes: consecutive runs of `triangles` with the
    /// diffuse colour of their material (DAE, OBJ), when the file has one.
    pub groups: Vec<MeshGroup>,
}

/// A run of triangles of one material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshGroup {
    /// First triangle (index into [`TriangleMesh::triangles`]).
    pub first: usize,
    /// Number of triangles.
    pub count: usize,
    /// Linear-or-not RGBA as the file gives it (treated like URDF colours).
    pub rgba: Option<[f64; 4]>,
}

/// A geometric primitive in its own frame. Cylinders and capsules run along
/// their local Z axis, centred on the origin (URDF convention).
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// Rectangular box with the given half extents (m).
    Box {
        /// Half extents along X, Y, Z.
        half_extents: DVec3,
    },
    /// Cylinder along Z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Full length (m).
        length: f64,
    },
    /// Capsule along Z: a cylinder of `length` with hemispherical caps.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Length of the cylindrical part (m).
        length: f64,
    },
    /// Sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// Triangle mesh, shared between the visual and collision copies.
    Mesh(Arc<TriangleMesh>),
}

/// A placed geometry: `origin` is its pose in the link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// Pose of the geometry in the link frame.
    pub origin: DAffine3,
    /// The geometry.
    pub geometry: Geometry,
}

/// A visual element with an optional colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Visual {
    /// Placed geometry.
    pub shape: Shape,
    /// Linear RGBA in [0, 1], when the description gives one.
    pub rgba: Option<[f64; 4]>,
    /// Material name, when the description gives one.
    pub material: Option<String>,
}

/// One rigid link.
#[derive(Debug, Clone)]
pub struct Link {
    /// Name from the description.
    pub name: String,
    /// The joint whose child this link is (`None` for the root).
    pub parent_joint: Option<JointId>,
    /// Visual elements (the collision elements, uncoloured, when the
    /// description has no visual for this link).
    pub visuals: Vec<Visual>,
    /// Collision elements (the visuals, when the description has no
    /// collision element for this link).
    pub collisions: Vec<Shape>,
}

/// A kinematic tree with a designated serial chain from `base` to `tip`.
#[derive(Debug, Clone)]
pub struct RobotModel {
    /// Robot name.
    pub name: String,
    /// Where it was loaded from (`builtin:NAME` or a file path).
    pub source: String,
    links: Vec<Link>,
    joints: Vec<Joint>,
    base: LinkId,
    tip: LinkId,
    dofs: Vec<JointId>,
    /// Per link: bit `i` is set when dof `i` moves the link.
    dof_mask: Vec<u64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
    /// Inverse of the base link's pose in the root frame (identity when the
    /// base is the root); joints above the base are not actuated, so it is
    /// constant.
    base_from_root: DAffine3,
    /// What the loader chose for the user and says so (e.g. a package
    /// found beside the URDF).
    pub(crate) notes: Vec<String>,
    /// The base frame's pose in the world frame.
    world_from_base: DAffine3,
    /// `world_from_base * base_from_root`, kept with them.
    root_pose: DAffine3,
}

/// The largest number of actuated joints a chain may have.
pub const MAX_DOF: usize = 64;

impl RobotModel {
    /// Assemble a model from links and joints that are already validated and
    /// in topological order (root first, parents before children), with the
    /// chain's `dofs` listed base first. Used by the URDF loader.
    pub(crate) fn from_parts(
        name: String,
        source: String,
        links: Vec<Link>,
        mut joints: Vec<Joint>,
        base: LinkId,
        tip: LinkId,
        dofs: Vec<JointId>,
    ) -> Self {
        for (i, j) in dofs.iter().enumerate() {
            joints[j.0].dof = Some(i);
        }
        let mut dof_mask = vec![0u64; links.len()];
        for (i, link) in links.iter().enumerate() {
            if let Some(jid) = link.parent_joint {
                let joint = &joints[jid.0];
                let mut mask = dof_mask[joint.parent.0];
                if let Some(d) = joint.dof {
                    mask |= 1u64 << d;
                }
                dof_mask[i] = mask;
            }
        }
        let lim = |f: fn(&JointLimits) -> f64| dofs.iter().map(|j| f(&joints[j.0].limits)).collect();
        let lower = lim(|l| l.lower);
        let upper = lim(|l| l.upper);
        let velocity = lim(|l| l.velocity);
        let acceleration = lim(|l| l.acceleration);
        let mut root_from_base = DAffine3::IDENTITY;
        let mut link = base;
        while let Some(jid) = links[link.0].parent_joint {
            root_from_base = joints[jid.0].origin * root_from_base;
            link = joints[jid.0].parent;
        }
        Self {
            name,
            source,
            links,
            joints,
            base,
            tip,
            dofs,
            dof_mask,
            lower,
            upper,
            velocity,
            acceleration,
            base_from_root: root_from_base.inverse(),
            notes: Vec::new(),
            world_from_base: DAffine3::IDENTITY,
            root_pose: DAffine3::IDENTITY * root_from_base.inverse(),
        }
    }

    /// What the loader chose for the user and says so, one line each
    /// (e.g. `package://meshes/` found beside the URDF).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// Inverse of the base link's pose in the root frame (identity when the
    /// base is the root).
    pub fn base_from_root(&self) -> &DAffine3 {
        &self.base_from_root
    }

    /// The root link's pose in the world frame, where forward kinematics
    /// puts every link: the placement of the base frame in the world
    /// ([`RobotModel::set_placement`]) times [`RobotModel::base_from_root`].
    pub fn root_pose(&self) -> DAffine3 {
        self.root_pose
    }

    /// The base frame's pose in the world frame (identity: the robot at the
    /// world's origin).
    pub fn placement(&self) -> &DAffine3 {
        &self.world_from_base
    }

    /// Stand the robot's base frame at `world_from_base` in the world
    /// frame: link poses, joint axes and Jacobians are then in world
    /// coordinates.
    pub fn set_placement(&mut self, world_from_base: DAffine3) {
        self.world_from_base = world_from_base;
        self.root_pose = self.world_from_base * self.base_from_root;
    }

    /// Stand the robot on a pedestal: a cylinder of `radius` from the base
    /// frame's origin `height` m down along the world's −Z (m), added to
    /// the root link as a visual and a collision element, so that it is
    /// drawn and counted in every distance (the root never moves). Call it
    /// after [`RobotModel::set_placement`].
    pub fn add_pedestal(&mut self, height: f64, radius: f64) {
        let world = DAffine3::from_translation(self.world_from_base.translation - DVec3::Z * (0.5 * height));
        let shape = Shape {
            origin: self.root_pose().inverse() * world,
            geometry: Geometry::Cylinder { radius, length: height },
        };
        let root = &mut self.links[0];
        root.visuals.push(Visual {
            shape: shape.clone(),
            rgba: Some([0.28, 0.29, 0.31, 1.0]),
            material: Some("pedestal".into()),
        });
        root.collisions.push(shape);
    }

    /// All links, root first.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// All joints, in the order of their child links.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// One link.
    pub fn link(&self, id: LinkId) -> &Link {
        &self.links[id.0]
    }

    /// One joint.
    pub fn joint(&self, id: JointId) -> &Joint {
        &self.joints[id.0]
    }

    /// The link whose frame is the base frame of poses and Jacobians.
    pub fn base(&self) -> LinkId {
        self.base
    }

    /// The tool link at the end of the chain.
    pub fn tip(&self) -> LinkId {
        self.tip
    }

    /// Number of actuated joints (the length of `q`).
    pub fn dof(&self) -> usize {
        self.dofs.len()
    }

    /// The actuated joints, base first; `q[i]` is the position of `dofs()[i]`.
    pub fn dofs(&self) -> &[JointId] {
        &self.dofs
    }

    /// Name of actuated joint `i`.
    pub fn dof_name(&self, i: usize) -> &str {
        &self.joints[self.dofs[i].0].name
    }

    /// Bit `i` set when actuated joint `i` moves `link`.
    pub fn dof_mask(&self, link: LinkId) -> u64 {
        self.dof_mask[link.0]
    }

    /// Lower position limits of the actuated joints.
    pub fn lower_limits(&self) -> &[f64] {
        &self.lower
    }

    /// Upper position limits of the actuated joints.
    pub fn upper_limits(&self) -> &[f64] {
        &self.upper
    }

    /// Speed limits of the actuated joints (rad/s or m/s).
    pub fn velocity_limits(&self) -> &[f64] {
        &self.velocity
    }

    /// Acceleration limits of the actuated joints (∞ when none is given).
    pub fn acceleration_limits(&self) -> &[f64] {
        &self.acceleration
    }

    /// Replace the acceleration limits of the actuated joints (one per dof).
    pub fn set_acceleration_limits(&mut self, limits: &[f64]) {
        self.acceleration.copy_from_slice(limits);
    }

    /// Find a link by name.
    pub fn link_id(&self, name: &str) -> Option<LinkId> {
        self.links.iter().position(|l| l.name == name).map(LinkId)
    }

    /// The names of all links, in order (for messages).
    pub fn link_names(&self) -> Vec<&str> {
        self.links.iter().map(|l| l.name.as_str()).collect()
    }

    /// Whether `value` (rad or m) lies outside the position limits of
    /// actuated joint `i`, beyond [`LIMIT_TOLERANCE`].
    pub fn limit_violation(&self, i: usize, value: f64) -> Option<LimitViolation> {
        let joint = &self.joints[self.dofs[i].0];
        let (lower, upper) = (joint.limits.lower, joint.limits.upper);
        (value < lower - LIMIT_TOLERANCE || value > upper + LIMIT_TOLERANCE).then(|| LimitViolation {
            index: i,
            joint: joint.name.clone(),
            value,
            lower,
            upper,
            prismatic: joint.kind == JointKind::Prismatic,
        })
    }

    /// Every actuated joint of `q` outside its position limits, in order.
    pub fn outside_limits(&self, q: &[f64]) -> Vec<LimitViolation> {
        q.iter().enumerate().filter_map(|(i, v)| self.limit_violation(i, *v)).collect()
    }
}

/// How far (rad or m) a joint value may lie beyond its limits and still
/// count as inside them: round-off, not motion.
pub const LIMIT_TOLERANCE: f64 = 1e-9;

/// A joint value outside the joint's position limits.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitViolation {
    /// Index of the actuated joint (`q[index]`).
    pub index: usize,
    /// Its name.
    pub joint: String,
    /// The value (rad or m).
    pub value: f64,
    /// Its lower limit.
    pub lower: f64,
    /// Its upper limit.
    pub upper: f64,
    /// Whether the joint is prismatic (the values are metres).
    pub prismatic: bool,
}
