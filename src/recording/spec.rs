//! From what the scenario asks of rendering (`scenario::render_spec`) to
//! the renderer's own types, and the render policy: which backend, and
//! whether a run renders at all. The one place where the scenario's plain
//! data meets `render`.

use super::RecordingOptions;
use crate::render::camera::Preset;
use crate::render::scene::Table;
use crate::render::{BackendChoice, Camera, Overlays, RenderSettings};
use crate::scenario::{BackendSpec, CameraPreset, CameraSpec, OverlaySpec, RenderSpec, Scenario, TableSpec};
use crate::sim::Extent;

/// What the presets frame: the cell's extent (`sim::cell_extent`) and the
/// image's aspect (width / height). Built once per run: the extent sweeps
/// the robot's nominal path (well under a second).
#[derive(Debug, Clone)]
pub struct Framing {
    /// The cell's extent.
    pub extent: Extent,
    /// Width / height of the images.
    pub aspect: f32,
}

impl Framing {
    /// The framing of a cell rendered at the scenario's size.
    pub fn of(scenario: &Scenario, model: &crate::sim::CellModel) -> Self {
        Self {
            extent: crate::sim::cell_extent(model),
            aspect: scenario.render.width as f32 / scenario.render.height as f32,
        }
    }

    /// The renderer's camera for a scenario's camera: a preset framed to
    /// the cell, a custom camera as given.
    pub fn camera(&self, spec: &CameraSpec) -> Camera {
        camera(spec, &self.extent, self.aspect)
    }
}

/// The renderer's camera for a scenario's camera: a preset framed to
/// `extent` in an image of `aspect` (width / height), a custom camera as
/// given.
pub fn camera(spec: &CameraSpec, extent: &Extent, aspect: f32) -> Camera {
    match *spec {
        CameraSpec::Preset(p) => Camera::framed(
            match p {
                CameraPreset::Iso => Preset::Iso,
                CameraPreset::Front => Preset::Front,
                CameraPreset::Side => Preset::Side,
                CameraPreset::Top => Preset::Top,
            },
            extent,
            aspect,
        ),
        CameraSpec::Custom { eye, target, up, fov_deg } => Camera {
            eye: eye.as_vec3(),
            target: target.as_vec3(),
            up: up.as_vec3(),
            fov_y: (fov_deg as f32).to_radians(),
        },
    }
}

/// The renderer's overlays.
pub fn overlays(spec: &OverlaySpec) -> Overlays {
    let OverlaySpec { distance, envelope, trail, trajectory, hud, proxies, perception, trail_seconds } = *spec;
    Overlays { distance, envelope, trail, trajectory, hud, proxies, perception, trail_seconds }
}

/// The renderer's settings: size, samples, shadows, overlays.
pub fn settings(spec: &RenderSpec) -> RenderSettings {
    RenderSettings {
        width: spec.width,
        height: spec.height,
        msaa: spec.msaa,
        fxaa: spec.fxaa,
        shadows: spec.shadows,
        overlays: overlays(&spec.overlays),
    }
}

/// The renderer's table.
pub fn table(spec: &TableSpec) -> Table {
    Table { position: spec.position.as_vec2(), size: spec.size.as_vec3(), yaw: (spec.yaw_deg as f32).to_radians() }
}

/// The renderer's tables.
pub fn tables(specs: &[TableSpec]) -> Vec<Table> {
    specs.iter().map(table).collect()
}

/// The backend to render with. Precedence: `chosen` (the caller's, e.g. a
/// command-line option), then the scenario's `render.backend`; `auto`
/// leaves it to `WGPU_BACKEND`, then to the best adapter found.
pub fn backend(chosen: Option<BackendSpec>, scenario: BackendSpec) -> BackendChoice {
    match chosen.unwrap_or(scenario) {
        BackendSpec::Auto => BackendChoice::Auto,
        BackendSpec::Vulkan => BackendChoice::Vulkan,
        BackendSpec::Gl => BackendChoice::Gl,
    }
}

/// What a caller asks of a run's rendering, beyond the scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RenderRequest {
    /// Render at all (a headless run writes the same trace).
    pub render: bool,
    /// Videos on or off, over `output.video`; `None` keeps the scenario's.
    pub video: Option<bool>,
    /// Write PNG frames too, whatever `output.frames` says.
    pub frames: bool,
    /// The backend, over `render.backend`.
    pub backend: Option<BackendSpec>,
}

/// How a run renders: the recording's options, or none, and why not.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordingPlan {
    /// The recording's options; `None` for a headless run.
    pub options: Option<RecordingOptions>,
    /// Why a run asked to render does not (nothing to draw).
    pub note: Option<String>,
}

/// The render policy: whether and how a run of `scenario` renders. Videos
/// as the request or `output.video` says (on by default), frames as
/// `output.frames` or the request says (off by default), the backend by
/// [`backend`]; a run with neither frames nor video draws nothing and says
/// so.
pub fn recording_plan(scenario: &Scenario, request: &RenderRequest) -> RecordingPlan {
    let r = &scenario.render;
    let video = request.video.unwrap_or(r.video);
    let frames = request.frames || r.frames;
    let nothing = request.render && !frames && !video;
    RecordingPlan {
        options: (request.render && !nothing).then(|| RecordingOptions {
            frames,
            video,
            backend: backend(request.backend, r.backend),
        }),
        note: nothing.then(|| {
            "no video and no frames asked for (output.video = false or --no-video, and \
             output.frames = false): nothing to draw, rendering skipped"
                .into()
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_have_their_own_poses() {
        let poses: Vec<Camera> =
            CameraPreset::ALL.iter().map(|p| camera(&CameraSpec::Preset(*p), &Extent::default(), 1.5)).collect();
        for (i, a) in poses.iter().enumerate() {
            assert!(poses[i + 1..].iter().all(|b| a != b), "{} repeats a pose", CameraPreset::ALL[i].name());
        }
    }

    #[test]
    fn the_callers_backend_wins_over_the_scenarios() {
        assert_eq!(backend(Some(BackendSpec::Gl), BackendSpec::Vulkan), BackendChoice::Gl);
        assert_eq!(backend(None, BackendSpec::Vulkan), BackendChoice::Vulkan);
        assert_eq!(backend(None, BackendSpec::Auto), BackendChoice::Auto);
    }
}
