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
//! 4. `lights.rs`: the file's lights, an area light per sampleable emitter, and the sky;
//! 5. [`Scene::new`]: the tables, and the acceleration structures derived from them.

mod assets;
pub(crate) mod lights;
mod materials;
mod obj_cache;
mod shapes;
mod textures;

use crate::desc::{SceneDesc, SceneError};
use crate::ids::PrimId;
use crate::scene::Scene;
use std::path::Path;

/// The names of a built scene's primitives, for messages and ray inspection:
/// `objects[i] (type)`, or `objects[i] (mesh NAME)` for each mesh of a model file.
///
/// They live beside the [`Scene`], not in it. The renderer never reads a name, and the
/// scene stays plain tables of what is rendered (what a GPU port uploads). Only the
/// builder knows where each primitive came from (a model file turns one object into many
/// primitives), so it makes the names, [`build_named`] hands them to the caller that
/// shows them (the viewer's inspector), and [`PrimId`] looks one up.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SceneNames {
    prims: Vec<String>,
}

impl SceneNames {
    /// The name of primitive `id`; `"?"` for an id the scene does not have.
    pub fn prim(&self, id: PrimId) -> &str {
        self.prims.get(id.index()).map_or("?", String::as_str)
    }

    /// How many primitives are named (all of the scene's).
    pub fn len(&self) -> usize {
        self.prims.len()
    }

    /// Whether the scene has no primitives.
    pub fn is_empty(&self) -> bool {
        self.prims.is_empty()
    }
}

/// Builds the scene of `desc`; errors name the file, line and field. The camera and the
/// render settings are not part of it: [`crate::Camera::of`] makes the file's camera, and
/// `desc.render` is the settings [`crate::render()`] takes beside the scene.
pub fn build(desc: &SceneDesc) -> Result<Scene, SceneError> {
    build_named(desc).map(|(scene, _)| scene)
}

/// [`build`], and the names of the scene's primitives.
pub fn build_named(desc: &SceneDesc) -> Result<(Scene, SceneNames), SceneError> {
    // Files are read relative to the scene file.
    let dir = desc.file.parent().unwrap_or(Path::new(""));
    let mut textures = textures::build(desc, dir)?;
    let mut materials = materials::build(desc, dir, &mut textures)?;
    let (primitives, prims) = shapes::build(desc, dir, &mut materials, &mut textures)?;
    let mut lights = lights::build(desc);
    lights.extend(lights::area(&primitives, &materials, &textures));
    let sky = lights::sky(desc, dir)?;
    let mut scene = Scene::new(primitives, materials, textures, lights);
    scene.background_color = desc.render.background;
    scene.set_sky(sky);
    Ok((scene, SceneNames { prims }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_the_objects_in_file_order_and_unknown_ids_read_as_a_question_mark() {
        let text = r#"
            [[materials]]
            name = "m"
            type = "diffuse"
            albedo = [0.5, 0.5, 0.5]
            [[objects]]
            type = "sphere"
            center = [0, 0, -3]
            radius = 1
            material = "m"
            [[objects]]
            type = "plane"
            normal = [0, 1, 0]
            offset = 1
            material = "m"
            "#;
        let desc = crate::desc::parse_str(text, "t.toml".as_ref()).unwrap();
        let (scene, names) = build_named(&desc).unwrap();
        assert_eq!((names.len(), scene.primitives.len()), (2, 2));
        assert_eq!(names.prim(PrimId(0)), "objects[0] (sphere)");
        assert_eq!(names.prim(PrimId(1)), "objects[1] (plane)");
        assert_eq!(names.prim(PrimId(2)), "?");
        assert_eq!(names.prim(PrimId::NONE), "?");
    }
}
