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
                let cell = (uv.x * scale).floor() as i64 + (uv.y * scale).floor() as i64;
                if cell & 1 == 1 { odd } else { even }
            }
        }
    }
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
    }
}
