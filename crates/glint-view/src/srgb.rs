//! A table for [`glint::output::srgb_encode`] that gives bit for bit the same 8-bit
//! values at a fraction of the cost (the exact curve's `powf` on 786 432 channels would
//! take most of a frame's time budget).
//!
//! The table is indexed by the top bits of the `f32`: each bucket spans a relative width
//! of 2^-9, narrower than the gap between two 8-bit steps anywhere in [0, 1], so a bucket
//! holds at most one step. It stores the code at its low end and the first value of the
//! next code, found by bisection on the float's bits with the exact function itself.

use glint::output::srgb_encode;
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

/// Builds the table now, so the first frame does not pay for it.
pub fn warm_up() {
    table();
}

/// Exactly `srgb_encode(linear)`.
#[inline]
pub fn encode(linear: f32) -> u8 {
    // NaN and everything at or below zero encode as 0, at or above one as 255.
    if linear.is_nan() || linear <= 0.0 {
        return 0;
    }
    if linear >= 1.0 {
        return 255;
    }
    let bucket = &table()[(linear.to_bits() >> SHIFT) as usize];
    bucket.code + u8::from(linear >= bucket.step)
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
        // A spread of bit patterns over all of [0, 1].
        for bits in (0..=1.0f32.to_bits()).step_by(1009) {
            let x = f32::from_bits(bits);
            assert_eq!(encode(x), srgb_encode(x), "{x}");
        }
        for x in [f32::NAN, -1.0, -0.0, 0.0, 1.0, 1.5, f32::INFINITY, f32::NEG_INFINITY] {
            assert_eq!(encode(x), srgb_encode(x), "{x}");
        }
    }
}
