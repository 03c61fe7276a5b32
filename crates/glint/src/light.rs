//! Every light, behind one interface: point, spot and directional lights (deltas), area
//! lights (an emissive primitive that can sample itself) and the sky. Each answers
//! `sample_li` (a direction toward it from a point, the light arriving along it, and the
//! density of having chosen it) and `pdf_li` (that density for a direction found another
//! way, for multiple importance sampling).
//!
//! Conventions are those of `docs/scene-format.md`: intensities in W/sr, irradiance in
//! W/m^2, radiance in W/(m^2 sr), and a light's `direction` is the way its light travels.
//! The sky is importance-sampled from a table of its radiance (its image, see
//! [`Sky::sampling_table`]) by a piecewise-constant 2D distribution over the
//! equirectangular (u, v), with the `sin(theta)` factor of the map's area on the sphere
//! (pbrt-v4's `ImageInfiniteLight`): `pdf(w) = pdf(u, v) / (2 pi^2 sin(theta))`.
//!
//! # Adding a light
//!
//! 1. A variant of [`Light`] with its parameters; a light that is a primitive names it by
//!    [`PrimId`] (as [`Light::Area`] does), so the path tracer can weigh a hit on it.
//! 2. One arm in `sample_li` and `pdf_li` here (the compiler lists them), and in the
//!    Whitted integrator's choice of which lights it samples.
//! 3. Its parser entry (`desc/parse.rs`) and build step (`build/lights.rs`), and the
//!    viewer's drawing of it (`crates/glint-view/src/scene2d.rs`).

use crate::distribution::Distribution2D;
use crate::geometry::Shape;
use crate::ids::PrimId;
use crate::math::{Rgb, Vec3};
use crate::texture::sky::{sky_direction, sky_uv};
use crate::texture::{Sky, Texture};
use glam::Vec2;
use std::f32::consts::PI;
use std::sync::Arc;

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
    /// The emissive primitive `prim` (its shape copied here so the light samples it
    /// without the scene), shining `radiance` from its front, or both sides: a constant
    /// for the scene file's `emissive`, or a texture over the shape's (u, v) (a glTF
    /// material's emission), read at the sampled point's texture coordinate.
    Area {
        prim: PrimId,
        shape: Shape,
        radiance: Texture,
        two_sided: bool,
    },
    /// The environment of `[sky]`, importance-sampled.
    Sky(SkyLight),
}

/// The sky as a light: its radiance and the distribution its directions are drawn from.
#[derive(Clone, Debug, PartialEq)]
pub struct SkyLight {
    pub sky: Sky,
    distribution: Arc<Distribution2D>,
}

impl SkyLight {
    /// `None` for a sky that is black everywhere (it lights nothing).
    pub fn new(sky: Sky) -> Option<SkyLight> {
        let (table, w, h) = sky.sampling_table();
        let distribution = Distribution2D::new(&table, w, h);
        (distribution.integral() > 0.0)
            .then(|| SkyLight { sky, distribution: Arc::new(distribution) })
    }

    /// A direction from two uniform numbers, and its solid-angle density.
    pub fn sample(&self, u: Vec2) -> Option<(Vec3, f32)> {
        let (uv, pdf_uv) = self.distribution.sample(u);
        let (wi, sin_t) = sky_direction(uv);
        let pdf = pdf_uv / (2.0 * PI * PI * sin_t);
        (pdf > 0.0 && pdf.is_finite()).then_some((wi, pdf))
    }

    /// The solid-angle density of [`SkyLight::sample`] choosing unit direction `wi`.
    pub fn pdf(&self, wi: Vec3) -> f32 {
        let uv = sky_uv(wi);
        let sin_t = (1.0 - wi.y * wi.y).max(0.0).sqrt();
        if sin_t <= 0.0 {
            return 0.0;
        }
        let uv = Vec2::new(uv.x.rem_euclid(1.0), uv.y.clamp(0.0, 1.0));
        self.distribution.pdf(uv) / (2.0 * PI * PI * sin_t)
    }
}

/// Light arriving at a point from one light: the unit direction toward it, the distance a
/// shadow ray must cover (infinite for a directional light and the sky), and what arrives.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    pub wi: Vec3,
    pub distance: f32,
    /// For a delta light (`pdf == 0`), the irradiance on a surface facing it (before the
    /// cosine at the receiver); otherwise the radiance arriving along `wi`.
    pub li: Rgb,
    /// Solid-angle density with which `wi` was chosen; 0 for a delta light.
    pub pdf: f32,
}

impl LightSample {
    /// Whether it came from a point or directional light (no density, no MIS).
    #[inline]
    pub fn is_delta(&self) -> bool {
        self.pdf == 0.0
    }

    /// What reaches a receiver whose normal makes cosine `cos` with `wi`, before the BSDF:
    /// `E cos` for a delta light, `L cos / pdf` for a sampled one.
    #[inline]
    pub fn incident(&self, cos: f32) -> Rgb {
        if self.is_delta() { self.li * cos } else { self.li * (cos / self.pdf) }
    }
}

impl Light {
    /// Whether the light is a point or a direction: it can only be reached by a light
    /// sample, never hit.
    #[inline]
    pub fn is_delta(&self) -> bool {
        match self {
            Light::Point { .. } | Light::Spot { .. } | Light::Directional { .. } => true,
            Light::Area { .. } | Light::Sky(_) => false,
        }
    }

    /// Light toward point `p` from two uniform numbers `u` (delta lights ignore them);
    /// `None` where nothing arrives (behind a one-sided emitter, outside a spot's cone is
    /// a zero, not a `None`).
    #[inline]
    pub fn sample_li(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        match self {
            Light::Point { .. } | Light::Spot { .. } | Light::Directional { .. } => {
                let (wi, distance, irradiance) = self.delta_irradiance(p);
                // A point (or spot) light on the surface itself, or within about 1e-19 of
                // it, where `1 / distance^2` overflows: the singularity of a delta light,
                // which lights nothing measurable (found by the fuzzer: a light at the
                // origin and a plane 1e-37 from it gave infinite samples).
                if !(irradiance.is_finite() && wi.is_finite()) {
                    return None;
                }
                Some(LightSample { wi, distance, li: irradiance, pdf: 0.0 })
            }
            Light::Area { shape, radiance, two_sided, .. } => {
                let s = shape.sample(p, u)?;
                // Emitters shine from their front only, unless two-sided.
                if s.pdf <= 0.0 || !(*two_sided || s.n.dot(s.wi) < 0.0) {
                    return None;
                }
                // The point is chosen by area whatever the texture holds, so the density
                // (and the MIS weight of a hit on the emitter) is the untextured one; the
                // radiance is read where the point landed, at the finest texture level
                // (a point has no footprint).
                let li = match radiance {
                    Texture::Constant(c) => *c,
                    t => t.eval(shape.uv_at(s.p, s.n)),
                };
                Some(LightSample { wi: s.wi, distance: s.distance, li, pdf: s.pdf })
            }
            Light::Sky(sky) => {
                let (wi, pdf) = sky.sample(u)?;
                Some(LightSample { wi, distance: f32::INFINITY, li: sky.sky.radiance(wi), pdf })
            }
        }
    }

    /// The solid-angle density of `sample_li` from `r` choosing direction `wi`, which
    /// meets the light at `p` with unit normal `n` (for an area light; the sky ignores
    /// them); 0 for delta lights.
    #[inline]
    pub fn pdf_li(&self, r: Vec3, wi: Vec3, p: Vec3, n: Vec3) -> f32 {
        match self {
            Light::Point { .. } | Light::Spot { .. } | Light::Directional { .. } => 0.0,
            Light::Area { shape, .. } => shape.pdf(r, p, n),
            Light::Sky(sky) => sky.pdf(wi),
        }
    }

    /// A delta light's direction from `p`, its distance and its irradiance at `p`.
    #[inline]
    fn delta_irradiance(&self, p: Vec3) -> (Vec3, f32, Rgb) {
        match *self {
            Light::Point { position, intensity } => {
                let (wi, distance) = toward(p, position);
                (wi, distance, intensity / (distance * distance))
            }
            Light::Spot { position, direction, intensity, cos_inner, cos_outer } => {
                let (wi, distance) = toward(p, position);
                let cos = (-wi).dot(direction);
                let falloff = smoothstep(cos_outer, cos_inner, cos);
                (wi, distance, intensity * (falloff / (distance * distance)))
            }
            Light::Directional { direction, irradiance } => (-direction, f32::INFINITY, irradiance),
            Light::Area { .. } | Light::Sky(_) => (Vec3::ZERO, 0.0, Rgb::ZERO),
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
        let s = l.sample_li(Vec3::ZERO, Vec2::ZERO).unwrap();
        assert_relative_eq!(s.li.x, 2.0);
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
        let at = |deg: f32| {
            l.sample_li(Vec3::new(deg.to_radians().tan(), 0.0, 0.0), Vec2::ZERO).unwrap().li.x
        };
        assert_relative_eq!(at(0.0), 1.0);
        assert_relative_eq!(at(10.0), 10f32.to_radians().cos().powi(2), max_relative = 1e-5);
        assert_eq!(at(31.0), 0.0);
        let mid = at(25.0);
        assert!(mid > 0.0 && mid < at(19.0));
    }

    #[test]
    fn directional_light_comes_from_against_its_direction() {
        let l = Light::Directional { direction: Vec3::NEG_Y, irradiance: Rgb::splat(3.0) };
        let s = l.sample_li(Vec3::new(5.0, 0.0, 1.0), Vec2::ZERO).unwrap();
        assert_eq!(s.wi, Vec3::Y);
        assert!(s.distance.is_infinite());
        assert_eq!(s.li, Rgb::splat(3.0));
    }

    fn sky_with_a_sun() -> Sky {
        // 64 x 32: a dim blue everywhere and a bright 2 x 2 texel sun.
        let (w, h) = (64usize, 32usize);
        let mut px = vec![[0.1f32, 0.2, 0.4]; w * h];
        for (y, x) in [(8, 40), (8, 41), (9, 40), (9, 41)] {
            px[y * w + x] = [500.0, 480.0, 450.0];
        }
        let image = crate::texture::Image::from_rows_top_down(w as u32, h as u32, px).unwrap();
        Sky::Image { image: Arc::new(image), scale: 1.0 }
    }

    #[test]
    fn the_sky_pdf_integrates_to_one_over_the_sphere() {
        let light = SkyLight::new(sky_with_a_sun()).unwrap();
        // Midpoint rule in (theta, phi) with dw = sin(theta) dtheta dphi, which also
        // cancels the 1 / sin(theta) of the density at the poles.
        let n = 2000;
        let mut sum = 0f64;
        for i in 0..n {
            for j in 0..n {
                let theta = std::f64::consts::PI * (i as f64 + 0.5) / n as f64;
                let phi = 2.0 * std::f64::consts::PI * (j as f64 + 0.5) / n as f64;
                let (st, ct) = theta.sin_cos();
                let w = Vec3::new((st * phi.cos()) as f32, ct as f32, (st * phi.sin()) as f32);
                let dw = st * std::f64::consts::PI * 2.0 * std::f64::consts::PI / (n * n) as f64;
                sum += light.pdf(w) as f64 * dw;
            }
        }
        assert!((sum - 1.0).abs() < 2e-3, "{sum}");
    }

    #[test]
    fn sky_sampling_matches_its_pdf_and_is_drawn_to_the_sun() {
        let light = SkyLight::new(sky_with_a_sun()).unwrap();
        // Through the BSDF tests' chi-square test, over the sphere of directions, on a sky
        // that varies smoothly (the test integrates the pdf over its cells by a midpoint
        // rule, which a sun's sharp edges would defeat).
        let (w, h) = (64usize, 32usize);
        let px = (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f32 / w as f32, (i / w) as f32 / h as f32);
                [0.2 + 2.0 * x * (1.0 - y); 3]
            })
            .collect();
        let image = crate::texture::Image::from_rows_top_down(w as u32, h as u32, px).unwrap();
        let smooth = SkyLight::new(Sky::Image { image: Arc::new(image), scale: 1.0 }).unwrap();
        crate::material::chi2::chi2_test(
            |_, u| smooth.sample(u).map(|(w, _)| w),
            |w| smooth.pdf(w),
            "sky light",
        );
        // Each sample's density is what pdf says.
        let mut rng = crate::test_rng::Rng(99);
        let mut near_sun = 0;
        let sun = sky_direction(Vec2::new(41.0 / 64.0, 9.0 / 32.0)).0;
        for _ in 0..10_000 {
            let (w, pdf) = light.sample(Vec2::new(rng.next(), rng.next())).unwrap();
            assert!((pdf - light.pdf(w)).abs() <= 2e-3 * pdf, "{pdf} vs {}", light.pdf(w));
            near_sun += (w.dot(sun) > 0.99) as u32;
        }
        // Uniform sampling would put 0.5% of the directions within 8 degrees of the sun
        // (50 of 10 000); the sun, 4 texels of 500 against 2044 of about 0.2, has most of
        // the power.
        assert!(near_sun > 5000, "{near_sun}");
    }

    #[test]
    fn area_light_samples_its_shape_from_the_front_only() {
        let quad =
            crate::geometry::Quad::new(Vec3::new(-1.0, 2.0, -1.0), Vec3::Z * 2.0, Vec3::X * 2.0);
        let light = Light::Area {
            prim: PrimId(0),
            shape: Shape::Quad(quad.unwrap()),
            radiance: Texture::Constant(Rgb::splat(3.0)),
            two_sided: false,
        };
        // Its front is +y (edge_u x edge_v = z x x = y): it lights what is above it only.
        assert!(light.sample_li(Vec3::ZERO, Vec2::splat(0.5)).is_none());
        let s = light.sample_li(Vec3::new(0.0, 4.0, 0.0), Vec2::splat(0.5)).unwrap();
        assert_eq!(s.li, Rgb::splat(3.0));
        // A point 2 above the centre of a 2 x 2 quad: pdf = d^2 / (cos A) = 4 / 4.
        assert!((s.pdf - 1.0).abs() < 1e-5, "{}", s.pdf);
    }
}
