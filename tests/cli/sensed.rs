//! `safecell` with sensors: depth images written as 16-bit PNGs, the
//! scenario's notes printed, the perception figure drawn, a varied
//! latency through `sensor.*.KEY`.

use std::process::Command;

use crate::common::root;

fn safecell() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_safecell"));
    c.current_dir(root());
    c
}

#[test]
fn run_writes_depth_images_in_millimetres_and_the_perception_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sensed");
    let o = safecell()
        .args(["run", "scenarios/test3_sensed.toml", "--no-render", "--depth-images", "--out"])
        .arg(&out)
        .args(["--set", "sim.duration=0.1", "--set", "sensor.*.width=64", "--set", "sensor.*.height=48"])
        .args(["--set", "sensor.1.latency=0.0504"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("note: sensor[1].latency = 0.0504: is not a whole number of steps: rounded to 50 steps (0.05 s) (set by --set)"),
        "{err}"
    );
    // 30 Hz over 100 steps: captures at steps 0, 33 and 67, per camera.
    for camera in ["corner_left", "corner_right"] {
        let folder = out.join("frames").join(camera);
        let mut names: Vec<String> = std::fs::read_dir(&folder)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(names, ["000000.png", "000001.png", "000002.png"], "{camera}");
        let image = image::open(folder.join("000001.png")).unwrap();
        assert_eq!(image.color(), image::ColorType::L16, "16-bit grey");
        let depth = image.into_luma16();
        assert_eq!(depth.dimensions(), (64, 48));
        // Millimetres: the floor and the cell are 2-6 m away; some pixels
        // see nothing (noise and dropout) or beyond range.
        let seen: Vec<u16> = depth.pixels().map(|p| p.0[0]).filter(|v| *v > 0).collect();
        assert!(seen.len() > 64 * 48 / 2, "{camera}: {} returns", seen.len());
        assert!(seen.iter().all(|v| (300..=6000).contains(v)), "{camera}: a depth outside 0.3-6 m");
    }
    for f in ["plots/perception.png", "plots/perception.svg", "trace.csv", "summary.json"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
}

#[test]
fn a_star_override_needs_an_array_of_entries() {
    let o = safecell().args(["check", "scenarios/test3.toml", "--set", "sensor.*.latency=0.1"]).output().unwrap();
    // Like any malformed --set, a usage error.
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--set sensor.*.latency=0.1: sensor has no entries"), "{err}");
}

#[test]
fn check_lists_the_sensors_with_their_schedules() {
    let o = safecell().args(["check", "scenarios/test3_sensed.toml"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    for camera in ["corner_left", "corner_right"] {
        let line = format!("sensor {camera}: depth 320x240, fixed, 30 Hz (a capture every 33.3 steps), 50 steps late");
        assert!(out.contains(&line), "{out}");
    }
}
