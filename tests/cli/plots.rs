//! Plots from a trace alone: the plot command on a small trace writes the
//! expected files, with real content.

use std::process::Command;

use crate::common::root;

fn safecell() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_safecell"));
    c.current_dir(root());
    c
}

/// Pixels within 30 of `colour` in every channel: axes and grid are grey,
/// so only drawn data counts.
fn pixels_near(path: &std::path::Path, colour: [i32; 3]) -> usize {
    let img = image::open(path).unwrap().to_rgb8();
    img.pixels().filter(|p| p.0.iter().zip(colour).all(|(c, b)| (i32::from(*c) - b).abs() < 30)).count()
}

/// The first series colour (lines) and, in the state timeline, the first
/// bar's fill (the blue mixed 85 % over white).
const BLUE: [i32; 3] = [31, 119, 180];
const BAR_BLUE: [i32; 3] = [65, 139, 191];

/// How the SVG writes the red band below d_min = 0.
const CONTACT_BAND: &str = "opacity=\"0.12\" fill=\"#D62728\"";

#[test]
fn plot_command_redraws_every_figure_from_a_trace() {
    let dir = tempfile::tempdir().unwrap();
    let run = safecell()
        .args(["run", "scenarios/test2.toml", "--no-render", "--no-plots", "--out", dir.path().to_str().unwrap()])
        .args(["--set", "sim.duration=25", "--set", "output.trace_every=10"])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(!dir.path().join("plots").exists());
    let out = dir.path().join("figs");
    let plot = safecell()
        .args(["plot", dir.path().join("trace.csv").to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(plot.status.success(), "{}", String::from_utf8_lossy(&plot.stderr));
    // Test 2 walks along Y: the Y figure is drawn, the X one is not.
    assert!(!out.join("tcp_human_x.png").exists());
    for name in ["tcp_human_y", "min_distance", "tcp_velocity", "top_view", "states", "joint_speeds"] {
        let png = out.join(format!("{name}.png"));
        let colour = if name == "states" { BAR_BLUE } else { BLUE };
        let n = pixels_near(&png, colour);
        assert!(n > 150, "{name}.png shows no data ({n} data pixels)");
        let img = image::open(&png).unwrap();
        assert_eq!((img.width(), img.height()), (1100, 620));
        let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && (svg.contains("<polyline") || svg.contains("<rect")), "{name}.svg");
        assert!(svg.contains("time (s)") || name == "top_view", "{name}.svg has its axis label");
    }
    let svg = std::fs::read_to_string(out.join("min_distance.svg")).unwrap();
    // The minimum marked is the run's (every step, from summary.json), not
    // the closest of the thinned rows; the legend says when they differ.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap()).unwrap();
    let run_min = summary["min_distance_m"].as_f64().unwrap();
    assert!(svg.contains(&format!("minimum {run_min:.3} m at")), "the run's minimum is annotated");
    let trace = std::fs::read_to_string(dir.path().join("trace.csv")).unwrap();
    let col = trace.lines().next().unwrap().split(',').position(|c| c == "d_min").unwrap();
    let rows_min = trace
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(col).unwrap().parse::<f64>().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert!(rows_min >= run_min);
    assert_eq!(svg.contains("(between trace rows)"), rows_min > run_min + 1e-9, "rows {rows_min}, run {run_min}");
    assert!(svg.contains("d0 (repulsion starts)"), "the d0 line is drawn and labelled");
    // No contact in Test 2: no red contact band (the d0 line is red, but a
    // stroke, not a fill).
    assert!(!svg.contains(CONTACT_BAND), "contact band without contact");
    // Test 2 approaches along Y: the velocity figure shows v_y.
    let svg = std::fs::read_to_string(out.join("tcp_velocity.svg")).unwrap();
    assert!(svg.contains("TCP v_y"), "velocity component follows the co-worker's axis");
    assert!(!svg.contains(">-0<") && !svg.contains(">-0.0<"), "a negative zero tick");

    // Plotting again into the same folder from a trace where the co-worker
    // walks along X replaces the Y figure instead of leaving it stale.
    let run1 = safecell()
        .args(["run", "scenarios/test1.toml", "--no-render", "--out", dir.path().join("t1").to_str().unwrap()])
        .args(["--set", "sim.duration=6", "--set", "output.trace_every=10"])
        .output()
        .unwrap();
    assert!(run1.status.success(), "{}", String::from_utf8_lossy(&run1.stderr));
    let plot = safecell()
        .args(["plot", dir.path().join("t1/trace.csv").to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(plot.status.success());
    assert!(out.join("tcp_human_x.png").exists());
    assert!(!out.join("tcp_human_y.png").exists(), "a stale figure survived");
}

#[test]
fn contact_is_shaded_only_when_it_happens() {
    let dir = tempfile::tempdir().unwrap();
    // Repulsion off, the co-worker walks through the tool.
    let run = safecell()
        .args(["run", "scenarios/test1.toml", "--no-render", "--out", dir.path().to_str().unwrap()])
        .args(["--set", "controller.k_rep=0", "--set", "human.to=[0.9, 0.0]", "--set", "human.cycles=1"])
        .args(["--set", "sim.duration=20", "--set", "output.trace_every=10"])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let svg = std::fs::read_to_string(dir.path().join("plots/min_distance.svg")).unwrap();
    assert!(svg.contains(CONTACT_BAND), "no contact band although d_min < 0");
}

#[test]
fn plot_rejects_what_is_not_a_trace() {
    let dir = tempfile::tempdir().unwrap();
    let bogus = dir.path().join("trace.csv");
    std::fs::write(&bogus, "a,b\n1,2\n").unwrap();
    let out = safecell().args(["plot", bogus.to_str().unwrap()]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("trace.csv: not a safecell trace: no column \"t\""), "{err}");
    let out = safecell().args(["plot", "no/such/trace.csv"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/trace.csv: cannot read trace"));
}
