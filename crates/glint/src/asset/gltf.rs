//! glTF 2.0 (`.gltf` with external or embedded buffers, and `.glb`) into an [`Asset`],
//! through the `gltf` crate (which validates the JSON and reports JSON paths).
//!
//! Read: the default scene (or the first) with its node hierarchy and transforms;
//! triangle primitives (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN; points and lines are
//! skipped), indexed or not; POSITION, NORMAL, TEXCOORD_0 and TANGENT (generated from the
//! uvs where a material has a normal texture and the file has none); metallic-roughness
//! materials with their textures, normal texture and scale, emissive factor and texture,
//! alpha mode and cutoff, double-sidedness, and the extensions
//! KHR_materials_emissive_strength, KHR_texture_transform, KHR_materials_ior and
//! KHR_materials_transmission; perspective cameras; KHR_lights_punctual. Orthographic
//! cameras, skins, morph targets and animations are not read.
//!
//! Every problem is an [`AssetError`] naming the file and the JSON path.

use super::{
    AlphaMode, Asset, AssetCamera, AssetError, AssetImage, AssetLight, AssetMaterial, AssetMesh,
    DEFAULT_MATERIAL, MAX_ELEMENTS, TextureRef, UvTransform, generate_tangents,
};
use crate::math::{Rgb, Vec3};
use ::gltf::mesh::Mode;
use glam::{Mat3, Mat4, Vec2, Vec4};
use std::path::Path;
use std::sync::{Arc, Mutex};

/// Node hierarchies deeper than this are refused (a guard; real files nest a few levels).
const MAX_DEPTH: usize = 1024;

/// The last file [`load_cached`] read, with its length and modification time.
type Cached = (std::path::PathBuf, u64, Option<std::time::SystemTime>, Arc<Asset>);
static LAST: Mutex<Option<Cached>> = Mutex::new(None);

/// [`load`], reusing the last asset read when the file has not changed since (its length
/// and modification time): `glint render model.glb` reads the model once for the camera
/// and once for the meshes, and a large one should not be parsed twice.
pub fn load_cached(path: &Path) -> Result<Arc<Asset>, AssetError> {
    let meta = std::fs::metadata(path)
        .map_err(|e| AssetError::at_path(path, "", format!("cannot read: {e}")))?;
    let (len, modified) = (meta.len(), meta.modified().ok());
    let mut last = LAST.lock().unwrap_or_else(|p| p.into_inner());
    if let Some((p, l, m, a)) = last.as_ref()
        && p == path
        && *l == len
        && *m == modified
        && modified.is_some()
    {
        return Ok(a.clone());
    }
    let asset = Arc::new(load(path)?);
    *last = Some((path.to_path_buf(), len, modified, asset.clone()));
    Ok(asset)
}

/// Reads the glTF file at `path` and its buffers and images.
pub fn load(path: &Path) -> Result<Asset, AssetError> {
    // The glTF reader opens the file itself: first make sure it is a regular file within
    // the mesh-file limit, so a FIFO, a device or a huge file is refused, not read.
    crate::limits::read_regular_file(path, crate::limits::MAX_MESH_FILE_BYTES)
        .map_err(|e| AssetError::at_path(path, "", format!("cannot read: {e}")))?;
    // The `gltf` crate's validation indexes some arrays before checking them (an
    // out-of-range POSITION accessor panics in gltf-json 1.4.1); such a file is refused
    // like any other invalid one rather than taking the renderer down.
    let imported = std::panic::catch_unwind(|| ::gltf::import(path)).map_err(|panic| {
        let why = panic
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| panic.downcast_ref::<&str>().copied())
            .unwrap_or("unknown");
        AssetError::at_path(path, "", format!("invalid glTF (the glTF reader failed: {why})"))
    })?;
    let (doc, buffers, images) =
        imported.map_err(|e| AssetError::at_path(path, "", import_message(e)))?;
    let mut asset = Asset { file: path.to_path_buf(), ..Asset::default() };
    for (i, img) in images.iter().enumerate() {
        asset.images.push(image(path, i, doc.images().nth(i).and_then(|m| m.name()), img)?);
    }
    for m in doc.materials() {
        asset.materials.push(material(path, &m)?);
    }
    let Some(scene) = doc.default_scene().or_else(|| doc.scenes().next()) else {
        return Ok(asset);
    };
    let mut seen = vec![false; doc.nodes().len()];
    let mut ctx = Ctx { file: path, buffers: &buffers, asset: &mut asset, seen: &mut seen };
    for node in scene.nodes() {
        ctx.visit(&node, Mat4::IDENTITY, 0)?;
    }
    Ok(asset)
}

fn import_message(e: ::gltf::Error) -> String {
    match e {
        // The crate lists each problem as `path: reason;`.
        ::gltf::Error::Validation(_) => e.to_string(),
        ::gltf::Error::Io(io) => format!("cannot read: {io}"),
        other => format!("cannot load: {other}"),
    }
}

struct Ctx<'a> {
    file: &'a Path,
    buffers: &'a [::gltf::buffer::Data],
    asset: &'a mut Asset,
    seen: &'a mut [bool],
}

impl Ctx<'_> {
    fn err(&self, path: String, message: impl Into<String>) -> AssetError {
        AssetError::at_path(self.file, path, message)
    }

    fn visit(&mut self, node: &::gltf::Node, parent: Mat4, depth: usize) -> Result<(), AssetError> {
        let path = format!("nodes[{}]", node.index());
        if depth > MAX_DEPTH {
            return Err(self.err(path, format!("nests deeper than {MAX_DEPTH} levels")));
        }
        // glTF forbids a node with two parents, so a second visit is a cycle or a shared
        // child: both would make the hierarchy ambiguous.
        if std::mem::replace(&mut self.seen[node.index()], true) {
            return Err(self.err(path, "is reached twice (a cycle, or a node with two parents)"));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        if !world.is_finite() {
            return Err(self.err(path, "has a non-finite transform"));
        }
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                let p = format!("meshes[{}].primitives[{}]", mesh.index(), prim.index());
                let name = format!(
                    "{}/{}#{}",
                    node.name().unwrap_or(&path),
                    mesh.name().unwrap_or(""),
                    prim.index()
                );
                if let Some(m) = self.primitive(&prim, &world, p, name)? {
                    self.asset.meshes.push(m);
                }
            }
        }
        if let Some(camera) = node.camera()
            && let ::gltf::camera::Projection::Perspective(persp) = camera.projection()
        {
            let position = world.transform_point3a(Vec3::ZERO);
            let forward = world.transform_vector3a(Vec3::NEG_Z).normalize_or_zero();
            let up = world.transform_vector3a(Vec3::Y).normalize_or_zero();
            if forward == Vec3::ZERO || up == Vec3::ZERO {
                return Err(self.err(path, "places its camera with a degenerate transform"));
            }
            self.asset.cameras.push(AssetCamera {
                name: camera.name().unwrap_or("").to_string(),
                position,
                forward,
                up,
                yfov: persp.yfov().to_degrees(),
                aspect: persp.aspect_ratio(),
            });
        }
        if let Some(light) = node.light() {
            let c = Rgb::from(light.color()) * light.intensity();
            let lpath = format!("extensions.KHR_lights_punctual.lights[{}]", light.index());
            if !c.is_finite() || c.min_element() < 0.0 {
                return Err(self.err(lpath, "color * intensity must be finite and >= 0"));
            }
            let position = world.transform_point3a(Vec3::ZERO);
            let direction = world.transform_vector3a(Vec3::NEG_Z).normalize_or_zero();
            use ::gltf::khr_lights_punctual::Kind;
            let l = match light.kind() {
                Kind::Directional => AssetLight::Directional { direction, irradiance: c },
                Kind::Point => AssetLight::Point { position, intensity: c },
                Kind::Spot { inner_cone_angle, outer_cone_angle } => AssetLight::Spot {
                    position,
                    direction,
                    intensity: c,
                    inner_deg: inner_cone_angle.to_degrees(),
                    outer_deg: outer_cone_angle.to_degrees(),
                },
            };
            if direction == Vec3::ZERO && !matches!(l, AssetLight::Point { .. }) {
                return Err(self.err(path, "points its light with a degenerate transform"));
            }
            self.asset.lights.push(l);
        }
        for child in node.children() {
            self.visit(&child, world, depth + 1)?;
        }
        Ok(())
    }

    /// One primitive in world space; `None` for points and lines.
    fn primitive(
        &self,
        prim: &::gltf::Primitive,
        world: &Mat4,
        path: String,
        name: String,
    ) -> Result<Option<AssetMesh>, AssetError> {
        let mode = prim.mode();
        if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
            return Ok(None);
        }
        for (semantic, accessor) in prim.attributes() {
            if accessor.count() > MAX_ELEMENTS {
                return Err(self.err(
                    format!("{path}.attributes.{semantic:?}"),
                    format!("has {} elements, more than glint reads", accessor.count()),
                ));
            }
        }
        let reader = prim.reader(|b| self.buffers.get(b.index()).map(|d| &d.0[..]));
        let positions: Vec<Vec3> = reader
            .read_positions()
            .ok_or_else(|| self.err(format!("{path}.attributes"), "has no readable POSITION"))?
            .map(Vec3::from)
            .collect();
        let n = positions.len();
        let same_len = |what: &str, len: usize| -> Result<(), AssetError> {
            if len == n {
                Ok(())
            } else {
                Err(self.err(
                    format!("{path}.attributes.{what}"),
                    format!("has {len} elements, POSITION has {n}"),
                ))
            }
        };
        let normals: Vec<Vec3> =
            reader.read_normals().map_or_else(Vec::new, |r| r.map(Vec3::from).collect());
        if !normals.is_empty() {
            same_len("NORMAL", normals.len())?;
        }
        let uvs: Vec<Vec2> = reader
            .read_tex_coords(0)
            .map_or_else(Vec::new, |r| r.into_f32().map(Vec2::from).collect());
        if !uvs.is_empty() {
            same_len("TEXCOORD_0", uvs.len())?;
        }
        let mut tangents: Vec<Vec4> =
            reader.read_tangents().map_or_else(Vec::new, |r| r.map(Vec4::from).collect());
        if !tangents.is_empty() {
            same_len("TANGENT", tangents.len())?;
        }
        let indices: Vec<u32> = match prim.indices() {
            None => (0..n as u32).collect(),
            Some(acc) => {
                if acc.count() > MAX_ELEMENTS {
                    return Err(self.err(format!("{path}.indices"), "has too many elements"));
                }
                reader
                    .read_indices()
                    .ok_or_else(|| self.err(format!("{path}.indices"), "cannot be read"))?
                    .into_u32()
                    .collect()
            }
        };
        if let Some((k, &i)) = indices.iter().enumerate().find(|&(_, &i)| i as usize >= n) {
            return Err(self.err(
                format!("{path}.indices"),
                format!("element {k} is {i}, but there are only {n} vertices"),
            ));
        }
        let mut triangles: Vec<[u32; 3]> = match mode {
            Mode::Triangles => indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
            // Every other strip triangle is turned so that all face the same way.
            Mode::TriangleStrip => (0..indices.len().saturating_sub(2))
                .map(|k| {
                    let (a, b, c) = (indices[k], indices[k + 1], indices[k + 2]);
                    if k.is_multiple_of(2) { [a, b, c] } else { [b, a, c] }
                })
                .collect(),
            _ => (1..indices.len().saturating_sub(1))
                .map(|k| [indices[0], indices[k], indices[k + 1]])
                .collect(),
        };
        let material = prim.material().index().map_or(DEFAULT_MATERIAL, |i| i as u32);

        // To world space: normals by the inverse transpose; a mirroring transform turns
        // the winding (and the bitangent's handedness) around so fronts stay fronts.
        let positions: Vec<Vec3> = positions.iter().map(|&p| world.transform_point3a(p)).collect();
        let m3 = Mat3::from_mat4(*world);
        let normal_m = m3.inverse().transpose();
        let normals: Vec<Vec3> =
            normals.iter().map(|&v| (normal_m * v).normalize_or(Vec3::Z)).collect();
        let mirrored = m3.determinant() < 0.0;
        if mirrored {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        for t in &mut tangents {
            let xyz = (m3 * Vec3::from(t.truncate())).normalize_or(Vec3::X);
            *t = xyz.extend(if mirrored { -t.w } else { t.w });
        }
        let needs_tangents = prim.material().normal_texture().is_some();
        if needs_tangents && tangents.is_empty() && !uvs.is_empty() {
            tangents = generate_tangents(&positions, &normals, &uvs, &triangles);
        }
        let count = triangles.len();
        Ok(Some(AssetMesh {
            name,
            positions,
            normals,
            uvs,
            tangents,
            triangles,
            materials: vec![material; count],
        }))
    }
}

/// A decoded image, its values scaled to [0, 1].
fn image(
    file: &Path,
    index: usize,
    name: Option<&str>,
    data: &::gltf::image::Data,
) -> Result<AssetImage, AssetError> {
    use ::gltf::image::Format;
    let (channels, bytes) = match data.format {
        Format::R8 => (1, 1),
        Format::R8G8 => (2, 1),
        Format::R8G8B8 => (3, 1),
        Format::R8G8B8A8 => (4, 1),
        Format::R16 => (1, 2),
        Format::R16G16 => (2, 2),
        Format::R16G16B16 => (3, 2),
        Format::R16G16B16A16 => (4, 2),
        Format::R32G32B32FLOAT => (3, 4),
        Format::R32G32B32A32FLOAT => (4, 4),
    };
    let texels = data.width as usize * data.height as usize;
    if texels == 0 || texels > MAX_ELEMENTS || data.pixels.len() != texels * channels * bytes {
        return Err(AssetError::at_path(
            file,
            format!("images[{index}]"),
            format!(
                "decodes to {} bytes for {}x{} texels",
                data.pixels.len(),
                data.width,
                data.height
            ),
        ));
    }
    let values: Vec<f32> = match bytes {
        1 => data.pixels.iter().map(|&b| f32::from(b) / 255.0).collect(),
        2 => data
            .pixels
            .chunks_exact(2)
            .map(|b| f32::from(u16::from_le_bytes([b[0], b[1]])) / 65535.0)
            .collect(),
        _ => data
            .pixels
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect(),
    };
    Ok(AssetImage {
        name: name.unwrap_or("").to_string(),
        width: data.width,
        height: data.height,
        channels: channels as u32,
        data: values,
    })
}

/// KHR_texture_transform from an extension object (the crate reads it for `Info`, but
/// not for the normal texture).
fn transform_from_json(v: Option<&::gltf::json::Value>) -> (UvTransform, Option<u32>) {
    let Some(v) = v else { return (UvTransform::IDENTITY, None) };
    let pair = |key: &str, default: Vec2| -> Vec2 {
        v.get(key)
            .and_then(|a| a.as_array())
            .filter(|a| a.len() == 2)
            .and_then(|a| Some(Vec2::new(a[0].as_f64()? as f32, a[1].as_f64()? as f32)))
            .unwrap_or(default)
    };
    let t = UvTransform {
        offset: pair("offset", Vec2::ZERO),
        rotation: v.get("rotation").and_then(|r| r.as_f64()).unwrap_or(0.0) as f32,
        scale: pair("scale", Vec2::ONE),
    };
    (t, v.get("texCoord").and_then(|c| c.as_u64()).map(|c| c as u32))
}

fn texture_ref(
    file: &Path,
    path: &str,
    texture: ::gltf::texture::Texture,
    tex_coord: u32,
    transform: (UvTransform, Option<u32>),
) -> Result<TextureRef, AssetError> {
    let tex_coord = transform.1.unwrap_or(tex_coord);
    if tex_coord != 0 {
        return Err(AssetError::at_path(
            file,
            format!("{path}.texCoord"),
            format!("is {tex_coord}; glint reads only TEXCOORD_0"),
        ));
    }
    let t = transform.0;
    if !(t.offset.is_finite() && t.rotation.is_finite() && t.scale.is_finite()) {
        return Err(AssetError::at_path(
            file,
            format!("{path}.extensions.KHR_texture_transform"),
            "must be finite",
        ));
    }
    use ::gltf::texture::WrappingMode;
    let repeat = texture.sampler().wrap_s() != WrappingMode::ClampToEdge;
    Ok(TextureRef { image: texture.source().index(), tex_coord, transform: t, repeat })
}

fn info_ref(
    file: &Path,
    path: &str,
    info: &::gltf::texture::Info,
) -> Result<TextureRef, AssetError> {
    let transform = match info.texture_transform() {
        None => (UvTransform::IDENTITY, None),
        Some(t) => (
            UvTransform {
                offset: Vec2::from(t.offset()),
                rotation: t.rotation(),
                scale: Vec2::from(t.scale()),
            },
            t.tex_coord(),
        ),
    };
    texture_ref(file, path, info.texture(), info.tex_coord(), transform)
}

fn material(file: &Path, m: &::gltf::Material) -> Result<AssetMaterial, AssetError> {
    let base = format!("materials[{}]", m.index().unwrap_or(0));
    let pbr = m.pbr_metallic_roughness();
    let pp = format!("{base}.pbrMetallicRoughness");
    let check = |what: String, ok: bool| -> Result<(), AssetError> {
        if ok { Ok(()) } else { Err(AssetError::at_path(file, what, "is out of range")) }
    };
    let base_color = Vec4::from(pbr.base_color_factor());
    check(
        format!("{pp}.baseColorFactor"),
        base_color.is_finite() && base_color.min_element() >= 0.0,
    )?;
    let metallic = pbr.metallic_factor();
    check(format!("{pp}.metallicFactor"), (0.0..=1.0).contains(&metallic))?;
    let roughness = pbr.roughness_factor();
    check(format!("{pp}.roughnessFactor"), (0.0..=1.0).contains(&roughness))?;
    let strength = m.emissive_strength().unwrap_or(1.0);
    check(
        format!("{base}.extensions.KHR_materials_emissive_strength.emissiveStrength"),
        strength.is_finite() && strength >= 0.0,
    )?;
    let emissive = Rgb::from(m.emissive_factor()) * strength;
    check(format!("{base}.emissiveFactor"), emissive.is_finite() && emissive.min_element() >= 0.0)?;
    let ior = m.ior().unwrap_or(1.5);
    check(format!("{base}.extensions.KHR_materials_ior.ior"), ior.is_finite() && ior >= 1.0)?;
    let (transmission, transmission_texture) = match m.transmission() {
        None => (0.0, None),
        Some(t) => {
            let tp = format!("{base}.extensions.KHR_materials_transmission");
            check(
                format!("{tp}.transmissionFactor"),
                (0.0..=1.0).contains(&t.transmission_factor()),
            )?;
            let tex = t
                .transmission_texture()
                .map(|i| info_ref(file, &format!("{tp}.transmissionTexture"), &i))
                .transpose()?;
            (t.transmission_factor(), tex)
        }
    };
    let alpha = match m.alpha_mode() {
        ::gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
        ::gltf::material::AlphaMode::Blend => AlphaMode::Blend,
        ::gltf::material::AlphaMode::Mask => {
            let cutoff = m.alpha_cutoff().unwrap_or(0.5);
            check(format!("{base}.alphaCutoff"), cutoff.is_finite() && cutoff >= 0.0)?;
            AlphaMode::Mask { cutoff }
        }
    };
    let (normal_texture, normal_scale) = match m.normal_texture() {
        None => (None, 1.0),
        Some(nt) => {
            let np = format!("{base}.normalTexture");
            let transform = transform_from_json(nt.extension_value("KHR_texture_transform"));
            check(format!("{np}.scale"), nt.scale().is_finite())?;
            (Some(texture_ref(file, &np, nt.texture(), nt.tex_coord(), transform)?), nt.scale())
        }
    };
    Ok(AssetMaterial {
        name: m.name().unwrap_or("").to_string(),
        base_color,
        base_color_texture: pbr
            .base_color_texture()
            .map(|i| info_ref(file, &format!("{pp}.baseColorTexture"), &i))
            .transpose()?,
        metallic,
        roughness,
        metallic_roughness_texture: pbr
            .metallic_roughness_texture()
            .map(|i| info_ref(file, &format!("{pp}.metallicRoughnessTexture"), &i))
            .transpose()?,
        normal_texture,
        normal_scale,
        emissive,
        emissive_texture: m
            .emissive_texture()
            .map(|i| info_ref(file, &format!("{base}.emissiveTexture"), &i))
            .transpose()?,
        alpha,
        ior,
        transmission,
        transmission_texture,
        double_sided: m.double_sided(),
        specular: None,
        specular_texture: None,
        alpha_texture: None,
    })
}
