//! Materials, and what they do to light at a hit: [`Material::bsdf`] reads a material's
//! textures (through the scene's texture table, by [`TextureId`]) at a surface point into
//! a [`Bsdf`] (see `bsdf.rs` for the conventions and
//! for how a lobe is added); emission ([`Material::emission`], read per texel where the
//! material has an [`Emission`] texture) and the medium inside a dielectric are asked of
//! the material directly. A material may both emit and scatter (a glTF material with an
//! emissive texture): the integrators add its emission at a hit and go on shading its BSDF.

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

use crate::ids::TextureId;
use crate::math::{Frame, Rgb};
use crate::texture::{TexCoord, Texture};

/// Light a scattering surface sends out by itself (glTF's emissive factor and texture):
/// emitted radiance added to what the BSDF reflects, read per texel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Emission {
    /// Linear radiance in W/(m^2 sr), looked up at the hit's texture coordinate: glTF's
    /// emissive texture (sRGB-decoded) with the emissive factor and
    /// `KHR_materials_emissive_strength` multiplied into its texels, or a constant.
    pub radiance: TextureId,
    /// Whether the back of the surface emits too (glTF's `doubleSided`).
    pub two_sided: bool,
}

/// A material. Its colours and normal maps are [`TextureId`]s into `Scene::textures`
/// (one table for all of them, so a GPU port uploads one texture buffer); the methods
/// that read them take that table.
///
/// `repr(u8)`: an explicit tag, read by one load at every hit. Without it the compiler
/// hides the tag in a niche of the glTF variant (the `bool` of its `Option<Emission>`),
/// and every `match` on a material costs a range test (measured: 1.0% more instructions
/// for the default scene).
#[derive(Clone, Debug, PartialEq)]
#[repr(u8)]
pub enum Material {
    Diffuse {
        albedo: TextureId,
        /// A tangent-space normal map (see `texture/footprint.rs`), read without sRGB.
        normal_map: Option<TextureId>,
    },
    /// Energy-normalised Phong: `albedo / pi + specular * (n + 2) / (2 pi) * cos(alpha)^n`.
    Phong {
        albedo: TextureId,
        specular: Rgb,
        exponent: f32,
        normal_map: Option<TextureId>,
    },
    Mirror {
        reflectance: TextureId,
        normal_map: Option<TextureId>,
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
        reflectance: TextureId,
        lobe: MetalLobe,
        normal_map: Option<TextureId>,
    },
    /// `"rough_dielectric"` (1.1): a GGX interface (Walter et al. 2007), `lobe.ior`
    /// relative to the outside, nothing absorbed inside. Roughness 0 is built as
    /// [`Material::Dielectric`] without absorption (and a delta `lobe` is read as it).
    RoughDielectric {
        lobe: RoughDielectricLobe,
    },
    /// glTF's metallic-roughness material (appendix B, [`GltfPbrLobe`]), read per texel:
    /// `metallic_roughness` holds roughness in G and metallic in B (the glTF texture's
    /// channels, its factors multiplied in), `ior` the dielectric's index, `emission` the
    /// light it sends out on top of what it reflects (glTF: added to the BSDF's result),
    /// `transmission` KHR_materials_transmission's share in its R channel (the factor
    /// multiplied in), refracted with `ior` (`None`: nothing transmitted).
    GltfPbr {
        base_color: TextureId,
        metallic_roughness: TextureId,
        ior: f32,
        normal_map: Option<TextureId>,
        emission: Option<Emission>,
        transmission: Option<TextureId>,
    },
}

#[inline]
fn unit_clamped(c: Rgb) -> Rgb {
    c.clamp(Rgb::ZERO, Rgb::ONE)
}

impl Material {
    /// The BSDF at a surface point: `frame` is the shading frame (`z` on the side of `wo`),
    /// `tc` where the textures are read (`textures` is the scene's texture table), `front`
    /// whether `wo` is on the geometric front (which decides the side a dielectric is
    /// entered from). `None` for an emitter, which scatters nothing.
    #[inline]
    pub fn bsdf(
        &self,
        textures: &[Texture],
        frame: Frame,
        tc: &TexCoord,
        front: bool,
    ) -> Option<Bsdf> {
        // A reflectance read from its texture, within [0, 1] as pbrt-v4's materials clamp
        // it. A scene file's constant reflectances are refused above 1 by the parser; what
        // reaches this from elsewhere (an HDR image texel, an MTL `Kd` or glTF factor
        // above 1) would make a surface that returns more light than it receives, and a
        // path between two such surfaces grows until it overflows `f32` (the fuzzer found
        // it: albedo 1e18 in the path tracer gave infinite samples).
        let eval = |id: &TextureId| unit_clamped(textures[id.index()].eval_at(tc));
        let lobe = match self {
            Material::Diffuse { albedo, .. } => Lobe::Lambert { albedo: eval(albedo) },
            Material::Phong { albedo, specular, exponent, .. } => Lobe::Phong {
                albedo: eval(albedo),
                specular: unit_clamped(*specular),
                exponent: *exponent,
            },
            Material::Mirror { reflectance, .. } => Lobe::Mirror { reflectance: eval(reflectance) },
            // Entering from the front (outside, vacuum) or leaving from the back.
            Material::Dielectric { ior, .. } => {
                Lobe::Dielectric { eta: if front { *ior } else { 1.0 / *ior } }
            }
            Material::Metal { reflectance, lobe, .. } => {
                let reflectance = eval(reflectance);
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
            Material::GltfPbr { base_color, metallic_roughness, ior, transmission, .. } => {
                // Metallic, roughness and transmission, like the colour, are fractions in
                // [0, 1].
                let mr = eval(metallic_roughness);
                let lobe = GltfPbrLobe::new(eval(base_color), mr.z, mr.y, *ior);
                match transmission {
                    // Entering through the front, or leaving through the back.
                    Some(t) => Lobe::GltfPbr(
                        lobe.with_transmission(eval(t).x, if front { *ior } else { 1.0 / *ior }),
                    ),
                    None => Lobe::GltfPbr(lobe),
                }
            }
            Material::Emissive { .. } => return None,
        };
        Some(Bsdf::new(frame, lobe))
    }

    /// The radiance the surface emits toward a viewer on its front (`front`) or back side,
    /// read at `tc` from `textures` (the scene's table) where it is a texture; `None` for
    /// a material that does not emit. A material that emits and has a BSDF (a glTF
    /// material with an emissive texture) adds this to what it reflects.
    #[inline]
    pub fn emission(&self, textures: &[Texture], tc: &TexCoord, front: bool) -> Option<Rgb> {
        match self {
            Material::Emissive { radiance, two_sided } => {
                Some(if front || *two_sided { *radiance } else { Rgb::ZERO })
            }
            Material::GltfPbr { emission: Some(e), .. } => Some(if front || e.two_sided {
                // Radiance is not a reflectance: it is not clamped to [0, 1]. The builder
                // refuses negative and non-finite factors, and texels are finite.
                textures[e.radiance.index()].eval_at(tc)
            } else {
                Rgb::ZERO
            }),
            Material::Diffuse { .. }
            | Material::Phong { .. }
            | Material::Mirror { .. }
            | Material::Dielectric { .. }
            | Material::Metal { .. }
            | Material::RoughDielectric { .. }
            | Material::GltfPbr { emission: None, .. } => None,
        }
    }

    /// What an area light of this material shines, as a texture over the surface's
    /// (u, v) (a constant for the scene file's `emissive`), and whether both sides shine;
    /// `None` for a material that does not emit. `textures` is the scene's table.
    pub fn emitter(&self, textures: &[Texture]) -> Option<(Texture, bool)> {
        match self {
            Material::Emissive { radiance, two_sided } => {
                Some((Texture::Constant(*radiance), *two_sided))
            }
            Material::GltfPbr { emission: Some(e), .. } => {
                textures.get(e.radiance.index()).map(|t| (t.clone(), e.two_sided))
            }
            Material::Diffuse { .. }
            | Material::Phong { .. }
            | Material::Mirror { .. }
            | Material::Dielectric { .. }
            | Material::Metal { .. }
            | Material::RoughDielectric { .. }
            | Material::GltfPbr { emission: None, .. } => None,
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
    pub fn normal_map(&self) -> Option<TextureId> {
        match self {
            Material::Diffuse { normal_map, .. }
            | Material::Phong { normal_map, .. }
            | Material::Mirror { normal_map, .. }
            | Material::Metal { normal_map, .. }
            | Material::GltfPbr { normal_map, .. } => *normal_map,
            Material::Dielectric { .. }
            | Material::Emissive { .. }
            | Material::RoughDielectric { .. } => None,
        }
    }

    /// The diffuse albedo texture of a material that gathers direct light.
    pub fn albedo(&self) -> Option<TextureId> {
        match self {
            Material::Diffuse { albedo, .. }
            | Material::Phong { albedo, .. }
            | Material::GltfPbr { base_color: albedo, .. } => Some(*albedo),
            Material::Mirror { .. }
            | Material::Dielectric { .. }
            | Material::Emissive { .. }
            | Material::Metal { .. }
            | Material::RoughDielectric { .. } => None,
        }
    }

    /// Whether a texture the BSDF or the emission of this material reads (the normal map
    /// aside; in `textures`, the scene's table) passes `test`. A match rather than a list
    /// of the textures: it runs at every hit, and most materials have one texture.
    #[inline]
    fn any_colour(&self, textures: &[Texture], test: impl Fn(&Texture) -> bool) -> bool {
        let passes = |id: TextureId| textures.get(id.index()).is_some_and(&test);
        match self {
            Material::Diffuse { albedo, .. } | Material::Phong { albedo, .. } => passes(*albedo),
            Material::Mirror { reflectance, .. } | Material::Metal { reflectance, .. } => {
                passes(*reflectance)
            }
            Material::GltfPbr {
                base_color, metallic_roughness, emission, transmission, ..
            } => {
                passes(*base_color)
                    || passes(*metallic_roughness)
                    || emission.is_some_and(|e| passes(e.radiance))
                    || transmission.is_some_and(passes)
            }
            Material::Dielectric { .. }
            | Material::Emissive { .. }
            | Material::RoughDielectric { .. } => false,
        }
    }

    /// Whether any colour texture of this material (in `textures`, the scene's table)
    /// needs the ray footprint (a trilinear image).
    #[inline]
    pub fn needs_footprint(&self, textures: &[Texture]) -> bool {
        self.any_colour(textures, Texture::needs_footprint)
    }

    /// Whether any colour texture of this material (in `textures`) reads (u, v).
    #[inline]
    pub fn needs_uv(&self, textures: &[Texture]) -> bool {
        self.any_colour(textures, Texture::needs_uv)
    }
}
