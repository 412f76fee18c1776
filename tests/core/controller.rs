//! The controller seam: a controller from outside plugs into the same
//! step, sees what the built-in one sees, and is limited the same way.

use safecell::control::{Controller, FieldController, FieldParams, FieldTerms, PotentialField, StepInputs, Strategy};
use safecell::geometry::Proximity;
use safecell::math::DVec3;
use safecell::sim::{CommandError, World};

use crate::common::scenario;

/// The built-in potential field, run from outside the step with its own
/// state: what an external program would compute with safecell's law.
struct Outside {
    strategy: Strategy,
    integral: DVec3,
    field: PotentialField,
    repulsors: Vec<Proximity>,
}

impl Outside {
    fn new(world: &World) -> Self {
        Self {
            strategy: world.strategy(),
            integral: DVec3::ZERO,
            field: PotentialField::new(world.model().robot().dof()),
            repulsors: Vec::new(),
        }
    }

    fn builtin(&mut self) -> FieldController<'_> {
        FieldController {
            strategy: self.strategy,
            integral: &mut self.integral,
            field: &mut self.field,
            repulsors: &mut self.repulsors,
        }
    }
}

impl Controller for Outside {
    fn per_link_cutoff(&self, gains: &FieldParams) -> Option<f64> {
        (self.strategy == Strategy::MultiPoint).then_some(gains.d0)
    }

    fn command(&mut self, inputs: &StepInputs<'_>, qd: &mut [f64]) -> FieldTerms {
        self.builtin().command(inputs, qd)
    }
}

#[test]
fn an_outside_controller_with_the_builtin_law_runs_the_same_bit_for_bit() {
    // The paper's strategy, and multi_point (the per-link pairs the step
    // hands a controller that asks for them).
    for strategy in ["paper", "multi_point"] {
        let s = scenario("test1.toml", &["sim.duration=40", &format!("controller.strategy={strategy}")]);
        let mut builtin = World::from_scenario(&s).unwrap();
        let mut outside = builtin.clone();
        let mut law = Outside::new(&outside);
        let mut repelled = 0;
        for _ in 0..s.steps {
            builtin.step();
            outside.step_with(&mut law);
            let (a, b) = (builtin.frame(), outside.frame());
            assert_eq!(a.q, b.q, "{strategy}: t = {}", a.time);
            assert_eq!(a.qd, b.qd, "{strategy}: t = {}", a.time);
            assert_eq!(a.terms, b.terms, "{strategy}: t = {}", a.time);
            repelled += usize::from(a.terms.f_rep > 0.0);
        }
        assert!(repelled > 1000, "{strategy}: the co-worker came within d0 ({repelled} steps)");
    }
}

/// Records what the step shows a controller, and commands nothing.
#[derive(Default)]
struct Watcher {
    seen: Vec<(f64, Vec<f64>, DVec3, f64, f64, usize)>,
}

impl Controller for Watcher {
    fn command(&mut self, inputs: &StepInputs<'_>, qd: &mut [f64]) -> FieldTerms {
        self.seen.push((
            inputs.time,
            inputs.q.to_vec(),
            inputs.tool.position,
            inputs.proximity.distance,
            inputs.ssm.s_p,
            inputs.per_link.len(),
        ));
        qd.fill(0.0);
        FieldTerms::default()
    }
}

#[test]
fn a_controller_sees_the_steps_measurements() {
    let s = scenario("test1.toml", &["sim.duration=1"]);
    let mut world = World::from_scenario(&s).unwrap();
    let mut watcher = Watcher::default();
    for k in 0..50u64 {
        world.step_with(&mut watcher);
        let f = world.frame();
        let (t, q, tcp, d, s_p, per_link) = watcher.seen.last().unwrap().clone();
        assert_eq!(t, k as f64 * s.dt);
        assert_eq!(q, f.q, "q_k, before the step's integration");
        assert_eq!(tcp, f.tcp);
        assert_eq!(d, f.proximity.distance);
        assert_eq!(s_p, f.ssm.s_p);
        assert_eq!(per_link, 0, "no per-link pairs unless asked for");
    }
    // Commanding nothing holds the robot where it is.
    assert_eq!(world.frame().q, world.state().q());
}

#[test]
fn the_limits_apply_after_an_outside_command() {
    let s = scenario("test1.toml", &["sim.duration=5"]);
    let mut world = World::from_scenario(&s).unwrap();
    let robot = world.model().robot().clone();
    let n = robot.dof();
    let mut prev = vec![0.0; n];
    for k in 0..3000 {
        // Far beyond every limit, alternating in sign.
        // (Every 0.2 s: the joints stay well inside their position limits.)
        let command: Vec<f64> = (0..n).map(|i| if (k / 200 + i) % 2 == 0 { 100.0 } else { -100.0 }).collect();
        world.step_commanded(&command).unwrap();
        let f = world.frame();
        for (i, (qd, before)) in f.qd.iter().zip(&prev).enumerate() {
            let (v, a) = (robot.velocity_limits()[i], robot.acceleration_limits()[i]);
            assert!(qd.abs() <= v * (1.0 + 1e-12), "joint {i} at {qd} rad/s, limit {v}");
            assert!((qd - before).abs() <= a * s.dt * (1.0 + 1e-9) + 1e-12, "joint {i} jumped");
            let q = world.state().q()[i];
            assert!(q >= robot.lower_limits()[i] && q <= robot.upper_limits()[i], "joint {i} left its limits");
        }
        prev = f.qd.to_vec();
    }
    assert!(prev.iter().any(|v| v.abs() > 0.1), "the command moved the robot: {prev:?}");
}

#[test]
fn a_malformed_command_is_refused_and_nothing_steps() {
    let s = scenario("test1.toml", &["sim.duration=1"]);
    let mut world = World::from_scenario(&s).unwrap();
    let err = world.step_commanded(&[0.0; 3]).unwrap_err();
    assert_eq!(err, CommandError::Count { given: 3, joints: 6 });
    assert_eq!(err.to_string(), "the command has 3 joint velocities, the robot has 6 actuated joints");
    let err = world.step_commanded(&[0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0]).unwrap_err();
    assert_eq!(err.to_string(), "the command for joint \"joint_3\" is NaN: joint velocities must be finite");
    assert_eq!(world.steps_taken(), 0);
}

/// The README's example controller, as written there (it must compile and
/// do what it says: back away from the co-worker).
#[test]
fn the_readme_controller_backs_away() {
    use safecell::scenario::Scenario;

    struct Retreat;
    impl Controller for Retreat {
        fn command(&mut self, step: &StepInputs<'_>, qd: &mut [f64]) -> FieldTerms {
            let v = step.proximity.direction * 0.2; // m/s, world frame
            for (i, q) in qd.iter_mut().enumerate() {
                *q = step.tool_linear[i].dot(v); // Jᵀ v
            }
            FieldTerms::default()
        }
    }

    let path = crate::common::root().join("scenarios/test1.toml");
    let scenario = Scenario::load(&path, &["sim.duration=2".into()]).unwrap();
    let mut world = World::from_scenario(&scenario).unwrap();
    let start = world.frame().proximity.distance;
    for _ in 0..scenario.steps {
        world.step_with(&mut Retreat);
    }
    assert!(world.frame().proximity.distance > start, "{start} -> {}", world.frame().proximity.distance);
}

/// A 3-joint arm made to hit its limits: its base joint may turn only
/// ±0.25 rad, and a co-worker walks around it, so the repulsion drives the
/// base joint into both limits. The joints brake in time: no step changes a
/// joint's speed by more than its acceleration limit allows, no joint
/// leaves its interval, and the joint does come to its limit.
#[test]
fn joints_driven_into_their_limits_brake_within_their_acceleration_limits() {
    let urdf = r#"<robot name="tight">
  <link name="base"/><link name="l1"><collision><geometry><cylinder radius="0.06" length="0.4"/></geometry></collision></link>
  <link name="l2"><collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.05" length="0.4"/></geometry></collision></link>
  <link name="l3"><collision><origin xyz="0.15 0 0"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="-0.25" upper="0.25" effort="10" velocity="2"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="1.2" effort="10" velocity="2"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="2"/></joint>
</robot>"#;
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("tight.urdf"), urdf).unwrap();
    let text = r#"
[sim]
dt = 0.001
duration = 30.0
[robot]
model = "tight.urdf"
max_joint_accel = 5.0
[controller]
d0 = 1.0
k_rep = 3.0
f_rep_max = 3.0
[human]
motion = "oscillate"
from = [0.9, -1.2]
to = [0.9, 1.2]
speed = 0.8
"#;
    let path = dir.path().join("x.toml");
    std::fs::write(&path, text).unwrap();
    let s = safecell::scenario::Scenario::load(&path, &[]).unwrap();
    let mut world = World::from_scenario(&s).unwrap();
    let robot = world.model().robot().clone();
    let (lower, upper, accel) =
        (robot.lower_limits().to_vec(), robot.upper_limits().to_vec(), robot.acceleration_limits().to_vec());
    let dt = world.dt();
    let mut prev = [0.0; 3];
    let mut nearest = f64::INFINITY;
    for k in 0..s.steps {
        world.step();
        let f = world.frame();
        for i in 0..3 {
            assert!(
                f.q[i] >= lower[i] - 1e-12 && f.q[i] <= upper[i] + 1e-12,
                "step {k}: q{} = {} outside",
                i + 1,
                f.q[i]
            );
            let change = (f.qd[i] - prev[i]).abs();
            assert!(
                change <= accel[i] * dt * (1.0 + 1e-9) + 1e-12,
                "step {k}: joint {} changed speed by {change} rad/s",
                i + 1
            );
        }
        nearest = nearest.min((upper[0] - f.q[0]).min(f.q[0] - lower[0]));
        prev.copy_from_slice(f.qd);
    }
    assert!(nearest < 1e-3, "the base joint never reached a limit (nearest {nearest} rad): the test proves nothing");
}

/// A 7-joint arm holding its tool: the null-space term brings a joint
/// that starts near its limit back towards the middle of its interval
/// while the tool stays where it is; with `controller.null_space_gain = 0`
/// the joint stays put. On by default for more than 6 joints.
#[test]
fn a_redundant_arm_moves_its_joints_away_from_their_limits_in_the_null_space() {
    let mut joints = String::new();
    let mut links = String::from(r#"<link name="l0"/>"#);
    for i in 1..=7 {
        let axis = if i % 2 == 1 { "0 0 1" } else { "0 1 0" };
        let z = if i == 1 { 0.3 } else { 0.25 };
        links.push_str(&format!(
            r#"<link name="l{i}"><collision><origin xyz="0 0 0.12"/><geometry><cylinder radius="0.04" length="0.2"/></geometry></collision></link>"#
        ));
        joints.push_str(&format!(
            r#"<joint name="j{i}" type="revolute"><parent link="l{}"/><child link="l{i}"/><origin xyz="0 0 {z}"/><axis xyz="{axis}"/><limit lower="-2" upper="2" effort="10" velocity="2"/></joint>"#,
            i - 1
        ));
    }
    let urdf = format!(r#"<robot name="seven">{links}{joints}</robot>"#);
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("seven.urdf"), urdf).unwrap();
    for kp_rot in [0.0, 1.5] {
        let text = format!(
            "[sim]\ndt = 0.001\nduration = 10.0\n[robot]\nmodel = \"seven.urdf\"\n[controller]\nkp_rot = {kp_rot}\n\
             [human]\nfrom = [6, 0]\n[task]\nhome_q = [0.3, 0.6, 1.8, -1.0, 0.4, 0.5, 0.2]\n"
        );
        let path = dir.path().join("x.toml");
        std::fs::write(&path, &text).unwrap();
        let run = |gain: Option<&str>| {
            let set: Vec<String> = gain.map(|g| format!("controller.null_space_gain={g}")).into_iter().collect();
            let s = safecell::scenario::Scenario::load(&path, &set).unwrap();
            let mut world = World::from_scenario(&s).unwrap();
            assert_eq!(
                world.params().null_space_gain,
                gain.map_or(1.0, |g| g.parse().unwrap()),
                "the default for 7 joints"
            );
            let start = world.frame().tcp;
            for _ in 0..s.steps {
                world.step();
            }
            let f = world.frame();
            // The joint-limit cost Σ (q_i / 2)² (every interval is [-2, 2]).
            let cost: f64 = f.q.iter().map(|q| (q / 2.0).powi(2)).sum();
            ((f.tcp - start).length(), f.q[2], cost)
        };
        let before: f64 = [0.3f64, 0.6, 1.8, -1.0, 0.4, 0.5, 0.2].iter().map(|q| (q / 2.0).powi(2)).sum();
        let (drift, q3, cost) = run(None);
        // A 3-row task leaves a 4-D null space, a 6-row one a single
        // self-motion, along which the cost falls less.
        let (q3_max, share) = if kp_rot > 0.0 { (1.5, 0.9) } else { (1.4, 0.7) };
        assert!(q3 < q3_max, "kp_rot {kp_rot}: joint 3 went from 1.8 only to {q3}");
        assert!(cost < share * before, "kp_rot {kp_rot}: the joint-limit cost went from {before} only to {cost}");
        assert!(drift < 2e-3, "kp_rot {kp_rot}: the tool moved {drift} m");
        let (drift, q3, _) = run(Some("0"));
        assert!(
            (q3 - 1.8).abs() < 1e-6 && drift < 1e-6,
            "kp_rot {kp_rot}: without the term nothing moves ({q3}, {drift})"
        );
    }
}

/// `robot.max_tcp_accel`: after the joints' limits, the TCP's velocity
/// changes by at most a·dt per step (the summary's |Δv|/dt), and the
/// joints' own limits still hold.
#[test]
fn the_tcp_acceleration_limit_holds_at_every_step() {
    let free = crate::common::scenario("cobot_bench.toml", &["sim.duration=20"]);
    let capped = crate::common::scenario("cobot_bench.toml", &["sim.duration=20", "robot.max_tcp_accel=2.0"]);
    let run = |s: &safecell::scenario::Scenario| {
        let mut world = safecell::sim::World::from_scenario(s).unwrap();
        let accel = world.model().robot().acceleration_limits().to_vec();
        let mut builder = safecell::sim::SummaryBuilder::new(safecell::sim::summary_context(world.model()));
        let mut prev = vec![0.0; accel.len()];
        for _ in 0..s.steps {
            world.step();
            let f = world.frame();
            for i in 0..accel.len() {
                assert!((f.qd[i] - prev[i]).abs() <= accel[i] * s.dt * (1.0 + 1e-9));
            }
            prev.copy_from_slice(f.qd);
            use safecell::sim::FrameSink;
            let Ok(()) = builder.record(&f);
        }
        builder.finish(0.0)
    };
    let (a, b) = (run(&free), run(&capped));
    assert!(a.max_tcp_accel_mps2 > 4.0, "the bench accelerates its tool at {} m/s^2 unlimited", a.max_tcp_accel_mps2);
    assert!(b.max_tcp_accel_mps2 <= 2.0 + 1e-9, "{}", b.max_tcp_accel_mps2);
    assert_eq!(b.collision_steps, 0);
    let err = crate::common::load_err("[robot]\nmax_tcp_accel = 0\n");
    assert!(err.contains("robot.max_tcp_accel = 0: must be > 0"), "{err}");
}

/// builtin:cobot7 pushed into its elbow's limit by a co-worker walking at
/// it: the joint reaches the end of its interval and never leaves it, every
/// joint's speed changes by at most a·dt per step, and so the TCP's
/// acceleration stays within what the joints' limits allow,
/// |v_k − v_{k−1}| / dt ≤ Σᵢ |J_i| aᵢ (plus the Jacobian's own change,
/// bounded here by 1 % of it).
#[test]
fn a_cobot_driven_into_its_limits_keeps_its_accelerations() {
    use safecell::robot::{KinematicState, forward_kinematics, frame_jacobian};
    let text = "[sim]\nduration = 12.0\n[robot]\nmodel = \"builtin:cobot7\"\nbase = { position = [0, 0, 0.75] }\n\
                max_joint_accel = 10.0\n[controller]\nd0 = 0.8\nk_rep = 1.5\nf_rep_max = 2.0\nnull_space_gain = 0.0\n\
                [human]\nmotion = \"approach\"\nfrom = [2.0, 0.0]\nto = [0.55, 0.0]\nspeed = 1.0\npause = 3.0\n\
                [task]\nhome_q_deg = [0, 100, 0, 60, 0, 20, 0]\n";
    let (_dir, path) = crate::common::scenario_file(text);
    let scenario = safecell::scenario::Scenario::load(&path, &[]).unwrap();
    let mut world = safecell::sim::World::from_scenario(&scenario).unwrap();
    let robot = world.model().robot().clone();
    let (tool, offset) = world.model().tool();
    let (lo, hi, accel) =
        (robot.lower_limits().to_vec(), robot.upper_limits().to_vec(), robot.acceleration_limits().to_vec());
    let n = robot.dof();
    let mut kin = KinematicState::new(&robot);
    let (mut lin, mut ang) = (vec![safecell::math::DVec3::ZERO; n], vec![safecell::math::DVec3::ZERO; n]);
    let (mut prev_qd, mut prev_v) = (vec![0.0; n], safecell::math::DVec3::ZERO);
    let mut reached = 0.0f64;
    let mut worst = 0.0f64;
    for _ in 0..scenario.steps {
        world.step();
        let f = world.frame();
        forward_kinematics(&robot, f.q, &mut kin);
        let tcp = kin.link_pose(tool).transform_point3(offset);
        frame_jacobian(&robot, &kin, tool, tcp, &mut lin, &mut ang);
        let allowed: f64 = lin.iter().zip(&accel).map(|(c, a)| c.length() * a).sum();
        for i in 0..n {
            assert!(f.q[i] >= lo[i] && f.q[i] <= hi[i], "joint {} left its interval", i + 1);
            assert!((f.qd[i] - prev_qd[i]).abs() <= accel[i] * scenario.dt * (1.0 + 1e-9));
        }
        let tcp_accel = (f.tcp_velocity - prev_v).length() / scenario.dt;
        assert!(tcp_accel <= allowed * 1.01, "t = {}: {tcp_accel} m/s^2, the limits allow {allowed}", f.time);
        worst = worst.max(tcp_accel);
        reached = reached.max((f.q[3] - lo[3]).min(hi[3] - f.q[3]).recip());
        prev_qd.copy_from_slice(f.qd);
        prev_v = f.tcp_velocity;
    }
    // Joint 4 came to its limit (within 1 mrad).
    assert!(reached > 1e3, "joint 4 came no nearer than {} rad to its limit", 1.0 / reached);
    assert!(worst > 5.0, "the co-worker hardly moved the arm ({worst} m/s^2)");
}
