//! Stage 2, materials: each `[[materials]]` entry with its textures resolved by name, and
//! its normal map (read again without sRGB decoding: it holds vectors, not colours).

use super::textures::build_image_texture;
use crate::desc::{ColorDesc, MaterialKind, Origin, SceneDesc, SceneError};
use crate::material::Material;
use crate::texture::Texture;
use std::path::Path;

/// The materials in file order, and the normal map of each.
#[allow(clippy::type_complexity)]
pub(super) fn build(
    desc: &SceneDesc,
    dir: &Path,
    textures: &[Texture],
) -> Result<(Vec<Material>, Vec<Option<Texture>>), SceneError> {
    let err = |line: u32, message: String| SceneError::new(&desc.file, line, message);
    let texture = |field: &ColorDesc,
                   origin: &Origin,
                   path: String|
     -> Result<Texture, SceneError> {
        match field {
            ColorDesc::Rgb(c) => Ok(Texture::Constant(*c)),
            ColorDesc::Texture(name) => {
                let i = desc.textures.iter().position(|t| &t.name == name).ok_or_else(|| {
                    err(origin.line_of(&path), format!("{path}: unknown texture \"{name}\""))
                })?;
                Ok(textures[i].clone())
            }
        }
    };

    let mut materials = Vec::with_capacity(desc.materials.len());
    for m in &desc.materials {
        let o = &m.origin;
        materials.push(match &m.kind {
            MaterialKind::Diffuse { albedo } => {
                Material::Diffuse { albedo: texture(albedo, o, "albedo".into())? }
            }
            MaterialKind::Phong { albedo, specular, exponent } => Material::Phong {
                albedo: texture(albedo, o, "albedo".into())?,
                specular: *specular,
                exponent: *exponent,
            },
            MaterialKind::Mirror { reflectance } => {
                Material::Mirror { reflectance: texture(reflectance, o, "reflectance".into())? }
            }
            MaterialKind::Dielectric { ior, absorption } => {
                Material::Dielectric { ior: *ior, absorption: *absorption }
            }
            MaterialKind::Emissive { radiance, two_sided } => {
                Material::Emissive { radiance: *radiance, two_sided: *two_sided }
            }
        });
    }

    // Normal maps are read again without sRGB decoding: they hold vectors, not colours.
    let mut normal_maps = Vec::with_capacity(desc.materials.len());
    for m in &desc.materials {
        normal_maps.push(match &m.normal_map {
            None => None,
            Some(name) => {
                let Some(t) = desc.textures.iter().find(|t| &t.name == name) else {
                    let line = m.origin.line_of("normal_map");
                    let message = format!(
                        "materials[{}].normal_map: unknown texture \"{name}\"",
                        m.origin.index
                    );
                    return Err(err(line, message));
                };
                Some(build_image_texture(desc, dir, t, false)?)
            }
        });
    }

    Ok((materials, normal_maps))
}
