//! Lights that Whitted sums one shadow ray each: point, spot and directional.
//! Conventions are those of `docs/scene-format.md`: intensities in W/sr, irradiance in
//! W/m^2, and a light's `direction` is the way its light travels.

use crate::math::{Rgb, Vec3};

#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    Point {
        position: Vec3,
        intensity: Rgb,
    },
    /// `cos_inner`, `cos_outer`: cosines of `cone_angle` and `falloff_angle`, measured
    /// from the axis.
    Spot {
        position: Vec3,
        direction: Vec3,
        intensity: Rgb,
        cos_inner: f32,
        cos_outer: f32,
    },
    Directional {
        direction: Vec3,
        irradiance: Rgb,
    },
}

/// What a light delivers to a point: the unit direction toward it, the distance a
/// shadow ray must cover (infinite for a directional light), and the irradiance on a
/// surface facing it (before the cosine at the receiver).
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    pub wi: Vec3,
    pub distance: f32,
    pub irradiance: Rgb,
}

impl Light {
    #[inline]
    pub fn sample(&self, p: Vec3) -> LightSample {
        match *self {
            Light::Point { position, intensity } => {
                let (wi, distance) = toward(p, position);
                LightSample { wi, distance, irradiance: intensity / (distance * distance) }
            }
            Light::Spot { position, direction, intensity, cos_inner, cos_outer } => {
                let (wi, distance) = toward(p, position);
                let cos = (-wi).dot(direction);
                let falloff = smoothstep(cos_outer, cos_inner, cos);
                LightSample {
                    wi,
                    distance,
                    irradiance: intensity * (falloff / (distance * distance)),
                }
            }
            Light::Directional { direction, irradiance } => {
                LightSample { wi: -direction, distance: f32::INFINITY, irradiance }
            }
        }
    }
}

#[inline]
fn toward(p: Vec3, light: Vec3) -> (Vec3, f32) {
    let to = light - p;
    let distance = to.length();
    (to / distance, distance)
}

/// 0 below `lo`, 1 above `hi`, Hermite between; a step at `lo` when the two are equal.
#[inline]
fn smoothstep(lo: f32, hi: f32, x: f32) -> f32 {
    if hi <= lo {
        return if x >= lo { 1.0 } else { 0.0 };
    }
    let t = ((x - lo) / (hi - lo)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn point_light_falls_off_with_the_square() {
        let l = Light::Point { position: Vec3::new(0.0, 2.0, 0.0), intensity: Rgb::splat(8.0) };
        let s = l.sample(Vec3::ZERO);
        assert_relative_eq!(s.irradiance.x, 2.0);
        assert_relative_eq!(s.distance, 2.0);
        assert_eq!(s.wi, Vec3::Y);
    }

    #[test]
    fn spot_cone_and_falloff() {
        let (inner, outer) = (20f32.to_radians().cos(), 30f32.to_radians().cos());
        let l = Light::Spot {
            position: Vec3::new(0.0, 1.0, 0.0),
            direction: Vec3::NEG_Y,
            intensity: Rgb::ONE,
            cos_inner: inner,
            cos_outer: outer,
        };
        let at = |deg: f32| l.sample(Vec3::new(deg.to_radians().tan(), 0.0, 0.0)).irradiance.x;
        assert_relative_eq!(at(0.0), 1.0);
        assert_relative_eq!(at(10.0), 10f32.to_radians().cos().powi(2), max_relative = 1e-5);
        assert_eq!(at(31.0), 0.0);
        let mid = at(25.0);
        assert!(mid > 0.0 && mid < at(19.0));
    }

    #[test]
    fn directional_light_comes_from_against_its_direction() {
        let l = Light::Directional { direction: Vec3::NEG_Y, irradiance: Rgb::splat(3.0) };
        let s = l.sample(Vec3::new(5.0, 0.0, 1.0));
        assert_eq!(s.wi, Vec3::Y);
        assert!(s.distance.is_infinite());
        assert_eq!(s.irradiance, Rgb::splat(3.0));
    }
}
