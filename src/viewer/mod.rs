//! `safecell view`: the cell live in a window (winit), drawn by the same
//! renderer as the offscreen frames, with an egui interface for tuning the
//! controller, dragging the co-worker and scrubbing back through time.
//!
//! * [`app`]: the window, the surface and the frame loop.
//! * [`ui`]: the panels; they emit [`Command`](crate::session::Command)s
//!   and never touch the world.
//! * [`capture`]: screenshots (3-D view alone, and the whole window).
//! * [`orbit`]: the orbit camera and picking a floor point under the mouse.
//!
//! Data flow: wall time → [`Session::advance`](crate::session::Session::advance)
//! (fixed steps) → frame → renderer (into a texture) → egui → window. UI
//! actions go back only as commands, applied between steps.

pub mod app;
pub mod capture;
pub mod orbit;
pub mod ui;

use std::path::PathBuf;

use crate::output::OutputError;
use crate::render::{BackendChoice, RenderError};
use crate::scenario::Scenario;
use crate::sim::SimError;

/// Why the viewer could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ViewerError {
    /// No window system to open a window on.
    #[error(
        "no display: {reason}. The viewer needs a window system (an X11 or Wayland session, with DISPLAY or \
         WAYLAND_DISPLAY set). Without one, run the scenario headless with `safecell run SCENARIO` (trace, \
         frames, video, plots), or give the viewer a virtual display: `xvfb-run -a safecell view SCENARIO`"
    )]
    NoDisplay {
        /// What the window system said.
        reason: String,
    },
    /// The window could not be created or the event loop failed.
    #[error("window: {0}")]
    Window(String),
    /// The GPU side.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The simulation could not start.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A screenshot could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl crate::error::Kind for ViewerError {
    fn kind(&self) -> crate::error::ErrorKind {
        use crate::error::ErrorKind;
        match self {
            ViewerError::NoDisplay { .. } | ViewerError::Window(_) => ErrorKind::Environment,
            ViewerError::Render(e) => e.kind(),
            ViewerError::Sim(e) => e.kind(),
            ViewerError::Output(e) => e.kind(),
        }
    }
}

/// How to run the viewer.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewOptions {
    /// Graphics backend.
    pub backend: BackendChoice,
    /// Close after this many displayed frames (for scripted runs and tests).
    pub exit_after_frames: Option<u64>,
    /// On exit, write the window to this PNG, and the 3-D view alone
    /// beside it as `STEM_3d.png`.
    pub screenshot: Option<PathBuf>,
    /// Where the screenshot key writes.
    pub out_dir: PathBuf,
    /// Initial window size (logical px).
    pub size: (u32, u32),
}

/// What a viewer session did.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewOutcome {
    /// Frames displayed.
    pub frames: u64,
    /// Simulated time reached (s).
    pub time: f64,
    /// Screenshots written.
    pub screenshots: Vec<PathBuf>,
    /// The adapter that rendered.
    pub adapter: String,
}

/// Whether the environment names a display at all (checked first, so the
/// common headless case gets a clear message without touching winit).
pub fn display_available() -> bool {
    let set = |k: &str| std::env::var_os(k).is_some_and(|v| !v.is_empty());
    cfg!(not(target_os = "linux")) || set("DISPLAY") || set("WAYLAND_DISPLAY") || set("WAYLAND_SOCKET")
}

/// Open the window and run until it is closed (or `exit_after_frames`).
pub fn run(scenario: Scenario, options: ViewOptions) -> Result<ViewOutcome, ViewerError> {
    if !display_available() {
        return Err(ViewerError::NoDisplay { reason: "neither DISPLAY nor WAYLAND_DISPLAY is set".into() });
    }
    app::run(scenario, options)
}
