//! Rendering a run: frames chosen by integer step counts, drawn from every
//! camera, written as PNG sequences by worker threads and, where ffmpeg
//! exists, streamed into one MP4 per camera.
//!
//! A [`Recording`] is a frame sink: it reads frames and never feeds back
//! into the simulation, so a rendered run and a `--no-render` run produce
//! the same trace.

mod lanes;
pub mod spec;

use std::path::{Path, PathBuf};

use crate::control::TaskState;
use crate::output::OutputError;
use crate::output::frames::{PngPool, write_png};
use crate::output::video::{Encoder, VideoWriter, ffmpeg_available};
use crate::render::{self, Camera, Gpu, HudText, OverlayState, RenderError, Renderer, SceneStatic};
use crate::scenario::{EncoderSpec, Scenario};
use crate::sim::{Frame, World};

/// Why a recording failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecordingError {
    /// The GPU side.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// Files.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The frame rate asks for more than one frame per control step
    /// ([`crate::scenario::RenderSpec::rate_problem`]).
    #[error("{path}: {reason}", path = path.display())]
    Rate {
        /// The scenario file.
        path: std::path::PathBuf,
        /// Key, value and reason.
        reason: String,
    },
}

impl crate::error::Kind for RecordingError {
    fn kind(&self) -> crate::error::ErrorKind {
        match self {
            RecordingError::Render(e) => e.kind(),
            RecordingError::Output(e) => e.kind(),
            RecordingError::Rate { .. } => crate::error::ErrorKind::Input,
        }
    }

    fn remedy(&self) -> Option<crate::error::Remedy> {
        match self {
            RecordingError::Render(e) => e.remedy(),
            RecordingError::Rate { .. } => Some(crate::error::Remedy::RunWithoutRendering),
            RecordingError::Output(_) => None,
        }
    }
}

/// Which simulation steps become frames: frame `n` is step
/// `round(n / (fps · dt))`. Frames are chosen by step index, never by
/// comparing float times, and are evenly spaced to within one step whatever
/// fps and dt are (at 30 fps and 1 ms: steps 0, 33, 67, 100, …).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameSchedule {
    steps_per_frame: f64,
    next: u64,
}

impl FrameSchedule {
    /// A schedule for `fps` frames per simulated second at step `dt`.
    pub fn new(fps: f64, dt: f64) -> Self {
        Self { steps_per_frame: 1.0 / (fps * dt), next: 0 }
    }

    /// The step of frame `n`.
    pub fn step_of(&self, n: u64) -> u64 {
        (n as f64 * self.steps_per_frame).round() as u64
    }

    /// Frames among steps `0..steps`.
    pub fn frames_in(&self, steps: u64) -> u64 {
        let mut n = (steps as f64 / self.steps_per_frame).floor() as u64;
        while self.step_of(n) < steps {
            n += 1;
        }
        while n > 0 && self.step_of(n - 1) >= steps {
            n -= 1;
        }
        n
    }

    /// Whether `step` is the next frame; advances when it is.
    pub fn take(&mut self, step: u64) -> bool {
        if step == self.step_of(self.next) {
            self.next += 1;
            true
        } else {
            false
        }
    }
}

/// One camera's outputs.
#[derive(Debug)]
struct CameraOutput {
    name: String,
    camera: Camera,
    frames_dir: Option<PathBuf>,
    video: Option<VideoWriter>,
}

/// What the caller asked for beyond the scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RecordingOptions {
    /// Write PNG frames.
    pub frames: bool,
    /// Encode videos.
    pub video: bool,
    /// Backend override.
    pub backend: render::BackendChoice,
}

/// What a recording produced.
#[derive(Debug, Clone)]
pub struct RecordingOutcome {
    /// Frames rendered (per camera).
    pub frames: u64,
    /// Cameras, in order.
    pub cameras: Vec<String>,
    /// Frame folders written.
    pub frame_dirs: Vec<PathBuf>,
    /// Videos written.
    pub videos: Vec<PathBuf>,
    /// The adapter that rendered.
    pub adapter: String,
}

/// A frame sink that renders.
#[derive(Debug)]
pub struct Recording {
    lanes: lanes::Lanes,
    adapter: String,
    size: (u32, u32),
    outputs: Vec<CameraOutput>,
    pngs: Option<PngPool>,
    overlays: OverlayState,
    schedule: FrameSchedule,
    /// Frames handed to the lanes.
    frames: u64,
    /// Frames back from the lanes and written, in order.
    written: u64,
    title: String,
    d0: f64,
    trail_seconds: f64,
    pick_and_place: bool,
}

/// Open the GPU and build the renderer for a world.
pub fn renderer_for(
    scenario: &Scenario,
    world: &World,
    backend: render::BackendChoice,
) -> Result<Renderer, RenderError> {
    renderer_with(scenario, world, Gpu::new(backend)?)
}

/// Build the renderer for a world on an already opened GPU.
pub fn renderer_with(scenario: &Scenario, world: &World, gpu: Gpu) -> Result<Renderer, RenderError> {
    let (scene, meshes) = SceneStatic::for_cell(world.model(), world.params().d0, &spec::tables(&scenario.tables));
    Renderer::new(gpu, scene, &meshes, spec::settings(&scenario.render))
}

fn hud_text(title: &str, camera: &str, frame: &Frame<'_>, d0: f64, pick_and_place: bool) -> HudText {
    HudText {
        title: title.to_string(),
        time: frame.time,
        state: frame.state.name(),
        avoiding: frame.state == TaskState::Avoid,
        d_min: frame.proximity.distance,
        d0,
        nearest: (frame.bodies.len() > 1).then_some(frame.truth.coworker + 1),
        f_rep: frame.terms.f_rep,
        ssm: Some((frame.ssm.s_p, frame.ssm.margin)),
        cycles: pick_and_place.then_some(frame.cycles),
        sensed: crate::render::hud::HudSensed::of(frame),
        camera: camera.to_string(),
    }
}

impl Recording {
    /// Set up the renderer, the frame folders and the videos. Returns the
    /// recording and any notes for the user (e.g. ffmpeg missing).
    pub fn new(
        scenario: &Scenario,
        world: &World,
        out_dir: &Path,
        options: RecordingOptions,
    ) -> Result<(Self, Vec<String>), RecordingError> {
        if let Some(reason) = scenario.render.rate_problem(scenario.dt) {
            return Err(RecordingError::Rate { path: scenario.path.clone(), reason });
        }
        let renderer = renderer_for(scenario, world, options.backend)?;
        let adapter = render::gpu::describe(renderer.adapter());
        let size = (renderer.settings().width, renderer.settings().height);
        // A software Vulkan rasteriser leaves a core idle between its
        // parallel stretches: a second renderer on a device of its own
        // fills them (lanes.rs). GL stays with one context; a GPU needs no
        // help.
        let info = renderer.adapter();
        let lanes = if info.device_type == wgpu::DeviceType::Cpu && info.backend == wgpu::Backend::Vulkan {
            vec![renderer, renderer_for(scenario, world, options.backend)?]
        } else {
            vec![renderer]
        };
        let lanes = lanes::Lanes::new(lanes)?;
        let mut notes = Vec::new();
        let spec = &scenario.render;
        let video = options.video;
        let encoder = match spec.encoder {
            EncoderSpec::Builtin => Encoder::Builtin,
            EncoderSpec::Ffmpeg if ffmpeg_available() => Encoder::Ffmpeg,
            EncoderSpec::Ffmpeg => {
                if video {
                    notes.push(
                        "output.encoder = \"ffmpeg\" but ffmpeg is not on PATH: the built-in encoder writes the \
                         videos (`apt-get install ffmpeg` to use it)"
                            .to_string(),
                    );
                }
                Encoder::Builtin
            }
        };
        let (w, h) = (spec.width, spec.height);
        if video && (w % 2 == 1 || h % 2 == 1) {
            notes.push(format!(
                "video: {w}x{h} is cropped to {}x{} (H.264 in 4:2:0 needs even sizes); the PNG frames are not",
                w & !1,
                h & !1
            ));
        }
        let frames = options.frames;
        clear_earlier_renders(out_dir, spec)?;
        let mut outputs = Vec::new();
        let framing = self::spec::Framing::of(scenario, world.model());
        for (name, camera) in &spec.cameras {
            let frames_dir = if frames {
                let dir = out_dir.join("frames").join(name);
                crate::output::create_dir(&dir)?;
                Some(dir)
            } else {
                None
            };
            let video = if video {
                let path = out_dir.join(format!("{name}.mp4"));
                Some(VideoWriter::start(encoder, &path, spec.width, spec.height, spec.fps)?)
            } else {
                None
            };
            outputs.push(CameraOutput { name: name.clone(), camera: framing.camera(camera), frames_dir, video });
        }
        let pngs = frames.then(|| PngPool::new(2, 4));
        Ok((
            Self {
                lanes,
                adapter,
                size,
                outputs,
                pngs,
                overlays: OverlayState::default(),
                schedule: FrameSchedule::new(spec.fps, scenario.dt),
                frames: 0,
                written: 0,
                title: scenario.name.clone(),
                d0: world.params().d0,
                trail_seconds: spec.overlays.trail_seconds,
                pick_and_place: world.model().task().pick_place_config().is_some(),
            },
            notes,
        ))
    }

    /// Frames this recording will render for a run of `steps` steps (per camera).
    pub fn frames_for(&self, steps: u64) -> u64 {
        self.schedule.frames_in(steps)
    }

    /// The adapter.
    pub fn adapter(&self) -> String {
        self.adapter.clone()
    }

    /// Frames rendered so far (per camera; the last one or two may still
    /// be on their way to disk).
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Render the frame if its step is due. Returns whether it rendered.
    /// The frame is drawn on a render lane while the simulation goes on;
    /// it reaches the files when that lane takes its next frame, or at
    /// [`Recording::finish`].
    pub fn record(&mut self, frame: &Frame<'_>) -> Result<bool, RecordingError> {
        if !self.schedule.take(frame.step) {
            return Ok(false);
        }
        self.overlays.push(frame.time, frame.tcp, self.trail_seconds);
        // Each view's pixels go into a buffer of the output that will take
        // them in `write` (the PNG pool, else the video encoder) once it is
        // done with it: no allocation per frame.
        let pngs = self.pngs.as_ref();
        let views = self
            .outputs
            .iter_mut()
            .map(|o| {
                let text = hud_text(&self.title, &o.name, frame, self.d0, self.pick_and_place);
                let buffer = match (&o.frames_dir, pngs, o.video.as_mut()) {
                    (Some(_), Some(pool), _) => pool.buffer(),
                    (_, _, Some(video)) => video.spare().unwrap_or_default(),
                    (_, _, None) => Vec::new(),
                };
                (o.camera, text, buffer)
            })
            .collect();
        let job = lanes::Job { frame: frame.to_owned_frame(), overlays: self.overlays.clone(), views };
        self.frames += 1;
        if let Some(done) = self.lanes.submit(job) {
            self.write(done?)?;
        }
        Ok(true)
    }

    /// Send one drawn frame (every camera's pixels) to its outputs.
    fn write(&mut self, pixels: Vec<Vec<u8>>) -> Result<(), RecordingError> {
        let (w, h) = self.size;
        for (out, px) in self.outputs.iter_mut().zip(pixels) {
            match (&out.frames_dir, self.pngs.as_mut(), out.video.as_mut()) {
                (Some(dir), Some(pool), video) => {
                    if let Some(v) = video {
                        v.push(&px)?;
                    }
                    pool.submit(dir.join(format!("{:06}.png", self.written)), w, h, px)?;
                }
                (_, _, Some(v)) => v.push_owned(px)?,
                (_, _, None) => {}
            }
        }
        self.written += 1;
        Ok(())
    }

    /// Wait for the encoders and publish the videos.
    pub fn finish(mut self) -> Result<RecordingOutcome, RecordingError> {
        for done in self.lanes.drain() {
            self.write(done?)?;
        }
        let adapter = self.adapter();
        if let Some(pool) = self.pngs {
            pool.finish()?;
        }
        let mut videos = Vec::new();
        let mut frame_dirs = Vec::new();
        let mut cameras = Vec::new();
        for out in self.outputs {
            cameras.push(out.name);
            if let Some(dir) = out.frames_dir {
                frame_dirs.push(dir);
            }
            if let Some(v) = out.video {
                videos.push(v.finish()?);
            }
        }
        Ok(RecordingOutcome { frames: self.frames, cameras, frame_dirs, videos, adapter })
    }
}

/// Simulate up to time `t` and render one frame from `camera` into `out`
/// (PNG, written atomically). The trail shows the last seconds as sampled
/// by the video schedule, so the image matches the video's frame.
pub fn render_frame(
    scenario: &Scenario,
    t: f64,
    camera_name: &str,
    out: &Path,
    gpu: impl FnOnce() -> Result<Gpu, RenderError>,
) -> Result<String, RenderFrameError> {
    render_frames(scenario, camera_name, &[(t, out.to_path_buf())], gpu)
}

/// [`render_frames`] on the adapter `backend` chooses.
pub fn render_frames_on(
    scenario: &Scenario,
    camera_name: &str,
    shots: &[(f64, PathBuf)],
    backend: render::BackendChoice,
) -> Result<String, RenderFrameError> {
    render_frames(scenario, camera_name, shots, || Gpu::new(backend))
}

/// [`render_frame`] at several times in one simulation pass: each
/// `(t, out)` is rendered as `render_frame` would render it (the frames a
/// report shows, without writing every frame of the run). Times may come
/// in any order; every time is checked before anything is simulated.
pub fn render_frames(
    scenario: &Scenario,
    camera_name: &str,
    shots: &[(f64, PathBuf)],
    gpu: impl FnOnce() -> Result<Gpu, RenderError>,
) -> Result<String, RenderFrameError> {
    let camera = scenario.render.camera(camera_name).ok_or_else(|| RenderFrameError::UnknownCamera {
        name: camera_name.to_string(),
        known: scenario.render.camera_names(),
    })?;
    let last = (scenario.steps - 1) as f64 * scenario.dt;
    let mut targets = Vec::with_capacity(shots.len());
    for (t, out) in shots {
        let rounded = (t / scenario.dt).round();
        if t.is_nan() || *t < 0.0 || rounded > (scenario.steps - 1) as f64 {
            return Err(RenderFrameError::TimeOutOfRange { time: *t, last });
        }
        targets.push((rounded as u64, out.as_path()));
    }
    targets.sort_by_key(|(step, _)| *step);
    if let Some(reason) = scenario.render.rate_problem(scenario.dt) {
        return Err(RenderFrameError::Rate { path: scenario.path.clone(), reason });
    }
    let mut world = World::from_scenario(scenario)?;
    let camera = spec::Framing::of(scenario, world.model()).camera(&camera);
    let mut renderer = renderer_with(scenario, &world, gpu()?)?;
    let mut schedule = FrameSchedule::new(scenario.render.fps, scenario.dt);
    let mut overlays = OverlayState::default();
    let trail = scenario.render.overlays.trail_seconds;
    let pick_and_place = world.model().task().pick_place_config().is_some();
    let (w, h) = (renderer.settings().width, renderer.settings().height);
    let mut pixels = Vec::new();
    let mut next = targets.iter().peekable();
    while let Some(&&(target_step, _)) = next.peek() {
        world.step();
        let f = world.frame();
        let due = schedule.take(f.step);
        if f.step != target_step {
            if due {
                overlays.push(f.time, f.tcp, trail);
            }
            continue;
        }
        // The target's frame: its trail ends at it (a later target's trail
        // holds it as the frame it is).
        let mut with_target = overlays.clone();
        with_target.push(f.time, f.tcp, trail);
        let text = hud_text(&scenario.name, camera_name, &f, world.params().d0, pick_and_place);
        renderer.render(&f, &with_target, &camera, Some(&text), &mut pixels)?;
        while let Some((_, out)) = next.next_if(|(s, _)| *s == target_step) {
            if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
                crate::output::create_dir(dir)?;
            }
            write_png(out, w, h, &pixels)?;
        }
        if due {
            overlays = with_target;
        }
    }
    Ok(render::gpu::describe(renderer.adapter()))
}

/// Why `render-frame` failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderFrameError {
    /// The camera name is not a preset or a scenario camera.
    #[error("unknown camera \"{name}\" (known: {known})")]
    UnknownCamera {
        /// Requested.
        name: String,
        /// Available.
        known: String,
    },
    /// The time lies outside the run.
    #[error("time {time} s: must be within the run, 0 <= t <= {last} s (the last control step)")]
    TimeOutOfRange {
        /// Requested time (s).
        time: f64,
        /// Time of the last step (s).
        last: f64,
    },
    /// The world could not be built.
    #[error(transparent)]
    Sim(#[from] crate::sim::SimError),
    /// Rendering failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// Writing failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The frame rate asks for more than one frame per control step (the
    /// trail follows the frames a recording would take).
    #[error("{path}: {reason}", path = path.display())]
    Rate {
        /// The scenario file.
        path: std::path::PathBuf,
        /// Key, value and reason.
        reason: String,
    },
}

impl crate::error::Kind for RenderFrameError {
    fn kind(&self) -> crate::error::ErrorKind {
        use crate::error::ErrorKind;
        match self {
            RenderFrameError::UnknownCamera { .. } | RenderFrameError::TimeOutOfRange { .. } => ErrorKind::Usage,
            RenderFrameError::Sim(e) => e.kind(),
            RenderFrameError::Render(e) => e.kind(),
            RenderFrameError::Output(e) => e.kind(),
            RenderFrameError::Rate { .. } => ErrorKind::Input,
        }
    }
}

/// Remove what earlier recordings left in `out_dir`, so that its frames
/// and videos all come from this run: the numbered frames of every camera
/// folder under `frames/` (emptied folders go too), and the `CAMERA.mp4` of
/// every camera named there, in the scenario or as a preset. Anything else
/// (files of other names, folders with other files) is left alone.
fn clear_earlier_renders(out_dir: &Path, spec: &crate::scenario::RenderSpec) -> Result<(), OutputError> {
    let mut names = spec.every_camera_name();
    let frames = out_dir.join("frames");
    if frames.is_dir() {
        let io = |source| OutputError::Io { path: frames.clone(), source };
        for entry in std::fs::read_dir(&frames).map_err(io)? {
            let path = entry.map_err(io)?.path();
            if path.is_dir() {
                clear_frames(&path)?;
                // Fails (and stays) where other files remain.
                let _ = std::fs::remove_dir(&path);
                names.extend(path.file_name().map(|n| n.to_string_lossy().into_owned()));
            }
        }
    }
    for name in names {
        let video = out_dir.join(format!("{name}.mp4"));
        if video.is_file() {
            std::fs::remove_file(&video).map_err(|source| OutputError::Io { path: video.clone(), source })?;
        }
    }
    Ok(())
}

/// Remove the frames of an earlier run (`NNNNNN.png` and unfinished
/// temporaries) from a frame folder, so it never mixes two runs. Other
/// files are left alone.
fn clear_frames(dir: &Path) -> Result<(), OutputError> {
    let io = |source| OutputError::Io { path: dir.to_path_buf(), source };
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let entry = entry.map_err(io)?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let numbered = name.len() == 10 && name.ends_with(".png") && name[..6].bytes().all(|b| b.is_ascii_digit());
        let partial = name.starts_with('.') && name.ends_with(".partial");
        if numbered || partial {
            std::fs::remove_file(entry.path()).map_err(io)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thirty_fps_at_one_millisecond() {
        let mut s = FrameSchedule::new(30.0, 0.001);
        let frames: Vec<u64> = (0..200).filter(|k| s.take(*k)).collect();
        assert_eq!(frames, [0, 33, 67, 100, 133, 167]);
        let s = FrameSchedule::new(30.0, 0.001);
        assert_eq!(s.frames_in(60_000), 1800);
        assert_eq!(s.frames_in(1), 1);
        assert_eq!(s.frames_in(34), 2);
    }
}
