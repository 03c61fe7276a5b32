//! Textures: a colour as a function of the surface's (u, v).

use crate::math::Rgb;
use glam::Vec2;

#[derive(Clone, Debug, PartialEq)]
pub enum Texture {
    Constant(Rgb),
    /// `odd` where `floor(u * scale) + floor(v * scale)` is odd, else `even`.
    Checker {
        scale: f32,
        even: Rgb,
        odd: Rgb,
    },
}

impl Texture {
    /// Whether evaluating needs texture coordinates (so a constant skips computing them).
    #[inline]
    pub fn needs_uv(&self) -> bool {
        !matches!(self, Texture::Constant(_))
    }

    #[inline]
    pub fn eval(&self, uv: Vec2) -> Rgb {
        match *self {
            Texture::Constant(c) => c,
            Texture::Checker { scale, even, odd } => {
                // Integer parity: negative cells alternate like positive ones, and it
                // avoids a float remainder (a libm call) per lookup.
                let cell = floor_i64(uv.x * scale) + floor_i64(uv.y * scale);
                if cell & 1 == 1 { odd } else { even }
            }
        }
    }
}

/// `floor` as an integer without a libm call (baseline x86_64 has no rounding
/// instruction); saturates far outside the range of `i64` like `as` does.
#[inline]
fn floor_i64(x: f32) -> i64 {
    let i = x as i64;
    if (i as f32) > x { i - 1 } else { i }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checker_cells() {
        let t = Texture::Checker { scale: 1.0, even: Rgb::ONE, odd: Rgb::ZERO };
        assert_eq!(t.eval(Vec2::new(0.5, 0.5)), Rgb::ONE);
        assert_eq!(t.eval(Vec2::new(1.5, 0.5)), Rgb::ZERO);
        assert_eq!(t.eval(Vec2::new(-0.5, 0.5)), Rgb::ZERO);
        assert_eq!(t.eval(Vec2::new(-0.5, -0.5)), Rgb::ONE);
        let fine = Texture::Checker { scale: 4.0, even: Rgb::ONE, odd: Rgb::ZERO };
        assert_eq!(fine.eval(Vec2::new(0.3, 0.1)), Rgb::ZERO);
        for x in [-2.5f32, -2.0, -0.1, 0.0, 0.9, 1.0, 3.7, 1e9, -1e9] {
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
        }
    }
}
