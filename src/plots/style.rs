//! The house style of every figure (a run's, a sweep's, the report's):
//! colours, fonts, legends, and tick labels with the decimals their step
//! needs.

use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters_backend::DrawingErrorKind;

use super::DrawResult;

/// A drawing result with its error as text (the PNG and SVG backends fail
/// with different types).
pub(crate) fn e<T, E: std::fmt::Display>(r: Result<T, E>) -> Result<T, String> {
    r.map_err(|e| e.to_string())
}

/// The tick step plotters chooses for a numeric axis over `lo..hi` with its
/// default of at most 10 ticks: the finest of 10^k, 10^k/2, 10^k/5 whose
/// ticks inside the range fit (`compute_f64_key_points` of plotters 0.3).
fn tick_step(lo: f64, hi: f64) -> f64 {
    const MAX: usize = 10;
    let (lo, hi) = (lo.min(hi), hi.max(lo));
    let rem = |a: f64, b: f64| {
        let r = a - (a / b).floor() * b;
        if (r - b).abs() < f64::EPSILON { 0.0 } else { r }
    };
    let mut step = 10f64.powf((hi - lo).log10().floor());
    if 1 + ((hi - lo) / step).floor() as usize > MAX {
        step *= 10.0;
    }
    loop {
        let coarse = step;
        for div in [2.0, 5.0, 10.0] {
            let c = coarse / div;
            let mut left = lo - rem(lo, c);
            if left < lo {
                left += c;
            }
            let right = hi - rem(hi, c);
            if (1.0 + (right - left) / c).round() as usize > MAX {
                return step;
            }
            step = c;
        }
    }
}

/// Tick labels for an axis over `lo..hi`, without "-0.0" and with as many
/// decimals as its tick step needs.
pub(crate) fn tick_formatter(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let span = (hi - lo).abs();
    let decimals =
        if span > 0.0 && span.is_finite() { (-tick_step(lo, hi).log10().floor()).clamp(0.0, 6.0) } else { 1.0 };
    let decimals = decimals as usize;
    move |v: &f64| {
        let s = format!("{v:.decimals$}");
        if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
            s.trim_start_matches('-').to_string()
        } else {
            s
        }
    }
}

/// The range of the finite `values`, padded by 8 % (at least 0.05) each
/// side; `0..1` when there are none.
pub(crate) fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(0.05);
    (lo - pad, hi + pad)
}

/// Blue (the first series).
pub(crate) const BLUE_: RGBColor = RGBColor(31, 119, 180);
/// Orange.
pub(crate) const ORANGE_: RGBColor = RGBColor(255, 127, 14);
/// Green.
pub(crate) const GREEN_: RGBColor = RGBColor(44, 160, 44);
/// Red: limits, contact, Avoid.
pub(crate) const RED_: RGBColor = RGBColor(214, 39, 40);
/// Grey: frames and notes.
pub(crate) const GREY_: RGBColor = RGBColor(110, 110, 110);
/// Purple: ISO/TS 15066 quantities.
pub(crate) const PURPLE_: RGBColor = RGBColor(148, 103, 189);

/// A legend entry drawn as a short thick line of colour `c`.
pub(crate) fn legend_line(c: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3))
}

/// A legend swatch for a dashed curve: two dashes of 9 px with a 6 px gap,
/// as [`DashedLineSeries`] draws it (10 on, 6 off).
pub(crate) struct DashSwatch {
    at: (i32, i32),
    color: RGBColor,
    width: u32,
}

impl<'a> PointCollection<'a, (i32, i32)> for &'a DashSwatch {
    type Point = &'a (i32, i32);
    type IntoIter = std::iter::Once<&'a (i32, i32)>;
    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.at)
    }
}

impl<DB: DrawingBackend> Drawable<DB> for DashSwatch {
    fn draw<I: Iterator<Item = (i32, i32)>>(
        &self,
        mut pos: I,
        backend: &mut DB,
        _: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        if let Some((x, y)) = pos.next() {
            for (a, b) in [(0, 9), (15, 24)] {
                backend.draw_line((x + a, y), (x + b, y), &self.color.stroke_width(self.width))?;
            }
        }
        Ok(())
    }
}

/// A legend entry for a dashed curve of colour `c`, `width` px thick.
pub(crate) fn legend_dashed(c: RGBColor, width: u32) -> impl Fn((i32, i32)) -> DashSwatch {
    move |at| DashSwatch { at, color: c, width }
}

/// The font of a figure's title.
pub(crate) fn title_font() -> (&'static str, u32) {
    ("sans-serif", 26)
}

/// Series colours: no red, which marks limits, contact and Avoid.
pub(crate) const COLORS: [RGBColor; 7] = [
    BLUE_,
    ORANGE_,
    GREEN_,
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// Extra room above the data, as a fraction of its range, for the legend.
pub(crate) const LEGEND_HEADROOM: f64 = 0.28;

/// The legend in the upper right, on a pale box.
pub(crate) fn legend<'a, DB: DrawingBackend + 'a, X: Ranged, Y: Ranged>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
) -> DrawResult {
    e(chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 17))
        .background_style(WHITE.mix(0.85))
        .border_style(GREY_)
        .draw())
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::coord::ranged1d::Ranged;
    use plotters::coord::types::RangedCoordf64;

    #[test]
    fn tick_labels_have_the_decimals_their_step_needs() {
        for (lo, hi, step) in
            [(0.0, 0.76, 0.1), (0.97, 1.15, 0.02), (0.0, 2.8, 0.5), (0.0, 16.0, 2.0), (0.0, 55.0, 10.0)]
        {
            assert!((tick_step(lo, hi) - step).abs() < 1e-12, "{lo}..{hi}: step {}", tick_step(lo, hi));
        }
        assert_eq!(tick_formatter(0.0, 0.76)(&0.3), "0.3");
        assert_eq!(tick_formatter(0.0, 16.0)(&4.0), "4");
        assert_eq!(tick_formatter(0.97, 1.15)(&1.02), "1.02");
        assert_eq!(tick_formatter(-1.0, 1.0)(&-0.0), "0.0");
        // Against plotters' own ticks over many ranges: every label exact
        // (enough decimals), not one decimal more than that, none repeated.
        for lo in [-3.7, -0.05, 0.0, 0.93, 12.0] {
            for k in 0..60 {
                let hi = lo + 0.011 * 1.17f64.powi(k);
                let ticks = RangedCoordf64::from(lo..hi).key_points(10usize);
                let f = tick_formatter(lo, hi);
                let labels: Vec<String> = ticks.iter().map(&f).collect();
                let step = tick_step(lo, hi);
                for (t, l) in ticks.iter().zip(&labels) {
                    let back: f64 = l.parse().unwrap();
                    assert!((back - t).abs() < step * 1e-3, "{lo}..{hi}: {t} labelled {l}");
                }
                let d = labels[0].split_once('.').map_or(0, |(_, frac)| frac.len());
                if d > 0 {
                    let coarser = |v: &f64| format!("{v:.*}", d - 1).parse::<f64>().unwrap();
                    assert!(ticks.iter().any(|t| (coarser(t) - t).abs() > step * 1e-3), "{lo}..{hi}: {labels:?}");
                }
                let mut unique = labels.clone();
                unique.dedup();
                assert_eq!(unique.len(), labels.len(), "{lo}..{hi}: {labels:?}");
            }
        }
    }
}
