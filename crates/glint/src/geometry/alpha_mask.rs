//! Alpha cut-outs of triangle meshes: glTF's `alphaMode: MASK` and MTL's `map_d`.
//!
//! A [`Mesh`](super::Mesh) may carry one [`AlphaMask`]; its closest-hit and any-hit
//! queries then drop every triangle hit whose alpha, looked up at the hit's interpolated
//! texture coordinates, is below the cutoff (glTF 3.9.4: "rendered fully opaque if
//! alpha is greater than or equal to cutoff, fully transparent otherwise"). The ray goes on as if the triangle were not
//! there, so a cut-out is a hole for camera, bounce and shadow rays alike. The test runs
//! inside the traversal's leaves (see [`crate::accel::HitFilter`]), and a mesh without a
//! mask compiles to the traversal it had before.

use crate::accel::HitFilter;
use crate::texture::Wrap;
use crate::texture::image::wrap_index;
use glam::Vec2;
use std::sync::Arc;

/// Alpha over the (u, v) plane with the cutoff below which a surface is a hole.
#[derive(Clone, Debug, PartialEq)]
pub struct AlphaMask {
    width: u32,
    height: u32,
    /// Row-major, row 0 the bottom row (v = 0), as glint's images; the material's alpha
    /// factor is already multiplied in. Shared between the meshes of one material.
    alpha: Arc<[f32]>,
    wrap: Wrap,
    cutoff: f32,
}

impl AlphaMask {
    /// One alpha everywhere (a MASK material without a texture: all kept or all cut).
    pub fn constant(alpha: f32, cutoff: f32) -> AlphaMask {
        AlphaMask { width: 1, height: 1, alpha: Arc::from([alpha]), wrap: Wrap::Clamp, cutoff }
    }

    /// A mask from rows listed top row first, as files store them; `None` unless
    /// `alpha` holds exactly `width * height >= 1` values.
    pub fn from_rows_top_down(
        width: u32,
        height: u32,
        alpha: Vec<f32>,
        wrap: Wrap,
        cutoff: f32,
    ) -> Option<AlphaMask> {
        let (w, h) = (width as usize, height as usize);
        if w == 0 || h == 0 || alpha.len() != w.checked_mul(h)? {
            return None;
        }
        let bottom_up: Vec<f32> = alpha.chunks_exact(w).rev().flatten().copied().collect();
        Some(AlphaMask { width, height, alpha: bottom_up.into(), wrap, cutoff })
    }

    pub fn cutoff(&self) -> f32 {
        self.cutoff
    }

    /// Bytes of alpha values (shared between the clones).
    pub fn bytes(&self) -> usize {
        self.alpha.len() * 4
    }

    /// Bilinear alpha at `uv` (texel centres at `(i + 0.5) / width`), as linear
    /// interpolations `a + (b - a) f`: where the four texels are equal the result is that
    /// value exactly, so a region at exactly the cutoff is kept, as the rule says, and no
    /// rounding of weights moves it below. A non-finite `uv` reads `(0, 0)`.
    pub fn alpha(&self, uv: Vec2) -> f32 {
        let uv = if uv.is_finite() { uv } else { Vec2::ZERO };
        let fx = uv.x * self.width as f32 - 0.5;
        let fy = uv.y * self.height as f32 - 0.5;
        let (x0, y0) = (fx.floor(), fy.floor());
        let (tx, ty) = ((fx - x0).clamp(0.0, 1.0), (fy - y0).clamp(0.0, 1.0));
        // `as i64` saturates, so a huge coordinate still names a texel after wrapping.
        let (x0, y0) = (x0 as i64, y0 as i64);
        let xa = wrap_index(x0, self.width, self.wrap);
        let xb = wrap_index(x0.saturating_add(1), self.width, self.wrap);
        let ya = wrap_index(y0, self.height, self.wrap);
        let yb = wrap_index(y0.saturating_add(1), self.height, self.wrap);
        let w = self.width as usize;
        let at = |x: usize, y: usize| self.alpha[y * w + x];
        let lerp = |a: f32, b: f32, t: f32| if a == b { a } else { a + (b - a) * t };
        let bottom = lerp(at(xa, ya), at(xb, ya), tx);
        let top = lerp(at(xa, yb), at(xb, yb), tx);
        lerp(bottom, top, ty)
    }

    /// Whether the surface at `uv` is there: alpha >= cutoff (a NaN alpha is a hole).
    #[inline]
    pub fn keeps(&self, uv: Vec2) -> bool {
        self.alpha(uv) >= self.cutoff
    }
}

/// The filter of a masked mesh's queries: a hit counts where the mask keeps its uv.
pub(super) struct MaskFilter<'a> {
    pub mesh: &'a super::Mesh,
    pub mask: &'a AlphaMask,
}

impl HitFilter for MaskFilter<'_> {
    #[inline]
    fn keep(&self, slot: u32, b1: f32, b2: f32) -> bool {
        self.mask.keeps(self.mesh.uv_at(slot, b1, b2))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_alpha_is_exact_on_flat_regions_and_interpolates_between_texels() {
        // 2 x 1, top row first: alpha 0.25 left, 0.75 right.
        let m = AlphaMask::from_rows_top_down(2, 1, vec![0.25, 0.75], Wrap::Clamp, 0.5).unwrap();
        // At texel centres the values themselves; halfway between, their mean.
        assert_eq!(m.alpha(Vec2::new(0.25, 0.5)), 0.25);
        assert_eq!(m.alpha(Vec2::new(0.75, 0.5)), 0.75);
        assert_eq!(m.alpha(Vec2::new(0.5, 0.5)), 0.5);
        // Clamped outside.
        assert_eq!(m.alpha(Vec2::new(-3.0, 9.0)), 0.25);
        // 0.5 is the cutoff: kept (alpha < cutoff is cut, not alpha <= cutoff).
        assert!(m.keeps(Vec2::new(0.5, 0.5)));
        assert!(!m.keeps(Vec2::new(0.4, 0.5)));
        assert!(m.keeps(Vec2::new(0.6, 0.5)));
        // Rows: the top row of the file is v = 1.
        let m = AlphaMask::from_rows_top_down(1, 2, vec![1.0, 0.0], Wrap::Clamp, 0.5).unwrap();
        assert_eq!(m.alpha(Vec2::new(0.5, 0.9)), 1.0);
        assert_eq!(m.alpha(Vec2::new(0.5, 0.1)), 0.0);
        // A flat region at exactly an awkward cutoff stays exactly at it, wherever in
        // the texel the lookup lands.
        let c = 0.3f32;
        let m = AlphaMask::from_rows_top_down(3, 3, vec![c; 9], Wrap::Repeat, c).unwrap();
        for k in 0..100 {
            let uv = Vec2::new(k as f32 * 0.0137 + 0.001, 1.0 - k as f32 * 0.0093);
            assert_eq!(m.alpha(uv), c);
            assert!(m.keeps(uv));
        }
        assert!(AlphaMask::from_rows_top_down(2, 2, vec![0.0; 3], Wrap::Clamp, 0.5).is_none());
        assert!(!AlphaMask::constant(f32::NAN, 0.5).keeps(Vec2::ZERO));
        assert_eq!(AlphaMask::constant(0.7, 0.5).alpha(Vec2::new(f32::NAN, 1.0)), 0.7);
    }
}
