//! GGX (Trowbridge-Reitz) microfacets: the distribution, Smith masking, sampling of the
//! visible normals (Heitz 2018), and the two lobes of scene format 1.1, `metal` and
//! `rough_dielectric`, in a local shading frame.
//!
//! Everything here works in the local frame of the shading normal: `z` is the normal,
//! `wo` points toward the viewer, `wi` toward the light (Mitsuba's convention, as in
//! [`super`]), both unit length. The lobes are scalar: a metal's colour is its
//! `reflectance`, multiplied in by the caller, and the dielectric is colourless.
//!
//! Definitions, exactly as `docs/scene-format.md` gives them:
//! - `alpha = roughness^2`;
//! - `D(m) = alpha^2 / (pi (cos^2(m) (alpha^2 - 1) + 1)^2)`, normalised so that
//!   `integral D(m) cos(m) dm = 1`;
//! - `G1(v, m) = 2 / (1 + sqrt(1 + alpha^2 tan^2(v)))` where `v` and `m` are on the same
//!   side of the macro surface and of the micro facet, else 0; the lobes use the separable
//!   `G(wo, wi, m) = G1(wo, m) G1(wi, m)` (Mitsuba 3's default);
//! - metal: `f = reflectance D(h) G / (4 cos(wo) cos(wi))`, Fresnel 1, reflection only,
//!   two-sided (a ray arriving from below sees the lobe mirrored);
//! - rough dielectric: Walter et al. 2007, "Microfacet Models for Refraction through Rough
//!   Surfaces", eqs. 20 and 21, with the exact unpolarised Fresnel of
//!   [`super::fresnel_dielectric`] at the micro facet.
//!
//! The transmission term is the one of Walter's paper (with `eta^2` in the numerator) and
//! is *not* divided by `eta^2` for radiance, exactly as glint's smooth `dielectric` carries
//! `1 - F` through the interface: the factor cancels between entering and leaving a closed
//! object, which is all the scene format allows (a camera inside glass is not supported).
//!
//! Sampling draws a normal from the distribution of normals visible from `wo`
//! (`D_wo(m) = G1(wo, m) max(0, wo.m) D(m) / cos(wo)`), then reflects (metal) or picks
//! reflection with probability `F` and refraction otherwise (dielectric). The sampling
//! weight `f |cos(wi)| / pdf` is then `G1(wi, m)` for both, never above 1.
//!
//! `roughness = 0` is a delta lobe ([`MetalLobe::is_delta`]): `eval` and `pdf` are 0 and
//! `sample` returns the mirror (or Fresnel-chosen refracted) direction with its weight.

use super::fresnel::{fresnel_dielectric, refract};
use crate::math::Vec3;
use glam::Vec2;
use std::f32::consts::PI;

/// Below this `alpha` the microfacet formulas lose f32 precision (`D` peaks at
/// `1 / (pi alpha^2)`), so a positive alpha is clamped up to it; 0 stays a delta lobe.
pub const MIN_ALPHA: f32 = 1e-4;

/// `alpha` of a perceptual `roughness` in [0, 1]: `roughness^2`, clamped to
/// [`MIN_ALPHA`] unless it is exactly 0 (a delta lobe).
#[inline]
pub fn alpha_of_roughness(roughness: f32) -> f32 {
    let a = roughness.clamp(0.0, 1.0).powi(2);
    if a == 0.0 { 0.0 } else { a.max(MIN_ALPHA) }
}

/// The GGX normal distribution at micro normal `m` (unit, local frame); 0 below the
/// surface.
#[inline]
pub fn ggx_d(m: Vec3, alpha: f32) -> f32 {
    let cos2 = m.z * m.z;
    if m.z <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    // The textbook `cos^2 (a2 - 1) + 1`, written `cos^2 a2 + sin^2` with `sin^2` from the
    // micro normal's own components: in the textbook form `a2 - 1` rounds to -1 below a2
    // of about 3e-8 (half an ulp below 1; alpha 1.7e-4, so at MIN_ALPHA), which made D
    // infinite at m = n and every sample of the narrowest lobes NaN, and it loses digits
    // well above that.
    let sin2 = m.x * m.x + m.y * m.y;
    let k = cos2 * a2 + sin2;
    a2 / (PI * k * k)
}

/// Smith's masking of one direction `v` by the micro surface around `m`: 0 when `v` sees
/// the back of the facet or of the macro surface.
#[inline]
pub fn smith_g1(v: Vec3, m: Vec3, alpha: f32) -> f32 {
    if v.dot(m) * v.z <= 0.0 {
        return 0.0;
    }
    let cos2 = v.z * v.z;
    // alpha^2 tan^2 = alpha^2 (1 - cos^2) / cos^2, without a tan that overflows at grazing.
    let tan2 = ((1.0 - cos2) / cos2).max(0.0);
    2.0 / (1.0 + (1.0 + alpha * alpha * tan2).sqrt())
}

/// A micro normal from the distribution of normals visible from `v` (`v.z > 0`), Heitz
/// 2018, "Sampling the GGX Distribution of Visible Normals", listing 1 (isotropic).
#[inline]
pub fn sample_visible_normal(v: Vec3, alpha: f32, u: Vec2) -> Vec3 {
    // The view direction in the hemisphere configuration (alpha stretched to 1).
    let vh = Vec3::new(alpha * v.x, alpha * v.y, v.z).normalize();
    let lensq = vh.x * vh.x + vh.y * vh.y;
    let t1 = if lensq > 0.0 { Vec3::new(-vh.y, vh.x, 0.0) / lensq.sqrt() } else { Vec3::X };
    let t2 = vh.cross(t1);
    // A point on the disk, then warped onto the visible half of the projected hemisphere.
    let r = u.x.sqrt();
    let phi = 2.0 * PI * u.y;
    let p1 = r * phi.cos();
    let p2 = r * phi.sin();
    let s = 0.5 * (1.0 + vh.z);
    let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * p2;
    let nh = t1 * p1 + t2 * p2 + vh * (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
    // Back to the ellipsoid configuration.
    Vec3::new(alpha * nh.x, alpha * nh.y, nh.z.max(0.0)).normalize()
}

/// Density of [`sample_visible_normal`] at `m`, per solid angle of `m` (`v.z > 0`).
#[inline]
pub fn visible_normal_pdf(v: Vec3, m: Vec3, alpha: f32) -> f32 {
    if v.z <= 0.0 {
        return 0.0;
    }
    smith_g1(v, m, alpha) * v.dot(m).max(0.0) * ggx_d(m, alpha) / v.z
}

/// Walter et al. 2007's refraction through a GGX interface without its Fresnel factor,
/// for `wo` above (`wo.z > 0`) and `wi` below (`wi.z < 0`), `eta` the index below over
/// the index above: what a layered lobe that weighs refraction by its own Fresnel (glTF's
/// transmission) shares with [`RoughDielectricLobe`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refraction {
    /// The micro normal that refracts `wo` into `wi` (`z > 0`).
    pub m: Vec3,
    /// `D(m) G1(wo, m) G1(wi, m) eta^2 |wo.m| |wi.m| / (|wo.z wi.z| (wo.m + eta wi.m)^2)`:
    /// Walter's eq. 21 less its `1 - F`.
    pub value: f32,
    /// The density of `wi` when `m` is drawn from the normals visible from `wo` and `wo`
    /// refracted through it: `D_wo(m) eta^2 |wi.m| / (wo.m + eta wi.m)^2`.
    pub pdf: f32,
}

impl Refraction {
    /// `None` where no micro normal refracts `wo` into `wi` (or `alpha` is 0).
    #[inline]
    pub fn new(wo: Vec3, wi: Vec3, alpha: f32, eta: f32) -> Option<Refraction> {
        if !(wo.z > 0.0 && wi.z < 0.0) || alpha == 0.0 {
            return None;
        }
        let m = wo + wi * eta;
        if m.length_squared() == 0.0 {
            return None;
        }
        let m = m.normalize();
        let m = if m.z < 0.0 { -m } else { m };
        let (om, im) = (wo.dot(m), wi.dot(m));
        // Each direction sees the facet from its own side (Walter's chi+ terms).
        if om <= 0.0 || im >= 0.0 {
            return None;
        }
        let denom = om + eta * im;
        let jacobian = eta * eta * im.abs() / (denom * denom);
        let dg = ggx_d(m, alpha) * smith_g1(wo, m, alpha) * smith_g1(wi, m, alpha);
        let value = dg * om * jacobian / (wo.z * wi.z).abs();
        let pdf = visible_normal_pdf(wo, m, alpha) * jacobian;
        (value.is_finite() && pdf.is_finite()).then_some(Refraction { m, value, pdf })
    }
}

/// A sampled direction of a lobe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LobeSample {
    /// Unit, local frame, toward the light.
    pub wi: Vec3,
    /// `f |cos(wi)| / pdf`: what the throughput is multiplied by (for a delta lobe, the
    /// lobe's weight itself).
    pub weight: f32,
    /// Solid-angle density; 0 for a delta lobe (no other strategy can find `wi`).
    pub pdf: f32,
}

/// The `metal` lobe of scene format 1.1 without its reflectance: GGX, Fresnel 1,
/// reflection only, two-sided.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetalLobe {
    pub alpha: f32,
}

impl MetalLobe {
    pub fn new(roughness: f32) -> MetalLobe {
        MetalLobe { alpha: alpha_of_roughness(roughness) }
    }

    /// Roughness 0: the perfect mirror.
    #[inline]
    pub fn is_delta(&self) -> bool {
        self.alpha == 0.0
    }

    /// `wo` and `wi` turned to the upper side together (two-sided), or `None` when they
    /// are on opposite sides (no reflection) or either is tangent.
    #[inline]
    fn upper(wo: Vec3, wi: Vec3) -> Option<(Vec3, Vec3)> {
        if wo.z * wi.z <= 0.0 {
            return None;
        }
        Some(if wo.z > 0.0 { (wo, wi) } else { (-wo, -wi) })
    }

    /// The BRDF (without the cosine).
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> f32 {
        if self.is_delta() {
            return 0.0;
        }
        let Some((wo, wi)) = Self::upper(wo, wi) else { return 0.0 };
        let h = (wo + wi).normalize();
        let a = self.alpha;
        ggx_d(h, a) * smith_g1(wo, h, a) * smith_g1(wi, h, a) / (4.0 * wo.z * wi.z)
    }

    /// The density with which [`MetalLobe::sample`] picks `wi`.
    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if self.is_delta() {
            return 0.0;
        }
        let Some((wo, wi)) = Self::upper(wo, wi) else { return 0.0 };
        let h = (wo + wi).normalize();
        // Reflection about h: dh/dwi = 1 / (4 |wi.h|), and wi.h = wo.h.
        visible_normal_pdf(wo, h, self.alpha) / (4.0 * wo.dot(h))
    }

    /// A direction by visible-normal sampling; `None` when the reflected direction falls
    /// below the surface (the sample is lost, and `pdf` integrates to less than 1).
    #[inline]
    pub fn sample(&self, wo: Vec3, u: Vec2) -> Option<LobeSample> {
        if wo.z == 0.0 {
            return None;
        }
        let s = wo.z.signum();
        let wo_up = wo * s;
        if self.is_delta() {
            return Some(LobeSample { wi: Vec3::new(-wo.x, -wo.y, wo.z), weight: 1.0, pdf: 0.0 });
        }
        let m = sample_visible_normal(wo_up, self.alpha, u);
        let wi_up = m * (2.0 * wo_up.dot(m)) - wo_up;
        if wi_up.z <= 0.0 {
            return None;
        }
        let wi = wi_up * s;
        let pdf = self.pdf(wo, wi);
        if pdf.is_nan() || pdf <= 0.0 {
            return None;
        }
        let weight = self.eval(wo, wi) * wi_up.z / pdf;
        Some(LobeSample { wi, weight, pdf })
    }
}

/// The `rough_dielectric` lobe of scene format 1.1: reflection and refraction through a
/// GGX interface between the outside (vacuum, above: `z > 0`) and a medium of index `ior`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughDielectricLobe {
    pub alpha: f32,
    pub ior: f32,
}

/// The pieces of a rough dielectric configuration `(wo, wi)` shared by `eval` and `pdf`.
struct Config {
    reflect: bool,
    /// Index on `wi`'s side over index on `wo`'s side.
    eta: f32,
    /// The (generalised) half vector, turned to `z > 0`.
    m: Vec3,
    /// Fresnel reflectance at `m` for light from `wo`'s side.
    f: f32,
}

impl RoughDielectricLobe {
    pub fn new(ior: f32, roughness: f32) -> RoughDielectricLobe {
        RoughDielectricLobe { alpha: alpha_of_roughness(roughness), ior }
    }

    /// Roughness 0: the smooth dielectric.
    #[inline]
    pub fn is_delta(&self) -> bool {
        self.alpha == 0.0
    }

    /// `n_t / n_i` for light arriving from `wo`'s side.
    #[inline]
    fn eta_from(&self, wo: Vec3) -> f32 {
        if wo.z > 0.0 { self.ior } else { 1.0 / self.ior }
    }

    fn config(&self, wo: Vec3, wi: Vec3) -> Option<Config> {
        if wo.z == 0.0 || wi.z == 0.0 || self.is_delta() {
            return None;
        }
        let reflect = wo.z * wi.z > 0.0;
        // Index on the side of wo: 1 above, ior below; eta is the ratio across the interface.
        let eta = if reflect { 1.0 } else { self.eta_from(wo) };
        // Walter's generalised half vector: h ∝ -(n_o wo + n_i wi) up to sign, here
        // normalised so that h = wo + wi for reflection.
        let m = wo + wi * eta;
        if m.length_squared() == 0.0 {
            return None;
        }
        let m = m.normalize();
        let m = if m.z < 0.0 { -m } else { m };
        // Both directions must see the facet from the side they are on (Walter eq. 33's
        // chi+ terms); this also rejects refraction configurations the interface cannot
        // produce.
        if wo.dot(m) * wo.z <= 0.0 || wi.dot(m) * wi.z <= 0.0 {
            return None;
        }
        let f = fresnel_dielectric(wo.dot(m).abs(), self.eta_from(wo));
        Some(Config { reflect, eta, m, f })
    }

    /// The BSDF (without the cosine); `wi` on either side.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> f32 {
        let Some(c) = self.config(wo, wi) else { return 0.0 };
        let a = self.alpha;
        let dg = ggx_d(c.m, a) * smith_g1(wo, c.m, a) * smith_g1(wi, c.m, a);
        let cos = (wo.z * wi.z).abs();
        if c.reflect {
            c.f * dg / (4.0 * cos)
        } else {
            // Walter eq. 21 with eta = n_i / n_o: the denominator (wo.m + eta wi.m)^2.
            let (om, im) = (wo.dot(c.m), wi.dot(c.m));
            let denom = om + c.eta * im;
            (1.0 - c.f) * dg * c.eta * c.eta * (om * im).abs() / (cos * denom * denom)
        }
    }

    /// The density with which [`RoughDielectricLobe::sample`] picks `wi`.
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let Some(c) = self.config(wo, wi) else { return 0.0 };
        let wo_up = if wo.z > 0.0 { wo } else { -wo };
        let pm = visible_normal_pdf(wo_up, c.m, self.alpha);
        let im = wi.dot(c.m);
        if c.reflect {
            c.f * pm / (4.0 * im.abs())
        } else {
            let denom = wo.dot(c.m) + c.eta * im;
            (1.0 - c.f) * pm * c.eta * c.eta * im.abs() / (denom * denom)
        }
    }

    /// A direction by visible-normal sampling, then reflection with probability `F` (from
    /// `choice` in [0, 1)) or refraction; `None` when the result is on the wrong side.
    pub fn sample(&self, wo: Vec3, u: Vec2, choice: f32) -> Option<LobeSample> {
        if wo.z == 0.0 {
            return None;
        }
        let s = wo.z.signum();
        let wo_up = wo * s;
        let eta = self.eta_from(wo);
        let m = if self.is_delta() { Vec3::Z } else { sample_visible_normal(wo_up, self.alpha, u) };
        let f = fresnel_dielectric(wo_up.dot(m), eta);
        let wi_up = match refract(wo_up, m, eta) {
            Some(t) if choice >= f => {
                if t.z >= 0.0 {
                    return None;
                }
                t
            }
            _ => {
                let r = m * (2.0 * wo_up.dot(m)) - wo_up;
                if r.z <= 0.0 {
                    return None;
                }
                r
            }
        };
        let wi = wi_up * s;
        if self.is_delta() {
            // Choosing by F makes the weight F / F = 1 either way (the smooth dielectric).
            return Some(LobeSample { wi, weight: 1.0, pdf: 0.0 });
        }
        let pdf = self.pdf(wo, wi);
        if pdf.is_nan() || pdf <= 0.0 {
            return None;
        }
        let weight = self.eval(wo, wi) * wi.z.abs() / pdf;
        Some(LobeSample { wi, weight, pdf })
    }
}

#[cfg(test)]
mod tests;
