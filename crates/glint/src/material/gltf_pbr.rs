//! glTF's metallic-roughness BSDF, exactly as the glTF 2.0 specification's appendix B
//! and KHR_materials_transmission write it, as one lobe in the local shading frame:
//!
//! ```text
//! specular_brdf = D(h) G(wo, wi) / (4 |n.wo| |n.wi|)          (GGX, alpha = roughness^2)
//! metal_brdf    = specular_brdf * (base + (1 - base) (1 - |wo.h|)^5)
//! dielectric    = mix(mix(base / pi, base * specular_btdf, transmission),
//!                     specular_brdf, fr),   fr = f0 + (1 - f0) (1 - |wo.h|)^5,
//!                 f0 = ((ior - 1) / (ior + 1))^2
//! f             = mix(dielectric, metal_brdf, metallic)
//! ```
//!
//! `D` and the separable Smith `G = G1(wo) G1(wi)` are [`super::microfacet`]'s, so at
//! `metallic = 1` and a white base the lobe is the `metal` lobe exactly. Reflection is on
//! the side of `wo` (glint's shading frame puts `z` there). `specular_btdf` is the rough
//! dielectric's GGX refraction (Walter et al. 2007, [`Refraction`]) through the interface
//! of index ratio `eta`, with `h` its generalised half vector (the `fr` of a transmitted
//! direction is Schlick's at `|wo.m|` of that `m`): at `transmission = 1`, `metallic = 0`
//! and a white base the lobe is `rough_dielectric` with Schlick's Fresnel in place of the
//! exact one. The base colour tints the transmitted light, as the extension says. glint
//! refracts (the surface is the boundary of a solid, as `rough_dielectric` is) where the
//! extension alone would be thin-walled. Without transmission, the lobe is appendix B's
//! BRDF bit for bit.
//!
//! Sampling picks the specular lobe (GGX visible normals, Heitz 2018), the diffuse one
//! (cosine) or the transmission (visible normals, refracted) with probabilities from their
//! Fresnel-weighted albedos at `wo` (Schlick's Fresnel at `cos(wo)`, the base colour's
//! luminance for the diffuse and transmitted ones); [`GltfPbrLobe::pdf`] is the
//! mixture's density, so the sampling weight is `f |cos| / pdf` of the whole.
//!
//! Whitted reads a transmissive texel as [`GltfPbrLobe::for_whitted`] says: the reflection
//! per light, plus one smooth refraction branch ([`GltfPbrLobe::whitted_refraction`]).

use super::fresnel::refract;
use super::microfacet::{MetalLobe, Refraction, alpha_of_roughness, sample_visible_normal};
use crate::math::{Rgb, Vec3, luminance};
use crate::sampling::cosine_hemisphere;
use glam::Vec2;
use std::f32::consts::PI;

/// The lobe at one point: its textures already read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GltfPbrLobe {
    /// Linear base colour ([`GltfPbrLobe::base`]), kept unaligned (12 bytes, not `Rgb`'s
    /// 16) so that the lobe stays small enough for [`super::Lobe`] to stay 48 bytes: a
    /// larger lobe makes every `Bsdf` of every material bigger to build and move (0.25% of
    /// the default scene's instructions).
    pub base_color: glam::Vec3,
    /// In [0, 1].
    pub metallic: f32,
    /// The GGX specular lobe (`alpha = roughness^2`), Fresnel 1.
    pub specular: MetalLobe,
    /// The dielectric's reflectance at normal incidence, `((ior - 1) / (ior + 1))^2`.
    pub f0: f32,
    /// KHR_materials_transmission's `transmission` in [0, 1]: the share of the
    /// dielectric's base that is refracted rather than diffuse.
    pub transmission: f32,
    /// The index on the far side over the index on `wo`'s side (`ior` entering through
    /// the front, `1 / ior` leaving through the back), for the refraction.
    pub eta: f32,
    /// Whitted's reading ([`GltfPbrLobe::for_whitted`]): the transmission is a smooth
    /// refraction branch, so `eval` and `pdf` leave it out.
    pub smooth_transmission: bool,
}

/// Schlick's `(1 - cos)^5`.
#[inline]
fn schlick_weight(cos: f32) -> f32 {
    let m = (1.0 - cos.abs()).clamp(0.0, 1.0);
    let m2 = m * m;
    m2 * m2 * m
}

/// How [`GltfPbrLobe::sample`] chooses among its lobes for one `wo`.
struct Choice {
    specular: f32,
    /// Probability of the transmission; the diffuse lobe has the rest.
    transmission: f32,
}

impl GltfPbrLobe {
    /// The lobe for a base colour, `metallic`, perceptual `roughness` and `ior`, without
    /// transmission. Roughness 0 is clamped to [`super::microfacet::MIN_ALPHA`]: the lobe
    /// is never a delta (a perfectly smooth glTF surface is sampled through its narrowest
    /// GGX lobe).
    pub fn new(base: Rgb, metallic: f32, roughness: f32, ior: f32) -> GltfPbrLobe {
        let alpha = alpha_of_roughness(roughness).max(super::microfacet::MIN_ALPHA);
        let f0 = ((ior - 1.0) / (ior + 1.0)).powi(2);
        GltfPbrLobe {
            base_color: base.into(),
            metallic: metallic.clamp(0.0, 1.0),
            specular: MetalLobe { alpha },
            f0: if f0.is_finite() { f0.clamp(0.0, 1.0) } else { 0.04 },
            transmission: 0.0,
            eta: ior,
            smooth_transmission: false,
        }
    }

    /// The linear base colour.
    #[inline]
    pub fn base(&self) -> Rgb {
        Rgb::from(self.base_color)
    }

    /// The lobe with `transmission` (clamped to [0, 1]) refracted through an interface of
    /// index ratio `eta` (far side over `wo`'s side; a ratio that is not a positive finite
    /// number transmits nothing).
    pub fn with_transmission(self, transmission: f32, eta: f32) -> GltfPbrLobe {
        let ok = eta.is_finite() && eta > 0.0;
        let transmission = if ok && transmission > 0.0 { transmission.min(1.0) } else { 0.0 };
        GltfPbrLobe { transmission, eta: if ok { eta } else { 1.0 }, ..self }
    }

    /// Whether light reaches the far side: some transmission that `eval` and `sample`
    /// carry (not Whitted's reading, which refracts through a branch).
    #[inline]
    pub fn transmits(&self) -> bool {
        self.refracts() && !self.smooth_transmission
    }

    #[inline]
    fn refracts(&self) -> bool {
        self.transmission > 0.0 && self.metallic < 1.0
    }

    /// Whitted's reading of a transmissive texel: the reflection (the coat, the metal and
    /// the diffuse share `1 - transmission`) evaluated per light like any smooth lobe,
    /// and the transmitted share followed along the one smooth refracted direction
    /// ([`GltfPbrLobe::whitted_refraction`]), as Whitted reads a rough dielectric as the
    /// smooth one.
    pub fn for_whitted(self) -> GltfPbrLobe {
        GltfPbrLobe { smooth_transmission: self.refracts(), ..self }
    }

    /// Whitted's refraction branch (with [`GltfPbrLobe::for_whitted`]): the direction
    /// `wo` refracts to through the smooth interface (local frame), with the weight
    /// `(1 - metallic) transmission (1 - fr) base`, `fr` Schlick's at `cos(wo)` (the
    /// smooth limit of the lobe's transmission); `None` without transmission or on total
    /// internal reflection (whose reflection the coat does not carry: it is lost).
    pub fn whitted_refraction(&self, wo: Vec3) -> Option<(Vec3, Rgb)> {
        if !(self.smooth_transmission && wo.z > 0.0) {
            return None;
        }
        let wi = refract(wo, Vec3::Z, self.eta)?;
        let fr = self.f0 + (1.0 - self.f0) * schlick_weight(wo.z);
        let share = (1.0 - self.metallic) * self.transmission * (1.0 - fr);
        (share > 0.0).then(|| (wi, self.base() * share))
    }

    /// The refraction from `wo` to `wi` below, if this lobe transmits there.
    #[inline]
    fn refraction(&self, wo: Vec3, wi: Vec3) -> Option<Refraction> {
        if !self.transmits() {
            return None;
        }
        Refraction::new(wo, wi, self.specular.alpha, self.eta)
    }

    /// The BSDF (without the cosine); 0 unless `wo` is above the surface, and for `wi`
    /// below it unless the lobe transmits.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        if wo.z > 0.0 && wi.z < 0.0 {
            let Some(r) = self.refraction(wo, wi) else { return Rgb::ZERO };
            let fr = self.f0 + (1.0 - self.f0) * schlick_weight(wo.dot(r.m));
            return self.base()
                * ((1.0 - self.metallic) * self.transmission * (1.0 - fr) * r.value);
        }
        if !(wo.z > 0.0 && wi.z > 0.0) {
            return Rgb::ZERO;
        }
        let h = (wo + wi).normalize();
        let w = schlick_weight(wo.dot(h));
        let s = self.specular.eval(wo, wi);
        let fr = self.f0 + (1.0 - self.f0) * w;
        let diffuse = (1.0 - fr) / PI * (1.0 - self.transmission);
        let dielectric = self.base() * diffuse + Rgb::splat(fr * s);
        let metal = (self.base() + (Rgb::ONE - self.base()) * w) * s;
        dielectric * (1.0 - self.metallic) + metal * self.metallic
    }

    /// The probabilities of sampling the specular lobe and the transmission for `wo`:
    /// their Fresnel-weighted albedos at `cos(wo)` against the diffuse one's.
    fn choice(&self, wo: Vec3) -> Choice {
        let w = schlick_weight(wo.z);
        let fd = self.f0 + (1.0 - self.f0) * w;
        let fm = luminance(self.base() + (Rgb::ONE - self.base()) * w);
        let spec = (1.0 - self.metallic) * fd + self.metallic * fm;
        let base = (1.0 - self.metallic) * (1.0 - fd) * luminance(self.base());
        let t = if self.transmits() { self.transmission } else { 0.0 };
        let (diff, trans) = (base * (1.0 - t), base * t);
        let total = spec + diff + trans;
        if total > 0.0 {
            Choice { specular: spec / total, transmission: trans / total }
        } else {
            Choice { specular: 1.0, transmission: 0.0 }
        }
    }

    /// The mixture's solid-angle density of [`GltfPbrLobe::sample`] choosing `wi`.
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if wo.z > 0.0 && wi.z < 0.0 {
            let Some(r) = self.refraction(wo, wi) else { return 0.0 };
            return self.choice(wo).transmission * r.pdf;
        }
        if !(wo.z > 0.0 && wi.z > 0.0) {
            return 0.0;
        }
        let c = self.choice(wo);
        let pd = 1.0 - c.specular - c.transmission;
        c.specular * self.specular.pdf(wo, wi) + pd * wi.z / PI
    }

    /// A direction for `wo`: `uc` picks the lobe, `u` the direction in it. Returns `(wi,
    /// f |cos| / pdf, pdf)`, or `None` where the specular sample falls below the surface
    /// or the transmission meets total internal reflection (those samples are lost).
    pub fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<(Vec3, Rgb, f32)> {
        if wo.z <= 0.0 {
            return None;
        }
        let c = self.choice(wo);
        let wi = if uc < c.specular {
            self.specular.sample(wo, u)?.wi
        } else if c.transmission == 0.0 || uc < 1.0 - c.transmission {
            cosine_hemisphere(u)
        } else {
            let m = sample_visible_normal(wo, self.specular.alpha, u);
            let wi = refract(wo, m, self.eta)?;
            if wi.z >= 0.0 {
                return None;
            }
            wi
        };
        let pdf = self.pdf(wo, wi);
        if pdf.is_nan() || pdf <= 0.0 {
            return None;
        }
        Some((wi, self.eval(wo, wi) * (wi.z.abs() / pdf), pdf))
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

    fn transmissive(metallic: f32, roughness: f32, t: f32, eta: f32) -> GltfPbrLobe {
        GltfPbrLobe::new(Rgb::new(0.9, 0.7, 0.5), metallic, roughness, 1.5)
            .with_transmission(t, eta)
    }

    /// Transmission 0.5 and 1, entering (eta 1.5) and leaving (1 / 1.5), at a few
    /// roughnesses: the three-lobe mixture samples as its pdf says, transmitted
    /// directions included (the test's cells cover the whole sphere).
    #[test]
    fn transmission_sampling_matches_the_pdf_chi_square() {
        // Roughness from 0.6: refraction narrows the lobe by about (eta - 1) / eta, and
        // the test's cells near the poles are wide in theta (as for the other lobes'
        // tests, finer lobes than the cells cannot be integrated by its midpoint rule).
        let cases = [
            (0.0, 0.6, 1.0, 1.5),
            (0.0, 0.8, 0.5, 1.5),
            (0.0, 0.7, 1.0, 1.0 / 1.5),
            (0.3, 0.9, 0.5, 1.0 / 1.5),
        ];
        for (metallic, roughness, t, eta) in cases {
            let lobe = Lobe::GltfPbr(transmissive(metallic, roughness, t, eta));
            for wo in [dir(30.0, 0.0), dir(60.0, 120.0)] {
                check_lobe(&lobe, wo);
            }
        }
    }

    /// `integral f |cos| dw` over the sphere by the midpoint rule in (theta, phi), fine in
    /// theta (refraction makes narrow lobes near the poles, which a grid in `cos theta`
    /// resolves poorly).
    fn albedo_by_theta(lobe: &Lobe, wo: Vec3) -> f32 {
        let (nt, np) = (3000, 360);
        let (dt, dp) = (PI as f64 / nt as f64, 2.0 * PI as f64 / np as f64);
        let mut sum = 0f64;
        for i in 0..nt {
            let theta = (i as f64 + 0.5) * dt;
            let (st, ct) = theta.sin_cos();
            for j in 0..np {
                let phi = (j as f64 + 0.5) * dp;
                let wi = Vec3::new((st * phi.cos()) as f32, (st * phi.sin()) as f32, ct as f32);
                sum += lobe.eval(wo, wi).x as f64 * ct.abs() * st * dt * dp;
            }
        }
        sum as f32
    }

    /// White furnace with transmission: entering or leaving, the lobe sends out at most
    /// what arrives (transmission 1 at every angle; 0.5, whose diffuse half is appendix
    /// B's, up to 45 degrees, where appendix B conserves), and the sampled albedo is the
    /// quadrature of `f |cos|` over the sphere.
    #[test]
    fn a_white_transmissive_lobe_sends_out_no_more_than_it_receives() {
        for (roughness, t, eta) in [(0.3, 1.0, 1.5), (0.7, 1.0, 1.0 / 1.5), (0.5, 0.5, 1.5)] {
            let lobe = Lobe::GltfPbr(
                GltfPbrLobe::new(Rgb::ONE, 0.0, roughness, 1.5).with_transmission(t, eta),
            );
            // Grazing only for the broader lobe: at 88 degrees and roughness 0.3 the lobe
            // is too narrow for the quadrature's grid.
            let angles: &[f32] = match (t, roughness) {
                (1.0, 0.3) => &[0.0, 40.0, 75.0],
                (1.0, _) => &[0.0, 40.0, 75.0, 88.0],
                _ => &[0.0, 45.0],
            };
            for &theta in angles {
                let wo = dir(theta, 20.0);
                let (e, q) = (furnace(&lobe, wo), albedo_by_theta(&lobe, wo));
                assert!(e <= 1.0 + 2e-3, "{roughness} {t} {eta} {theta}: {e}");
                assert!(
                    (e - q).abs() < 0.02 * q.max(0.1),
                    "{roughness} {t} {eta} {theta}: {e} vs {q}"
                );
                // A rough interface entered from outside keeps most of the light.
                if eta > 1.0 && t == 1.0 && theta < 60.0 {
                    assert!(e > 0.85, "{roughness} {theta}: {e}");
                }
            }
        }
    }

    /// Transmission 1, metallic 0 and a white base is `rough_dielectric` with Schlick's
    /// Fresnel in place of the exact one, at the same micro normal: reflection is the rough
    /// dielectric's times `Fs(wo.h) / F(wo.h)`, refraction its times
    /// `(1 - Fs(wo.m)) / (1 - F(wo.m))`, `m` Walter's half vector `normalize(wo + eta wi)`,
    /// `Fs = f0 + (1 - f0) (1 - c)^5` by hand, `F` the exact unpolarised Fresnel.
    #[test]
    fn full_transmission_is_the_rough_dielectric_with_schlicks_fresnel() {
        use super::super::fresnel_dielectric;
        use super::super::microfacet::RoughDielectricLobe;
        for eta in [1.5f32, 1.0 / 1.5] {
            let pbr = GltfPbrLobe::new(Rgb::ONE, 0.0, 0.5, 1.5).with_transmission(1.0, eta);
            let rd = RoughDielectricLobe { alpha: 0.25, ior: eta };
            let schlick = |c: f32| 0.04 + 0.96 * (1.0 - c).powi(5);
            let pairs = [
                (dir(20.0, 0.0), dir(30.0, 180.0)),
                (dir(50.0, 10.0), dir(40.0, 200.0)),
                (dir(20.0, 0.0), dir(160.0, 180.0)),
                (dir(45.0, 30.0), dir(150.0, 200.0)),
                (dir(10.0, 0.0), dir(175.0, 90.0)),
            ];
            for (wo, wi) in pairs {
                let (got, base) = (pbr.eval(wo, wi).x, rd.eval(wo, wi));
                let want = if wi.z > 0.0 {
                    let c = wo.dot((wo + wi).normalize());
                    base * schlick(c) / fresnel_dielectric(c, eta)
                } else {
                    let m = (wo + wi * eta).normalize();
                    let c = wo.dot(if m.z < 0.0 { -m } else { m });
                    base * (1.0 - schlick(c)) / (1.0 - fresnel_dielectric(c, eta))
                };
                assert!(base > 0.0, "{eta} {wo} {wi}: the pair is in the lobe");
                assert!((got - want).abs() <= 1e-4 * want, "{eta} {wo} {wi}: {got} vs {want}");
                assert_eq!(pbr.eval(wo, wi), Rgb::splat(got), "white: grey");
            }
        }
        // Metallic 1 transmits nothing; transmission 0 is appendix B's BRDF bit for bit.
        let metal = transmissive(1.0, 0.5, 1.0, 1.5);
        assert_eq!(metal.eval(dir(20.0, 0.0), dir(160.0, 180.0)), Rgb::ZERO);
        let plain = GltfPbrLobe::new(Rgb::new(0.9, 0.7, 0.5), 0.2, 0.5, 1.5);
        let (wo, wi) = (dir(30.0, 0.0), dir(50.0, 170.0));
        assert_eq!(plain.with_transmission(0.0, 1.5).eval(wo, wi), plain.eval(wo, wi));
        assert_eq!(plain.eval(wo, dir(150.0, 0.0)), Rgb::ZERO);
    }

    /// Transmission 0.5 is half the diffuse base of transmission 0 above the surface, and
    /// half the refraction of transmission 1 below: one lobe, linear in transmission.
    #[test]
    fn partial_transmission_mixes_diffuse_and_refraction_linearly() {
        let (wo, up, down) = (dir(30.0, 0.0), dir(45.0, 160.0), dir(150.0, 190.0));
        let at = |t: f32| transmissive(0.0, 0.6, t, 1.5);
        let coat = |t: f32| at(t).eval(wo, up);
        // Above: coat + (1 - t) diffuse, so f(0.5) is the mean of f(0) and f(1).
        let mean = (coat(0.0) + coat(1.0)) * 0.5;
        assert!((coat(0.5) - mean).abs().max_element() < 1e-6, "{} vs {mean}", coat(0.5));
        assert!(coat(0.0).x > coat(1.0).x);
        // Below: t times the refraction, tinted by the base colour.
        let (half, full) = (at(0.5).eval(wo, down), at(1.0).eval(wo, down));
        assert!((half - full * 0.5).abs().max_element() < 1e-7, "{half} vs {full}");
        assert!(full.x > 0.0 && (full.y / full.x - 0.7 / 0.9).abs() < 1e-5, "{full}");
        assert_eq!(at(0.0).eval(wo, down), Rgb::ZERO);
    }

    /// Whitted's reading: the transmitted share follows the smooth refraction, weight
    /// `(1 - metallic) t (1 - Fs(cos wo)) base`, along Snell's direction; per light the
    /// lobe then evaluates to 0 below the surface and does not count as transmitting.
    #[test]
    fn whitted_reads_transmission_as_one_smooth_refraction() {
        let lobe = transmissive(0.2, 0.5, 0.6, 1.5).for_whitted();
        let wo = dir(30.0, 0.0);
        let (wi, weight) = lobe.whitted_refraction(wo).unwrap();
        let c = 30f32.to_radians().cos();
        let share = 0.8 * 0.6 * (1.0 - (0.04 + 0.96 * (1.0 - c).powi(5)));
        let want = Rgb::new(0.9, 0.7, 0.5) * share;
        assert!((weight - want).abs().max_element() < 1e-6, "{weight} vs {want}");
        // Snell: sin(theta_t) = sin(30) / 1.5, on the far side, opposite in x.
        let sin_t = (wi.x * wi.x + wi.y * wi.y).sqrt();
        assert!((sin_t - 0.5 / 1.5).abs() < 1e-6 && wi.z < 0.0 && wi.x < 0.0, "{wi}");
        assert!(!lobe.transmits());
        assert_eq!(lobe.eval(wo, dir(150.0, 180.0)), Rgb::ZERO);
        // Without transmission, or before `for_whitted`, there is no branch.
        assert!(transmissive(0.2, 0.5, 0.6, 1.5).whitted_refraction(wo).is_none());
        assert!(
            GltfPbrLobe::new(Rgb::ONE, 0.0, 0.5, 1.5)
                .for_whitted()
                .whitted_refraction(wo)
                .is_none()
        );
        // Total internal reflection from inside: no branch.
        let inside = transmissive(0.0, 0.5, 1.0, 1.0 / 1.5).for_whitted();
        assert!(inside.whitted_refraction(dir(60.0, 0.0)).is_none());
    }
}
