//! Film to 8-bit sRGB: the step between linear radiance and a displayed or written
//! pixel, `srgb(mean * 2^exposure)` per channel, with the exact curve of
//! [`crate::output::srgb_encode`] but at a fraction of its cost.
//!
//! The exact curve's `powf` on the 786 432 channels of a 512x512 frame would take most of
//! a viewer frame's time budget, so [`encode`] looks the code up in a table indexed by the
//! top bits of the `f32`: each bucket spans a relative width of 2^-9, narrower than the
//! gap between two 8-bit steps anywhere in [0, 1], so a bucket holds at most one step. It
//! stores the code at its low end and the first value of the next code, found by
//! bisection on the float's bits with the exact function itself, so the two agree bit for
//! bit on every input (the tests check every step).

use crate::film::Film;
use crate::math::Rgb;
use crate::output::{Scale, srgb_encode};
use std::sync::OnceLock;

/// Bits of an `f32` dropped to find its bucket.
const SHIFT: u32 = 14;
/// Buckets covering every float from 0 up to 1.0 inclusive.
const BUCKETS: usize = (1.0f32.to_bits() >> SHIFT) as usize + 1;

struct Bucket {
    /// The code of the lowest float in the bucket.
    code: u8,
    /// The first float of the bucket that encodes to `code + 1` (infinite when none).
    step: f32,
}

fn table() -> &'static [Bucket] {
    static TABLE: OnceLock<Vec<Bucket>> = OnceLock::new();
    TABLE.get_or_init(|| {
        (0..BUCKETS as u32)
            .map(|b| {
                let lo = b << SHIFT;
                let hi = (lo | ((1 << SHIFT) - 1)).min(1.0f32.to_bits());
                let code = srgb_encode(f32::from_bits(lo));
                if srgb_encode(f32::from_bits(hi)) == code {
                    return Bucket { code, step: f32::INFINITY };
                }
                // The smallest bit pattern in (lo, hi] that encodes above `code`.
                let (mut a, mut z) = (lo, hi);
                while z - a > 1 {
                    let m = a + (z - a) / 2;
                    if srgb_encode(f32::from_bits(m)) > code { z = m } else { a = m }
                }
                Bucket { code, step: f32::from_bits(z) }
            })
            .collect()
    })
}

/// Builds the table now (about 16 000 entries, a few milliseconds), so that the first
/// frame of a viewer does not pay for it.
pub fn warm_up() {
    table();
}

/// Exactly [`srgb_encode`]`(linear)`: NaN and everything at or below zero give 0,
/// everything at or above one gives 255.
#[inline]
pub fn encode(linear: f32) -> u8 {
    if linear.is_nan() || linear <= 0.0 {
        return 0;
    }
    if linear >= 1.0 {
        return 255;
    }
    let bucket = &table()[(linear.to_bits() >> SHIFT) as usize];
    bucket.code + u8::from(linear >= bucket.step)
}

/// One displayed pixel from a sum of `samples` sample passes: the mean, times `scale`
/// (`2^exposure`), sRGB-encoded per channel. The same arithmetic, in the same order, as
/// `glint render` (the film is the mean) followed by its PNG writer (scale, encode), so
/// a viewer shows bit for bit the image `glint render` writes. `samples` 0 gives black.
#[inline]
pub fn pixel(sum: Rgb, samples: u32, scale: f32) -> [u8; 3] {
    if samples == 0 {
        return [0; 3];
    }
    let c = sum / samples as f32 * scale;
    [encode(c.x), encode(c.y), encode(c.z)]
}

/// The whole film as 8-bit sRGB, row-major RGB, after scaling by `2^exposure` (stops):
/// the bytes `output::write_image` puts in a PNG (it calls [`scaled_to_srgb8`]).
pub fn film_to_srgb8(film: &Film, exposure: f32) -> Vec<u8> {
    scaled_to_srgb8(film, &Scale::new(exposure))
}

/// [`film_to_srgb8`] with its scale made: each channel scaled as the writer scales every
/// format (finite, saturating), then encoded. The encoding clamps to [0, 1], so nothing
/// is lost that a count of clamped values would tell.
pub(crate) fn scaled_to_srgb8(film: &Film, scale: &Scale) -> Vec<u8> {
    let mut ignored = 0;
    film.pixels
        .iter()
        .flat_map(|&p| p.to_array())
        .map(|c| encode(scale.apply(c, &mut ignored)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_exact_curve_at_every_step_and_across_the_range() {
        let table = table();
        // Around every step: the float before it and the step itself.
        for b in table.iter().filter(|b| b.step.is_finite()) {
            let before = f32::from_bits(b.step.to_bits() - 1);
            assert_eq!(encode(before), srgb_encode(before), "{before}");
            assert_eq!(encode(b.step), srgb_encode(b.step), "{}", b.step);
        }
        // Every one of the 255 steps is somewhere in the table.
        assert_eq!(table.iter().filter(|b| b.step.is_finite()).count(), 255);
        // A spread of bit patterns over all of [0, 1].
        for bits in (0..=1.0f32.to_bits()).step_by(1009) {
            let x = f32::from_bits(bits);
            assert_eq!(encode(x), srgb_encode(x), "{x}");
        }
        for x in [f32::NAN, -1.0, -0.0, 0.0, 1.0, 1.5, f32::INFINITY, f32::NEG_INFINITY] {
            assert_eq!(encode(x), srgb_encode(x), "{x}");
        }
    }

    #[test]
    fn a_pixel_is_the_mean_scaled_and_encoded() {
        // Mean (0.5, 0.1, 2.0) at one stop up: (1.0, 0.2, 4.0). Independently: 0.2 is
        // above the linear segment, 1.055 * 0.2^(1/2.4) - 0.055 = 0.48453 -> 124.
        let got = pixel(Rgb::new(1.5, 0.3, 6.0), 3, 2.0);
        assert_eq!(got, [255, 124, 255]);
        assert_eq!(pixel(Rgb::splat(1.0), 0, 1.0), [0, 0, 0], "no samples yet: black");
    }

    #[test]
    fn the_film_encodes_to_the_bytes_of_the_png_writer() {
        let film = Film {
            width: 3,
            height: 1,
            pixels: vec![Rgb::new(0.0, 0.002, 0.25), Rgb::new(0.5, 0.75, 1.0), Rgb::splat(9.0)],
        };
        let dir = std::env::temp_dir().join(format!("glint-film-srgb-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("f.png");
        crate::output::write_image(&path, &film, -1.0).unwrap();
        let png = image::open(&path).unwrap().to_rgb8().into_raw();
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(film_to_srgb8(&film, -1.0), png);
        // And the first values by hand: 0.001 * 12.92 * 255 = 3.3 -> 3 (linear segment).
        assert_eq!(&png[..2], &[0, 3]);
    }
}
