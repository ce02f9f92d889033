//! Text of the plots in an embedded font (DejaVu Sans), so no system font is
//! needed: a drawing backend wrapper that measures text with the font and,
//! for bitmaps, rasterizes it (anti-aliased, on the baseline, rotated for the
//! Y axis title). An SVG keeps its `<text>` elements and only gets better
//! measurements.
//!
//! Kept over plotters' own text, which plotters 0.3.7 draws worse: without a
//! font feature (as built here) it panics on any bitmap text (see the test
//! below) and guesses text widths for SVG; with its `ab_glyph` feature it
//! draws only after `plotters::style::register_font` has filled a global
//! registry (until then every chart of every plotters user in the build fails
//! with `FontUnavailable`), snaps each glyph to whole pixels (uneven letter
//! spacing), sets the baseline half the font size below the top of the text's
//! box (so text rises about 0.4 of its size above where it is anchored), and
//! measures text otherwise, which would move every label of today's plots.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// DejaVu Sans 2.37 (Bitstream Vera licence, see `font/LICENSE`).
static FONT: &[u8] = include_bytes!("font/DejaVuSans.ttf");

/// The embedded font (`None` only if the file were corrupt).
fn font() -> Option<FontRef<'static>> {
    FontRef::try_from_slice(FONT).ok()
}

/// A backend whose text is measured (and, if `rasterize`, drawn) with the embedded font.
pub struct WithFont<B> {
    inner: B,
    font: Option<FontRef<'static>>,
    rasterize: bool,
}

impl<B> WithFont<B> {
    /// Wraps `inner`; `rasterize` for pixel backends, not for SVG.
    pub fn new(inner: B, rasterize: bool) -> Self {
        Self {
            inner,
            font: font(),
            rasterize,
        }
    }
}

/// Width and height of `text` at `size` px, and the ascent.
fn measure(font: &FontRef<'static>, text: &str, size: f64) -> (f32, f32, f32) {
    let f = font.as_scaled(PxScale::from(size as f32));
    let mut width = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            width += f.kern(p, id);
        }
        width += f.h_advance(id);
        prev = Some(id);
    }
    (width, f.ascent() - f.descent(), f.ascent())
}

impl<B: DrawingBackend> DrawingBackend for WithFont<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_path(path, style)
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        match &self.font {
            Some(font) => {
                let (w, h, _) = measure(font, text, style.size());
                Ok((w.ceil() as u32, h.ceil() as u32))
            }
            None => self.inner.estimate_text_size(text, style),
        }
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let (Some(font), true) = (self.font.clone(), self.rasterize) else {
            return self.inner.draw_text(text, style, pos);
        };
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let size = style.size();
        let (width, height, ascent) = measure(&font, text, size);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0.0,
            HPos::Right => -width,
            HPos::Center => -width / 2.0,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0.0,
            VPos::Center => -height / 2.0,
            VPos::Bottom => -height,
        };
        let transform = style.transform();
        let (w, h) = self.get_size();
        let scale = PxScale::from(size as f32);
        let scaled = font.as_scaled(scale);
        let mut caret = 0.0;
        let mut prev = None;
        let mut pixels: Vec<(i32, i32, f32)> = Vec::new();
        for c in text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(p) = prev {
                caret += scaled.kern(p, id);
            }
            prev = Some(id);
            let glyph = id.with_scale_and_position(scale, point(caret, ascent));
            caret += scaled.h_advance(id);
            if let Some(outline) = font.outline_glyph(glyph) {
                let b = outline.px_bounds();
                outline.draw(|gx, gy, coverage| {
                    pixels.push((
                        (b.min.x + gx as f32 + dx).round() as i32,
                        (b.min.y + gy as f32 + dy).round() as i32,
                        coverage,
                    ));
                });
            }
        }
        for (x, y, coverage) in pixels {
            if coverage <= 0.0 {
                continue;
            }
            let (x, y) = transform.transform(x, y);
            let (x, y) = (pos.0 + x, pos.1 + y);
            if x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h {
                let c = BackendColor {
                    alpha: color.alpha * f64::from(coverage.min(1.0)),
                    rgb: color.rgb,
                };
                self.inner.draw_pixel((x, y), c)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    const SIZE: (u32, u32) = (80, 24);

    /// Draws `text` into a white bitmap, through [`WithFont`] or not.
    fn draw(text: &str, with_font: bool) -> Vec<u8> {
        let mut pixels = vec![255u8; (SIZE.0 * SIZE.1 * 3) as usize];
        let style = ("sans-serif", 16).into_font().color(&BLACK);
        let backend = BitMapBackend::with_buffer(&mut pixels, SIZE);
        if with_font {
            let root = WithFont::new(backend, true).into_drawing_area();
            root.draw_text(text, &style, (2, 2)).unwrap();
            root.present().unwrap();
        } else {
            let root = backend.into_drawing_area();
            root.draw_text(text, &style, (2, 2)).unwrap();
            root.present().unwrap();
        }
        pixels
    }

    #[test]
    fn plotters_alone_cannot_draw_bitmap_text_and_with_the_font_it_is_drawn() {
        // plotters without a font feature panics ("unable to draw text"):
        // the PNG plots have text only through this file.
        let alone = std::panic::catch_unwind(|| draw("Ty 1.5", false));
        assert!(alone.is_err(), "plotters drew text by itself");
        let drawn = draw("Ty 1.5", true);
        let dark = drawn.chunks(3).filter(|p| p[0] < 128).count();
        assert!(dark > 20, "{dark} dark pixels");
    }
}
