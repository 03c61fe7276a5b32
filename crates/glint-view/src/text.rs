//! Text in 8x8 pixel glyphs (font8x8's public-domain IBM PC font) drawn straight into a
//! `0x00RRGGBB` frame, so the overlay needs no font file and no text engine.

use font8x8::legacy::BASIC_LEGACY;

/// Glyph side in pixels.
pub const GLYPH: usize = 8;
/// Distance between text lines in pixels.
pub const LINE: usize = 10;

/// A `0x00RRGGBB` pixel buffer of `width` x `height`, row-major.
pub struct Canvas<'a> {
    pub pixels: &'a mut [u32],
    pub width: usize,
    pub height: usize,
}

/// `0x00RRGGBB` from 8-bit channels.
pub const fn rgb(r: u8, g: u8, b: u8) -> u32 {
    (r as u32) << 16 | (g as u32) << 8 | b as u32
}

impl Canvas<'_> {
    /// Draws `text` with its top-left at `(x, y)`; what falls outside is cut off.
    /// Characters the font lacks show as `?`.
    pub fn text(&mut self, x: i32, y: i32, text: &str, color: u32) {
        // i64 so positions near the i32 limits cannot overflow.
        let (w, h) = (self.width as i64, self.height as i64);
        for (i, c) in text.chars().enumerate() {
            // The ASCII table; anything else shows as `?`.
            let glyph = BASIC_LEGACY[if c.is_ascii() { c as usize } else { b'?' as usize }];
            let gx = x as i64 + (i * GLYPH) as i64;
            if gx >= w {
                break;
            }
            for (row, bits) in glyph.iter().enumerate() {
                let py = y as i64 + row as i64;
                if py < 0 || py >= h {
                    continue;
                }
                for col in 0..GLYPH {
                    let px = gx + col as i64;
                    // Bit 0 is the leftmost pixel of the row.
                    if bits >> col & 1 == 1 && px >= 0 && px < w {
                        self.pixels[py as usize * self.width + px as usize] = color;
                    }
                }
            }
        }
    }

    /// Sets the pixel at `(x, y)`, if it is inside.
    pub fn fill(&mut self, x: i32, y: i32, color: u32) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            self.pixels[y as usize * self.width + x as usize] = color;
        }
    }

    /// Darkens the rectangle to `1 - amount` of its brightness, so text over a busy
    /// image stays readable.
    pub fn shade(&mut self, x: i32, y: i32, w: i32, h: i32, amount: f32) {
        let keep = ((1.0 - amount.clamp(0.0, 1.0)) * 256.0) as u32;
        let (x0, y0) = (x.max(0) as usize, y.max(0) as usize);
        let x1 = (x.saturating_add(w).max(0) as usize).min(self.width);
        let y1 = (y.saturating_add(h).max(0) as usize).min(self.height);
        for row in y0..y1 {
            for p in &mut self.pixels[row * self.width + x0.min(x1)..row * self.width + x1] {
                let c = *p;
                let r = ((c >> 16 & 0xff) * keep) >> 8;
                let g = ((c >> 8 & 0xff) * keep) >> 8;
                let b = ((c & 0xff) * keep) >> 8;
                *p = r << 16 | g << 8 | b;
            }
        }
    }

    /// Lines of text on a shaded panel starting at `(x, y)`, one colour each.
    pub fn panel(&mut self, x: i32, y: i32, lines: &[(String, u32)]) {
        if lines.is_empty() {
            return;
        }
        let cols = lines.iter().map(|(l, _)| l.chars().count()).max().unwrap_or(0);
        let w = (cols * GLYPH + 8) as i32;
        let h = (lines.len() * LINE + 6) as i32;
        self.shade(x, y, w, h, 0.65);
        for (i, (line, color)) in lines.iter().enumerate() {
            self.text(x + 4, y + 4 + (i * LINE) as i32, line, *color);
        }
    }
}

/// Splits `text` into lines of at most `cols` characters, at spaces where it can.
pub fn wrap(text: &str, cols: usize) -> Vec<String> {
    let cols = cols.max(1);
    let mut lines = Vec::new();
    for paragraph in text.lines() {
        let mut line = String::new();
        for word in paragraph.split(' ') {
            let mut word = word.to_owned();
            loop {
                let len = line.chars().count();
                let wlen = word.chars().count();
                if len + usize::from(len > 0) + wlen <= cols {
                    if len > 0 {
                        line.push(' ');
                    }
                    line.push_str(&word);
                    break;
                }
                if len > 0 {
                    lines.push(std::mem::take(&mut line));
                    continue;
                }
                // A word longer than a line is cut.
                let head: String = word.chars().take(cols).collect();
                word = word.chars().skip(cols).collect();
                lines.push(head);
            }
        }
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glyphs_land_where_asked_and_clip_at_the_edges() {
        let mut pixels = vec![0u32; 32 * 16];
        let mut c = Canvas { pixels: &mut pixels, width: 32, height: 16 };
        c.text(0, 0, "I", 0xffffff);
        // font8x8's I: rows 0..6 lit in the middle columns, row 7 empty.
        let lit: Vec<(usize, usize)> =
            (0..16 * 32).filter(|&i| pixels[i] != 0).map(|i| (i % 32, i / 32)).collect();
        assert!(!lit.is_empty());
        assert!(lit.iter().all(|&(x, y)| x < 8 && y < 8), "{lit:?}");
        let mut c = Canvas { pixels: &mut pixels, width: 32, height: 16 };
        // Far off every edge, and characters outside the font: no panic.
        c.text(-100, -100, "abc", 1);
        c.text(30, 14, "\u{1F600}WW", 1);
        c.text(i32::MAX - 4, 0, "x", 1);
        c.shade(-5, -5, i32::MAX, 100, 0.5);
        c.panel(20, 10, &[("hello".into(), 1)]);
    }

    #[test]
    fn wrapping_keeps_words_whole_and_cuts_only_overlong_ones() {
        assert_eq!(
            wrap("scene.toml:14: objects[2].radius must be > 0", 20),
            ["scene.toml:14:", "objects[2].radius", "must be > 0"]
        );
        assert_eq!(wrap("abcdefghij", 4), ["abcd", "efgh", "ij"]);
        assert!(wrap("x\ny", 10).len() == 2);
    }
}
