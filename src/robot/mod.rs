//! Robot models: loading (URDF or bundled), forward kinematics and Jacobians.
//!
//! * [`model`]: the static model, flat arrays of links and joints.
//! * [`urdf`]: the only code that touches `urdf-rs`; resolves `package://`.
//! * [`mesh`]: mesh files (STL, OBJ, DAE) through `mesh-loader`.
//! * [`kinematics`]: forward kinematics of every link, the 6×n frame Jacobian
//!   and the 3×n Jacobian of any point on any link.
//! * [`builtin`]: robots bundled with safecell (the FANUC M-710iC/50).
//! * [`report`]: a link's pose and Jacobian at given joint positions, with
//!   the joints outside their limits (`safecell kin`).

pub mod builtin;
pub mod kinematics;
pub mod mesh;
pub mod model;
pub mod report;
pub mod urdf;

use std::path::{Path, PathBuf};

pub use kinematics::{KinematicState, forward_kinematics, frame_jacobian, point_jacobian};
pub use model::{
    Geometry, Joint, JointId, JointKind, JointLimits, LIMIT_TOLERANCE, LimitViolation, Link, LinkId, RobotModel, Shape,
};
pub use urdf::PackageMap;

/// Everything that can go wrong while loading a robot. Each variant names the
/// file and the element at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RobotError {
    /// The robot file could not be read.
    #[error("{path}: cannot read robot description: {source}")]
    Read {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The file is not well-formed URDF.
    #[error("{path}: malformed URDF: {message}")]
    Malformed {
        /// File.
        path: PathBuf,
        /// Parser message.
        message: String,
    },
    /// A semantic problem with one element of the description.
    #[error("{path}: {element}: {reason}")]
    Invalid {
        /// File.
        path: PathBuf,
        /// The element, e.g. `joint "joint_2"` or `link "link_3" collision 0`.
        element: String,
        /// What is wrong.
        reason: String,
    },
    /// A mesh file referenced by the description does not exist.
    #[error("{path}: {element}: mesh \"{uri}\" not found (looked for {resolved})")]
    MeshNotFound {
        /// The URDF file.
        path: PathBuf,
        /// The element that references the mesh.
        element: String,
        /// The URI as written.
        uri: String,
        /// Where it was looked for.
        resolved: String,
    },
    /// A mesh file exists but could not be loaded.
    #[error("{path}: {element}: cannot load mesh {file}: {message}")]
    MeshLoad {
        /// The URDF file.
        path: PathBuf,
        /// The element that references the mesh.
        element: String,
        /// The mesh file.
        file: PathBuf,
        /// Loader message.
        message: String,
    },
    /// `builtin:NAME` with an unknown NAME.
    #[error("unknown built-in robot \"{name}\" (available: {available})")]
    UnknownBuiltin {
        /// Requested name.
        name: String,
        /// Names that exist.
        available: String,
    },
}

impl crate::error::Kind for RobotError {
    fn kind(&self) -> crate::error::ErrorKind {
        crate::error::ErrorKind::Input
    }
}

/// Where a robot comes from and which chain of it to control.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RobotSource {
    /// `builtin:NAME` or a path to a URDF file.
    pub model: String,
    /// Base link of the chain (default: the root link).
    pub base_link: Option<String>,
    /// Tip link of the chain (default: the single leaf below the base).
    pub tip_link: Option<String>,
    /// `package://` roots, in addition to `ROS_PACKAGE_PATH`.
    pub packages: PackageMap,
}

/// Load a robot model. Relative paths in `source.model` are taken relative
/// to `base_dir` (typically the scenario's directory).
pub fn load(source: &RobotSource, base_dir: &Path) -> Result<RobotModel, RobotError> {
    load_as(source, base_dir, false)
}

/// [`load`], skipping the visual meshes of links that have collision
/// geometry with `collision_only` (see [`urdf::ChainSpec::collision_only`]).
pub fn load_as(source: &RobotSource, base_dir: &Path, collision_only: bool) -> Result<RobotModel, RobotError> {
    let chain =
        urdf::ChainSpec { base_link: source.base_link.clone(), tip_link: source.tip_link.clone(), collision_only };
    if let Some(name) = source.model.strip_prefix("builtin:") {
        return builtin::load(name, &chain);
    }
    let path = if Path::new(&source.model).is_absolute() {
        PathBuf::from(&source.model)
    } else {
        base_dir.join(&source.model)
    };
    urdf::load_file(&path, &chain, &source.packages)
}
