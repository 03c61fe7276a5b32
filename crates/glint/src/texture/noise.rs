//! Procedural textures: Perlin gradient noise, Worley cellular noise and the lecture's
//! `sin` stripes. Each gives a blend factor `t` in [0, 1] at `(u, v) * scale`, and the
//! colour is `low * (1 - t) + high * t`.
//!
//! - `perlin`: four octaves of 2D gradient noise (Perlin 2002: quintic fade, gradients
//!   from eight unit directions), each octave twice the frequency and half the amplitude
//!   of the one before, divided by the sum of amplitudes. 2D gradient noise with unit
//!   gradients lies within `±sqrt(1/2)`, so `t = 0.5 + n / sqrt(2)` is in [0, 1].
//! - `worley`: F1, the distance to the nearest of one jittered feature point per unit
//!   cell (the 3 x 3 cells around the point are searched), `t = min(F1, 1)`.
//! - `sin`: `t = 0.5 + 0.5 * sin(2 pi * u * scale)`, stripes of period `1 / scale` along u.
//!
//! The lattice is hashed, not tabled: it never repeats within the range of `i32` cells,
//! and the same `(u, v)` gives the same value on every machine.

use super::image::floor_i64;
use crate::math::Rgb;
use glam::Vec2;
use std::f32::consts::{FRAC_1_SQRT_2, TAU};

/// Which pattern a noise texture draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoiseKind {
    Perlin,
    Worley,
    Sin,
}

/// A procedural texture: `low` where the pattern is 0, `high` where it is 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Noise {
    pub kind: NoiseKind,
    /// Pattern features per unit of u and v.
    pub scale: f32,
    pub low: Rgb,
    pub high: Rgb,
}

/// Octaves of the Perlin fractal sum.
const OCTAVES: u32 = 4;

impl Noise {
    /// The blend factor at `uv`, in [0, 1]; `uv` must be finite.
    pub fn value(&self, uv: Vec2) -> f32 {
        let p = uv * self.scale;
        let t = match self.kind {
            NoiseKind::Perlin => {
                let (mut sum, mut amp, mut freq, mut norm) = (0.0, 1.0, 1.0, 0.0);
                for octave in 0..OCTAVES {
                    sum += amp * perlin(p * freq, octave);
                    norm += amp;
                    amp *= 0.5;
                    freq *= 2.0;
                }
                0.5 + sum / norm * FRAC_1_SQRT_2
            }
            NoiseKind::Worley => worley_f1(p).min(1.0),
            NoiseKind::Sin => 0.5 + 0.5 * (TAU * p.x).sin(),
        };
        // Far from the origin the lattice coordinates lose their fraction; keep t valid.
        if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.5 }
    }

    /// The colour at `uv`; `uv` must be finite.
    pub fn eval(&self, uv: Vec2) -> Rgb {
        let t = self.value(uv);
        self.low * (1.0 - t) + self.high * t
    }
}

/// A 32-bit integer hash of a lattice cell (a murmur-style finaliser over the mixed
/// coordinates); `seed` separates octaves.
#[inline]
fn hash(i: i64, j: i64, seed: u32) -> u32 {
    let mut h = (i as u32).wrapping_mul(0x8da6_b343)
        ^ (j as u32).wrapping_mul(0xd816_3841)
        ^ seed.wrapping_add(1).wrapping_mul(0xcb1a_b31f);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^ (h >> 16)
}

/// The dot product of one of eight unit gradients (picked by `h`) with `(x, y)`.
#[inline]
fn grad(h: u32, x: f32, y: f32) -> f32 {
    match h & 7 {
        0 => x,
        1 => -x,
        2 => y,
        3 => -y,
        4 => (x + y) * FRAC_1_SQRT_2,
        5 => (x - y) * FRAC_1_SQRT_2,
        6 => (-x + y) * FRAC_1_SQRT_2,
        _ => (-x - y) * FRAC_1_SQRT_2,
    }
}

/// Perlin's quintic `6t^5 - 15t^4 + 10t^3`: C2 across cell borders.
#[inline]
fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// One octave of gradient noise, in `[-sqrt(1/2), sqrt(1/2)]`.
fn perlin(p: Vec2, seed: u32) -> f32 {
    let (i, j) = (floor_i64(p.x), floor_i64(p.y));
    let (x, y) = (p.x - i as f32, p.y - j as f32);
    let n00 = grad(hash(i, j, seed), x, y);
    let n10 = grad(hash(i.wrapping_add(1), j, seed), x - 1.0, y);
    let n01 = grad(hash(i, j.wrapping_add(1), seed), x, y - 1.0);
    let n11 = grad(hash(i.wrapping_add(1), j.wrapping_add(1), seed), x - 1.0, y - 1.0);
    let (u, v) = (fade(x), fade(y));
    let a = n00 + (n10 - n00) * u;
    let b = n01 + (n11 - n01) * u;
    a + (b - a) * v
}

/// A uniform number in [0, 1) from the high bits of a hash.
#[inline]
fn unit(h: u32) -> f32 {
    (h >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

/// Worley's F1: distance to the nearest feature point, one per unit cell.
fn worley_f1(p: Vec2) -> f32 {
    let (i, j) = (floor_i64(p.x), floor_i64(p.y));
    let local = Vec2::new(p.x - i as f32, p.y - j as f32);
    let mut best = f32::INFINITY;
    for dj in -1..=1 {
        for di in -1..=1 {
            let h = hash(i.wrapping_add(di), j.wrapping_add(dj), 0x5eed);
            let feature = Vec2::new(di as f32 + unit(h), dj as f32 + unit(hash(h as i64, 0, 1)));
            best = best.min(feature.distance_squared(local));
        }
    }
    best.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(kind: NoiseKind) -> Noise {
        Noise { kind, scale: 3.0, low: Rgb::new(0.1, 0.2, 0.3), high: Rgb::new(0.9, 0.5, 0.3) }
    }

    fn grid() -> impl Iterator<Item = Vec2> {
        (0..200).flat_map(|i| {
            (0..200).map(move |j| Vec2::new(i as f32 * 0.0173 - 1.3, j as f32 * 0.0219 - 2.1))
        })
    }

    #[test]
    fn every_colour_lies_between_low_and_high() {
        for kind in [NoiseKind::Perlin, NoiseKind::Worley, NoiseKind::Sin] {
            let n = noise(kind);
            let (lo, hi) = (n.low.min(n.high), n.low.max(n.high));
            let (mut tmin, mut tmax) = (1.0f32, 0.0f32);
            for uv in grid() {
                let t = n.value(uv);
                tmin = tmin.min(t);
                tmax = tmax.max(t);
                let c = n.eval(uv);
                assert!(c.cmpge(lo - 1e-6).all() && c.cmple(hi + 1e-6).all(), "{kind:?} {uv}: {c}");
            }
            // And the pattern uses a good part of the range.
            assert!(tmax - tmin > 0.4, "{kind:?}: t in [{tmin}, {tmax}]");
        }
    }

    #[test]
    fn perlin_is_continuous_and_zero_on_the_lattice() {
        // One octave is exactly 0 at lattice points (every gradient dots a zero offset).
        for (i, j) in [(0, 0), (3, -7), (-100, 42)] {
            assert_eq!(perlin(Vec2::new(i as f32, j as f32), 0), 0.0);
        }
        // Lipschitz: a step of h changes the value by a bounded multiple of h, across
        // cell borders too.
        let n = noise(NoiseKind::Perlin);
        let h = 1e-3;
        for uv in grid() {
            let d = (n.value(uv + Vec2::new(h, 0.0)) - n.value(uv)).abs()
                + (n.value(uv + Vec2::new(0.0, h)) - n.value(uv)).abs();
            assert!(d < 60.0 * h, "jump of {d} at {uv}");
        }
    }

    #[test]
    fn worley_is_zero_at_a_feature_point_and_continuous() {
        let h = hash(2, 5, 0x5eed);
        let feature = Vec2::new(2.0 + unit(h), 5.0 + unit(hash(h as i64, 0, 1)));
        assert!(worley_f1(feature) < 1e-6);
        let n = noise(NoiseKind::Worley);
        for uv in grid() {
            let d = (n.value(uv + Vec2::new(1e-3, 0.0)) - n.value(uv)).abs();
            assert!(d <= 1e-3 * n.scale * 1.01, "jump of {d} at {uv}");
        }
    }

    #[test]
    fn sin_follows_the_formula() {
        let n = Noise { kind: NoiseKind::Sin, scale: 2.0, low: Rgb::ZERO, high: Rgb::ONE };
        assert!((n.value(Vec2::new(0.0, 0.7)) - 0.5).abs() < 1e-6);
        assert!((n.value(Vec2::new(0.125, 0.0)) - 1.0).abs() < 1e-6);
        assert!((n.value(Vec2::new(0.375, 0.0)) - 0.0).abs() < 1e-6);
    }

    #[test]
    fn far_coordinates_stay_in_range() {
        for kind in [NoiseKind::Perlin, NoiseKind::Worley, NoiseKind::Sin] {
            for x in [1e7f32, -3e9, 1e30, f32::MAX] {
                let t = noise(kind).value(Vec2::new(x, -x));
                assert!((0.0..=1.0).contains(&t), "{kind:?} at {x}: {t}");
            }
        }
    }
}
