//! The presentation sections of a scenario, `[render]` and `[output]`:
//! what is drawn and written, never what is simulated (rendering on or off
//! gives the same trace; `output.trace_every` only thins the rows written).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::scenario::render_spec::{BackendSpec, EncoderSpec, OverlaySpec, TraceFormatSpec};

/// A custom camera in `[render.camera.NAME]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraEntry {
    /// Eye position (m).
    pub eye: [f64; 3],
    /// Point looked at (m).
    pub target: [f64; 3],
    /// Vertical field of view (deg). Default 40.
    #[serde(default = "default_fov")]
    pub fov_deg: f64,
    /// Image up direction. Default [0, 0, 1].
    #[serde(default = "default_up")]
    pub up: [f64; 3],
}

fn default_fov() -> f64 {
    40.0
}
fn default_up() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

/// `[render]`: frames and video.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RenderSection {
    /// Image width (px). Default 1280.
    pub width: u32,
    /// Image height (px). Default 720.
    pub height: u32,
    /// Frames per simulated second. Default 30.
    pub fps: f64,
    /// MSAA samples, 1 or 4. Default 1 (anti-aliased by FXAA).
    pub msaa: u32,
    /// FXAA over the single-sample image (with `msaa = 1`; 4× MSAA
    /// anti-aliases by itself). Default true.
    pub fxaa: bool,
    /// Shadow of the key light. Default true.
    pub shadows: bool,
    /// Cameras to render, presets (`iso`, `front`, `side`, `top`) or names
    /// of `[render.camera.NAME]` tables. Default ["iso"].
    pub cameras: Vec<String>,
    /// Custom cameras.
    pub camera: BTreeMap<String, CameraEntry>,
    /// Graphics backend: `auto`, `vulkan` or `gl`. Default `auto`.
    pub backend: BackendSpec,
    /// Overlays.
    pub overlays: OverlaySpec,
}

impl Default for RenderSection {
    fn default() -> Self {
        Self {
            width: 1280,
            height: 720,
            fps: 30.0,
            msaa: 1,
            fxaa: true,
            shadows: true,
            cameras: vec!["iso".to_string()],
            camera: BTreeMap::new(),
            backend: BackendSpec::Auto,
            overlays: OverlaySpec::default(),
        }
    }
}

/// `[output]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSection {
    /// Write every k-th control step to the trace. Default 1.
    pub trace_every: u32,
    /// The trace's format: `csv` (trace.csv) or `parquet`
    /// (trace.parquet). Default csv.
    pub trace_format: TraceFormatSpec,
    /// Encode DIR/CAMERA.mp4 (when rendering). Default true.
    pub video: bool,
    /// The encoder of the videos. Default the built-in one.
    pub encoder: EncoderSpec,
    /// Write DIR/frames/CAMERA/NNNNNN.png (when rendering). Default false.
    pub frames: bool,
}

impl Default for OutputSection {
    fn default() -> Self {
        Self {
            trace_every: 1,
            trace_format: TraceFormatSpec::Csv,
            video: true,
            encoder: EncoderSpec::Builtin,
            frames: false,
        }
    }
}
