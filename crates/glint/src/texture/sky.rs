//! The sky dome of `[sky]`: radiance for every direction that leaves the scene, from an
//! equirectangular image or a two-colour gradient, exactly as `docs/scene-format.md` says.

use super::image::{Image, Wrap};
use crate::math::{Rgb, Vec3};
use glam::Vec2;
use std::f32::consts::{PI, TAU};
use std::sync::Arc;

/// An environment around the scene.
#[derive(Clone, Debug, PartialEq)]
pub enum Sky {
    /// An equirectangular image (linear radiance), looked up bilinearly and multiplied by
    /// `scale`.
    Image { image: Arc<Image>, scale: f32 },
    /// `horizon * (1 - t) + zenith * t` with `t = max(0, d.y)`.
    Gradient { zenith: Rgb, horizon: Rgb },
}

/// The scene format's equirectangular coordinates of unit direction `d`:
/// `u = 0.5 + atan2(d.x, -d.z) / (2 pi)` (0.5 looking along -z, growing toward +x) and
/// `v = acos(d.y) / pi`, 0 straight up.
#[inline]
pub fn sky_uv(d: Vec3) -> Vec2 {
    let u = 0.5 + d.x.atan2(-d.z) / TAU;
    let v = d.y.clamp(-1.0, 1.0).acos() / PI;
    Vec2::new(u, v)
}

/// The unit direction of equirectangular coordinates `uv` (the inverse of [`sky_uv`]),
/// and `sin(theta)` there.
#[inline]
pub fn sky_direction(uv: Vec2) -> (Vec3, f32) {
    let (sin_t, cos_t) = (uv.y * PI).sin_cos();
    let (sin_p, cos_p) = ((uv.x - 0.5) * TAU).sin_cos();
    (Vec3::new(sin_t * sin_p, cos_t, -sin_t * cos_p), sin_t)
}

impl Sky {
    /// The table the sky light samples from: `width x height` cells of (u, v) (row 0 at
    /// the zenith), each the largest luminance at its centre and corners (so a bilinear
    /// lookup that leaks light into a cell still gives it a density) times `sin(theta)` at
    /// its centre, the area of the cell on the sphere. The image's own resolution for an
    /// image sky (at most 2048 x 1024), 64 x 32 for a gradient.
    pub fn sampling_table(&self) -> (Vec<f32>, usize, usize) {
        let (w, h) = match self {
            Sky::Image { image, .. } => {
                (image.width().clamp(1, 2048) as usize, image.height().clamp(1, 1024) as usize)
            }
            Sky::Gradient { .. } => (64, 32),
        };
        let lum = |u: f32, v: f32| {
            crate::math::luminance(self.radiance(sky_direction(Vec2::new(u, v)).0))
        };
        let mut table = Vec::with_capacity(w * h);
        for j in 0..h {
            let (v0, v1) = (j as f32 / h as f32, (j + 1) as f32 / h as f32);
            let sin_t = ((v0 + v1) * 0.5 * PI).sin();
            for i in 0..w {
                let (u0, u1) = (i as f32 / w as f32, (i + 1) as f32 / w as f32);
                let m = [(0.5, 0.5), (0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
                    .iter()
                    .map(|&(a, b)| lum(u0 + (u1 - u0) * a, v0 + (v1 - v0) * b))
                    .fold(0.0f32, f32::max);
                table.push(m * sin_t);
            }
        }
        (table, w, h)
    }

    /// Radiance arriving from direction `d` (unit, pointing away from the scene).
    #[inline]
    pub fn radiance(&self, d: Vec3) -> Rgb {
        match self {
            Sky::Image { image, scale } => {
                let uv = sky_uv(d);
                // The image's v = 0 is its bottom row; the sky's v = 0 is the top row.
                let c =
                    image.bilinear_wrapped(Vec2::new(uv.x, 1.0 - uv.y), Wrap::Repeat, Wrap::Clamp);
                c * *scale
            }
            Sky::Gradient { zenith, horizon } => {
                // A NaN direction fails the comparison and gets the horizon.
                let t = if d.y > 0.0 { d.y.min(1.0) } else { 0.0 };
                *horizon * (1.0 - t) + *zenith * t
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn equirectangular_coordinates_of_the_axes() {
        let uv = sky_uv(Vec3::NEG_Z);
        assert_relative_eq!(uv.x, 0.5);
        assert_relative_eq!(uv.y, 0.5);
        let uv = sky_uv(Vec3::X);
        assert_relative_eq!(uv.x, 0.75);
        assert_relative_eq!(uv.y, 0.5);
        let uv = sky_uv(Vec3::NEG_X);
        assert_relative_eq!(uv.x, 0.25);
        assert_relative_eq!(sky_uv(Vec3::Y).y, 0.0);
        assert_relative_eq!(sky_uv(Vec3::NEG_Y).y, 1.0);
        // +z is the seam: u = 0 or 1.
        let u = sky_uv(Vec3::Z).x;
        assert!(u.abs() < 1e-6 || (u - 1.0).abs() < 1e-6, "{u}");
    }

    #[test]
    fn the_image_top_row_is_straight_up() {
        // 4 x 2, rows as a file stores them: top row 1s, bottom row 0s.
        let px = [[1.0f32; 3]; 4].into_iter().chain([[0.0; 3]; 4]).collect();
        let image = Arc::new(Image::from_rows_top_down(4, 2, px).unwrap());
        let sky = Sky::Image { image, scale: 2.0 };
        assert_relative_eq!(sky.radiance(Vec3::Y).x, 2.0);
        assert_relative_eq!(sky.radiance(Vec3::NEG_Y).x, 0.0);
        // The horizon lies between the two rows' centres: their average.
        assert_relative_eq!(sky.radiance(Vec3::X).x, 1.0);
    }

    #[test]
    fn sky_direction_inverts_sky_uv() {
        for d in [Vec3::new(0.3, 0.5, -0.8), Vec3::new(-0.9, -0.1, 0.4), Vec3::new(0.1, 0.99, 0.05)]
        {
            let d = d.normalize();
            let (back, sin_t) = sky_direction(sky_uv(d));
            assert!((back - d).length() < 1e-5, "{back} vs {d}");
            assert_relative_eq!(sin_t, (1.0 - d.y * d.y).sqrt(), max_relative = 1e-4);
        }
    }

    #[test]
    fn gradient_formula() {
        let sky =
            Sky::Gradient { zenith: Rgb::new(0.0, 0.0, 1.0), horizon: Rgb::new(1.0, 1.0, 1.0) };
        assert_eq!(sky.radiance(Vec3::Y), Rgb::new(0.0, 0.0, 1.0));
        assert_eq!(sky.radiance(Vec3::X), Rgb::ONE);
        let d = Vec3::new(0.8, 0.6, 0.0);
        let c = sky.radiance(d);
        assert_relative_eq!(c.x, 0.4, max_relative = 1e-6);
        assert_relative_eq!(c.z, 1.0, max_relative = 1e-6);
        // Below the horizon: the horizon colour.
        assert_eq!(sky.radiance(Vec3::new(0.0, -0.5, 0.866)), Rgb::ONE);
        assert_eq!(sky.radiance(Vec3::splat(f32::NAN)), Rgb::ONE);
    }
}
