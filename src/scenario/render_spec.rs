//! What a scenario asks of rendering (`[render]`, `[output]`'s rendering
//! keys, `[[cell.tables]]`), as plain data: sizes, cameras by name or by
//! pose, overlays, the backend. `recording` and the viewer turn these into
//! the renderer's own types; the scenario layer knows nothing of the
//! renderer.

use serde::{Deserialize, Serialize};

use super::schema::ScenarioFile;
use super::validate::{Checker, fmt_value};
use crate::math::{DVec2, DVec3};

/// Which encoder writes the videos (`output.encoder`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EncoderSpec {
    /// The built-in H.264 encoder (OpenH264), nothing to install.
    #[default]
    Builtin,
    /// ffmpeg's libx264 on PATH.
    Ffmpeg,
}

/// The trace's file format (`output.trace_format`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TraceFormatSpec {
    /// `trace.csv`.
    #[default]
    Csv,
    /// `trace.parquet` (Apache Parquet, the same columns).
    Parquet,
}

/// Which graphics API to render with (`render.backend`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BackendSpec {
    /// `WGPU_BACKEND` if set, else Vulkan and GL, best adapter first.
    #[default]
    Auto,
    /// Vulkan only.
    Vulkan,
    /// OpenGL/GLES through EGL only.
    Gl,
}

impl BackendSpec {
    /// Every backend, in documentation order.
    pub const ALL: [BackendSpec; 3] = [BackendSpec::Auto, BackendSpec::Vulkan, BackendSpec::Gl];

    /// The name in scenarios and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            BackendSpec::Auto => "auto",
            BackendSpec::Vulkan => "vulkan",
            BackendSpec::Gl => "gl",
        }
    }
}

/// Which overlays to draw (`[render.overlays]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OverlaySpec {
    /// The P_r–P_o segment. Default true.
    pub distance: bool,
    /// The d0 envelope around the co-worker. Default true.
    pub envelope: bool,
    /// The TCP trail. Default true.
    pub trail: bool,
    /// The nominal pick-and-place trajectory. Default true.
    pub trajectory: bool,
    /// The text HUD. Default true.
    pub hud: bool,
    /// The robot's capsule proxies as wire cages. Default false.
    pub proxies: bool,
    /// With sensors: their frusta, the points each kept and the perceived
    /// co-worker. Default true.
    pub perception: bool,
    /// Length of the TCP trail (s, 0–600). Default 6.
    pub trail_seconds: f64,
}

impl Default for OverlaySpec {
    fn default() -> Self {
        Self {
            distance: true,
            envelope: true,
            trail: true,
            trajectory: true,
            hud: true,
            proxies: false,
            perception: true,
            trail_seconds: 6.0,
        }
    }
}

/// The camera presets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraPreset {
    /// Three-quarter view of the whole cell.
    Iso,
    /// Looking along −X at the robot.
    Front,
    /// Looking along +Y.
    Side,
    /// Straight down, X to the right.
    Top,
}

impl CameraPreset {
    /// Every preset, in documentation order.
    pub const ALL: [CameraPreset; 4] = [CameraPreset::Iso, CameraPreset::Front, CameraPreset::Side, CameraPreset::Top];

    /// The name in scenarios and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            CameraPreset::Iso => "iso",
            CameraPreset::Front => "front",
            CameraPreset::Side => "side",
            CameraPreset::Top => "top",
        }
    }

    /// The preset of that name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// A camera: a preset, or a pose of its own (`[render.camera.NAME]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CameraSpec {
    /// A preset.
    Preset(CameraPreset),
    /// A pinhole camera at `eye` looking at `target` (world, m).
    Custom {
        /// Eye position (m).
        eye: DVec3,
        /// Point looked at (m).
        target: DVec3,
        /// Image up direction.
        up: DVec3,
        /// Vertical field of view (deg).
        fov_deg: f64,
    },
}

/// A table or stand (`[[cell.tables]]`): a top of `size` (length, width,
/// height above the floor) centred over `position`, turned by `yaw_deg`
/// about Z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableSpec {
    /// Centre on the floor (m).
    pub position: DVec2,
    /// Length, width, height (m).
    pub size: DVec3,
    /// Rotation about Z (deg).
    pub yaw_deg: f64,
}

/// Rendering as the scenario asks for it.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderSpec {
    /// Image width (px).
    pub width: u32,
    /// Image height (px).
    pub height: u32,
    /// MSAA samples (1 or 4).
    pub msaa: u32,
    /// FXAA over a single-sample image (with `msaa` 1).
    pub fxaa: bool,
    /// Shadow of the key light.
    pub shadows: bool,
    /// Overlays.
    pub overlays: OverlaySpec,
    /// Frames per simulated second.
    pub fps: f64,
    /// The cameras to render (`render.cameras`), in order.
    pub cameras: Vec<(String, CameraSpec)>,
    /// Every custom camera of `[render.camera.NAME]`, listed or not.
    pub custom: Vec<(String, CameraSpec)>,
    /// Backend choice.
    pub backend: BackendSpec,
    /// Encode a video per camera.
    pub video: bool,
    /// The encoder of the videos.
    pub encoder: EncoderSpec,
    /// Write PNG frames.
    pub frames: bool,
}

impl RenderSpec {
    /// Why frames at `fps` cannot be taken from steps of `dt` s (more than
    /// one frame per control step), as `render.fps = V: reason`; checked by
    /// whatever renders a sequence, not when the scenario loads.
    pub fn rate_problem(&self, dt: f64) -> Option<String> {
        (self.fps * dt > 1.0 + 1e-9).then(|| {
            format!(
                "render.fps = {}: must not exceed one frame per control step (1/sim.dt = {}); \
                 lower render.fps, or run without rendering",
                fmt_value(self.fps),
                fmt_value(1.0 / dt)
            )
        })
    }

    /// A camera by name: a custom one of the scenario, or a preset.
    pub fn camera(&self, name: &str) -> Option<CameraSpec> {
        lookup_camera(&self.custom, name)
    }

    /// The names [`RenderSpec::camera`] accepts.
    pub fn camera_names(&self) -> String {
        camera_names(&self.custom)
    }

    /// Every camera name a recording of this scenario may have written: the
    /// presets and the scenario's own.
    pub fn every_camera_name(&self) -> Vec<String> {
        let mut names: Vec<String> = CameraPreset::ALL.iter().map(|p| p.name().to_string()).collect();
        names.extend(self.cameras.iter().chain(&self.custom).map(|(n, _)| n.clone()));
        names
    }
}

pub(crate) fn render(c: &mut Checker, file: &ScenarioFile) -> RenderSpec {
    let r = &file.render;
    for (key, v) in [("render.width", r.width), ("render.height", r.height)] {
        if !(16..=8192).contains(&v) {
            c.issue(key, Some(v.to_string()), "must be between 16 and 8192 pixels");
        }
    }
    if r.msaa != 1 && r.msaa != 4 {
        c.issue("render.msaa", Some(r.msaa.to_string()), "must be 1 or 4 (what every adapter supports)");
    }
    // Its ratio to sim.dt matters only where frames are rendered
    // ([`RenderSpec::rate_problem`]): a headless run or a sweep may step
    // more coarsely than the frame rate.
    let fps = c.positive("render.fps", r.fps);
    if !(0.0..=600.0).contains(&r.overlays.trail_seconds) {
        c.issue(
            "render.overlays.trail_seconds",
            Some(fmt_value(r.overlays.trail_seconds)),
            "must be between 0 and 600",
        );
    }
    // Custom cameras first (all of them, listed or not, so render-frame can use them).
    let mut custom = Vec::new();
    for (name, e) in &r.camera {
        let ckey = format!("render.camera.{name}");
        if CameraPreset::from_name(name).is_some() {
            c.issue(&ckey, None, "has the name of a preset; choose another name");
        }
        if !name.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-') || name.is_empty() {
            c.issue(&ckey, None, "camera names may use letters, digits, '_' and '-' only");
        }
        let eye = c.point3(&format!("{ckey}.eye"), e.eye);
        let target = c.point3(&format!("{ckey}.target"), e.target);
        let up = c.point3(&format!("{ckey}.up"), e.up);
        if (target - eye).length() < 1e-3 {
            c.issue(&format!("{ckey}.target"), None, "must differ from eye");
        } else if up.length() < 1e-6 || (target - eye).normalize().cross(up.normalize()).length() < 1e-3 {
            c.issue(&format!("{ckey}.up"), None, "must not be parallel to the viewing direction");
        }
        if !(1.0..=150.0).contains(&e.fov_deg) {
            c.issue(&format!("{ckey}.fov_deg"), Some(fmt_value(e.fov_deg)), "must be between 1 and 150");
        }
        custom.push((name.clone(), CameraSpec::Custom { eye, target, up, fov_deg: e.fov_deg }));
    }
    let mut cameras: Vec<(String, CameraSpec)> = Vec::new();
    if r.cameras.is_empty() {
        c.issue("render.cameras", Some("[]".into()), "must name at least one camera");
    }
    for (i, name) in r.cameras.iter().enumerate() {
        let key = format!("render.cameras[{i}]");
        if cameras.iter().any(|(n, _)| n == name) {
            c.issue(&key, Some(format!("\"{name}\"")), "is listed twice");
        } else if let Some(camera) = lookup_camera(&custom, name) {
            cameras.push((name.clone(), camera));
        } else {
            c.issue(&key, Some(format!("\"{name}\"")), format!("unknown camera (known: {})", camera_names(&custom)));
        }
    }
    RenderSpec {
        width: r.width,
        height: r.height,
        msaa: r.msaa,
        fxaa: r.fxaa,
        shadows: r.shadows,
        overlays: r.overlays,
        fps,
        cameras,
        custom,
        backend: r.backend,
        video: file.output.video,
        encoder: file.output.encoder,
        frames: file.output.frames,
    }
}

/// `[[cell.tables]]`.
pub(crate) fn tables(c: &mut Checker, file: &ScenarioFile) -> Vec<TableSpec> {
    file.cell
        .tables
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let key = format!("cell.tables[{i}]");
            let position = c.point2(&format!("{key}.position"), t.position);
            for (j, v) in t.size.iter().enumerate() {
                if !(v.is_finite() && (0.05..=10.0).contains(v)) {
                    c.issue(&format!("{key}.size[{j}]"), Some(fmt_value(*v)), "must be between 0.05 and 10 m");
                }
            }
            TableSpec {
                position,
                size: DVec3::from_array(t.size),
                yaw_deg: c.finite(&format!("{key}.yaw_deg"), t.yaw_deg),
            }
        })
        .collect()
}

fn lookup_camera(custom: &[(String, CameraSpec)], name: &str) -> Option<CameraSpec> {
    custom
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, c)| *c)
        .or_else(|| CameraPreset::from_name(name).map(CameraSpec::Preset))
}

fn camera_names(custom: &[(String, CameraSpec)]) -> String {
    let mut known: Vec<&str> = CameraPreset::ALL.iter().map(|p| p.name()).collect();
    known.extend(custom.iter().map(|(n, _)| n.as_str()));
    known.join(", ")
}
