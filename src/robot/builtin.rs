//! Robots bundled with safecell, loaded as `builtin:NAME`.
//!
//! Each is a URDF under `assets/robots/NAME/`, embedded in the binary so
//! that it works from any directory.

use std::path::Path;

use super::RobotError;
use super::model::RobotModel;
use super::urdf::{ChainSpec, PackageMap, load_str};

/// `(name, URDF text)` of every bundled robot.
const BUILTINS: &[(&str, &str)] = &[
    ("fanuc_m710ic50", include_str!("../../assets/robots/fanuc_m710ic50/fanuc_m710ic50.urdf")),
    ("cobot7", include_str!("../../assets/robots/cobot7/cobot7.urdf")),
];

/// Names of the bundled robots.
pub fn names() -> impl Iterator<Item = &'static str> {
    BUILTINS.iter().map(|(n, _)| *n)
}

/// The URDF text of a bundled robot.
pub fn urdf_text(name: &str) -> Option<&'static str> {
    BUILTINS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Load a bundled robot.
pub fn load(name: &str, chain: &ChainSpec) -> Result<RobotModel, RobotError> {
    let text = urdf_text(name).ok_or_else(|| RobotError::UnknownBuiltin {
        name: name.to_string(),
        available: names().collect::<Vec<_>>().join(", "),
    })?;
    let label = format!("builtin:{name}");
    load_str(text, Path::new(&label), None, chain, &PackageMap::new())
}
