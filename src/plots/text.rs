//! Text on bitmaps, laid out right.
//!
//! plotters 0.3.7's `ab_glyph` font places each glyph's bitmap with its
//! left edge at the pen position, dropping the glyph's left side bearing:
//! narrow letters crowd their neighbours and wide gaps open after them
//! ("ti me", "ob ject"). [`GlyphText`] wraps a bitmap backend and draws
//! text itself with ab_glyph, each glyph at the pixel bounds ab_glyph
//! computes for it, from the same embedded fonts plotters was given
//! ([`super::register_fonts`]). The layout box, the anchors, the
//! rotations and the baseline (half the font size below the box's top,
//! as plotters puts it) are plotters' own, so figures laid out against
//! plotters' text measurements are unchanged but for the letters'
//! spacing. Every other drawing call goes to the wrapped backend
//! untouched. SVG output needs none of this: its text is laid out by the
//! viewer.

use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, ScaleFont, point};
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind, FontFamily,
};

/// A drawing backend whose text is drawn with correct glyph placement.
#[derive(Debug)]
pub struct GlyphText<B>(pub B);

/// The embedded font for a plotters family (see [`super::register_fonts`]),
/// parsed once.
fn font_for(family: FontFamily<'_>) -> &'static FontRef<'static> {
    static SANS: OnceLock<FontRef<'static>> = OnceLock::new();
    static MONO: OnceLock<FontRef<'static>> = OnceLock::new();
    let (cell, bytes) = match family {
        FontFamily::Monospace | FontFamily::Name("monospace") => (&MONO, epaint_default_fonts::HACK_REGULAR),
        _ => (&SANS, epaint_default_fonts::UBUNTU_LIGHT),
    };
    // Compiled-in bytes that parse (the tests draw with them).
    cell.get_or_init(|| FontRef::try_from_slice(bytes).expect("the embedded fonts parse"))
}

impl<B: DrawingBackend> DrawingBackend for GlyphText<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.fill_polygon(vert, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.blit_bitmap(pos, size, src)
    }

    fn draw_text<T: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &T,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        // plotters' layout box: its anchors and rotations apply to it.
        let ((min_x, min_y), (max_x, max_y)) =
            style.layout_box(text).map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        let (width, height) = (max_x - min_x, max_y - min_y);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        let trans = style.transform();
        let (w, h) = self.get_size();
        let font = font_for(style.family());
        let scaled = font.as_scaled(style.size() as f32);
        let baseline = style.size() as f32 / 2.0;
        let mut pen = 0.0f32;
        let mut prev = None;
        for c in text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(p) = prev {
                pen += scaled.kern(p, id);
            }
            prev = Some(id);
            let glyph = id.with_scale_and_position(scaled.scale(), point(pen, baseline));
            pen += scaled.h_advance(id);
            let Some(outline) = font.outline_glyph(glyph) else { continue };
            let bounds = outline.px_bounds();
            let (gx, gy) = (bounds.min.x as i32, bounds.min.y as i32);
            let mut pixels = Vec::new();
            outline.draw(|x, y, coverage| pixels.push((gx + x as i32, gy + y as i32, coverage)));
            for (x, y, coverage) in pixels {
                let (x, y) = trans.transform(x + dx - min_x, y + dy - min_y);
                let (x, y) = (pos.0 + x, pos.1 + y);
                if x >= 0 && x < w as i32 && y >= 0 && y < h as i32 {
                    self.0.draw_pixel((x, y), color.mix(f64::from(coverage)))?;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    /// Columns of a rendered line of text (size 30, drawn at (10, 10)) that
    /// hold ink above the baseline.
    fn ink_columns(text: &str, wrap: bool) -> Vec<bool> {
        super::super::register_fonts();
        let (w, h) = (400u32, 60u32);
        let mut rgb = vec![255u8; (w * h * 3) as usize];
        {
            fn draw<DB: DrawingBackend>(root: DrawingArea<DB, plotters::coord::Shift>, text: &str) {
                let style = ("sans-serif", 30).into_font().color(&BLACK);
                root.draw(&Text::new(text.to_string(), (10, 10), style)).ok();
                root.present().ok();
            }
            let bitmap = BitMapBackend::with_buffer(&mut rgb, (w, h));
            if wrap {
                draw(GlyphText(bitmap).into_drawing_area(), text)
            } else {
                draw(bitmap.into_drawing_area(), text)
            }
        }
        // The baseline is half the size below the top of the text's box.
        (0..w as usize).map(|x| (0..25).any(|y| rgb[(y * w as usize + x) * 3] < 128)).collect()
    }

    /// The blank columns between the first two inked runs.
    fn first_gap(ink: &[bool]) -> usize {
        let first = ink.iter().position(|&i| i).unwrap_or(0);
        let end = first + ink[first..].iter().position(|&i| !i).unwrap_or(0);
        ink[end..].iter().position(|&i| i).unwrap_or(0)
    }

    #[test]
    fn letters_keep_their_side_bearings() {
        // After an "l", the font spaces every letter about alike; a glyph
        // drawn without its side bearing moves by it ("j" reaches left
        // below the baseline, so plotters pushes its stem right).
        let gaps: Vec<(&str, usize)> = ["ll", "lj", "li", "lo", "lb", "lp", "lm", "lt", "l("]
            .into_iter()
            .map(|pair| (pair, first_gap(&ink_columns(pair, true))))
            .collect();
        assert!(gaps.iter().all(|(_, g)| (2..=4).contains(g)), "gaps after l: {gaps:?}");
        let theirs = |pair| first_gap(&ink_columns(pair, false));
        assert!(theirs("lj") >= theirs("ll") + 3, "plotters' own spacing is right now: the workaround may go");
    }

    #[test]
    fn text_stays_where_plotters_puts_it() {
        // Same layout box and anchor: the ink starts and ends within a
        // couple of pixels of plotters' own.
        let (ours, theirs) = (ink_columns("d_min (m)", true), ink_columns("d_min (m)", false));
        let span = |ink: &[bool]| (ink.iter().position(|&i| i), ink.iter().rposition(|&i| i));
        let ((a0, a1), (b0, b1)) = (span(&ours), span(&theirs));
        let (a0, a1, b0, b1) = (a0.unwrap_or(0), a1.unwrap_or(0), b0.unwrap_or(0), b1.unwrap_or(0));
        assert!(a0.abs_diff(b0) <= 3 && a1.abs_diff(b1) <= 3, "ours {a0}..{a1}, plotters' {b0}..{b1}");
    }

    #[test]
    fn rotated_text_turns_with_its_box() {
        // A y-axis title: turned a quarter, ink taller than wide, and in
        // the same place as plotters' own.
        super::super::register_fonts();
        let (w, h) = (120u32, 300u32);
        let ink = |wrap: bool| {
            let mut rgb = vec![255u8; (w * h * 3) as usize];
            {
                fn draw<DB: DrawingBackend>(root: DrawingArea<DB, plotters::coord::Shift>) {
                    let style = ("sans-serif", 24).into_font().transform(FontTransform::Rotate270).color(&BLACK);
                    root.draw(&Text::new("runs affected (%)".to_string(), (40, 250), style)).ok();
                    root.present().ok();
                }
                let bitmap = BitMapBackend::with_buffer(&mut rgb, (w, h));
                if wrap { draw(GlyphText(bitmap).into_drawing_area()) } else { draw(bitmap.into_drawing_area()) }
            }
            let dark: Vec<(usize, usize)> =
                (0..(w * h) as usize).filter(|i| rgb[i * 3] < 128).map(|i| (i % w as usize, i / w as usize)).collect();
            let span = |f: fn(&(usize, usize)) -> usize| {
                (dark.iter().map(f).min().unwrap_or(0), dark.iter().map(f).max().unwrap_or(0))
            };
            (span(|p| p.0), span(|p| p.1))
        };
        let (((x0, x1), (y0, y1)), ((px0, px1), (py0, py1))) = (ink(true), ink(false));
        assert!(y1 - y0 > 4 * (x1 - x0), "ink {x0}..{x1} x {y0}..{y1}: not turned");
        for (a, b) in [(x0, px0), (x1, px1), (y0, py0), (y1, py1)] {
            assert!(a.abs_diff(b) <= 3, "ours {x0}..{x1} x {y0}..{y1}, plotters' {px0}..{px1} x {py0}..{py1}");
        }
    }
}
