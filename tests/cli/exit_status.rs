//! Every subcommand's exit status for each kind of failure: 2 when the
//! call (usage) or the machine (environment) is at fault, 1 when an input
//! or an output is, 0 on success; the message says what went wrong, and
//! nothing panics. A kind a subcommand cannot meet is left out (`check`
//! writes nothing; a missing display is the viewer's only environment).

use std::path::Path;
use std::process::Command;

use crate::common::root;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Usage,
    Input,
    Environment,
    Output,
}

impl Kind {
    fn status(self) -> i32 {
        match self {
            Kind::Usage | Kind::Environment => 2,
            Kind::Input | Kind::Output => 1,
        }
    }
}

/// No Vulkan driver for the loader to find: with `--backend vulkan` there
/// is no graphics adapter.
const NO_VULKAN: [(&str, &str); 2] =
    [("VK_ICD_FILENAMES", "/nonexistent.json"), ("VK_DRIVER_FILES", "/nonexistent.json")];

struct Case<'a> {
    kind: Kind,
    args: Vec<String>,
    env: &'a [(&'a str, &'a str)],
    says: &'a str,
}

fn case<'a>(kind: Kind, args: &[&str], env: &'a [(&'a str, &'a str)], says: &'a str) -> Case<'a> {
    Case { kind, args: args.iter().map(|s| s.to_string()).collect(), env, says }
}

fn check(cases: &[Case<'_>]) {
    for c in cases {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_safecell"));
        cmd.current_dir(root()).args(&c.args);
        for (k, v) in c.env {
            cmd.env(k, v);
        }
        let out = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(c.kind.status()), "{:?} {:?}: {err}", c.kind, c.args);
        assert!(err.contains(c.says), "{:?} {:?}: expected {:?} in:\n{err}", c.kind, c.args, c.says);
        assert!(!err.contains("panicked"), "{:?}: {err}", c.args);
    }
}

/// A temporary folder with a regular file `file` in it (an output path
/// that cannot be a folder) and a folder `locked` whose `sweep.lock` this
/// process holds.
struct Places {
    dir: tempfile::TempDir,
    _lock: std::fs::File,
}

impl Places {
    fn new() -> Self {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("file"), "not a folder").unwrap();
        std::fs::create_dir(dir.path().join("locked")).unwrap();
        let lock = std::fs::File::create(dir.path().join("locked/sweep.lock")).unwrap();
        lock.lock().unwrap();
        std::fs::create_dir(dir.path().join("empty")).unwrap();
        std::fs::write(dir.path().join("bad.csv"), "a,b\n1,2\n").unwrap();
        Self { dir, _lock: lock }
    }

    fn path(&self, name: &str) -> String {
        self.dir.path().join(name).display().to_string()
    }
}

fn bad_scenario(dir: &Path) -> String {
    let path = dir.join("bad.toml");
    std::fs::write(&path, "[controller]\nd0 = -1\n").unwrap();
    path.display().to_string()
}

#[test]
fn run_render_frame_check_and_plot() {
    let p = Places::new();
    let bad = bad_scenario(p.dir.path());
    let (file, under_file) = (p.path("file"), p.path("file/out"));
    let short = ["--set", "sim.duration=0.2"];
    let mut cases = vec![
        case(Kind::Usage, &["run"], &[], "<SCENARIO>"),
        case(Kind::Usage, &["run", "scenarios/test1.toml", "--set", "sim.dt"], &[], "expected KEY=VALUE"),
        case(Kind::Input, &["run", &bad], &[], "controller.d0 = -1: must be > 0"),
        case(Kind::Input, &["run", "scenarios/none.toml"], &[], "cannot read scenario"),
        case(
            Kind::Output,
            &["run", "scenarios/test1.toml", "--no-render", "--out", &file],
            &[],
            "is a file, not a folder",
        ),
        case(
            Kind::Usage,
            &["render-frame", "scenarios/test1.toml", "--time", "1", "--camera", "drone", "--out", "x.png"],
            &[],
            "--camera: unknown camera",
        ),
        case(Kind::Input, &["render-frame", &bad, "--time", "1", "--out", "x.png"], &[], "must be > 0"),
        case(
            Kind::Output,
            &["render-frame", "scenarios/test1.toml", "--time", "0", "--out", &format!("{under_file}.png")],
            &[],
            "is a file, not a folder",
        ),
        case(Kind::Usage, &["check", "scenarios/test1.toml", "--set", "controller.kp=[1,2"], &[], "not valid TOML"),
        case(Kind::Input, &["check", &bad], &[], "controller.d0 = -1"),
        case(Kind::Usage, &["plot"], &[], "<TRACE>"),
        case(Kind::Input, &["plot", &p.path("bad.csv")], &[], "not a safecell trace"),
    ];
    // Environment: no graphics adapter (run says how to do without), or
    // a WGPU_BACKEND that names none.
    let nv = p.path("nv");
    let run_no_vulkan: Vec<&str> =
        ["run", "scenarios/test1.toml", "--backend", "vulkan", "--out", &nv].into_iter().chain(short).collect();
    cases.push(case(Kind::Environment, &run_no_vulkan, &NO_VULKAN, "hint: `safecell run --no-render`"));
    cases.push(case(
        Kind::Environment,
        &["render-frame", "scenarios/test1.toml", "--time", "0", "--out", &p.path("f.png")],
        &[("WGPU_BACKEND", "bogus")],
        "names no graphics backend",
    ));
    check(&cases);
    // A plot into a file's place: an output error.
    let trace = p.path("t");
    let ok = Command::new(env!("CARGO_BIN_EXE_safecell"))
        .current_dir(root())
        .args(["run", "scenarios/test1.toml", "--no-render", "--no-plots", "-q", "--out", &trace])
        .args(short)
        .status()
        .unwrap();
    assert!(ok.success());
    check(&[case(
        Kind::Output,
        &["plot", &format!("{trace}/trace.csv"), "--out", &file],
        &[],
        "is a file, not a folder",
    )]);
}

#[test]
fn kin() {
    check(&[
        case(
            Kind::Usage,
            &["kin", "--robot", "builtin:fanuc_m710ic50", "--q", "0,0"],
            &[],
            "--q: 2 joint positions given",
        ),
        case(Kind::Usage, &["kin", "--robot", "builtin:fanuc_m710ic50"], &[], "--q <Q1,Q2,...>"),
        case(Kind::Input, &["kin", "--robot", "missing.urdf", "--q", "0"], &[], "cannot read robot description"),
        case(Kind::Input, &["kin", "--robot", "builtin:nope", "--q", "0"], &[], "nope"),
    ]);
}

#[test]
fn sweep_compare_and_merge() {
    let p = Places::new();
    let bad = bad_scenario(p.dir.path());
    let (file, locked, empty) = (p.path("file"), p.path("locked"), p.path("empty"));
    let fast = ["--runs", "1", "--set", "sim.duration=0.2", "-q"];
    let with = |head: &[&str], tail: &[&str]| -> Vec<String> {
        head.iter().chain(fast.iter()).chain(tail.iter()).map(|s| s.to_string()).collect()
    };
    let cases = [
        case(Kind::Usage, &["sweep", "scenarios/test3.toml", "--runs", "0"], &[], "must be at least 1"),
        case(Kind::Usage, &["sweep", "scenarios/test3.toml", "--vary", "controller.d0=1:0:0.1"], &[], "does not lead"),
        case(Kind::Input, &["sweep", &bad], &[], "controller.d0 = -1"),
        case(Kind::Usage, &["compare", "scenarios/test3.toml", "--strategies", "paper,paper"], &[], "listed twice"),
        case(Kind::Input, &["compare", &bad], &[], "controller.d0 = -1"),
        case(Kind::Usage, &["merge", "--out", &p.path("m")], &[], "<DIR>"),
        case(Kind::Input, &["merge", &empty, "--out", &p.path("m")], &[], "sweep.json: missing"),
    ];
    check(&cases);
    let mut rest = Vec::new();
    for (kind, args, says) in [
        (Kind::Environment, with(&["sweep", "scenarios/test3.toml"], &["--out", &locked]), "is in use by another"),
        (Kind::Output, with(&["sweep", "scenarios/test3.toml"], &["--out", &file]), "is a file, not a folder"),
        (Kind::Environment, with(&["compare", "scenarios/test3.toml"], &["--out", &locked]), "is in use by another"),
        (Kind::Output, with(&["compare", "scenarios/test3.toml"], &["--out", &file]), "is a file, not a folder"),
    ] {
        rest.push(Case { kind, args, env: &[], says });
    }
    check(&rest);
    // A merge into a folder in use, or a file's place.
    let shard = p.path("shard");
    let ok = Command::new(env!("CARGO_BIN_EXE_safecell"))
        .current_dir(root())
        .args(with(&["sweep", "scenarios/test3.toml"], &["--out", &shard]))
        .status()
        .unwrap();
    assert!(ok.success());
    check(&[
        case(Kind::Environment, &["merge", &shard, "--out", &locked], &[], "is in use by another"),
        case(Kind::Output, &["merge", &shard, "--out", &file], &[], "is a file, not a folder"),
    ]);
}

#[test]
fn falsify() {
    let p = Places::new();
    let bad = bad_scenario(p.dir.path());
    let (file, locked) = (p.path("file"), p.path("locked"));
    let t3 = "scenarios/test3_crowded.toml";
    let fast = ["--budget", "2", "--set", "sim.duration=0.2", "-q"];
    let args = |out: &str| -> Vec<String> {
        ["falsify", t3, "--out", out].iter().chain(fast.iter()).map(|s| s.to_string()).collect()
    };
    check(&[
        case(Kind::Usage, &["falsify", t3, "--budget", "0"], &[], "must be at least 1"),
        case(Kind::Usage, &["falsify", t3, "--bound", "speed=1.5:1.9"], &[], "excludes the scenario's own values"),
        case(Kind::Input, &["falsify", &bad], &[], "controller.d0 = -1"),
        case(Kind::Input, &["falsify", "scenarios/test1.toml"], &[], "has no area, speeds or pauses to search"),
    ]);
    check(&[
        Case { kind: Kind::Environment, args: args(&locked), env: &[], says: "is in use by another" },
        Case { kind: Kind::Output, args: args(&file), env: &[], says: "is a file, not a folder" },
    ]);
}

#[test]
fn paper_and_view() {
    let p = Places::new();
    let (file, empty) = (p.path("file"), p.path("empty"));
    let mut cases = vec![
        case(Kind::Usage, &["paper", "--bogus"], &[], "--bogus"),
        case(
            Kind::Input,
            &["paper", "--quick", "--scenarios", &empty, "--out", &p.path("p1")],
            &[],
            "cannot read scenario",
        ),
        case(Kind::Output, &["paper", "--quick", "--out", &file], &[], "is a file, not a folder"),
        // Without a graphics adapter the report cannot draw: the machine's
        // fault, status 2.
        case(
            Kind::Environment,
            &["paper", "--quick", "--backend", "vulkan", "--out", &p.path("p2")],
            &NO_VULKAN,
            "no graphics adapter found",
        ),
        case(Kind::Usage, &["view", "scenarios/test1.toml", "--size", "10x10"], &[], "the window must be"),
        case(Kind::Input, &["view", "scenarios/none.toml"], &[], "cannot read scenario"),
    ];
    if cfg!(feature = "viewer") {
        cases.push(case(
            Kind::Environment,
            &["view", "scenarios/test1.toml"],
            &[("DISPLAY", ""), ("WAYLAND_DISPLAY", "")],
            "no display",
        ));
    }
    check(&cases);
}
