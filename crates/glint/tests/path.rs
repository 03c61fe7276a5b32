//! The path tracer and Whitted's area lights against answers computed by hand. Estimates
//! are averaged over enough samples that the tolerances hold for any seed.

mod common;

use common::*;
use glint::desc::*;
use glint::math::Rgb;
use std::f32::consts::PI;

fn floor_under_camera(width: u32) -> Builder {
    Builder::new(width, width)
        .camera(v(0.0, 1.0, 0.0), v(0.0, 0.0, 0.0), v(0.0, 0.0, -1.0), 10.0)
        .diffuse("d", Rgb::splat(0.6))
        .object(ShapeDesc::Plane { normal: v(0.0, 1.0, 0.0), offset: 0.0 }, "d")
}

fn mean(film: &glint::Film) -> f32 {
    film.pixels.iter().map(|p| p.x).sum::<f32>() / film.pixels.len() as f32
}

#[test]
fn path_tracing_a_point_light_over_a_plane_matches_the_formula_exactly() {
    // Every bounce leaves to a black background: only next-event estimation counts.
    let mut b = floor_under_camera(3)
        .light(LightDesc::Point { position: v(0.0, 2.0, 0.0), intensity: Rgb::splat(5.0) });
    b.desc.render.integrator = IntegratorKind::Path;
    assert_rel(b.render().pixel(1, 1).x, 0.6 / PI * 5.0 / 4.0, 1e-4);
}

#[test]
fn white_furnace_a_diffuse_sphere_inside_an_emitter_reflects_albedo_times_radiance() {
    let (albedo, le) = (0.5f32, 2.0f32);
    let mut b = Builder::new(8, 8)
        .camera(v(0.0, 0.0, 4.0), v(0.0, 0.0, 0.0), v(0.0, 1.0, 0.0), 4.0)
        .diffuse("d", Rgb::splat(albedo))
        .material("sky", MaterialKind::Emissive { radiance: Rgb::splat(le), two_sided: true })
        .object(ShapeDesc::Sphere { center: v(0.0, 0.0, 0.0), radius: 1.0 }, "d")
        .object(ShapeDesc::Sphere { center: v(0.0, 0.0, 0.0), radius: 10.0 }, "sky");
    b.desc.render.integrator = IntegratorKind::Path;
    b.desc.render.samples = 32;
    b.desc.render.max_depth = 3;
    // The 8x8 pixels at fov 4 all see the sphere's front.
    let m = mean(&b.render());
    assert!((m - albedo * le).abs() < 0.02 * albedo * le, "{m} vs {}", albedo * le);
}

/// A spherical emitter of radius r and radiance L, its centre at height d above a Lambert
/// plane: the irradiance right below it is `pi L (r/d)^2`, so the pixel is `a L r^2 / d^2`.
fn sphere_light_over_plane(integrator: IntegratorKind) -> f32 {
    let mut b = floor_under_camera(4)
        .emissive("e", Rgb::splat(4.0))
        .object(ShapeDesc::Sphere { center: v(0.0, 2.0, 0.0), radius: 0.5 }, "e");
    // The camera sits inside the light's cone; move it to the side to see the foot.
    b.desc.camera.position = v(0.0, 1.0, 1.0);
    b.desc.camera.look_at = v(0.0, 0.0, 0.0);
    b.desc.camera.up = v(0.0, 1.0, 0.0);
    b.desc.camera.fov = 0.5;
    b.desc.render.integrator = integrator;
    b.desc.render.area_lights = true;
    b.desc.render.samples = 64;
    mean(&b.render())
}

#[test]
fn whitted_area_lights_give_the_irradiance_of_a_spherical_emitter() {
    let expected = 0.6 * 4.0 * 0.25 / 4.0;
    let got = sphere_light_over_plane(IntegratorKind::Whitted);
    assert!((got - expected).abs() < 0.01 * expected, "{got} vs {expected}");
}

#[test]
fn path_tracing_gives_the_irradiance_of_a_spherical_emitter() {
    let expected = 0.6 * 4.0 * 0.25 / 4.0;
    let got = sphere_light_over_plane(IntegratorKind::Path);
    assert!((got - expected).abs() < 0.03 * expected, "{got} vs {expected}");
}

#[test]
fn whitted_without_area_lights_ignores_emitters_for_lighting() {
    let b = floor_under_camera(3)
        .emissive("e", Rgb::splat(4.0))
        .object(ShapeDesc::Sphere { center: v(2.0, 2.0, 0.0), radius: 0.5 }, "e");
    assert_eq!(b.render().pixel(1, 1), Rgb::ZERO);
}

#[test]
fn quad_area_light_matches_the_rectangle_form_factor() {
    // A square emitter of half-side s facing down at height h: irradiance at the point below
    // its centre is L * 4 * (s / sqrt(s^2 + h^2)) * atan(s / sqrt(s^2 + h^2)) (the
    // rectangle-to-point form factor, times pi).
    let (s, h, le) = (0.5f32, 1.5f32, 3.0f32);
    let mut b = floor_under_camera(4).emissive("e", Rgb::splat(le)).object(
        ShapeDesc::Quad {
            corner: v(-s, h, -s),
            edge_u: v(2.0 * s, 0.0, 0.0),
            edge_v: v(0.0, 0.0, 2.0 * s),
        },
        "e",
    );
    b.desc.camera.position = v(0.0, 1.0, 2.0);
    b.desc.camera.look_at = v(0.0, 0.0, 0.0);
    b.desc.camera.up = v(0.0, 1.0, 0.0);
    b.desc.camera.fov = 0.5;
    b.desc.render.area_lights = true;
    b.desc.render.samples = 256;
    let k = s / (s * s + h * h).sqrt();
    let e = le * 4.0 * k * k.atan();
    let expected = 0.6 / PI * e;
    let got = mean(&b.render());
    assert!((got - expected).abs() < 0.02 * expected, "{got} vs {expected}");
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("glint-path-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A flat two-triangle mesh whose vertex normals all lean toward +x by `lean` radians,
/// lit by a directional light from straight above. Nothing else is in the scene and the
/// background is black, so every bounce escapes and the pixel is exactly the Lambert
/// term with the *shading* normal: `a / pi * E * cos(lean)`. With the geometric normal
/// it would be `a / pi * E`.
fn tilted_normals_quad(integrator: IntegratorKind, lean: f32) -> f32 {
    let dir = temp_dir(&format!("tilted-{integrator:?}"));
    let (s, c) = lean.sin_cos();
    let obj = format!(
        "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nvn {s} {c} 0\n\
         f 1//1 3//1 2//1\nf 1//1 4//1 3//1\n"
    );
    std::fs::write(dir.join("quad.obj"), obj).unwrap();
    let mut b = floor_under_camera(3);
    b.desc.file = dir.join("test.toml");
    b.desc.objects.clear();
    b = b
        .object(
            ShapeDesc::Mesh {
                path: "quad.obj".into(),
                translate: v(0.0, 0.0, 0.0),
                scale: v(1.0, 1.0, 1.0),
                rotate_y: 0.0,
            },
            "d",
        )
        .light(LightDesc::Directional {
            direction: v(0.0, -1.0, 0.0),
            irradiance: Rgb::splat(2.0),
        });
    b.desc.render.integrator = integrator;
    b.desc.render.samples = 4;
    b.render().pixel(1, 1).x
}

#[test]
fn path_tracing_shades_a_smooth_mesh_with_its_interpolated_normals() {
    let lean = 0.6f32;
    let expected = 0.6 / PI * 2.0 * lean.cos();
    assert_rel(tilted_normals_quad(IntegratorKind::Path, lean), expected, 1e-4);
    assert_rel(tilted_normals_quad(IntegratorKind::Whitted, lean), expected, 1e-4);
}

/// A coarse octahedron with its vertex normals pointing out from the centre (a sphere
/// seen through eight faces), path traced one event deep under a directional light from
/// +y: the pixel is the Lambert term with the normal interpolated by hand.
#[test]
fn a_path_traced_smooth_octahedron_takes_its_light_through_the_interpolated_normal() {
    let dir = temp_dir("octa");
    let obj = "v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\n\
               vn 1 0 0\nvn -1 0 0\nvn 0 1 0\nvn 0 -1 0\nvn 0 0 1\nvn 0 0 -1\n\
               f 1//1 3//3 5//5\nf 3//3 2//2 5//5\nf 2//2 4//4 5//5\nf 4//4 1//1 5//5\n\
               f 3//3 1//1 6//6\nf 2//2 3//3 6//6\nf 4//4 2//2 6//6\nf 1//1 4//4 6//6\n";
    std::fs::write(dir.join("octa.obj"), obj).unwrap();
    // A narrow camera on the +z side looks at the point p = (0.2, 0.3, 0.5) of the face
    // (+x, +y, +z), along the face's normal, so the ray hits p itself.
    let p = v(0.2, 0.3, 0.5);
    let face_n = v(1.0, 1.0, 1.0).normalize();
    let mut b = Builder::new(1, 1)
        .camera(p + face_n * 3.0, p, v(0.0, 1.0, 0.0), 0.01)
        .diffuse("d", Rgb::splat(0.5));
    b.desc.file = dir.join("test.toml");
    b = b
        .object(
            ShapeDesc::Mesh {
                path: "octa.obj".into(),
                translate: v(0.0, 0.0, 0.0),
                scale: v(1.0, 1.0, 1.0),
                rotate_y: 0.0,
            },
            "d",
        )
        .light(LightDesc::Directional {
            direction: v(0.0, -1.0, 0.0),
            irradiance: Rgb::splat(3.0),
        });
    b.desc.render.integrator = IntegratorKind::Path;
    b.desc.render.samples = 1;
    b.desc.render.max_depth = 1;
    // Barycentrics of p on the face (1,0,0), (0,1,0), (0,0,1) are its coordinates, so the
    // interpolated normal is normalize(0.2 x + 0.3 y + 0.5 z).
    let ns = p.normalize();
    let expected = 0.5 / PI * 3.0 * ns.y;
    // max_depth 1: the direct light at the first hit only.
    assert_rel(b.render().pixel(0, 0).x, expected, 2e-3);
}

/// A sphere of material `kind` inside a two-sided emitter of radiance `le`, path traced:
/// the mean pixel over the sphere.
fn furnace(kind: MaterialKind, le: f32, samples: u32, max_depth: u32) -> f32 {
    let mut b = Builder::new(8, 8)
        .camera(v(0.0, 0.0, 4.0), v(0.0, 0.0, 0.0), v(0.0, 1.0, 0.0), 4.0)
        .material("x", kind)
        .material("sky", MaterialKind::Emissive { radiance: Rgb::splat(le), two_sided: true })
        .object(ShapeDesc::Sphere { center: v(0.0, 0.0, 0.0), radius: 1.0 }, "x")
        .object(ShapeDesc::Sphere { center: v(0.0, 0.0, 0.0), radius: 10.0 }, "sky");
    b.desc.render.integrator = IntegratorKind::Path;
    b.desc.render.samples = samples;
    b.desc.render.max_depth = max_depth;
    mean(&b.render())
}

#[test]
fn white_furnace_per_material_mirror_glass_and_phong() {
    // A mirror returns its reflectance times the radiance, on every path.
    let m =
        furnace(MaterialKind::Mirror { reflectance: ColorDesc::Rgb(Rgb::splat(0.7)) }, 2.0, 4, 3);
    assert!((m - 1.4).abs() < 1e-4, "mirror {m}");
    // Clear glass loses nothing: every path leaves it, sooner or later, toward the emitter.
    let g = furnace(MaterialKind::Dielectric { ior: 1.5, absorption: Rgb::ZERO }, 2.0, 64, 32);
    assert!((g - 2.0).abs() < 0.02 * 2.0, "glass {g}");
    // Phong of albedo 0.3 + specular 0.3 reflects at most 0.6, at least the diffuse 0.3.
    let kind = MaterialKind::Phong {
        albedo: ColorDesc::Rgb(Rgb::splat(0.3)),
        specular: Rgb::splat(0.3),
        exponent: 20.0,
    };
    let p = furnace(kind, 2.0, 64, 3);
    assert!(p > 0.3 * 2.0 * 0.98 && p < 0.6 * 2.0 * 1.02, "phong {p}");
}
