//! Materials, and what they do to light at a hit.
//!
//! Conventions (Mitsuba's): `wo` and `wi` are unit vectors pointing away from the surface,
//! `wo` toward the viewer and `wi` toward the light; `n` is the shading normal turned to
//! the side of `wo`.

mod fresnel;
pub mod microfacet;
mod sample;

pub use fresnel::{fresnel_dielectric, reflect, refract};
pub use microfacet::{MetalLobe, RoughDielectricLobe};
pub use sample::{BrdfSample, brdf_pdf, sample_brdf};

use crate::math::{Frame, Rgb, Vec3};
use crate::texture::Texture;
use std::f32::consts::PI;

#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    Diffuse {
        albedo: Texture,
    },
    /// Energy-normalised Phong: `albedo / pi + specular * (n + 2) / (2 pi) * cos(alpha)^n`.
    Phong {
        albedo: Texture,
        specular: Rgb,
        exponent: f32,
    },
    Mirror {
        reflectance: Texture,
    },
    /// `ior` relative to the outside (vacuum); `absorption` per unit length inside.
    Dielectric {
        ior: f32,
        absorption: Rgb,
    },
    Emissive {
        radiance: Rgb,
        two_sided: bool,
    },
    // ISSUE-10 SEAM (scene format 1.1): the two GGX materials, added to today's enum. With
    // the restructuring's `Bsdf`, these become two lobes that call `microfacet` the same
    // way; `eval_brdf` / `sample_brdf` / `brdf_pdf` below are where they are dispatched.
    /// `"metal"` with `roughness > 0` (roughness 0 is built as [`Material::Mirror`]).
    Metal {
        reflectance: Texture,
        lobe: MetalLobe,
    },
    /// `"rough_dielectric"` with `roughness > 0` (roughness 0 is built as
    /// [`Material::Dielectric`] without absorption).
    RoughDielectric {
        lobe: RoughDielectricLobe,
    },
}

impl Material {
    /// The diffuse albedo texture of a material that gathers direct light.
    pub fn albedo(&self) -> Option<&Texture> {
        match self {
            Material::Diffuse { albedo } | Material::Phong { albedo, .. } => Some(albedo),
            _ => None,
        }
    }

    /// Whether any texture of this material needs the ray footprint (a trilinear image).
    pub fn needs_footprint(&self) -> bool {
        match self {
            Material::Diffuse { albedo } | Material::Phong { albedo, .. } => {
                albedo.needs_footprint()
            }
            Material::Mirror { reflectance } | Material::Metal { reflectance, .. } => {
                reflectance.needs_footprint()
            }
            Material::Dielectric { .. }
            | Material::Emissive { .. }
            | Material::RoughDielectric { .. } => false,
        }
    }

    /// Whether any texture of this material reads (u, v).
    pub fn needs_uv(&self) -> bool {
        match self {
            Material::Diffuse { albedo } | Material::Phong { albedo, .. } => albedo.needs_uv(),
            Material::Mirror { reflectance } | Material::Metal { reflectance, .. } => {
                reflectance.needs_uv()
            }
            Material::Dielectric { .. }
            | Material::Emissive { .. }
            | Material::RoughDielectric { .. } => false,
        }
    }
}

/// The BRDF of a diffuse, phong or metal surface with the given albedo (a metal's
/// reflectance), for `wo`, `wi` on the side of `n` (not including the cosine).
#[inline]
pub fn eval_brdf(material: &Material, albedo: Rgb, n: Vec3, wo: Vec3, wi: Vec3) -> Rgb {
    let diffuse = albedo * (1.0 / PI);
    match *material {
        Material::Phong { specular, exponent, .. } => {
            // alpha is the angle between the mirrored light direction and the view.
            let cos_alpha = reflect(wi, n).dot(wo).max(0.0);
            diffuse + specular * ((exponent + 2.0) / (2.0 * PI) * cos_alpha.powf(exponent))
        }
        // ISSUE-10 SEAM: the metal lobe in the frame of the shading normal.
        Material::Metal { lobe, .. } => {
            let frame = Frame::from_z(n);
            albedo * lobe.eval(frame.to_local(wo), frame.to_local(wi))
        }
        _ => diffuse,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn lambert_is_albedo_over_pi() {
        let m = Material::Diffuse { albedo: Texture::Constant(Rgb::splat(0.5)) };
        let f = eval_brdf(&m, Rgb::splat(0.5), Vec3::Z, Vec3::Z, Vec3::new(0.6, 0.0, 0.8));
        assert_relative_eq!(f.x, 0.5 / PI);
    }

    #[test]
    fn phong_peak_is_on_the_mirror_direction() {
        let m = Material::Phong {
            albedo: Texture::Constant(Rgb::ZERO),
            specular: Rgb::ONE,
            exponent: 10.0,
        };
        let wi = Vec3::new(0.6, 0.0, 0.8);
        let wo = Vec3::new(-0.6, 0.0, 0.8);
        let f = eval_brdf(&m, Rgb::ZERO, Vec3::Z, wo, wi);
        assert_relative_eq!(f.x, 12.0 / (2.0 * PI), max_relative = 1e-5);
        let off = eval_brdf(&m, Rgb::ZERO, Vec3::Z, Vec3::new(0.0, 0.6, 0.8), wi);
        assert!(off.x < f.x * 0.1);
    }

    #[test]
    fn phong_reflects_no_more_than_it_receives() {
        // Directional albedo of the specular lobe at normal incidence, by quadrature: <= 1.
        let m = Material::Phong {
            albedo: Texture::Constant(Rgb::ZERO),
            specular: Rgb::ONE,
            exponent: 20.0,
        };
        let n = 400;
        let mut sum = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                let cos_t = (i as f64 + 0.5) / n as f64;
                let phi = 2.0 * std::f64::consts::PI * (j as f64 + 0.5) / n as f64;
                let sin_t = (1.0 - cos_t * cos_t).sqrt();
                let wo =
                    Vec3::new((sin_t * phi.cos()) as f32, (sin_t * phi.sin()) as f32, cos_t as f32);
                let f = eval_brdf(&m, Rgb::ZERO, Vec3::Z, wo, Vec3::Z).x as f64;
                sum += f * cos_t * (2.0 * std::f64::consts::PI) / (n * n) as f64;
            }
        }
        assert!(sum <= 1.0 && sum > 0.85, "{sum}");
    }
}
