//! The `safecell` binary: run, check, kin, help and usage errors.

use std::process::Command;

use crate::common::{fixture, root};

fn safecell() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_safecell"));
    c.current_dir(root());
    c
}

fn run_ok(args: &[&str]) -> String {
    let out = safecell().args(args).output().expect("spawn");
    assert!(out.status.success(), "{args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).expect("utf-8")
}

#[test]
fn run_writes_trace_and_summary_and_nothing_else() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t1");
    let stdout = run_ok(&[
        "run",
        "scenarios/test1.toml",
        "--no-render",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "sim.duration=5",
        "--set",
        "output.trace_every=10",
    ]);
    assert!(stdout.contains("min distance"), "{stdout}");
    let mut names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    assert_eq!(names, ["plots", "summary.json", "trace.csv"], "no temporary files left behind");
    let mut plots: Vec<String> = std::fs::read_dir(out.join("plots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    plots.sort();
    assert_eq!(
        plots,
        [
            "joint_speeds.png",
            "joint_speeds.svg",
            "min_distance.png",
            "min_distance.svg",
            "states.png",
            "states.svg",
            "tcp_human_x.png",
            "tcp_human_x.svg",
            "tcp_velocity.png",
            "tcp_velocity.svg",
            "top_view.png",
            "top_view.svg"
        ]
    );
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let mut lines = trace.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "t", "q1", "q6", "qd1", "qd6", "tcp_x", "tcp_vz", "human_x", "human_z", "d_min", "pr_x", "po_z", "link",
        "f_rep", "state",
    ] {
        assert!(header.contains(&col), "missing column {col}");
    }
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 500, "5 s at 1 ms, every 10th step");
    assert!(rows.iter().all(|r| r.split(',').count() == header.len()));
    assert!(rows[1].starts_with("0.01,"), "{}", rows[1]);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "scenario",
        "dt_s",
        "duration_s",
        "steps",
        "min_distance_m",
        "min_distance_time_s",
        "min_tcp_separation_m",
        "collision_steps",
        "max_tcp_speed_mps",
        "max_tcp_accel_mps2",
        "max_joint_speed_ratio",
        "joint_travel_rad",
        "avoidance_time_s",
        "cycles_completed",
        "time_in_state_s",
        "final_rest_error_m",
        "wall_time_s",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}");
    }
    // Summary figures come from every step, not only the rows written.
    assert_eq!(summary["steps"], 5000);
    for k in ["x", "y", "xy"] {
        assert!(summary["min_tcp_separation_m"][k].is_number());
    }
}

fn names_in(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

#[test]
fn a_run_rejected_up_front_leaves_the_old_files_alone() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("trace.csv"), "old").unwrap();
    let st = safecell()
        .args(["run", "scenarios/test1.toml", "--out", dir.path().to_str().unwrap(), "--set", "task.home_q_deg=[0,0]"])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(1));
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains("task.home_q_deg: has 2 values, the robot has 6 actuated joints (set by --set)"), "{err}");
    assert_eq!(std::fs::read_to_string(dir.path().join("trace.csv")).unwrap(), "old");
    assert_eq!(names_in(dir.path()), ["trace.csv"]);
}

#[test]
fn a_run_that_fails_while_publishing_leaves_no_partial_or_mismatched_files() {
    let dir = tempfile::tempdir().unwrap();
    // summary.json is a non-empty directory: the trace is written in full,
    // then the summary cannot be renamed into place.
    std::fs::create_dir_all(dir.path().join("summary.json/blocker")).unwrap();
    let st = safecell()
        .args([
            "run",
            "scenarios/test1.toml",
            "--no-render",
            "--out",
            dir.path().to_str().unwrap(),
            "--set",
            "sim.duration=2",
        ])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(1));
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains("summary.json"), "{err}");
    // No new trace without its summary, and no temporary files left over.
    assert_eq!(names_in(dir.path()), ["summary.json"]);
}

#[test]
fn an_output_folder_that_is_a_file_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("taken");
    std::fs::write(&file, "mine").unwrap();
    for out in [file.clone(), file.join("below")] {
        let o = safecell()
            .args(["run", "scenarios/test1.toml", "--no-render", "--set", "sim.duration=0.1", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(&format!("{} is a file, not a folder", file.display())), "{err}");
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
}

#[test]
fn check_exits_0_or_1_with_every_message() {
    let ok = safecell().args(["check", "scenarios/test3.toml"]).output().unwrap();
    assert_eq!(ok.status.code(), Some(0));
    let out = String::from_utf8_lossy(&ok.stdout);
    assert!(out.starts_with("ok: scenarios/test3.toml"));
    assert!(
        out.contains("fixtures: the nominal path (no co-worker near) comes 0.106 m from the conveyors and tables (gripper at t = "),
        "{out}"
    );
    // A table under the tool's path: a warning, still valid.
    let near = safecell()
        .args([
            "check",
            "scenarios/test3.toml",
            "--set",
            "cell.tables=[{ position = [1.2, 0.0], size = [0.6, 0.6, 1.15] }]",
        ])
        .output()
        .unwrap();
    assert_eq!(near.status.code(), Some(0));
    let err = String::from_utf8_lossy(&near.stderr);
    assert!(
        err.contains("warning: the nominal path (no co-worker near) touches a conveyor or table (gripper at t = "),
        "{err}"
    );
    assert!(err.contains("within 0.05 m: check the layout's heights, the approach height and the via points"), "{err}");
    let bad = safecell()
        .args(["check", "scenarios/test1.toml", "--set", "controller.d0=-1", "--set", "sim.dt=0"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("scenarios/test1.toml: sim.dt = 0: must be > 0 (set by --set)"), "{err}");
    assert!(err.contains("scenarios/test1.toml: controller.d0 = -1: must be > 0 (set by --set)"), "{err}");
}

#[test]
fn kin_prints_pose_and_jacobian() {
    let out = run_ok(&["kin", "--robot", "builtin:fanuc_m710ic50", "--q", "0,0,0,0,0,0", "--link", "flange"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["link"], "flange");
    let p: Vec<f64> = v["position"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!((p[0] - 1.341).abs() < 1e-12 && p[1].abs() < 1e-12 && (p[2] - 1.605).abs() < 1e-12, "{p:?}");
    assert_eq!(v["quaternion_xyzw"].as_array().unwrap().len(), 4);
    let j = v["jacobian"].as_array().unwrap();
    assert_eq!(j.len(), 6);
    assert!(j.iter().all(|row| row.as_array().unwrap().len() == 6));
    // Joint 1 (about Z) moves the flange along +Y at 1.341 m/s per rad/s; angular row 5 is 1.
    assert!((j[1][0].as_f64().unwrap() - 1.341).abs() < 1e-12);
    assert!((j[5][0].as_f64().unwrap() - 1.0).abs() < 1e-12);
    // A point off the link origin.
    let out = run_ok(&[
        "kin",
        "--robot",
        "builtin:fanuc_m710ic50",
        "--q",
        "0,0,0,0,0,0",
        "--link",
        "link_6",
        "--point",
        "0.1,0,0",
    ]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!((v["point_world"][0].as_f64().unwrap() - 1.441).abs() < 1e-12);
    assert_eq!(v["outside_limits"], serde_json::json!([]));
    // Beyond a joint's limits the pose is still computed, and flagged.
    let o = safecell().args(["kin", "--robot", "builtin:fanuc_m710ic50", "--q", "0,0,9,0,0,0"]).output().unwrap();
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("note: joint_3 = 9 rad is outside its limits ["), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["outside_limits"], serde_json::json!(["joint_3"]));
}

#[test]
fn kin_resolves_packages_from_ros_package_path() {
    let urdf = fixture("urdf/mesh_arm/mesh_arm.urdf");
    let out = safecell()
        .args(["kin", "--robot", urdf.to_str().unwrap(), "--q", "0,0,0"])
        .env("ROS_PACKAGE_PATH", fixture("urdf"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("note:"), "the package was given: no guess to report");
    // Without it the URDF's own folder, named like the package, is found, and said.
    let beside = safecell()
        .args(["kin", "--robot", urdf.to_str().unwrap(), "--q", "0,0,0"])
        .env_remove("ROS_PACKAGE_PATH")
        .output()
        .unwrap();
    assert!(beside.status.success(), "{}", String::from_utf8_lossy(&beside.stderr));
    assert!(
        String::from_utf8_lossy(&beside.stderr)
            .contains("note: package \"mesh_arm\" is not given: package://mesh_arm/ resolved to ")
    );
    // A copy of the URDF away from its meshes finds nothing.
    let dir = tempfile::tempdir().unwrap();
    let lone = dir.path().join("mesh_arm.urdf");
    std::fs::copy(&urdf, &lone).unwrap();
    let without = safecell()
        .args(["kin", "--robot", lone.to_str().unwrap(), "--q", "0,0,0"])
        .env_remove("ROS_PACKAGE_PATH")
        .output()
        .unwrap();
    assert_eq!(without.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&without.stderr)
            .contains("package \"mesh_arm\" is unknown (nor found in the URDF's folder")
    );
}

#[test]
fn kin_rejects_bad_input_clearly() {
    for (args, expect) in [
        (
            vec!["--q", "0,0,0"],
            "error: --q: 3 joint positions given; fanuc_m710ic50 has 6 actuated joints (joint_1, joint_2",
        ),
        (vec!["--q", "0,0,a,0,0,0"], "invalid value 'a' for '--q <Q1,Q2,...>': \"a\" is not a number"),
        (vec!["--q", "0,0,0,0,0,0", "--link", "wrist"], "error: --link: unknown link \"wrist\" (links: base_link"),
        (vec!["--q", "0,0,0,0,0,0", "--point", "1,2"], "'--point <X,Y,Z>': needs X,Y,Z (3 values), got 2"),
        (vec!["--q", "0,0,0,0,0,0", "--deg", "--point", "1,2,nan"], "'--point <X,Y,Z>': \"nan\" is not a number"),
    ] {
        // All of them mistakes in the call: usage errors, status 2.
        let mut full = vec!["kin", "--robot", "builtin:fanuc_m710ic50"];
        full.extend(args);
        let out = safecell().args(&full).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{full:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(expect), "{full:?}: {err}");
    }
}

#[test]
fn help_teaches_and_usage_errors_exit_2() {
    let help = run_ok(&["--help"]);
    assert!(help.contains("safecell run scenarios/test1.toml"), "{help}");
    let run_help = run_ok(&["run", "--help"]);
    assert!(run_help.contains("--set sim.dt=0.005") && run_help.contains("--no-render"), "{run_help}");
    let out = safecell().args(["run"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("<SCENARIO>"));
    let out = safecell().args(["fly"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    // Malformed options and contradictory ones are usage errors too, found
    // before anything is read or run; a value the scenario rejects is bad
    // input (status 1, see check_exits_0_or_1_with_every_message).
    for (args, expect) in [
        (
            &["run", "scenarios/test1.toml", "--set", "sim.dt"][..],
            "invalid value 'sim.dt' for '--set <KEY=VALUE>': expected KEY=VALUE, e.g. --set sim.dt=0.005",
        ),
        (
            &["check", "scenarios/test1.toml", "--set", "controller.kp=[1,2"],
            "'--set <KEY=VALUE>': the value is not valid TOML: unclosed array",
        ),
        (
            &["check", "scenarios/test1.toml", "--package-path", "mesh_arm"],
            "'--package-path <NAME=DIR>': expected NAME=DIR",
        ),
        (&["sweep", "scenarios/test3.toml", "--runs", "0"], "invalid value '0' for '--runs <N>': must be at least 1"),
        (
            &[
                "sweep",
                "scenarios/test3.toml",
                "--runs",
                "1",
                "--vary",
                "controller.d0=1,2",
                "--vary",
                "controller.d0=3",
            ],
            "--vary controller.d0=3: controller.d0 is already varied by another --vary",
        ),
        (
            &["compare", "scenarios/test3.toml", "--strategies", "paper,paper"],
            "--strategies: \"paper\" is listed twice",
        ),
        (
            &["render-frame", "scenarios/test1.toml", "--time", "1", "--out", "frame.jpg"],
            "invalid value 'frame.jpg' for '--out <FILE.png>': images are written as PNG",
        ),
    ] {
        let out = safecell().args(args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(expect), "{args:?}: {err}");
    }
}
