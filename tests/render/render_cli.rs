//! Rendering from the command line: frames, video (or the message when
//! ffmpeg is missing), render-frame, and its bad inputs.

use std::process::Command;

use crate::common::root;

fn safecell() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_safecell"));
    c.current_dir(root());
    c
}

const SMALL: [&str; 8] =
    ["--set", "render.width=160", "--set", "render.height=120", "--set", "sim.duration=1", "--set", "render.fps=10"];

#[test]
fn run_renders_numbered_frames_per_camera() {
    let dir = tempfile::tempdir().unwrap();
    let out = safecell()
        .args(["run", "scenarios/test3.toml", "--frames", "--out", dir.path().to_str().unwrap()])
        .args(SMALL)
        .args(["--set", "render.cameras=[\"iso\", \"top\"]"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("renderer: "), "the adapter is logged: {stderr}");
    for cam in ["iso", "top"] {
        let mut names: Vec<String> = std::fs::read_dir(dir.path().join("frames").join(cam))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(names.len(), 10, "{cam}: {names:?}");
        assert_eq!(names[0], "000000.png");
        assert_eq!(names[9], "000009.png");
        let img = image::open(dir.path().join("frames").join(cam).join("000005.png")).unwrap();
        assert_eq!((img.width(), img.height()), (160, 120));
        assert!(dir.path().join(format!("{cam}.mp4")).is_file(), "{cam}.mp4 beside the frames");
    }

    // A second, shorter run with one camera into the same folder replaces
    // every earlier frame and video, and what an interrupted run left.
    let d = dir.path();
    let plant = |name: &str| std::fs::write(d.join(name), b"old").unwrap();
    for name in ["top.mp4", "iso.mp4", ".trace.csv.Ab12Cd.partial", ".top.mp4.4242.partial.mp4", "notes.txt"] {
        plant(name);
    }
    plant("frames/top/keep.txt");
    let listing = |sub: &str| {
        let mut names: Vec<String> = std::fs::read_dir(d.join(sub))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    };
    let out = safecell()
        .args(["run", "scenarios/test3.toml", "--frames", "--no-plots", "--out", d.to_str().unwrap()])
        .args(SMALL)
        .args(["--set", "sim.duration=0.5"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("removed 2 unfinished file(s) an interrupted run had left in"), "{stderr}");
    assert_eq!(listing("frames/iso").len(), 5, "{:?}", listing("frames/iso"));
    assert_eq!(listing("frames/top"), ["keep.txt"], "only what safecell did not write stays");
    assert_eq!(listing(""), ["frames", "iso.mp4", "notes.txt", "plots", "summary.json", "trace.csv"]);
}

/// A run draws its frames on two renderers in turn on the software Vulkan
/// driver (recording/lanes.rs), each over its own cached background: every
/// frame must still be the one `render-frame` draws alone, from scratch.
#[test]
fn run_frames_equal_render_frame_whichever_lane_drew_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = safecell()
        .args(["run", "scenarios/test3.toml", "--frames", "--no-plots", "--out", dir.path().to_str().unwrap()])
        .args(SMALL)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for n in [4, 5, 9] {
        let single = dir.path().join(format!("single_{n}.png"));
        let out = safecell()
            .args([
                "render-frame",
                "scenarios/test3.toml",
                "--camera",
                "iso",
                "--time",
                &format!("{:.1}", n as f64 / 10.0),
            ])
            .args(["--out", single.to_str().unwrap()])
            // The same duration: the presets frame what the run sweeps.
            .args(SMALL)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let from_run = image::open(dir.path().join(format!("frames/iso/{n:06}.png"))).unwrap().to_rgba8();
        let alone = image::open(&single).unwrap().to_rgba8();
        assert!(from_run == alone, "frame {n} of the run differs from render-frame at t = {}", n as f64 / 10.0);
    }
}

/// What ffprobe reads of a video: (width, height, frame rate, frames,
/// duration in s); `None` without ffprobe on PATH.
fn probe(mp4: &std::path::Path) -> Option<(u32, u32, String, u64, f64)> {
    let out = Command::new("ffprobe")
        .args(["-v", "error", "-select_streams", "v:0", "-count_frames", "-show_entries"])
        .args(["stream=width,height,r_frame_rate,nb_read_frames:format=duration", "-of", "default=nw=1"])
        .arg(mp4)
        .output()
        .ok()?;
    assert!(out.status.success(), "ffprobe {}: {}", mp4.display(), String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let field = |k: &str| {
        text.lines().find_map(|l| l.strip_prefix(&format!("{k}="))).unwrap_or_else(|| panic!("{k}: {text}")).to_string()
    };
    Some((
        field("width").parse().unwrap(),
        field("height").parse().unwrap(),
        field("r_frame_rate"),
        field("nb_read_frames").parse().unwrap(),
        field("duration").parse().unwrap(),
    ))
}

/// With nothing on PATH (no ffmpeg), `run` writes the video by default with
/// the built-in encoder and no PNG frames; an odd size is cropped to even
/// and says so; a scenario asking for ffmpeg falls back with a note.
#[test]
fn videos_need_nothing_installed() {
    let dir = tempfile::tempdir().unwrap();
    let out = safecell()
        .args(["run", "scenarios/test1.toml", "--no-plots", "--out", dir.path().to_str().unwrap()])
        .args(SMALL)
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mp4 = std::fs::read(dir.path().join("iso.mp4")).expect("iso.mp4");
    assert!(mp4.len() > 1000 && &mp4[4..8] == b"ftyp", "an MP4 file");
    assert!(!dir.path().join("frames").exists(), "no PNG frames unless asked for");
    if let Some(probe) = probe(&dir.path().join("iso.mp4")) {
        assert_eq!((probe.0, probe.1, probe.2.as_str(), probe.3), (160, 120, "10/1", 10), "{probe:?}");
        assert!((probe.4 - 1.0).abs() < 1e-3, "{probe:?}");
    }
    // An odd size: the video is cropped to even and says so; the frames
    // keep the size asked for.
    let odd = tempfile::tempdir().unwrap();
    let out = safecell()
        .args(["run", "scenarios/test1.toml", "--frames", "--no-plots", "--out", odd.path().to_str().unwrap()])
        .args(SMALL)
        .args(["--set", "render.width=161", "--set", "render.height=121", "--set", "output.encoder=\"ffmpeg\""])
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("video: 161x121 is cropped to 160x120 (H.264 in 4:2:0 needs even sizes)"), "{stderr}");
    assert!(
        stderr
            .contains("output.encoder = \"ffmpeg\" but ffmpeg is not on PATH: the built-in encoder writes the videos"),
        "{stderr}"
    );
    let frame = image::open(odd.path().join("frames/iso/000000.png")).unwrap();
    assert_eq!((frame.width(), frame.height()), (161, 121));
    if let Some(probe) = probe(&odd.path().join("iso.mp4")) {
        assert_eq!((probe.0, probe.1, probe.3), (160, 120, 10), "{probe:?}");
    }
    // No video and no frames: nothing to draw, and it says so.
    let none = tempfile::tempdir().unwrap();
    let out = safecell()
        .args(["run", "scenarios/test1.toml", "--no-video", "--no-plots", "--out", none.path().to_str().unwrap()])
        .args(SMALL)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("nothing to draw, rendering skipped"), "{stderr}");
    assert!(!none.path().join("iso.mp4").exists());
    // A bad encoder name is refused with the choices.
    let out = safecell().args(["check", "scenarios/test1.toml", "--set", "output.encoder=\"x264\""]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("output.encoder = \"x264\": unknown variant `x264`, expected `builtin` or `ffmpeg`"),
        "{stderr}"
    );
}

/// ffmpeg stays an option where it is installed.
#[test]
fn ffmpeg_encodes_where_it_is_installed() {
    if !Command::new("ffmpeg").arg("-version").output().is_ok_and(|o| o.status.success()) {
        eprintln!("SKIPPED: no ffmpeg on PATH (output.encoder = \"ffmpeg\" then falls back, tested above)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = safecell()
        .args(["run", "scenarios/test1.toml", "--no-plots", "--out", dir.path().to_str().unwrap()])
        .args(SMALL)
        .args(["--set", "output.encoder=\"ffmpeg\""])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains("not on PATH"), "{stderr}");
    let probe = probe(&dir.path().join("iso.mp4")).expect("ffprobe comes with ffmpeg");
    assert_eq!((probe.0, probe.1, probe.3), (160, 120, 10), "{probe:?}");
}

/// The check: Test 3 as shipped (120 s at 30 frames/s, here drawn
/// small) gives a video of 120 s and 3600 frames at 30/1.
#[test]
fn test3_video_is_120_s_at_30_fps() {
    let dir = tempfile::tempdir().unwrap();
    let out = safecell()
        .args(["run", "scenarios/test3.toml", "--no-plots", "--out", dir.path().to_str().unwrap()])
        .args(["--set", "render.width=128", "--set", "render.height=72", "--set", "render.msaa=1"])
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let Some(probe) = probe(&dir.path().join("iso.mp4")) else {
        eprintln!("SKIPPED: no ffprobe on PATH to read iso.mp4 back");
        return;
    };
    assert_eq!((probe.2.as_str(), probe.3), ("30/1", 3600), "{probe:?}");
    assert!((probe.4 - 120.0).abs() < 1e-3, "{probe:?}");
}

#[test]
fn render_frame_writes_one_png() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("sub/t3.png");
    let out = safecell()
        .args(["render-frame", "scenarios/test3.toml", "--time", "2.5", "--camera", "top", "--out"])
        .arg(&png)
        .args(["--set", "render.width=200", "--set", "render.height=100"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (200, 100));
}

#[test]
fn render_frame_rejects_bad_input() {
    for (args, expect) in [
        (
            vec!["--time", "5", "--camera", "drone"],
            "error: --camera: unknown camera \"drone\" (known: iso, front, side, top)",
        ),
        (
            vec!["--time", "500", "--camera", "iso"],
            "error: --time: time 500 s: must be within the run, 0 <= t <= 59.999 s",
        ),
        (vec!["--time", "-1", "--camera", "iso"], "must be within the run"),
    ] {
        // Arguments that do not fit the scenario: usage errors (status 2).
        let out = safecell()
            .args(["render-frame", "scenarios/test1.toml", "--out", "/tmp/never-written.png"])
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(expect), "{args:?}: {err}");
    }
}

#[test]
fn render_settings_are_validated() {
    for (set, expect) in [
        ("render.msaa=2", "render.msaa = 2: must be 1 or 4"),
        ("render.width=4", "render.width = 4: must be between 16 and 8192 pixels"),
        (
            "render.cameras=[\"iso\", \"drone\"]",
            "render.cameras[1] = \"drone\": unknown camera (known: iso, front, side, top)",
        ),
        (
            "render.backend=metal",
            "render.backend = \"metal\": unknown variant `metal`, expected one of `auto`, `vulkan`, `gl`",
        ),
    ] {
        let out = safecell().args(["check", "scenarios/test1.toml", "--set", set]).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{set}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(expect), "{set}: {err}");
    }
}

#[test]
fn a_frame_rate_above_the_step_rate_stops_rendering_only() {
    // Rendering needs at least one control step per frame ...
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().join("run");
    let args = ["--set", "sim.dt=0.05", "--set", "sim.duration=1"];
    let out = safecell().args(["run", "scenarios/test1.toml", "--out"]).arg(&out_dir).args(args).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    let expect = "scenarios/test1.toml: render.fps = 30: must not exceed one frame per control step (1/sim.dt = 20); \
                  lower render.fps, or run without rendering";
    assert!(err.contains(expect), "{err}");
    assert!(err.contains("hint: `safecell run --no-render` writes the trace, summary and plots"), "{err}");
    assert!(!out_dir.join("trace.csv").exists(), "nothing written under the final names");
    let out = safecell()
        .args(["render-frame", "scenarios/test1.toml", "--time", "0.5", "--out"])
        .arg(tmp.path().join("f.png"))
        .args(args)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains(expect));
    assert!(!tmp.path().join("f.png").exists());
    // ... but a headless run steps as coarsely as it likes, and `check` only notes it.
    let out = safecell()
        .args(["run", "scenarios/test1.toml", "--no-render", "--out"])
        .arg(&out_dir)
        .args(args)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out_dir.join("trace.csv").is_file());
    let out = safecell().args(["check", "scenarios/test1.toml"]).args(args).output().unwrap();
    assert!(out.status.success());
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(said.contains(&format!("note: {expect} (rendering would stop here")), "{said}");
}

#[test]
fn no_adapter_exits_2_with_the_install_hint() {
    // Ask for a backend with no driver behind it: Vulkan with a loader that
    // finds no ICD.
    let out = safecell()
        .args(["render-frame", "scenarios/test1.toml", "--time", "1", "--out", "/tmp/never.png", "--backend", "vulkan"])
        .env("VK_ICD_FILENAMES", "/nonexistent.json")
        .env("VK_DRIVER_FILES", "/nonexistent.json")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no graphics adapter found (backends tried: Vulkan)")
            && err.contains("apt-get install -y mesa-vulkan-drivers"),
        "{err}"
    );
    // render-frame has no --no-render to suggest; run does.
    assert!(!err.contains("--no-render"), "{err}");
    let tmp = tempfile::tempdir().unwrap();
    let never = tmp.path().join("never");
    let out = safecell()
        .args(["run", "scenarios/test1.toml", "--out", never.to_str().unwrap(), "--backend", "vulkan"])
        .args(["--set", "sim.duration=0.1"])
        .env("VK_ICD_FILENAMES", "/nonexistent.json")
        .env("VK_DRIVER_FILES", "/nonexistent.json")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("hint: `safecell run --no-render` writes the trace"), "{err}");
    assert!(!never.exists(), "a run that never started leaves no folder");
    // A WGPU_BACKEND that names nothing is said so, not searched as "no backends".
    let out = safecell()
        .args(["render-frame", "scenarios/test1.toml", "--time", "1", "--out", "/tmp/never.png"])
        .env("WGPU_BACKEND", "bogus")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    // The environment names no backend: an environment error, status 2.
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("WGPU_BACKEND=\"bogus\" names no graphics backend: use vulkan, gl"), "{err}");
}
