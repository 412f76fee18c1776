//! The paper's potential-field controller (eq. 1–8).
//!
//! Attraction at the tool centre point (TCP):
//! `e = p_tcp − p_goal`, `v_att = v_ff − Kp e − Ki ∫e dt` (eq. 1–2, plus an
//! optional feed-forward of the goal's own velocity when the goal moves),
//! optionally `ω_att = Kr · rot(goal ← tool)` to hold the tool orientation
//! (`kp_rot = 0` gives the paper's position-only law), mapped to joint
//! speeds by damped least squares on the tool Jacobian (eq. 3).
//!
//! Repulsion at the robot point closest to the co-worker P_r:
//! `f_rep = k_rep (d0/d_min − 1)` for `d_min < d0`, else 0 (eq. 5),
//! saturated at `f_rep_max` (it would diverge as `d_min → 0`; at and below
//! contact it equals `f_rep_max`); `v_rep = f_rep S` (eq. 6) with S the unit
//! direction from the co-worker to the robot; mapped through the 3×n
//! Jacobian of P_r on its link (eq. 7, whose `v_e.att` is a misprint for
//! `v_rep`). The joint speeds add (eq. 8).
//!
//! Several repulsors (the `multi_point` strategy) each map through their
//! own point Jacobian and all add. The attraction's joint speeds may be
//! scaled by a factor s ∈ [0, 1] (the `ssm_scaling` strategy).
//!
//! Anti-windup: the integral is frozen while repulsion acts, the attraction
//! is saturated at `max_tcp_speed` or scaled (s < 1), and each component is
//! clamped to ±`integral_limit`.
//!
//! Units: positions m, velocities m/s, `Kp` 1/s, `Ki` 1/s², `k_rep` and
//! `f_rep` m/s (the paper's "force" is a velocity command), λ m.

use crate::control::dls;
use crate::geometry::Proximity;
use crate::math::{DQuat, DVec3, rotation_error};
use crate::robot::{KinematicState, LinkId, RobotModel, point_jacobian};

/// Gains of the potential field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldParams {
    /// Diagonal of Kp (1/s).
    pub kp: DVec3,
    /// Diagonal of Ki (1/s²).
    pub ki: DVec3,
    /// Orientation gain (1/s); 0 disables orientation holding.
    pub kp_rot: f64,
    /// DLS damping λ (m).
    pub lambda: f64,
    /// Repulsion gain k_rep (m/s).
    pub k_rep: f64,
    /// Activation distance d0 (m).
    pub d0: f64,
    /// Saturation of f_rep (m/s).
    pub f_rep_max: f64,
    /// Clamp of each component of ∫e dt (m·s).
    pub integral_limit: f64,
    /// Largest attraction speed |v_att| (m/s).
    pub max_tcp_speed: f64,
    /// k_n: gain of the null-space term that keeps a redundant arm's
    /// joints away from their limits (1/s; 0 = off). Acts only when the arm
    /// has more joints than the attraction has rows (3, or 6 with
    /// `kp_rot` > 0).
    pub null_space_gain: f64,
}

impl FieldParams {
    /// Repulsion magnitude f_rep for a signed distance `d` (m): eq. 5,
    /// saturated at `f_rep_max` (also at and below contact); `k_rep = 0`
    /// turns repulsion off entirely.
    pub fn repulsion(&self, d: f64) -> f64 {
        if d >= self.d0 || self.k_rep == 0.0 {
            0.0
        } else if d <= 0.0 {
            self.f_rep_max
        } else {
            (self.k_rep * (self.d0 / d - 1.0)).min(self.f_rep_max)
        }
    }
}

/// What the attraction pulls the tool towards.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Goal {
    /// Goal position p_goal (m, world).
    pub position: DVec3,
    /// Goal velocity, fed forward (m/s, world; zero for a fixed goal).
    pub velocity: DVec3,
    /// Goal orientation of the tool frame (used when `kp_rot > 0`).
    pub orientation: DQuat,
}

/// The tool as the controller sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tool {
    /// Link the TCP is attached to.
    pub link: LinkId,
    /// TCP position (m, world).
    pub position: DVec3,
    /// Tool frame orientation.
    pub rotation: DQuat,
}

/// Inputs of one controller evaluation.
#[derive(Debug, Clone, Copy)]
pub struct FieldInput<'a> {
    /// Robot model.
    pub model: &'a RobotModel,
    /// Joint positions q_k (rad or m), in `q1..qn` order.
    pub q: &'a [f64],
    /// Kinematics at the current joint positions.
    pub kinematics: &'a KinematicState,
    /// The tool.
    pub tool: Tool,
    /// Linear columns of the tool's Jacobian at the TCP (world, m/rad or
    /// m/m), one per actuated joint.
    pub tool_linear: &'a [DVec3],
    /// Angular columns of the tool's Jacobian (world, rad/rad; zero for a
    /// prismatic joint).
    pub tool_angular: &'a [DVec3],
    /// The goal.
    pub goal: Goal,
    /// The robot–co-worker pairs the repulsion acts on, each at the
    /// distance it responds to (the paper: the one closest pair).
    pub repulsors: &'a [Proximity],
    /// s: scale of the attraction's joint speeds (1 = the paper's law).
    pub attraction_scale: f64,
    /// Control period (s).
    pub dt: f64,
}

/// The terms of one evaluation, for logging.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FieldTerms {
    /// e = p_tcp − p_goal (m).
    pub error: DVec3,
    /// v_att after saturation (m/s).
    pub v_att: DVec3,
    /// ω_att (rad/s).
    pub w_att: DVec3,
    /// f_rep (m/s); with several repulsors, the largest.
    pub f_rep: f64,
    /// v_rep = f_rep S (m/s); with several repulsors, their sum.
    pub v_rep: DVec3,
    /// Whether v_att hit `max_tcp_speed`.
    pub saturated: bool,
}

/// The potential field's scratch buffers (no state: the integral ∫e dt,
/// which is state, is passed to [`PotentialField::command`]).
#[derive(Debug, Clone)]
pub struct PotentialField {
    point_linear: Vec<DVec3>,
    qd_rep: Vec<f64>,
    null: Vec<f64>,
}

impl PotentialField {
    /// Scratch for a robot with `dof` actuated joints.
    pub fn new(dof: usize) -> Self {
        Self { point_linear: vec![DVec3::ZERO; dof], qd_rep: vec![0.0; dof], null: vec![0.0; dof] }
    }

    /// Evaluate eq. 1–8 and write q̇ = q̇_att + q̇_rep into `qd`; `integral`
    /// is ∫e dt (m·s), updated unless the anti-windup holds it.
    pub fn command(
        &mut self,
        params: &FieldParams,
        integral: &mut DVec3,
        input: &FieldInput<'_>,
        qd: &mut [f64],
    ) -> FieldTerms {
        let FieldInput { model, q, kinematics, tool, tool_linear, tool_angular, goal, repulsors, attraction_scale, dt } =
            *input;
        // Attraction (eq. 1–3).
        let error = tool.position - goal.position;
        let mut v_att = goal.velocity - params.kp * error - params.ki * *integral;
        let speed = v_att.length();
        let saturated = speed > params.max_tcp_speed;
        if saturated {
            v_att *= params.max_tcp_speed / speed;
        }
        let rows = if params.kp_rot > 0.0 { 6 } else { 3 };
        let null_space = params.null_space_gain > 0.0 && qd.len() > rows;
        // With the null space, J Jᵀ's off-diagonal part, which its solve
        // shares with the attraction's (the same J, another damping).
        let gram = (rows == 6 && null_space).then(|| dls::Gram6::of(tool_linear, tool_angular));
        let w_att = if rows == 6 {
            let w = rotation_error(goal.orientation, tool.rotation) * params.kp_rot;
            match &gram {
                Some(gram) => dls::solve6_with(gram, tool_linear, tool_angular, params.lambda, v_att, w, qd),
                None => dls::solve6(tool_linear, tool_angular, params.lambda, v_att, w, qd),
            }
            w
        } else {
            dls::solve3(tool_linear, params.lambda, v_att, qd);
            DVec3::ZERO
        };
        if null_space {
            self.null_space(params, model, q, tool_linear, tool_angular, gram.as_ref(), qd);
        }
        let scaled = attraction_scale < 1.0;
        if scaled {
            let s = attraction_scale.max(0.0);
            qd.iter_mut().for_each(|q| *q *= s);
        }
        // Repulsion (eq. 4–7), summed over the repulsors.
        let (mut f_rep, mut v_rep) = (0.0f64, DVec3::ZERO);
        for proximity in repulsors {
            let f = params.repulsion(proximity.distance);
            if f == 0.0 {
                continue;
            }
            let v = proximity.direction * f;
            f_rep = f_rep.max(f);
            v_rep += v;
            point_jacobian(model, kinematics, proximity.link, proximity.robot_point, &mut self.point_linear);
            dls::solve3(&self.point_linear, params.lambda, v, &mut self.qd_rep);
            // Eq. 8.
            for (q, r) in qd.iter_mut().zip(&self.qd_rep) {
                *q += r;
            }
        }
        if f_rep == 0.0 && !saturated && !scaled {
            let limit = DVec3::splat(params.integral_limit);
            *integral = (*integral + error * dt).clamp(-limit, limit);
        }
        FieldTerms { error, v_att, w_att, f_rep, v_rep, saturated }
    }
}

impl PotentialField {
    /// Add the null-space term (I − J⁺J) z to `qd`, z_i = −k_n (q_i − m_i)
    /// / h_i with m_i the middle of joint i's interval and h_i its half
    /// width (0 for a joint without limits): the gradient of the cost
    /// Σ ((q_i − m_i)/h_i)² / 2, scaled by h_i², so every joint moves
    /// towards its middle at k_n times its normalised offset (rad/s or
    /// m/s). J is the attraction's (3×n or 6×n); J⁺ = Jᵀ(J Jᵀ + μ² I)⁻¹ with
    /// μ = 10⁻³, so that (I − J⁺J) projects onto the null space (its
    /// eigenvalues μ²/(σ² + μ²) stay in (0, 1] near singularities). With
    /// `gram` (J's [`dls::Gram6`]) J is 6×n, without it 3×n.
    #[allow(clippy::too_many_arguments)]
    fn null_space(
        &mut self,
        params: &FieldParams,
        model: &crate::robot::RobotModel,
        q: &[f64],
        linear: &[DVec3],
        angular: &[DVec3],
        gram: Option<&dls::Gram6>,
        qd: &mut [f64],
    ) {
        const MU: f64 = 1e-3;
        let (lower, upper) = (model.lower_limits(), model.upper_limits());
        let (mut jz_lin, mut jz_ang) = (DVec3::ZERO, DVec3::ZERO);
        for i in 0..qd.len() {
            let half = 0.5 * (upper[i] - lower[i]);
            let z = if half.is_finite() && half > 0.0 {
                -params.null_space_gain * (q[i] - 0.5 * (upper[i] + lower[i])) / half
            } else {
                0.0
            };
            self.null[i] = z;
            jz_lin += linear[i] * z;
            jz_ang += angular[i] * z;
        }
        match gram {
            Some(gram) => dls::solve6_with(gram, linear, angular, MU, jz_lin, jz_ang, &mut self.qd_rep),
            None => dls::solve3(linear, MU, jz_lin, &mut self.qd_rep),
        }
        for ((v, z), r) in qd.iter_mut().zip(&self.null).zip(&self.qd_rep) {
            *v += z - r;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> FieldParams {
        FieldParams {
            kp: DVec3::splat(1.0),
            ki: DVec3::ZERO,
            kp_rot: 0.0,
            lambda: 0.1,
            k_rep: 0.5,
            d0: 1.0,
            f_rep_max: 2.0,
            integral_limit: 1.0,
            max_tcp_speed: 1.0,
            null_space_gain: 0.0,
        }
    }

    #[test]
    fn repulsion_follows_eq5_and_saturates() {
        let p = params();
        assert_eq!(p.repulsion(1.2), 0.0);
        assert_eq!(p.repulsion(1.0), 0.0);
        assert!((p.repulsion(0.5) - 0.5).abs() < 1e-12);
        assert_eq!(p.repulsion(0.01), 2.0);
        assert_eq!(p.repulsion(0.0), 2.0);
        assert_eq!(p.repulsion(-0.3), 2.0);
        // Continuous at d0.
        assert!(p.repulsion(0.999_999) < 1e-5);
    }

    #[test]
    fn repulsors_add_and_the_attraction_scales() {
        use crate::geometry::Proximity;
        use crate::human::BodyPart;
        use crate::robot::{KinematicState, RobotSource, forward_kinematics, frame_jacobian};
        let model = crate::robot::load(
            &RobotSource { model: "builtin:fanuc_m710ic50".into(), ..Default::default() },
            std::path::Path::new(""),
        )
        .expect("builtin");
        let mut kin = KinematicState::new(&model);
        let q = [0.1, 0.2, -0.1, 0.3, -1.2, 0.2];
        forward_kinematics(&model, &q, &mut kin);
        let tip = model.tip();
        let tool = Tool {
            link: tip,
            position: kin.link_pose(tip).translation,
            rotation: crate::math::quat_of(kin.link_pose(tip)),
        };
        let goal = Goal {
            position: tool.position + DVec3::new(0.1, -0.05, 0.02),
            velocity: DVec3::ZERO,
            orientation: tool.rotation,
        };
        let near = |link: usize, d: f64, dir: DVec3| Proximity {
            distance: d,
            robot_point: kin.link_pose(crate::robot::LinkId(link)).translation,
            human_point: DVec3::ZERO,
            direction: dir.normalize(),
            link: crate::robot::LinkId(link),
            part: Some(BodyPart::ALL[0]),
            element: 0,
        };
        let (a, b) = (near(3, 0.4, DVec3::new(1.0, 0.2, 0.0)), near(5, 0.6, DVec3::new(0.3, -1.0, 0.2)));
        let (mut lin, mut ang) = (vec![DVec3::ZERO; 6], vec![DVec3::ZERO; 6]);
        frame_jacobian(&model, &kin, tip, tool.position, &mut lin, &mut ang);
        let command = |repulsors: &[Proximity], scale: f64| {
            let input = FieldInput {
                model: &model,
                q: &q,
                kinematics: &kin,
                tool,
                tool_linear: &lin,
                tool_angular: &ang,
                goal,
                repulsors,
                attraction_scale: scale,
                dt: 0.001,
            };
            let mut qd = [0.0; 6];
            let mut integral = DVec3::ZERO;
            let terms = PotentialField::new(6).command(&params(), &mut integral, &input, &mut qd);
            (qd, terms)
        };
        let (none, _) = command(&[], 1.0);
        let (qa, _) = command(&[a], 1.0);
        let (qb, _) = command(&[b], 1.0);
        let (both, terms) = command(&[a, b], 1.0);
        for i in 0..6 {
            assert!((both[i] - (qa[i] + qb[i] - none[i])).abs() < 1e-12, "joint {i}");
        }
        assert_eq!(terms.f_rep, params().repulsion(0.4));
        let v_sum = a.direction * params().repulsion(0.4) + b.direction * params().repulsion(0.6);
        assert!((terms.v_rep - v_sum).length() < 1e-12);
        // s scales the attraction only.
        let (half, _) = command(&[a], 0.5);
        for i in 0..6 {
            assert!((half[i] - (qa[i] - 0.5 * none[i])).abs() < 1e-12, "joint {i}");
        }
    }
}
