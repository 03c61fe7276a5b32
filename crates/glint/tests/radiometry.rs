//! Known answers from the radiometry of `docs/scene-format.md`, each computed here by hand
//! from the formula, never from an earlier render.

mod common;

use common::*;
use glint::desc::*;
use glint::math::Rgb;
use std::f32::consts::PI;

#[test]
fn point_light_over_a_lambert_plane_gives_a_over_pi_i_over_h2() {
    let (a, i, h) = (0.6f32, 5.0f32, 2.0f32);
    // A 3x3 image: the centre pixel's ray goes straight down to the foot of the light.
    let film = Builder::new(3, 3)
        .camera(v(0.0, 1.0, 0.0), v(0.0, 0.0, 0.0), v(0.0, 0.0, -1.0), 30.0)
        .diffuse("d", Rgb::splat(a))
        .object(ShapeDesc::Plane { normal: v(0.0, 1.0, 0.0), offset: 0.0 }, "d")
        .light(LightDesc::Point {
            position: v(0.0, h, 0.0),
            intensity: Rgb::new(i, 2.0 * i, 0.5 * i),
        })
        .render();
    let p = film.pixel(1, 1);
    let expected = a / PI * i / (h * h);
    assert_rel(p.x, expected, 1e-4);
    assert_rel(p.y, 2.0 * expected, 1e-4);
    assert_rel(p.z, 0.5 * expected, 1e-4);
}

#[test]
fn directional_light_gives_a_over_pi_e_cos() {
    let (a, e) = (0.5f32, 3.0f32);
    let theta = 50f32.to_radians();
    let film = Builder::new(3, 3)
        .camera(v(0.0, 1.0, 0.0), v(0.0, 0.0, 0.0), v(0.0, 0.0, -1.0), 30.0)
        .diffuse("d", Rgb::splat(a))
        .object(ShapeDesc::Plane { normal: v(0.0, 1.0, 0.0), offset: 0.0 }, "d")
        .light(LightDesc::Directional {
            direction: v(theta.sin(), -theta.cos(), 0.0),
            irradiance: Rgb::splat(e),
        })
        .render();
    assert_rel(film.pixel(1, 1).x, a / PI * e * theta.cos(), 1e-4);
}

#[test]
fn light_below_the_horizon_and_blocked_light_give_nothing() {
    let film = Builder::new(3, 3)
        .camera(v(0.0, 1.0, 0.0), v(0.0, 0.0, 0.0), v(0.0, 0.0, -1.0), 30.0)
        .diffuse("d", Rgb::splat(0.5))
        .object(ShapeDesc::Plane { normal: v(0.0, 1.0, 0.0), offset: 0.0 }, "d")
        // A small blocker between the floor and the light, off the camera's central ray.
        .object(ShapeDesc::Sphere { center: v(1.0, 1.5, 0.0), radius: 0.2 }, "d")
        .light(LightDesc::Point { position: v(2.0, 3.0, 0.0), intensity: Rgb::splat(10.0) })
        .light(LightDesc::Point { position: v(0.0, -1.0, 0.0), intensity: Rgb::splat(10.0) })
        .render();
    assert_eq!(film.pixel(1, 1), Rgb::ZERO);
}

#[test]
fn mirror_shows_r_times_what_it_reflects() {
    let (r, l) = (0.7f32, 2.5f32);
    // The camera looks down -z at a mirror tilted 45 degrees that sends its rays up (+y)
    // into an emitter facing down.
    let film = Builder::new(3, 3)
        .camera(v(0.0, 0.0, 0.0), v(0.0, 0.0, -1.0), v(0.0, 1.0, 0.0), 10.0)
        .material(
            "m",
            MaterialKind::Mirror { reflectance: ColorDesc::Rgb(Rgb::new(r, r * 0.5, r)) },
        )
        .emissive("e", Rgb::splat(l))
        .object(
            ShapeDesc::Quad {
                corner: v(-1.0, -1.0, -2.0),
                edge_u: v(2.0, 0.0, 0.0),
                edge_v: v(0.0, 2.0, -2.0),
            },
            "m",
        )
        .object(
            ShapeDesc::Quad {
                corner: v(-5.0, 5.0, -10.0),
                edge_u: v(10.0, 0.0, 0.0),
                edge_v: v(0.0, 0.0, 15.0),
            },
            "e",
        )
        .render();
    let p = film.pixel(1, 1);
    assert_rel(p.x, r * l, 1e-5);
    assert_rel(p.y, r * 0.5 * l, 1e-5);
}

#[test]
fn mirror_at_max_depth_one_shows_emitters_but_no_lit_surface() {
    // The spec's "Path length": at max_depth 1 a mirror shows the background and emitters.
    let mut b = Builder::new(3, 3)
        .camera(v(0.0, 0.0, 0.0), v(0.0, 0.0, -1.0), v(0.0, 1.0, 0.0), 10.0)
        .material("m", MaterialKind::Mirror { reflectance: ColorDesc::Rgb(Rgb::ONE) })
        .diffuse("d", Rgb::ONE)
        .object(ShapeDesc::Plane { normal: v(0.0, 0.0, 1.0), offset: 4.0 }, "m")
        .object(ShapeDesc::Sphere { center: v(0.0, 0.0, 3.0), radius: 1.0 }, "d")
        .light(LightDesc::Point { position: v(0.0, 0.0, 1.0), intensity: Rgb::splat(10.0) });
    b.desc.render.max_depth = 1;
    b.desc.render.background = Rgb::splat(0.25);
    assert_eq!(
        b.render().pixel(1, 1),
        Rgb::ZERO,
        "lit sphere must not show in the mirror at depth 1"
    );
    b.desc.render.max_depth = 2;
    assert!(b.render().pixel(1, 1).x > 0.0, "at depth 2 it does");
}

fn glass_axis_pixel(sigma: f32) -> f32 {
    let mut b = Builder::new(3, 3)
        .camera(v(0.0, 0.0, 0.0), v(0.0, 0.0, -1.0), v(0.0, 1.0, 0.0), 5.0)
        .material("glass", MaterialKind::Dielectric { ior: 1.5, absorption: Rgb::splat(sigma) })
        .emissive("e", Rgb::ONE)
        .object(ShapeDesc::Sphere { center: v(0.0, 0.0, -4.0), radius: 1.0 }, "glass")
        .object(
            // Front = edge_u x edge_v = +z, toward the camera.
            ShapeDesc::Quad {
                corner: v(-50.0, -50.0, -10.0),
                edge_u: v(100.0, 0.0, 0.0),
                edge_v: v(0.0, 100.0, 0.0),
            },
            "e",
        );
    b.desc.render.max_depth = 16;
    b.render().pixel(1, 1).x
}

#[test]
fn clear_glass_sphere_on_axis_transmits_the_fresnel_series() {
    let r0 = ((1.5f32 - 1.0) / 2.5).powi(2);
    assert_rel(glass_axis_pixel(0.0), (1.0 - r0).powi(2) / (1.0 - r0 * r0), 1e-5);
}

#[test]
fn absorbing_glass_sphere_on_axis_follows_beer_lambert() {
    let (r0, sigma, d) = (((1.5f32 - 1.0) / 2.5).powi(2), 0.4f32, 2.0f32);
    let a = (-sigma * d).exp();
    let expected = (1.0 - r0).powi(2) * a / (1.0 - r0 * r0 * a * a);
    assert_rel(glass_axis_pixel(sigma), expected, 1e-5);
}

#[test]
fn checker_cell_holding_half_half_is_even() {
    let even = Rgb::new(0.9, 0.5, 0.1);
    let odd = Rgb::new(0.1, 0.2, 0.3);
    let mut b = Builder::new(3, 3)
        .camera(v(0.5, 1.0, 0.5), v(0.5, 0.0, 0.5), v(0.0, 0.0, -1.0), 1.0)
        .object(ShapeDesc::Plane { normal: v(0.0, 1.0, 0.0), offset: 0.0 }, "floor")
        .light(LightDesc::Directional { direction: v(0.0, -1.0, 0.0), irradiance: Rgb::splat(PI) });
    b.desc.textures.push(TextureDesc {
        name: "c".into(),
        kind: TextureKind::Checker { scale: 1.0, even, odd },
        origin: Origin::default(),
    });
    let b = b.material("floor", MaterialKind::Diffuse { albedo: ColorDesc::Texture("c".into()) });
    let p = b.render().pixel(1, 1);
    assert_rel(p.x, even.x, 1e-5);
    assert_rel(p.y, even.y, 1e-5);
    assert_rel(p.z, even.z, 1e-5);
}

#[test]
fn ambient_adds_albedo_times_ambient() {
    let mut b = Builder::new(3, 3)
        .camera(v(0.0, 1.0, 0.0), v(0.0, 0.0, 0.0), v(0.0, 0.0, -1.0), 30.0)
        .diffuse("d", Rgb::splat(0.5))
        .object(ShapeDesc::Plane { normal: v(0.0, 1.0, 0.0), offset: 0.0 }, "d");
    b.desc.render.ambient = Rgb::new(0.2, 0.4, 0.0);
    assert_eq!(b.render().pixel(1, 1), Rgb::new(0.1, 0.2, 0.0));
}

#[test]
fn emitters_show_their_front_only_unless_two_sided() {
    let quad = |z: f32| ShapeDesc::Quad {
        corner: v(-1.0, -1.0, z),
        edge_u: v(2.0, 0.0, 0.0),
        edge_v: v(0.0, 2.0, 0.0),
    };
    // Front +z faces the camera at the origin.
    let front = Builder::new(1, 1).emissive("e", Rgb::splat(3.0)).object(quad(-2.0), "e").render();
    assert_eq!(front.pixel(0, 0), Rgb::splat(3.0));
    // The same quad with its edges swapped faces away from the camera.
    let backward = ShapeDesc::Quad {
        corner: v(-1.0, -1.0, -2.0),
        edge_u: v(0.0, 2.0, 0.0),
        edge_v: v(2.0, 0.0, 0.0),
    };
    let back =
        Builder::new(1, 1).emissive("e", Rgb::splat(3.0)).object(backward.clone(), "e").render();
    assert_eq!(back.pixel(0, 0), Rgb::ZERO);
    let two = Builder::new(1, 1)
        .material("e", MaterialKind::Emissive { radiance: Rgb::splat(3.0), two_sided: true })
        .object(backward.clone(), "e")
        .render();
    assert_eq!(two.pixel(0, 0), Rgb::splat(3.0));
}

#[test]
fn whitted_between_two_mirrors_goes_ten_thousand_bounces_deep_without_overflow() {
    // Two facing mirrors and a camera ray along their normal: every bounce comes back on
    // itself, so the tree is one chain as deep as max_depth allows. A recursive integrator
    // needs a stack frame per bounce; the explicit stack needs heap.
    let mut b = Builder::new(1, 1)
        .camera(v(0.0, 0.0, 0.0), v(0.0, 0.0, -1.0), v(0.0, 1.0, 0.0), 1.0)
        .material("m", MaterialKind::Mirror { reflectance: ColorDesc::Rgb(Rgb::splat(0.999)) })
        .object(ShapeDesc::Plane { normal: v(0.0, 0.0, 1.0), offset: 1.0 }, "m")
        .object(ShapeDesc::Plane { normal: v(0.0, 0.0, -1.0), offset: 1.0 }, "m");
    b.desc.render.max_depth = 10_000;
    let scene = glint::Scene::build(&b.desc).unwrap();
    let (film, stats) = glint::render(
        &scene,
        &glint::Camera::of(&b.desc),
        &b.desc.render,
        &glint::RenderOptions::default(),
    )
    .unwrap();
    // The camera ray and 10 000 mirrored ones; nothing emits, so the pixel is black.
    assert_eq!(stats.rays, 10_001);
    assert_eq!(film.pixels[0], Rgb::ZERO);
}
