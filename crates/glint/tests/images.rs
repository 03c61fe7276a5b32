//! Whole-image properties: orientation, determinism, scale invariance, no NaN.

mod common;

use common::*;
use glint::desc::*;
use glint::math::{Rgb, Vec3};

fn emissive_sphere_at(center: Vec3) -> glint::Film {
    Builder::new(64, 48)
        .emissive("e", Rgb::ONE)
        .object(ShapeDesc::Sphere { center, radius: 0.3 }, "e")
        .render()
}

/// Centroid of the lit pixels, in pixel coordinates.
fn centroid(film: &glint::Film) -> (f32, f32) {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for y in 0..film.height {
        for x in 0..film.width {
            if film.pixel(x, y).x > 0.0 {
                sx += x as f32 + 0.5;
                sy += y as f32 + 0.5;
                n += 1.0;
            }
        }
    }
    assert!(n > 0.0, "nothing visible");
    (sx / n, sy / n)
}

#[test]
fn a_sphere_at_plus_x_is_in_the_right_half_and_at_plus_y_in_the_top_half() {
    let (x, y) = centroid(&emissive_sphere_at(v(1.0, 0.0, -3.0)));
    assert!(x > 32.0 && (y - 24.0).abs() < 1.0, "({x}, {y})");
    let (x, y) = centroid(&emissive_sphere_at(v(0.0, 1.0, -3.0)));
    assert!(y < 24.0 && (x - 32.0).abs() < 1.0, "({x}, {y})");
    // Where exactly: the projection tan(angle) / tan(fov/2) of the centre, for fov 90.
    let (x, _) = centroid(&emissive_sphere_at(v(1.0, 0.0, -2.0)));
    let expected = 32.0 + 0.5 / (64.0 / 48.0) * 32.0;
    assert!((x - expected).abs() < 1.0, "{x} vs {expected}");
}

/// A scene with every primitive and material kind, and shadows everywhere.
fn busy_scene(width: u32, height: u32) -> Builder {
    let mut b = Builder::new(width, height)
        .camera(v(0.0, 1.0, 4.0), v(0.0, 0.0, -1.0), v(0.0, 1.0, 0.0), 60.0)
        .diffuse("white", Rgb::splat(0.8))
        .material(
            "phong",
            MaterialKind::Phong {
                albedo: ColorDesc::Rgb(Rgb::new(0.2, 0.3, 0.7)),
                specular: Rgb::splat(0.4),
                exponent: 30.0,
            },
        )
        .material("mirror", MaterialKind::Mirror { reflectance: ColorDesc::Rgb(Rgb::splat(0.9)) })
        .material(
            "glass",
            MaterialKind::Dielectric { ior: 1.5, absorption: Rgb::new(0.1, 0.4, 0.8) },
        )
        .material("floor", MaterialKind::Diffuse { albedo: ColorDesc::Texture("c".into()) })
        .object(ShapeDesc::Plane { normal: v(0.0, 1.0, 0.0), offset: 1.0 }, "floor")
        .object(ShapeDesc::Sphere { center: v(-1.5, 0.0, -2.0), radius: 1.0 }, "phong")
        .object(ShapeDesc::Sphere { center: v(1.2, -0.3, -1.0), radius: 0.7 }, "glass")
        .object(ShapeDesc::Sphere { center: v(0.3, 0.5, -4.0), radius: 1.5 }, "mirror")
        .object(ShapeDesc::Box { min: v(-0.5, -1.0, 0.0), max: v(0.3, -0.2, 0.8) }, "white")
        .object(
            ShapeDesc::Triangle {
                vertices: [v(2.0, -1.0, -3.0), v(3.0, -1.0, -3.0), v(2.5, 1.0, -3.5)],
            },
            "white",
        )
        .object(
            ShapeDesc::Quad {
                corner: v(-3.0, -1.0, -5.0),
                edge_u: v(2.0, 0.0, 0.0),
                edge_v: v(0.0, 2.0, 0.0),
            },
            "white",
        )
        .light(LightDesc::Point { position: v(-2.0, 4.0, 2.0), intensity: Rgb::splat(40.0) })
        .light(LightDesc::Directional {
            direction: v(0.3, -1.0, -0.2).normalize(),
            irradiance: Rgb::splat(0.5),
        });
    b.desc.textures.push(TextureDesc {
        name: "c".into(),
        kind: TextureKind::Checker { scale: 1.0, even: Rgb::splat(0.8), odd: Rgb::splat(0.1) },
        origin: Origin::default(),
    });
    b.desc.render.background = Rgb::new(0.3, 0.4, 0.6);
    b
}

/// The same scene with every length multiplied by `s`: irradiance, and so the image, stays
/// the same when point intensities grow with s^2 and per-length quantities shrink with s.
fn scaled(mut desc: SceneDesc, s: f32) -> SceneDesc {
    desc.camera.position *= s;
    desc.camera.look_at *= s;
    for o in &mut desc.objects {
        match &mut o.shape {
            ShapeDesc::Sphere { center, radius } => {
                *center *= s;
                *radius *= s;
            }
            ShapeDesc::Plane { offset, .. } => *offset *= s,
            ShapeDesc::Triangle { vertices } => vertices.iter_mut().for_each(|p| *p *= s),
            ShapeDesc::Quad { corner, edge_u, edge_v } => {
                *corner *= s;
                *edge_u *= s;
                *edge_v *= s;
            }
            ShapeDesc::Box { min, max } => {
                *min *= s;
                *max *= s;
            }
            ShapeDesc::Cylinder { base, top, radius } => {
                *base *= s;
                *top *= s;
                *radius *= s;
            }
            ShapeDesc::Torus { center, major_radius, minor_radius, .. } => {
                *center *= s;
                *major_radius *= s;
                *minor_radius *= s;
            }
            ShapeDesc::Fractal { center, scale, .. } => {
                *center *= s;
                *scale *= s;
            }
            ShapeDesc::Mesh { translate, scale, .. } => {
                *translate *= s;
                *scale *= s;
            }
        }
    }
    for l in &mut desc.lights {
        if let LightDesc::Point { position, intensity } = l {
            *position *= s;
            *intensity *= s * s;
        }
    }
    for t in &mut desc.textures {
        if let TextureKind::Checker { scale, .. } = &mut t.kind {
            *scale /= s;
        }
    }
    for m in &mut desc.materials {
        if let MaterialKind::Dielectric { absorption, .. } = &mut m.kind {
            *absorption /= s;
        }
    }
    desc
}

#[test]
fn the_image_does_not_change_when_the_scene_is_scaled_by_1e3_or_1e_minus_3() {
    let desc = busy_scene(160, 120).desc;
    let render = |d: &SceneDesc| {
        let scene = glint::Scene::build(d).unwrap();
        glint::render(&scene, &glint::Camera::of(d), &d.render, &glint::RenderOptions::default())
            .unwrap()
            .0
    };
    let base = render(&desc);
    // Sanity: the scene has lit and shadowed floor, or the comparison proves little.
    let lum: Vec<f32> = base.pixels.iter().map(|p| p.x).collect();
    assert!(lum.iter().any(|&l| l > 0.3) && lum.iter().filter(|&&l| l < 0.05).count() > 100);
    for s in [1e-3f32, 1e3] {
        let other = render(&scaled(desc.clone(), s));
        // Silhouette pixels may flip where rounding moves an edge; acne would flip many.
        let frac = fraction_different(&base, &other, 1e-3);
        assert!(frac < 0.005, "scale {s}: {:.3}% of pixels differ", frac * 100.0);
    }
}

#[test]
fn the_image_is_bit_identical_on_one_and_two_threads() {
    let mut b = busy_scene(100, 70);
    b.desc.render.samples = 3;
    b.desc.camera.aperture = 0.05;
    let scene = glint::Scene::build(&b.desc).unwrap();
    let one = glint::render(
        &scene,
        &glint::Camera::of(&b.desc),
        &b.desc.render,
        &glint::RenderOptions { threads: Some(1), ..Default::default() },
    )
    .unwrap();
    let two = glint::render(
        &scene,
        &glint::Camera::of(&b.desc),
        &b.desc.render,
        &glint::RenderOptions { threads: Some(2), ..Default::default() },
    )
    .unwrap();
    assert_eq!(one.0, two.0);
    assert_eq!(one.1.rays, two.1.rays);
}

#[test]
fn non_finite_radiance_is_replaced_and_counted() {
    // The parser refuses what could overflow, but a description built in code can still
    // carry an infinite radiance, which every camera ray here sees.
    let film_and_stats = {
        let b = Builder::new(4, 4)
            .camera(v(0.0, 1.0, 0.0), v(0.0, 0.0, 0.0), v(0.0, 0.0, -1.0), 30.0)
            .emissive("e", Rgb::splat(f32::INFINITY))
            .object(ShapeDesc::Plane { normal: v(0.0, 1.0, 0.0), offset: 0.0 }, "e");
        let scene = glint::Scene::build(&b.desc).unwrap();
        glint::render(
            &scene,
            &glint::Camera::of(&b.desc),
            &b.desc.render,
            &glint::RenderOptions::default(),
        )
        .unwrap()
    };
    let (film, stats) = film_and_stats;
    assert!(film.pixels.iter().all(|p| p.is_finite()));
    assert_eq!(stats.non_finite, 16);
}

#[test]
fn ray_counts_add_up_for_a_known_scene() {
    // Every pixel sees the plane under one light: one camera ray plus one shadow ray each.
    let b = Builder::new(8, 8)
        .camera(v(0.0, 1.0, 0.0), v(0.0, 0.0, 0.0), v(0.0, 0.0, -1.0), 30.0)
        .diffuse("d", Rgb::splat(0.5))
        .object(ShapeDesc::Plane { normal: v(0.0, 1.0, 0.0), offset: 0.0 }, "d")
        .light(LightDesc::Point { position: v(0.0, 2.0, 0.0), intensity: Rgb::ONE });
    let scene = glint::Scene::build(&b.desc).unwrap();
    let (_, stats) = glint::render(
        &scene,
        &glint::Camera::of(&b.desc),
        &b.desc.render,
        &glint::RenderOptions::default(),
    )
    .unwrap();
    assert_eq!(stats.rays, 128);
}

#[test]
fn degenerate_triangles_and_quads_are_refused_at_build_time_with_their_line() {
    let mut b = Builder::new(4, 4).diffuse("d", Rgb::ONE).object(
        ShapeDesc::Triangle { vertices: [v(0.0, 0.0, 0.0), v(1.0, 1.0, 1.0), v(2.0, 2.0, 2.0)] },
        "d",
    );
    b.desc.objects[0].origin = Origin { line: 7, index: 0, fields: vec![("vertices".into(), 9)] };
    let e = glint::Scene::build(&b.desc).unwrap_err();
    assert_eq!(
        e.to_string(),
        "test.toml:9: objects[0].vertices make a degenerate triangle (no area to float precision)"
    );
    let mut b = Builder::new(4, 4).diffuse("d", Rgb::ONE).object(
        ShapeDesc::Quad {
            corner: v(0.0, 0.0, 0.0),
            edge_u: v(1.0, 0.0, 0.0),
            edge_v: v(-2.0, 0.0, 0.0),
        },
        "d",
    );
    b.desc.objects[0].origin.line = 3;
    let e = glint::Scene::build(&b.desc).unwrap_err();
    assert_eq!(
        e.to_string(),
        "test.toml:3: objects[0].edge_v is parallel to edge_u or zero: the quad has no area"
    );
}

#[test]
fn sample_passes_accumulate_to_exactly_the_batch_image() {
    let mut b = busy_scene(40, 30);
    b.desc.render.samples = 3;
    let scene = glint::Scene::build(&b.desc).unwrap();
    let camera = glint::Camera::of(&b.desc);
    let renderer = glint::render::Renderer::new(Some(2)).unwrap();
    let (batch, _) = renderer.render(&scene, &camera, &b.desc.render, None);
    let mut sum = vec![Rgb::ZERO; batch.pixels.len()];
    for pass in 0..3 {
        renderer.add_sample_pass(&scene, &camera, &b.desc.render, pass, &mut sum);
    }
    let progressive: Vec<Rgb> = sum.iter().map(|s| *s / 3.0).collect();
    assert_eq!(progressive, batch.pixels);
    // And one sample is the pixel centre: the same as a render with samples = 1.
    // The settings alone change: the same scene renders with one sample.
    let three = b.desc.render.clone();
    b.desc.render.samples = 1;
    let mut first = vec![Rgb::ZERO; batch.pixels.len()];
    renderer.add_sample_pass(&scene, &camera, &three, 0, &mut first);
    assert_eq!(first, renderer.render(&scene, &camera, &b.desc.render, None).0.pixels);
}
