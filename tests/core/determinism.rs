//! Same scenario and seed → the same trace, bit for bit; another seed → a
//! different co-worker.

use crate::common::root;
use safecell::runner::run_to_dir;
use safecell::scenario::Scenario;

fn trace_bytes(overrides: &[&str]) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scenario = Scenario::load(&root().join("scenarios/test3.toml"), &overrides).unwrap();
    run_to_dir(&scenario, dir.path(), Default::default(), &mut |_| {}, &mut |_| {}).unwrap();
    std::fs::read(dir.path().join("trace.csv")).unwrap()
}

#[test]
fn same_seed_same_trace_bit_for_bit() {
    let a = trace_bytes(&["sim.duration=20"]);
    let b = trace_bytes(&["sim.duration=20"]);
    assert!(a.len() > 1_000_000);
    assert!(a == b, "two runs of the same scenario differ");
}

#[test]
fn another_seed_changes_the_co_worker() {
    let a = trace_bytes(&["sim.duration=5"]);
    let b = trace_bytes(&["sim.duration=5", "human.seed=4"]);
    assert!(a != b);
}

#[test]
fn trace_floats_round_trip_exactly() {
    let bytes = trace_bytes(&["sim.duration=1"]);
    let text = String::from_utf8(bytes).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let row: Vec<&str> = text.lines().nth(501).unwrap().split(',').collect();
    // Step 500 simulated in-process must equal the written row, bit for bit.
    let scenario = Scenario::load(&root().join("scenarios/test3.toml"), &["sim.duration=1".to_string()]).unwrap();
    let mut world = safecell::sim::World::from_scenario(&scenario).unwrap();
    for _ in 0..=500 {
        world.step();
    }
    let f = world.frame();
    assert_eq!(f.step, 500);
    let parsed = |name: &str| row[col(name)].parse::<f64>().unwrap().to_bits();
    assert_eq!(parsed("q1"), f.q[0].to_bits());
    assert_eq!(parsed("qd6"), f.qd[5].to_bits());
    assert_eq!(parsed("d_min"), f.proximity.distance.to_bits());
    assert_eq!(parsed("tcp_vz"), f.tcp_velocity.z.to_bits());
    assert_eq!(parsed("human_x"), f.bodies[0].reference.x.to_bits());
    assert_eq!(row[col("t")], "0.5");
}

#[test]
fn rendering_does_not_change_the_trace() {
    use safecell::recording::RecordingOptions;
    use safecell::runner::RunOptions;
    let overrides: Vec<String> = ["sim.duration=3", "render.width=96", "render.height=64", "render.fps=10"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let scenario = Scenario::load(&root().join("scenarios/test3.toml"), &overrides).unwrap();
    let headless = tempfile::tempdir().unwrap();
    let rendered = tempfile::tempdir().unwrap();
    run_to_dir(&scenario, headless.path(), RunOptions::default(), &mut |_| {}, &mut |_| {}).unwrap();
    let options = RunOptions {
        render: Some(RecordingOptions { frames: true, video: false, backend: safecell::render::BackendChoice::Auto }),
        plots: false,
        depth_images: false,
    };
    let outcome = run_to_dir(&scenario, rendered.path(), options, &mut |_| {}, &mut |_| {}).unwrap();
    assert_eq!(outcome.recording.as_ref().map(|r| r.frames), Some(30));
    let a = std::fs::read(headless.path().join("trace.csv")).unwrap();
    let b = std::fs::read(rendered.path().join("trace.csv")).unwrap();
    assert!(a == b, "the trace changed when rendering");
    let frames = std::fs::read_dir(rendered.path().join("frames/iso")).unwrap().count();
    assert_eq!(frames, 30);
}
