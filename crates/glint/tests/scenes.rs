//! Every example scene under `scenes/` parses, builds and renders to a sensible image.

use glint::desc::{IntegratorKind, LightDesc, MaterialKind, ShapeDesc};
use glint::math::{Rgb, Vec3};
use std::path::PathBuf;

fn scene_files() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("scenes/ exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn there_are_at_least_five_example_scenes_each_with_a_comment_on_top() {
    let files = scene_files();
    assert!(files.len() >= 5, "{files:?}");
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        assert!(
            text.starts_with("# "),
            "{} must open with a comment saying what it shows",
            f.display()
        );
    }
}

#[test]
fn every_example_scene_renders_a_finite_non_uniform_image() {
    for file in scene_files() {
        let mut desc = glint::desc::parse_file(&file).unwrap_or_else(|e| panic!("{e}"));
        // Small and quick, but the same geometry, materials and lights.
        desc.render.width = 64;
        desc.render.height = 48;
        desc.render.samples = desc.render.samples.min(2);
        let scene = glint::Scene::build(&desc).unwrap_or_else(|e| panic!("{e}"));
        let (film, stats) =
            glint::render(&scene, &glint::Camera::of(&desc), &desc.render, &Default::default())
                .unwrap();
        let name = file.display();
        assert_eq!(stats.non_finite, 0, "{name}");
        let lum: Vec<f32> = film.pixels.iter().map(|p| glint::math::luminance(*p)).collect();
        let mean = lum.iter().sum::<f32>() / lum.len() as f32;
        let var = lum.iter().map(|l| (l - mean).powi(2)).sum::<f32>() / lum.len() as f32;
        assert!(mean > 0.02, "{name}: mean luminance {mean}");
        assert!(var.sqrt() > 0.02, "{name}: the image is nearly uniform");
    }
}

#[test]
fn the_built_in_default_scene_is_scenes_default_toml_and_the_lecture_scene() {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), glint::DEFAULT_SCENE);
    let desc = glint::desc::parse_str(glint::DEFAULT_SCENE, "default.toml".as_ref()).unwrap();
    assert_eq!(desc.render.integrator, IntegratorKind::Whitted);
    assert_eq!(desc.render.ambient, Rgb::ZERO);
    assert_eq!(desc.camera.position, Vec3::ZERO);
    assert_eq!((desc.camera.look_at - desc.camera.position).normalize(), Vec3::NEG_Z);
    let points = desc.lights.iter().filter(|l| matches!(l, LightDesc::Point { .. })).count();
    assert_eq!(points, 2);
    // A checkerboard floor plane, and a diffuse, a phong, a mirror and an absorbing glass sphere.
    let material = |name: &str| &desc.materials.iter().find(|m| m.name == name).unwrap().kind;
    let sphere_kinds: Vec<&str> = desc
        .objects
        .iter()
        .filter(|o| matches!(o.shape, ShapeDesc::Sphere { .. }))
        .map(|o| match material(&o.material) {
            MaterialKind::Diffuse { .. } => "diffuse",
            MaterialKind::Phong { .. } => "phong",
            MaterialKind::Mirror { .. } => "mirror",
            MaterialKind::Dielectric { absorption, .. } if *absorption != Rgb::ZERO => {
                "absorbing glass"
            }
            _ => "other",
        })
        .collect();
    assert_eq!(sphere_kinds, ["diffuse", "phong", "mirror", "absorbing glass"]);
    let floor = desc.objects.iter().find(|o| matches!(o.shape, ShapeDesc::Plane { .. })).unwrap();
    assert!(matches!(
        material(&floor.material),
        MaterialKind::Diffuse { albedo: glint::desc::ColorDesc::Texture(_) }
    ));
}
