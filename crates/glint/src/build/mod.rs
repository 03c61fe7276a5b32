//! Stage 2 of the pipeline: [`SceneDesc`] -> [`Scene`]. Names become indices, files are
//! read (textures, OBJ meshes, the sky), geometry is checked and precomputed, each step in
//! its own file and [`build`] calling them in order (as pbrt-v4's `RenderCPU` does):
//!
//! 1. `textures.rs`: every texture once, images read and MIP-mapped: the start of the
//!    scene's texture table, so `textures[i]` of the file is `TextureId(i)`;
//! 2. `materials.rs`: materials with their textures and normal maps resolved by name to
//!    `TextureId`s (constant colours and normal maps added to the table);
//! 3. `shapes.rs`: primitives, meshes read through `obj_cache.rs`, materials by index;
//!    model files (glTF, OBJ with MTL) through `assets.rs`, their materials appended;
//! 4. `lights.rs`: the file's lights and the sky;
//! 5. [`Scene::assemble`]: area lights for the emitters, the acceleration structures.

mod assets;
mod lights;
mod materials;
mod obj_cache;
mod shapes;
mod textures;

use crate::desc::{SceneDesc, SceneError};
use crate::scene::Scene;
use std::path::Path;

/// Builds the scene of `desc`; errors name the file, line and field. The camera and the
/// render settings are not part of it: [`crate::Camera::of`] makes the file's camera, and
/// `desc.render` is the settings [`crate::render()`] takes beside the scene.
pub fn build(desc: &SceneDesc) -> Result<Scene, SceneError> {
    // Files are read relative to the scene file.
    let dir = desc.file.parent().unwrap_or(Path::new(""));
    let mut textures = textures::build(desc, dir)?;
    let mut materials = materials::build(desc, dir, &mut textures)?;
    let (primitives, labels) = shapes::build(desc, dir, &mut materials, &mut textures)?;
    let lights = lights::build(desc);
    let sky = lights::sky(desc, dir)?;
    let mut scene = Scene::assemble(primitives, materials, textures, lights, labels);
    scene.background_color = desc.render.background;
    scene.set_sky(sky);
    Ok(scene)
}
