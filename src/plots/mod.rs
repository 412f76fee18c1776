//! Plots of a run, drawn from `trace.csv` alone (plus, when it sits beside
//! the trace, `summary.json` for the joint limits and conveyor outlines):
//! PNG and SVG, with an embedded font so no system font is needed.
//!
//! | file | content | paper |
//! |---|---|---|
//! | `tcp_human_x` | X of the TCP, of the co-worker's reference point, their difference | Fig. 2 |
//! | `min_distance` | d_min with d0 and the minimum marked | Fig. 3 |
//! | `tcp_velocity` | TCP v_x and speed | Fig. 4 |
//! | `tcp_human_y` | the Y analogue of `tcp_human_x` | Fig. 5 |
//! | `top_view` | TCP and co-worker paths from above, conveyors outlined | Fig. 6 |
//! | `states` | task state over time | — |
//! | `joint_speeds` | joint speeds against their limits | — |
//!
//! `tcp_human_x` / `_y` are drawn when the co-worker moves at least 0.3 m
//! along that axis; the others always.

pub mod figures;
pub mod perceived;
pub(crate) mod style;
pub mod table;
pub mod text;

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::prelude::*;

use crate::output::OutputError;
use crate::output::atomic::write_atomic;
use crate::output::frames::write_png_rgb;
use crate::sim::{ConveyorOutline, Summary};
pub use table::{MissingColumn, PLOT_ROWS, TraceTable};

/// Plotting failures.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// The trace could not be read.
    #[error("{path}: cannot read trace: {source}", path = path.display())]
    Read {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The trace is not in safecell's format.
    #[error("{path}: {reason}", path = path.display())]
    Trace {
        /// File.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Drawing failed.
    #[error("{figure}: cannot draw: {message}")]
    Draw {
        /// Figure name.
        figure: String,
        /// Why.
        message: String,
    },
    /// Writing failed.
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl crate::error::Kind for PlotError {
    fn kind(&self) -> crate::error::ErrorKind {
        use crate::error::ErrorKind;
        match self {
            PlotError::Read { .. } | PlotError::Trace { .. } => ErrorKind::Input,
            PlotError::Draw { .. } => ErrorKind::Output,
            PlotError::Output(e) => e.kind(),
        }
    }
}

/// What the figures need besides the trace.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlotContext {
    /// Title prefix (the scenario name).
    pub title: String,
    /// Joint speed limits, when known.
    pub joint_limits: Option<Vec<f64>>,
    /// Joint names.
    pub joint_names: Vec<String>,
    /// Conveyor outlines.
    pub conveyors: Vec<ConveyorOutline>,
    /// The run's minimum distance (m) and its time (s), over every control
    /// step (the summary's): a thinned trace (`output.trace_every`) may
    /// miss the step it happened at.
    pub min_distance: Option<(f64, f64)>,
}

impl PlotContext {
    /// The context a summary provides.
    pub fn from_summary(s: &Summary) -> Self {
        Self {
            title: s.scenario.clone(),
            joint_limits: Some(s.joint_speed_limits.clone()),
            joint_names: s.joint_names.clone(),
            conveyors: s.conveyors.clone(),
            min_distance: Some((s.min_distance_m, s.min_distance_time_s))
                .filter(|(d, t)| d.is_finite() && t.is_finite()),
        }
    }
}

/// Figure size (px).
pub const SIZE: (u32, u32) = (1100, 620);

/// Register the embedded fonts with plotters (once).
pub(crate) fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The fonts are compiled in; registering them cannot fail for these bytes.
        for style in [FontStyle::Normal, FontStyle::Bold, FontStyle::Italic, FontStyle::Oblique] {
            let _ = plotters::style::register_font("sans-serif", style, epaint_default_fonts::UBUNTU_LIGHT);
            let _ = plotters::style::register_font("monospace", style, epaint_default_fonts::HACK_REGULAR);
        }
    });
}

/// Drawing failures come from two backends; both become strings.
pub type DrawResult = Result<(), String>;

/// A figure that can draw on any backend (once for PNG, once for SVG).
pub trait Figure {
    /// File stem, e.g. `min_distance`.
    fn name(&self) -> &str;
    /// Draw onto `root`.
    fn draw<DB: plotters::prelude::DrawingBackend>(
        &self,
        root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    ) -> DrawResult;
}

/// Draw one figure as `dir/NAME.png` and `dir/NAME.svg`.
pub fn save<F: Figure + Sync>(figure: &F, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    register_fonts();
    let draw_err = |message: String| PlotError::Draw { figure: figure.name().to_string(), message };
    let (w, h) = SIZE;
    // The two drawings are independent: make them side by side.
    let (png, svg) = rayon::join(
        || -> Result<PathBuf, PlotError> {
            let mut rgb = vec![255u8; (w * h * 3) as usize];
            {
                let root = text::GlyphText(BitMapBackend::with_buffer(&mut rgb, (w, h))).into_drawing_area();
                figure.draw(&root).map_err(draw_err)?;
                root.present().map_err(|e| draw_err(e.to_string()))?;
            }
            let png = dir.join(format!("{}.png", figure.name()));
            write_png_rgb(&png, w, h, &rgb)?;
            Ok(png)
        },
        || -> Result<PathBuf, PlotError> {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
                figure.draw(&root).map_err(draw_err)?;
                root.present().map_err(|e| draw_err(e.to_string()))?;
            }
            let svg_path = dir.join(format!("{}.svg", figure.name()));
            write_atomic(&svg_path, svg.as_bytes())?;
            Ok(svg_path)
        },
    );
    Ok(vec![png?, svg?])
}

fn spread(values: &[f64]) -> f64 {
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(*v), hi.max(*v)));
    if hi >= lo { hi - lo } else { 0.0 }
}

/// Draw every figure that applies to the trace into `dir` (created if
/// needed). Returns the files written.
pub fn write_plots(table: &TraceTable, ctx: &PlotContext, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    crate::output::create_dir(dir)?;
    // A figure that does not apply this time must not survive from an
    // earlier run; other files in the folder are left alone.
    for name in figures::NAMES {
        for ext in ["png", "svg"] {
            let path = dir.join(format!("{name}.{ext}"));
            match std::fs::remove_file(&path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(OutputError::Io { path, source: e }.into());
                }
                _ => {}
            }
        }
    }
    let mut out = Vec::new();
    use crate::output::columns as col;
    let spread_of = |column: &str| table.column(column).map_or(0.0, spread);
    let moves = |column: &str| spread_of(column) >= 0.3;
    // The velocity component along the co-worker's main direction of travel.
    let axis = if spread_of(col::HUMAN_Y) > spread_of(col::HUMAN_X) { 'y' } else { 'x' };
    if moves(col::HUMAN_X) {
        out.extend(save(&figures::AxisSeparation { table, ctx, axis: 'x' }, dir)?);
    }
    out.extend(save(&figures::MinDistance { table, ctx }, dir)?);
    out.extend(save(&figures::TcpVelocity { table, ctx, axis }, dir)?);
    if moves(col::HUMAN_Y) {
        out.extend(save(&figures::AxisSeparation { table, ctx, axis: 'y' }, dir)?);
    }
    out.extend(save(&figures::TopView { table, ctx }, dir)?);
    out.extend(save(&figures::StateTimeline { table, ctx }, dir)?);
    out.extend(save(&figures::JointSpeeds { table, ctx }, dir)?);
    if table.column(col::D_MIN_TRUE).is_some() {
        out.extend(save(&perceived::Perception { table, ctx }, dir)?);
    }
    Ok(out)
}

/// Redraw the plots of a trace file. `summary.json` beside it, when there,
/// supplies the title, joint limits and conveyors.
pub fn plot_trace(trace: &Path, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let table = TraceTable::read_at_most(trace, table::PLOT_ROWS)?;
    let summary_path = trace.with_file_name("summary.json");
    let ctx = std::fs::read_to_string(&summary_path)
        .ok()
        .and_then(|text| serde_json::from_str::<Summary>(&text).ok())
        .map(|s| PlotContext::from_summary(&s))
        .unwrap_or_else(|| PlotContext {
            title: trace
                .parent()
                .and_then(|p| p.file_name())
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            ..Default::default()
        });
    write_plots(&table, &ctx, dir)
}
