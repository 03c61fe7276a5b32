//! The BSDF: what a material does to light at one surface point, its textures already
//! read. Integrators see only this type: `eval`, `pdf`, `sample` and `is_delta`, never a
//! material kind.
//!
//! Conventions (Mitsuba's): `wo` and `wi` are unit vectors pointing away from the surface,
//! `wo` toward the viewer and `wi` toward the light. The [`Bsdf`] takes and returns world
//! directions; each smooth lobe works in the local shading [`Frame`] (`z` the shading
//! normal on the side of `wo`, so `cos theta = w.z`). A delta lobe's direction (mirror,
//! refraction) is computed from the world normal `frame.z` itself: it is exact in either
//! frame, and this keeps it bit for bit the direction the integrators always traced.
//!
//! # Adding a lobe
//!
//! 1. A variant of [`Lobe`] holding the lobe's parameters with its textures evaluated
//!    (as `Metal { reflectance, lobe: MetalLobe }` and `RoughDielectric(RoughDielectricLobe)`
//!    for scene format 1.1, their math in `material/microfacet.rs`), each a type with
//!    `eval(wo, wi)`, `pdf(wo, wi)` and `sample(wo, ...)`, all in the local frame.
//! 2. One arm in each of [`Lobe::eval`], [`Lobe::pdf`], [`Lobe::sample_local`] and
//!    [`Lobe::is_delta`] (the compiler lists them; nothing falls through to Lambert).
//! 3. Its `Material` variant, each texture a [`crate::ids::TextureId`] into the scene's
//!    one table `Scene::textures` (`build/materials.rs` adds constant colours and normal
//!    maps to it with `add_texture`; a named `[[textures]]` entry `i` is `TextureId(i)`),
//!    and the arm of [`super::Material::bsdf`] that reads them through the table into the
//!    lobe; `Material::colour` (behind `needs_uv`/`needs_footprint`) for its texture.
//! 4. Tests: `super::chi2::check_lobe` (sampling against the pdf) and
//!    `super::chi2::furnace` (energy) on a few (wo, parameter) pairs.
//!
//! A rough dielectric transmits: its `LocalSample` sets `transmitted` and its `wi` lies
//! below the local horizon (`wi.z < 0`); the integrators then switch the medium, as for
//! the smooth dielectric. `eta` in the lobe is the ratio of the index on the far side to
//! the index on `wo`'s side, as [`Lobe::Dielectric`] has it.

use super::gltf_pbr::GltfPbrLobe;
use super::microfacet::{MetalLobe, RoughDielectricLobe};
use super::{fresnel_dielectric, reflect, refract};
use crate::math::{Frame, Rgb, Vec3, luminance};
use crate::sampling::cosine_hemisphere;
use glam::Vec2;
use std::f32::consts::PI;

/// One scattering lobe with its parameters at the point (textures read).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Lobe {
    /// `albedo / pi`.
    Lambert { albedo: Rgb },
    /// Energy-normalised Phong: `albedo / pi + specular * (n + 2) / (2 pi) * cos(alpha)^n`,
    /// `alpha` the angle between `wo` and the mirrored `wi`.
    Phong { albedo: Rgb, specular: Rgb, exponent: f32 },
    /// A perfect mirror.
    Mirror { reflectance: Rgb },
    /// A smooth dielectric interface: exact Fresnel reflection and refraction. `eta` is the
    /// index on the far side over the index on `wo`'s side.
    Dielectric { eta: f32 },
    /// GGX metal (scene format 1.1): `reflectance` times the scalar lobe, never a delta
    /// ([`super::Material::bsdf`] makes roughness 0 a [`Lobe::Mirror`]).
    Metal { reflectance: Rgb, lobe: MetalLobe },
    /// GGX rough dielectric (1.1), never a delta (roughness 0 is [`Lobe::Dielectric`]).
    /// Its `ior` is the `eta` of [`Lobe::Dielectric`]: the index on the far side over the
    /// index on `wo`'s side, so that the lobe's `z > 0` side is always `wo`'s.
    RoughDielectric(RoughDielectricLobe),
    /// glTF's metallic-roughness BRDF (appendix B): a GGX metal and a Fresnel-weighted GGX
    /// coat over Lambert, mixed by `metallic` (`material/gltf_pbr.rs`); never a delta.
    GltfPbr(GltfPbrLobe),
}

/// A direction sampled in the local frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalSample {
    /// Local direction toward the light.
    pub wi: Vec3,
    /// `f * |cos theta_i| / pdf`: what the path's throughput is multiplied by.
    pub weight: Rgb,
    /// Solid-angle density of `wi`; for a delta lobe, the probability of the branch chosen.
    pub pdf: f32,
    /// Whether the light passes through the surface (`wi` below the local horizon).
    pub transmitted: bool,
}

/// A sampled direction in world space, from [`Bsdf::sample`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    pub wi: Vec3,
    pub weight: Rgb,
    pub pdf: f32,
    /// Chosen by a delta lobe: no light sample could have found it (MIS weight 1).
    pub delta: bool,
    pub transmitted: bool,
}

/// A delta lobe's direction with its weight (Whitted follows every one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeltaBranch {
    pub wi: Vec3,
    pub weight: Rgb,
    pub transmitted: bool,
}

/// A material at one surface point: its lobe in the shading frame.
#[derive(Clone, Copy, Debug)]
pub struct Bsdf {
    pub frame: Frame,
    pub lobe: Lobe,
}

impl Bsdf {
    pub fn new(frame: Frame, lobe: Lobe) -> Bsdf {
        Bsdf { frame, lobe }
    }

    /// The shading normal, on the side of `wo`.
    #[inline]
    pub fn n(&self) -> Vec3 {
        self.frame.z
    }

    /// Whether every direction it scatters to is a delta (mirror, smooth glass): it has no
    /// value to evaluate, so lights are not sampled for it.
    #[inline]
    pub fn is_delta(&self) -> bool {
        self.lobe.is_delta()
    }

    /// The BSDF value for world directions `wo`, `wi` (without the cosine); 0 for a delta
    /// lobe and for `wi` on the wrong side.
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        if let Lobe::Lambert { albedo } = self.lobe {
            // Lambert reads only the two cosines: the local `z` of each direction, the
            // same dot products `to_local` makes, without the four others; and called
            // here rather than through the whole match, which the hot loops that call
            // this (Whitted's shadow packets) do not inline.
            return lambert(albedo, wo.dot(self.frame.z), wi.dot(self.frame.z));
        }
        self.lobe.eval(self.frame.to_local(wo), self.frame.to_local(wi))
    }

    /// The solid-angle density with which [`Bsdf::sample`] picks `wi`; 0 for a delta lobe.
    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.lobe.pdf(self.frame.to_local(wo), self.frame.to_local(wi))
    }

    /// A direction toward the light for `wo`, from a uniform number `uc` (which lobe, or
    /// reflect or refract) and two more `u` (the direction in it).
    #[inline]
    pub fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        if self.is_delta() {
            // As the branches Whitted follows, one chosen by its weight's luminance.
            let [a, b] = self.delta_branches(wo);
            let pa = match (a, b) {
                (Some(a), Some(b)) => {
                    let (la, lb) = (self.branch_choice(&a), self.branch_choice(&b));
                    if la + lb > 0.0 { la / (la + lb) } else { 1.0 }
                }
                (Some(_), None) => 1.0,
                (None, _) => 0.0,
            };
            let (branch, p) = if uc < pa { (a?, pa) } else { (b?, 1.0 - pa) };
            return Some(BsdfSample {
                wi: branch.wi,
                weight: branch.weight / p,
                pdf: p,
                delta: true,
                transmitted: branch.transmitted,
            });
        }
        let s = self.lobe.sample_local(self.frame.to_local(wo), uc, u)?;
        Some(BsdfSample {
            wi: self.frame.to_world(s.wi),
            weight: s.weight,
            pdf: s.pdf,
            delta: false,
            transmitted: s.transmitted,
        })
    }

    /// How likely a delta branch is chosen: its Fresnel weight for glass (so the weight
    /// after dividing is exactly 1), its luminance otherwise.
    fn branch_choice(&self, b: &DeltaBranch) -> f32 {
        match self.lobe {
            Lobe::Dielectric { .. } => b.weight.x,
            Lobe::Lambert { .. }
            | Lobe::Phong { .. }
            | Lobe::Mirror { .. }
            | Lobe::Metal { .. }
            | Lobe::RoughDielectric(_)
            | Lobe::GltfPbr(_) => luminance(b.weight),
        }
    }

    /// Every direction a delta lobe scatters `wo` to, with its weight (`None` entries: no
    /// such branch, or a weight of zero). Smooth lobes have none.
    pub fn delta_branches(&self, wo: Vec3) -> [Option<DeltaBranch>; 2] {
        let n = self.frame.z;
        match self.lobe {
            Lobe::Lambert { .. }
            | Lobe::Phong { .. }
            | Lobe::Metal { .. }
            | Lobe::RoughDielectric(_)
            | Lobe::GltfPbr(_) => [None, None],
            Lobe::Mirror { reflectance } => {
                let r = (reflectance != Rgb::ZERO).then(|| DeltaBranch {
                    wi: reflect(wo, n),
                    weight: reflectance,
                    transmitted: false,
                });
                [r, None]
            }
            Lobe::Dielectric { eta } => {
                let f = fresnel_dielectric(wo.dot(n), eta);
                let r = (f > 0.0).then(|| DeltaBranch {
                    wi: reflect(wo, n),
                    weight: Rgb::splat(f),
                    transmitted: false,
                });
                let t = if f < 1.0 { refract(wo, n, eta) } else { None };
                let t =
                    t.map(|wi| DeltaBranch { wi, weight: Rgb::splat(1.0 - f), transmitted: true });
                [r, t]
            }
        }
    }

    /// Whether it can send light through the surface: lights on the far side of the
    /// shading normal are then sampled too.
    #[inline]
    pub fn transmits(&self) -> bool {
        match self.lobe {
            Lobe::Dielectric { .. } | Lobe::RoughDielectric(_) => true,
            Lobe::GltfPbr(l) => l.transmits(),
            Lobe::Lambert { .. }
            | Lobe::Phong { .. }
            | Lobe::Mirror { .. }
            | Lobe::Metal { .. } => false,
        }
    }

    /// The BSDF as Whitted renders it: a rough dielectric as the smooth one of the same
    /// index (scene format 1.1, "Whitted, exactly"); a glTF lobe with transmission as its
    /// reflection per light plus a smooth refraction branch
    /// ([`Bsdf::whitted_refraction`], [`GltfPbrLobe::for_whitted`]); every other lobe as
    /// it is (a rough metal is evaluated per light like phong).
    #[inline]
    pub fn for_whitted(mut self) -> Bsdf {
        // In place: it runs at every Whitted hit, and rebuilding the whole `Bsdf` in each
        // arm costs a copy of it for every material.
        match &mut self.lobe {
            Lobe::RoughDielectric(l) => self.lobe = Lobe::Dielectric { eta: l.ior },
            Lobe::GltfPbr(l) => *l = l.for_whitted(),
            Lobe::Lambert { .. }
            | Lobe::Phong { .. }
            | Lobe::Mirror { .. }
            | Lobe::Dielectric { .. }
            | Lobe::Metal { .. } => {}
        }
        self
    }

    /// The one branch Whitted follows from a smooth BSDF besides its lights: the smooth
    /// refraction of a transmissive glTF texel read by [`Bsdf::for_whitted`] (world
    /// direction, weight). `None` for every other BSDF.
    #[inline]
    pub fn whitted_refraction(&self, wo: Vec3) -> Option<DeltaBranch> {
        let Lobe::GltfPbr(l) = self.lobe else { return None };
        let (wi, weight) = l.whitted_refraction(self.frame.to_local(wo))?;
        Some(DeltaBranch { wi: self.frame.to_world(wi), weight, transmitted: true })
    }

    /// The part of the BSDF that Whitted's ambient term lights: the diffuse albedo.
    pub fn diffuse_albedo(&self) -> Rgb {
        match self.lobe {
            Lobe::Lambert { albedo } | Lobe::Phong { albedo, .. } => albedo,
            // The dielectric part's diffuse base.
            Lobe::GltfPbr(l) => l.base() * (1.0 - l.metallic),
            // A metal has no albedo for `ambient` to act on (the format's Whitted rule).
            Lobe::Mirror { .. }
            | Lobe::Dielectric { .. }
            | Lobe::Metal { .. }
            | Lobe::RoughDielectric(_) => Rgb::ZERO,
        }
    }
}

impl Lobe {
    /// Whether the lobe scatters into discrete directions only.
    pub fn is_delta(&self) -> bool {
        match self {
            Lobe::Lambert { .. } | Lobe::Phong { .. } | Lobe::GltfPbr(_) => false,
            Lobe::Mirror { .. } | Lobe::Dielectric { .. } => true,
            Lobe::Metal { lobe, .. } => lobe.is_delta(),
            Lobe::RoughDielectric(lobe) => lobe.is_delta(),
        }
    }

    /// The value for local directions (no cosine).
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        match *self {
            Lobe::Lambert { albedo } => lambert(albedo, wo.z, wi.z),
            Lobe::Phong { albedo, specular, exponent } => {
                if !(wi.z > 0.0 && wo.z > 0.0) {
                    return Rgb::ZERO;
                }
                let cos_alpha = mirror_z(wi).dot(wo).max(0.0);
                albedo * (1.0 / PI)
                    + specular * ((exponent + 2.0) / (2.0 * PI) * cos_alpha.powf(exponent))
            }
            Lobe::Metal { reflectance, lobe } => reflectance * lobe.eval(wo, wi),
            Lobe::RoughDielectric(lobe) => Rgb::splat(lobe.eval(wo, wi)),
            Lobe::GltfPbr(lobe) => lobe.eval(wo, wi),
            Lobe::Mirror { .. } | Lobe::Dielectric { .. } => Rgb::ZERO,
        }
    }

    /// The solid-angle density of [`Lobe::sample_local`] choosing `wi`.
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        match *self {
            Lobe::Lambert { .. } => {
                if wi.z > 0.0 && wo.z > 0.0 {
                    wi.z / PI
                } else {
                    0.0
                }
            }
            Lobe::Phong { albedo, specular, exponent } => {
                if !(wi.z > 0.0 && wo.z > 0.0) {
                    return 0.0;
                }
                let pd = phong_diffuse_probability(albedo, specular);
                let cos_alpha = mirror_z(wo).dot(wi).max(0.0);
                pd * wi.z / PI
                    + (1.0 - pd) * (exponent + 1.0) / (2.0 * PI) * cos_alpha.powf(exponent)
            }
            Lobe::Metal { lobe, .. } => lobe.pdf(wo, wi),
            Lobe::RoughDielectric(lobe) => lobe.pdf(wo, wi),
            Lobe::GltfPbr(lobe) => lobe.pdf(wo, wi),
            Lobe::Mirror { .. } | Lobe::Dielectric { .. } => 0.0,
        }
    }

    /// A local direction for local `wo`; `None` below the surface or where the density is
    /// zero. Delta lobes are sampled by [`Bsdf::sample`] from their branches.
    pub fn sample_local(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<LocalSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let u = u.min(Vec2::splat(1.0 - f32::EPSILON));
        let wi = match *self {
            Lobe::Lambert { .. } => cosine_hemisphere(u),
            Lobe::Phong { albedo, specular, exponent } => {
                if uc < phong_diffuse_probability(albedo, specular) {
                    cosine_hemisphere(u)
                } else {
                    // cos^n around the mirror direction of wo.
                    let cos = u.x.powf(1.0 / (exponent + 1.0));
                    let sin = (1.0 - cos * cos).max(0.0).sqrt();
                    let phi = 2.0 * PI * u.y;
                    let local = Vec3::new(sin * phi.cos(), sin * phi.sin(), cos);
                    Frame::from_z(mirror_z(wo)).to_world(local)
                }
            }
            // Visible-normal sampling (Heitz 2018); the weight is the lobe's own.
            Lobe::Metal { reflectance, lobe } => {
                let s = lobe.sample(wo, u)?;
                let weight = reflectance * s.weight;
                return Some(LocalSample { wi: s.wi, weight, pdf: s.pdf, transmitted: false });
            }
            Lobe::RoughDielectric(lobe) => {
                let s = lobe.sample(wo, u, uc)?;
                let (weight, transmitted) = (Rgb::splat(s.weight), s.wi.z < 0.0);
                return Some(LocalSample { wi: s.wi, weight, pdf: s.pdf, transmitted });
            }
            // The mixture of the specular and diffuse lobes; the weight is the whole's.
            Lobe::GltfPbr(lobe) => {
                let (wi, weight, pdf) = lobe.sample(wo, uc, u)?;
                return Some(LocalSample { wi, weight, pdf, transmitted: wi.z < 0.0 });
            }
            Lobe::Mirror { .. } | Lobe::Dielectric { .. } => return None,
        };
        let pdf = self.pdf(wo, wi);
        if pdf.is_nan() || pdf <= 0.0 {
            return None;
        }
        let weight = self.eval(wo, wi) * (wi.z / pdf);
        Some(LocalSample { wi, weight, pdf, transmitted: false })
    }
}

/// Lambert's value, `albedo / pi` where `wo` and `wi` are both above the surface (their
/// cosines `cos_o` and `cos_i` positive), else 0.
#[inline]
fn lambert(albedo: Rgb, cos_o: f32, cos_i: f32) -> Rgb {
    if cos_i > 0.0 && cos_o > 0.0 { albedo * (1.0 / PI) } else { Rgb::ZERO }
}

/// The mirror image of a local direction about the normal `z`.
#[inline]
fn mirror_z(w: Vec3) -> Vec3 {
    Vec3::new(-w.x, -w.y, w.z)
}

/// Probability of sampling Phong's diffuse lobe: by luminance of the two albedos.
fn phong_diffuse_probability(albedo: Rgb, specular: Rgb) -> f32 {
    let (d, s) = (luminance(albedo), luminance(specular));
    if d + s > 0.0 { d / (d + s) } else { 1.0 }
}

#[cfg(test)]
mod tests {
    use super::super::chi2::{check_lobe, furnace, quadrature_albedo};
    use super::*;
    use approx::assert_relative_eq;

    fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
        let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
        Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
    }

    #[test]
    fn lambert_is_albedo_over_pi() {
        let l = Lobe::Lambert { albedo: Rgb::splat(0.5) };
        assert_relative_eq!(l.eval(Vec3::Z, Vec3::new(0.6, 0.0, 0.8)).x, 0.5 / PI);
        assert_eq!(l.eval(Vec3::Z, Vec3::new(0.6, 0.0, -0.8)), Rgb::ZERO);
    }

    #[test]
    fn phong_peak_is_on_the_mirror_direction() {
        let m = Lobe::Phong { albedo: Rgb::ZERO, specular: Rgb::ONE, exponent: 10.0 };
        let wi = Vec3::new(0.6, 0.0, 0.8);
        let wo = Vec3::new(-0.6, 0.0, 0.8);
        assert_relative_eq!(m.eval(wo, wi).x, 12.0 / (2.0 * PI), max_relative = 1e-5);
        assert!(m.eval(Vec3::new(0.0, 0.6, 0.8), wi).x < m.eval(wo, wi).x * 0.1);
    }

    #[test]
    fn phong_reflects_no_more_than_it_receives() {
        // Directional albedo of the specular lobe at normal incidence, by quadrature.
        let m = Lobe::Phong { albedo: Rgb::ZERO, specular: Rgb::ONE, exponent: 20.0 };
        let a = quadrature_albedo(&m, Vec3::Z);
        assert!(a <= 1.0 && a > 0.85, "{a}");
    }

    #[test]
    fn sampling_matches_the_pdf_chi_square() {
        let lobes = [
            Lobe::Lambert { albedo: Rgb::splat(0.7) },
            Lobe::Phong { albedo: Rgb::splat(0.4), specular: Rgb::splat(0.4), exponent: 20.0 },
            Lobe::Phong { albedo: Rgb::splat(0.05), specular: Rgb::splat(0.6), exponent: 3.0 },
        ];
        for lobe in lobes {
            for wo in [dir(0.0, 0.0), dir(40.0, 30.0), dir(80.0, 200.0)] {
                check_lobe(&lobe, wo);
            }
        }
    }

    #[test]
    fn furnace_each_lobe_reflects_what_quadrature_says_and_no_more_than_it_receives() {
        // White Lambert: exactly 1 at any angle.
        let white = Lobe::Lambert { albedo: Rgb::ONE };
        for wo in [dir(0.0, 0.0), dir(60.0, 10.0), dir(85.0, 0.0)] {
            let e = furnace(&white, wo);
            assert!((e - 1.0).abs() < 1e-3, "lambert {e}");
        }
        // Phong: the sampled estimate equals the quadrature of f cos, and stays <= 1.
        let phong =
            Lobe::Phong { albedo: Rgb::splat(0.5), specular: Rgb::splat(0.5), exponent: 30.0 };
        for wo in [dir(0.0, 0.0), dir(45.0, 10.0), dir(80.0, 0.0)] {
            let (e, q) = (furnace(&phong, wo), quadrature_albedo(&phong, wo));
            assert!((e - q).abs() < 0.01 * q.max(0.1) && e <= 1.0 + 1e-3, "phong {e} vs {q}");
        }
    }

    #[test]
    fn ggx_lobes_sample_their_pdf_through_the_lobe() {
        // The microfacet lobes as the path tracer sees them: `Lobe::sample_local` (the
        // metal's colour and the dielectric's transmission flag included) against the pdf.
        let lobes = [
            Lobe::Metal { reflectance: Rgb::new(0.9, 0.6, 0.3), lobe: MetalLobe::new(0.5) },
            Lobe::RoughDielectric(RoughDielectricLobe::new(1.5, 0.5)),
            // From inside the glass: eta < 1, total internal reflection beyond ~42 degrees.
            Lobe::RoughDielectric(RoughDielectricLobe::new(1.0 / 1.5, 0.4)),
        ];
        for lobe in lobes {
            check_lobe(&lobe, dir(50.0, 30.0));
        }
        let glass = Lobe::RoughDielectric(RoughDielectricLobe::new(1.5, 0.3));
        let mut transmitted = 0;
        for i in 0..64 {
            let u = Vec2::new((i % 8) as f32 / 8.0 + 0.06, (i / 8) as f32 / 8.0 + 0.06);
            if let Some(s) = glass.sample_local(dir(20.0, 0.0), 0.9, u) {
                assert_eq!(s.transmitted, s.wi.z < 0.0);
                transmitted += s.transmitted as u32;
            }
        }
        // uc = 0.9 is above F (about 0.04 at 20 degrees): refraction nearly every time.
        assert!(transmitted > 48, "{transmitted}");
    }

    #[test]
    fn the_narrowest_ggx_lobes_give_finite_samples_and_densities() {
        // Roughness 0.01 is the narrowest alpha (MIN_ALPHA, 1e-4), which a glTF surface
        // of roughness 0 is also given; its D once overflowed at the pole, so nearly
        // every specular sample weighed NaN (found by the glTF fuzz target's seeds).
        let base = Rgb::new(0.9, 0.2, 0.1);
        let lobes = [
            Lobe::Metal { reflectance: base, lobe: MetalLobe::new(0.01) },
            Lobe::RoughDielectric(RoughDielectricLobe::new(1.5, 0.01)),
            Lobe::RoughDielectric(RoughDielectricLobe::new(1.0 / 1.5, 0.01)),
            Lobe::GltfPbr(GltfPbrLobe::new(base, 0.0, 0.0, 1.5)),
            Lobe::GltfPbr(GltfPbrLobe::new(base, 1.0, 0.0, 1.5)),
            Lobe::GltfPbr(GltfPbrLobe::new(base, 0.3, 0.0, 1.5).with_transmission(0.7, 1.5)),
        ];
        let mut rng = crate::test_rng::Rng(12345);
        for lobe in lobes {
            let mut sampled = 0;
            for _ in 0..20_000 {
                let mut wo = rng.dir();
                wo.z = wo.z.abs();
                let u = Vec2::new(rng.next(), rng.next());
                let Some(s) = lobe.sample_local(wo, rng.next(), u) else { continue };
                sampled += 1;
                let (f, pdf) = (lobe.eval(wo, s.wi), lobe.pdf(wo, s.wi));
                // The path tracer squares densities for its MIS weights.
                let finite = s.weight.is_finite() && (s.pdf * s.pdf).is_finite();
                assert!(finite && f.is_finite() && pdf.is_finite(), "{lobe:?} {wo:?}: {s:?}");
            }
            assert!(sampled > 5_000, "{lobe:?}: {sampled} samples");
        }
    }

    #[test]
    fn whitted_reads_rough_glass_as_the_smooth_glass_of_its_eta() {
        let frame = Frame::from_z(Vec3::Z);
        // From inside (eta = 1 / 1.5), as Material::bsdf builds it for a back-side hit.
        let rough =
            Bsdf::new(frame, Lobe::RoughDielectric(RoughDielectricLobe::new(1.0 / 1.5, 0.4)));
        assert!(!rough.is_delta() && rough.transmits());
        let w = rough.for_whitted();
        assert_eq!(w.lobe, Lobe::Dielectric { eta: 1.0 / 1.5 });
        // 30 degrees from inside is below the critical angle (41.8): both branches, R + T = 1.
        let [r, t] = w.delta_branches(dir(30.0, 0.0));
        assert_relative_eq!(r.unwrap().weight.x + t.unwrap().weight.x, 1.0);
        // A rough metal stays what it is: Whitted evaluates it per light.
        let metal = Lobe::Metal { reflectance: Rgb::ONE, lobe: MetalLobe::new(0.3) };
        assert_eq!(Bsdf::new(frame, metal).for_whitted().lobe, metal);
        assert_eq!(Bsdf::new(frame, metal).diffuse_albedo(), Rgb::ZERO);
    }

    #[test]
    fn delta_lobes_conserve_energy_and_sample_their_branches() {
        let frame = Frame::from_z(Vec3::Z);
        let mirror = Bsdf::new(frame, Lobe::Mirror { reflectance: Rgb::splat(0.8) });
        let wo = dir(30.0, 0.0);
        let s = mirror.sample(wo, 0.3, Vec2::ZERO).unwrap();
        assert!((s.wi - dir(30.0, 180.0)).length() < 1e-6 && s.delta);
        assert_relative_eq!(s.weight.x, 0.8);
        // Glass: R + T = 1, and the weight of whichever branch is sampled is exactly 1.
        let glass = Bsdf::new(frame, Lobe::Dielectric { eta: 1.5 });
        let [r, t] = glass.delta_branches(wo);
        let (r, t) = (r.unwrap(), t.unwrap());
        assert_relative_eq!(r.weight.x + t.weight.x, 1.0);
        // Snell: sin 30 = 1.5 sin theta_t, on the far side.
        assert_relative_eq!((1.0 - t.wi.z * t.wi.z).sqrt(), 0.5 / 1.5, max_relative = 1e-5);
        assert!(t.wi.z < 0.0 && t.transmitted);
        for uc in [0.01, 0.5, 0.99] {
            let s = glass.sample(wo, uc, Vec2::ZERO).unwrap();
            assert_relative_eq!(s.weight.x, 1.0, max_relative = 1e-5);
            assert_eq!(s.transmitted, uc >= r.weight.x);
        }
        // Past the critical angle from inside, all of it is reflected.
        let inside = Bsdf::new(frame, Lobe::Dielectric { eta: 1.0 / 1.5 });
        let [r, t] = inside.delta_branches(dir(60.0, 0.0));
        assert!(t.is_none() && r.unwrap().weight.x == 1.0);
    }
}
