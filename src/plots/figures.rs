//! The figures, each drawn once for PNG and once for SVG.
//!
//! Every figure reads the trace only (plus, when available, the joint
//! limits and conveyor outlines from `summary.json`).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::style::{
    BLUE_, COLORS, GREEN_, GREY_, LEGEND_HEADROOM, ORANGE_, PURPLE_, RED_, e, legend, legend_dashed, legend_line,
    range, tick_formatter, title_font,
};
use super::table::TraceTable;
use super::{DrawResult, Figure, PlotContext};
use crate::output::columns as col;

/// The file stems of every figure, for clearing stale ones.
pub const NAMES: [&str; 8] = [
    "tcp_human_x",
    "tcp_human_y",
    "min_distance",
    "tcp_velocity",
    "top_view",
    "states",
    "joint_speeds",
    super::perceived::NAME,
];

/// At most about this many points per series (the figures are for
/// reading, not for every 1 ms sample).
const MAX_POINTS: usize = 4000;

fn bucket(n: usize) -> usize {
    n.div_ceil(MAX_POINTS / 2).max(1)
}

/// The points of one curve, thinned without aliasing: each bucket of
/// samples contributes its minimum and its maximum, in time order, so a
/// chattering signal keeps its envelope instead of turning into a comb.
pub(super) fn series(t: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let k = bucket(t.len());
    if k == 1 {
        return t.iter().zip(y).filter(|(_, y)| y.is_finite()).map(|(a, b)| (*a, *b)).collect();
    }
    let mut out = Vec::with_capacity(2 * t.len() / k + 2);
    for (tc, yc) in t.chunks(k).zip(y.chunks(k)) {
        let finite = || yc.iter().enumerate().filter(|(_, v)| v.is_finite());
        let (Some(lo), Some(hi)) =
            (finite().min_by(|a, b| a.1.total_cmp(b.1)), finite().max_by(|a, b| a.1.total_cmp(b.1)))
        else {
            continue;
        };
        let (first, second) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
        out.push((tc[first.0], *first.1));
        if second.0 != first.0 {
            out.push((tc[second.0], *second.1));
        }
    }
    out
}

/// Line width for a curve of `n` samples: thin when dense, so envelopes
/// do not blot.
pub(super) fn width(n: usize) -> u32 {
    if n > MAX_POINTS { 1 } else { 2 }
}

pub(super) fn time_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    title: &str,
    t: &[f64],
    y: (f64, f64),
    y_label: &str,
) -> Result<
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>,
    String,
> {
    e(root.fill(&WHITE))?;
    let t1 = t.last().copied().unwrap_or(1.0).max(1e-3);
    // Headroom at the top for the legend, so it does not cover the data.
    let top = y.1 + (y.1 - y.0) * LEGEND_HEADROOM;
    let mut chart = e(ChartBuilder::on(root)
        .caption(title, title_font())
        .margin(18)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t1, y.0..top))?;
    let x_fmt = tick_formatter(0.0, t1);
    let y_fmt = tick_formatter(y.0, top);
    e(chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(y_label)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style(("sans-serif", 17))
        .axis_desc_style(("sans-serif", 19))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .draw())?;
    Ok(chart)
}

/// TCP and co-worker along one axis, and their separation (paper Fig. 2
/// for X, Fig. 5 for Y).
#[derive(Debug)]
pub struct AxisSeparation<'a> {
    /// The trace.
    pub table: &'a TraceTable,
    /// Titles.
    pub ctx: &'a PlotContext,
    /// `'x'` or `'y'`.
    pub axis: char,
}

impl Figure for AxisSeparation<'_> {
    fn name(&self) -> &'static str {
        if self.axis == 'x' { "tcp_human_x" } else { "tcp_human_y" }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let a = self.axis;
        let t = self.table.require(col::T)?;
        let tcp = self.table.require(if self.axis == 'x' { col::TCP_X } else { col::TCP_Y })?;
        let hum = self.table.require(if self.axis == 'x' { col::HUMAN_X } else { col::HUMAN_Y })?;
        let diff: Vec<f64> = hum.iter().zip(tcp).map(|(h, p)| h - p).collect();
        let y = range(tcp.iter().chain(hum).chain(&diff).copied());
        let title = format!("{}: {} of the TCP and of the co-worker", self.ctx.title, a.to_uppercase());
        let mut chart = time_chart(root, &title, t, y, &format!("{a} (m)"))?;
        for (data, label, color) in
            [(tcp, format!("TCP {a}"), BLUE_), (hum, format!("co-worker {a} (reference point)"), ORANGE_)]
        {
            e(chart.draw_series(LineSeries::new(series(t, data), color.stroke_width(width(t.len())))))?
                .label(label)
                .legend(legend_line(color));
        }
        // Dashed: where the TCP is at 0 the separation equals the
        // co-worker's coordinate, and both stay visible.
        e(chart.draw_series(DashedLineSeries::new(series(t, &diff), 10, 6, GREEN_.stroke_width(2))))?
            .label(format!("separation: co-worker {a} − TCP {a}"))
            .legend(legend_dashed(GREEN_, 2));
        legend(&mut chart)
    }
}

/// Minimum distance with d0 and the minimum marked (paper Fig. 3).
#[derive(Debug)]
pub struct MinDistance<'a> {
    /// The trace.
    pub table: &'a TraceTable,
    /// Titles.
    pub ctx: &'a PlotContext,
}

impl Figure for MinDistance<'_> {
    fn name(&self) -> &'static str {
        "min_distance"
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let t = self.table.require(col::T)?;
        let d = self.table.require(col::D_MIN)?;
        let d0 = self.table.column(col::D0);
        let sp = self.table.column(col::S_P);
        let (lo, hi) =
            range(d.iter().copied().chain(d0.into_iter().flatten().copied()).chain(sp.into_iter().flatten().copied()));
        let rows_min = d.iter().enumerate().filter(|(_, v)| v.is_finite()).min_by(|a, b| a.1.total_cmp(b.1));
        // The run's own minimum where the summary gives it (every step; the
        // trace may be thinned), else the trace's.
        let min = self.ctx.min_distance.or(rows_min.map(|(i, m)| (*m, t[i])));
        let lo = lo.min(min.map_or(lo, |(m, _)| m));
        let raw_min = min.map_or(f64::INFINITY, |(m, _)| m);
        let title = format!("{}: minimum robot–co-worker distance", self.ctx.title);
        let mut chart = time_chart(root, &title, t, (lo.min(0.0), hi), "distance (m)")?;
        // Shade the contact band only when there was contact.
        if raw_min <= 0.0 {
            e(chart.draw_series(std::iter::once(Rectangle::new(
                [(0.0, lo), (*t.last().unwrap_or(&1.0), 0.0)],
                RED_.mix(0.12).filled(),
            ))))?;
        }
        e(chart.draw_series(LineSeries::new(series(t, d), BLUE_.stroke_width(width(t.len())))))?
            .label("d_min")
            .legend(legend_line(BLUE_));
        if let Some(d0) = d0 {
            e(chart.draw_series(DashedLineSeries::new(series(t, d0), 10, 6, RED_.stroke_width(2))))?
                .label("d0 (repulsion starts)")
                .legend(legend_dashed(RED_, 2));
        }
        if let Some(sp) = self.table.column(col::S_P) {
            e(chart.draw_series(LineSeries::new(series(t, sp), PURPLE_.stroke_width(width(t.len())))))?
                .label("S_p (ISO/TS 15066 protective separation)")
                .legend(legend_line(PURPLE_));
        }
        if let Some((m, at)) = min {
            // The value goes in the legend, so it never sits on a curve.
            let label = match rows_min {
                // Thinned: the closest step is not among the rows drawn.
                Some((_, r)) if *r > m + 1e-9 => format!("minimum {m:.3} m at {at:.1} s (between trace rows)"),
                _ => format!("minimum {m:.3} m at {at:.1} s"),
            };
            e(chart.draw_series(std::iter::once(Circle::new((at, m), 6, BLACK.filled()))))?
                .label(label)
                .legend(|(x, y)| Circle::new((x + 12, y), 6, BLACK.filled()));
        }
        legend(&mut chart)
    }
}

/// TCP velocity: one component and the speed (paper Fig. 4 shows X).
#[derive(Debug)]
pub struct TcpVelocity<'a> {
    /// The trace.
    pub table: &'a TraceTable,
    /// Titles.
    pub ctx: &'a PlotContext,
    /// The component drawn: `'x'`, `'y'` or `'z'` (the co-worker's main
    /// direction of travel).
    pub axis: char,
}

impl Figure for TcpVelocity<'_> {
    fn name(&self) -> &'static str {
        "tcp_velocity"
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let t = self.table.require(col::T)?;
        let c = |n: &str| self.table.require(n);
        let (vx, vy, vz) = (c(col::TCP_VX)?, c(col::TCP_VY)?, c(col::TCP_VZ)?);
        let speed: Vec<f64> = (0..vx.len()).map(|i| (vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]).sqrt()).collect();
        let component = match self.axis {
            'y' => vy,
            'z' => vz,
            _ => vx,
        };
        let y = range(component.iter().chain(&speed).copied());
        let title = format!("{}: TCP velocity", self.ctx.title);
        let mut chart = time_chart(root, &title, t, y, "velocity (m/s)")?;
        let w = width(t.len());
        e(chart.draw_series(LineSeries::new(series(t, component), BLUE_.stroke_width(w))))?
            .label(format!("TCP v_{}", self.axis))
            .legend(legend_line(BLUE_));
        e(chart.draw_series(LineSeries::new(series(t, &speed), ORANGE_.stroke_width(w))))?
            .label("TCP speed |v|")
            .legend(legend_line(ORANGE_));
        legend(&mut chart)
    }
}

/// Top view of the TCP and co-worker paths with the conveyors (paper Fig. 6).
#[derive(Debug)]
pub struct TopView<'a> {
    /// The trace.
    pub table: &'a TraceTable,
    /// Titles and conveyors.
    pub ctx: &'a PlotContext,
}

impl Figure for TopView<'_> {
    fn name(&self) -> &'static str {
        "top_view"
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let c = |n: &str| self.table.require(n);
        let (tx, ty, hx, hy) = (c(col::TCP_X)?, c(col::TCP_Y)?, c(col::HUMAN_X)?, c(col::HUMAN_Y)?);
        let mut xs: Vec<f64> = tx.iter().chain(hx).copied().chain([0.0]).collect();
        let mut ys: Vec<f64> = ty.iter().chain(hy).copied().chain([0.0]).collect();
        for k in &self.ctx.conveyors {
            for p in [k.start, k.end] {
                xs.push(p[0]);
                ys.push(p[1] + k.width / 2.0);
                ys.push(p[1] - k.width / 2.0);
            }
        }
        let (x0, x1) = range(xs.into_iter());
        let (y0, y1) = range(ys.into_iter());
        let build = |x: (f64, f64), y: (f64, f64)| {
            e(root.fill(&WHITE))?;
            e(ChartBuilder::on(root)
                .caption(format!("{}: paths seen from above", self.ctx.title), title_font())
                .margin(18)
                .x_label_area_size(48)
                .y_label_area_size(70)
                .build_cartesian_2d(x.0..x.1, y.0..y.1))
        };
        // Equal scale on both axes: measure the plotting area, then widen
        // whichever range is too short for it.
        let (pw, ph) = build((x0, x1), (y0, y1))?.plotting_area().dim_in_pixel();
        let want = f64::from(pw.max(1)) / f64::from(ph.max(1));
        let (mut x, mut y) = ((x0, x1), (y0, y1));
        let (w, h) = (x1 - x0, y1 - y0);
        if w / h < want {
            let grow = (h * want - w) / 2.0;
            x = (x0 - grow, x1 + grow);
        } else {
            let grow = (w / want - h) / 2.0;
            y = (y0 - grow, y1 + grow);
        }
        let mut chart = build(x, y)?;
        let (fx, fy) = (tick_formatter(x.0, x.1), tick_formatter(y.0, y.1));
        e(chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style(("sans-serif", 17))
            .axis_desc_style(("sans-serif", 19))
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(205, 205, 205))
            .draw())?;
        for (i, k) in self.ctx.conveyors.iter().enumerate() {
            let (dx, dy) = (k.end[0] - k.start[0], k.end[1] - k.start[1]);
            let len = (dx * dx + dy * dy).sqrt().max(1e-9);
            let (nx, ny) = (-dy / len * k.width / 2.0, dx / len * k.width / 2.0);
            let corners = vec![
                (k.start[0] + nx, k.start[1] + ny),
                (k.end[0] + nx, k.end[1] + ny),
                (k.end[0] - nx, k.end[1] - ny),
                (k.start[0] - nx, k.start[1] - ny),
                (k.start[0] + nx, k.start[1] + ny),
            ];
            let s = e(chart.draw_series(std::iter::once(Polygon::new(corners.clone(), GREY_.mix(0.15).filled()))))?;
            if i == 0 {
                s.label("conveyors")
                    .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 24, y + 6)], GREY_.mix(0.3).filled()));
            }
            e(chart.draw_series(std::iter::once(PathElement::new(corners, GREY_.stroke_width(2)))))?;
        }
        let k = bucket(tx.len());
        let path = |xs: &[f64], ys: &[f64]| -> Vec<(f64, f64)> {
            xs.iter()
                .zip(ys)
                .step_by(k)
                .filter(|(a, b)| a.is_finite() && b.is_finite())
                .map(|(a, b)| (*a, *b))
                .collect()
        };
        e(chart.draw_series(LineSeries::new(path(hx, hy), ORANGE_.stroke_width(2))))?
            .label("co-worker (reference point)")
            .legend(legend_line(ORANGE_));
        e(chart.draw_series(LineSeries::new(path(tx, ty), BLUE_.stroke_width(2))))?
            .label("TCP")
            .legend(legend_line(BLUE_));
        e(chart.draw_series(std::iter::once(Circle::new((0.0, 0.0), 7, BLACK.filled()))))?
            .label("robot base")
            .legend(|(x, y)| Circle::new((x + 12, y), 5, BLACK.filled()));
        legend(&mut chart)
    }
}

/// Which task state, when.
#[derive(Debug)]
pub struct StateTimeline<'a> {
    /// The trace.
    pub table: &'a TraceTable,
    /// Titles.
    pub ctx: &'a PlotContext,
}

/// The states in the order they are drawn, top to bottom.
pub const STATES: [&str; 8] = ["home", "to_object", "pick", "to_goal", "place", "to_home", "hold", "avoid"];

impl Figure for StateTimeline<'_> {
    fn name(&self) -> &'static str {
        "states"
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let t = self.table.require(col::T)?;
        let state = self.table.require_text(col::STATE)?;
        let used: Vec<&str> = STATES.iter().copied().filter(|s| state.iter().any(|x| x == s)).collect();
        let rows = used.len().max(1) as f64;
        e(root.fill(&WHITE))?;
        let t1 = t.last().copied().unwrap_or(1.0).max(1e-3);
        let mut chart = e(ChartBuilder::on(root)
            .caption(format!("{}: task state over time", self.ctx.title), title_font())
            .margin(18)
            .x_label_area_size(48)
            .y_label_area_size(110)
            .build_cartesian_2d(0.0..t1, -0.5..rows - 0.5))?;
        let labels = used.clone();
        let x_fmt = tick_formatter(0.0, t1);
        e(chart
            .configure_mesh()
            .x_desc("time (s)")
            .x_label_formatter(&x_fmt)
            .y_labels(used.len().max(1))
            .y_label_formatter(&|v: &f64| {
                let i = v.round();
                if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                    // Row 0 is at the bottom and holds the last state.
                    labels.get(labels.len() - 1 - i as usize).map_or(String::new(), |s| s.replace('_', " "))
                } else {
                    String::new()
                }
            })
            .label_style(("sans-serif", 17))
            .axis_desc_style(("sans-serif", 19))
            .disable_y_mesh()
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(205, 205, 205))
            .draw())?;
        let mut start = 0;
        for i in 1..=state.len() {
            if i == state.len() || state[i] != state[start] {
                if let Some(row) = used.iter().position(|s| *s == state[start]) {
                    // Red is Avoid's alone.
                    let color = if state[start] == "avoid" { RED_ } else { COLORS[row % COLORS.len()] };
                    // The first state on top.
                    let row = used.len() - 1 - row;
                    let end = if i < t.len() { t[i] } else { t1 };
                    e(chart.draw_series(std::iter::once(Rectangle::new(
                        [(t[start], row as f64 - 0.35), (end, row as f64 + 0.35)],
                        color.mix(0.85).filled(),
                    ))))?;
                }
                start = i;
            }
        }
        Ok(())
    }
}

/// Joint speeds against their limits.
#[derive(Debug)]
pub struct JointSpeeds<'a> {
    /// The trace.
    pub table: &'a TraceTable,
    /// Titles and limits.
    pub ctx: &'a PlotContext,
}

impl Figure for JointSpeeds<'_> {
    fn name(&self) -> &'static str {
        "joint_speeds"
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let t = self.table.require(col::T)?;
        let n = self.table.dof();
        let limits = self.ctx.joint_limits.as_ref().filter(|l| l.len() == n);
        let mut all = Vec::new();
        let mut curves = Vec::new();
        for i in 0..n {
            let qd = self.table.require(&col::qd(i + 1))?;
            let y: Vec<f64> = match limits {
                Some(l) => qd.iter().map(|v| 100.0 * v.abs() / l[i]).collect(),
                None => qd.iter().map(|v| v.abs()).collect(),
            };
            all.extend(y.iter().copied());
            curves.push(y);
        }
        let (_, hi) = range(all.into_iter());
        // Zoom on the data; show the 100 % line when it is in reach.
        // Never clip: a speed above its limit is what this figure is for.
        let top = if limits.is_some() { if hi > 60.0 { hi.max(105.0) } else { hi.max(5.0) } } else { hi };
        let (title, label) = match limits {
            Some(_) => (format!("{}: joint speeds as % of their limits", self.ctx.title), "|dq/dt| / limit (%)"),
            None => (format!("{}: joint speeds (limits unknown)", self.ctx.title), "|dq/dt| (rad/s or m/s)"),
        };
        let mut chart = time_chart(root, &title, t, (0.0, top), label)?;
        if limits.is_some() && top >= 100.0 {
            e(chart.draw_series(DashedLineSeries::new(
                vec![(0.0, 100.0), (*t.last().unwrap_or(&1.0), 100.0)],
                10,
                6,
                RED_.stroke_width(2),
            )))?
            .label("limit")
            .legend(legend_dashed(RED_, 2));
        }
        for (i, y) in curves.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            let name = self.ctx.joint_names.get(i).cloned().unwrap_or_else(|| format!("q{}", i + 1));
            e(chart.draw_series(LineSeries::new(series(t, y), color.stroke_width(width(t.len())))))?
                .label(name)
                .legend(legend_line(color));
        }
        legend(&mut chart)
    }
}
