//! glTF's metallic-roughness BRDF, exactly as the glTF 2.0 specification's appendix B
//! writes it, as one lobe in the local shading frame:
//!
//! ```text
//! specular_brdf = D(h) G(wo, wi) / (4 |n.wo| |n.wi|)          (GGX, alpha = roughness^2)
//! metal_brdf    = specular_brdf * (base + (1 - base) (1 - |wo.h|)^5)
//! dielectric    = mix(base / pi, specular_brdf, fr),  fr = f0 + (1 - f0) (1 - |wo.h|)^5,
//!                 f0 = ((ior - 1) / (ior + 1))^2
//! f             = mix(dielectric, metal_brdf, metallic)
//! ```
//!
//! `D` and the separable Smith `G = G1(wo) G1(wi)` are [`super::microfacet`]'s, so at
//! `metallic = 1` and a white base the lobe is the `metal` lobe exactly. Reflection only,
//! on the side of `wo` (glint's shading frame puts `z` there).
//!
//! Sampling picks the specular lobe (GGX visible normals, Heitz 2018) or the diffuse one
//! (cosine) with probabilities from their Fresnel-weighted albedos at `wo` (Schlick's
//! Fresnel at `cos(wo)`, the base colour's luminance for the diffuse one); [`GltfPbrLobe::
//! pdf`] is the mixture's density, so the sampling weight is `f cos / pdf` of the whole.

use super::microfacet::{MetalLobe, alpha_of_roughness};
use crate::math::{Rgb, Vec3, luminance};
use crate::sampling::cosine_hemisphere;
use glam::Vec2;
use std::f32::consts::PI;

/// The lobe at one point: its textures already read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GltfPbrLobe {
    /// Linear base colour.
    pub base: Rgb,
    /// In [0, 1].
    pub metallic: f32,
    /// The GGX specular lobe (`alpha = roughness^2`), Fresnel 1.
    pub specular: MetalLobe,
    /// The dielectric's reflectance at normal incidence, `((ior - 1) / (ior + 1))^2`.
    pub f0: f32,
}

/// Schlick's `(1 - cos)^5`.
#[inline]
fn schlick_weight(cos: f32) -> f32 {
    let m = (1.0 - cos.abs()).clamp(0.0, 1.0);
    let m2 = m * m;
    m2 * m2 * m
}

impl GltfPbrLobe {
    /// The lobe for a base colour, `metallic`, perceptual `roughness` and `ior`. Roughness
    /// 0 is clamped to [`super::microfacet::MIN_ALPHA`]: the lobe is never a delta (a
    /// perfectly smooth glTF surface is sampled through its narrowest GGX lobe).
    pub fn new(base: Rgb, metallic: f32, roughness: f32, ior: f32) -> GltfPbrLobe {
        let alpha = alpha_of_roughness(roughness).max(super::microfacet::MIN_ALPHA);
        let f0 = ((ior - 1.0) / (ior + 1.0)).powi(2);
        GltfPbrLobe {
            base,
            metallic: metallic.clamp(0.0, 1.0),
            specular: MetalLobe { alpha },
            f0: if f0.is_finite() { f0.clamp(0.0, 1.0) } else { 0.04 },
        }
    }

    /// The BRDF (without the cosine); 0 unless both directions are above the surface.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        if !(wo.z > 0.0 && wi.z > 0.0) {
            return Rgb::ZERO;
        }
        let h = (wo + wi).normalize();
        let w = schlick_weight(wo.dot(h));
        let s = self.specular.eval(wo, wi);
        let fr = self.f0 + (1.0 - self.f0) * w;
        let dielectric = self.base * ((1.0 - fr) / PI) + Rgb::splat(fr * s);
        let metal = (self.base + (Rgb::ONE - self.base) * w) * s;
        dielectric * (1.0 - self.metallic) + metal * self.metallic
    }

    /// The probability of sampling the specular lobe for `wo`: its Fresnel-weighted
    /// albedo at `cos(wo)` against the diffuse one's.
    fn specular_probability(&self, wo: Vec3) -> f32 {
        let w = schlick_weight(wo.z);
        let fd = self.f0 + (1.0 - self.f0) * w;
        let fm = luminance(self.base + (Rgb::ONE - self.base) * w);
        let spec = (1.0 - self.metallic) * fd + self.metallic * fm;
        let diff = (1.0 - self.metallic) * (1.0 - fd) * luminance(self.base);
        if spec + diff > 0.0 { spec / (spec + diff) } else { 1.0 }
    }

    /// The mixture's solid-angle density of [`GltfPbrLobe::sample`] choosing `wi`.
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if !(wo.z > 0.0 && wi.z > 0.0) {
            return 0.0;
        }
        let ps = self.specular_probability(wo);
        ps * self.specular.pdf(wo, wi) + (1.0 - ps) * wi.z / PI
    }

    /// A direction for `wo`: `uc` picks the lobe, `u` the direction in it. Returns `(wi,
    /// f cos / pdf, pdf)`, or `None` where the specular sample falls below the surface.
    pub fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<(Vec3, Rgb, f32)> {
        if wo.z <= 0.0 {
            return None;
        }
        let wi = if uc < self.specular_probability(wo) {
            self.specular.sample(wo, u)?.wi
        } else {
            cosine_hemisphere(u)
        };
        let pdf = self.pdf(wo, wi);
        if pdf.is_nan() || pdf <= 0.0 {
            return None;
        }
        Some((wi, self.eval(wo, wi) * (wi.z / pdf), pdf))
    }
}

#[cfg(test)]
mod tests {
    use super::super::bsdf::Lobe;
    use super::super::chi2::{check_lobe, furnace, quadrature_albedo};
    use super::*;

    fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
        let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
        Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
    }

    /// Roughness from 0.3 up: narrower lobes are finer than the test's cells (as for the
    /// metal lobe's own chi-square test).
    #[test]
    fn sampling_matches_the_mixture_pdf_chi_square() {
        for (metallic, roughness) in [(0.0, 0.5), (1.0, 0.3), (0.5, 0.7), (0.2, 0.35)] {
            let lobe =
                Lobe::GltfPbr(GltfPbrLobe::new(Rgb::new(0.8, 0.5, 0.2), metallic, roughness, 1.5));
            for wo in [dir(10.0, 0.0), dir(55.0, 40.0), dir(80.0, 200.0)] {
                check_lobe(&lobe, wo);
            }
        }
    }

    /// White furnace: the directional albedo, by sampling and (where the lobe is broad
    /// enough for the quadrature's grid) by quadrature. The metal part (metallic 1) is at
    /// most 1 at every angle. Appendix B's dielectric is at most 1 up to 45 degrees from
    /// the normal, but not beyond: its diffuse base is weighted by `1 - F(wo.h)`, and for
    /// most light directions `wo.h` is far from grazing even when `wo` is grazing, so the
    /// base keeps nearly all its energy while the coat's Fresnel climbs toward 1 (a white
    /// smooth dielectric reflects 1.20 at 75 degrees, 1.77 at 88; roughness 1 stays at
    /// 0.97). That is the specification's model (and the Khronos sample viewer's for
    /// punctual lights), kept as written; `docs/assets.md` says so.
    #[test]
    fn a_white_lobe_reflects_no_more_than_it_receives_where_appendix_b_conserves() {
        let cases = [(0.0, 0.05), (0.0, 0.3), (0.0, 0.5), (0.0, 1.0), (0.5, 0.4), (1.0, 0.8)];
        let mut angles = vec![0.0, 30.0, 45.0];
        for (metallic, roughness) in cases {
            if metallic == 1.0 {
                angles.extend([75.0, 88.0]);
            }
            let lobe = Lobe::GltfPbr(GltfPbrLobe::new(Rgb::ONE, metallic, roughness, 1.5));
            for &theta in &angles {
                let wo = dir(theta, 10.0);
                let e = furnace(&lobe, wo);
                assert!(e <= 1.0 + 2e-3, "{metallic} {roughness} {theta}: {e}");
                if roughness >= 0.3 {
                    // The sampled estimate is the quadrature of f cos (the weights are
                    // right), and that too is at most 1.
                    let q = quadrature_albedo(&lobe, wo);
                    assert!(q <= 1.0 + 2e-3, "{metallic} {roughness} {theta}: {q}");
                    assert!(
                        (e - q).abs() < 0.02 * q.max(0.1),
                        "{metallic} {roughness}: {e} vs {q}"
                    );
                }
            }
        }
        // Where it does not conserve, the sampled albedo still agrees with the quadrature.
        let smooth = Lobe::GltfPbr(GltfPbrLobe::new(Rgb::ONE, 0.0, 0.3, 1.5));
        let (e, q) = (furnace(&smooth, dir(75.0, 0.0)), quadrature_albedo(&smooth, dir(75.0, 0.0)));
        assert!((e - q).abs() < 0.02 * q && e > 1.1, "{e} vs {q}");
    }

    #[test]
    fn metallic_one_is_the_metal_lobe_with_schlicks_conductor_fresnel() {
        let base = Rgb::new(0.9, 0.6, 0.3);
        let pbr = GltfPbrLobe::new(base, 1.0, 0.4, 1.5);
        let metal = MetalLobe::new(0.4);
        for (wo, wi) in [(dir(20.0, 0.0), dir(30.0, 180.0)), (dir(60.0, 10.0), dir(50.0, 150.0))] {
            let h = (wo + wi).normalize();
            let c = wo.dot(h);
            // F = base + (1 - base) (1 - cos)^5, channel by channel, by hand.
            let f = |b: f32| b + (1.0 - b) * (1.0 - c).powi(5);
            let want = Rgb::new(f(0.9), f(0.6), f(0.3)) * metal.eval(wo, wi);
            let got = pbr.eval(wo, wi);
            assert!((got - want).abs().max_element() < 1e-6 * want.max_element(), "{got} {want}");
        }
        // A white base: Fresnel 1, the metal lobe itself.
        let white = GltfPbrLobe::new(Rgb::ONE, 1.0, 0.4, 1.5);
        let (wo, wi) = (dir(35.0, 0.0), dir(40.0, 170.0));
        assert_eq!(white.eval(wo, wi), Rgb::splat(metal.eval(wo, wi)));
    }

    #[test]
    fn metallic_zero_is_lambert_under_a_fresnel_weighted_ggx_coat() {
        // Normal incidence and normal exit: h = n, |wo.h| = 1, so fr = f0 = 0.04 for
        // ior 1.5, and the specular term is D(n) G1(n)^2 / 4 = 1 / (4 pi alpha^2) with
        // alpha = roughness^2 = 0.25 (G1 = 1 along the normal).
        let pbr = GltfPbrLobe::new(Rgb::splat(0.5), 0.0, 0.5, 1.5);
        let spec = 1.0 / (4.0 * PI * 0.25 * 0.25);
        let want = 0.5 * (1.0 - 0.04) / PI + 0.04 * spec;
        let got = pbr.eval(Vec3::Z, Vec3::Z).x;
        assert!((got - want).abs() < 1e-5 * want, "{got} vs {want}");
        // Off the specular peak the coat vanishes and the base is Lambert less fr.
        let (wo, wi) = (dir(40.0, 0.0), dir(40.0, 0.0));
        let rough = GltfPbrLobe::new(Rgb::splat(0.5), 0.0, 0.05, 1.5);
        let want = 0.5 * (1.0 - 0.04) / PI;
        // wo = wi: h = wo, |wo.h| = 1 again; D at h = wo (40 degrees off n, alpha 0.0025)
        // is negligible.
        assert!((rough.eval(wo, wi).x - want).abs() < 1e-6, "{}", rough.eval(wo, wi).x);
        assert_eq!(pbr.eval(Vec3::Z, Vec3::new(0.0, 0.6, -0.8)), Rgb::ZERO);
    }
}
