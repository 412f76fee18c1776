//! Several co-workers (`[[human]]`): each walks, each is counted, d_min is
//! over all of them, and a one-person `[human]` cell is unchanged.

use crate::common::{load_err, scenario_file};
use safecell::human::{MotionSpec, coworker_seed};
use safecell::runner::run_to_dir;
use safecell::scenario::Scenario;
use safecell::sim::{CellModel, World};

/// The FANUC holding its Test 1 pose; co-worker 1 walks in along X from
/// t = 0 and back out, co-worker 2 walks in along Y from t = 6 s.
const TWO: &str = r#"
name = "two co-workers"
[sim]
duration = 14.0
[robot]
model = "builtin:fanuc_m710ic50"
max_joint_accel = 4.0
[controller]
kp = 1.5
ki = 0.3
k_rep = 0.8
d0 = 1.0
[[human]]
motion = "approach"
from = [3.6, 0.0]
to = [2.0, 0.0]
speed = 0.8
pause = 1.0
[[human]]
motion = "approach"
from = [1.2, 3.6]
to = [1.2, 1.1]
speed = 0.8
pause = 1.0
start_delay = 6.0
[task]
mode = "hold"
home_q_deg = [0, 0, 0, 0, -90, 0]
"#;

fn load(text: &str) -> (tempfile::TempDir, Scenario) {
    let (dir, path) = scenario_file(text);
    let scenario = Scenario::load(&path, &[]).unwrap();
    (dir, scenario)
}

#[test]
fn d_min_is_over_every_co_worker_and_switches_between_them() {
    let (_dir, scenario) = load(TWO);
    assert_eq!(scenario.humans.len(), 2);
    let mut world = World::from_scenario(&scenario).unwrap();
    let mut nearest_at = Vec::new();
    let mut min_each = [f64::INFINITY; 2];
    for _ in 0..scenario.steps {
        world.step();
        let f = world.frame();
        assert_eq!((f.bodies.len(), f.distances.len()), (2, 2));
        let smallest = f.distances[0].min(f.distances[1]);
        assert_eq!(f.truth.proximity.distance, smallest, "d_min is the smaller of the two at t = {}", f.time);
        assert_eq!(f.distances[f.truth.coworker], smallest);
        for (m, d) in min_each.iter_mut().zip(f.distances) {
            *m = m.min(*d);
        }
        nearest_at.push(f.truth.coworker);
    }
    // Co-worker 1 comes first and leaves; co-worker 2 comes later: the
    // nearest switches from the first to the second (and only once).
    let switches = nearest_at.windows(2).filter(|w| w[0] != w[1]).count();
    assert_eq!(nearest_at.first(), Some(&0));
    assert_eq!(nearest_at.last(), Some(&1));
    assert_eq!(switches, 1, "the nearest co-worker changed {switches} times");
    // Both came within d0, so both were avoided.
    assert!(min_each.iter().all(|d| *d < 1.0 && *d > 0.0), "{min_each:?}");
}

#[test]
fn the_trace_and_summary_count_each_co_worker() {
    let (_dir, scenario) = load(TWO);
    let out = tempfile::tempdir().unwrap();
    let summary = run_to_dir(&scenario, out.path(), Default::default(), &mut |_| {}, &mut |_| {}).unwrap().summary;
    let text = std::fs::read_to_string(out.path().join("trace.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let tail = &header[header.len() - 8..];
    assert_eq!(
        tail,
        ["nearest", "d_min_1", "d_min_2", "human2_x", "human2_y", "human2_z", "human2_heading", "human2_speed"]
    );
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<f64>> =
        lines.map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap_or(f64::NAN)).collect::<Vec<f64>>()).collect();
    let (d, d1, d2, nearest) = (col("d_min"), col("d_min_1"), col("d_min_2"), col("nearest"));
    for r in &rows {
        assert_eq!(r[d], r[d1].min(r[d2]));
        assert_eq!(r[nearest], if r[d2] < r[d1] { 2.0 } else { 1.0 });
    }
    // Co-worker 2 starts at its `from`.
    assert_eq!((rows[0][col("human2_x")], rows[0][col("human2_y")]), (1.2, 3.6));
    assert_eq!(summary.coworkers.len(), 2);
    for (i, c) in summary.coworkers.iter().enumerate() {
        let column = if i == 0 { d1 } else { d2 };
        let min = rows.iter().map(|r| r[column]).fold(f64::INFINITY, f64::min);
        assert_eq!(c.min_distance_m, min, "co-worker {}", i + 1);
    }
    let overall = summary.coworkers.iter().map(|c| c.min_distance_m).fold(f64::INFINITY, f64::min);
    assert_eq!(summary.min_distance_m, overall);
    let nearest_total: f64 = summary.coworkers.iter().map(|c| c.nearest_time_s).sum();
    assert!((nearest_total - summary.duration_s).abs() < 1e-9);
    assert!(summary.to_string().contains("co-worker 2"), "{summary}");
}

#[test]
fn one_human_table_is_one_co_worker_with_the_old_columns() {
    let (_dir, scenario) = load("[human]\nmotion = \"stand\"\nfrom = [3.0, 0.0]\n[sim]\nduration = 0.01\n");
    assert_eq!(scenario.humans.len(), 1);
    let out = tempfile::tempdir().unwrap();
    let summary = run_to_dir(&scenario, out.path(), Default::default(), &mut |_| {}, &mut |_| {}).unwrap().summary;
    let text = std::fs::read_to_string(out.path().join("trace.csv")).unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.ends_with(",object_x,object_y,object_z"), "{header}");
    assert!(summary.coworkers.is_empty());
    let json = serde_json::to_string(&summary).unwrap();
    assert!(!json.contains("\"coworkers\""));
}

#[test]
fn each_random_walker_has_its_own_stream() {
    let walker = |seed: &str| {
        format!(
            "[[human]]\nmotion = \"random\"\narea = {{ min = [1.5, -2.0], max = [4.0, 2.0] }}\n{seed}\n\
             [[human]]\nmotion = \"random\"\narea = {{ min = [1.5, -2.0], max = [4.0, 2.0] }}\n"
        )
    };
    let (_dir, scenario) = load(&walker(""));
    let seeds: Vec<u64> = scenario
        .humans
        .iter()
        .map(|h| match &h.motion {
            MotionSpec::Random(w) => w.seed,
            other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(seeds, [1, coworker_seed(1, 1)]);
    assert_ne!(seeds[0], seeds[1]);
    // A sweep's seed s gives co-worker i coworker_seed(s, i): different
    // walkers, the same again for the same seed.
    let model = CellModel::headless(&scenario).unwrap();
    let reference = |m: &CellModel, i: usize| m.humans()[i].trajectory.sample(7.0).position;
    let a = model.with_walk_seed(9);
    let b = model.with_walk_seed(9);
    assert_ne!(reference(&a, 0), reference(&a, 1));
    assert_eq!((reference(&a, 0), reference(&a, 1)), (reference(&b, 0), reference(&b, 1)));
    assert_ne!(reference(&a, 1), reference(&model.with_walk_seed(10), 0));
    let seeds: Vec<u64> =
        a.human_specs().iter().map(|h| if let MotionSpec::Random(w) = &h.motion { w.seed } else { 0 }).collect();
    assert_eq!(seeds, [9, coworker_seed(9, 1)]);
}

#[test]
fn bad_co_worker_lists_are_refused_with_the_entry_named() {
    assert_eq!(
        load_err("human = []\n"),
        "x.toml: human: lists no co-worker: give at least one [[human]] entry (or one [human] table) (line 1)"
    );
    let many = "[[human]]\n".repeat(9);
    assert!(load_err(&many).contains("human: lists 9 co-workers; a cell holds at most 8"), "{}", load_err(&many));
    let msg = load_err("[[human]]\nmotion = \"stand\"\n[[human]]\nmotion = \"oscillate\"\nfrom = [1, 1]\n");
    assert!(msg.contains("human[1].to: is required when human[1].motion = \"oscillate\""), "{msg}");
    let msg = load_err("[[human]]\nmotion = \"stand\"\n[[human]]\nsped = 3\n");
    assert!(msg.starts_with("x.toml: human[1].sped = 3: unknown field `sped`"), "{msg}");
    assert!(msg.ends_with("(line 4)"), "{msg}");
    let msg = load_err("[[human]]\nheight = 3.0\n");
    assert!(msg.contains("human[0].height = 3: must be between 1.0 and 2.5 m"), "{msg}");
}

/// `scenarios/cobot_bench.toml`: the 7-joint cobot on its pedestal, two
/// co-workers, pick and place. Its own paper-style rows: no collision,
/// the task done, accelerations within limits, every joint inside its
/// interval at every step, and both co-workers met and avoided.
#[test]
fn the_cobot_bench_passes_its_own_rows() {
    let scenario = crate::common::scenario("cobot_bench.toml", &[]);
    let mut world = World::from_scenario(&scenario).unwrap();
    let robot = world.model().robot().clone();
    assert_eq!((robot.name.as_str(), robot.dof()), ("cobot7", 7));
    let (lo, hi) = (robot.lower_limits().to_vec(), robot.upper_limits().to_vec());
    let accel = robot.acceleration_limits().to_vec();
    let dt = scenario.dt;
    let mut qd_prev = [0.0; 7];
    let mut builder = safecell::sim::SummaryBuilder::new(safecell::sim::summary_context(world.model()));
    for _ in 0..scenario.steps {
        world.step();
        let f = world.frame();
        for i in 0..7 {
            assert!(f.q[i] >= lo[i] && f.q[i] <= hi[i], "joint {} left its interval at t = {}", i + 1, f.time);
            let change = (f.qd[i] - qd_prev[i]).abs();
            assert!(
                change <= accel[i] * dt * (1.0 + 1e-9),
                "joint {} changed speed by {change} at t = {}",
                i + 1,
                f.time
            );
        }
        qd_prev.copy_from_slice(f.qd);
        use safecell::sim::FrameSink;
        let Ok(()) = builder.record(&f);
    }
    let s = builder.finish(0.0);
    assert_eq!(s.collision_steps, 0);
    assert!(s.min_distance_m > 0.3, "{}", s.min_distance_m);
    assert!(s.cycles_completed >= 3, "{} cycles", s.cycles_completed);
    assert!(s.max_tcp_accel_mps2 < 10.0, "{}", s.max_tcp_accel_mps2);
    assert_eq!(s.coworkers.len(), 2);
    for (i, c) in s.coworkers.iter().enumerate() {
        assert!(c.min_distance_m < 0.6, "co-worker {} never came within d0: {}", i + 1, c.min_distance_m);
        assert!(c.nearest_time_s > 5.0, "co-worker {} was nearest {} s", i + 1, c.nearest_time_s);
    }
}

/// The pedestal is drawn and counted: a co-worker's hand at the column is
/// nearer to the robot than to the arm above it.
#[test]
fn the_pedestal_is_part_of_the_robot() {
    let text = |pedestal: &str| {
        format!(
            "[robot]\nmodel = \"builtin:cobot7\"\nbase = {{ position = [0, 0, 0.75] }}\n{pedestal}\n\
             [human]\nmotion = \"stand\"\nfrom = [0.55, 0.0]\n[task]\nhome_q_deg = [0, 0, 0, 0, 0, 0, 0]\n"
        )
    };
    let d_min = |pedestal: &str| {
        let (_dir, scenario) = load(&text(pedestal));
        let mut world = World::from_scenario(&scenario).unwrap();
        world.step();
        let f = world.frame();
        (f.truth.proximity.distance, world.model().robot().link(f.truth.proximity.link).name.clone())
    };
    let (bare, bare_link) = d_min("");
    let (on, on_link) = d_min("pedestal = { radius = 0.2 }");
    // A standing co-worker 0.55 m from the column's axis: its body is
    // about 0.2 m across, so 0.15 m from a 0.2 m pedestal.
    assert!(on < bare - 0.1, "pedestal {on} m, none {bare} m");
    assert_eq!(on_link, "base_link");
    assert_ne!(bare_link, "");
    let (_dir, scenario) = load(&text("pedestal = { radius = 0.2 }"));
    let robot = safecell::sim::CellModel::from_scenario(&scenario).unwrap();
    let root = &robot.robot().links()[0];
    assert!(root.visuals.iter().any(|v| v.material.as_deref() == Some("pedestal")), "the pedestal is drawn");
}

#[test]
fn a_bad_pedestal_is_refused() {
    let msg = load_err("[robot]\nbase = { position = [0, 0, 0.5] }\npedestal = { radius = 0.2, height = 0.8 }\n");
    assert!(
        msg.contains("robot.pedestal.height = 0.8: reaches 0.300 m below the floor (robot.base.position's z is 0.5); give at most 0.5"),
        "{msg}"
    );
    let msg = load_err("[robot]\npedestal = { radius = 0.2 }\n");
    assert!(msg.contains("robot.pedestal: stands on the floor with no height"), "{msg}");
    let msg = load_err("[robot]\nbase = { position = [0, 0, 0.5] }\npedestal = { radius = -1 }\n");
    assert!(msg.contains("robot.pedestal.radius = -1: must be > 0"), "{msg}");
}

/// The robot's clearance to the fixed cell: measured where there are
/// fixtures, absent where there are none, and a contact counted when a
/// table stands in the arm's way.
#[test]
fn fixture_clearance_is_measured_and_contacts_counted() {
    let run = |name: &str, overrides: &[&str]| {
        let scenario = crate::common::scenario(name, overrides);
        let out = tempfile::tempdir().unwrap();
        run_to_dir(&scenario, out.path(), Default::default(), &mut |_| {}, &mut |_| {}).unwrap().summary
    };
    let none = run("test1.toml", &["sim.duration=1"]);
    assert_eq!(none.fixtures, None);
    let bench = run("cobot_bench.toml", &["sim.duration=20"]).fixtures.unwrap();
    assert!(bench.clearance_m > 0.0 && bench.clearance_m < 0.2, "{}", bench.clearance_m);
    assert_eq!((bench.contact_steps, bench.link.as_str()), (0, "gripper"));
    // A table whose top reaches the resting gripper of the FANUC (TCP at
    // 1.166, 0, 1.28): touching all along.
    let table = "cell.tables=[{ position = [1.166, 0.0], size = [0.4, 0.4, 1.3] }]";
    let hit = run("test1.toml", &["sim.duration=1", table]);
    let fixtures = hit.fixtures.clone().unwrap();
    assert_eq!((fixtures.clearance_m, fixtures.contact_steps), (0.0, hit.steps));
    let json = serde_json::to_value(&hit).unwrap();
    assert_eq!(json["fixtures"]["contact_steps"], 1000);
}
