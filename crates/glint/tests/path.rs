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
