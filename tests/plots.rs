//! Plots from a trace alone: the plot command on a small trace writes the
//! expected files, with real content.

mod common;

use std::process::Command;

use common::root;

fn safecell() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_safecell"));
    c.current_dir(root());
    c
}

/// Pixels close to the first series colour (the plots' blue): axes and
/// grid are grey, so only drawn data counts.
fn data_pixels(path: &std::path::Path) -> usize {
    let img = image::open(path).unwrap().to_rgb8();
    let blue = [31i32, 119, 180];
    img.pixels().filter(|p| p.0.iter().zip(blue).all(|(c, b)| (i32::from(*c) - b).abs() < 30)).count()
}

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
        let n = data_pixels(&png);
        assert!(n > 150, "{name}.png shows no data ({n} data pixels)");
        let img = image::open(&png).unwrap();
        assert_eq!((img.width(), img.height()), (1100, 620));
        let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("<polyline") || svg.contains("<path"), "{name}.svg");
        assert!(svg.contains("time (s)") || name == "top_view", "{name}.svg has its axis label");
    }
    let svg = std::fs::read_to_string(out.join("min_distance.svg")).unwrap();
    assert!(svg.contains("min 0.3"), "the minimum is annotated");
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
