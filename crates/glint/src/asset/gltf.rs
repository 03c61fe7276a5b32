//! glTF 2.0 (`.gltf` with external or embedded buffers, and `.glb`) into an [`Asset`],
//! through the `gltf` crate (which parses and validates the JSON and reports JSON paths;
//! glint reads the buffers and decodes the images itself, within its limits).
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
use ::gltf::mesh::{Mode, Semantic};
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
///
/// The `gltf` crate parses and validates the JSON (or the GLB container); the buffers and
/// images it names are read here, not by the crate's `import`, so that they obey glint's
/// limits: every file is a regular file read with a size limit (a FIFO or `/dev/zero` as
/// a buffer is refused, not read), and every image, embedded or not, is decoded by glint's
/// bounded decoder, its header checked against the image size limits and the decode
/// budget shared with the scene's textures before a texel is allocated.
pub fn load(path: &Path) -> Result<Asset, AssetError> {
    // First make sure it is a regular file within the mesh-file limit, so a FIFO, a
    // device or a huge file is refused, not read.
    let bytes = crate::limits::read_regular_file(path, crate::limits::MAX_MESH_FILE_BYTES)
        .map_err(|e| AssetError::at_path(path, "", format!("cannot read: {e}")))?;
    // The `gltf` crate's validation indexes some arrays before checking them (an
    // out-of-range POSITION accessor panics in gltf-json 1.4.1); such a file is refused
    // like any other invalid one rather than taking the renderer down.
    let parsed =
        std::panic::catch_unwind(|| ::gltf::Gltf::from_slice(&bytes)).map_err(|panic| {
            let why = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("unknown");
            AssetError::at_path(path, "", format!("invalid glTF (the glTF reader failed: {why})"))
        })?;
    let ::gltf::Gltf { document: doc, blob } =
        parsed.map_err(|e| AssetError::at_path(path, "", import_message(e)))?;
    drop(bytes);
    unchecked_by_the_crate(&doc)
        .map_err(|(json, message)| AssetError::at_path(path, json, message))?;
    let base = path.parent().unwrap_or(Path::new(""));
    let buffers = read_buffers(path, base, &doc, blob)?;
    let mut asset = Asset { file: path.to_path_buf(), ..Asset::default() };
    // What this asset's images may take: the budget the live textures leave.
    let mut budget = crate::limits::MAX_TEXTURE_BYTES
        .saturating_sub(crate::texture::image::texel_bytes_in_use());
    for img in doc.images() {
        let decoded = read_image(path, base, &img, &buffers, budget)?;
        budget = budget.saturating_sub(decoded.data.len() as u64 * 4);
        asset.images.push(decoded);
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

/// Whether the `gltf` crate's reader can read `acc` as glTF allows for its use (`dims` of
/// one of `types`): the reader reads the element type it expects whatever the accessor
/// declares, steps by the bufferView's byteStride, and counts from `count - 1`, so a wrong
/// type, a stride shorter than an element or a count of 0 made it panic (gltf 1.4.1;
/// found by the `gltf` fuzz target). glTF requires all three; a file that breaks them is
/// refused.
fn readable(
    acc: &::gltf::Accessor,
    dims: ::gltf::accessor::Dimensions,
    types: &[::gltf::accessor::DataType],
) -> Result<(), String> {
    if acc.dimensions() != dims || !types.contains(&acc.data_type()) {
        let allowed: Vec<&str> = types.iter().map(|&t| component_name(t)).collect();
        return Err(format!(
            "is {} of {}, where glTF allows {} of {}",
            type_name(acc.dimensions()),
            component_name(acc.data_type()),
            type_name(dims),
            allowed.join(" or ")
        ));
    }
    if acc.count() == 0 {
        return Err("has a count of 0 (glTF requires at least 1)".into());
    }
    let short = |view: Option<::gltf::buffer::View>, size: usize| {
        view.and_then(|v| v.stride()).filter(|&stride| stride < size)
    };
    if let Some(stride) = short(acc.view(), acc.size()) {
        return Err(format!(
            "has a bufferView byteStride of {stride}, shorter than its elements ({} bytes)",
            acc.size()
        ));
    }
    if let Some(sparse) = acc.sparse() {
        let index_size = sparse.indices().index_type().size();
        let strides = [
            short(Some(sparse.indices().view()), index_size),
            short(Some(sparse.values().view()), acc.size()),
        ];
        if sparse.count() == 0 || strides.iter().any(Option::is_some) {
            return Err(
                "has a sparse part with a count of 0 or strides shorter than its elements".into()
            );
        }
    }
    Ok(())
}

/// An accessor's `type` as glTF writes it.
fn type_name(d: ::gltf::accessor::Dimensions) -> &'static str {
    use ::gltf::accessor::Dimensions as D;
    match d {
        D::Scalar => "SCALAR",
        D::Vec2 => "VEC2",
        D::Vec3 => "VEC3",
        D::Vec4 => "VEC4",
        D::Mat2 => "MAT2",
        D::Mat3 => "MAT3",
        D::Mat4 => "MAT4",
    }
}

/// An accessor's `componentType` by glTF's name for it.
fn component_name(t: ::gltf::accessor::DataType) -> &'static str {
    use ::gltf::accessor::DataType as T;
    match t {
        T::I8 => "BYTE",
        T::U8 => "UNSIGNED_BYTE",
        T::I16 => "SHORT",
        T::U16 => "UNSIGNED_SHORT",
        T::U32 => "UNSIGNED_INT",
        T::F32 => "FLOAT",
    }
}

/// What the `gltf` crate's accessors unwrap but its validation (gltf 1.4.1) lets through,
/// as the JSON path and the problem: `Image::source` panics on an image in a bufferView
/// without a mimeType and on one with neither a uri nor a bufferView, and
/// `Camera::projection` on a camera whose `type` names the projection it lacks (the first
/// found by the `gltf` fuzz target, the others read from the crate's unwraps).
fn unchecked_by_the_crate(doc: &::gltf::Document) -> Result<(), (String, &'static str)> {
    use ::gltf::json::camera::Type;
    use ::gltf::json::validation::Checked;
    let json = doc.as_json();
    for (i, img) in json.images.iter().enumerate() {
        match (&img.buffer_view, &img.uri, &img.mime_type) {
            (Some(_), _, None) => {
                let why = "is in a bufferView but has no mimeType (glTF requires one there)";
                return Err((format!("images[{i}].mimeType"), why));
            }
            (None, None, _) => {
                return Err((format!("images[{i}]"), "has neither a uri nor a bufferView"));
            }
            _ => {}
        }
    }
    for (i, cam) in json.cameras.iter().enumerate() {
        let why = match cam.type_ {
            Checked::Valid(Type::Perspective) if cam.perspective.is_none() => {
                "is of type perspective but has no perspective object"
            }
            Checked::Valid(Type::Orthographic) if cam.orthographic.is_none() => {
                "is of type orthographic but has no orthographic object"
            }
            _ => continue,
        };
        return Err((format!("cameras[{i}]"), why));
    }
    Ok(())
}

fn import_message(e: ::gltf::Error) -> String {
    match e {
        // The crate lists each problem as `path: reason;`.
        ::gltf::Error::Validation(_) => e.to_string(),
        ::gltf::Error::Io(io) => format!("cannot read: {}", crate::limits::io_message(&io)),
        other => format!("cannot load: {other}"),
    }
}

/// The bytes a buffer or image `uri` names: a `data:` URI's base64 payload, or a file
/// (relative to the glTF file, percent-encoded; or `file:`) read within `limit` bytes.
fn read_uri(
    file: &Path,
    json: &str,
    base: &Path,
    uri: &str,
    limit: u64,
) -> Result<Vec<u8>, AssetError> {
    let err = |m: String| AssetError::at_path(file, format!("{json}.uri"), m);
    if let Some(rest) = uri.strip_prefix("data:") {
        // `data:[<media type>][;base64],<data>`: glTF embeds only base64.
        let payload = rest.split_once(";base64,").map(|(_, p)| p).ok_or_else(|| {
            err("is a data URI without ;base64, (glTF embeds only base64)".into())
        })?;
        // 3 bytes for every 4 characters: the decoded size is known before decoding.
        if payload.len() as u64 / 4 * 3 > limit {
            return Err(err(format!("embeds more than the limit of {} MiB", limit >> 20)));
        }
        return base64::decode(payload).map_err(|e| err(format!("is not valid base64: {e}")));
    }
    let name: std::borrow::Cow<str> = if let Some(p) = uri.strip_prefix("file://") {
        p.into()
    } else if let Some(p) = uri.strip_prefix("file:") {
        p.into()
    } else if uri.contains(':') {
        return Err(err(format!("{uri:?} has a URI scheme glint does not read")));
    } else {
        urlencoding::decode(uri)
            .map_err(|_| err(format!("{uri:?} is not valid UTF-8 once decoded")))?
    };
    crate::limits::read_regular_file(&base.join(&*name), limit)
        .map_err(|e| err(format!("cannot read {name:?}: {e}")))
}

/// Every buffer's bytes (the GLB's binary chunk for the one without a `uri`), each at
/// least as long as its `byteLength`, padded to a multiple of 4 as the crate's readers
/// expect.
fn read_buffers(
    file: &Path,
    base: &Path,
    doc: &::gltf::Document,
    mut blob: Option<Vec<u8>>,
) -> Result<Vec<::gltf::buffer::Data>, AssetError> {
    let mut buffers = Vec::new();
    for b in doc.buffers() {
        let json = format!("buffers[{}]", b.index());
        let mut data = match b.source() {
            ::gltf::buffer::Source::Uri(uri) => {
                read_uri(file, &json, base, uri, crate::limits::MAX_MESH_FILE_BYTES)?
            }
            ::gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                AssetError::at_path(file, &json, "has no uri, and there is no GLB binary chunk")
            })?,
        };
        if data.len() < b.length() {
            return Err(AssetError::at_path(
                file,
                format!("{json}.byteLength"),
                format!("is {}, but the buffer holds {} bytes", b.length(), data.len()),
            ));
        }
        while !data.len().is_multiple_of(4) {
            data.push(0);
        }
        buffers.push(::gltf::buffer::Data(data));
    }
    Ok(buffers)
}

/// One image, decoded by glint's bounded decoder (PNG, JPEG, and the other formats glint
/// reads) into values in [0, 1] with the file's channels (grey, grey-alpha, RGB, RGBA).
/// Its header's size is checked against the image limits and `budget` (at 16 bytes a
/// texel, what the decode may hold) before anything is decoded.
fn read_image(
    file: &Path,
    base: &Path,
    img: &::gltf::Image,
    buffers: &[::gltf::buffer::Data],
    budget: u64,
) -> Result<AssetImage, AssetError> {
    let json = format!("images[{}]", img.index());
    let err = |m: String| AssetError::at_path(file, &json, m);
    let owned;
    let bytes: &[u8] = match img.source() {
        ::gltf::image::Source::Uri { uri, .. } => {
            owned = read_uri(file, &json, base, uri, crate::limits::MAX_IMAGE_FILE_BYTES)?;
            &owned
        }
        ::gltf::image::Source::View { view, .. } => {
            let data = buffers.get(view.buffer().index()).map_or(&[][..], |d| &d.0[..]);
            let range = view.offset()..view.offset().saturating_add(view.length());
            data.get(range).ok_or_else(|| {
                AssetError::at_path(
                    file,
                    format!("bufferViews[{}]", view.index()),
                    "reaches past the end of its buffer",
                )
            })?
        }
    };
    use crate::texture::image::{LoadError, check_header, decode_bounded};
    let why = |e: LoadError| match e {
        LoadError::Read(m) | LoadError::Size(m) => err(m),
        LoadError::Decode(m) => err(format!("cannot decode: {m}")),
    };
    check_header(bytes, budget, 16).map_err(why)?;
    let decoded = decode_bounded(bytes).map_err(why)?;
    let color = decoded.color();
    let (width, height) = (decoded.width(), decoded.height());
    let pick: &[usize] = match (color.channel_count(), color.has_alpha()) {
        (1, _) => &[0],
        (2, _) => &[0, 3],
        (_, false) => &[0, 1, 2],
        _ => &[0, 1, 2, 3],
    };
    let mut data = Vec::with_capacity(width as usize * height as usize * pick.len());
    // Integer texels over their largest value, as the glTF reader's own conversion did;
    // a float image clamped to [0, 1], as the asset promises.
    match color.bytes_per_pixel() / color.channel_count() {
        1 => {
            for p in decoded.into_rgba8().pixels() {
                data.extend(pick.iter().map(|&c| f32::from(p.0[c]) / 255.0));
            }
        }
        2 => {
            for p in decoded.into_rgba16().pixels() {
                data.extend(pick.iter().map(|&c| f32::from(p.0[c]) / 65535.0));
            }
        }
        _ => {
            for p in decoded.into_rgba32f().pixels() {
                let v = |x: f32| if x.is_finite() { x.clamp(0.0, 1.0) } else { 0.0 };
                data.extend(pick.iter().map(|&c| v(p.0[c])));
            }
        }
    }
    Ok(AssetImage {
        name: img.name().unwrap_or("").to_string(),
        width,
        height,
        channels: pick.len() as u32,
        data,
    })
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
            // The attribute's JSON path, named as glTF writes it (`attributes.POSITION`).
            let field = || format!("{path}.attributes.{}", semantic.to_string());
            if accessor.count() > MAX_ELEMENTS {
                let count = accessor.count();
                return Err(
                    self.err(field(), format!("has {count} elements, more than glint reads"))
                );
            }
            use ::gltf::accessor::{DataType as T, Dimensions as D};
            let (dims, types): (D, &[T]) = match semantic {
                Semantic::Positions | Semantic::Normals => (D::Vec3, &[T::F32]),
                Semantic::Tangents => (D::Vec4, &[T::F32]),
                Semantic::TexCoords(0) => (D::Vec2, &[T::F32, T::U8, T::U16]),
                _ => continue,
            };
            readable(&accessor, dims, types).map_err(|m| self.err(field(), m))?;
        }
        if let Some(acc) = prim.indices() {
            use ::gltf::accessor::{DataType as T, Dimensions as D};
            readable(&acc, D::Scalar, &[T::U8, T::U16, T::U32])
                .map_err(|m| self.err(format!("{path}.indices"), m))?;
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
        from_mtl: false,
    })
}
