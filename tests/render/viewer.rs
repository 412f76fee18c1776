//! `safecell view`: bad input and a missing display are clear errors; under
//! Xvfb the window opens, runs and writes screenshots that show the robot.
//!
//! The interaction itself (commands for drag, gains, pause, scrubbing) is
//! tested without a window in `src/session.rs`.

use std::process::{Command, Output};

use crate::common::root;

fn safecell() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_safecell"));
    c.current_dir(root());
    c
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
#[cfg(feature = "viewer")]
fn without_a_display_it_exits_2_and_points_to_run() {
    let out = safecell()
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .args(["view", "scenarios/test1.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("error: no display: neither DISPLAY nor WAYLAND_DISPLAY is set"), "{err}");
    assert!(err.contains("safecell run SCENARIO") && err.contains("xvfb-run -a safecell view"), "{err}");
    assert!(!err.contains("panicked"), "{err}");

    // A display that cannot be reached is reported the same way.
    let out = safecell()
        .env("DISPLAY", ":97")
        .env_remove("WAYLAND_DISPLAY")
        .args(["view", "scenarios/test1.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("error: no display: cannot connect to the display \":97\""), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_arguments_are_explained() {
    let out = safecell().args(["view", "scenarios/test1.toml", "--exit-after-frames", "0"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("invalid value '0' for '--exit-after-frames <N>'"), "{}", stderr(&out));

    let out = safecell().args(["view", "scenarios/test1.toml", "--size", "big"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("\"big\" is not a size like 1280x800"), "{}", stderr(&out));

    let out = safecell().args(["view", "scenarios/test1.toml", "--size", "100x100"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("100x100: the window must be 320x240 to 8192x8192"), "{}", stderr(&out));

    // A bad scenario fails before any window is opened.
    let out = safecell().env_remove("DISPLAY").args(["view", "scenarios/nope.toml"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("scenarios/nope.toml"), "{}", stderr(&out));
    let out = safecell()
        .env_remove("DISPLAY")
        .args(["view", "scenarios/test1.toml", "--set", "controller.d0=-1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("controller.d0"), "{}", stderr(&out));
}

/// Robot-yellow pixels, and the number of distinct colours.
#[cfg(feature = "viewer")]
fn robot_pixels(path: &std::path::Path) -> (usize, usize) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8();
    let yellow = img.pixels().filter(|p| p[0] > 200 && p[1] > 150 && p[2] < 80 && p[0] - p[2] > 150).count();
    let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    colours.sort_unstable();
    colours.dedup();
    (yellow, colours.len())
}

#[cfg(feature = "viewer")]
fn xvfb_run() -> bool {
    Command::new("xvfb-run").arg("--help").output().is_ok()
}

#[test]
#[cfg(feature = "viewer")]
fn under_xvfb_the_window_runs_and_screenshots_show_the_robot() {
    if !xvfb_run() {
        eprintln!("SKIPPED: xvfb-run is not installed (apt-get install xvfb); .ci/run installs it");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("view.png");
    let out = Command::new("xvfb-run")
        .current_dir(root())
        .args(["-a", "-s", "-screen 0 1280x800x24", env!("CARGO_BIN_EXE_safecell"), "view", "scenarios/test1.toml"])
        .args(["--exit-after-frames", "60", "--screenshot", shot.to_str().unwrap()])
        .args(["--out", dir.path().to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "exit {:?}: {}", out.status.code(), stderr(&out));
    assert!(stderr(&out).contains("60 frames"), "{}", stderr(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("view.png") && stdout.contains("view_3d.png"), "{stdout}");

    // The whole window: 1280×800 with the robot and the panels.
    let window = image::open(&shot).unwrap();
    assert_eq!((window.width(), window.height()), (1280, 800));
    let (yellow, colours) = robot_pixels(&shot);
    assert!(yellow > 2000, "window: {yellow} robot pixels");
    assert!(colours > 500, "window: only {colours} colours");
    // The 3-D view alone: smaller than the window (the panels are not in
    // it), still showing the robot.
    let view = dir.path().join("view_3d.png");
    let img = image::open(&view).unwrap();
    assert!(img.width() < 1280 && img.height() < 800 && img.width() > 600, "{}×{}", img.width(), img.height());
    let (yellow, colours) = robot_pixels(&view);
    assert!(yellow > 2000, "3-D view: {yellow} robot pixels");
    assert!(colours > 500, "3-D view: only {colours} colours");
}

/// The viewer's 3-D view, drawn as its frame loop draws it but into an
/// offscreen texture: with the simulation paused and nothing changed, the
/// frames after the second are drawn over the camera's cached background
/// (the fixed passes are not drawn again).
#[test]
#[cfg(feature = "viewer")]
fn a_paused_view_reuses_the_cached_background() {
    use safecell::recording::{renderer_with, spec};
    use safecell::render::{Gpu, OverlayState};
    use safecell::session::{Command, Session};

    let scenario = crate::common::scenario("test3.toml", &["render.width=320", "render.height=240"]);
    let mut session = Session::new(scenario.clone()).unwrap();
    session.advance(0.5);
    session.apply(Command::Pause);
    let gpu = Gpu::new(safecell::render::BackendChoice::Auto).expect("a graphics adapter");
    let mut renderer = renderer_with(&scenario, session.world(), gpu).unwrap();
    if !renderer.caches_backgrounds() {
        eprintln!("SKIPPED: this adapter ({:?}) keeps no backgrounds (GL)", renderer.adapter().backend);
        return;
    }
    let texture = renderer.gpu().device.create_texture(&wgpu::TextureDescriptor {
        label: Some("view"),
        size: wgpu::Extent3d { width: 320, height: 240, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8Unorm,
        usage: wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    let camera = spec::Framing::of(&scenario, session.world().model()).camera(&scenario.render.cameras[0].1);
    let overlays = spec::overlays(&scenario.render.overlays);
    let trail = OverlayState::default();
    for _ in 0..5 {
        session.advance(0.05);
        safecell::viewer::app::draw_view(&mut renderer, &session, overlays, &trail, &camera, None, &texture).unwrap();
    }
    // Frame 1 draws and notes the camera, frame 2 builds its background,
    // frames 3 to 5 copy it in.
    assert_eq!(renderer.background_reuses(), 3);
    assert_eq!(renderer.cached_backgrounds(), 1);
}
