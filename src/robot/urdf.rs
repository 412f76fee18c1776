//! URDF → [`RobotModel`]: the only file that touches `urdf-rs`.
//!
//! Supported: `revolute`, `continuous`, `prismatic` and `fixed` joints; the
//! URDF origin convention (xyz, then rpy as extrinsic X-Y-Z); joint limits
//! (URDF 1.2 `acceleration` included); `box`, `cylinder`, `sphere`, `capsule`
//! and `mesh` geometry; materials by colour, inline or by name. Mesh
//! filenames may be `package://NAME/...` (resolved from [`PackageMap`], then
//! `ROS_PACKAGE_PATH`), `file:///abs/path`, absolute, or relative to the URDF
//! file's directory.
//!
//! Ignored: inertial data, dynamics, calibration, safety controllers,
//! textures, `mimic` on joints that are not actuated. Rejected with an error
//! that names the element: `floating`, `planar` and `spherical` joints, a
//! `mimic` joint on the controlled chain, kinematic loops, several roots,
//! references to unknown links, missing speed limits on actuated joints.

use std::collections::{HashMap, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::RobotError;
use super::mesh;
use super::model::{
    Geometry, Joint, JointId, JointKind, JointLimits, Link, LinkId, RobotModel, Shape, TriangleMesh, Visual,
};
use crate::math::{DVec3, pose_from_xyz_rpy};

/// Which chain of the tree to control, and what of the description to
/// read.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ChainSpec {
    /// Base link (default: the root).
    pub base_link: Option<String>,
    /// Tip link (default: the single leaf below the base).
    pub tip_link: Option<String>,
    /// Skip the visual elements (their meshes are not read) of every link
    /// that has collision elements: its visuals are then its collision
    /// shapes. For work that draws nothing (a sweep), where the visual
    /// meshes are most of the loading time.
    pub collision_only: bool,
}

/// Roots for `package://NAME/...` URIs.
///
/// Explicit entries (from `--package-path NAME=DIR` or the scenario) come
/// first; then each directory of `ROS_PACKAGE_PATH` is tried as `DIR/NAME`,
/// or as the package itself when its last component is `NAME`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PackageMap {
    explicit: Vec<(String, PathBuf)>,
    search: Vec<PathBuf>,
}

impl PackageMap {
    /// An empty map (no `ROS_PACKAGE_PATH`).
    pub fn new() -> Self {
        Self::default()
    }

    /// A map that also searches the directories of the `ROS_PACKAGE_PATH`
    /// environment variable (colon-separated), when it is set.
    pub fn from_env() -> Self {
        let mut map = Self::new();
        if let Some(value) = std::env::var_os("ROS_PACKAGE_PATH") {
            map.search = std::env::split_paths(&value).filter(|p| !p.as_os_str().is_empty()).collect();
        }
        map
    }

    /// Add `package://name/` → `dir/`. Later insertions of the same name win.
    pub fn insert(&mut self, name: impl Into<String>, dir: impl Into<PathBuf>) {
        self.explicit.insert(0, (name.into(), dir.into()));
    }

    /// Parse a `NAME=DIR` argument.
    pub fn parse_entry(arg: &str) -> Result<(String, PathBuf), String> {
        match arg.split_once('=') {
            Some((name, dir)) if !name.is_empty() && !dir.is_empty() => Ok((name.to_string(), PathBuf::from(dir))),
            _ => Err(format!("expected NAME=DIR, got \"{arg}\"")),
        }
    }

    /// Directory of package `name`, if known.
    pub fn resolve(&self, name: &str) -> Option<PathBuf> {
        if let Some((_, dir)) = self.explicit.iter().find(|(n, _)| n == name) {
            return Some(dir.clone());
        }
        for dir in &self.search {
            let candidate = dir.join(name);
            if candidate.is_dir() {
                return Some(candidate);
            }
            if dir.file_name().is_some_and(|f| f == name) && dir.is_dir() {
                return Some(dir.clone());
            }
        }
        None
    }
}

/// Load a URDF file.
pub fn load_file(path: &Path, chain: &ChainSpec, packages: &PackageMap) -> Result<RobotModel, RobotError> {
    let text = std::fs::read_to_string(path).map_err(|source| RobotError::Read { path: path.to_path_buf(), source })?;
    let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    load_str(&text, path, Some(&base_dir), chain, packages)
}

/// Load URDF text. `path` names the description in messages; relative mesh
/// paths are resolved against `base_dir` (an error when it is `None`).
pub fn load_str(
    text: &str,
    path: &Path,
    base_dir: Option<&Path>,
    chain: &ChainSpec,
    packages: &PackageMap,
) -> Result<RobotModel, RobotError> {
    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| RobotError::Malformed { path: path.to_path_buf(), message: e.to_string() })?;
    let ctx = Ctx { path, base_dir, packages, collision_only: chain.collision_only, notes: Default::default() };
    let mut model = ctx.convert(robot, chain)?;
    model.notes = ctx.notes.into_inner();
    Ok(model)
}

struct Ctx<'a> {
    path: &'a Path,
    base_dir: Option<&'a Path>,
    packages: &'a PackageMap,
    collision_only: bool,
    /// What the loader chose for the user and says so (a package found
    /// beside the URDF).
    notes: std::cell::RefCell<Vec<String>>,
}

/// Where `package://NAME/TAIL` points when no package `NAME` is given, as
/// urdf-viz and PyBullet read it: the first of the URDF's folder and its
/// ancestors that holds a folder `NAME` with `TAIL` in it (PyBullet's
/// `package://meshes/x.stl` beside the URDF), or that is itself named
/// `NAME` and holds `TAIL` (a ROS package the URDF sits in).
fn package_near(urdf_dir: &Path, name: &str, tail: &str) -> Option<PathBuf> {
    let start = std::path::absolute(urdf_dir).unwrap_or_else(|_| urdf_dir.to_path_buf());
    for dir in start.ancestors() {
        let inside = dir.join(name);
        if inside.join(tail).is_file() {
            return Some(inside);
        }
        if dir.file_name().is_some_and(|f| f == name) && dir.join(tail).is_file() {
            return Some(dir.to_path_buf());
        }
    }
    None
}

impl Ctx<'_> {
    fn invalid(&self, element: impl Into<String>, reason: impl Into<String>) -> RobotError {
        RobotError::Invalid { path: self.path.to_path_buf(), element: element.into(), reason: reason.into() }
    }

    fn convert(&self, robot: urdf_rs::Robot, chain: &ChainSpec) -> Result<RobotModel, RobotError> {
        if robot.links.is_empty() {
            return Err(self.invalid(format!("robot \"{}\"", robot.name), "has no <link>"));
        }
        // Names → indices in file order.
        let mut link_index: HashMap<&str, usize> = HashMap::new();
        for (i, link) in robot.links.iter().enumerate() {
            if link_index.insert(link.name.as_str(), i).is_some() {
                return Err(self.invalid(format!("link \"{}\"", link.name), "is defined twice"));
            }
        }
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
        let mut joint_names: HashMap<&str, ()> = HashMap::new();
        for (ji, joint) in robot.joints.iter().enumerate() {
            let element = format!("joint \"{}\"", joint.name);
            if joint_names.insert(joint.name.as_str(), ()).is_some() {
                return Err(self.invalid(element, "is defined twice"));
            }
            let find = |name: &str, role: &str| {
                link_index.get(name).copied().ok_or_else(|| {
                    self.invalid(&element, format!("{role} link \"{name}\" is not defined by any <link>"))
                })
            };
            let parent = find(&joint.parent.link, "parent")?;
            let child = find(&joint.child.link, "child")?;
            if parent == child {
                return Err(
                    self.invalid(element, format!("connects link \"{}\" to itself (kinematic loop)", joint.child.link))
                );
            }
            if let Some(other) = parent_joint[child] {
                return Err(self.invalid(
                    element,
                    format!(
                        "link \"{}\" already has parent joint \"{}\" (kinematic loop: URDF describes trees only)",
                        joint.child.link, robot.joints[other].name
                    ),
                ));
            }
            parent_joint[child] = Some(ji);
            children[parent].push(ji);
        }
        let roots: Vec<usize> = (0..robot.links.len()).filter(|&i| parent_joint[i].is_none()).collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => {
                return Err(self.invalid(
                    format!("robot \"{}\"", robot.name),
                    "every link has a parent joint (kinematic loop): there is no root link",
                ));
            }
            many => {
                let names: Vec<_> = many.iter().map(|&i| format!("\"{}\"", robot.links[i].name)).collect();
                return Err(self.invalid(
                    format!("robot \"{}\"", robot.name),
                    format!("has several root links ({}): joints must connect them into one tree", names.join(", ")),
                ));
            }
        };
        // Breadth-first order from the root.
        let mut order = Vec::with_capacity(robot.links.len());
        let mut queue = VecDeque::from([root]);
        while let Some(l) = queue.pop_front() {
            order.push(l);
            for &ji in &children[l] {
                queue.push_back(link_index[robot.joints[ji].child.link.as_str()]);
            }
        }
        if order.len() != robot.links.len() {
            let mut reached = vec![false; robot.links.len()];
            for &l in &order {
                reached[l] = true;
            }
            let cyclic: Vec<_> = (0..robot.links.len())
                .filter(|&i| !reached[i])
                .map(|i| format!("\"{}\"", robot.links[i].name))
                .collect();
            return Err(self.invalid(
                format!("links {}", cyclic.join(", ")),
                "form a kinematic loop (each has a parent, none reaches the root)",
            ));
        }
        let mut new_index = vec![0usize; robot.links.len()];
        for (new, &old) in order.iter().enumerate() {
            new_index[old] = new;
        }
        let materials: HashMap<&str, [f64; 4]> =
            robot.materials.iter().filter_map(|m| m.color.as_ref().map(|c| (m.name.as_str(), c.rgba.0))).collect();

        // Joints in the order of their child links; links with remapped ids.
        let mut joints = Vec::with_capacity(robot.joints.len());
        let mut links = Vec::with_capacity(robot.links.len());
        for &old in &order {
            let ul = &robot.links[old];
            let parent = parent_joint[old].map(|ji| {
                let uj = &robot.joints[ji];
                (ji, uj, LinkId(new_index[link_index[uj.parent.link.as_str()]]))
            });
            let parent_id = match parent {
                Some((_, uj, parent_link)) => {
                    joints.push(self.joint(uj, parent_link, LinkId(new_index[old]))?);
                    Some(JointId(joints.len() - 1))
                }
                None => None,
            };
            links.push(self.link(ul, parent_id, &materials)?);
        }

        // The controlled chain.
        let by_name = |name: &str, role: &str| {
            links.iter().position(|l: &Link| l.name == name).map(LinkId).ok_or_else(|| {
                let names: Vec<_> = links.iter().map(|l| l.name.as_str()).collect();
                self.invalid(format!("{role} link \"{name}\""), format!("unknown link (links: {})", names.join(", ")))
            })
        };
        let base = match &chain.base_link {
            Some(name) => by_name(name, "base")?,
            None => LinkId(0),
        };
        let is_below = |mut link: LinkId, ancestor: LinkId| loop {
            if link == ancestor {
                return true;
            }
            match links[link.0].parent_joint {
                Some(j) => link = joints[j.0].parent,
                None => return false,
            }
        };
        let tip = match &chain.tip_link {
            Some(name) => {
                let tip = by_name(name, "tip")?;
                if !is_below(tip, base) {
                    return Err(self.invalid(
                        format!("tip link \"{name}\""),
                        format!("is not below base link \"{}\"", links[base.0].name),
                    ));
                }
                tip
            }
            None => {
                let has_child: Vec<bool> = {
                    let mut v = vec![false; links.len()];
                    for j in &joints {
                        v[j.parent.0] = true;
                    }
                    v
                };
                let leaves: Vec<LinkId> =
                    (0..links.len()).map(LinkId).filter(|&l| !has_child[l.0] && is_below(l, base)).collect();
                match leaves.as_slice() {
                    [only] => *only,
                    many => {
                        let names: Vec<_> = many.iter().map(|l| format!("\"{}\"", links[l.0].name)).collect();
                        return Err(self.invalid(
                            format!("robot \"{}\"", robot.name),
                            format!(
                                "has several leaf links ({}): choose the tool with robot.tip_link (kin: --tip)",
                                names.join(", ")
                            ),
                        ));
                    }
                }
            }
        };
        let mut dofs = Vec::new();
        let mut link = tip;
        while link != base {
            let Some(jid) = links[link.0].parent_joint else { break };
            let joint = &joints[jid.0];
            if joint.kind.is_movable() {
                let uj = robot.joints.iter().find(|u| u.name == joint.name);
                if uj.is_some_and(|u| u.mimic.is_some()) {
                    return Err(self.invalid(
                        format!("joint \"{}\"", joint.name),
                        "is a mimic joint on the controlled chain (not supported)",
                    ));
                }
                if !(joint.limits.velocity.is_finite() && joint.limits.velocity > 0.0) {
                    return Err(self.invalid(
                        format!("joint \"{}\"", joint.name),
                        "needs <limit velocity=\"...\"> > 0: it is the speed limit the controller respects",
                    ));
                }
                dofs.push(jid);
            }
            link = joint.parent;
        }
        dofs.reverse();
        if dofs.len() > super::model::MAX_DOF {
            return Err(self.invalid(
                format!("robot \"{}\"", robot.name),
                format!("chain has {} actuated joints (at most {})", dofs.len(), super::model::MAX_DOF),
            ));
        }
        Ok(RobotModel::from_parts(robot.name.clone(), self.path.display().to_string(), links, joints, base, tip, dofs))
    }

    fn joint(&self, uj: &urdf_rs::Joint, parent: LinkId, child: LinkId) -> Result<Joint, RobotError> {
        let element = format!("joint \"{}\"", uj.name);
        let kind = match uj.joint_type {
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            ref other => {
                return Err(self.invalid(
                    element,
                    format!("joint type {other:?} is not supported (revolute, continuous, prismatic, fixed)")
                        .to_lowercase(),
                ));
            }
        };
        let axis = DVec3::from_array(uj.axis.xyz.0);
        let mut limits = JointLimits {
            lower: uj.limit.lower,
            upper: uj.limit.upper,
            velocity: uj.limit.velocity,
            acceleration: uj.limit.acceleration,
        };
        if kind.is_movable() {
            if !(axis.is_finite() && axis.length() > 1e-9) {
                return Err(self.invalid(element, "axis must be a non-zero vector"));
            }
            if kind == JointKind::Continuous {
                limits.lower = f64::NEG_INFINITY;
                limits.upper = f64::INFINITY;
            } else if limits.lower.is_nan() || limits.upper.is_nan() || limits.lower > limits.upper {
                return Err(self.invalid(
                    element,
                    format!("limit lower = {} must not exceed upper = {}", limits.lower, limits.upper),
                ));
            }
            if limits.acceleration.is_nan() || limits.acceleration <= 0.0 {
                return Err(self.invalid(element, "limit acceleration must be > 0"));
            }
        }
        if !uj.origin.xyz.0.iter().chain(uj.origin.rpy.0.iter()).all(|v| v.is_finite()) {
            return Err(self.invalid(element, "origin must be finite"));
        }
        Ok(Joint {
            name: uj.name.clone(),
            kind,
            parent,
            child,
            origin: pose_from_xyz_rpy(uj.origin.xyz.0, uj.origin.rpy.0),
            axis: if kind.is_movable() { axis.normalize() } else { DVec3::X },
            limits,
            dof: None,
        })
    }

    fn link(
        &self,
        ul: &urdf_rs::Link,
        parent_joint: Option<JointId>,
        materials: &HashMap<&str, [f64; 4]>,
    ) -> Result<Link, RobotError> {
        let skip_visuals = self.collision_only && !ul.collision.is_empty();
        let mut visuals = Vec::with_capacity(ul.visual.len());
        for (i, v) in ul.visual.iter().enumerate().filter(|_| !skip_visuals) {
            let element = format!("link \"{}\" visual {i}", ul.name);
            let shape = self.shape(&element, &v.origin, &v.geometry)?;
            let (rgba, material) = match &v.material {
                Some(m) => (
                    m.color.as_ref().map(|c| c.rgba.0).or_else(|| materials.get(m.name.as_str()).copied()),
                    (!m.name.is_empty()).then(|| m.name.clone()),
                ),
                None => (None, None),
            };
            visuals.push(Visual { shape, rgba, material });
        }
        let mut collisions = Vec::with_capacity(ul.collision.len());
        for (i, c) in ul.collision.iter().enumerate() {
            let element = format!("link \"{}\" collision {i}", ul.name);
            collisions.push(self.shape(&element, &c.origin, &c.geometry)?);
        }
        if collisions.is_empty() {
            collisions = visuals.iter().map(|v| v.shape.clone()).collect();
        } else if visuals.is_empty() {
            // Draw what collides, so no part of the robot is invisible.
            visuals = collisions.iter().map(|s| Visual { shape: s.clone(), rgba: None, material: None }).collect();
        }
        Ok(Link { name: ul.name.clone(), parent_joint, visuals, collisions })
    }

    fn shape(&self, element: &str, origin: &urdf_rs::Pose, geometry: &urdf_rs::Geometry) -> Result<Shape, RobotError> {
        if !origin.xyz.0.iter().chain(origin.rpy.0.iter()).all(|v| v.is_finite()) {
            return Err(self.invalid(element, "origin must be finite"));
        }
        let positive = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(self.invalid(element, format!("{what} = {v}: must be > 0")))
            }
        };
        let geometry = match geometry {
            urdf_rs::Geometry::Box { size } => {
                let [x, y, z] = size.0;
                Geometry::Box {
                    half_extents: DVec3::new(
                        positive("box size x", x)?,
                        positive("box size y", y)?,
                        positive("box size z", z)?,
                    ) * 0.5,
                }
            }
            urdf_rs::Geometry::Cylinder { radius, length } => Geometry::Cylinder {
                radius: positive("cylinder radius", *radius)?,
                length: positive("cylinder length", *length)?,
            },
            urdf_rs::Geometry::Capsule { radius, length } => Geometry::Capsule {
                radius: positive("capsule radius", *radius)?,
                length: if *length >= 0.0 && length.is_finite() {
                    *length
                } else {
                    return Err(self.invalid(element, format!("capsule length = {length}: must be >= 0")));
                },
            },
            urdf_rs::Geometry::Sphere { radius } => Geometry::Sphere { radius: positive("sphere radius", *radius)? },
            urdf_rs::Geometry::Mesh { filename, scale } => {
                let scale = scale.map(|s| s.0).unwrap_or([1.0; 3]);
                for (axis, s) in ["x", "y", "z"].iter().zip(scale) {
                    positive(&format!("mesh scale {axis}"), s)?;
                }
                Geometry::Mesh(Arc::new(self.mesh(element, filename, DVec3::from_array(scale))?))
            }
        };
        Ok(Shape { origin: pose_from_xyz_rpy(origin.xyz.0, origin.rpy.0), geometry })
    }

    fn mesh(&self, element: &str, uri: &str, scale: DVec3) -> Result<TriangleMesh, RobotError> {
        let file = self.resolve_uri(element, uri)?;
        if !file.is_file() {
            return Err(RobotError::MeshNotFound {
                path: self.path.to_path_buf(),
                element: element.to_string(),
                uri: uri.to_string(),
                resolved: file.display().to_string(),
            });
        }
        mesh::load(&file, uri, scale).map_err(|message| RobotError::MeshLoad {
            path: self.path.to_path_buf(),
            element: element.to_string(),
            file: file.clone(),
            message,
        })
    }

    fn resolve_uri(&self, element: &str, uri: &str) -> Result<PathBuf, RobotError> {
        if let Some(rest) = uri.strip_prefix("package://") {
            let (package, tail) = rest.split_once('/').unwrap_or((rest, ""));
            if let Some(dir) = self.packages.resolve(package) {
                return Ok(dir.join(tail));
            }
            if let Some(dir) = self.base_dir.and_then(|d| package_near(d, package, tail)) {
                let mut notes = self.notes.borrow_mut();
                let note = format!(
                    "package \"{package}\" is not given: package://{package}/ resolved to {} (found from the \
                     URDF's folder; pass --package-path {package}=DIR to choose another)",
                    dir.display()
                );
                if !notes.contains(&note) {
                    notes.push(note);
                }
                return Ok(dir.join(tail));
            }
            return Err(self.invalid(
                element,
                format!(
                    "mesh \"{uri}\": package \"{package}\" is unknown (nor found in the URDF's folder or above \
                     it): pass --package-path {package}=DIR (or set robot.package_paths in the scenario), or add \
                     its parent directory to ROS_PACKAGE_PATH"
                ),
            ));
        }
        if let Some(abs) = uri.strip_prefix("file://") {
            return Ok(PathBuf::from(abs));
        }
        if uri.contains("://") {
            return Err(
                self.invalid(element, format!("mesh \"{uri}\": only package://, file:// and paths are supported"))
            );
        }
        let p = Path::new(uri);
        if p.is_absolute() {
            return Ok(p.to_path_buf());
        }
        match self.base_dir {
            Some(dir) => Ok(dir.join(p)),
            None => {
                Err(self
                    .invalid(element, format!("mesh \"{uri}\": relative path in a description without a directory")))
            }
        }
    }
}
