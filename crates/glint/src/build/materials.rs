//! Stage 2, materials: each `[[materials]]` entry with its textures resolved by name, and
//! its normal map (read again without sRGB decoding: it holds vectors, not colours). A
//! material names its textures by [`TextureId`] in the scene's one texture table: a
//! `[[textures]]` entry by its index there, a constant colour and a normal map by the
//! entry added for it.

use super::textures::build_image_texture;
use crate::desc::{ColorDesc, MaterialKind, Origin, SceneDesc, SceneError};
use crate::ids::TextureId;
use crate::material::{Material, MetalLobe, RoughDielectricLobe};
use crate::math::Rgb;
use crate::texture::Texture;
use std::collections::HashMap;
use std::path::Path;

/// Adds `t` to the texture table; its id.
pub(super) fn add_texture(textures: &mut Vec<Texture>, t: Texture) -> TextureId {
    textures.push(t);
    TextureId(textures.len() as u32 - 1)
}

/// The materials in file order, each with its normal map. `textures` holds the file's
/// `[[textures]]` in order; constant colours and normal maps are added to it.
pub(super) fn build(
    desc: &SceneDesc,
    dir: &Path,
    textures: &mut Vec<Texture>,
) -> Result<Vec<Material>, SceneError> {
    let err = |line: u32, message: String| SceneError::new(&desc.file, line, message);
    let texture = |textures: &mut Vec<Texture>,
                   field: &ColorDesc,
                   origin: &Origin,
                   path: String|
     -> Result<TextureId, SceneError> {
        match field {
            ColorDesc::Rgb(c) => Ok(add_texture(textures, Texture::Constant(*c))),
            ColorDesc::Texture(name) => {
                let i = desc.textures.iter().position(|t| &t.name == name).ok_or_else(|| {
                    err(origin.line_of(&path), format!("{path}: unknown texture \"{name}\""))
                })?;
                Ok(TextureId(i as u32))
            }
        }
    };
    // A normal map is read once however many materials use it.
    let mut normal_maps: HashMap<usize, TextureId> = HashMap::new();

    let mut materials = Vec::with_capacity(desc.materials.len());
    for m in &desc.materials {
        let o = &m.origin;
        // Normal maps are read again without sRGB decoding: they hold vectors, not colours.
        let normal_map = match &m.normal_map {
            None => None,
            Some(name) => {
                let Some(i) = desc.textures.iter().position(|t| &t.name == name) else {
                    let line = o.line_of("normal_map");
                    let message =
                        format!("materials[{}].normal_map: unknown texture \"{name}\"", o.index);
                    return Err(err(line, message));
                };
                Some(match normal_maps.get(&i) {
                    Some(&id) => id,
                    None => {
                        let map = build_image_texture(desc, dir, &desc.textures[i], false)?;
                        let id = add_texture(textures, map);
                        normal_maps.insert(i, id);
                        id
                    }
                })
            }
        };
        let no_normal_map = |kind: &str| {
            if normal_map.is_some() {
                // The parser allows none here; a scene built in code may try.
                let message = format!(
                    "materials[{}].normal_map: a {kind} material takes no normal map",
                    o.index
                );
                return Err(err(o.line_of("normal_map"), message));
            }
            Ok(())
        };
        materials.push(match &m.kind {
            MaterialKind::Diffuse { albedo } => Material::Diffuse {
                albedo: texture(textures, albedo, o, "albedo".into())?,
                normal_map,
            },
            MaterialKind::Phong { albedo, specular, exponent } => Material::Phong {
                albedo: texture(textures, albedo, o, "albedo".into())?,
                specular: *specular,
                exponent: *exponent,
                normal_map,
            },
            MaterialKind::Mirror { reflectance } => Material::Mirror {
                reflectance: texture(textures, reflectance, o, "reflectance".into())?,
                normal_map,
            },
            MaterialKind::Dielectric { ior, absorption } => {
                no_normal_map("dielectric")?;
                Material::Dielectric { ior: *ior, absorption: *absorption }
            }
            MaterialKind::Emissive { radiance, two_sided } => {
                no_normal_map("emissive")?;
                Material::Emissive { radiance: *radiance, two_sided: *two_sided }
            }
            // Roughness 0 is exactly the smooth material (the format says so), built as it
            // so that both integrators treat it as a delta lobe.
            MaterialKind::Metal { reflectance, roughness } => {
                let reflectance = texture(textures, reflectance, o, "reflectance".into())?;
                if *roughness == 0.0 {
                    Material::Mirror { reflectance, normal_map }
                } else {
                    Material::Metal { reflectance, lobe: MetalLobe::new(*roughness), normal_map }
                }
            }
            MaterialKind::RoughDielectric { ior, roughness } => {
                no_normal_map("rough_dielectric")?;
                if *roughness == 0.0 {
                    Material::Dielectric { ior: *ior, absorption: Rgb::ZERO }
                } else {
                    Material::RoughDielectric { lobe: RoughDielectricLobe::new(*ior, *roughness) }
                }
            }
        });
    }
    Ok(materials)
}
