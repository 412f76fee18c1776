//! `safecell falsify` as a user drives it: the worst case it writes replays
//! to the bit with `safecell run`, the search does not depend on --jobs, an
//! interrupted search resumes to the same result, and every bad input says
//! what to do.

use std::path::Path;
use std::process::Command;

use crate::common::root;
use safecell::falsify::{FalsifyConfig, FalsifyPlan, FalsifyReport, Method, Objective};

fn safecell() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_safecell"));
    c.current_dir(root());
    c
}

/// A short crowded Test 3 (8 s) so that a search takes seconds.
const SHORT: [&str; 2] = ["--set", "sim.duration=8"];

fn falsify(out: &Path, extra: &[&str]) -> (String, String) {
    let o = safecell()
        .args(["falsify", "scenarios/test3_crowded.toml", "--out", out.to_str().unwrap()])
        .args(SHORT)
        .args(extra)
        .output()
        .unwrap();
    let (stdout, stderr) =
        (String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned());
    assert!(o.status.success(), "falsify {extra:?} failed:\n{stderr}");
    (stdout, stderr)
}

/// `worst.toml` without its header (which names the folder).
fn worst_body(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("worst.toml")).unwrap();
    text.lines().filter(|l| !l.starts_with('#')).collect::<Vec<_>>().join("\n")
}

fn report(dir: &Path) -> FalsifyReport {
    serde_json::from_slice(&std::fs::read(dir.join("falsify.json")).unwrap()).unwrap()
}

#[test]
fn the_worst_case_replays_to_the_bit_and_the_search_ignores_the_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let (one, two) = (tmp.path().join("one"), tmp.path().join("two"));
    let (stdout, _) = falsify(&one, &["--budget", "14", "--jobs", "1", "--seed", "5"]);
    assert!(stdout.contains("cmaes: worst ssm_margin = "), "{stdout}");
    falsify(&two, &["--budget", "14", "--jobs", "2", "--seed", "5"]);
    let json = std::fs::read(one.join("falsify.json")).unwrap();
    assert_eq!(json, std::fs::read(two.join("falsify.json")).unwrap(), "1 and 2 threads");
    assert_eq!(worst_body(&one), worst_body(&two));
    let r = report(&one);
    assert_eq!(r.history.len(), 14);
    assert!(r.history.iter().enumerate().all(|(i, h)| h.eval == i as u64));
    let min = r.history.iter().map(|h| h.figures.robustness).fold(f64::INFINITY, f64::min);
    assert_eq!(r.best.figures.robustness, min, "the best is the smallest robustness");
    assert_eq!(r.best.params, r.history[r.best.eval as usize].params);
    // Every behaviour stays inside the scenario's bounds.
    for h in &r.history {
        for (v, d) in h.params.iter().zip(&r.meta.dimensions) {
            assert!(*v >= d.lo && *v <= d.hi, "{} = {v} outside [{}, {}]", d.name, d.lo, d.hi);
        }
    }
    // The user's replay: `safecell run worst.toml` gives the same margin, to the bit.
    let replay = tmp.path().join("replay");
    let o = safecell()
        .args(["run", one.join("worst.toml").to_str().unwrap(), "--no-render", "--out", replay.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(replay.join("summary.json")).unwrap()).unwrap();
    let margin = summary["worst_ssm_margin_m"].as_f64().unwrap();
    assert_eq!(margin.to_bits(), r.best.figures.robustness.to_bits(), "{margin} vs {}", r.best.figures.robustness);
    // falsify's own replay, beside it, is the same run.
    assert_eq!(std::fs::read(replay.join("trace.csv")).unwrap(), std::fs::read(one.join("worst/trace.csv")).unwrap());
    assert!(one.join("worst/plots/top_view.png").exists() && one.join("convergence.png").exists());
    assert!(!one.join("falsify.partial.jsonl").exists() && !one.join("sweep.lock").exists());
}

fn config(objective: Objective, method: Method, budget: u64) -> FalsifyConfig {
    FalsifyConfig {
        scenario: root().join("scenarios/test3_crowded.toml"),
        overrides: vec!["sim.duration=6".into()],
        packages: vec![],
        budget,
        objective,
        method,
        seed: 3,
        jobs: 2,
        waypoints: 3,
        bounds: vec!["speed=0.4:1.6".parse().unwrap()],
    }
}

#[test]
fn an_interrupted_search_resumes_to_the_same_result() {
    for method in [Method::Cem, Method::Cmaes] {
        let tmp = tempfile::tempdir().unwrap();
        let (whole, cut) = (tmp.path().join("whole"), tmp.path().join("cut"));
        let plan = FalsifyPlan::new(config(Objective::DMin, method, 26)).unwrap();
        let all = plan.execute(&whole, false, &mut |_| {}, &|_| {}).unwrap();
        assert_eq!((all.ran, all.resumed), (26, 0));
        // Interrupted after 9 evaluations: the journal keeps what finished.
        let seen = std::sync::atomic::AtomicU32::new(0);
        let cut_short = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            plan.execute(&cut, false, &mut |_| {}, &|_| {
                if seen.fetch_add(1, std::sync::atomic::Ordering::SeqCst) == 8 {
                    panic!("interrupted");
                }
            })
        }));
        assert!(cut_short.is_err());
        assert!(cut.join("falsify.partial.jsonl").exists());
        let err = plan.execute(&cut, false, &mut |_| {}, &|_| {}).unwrap_err().to_string();
        assert!(err.contains("holds an interrupted search") && err.contains("resume it"), "{err}");
        let other = FalsifyPlan::new(FalsifyConfig { seed: 4, ..config(Objective::DMin, method, 26) }).unwrap();
        let err = other.execute(&cut, true, &mut |_| {}, &|_| {}).unwrap_err().to_string();
        assert!(err.contains("cannot resume: the interrupted search there is another one"), "{err}");
        let mut resumed_from = 0;
        let rest = plan.execute(&cut, true, &mut |n| resumed_from = n, &|_| {}).unwrap();
        assert!(resumed_from >= 9, "{method:?}: {resumed_from}");
        assert_eq!(rest.resumed, resumed_from);
        assert_eq!(rest.ran, 26 - resumed_from, "{method:?}");
        assert_eq!(rest.report, all.report, "{method:?}: resumed = uninterrupted");
        assert_eq!(worst_body(&cut), worst_body(&whole));
    }
}

#[test]
fn the_objectives_read_the_run_as_documented() {
    // d_min floors at contact, collision_depth is signed, ssm_margin is d_min − S_p.
    let plan = FalsifyPlan::new(config(Objective::CollisionDepth, Method::Random, 1)).unwrap();
    let u = vec![0.5; plan.space().dim()];
    let (f, _) = plan.evaluate(&u);
    assert_eq!(f.robustness, f.min_distance_m);
    let ssm = FalsifyPlan::new(config(Objective::SsmMargin, Method::Random, 1)).unwrap().evaluate(&u).0;
    assert_eq!(ssm.robustness, ssm.worst_ssm_margin_m);
    assert!(ssm.worst_ssm_margin_m < ssm.min_distance_m, "S_p > 0 while the robot moves");
    let d = FalsifyPlan::new(config(Objective::DMin, Method::Random, 1)).unwrap().evaluate(&u).0;
    assert_eq!(d.robustness, d.min_distance_m.max(0.0));
}

#[test]
fn compare_runs_every_method_on_the_same_budget() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("cmp");
    let (stdout, _) = falsify(&out, &["--budget", "6", "--compare", "--set", "sim.duration=3", "-q"]);
    for m in ["cmaes", "cem", "random"] {
        assert_eq!(report(&out.join(m)).history.len(), 6, "{m}");
        assert!(stdout.contains(&format!("| {m} | ")), "{stdout}");
    }
    assert!(out.join("compare.md").exists() && out.join("convergence.png").exists());
}

#[test]
fn bad_input_says_what_to_do() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("x");
    let out = out.to_str().unwrap();
    let cases: &[(&[&str], i32, &str)] = &[
        (&["scenarios/test3_crowded.toml", "--budget", "0"], 2, "--budget <N>': must be at least 1"),
        (
            &["scenarios/test3_crowded.toml", "--bound", "speed=1.3:1.6"],
            2,
            "--bound speed=1.3:1.6: excludes the scenario's own values (human.speed_range gives 0.4 to 1.2)",
        ),
        (
            &["scenarios/test3_crowded.toml", "--bound", "x=3.5:4"],
            2,
            "excludes the scenario's own values (human.area (x) gives 1.4 to 3)",
        ),
        (&["scenarios/test3_crowded.toml", "--bound", "start_delay=2:5"], 2, "(human.start_delay gives 0)"),
        (&["scenarios/test3_crowded.toml", "--bound", "height=1:2"], 2, "unknown key \"height\": expected one of x, y"),
        (&["scenarios/test3_crowded.toml", "--bound", "speed=1:0.5"], 2, "LO 1 is above HI 0.5"),
        (&["scenarios/test3_crowded.toml", "--bound", "speed=0.4:3"], 2, "faster than 2 m/s, ISO 13855"),
        (&["scenarios/test3_crowded.toml", "--bound", "pause=-1:2"], 2, "times must be >= 0"),
        (&["scenarios/test3_crowded.toml", "--bound", "speed"], 2, "expected KEY=LO:HI"),
        (
            &["scenarios/test3_crowded.toml", "--bound", "waypoint.9.x=1.5:2"],
            2,
            "there are 8 waypoints (0 to 7): see --waypoints",
        ),
        (
            &["scenarios/test3_crowded.toml", "--bound", "speed=0.5:0.9", "--bound", "speed=0.6:0.8"],
            2,
            "speed is already bounded by another --bound",
        ),
        (
            &[
                "scenarios/test3_crowded.toml",
                "--waypoints",
                "1",
                "--bound",
                "x=2",
                "--bound",
                "y=0",
                "--bound",
                "speed=1",
                "--bound",
                "pause=1",
            ],
            2,
            "every dimension of the search is fixed",
        ),
        (
            &["scenarios/test1.toml"],
            1,
            "the co-worker (human.motion = \"oscillate\") has no area, speeds or pauses to search: give it human.motion = \"random\"",
        ),
        (
            &["scenarios/test3_crowded.toml", "--method", "annealing"],
            2,
            "unknown method \"annealing\": expected one of cmaes, cem, random",
        ),
        (&["scenarios/test3_crowded.toml", "--objective", "risk"], 2, "unknown objective \"risk\""),
        (&["scenarios/test3_crowded.toml", "--method", "cem", "--compare"], 2, "cannot be used with"),
        (&["scenarios/none.toml"], 1, "cannot read scenario"),
        (&["scenarios/test3_crowded.toml", "--set", "controller.d0=-1"], 1, "controller.d0 = -1: must be > 0"),
    ];
    for (args, status, says) in cases {
        let o = safecell().arg("falsify").args(*args).args(["--out", out]).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(*status), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: expected {says:?} in:\n{err}");
        assert!(!Path::new(out).exists(), "{args:?} wrote {out}");
    }
    // The journal of an interrupted search: resume it or remove it.
    std::fs::create_dir_all(out).unwrap();
    std::fs::write(Path::new(out).join("falsify.partial.jsonl"), "{}\n").unwrap();
    let o = safecell().args(["falsify", "scenarios/test3_crowded.toml", "--out", out]).args(SHORT).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("holds an interrupted search (0 of 300 evaluations finished)"), "{err}");
    assert!(err.contains("hint: add --resume to continue it"), "{err}");
    let o = safecell()
        .args(["falsify", "scenarios/test3_crowded.toml", "--resume", "--out", out])
        .args(SHORT)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("cannot resume: the interrupted search there is another one"), "{err}");
}
