//! Stage 1 of the pipeline: a scene file becomes a [`SceneDesc`], plain data that
//! mirrors the TOML of `docs/scene-format.md` field for field.
//!
//! Nothing here knows about rays. Every entry keeps the line it came from so that the
//! later build stage can still point at the file when it finds a problem (a degenerate
//! triangle, say). Parsing is strict: unknown keys, unknown types and out-of-range
//! values are [`SceneError`]s that name the file, the line and the field path.
//!
//! ```toml
//! [render]
//! width = 640
//! height = 480
//!
//! [camera]
//! position = [0, 1, 3]
//! look_at = [0, 0, -1]
//!
//! [[materials]]
//! name = "red"
//! type = "diffuse"
//! albedo = [0.8, 0.1, 0.1]
//!
//! [[objects]]
//! type = "sphere"
//! center = [0, 0, -1]
//! radius = 0.5
//! material = "red"
//! ```

mod animation;
mod error;
mod extent;
mod fields;
mod parse;
#[cfg(test)]
mod tests;

pub use animation::{AnimationDesc, CameraKey, MAX_FRAMES};
pub use error::SceneError;
pub use parse::{parse_bytes, parse_file, parse_str};

use crate::math::{Rgb, Vec3};
pub use crate::texture::{Filter, NoiseKind, Wrap};
use std::path::PathBuf;

/// The largest film glint agrees to allocate, in bytes of linear RGB `f32` pixels.
/// `width * height * 12` above this is refused when the scene is read.
pub use crate::limits::MAX_FILM_BYTES;

/// A whole scene file, parsed and validated (names resolve, values are in range).
#[derive(Clone, Debug, PartialEq)]
pub struct SceneDesc {
    /// The file as the user named it: used in messages and to resolve relative paths.
    pub file: PathBuf,
    pub render: RenderDesc,
    pub camera: CameraDesc,
    /// `[sky]`, if written.
    pub sky: Option<SkyDesc>,
    pub lights: Vec<LightDesc>,
    pub textures: Vec<TextureDesc>,
    pub materials: Vec<MaterialDesc>,
    pub objects: Vec<ObjectDesc>,
    /// `[animation]`, if written: frames and camera keyframes.
    pub animation: Option<AnimationDesc>,
}

/// Which light transport algorithm renders the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorKind {
    /// Shadow rays, mirror reflection and refraction, exactly as the scene format defines.
    Whitted,
    /// Unbiased path tracing.
    Path,
}

/// `[render]`.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderDesc {
    pub width: u32,
    pub height: u32,
    pub integrator: IntegratorKind,
    /// Most scattering events on one path; at least 1.
    pub max_depth: u32,
    /// Samples per pixel; at least 1.
    pub samples: u32,
    /// Radiance of rays that leave the scene.
    pub background: Rgb,
    /// Whitted only: `albedo * ambient` is added at diffuse and phong hits.
    pub ambient: Rgb,
    /// Whitted only: emissive objects light diffuse and phong surfaces.
    pub area_lights: bool,
    /// Stops applied before writing an image.
    pub exposure: f32,
    pub seed: u64,
}

impl Default for RenderDesc {
    fn default() -> Self {
        RenderDesc {
            width: 512,
            height: 512,
            integrator: IntegratorKind::Whitted,
            max_depth: 8,
            samples: 1,
            background: Rgb::ZERO,
            ambient: Rgb::ZERO,
            area_lights: false,
            exposure: 0.0,
            seed: 0,
        }
    }
}

/// `[camera]`.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraDesc {
    pub position: Vec3,
    pub look_at: Vec3,
    pub up: Vec3,
    /// Vertical field of view in degrees, in (0, 180).
    pub fov: f32,
    /// Thin-lens radius in scene units; 0 is a pinhole.
    pub aperture: f32,
    /// Distance of the plane in focus; `None` means the distance to `look_at`.
    pub focus_distance: Option<f32>,
}

impl Default for CameraDesc {
    fn default() -> Self {
        CameraDesc {
            position: Vec3::ZERO,
            look_at: Vec3::new(0.0, 0.0, -1.0),
            up: Vec3::Y,
            fov: 90.0,
            aperture: 0.0,
            focus_distance: None,
        }
    }
}

/// Where an entry of an array of tables stands in the file, for messages from later stages.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Origin {
    /// Line of the entry's `[[...]]` header (1-based).
    pub line: u32,
    /// Index in its array: `objects[2]` has index 2.
    pub index: usize,
    /// Line of each field that was written, by field name.
    pub fields: Vec<(String, u32)>,
}

impl Origin {
    /// The line of `field`, or of the entry itself when the field was not written.
    pub fn line_of(&self, field: &str) -> u32 {
        self.fields.iter().find(|(name, _)| name == field).map_or(self.line, |&(_, line)| line)
    }
}

/// `[[lights]]`. Directions are unit length after parsing.
#[derive(Clone, Debug, PartialEq)]
pub enum LightDesc {
    Point {
        position: Vec3,
        /// W/sr.
        intensity: Rgb,
    },
    Spot {
        position: Vec3,
        /// Unit axis of the cone, the way light travels.
        direction: Vec3,
        /// W/sr on the axis.
        intensity: Rgb,
        /// Degrees; full intensity inside.
        cone_angle: f32,
        /// Degrees; zero outside, smoothstep between `cone_angle` and this.
        falloff_angle: f32,
    },
    Directional {
        /// Unit direction the light travels.
        direction: Vec3,
        /// W/m^2.
        irradiance: Rgb,
    },
}

/// A colour field: a constant or the name of a `[[textures]]` entry.
#[derive(Clone, Debug, PartialEq)]
pub enum ColorDesc {
    Rgb(Rgb),
    Texture(String),
}

/// `[[textures]]`.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureDesc {
    pub name: String,
    pub kind: TextureKind,
    pub origin: Origin,
}

#[derive(Clone, Debug, PartialEq)]
pub enum TextureKind {
    /// `odd` where `floor(u * scale) + floor(v * scale)` is odd, else `even`.
    Checker { scale: f32, even: Rgb, odd: Rgb },
    /// An image file; read when the scene is built.
    Image {
        /// As written: relative to the scene file's directory unless absolute.
        path: String,
        wrap: Wrap,
        filter: Filter,
        /// Image repeats per unit of (u, v), > 0.
        scale: f32,
    },
    /// A procedural pattern blending `low` to `high` (see [`crate::texture::noise`]).
    Noise { kind: NoiseKind, scale: f32, low: Rgb, high: Rgb },
}

/// `[sky]`.
#[derive(Clone, Debug, PartialEq)]
pub struct SkyDesc {
    pub kind: SkyKind,
    /// Where the table and its fields were written (`index` is 0).
    pub origin: Origin,
}

#[derive(Clone, Debug, PartialEq)]
pub enum SkyKind {
    /// An equirectangular image (path as written, relative to the scene file), its
    /// radiance multiplied by `scale` (>= 0).
    Image { path: String, scale: f32 },
    /// `horizon * (1 - t) + zenith * t`, `t = max(0, d.y)`.
    Gradient { zenith: Rgb, horizon: Rgb },
}

/// `[[materials]]`.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialDesc {
    pub name: String,
    pub kind: MaterialKind,
    /// `normal_map`: the name of an image texture (diffuse, phong and mirror only).
    pub normal_map: Option<String>,
    pub origin: Origin,
}

#[derive(Clone, Debug, PartialEq)]
pub enum MaterialKind {
    Diffuse {
        albedo: ColorDesc,
    },
    Mirror {
        reflectance: ColorDesc,
    },
    Dielectric {
        ior: f32,
        /// Per unit length, Beer-Lambert.
        absorption: Rgb,
    },
    Emissive {
        radiance: Rgb,
        two_sided: bool,
    },
    Phong {
        albedo: ColorDesc,
        specular: Rgb,
        exponent: f32,
    },
    /// 1.1: GGX conductor, Fresnel 1 times `reflectance`; `roughness` in [0, 1].
    Metal {
        reflectance: ColorDesc,
        roughness: f32,
    },
    /// 1.1: GGX rough dielectric interface (Walter et al. 2007); `roughness` in [0, 1].
    RoughDielectric {
        ior: f32,
        roughness: f32,
    },
}

/// `[[objects]]`.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectDesc {
    pub shape: ShapeDesc,
    /// Name of a material that exists in [`SceneDesc::materials`]; empty (1.1, meshes
    /// only) when the mesh takes its materials from its file.
    pub material: String,
    pub origin: Origin,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ShapeDesc {
    Sphere {
        center: Vec3,
        radius: f32,
    },
    /// `P . normal + offset = 0`, the normal as written (not normalised).
    Plane {
        normal: Vec3,
        offset: f32,
    },
    Triangle {
        vertices: [Vec3; 3],
    },
    Quad {
        corner: Vec3,
        edge_u: Vec3,
        edge_v: Vec3,
    },
    Box {
        min: Vec3,
        max: Vec3,
    },
    /// Capped; `base != top`.
    Cylinder {
        base: Vec3,
        top: Vec3,
        radius: f32,
    },
    /// A ring torus around `axis` (unit length after parsing), `0 < minor < major`.
    Torus {
        center: Vec3,
        axis: Vec3,
        major_radius: f32,
        minor_radius: f32,
    },
    /// A distance-estimated fractal filling the cube `center +- scale`.
    Fractal {
        kind: FractalKind,
        center: Vec3,
        /// Half the edge of its bounding cube, > 0.
        scale: f32,
        /// Levels of detail, at most [`crate::geometry::MAX_FRACTAL_ITERATIONS`].
        iterations: u32,
    },
    /// A Wavefront OBJ placed by scale, then `rotate_y`, then `translate`.
    Mesh {
        /// As written: relative paths are relative to the scene file's directory, and the
        /// file is read when the scene is built, not here.
        path: PathBuf,
        translate: Vec3,
        /// Per axis, each > 0 (a single number in the file is used on all three).
        scale: Vec3,
        /// Degrees about +y, right-handed: a positive angle turns +x toward -z.
        rotate_y: f32,
    },
}

/// Which fractal a `"fractal"` object is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FractalKind {
    /// The Menger sponge.
    Menger,
}
