//! Stage 2, lights: the file's point, spot and directional lights, and the sky (its image
//! read from disk). Area lights are added for emissive primitives by
//! [`crate::scene::Scene::assemble`], the sky's light by [`crate::scene::Scene::set_sky`].

use super::textures::load_error;
use crate::desc::{LightDesc, SceneDesc, SceneError, SkyKind};
use crate::light::Light;
use crate::texture::Sky;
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
