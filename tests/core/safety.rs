//! ISO/TS 15066 monitoring in the running world, and the strategies'
//! behaviour: S_p against hand-computed values, the protective stop and its
//! hysteresis, the paper strategy unchanged.

use crate::common::scenario;
use safecell::robot::{KinematicState, forward_kinematics};
use safecell::sim::{self, World};

const V_H: f64 = 1.6;
const T_R: f64 = 0.1;
const CONSTANTS: f64 = 0.0 + 0.05 + 0.02; // C + Z_d + Z_r, the defaults

#[test]
fn s_p_at_rest_and_in_motion_matches_hand_values() {
    // Test 3 starts at rest: S_p = v_h T_r + C + Z_d + Z_r = 0.16 + 0.07.
    let s = scenario("test3.toml", &["sim.duration=8"]);
    let mut world = World::from_scenario(&s).unwrap();
    world.step();
    let f = world.frame();
    assert!((f.ssm.s_p - 0.23).abs() < 1e-12, "{:?}", f.ssm);
    assert!((f.ssm.margin - (f.proximity.distance - 0.23)).abs() < 1e-12);
    // Moving: T_s = max |q̇_i| / a_i with a_i = robot.max_joint_accel = 4,
    // from the previous command; S_p − v_h (T_r + T_s) − constants is the
    // robot's own term v_r (T_r + T_s / 2), with v_r ≥ 0 its speed towards
    // the co-worker.
    let mut prev: Vec<f64> = f.qd.to_vec();
    let mut moving = 0;
    let mut approaching = 0;
    for _ in 0..6000 {
        world.step();
        let f = world.frame();
        let t_s = prev.iter().map(|v| v.abs() / 4.0).fold(0.0, f64::max);
        assert!((f.ssm.stop_time - t_s).abs() < 1e-12, "t = {}: {:?}", f.time, f.ssm);
        let robot_term = f.ssm.s_p - V_H * (T_R + t_s) - CONSTANTS;
        let v_r = f.ssm.robot_speed;
        assert!(v_r >= 0.0);
        assert!((robot_term - v_r * (T_R + t_s / 2.0)).abs() < 1e-12, "t = {}: {:?}", f.time, f.ssm);
        assert!(robot_term >= -1e-12);
        // v_r = Σ_i max(0, c_i), c_i the speed joint i gives P_r along P_r → P_o,
        // here from finite differences of the forward kinematics.
        if f.step.is_multiple_of(50) {
            let model = world.model().robot();
            let link = f.proximity.link;
            let local = f.link_poses[link.0].inverse().transform_point3(f.proximity.robot_point);
            let mut kin = KinematicState::new(model);
            let mut v_r = 0.0;
            for i in 0..prev.len() {
                let h = 1e-6;
                let mut q = f.q.to_vec();
                q[i] += h;
                forward_kinematics(model, &q, &mut kin);
                let plus = kin.link_pose(link).transform_point3(local);
                q[i] -= 2.0 * h;
                forward_kinematics(model, &q, &mut kin);
                let minus = kin.link_pose(link).transform_point3(local);
                let c = ((plus - minus) / (2.0 * h) * prev[i]).dot(-f.proximity.direction);
                v_r += c.max(0.0);
            }
            assert!((f.ssm.robot_speed - v_r).abs() < 1e-6, "t = {}: {} vs {v_r}", f.time, f.ssm.robot_speed);
        }
        moving += usize::from(t_s > 0.05);
        approaching += usize::from(v_r > 0.05);
        prev.copy_from_slice(f.qd);
    }
    assert!(moving > 1000 && approaching > 100, "the check saw motion: {moving} moving, {approaching} approaching");
}

#[test]
fn safety_keys_change_s_p_as_the_formula_says() {
    // Doubling v_h adds v_h (T_r + T_s): at rest, 0.16 m.
    let base = scenario("test1.toml", &["sim.duration=0.01"]);
    let fast = scenario("test1.toml", &["sim.duration=0.01", "safety.human_speed=3.2", "safety.intrusion=0.2"]);
    let sp = |s| {
        let mut w = World::from_scenario(s).unwrap();
        w.step();
        w.frame().ssm.s_p
    };
    assert!((sp(&fast) - sp(&base) - 0.16 - 0.2).abs() < 1e-12);
}

#[test]
fn ssm_scaling_stops_below_s_p_and_resumes_only_past_the_resume_margin() {
    // Test 2's co-worker walks in to 0.75 m of the tool and stands: with a
    // slow reaction and large uncertainties S_p exceeds that distance.
    let s = scenario(
        "test2.toml",
        &[
            "sim.duration=40",
            "controller.strategy=ssm_scaling",
            "safety.reaction_time=0.5",
            "safety.sensor_uncertainty=0.3",
        ],
    );
    let mut world = World::from_scenario(&s).unwrap();
    let (mut stopped_steps, mut resumes) = (0, 0);
    let mut last_scale = 1.0;
    sim::run(&mut world, s.steps, |f| {
        let m = f.ssm.margin;
        if m <= 0.0 {
            assert_eq!(f.ssm.scale, 0.0, "t = {}: margin {m} but scale {}", f.time, f.ssm.scale);
        }
        if last_scale == 0.0 && f.ssm.scale > 0.0 {
            assert!(m >= 0.1, "t = {}: resumed at margin {m}", f.time);
            resumes += 1;
        }
        if f.ssm.scale > 0.0 {
            assert!((f.ssm.scale - (m / 0.5).clamp(0.0, 1.0)).abs() < 1e-12, "t = {}", f.time);
        }
        stopped_steps += usize::from(f.ssm.scale == 0.0);
        last_scale = f.ssm.scale;
        Ok::<(), ()>(())
    })
    .unwrap();
    assert!(stopped_steps > 1000, "a protective stop happened: {stopped_steps} steps");
    assert!(resumes >= 1, "and ended when the co-worker left");
}

#[test]
fn other_strategies_never_scale_and_the_paper_strategy_is_the_default() {
    let s = scenario("test3.toml", &["sim.duration=5"]);
    assert_eq!(s.strategy(), safecell::control::Strategy::Paper);
    for strategy in ["paper", "multi_point", "predictive"] {
        let s = scenario("test3.toml", &["sim.duration=5", &format!("controller.strategy={strategy}")]);
        let mut world = World::from_scenario(&s).unwrap();
        sim::run(&mut world, s.steps, |f| if f.ssm.scale == 1.0 { Ok(()) } else { Err(f.time) })
            .unwrap_or_else(|t| panic!("{strategy} scaled at t = {t}"));
    }
}

#[test]
fn monitoring_every_link_is_never_less_strict_than_the_closest_point() {
    // Same motion (the paper strategy ignores the monitor); at every step
    // the every-link margin is at most the closest-point one, and sometimes
    // a farther, faster link binds.
    let closest = scenario("test3_crowded.toml", &["sim.duration=30"]);
    let every = scenario("test3_crowded.toml", &["sim.duration=30", "safety.monitor=every_link"]);
    let (mut a, mut b) = (World::from_scenario(&closest).unwrap(), World::from_scenario(&every).unwrap());
    let mut stricter = 0;
    for _ in 0..closest.steps {
        a.step();
        b.step();
        let (fa, fb) = (a.frame(), b.frame());
        assert_eq!(fa.q, fb.q, "the monitor does not change the motion");
        assert!(fb.ssm.margin <= fa.ssm.margin + 1e-12, "t = {}: {:?} vs {:?}", fa.time, fb.ssm, fa.ssm);
        stricter += usize::from(fb.ssm.margin < fa.ssm.margin - 1e-6);
    }
    // (73 of the 30 000 steps here.)
    assert!(stricter > 20, "another link was binding in {stricter} steps");
}
