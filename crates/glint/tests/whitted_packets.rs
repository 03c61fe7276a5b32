//! Whitted's packet path (`Packets::On`: camera rays of 4x4 pixels traced
//! together, and the shadow rays of each light from where they land) against the one-ray
//! path: every pixel must be the same bits. The reference is `render::pixel_mean`, which traces
//! each camera ray alone with `Scene::intersect` and each shadow ray with
//! `Scene::occluded`, so the comparison checks the packet queries and the regrouped
//! direct light together.

use glint::desc::IntegratorKind;
use glint::render::{Renderer, TileStats, pixel_mean};
use std::path::Path;

/// Renders `scene_file` at a size that is no multiple of the 16x16 tiles or the 4x4
/// blocks (so partial blocks are traced too), with both paths, and compares the bits.
fn packets_match_single_rays(scene_file: &str, area_lights: bool) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes").join(scene_file);
    let mut desc = glint::desc::parse_file(&path).unwrap_or_else(|e| panic!("{e}"));
    desc.render.width = 37;
    desc.render.height = 27;
    desc.render.samples = 2;
    desc.render.max_depth = desc.render.max_depth.min(6);
    desc.render.integrator = IntegratorKind::Whitted;
    desc.render.area_lights = area_lights;
    let scene = glint::Scene::build(&desc).unwrap_or_else(|e| panic!("{e}"));
    let camera = glint::Camera::of(&desc);
    let mut renderer = Renderer::new(Some(2)).unwrap();
    renderer.packets = glint::Packets::On;
    let (film, stats) = renderer.render(&scene, &camera, &desc.render, None);
    let mut single = TileStats::default();
    let mut differ = Vec::new();
    for y in 0..camera.height {
        for x in 0..camera.width {
            let one = pixel_mean(&scene, &camera, &desc.render, x, y, &mut single);
            let packet = film.pixels[(y * camera.width + x) as usize];
            if one.to_array().map(f32::to_bits) != packet.to_array().map(f32::to_bits) {
                differ.push((x, y, one, packet));
            }
        }
    }
    assert!(
        differ.is_empty(),
        "{scene_file}: {} pixels differ, first {:?}",
        differ.len(),
        differ[0]
    );
    // Every ray is counted once either way.
    assert_eq!(stats.rays, single.counters.rays, "{scene_file}: ray counts");
}

#[test]
fn default_scene() {
    // Spheres four at a time and a plane; a mirror and absorbing glass walk their trees.
    packets_match_single_rays("default.toml", false);
}

#[test]
fn mirrors_and_glass() {
    packets_match_single_rays("mirrors.toml", false);
    packets_match_single_rays("glass.toml", false);
}

#[test]
fn meshes_and_shapes() {
    // A mesh behind a BVH; cylinders, tori, boxes and the fractal one by one.
    packets_match_single_rays("teapot.toml", false);
    packets_match_single_rays("primitives.toml", false);
    packets_match_single_rays("shapes.toml", false);
    packets_match_single_rays("many_spheres.toml", false);
}

#[test]
fn area_lights_draw_their_own_random_numbers() {
    // Each lane's stream must be drawn in the order the one-ray path draws it.
    packets_match_single_rays("cornell.toml", true);
    packets_match_single_rays("sun.toml", true);
    packets_match_single_rays("still_life.toml", true);
}

#[test]
fn textures_and_sky() {
    packets_match_single_rays("texture_filtering.toml", false);
    packets_match_single_rays("sky.toml", false);
    packets_match_single_rays("depth_of_field.toml", false);
}
