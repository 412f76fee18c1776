//! The paper's Tests 1–3, run headless from scenarios/, against the figures
//! the paper reports (tolerances from the issue that asked for them).

use crate::common::scenario;
use safecell::runner::simulate;

#[test]
fn test1_frontal_approach_keeps_0_75_m() {
    let s = simulate(&scenario("test1.toml", &[])).expect("test1 runs");
    // Paper: minimum robot–co-worker distance 0.75 m over all cycles.
    assert!((0.70..=0.80).contains(&s.min_distance_m), "min distance {}", s.min_distance_m);
    assert_eq!(s.collision_steps, 0);
    // The robot did react (the co-worker entered d0 = 1 m) and came back to rest.
    assert!(s.avoidance_time_s > 5.0, "avoidance time {}", s.avoidance_time_s);
    assert!(s.final_rest_error_m < 0.01, "rest error {}", s.final_rest_error_m);
    assert!(s.max_tcp_accel_mps2 < 10.0, "accel {}", s.max_tcp_accel_mps2);
    assert!(s.max_joint_speed_ratio <= 1.0 + 1e-12);
}

#[test]
fn test1_result_holds_at_a_5_ms_step() {
    let fine = simulate(&scenario("test1.toml", &[])).unwrap();
    let coarse = simulate(&scenario("test1.toml", &["sim.dt=0.005"])).unwrap();
    assert_eq!(coarse.steps, 12_000);
    assert!(
        (fine.min_distance_m - coarse.min_distance_m).abs() <= 0.02,
        "1 ms: {}, 5 ms: {}",
        fine.min_distance_m,
        coarse.min_distance_m
    );
}

#[test]
fn test2_side_approach_min_y_0_52_m_mainly_axis_1() {
    let s = simulate(&scenario("test2.toml", &[])).expect("test2 runs");
    // Paper: minimum Y distance TCP – co-worker 0.52 m.
    let y = s.min_tcp_separation_m.y;
    assert!((0.47..=0.57).contains(&y), "min Y separation {y}");
    assert_eq!(s.collision_steps, 0);
    // "Collision avoidance relies mainly on motion along axis 1."
    let t = &s.joint_travel_rad;
    assert!(t[0] > t[1] && t[0] > t[2], "joint travel {t:?}");
    assert!(s.max_tcp_accel_mps2 < 10.0, "accel {}", s.max_tcp_accel_mps2);
    assert!(s.final_rest_error_m < 0.01, "rest error {}", s.final_rest_error_m);
}

#[test]
fn test3_pick_and_place_completes_cycles_without_collision() {
    let s = simulate(&scenario("test3.toml", &[])).expect("test3 runs");
    assert!(s.cycles_completed >= 3, "cycles {}", s.cycles_completed);
    assert_eq!(s.collision_steps, 0);
    let avoid = s.time_in_state_s.get("avoid").copied().unwrap_or(0.0);
    assert!(avoid > 0.0, "the co-worker never got in the way");
    for state in ["to_object", "pick", "to_goal", "place", "to_home"] {
        assert!(s.time_in_state_s.get(state).copied().unwrap_or(0.0) > 0.0, "state {state} never visited");
    }
    let total: f64 = s.time_in_state_s.values().sum();
    assert!((total - s.duration_s).abs() < 1e-6, "state times sum to {total}");
}

#[test]
fn collisions_are_counted_when_avoidance_is_off() {
    // Repulsion disabled, the co-worker walks straight through the tool.
    let s = simulate(&scenario(
        "test1.toml",
        &["controller.k_rep=0", "human.to=[0.9, 0.0]", "human.cycles=1", "sim.duration=20"],
    ))
    .unwrap();
    assert!(s.collision_steps > 100, "collision steps {}", s.collision_steps);
    assert!(s.min_distance_m < 0.0 && s.min_distance_m.is_finite(), "{}", s.min_distance_m);
    // With repulsion on, a co-worker walking to 1.9 m (0.5 m closer than in
    // Test 1) is avoided without contact.
    let avoided =
        simulate(&scenario("test1.toml", &["human.to=[1.9, 0.0]", "human.cycles=1", "sim.duration=20"])).unwrap();
    assert_eq!(avoided.collision_steps, 0);
}

#[test]
fn test3_picks_and_places_only_at_the_grasp_and_place_points() {
    use safecell::control::{ObjectState, TaskState};
    let scenario = scenario("test3.toml", &[]);
    let mut world = safecell::sim::World::from_scenario(&scenario).unwrap();
    let cfg = world.model().task().pick_place_config().unwrap().clone();
    let (grasp, place) = (cfg.grasp_point(), cfg.place_point());
    let mut prev = TaskState::Home;
    let mut picks = 0;
    let mut places = 0;
    for _ in 0..scenario.steps {
        world.step();
        let f = world.frame();
        // The object attaches at the end of Pick and lets go at the end of
        // Place: the TCP must be at the point then, within the tolerance.
        if prev == TaskState::Pick && f.state == TaskState::ToGoal {
            assert!((f.tcp - grasp).length() < cfg.layout.tolerance + 1e-3, "picked at {:?}", f.tcp);
            assert!(f.objects.iter().flatten().any(|o| o.state == ObjectState::Carried));
            picks += 1;
        }
        if prev == TaskState::Place && f.state == TaskState::ToHome {
            assert!((f.tcp - place).length() < cfg.layout.tolerance + 1e-3, "placed at {:?}", f.tcp);
            places += 1;
        }
        prev = f.state;
    }
    assert!(picks >= 3 && places >= 3, "picks {picks}, places {places}");
}
