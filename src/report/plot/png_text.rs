//! PNG text laid out glyph by glyph with the bundled DejaVu Sans: plotters' own PNG text
//! drops each glyph's side bearing, so a combining mark (the dot of θ̇) lands beside its
//! letter or off the label. Here a mark is centred over the letter before it, just
//! above the letter's ink; everything but text is plotters' bitmap backend.

use ab_glyph::{Font, FontRef, GlyphId, OutlinedGlyph, PxScale, ScaleFont, point};
use plotters::backend::BitMapBackend;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};
use std::sync::OnceLock;

/// The bundled font file (licence in assets/).
pub(crate) const FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");

fn font() -> &'static FontRef<'static> {
    static F: OnceLock<FontRef<'static>> = OnceLock::new();
    // The bundled file is a valid TTF (a test draws with it).
    F.get_or_init(|| FontRef::try_from_slice(FONT).expect("the bundled DejaVu Sans parses"))
}

/// Combining diacritical marks (U+0300–U+036F): drawn over the letter before them.
fn is_mark(c: char) -> bool {
    ('\u{300}'..='\u{36f}').contains(&c)
}

/// Gap between a letter's ink and the mark above it, and the baseline's depth below the
/// top of the layout box, both as fractions of the font size.
const MARK_GAP: f32 = 0.06;
const BASELINE: f32 = 0.64;

/// The outlined glyphs of `text` at `size` with the baseline at y = 0, and its advance
/// width [px].
fn layout(text: &str, size: f32) -> (Vec<OutlinedGlyph>, f32) {
    let f = font().as_scaled(PxScale::from(size));
    let (mut x, mut prev): (f32, Option<GlyphId>) = (0.0, None);
    let mut out: Vec<OutlinedGlyph> = Vec::new();
    let mut last_letter: Option<usize> = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if is_mark(c) {
            let Some(mark) = f.outline_glyph(id.with_scale_and_position(size, point(0.0, 0.0)))
            else {
                continue;
            };
            let m = mark.px_bounds();
            let (cx, top) = match last_letter.map(|k| out[k].px_bounds()) {
                Some(b) => (0.5 * (b.min.x + b.max.x), b.min.y),
                None => (x, -0.7 * size),
            };
            let at = point(
                cx - 0.5 * (m.min.x + m.max.x),
                top - MARK_GAP * size - m.max.y,
            );
            if let Some(g) = f.outline_glyph(id.with_scale_and_position(size, at)) {
                out.push(g);
            }
            continue;
        }
        if let Some(p) = prev {
            x += f.kern(p, id);
        }
        if let Some(g) = f.outline_glyph(id.with_scale_and_position(size, point(x, 0.0))) {
            last_letter = Some(out.len());
            out.push(g);
        } else {
            last_letter = None;
        }
        x += f.h_advance(id);
        prev = Some(id);
    }
    (out, x)
}

/// The layout box plotters places text by: the advance width, and the height plotters'
/// own font code reports (size / 1.24).
fn text_box(text: &str, size: f64) -> (u32, u32) {
    let (_, w) = layout(text, size as f32);
    (w.round() as u32, (size / 1.24) as u32)
}

/// plotters' bitmap backend with the text drawn by [`layout`].
pub(crate) struct PngBackend<'a>(pub(crate) BitMapBackend<'a>);

impl std::fmt::Debug for PngBackend<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PngBackend").finish_non_exhaustive()
    }
}

type Error<'a> = DrawingErrorKind<<BitMapBackend<'a> as DrawingBackend>::ErrorType>;

impl<'a> DrawingBackend for PngBackend<'a> {
    type ErrorType = <BitMapBackend<'a> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), Error<'a>> {
        self.0.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), Error<'a>> {
        self.0.present()
    }

    fn draw_pixel(&mut self, p: BackendCoord, c: BackendColor) -> Result<(), Error<'a>> {
        self.0.draw_pixel(p, c)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), Error<'a>> {
        self.0.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        a: BackendCoord,
        b: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), Error<'a>> {
        self.0.draw_rect(a, b, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), Error<'a>> {
        self.0.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        centre: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), Error<'a>> {
        self.0.draw_circle(centre, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), Error<'a>> {
        self.0.fill_polygon(vert, style)
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), Error<'a>> {
        Ok(text_box(text, style.size()))
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), Error<'a>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let size = style.size();
        let (w, h) = text_box(text, size);
        let (w, h) = (w as i32, h as i32);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -w,
            HPos::Center => -w / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -h / 2,
            VPos::Bottom => -h,
        };
        let baseline = (BASELINE * size as f32).round() as i32;
        let trans = style.transform();
        let (glyphs, _) = layout(text, size as f32);
        let mut pixels = Vec::new();
        for g in &glyphs {
            let b = g.px_bounds();
            let (x0, y0) = (b.min.x as i32, b.min.y as i32);
            g.draw(|x, y, cov| pixels.push((x0 + x as i32, y0 + y as i32, cov)));
        }
        for (x, y, cov) in pixels {
            let (x, y) = trans.transform(x + dx, y + baseline + dy);
            let c = BackendColor {
                alpha: color.alpha * f64::from(cov.min(1.0)),
                rgb: color.rgb,
            };
            self.0.draw_pixel((pos.0 + x, pos.1 + y), c)?;
        }
        Ok(())
    }
}
