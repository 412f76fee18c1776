//! The report's own pictures: the Test 3 state machine (paper Fig. 7) and
//! contact sheets of rendered frames (like the paper's Fig. 8).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::output::OutputError;
use crate::output::frames::write_png;
use crate::plots::{DrawResult, Figure};

fn e<T, E: std::fmt::Display>(r: Result<T, E>) -> Result<T, String> {
    r.map_err(|e| e.to_string())
}

/// The pick-and-place state machine with its Avoid state.
#[derive(Debug, Clone, PartialEq)]
pub struct StateMachine {
    /// Safety distance that triggers Avoid (m).
    pub safety: f64,
    /// Hysteresis (m).
    pub hysteresis: f64,
    /// Clear time (s).
    pub clear_time: f64,
}

fn arrow<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    from: (i32, i32),
    to: (i32, i32),
    style: ShapeStyle,
    dashed: bool,
) -> DrawResult {
    let (dx, dy) = ((to.0 - from.0) as f64, (to.1 - from.1) as f64);
    let len = (dx * dx + dy * dy).sqrt().max(1.0);
    let (ux, uy) = (dx / len, dy / len);
    if dashed {
        let n = (len / 14.0) as i32;
        for k in (0..n).step_by(2) {
            let a = (from.0 + (ux * 14.0 * k as f64) as i32, from.1 + (uy * 14.0 * k as f64) as i32);
            let b = (from.0 + (ux * 14.0 * (k + 1) as f64) as i32, from.1 + (uy * 14.0 * (k + 1) as f64) as i32);
            e(root.draw(&PathElement::new(vec![a, b], style)))?;
        }
    } else {
        e(root.draw(&PathElement::new(vec![from, to], style)))?;
    }
    let head = |angle: f64| {
        let (s, c) = angle.sin_cos();
        (to.0 - ((ux * c - uy * s) * 14.0) as i32, to.1 - ((uy * c + ux * s) * 14.0) as i32)
    };
    e(root.draw(&Polygon::new(vec![to, head(0.45), head(-0.45)], style.color.filled())))
}

impl Figure for StateMachine {
    fn name(&self) -> &'static str {
        "state_machine"
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        e(root.fill(&WHITE))?;
        let (w, h) = root.dim_in_pixel();
        let (cx, cy) = (w as f64 / 2.0, h as f64 / 2.0 + 12.0);
        let (rx, ry) = (w as f64 * 0.36, h as f64 * 0.33);
        let states = ["1 Home", "2 ToObject", "3 Pick", "4 ToGoal", "5 Place", "6 ToHome"];
        let pos: Vec<(i32, i32)> = (0..6)
            .map(|i| {
                let a = std::f64::consts::PI * (1.0 + i as f64 / 3.0) - std::f64::consts::FRAC_PI_2;
                ((cx + rx * a.cos()) as i32, (cy + ry * a.sin()) as i32)
            })
            .collect();
        let (bw, bh) = (150, 54);
        let blue = RGBColor(31, 119, 180);
        let red = RGBColor(214, 39, 40);
        let text = |s: &str, at: (i32, i32), size: u32, color: &RGBColor| {
            Text::new(
                s.to_string(),
                at,
                ("sans-serif", size).into_font().color(color).pos(Pos::new(HPos::Center, VPos::Center)),
            )
        };
        e(root.draw(&Text::new(
            "Test 3: the cell's state machine (paper Fig. 7)".to_string(),
            ((w / 2) as i32, 26),
            ("sans-serif", 26).into_font().color(&BLACK).pos(Pos::new(HPos::Center, VPos::Center)),
        )))?;
        // Nominal cycle: 1 → 2 → … → 6 → 2. An edge runs between the
        // borders of its two boxes (half sizes `ha`, `hb`), 6 px clear.
        let (aw, ah) = (190, 70);
        let edge = |a: (i32, i32), ha: (i32, i32), b: (i32, i32), hb: (i32, i32)| {
            let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
            let len = (dx * dx + dy * dy).sqrt().max(1.0);
            let (ux, uy) = (dx / len, dy / len);
            let cut = |p: (i32, i32), half: (i32, i32), sign: f64| {
                let t = ((f64::from(half.0) + 6.0) / ux.abs().max(1e-6))
                    .min((f64::from(half.1) + 6.0) / uy.abs().max(1e-6));
                ((p.0 as f64 + sign * ux * t) as i32, (p.1 as f64 + sign * uy * t) as i32)
            };
            (cut(a, ha, 1.0), cut(b, hb, -1.0))
        };
        let state_half = (bw / 2, bh / 2);
        for i in 0..6 {
            let j = if i == 5 { 1 } else { i + 1 };
            let (a, b) = edge(pos[i], state_half, pos[j], state_half);
            arrow(root, a, b, BLACK.stroke_width(2), false)?;
        }
        let centre = (cx as i32, cy as i32);
        for p in &pos {
            let (a, b) = edge(*p, state_half, centre, (aw / 2, ah / 2));
            arrow(root, a, b, red.mix(0.7).stroke_width(2), true)?;
        }
        for (i, p) in pos.iter().enumerate() {
            e(root.draw(&Rectangle::new(
                [(p.0 - bw / 2, p.1 - bh / 2), (p.0 + bw / 2, p.1 + bh / 2)],
                blue.mix(0.15).filled(),
            )))?;
            e(root.draw(&Rectangle::new(
                [(p.0 - bw / 2, p.1 - bh / 2), (p.0 + bw / 2, p.1 + bh / 2)],
                blue.stroke_width(2),
            )))?;
            e(root.draw(&text(states[i], *p, 20, &BLACK)))?;
        }
        e(root.draw(&Rectangle::new(
            [(centre.0 - aw / 2, centre.1 - ah / 2), (centre.0 + aw / 2, centre.1 + ah / 2)],
            red.mix(0.18).filled(),
        )))?;
        e(root.draw(&Rectangle::new(
            [(centre.0 - aw / 2, centre.1 - ah / 2), (centre.0 + aw / 2, centre.1 + ah / 2)],
            red.stroke_width(3),
        )))?;
        e(root.draw(&text("7 Avoid", (centre.0, centre.1 - 10), 22, &BLACK)))?;
        e(root.draw(&text("potential field", (centre.0, centre.1 + 14), 16, &RGBColor(90, 90, 90))))?;
        let note = format!(
            "dashed: from any state to Avoid when d_min < {:.2} m; back to the interrupted state once d_min > {:.2} m for {:.1} s",
            self.safety,
            self.safety + self.hysteresis,
            self.clear_time
        );
        e(root.draw(&Text::new(
            note,
            ((w / 2) as i32, h as i32 - 22),
            ("sans-serif", 17).into_font().color(&RGBColor(60, 60, 60)).pos(Pos::new(HPos::Center, VPos::Center)),
        )))
    }
}

/// One picture of a contact sheet.
#[derive(Debug, Clone, PartialEq)]
pub struct Shot {
    /// The frame file.
    pub frame: PathBuf,
    /// Caption.
    pub caption: String,
}

/// Lay frames out in a grid with captions and write the sheet as PNG.
/// Frames that cannot be read are skipped; returns how many were placed.
pub fn contact_sheet(shots: &[Shot], columns: usize, thumb_width: u32, out: &Path) -> Result<usize, OutputError> {
    crate::plots::register_fonts();
    let images: Vec<(image::RgbImage, &str)> = shots
        .iter()
        .filter_map(|s| image::open(&s.frame).ok().map(|img| (img.to_rgb8(), s.caption.as_str())))
        .collect();
    if images.is_empty() {
        return Ok(0);
    }
    let (fw, fh) = images[0].0.dimensions();
    let tw = thumb_width;
    let th = (u64::from(fh) * u64::from(tw) / u64::from(fw.max(1))) as u32;
    let caption_h = 34;
    let gap = 8;
    let cols = columns.max(1).min(images.len()) as u32;
    let rows = (images.len() as u32).div_ceil(cols);
    let (w, h) = (cols * (tw + gap) + gap, rows * (th + caption_h + gap) + gap);
    let mut sheet = image::RgbImage::from_pixel(w, h, image::Rgb([255, 255, 255]));
    for (i, (img, _)) in images.iter().enumerate() {
        let thumb = image::imageops::resize(img, tw, th, image::imageops::FilterType::Triangle);
        let (x, y) = (gap + (i as u32 % cols) * (tw + gap), gap + (i as u32 / cols) * (th + caption_h + gap));
        image::imageops::overlay(&mut sheet, &thumb, i64::from(x), i64::from(y));
    }
    let mut raw = sheet.into_raw();
    {
        let root = crate::plots::text::GlyphText(BitMapBackend::with_buffer(&mut raw, (w, h))).into_drawing_area();
        for (i, (_, caption)) in images.iter().enumerate() {
            let (x, y) = (gap + (i as u32 % cols) * (tw + gap), gap + (i as u32 / cols) * (th + caption_h + gap));
            let _ = root.draw(&Text::new(
                caption.to_string(),
                ((x + tw / 2) as i32, (y + th + caption_h / 2) as i32),
                ("sans-serif", 18).into_font().color(&BLACK).pos(Pos::new(HPos::Center, VPos::Center)),
            ));
        }
        let _ = root.present();
    }
    let rgba: Vec<u8> = raw.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect();
    write_png(out, w, h, &rgba)?;
    Ok(images.len())
}
