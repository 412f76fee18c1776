//! Snapshot tests: small frames of Tests 1–3 against goldens in
//! tests/snapshots/, compared with a tolerance (see `Tolerance` below).
//!
//! * A missing golden fails, unless `UPDATE_SNAPSHOTS=1` (which writes it).
//! * A failing comparison writes `out/snapshots/NAME.new.png` and
//!   `NAME.diff.png` (and with `UPDATE_SNAPSHOTS=1` replaces the golden).
//! * Without any graphics adapter these tests fail with the install hint;
//!   they never skip.
//! * They ask for a software rasteriser (lavapipe or llvmpipe) even on a
//!   machine with a GPU: the goldens and tolerances are set for those.
//! * Goldens are rendered through `render_frame`, the path behind
//!   `safecell render-frame`.

use std::path::PathBuf;

use crate::common::root;
use safecell::output::compare::{Tolerance, compare, diff_image};
use safecell::output::frames::write_png;
use safecell::recording::{render_frame, renderer_with, spec};
use safecell::render::gpu::Preference;
use safecell::render::{BackendChoice, Gpu, HudText, OverlayState, RenderError};
use safecell::scenario::{CameraPreset, CameraSpec, Scenario};
use safecell::sim::World;

/// Goldens rendered on lavapipe (Vulkan), where the d0 envelope is drawn
/// single-sample over the resolved image, and checked on llvmpipe (GL),
/// where it is blended into the multisampled pass: along its outline the
/// two differ by up to 34 (of 255), in ~50 pixels of the top view beyond
/// 24 but 1 beyond 32; otherwise 0–3 pixels of a shot are beyond 32. The
/// smallest changes the tests below must catch, the missing envelope and
/// the missing distance segment, alter 59 and 82 pixels beyond 32; the
/// bound of 38 pixels (0.05 %) sits between.
const TOLERANCE: Tolerance = Tolerance { per_pixel: 32, max_fraction: 0.0005 };
const WIDTH: u32 = 320;
const HEIGHT: u32 = 240;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Change {
    None,
    /// Rotate one link (and everything it carries) about Z by an angle (rad).
    TurnArm(f64),
    /// Pretend the co-worker is much closer (overlay colour, HUD text).
    Distance(f64),
}

struct Shot {
    scenario: &'static str,
    time: f64,
    camera: &'static str,
    extra: &'static [&'static str],
}

fn software_gpu() -> Result<Gpu, RenderError> {
    Gpu::with_preference(BackendChoice::Auto, Preference::Software)
}

fn scenario_for(shot: &Shot) -> Scenario {
    let mut overrides: Vec<String> =
        vec![format!("render.width={WIDTH}"), format!("render.height={HEIGHT}"), "render.cameras=[\"iso\"]".into()];
    overrides.extend(shot.extra.iter().map(|s| s.to_string()));
    Scenario::load(&root().join("scenarios").join(shot.scenario), &overrides).expect("scenario")
}

/// A golden frame, through the `render-frame` path.
fn render_golden(shot: &Shot) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("frame.png");
    render_frame(&scenario_for(shot), shot.time, shot.camera, &png, software_gpu).unwrap_or_else(|e| panic!("{e}"));
    load_png(&png).expect("a frame of the snapshot size")
}

/// A frame rendered step by step here, optionally altered before drawing
/// (to prove the comparison catches such changes).
fn render(shot: &Shot, change: Change) -> Vec<u8> {
    let scenario = scenario_for(shot);
    let mut world = World::from_scenario(&scenario).expect("world");
    let gpu = software_gpu().unwrap_or_else(|e| panic!("{e}"));
    let mut renderer = renderer_with(&scenario, &world, gpu).unwrap_or_else(|e| panic!("{e}"));
    let camera =
        spec::Framing::of(&scenario, world.model()).camera(&scenario.render.camera(shot.camera).expect("camera"));
    let steps = (shot.time / scenario.dt).round() as u64;
    let mut overlays = OverlayState::default();
    let mut schedule = safecell::recording::FrameSchedule::new(scenario.render.fps, scenario.dt);
    let trail = scenario.render.overlays.trail_seconds;
    for _ in 0..=steps {
        world.step();
        let f = world.frame();
        if schedule.take(f.step) && f.step != steps {
            overlays.push(f.time, f.tcp, trail);
        }
    }
    let mut frame = world.frame();
    overlays.push(frame.time, frame.tcp, trail);
    let mut poses = frame.link_poses.to_vec();
    match change {
        Change::None => {}
        Change::TurnArm(angle) => {
            let turn = safecell::math::DAffine3::from_rotation_z(angle);
            for p in poses.iter_mut().skip(2) {
                *p = turn * *p;
            }
            frame.link_poses = &poses;
        }
        Change::Distance(d) => frame.proximity.distance = d,
    }
    let hud = HudText {
        title: scenario.name.clone(),
        time: frame.time,
        state: frame.state.name(),
        avoiding: frame.state == safecell::control::TaskState::Avoid,
        d_min: frame.proximity.distance,
        d0: world.params().d0,
        nearest: None,
        f_rep: frame.terms.f_rep,
        ssm: Some((frame.ssm.s_p, frame.ssm.margin)),
        cycles: world.model().task().pick_place_config().map(|_| frame.cycles),
        sensed: None,
        camera: shot.camera.to_string(),
    };
    let mut pixels = Vec::new();
    renderer.render(&frame, &overlays, &camera, Some(&hud), &mut pixels).expect("render");
    pixels
}

/// A HUD for `scenario` at time `t` in `state`, d_min `d` (m), seen from
/// `camera`.
fn hud_text(scenario: &Scenario, t: f64, state: &'static str, d: f64, camera: &str) -> HudText {
    HudText {
        title: scenario.name.clone(),
        time: t,
        state,
        avoiding: state == "avoid",
        d_min: d,
        d0: 1.0,
        nearest: None,
        f_rep: if d < 1.0 { 0.25 } else { 0.0 },
        ssm: Some((0.4, d - 0.4)),
        cycles: Some(1),
        sensed: None,
        camera: camera.into(),
    }
}

fn failures_dir() -> PathBuf {
    let d = root().join("out/snapshots");
    std::fs::create_dir_all(&d).expect("out/snapshots");
    d
}

fn load_png(path: &std::path::Path) -> Option<Vec<u8>> {
    let img = image::open(path).ok()?.to_rgba8();
    (img.width() == WIDTH && img.height() == HEIGHT).then(|| img.into_raw())
}

fn check(name: &str, pixels: &[u8]) {
    let update = std::env::var("UPDATE_SNAPSHOTS").is_ok_and(|v| v == "1");
    let golden = root().join("tests/snapshots").join(format!("{name}.png"));
    let new = failures_dir().join(format!("{name}.new.png"));
    let Some(expected) = load_png(&golden) else {
        if update {
            write_png(&golden, WIDTH, HEIGHT, pixels).expect("write golden");
            eprintln!("wrote golden {}", golden.display());
            return;
        }
        write_png(&new, WIDTH, HEIGHT, pixels).expect("write .new.png");
        panic!(
            "{name}: no golden at {} (this frame is in {}); run with UPDATE_SNAPSHOTS=1 to accept it",
            golden.display(),
            new.display()
        );
    };
    let c = compare(&expected, pixels, &TOLERANCE).expect("same size");
    eprintln!("{name}: {} pixels beyond tolerance, largest difference {}", c.differing, c.max_difference);
    if !c.passes(&TOLERANCE) {
        if update {
            write_png(&golden, WIDTH, HEIGHT, pixels).expect("write golden");
            eprintln!("updated golden {}", golden.display());
            return;
        }
        write_png(&new, WIDTH, HEIGHT, pixels).expect("write .new.png");
        let diff = failures_dir().join(format!("{name}.diff.png"));
        write_png(&diff, WIDTH, HEIGHT, &diff_image(&expected, pixels, &TOLERANCE)).expect("write .diff.png");
        panic!(
            "{name}: {} of {} pixels ({:.3} %) differ by more than {} (max {}); allowed {:.3} %. See {} and {}",
            c.differing,
            c.total,
            c.fraction() * 100.0,
            TOLERANCE.per_pixel,
            c.max_difference,
            TOLERANCE.max_fraction * 100.0,
            new.display(),
            diff.display()
        );
    }
}

const TEST1_FRONT: Shot = Shot { scenario: "test1.toml", time: 36.4, camera: "front", extra: &[] };
const TEST1_SIDE: Shot = Shot { scenario: "test1.toml", time: 36.4, camera: "side", extra: &[] };
const TEST2_SIDE: Shot = Shot { scenario: "test2.toml", time: 17.3, camera: "side", extra: &[] };
const TEST3_ISO: Shot = Shot { scenario: "test3.toml", time: 30.0, camera: "iso", extra: &[] };
const TEST3_TOP: Shot = Shot { scenario: "test3.toml", time: 60.0, camera: "top", extra: &[] };
/// The cobot bench with both co-workers near, from its own camera.
const COBOT_BENCH: Shot = Shot { scenario: "cobot_bench.toml", time: 11.0, camera: "bench", extra: &[] };
/// The cobot bench from the `iso` preset, framed to its own cell (issue 23:
/// the presets once placed for the FANUC showed it small in a corner).
const COBOT_ISO: Shot = Shot { scenario: "cobot_bench.toml", time: 11.0, camera: "iso", extra: &[] };

#[test]
fn test1_front_matches_golden() {
    check("test1_front_t36", &render_golden(&TEST1_FRONT));
}

#[test]
fn test1_side_matches_golden() {
    check("test1_side_t36", &render_golden(&TEST1_SIDE));
}

#[test]
fn test2_side_matches_golden() {
    check("test2_side_t17", &render_golden(&TEST2_SIDE));
}

#[test]
fn test3_iso_matches_golden() {
    check("test3_iso_t30", &render_golden(&TEST3_ISO));
}

#[test]
fn test3_top_matches_golden() {
    check("test3_top_t60", &render_golden(&TEST3_TOP));
}

#[test]
fn cobot_bench_matches_golden() {
    check("cobot_bench_t11", &render_golden(&COBOT_BENCH));
}

#[test]
fn cobot_bench_iso_matches_golden() {
    check("cobot_bench_iso_t11", &render_golden(&COBOT_ISO));
}

#[test]
fn the_same_state_renders_bit_identically() {
    // Two renderers, and the render-frame path against the step-by-step one.
    let a = render(&TEST3_ISO, Change::None);
    let b = render(&TEST3_ISO, Change::None);
    assert!(a == b, "two renders of the same frame differ");
    assert!(a == render_golden(&TEST3_ISO), "render-frame differs from the step-by-step render");
}

#[test]
fn a_reused_renderer_draws_a_frame_the_same_after_another() {
    let scenario = scenario_for(&TEST3_ISO);
    let mut world = World::from_scenario(&scenario).unwrap();
    let gpu = software_gpu().unwrap_or_else(|e| panic!("{e}"));
    let mut renderer = renderer_with(&scenario, &world, gpu).unwrap_or_else(|e| panic!("{e}"));
    let framing = spec::Framing::of(&scenario, world.model());
    let camera = framing.camera(&scenario.render.camera("iso").unwrap());
    let top = framing.camera(&scenario.render.camera("top").unwrap());
    let text = |t: f64, camera: &str, d: f64| hud_text(&scenario, t, "to_goal", d, camera);
    for _ in 0..5000 {
        world.step();
    }
    let frame_a = world.frame();
    let (ta, d) = (frame_a.time, frame_a.proximity.distance);
    let overlays = OverlayState::default();
    let mut first = Vec::new();
    renderer.render(&frame_a, &overlays, &camera, Some(&text(ta, "iso", d)), &mut first).unwrap();
    // Something else in between: another camera, another HUD text.
    let mut other = Vec::new();
    renderer.render(&frame_a, &overlays, &top, Some(&text(99.5, "top camera", -0.25)), &mut other).unwrap();
    let mut again = Vec::new();
    renderer.render(&frame_a, &overlays, &camera, Some(&text(ta, "iso", d)), &mut again).unwrap();
    assert!(first != other);
    assert!(first == again, "the renderer's history changed the frame");
}

/// Frames read back get their HUD painted on the CPU, frames shown in the
/// viewer on the GPU (`safecell::render::hud`): the two must agree.
#[test]
fn the_hud_painted_on_the_cpu_matches_the_gpu_s() {
    // Test 1's panel at this size ends where its feather begins, on pixel
    // centres (the CPU painter once dropped that column).
    for (shot, steps, d, cycles) in [(&TEST3_ISO, 5000, 0.61, Some(1)), (&TEST1_FRONT, 36_400, 0.738, None)] {
        let scenario = scenario_for(shot);
        let mut world = World::from_scenario(&scenario).unwrap();
        for _ in 0..steps {
            world.step();
        }
        let gpu = software_gpu().unwrap_or_else(|e| panic!("{e}"));
        let mut renderer = renderer_with(&scenario, &world, gpu).unwrap_or_else(|e| panic!("{e}"));
        let camera = spec::Framing::of(&scenario, world.model()).camera(&scenario.render.camera(shot.camera).unwrap());
        let frame = world.frame();
        let text = HudText { cycles, ..hud_text(&scenario, frame.time, "avoid", d, shot.camera) };
        let overlays = OverlayState::default();
        let (mut cpu, mut bare) = (Vec::new(), Vec::new());
        renderer.render(&frame, &overlays, &camera, Some(&text), &mut cpu).unwrap();
        renderer.render(&frame, &overlays, &camera, None, &mut bare).unwrap();
        let device = &renderer.gpu().device;
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: None,
            size: wgpu::Extent3d { width: WIDTH, height: HEIGHT, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        renderer.render_to_texture(&frame, &overlays, &camera, Some(&text), &texture).unwrap();
        let gpu = read_texture(renderer.gpu(), &texture);
        let changed = cpu.chunks(4).zip(bare.chunks(4)).filter(|(a, b)| a != b).count();
        assert!(changed > 3000, "{}: the HUD changed only {changed} pixels", shot.scenario);
        let tolerance = Tolerance { per_pixel: 8, max_fraction: 0.0001 };
        let report = compare(&gpu, &cpu, &tolerance).expect("same size");
        assert!(report.passes(&tolerance), "{}: CPU and GPU HUDs differ: {report:?}", shot.scenario);
    }
}

/// A HUD beyond the CPU rasteriser's budgets (a large image) is painted on
/// the GPU instead of failing the frame.
#[test]
fn a_large_image_still_gets_its_hud() {
    let scenario = Scenario::load(
        &root().join("scenarios/test3.toml"),
        &["render.width=1920".to_string(), "render.height=1080".to_string()],
    )
    .unwrap();
    let world = World::from_scenario(&scenario).unwrap();
    let gpu = software_gpu().unwrap_or_else(|e| panic!("{e}"));
    let mut renderer = renderer_with(&scenario, &world, gpu).unwrap_or_else(|e| panic!("{e}"));
    let camera = spec::Framing::of(&scenario, world.model()).camera(&scenario.render.camera("iso").unwrap());
    let frame = world.frame();
    let text = hud_text(&scenario, 0.0, "home", 1.5, "iso");
    let (mut with, mut without) = (Vec::new(), Vec::new());
    renderer
        .render(&frame, &OverlayState::default(), &camera, Some(&text), &mut with)
        .unwrap_or_else(|e| panic!("{e}"));
    renderer.render(&frame, &OverlayState::default(), &camera, None, &mut without).unwrap();
    let changed = with.chunks(4).zip(without.chunks(4)).filter(|(a, b)| a != b).count();
    assert!(changed > 20_000, "the HUD changed only {changed} pixels");
}

fn read_texture(gpu: &Gpu, texture: &wgpu::Texture) -> Vec<u8> {
    let (w, h) = (texture.width(), texture.height());
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: u64::from(w * h * 4),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(w * 4), rows_per_image: Some(h) },
        },
        texture.size(),
    );
    gpu.queue.submit([encoder.finish()]);
    buffer.slice(..).map_async(wgpu::MapMode::Read, |r| r.expect("map"));
    gpu.device.poll(wgpu::PollType::wait_indefinitely()).expect("poll");
    buffer.slice(..).get_mapped_range().expect("mapped").to_vec()
}

/// A run reuses each camera's background between frames
/// (`safecell::render::background`); every frame must still equal the one
/// drawn from scratch, sample for sample, while the robot, the co-worker,
/// the objects and their shadows move — with shadows, FXAA (the default:
/// its rectangles grown by its reach) and MSAA, through two cameras
/// alternating as in a multi-camera run, and single-sample without FXAA.
#[test]
fn frames_over_a_cached_background_equal_frames_drawn_from_scratch() {
    for (file, cameras, extra, seconds) in [
        ("test3.toml", ["iso", "top"], "render.fxaa=true", 40.0),
        ("test3.toml", ["iso", "top"], "render.msaa=4", 40.0),
        ("test1.toml", ["front", "side"], "render.fxaa=false", 12.0),
    ] {
        let scenario = Scenario::load(
            &root().join("scenarios").join(file),
            &[format!("render.width={WIDTH}"), format!("render.height={HEIGHT}"), extra.to_string()],
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let mut world = World::from_scenario(&scenario).expect("world");
        let gpu = || software_gpu().unwrap_or_else(|e| panic!("{e}"));
        let mut cached = renderer_with(&scenario, &world, gpu()).unwrap_or_else(|e| panic!("{e}"));
        let mut scratch = renderer_with(&scenario, &world, gpu()).unwrap_or_else(|e| panic!("{e}"));
        scratch.set_background_cache(false);
        let framing = spec::Framing::of(&scenario, world.model());
        let cameras = cameras.map(|c| framing.camera(&CameraSpec::Preset(CameraPreset::from_name(c).expect("preset"))));
        let overlays = OverlayState::default();
        let every = (0.4 / scenario.dt).round() as u64;
        let (mut a, mut b) = (Vec::new(), Vec::new());
        let mut frames = 0;
        while world.time() < seconds {
            for _ in 0..every {
                world.step();
            }
            let frame = world.frame();
            for camera in &cameras {
                cached.render(&frame, &overlays, camera, None, &mut a).expect("render");
                scratch.render(&frame, &overlays, camera, None, &mut b).expect("render");
                if a != b {
                    let name = format!("cached_{}_t{:.1}", file.trim_end_matches(".toml"), frame.time);
                    let dir = failures_dir();
                    write_png(&dir.join(format!("{name}.new.png")), WIDTH, HEIGHT, &a).unwrap();
                    write_png(&dir.join(format!("{name}.scratch.png")), WIDTH, HEIGHT, &b).unwrap();
                    panic!(
                        "{file} at t = {:.1} s: the cached background changed the frame (see {name}.*.png)",
                        frame.time
                    );
                }
                frames += 1;
            }
        }
        assert!(frames > 50, "{frames} frames compared");
        // The comparison above means something only if the cache was used
        // (it is off on GL, see safecell::render::background).
        if cached.adapter().backend != wgpu::Backend::Gl {
            assert_eq!(cached.cached_backgrounds(), 2, "one background per camera");
        }
    }
}

/// The comparison must catch what a user would notice.
#[test]
fn the_comparison_fails_on_visible_changes() {
    let base = render(&TEST3_ISO, Change::None);
    let cases: [(&str, Vec<u8>); 4] = [
        ("arm turned by 3 degrees", render(&TEST3_ISO, Change::TurnArm(3f64.to_radians()))),
        (
            "distance overlay missing",
            render(&Shot { extra: &["render.overlays.distance=false"], ..TEST3_ISO }, Change::None),
        ),
        (
            "envelope overlay missing",
            render(&Shot { extra: &["render.overlays.envelope=false"], ..TEST3_ISO }, Change::None),
        ),
        ("distance colour red instead of green", render(&TEST3_ISO, Change::Distance(0.05))),
    ];
    for (what, pixels) in cases {
        let c = compare(&base, &pixels, &TOLERANCE).unwrap();
        assert!(!c.passes(&TOLERANCE), "{what}: only {} pixels ({:.3} %) differ", c.differing, c.fraction() * 100.0);
    }
}

/// The collision capsules are drawn when asked for (`render.overlays.proxies`)
/// and only then: their dark blue cages appear, and the frame differs.
#[test]
fn the_proxies_overlay_draws_the_collision_capsules() {
    let base = render(&TEST3_ISO, Change::None);
    let with = render(&Shot { extra: &["render.overlays.proxies=true"], ..TEST3_ISO }, Change::None);
    let c = compare(&base, &with, &TOLERANCE).unwrap();
    assert!(!c.passes(&TOLERANCE), "only {} pixels ({:.3} %) differ", c.differing, c.fraction() * 100.0);
    // What changed turned towards the cages' dark blue (sRGB 0.10, 0.22,
    // 0.50): bluer than it was, and darker.
    let (mut bluer, mut changed) = (0, 0);
    for (a, b) in base.chunks_exact(4).zip(with.chunks_exact(4)) {
        if a[..3].iter().zip(&b[..3]).any(|(x, y)| x.abs_diff(*y) > 32) {
            changed += 1;
            let tint = |p: &[u8]| i32::from(p[2]) - i32::from(p[0]);
            let luma = |p: &[u8]| u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2]);
            if tint(b) > tint(a) && luma(b) < luma(a) {
                bluer += 1;
            }
        }
    }
    assert!(changed > 100 && bluer * 10 > changed * 8, "{bluer} of {changed} changed pixels turned dark blue");
}

#[test]
fn a_missing_golden_is_a_failure() {
    if std::env::var("UPDATE_SNAPSHOTS").is_ok_and(|v| v == "1") {
        return; // In update mode a missing golden is written instead.
    }
    let pixels = vec![0u8; (WIDTH * HEIGHT * 4) as usize];
    let _ = std::fs::remove_file(root().join("out/snapshots/no_such_golden.new.png"));
    let result = std::panic::catch_unwind(|| check("no_such_golden", &pixels));
    let message = result.expect_err("must fail").downcast::<String>().map(|s| *s).unwrap_or_default();
    assert!(message.contains("no golden at") && message.contains("UPDATE_SNAPSHOTS=1"), "{message}");
    assert!(!root().join("tests/snapshots/no_such_golden.png").exists());
    assert!(root().join("out/snapshots/no_such_golden.new.png").exists());
}

/// Two co-workers are each drawn, each in its own shirt: orange for the
/// first, green for the second, in the cobot bench's frame.
#[test]
fn every_co_worker_is_drawn_in_its_own_shirt() {
    let path = root().join("scenarios/cobot_bench.toml");
    let two = std::fs::read_to_string(&path).unwrap();
    // The same file without its second [[human]] entry.
    let second = two.match_indices("[[human]]").nth(1).map(|(i, _)| i).unwrap();
    let one = format!("{}{}", &two[..second], &two[two.find("[task]").unwrap()..]);
    let count = |text: &str, shirt: fn(&[u8]) -> bool| {
        // The bodies alone: no overlay or HUD draws green.
        let mut o: Vec<String> = vec![format!("render.width={WIDTH}"), format!("render.height={HEIGHT}")];
        o.extend(["hud", "distance", "envelope", "trail", "trajectory"].map(|k| format!("render.overlays.{k}=false")));
        let scenario = Scenario::from_str(text, &path, &o).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let png = dir.path().join("f.png");
        render_frame(&scenario, 11.0, "bench", &png, software_gpu).unwrap_or_else(|e| panic!("{e}"));
        load_png(&png).unwrap().chunks(4).filter(|p| shirt(p)).count()
    };
    let orange = |p: &[u8]| p[0] > 150 && p[1] > 50 && p[1] < 140 && p[2] < 60;
    let green = |p: &[u8]| {
        let (r, g, b) = (i32::from(p[0]), i32::from(p[1]), i32::from(p[2]));
        g > 120 && g > r + 50 && g > b + 50
    };
    let (o, g) = (count(&two, orange), count(&two, green));
    assert!(o > 150 && g > 150, "orange {o} px, green {g} px");
    // Without the second co-worker, nothing green.
    let (o1, g1) = (count(&one, orange), count(&one, green));
    assert!(o1 > 150 && g1 < g / 20, "alone: orange {o1} px, green {g1} px");
}
