//! Stage 2, lights: the file's point, spot and directional lights, an area light for
//! every emissive primitive that can be sampled, and the sky (its image read from disk;
//! its light is added by [`crate::scene::Scene::set_sky`]).

use super::textures::load_error;
use crate::desc::{LightDesc, SceneDesc, SceneError, SkyKind};
use crate::ids::PrimId;
use crate::light::Light;
use crate::material::Material;
use crate::scene::Primitive;
use crate::texture::{Sky, Texture};
use std::path::Path;
use std::sync::Arc;

/// The file's lights, in its order.
pub(super) fn build(desc: &SceneDesc) -> Vec<Light> {
    desc.lights
        .iter()
        .map(|l| match *l {
            LightDesc::Point { position, intensity } => Light::Point { position, intensity },
            LightDesc::Spot { position, direction, intensity, cone_angle, falloff_angle } => {
                Light::Spot {
                    position,
                    direction,
                    intensity,
                    cos_inner: cone_angle.to_radians().cos(),
                    cos_outer: falloff_angle.to_radians().cos(),
                }
            }
            LightDesc::Directional { direction, irradiance } => {
                Light::Directional { direction, irradiance }
            }
        })
        .collect()
}

/// An area light for every primitive whose material emits (the scene file's `emissive`,
/// or a material with an [`crate::material::Emission`] texture) and whose shape can be
/// sampled, in primitive order. `textures` is the scene's table. The path tracer weighs a
/// hit on an emitter by MIS exactly where its shape is sampleable, so this must light
/// every such primitive.
pub(crate) fn area(
    primitives: &[Primitive],
    materials: &[Material],
    textures: &[Texture],
) -> Vec<Light> {
    let mut lights = Vec::new();
    for (i, p) in primitives.iter().enumerate() {
        if p.shape.is_sampleable()
            && let Some((radiance, two_sided)) =
                materials.get(p.material.index()).and_then(|m| m.emitter(textures))
        {
            lights.push(Light::Area {
                prim: PrimId(i as u32),
                shape: p.shape.clone(),
                radiance,
                two_sided,
            });
        }
    }
    lights
}

/// The `[sky]`, if the file has one.
pub(super) fn sky(desc: &SceneDesc, dir: &Path) -> Result<Option<Sky>, SceneError> {
    let sky = match &desc.sky {
        None => None,
        Some(sky) => Some(match &sky.kind {
            SkyKind::Gradient { zenith, horizon } => {
                Sky::Gradient { zenith: *zenith, horizon: *horizon }
            }
            SkyKind::Image { path, scale } => {
                let line = sky.origin.line_of("image");
                let image = crate::texture::image::load(&dir.join(path), true)
                    .map_err(|e| load_error(desc, line, "sky.image", path, e))?;
                Sky::Image { image: Arc::new(image), scale: *scale }
            }
        }),
    };
    Ok(sky)
}
