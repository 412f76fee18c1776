//! Validation of `[render]` and `[output]`'s rendering keys, and the
//! cameras they name.

use super::schema::ScenarioFile;
use super::validate::{Checker, fmt_value};
use crate::render::Camera;

/// Rendering as the scenario asks for it.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderSpec {
    /// Size, samples, shadows, overlays.
    pub settings: crate::render::RenderSettings,
    /// Frames per simulated second.
    pub fps: f64,
    /// The cameras to render (`render.cameras`), in order.
    pub cameras: Vec<(String, Camera)>,
    /// Every custom camera of `[render.camera.NAME]`, listed or not.
    pub custom: Vec<(String, Camera)>,
    /// Backend choice.
    pub backend: crate::render::BackendChoice,
    /// Encode a video per camera.
    pub video: bool,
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
                 lower render.fps, or run with --no-render",
                fmt_value(self.fps),
                fmt_value(1.0 / dt)
            )
        })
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
        if crate::render::camera::PRESETS.contains(&name.as_str()) {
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
        let camera = Camera {
            eye: eye.as_vec3(),
            target: target.as_vec3(),
            up: up.as_vec3(),
            fov_y: (e.fov_deg as f32).to_radians(),
        };
        custom.push((name.clone(), camera));
    }
    let mut cameras: Vec<(String, Camera)> = Vec::new();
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
        settings: crate::render::RenderSettings {
            width: r.width,
            height: r.height,
            msaa: r.msaa,
            shadows: r.shadows,
            overlays: r.overlays,
        },
        fps,
        cameras,
        custom,
        backend: r.backend,
        video: file.output.video,
        frames: file.output.frames,
    }
}

fn lookup_camera(custom: &[(String, Camera)], name: &str) -> Option<Camera> {
    custom.iter().find(|(n, _)| n == name).map(|(_, c)| *c).or_else(|| Camera::preset(name))
}

fn camera_names(custom: &[(String, Camera)]) -> String {
    let mut known: Vec<&str> = crate::render::camera::PRESETS.to_vec();
    known.extend(custom.iter().map(|(n, _)| n.as_str()));
    known.join(", ")
}

impl RenderSpec {
    /// A camera by name: a custom one of the scenario, or a preset.
    pub fn camera(&self, name: &str) -> Option<Camera> {
        lookup_camera(&self.custom, name)
    }

    /// The names [`RenderSpec::camera`] accepts.
    pub fn camera_names(&self) -> String {
        camera_names(&self.custom)
    }
}
