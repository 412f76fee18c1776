//! The perception figure (cells with sensors): the distance the controller
//! acted on (to the perceived co-worker) against the true one, and the age
//! of the newest observation, over time.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::figures::{series, time_chart, width};
use super::style::{BLUE_, GREY_, ORANGE_, RED_, e, legend, legend_dashed, legend_line, range};
use super::table::TraceTable;
use super::{DrawResult, Figure, PlotContext};
use crate::output::columns as col;

/// The file stem of the figure.
pub const NAME: &str = "perception";

/// Perceived against true d_min (top) and observation age (bottom).
#[derive(Debug)]
pub struct Perception<'a> {
    /// The trace (with the perception columns).
    pub table: &'a TraceTable,
    /// Titles.
    pub ctx: &'a PlotContext,
}

impl Figure for Perception<'_> {
    fn name(&self) -> &'static str {
        NAME
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let t = self.table.require(col::T)?;
        let perceived = self.table.require(col::D_MIN)?;
        let truth = self.table.require(col::D_MIN_TRUE)?;
        let age = self.table.require(col::OBS_AGE)?;
        let (top, bottom) = root.split_vertically(root.dim_in_pixel().1 * 62 / 100);
        let (lo, hi) = range(perceived.iter().chain(truth).copied());
        let title = format!("{}: perceived and true minimum distance", self.ctx.title);
        let mut chart = time_chart(&top, &title, t, (lo.min(0.0), hi), "distance (m)")?;
        e(chart.draw_series(LineSeries::new(series(t, truth), BLUE_.stroke_width(width(t.len())))))?
            .label("d_min_true (to the true body: safety is judged on it)")
            .legend(legend_line(BLUE_));
        e(chart.draw_series(LineSeries::new(series(t, perceived), ORANGE_.stroke_width(width(t.len())))))?
            .label("d_min (to the perceived co-worker: the controller acts on it)")
            .legend(legend_line(ORANGE_));
        if let Some(d0) = self.table.column(col::D0) {
            e(chart.draw_series(DashedLineSeries::new(series(t, d0), 10, 6, RED_.stroke_width(2))))?
                .label("d0")
                .legend(legend_dashed(RED_, 2));
        }
        legend(&mut chart)?;
        let ms: Vec<f64> = age.iter().map(|a| a * 1000.0).collect();
        let (_, hi) = range(ms.iter().copied().filter(|v| v.is_finite()).chain([0.0, 1.0]));
        let mut chart = time_chart(&bottom, "age of the newest observation", t, (0.0, hi), "age (ms)")?;
        e(chart.draw_series(LineSeries::new(series(t, &ms), GREY_.stroke_width(1))))?
            .label("now − capture of the newest observation fused (saws from the latency to latency + 1/rate)")
            .legend(legend_line(GREY_));
        legend(&mut chart)
    }
}
