//! The paper report: its table follows the summaries, and a quick run
//! writes the whole report.

mod common;

use std::collections::BTreeMap;
use std::process::Command;

use common::root;
use safecell::report::{TestResult, rows};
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
    }
}

fn result(s: Summary) -> TestResult {
    TestResult { summary: s, reaction_distance: Some(0.74), quick: false }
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
    let mut t2 = summary();
    t2.min_tcp_separation_m.y = 0.61;
    t2.joint_travel_rad = vec![0.2, 0.5, 0.4];
    let mut t3 = summary();
    t3.cycles_completed = 2;
    t3.collision_steps = 7;
    let table = rows(&[result(t1), result(t2), result(t3)]);
    let r = row(&table, "Test 1", "minimum robot");
    assert_eq!((r.safecell.as_str(), r.pass), ("0.620 m", Some(false)));
    assert_eq!(row(&table, "Test 2", "minimum Y").pass, Some(false));
    assert_eq!(row(&table, "Test 2", "avoidance mainly with axis 1").pass, Some(false));
    assert_eq!(row(&table, "Test 3", "pick-and-place cycles").pass, Some(false));
    let c = row(&table, "Test 3", "collision");
    assert_eq!((c.safecell.as_str(), c.pass), ("7", Some(false)));
    // Everything else still passes.
    assert_eq!(row(&table, "Test 1", "collision").pass, Some(true));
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
        .args(["paper", "--quick", "--no-video", "--out", dir.path().to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("| Test 1 | minimum robot–co-worker distance | 0.75 m |"), "{stdout}");
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    for needle in [
        "## Results against the paper",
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
    ] {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    // Every image is embedded: the page stands alone.
    assert!(!html.contains("<img src=\"test"), "an image is not embedded");
    assert!(html.matches("<img src=\"data:image/png;base64,").count() >= 12);
    assert!(html.contains("<td class=\"pass\">pass</td>"));
}
