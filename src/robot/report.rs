//! A kinematics report (`safecell kin`): the pose of a link frame and the
//! 6×n Jacobian of a point on it at given joint positions, with the joints
//! found outside their limits. Kinematics is defined beyond the limits, so
//! those are reported, not refused.
//!
//! Frames: the robot's base frame; rows 0–2 of the Jacobian are the point's
//! linear velocity, rows 3–5 the link's angular velocity, one column per
//! actuated joint. Units: m, rad (m for prismatic joints).

use serde::Serialize;

use super::{KinematicState, LimitViolation, RobotModel, forward_kinematics, frame_jacobian};
use crate::math::{DVec3, quat_of};

/// How joint positions are given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum JointUnits {
    /// rad and m.
    #[default]
    Si,
    /// Degrees (revolute joints only).
    Degrees,
}

/// Why a report could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KinematicsError {
    /// Not one position per actuated joint.
    #[error("{given} joint positions given; {robot} has {joints} actuated joints ({names})")]
    Count {
        /// Positions given.
        given: usize,
        /// The robot's name.
        robot: String,
        /// Actuated joints.
        joints: usize,
        /// Their names, comma-separated.
        names: String,
    },
    /// Degrees given for a prismatic joint.
    #[error("joint \"{joint}\" is prismatic (metres): give the positions in rad and m instead of degrees")]
    Prismatic {
        /// The joint.
        joint: String,
    },
    /// The link named is not the robot's.
    #[error("unknown link \"{name}\" (links: {links})")]
    UnknownLink {
        /// The name given.
        name: String,
        /// The robot's links, comma-separated.
        links: String,
    },
}

impl crate::error::Kind for KinematicsError {
    fn kind(&self) -> crate::error::ErrorKind {
        crate::error::ErrorKind::Usage
    }
}

/// The report, as `safecell kin` prints it (JSON).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KinematicsReport {
    /// The robot's name.
    pub robot: String,
    /// The link reported.
    pub link: String,
    /// The actuated joints, in `q` order.
    pub joints: Vec<String>,
    /// Joint positions (rad, m).
    pub q: Vec<f64>,
    /// The link frame's origin (base frame, m).
    pub position: [f64; 3],
    /// Its orientation as a unit quaternion `[x, y, z, w]`.
    pub quaternion_xyzw: [f64; 4],
    /// The point, in the link's frame (m).
    pub point_local: [f64; 3],
    /// The point, in the base frame (m).
    pub point_world: [f64; 3],
    /// The 6×n Jacobian, row by row.
    pub jacobian: Vec<Vec<f64>>,
    /// The joints outside their limits, by name.
    pub outside_limits: Vec<String>,
    /// The same, with values and limits (not printed).
    #[serde(skip)]
    pub violations: Vec<LimitViolation>,
}

/// The report for `model` at `q` (in `units`), of `link` (default: the
/// tip) and of `point` in that link's frame (m).
pub fn kinematics_report(
    model: &RobotModel,
    q: &[f64],
    units: JointUnits,
    link: Option<&str>,
    point: DVec3,
) -> Result<KinematicsReport, KinematicsError> {
    let n = model.dof();
    let names: Vec<String> = (0..n).map(|i| model.dof_name(i).to_string()).collect();
    if units == JointUnits::Degrees
        && let Some(i) = (0..n).find(|&i| model.joint(model.dofs()[i]).kind == super::JointKind::Prismatic)
    {
        return Err(KinematicsError::Prismatic { joint: names[i].clone() });
    }
    if q.len() != n {
        return Err(KinematicsError::Count {
            given: q.len(),
            robot: model.name.clone(),
            joints: n,
            names: names.join(", "),
        });
    }
    let q: Vec<f64> = match units {
        JointUnits::Si => q.to_vec(),
        JointUnits::Degrees => q.iter().map(|v| v.to_radians()).collect(),
    };
    let link = match link {
        Some(name) => model.link_id(name).ok_or_else(|| KinematicsError::UnknownLink {
            name: name.to_string(),
            links: model.link_names().join(", "),
        })?,
        None => model.tip(),
    };
    let violations = model.outside_limits(&q);
    let mut kin = KinematicState::new(model);
    forward_kinematics(model, &q, &mut kin);
    let pose = kin.link_pose(link);
    let world = pose.transform_point3(point);
    let mut lin = vec![DVec3::ZERO; n];
    let mut ang = vec![DVec3::ZERO; n];
    frame_jacobian(model, &kin, link, world, &mut lin, &mut ang);
    let jacobian = (0..6).map(|r| (0..n).map(|c| if r < 3 { lin[c][r] } else { ang[c][r - 3] }).collect()).collect();
    let quat = quat_of(pose);
    Ok(KinematicsReport {
        robot: model.name.clone(),
        link: model.link(link).name.clone(),
        joints: names,
        q,
        position: pose.translation.to_array(),
        quaternion_xyzw: [quat.x, quat.y, quat.z, quat.w],
        point_local: point.to_array(),
        point_world: world.to_array(),
        jacobian,
        outside_limits: violations.iter().map(|v| v.joint.clone()).collect(),
        violations,
    })
}
