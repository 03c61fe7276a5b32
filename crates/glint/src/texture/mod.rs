//! Textures: a colour as a function of the surface's (u, v), and the sky dome.
//!
//! - [`image`]: images as linear `f32` RGB, wrap modes, nearest and bilinear lookups, and
//!   loading PNG/JPEG (sRGB-decoded) and HDR/EXR (linear) files;
//! - [`mipmap`]: box-filtered MIP pyramids and trilinear lookups;
//! - [`noise`]: Perlin, Worley and the lecture's `sin` pattern;
//! - [`sky`]: the equirectangular or gradient sky of `[sky]`;
//! - [`footprint`]: ray cones, the texture-space footprint of a hit, tangents for normal
//!   maps, and the lookups a hit makes.

pub mod footprint;
pub mod image;
pub mod mipmap;
pub mod noise;
pub mod sky;

pub use self::image::{Filter, Image, Wrap};
pub(crate) use footprint::Reads;
pub use footprint::{Cone, MaterialReads, TexCoord, shading_normal_reading, tex_coord_reading};
pub use mipmap::MipMap;
pub use noise::{Noise, NoiseKind};
pub use sky::Sky;

use crate::math::Rgb;
use glam::Vec2;
use std::sync::Arc;

/// A colour over the (u, v) plane.
#[derive(Clone, Debug, PartialEq)]
pub enum Texture {
    /// The same colour everywhere.
    Constant(Rgb),
    /// `odd` where `floor(u * scale) + floor(v * scale)` is odd, else `even`.
    Checker { scale: f32, even: Rgb, odd: Rgb },
    /// An image file, repeated `scale` times per unit of (u, v).
    Image(ImageTexture),
    /// A procedural pattern.
    Noise(Noise),
}

/// An image texture: `(u, v) * scale` over the image, `v = 0` its bottom row.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageTexture {
    /// The image and, for [`Filter::Trilinear`], its MIP levels (shared between the
    /// materials that use it).
    pub mip: Arc<MipMap>,
    pub wrap: Wrap,
    pub filter: Filter,
    /// Image repeats per unit of (u, v).
    pub scale: f32,
}

impl ImageTexture {
    /// A texture of `image`; builds the MIP levels only when `filter` is trilinear.
    pub fn new(image: Image, wrap: Wrap, filter: Filter, scale: f32) -> ImageTexture {
        let mip = match filter {
            Filter::Trilinear => MipMap::new(image),
            Filter::Nearest | Filter::Bilinear => MipMap::single(image),
        };
        ImageTexture { mip: Arc::new(mip), wrap, filter, scale }
    }

    /// The colour at `uv` for a footprint `width` in units of (u, v).
    #[inline]
    pub fn eval(&self, uv: Vec2, width: f32) -> Rgb {
        let st = uv * self.scale;
        match self.filter {
            Filter::Nearest => self.mip.base().nearest(st, self.wrap),
            Filter::Bilinear => self.mip.base().bilinear(st, self.wrap),
            Filter::Trilinear => {
                let texels = width * self.scale * self.mip.texels_per_unit();
                self.mip.trilinear(st, self.wrap, texels)
            }
        }
    }
}

impl Texture {
    /// Whether evaluating needs texture coordinates (so a constant skips computing them).
    #[inline]
    pub fn needs_uv(&self) -> bool {
        !matches!(self, Texture::Constant(_))
    }

    /// Whether evaluating needs the ray footprint (only trilinear images use it, so the
    /// footprint is computed only for them).
    #[inline]
    pub fn needs_footprint(&self) -> bool {
        matches!(self, Texture::Image(ImageTexture { filter: Filter::Trilinear, .. }))
    }

    /// The colour at `uv` with no footprint (the finest MIP level).
    #[inline]
    pub fn eval(&self, uv: Vec2) -> Rgb {
        self.eval_filtered(uv, 0.0)
    }

    /// The colour at a hit's texture coordinates and footprint.
    #[inline]
    pub fn eval_at(&self, tc: &TexCoord) -> Rgb {
        self.eval_filtered(tc.uv, tc.width)
    }

    /// The colour at `uv`, filtered over a footprint `width` wide in units of (u, v).
    /// A NaN or infinite `uv` reads `(0, 0)`, so no input gives a NaN colour.
    #[inline]
    pub fn eval_filtered(&self, uv: Vec2, width: f32) -> Rgb {
        let uv = if uv.is_finite() { uv } else { Vec2::ZERO };
        match self {
            Texture::Constant(c) => *c,
            Texture::Checker { scale, even, odd } => {
                // Integer parity: negative cells alternate like positive ones, and it
                // avoids a float remainder (a libm call) per lookup.
                let cell = floor_i64(uv.x * scale).wrapping_add(floor_i64(uv.y * scale));
                if cell & 1 == 1 { *odd } else { *even }
            }
            Texture::Image(image) => image.eval(uv, width),
            Texture::Noise(noise) => noise.eval(uv),
        }
    }
}

use self::image::floor_i64;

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
