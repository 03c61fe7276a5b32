//! Model files as plain data: glTF 2.0 ([`gltf`]) and OBJ with MTL materials
//! ([`crate::obj_mtl`]) become one renderer-independent [`Asset`].
//!
//! Nothing here knows about rays or glint's materials: meshes are triangles in world space
//! (node transforms applied) with a material index per triangle, materials are the file's
//! own description (glTF's metallic-roughness model, which MTL is mapped onto), images are
//! decoded pixels, cameras and lights are placed in world space. Stage 2's
//! `build/assets.rs` is where the asset meets the renderer, and `docs/assets.md` says what
//! that mapping approximates.

pub mod gltf;
pub mod model_scene;

use crate::math::{Rgb, Vec3};
use glam::{Vec2, Vec4};
use std::fmt;
use std::path::PathBuf;

/// "No material" in [`AssetMesh::materials`]: the format's default material.
pub const DEFAULT_MATERIAL: u32 = u32::MAX;

/// The most triangles, vertices or texels one asset may hold: a bound on what a corrupt
/// count can make the loader allocate (2^28 triangles is 12 GiB of indices already).
pub const MAX_ELEMENTS: usize = 1 << 28;

/// A whole model file.
#[derive(Clone, Debug, Default)]
pub struct Asset {
    pub file: PathBuf,
    pub meshes: Vec<AssetMesh>,
    pub materials: Vec<AssetMaterial>,
    pub images: Vec<AssetImage>,
    pub cameras: Vec<AssetCamera>,
    pub lights: Vec<AssetLight>,
}

/// Triangles in world space. `normals`, `uvs` and `tangents` are empty or one per vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AssetMesh {
    /// The node or object name, for messages.
    pub name: String,
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    /// Texture coordinates of set 0, as the file has them (glTF: v = 0 is the image's top
    /// row).
    pub uvs: Vec<Vec2>,
    /// xyz the tangent along +u, w = +-1 the handedness of the bitangent (glTF's
    /// convention: `bitangent = cross(normal, tangent) * w`).
    pub tangents: Vec<Vec4>,
    /// Vertex indices, counter-clockwise seen from the front.
    pub triangles: Vec<[u32; 3]>,
    /// Index into [`Asset::materials`] per triangle, or [`DEFAULT_MATERIAL`].
    pub materials: Vec<u32>,
}

impl AssetMesh {
    /// The axis-aligned bounds of the positions, `None` when there are none.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(self.positions.iter().fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p))))
    }
}

/// How the alpha of the base colour is used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlphaMode {
    Opaque,
    /// Cut out where alpha < cutoff.
    Mask {
        cutoff: f32,
    },
    /// Blended: glint has no blending; kept so the mapping can say what it does with it.
    Blend,
}

/// `(u, v)` of a texture lookup: `uv' = offset + R(rotation) * (scale * uv)`, exactly
/// KHR_texture_transform's `T * R * S`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    pub offset: Vec2,
    /// Radians, counter-clockwise in uv space (KHR_texture_transform's sign convention).
    pub rotation: f32,
    pub scale: Vec2,
}

impl UvTransform {
    pub const IDENTITY: UvTransform =
        UvTransform { offset: Vec2::ZERO, rotation: 0.0, scale: Vec2::ONE };

    /// The transformed coordinate, as KHR_texture_transform's reference matrix gives it.
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let s = uv * self.scale;
        let (sin, cos) = self.rotation.sin_cos();
        // The extension's matrix is [[cos, sin], [-sin, cos]] applied to (u, v).
        Vec2::new(cos * s.x + sin * s.y, -sin * s.x + cos * s.y) + self.offset
    }
}

/// A texture as a material uses it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureRef {
    /// Index into [`Asset::images`].
    pub image: usize,
    /// Which texture coordinate set (only set 0 is read).
    pub tex_coord: u32,
    pub transform: UvTransform,
    /// Tiles outside [0, 1] (glTF REPEAT / MIRRORED_REPEAT), else clamps.
    pub repeat: bool,
}

/// A material as the file describes it: glTF's metallic-roughness model, the extensions
/// glint reads, and MTL's Phong terms where the file came from an MTL.
#[derive(Clone, Debug, PartialEq)]
pub struct AssetMaterial {
    pub name: String,
    /// Linear RGBA.
    pub base_color: Vec4,
    /// sRGB-encoded RGB, alpha in A.
    pub base_color_texture: Option<TextureRef>,
    pub metallic: f32,
    pub roughness: f32,
    /// Roughness in G, metalness in B (linear).
    pub metallic_roughness_texture: Option<TextureRef>,
    pub normal_texture: Option<TextureRef>,
    pub normal_scale: f32,
    /// Linear RGB, KHR_materials_emissive_strength already multiplied in.
    pub emissive: Rgb,
    pub emissive_texture: Option<TextureRef>,
    pub alpha: AlphaMode,
    /// KHR_materials_ior (1.5 by default, as the extension says).
    pub ior: f32,
    /// KHR_materials_transmission's factor (0 without the extension).
    pub transmission: f32,
    pub transmission_texture: Option<TextureRef>,
    pub double_sided: bool,
    /// MTL's `Ks` and `Ns` (Phong), when the material came from an MTL with `Ks`.
    pub specular: Option<(Rgb, f32)>,
    /// MTL `map_Ks`.
    pub specular_texture: Option<TextureRef>,
    /// MTL `map_d`: alpha in its first channel (glTF keeps alpha in the base colour's).
    pub alpha_texture: Option<TextureRef>,
    /// Read from an MTL file: mapped onto glint's classic materials (Lambert, Phong,
    /// metal, glass) as MTL means them, not onto glTF's metallic-roughness BRDF.
    pub from_mtl: bool,
}

impl Default for AssetMaterial {
    /// glTF's default material (specification 3.9.6): white, fully metallic and rough.
    fn default() -> Self {
        AssetMaterial {
            name: String::new(),
            base_color: Vec4::ONE,
            base_color_texture: None,
            metallic: 1.0,
            roughness: 1.0,
            metallic_roughness_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            emissive: Rgb::ZERO,
            emissive_texture: None,
            alpha: AlphaMode::Opaque,
            ior: 1.5,
            transmission: 0.0,
            transmission_texture: None,
            double_sided: false,
            specular: None,
            specular_texture: None,
            alpha_texture: None,
            from_mtl: false,
        }
    }
}

/// A decoded image: `channels` values per texel, rows top first, each value in [0, 1]
/// as stored (not yet sRGB-decoded: whether to decode depends on the use).
#[derive(Clone, Debug, PartialEq)]
pub struct AssetImage {
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub channels: u32,
    pub data: Vec<f32>,
}

impl AssetImage {
    /// Texel (x, y), y = 0 the top row, as RGBA: missing channels are filled the way
    /// glTF's samplers fill them (grey for one channel, alpha 1).
    pub fn rgba(&self, x: u32, y: u32) -> Vec4 {
        let c = self.channels as usize;
        let i = (y as usize * self.width as usize + x as usize) * c;
        let t = &self.data[i..i + c];
        match c {
            1 => Vec4::new(t[0], t[0], t[0], 1.0),
            2 => Vec4::new(t[0], t[0], t[0], t[1]),
            3 => Vec4::new(t[0], t[1], t[2], 1.0),
            _ => Vec4::new(t[0], t[1], t[2], t[3]),
        }
    }
}

/// A perspective camera in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct AssetCamera {
    pub name: String,
    pub position: Vec3,
    /// Unit view direction.
    pub forward: Vec3,
    pub up: Vec3,
    /// Vertical field of view, degrees.
    pub yfov: f32,
    /// Width over height, if the file says.
    pub aspect: Option<f32>,
}

/// A KHR_lights_punctual light in world space. `color` is multiplied by the intensity:
/// W/sr for point and spot lights (the extension's candela, read as glint's W/sr) and
/// W/m^2 for directional ones (the extension's lux).
#[derive(Clone, Debug, PartialEq)]
pub enum AssetLight {
    Directional { direction: Vec3, irradiance: Rgb },
    Point { position: Vec3, intensity: Rgb },
    Spot { position: Vec3, direction: Vec3, intensity: Rgb, inner_deg: f32, outer_deg: f32 },
}

/// What went wrong, located: the file and a JSON path (`meshes[0].primitives[1]`) or a
/// line (MTL and OBJ).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AssetError {
    pub file: PathBuf,
    /// A JSON path, or empty.
    pub path: String,
    /// A 1-based line, or 0.
    pub line: u32,
    pub message: String,
}

impl AssetError {
    pub fn at_path(
        file: impl Into<PathBuf>,
        path: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        AssetError { file: file.into(), path: path.into(), line: 0, message: message.into() }
    }
    pub fn at_line(file: impl Into<PathBuf>, line: u32, message: impl Into<String>) -> Self {
        AssetError { file: file.into(), path: String::new(), line, message: message.into() }
    }
}

impl fmt::Display for AssetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if self.line > 0 {
            write!(f, ":{}", self.line)?;
        }
        if !self.path.is_empty() {
            write!(f, ": {}", self.path)?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for AssetError {}

/// Per-vertex tangents for a normal map, from the triangles' uv gradients (Lengyel's
/// method: accumulate each triangle's dp/du, Gram-Schmidt against the normal, the sign
/// from dp/dv). Vertices without usable uvs get any tangent perpendicular to the normal.
pub fn generate_tangents(
    positions: &[Vec3],
    normals: &[Vec3],
    uvs: &[Vec2],
    triangles: &[[u32; 3]],
) -> Vec<Vec4> {
    let n = positions.len();
    let mut t = vec![Vec3::ZERO; n];
    let mut b = vec![Vec3::ZERO; n];
    for tri in triangles {
        let [i0, i1, i2] = tri.map(|i| i as usize);
        let (e1, e2) = (positions[i1] - positions[i0], positions[i2] - positions[i0]);
        let (d1, d2) = (uvs[i1] - uvs[i0], uvs[i2] - uvs[i0]);
        let det = d1.x * d2.y - d2.x * d1.y;
        if det.abs() < 1e-20 || !det.is_finite() {
            continue;
        }
        let r = 1.0 / det;
        let dpdu = (e1 * d2.y - e2 * d1.y) * r;
        let dpdv = (e2 * d1.x - e1 * d2.x) * r;
        for i in [i0, i1, i2] {
            t[i] += dpdu;
            b[i] += dpdv;
        }
    }
    (0..n)
        .map(|i| {
            let nv = normals.get(i).copied().unwrap_or(Vec3::Z).normalize_or(Vec3::Z);
            let ortho = t[i] - nv * nv.dot(t[i]);
            let tan = if ortho.length_squared() > 1e-24 {
                ortho.normalize()
            } else {
                crate::math::Frame::from_z(nv).x
            };
            let w = if nv.cross(tan).dot(b[i]) < 0.0 { -1.0 } else { 1.0 };
            tan.extend(w)
        })
        .collect()
}

/// Whether `path` names a glTF file (`.gltf` or `.glb`, any case).
pub fn is_gltf(path: &std::path::Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}
