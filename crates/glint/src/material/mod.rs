//! Materials, and what they do to light at a hit: [`Material::bsdf`] reads a material's
//! textures at a surface point into a [`Bsdf`] (see `bsdf.rs` for the conventions and
//! for how a lobe is added); emission and the medium inside a dielectric are asked of the
//! material directly.

pub mod bsdf;
#[cfg(test)]
pub(crate) mod chi2;
mod fresnel;
pub mod gltf_pbr;
pub mod microfacet;

pub use bsdf::{Bsdf, BsdfSample, DeltaBranch, Lobe};
pub use fresnel::{fresnel_dielectric, reflect, refract};
pub use gltf_pbr::GltfPbrLobe;
pub use microfacet::{MetalLobe, RoughDielectricLobe};

use crate::math::{Frame, Rgb};
use crate::texture::{TexCoord, Texture};

#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    Diffuse {
        albedo: Texture,
        /// A tangent-space normal map (see `texture/footprint.rs`), read without sRGB.
        normal_map: Option<Texture>,
    },
    /// Energy-normalised Phong: `albedo / pi + specular * (n + 2) / (2 pi) * cos(alpha)^n`.
    Phong {
        albedo: Texture,
        specular: Rgb,
        exponent: f32,
        normal_map: Option<Texture>,
    },
    Mirror {
        reflectance: Texture,
        normal_map: Option<Texture>,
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
    /// `"metal"` (scene format 1.1): GGX, Fresnel 1 times `reflectance`. The scene builder
    /// makes roughness 0 a [`Material::Mirror`]; a delta `lobe` built in code is read as
    /// the mirror too.
    Metal {
        reflectance: Texture,
        lobe: MetalLobe,
        normal_map: Option<Texture>,
    },
    /// `"rough_dielectric"` (1.1): a GGX interface (Walter et al. 2007), `lobe.ior`
    /// relative to the outside, nothing absorbed inside. Roughness 0 is built as
    /// [`Material::Dielectric`] without absorption (and a delta `lobe` is read as it).
    RoughDielectric {
        lobe: RoughDielectricLobe,
    },
    /// glTF's metallic-roughness material (appendix B, [`GltfPbrLobe`]), read per texel:
    /// `metallic_roughness` holds roughness in G and metallic in B (the glTF texture's
    /// channels, its factors multiplied in), `ior` the dielectric's index.
    GltfPbr {
        base_color: Texture,
        metallic_roughness: Texture,
        ior: f32,
        normal_map: Option<Texture>,
    },
}

/// A reflectance read from its texture, within [0, 1] as pbrt-v4's materials clamp it.
/// A scene file's constant reflectances are refused above 1 by the parser; what reaches
/// this from elsewhere (an HDR image texel, an MTL `Kd` or glTF factor above 1) would
/// make a surface that returns more light than it receives, and a path between two such
/// surfaces grows without bound until it overflows `f32` (the fuzzer found it: albedo
/// 1e18 in the path tracer gave infinite samples).
#[inline]
fn reflectance_at(t: &Texture, tc: &TexCoord) -> Rgb {
    unit_clamped(t.eval_at(tc))
}

#[inline]
fn unit_clamped(c: Rgb) -> Rgb {
    c.clamp(Rgb::ZERO, Rgb::ONE)
}

impl Material {
    /// The BSDF at a surface point: `frame` is the shading frame (`z` on the side of `wo`),
    /// `tc` where the textures are read, `front` whether `wo` is on the geometric front
    /// (which decides the side a dielectric is entered from). `None` for an emitter, which
    /// scatters nothing.
    pub fn bsdf(&self, frame: Frame, tc: &TexCoord, front: bool) -> Option<Bsdf> {
        let lobe = match self {
            Material::Diffuse { albedo, .. } => {
                Lobe::Lambert { albedo: reflectance_at(albedo, tc) }
            }
            Material::Phong { albedo, specular, exponent, .. } => Lobe::Phong {
                albedo: reflectance_at(albedo, tc),
                specular: unit_clamped(*specular),
                exponent: *exponent,
            },
            Material::Mirror { reflectance, .. } => {
                Lobe::Mirror { reflectance: reflectance_at(reflectance, tc) }
            }
            // Entering from the front (outside, vacuum) or leaving from the back.
            Material::Dielectric { ior, .. } => {
                Lobe::Dielectric { eta: if front { *ior } else { 1.0 / *ior } }
            }
            Material::Metal { reflectance, lobe, .. } => {
                let reflectance = reflectance_at(reflectance, tc);
                if lobe.is_delta() {
                    Lobe::Mirror { reflectance }
                } else {
                    Lobe::Metal { reflectance, lobe: *lobe }
                }
            }
            Material::RoughDielectric { lobe } => {
                let eta = if front { lobe.ior } else { 1.0 / lobe.ior };
                if lobe.is_delta() {
                    Lobe::Dielectric { eta }
                } else {
                    // The lobe sees the side of `wo` as its outside: `ior` becomes `eta`.
                    Lobe::RoughDielectric(RoughDielectricLobe { alpha: lobe.alpha, ior: eta })
                }
            }
            Material::GltfPbr { base_color, metallic_roughness, ior, .. } => {
                // Metallic and roughness, like the colour, are fractions in [0, 1].
                let mr = reflectance_at(metallic_roughness, tc);
                Lobe::GltfPbr(GltfPbrLobe::new(reflectance_at(base_color, tc), mr.z, mr.y, *ior))
            }
            Material::Emissive { .. } => return None,
        };
        Some(Bsdf::new(frame, lobe))
    }

    /// The radiance an emitter sends toward a viewer on its front (`front`) or back side;
    /// `None` for a material that does not emit.
    pub fn emission(&self, front: bool) -> Option<Rgb> {
        match self {
            Material::Emissive { radiance, two_sided } => {
                Some(if front || *two_sided { *radiance } else { Rgb::ZERO })
            }
            Material::Diffuse { .. }
            | Material::Phong { .. }
            | Material::Mirror { .. }
            | Material::Dielectric { .. }
            | Material::Metal { .. }
            | Material::RoughDielectric { .. }
            | Material::GltfPbr { .. } => None,
        }
    }

    /// The absorption coefficient of the medium a transmitted ray enters through the front,
    /// per unit length (Beer-Lambert); `None` for a surface with nothing inside.
    pub fn absorption_inside(&self) -> Option<Rgb> {
        match self {
            Material::Dielectric { absorption, .. } => Some(*absorption),
            Material::Diffuse { .. }
            | Material::Phong { .. }
            | Material::Mirror { .. }
            | Material::Emissive { .. }
            | Material::Metal { .. }
            | Material::RoughDielectric { .. }
            | Material::GltfPbr { .. } => None,
        }
    }

    /// The material's normal map, if it has one.
    pub fn normal_map(&self) -> Option<&Texture> {
        match self {
            Material::Diffuse { normal_map, .. }
            | Material::Phong { normal_map, .. }
            | Material::Mirror { normal_map, .. }
            | Material::Metal { normal_map, .. }
            | Material::GltfPbr { normal_map, .. } => normal_map.as_ref(),
            Material::Dielectric { .. }
            | Material::Emissive { .. }
            | Material::RoughDielectric { .. } => None,
        }
    }

    /// The diffuse albedo texture of a material that gathers direct light.
    pub fn albedo(&self) -> Option<&Texture> {
        match self {
            Material::Diffuse { albedo, .. }
            | Material::Phong { albedo, .. }
            | Material::GltfPbr { base_color: albedo, .. } => Some(albedo),
            Material::Mirror { .. }
            | Material::Dielectric { .. }
            | Material::Emissive { .. }
            | Material::Metal { .. }
            | Material::RoughDielectric { .. } => None,
        }
    }

    /// Whether any texture of this material needs the ray footprint (a trilinear image).
    pub fn needs_footprint(&self) -> bool {
        match self {
            Material::Diffuse { albedo, .. } | Material::Phong { albedo, .. } => {
                albedo.needs_footprint()
            }
            Material::Mirror { reflectance, .. } | Material::Metal { reflectance, .. } => {
                reflectance.needs_footprint()
            }
            Material::GltfPbr { base_color, metallic_roughness, .. } => {
                base_color.needs_footprint() || metallic_roughness.needs_footprint()
            }
            Material::Dielectric { .. }
            | Material::Emissive { .. }
            | Material::RoughDielectric { .. } => false,
        }
    }

    /// Whether any texture of this material reads (u, v).
    pub fn needs_uv(&self) -> bool {
        match self {
            Material::Diffuse { albedo, .. } | Material::Phong { albedo, .. } => albedo.needs_uv(),
            Material::Mirror { reflectance, .. } | Material::Metal { reflectance, .. } => {
                reflectance.needs_uv()
            }
            Material::GltfPbr { base_color, metallic_roughness, .. } => {
                base_color.needs_uv() || metallic_roughness.needs_uv()
            }
            Material::Dielectric { .. }
            | Material::Emissive { .. }
            | Material::RoughDielectric { .. } => false,
        }
    }
}
