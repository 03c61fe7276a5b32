//! The film: the rendered image as linear RGB radiance, row by row from the top.

use crate::math::Rgb;

/// A rendered image. Pixel `(x, y)` is `pixels[y * width + x]`; `(0, 0)` is the top-left.
/// Values are linear radiance, unclamped and finite.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Rgb>,
}

impl Film {
    /// A black film.
    pub fn new(width: u32, height: u32) -> Film {
        Film { width, height, pixels: vec![Rgb::ZERO; width as usize * height as usize] }
    }

    /// The pixel at column `x`, row `y` (row 0 at the top).
    pub fn pixel(&self, x: u32, y: u32) -> Rgb {
        self.pixels[y as usize * self.width as usize + x as usize]
    }
}
