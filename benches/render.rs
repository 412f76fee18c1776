//! Rendering benchmarks: one frame of Test 3 (render + readback, HUD
//! included) at several sizes and settings, and one frame written as PNG.
//! See benches/README.md.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use safecell::output::frames::encode_png;
use safecell::recording::renderer_for;
use safecell::render::{BackendChoice, HudText, OverlayState};
use safecell::scenario::Scenario;
use safecell::sim::World;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn bench_frames(c: &mut Criterion) {
    let mut group = c.benchmark_group("render_frame");
    group.sample_size(10);
    group.measurement_time(std::time::Duration::from_secs(4));
    let variants: &[(&str, &[&str])] = &[
        ("test3_1280x720_fxaa_shadows", &[]),
        ("test3_960x540_fxaa_shadows", &["render.width=960", "render.height=540"]),
        ("test3_1280x720_fxaa_shadows_from_scratch", &[]),
        ("test3_640x480_fxaa_shadows", &["render.width=640", "render.height=480"]),
        ("test3_1280x720_msaa4_shadows", &["render.msaa=4"]),
        ("test3_1280x720_noaa_shadows", &["render.fxaa=false"]),
        ("test3_1280x720_fxaa_noshadows", &["render.shadows=false"]),
        ("test3_1280x720_fxaa_no_envelope", &["render.overlays.envelope=false"]),
        ("test3_1280x720_fxaa_no_hud", &["render.overlays.hud=false"]),
    ];
    for (label, overrides) in variants {
        let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        let scenario = Scenario::load(&root().join("scenarios/test3.toml"), &overrides).unwrap();
        let mut world = World::from_scenario(&scenario).unwrap();
        for _ in 0..30_000 {
            world.step();
        }
        let mut renderer = renderer_for(&scenario, &world, BackendChoice::Auto).expect("a graphics adapter");
        // Every frame drawn whole, as before the background cache.
        renderer.set_background_cache(!label.ends_with("from_scratch"));
        let camera =
            safecell::recording::spec::Framing::of(&scenario, world.model()).camera(&scenario.render.cameras[0].1);
        let frame = world.frame();
        let mut overlays = OverlayState::default();
        overlays.push(frame.time, frame.tcp, 6.0);
        let hud = HudText {
            title: scenario.name.clone(),
            time: frame.time,
            state: frame.state.name(),
            avoiding: false,
            d_min: frame.proximity.distance,
            d0: 1.0,
            nearest: None,
            f_rep: frame.terms.f_rep,
            ssm: Some((frame.ssm.s_p, frame.ssm.margin)),
            cycles: Some(frame.cycles),
            sensed: None,
            camera: "iso".into(),
        };
        let mut pixels = Vec::new();
        // Warm up: shader compilation happens on the first frames.
        for _ in 0..3 {
            renderer.render(&frame, &overlays, &camera, Some(&hud), &mut pixels).unwrap();
        }
        group.bench_function(*label, |b| {
            b.iter(|| {
                renderer.render(&frame, &overlays, &camera, Some(&hud), &mut pixels).unwrap();
                black_box(pixels.len())
            })
        });
        if *label == "test3_1280x720_fxaa_shadows" {
            let (w, h) = (scenario.render.width, scenario.render.height);
            let rgba = pixels.clone();
            group.bench_function("png_encode_1280x720", |b| {
                b.iter(|| {
                    let mut out = Vec::with_capacity(1 << 20);
                    encode_png(w, h, &rgba, &mut out).unwrap();
                    black_box(out.len())
                })
            });
        }
    }
    group.finish();
}

/// The video encoders on 90 frames (3 s) of Test 3 at 1280x720 rendered
/// once beforehand: one iteration encodes all 90 into an MP4 (the built-in
/// encoder on its thread, ffmpeg where it is on PATH), so the time per
/// frame is the figure divided by 90; real time at 30 frames/s is 3 s.
fn bench_video(c: &mut Criterion) {
    use safecell::output::video::{Encoder, VideoWriter, ffmpeg_available};
    const FRAMES: usize = 90;
    let scenario = Scenario::load(&root().join("scenarios/test3.toml"), &[]).unwrap();
    let mut world = World::from_scenario(&scenario).unwrap();
    for _ in 0..30_000 {
        world.step();
    }
    let mut renderer = renderer_for(&scenario, &world, BackendChoice::Auto).expect("a graphics adapter");
    let camera = safecell::recording::spec::Framing::of(&scenario, world.model()).camera(&scenario.render.cameras[0].1);
    let (w, h, fps) = (scenario.render.width, scenario.render.height, scenario.render.fps);
    let every = (1.0 / (fps * scenario.dt)).round() as usize;
    let mut overlays = OverlayState::default();
    let mut frames = Vec::with_capacity(FRAMES);
    for _ in 0..FRAMES {
        for _ in 0..every {
            world.step();
        }
        let frame = world.frame();
        overlays.push(frame.time, frame.tcp, 6.0);
        let mut pixels = Vec::new();
        renderer.render(&frame, &overlays, &camera, None, &mut pixels).unwrap();
        frames.push(pixels);
    }
    let dir = tempfile::tempdir().unwrap();
    let mut group = c.benchmark_group("video_90_frames_1280x720");
    group.sample_size(10);
    group.measurement_time(std::time::Duration::from_secs(20));
    let mut encoders = vec![("builtin_openh264", Encoder::Builtin)];
    if ffmpeg_available() {
        encoders.push(("ffmpeg_libx264_veryfast", Encoder::Ffmpeg));
    }
    for (label, encoder) in encoders {
        let path = dir.path().join(format!("{label}.mp4"));
        group.bench_function(label, |b| {
            b.iter(|| {
                let mut video = VideoWriter::start(encoder, &path, w, h, fps).unwrap();
                for f in &frames {
                    video.push(f).unwrap();
                }
                black_box(video.finish().unwrap())
            })
        });
        let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        eprintln!("{label}: {bytes} bytes for {FRAMES} frames ({:.2} MB per minute)", bytes as f64 * 20.0 / 1e6);
    }
    group.finish();
}

criterion_group!(benches, bench_frames, bench_video);
criterion_main!(benches);
