//! Sampling a direction from a diffuse or phong BRDF, for the path tracer.

use super::{Material, eval_brdf, reflect};
use crate::math::{Frame, Rgb, Vec3, luminance};
// ISSUE-10 SEAM: metal is sampled here by its lobe (visible normals); the restructuring's
// `Bsdf::sample` takes this over.
use crate::sampling::cosine_hemisphere;
use glam::Vec2;
use std::f32::consts::PI;

/// A sampled incoming direction with its BRDF value and solid-angle density.
#[derive(Clone, Copy, Debug)]
pub struct BrdfSample {
    pub wi: Vec3,
    pub f: Rgb,
    pub pdf: f32,
}

/// Probability of sampling the diffuse lobe of a phong material (by luminance), 1 for
/// diffuse.
fn diffuse_probability(material: &Material, albedo: Rgb) -> f32 {
    match *material {
        Material::Phong { specular, .. } => {
            let (d, s) = (luminance(albedo), luminance(specular));
            if d + s > 0.0 { d / (d + s) } else { 1.0 }
        }
        _ => 1.0,
    }
}

/// The density with which [`sample_brdf`] picks `wi`.
pub fn brdf_pdf(material: &Material, albedo: Rgb, n: Vec3, wo: Vec3, wi: Vec3) -> f32 {
    let cos = n.dot(wi);
    if cos <= 0.0 {
        return 0.0;
    }
    if let Material::Metal { lobe, .. } = material {
        let frame = Frame::from_z(n);
        return lobe.pdf(frame.to_local(wo), frame.to_local(wi));
    }
    let pd = diffuse_probability(material, albedo);
    let mut pdf = pd * cos / PI;
    if let Material::Phong { exponent, .. } = *material {
        let cos_alpha = reflect(wo, n).dot(wi).max(0.0);
        pdf += (1.0 - pd) * (exponent + 1.0) / (2.0 * PI) * cos_alpha.powf(exponent);
    }
    pdf
}

/// A direction from the diffuse lobe (cosine-weighted) or, for phong, the specular lobe
/// (`cos^n` around the mirror direction); `None` below the surface.
pub fn sample_brdf(
    material: &Material,
    albedo: Rgb,
    n: Vec3,
    wo: Vec3,
    u: Vec2,
) -> Option<BrdfSample> {
    if let Material::Metal { lobe, .. } = material {
        let frame = Frame::from_z(n);
        let s = lobe.sample(frame.to_local(wo), u)?;
        let wi = frame.to_world(s.wi);
        // A metal here is never the delta lobe (roughness 0 is built as a mirror).
        return (s.pdf > 0.0).then(|| BrdfSample {
            wi,
            f: eval_brdf(material, albedo, n, wo, wi),
            pdf: s.pdf,
        });
    }
    let pd = diffuse_probability(material, albedo);
    let wi = if u.x < pd {
        let u = Vec2::new(u.x / pd, u.y);
        Frame::from_z(n).to_world(cosine_hemisphere(u.min(Vec2::splat(1.0 - f32::EPSILON))))
    } else {
        let Material::Phong { exponent, .. } = *material else { return None };
        let u0 = ((u.x - pd) / (1.0 - pd)).clamp(0.0, 1.0);
        let cos = u0.powf(1.0 / (exponent + 1.0));
        let sin = (1.0 - cos * cos).max(0.0).sqrt();
        let phi = 2.0 * PI * u.y;
        Frame::from_z(reflect(wo, n)).to_world(Vec3::new(sin * phi.cos(), sin * phi.sin(), cos))
    };
    let pdf = brdf_pdf(material, albedo, n, wo, wi);
    (pdf > 0.0).then(|| BrdfSample { wi, f: eval_brdf(material, albedo, n, wo, wi), pdf })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::Texture;

    /// The pdf integrates to at most 1 over the sphere (less where lobes dip below the
    /// horizon), and the estimator f cos / pdf averages to the directional albedo.
    #[test]
    fn phong_sampling_pdf_is_normalised_and_unbiased() {
        let m = Material::Phong {
            albedo: Texture::Constant(Rgb::splat(0.4)),
            specular: Rgb::splat(0.4),
            exponent: 20.0,
        };
        let albedo = Rgb::splat(0.4);
        let (n, wo) = (Vec3::Z, Vec3::new(0.3, 0.0, 0.954).normalize());
        let k = 300;
        let (mut integral, mut estimate, mut quadrature) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..k {
            for j in 0..k {
                let u = Vec2::new((i as f32 + 0.5) / k as f32, (j as f32 + 0.5) / k as f32);
                if let Some(s) = sample_brdf(&m, albedo, n, wo, u) {
                    estimate += (s.f.x * n.dot(s.wi) / s.pdf) as f64;
                }
                // Quadrature over the hemisphere in (cos theta, phi).
                let cos_t = u.x as f64;
                let sin_t = (1.0 - cos_t * cos_t).sqrt();
                let phi = 2.0 * std::f64::consts::PI * u.y as f64;
                let wi =
                    Vec3::new((sin_t * phi.cos()) as f32, (sin_t * phi.sin()) as f32, cos_t as f32);
                let dw = 2.0 * std::f64::consts::PI / (k * k) as f64;
                integral += brdf_pdf(&m, albedo, n, wo, wi) as f64 * dw;
                quadrature += (eval_brdf(&m, albedo, n, wo, wi).x * wi.z) as f64 * dw;
            }
        }
        estimate /= (k * k) as f64;
        assert!(integral <= 1.0 + 1e-2 && integral > 0.9, "{integral}");
        assert!((estimate - quadrature).abs() < 0.02 * quadrature, "{estimate} vs {quadrature}");
    }
}
