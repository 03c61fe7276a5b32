//! MIP maps: the lecture's pyramid of images, each a box-filtered half of the one before,
//! down to 1 x 1, and trilinear lookups that blend the two levels whose texel size is
//! nearest the ray footprint.

use super::image::{Image, Wrap};
use crate::math::Rgb;
use glam::Vec2;

/// An image and its successively halved copies; level 0 is the image itself.
#[derive(Clone, Debug, PartialEq)]
pub struct MipMap {
    levels: Vec<Image>,
}

impl MipMap {
    /// Builds every level down to 1 x 1. Sides that are not powers of two halve rounding
    /// down, each texel the exact area average of what it covers (see
    /// [`Image::downsample`]), so a 5 x 3 image gives 2 x 1, then 1 x 1.
    pub fn new(base: Image) -> MipMap {
        let mut levels = vec![base];
        while let Some(last) = levels.last()
            && (last.width() > 1 || last.height() > 1)
        {
            let next = last.downsample();
            levels.push(next);
        }
        MipMap { levels }
    }

    /// Just the image, for filters that never read a coarser level.
    pub fn single(base: Image) -> MipMap {
        MipMap { levels: vec![base] }
    }

    pub fn levels(&self) -> &[Image] {
        &self.levels
    }

    /// The full-resolution image.
    pub fn base(&self) -> &Image {
        &self.levels[0]
    }

    /// Texels of level 0 per unit of texture coordinate, one number for both axes: the
    /// geometric mean `sqrt(width * height)`, as Akenine-Moller et al. use it.
    pub fn texels_per_unit(&self) -> f32 {
        let b = self.base();
        (b.width() as f32 * b.height() as f32).sqrt()
    }

    /// The (fractional) level whose texels are `footprint` level-0 texels wide:
    /// `log2(footprint)`, clamped to the levels there are. A footprint of one texel or
    /// less (or NaN) is level 0.
    pub fn level(&self, footprint: f32) -> f32 {
        let top = (self.levels.len() - 1) as f32;
        // `max` returns the other operand for NaN.
        footprint.max(1.0).log2().min(top)
    }

    /// Bilinear lookups in the two levels around [`level`](Self::level)`(footprint)`,
    /// blended linearly by the fractional part.
    pub fn trilinear(&self, uv: Vec2, wrap: Wrap, footprint: f32) -> Rgb {
        let level = self.level(footprint);
        let lo = level as usize;
        let t = level - lo as f32;
        let a = self.levels[lo].bilinear(uv, wrap);
        match self.levels.get(lo + 1) {
            Some(next) if t > 0.0 => a * (1.0 - t) + next.bilinear(uv, wrap) * t,
            _ => a,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn checker(n: u32) -> MipMap {
        let px = (0..n * n).map(|i| [((i % n + i / n) % 2) as f32; 3]).collect();
        MipMap::new(Image::from_rows_bottom_up(n, n, px).unwrap())
    }

    #[test]
    fn a_pyramid_down_to_one_texel() {
        let m = checker(8);
        let sides: Vec<u32> = m.levels().iter().map(|l| l.width()).collect();
        assert_eq!(sides, [8, 4, 2, 1]);
        // A one-texel checker averages to grey at every coarser level.
        assert_relative_eq!(m.levels()[1].texel(1, 2).x, 0.5);
        assert_relative_eq!(m.levels()[3].texel(0, 0).x, 0.5);
        let odd = MipMap::new(Image::from_rows_bottom_up(5, 3, vec![[1.0; 3]; 15]).unwrap());
        let sizes: Vec<(u32, u32)> = odd.levels().iter().map(|l| (l.width(), l.height())).collect();
        assert_eq!(sizes, [(5, 3), (2, 1), (1, 1)]);
        assert_relative_eq!(odd.levels()[2].texel(0, 0).x, 1.0, max_relative = 1e-6);
    }

    #[test]
    fn level_is_log2_of_the_footprint() {
        let m = checker(1024);
        assert_eq!(m.level(4.0), 2.0);
        assert_eq!(m.level(1.0), 0.0);
        assert_eq!(m.level(0.25), 0.0);
        assert_relative_eq!(m.level(8.0 * 2f32.sqrt()), 3.5);
        // Beyond the 1 x 1 level (10), the top level.
        assert_eq!(m.level(1e9), 10.0);
        assert_eq!(m.level(f32::NAN), 0.0);
        assert_eq!(m.level(f32::INFINITY), 10.0);
    }

    #[test]
    fn trilinear_blends_two_levels() {
        let m = checker(8);
        let uv = Vec2::new(0.0625, 0.0625); // the centre of texel (0, 0), value 0
        assert_eq!(m.trilinear(uv, Wrap::Repeat, 1.0).x, 0.0);
        // Level 1 is uniform grey: at level 0.5, halfway from 0 to 0.5.
        assert_relative_eq!(
            m.trilinear(uv, Wrap::Repeat, 2f32.sqrt()).x,
            0.25,
            max_relative = 1e-5
        );
        assert_relative_eq!(m.trilinear(uv, Wrap::Repeat, 1e6).x, 0.5);
    }
}
