//! Anti-aliased lines and dots written straight into an opaque RGBA8 pixel buffer.
//!
//! The 2D view draws hundreds of rays per frame. tiny-skia blends an anti-aliased
//! hairline through its raster pipeline a pixel or two at a time, about 40 us for a line
//! across the view (4.6 ms for the default scene's 2D view, against a 1 ms goal); this
//! coverage-based line (Wu's algorithm generalised to any width) does the same in about
//! a microsecond. tiny-skia still draws the few circle outlines.

use glam::Vec2;

/// An opaque RGBA8 image, row-major (tiny-skia's `Pixmap::data_mut`).
pub struct Target<'a> {
    pub data: &'a mut [u8],
    pub width: usize,
    pub height: usize,
}

impl Target<'_> {
    /// Blends `rgb` over the pixel at `(x, y)` with coverage `a` in [0, 1].
    #[inline]
    fn blend(&mut self, x: i64, y: i64, rgb: [u8; 3], a: f32) {
        // Coverage in 1/256ths: below one step nothing shows.
        let a = (a.min(1.0) * 256.0) as i32;
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 || a <= 0 {
            return;
        }
        let i = (y as usize * self.width + x as usize) * 4;
        for (d, s) in self.data[i..i + 3].iter_mut().zip(rgb) {
            let v = *d as i32;
            *d = (v + (((s as i32 - v) * a + 128) >> 8)) as u8;
        }
    }

    /// A line from `a` to `b`, `width` pixels wide, with `alpha` opacity; `dash` gives
    /// (on, off) lengths in pixels for a dashed line.
    pub fn line(
        &mut self,
        a: Vec2,
        b: Vec2,
        width: f32,
        rgb: [u8; 3],
        alpha: f32,
        dash: Option<(f32, f32)>,
    ) {
        if !(a.is_finite() && b.is_finite()) {
            return;
        }
        let d = b - a;
        let len = d.length();
        // Callers clip to the view first; a line too long for f32 is not worth drawing.
        if !(1e-6..1e18).contains(&len) {
            return;
        }
        // Step along the major axis one pixel at a time; `minor(t)` is the line's
        // position across it. A line `width` wide covers `width / cos` across the axis.
        let steep = d.y.abs() > d.x.abs();
        let (a, b) = if steep { (Vec2::new(a.y, a.x), Vec2::new(b.y, b.x)) } else { (a, b) };
        let (a, b) = if a.x > b.x { (b, a) } else { (a, b) };
        let d = b - a;
        let slope = d.y / d.x;
        let cos = d.x / len;
        let half = 0.5 * width / cos;
        // Length along the line per step of the major axis, for the dash pattern.
        let per_step = len / d.x;
        // Pixel centres at x + 0.5 whose centre lies within [a.x, b.x].
        let x0 = (a.x - 0.5).ceil() as i64;
        let x1 = (b.x - 0.5).floor() as i64;
        let (limit, across) =
            if steep { (self.height, self.width) } else { (self.width, self.height) };
        let (limit, across) = (limit as i64, across as i64);
        for x in x0.max(0)..=x1.min(limit - 1) {
            let cx = x as f32 + 0.5;
            if let Some((on, off)) = dash
                && ((cx - a.x) * per_step) % (on + off) >= on
            {
                continue;
            }
            let c = a.y + (cx - a.x) * slope;
            let (lo, hi) = (c - half, c + half);
            for y in (lo.floor() as i64).max(0)..=(hi.floor() as i64).min(across - 1) {
                // Coverage: how much of the pixel's span [y, y + 1] the line covers.
                let cover = (hi.min(y as f32 + 1.0) - lo.max(y as f32)).max(0.0);
                if steep {
                    self.blend(y, x, rgb, cover * alpha);
                } else {
                    self.blend(x, y, rgb, cover * alpha);
                }
            }
        }
    }

    /// A filled disc; without anti-aliasing every pixel is exactly `rgb` or untouched.
    pub fn dot(&mut self, c: Vec2, r: f32, rgb: [u8; 3], alpha: f32, anti_alias: bool) {
        if !(c.is_finite() && r.is_finite() && r > 0.0 && r < 64.0) {
            return;
        }
        let (x0, x1) = ((c.x - r - 1.0).floor() as i64, (c.x + r + 1.0).ceil() as i64);
        let (y0, y1) = ((c.y - r - 1.0).floor() as i64, (c.y + r + 1.0).ceil() as i64);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let dist = Vec2::new(x as f32 + 0.5, y as f32 + 0.5).distance(c);
                let cover = if anti_alias {
                    (r + 0.5 - dist).clamp(0.0, 1.0)
                } else {
                    f32::from(u8::from(dist <= r))
                };
                self.blend(x, y, rgb, cover * alpha);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn target(data: &mut [u8]) -> Target<'_> {
        Target { data, width: 16, height: 16 }
    }

    fn at(data: &[u8], x: usize, y: usize) -> u8 {
        data[(y * 16 + x) * 4]
    }

    #[test]
    fn a_horizontal_line_on_pixel_centres_is_one_pixel_of_full_coverage() {
        let mut data = vec![0u8; 16 * 16 * 4];
        target(&mut data).line(
            Vec2::new(2.0, 5.5),
            Vec2::new(12.0, 5.5),
            1.0,
            [200, 0, 0],
            1.0,
            None,
        );
        for x in 2..12 {
            assert_eq!(at(&data, x, 5), 200, "x = {x}");
            assert_eq!(at(&data, x, 4), 0);
            assert_eq!(at(&data, x, 6), 0);
        }
        assert_eq!(at(&data, 13, 5), 0);
        // Between two rows, each gets half.
        let mut data = vec![0u8; 16 * 16 * 4];
        target(&mut data).line(
            Vec2::new(2.0, 5.0),
            Vec2::new(12.0, 5.0),
            1.0,
            [200, 0, 0],
            1.0,
            None,
        );
        assert_eq!((at(&data, 6, 4), at(&data, 6, 5)), (100, 100));
    }

    #[test]
    fn steep_diagonal_dashed_and_hostile_lines() {
        let mut data = vec![0u8; 16 * 16 * 4];
        let mut t = target(&mut data);
        t.line(Vec2::new(3.5, 0.0), Vec2::new(3.5, 16.0), 1.0, [255, 0, 0], 1.0, Some((2.0, 2.0)));
        let column: Vec<u8> = (0..16).map(|y| at(&data, 3, y)).collect();
        assert_eq!(&column[..8], [255, 255, 0, 0, 255, 255, 0, 0]);
        let mut t = target(&mut data);
        t.line(Vec2::ZERO, Vec2::splat(16.0), 1.0, [0, 255, 0], 1.0, None);
        t.line(Vec2::NAN, Vec2::ONE, 1.0, [1, 1, 1], 1.0, None);
        t.line(Vec2::new(-1e30, 3.0), Vec2::new(1e30, 3.0), 1.0, [1, 1, 1], 1.0, None);
        t.line(Vec2::ONE, Vec2::ONE, 1.0, [1, 1, 1], 1.0, None);
        t.dot(Vec2::new(8.0, 8.0), 3.0, [9, 9, 9], 1.0, false);
        t.dot(Vec2::new(-100.0, 8.0), 3.0, [9, 9, 9], 1.0, true);
        t.dot(Vec2::new(8.0, 8.0), f32::INFINITY, [9, 9, 9], 1.0, true);
        assert_eq!(at(&data, 8, 8), 9);
        // The diagonal's pixel (12, 12) is mostly covered.
        assert!(data[(12 * 16 + 12) * 4 + 1] > 150);
    }
}
