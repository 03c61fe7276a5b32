//! Random numbers as a pure function of (seed, pixel, sample, dimension), and the warps
//! that turn them into directions and points. No state is carried between pixels, so
//! the image is the same on any number of threads.

use crate::math::Vec3;
use glam::Vec2;
use std::f32::consts::PI;

/// A 64-bit mix with full avalanche (the `splitmix64` finaliser).
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The key every number of a pixel is hashed from, a pure function of the seed and the
/// pixel (`y << 32 | x`).
#[inline]
fn pixel_key(seed: u64, pixel_bits: u64) -> u64 {
    // Distinct odd constants keep the two levels from cancelling: without them pixel
    // (0, 0) (whose mix is 0) with dimension == seed hashed to exactly 0.
    mix64(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ mix64(pixel_bits ^ 0xd1b5_4a32_d192_ed03))
}

/// The random numbers of one sample of one pixel.
#[derive(Clone, Copy, Debug)]
pub struct SampleStream {
    seed: u64,
    pixel_bits: u64,
    /// The pixel's key ([`pixel_key`]), mixed the first time it is needed: a Whitted
    /// render of one sample per pixel without area lights never needs it (sample 0 is the
    /// pixel centre and draws no number), and the mix was a third of its camera ray's
    /// instructions.
    key: Option<u64>,
    sample: u32,
    dimension: u32,
}

impl SampleStream {
    pub fn new(seed: u64, pixel: (u32, u32), sample: u32) -> SampleStream {
        let pixel_bits = ((pixel.1 as u64) << 32) | pixel.0 as u64;
        SampleStream { seed, pixel_bits, key: None, sample, dimension: 0 }
    }

    /// The pixel's key, mixed at the first call.
    #[inline]
    fn key(&mut self) -> u64 {
        *self.key.get_or_insert_with(|| pixel_key(self.seed, self.pixel_bits))
    }

    /// The next uniform number in [0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f32 {
        let key = self.key();
        let index = ((self.sample as u64) << 32) | self.dimension as u64;
        let h = mix64(key ^ mix64(index ^ 0x8cb9_2ba7_2f3d_8dd7));
        self.dimension += 1;
        (h >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
    }

    #[inline]
    pub fn next2(&mut self) -> Vec2 {
        Vec2::new(self.uniform(), self.uniform())
    }

    /// The position of this sample inside its pixel, in [0, 1)^2. Sample 0 is the pixel
    /// centre (so one sample means the centre); later samples follow the R2
    /// low-discrepancy sequence (Roberts 2018) shifted by a per-pixel random offset, so
    /// neighbouring pixels do not share a pattern. The offset of a sample does not depend
    /// on how many samples there are in all, which lets a viewer accumulate samples one
    /// pass at a time and arrive at exactly the image a batch render gives.
    #[inline]
    pub fn pixel_offset(&mut self) -> Vec2 {
        if self.sample == 0 {
            return Vec2::splat(0.5);
        }
        self.r2_offset()
    }

    /// [`SampleStream::pixel_offset`] of a sample after the first.
    fn r2_offset(&mut self) -> Vec2 {
        const A1: f64 = 0.754_877_666_246_692_8;
        const A2: f64 = 0.569_840_290_998_053_3;
        let key = self.key();
        let shift = Vec2::new(
            (mix64(key ^ 0x5bd1) >> 40) as f32 / (1u64 << 24) as f32,
            (mix64(key ^ 0x7a3f) >> 40) as f32 / (1u64 << 24) as f32,
        );
        let n = self.sample as f64;
        let r = Vec2::new((n * A1).fract() as f32, (n * A2).fract() as f32) + shift;
        Vec2::new(r.x.fract(), r.y.fract()).min(Vec2::splat(1.0 - f32::EPSILON))
    }
}

/// A point on the unit disk, Shirley and Chiu's concentric map (keeps strata compact).
pub fn concentric_disk(u: Vec2) -> Vec2 {
    let o = u * 2.0 - Vec2::ONE;
    if o == Vec2::ZERO {
        return Vec2::ZERO;
    }
    let (r, theta) = if o.x.abs() > o.y.abs() {
        (o.x, PI / 4.0 * (o.y / o.x))
    } else {
        (o.y, PI / 2.0 - PI / 4.0 * (o.x / o.y))
    };
    Vec2::new(r * theta.cos(), r * theta.sin())
}

/// A cosine-weighted direction around +z; its pdf is `cos / pi`.
pub fn cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = concentric_disk(u);
    Vec3::new(d.x, d.y, (1.0 - d.length_squared()).max(0.0).sqrt())
}

/// A uniform direction inside the cone of half-angle `acos(cos_max)` around +z.
pub fn uniform_cone(u: Vec2, cos_max: f32) -> Vec3 {
    let cos = 1.0 - u.x * (1.0 - cos_max);
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    Vec3::new(phi.cos() * sin, phi.sin() * sin, cos)
}

/// Uniform barycentrics (b1, b2) on a triangle.
pub fn uniform_triangle(u: Vec2) -> Vec2 {
    let s = u.x.sqrt();
    Vec2::new(1.0 - s, u.y * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_pure_functions_of_their_key() {
        let mut a = SampleStream::new(7, (3, 4), 2);
        let mut b = SampleStream::new(7, (3, 4), 2);
        let mut c = SampleStream::new(7, (4, 3), 2);
        let (x, y, z) = (a.uniform(), b.uniform(), c.uniform());
        assert_eq!(x, y);
        assert_ne!(x, z);
        assert_ne!(a.uniform(), x);
    }

    #[test]
    fn no_pixel_sample_or_dimension_hashes_to_a_fixed_zero() {
        // The first pixel's first sample once gave exactly 0 in dimension `seed`.
        for seed in 0..64u64 {
            let mut s = SampleStream::new(seed, (0, 0), 0);
            assert!((0..64).all(|_| s.uniform() != 0.0), "seed {seed}");
        }
    }

    #[test]
    fn uniform_numbers_have_mean_one_half() {
        let mut s = SampleStream::new(1, (0, 0), 0);
        let n = 100_000;
        let mean: f64 = (0..n).map(|_| s.uniform() as f64).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.005, "{mean}");
    }

    #[test]
    fn pixel_offsets_fill_the_pixel_evenly() {
        // Low discrepancy: with 64 samples every 1/4 x 1/4 cell gets about 4.
        let mut counts = [0u32; 16];
        for i in 0..64 {
            let o = SampleStream::new(0, (5, 9), i).pixel_offset();
            assert!((0.0..1.0).contains(&o.x) && (0.0..1.0).contains(&o.y));
            counts[(o.y * 4.0) as usize * 4 + (o.x * 4.0) as usize] += 1;
        }
        assert!(counts.iter().all(|&c| (2..=6).contains(&c)), "{counts:?}");
        assert_eq!(SampleStream::new(0, (0, 0), 0).pixel_offset(), Vec2::splat(0.5));
    }

    #[test]
    fn warps_land_where_they_should() {
        for i in 0..100 {
            let u = Vec2::new((i as f32 * 0.137).fract(), (i as f32 * 0.731).fract());
            assert!(concentric_disk(u).length() <= 1.0 + 1e-6);
            assert!((cosine_hemisphere(u).length() - 1.0).abs() < 1e-5);
            let c = uniform_cone(u, 0.9);
            assert!(c.z >= 0.9 - 1e-6 && (c.length() - 1.0).abs() < 1e-5);
            let b = uniform_triangle(u);
            assert!(b.x >= 0.0 && b.y >= 0.0 && b.x + b.y <= 1.0 + 1e-6);
        }
    }
}
