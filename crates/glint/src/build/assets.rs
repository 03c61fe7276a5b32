//! Stage 2, model files: an [`Asset`] (glTF, or OBJ with MTL) as glint meshes and
//! materials, each material holding its normal map.
//!
//! This is the one place that knows both the neutral asset and glint's `Material` enum.
//! One material per mesh primitive, so an asset mesh is split by material; a material is
//! one of glint's BSDFs chosen by the glTF parameters (see [`map_material`]); textures
//! glint cannot yet read per texel (metallic-roughness, emissive, transmission) enter as
//! their mean (`docs/assets.md` lists what is approximate).

use super::materials::add_texture;
use crate::asset::{Asset, AssetImage, AssetMaterial, DEFAULT_MATERIAL, TextureRef, UvTransform};
use crate::geometry::{Mesh, MeshTransform};
use crate::ids::TextureId;
use crate::material::{Material, MetalLobe, RoughDielectricLobe};
use crate::math::{Rgb, Vec3};
use crate::obj::{Corner, NONE, ObjMesh};
use crate::texture::image::{Image, srgb_to_linear};
use crate::texture::{Filter, ImageTexture, Texture, Wrap};
use glam::Vec2;
use std::collections::HashMap;

/// What a scene adds for one asset.
#[derive(Debug, Default)]
pub(super) struct GlintParts {
    /// One per asset material (and glTF's default material last, if a mesh needs it),
    /// each with its normal map.
    pub materials: Vec<Material>,
    /// Meshes, each with its index into `materials` and a label for messages.
    pub meshes: Vec<(Mesh, u32, String)>,
}

/// How an image is read: colours are sRGB-decoded, data (roughness, normals) is not.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum Use {
    Color,
    Data,
}

/// Image conversions already made, so that an image shared by materials is converted once.
#[derive(Default)]
struct Images {
    done: HashMap<(usize, u32, u32, u32, bool), Texture>,
}

fn decode(v: f32, u: Use) -> f32 {
    match u {
        Use::Color => srgb_to_linear(v),
        Use::Data => v,
    }
}

/// The mean of one decoded channel (0..3) of an image.
fn channel_mean(img: &AssetImage, channel: usize, u: Use) -> f32 {
    let mut sum = 0.0f64;
    for y in 0..img.height {
        for x in 0..img.width {
            sum += f64::from(decode(img.rgba(x, y)[channel], u));
        }
    }
    (sum / (f64::from(img.width) * f64::from(img.height))) as f32
}

impl Images {
    /// `factor * image` as a glint texture (`factor` baked into the texels).
    fn texture(&mut self, asset: &Asset, r: &TextureRef, factor: Rgb, u: Use) -> Option<Texture> {
        let img = asset.images.get(r.image)?;
        let key =
            (r.image, factor.x.to_bits(), factor.y.to_bits(), factor.z.to_bits(), u == Use::Color);
        if let Some(t) = self.done.get(&key) {
            return Some(t.clone());
        }
        let mut pixels = Vec::with_capacity((img.width * img.height) as usize);
        for y in 0..img.height {
            for x in 0..img.width {
                let c = img.rgba(x, y);
                pixels.push([
                    decode(c.x, u) * factor.x,
                    decode(c.y, u) * factor.y,
                    decode(c.z, u) * factor.z,
                ]);
            }
        }
        let image = Image::from_rows_top_down(img.width, img.height, pixels)?;
        let wrap = if r.repeat { Wrap::Repeat } else { Wrap::Clamp };
        let t = Texture::Image(ImageTexture::new(image, wrap, Filter::Trilinear, 1.0));
        self.done.insert(key, t.clone());
        Some(t)
    }

    /// A normal map with glTF's `scale` applied to x and y (as the specification's
    /// `normalize((sample * 2 - 1) * vec3(scale, scale, 1))`), re-encoded to [0, 1].
    fn normal_map(&mut self, asset: &Asset, r: &TextureRef, scale: f32) -> Option<Texture> {
        let img = asset.images.get(r.image)?;
        let mut pixels = Vec::with_capacity((img.width * img.height) as usize);
        for y in 0..img.height {
            for x in 0..img.width {
                let c = img.rgba(x, y);
                let n = Vec3::new(
                    (c.x * 2.0 - 1.0) * scale,
                    (c.y * 2.0 - 1.0) * scale,
                    c.z * 2.0 - 1.0,
                )
                .normalize_or(Vec3::Z);
                let e = (n + Vec3::ONE) * 0.5;
                pixels.push([e.x, e.y, e.z]);
            }
        }
        let image = Image::from_rows_top_down(img.width, img.height, pixels)?;
        let wrap = if r.repeat { Wrap::Repeat } else { Wrap::Clamp };
        Some(Texture::Image(ImageTexture::new(image, wrap, Filter::Bilinear, 1.0)))
    }
}

/// One asset material as one of today's glint materials, following the glTF
/// specification's appendix B as far as a single BSDF can:
/// - emissive (any channel of `emissive` > 0): `Emissive` with the emissive factor times
///   the mean of the emissive texture; the surface's reflection is dropped;
/// - `transmission >= 0.5`: `rough_dielectric` (or `dielectric` at roughness 0) with
///   `ior`: appendix B's `specular_btdf` mixed with the dielectric's reflection, which is
///   exactly what Walter's rough interface is, colourless;
/// - `metallic >= 0.5`: `metal` with `reflectance` = base colour (appendix B's
///   `conductor_fresnel` at F0 = base colour, approximated by Fresnel 1), `roughness`;
/// - an MTL material with `Ks`: `phong`;
/// - else `diffuse` with the base colour (appendix B's 4 % specular coat left out).
///
/// `metallic` and `roughness` are the factors times the mean of their texture channels
/// (B and G). The normal map is kept on the materials that take one (diffuse, phong,
/// mirror, metal); glass and emitters are shaded without it.
/// Its textures are added to `textures`, the scene's texture table.
fn map_material(
    asset: &Asset,
    m: &AssetMaterial,
    images: &mut Images,
    textures: &mut Vec<Texture>,
) -> Material {
    let mr = m.metallic_roughness_texture.as_ref().and_then(|r| asset.images.get(r.image));
    let metallic = m.metallic * mr.map_or(1.0, |i| channel_mean(i, 2, Use::Data));
    let roughness = m.roughness * mr.map_or(1.0, |i| channel_mean(i, 1, Use::Data));
    let transmission = m.transmission
        * m.transmission_texture
            .as_ref()
            .and_then(|r| asset.images.get(r.image))
            .map_or(1.0, |i| channel_mean(i, 0, Use::Data));
    let normal_map = m
        .normal_texture
        .as_ref()
        .and_then(|r| images.normal_map(asset, r, m.normal_scale))
        .map(|t| add_texture(textures, t));
    let base = m.base_color.truncate();
    let mut base_color = || -> TextureId {
        let t = m
            .base_color_texture
            .as_ref()
            .and_then(|r| images.texture(asset, r, Rgb::from(base), Use::Color))
            .unwrap_or(Texture::Constant(Rgb::from(base)));
        add_texture(textures, t)
    };
    let emissive = match m.emissive_texture.as_ref().and_then(|r| asset.images.get(r.image)) {
        None => m.emissive,
        Some(img) => {
            m.emissive
                * Rgb::new(
                    channel_mean(img, 0, Use::Color),
                    channel_mean(img, 1, Use::Color),
                    channel_mean(img, 2, Use::Color),
                )
        }
    };
    if emissive.max_element() > 0.0 {
        Material::Emissive { radiance: emissive, two_sided: m.double_sided }
    } else if transmission >= 0.5 {
        if roughness == 0.0 {
            Material::Dielectric { ior: m.ior, absorption: Rgb::ZERO }
        } else {
            Material::RoughDielectric { lobe: RoughDielectricLobe::new(m.ior, roughness) }
        }
    } else if metallic >= 0.5 {
        let reflectance = base_color();
        if roughness == 0.0 {
            Material::Mirror { reflectance, normal_map }
        } else {
            Material::Metal { reflectance, lobe: MetalLobe::new(roughness), normal_map }
        }
    } else if let Some((specular, exponent)) = m.specular {
        Material::Phong { albedo: base_color(), specular, exponent, normal_map }
    } else {
        Material::Diffuse { albedo: base_color(), normal_map }
    }
}

/// Glint's texture coordinate for a file's: the material's texture transform (its base
/// colour texture's, else its normal texture's), then v turned upward (glint's images
/// have v = 0 at the bottom row, glTF's and MTL's at the top... for MTL see
/// [`crate::obj_mtl`], which hands over uvs already flipped).
fn uv_transform(m: Option<&AssetMaterial>) -> UvTransform {
    m.and_then(|m| m.base_color_texture.or(m.normal_texture))
        .map_or(UvTransform::IDENTITY, |r| r.transform)
}

/// The asset as glint meshes and materials, every vertex then placed by `transform` (the
/// scene object's own scale, rotate_y and translate). `override_material`: when the
/// scene object names a material, the asset's materials are not converted and every mesh
/// gets `u32::MAX` (the caller substitutes its own index). The materials' textures are
/// added to `textures`, the scene's texture table.
pub(super) fn to_glint(
    asset: &Asset,
    transform: &MeshTransform,
    override_material: bool,
    textures: &mut Vec<Texture>,
) -> GlintParts {
    let mut parts = GlintParts::default();
    let mut images = Images::default();
    let default = AssetMaterial::default();
    let uses_default = asset.meshes.iter().any(|m| m.materials.contains(&DEFAULT_MATERIAL));
    if !override_material {
        for m in asset.materials.iter().chain(uses_default.then_some(&default)) {
            parts.materials.push(map_material(asset, m, &mut images, textures));
        }
    }
    let default_index = asset.materials.len() as u32;
    for mesh in &asset.meshes {
        // Triangles grouped by material, in file order within each group.
        let mut groups: Vec<(u32, Vec<usize>)> = Vec::new();
        for (t, &m) in mesh.materials.iter().enumerate() {
            let m = if m == DEFAULT_MATERIAL || m as usize >= asset.materials.len() {
                default_index
            } else {
                m
            };
            match groups.iter_mut().find(|(g, _)| *g == m) {
                Some((_, list)) => list.push(t),
                None => groups.push((m, vec![t])),
            }
        }
        for (m, tris) in groups {
            let material =
                if m == default_index { Some(&default) } else { asset.materials.get(m as usize) };
            let tf = uv_transform(material);
            let uvs: Vec<Vec2> = mesh
                .uvs
                .iter()
                .map(|&uv| {
                    let t = tf.apply(uv);
                    Vec2::new(t.x, 1.0 - t.y)
                })
                .collect();
            let has_n = mesh.normals.len() == mesh.positions.len();
            let has_t = uvs.len() == mesh.positions.len();
            let corner = |i: u32| Corner {
                v: i,
                t: if has_t { i } else { NONE },
                n: if has_n { i } else { NONE },
            };
            let obj = ObjMesh {
                positions: mesh.positions.clone(),
                uvs: if has_t { uvs } else { Vec::new() },
                normals: if has_n { mesh.normals.clone() } else { Vec::new() },
                triangles: tris.iter().map(|&t| mesh.triangles[t].map(corner)).collect(),
                ..ObjMesh::default()
            };
            let index = if override_material { u32::MAX } else { m };
            parts.meshes.push((Mesh::from_obj(&obj, transform), index, mesh.name.clone()));
        }
    }
    parts
}
