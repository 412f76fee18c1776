//! Forward kinematics against the published FANUC facts, and every Jacobian
//! against finite differences (the FANUC and a gantry with prismatic,
//! continuous and rpy-rotated joints).

use crate::common::{Rng, assert_pose_close, assert_vec_close, fanuc, fixture};
use safecell::math::{DAffine3, DMat3, DQuat, DVec3, rotation_error};
use safecell::robot::{
    KinematicState, LinkId, RobotModel, RobotSource, forward_kinematics, frame_jacobian, point_jacobian,
};

fn fk(model: &RobotModel, q: &[f64]) -> KinematicState {
    let mut k = KinematicState::new(model);
    forward_kinematics(model, q, &mut k);
    k
}

fn link(model: &RobotModel, name: &str) -> LinkId {
    model.link_id(name).unwrap_or_else(|| panic!("link {name}"))
}

#[test]
fn fanuc_zero_pose_matches_the_published_facts() {
    let m = fanuc();
    assert_eq!(m.dof(), 6);
    assert_eq!(m.link(m.tip()).name, "tcp");
    let k = fk(&m, &[0.0; 6]);
    // PAPER.md: at q = 0 the flange is at (1.341, 0, 1.605), the wrist centre at (1.166, 0, 1.605).
    assert_pose_close(
        k.link_pose(link(&m, "flange")),
        &DAffine3::from_translation(DVec3::new(1.341, 0.0, 1.605)),
        1e-12,
        "flange",
    );
    assert_vec_close(k.link_pose(link(&m, "link_5")).translation, DVec3::new(1.166, 0.0, 1.605), 1e-12, "wrist");
    // tool0 = flange · rpy(π, −π/2, 0): its Z axis points out of the flange (+X at q = 0).
    let tool0 = k.link_pose(link(&m, "tool0"));
    assert_vec_close(tool0.matrix3.z_axis, DVec3::X, 1e-12, "tool0 z");
    assert_vec_close(tool0.matrix3.x_axis, DVec3::Z, 1e-12, "tool0 x");
    // Reach to the wrist centre, 2.05 m (PAPER.md): upper arm forward (q2 = +90°) and forearm
    // raised back level (q3 = +90°) stretch the arm horizontally.
    let h = std::f64::consts::FRAC_PI_2;
    let stretched = fk(&m, &[0.0, h, h, 0.0, 0.0, 0.0]);
    let wrist = stretched.link_pose(link(&m, "link_5")).translation;
    assert_vec_close(wrist, DVec3::new(0.15 + 0.87 + 1.016, 0.0, 0.565 + 0.17), 1e-12, "stretched wrist");
    assert!((wrist.truncate().length() - 2.05).abs() < 0.02, "reach {wrist:?}");
}

#[test]
// The published limits are four-decimal numbers, not approximations of π.
#[allow(clippy::approx_constant)]
fn fanuc_joint_limits_and_speeds() {
    let m = fanuc();
    let expect_v = [3.0543, 3.0543, 3.0543, 4.3633, 4.3633, 6.1959];
    let expect_lo = [-3.1415, -1.5707, -2.7925, -6.2830, -2.1816, -6.2831];
    let expect_hi = [3.1415, 2.3561, 4.8869, 6.2830, 2.1816, 6.2831];
    for i in 0..6 {
        assert_eq!(m.velocity_limits()[i], expect_v[i], "joint {} speed", i + 1);
        assert_eq!(m.lower_limits()[i], expect_lo[i], "joint {} lower", i + 1);
        assert_eq!(m.upper_limits()[i], expect_hi[i], "joint {} upper", i + 1);
    }
}

/// Angular velocity that takes rotation `a` to `b` in time `h`.
fn angular_rate(a: &DMat3, b: &DMat3, h: f64) -> DVec3 {
    rotation_error(DQuat::from_mat3(b).normalize(), DQuat::from_mat3(a).normalize()) / h
}

/// Compare the frame and point Jacobians of every link with central
/// differences of forward kinematics at random configurations.
fn check_jacobians(model: &RobotModel, configs: usize, seed: u64) {
    let n = model.dof();
    let mut rng = Rng(seed);
    let h = 1e-6;
    for _ in 0..configs {
        let q: Vec<f64> = (0..n)
            .map(|i| {
                let (lo, hi) = (model.lower_limits()[i].max(-3.0), model.upper_limits()[i].min(3.0));
                rng.uniform(lo, hi)
            })
            .collect();
        let base = fk(model, &q);
        for li in 0..model.links().len() {
            let link = LinkId(li);
            let local = DVec3::new(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
            let p = base.link_pose(link).transform_point3(local);
            let mut lin = vec![DVec3::ZERO; n];
            let mut ang = vec![DVec3::ZERO; n];
            frame_jacobian(model, &base, link, p, &mut lin, &mut ang);
            let mut lin_only = vec![DVec3::ZERO; n];
            point_jacobian(model, &base, link, p, &mut lin_only);
            for j in 0..n {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[j] += h;
                qm[j] -= h;
                let (kp, km) = (fk(model, &qp), fk(model, &qm));
                let (pp, pm) = (kp.link_pose(link), km.link_pose(link));
                let dp = (pp.transform_point3(local) - pm.transform_point3(local)) / (2.0 * h);
                let w = angular_rate(&pm.matrix3, &pp.matrix3, 2.0 * h);
                let what = format!("{} link {} joint {}", model.name, model.link(link).name, model.dof_name(j));
                assert_vec_close(lin[j], dp, 1e-6, &format!("{what} linear"));
                assert_vec_close(lin_only[j], dp, 1e-6, &format!("{what} point"));
                assert_vec_close(ang[j], w, 1e-6, &format!("{what} angular"));
            }
        }
    }
}

#[test]
fn fanuc_jacobians_match_finite_differences() {
    check_jacobians(&fanuc(), 20, 7);
}

#[test]
fn prismatic_gantry_jacobians_match_finite_differences() {
    let m = safecell::robot::load(
        &RobotSource { model: fixture("urdf/gantry.urdf").display().to_string(), ..Default::default() },
        std::path::Path::new(""),
    )
    .expect("gantry loads");
    assert_eq!(m.dof(), 4);
    assert_eq!(m.link(m.tip()).name, "tool");
    check_jacobians(&m, 20, 11);
}

#[test]
fn urdf_rpy_is_fixed_axis_roll_pitch_yaw() {
    // The gantry's "tilt" joint origin has rpy = (0.2, -0.4, 0.9): with every
    // joint at zero, the wrist's rotation relative to the turret must be
    // Rz(0.9) · Ry(-0.4) · Rx(0.2).
    let m = safecell::robot::load(
        &RobotSource { model: fixture("urdf/gantry.urdf").display().to_string(), ..Default::default() },
        std::path::Path::new(""),
    )
    .unwrap();
    let k = fk(&m, &[0.0; 4]);
    let turret = k.link_pose(link(&m, "turret"));
    let wrist = k.link_pose(link(&m, "wrist"));
    let rel = turret.inverse() * *wrist;
    let expected = DMat3::from_rotation_z(0.9) * DMat3::from_rotation_y(-0.4) * DMat3::from_rotation_x(0.2);
    assert_pose_close(&DAffine3::from_mat3(rel.matrix3), &DAffine3::from_mat3(expected), 1e-7, "tilt origin rotation");
    assert_vec_close(rel.translation, DVec3::new(0.05, 0.0, 0.0), 1e-12, "tilt origin translation");
}

#[test]
fn continuous_joint_is_unlimited_and_prismatic_moves_along_its_axis() {
    let m = safecell::robot::load(
        &RobotSource { model: fixture("urdf/gantry.urdf").display().to_string(), ..Default::default() },
        std::path::Path::new(""),
    )
    .unwrap();
    assert_eq!(m.lower_limits()[2], f64::NEG_INFINITY);
    assert_eq!(m.upper_limits()[2], f64::INFINITY);
    let a = fk(&m, &[0.0, 0.0, 0.0, 0.0]);
    let b = fk(&m, &[0.0, 0.3, 0.0, 0.0]);
    let mast = link(&m, "mast");
    // Axis (0, 0, -1): positive z lowers the mast.
    assert_vec_close(
        b.link_pose(mast).translation - a.link_pose(mast).translation,
        DVec3::new(0.0, 0.0, -0.3),
        1e-12,
        "mast travel",
    );
}

/// `task.home_tcp`: the home posture is solved from a TCP pose, and an
/// unreachable one is refused with how close the solver came.
#[test]
fn the_home_posture_is_solved_from_a_tcp_pose() {
    use safecell::math::{DQuat, DVec3, quat_of, rotation_error, rotation_from_rpy};
    use safecell::robot::{KinematicState, forward_kinematics};
    let cases: [(&str, DVec3, Option<[f64; 3]>); 3] = [
        ("position = [1.2, 0.3, 1.0], rpy_deg = [180, 0, 0]", DVec3::new(1.2, 0.3, 1.0), Some([180.0, 0.0, 0.0])),
        ("position = [1.0, -0.5, 0.6], rpy_deg = [180, 30, 10]", DVec3::new(1.0, -0.5, 0.6), Some([180.0, 30.0, 10.0])),
        ("position = [0.9, 0.9, 1.4]", DVec3::new(0.9, 0.9, 1.4), None),
    ];
    for (home, position, rpy) in cases {
        let (_d, path) = crate::common::scenario_file(&format!(
            "[robot]\ntcp_offset = [0, 0, 0.2]\n[task]\nhome_tcp = {{ {home} }}\n"
        ));
        let s = safecell::scenario::Scenario::load(&path, &[]).unwrap();
        let w = safecell::sim::World::from_scenario(&s).unwrap_or_else(|e| panic!("{home}: {e}"));
        let robot = w.model().robot();
        let q = w.model().home_q();
        let mut kin = KinematicState::new(robot);
        forward_kinematics(robot, q, &mut kin);
        let pose = *kin.link_pose(robot.tip());
        let tcp = pose.transform_point3(DVec3::new(0.0, 0.0, 0.2));
        assert!((tcp - position).length() < 1e-5, "{home}: TCP at {tcp}");
        if let Some(rpy) = rpy {
            let want = DQuat::from_mat3(&rotation_from_rpy(rpy.map(f64::to_radians)));
            assert!(rotation_error(want, quat_of(&pose)).length() < 1e-4, "{home}");
        }
        for (i, v) in q.iter().enumerate() {
            assert!(*v >= robot.lower_limits()[i] && *v <= robot.upper_limits()[i], "{home}: q{i} = {v}");
        }
    }
    let err = crate::common::world_err("[task]\nhome_tcp = { position = [4.0, 0.0, 1.0] }\n");
    assert!(err.contains("task.home_tcp: is out of reach: the closest posture within the joint limits is "), "{err}");
    assert!(err.contains("move the target or give task.home_q"), "{err}");
    let err = crate::common::load_err("[task]\nhome_q = [0, 0, 0, 0, 0, 0]\nhome_tcp = { position = [1, 0, 1] }\n");
    assert!(err.contains("task.home_tcp: give one of task.home_q, task.home_q_deg and task.home_tcp"), "{err}");
    let err = crate::common::load_err("[task]\nhome_tcp = { position = [1, 0, 1], rpy = [0, 0, 0] }\n");
    assert!(err.contains("rpy"), "{err}");
}

/// The pick-and-place poses are solved by the same inverse kinematics when
/// the cell is built: every shipped layout is reachable, and one that is
/// not is refused, naming the pose, its keys and how close the arm came.
#[test]
fn pick_and_place_poses_out_of_reach_are_refused() {
    let cell = |b: &str, via: &str| {
        format!(
            "[task]\nmode = \"pick_and_place\"\nhome_q_deg = [0, 0, 0, 0, -90, 0]\n\
             conveyor_a = {{ start = [1.6, 1.0], end = [0.6, 1.0] }}\nconveyor_b = {b}\nvia = {via}\n"
        )
    };
    let near = "{ start = [0.6, -1.0], end = [1.6, -1.0] }";
    let s = crate::common::scenario_file(&cell(near, "[]"));
    let scenario = safecell::scenario::Scenario::load(&s.1, &[]).unwrap();
    safecell::sim::World::from_scenario(&scenario).expect("a reachable layout");
    let err = crate::common::world_err(&cell("{ start = [3.0, -4.0], end = [3.5, -4.0] }", "[]"));
    assert!(err.contains("task: the place point (3.300, -4.000, 0.950) m is out of reach of fanuc_m710ic50"), "{err}");
    assert!(err.contains("the closest posture within the joint limits is"), "{err}");
    assert!(err.contains("move it with task.conveyor_b, task.place_after_start, task.object_size"), "{err}");
    let err = crate::common::world_err(&cell(near, "[[0.5, 0.0, 4.0]]"));
    assert!(err.contains("task: a via point (0.500, 0.000, 4.000) m is out of reach"), "{err}");
    assert!(err.contains("move it with task.via"), "{err}");
}

/// `robot.base`: the robot stands where the cell puts it. Every link pose
/// is the placement times the pose at the origin, and the tool Jacobian in
/// world coordinates still matches finite differences.
#[test]
fn a_placed_robot_is_the_same_robot_moved_and_its_jacobian_holds() {
    use safecell::math::{DAffine3, DVec3};
    use safecell::robot::{KinematicState, forward_kinematics, frame_jacobian};
    let placement =
        DAffine3::from_translation(DVec3::new(1.0, 2.0, 0.5)) * DAffine3::from_rotation_z(90f64.to_radians());
    let at_origin = crate::common::fanuc();
    let mut placed = at_origin.clone();
    placed.set_placement(placement);
    let q = [0.3, -0.4, 0.2, 0.5, -1.1, 0.7];
    let (mut a, mut b) = (KinematicState::new(&at_origin), KinematicState::new(&placed));
    forward_kinematics(&at_origin, &q, &mut a);
    forward_kinematics(&placed, &q, &mut b);
    for (pa, pb) in a.link_poses().iter().zip(b.link_poses()) {
        crate::common::assert_pose_close(pb, &(placement * *pa), 1e-12, "placed link");
    }
    let tip = placed.tip();
    let point = b.link_pose(tip).transform_point3(DVec3::new(0.0, 0.0, 0.1));
    let (mut lin, mut ang) = (vec![DVec3::ZERO; 6], vec![DVec3::ZERO; 6]);
    frame_jacobian(&placed, &b, tip, point, &mut lin, &mut ang);
    let h = 1e-6;
    for i in 0..6 {
        let mut qh = q;
        qh[i] += h;
        let mut s = KinematicState::new(&placed);
        forward_kinematics(&placed, &qh, &mut s);
        let moved = s.link_pose(tip).transform_point3(DVec3::new(0.0, 0.0, 0.1));
        crate::common::assert_vec_close((moved - point) / h, lin[i], 1e-5, "placed Jacobian column");
    }
    // In a scenario: the home TCP moves with the base.
    let tcp = |base: &str| {
        let (_d, path) =
            crate::common::scenario_file(&format!("[robot]\n{base}\n[task]\nhome_q_deg = [0, 0, 0, 0, -90, 0]\n"));
        let s = safecell::scenario::Scenario::load(&path, &[]).unwrap();
        safecell::sim::World::from_scenario(&s).unwrap().frame().tcp
    };
    let moved = tcp("base = { position = [1.0, 2.0, 0.5], yaw_deg = 90 }");
    crate::common::assert_vec_close(moved, placement.transform_point3(tcp("")), 1e-12, "home TCP");
    let err = crate::common::load_err("[robot]\nbase = { position = [1, 2], yaw_deg = 0 }\n");
    assert!(err.contains("robot.base.position"), "{err}");
}
