//! The paper report: its table follows the summaries, and a quick run
//! writes the whole report.

use std::collections::BTreeMap;
use std::process::Command;

use crate::common::root;
use safecell::plots::TraceTable;
use safecell::report::{Reaction, Ripple, TestResult, joint_excursion, rows, velocity_ripple};
use safecell::sim::{Separation, Summary};

fn summary() -> Summary {
    Summary {
        scenario: "x".into(),
        scenario_file: "x.toml".into(),
        robot: "r".into(),
        geometry: "capsules".into(),
        dt_s: 0.001,
        duration_s: 60.0,
        steps: 60_000,
        min_distance_m: 0.75,
        min_distance_time_s: 10.0,
        min_distance_link: "link_4".into(),
        min_distance_part: "head".into(),
        min_tcp_separation_m: Separation { x: 1.0, y: 0.52, xy: 1.0 },
        collision_steps: 0,
        time_below_sp_s: 0.0,
        ssm_violation_steps: 0,
        worst_ssm_margin_m: 0.3,
        worst_ssm_margin_time_s: 10.0,
        protective_stop_time_s: 0.0,
        max_tcp_speed_mps: 0.2,
        max_tcp_accel_mps2: 3.0,
        max_joint_speed_ratio: 0.1,
        joint_travel_rad: vec![1.0, 0.5, 0.4, 0.0, 0.0, 0.0],
        avoidance_time_s: 5.0,
        cycles_completed: 4,
        time_in_state_s: BTreeMap::from([("avoid".to_string(), 12.0)]),
        final_rest_error_m: 0.001,
        wall_time_s: 0.1,
        d0_m: 1.0,
        joint_names: vec![],
        joint_speed_limits: vec![],
        conveyors: vec![],
        perception: None,
        coworkers: Vec::new(),
        fixtures: None,
    }
}

fn result(s: Summary) -> TestResult {
    TestResult {
        summary: s,
        reaction: Some(Reaction { distance: 0.74, d0: 0.75 }),
        ripple: Some(Ripple { rms: 0.002, peak_speed: 0.1 }),
        excursion: vec![0.47, 0.36, 0.26, 0.08, 0.01, 0.13],
        quick: false,
    }
}

fn row<'a>(rows: &'a [safecell::report::Row], test: &str, quantity: &str) -> &'a safecell::report::Row {
    rows.iter().find(|r| r.test == test && r.quantity.starts_with(quantity)).expect("row")
}

#[test]
fn the_table_reflects_the_summaries() {
    let base = [result(summary()), result(summary()), result(summary())];
    let table = rows(&base);
    assert!(table.iter().all(|r| r.pass == Some(true)), "{table:#?}");
    assert_eq!(row(&table, "Test 1", "minimum robot").safecell, "0.750 m");

    // Change a value, see the row change.
    let mut t1 = summary();
    t1.min_distance_m = 0.62;
    t1.final_rest_error_m = 0.05;
    let mut r1 = result(t1);
    r1.ripple = Some(Ripple { rms: 0.01, peak_speed: 0.1 });
    let mut t2 = summary();
    t2.min_tcp_separation_m.y = 0.61;
    let mut r2 = result(t2);
    r2.excursion = vec![0.3, 0.36, 0.26];
    r2.reaction = Some(Reaction { distance: 0.62, d0: 0.75 });
    let mut t3 = summary();
    t3.cycles_completed = 2;
    t3.collision_steps = 7;
    t3.time_in_state_s.clear();
    let table = rows(&[r1, r2, result(t3)]);
    let r = row(&table, "Test 1", "minimum robot");
    assert_eq!((r.safecell.as_str(), r.pass), ("0.620 m", Some(false)));
    assert_eq!(row(&table, "Test 1", "back at rest").pass, Some(false));
    let r = row(&table, "Test 1", "smooth motion");
    assert_eq!((r.safecell.as_str(), r.pass), ("10.0 % (0.0100 of 0.100 m/s)", Some(false)));
    assert_eq!(row(&table, "Test 2", "minimum Y").pass, Some(false));
    assert_eq!(row(&table, "Test 2", "axis 1 moves most").pass, Some(false));
    let r = row(&table, "Test 2", "d_min when the TCP starts");
    assert_eq!((r.tolerance.as_str(), r.pass), ("0.70–0.75 m (d0 − 5 cm to d0)", Some(false)));
    assert_eq!(row(&table, "Test 3", "pick-and-place cycles").pass, Some(false));
    let c = row(&table, "Test 3", "collision");
    assert_eq!((c.safecell.as_str(), c.pass), ("7", Some(false)));
    assert_eq!(row(&table, "Test 3", "the co-worker gets in the way").pass, Some(false));
    // Everything else still passes.
    assert_eq!(row(&table, "Test 1", "collision").pass, Some(true));
    assert_eq!(row(&table, "Test 2", "smooth motion").pass, Some(true));

    // A robot that never reacts fails; a trace too short to judge
    // smoothness is not evaluated.
    let mut r2 = result(summary());
    r2.reaction = None;
    r2.ripple = None;
    let table = rows(&[result(summary()), r2, result(summary())]);
    let r = row(&table, "Test 2", "d_min when the TCP starts");
    assert_eq!((r.safecell.as_str(), r.pass), ("never reacted", Some(false)));
    assert_eq!(row(&table, "Test 2", "smooth motion").pass, None);
}

fn trace(rows: impl Iterator<Item = (f64, f64, f64, f64)>) -> TraceTable {
    let mut text = String::from("t,q1,q2,tcp_x,tcp_y,tcp_vx,tcp_vy,tcp_vz,d_min,human_x,human_y,state\n");
    for (t, q1, q2, vx) in rows {
        text.push_str(&format!("{t},{q1},{q2},0,0,{vx},0,0,1,0,0,hold\n"));
    }
    TraceTable::parse(&text).unwrap()
}

#[test]
fn ripple_separates_smooth_motion_from_chatter() {
    let dt = 0.001;
    // A smooth ramp up and down at 0.5 m/s peak.
    let smooth = trace((0..4000).map(|i| {
        let t = i as f64 * dt;
        (t, 0.0, 0.0, 0.5 * (std::f64::consts::PI * t / 4.0).sin())
    }));
    let r = velocity_ripple(&smooth).unwrap().unwrap();
    assert!((r.peak_speed - 0.5).abs() < 1e-3);
    assert!(r.ratio() < 0.001, "{r:?}");
    // The same with a 20 Hz, ±0.05 m/s chatter on top: RMS ≈ 0.05/√2.
    let chatter = trace((0..4000).map(|i| {
        let t = i as f64 * dt;
        (
            t,
            0.0,
            0.0,
            0.5 * (std::f64::consts::PI * t / 4.0).sin() + 0.05 * (2.0 * std::f64::consts::PI * 20.0 * t).sin(),
        )
    }));
    let r = velocity_ripple(&chatter).unwrap().unwrap();
    assert!((r.rms - 0.05 / 2f64.sqrt()).abs() < 0.004, "{r:?}");
    // Too short to judge.
    assert!(velocity_ripple(&trace((0..50).map(|i| (i as f64 * dt, 0.0, 0.0, 0.0)))).unwrap().is_none());
}

#[test]
fn a_column_the_checks_need_is_an_error_not_a_skipped_check() {
    // A trace without d0 (a renamed column): the reaction check cannot be
    // made, and says which column it lacks.
    let t = trace((0..10).map(|i| (i as f64 * 0.001, 0.0, 0.0, 0.0)));
    let err = safecell::report::reaction(&t).unwrap_err();
    assert_eq!(err.to_string(), "the trace has no column \"d0\"");
    assert!(joint_excursion(&t, 3).unwrap_err().to_string().contains("\"q3\""));
    let summary = summary();
    let err = TestResult::measure(summary, &t, false).unwrap_err();
    assert_eq!(err.0, "d0");
}

#[test]
fn excursion_is_the_largest_distance_from_the_start() {
    let t =
        trace([(0.0, 0.5, 0.0, 0.0), (0.1, 0.2, 0.1, 0.0), (0.2, 0.6, -0.3, 0.0), (0.3, 0.5, 0.0, 0.0)].into_iter());
    let x = joint_excursion(&t, 2).unwrap();
    assert_eq!(x.len(), 2);
    assert!((x[0] - 0.3).abs() < 1e-12 && (x[1] - 0.3).abs() < 1e-12, "{x:?}");
}

#[test]
fn quick_runs_leave_long_checks_unevaluated() {
    let mut short = result(summary());
    short.quick = true;
    short.summary.cycles_completed = 1;
    let table = rows(&[short.clone(), short.clone(), short]);
    assert_eq!(row(&table, "Test 3", "pick-and-place cycles").pass, None);
    assert_eq!(row(&table, "Test 1", "back at rest").pass, None);
    assert_eq!(row(&table, "Test 1", "minimum robot").pass, Some(true));
}

#[test]
fn paper_quick_writes_a_self_contained_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_safecell"))
        .current_dir(root())
        .args(["paper", "--quick", "--out", dir.path().to_str().unwrap()])
        // Nothing installed: the videos come from the built-in encoder.
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("| Test 1 | minimum robot–co-worker distance | 0.75 m |"), "{stdout}");
    assert!(stdout.contains("seen through test3_sensed's cameras (30 Hz, 50 ms; findings, not counted): "), "{stdout}");
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    for needle in [
        "## Results against the paper",
        "## Beyond the paper: Tests 1–3 seen through depth cameras",
        "`corner_left` at (0, 2.4, 2.8) m, 30 Hz, 50 ms",
        "test1_sensed/plots/perception.png",
        "test1/plots/min_distance.png",
        "test3/contact_sheet.png",
        "state_machine.png",
        "Rendered on: ",
    ] {
        assert!(md.contains(needle), "report.md lacks {needle}");
    }
    for f in [
        "test1/contact_sheet.png",
        "test2/contact_sheet.png",
        "test3/contact_sheet.png",
        "state_machine.png",
        "state_machine.svg",
        "test3_sensed/summary.json",
        "test3_sensed/plots/perception.png",
    ] {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    // Every image is embedded: the page stands alone.
    assert!(!html.contains("<img src=\"test"), "an image is not embedded");
    assert!(html.matches("<img src=\"data:image/png;base64,").count() >= 12);
    assert!(html.contains("<td class=\"pass\">pass</td>"));
    // Three videos, embedded (small together), and only the contact sheets'
    // frames drawn, not every frame.
    for test in ["test1", "test2", "test3"] {
        let mp4 = std::fs::read(dir.path().join(test).join("iso.mp4")).unwrap_or_else(|e| panic!("{test}: {e}"));
        assert_eq!(&mp4[4..8], b"ftyp", "{test}/iso.mp4");
        assert!(!dir.path().join(test).join("frames").exists(), "{test}: every frame was written");
        let keys = std::fs::read_dir(dir.path().join(test).join("key_frames")).unwrap().count();
        assert!((1..=9).contains(&keys), "{test}: {keys} key frames");
    }
    assert_eq!(
        html.matches("<video controls muted playsinline preload=\"metadata\" src=\"data:video/mp4;base64,").count(),
        3
    );
    assert!(md.contains("[video: test3 from the iso camera: "), "report.md links the videos");
    assert!(md.contains("are embedded in report.html"), "the report says the videos are embedded");
    chromium_plays_the_videos(dir.path(), 3);
}

/// Open `DIR/report.html` in headless Chromium (Debian's `chromium`), as a
/// reader would: a page beside it loads the report in a frame and reads
/// each `<video>` element's duration once its metadata has loaded, which
/// `--dump-dom` prints; a screenshot of the report is taken too. Skips,
/// saying so, without Chromium.
fn chromium_plays_the_videos(dir: &std::path::Path, videos: usize) {
    let Some(chromium) = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| Command::new(c).arg("--version").output().is_ok_and(|o| o.status.success()))
    else {
        eprintln!("SKIPPED: the report's videos in a browser: no chromium on PATH (apt-get install chromium)");
        return;
    };
    let probe = dir.join("probe.html");
    std::fs::write(&probe, PROBE_PAGE).unwrap();
    let url = format!("file://{}", probe.display());
    let out = Command::new(chromium)
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--allow-file-access-from-files"])
        .args(["--virtual-time-budget=20000", "--dump-dom", &url])
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&out.stdout);
    let line = dom.split("<pre id=\"out\">").nth(1).and_then(|r| r.split('<').next()).unwrap_or("");
    let durations: Vec<f64> =
        line.split_whitespace().filter_map(|w| w.strip_prefix("duration:")).filter_map(|d| d.parse().ok()).collect();
    assert_eq!(durations.len(), videos, "Chromium: {line:?}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(durations.iter().all(|d| *d > 0.0), "Chromium read {durations:?}");
    let shot = dir.join("report_screenshot.png");
    let out = Command::new(chromium)
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--window-size=1280,2400"])
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("file://{}", dir.join("report.html").display()))
        .output()
        .unwrap();
    let png = image::open(&shot).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)));
    assert_eq!((png.width(), png.height()), (1280, 2400));
}

/// The page that reads the report's videos (see `chromium_plays_the_videos`).
const PROBE_PAGE: &str = r#"<!DOCTYPE html><html><body><pre id="out">pending</pre>
<iframe id="f" src="report.html" width="1200" height="800"></iframe>
<script>
const out = document.getElementById('out');
document.getElementById('f').addEventListener('load', () => {
  const doc = document.getElementById('f').contentDocument;
  const videos = [...doc.querySelectorAll('video')];
  const seen = videos.map(() => null);
  const report = () => { if (seen.every(s => s !== null)) out.textContent = seen.join(' '); };
  if (!videos.length) { out.textContent = 'no video'; return; }
  videos.forEach((v, i) => {
    const ok = () => { seen[i] = 'duration:' + v.duration; report(); };
    const bad = () => { seen[i] = 'error:' + (v.error && v.error.code); report(); };
    if (v.readyState >= 1) ok(); else { v.addEventListener('loadedmetadata', ok); v.addEventListener('error', bad); v.load(); }
  });
});
</script></body></html>"#;

#[test]
fn paper_with_a_scenarios_folder_that_lacks_a_test_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("mine");
    std::fs::create_dir(&empty).unwrap();
    let out = dir.path().join("report");
    let o = Command::new(env!("CARGO_BIN_EXE_safecell"))
        .current_dir(root())
        .args(["paper", "--quick", "--scenarios", empty.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(&format!("{}: cannot read scenario", empty.join("test1.toml").display())), "{err}");
    assert!(!out.exists(), "nothing is written before the scenarios are read");
}
