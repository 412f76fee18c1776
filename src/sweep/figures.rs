//! The plots of a sweep (PNG and SVG, like a run's):
//!
//! | file | content |
//! |---|---|
//! | `min_distance_hist` | histogram of each run's smallest distance, one outline per combination |
//! | `vs_KEY` | for each varied key: collision and SSM violation rates (95 % intervals) and throughput against its values, pooled over the other keys |
//! | `safety_vs_productivity` | each combination's SSM violation and collision rates against its throughput |

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::results::{Outcome, Rate, RunResult, SweepSummary};
use crate::output::OutputError;
use crate::plots::PlotError;
use crate::plots::style::{
    BLUE_, COLORS, LEGEND_HEADROOM, ORANGE_, RED_, e, legend, legend_line, range, tick_formatter, title_font,
};
use crate::plots::{DrawResult, Figure};

/// Most combinations drawn as separate series; beyond, runs are pooled.
const MAX_SERIES: usize = 7;
/// Histogram bins.
const BINS: usize = 30;

/// Draw every sweep figure into `dir` (created if needed).
pub fn write_all(summary: &SweepSummary, rows: &[RunResult], dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    crate::output::create_dir(dir)?;
    remove_stale_versus(dir, summary)?;
    let mut out = crate::plots::save(&Histogram { summary, rows }, dir)?;
    for (k, v) in summary.vary.iter().enumerate() {
        out.extend(crate::plots::save(&VersusKey { summary, key: k, name: file_name(&v.key) }, dir)?);
    }
    out.extend(crate::plots::save(&Tradeoff { summary }, dir)?);
    Ok(out)
}

/// Remove the `vs_KEY.png` / `.svg` of keys this sweep does not vary (an
/// earlier sweep's, into the same folder).
fn remove_stale_versus(dir: &Path, summary: &SweepSummary) -> Result<(), PlotError> {
    let io = |source| OutputError::Io { path: dir.to_path_buf(), source };
    let current: Vec<String> = summary.vary.iter().map(|v| file_name(&v.key)).collect();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let entry = entry.map_err(io)?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(stem) = name.strip_suffix(".png").or_else(|| name.strip_suffix(".svg")) else { continue };
        let ours = stem
            .strip_prefix("vs_")
            .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_'));
        if ours && !current.iter().any(|c| c == stem) {
            std::fs::remove_file(entry.path()).map_err(io)?;
        }
    }
    Ok(())
}

/// `vs_KEY` with each run of other characters as one `_`:
/// `sensor.*.latency` is `vs_sensor_latency`.
fn file_name(key: &str) -> String {
    let mut name = String::from("vs_");
    for c in key.chars() {
        if c.is_ascii_alphanumeric() {
            name.push(c);
        } else if !name.ends_with('_') {
            name.push('_');
        }
    }
    name.trim_end_matches('_').to_string()
}

/// The scenario's name up to its first " - " (titles must fit).
fn short(name: &str) -> &str {
    name.split(" - ").next().unwrap_or(name)
}

/// A combination's label: its value when one key is varied (the figure
/// names the key), else `key=value, ...` with each key's last component.
fn label(summary: &SweepSummary, c: usize) -> String {
    let combo = &summary.combinations[c];
    if combo.values.is_empty() {
        return summary.scenario.clone();
    }
    let text = |v: &serde_json::Value| match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    if combo.values.len() == 1 {
        return combo.values.values().map(text).collect();
    }
    combo
        .values
        .iter()
        .map(|(k, v)| format!("{}={}", k.rsplit('.').next().unwrap_or(k), text(v)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// What the series of a figure stand for: the varied key when there is one.
fn series_title(summary: &SweepSummary) -> String {
    match summary.vary.as_slice() {
        [one] => format!(" by {}", one.key),
        _ => String::new(),
    }
}

struct Histogram<'a> {
    summary: &'a SweepSummary,
    rows: &'a [RunResult],
}

impl Figure for Histogram<'_> {
    fn name(&self) -> &'static str {
        "min_distance_hist"
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        e(root.fill(&WHITE))?;
        let (lo, hi) = range(self.rows.iter().map(|r| r.min_distance_m));
        // From contact (0) when the runs come anywhere near it; otherwise
        // the axis starts at the data, which would fill only its right end.
        let lo = if lo < 0.25 * hi { lo.min(0.0) } else { lo };
        let w = (hi - lo) / BINS as f64;
        let combos = self.summary.combinations.len();
        let groups: Vec<(String, Vec<f64>)> = if combos <= MAX_SERIES {
            (0..combos)
                .map(|c| {
                    let v = self.rows.iter().filter(|r| r.combination == c).map(|r| r.min_distance_m).collect();
                    (label(self.summary, c), v)
                })
                .collect()
        } else {
            vec![("all runs".into(), self.rows.iter().map(|r| r.min_distance_m).collect())]
        };
        let counts: Vec<Vec<u64>> = groups
            .iter()
            .map(|(_, v)| {
                let mut bins = vec![0u64; BINS];
                for x in v {
                    let b = (((x - lo) / w).floor().max(0.0) as usize).min(BINS - 1);
                    bins[b] += 1;
                }
                bins
            })
            .collect();
        let top = counts.iter().flatten().copied().max().unwrap_or(1).max(1) as f64;
        let top = top * (1.0 + LEGEND_HEADROOM);
        let runs: usize = self.rows.len();
        let per = self.summary.runs;
        let runs_text = if combos > 1 && runs as u64 == per * combos as u64 {
            format!("{combos} × {per} runs")
        } else {
            format!("{runs} runs")
        };
        let title = format!(
            "{}: smallest distance per run{} ({runs_text})",
            short(&self.summary.scenario),
            series_title(self.summary)
        );
        let mut chart = e(ChartBuilder::on(root)
            .caption(title, title_font())
            .margin(18)
            .x_label_area_size(48)
            .y_label_area_size(70)
            .build_cartesian_2d(lo..hi, 0.0..top))?;
        let x_fmt = tick_formatter(lo, hi);
        e(chart
            .configure_mesh()
            .x_desc(format!("smallest robot–co-worker distance of the run (m; bins of {:.3} m)", w))
            .y_desc("runs")
            .x_label_formatter(&x_fmt)
            // Counts: whole numbers only, however few the runs.
            .y_labels((top.floor() as usize + 1).min(11))
            .y_label_formatter(&|v: &f64| if (v - v.round()).abs() < 1e-6 { format!("{v:.0}") } else { String::new() })
            .label_style(("sans-serif", 17))
            .axis_desc_style(("sans-serif", 19))
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(205, 205, 205))
            .draw())?;
        if lo < 0.0 {
            e(chart.draw_series(std::iter::once(Rectangle::new([(lo, 0.0), (0.0, top)], RED_.mix(0.12).filled()))))?
                .label("contact (d ≤ 0)")
                .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 24, y + 6)], RED_.mix(0.3).filled()));
        }
        for (g, ((name, _), bins)) in groups.iter().zip(&counts).enumerate() {
            let color = COLORS[g % COLORS.len()];
            let mut pts = vec![(lo, 0.0)];
            for (b, n) in bins.iter().enumerate() {
                let x0 = lo + w * b as f64;
                pts.push((x0, *n as f64));
                pts.push((x0 + w, *n as f64));
            }
            pts.push((hi, 0.0));
            e(chart.draw_series(LineSeries::new(pts, color.stroke_width(2))))?
                .label(name.clone())
                .legend(legend_line(color));
        }
        legend(&mut chart)
    }
}

/// Pooled rates and mean throughput per value of one varied key.
struct Point {
    x: f64,
    collision: Rate,
    ssm: Rate,
    cycles_per_minute: f64,
}

/// The points of one varied key, one per value that any run of this
/// summary has (a shard may hold none of some), and whether its values are
/// numbers.
fn pooled(summary: &SweepSummary, key: usize) -> (Vec<Point>, bool) {
    let v = &summary.vary[key];
    let numeric = v.values.iter().all(|s| s.parse::<f64>().is_ok_and(f64::is_finite));
    let combos = super::plan::combinations(&summary.vary);
    let points = v
        .values
        .iter()
        .enumerate()
        .filter_map(|(i, value)| {
            let mine: Vec<(u64, &Outcome)> = summary
                .combinations
                .iter()
                .zip(&combos)
                .filter(|(_, combo)| combo[key].1 == *value)
                .filter_map(|(c, _)| c.outcome.as_ref().map(|o| (c.runs, o)))
                .collect();
            let runs: u64 = mine.iter().map(|(n, _)| n).sum();
            let count = |f: fn(&Outcome) -> Rate| mine.iter().map(|(_, o)| f(o).count).sum::<u64>();
            Some(Point {
                x: if numeric { value.parse().unwrap_or(i as f64) } else { i as f64 },
                collision: Rate::of(count(|o| o.collision), runs)?,
                ssm: Rate::of(count(|o| o.ssm_violation), runs)?,
                cycles_per_minute: mine.iter().map(|(n, o)| o.cycles_per_minute * *n as f64).sum::<f64>() / runs as f64,
            })
        })
        .collect();
    (points, numeric)
}

struct VersusKey<'a> {
    summary: &'a SweepSummary,
    key: usize,
    name: String,
}

impl Figure for VersusKey<'_> {
    fn name(&self) -> &str {
        &self.name
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        e(root.fill(&WHITE))?;
        let key = &self.summary.vary[self.key].key;
        let (points, numeric) = pooled(self.summary, self.key);
        let values = self.summary.vary[self.key].values.len();
        let (x0, x1) = if numeric { range(points.iter().map(|p| p.x)) } else { (-0.5, values as f64 - 0.5) };
        let title = format!("{}: safety and throughput against {key}", short(&self.summary.scenario));
        let (top, bottom) = root.split_vertically(root.dim_in_pixel().1 / 2 + 20);
        let labels: Vec<String> = self.summary.vary[self.key].values.clone();
        let x_fmt = tick_formatter(x0, x1);
        let fmt_x = move |v: &f64| -> String {
            if numeric {
                x_fmt(v)
            } else {
                let i = v.round();
                if (v - i).abs() < 1e-6 && i >= 0.0 {
                    labels.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            }
        };
        // Safety: rates in %, with their 95 % intervals (from a little
        // below 0, so that markers at 0 % show whole).
        let hi = points.iter().map(|p| p.collision.ci95[1].max(p.ssm.ci95[1])).fold(0.0f64, f64::max) * 100.0;
        let hi = (hi * (1.0 + LEGEND_HEADROOM)).max(1.0);
        let mut chart = e(ChartBuilder::on(&top)
            .caption(title, title_font())
            .margin(14)
            .x_label_area_size(30)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, -hi * 0.03..hi))?;
        e(chart
            .configure_mesh()
            .y_desc("runs affected (%)")
            .x_label_formatter(&fmt_x)
            .x_labels(if numeric { 10 } else { values.max(2) * 2 + 1 })
            .y_label_formatter(&tick_formatter(0.0, hi))
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .light_line_style(RGBColor(235, 235, 235))
            .draw())?;
        // SSM wider and beneath: where both rates are equal (often 0) both
        // stay visible.
        for (name, color, get, line, dot) in [
            ("SSM violation (d_min < S_p)", ORANGE_, (|p: &Point| p.ssm) as fn(&Point) -> Rate, 5, 8),
            ("collision (d_min ≤ 0)", RED_, |p: &Point| p.collision, 2, 4),
        ] {
            let pts: Vec<(f64, f64)> = points.iter().map(|p| (p.x, get(p).rate * 100.0)).collect();
            e(chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(line))))?
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(line)));
            e(chart.draw_series(pts.iter().map(|p| Circle::new(*p, dot, color.filled()))))?;
            e(chart.draw_series(points.iter().map(|p| {
                let r = get(p);
                ErrorBar::new_vertical(
                    p.x,
                    r.ci95[0] * 100.0,
                    r.rate * 100.0,
                    r.ci95[1] * 100.0,
                    color.stroke_width(1),
                    8,
                )
            })))?;
        }
        legend(&mut chart)?;
        // Throughput.
        let cpm_hi = points.iter().map(|p| p.cycles_per_minute).fold(0.0f64, f64::max).max(0.1) * 1.15;
        let mut chart = e(ChartBuilder::on(&bottom)
            .margin(14)
            .x_label_area_size(48)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, 0.0..cpm_hi))?;
        e(chart
            .configure_mesh()
            .x_desc(key.as_str())
            .y_desc("cycles / min")
            .x_label_formatter(&fmt_x)
            .x_labels(if numeric { 10 } else { values.max(2) * 2 + 1 })
            .y_label_formatter(&tick_formatter(0.0, cpm_hi))
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .light_line_style(RGBColor(235, 235, 235))
            .draw())?;
        let pts: Vec<(f64, f64)> = points.iter().map(|p| (p.x, p.cycles_per_minute)).collect();
        e(chart.draw_series(LineSeries::new(pts.clone(), BLUE_.stroke_width(2))))?;
        e(chart.draw_series(pts.iter().map(|p| Circle::new(*p, 5, BLUE_.filled()))))?;
        Ok(())
    }
}

struct Tradeoff<'a> {
    summary: &'a SweepSummary,
}

impl Figure for Tradeoff<'_> {
    fn name(&self) -> &'static str {
        "safety_vs_productivity"
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        e(root.fill(&WHITE))?;
        // The combinations this summary holds runs of, each with its label.
        let combos: Vec<(String, &Outcome)> = (self.summary.combinations.iter().enumerate())
            .filter_map(|(i, c)| c.outcome.as_ref().map(|o| (label(self.summary, i), o)))
            .collect();
        let (x0, x1) = range(combos.iter().map(|(_, c)| c.cycles_per_minute));
        // Room on the right for the labels beside the points, and a span
        // that needs no more than two decimals.
        let pad = ((x1 - x0) * 0.25).max(0.05);
        let (x0, x1) = ((x0 - pad * 0.4).max(0.0), x1 + pad);
        let hi = combos.iter().map(|(_, c)| c.ssm_violation.ci95[1].max(c.collision.ci95[1])).fold(0.0f64, f64::max);
        let hi = (hi * 100.0 * (1.0 + LEGEND_HEADROOM)).max(1.0);
        let title =
            format!("{}: safety against productivity{}", short(&self.summary.scenario), series_title(self.summary));
        // A little below 0, so that markers at 0 % show whole.
        let mut chart = e(ChartBuilder::on(root)
            .caption(title, title_font())
            .margin(18)
            .x_label_area_size(48)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, -hi * 0.03..hi))?;
        e(chart
            .configure_mesh()
            .x_desc("throughput (cycles / min, mean over runs)")
            .y_desc("runs affected (%)")
            .x_label_formatter(&tick_formatter(x0, x1))
            .y_label_formatter(&tick_formatter(0.0, hi))
            .label_style(("sans-serif", 17))
            .axis_desc_style(("sans-serif", 19))
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(205, 205, 205))
            .draw())?;
        // Each combination's name right of its higher point, on a pale box
        // drawn under the markers and error bars, the text over them;
        // names that would overlap are moved apart.
        let mut placed: Vec<(String, [f64; 3])> = Vec::new(); // left, right, centre y
        let (pw, ph) = chart.plotting_area().dim_in_pixel();
        let per_px = ((x1 - x0) / f64::from(pw.max(1)), hi / f64::from(ph.max(1)));
        let (text_h, box_pad) = (20.0 * per_px.1, 4.0 * per_px.0);
        if combos.len() <= 12 {
            let y_of = |c: &Outcome| c.ssm_violation.rate.max(c.collision.rate) * 100.0;
            let mut order: Vec<usize> = (0..combos.len()).collect();
            order.sort_by(|&a, &b| y_of(combos[b].1).total_cmp(&y_of(combos[a].1)));
            for i in order {
                let (text, c) = (combos[i].0.clone(), combos[i].1);
                let left = c.cycles_per_minute + 12.0 * per_px.0;
                // The width as drawn (the 16 px label font).
                let width_px =
                    root.estimate_text_size(&text, &("sans-serif", 16).into_text_style(root)).map_or(0, |(w, _)| w);
                let right = left + f64::from(width_px) * per_px.0;
                let mut y = y_of(c).max(text_h * 0.6);
                while let Some((_, p)) =
                    placed.iter().find(|(_, p)| left < p[1] && p[0] < right && (p[2] - y).abs() < text_h)
                {
                    y = p[2] + text_h;
                }
                placed.push((text, [left, right, y]));
            }
        }
        e(chart.draw_series(placed.iter().map(|(_, [l, r, y])| {
            Rectangle::new([(l - box_pad, y - text_h * 0.5), (r + box_pad, y + text_h * 0.5)], WHITE.mix(0.85).filled())
        })))?;
        // SSM larger and beneath, so that equal rates show both markers.
        for (name, color, get, dot) in [
            ("SSM violation (d_min < S_p)", ORANGE_, (|c: &Outcome| c.ssm_violation) as fn(&_) -> Rate, 9),
            ("collision (d_min ≤ 0)", RED_, |c: &Outcome| c.collision, 5),
        ] {
            e(chart.draw_series(combos.iter().map(|(_, c)| {
                let r = get(c);
                ErrorBar::new_vertical(
                    c.cycles_per_minute,
                    r.ci95[0] * 100.0,
                    r.rate * 100.0,
                    r.ci95[1] * 100.0,
                    color.stroke_width(1),
                    8,
                )
            })))?;
            e(chart.draw_series(
                combos
                    .iter()
                    .map(|(_, c)| Circle::new((c.cycles_per_minute, get(c).rate * 100.0), dot, color.filled())),
            ))?
            .label(name)
            .legend(move |(x, y)| Circle::new((x + 12, y), dot, color.filled()));
        }
        e(chart.draw_series(placed.iter().map(|(text, [l, _, y])| {
            Text::new(
                text.clone(),
                (*l, *y),
                ("sans-serif", 16).into_font().color(&RGBColor(55, 55, 55)).pos(
                    plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Left,
                        plotters::style::text_anchor::VPos::Center,
                    ),
                ),
            )
        })))?;
        legend(&mut chart)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_key_s_file_name_has_one_underscore_per_gap() {
        assert_eq!(super::file_name("controller.d0"), "vs_controller_d0");
        assert_eq!(super::file_name("sensor.*.latency"), "vs_sensor_latency");
        assert_eq!(super::file_name("sensor.0.rate"), "vs_sensor_0_rate");
    }
}
