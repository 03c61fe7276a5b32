//! The cylinder, torus and fractal in whole scenes: what a camera sees, shadows, rays that
//! leave a non-convex shape and meet it again, and independence of the scene's scale.

mod common;

use common::*;
use glint::desc::*;
use glint::math::{Ray, Rgb, Vec3};
use glint::scene::Leaving;

fn torus(center: Vec3, axis: Vec3, major_radius: f32, minor_radius: f32) -> ShapeDesc {
    ShapeDesc::Torus { center, axis, major_radius, minor_radius }
}

#[test]
fn a_torus_seen_along_its_axis_is_a_ring() {
    // Camera 5 in front of a ring of R = 1, r = 0.25 facing it; fov 60 on 64 pixels puts
    // radius R at 32 * tan(atan(1/5)) / tan(30 deg) = 11.09 pixels from the centre.
    let film = Builder::new(64, 64)
        .camera(v(0.0, 0.0, 5.0), v(0.0, 0.0, 0.0), v(0.0, 1.0, 0.0), 60.0)
        .emissive("e", Rgb::ONE)
        .object(torus(v(0.0, 0.0, 0.0), v(0.0, 0.0, 1.0), 1.0, 0.25), "e")
        .render();
    let lit = |x: u32, y: u32| film.pixel(x, y).x > 0.5;
    let ring = (32.0 * 0.2 / 30f32.to_radians().tan()) as u32;
    assert!(!lit(32, 32) && !lit(31, 31), "the hole is background");
    for (x, y) in [(32 + ring, 32), (31 - ring, 32), (32, 32 + ring), (32, 31 - ring)] {
        assert!(lit(x, y), "({x}, {y}) on the ring");
    }
    // The hole reaches R - r (about 8 pixels), the ring R + r (about 14).
    assert!(!lit(32 + 5, 32) && !lit(32, 31 - 5));
    assert!(!lit(32 + 17, 32) && !lit(0, 0));
    // Round: as many lit pixels on each side.
    let count = |xs: std::ops::Range<u32>| xs.filter(|&x| lit(x, 32)).count();
    assert_eq!(count(0..32), count(32..64));
}

#[test]
fn a_ray_leaving_the_torus_across_its_hole_meets_its_far_side() {
    let b = Builder::new(4, 4)
        .diffuse("d", Rgb::ONE)
        .object(torus(v(0.0, 0.0, 0.0), v(0.0, 1.0, 0.0), 2.0, 0.5), "d");
    let scene = glint::Scene::build(&b.desc).unwrap();
    // From the inner equator at x = 1.5, outward (into the hole), toward -x.
    let from =
        Leaving { prim: glint::ids::PrimId(0), inward: false, part: glint::geometry::NO_PART };
    let ray = Ray::new(v(1.5, 0.0, 0.0), v(-1.0, 0.0, 0.0));
    let hit = scene.intersect(&ray, f32::INFINITY, from).expect("the far side");
    assert_rel(hit.hit.t, 3.0, 1e-5);
    assert!(scene.occluded(&ray, 10.0, from));
    assert!(!scene.occluded(&ray, 2.9, from));
    // Outward from the outer equator: nothing.
    let ray = Ray::new(v(2.5, 0.0, 0.0), v(1.0, 0.0, 0.0));
    assert!(scene.intersect(&ray, f32::INFINITY, from).is_none());
    // Inward from the outer equator: the exit at the inner one.
    let into =
        Leaving { prim: glint::ids::PrimId(0), inward: true, part: glint::geometry::NO_PART };
    let ray = Ray::new(v(2.5, 0.0, 0.0), v(-1.0, 0.0, 0.0));
    assert_rel(scene.intersect(&ray, f32::INFINITY, into).unwrap().hit.t, 1.0, 1e-5);
}

#[test]
fn a_menger_sponge_casts_a_shadow_with_holes() {
    let b = Builder::new(4, 4).diffuse("d", Rgb::ONE).object(
        ShapeDesc::Fractal {
            kind: FractalKind::Menger,
            center: v(0.0, 0.0, 0.0),
            scale: 1.0,
            iterations: 3,
        },
        "d",
    );
    let scene = glint::Scene::build(&b.desc).unwrap();
    let up = |x: f32, z: f32| Ray::new(v(x, -3.0, z), v(0.0, 1.0, 0.0));
    // Through the central tunnel, and through a second-level one at (2/3, 2/3).
    assert!(!scene.occluded(&up(0.0, 0.0), 10.0, Leaving::NOTHING));
    assert!(!scene.occluded(&up(2.0 / 3.0, 2.0 / 3.0), 10.0, Leaving::NOTHING));
    // Under a solid column (no base-3 digit 1 in (0.99 + 1) / 2) and beside the sponge.
    assert!(scene.occluded(&up(0.99, 0.99), 10.0, Leaving::NOTHING));
    assert!(scene.occluded(&up(-0.5, 0.99), 10.0, Leaving::NOTHING));
    assert!(!scene.occluded(&up(1.2, 0.0), 10.0, Leaving::NOTHING));
    // A ray leaving the top face along its normal does not find it again.
    let hit =
        scene.intersect(&Ray::new(v(0.99, 3.0, 0.99), v(0.0, -1.0, 0.0)), 10.0, Leaving::NOTHING);
    let hit = hit.expect("the top face");
    let it = scene.interaction(&Ray::new(v(0.99, 3.0, 0.99), v(0.0, -1.0, 0.0)), hit);
    assert!(it.surface.ng.y > 0.999, "{}", it.surface.ng);
    let (ray, from) = scene.spawn(&it, it.surface.ng);
    assert!(scene.intersect(&ray, f32::INFINITY, from).is_none());
}

/// Torus, cylinder and sponge on a floor, with mirror, glass and shadows.
fn shapes_scene(s: f32) -> SceneDesc {
    let mut b = Builder::new(160, 120)
        .camera(v(0.0, 1.0, 3.0) * s, v(0.0, -0.2, -3.0) * s, v(0.0, 1.0, 0.0), 55.0)
        .diffuse("white", Rgb::splat(0.8))
        .material("mirror", MaterialKind::Mirror { reflectance: ColorDesc::Rgb(Rgb::splat(0.9)) })
        .material(
            "glass",
            MaterialKind::Dielectric { ior: 1.5, absorption: Rgb::new(0.1, 0.4, 0.8) / s },
        )
        .material(
            "phong",
            MaterialKind::Phong {
                albedo: ColorDesc::Rgb(Rgb::new(0.7, 0.3, 0.2)),
                specular: Rgb::splat(0.3),
                exponent: 20.0,
            },
        )
        .object(ShapeDesc::Plane { normal: v(0.0, 1.0, 0.0), offset: s }, "white")
        .object(torus(v(-1.3, -0.45, -3.0) * s, v(0.0, 1.0, 0.4), 0.8 * s, 0.3 * s), "mirror")
        .object(
            ShapeDesc::Cylinder {
                base: v(1.3, -1.0, -3.4) * s,
                top: v(1.1, 0.4, -3.1) * s,
                radius: 0.45 * s,
            },
            "glass",
        )
        .object(
            ShapeDesc::Fractal {
                kind: FractalKind::Menger,
                center: v(0.0, -0.3, -4.5) * s,
                scale: 0.7 * s,
                iterations: 3,
            },
            "phong",
        )
        .object(torus(v(0.2, -0.8, -2.2) * s, v(1.0, 0.2, 0.0), 0.25 * s, 0.08 * s), "phong")
        .light(LightDesc::Point {
            position: v(-2.0, 4.0, 1.0) * s,
            intensity: Rgb::splat(40.0 * s * s),
        })
        .light(LightDesc::Directional {
            direction: v(0.3, -1.0, -0.4).normalize(),
            irradiance: Rgb::splat(0.5),
        });
    b.desc.render.background = Rgb::new(0.3, 0.4, 0.6);
    b.desc
}

#[test]
fn the_new_shapes_look_the_same_at_1e3_and_1e_minus_3_times_the_size() {
    let render = |d: &SceneDesc| {
        let scene = glint::Scene::build(d).unwrap();
        let (film, stats) = glint::render(
            &scene,
            &glint::Camera::of(d),
            &d.render,
            &glint::RenderOptions::default(),
        )
        .unwrap();
        assert_eq!(stats.non_finite, 0);
        film
    };
    let base = render(&shapes_scene(1.0));
    // Each shape is in view: the image is far from uniform and has shadows.
    let lum: Vec<f32> = base.pixels.iter().map(|p| p.x).collect();
    assert!(lum.iter().any(|&l| l > 0.3) && lum.iter().filter(|&&l| l < 0.05).count() > 100);
    for s in [1e-3f32, 1e3] {
        let other = render(&shapes_scene(s));
        // Silhouette pixels may flip where rounding moves an edge; acne would flip many.
        let frac = fraction_different(&base, &other, 1e-3);
        assert!(frac < 0.005, "scale {s}: {:.3}% of pixels differ", frac * 100.0);
    }
}

/// A lit torus seen at a grazing elevation, everything moved by `offset`.
fn grazing_torus(offset: Vec3) -> SceneDesc {
    Builder::new(192, 96)
        .camera(v(0.0, 0.25, 6.0) + offset, v(0.0, 0.0, 0.0) + offset, v(0.0, 1.0, 0.0), 30.0)
        .diffuse("d", Rgb::splat(0.8))
        .object(torus(offset, v(0.0, 1.0, 0.0), 1.5, 0.4), "d")
        .light(LightDesc::Directional {
            direction: v(0.2, -1.0, -0.3).normalize(),
            irradiance: Rgb::splat(2.0),
        })
        .desc
}

#[test]
fn a_torus_at_grazing_angles_and_far_from_the_origin_has_no_speckles() {
    let render = |d: &SceneDesc| {
        let scene = glint::Scene::build(d).unwrap();
        glint::render(&scene, &glint::Camera::of(d), &d.render, &glint::RenderOptions::default())
            .unwrap()
            .0
    };
    let base = render(&grazing_torus(Vec3::ZERO));
    let (w, h) = (base.width, base.height);
    // A speckle is a pixel unlike all four of its neighbours (a lone miss inside the
    // silhouette, a lone shadowed pixel on a lit face).
    let speckles = |film: &glint::Film| {
        let lum = |x: u32, y: u32| glint::math::luminance(film.pixel(x, y));
        let mut n = 0;
        for y in 1..h - 1 {
            for x in 1..w - 1 {
                let c = lum(x, y);
                let around = [lum(x - 1, y), lum(x + 1, y), lum(x, y - 1), lum(x, y + 1)];
                let far = |o: f32| (o - c).abs() > 0.1 * c.max(o) + 0.02;
                let darker = around.iter().all(|&o| o > c && far(o));
                let brighter = around.iter().all(|&o| o < c && far(o));
                if darker || brighter {
                    n += 1;
                }
            }
        }
        n
    };
    let lit = base.pixels.iter().filter(|p| p.x > 0.05).count();
    assert!(lit > 2000, "the torus fills part of the image: {lit} lit pixels");
    assert_eq!(speckles(&base), 0);
    for offset in [v(1.0e3, 0.0, -1.0e3), v(-1.0e4, 1.0e4, 0.0)] {
        let far = render(&grazing_torus(offset));
        assert_eq!(speckles(&far), 0, "at {offset}");
        // f32 positions near 1e4 are good to 1e-3, which moves silhouettes by a fraction of
        // a pixel; the picture is the same.
        let frac = fraction_different(&base, &far, 0.02);
        assert!(frac < 0.02, "at {offset}: {:.2}% of pixels differ", frac * 100.0);
    }
}

#[test]
fn degenerate_new_shapes_are_refused_at_build_time_with_their_line() {
    let mut b = Builder::new(4, 4).diffuse("d", Rgb::ONE).object(
        ShapeDesc::Cylinder { base: v(-3e38, 0.0, 0.0), top: v(3e38, 0.0, 0.0), radius: 1.0 },
        "d",
    );
    b.desc.objects[0].origin = Origin { line: 7, index: 0, fields: vec![("top".into(), 9)] };
    let e = glint::Scene::build(&b.desc).unwrap_err();
    assert_eq!(
        e.to_string(),
        "test.toml:9: objects[0].top and base make a degenerate axis (zero or overflowing in f32)"
    );
    let b = Builder::new(4, 4)
        .diffuse("d", Rgb::ONE)
        .object(torus(v(0.0, 0.0, 0.0), v(0.0, 1.0, 0.0), 1.0, 2.0), "d");
    let e = glint::Scene::build(&b.desc).unwrap_err();
    assert_eq!(e.to_string(), "test.toml: objects[0].minor_radius must be > 0 and < major_radius");
}
