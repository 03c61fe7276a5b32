//! Stage 2, model files: an [`Asset`] (glTF, or OBJ with MTL) as glint meshes and
//! materials, each material holding its normal map.
//!
//! This is the one place that knows both the neutral asset and glint's `Material` enum.
//! One material per mesh primitive, so an asset mesh is split by material; a glTF
//! material is `Material::GltfPbr` (appendix B with KHR_materials_transmission: metallic,
//! roughness and transmission per texel, and its emission per texel on top of its
//! reflection), an MTL one a classic BSDF (see [`map_material`]; `docs/assets.md` lists
//! what is approximate). MASK materials give their meshes an alpha cut-out.

use super::materials::add_texture;
use crate::asset::{AlphaMode, Asset, AssetMaterial, DEFAULT_MATERIAL, TextureRef, UvTransform};
use crate::geometry::{AlphaMask, Mesh, MeshTransform};
use crate::ids::TextureId;
use crate::material::{Emission, Material, MetalLobe, RoughDielectricLobe};
use crate::math::{Rgb, Vec3};
use crate::obj::{Corner, NONE, ObjMesh};
use crate::texture::image::{Image, srgb_to_linear};
use crate::texture::{Filter, ImageTexture, Texture, Wrap};
use glam::Vec2;
use std::collections::HashMap;
use std::sync::Arc;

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

/// One asset material as a glint material. A glTF material becomes
/// [`Material::GltfPbr`], appendix B's metal/dielectric mix read per texel: the base
/// colour texture times its factor, and the metallic-roughness texture with
/// `(1, roughnessFactor, metallicFactor)` multiplied into its (R, G, B), plus its
/// emission ([`gltf_emission`]) and transmission ([`gltf_transmission`]). An MTL
/// material keeps the classic mapping of [`map_classic`].
/// Its textures are added to `textures`, the scene's texture table.
fn map_material(
    asset: &Asset,
    m: &AssetMaterial,
    images: &mut Images,
    textures: &mut Vec<Texture>,
) -> Material {
    if m.from_mtl {
        return map_classic(asset, m, images, textures);
    }
    let normal_map = m
        .normal_texture
        .as_ref()
        .and_then(|r| images.normal_map(asset, r, m.normal_scale))
        .map(|t| add_texture(textures, t));
    let base = Rgb::from(m.base_color.truncate());
    let base_color = m
        .base_color_texture
        .as_ref()
        .and_then(|r| images.texture(asset, r, base, Use::Color))
        .unwrap_or(Texture::Constant(base));
    let factors = Rgb::new(1.0, m.roughness, m.metallic);
    let metallic_roughness = m
        .metallic_roughness_texture
        .as_ref()
        .and_then(|r| images.texture(asset, r, factors, Use::Data))
        .unwrap_or(Texture::Constant(Rgb::new(0.0, m.roughness, m.metallic)));
    Material::GltfPbr {
        base_color: add_texture(textures, base_color),
        metallic_roughness: add_texture(textures, metallic_roughness),
        ior: m.ior,
        normal_map,
        emission: gltf_emission(asset, m, images, textures),
        transmission: gltf_transmission(asset, m, images, textures),
    }
}

/// A glTF material's transmission per texel (KHR_materials_transmission): the texture's
/// R channel (linear) times the factor, or the factor alone; `None` at factor 0, which
/// transmits nothing whatever the texture.
fn gltf_transmission(
    asset: &Asset,
    m: &AssetMaterial,
    images: &mut Images,
    textures: &mut Vec<Texture>,
) -> Option<TextureId> {
    if m.transmission <= 0.0 {
        return None;
    }
    let factor = Rgb::splat(m.transmission);
    let t = m
        .transmission_texture
        .as_ref()
        .and_then(|r| images.texture(asset, r, factor, Use::Data))
        .unwrap_or(Texture::Constant(factor));
    Some(add_texture(textures, t))
}

/// A glTF material's emission per texel: the emissive texture (sRGB-decoded) times the
/// emissive factor (strength already in it), or the factor alone. `None` where the factor
/// is black, which by the specification's product emits nothing whatever the texture.
fn gltf_emission(
    asset: &Asset,
    m: &AssetMaterial,
    images: &mut Images,
    textures: &mut Vec<Texture>,
) -> Option<Emission> {
    if m.emissive.max_element() <= 0.0 {
        return None;
    }
    let radiance = m
        .emissive_texture
        .as_ref()
        .and_then(|r| images.texture(asset, r, m.emissive, Use::Color))
        .unwrap_or(Texture::Constant(m.emissive));
    Some(Emission { radiance: add_texture(textures, radiance), two_sided: m.double_sided })
}

/// An MTL material as one of glint's classic materials (MTL means Lambert by `Kd`, as
/// `docs/assets.md` says), following the glTF specification's appendix B where the
/// asset's neutral fields come from it:
/// - emissive (`Ke`, any channel > 0): `Emissive`; the surface's reflection is dropped;
/// - `transmission >= 0.5` (`d` < 1, `Tr` > 0, a glass `illum`): `rough_dielectric` (or
///   `dielectric` at roughness 0) with `ior`;
/// - `metallic >= 0.5`: `metal` with `reflectance` = base colour (Fresnel 1), `roughness`;
/// - with `Ks`: `phong`;
/// - else `diffuse` with the base colour.
///
/// MTL has no emissive, transmission or metallic-roughness maps, so these are the
/// factors. The normal map is kept on the materials that take one (diffuse, phong,
/// mirror, metal); glass and emitters are shaded without it. Its textures are added to
/// `textures`, the scene's texture table.
fn map_classic(
    asset: &Asset,
    m: &AssetMaterial,
    images: &mut Images,
    textures: &mut Vec<Texture>,
) -> Material {
    let (metallic, roughness) = (m.metallic, m.roughness);
    if m.emissive.max_element() > 0.0 {
        return Material::Emissive { radiance: m.emissive, two_sided: m.double_sided };
    }
    if m.transmission >= 0.5 {
        return if roughness == 0.0 {
            Material::Dielectric { ior: m.ior, absorption: Rgb::ZERO }
        } else {
            Material::RoughDielectric { lobe: RoughDielectricLobe::new(m.ior, roughness) }
        };
    }
    // Only the materials that reflect take their textures into the table.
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
    if metallic >= 0.5 {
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

/// The cut-out of an `alphaMode: MASK` material (MTL `map_d` is read as one), `None`
/// for every other material and for a mask that keeps everything.
///
/// glTF: alpha = `baseColorFactor`'s alpha times the base colour texture's alpha (linear,
/// never sRGB-decoded). MTL `map_d`: the texture's alpha channel where it has one (an
/// RGBA or grey-alpha PNG), else its first channel (a grey map, as the MTL format means
/// it); the factor is 1, since `d` itself maps onto glass (see `docs/assets.md`).
fn alpha_mask(asset: &Asset, m: &AssetMaterial) -> Option<Arc<AlphaMask>> {
    let AlphaMode::Mask { cutoff } = m.alpha else { return None };
    let (r, factor, from_map_d) = match (&m.alpha_texture, &m.base_color_texture) {
        (Some(r), _) => (Some(r), 1.0, true),
        (None, r) => (r.as_ref(), m.base_color.w, false),
    };
    let img = r.and_then(|r| asset.images.get(r.image));
    let Some((r, img)) = r.zip(img) else {
        // One alpha for the whole surface: a hole everywhere, or nothing to cut.
        return (factor < cutoff).then(|| Arc::new(AlphaMask::constant(factor, cutoff)));
    };
    let channel = match (from_map_d, img.channels) {
        (true, 1 | 3) => 0,
        _ => 3,
    };
    let mut alpha = Vec::with_capacity((img.width * img.height) as usize);
    for y in 0..img.height {
        for x in 0..img.width {
            alpha.push(img.rgba(x, y)[channel] * factor);
        }
    }
    let wrap = if r.repeat { Wrap::Repeat } else { Wrap::Clamp };
    AlphaMask::from_rows_top_down(img.width, img.height, alpha, wrap, cutoff).map(Arc::new)
}

/// Glint's texture coordinate for a file's: the material's texture transform (its base
/// colour texture's, else its normal texture's), then v turned upward (glint's images
/// have v = 0 at the bottom row, glTF's and MTL's at the top... for MTL see
/// [`crate::obj_mtl`], which hands over uvs already flipped).
fn uv_transform(m: Option<&AssetMaterial>) -> UvTransform {
    m.and_then(|m| m.base_color_texture.or(m.normal_texture).or(m.alpha_texture))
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
    // The cut-outs go with the file's materials: a scene object that names its own
    // material replaces them, holes included.
    let mut masks = Vec::new();
    if !override_material {
        for m in asset.materials.iter().chain(uses_default.then_some(&default)) {
            parts.materials.push(map_material(asset, m, &mut images, textures));
            masks.push(alpha_mask(asset, m));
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
            let mut glint_mesh = Mesh::from_obj(&obj, transform);
            glint_mesh.set_alpha_mask(masks.get(m as usize).cloned().flatten());
            parts.meshes.push((glint_mesh, index, mesh.name.clone()));
        }
    }
    parts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::asset::{AssetImage, AssetMesh};
    use crate::material::Lobe;
    use crate::math::Frame;
    use crate::texture::TexCoord;
    use glam::Vec4;

    /// The first texture of a test asset: image 0, uv set 0, untransformed, clamped.
    const IMAGE_0: TextureRef =
        TextureRef { image: 0, tex_coord: 0, transform: UvTransform::IDENTITY, repeat: false };

    /// The glint materials (and their texture table) of a one-triangle asset with these
    /// materials and one 2 x 1 RGBA image of `texels`.
    fn one_triangle(
        materials: Vec<AssetMaterial>,
        texels: [f32; 8],
    ) -> (Vec<Material>, Vec<Texture>) {
        let image = AssetImage {
            name: String::new(),
            width: 2,
            height: 1,
            channels: 4,
            data: texels.to_vec(),
        };
        let tri = AssetMesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            triangles: vec![[0, 1, 2]],
            materials: vec![0],
            ..AssetMesh::default()
        };
        let asset = Asset { meshes: vec![tri], materials, images: vec![image], ..Asset::default() };
        let mut textures = Vec::new();
        let parts = to_glint(&asset, &MeshTransform::IDENTITY, false, &mut textures);
        (parts.materials, textures)
    }

    /// A glTF material with a 2 x 1 metallic-roughness texture (left texel: G 0.25,
    /// B 1; right: G 0.75, B 0) and factors metallic 0.5, roughness 0.8 becomes one
    /// `GltfPbr` whose lobe, read at each texel's centre, has metallic = B x 0.5 and
    /// alpha = (G x 0.8)^2: per texel, not the texture's mean. An MTL material stays on
    /// the classic mapping (Lambert for `Kd` alone).
    #[test]
    fn metallic_and_roughness_are_read_per_texel() {
        let texels = [0.0, 0.25, 1.0, 1.0, 0.0, 0.75, 0.0, 1.0];
        let gltf = AssetMaterial {
            base_color: Vec4::new(0.5, 0.4, 0.3, 1.0),
            metallic: 0.5,
            roughness: 0.8,
            metallic_roughness_texture: Some(IMAGE_0),
            ..AssetMaterial::default()
        };
        let mtl = AssetMaterial { metallic: 0.0, from_mtl: true, ..AssetMaterial::default() };
        let (materials, textures) = one_triangle(vec![gltf, mtl], texels);
        let frame = Frame::from_z(Vec3::Z);
        let lobe_at = |u: f32| {
            let tc = TexCoord { uv: Vec2::new(u, 0.5), width: 0.0 };
            materials[0].bsdf(&textures, frame, &tc, true).unwrap().lobe
        };
        for (u, metallic, g) in [(0.25, 0.5, 0.25f32), (0.75, 0.0, 0.75)] {
            let Lobe::GltfPbr(l) = lobe_at(u) else { panic!("{:?}", lobe_at(u)) };
            assert!((l.metallic - metallic).abs() < 1e-6, "{u}: {}", l.metallic);
            let alpha = (g * 0.8).powi(2);
            assert!((l.specular.alpha - alpha).abs() < 1e-6, "{u}: {}", l.specular.alpha);
            assert_eq!(l.base(), Rgb::new(0.5, 0.4, 0.3));
            assert!((l.f0 - 0.04).abs() < 1e-7);
        }
        assert!(matches!(materials[1], Material::Diffuse { .. }));
    }

    /// An emissive glTF material with a base colour keeps its reflection (`GltfPbr` with
    /// the base colour) and emits per texel: the emissive texture sRGB-decoded times the
    /// factor (strength in it), here a 2 x 1 texture of sRGB 1 and 0.5 (linear
    /// ((0.5 + 0.055) / 1.055)^2.4), from its front only (not double-sided).
    #[test]
    fn an_emissive_gltf_material_glows_per_texel_and_reflects() {
        let texels = [1.0, 1.0, 1.0, 1.0, 0.5, 0.5, 0.5, 1.0];
        let m = AssetMaterial {
            base_color: Vec4::new(0.5, 0.4, 0.3, 1.0),
            metallic: 0.0,
            emissive: Rgb::new(4.0, 2.0, 1.0),
            emissive_texture: Some(IMAGE_0),
            ..AssetMaterial::default()
        };
        let (materials, textures) = one_triangle(vec![m.clone()], texels);
        let material = &materials[0];
        let tc = |u: f32| TexCoord { uv: Vec2::new(u, 0.5), width: 0.0 };
        let Lobe::GltfPbr(l) =
            material.bsdf(&textures, Frame::from_z(Vec3::Z), &tc(0.25), true).unwrap().lobe
        else {
            panic!("{material:?}")
        };
        assert_eq!(l.base(), Rgb::new(0.5, 0.4, 0.3));
        let half = ((0.5f32 + 0.055) / 1.055).powf(2.4);
        for (u, texel) in [(0.25, 1.0f32), (0.75, half)] {
            let e = material.emission(&textures, &tc(u), true).unwrap();
            let want = Rgb::new(4.0, 2.0, 1.0) * texel;
            assert!((e - want).abs().max_element() < 1e-5, "{u}: {e} vs {want}");
            assert_eq!(material.emission(&textures, &tc(u), false), Some(Rgb::ZERO));
        }
        // An emissive factor of 0 emits nothing, whatever the texture.
        let (dark, _) = one_triangle(vec![AssetMaterial { emissive: Rgb::ZERO, ..m }], texels);
        assert!(matches!(dark[0], Material::GltfPbr { emission: None, .. }));
    }

    /// KHR_materials_transmission per texel: factor 0.8 times the texture's R channel
    /// (linear; 2 x 1 texels of R 1 and 0.25) becomes the `GltfPbr` lobe's transmission,
    /// 0.8 and 0.2, one lobe at every texel (not a switch to glass at 0.5), refracting
    /// with `ior` entering through the front and `1 / ior` leaving through the back.
    #[test]
    fn transmission_is_read_per_texel_into_the_gltf_lobe() {
        let texels = [1.0, 0.0, 0.0, 1.0, 0.25, 1.0, 1.0, 1.0];
        let m = AssetMaterial {
            base_color: Vec4::new(0.9, 0.8, 0.7, 1.0),
            metallic: 0.0,
            roughness: 0.4,
            ior: 1.4,
            transmission: 0.8,
            transmission_texture: Some(IMAGE_0),
            ..AssetMaterial::default()
        };
        let (materials, textures) = one_triangle(vec![m.clone()], texels);
        let material = &materials[0];
        for (u, t) in [(0.25f32, 0.8f32), (0.75, 0.2)] {
            for (front, eta) in [(true, 1.4f32), (false, 1.0 / 1.4)] {
                let tc = TexCoord { uv: Vec2::new(u, 0.5), width: 0.0 };
                let bsdf = material.bsdf(&textures, Frame::from_z(Vec3::Z), &tc, front).unwrap();
                let Lobe::GltfPbr(l) = bsdf.lobe else { panic!("{material:?}") };
                assert!((l.transmission - t).abs() < 1e-6, "{u}: {}", l.transmission);
                assert!((l.eta - eta).abs() < 1e-6, "{front}: {}", l.eta);
                assert_eq!(l.base(), Rgb::new(0.9, 0.8, 0.7));
                assert!(bsdf.transmits());
            }
        }
        // Factor 0: no transmission at all, whatever the texture.
        let (opaque, _) = one_triangle(vec![AssetMaterial { transmission: 0.0, ..m }], texels);
        assert!(matches!(opaque[0], Material::GltfPbr { transmission: None, .. }));
    }
}
