//! Forward kinematics and Jacobians, as free functions over a [`RobotModel`].
//!
//! Frames: every pose and vector is expressed in the robot's **base frame**
//! (the base link's frame, which safecell uses as the world frame). Units are
//! metres and radians. Jacobians are stored column by column, one column per
//! actuated joint: for a point `p` on a link, column `i` holds the linear
//! velocity of `p` (m/s) produced by a unit speed of joint `i`, and for a
//! frame the angular velocity (rad/s) as well. Joints that do not move the
//! link give zero columns.

use super::model::{JointKind, LinkId, RobotModel};
use crate::math::{DAffine3, DVec3};

/// The poses of all links for one joint configuration, plus the world axis
/// and origin of each actuated joint (what the Jacobians need).
#[derive(Debug, Clone)]
pub struct KinematicState {
    link_poses: Vec<DAffine3>,
    dof_axis: Vec<DVec3>,
    dof_origin: Vec<DVec3>,
}

impl KinematicState {
    /// Storage for `model`, initialised to the identity (call
    /// [`forward_kinematics`] before use).
    pub fn new(model: &RobotModel) -> Self {
        Self {
            link_poses: vec![DAffine3::IDENTITY; model.links().len()],
            dof_axis: vec![DVec3::Z; model.dof()],
            dof_origin: vec![DVec3::ZERO; model.dof()],
        }
    }

    /// Pose of a link frame in the base frame.
    pub fn link_pose(&self, link: LinkId) -> &DAffine3 {
        &self.link_poses[link.0]
    }

    /// Poses of all links, indexed by [`LinkId`].
    pub fn link_poses(&self) -> &[DAffine3] {
        &self.link_poses
    }

    /// Unit axis of actuated joint `i` in the base frame.
    pub fn joint_axis(&self, i: usize) -> DVec3 {
        self.dof_axis[i]
    }

    /// Origin of actuated joint `i`'s frame in the base frame.
    pub fn joint_origin(&self, i: usize) -> DVec3 {
        self.dof_origin[i]
    }
}

/// Compute the pose of every link for joint positions `q` (one per actuated
/// joint, rad or m). Movable joints that are not actuated sit at 0.
///
/// # Panics
/// When `q.len()` differs from `model.dof()`.
pub fn forward_kinematics(model: &RobotModel, q: &[f64], state: &mut KinematicState) {
    assert_eq!(q.len(), model.dof(), "joint vector length");
    state.link_poses[0] = model.root_pose();
    for (i, link) in model.links().iter().enumerate().skip(1) {
        let Some(jid) = link.parent_joint else { continue };
        let joint = model.joint(jid);
        let frame = state.link_poses[joint.parent.0] * joint.origin;
        let position = joint.dof.map_or(0.0, |d| q[d]);
        let motion = match joint.kind {
            JointKind::Revolute | JointKind::Continuous => DAffine3::from_axis_angle(joint.axis, position),
            JointKind::Prismatic => DAffine3::from_translation(joint.axis * position),
            JointKind::Fixed => DAffine3::IDENTITY,
        };
        if let Some(d) = joint.dof {
            state.dof_axis[d] = frame.matrix3 * joint.axis;
            state.dof_origin[d] = frame.translation;
        }
        state.link_poses[i] = if joint.kind == JointKind::Fixed { frame } else { frame * motion };
    }
}

/// The 3×n position Jacobian of the point `point` (base frame, m) rigidly
/// attached to `link`, written into `linear` (one column per actuated joint).
///
/// Revolute joint `i` contributes `aᵢ × (p − oᵢ)`, prismatic joint `i`
/// contributes `aᵢ`; joints that do not move `link` contribute zero.
///
/// # Panics
/// When `linear.len()` differs from `model.dof()`.
pub fn point_jacobian(model: &RobotModel, state: &KinematicState, link: LinkId, point: DVec3, linear: &mut [DVec3]) {
    assert_eq!(linear.len(), model.dof(), "Jacobian column count");
    let mask = model.dof_mask(link);
    for (i, col) in linear.iter_mut().enumerate() {
        *col = if mask & (1u64 << i) == 0 {
            DVec3::ZERO
        } else {
            let a = state.dof_axis[i];
            match model.joint(model.dofs()[i]).kind {
                JointKind::Prismatic => a,
                _ => a.cross(point - state.dof_origin[i]),
            }
        };
    }
}

/// The 6×n Jacobian of a frame on `link` whose origin is `point` (base
/// frame): linear velocity of the point in `linear`, angular velocity of the
/// link in `angular`.
///
/// # Panics
/// When a slice length differs from `model.dof()`.
pub fn frame_jacobian(
    model: &RobotModel,
    state: &KinematicState,
    link: LinkId,
    point: DVec3,
    linear: &mut [DVec3],
    angular: &mut [DVec3],
) {
    point_jacobian(model, state, link, point, linear);
    assert_eq!(angular.len(), model.dof(), "Jacobian column count");
    let mask = model.dof_mask(link);
    for (i, col) in angular.iter_mut().enumerate() {
        let moves = mask & (1u64 << i) != 0;
        let revolute = model.joint(model.dofs()[i]).kind != JointKind::Prismatic;
        *col = if moves && revolute { state.dof_axis[i] } else { DVec3::ZERO };
    }
}
