//! A whole valid scene read back value by value: defaults, normalisation and origins.
//! The refusals are covered by `tests/bad_scenes.rs`.

use super::*;
use crate::math::{Rgb, Vec3};
use std::path::Path;

const FULL: &str = r#"# every section, some fields left to their defaults
[render]
width = 320
height = 200
integrator = "path"
max_depth = 4
samples = 16
background = [0.1, 0.2, 0.3]
ambient = [0, 0, 0.5]
area_lights = true
exposure = -1
seed = 42

[camera]
position = [0, 1, 5]
look_at = [0, 1, 0]
up = [0, 2, 0]
fov = 45
aperture = 0.1
focus_distance = 5.0

[[lights]]
type = "point"
position = [1, 2, 3]
intensity = [10, 10, 10]

[[lights]]
type = "spot"
position = [0, 5, 0]
direction = [0, -3, 0]
intensity = [50, 40, 30]

[[lights]]
type = "directional"
direction = [3, 0, -4]
irradiance = [1, 1, 1]

[[lights]]
type = "spot"
position = [0, 5, 0]
direction = [1, 0, 0]
intensity = [1, 1, 1]
cone_angle = 20
falloff_angle = 25.5

[[textures]]
name = "tiles"
type = "checker"
scale = 4
odd = [0.1, 0.1, 0.1]

[[materials]]
name = "floor"
type = "diffuse"
albedo = "tiles"

[[materials]]
name = "white"
type = "diffuse"

[[materials]]
name = "chrome"
type = "mirror"

[[materials]]
name = "glass"
type = "dielectric"
absorption = [0.1, 0.0, 0.2]

[[materials]]
name = "lamp"
type = "emissive"
radiance = [4, 4, 4]
two_sided = true

[[materials]]
name = "plastic"
type = "phong"
specular = [0.5, 0.5, 0.5]

[[objects]]
type = "plane"
normal = [0, 2, 0]
material = "floor"

[[objects]]
type = "sphere"
center = [0, 1, 0]
radius = 1
material = "glass"

[[objects]]
type = "triangle"
vertices = [
  [0, 0, 0],
  [1, 0, 0],
  [0, 1, 0],
]
material = "white"

[[objects]]
type = "quad"
corner = [-1, 3, -1]
edge_u = [2, 0, 0]
edge_v = [0, 0, 2]
material = "lamp"

[[objects]]
material = "plastic"
type = "box"
min = [-1, 0, -1]
max = [1, 0.5, 1]
"#;

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-6
}

fn fields(list: &[(&str, u32)]) -> Vec<(String, u32)> {
    list.iter().map(|&(name, line)| (name.to_string(), line)).collect()
}

#[test]
fn full_scene_reads_back_with_defaults_applied() {
    let scene = parse_str(FULL, Path::new("full.toml")).unwrap();
    assert_eq!(scene.file, Path::new("full.toml"));

    assert_eq!(
        scene.render,
        RenderDesc {
            width: 320,
            height: 200,
            integrator: IntegratorKind::Path,
            max_depth: 4,
            samples: 16,
            background: Rgb::new(0.1, 0.2, 0.3),
            ambient: Rgb::new(0.0, 0.0, 0.5),
            area_lights: true,
            exposure: -1.0,
            seed: 42,
        }
    );
    assert_eq!(
        scene.camera,
        CameraDesc {
            position: Vec3::new(0.0, 1.0, 5.0),
            look_at: Vec3::new(0.0, 1.0, 0.0),
            // `up` is only a hint: kept as written.
            up: Vec3::new(0.0, 2.0, 0.0),
            fov: 45.0,
            aperture: 0.1,
            focus_distance: Some(5.0),
        }
    );

    assert_eq!(scene.lights.len(), 4);
    assert_eq!(
        scene.lights[0],
        LightDesc::Point { position: Vec3::new(1.0, 2.0, 3.0), intensity: Rgb::splat(10.0) }
    );
    let LightDesc::Spot { direction, cone_angle, falloff_angle, .. } = scene.lights[1] else {
        panic!("lights[1] is {:?}", scene.lights[1]);
    };
    assert!(close(direction, Vec3::new(0.0, -1.0, 0.0)));
    assert_eq!((cone_angle, falloff_angle), (30.0, 35.0));
    let LightDesc::Directional { direction, irradiance } = scene.lights[2] else {
        panic!("lights[2] is {:?}", scene.lights[2]);
    };
    assert!(close(direction, Vec3::new(0.6, 0.0, -0.8)));
    assert_eq!(irradiance, Rgb::ONE);
    let LightDesc::Spot { cone_angle, falloff_angle, .. } = scene.lights[3] else {
        panic!("lights[3] is {:?}", scene.lights[3]);
    };
    assert_eq!((cone_angle, falloff_angle), (20.0, 25.5));

    assert_eq!(
        scene.textures,
        vec![TextureDesc {
            name: "tiles".into(),
            kind: TextureKind::Checker { scale: 4.0, even: Rgb::ONE, odd: Rgb::splat(0.1) },
            origin: Origin {
                line: 46,
                index: 0,
                fields: fields(&[("name", 47), ("type", 48), ("scale", 49), ("odd", 50)]),
            },
        }]
    );

    let kinds: Vec<(&str, &MaterialKind)> =
        scene.materials.iter().map(|m| (m.name.as_str(), &m.kind)).collect();
    assert_eq!(
        kinds,
        vec![
            ("floor", &MaterialKind::Diffuse { albedo: ColorDesc::Texture("tiles".into()) }),
            ("white", &MaterialKind::Diffuse { albedo: ColorDesc::Rgb(Rgb::splat(0.8)) }),
            ("chrome", &MaterialKind::Mirror { reflectance: ColorDesc::Rgb(Rgb::ONE) }),
            ("glass", &MaterialKind::Dielectric { ior: 1.5, absorption: Rgb::new(0.1, 0.0, 0.2) }),
            ("lamp", &MaterialKind::Emissive { radiance: Rgb::splat(4.0), two_sided: true }),
            (
                "plastic",
                &MaterialKind::Phong {
                    albedo: ColorDesc::Rgb(Rgb::splat(0.8)),
                    specular: Rgb::splat(0.5),
                    exponent: 32.0,
                }
            ),
        ]
    );
    let material_lines: Vec<(u32, usize)> =
        scene.materials.iter().map(|m| (m.origin.line, m.origin.index)).collect();
    assert_eq!(material_lines, vec![(52, 0), (57, 1), (61, 2), (65, 3), (70, 4), (76, 5)]);

    let shapes: Vec<(&ShapeDesc, &str)> =
        scene.objects.iter().map(|o| (&o.shape, o.material.as_str())).collect();
    assert_eq!(
        shapes,
        vec![
            // Plane normals stay as written: the plane is `P . normal + offset = 0`.
            (&ShapeDesc::Plane { normal: Vec3::new(0.0, 2.0, 0.0), offset: 0.0 }, "floor"),
            (&ShapeDesc::Sphere { center: Vec3::new(0.0, 1.0, 0.0), radius: 1.0 }, "glass"),
            (&ShapeDesc::Triangle { vertices: [Vec3::ZERO, Vec3::X, Vec3::Y] }, "white"),
            (
                &ShapeDesc::Quad {
                    corner: Vec3::new(-1.0, 3.0, -1.0),
                    edge_u: Vec3::new(2.0, 0.0, 0.0),
                    edge_v: Vec3::new(0.0, 0.0, 2.0),
                },
                "lamp"
            ),
            (
                &ShapeDesc::Box { min: Vec3::new(-1.0, 0.0, -1.0), max: Vec3::new(1.0, 0.5, 1.0) },
                "plastic"
            ),
        ]
    );
    assert_eq!(
        scene.objects[2].origin,
        Origin {
            line: 92,
            index: 2,
            fields: fields(&[("type", 93), ("vertices", 94), ("material", 99)])
        }
    );
    // Fields are listed in file order, not in the (sorted) order `toml` stores them in.
    assert_eq!(
        scene.objects[4].origin,
        Origin {
            line: 108,
            index: 4,
            fields: fields(&[("material", 109), ("type", 110), ("min", 111), ("max", 112)]),
        }
    );
    assert_eq!(scene.objects[4].origin.line_of("max"), 112);
    assert_eq!(scene.objects[4].origin.line_of("nothing"), 108);
}

#[test]
fn empty_scene_is_all_defaults() {
    let scene = parse_str("", Path::new("empty.toml")).unwrap();
    assert_eq!(scene.render, RenderDesc::default());
    assert_eq!(scene.camera, CameraDesc::default());
    assert!(scene.lights.is_empty() && scene.materials.is_empty() && scene.objects.is_empty());
}

#[test]
fn inline_tables_and_dotted_keys_are_read_like_headers() {
    let text = "render.width = 64\nrender.height = 32\n\
                materials = [{ name = \"m\", type = \"diffuse\" }]\n\
                objects = [\n  { type = \"sphere\", center = [0, 0, 0], radius = 0.5, material = \"m\" },\n]\n";
    let scene = parse_str(text, Path::new("inline.toml")).unwrap();
    assert_eq!((scene.render.width, scene.render.height), (64, 32));
    assert_eq!(scene.objects[0].origin.line, 5);
    assert_eq!(scene.objects[0].origin.line_of("radius"), 5);
}

#[test]
fn integers_stand_for_floats_and_wide_cones_keep_a_valid_falloff() {
    let text = "[[lights]]\ntype = \"spot\"\nposition = [0, 0, 0]\ndirection = [0, 0, -1]\n\
                intensity = [1, 1, 1]\ncone_angle = 178\n";
    let scene = parse_str(text, Path::new("s.toml")).unwrap();
    let LightDesc::Spot { cone_angle, falloff_angle, .. } = scene.lights[0] else {
        panic!("not a spot: {:?}", scene.lights[0]);
    };
    assert_eq!(cone_angle, 178.0);
    assert!(falloff_angle >= cone_angle && falloff_angle < 180.0, "{falloff_angle}");
    for cone in [0.0, 30.0, 170.0, 179.0, 179.99998] {
        let f = super::parse::default_falloff(cone);
        assert!(f >= cone && f < 180.0, "cone {cone}: falloff {f}");
    }
}

#[test]
fn tiny_directions_still_normalise() {
    let text =
        "[[lights]]\ntype = \"directional\"\ndirection = [1e-30, 0, 0]\nirradiance = [1, 1, 1]\n";
    let scene = parse_str(text, Path::new("s.toml")).unwrap();
    let LightDesc::Directional { direction, .. } = scene.lights[0] else {
        panic!("not directional: {:?}", scene.lights[0]);
    };
    assert_eq!(direction, Vec3::X);
}

#[test]
fn image_and_noise_textures_sky_and_normal_maps_read_back() {
    let text = r#"
[sky]
image = "env/sky.hdr"
scale = 2.5

[[textures]]
name = "wood"
type = "image"
path = "wood.png"

[[textures]]
name = "grid"
type = "image"
path = "grid.png"
wrap = "clamp"
filter = "trilinear"
scale = 8

[[textures]]
name = "cells"
type = "noise"
kind = "worley"
high = [1, 0.5, 0]

[[materials]]
name = "m"
type = "phong"
albedo = "cells"
normal_map = "grid"
"#;
    let d = parse_str(text, Path::new("s.toml")).unwrap();
    let sky = d.sky.unwrap();
    assert_eq!(sky.kind, SkyKind::Image { path: "env/sky.hdr".into(), scale: 2.5 });
    assert_eq!(sky.origin.line_of("image"), 3);
    let kinds: Vec<&TextureKind> = d.textures.iter().map(|t| &t.kind).collect();
    assert_eq!(
        kinds,
        [
            &TextureKind::Image {
                path: "wood.png".into(),
                wrap: Wrap::Repeat,
                filter: Filter::Bilinear,
                scale: 1.0
            },
            &TextureKind::Image {
                path: "grid.png".into(),
                wrap: Wrap::Clamp,
                filter: Filter::Trilinear,
                scale: 8.0
            },
            &TextureKind::Noise {
                kind: NoiseKind::Worley,
                scale: 1.0,
                low: Rgb::ZERO,
                high: Rgb::new(1.0, 0.5, 0.0)
            },
        ]
    );
    assert_eq!(d.materials[0].normal_map.as_deref(), Some("grid"));
    let gradient = parse_str("[sky]\nzenith = [0, 0, 1]\nhorizon = [1, 1, 1]\n", Path::new("s"));
    assert_eq!(
        gradient.unwrap().sky.unwrap().kind,
        SkyKind::Gradient { zenith: Rgb::new(0.0, 0.0, 1.0), horizon: Rgb::ONE }
    );
    assert_eq!(parse_str("", Path::new("s")).unwrap().sky, None);
}

#[test]
fn cylinder_torus_and_fractal_read_back_with_defaults() {
    let text = r#"
[[materials]]
name = "m"
type = "diffuse"

[[objects]]
type = "cylinder"
base = [0, 0, 0]
top = [0, 2, 0]
radius = 0.5
material = "m"

[[objects]]
type = "torus"
center = [1, 0, 0]
axis = [0, 0, 3]
major_radius = 2
minor_radius = 0.5
material = "m"

[[objects]]
type = "fractal"
center = [0, 1, 0]
scale = 2
material = "m"
"#;
    let scene = parse_str(text, Path::new("s.toml")).unwrap();
    let shapes: Vec<&ShapeDesc> = scene.objects.iter().map(|o| &o.shape).collect();
    assert_eq!(
        shapes,
        [
            &ShapeDesc::Cylinder { base: Vec3::ZERO, top: Vec3::new(0.0, 2.0, 0.0), radius: 0.5 },
            &ShapeDesc::Torus {
                center: Vec3::X,
                axis: Vec3::Z,
                major_radius: 2.0,
                minor_radius: 0.5
            },
            &ShapeDesc::Fractal {
                kind: FractalKind::Menger,
                center: Vec3::Y,
                scale: 2.0,
                iterations: 4
            },
        ]
    );
    assert_eq!(scene.objects[1].origin.line_of("minor_radius"), 18);
}

#[test]
fn metal_and_rough_dielectric_of_format_1_1() {
    let text = "[[materials]]\nname = \"gold\"\ntype = \"metal\"\nreflectance = [1, 0.8, 0.3]\n\
                roughness = 0.25\n\n[[materials]]\nname = \"brushed\"\ntype = \"metal\"\n\n\
                [[materials]]\nname = \"frost\"\ntype = \"rough_dielectric\"\nior = 1.33\n\n\
                [[materials]]\nname = \"ice\"\ntype = \"rough_dielectric\"\n";
    let d = parse_str(text, Path::new("s.toml")).unwrap();
    let kinds: Vec<_> = d.materials.iter().map(|m| m.kind.clone()).collect();
    assert_eq!(
        kinds,
        vec![
            MaterialKind::Metal {
                reflectance: ColorDesc::Rgb(Rgb::new(1.0, 0.8, 0.3)),
                roughness: 0.25
            },
            // The defaults of the format: reflectance 1, roughness 0.5, ior 1.5.
            MaterialKind::Metal { reflectance: ColorDesc::Rgb(Rgb::ONE), roughness: 0.5 },
            MaterialKind::RoughDielectric { ior: 1.33, roughness: 0.5 },
            MaterialKind::RoughDielectric { ior: 1.5, roughness: 0.5 },
        ]
    );
}
