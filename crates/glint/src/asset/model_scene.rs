//! `glint render model.glb` without a scene file: a [`SceneDesc`] built from the model, so
//! that the rest of the pipeline (build, render, view) is the same as for a scene file.
//!
//! The scene: the model as one `"mesh"` object with its own materials; the file's first
//! camera, or one that frames the model's bounds; the file's KHR_lights_punctual lights,
//! or one directional light when it has none; a sky gradient; the path tracer.

use super::{AssetLight, gltf};
use crate::desc::{
    CameraDesc, IntegratorKind, LightDesc, ObjectDesc, Origin, RenderDesc, SceneDesc, SceneError,
    ShapeDesc, SkyDesc, SkyKind,
};
use crate::math::{Rgb, Vec3};
use std::path::Path;

/// Width of the image; the height follows the file camera's aspect ratio (4:3 without).
pub const MODEL_WIDTH: u32 = 800;
/// Vertical field of view of the framing camera, degrees.
const FRAMING_FOV: f32 = 40.0;

/// The scene that shows the glTF model at `path` on its own.
pub fn model_scene(path: &Path) -> Result<SceneDesc, SceneError> {
    let asset = gltf::load_cached(path).map_err(|e| SceneError::new(path, 0, e.to_string()))?;
    let bounds =
        asset.meshes.iter().filter_map(|m| m.bounds()).reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)));
    let (lo, hi) = bounds.unwrap_or((Vec3::splat(-1.0), Vec3::splat(1.0)));
    let (camera, aspect) = match asset.cameras.first() {
        Some(c) => (
            CameraDesc {
                position: c.position,
                look_at: c.position + c.forward,
                up: c.up,
                fov: c.yfov.clamp(1.0, 170.0),
                ..CameraDesc::default()
            },
            c.aspect.filter(|a| a.is_finite() && *a > 0.05 && *a < 20.0).unwrap_or(4.0 / 3.0),
        ),
        None => {
            // Back far enough that the bounding sphere fits the vertical field of view,
            // from the front (+z, glTF's forward-facing side), a little above and right.
            let center = (lo + hi) * 0.5;
            let radius = ((hi - lo).length() * 0.5).max(1e-3);
            let distance = radius / (FRAMING_FOV.to_radians() * 0.5).sin() * 1.05;
            let dir = Vec3::new(0.35, 0.3, 1.0).normalize();
            let camera = CameraDesc {
                position: center + dir * distance,
                look_at: center,
                up: Vec3::Y,
                fov: FRAMING_FOV,
                ..CameraDesc::default()
            };
            (camera, 4.0 / 3.0)
        }
    };
    let mut lights: Vec<LightDesc> = asset
        .lights
        .iter()
        .map(|l| match *l {
            AssetLight::Directional { direction, irradiance } => {
                LightDesc::Directional { direction, irradiance }
            }
            AssetLight::Point { position, intensity } => LightDesc::Point { position, intensity },
            AssetLight::Spot { position, direction, intensity, inner_deg, outer_deg } => {
                LightDesc::Spot {
                    position,
                    direction,
                    intensity,
                    cone_angle: inner_deg.clamp(0.0, 89.0),
                    falloff_angle: outer_deg.clamp(inner_deg.clamp(0.0, 89.0), 90.0),
                }
            }
        })
        .collect();
    if lights.is_empty() {
        lights.push(LightDesc::Directional {
            direction: Vec3::new(-0.4, -1.0, -0.5).normalize(),
            irradiance: Rgb::splat(2.5),
        });
    }
    let name = path.file_name().map_or_else(|| path.to_path_buf(), |n| n.into());
    let height = ((MODEL_WIDTH as f32 / aspect).round() as u32).clamp(1, 8 * MODEL_WIDTH);
    Ok(SceneDesc {
        file: path.to_path_buf(),
        render: RenderDesc {
            width: MODEL_WIDTH,
            height,
            integrator: IntegratorKind::Path,
            samples: 64,
            max_depth: 8,
            ..RenderDesc::default()
        },
        camera,
        animation: None,
        sky: Some(SkyDesc {
            kind: SkyKind::Gradient {
                zenith: Rgb::new(0.35, 0.55, 0.9),
                horizon: Rgb::new(0.9, 0.9, 0.85),
            },
            origin: Origin::default(),
        }),
        lights,
        textures: Vec::new(),
        materials: Vec::new(),
        objects: vec![ObjectDesc {
            shape: ShapeDesc::Mesh {
                path: name,
                translate: Vec3::ZERO,
                scale: Vec3::ONE,
                rotate_y: 0.0,
            },
            material: String::new(),
            origin: Origin::default(),
        }],
    })
}
