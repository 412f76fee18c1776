//! Perception in the loop (`[[sensor]]`): every bad sensor key's message,
//! the notes for what the loader rounds, ideal sensors against the true
//! distance within the derived sampling bound, the unseen policies,
//! determinism with sensors whatever the threads, and the trace columns
//! that only sensors add.

use crate::common::{load_err, root, scenario_file, world_err};
use safecell::runner::run_to_dir;
use safecell::scenario::Scenario;
use safecell::sim::World;

/// A depth camera beside the robot looking at Test 1's co-worker, with
/// `extra` keys appended.
fn depth(extra: &str) -> String {
    format!("[[sensor]]\nkind = \"depth\"\nposition = [1.0, 1.5, 2.5]\nlook_at = [2.6, 0.0, 1.0]\n{extra}")
}

#[test]
fn a_zero_or_negative_rate_is_rejected_with_key_and_line() {
    assert_eq!(load_err(&depth("rate = 0\n")), "x.toml: sensor[0].rate = 0: must be > 0 (line 5)");
    assert_eq!(load_err(&depth("rate = -30\n")), "x.toml: sensor[0].rate = -30: must be > 0 (line 5)");
}

#[test]
fn a_resolution_over_4096_is_rejected() {
    assert_eq!(load_err(&depth("width = 5000\n")), "x.toml: sensor[0].width = 5000: must be 1 to 4096 pixels (line 5)");
    assert_eq!(load_err(&depth("height = 0\n")), "x.toml: sensor[0].height = 0: must be 1 to 4096 pixels (line 5)");
}

#[test]
fn a_latency_shorter_than_dt_is_allowed_but_noted() {
    let (_dir, path) = scenario_file(&depth("latency = 0.0004\n"));
    let scenario = Scenario::load(&path, &[]).expect("a short latency is allowed");
    let notes: Vec<String> = scenario.notes.iter().map(|n| n.to_string()).collect();
    assert_eq!(notes, ["sensor[0].latency = 0.0004: is shorter than sim.dt: rounded to 0 steps (0 s) (line 5)"]);
    let (_dir, path) = scenario_file(&depth("latency = 0.0504\n"));
    let notes: Vec<String> = Scenario::load(&path, &[]).unwrap().notes.iter().map(|n| n.to_string()).collect();
    assert_eq!(
        notes,
        ["sensor[0].latency = 0.0504: is not a whole number of steps: rounded to 50 steps (0.05 s) (line 5)"]
    );
    // A whole number of steps says nothing.
    let (_dir, path) = scenario_file(&depth("latency = 0.05\n"));
    assert!(Scenario::load(&path, &[]).unwrap().notes.is_empty());
}

#[test]
fn a_rate_above_the_step_rate_is_noted() {
    let (_dir, path) = scenario_file(&depth("rate = 5000\n"));
    let notes: Vec<String> = Scenario::load(&path, &[]).unwrap().notes.iter().map(|n| n.to_string()).collect();
    assert_eq!(notes, ["sensor[0].rate = 5000: is above 1/sim.dt = 1000 Hz: the sensor captures once a step (line 5)"]);
}

#[test]
fn keys_of_the_other_kind_are_rejected() {
    assert_eq!(
        load_err(&depth("noise = 0.01\n")),
        "x.toml: sensor[0].noise: is only used by kind = \"skeleton\" (line 5)"
    );
    let skeleton =
        "[[sensor]]\nkind = \"skeleton\"\nposition = [1.0, 1.5, 2.5]\nlook_at = [2.6, 0.0, 1.0]\nwidth = 640\n";
    assert_eq!(load_err(skeleton), "x.toml: sensor[0].width: is only used by kind = \"depth\" (line 5)");
}

#[test]
fn ranges_fov_dropout_and_names_are_checked() {
    assert_eq!(
        load_err(&depth("range_min = 2.0\nrange_max = 1.0\n")),
        "x.toml: sensor[0].range_max = 1: must be above range_min (line 6)"
    );
    assert_eq!(load_err(&depth("fov_deg = 180\n")), "x.toml: sensor[0].fov_deg = 180: must be > 0 and < 180 (line 5)");
    assert_eq!(load_err(&depth("dropout = 1.0\n")), "x.toml: sensor[0].dropout = 1: must be >= 0 and < 1 (line 5)");
    assert_eq!(
        load_err(&depth("fov_deg = 60\nintrinsics = { fx = 300, fy = 300 }\n")),
        "x.toml: sensor[0].intrinsics: and fov_deg are alternatives: give one (line 6)"
    );
    assert_eq!(
        load_err(&depth("name = \"a b\"\n")),
        "x.toml: sensor[0].name = \"a b\": must be letters, digits, '_' or '-' (it names a folder) (line 5)"
    );
    let twice = format!("{}{}", depth("name = \"cam\"\n"), depth("name = \"cam\"\n"));
    assert_eq!(load_err(&twice), "x.toml: sensor[1].name = \"cam\": is sensor[0]'s name too (line 10)");
    let same = "[[sensor]]\nkind = \"depth\"\nposition = [1.0, 1.5, 2.5]\nlook_at = [1.0, 1.5, 2.5]\n";
    assert!(load_err(same).starts_with("x.toml: sensor[0].look_at: must differ from position"), "{}", load_err(same));
    let kind = "[[sensor]]\nkind = \"lidar\"\nposition = [1.0, 1.5, 2.5]\nlook_at = [2.6, 0.0, 1.0]\n";
    assert!(
        load_err(kind).starts_with("x.toml: sensor[0].kind = \"lidar\": unknown variant `lidar`"),
        "{}",
        load_err(kind)
    );
    assert!(
        load_err("[perception]\nunseen = \"guess\"\n")
            .starts_with("x.toml: perception.unseen = \"guess\": unknown variant"),
    );
    assert_eq!(
        load_err("[perception]\nneighbor_radius = 0.2\n"),
        "x.toml: perception.neighbor_radius = 0.2: must be at most 0.1 m (the point grid's cell) (line 2)"
    );
}

#[test]
fn a_pose_inside_the_robot_or_the_cell_is_rejected() {
    let inside = "[[sensor]]\nkind = \"depth\"\nposition = [0.0, 0.0, 0.5]\nlook_at = [2.6, 0.0, 1.0]\n";
    let msg = world_err(inside);
    assert!(
        msg.starts_with("x.toml: sensor[0].position = [0, 0, 0.5]: is inside the robot at its home pose (link \""),
        "{msg}"
    );
    let under = "[[sensor]]\nkind = \"depth\"\nposition = [3.0, 0.0, -0.5]\nlook_at = [2.6, 0.0, 1.0]\n";
    assert_eq!(world_err(under), "x.toml: sensor[0].position = [3, 0, -0.5]: must be above the floor (z > 0) (line 3)");
    let unknown = depth("link = \"wrist\"\n");
    let msg = world_err(&unknown);
    assert!(msg.starts_with("x.toml: sensor[0].link = \"wrist\": is not a link of the robot (links: "), "{msg}");
}

#[test]
fn a_sensor_override_names_its_canonical_key() {
    let (_dir, path) = scenario_file(&depth(""));
    let err = Scenario::load(&path, &["sensor.0.rate=-1".into()]).expect_err("a negative rate is rejected");
    assert_eq!(
        err.to_string().replace(&path.display().to_string(), "x.toml"),
        "x.toml: sensor[0].rate = -1: must be > 0 (set by --set)"
    );
    let err = Scenario::load(&path, &["sensor.3.rate=10".into()]).expect_err("there is no sensor 3");
    let msg = err.to_string().replace(&path.display().to_string(), "x.toml");
    assert!(msg.contains("sensor.3.rate"), "{msg}");
}

/// Test 1's scenario with `extra` appended (sections and sensors).
fn test1_with(extra: &str) -> String {
    let base = std::fs::read_to_string(root().join("scenarios/test1.toml")).expect("test1.toml");
    format!("{base}\n{extra}")
}

fn world_of(text: &str, overrides: &[&str]) -> World {
    let (_dir, path) = scenario_file(text);
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scenario = Scenario::load(&path, &overrides).expect("valid scenario");
    World::from_scenario(&scenario).expect("valid cell")
}

/// With an ideal depth camera (no noise, no dropout, no latency, a capture
/// every step) the perceived points are exact surface points of the true
/// body, so the perceived distance is never below the true one (up to the
/// f32 depth image's rounding), and exceeds it by at most the sampling
/// resolution where the closest point is seen: adjacent pixels' rays are
/// z/f apart at depth z (f the focal length in pixels), z/(f·cos θ) on a
/// surface inclined at θ to the ray, so every seen surface point is within
/// (√2/2)·z/(f·cos θ) of a sample, and the distance to the robot is
/// 1-Lipschitz. Bound taken at θ = 60°: √2·z/f.
#[test]
fn ideal_sensors_agree_with_the_truth_within_the_sampling_resolution() {
    let (width, fov_deg) = (320.0, 87.0_f64);
    let camera = glam::DVec3::new(1.0, 1.5, 2.5);
    let sensor = format!(
        "[perception]\nmargin = 0.01\nnoise_sigmas = 0\n\n[[sensor]]\nname = \"ideal\"\nkind = \"depth\"\n\
         position = [1.0, 1.5, 2.5]\nlook_at = [2.6, 0.0, 1.0]\nrate = 200\nlatency = 0\nwidth = {width}\n\
         height = 240\nfov_deg = {fov_deg}\n"
    );
    let mut world = world_of(&test1_with(&sensor), &["sim.dt=0.005", "sim.duration=12"]);
    let forward = (glam::DVec3::new(2.6, 0.0, 1.0) - camera).normalize();
    let f = width * 0.5 / (fov_deg.to_radians() * 0.5).tan();
    let (mut worst, mut worst_bound, mut seen, mut sum) = (f64::NEG_INFINITY, 0.0, 0, 0.0);
    for _ in 0..2400 {
        world.step();
        let frame = world.frame();
        let p = frame.perception.expect("a cell with sensors has perception");
        if !p.seen {
            continue;
        }
        seen += 1;
        assert_eq!(p.age, Some(0.0), "no latency, a capture every step");
        let (perceived, truth) = (frame.proximity.distance, frame.truth.proximity.distance);
        assert!(perceived >= truth - 1e-5, "t = {}: perceived {perceived} below the true {truth}", frame.time);
        let z = (frame.truth.proximity.human_point - camera).dot(forward);
        let bound = std::f64::consts::SQRT_2 * z / f;
        assert!(
            perceived - truth <= bound,
            "t = {}: perceived {perceived} exceeds the true {truth} by more than {bound} (z = {z})",
            frame.time
        );
        if perceived - truth > worst {
            (worst, worst_bound) = (perceived - truth, bound);
        }
        sum += perceived - truth;
    }
    assert!(seen > 2000, "the camera sees the co-worker nearly always ({seen} of 2400 steps)");
    assert!(sum / seen as f64 <= 0.01, "mean excess {} m", sum / seen as f64);
    eprintln!("worst excess {worst:.4} m (bound there {worst_bound:.4} m), mean {:.4} m", sum / seen as f64);
}

/// A camera that never sees the co-worker: with `unseen = "stop"` the
/// robot is held at home; with `hold_last` and nothing ever seen it works
/// as in an empty cell.
#[test]
fn the_stop_policy_holds_the_robot_while_nothing_is_seen() {
    let blind = "[[sensor]]\nkind = \"depth\"\nposition = [-1.0, 0.0, 2.5]\nlook_at = [-2.5, 0.0, 0.0]\n\
                 width = 64\nheight = 48\n";
    let text = |policy: &str| {
        let base = std::fs::read_to_string(root().join("scenarios/test3.toml")).expect("test3.toml");
        format!("{base}\n[perception]\nunseen = \"{policy}\"\n\n{blind}")
    };
    let mut world = world_of(&text("stop"), &["sim.duration=2"]);
    let home = world.frame().q.to_vec();
    for _ in 0..2000 {
        world.step();
        let frame = world.frame();
        let p = frame.perception.expect("perception");
        assert!(!p.seen && p.stop, "t = {}: never seen, so stopped", frame.time);
        assert!(frame.qd.iter().all(|v| *v == 0.0), "t = {}: q̇ = {:?}", frame.time, frame.qd);
    }
    assert_eq!(world.frame().q, &home[..]);
    let mut world = world_of(&text("hold_last"), &["sim.duration=2"]);
    for _ in 0..2000 {
        world.step();
    }
    let frame = world.frame();
    assert!(!frame.perception.expect("perception").stop);
    let moved = frame.q.iter().zip(&home).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(moved > 0.05, "the robot works when nothing is held (moved {moved} rad)");
}

/// A narrow camera on Test 1's far turn-around point sees the co-worker
/// leave: under `grow` the last estimate then grows at safety.human_speed
/// per second since its capture, and the perceived distance falls below
/// `hold_last`'s.
#[test]
fn the_grow_policy_grows_the_last_estimate_at_the_human_speed() {
    let narrow = "[[sensor]]\nkind = \"depth\"\nposition = [3.6, -2.0, 1.2]\nlook_at = [3.6, 0.0, 1.0]\n\
                  width = 96\nheight = 96\nfov_deg = 25\nrate = 30\n";
    let run = |policy: &str| {
        let mut world = world_of(&test1_with(&format!("[perception]\nunseen = \"{policy}\"\n\n{narrow}")), &[]);
        let mut out = Vec::new();
        for _ in 0..4000 {
            world.step();
            let f = world.frame();
            let p = f.perception.expect("perception");
            // The capture the held estimate comes from.
            let held = p.coworker.captured.map(|c| f.time - c as f64 * 0.001);
            out.push((f.time, p.seen, p.grown, held, f.proximity.distance));
        }
        out
    };
    let (grow, hold) = (run("grow"), run("hold_last"));
    let first_seen = grow.iter().position(|s| s.1).expect("the camera sees the co-worker at first");
    let lost = first_seen + grow[first_seen..].iter().position(|s| !s.1).expect("and then loses them");
    let (t, _, grown, held, d_grow) = grow[3999];
    assert!(!grow[3999].1, "t = {t}: still out of view");
    let held = held.expect("the co-worker was seen");
    assert!(held > 0.5, "last seen {held} s ago");
    assert!((grown - 1.6 * held).abs() < 1e-9, "grown {grown} m after {held} s at 1.6 m/s");
    assert!(d_grow < hold[3999].4 - 1.0, "grow {d_grow} m against hold_last {} m", hold[3999].4);
    assert!(hold[lost..].iter().all(|s| s.2 == 0.0), "hold_last never grows");
}

fn sensed_trace(threads: usize) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let scenario = Scenario::load(&root().join("scenarios/test3_sensed.toml"), &["sim.duration=2".into()]).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| run_to_dir(&scenario, dir.path(), Default::default(), &mut |_| {}, &mut |_| {})).unwrap();
    std::fs::read(dir.path().join("trace.csv")).unwrap()
}

#[test]
fn sensed_traces_are_the_same_bit_for_bit_whatever_the_threads() {
    let one = sensed_trace(1);
    let two = sensed_trace(2);
    let four = sensed_trace(4);
    assert!(one == two && two == four, "the trace depends on the thread count");
    let text = String::from_utf8(one).unwrap();
    let header = text.lines().next().unwrap();
    for column in ["d_min_true", "ssm_margin_true", "obs_age", "points", "seen"] {
        assert!(header.split(',').any(|c| c == column), "{column} missing from {header}");
    }
    // The last row saw the co-worker, through points.
    let names: Vec<&str> = header.split(',').collect();
    let last: Vec<&str> = text.lines().last().unwrap().split(',').collect();
    let at = |name: &str| last[names.iter().position(|c| *c == name).unwrap()];
    assert_eq!(at("seen"), "1");
    assert!(at("points").parse::<u64>().unwrap() > 100);
}

#[test]
fn without_sensors_the_trace_has_no_perception_columns() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = Scenario::load(&root().join("scenarios/test3.toml"), &["sim.duration=0.01".into()]).unwrap();
    run_to_dir(&scenario, dir.path(), Default::default(), &mut |_| {}, &mut |_| {}).unwrap();
    let text = std::fs::read_to_string(dir.path().join("trace.csv")).unwrap();
    let header = text.lines().next().unwrap();
    assert!(!header.contains("d_min_true") && !header.contains("obs_age"), "{header}");
}

fn tracker(position: &str, look_at: &str) -> String {
    format!(
        "[[sensor]]\nkind = \"skeleton\"\nposition = {position}\nlook_at = {look_at}\nrate = 1000\nlatency = 0\n\
         fov_deg = 100\nvfov_deg = 100\nrange_max = 8\n"
    )
}

/// An ideal body tracker (no noise, no dropout, no latency, every step)
/// reports the parts it sees exactly as they are, so the perceived
/// distance is never below the true one and equals it whenever the true
/// closest part is seen; seen from the side, the co-worker's own body hides
/// the far limb's keypoints.
#[test]
fn an_ideal_tracker_reports_the_true_parts_and_the_body_occludes_itself() {
    let behind = tracker("[5.5, 0.0, 1.4]", "[3.6, 0.0, 1.0]");
    let mut world = world_of(&test1_with(&behind), &["sim.duration=3"]);
    let (mut equal, mut parts) = (0, 0);
    for _ in 0..3000 {
        world.step();
        let frame = world.frame();
        let p = frame.perception.expect("perception");
        parts += p.coworker.parts.len();
        for (part, seen) in &p.coworker.parts {
            let truth = &frame.bodies[0].parts[*part as usize];
            assert_eq!((seen.a, seen.b, seen.radius), (truth.a, truth.b, truth.radius), "{part:?}");
        }
        let (perceived, truth) = (frame.proximity.distance, frame.truth.proximity.distance);
        assert!(perceived >= truth - 1e-9, "t = {}: perceived {perceived} below the true {truth}", frame.time);
        let closest = frame.truth.proximity.part.expect("the true body has parts");
        if p.coworker.parts.iter().any(|(part, _)| *part == closest) {
            assert!((perceived - truth).abs() < 1e-9, "t = {}: {perceived} against {truth}", frame.time);
            equal += 1;
        }
    }
    assert!(parts / 3000 >= 10, "about {} of 16 parts seen from behind", parts / 3000);
    assert!(equal > 1500, "the closest part seen in {equal} of 3000 steps");

    let side = tracker("[3.6, -3.0, 1.2]", "[3.6, 0.0, 1.0]");
    let mut world = world_of(&test1_with(&side), &["sim.duration=0.01"]);
    world.step();
    let p = world.frame().perception.expect("perception");
    let seen = p.coworker.parts.len();
    let names: Vec<_> = p.coworker.parts.iter().map(|(q, _)| *q).collect();
    // Keypoints are the parts' axis ends, inside the body: from its left
    // the right limbs, and those the left arm hangs in front of, are hidden.
    use safecell::human::BodyPart;
    assert!(p.seen && (4..16).contains(&seen), "from the side {seen} of 16 parts are seen: {names:?}");
    assert!(names.contains(&BodyPart::HandLeft) && names.contains(&BodyPart::Head), "{names:?}");
    assert!(!names.contains(&BodyPart::HandRight) && !names.contains(&BodyPart::FootRight), "{names:?}");
}
