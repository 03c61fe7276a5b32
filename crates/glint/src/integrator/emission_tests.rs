//! Emission read per texel on a surface that also reflects (a glTF material's emissive
//! texture), in both integrators and through area-light sampling, against values
//! computed here by hand: the texels themselves, and the analytic irradiance below a
//! rectangle (the differential-area-to-rectangle form factor, cross-checked against
//! Lambert's polygon formula). Also Whitted's reading of a transmissive glTF texel.

use crate::build::lights::area;
use crate::camera::Camera;
use crate::desc::{CameraDesc, IntegratorKind, RenderDesc};
use crate::film::Film;
use crate::geometry::{Mesh, MeshTransform, Plane, Quad, Shape};
use crate::ids::{MaterialId, TextureId};
use crate::light::Light;
use crate::material::{Emission, Material};
use crate::math::{Rgb, Vec3};
use crate::obj::{Corner, NONE, ObjMesh};
use crate::render::{RenderOptions, render};
use crate::scene::{Primitive, Scene};
use crate::texture::{Filter, Image, ImageTexture, Texture, Wrap};
use glam::Vec2;
use std::sync::Arc;

/// What the left half (u < 0.5) of the emissive texture emits; the right half is black.
const GLOW: Rgb = Rgb::new(2.0, 1.0, 0.5);

/// Textures 0 and 1: the half-glowing 2 x 1 emissive texture (nearest texel, so the
/// halves stay sharp at every footprint) and the metallic-roughness constant (dielectric,
/// roughness 0.5); 2: the base colour `base`.
fn textures(base: Rgb) -> Vec<Texture> {
    let image = Image::from_rows_top_down(2, 1, vec![GLOW.into(), [0.0; 3]]).unwrap();
    vec![
        Texture::Image(ImageTexture::new(image, Wrap::Clamp, Filter::Nearest, 1.0)),
        Texture::Constant(Rgb::new(0.0, 0.5, 0.0)),
        Texture::Constant(base),
    ]
}

/// A glTF material of base colour texture 2, emitting texture 0 from its front if `glows`.
fn glowing(glows: bool) -> Material {
    Material::GltfPbr {
        base_color: TextureId(2),
        metallic_roughness: TextureId(1),
        ior: 1.5,
        normal_map: None,
        emission: glows.then_some(Emission { radiance: TextureId(0), two_sided: false }),
        transmission: None,
    }
}

/// The scene of `primitives`, with an area light for each emitter as the builder makes
/// them, and `extra` lights.
fn scene(
    primitives: Vec<Primitive>,
    materials: Vec<Material>,
    textures: Vec<Texture>,
    extra: Vec<Light>,
) -> Scene {
    let mut lights = extra;
    lights.extend(area(&primitives, &materials, &textures));
    Scene::new(primitives, materials, textures, lights)
}

fn settings(w: u32, h: u32, integrator: IntegratorKind, samples: u32) -> RenderDesc {
    RenderDesc { width: w, height: h, integrator, samples, max_depth: 4, ..RenderDesc::default() }
}

fn shoot(scene: &Scene, camera: &CameraDesc, settings: &RenderDesc) -> Film {
    let cam = Camera::new(camera, settings.width, settings.height);
    render(scene, &cam, settings, &RenderOptions { threads: Some(1), ..Default::default() })
        .unwrap()
        .0
}

/// The 2 x 2 quad at z = -2 facing the camera at the origin (u along +x), filling an
/// 8 x 8 view: columns 0 to 3 see u < 0.5, columns 4 to 7 u > 0.5 (the edge between the
/// halves is the boundary between columns 3 and 4).
fn facing_quad() -> Shape {
    Shape::Quad(Quad::new(Vec3::new(-1.0, -1.0, -2.0), Vec3::X * 2.0, Vec3::Y * 2.0).unwrap())
}

fn facing_camera() -> CameraDesc {
    CameraDesc { fov: 40.0, ..CameraDesc::default() }
}

fn close(a: Rgb, b: Rgb, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol * (1.0 + b.abs().max_element())
}

/// Seen by camera rays with nothing else to light it, a glowing quad shows its texels:
/// `GLOW` on the left half, black on the right, in both integrators (the path tracer's
/// further bounces leave to a black background).
#[test]
fn camera_rays_see_the_emissive_texels() {
    let prims = vec![Primitive { shape: facing_quad(), material: MaterialId(0) }];
    let s = scene(prims, vec![glowing(true)], textures(Rgb::ONE), Vec::new());
    assert_eq!(s.lights.len(), 1, "the glowing quad is an area light");
    for integrator in [IntegratorKind::Whitted, IntegratorKind::Path] {
        let film = shoot(&s, &facing_camera(), &settings(8, 8, integrator, 4));
        for y in 0..8 {
            for x in 0..8 {
                let want = if x < 4 { GLOW } else { Rgb::ZERO };
                let got = film.pixel(x, y);
                assert!(close(got, want, 1e-5), "{integrator:?} ({x}, {y}): {got} vs {want}");
            }
        }
    }
}

/// A glowing glTF surface with a base colour both glows and reflects: lit by a point
/// light, each pixel is what the same surface reflects without emission plus its texel
/// (Whitted, deterministic), and the path tracer gives the same (a lone flat quad has no
/// interreflection, its bounces leave to a black background).
#[test]
fn a_glowing_surface_also_reflects() {
    let light = || vec![Light::Point { position: Vec3::new(0.3, 0.2, 0.0), intensity: Rgb::ONE }];
    let base = Rgb::new(0.8, 0.6, 0.4);
    let make = |glows| {
        let prims = vec![Primitive { shape: facing_quad(), material: MaterialId(0) }];
        scene(prims, vec![glowing(glows)], textures(base), light())
    };
    let (glows, dark) = (make(true), make(false));
    let whitted = settings(8, 8, IntegratorKind::Whitted, 1);
    let lit = shoot(&glows, &facing_camera(), &whitted);
    let unlit = shoot(&dark, &facing_camera(), &whitted);
    let path = shoot(&glows, &facing_camera(), &settings(8, 8, IntegratorKind::Path, 1));
    for y in 0..8 {
        for x in 0..8 {
            let reflected = unlit.pixel(x, y);
            assert!(reflected.min_element() > 0.01, "({x}, {y}) reflects {reflected}");
            let want = reflected + if x < 4 { GLOW } else { Rgb::ZERO };
            assert!(
                close(lit.pixel(x, y), want, 1e-5),
                "({x}, {y}): {} vs {want}",
                lit.pixel(x, y)
            );
            assert!(
                close(path.pixel(x, y), want, 1e-4),
                "({x}, {y}): {} vs {want}",
                path.pixel(x, y)
            );
        }
    }
}

/// The form factor from a differential area to a parallel rectangle `a` by `b` at height
/// `h`, the area element under one of its corners (Howell's catalogue, case B-11):
/// `1/(2 pi) [A/sqrt(1+A^2) atan(B/sqrt(1+A^2)) + B/sqrt(1+B^2) atan(A/sqrt(1+B^2))]`.
fn corner_form_factor(a: f64, b: f64, h: f64) -> f64 {
    let (x, y) = (a / h, b / h);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / (2.0 * std::f64::consts::PI)
}

/// Lambert's formula: the form factor from a point `r` with normal `n` to a polygon,
/// `1/(2 pi) |sum_i angle(v_i, v_i+1) n . unit(v_i x v_i+1)|` with `v_i` toward the corners.
fn polygon_form_factor(r: [f64; 3], n: [f64; 3], corners: &[[f64; 3]]) -> f64 {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    };
    let mut sum = 0.0;
    for i in 0..corners.len() {
        let (a, b) = (sub(corners[i], r), sub(corners[(i + 1) % corners.len()], r));
        let c = cross(a, b);
        let angle = (dot(a, b) / (dot(a, a) * dot(b, b)).sqrt()).acos();
        sum += angle * dot(n, c) / dot(c, c).sqrt();
    }
    sum.abs() / (2.0 * std::f64::consts::PI)
}

/// The diffuse albedo of the floor.
const FLOOR: f32 = 0.5;

/// A Lambert floor (y = 0) under the 2 x 2 glowing `emitter` at height 1 (x and z in
/// [-1, 1], facing down, u along +x so the half x < 0 glows), seen at the origin by a
/// narrow camera; the mean red radiance of the floor there. `max_depth` 1: the light
/// reaches the floor directly, nothing bounces back and forth.
fn floor_under(emitter: Shape, integrator: IntegratorKind, samples: u32, area_lights: bool) -> f64 {
    let prims = vec![
        Primitive { shape: emitter, material: MaterialId(0) },
        Primitive { shape: Shape::Plane(Plane::new(Vec3::Y, 0.0)), material: MaterialId(1) },
    ];
    let floor = Material::Diffuse { albedo: TextureId(3), normal_map: None };
    let mut tex = textures(Rgb::ZERO);
    tex.push(Texture::Constant(Rgb::splat(FLOOR)));
    let s = scene(prims, vec![glowing(true), floor], tex, Vec::new());
    let camera = CameraDesc {
        position: Vec3::new(0.0, 0.8, 0.6),
        look_at: Vec3::ZERO,
        fov: 1.0,
        ..CameraDesc::default()
    };
    let mut settings = settings(16, 16, integrator, samples);
    settings.max_depth = 1;
    settings.area_lights = area_lights;
    settings.seed = 7;
    let film = shoot(&s, &camera, &settings);
    film.pixels.iter().map(|p| f64::from(p.x)).sum::<f64>() / film.pixels.len() as f64
}

fn emitter_quad() -> Shape {
    // Edges x then z: the front is x cross z = -y, toward the floor.
    Shape::Quad(Quad::new(Vec3::new(-1.0, 1.0, -1.0), Vec3::X * 2.0, Vec3::Z * 2.0).unwrap())
}

/// The same rectangle as a two-triangle mesh: meshes are not sampled as area lights, so
/// the path tracer finds it by BSDF sampling alone.
fn emitter_mesh() -> Shape {
    let positions = vec![
        Vec3::new(-1.0, 1.0, -1.0),
        Vec3::new(1.0, 1.0, -1.0),
        Vec3::new(1.0, 1.0, 1.0),
        Vec3::new(-1.0, 1.0, 1.0),
    ];
    let uvs =
        vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0)];
    let c = |i: u32| Corner { v: i, t: i, n: NONE };
    let obj = ObjMesh {
        positions,
        uvs,
        triangles: vec![[c(0), c(1), c(2)], [c(0), c(2), c(3)]],
        ..ObjMesh::default()
    };
    Shape::Mesh(Arc::new(Mesh::from_obj(&obj, &MeshTransform::IDENTITY)))
}

/// The floor's radiance at the origin below the glowing half: `albedo * L * F`, `F` the
/// form factor of the rectangle x in [-1, 0], z in [-1, 1] at height 1, which is two
/// 1 x 1 rectangles with a corner above the origin.
fn expected_floor() -> f64 {
    let f = 2.0 * corner_form_factor(1.0, 1.0, 1.0);
    let corners = [[-1.0, 1.0, -1.0], [0.0, 1.0, -1.0], [0.0, 1.0, 1.0], [-1.0, 1.0, 1.0]];
    let lambert = polygon_form_factor([0.0; 3], [0.0, 1.0, 0.0], &corners);
    assert!((f - lambert).abs() < 1e-12, "{f} vs {lambert}");
    f64::from(FLOOR) * f64::from(GLOW.x) * f
}

/// Under a half-glowing emitter the floor receives the irradiance of the glowing half
/// alone, by each estimator: the path tracer's light samples and BSDF samples weighed by
/// MIS, BSDF sampling only (the emitter as a mesh) and light sampling only (Whitted's
/// area lights). The tolerances are about four standard deviations of each estimate
/// (16 x 16 pixels x the samples; BSDF sampling finds the half with probability `F`).
#[test]
fn the_floor_under_a_half_glowing_emitter_gets_the_form_factor_of_its_glowing_half() {
    let want = expected_floor();
    let mis = floor_under(emitter_quad(), IntegratorKind::Path, 64, false);
    let bsdf_only = floor_under(emitter_mesh(), IntegratorKind::Path, 128, false);
    let light_only = floor_under(emitter_quad(), IntegratorKind::Whitted, 64, true);
    for (name, got, tol) in
        [("mis", mis, 0.03), ("bsdf", bsdf_only, 0.04), ("light", light_only, 0.03)]
    {
        assert!((got - want).abs() < tol * want, "{name}: {got} vs {want}");
    }
    // Whitted without area lights does not light the floor by the emitter at all.
    assert_eq!(floor_under(emitter_quad(), IntegratorKind::Whitted, 1, false), 0.0);
}

/// An area light reads the texel where its sample lands: from right below the glowing
/// half it sees `GLOW` or black, by the sampled point's u, on a quad and on a triangle.
#[test]
fn area_light_samples_read_the_texture_at_their_point() {
    let tri = Shape::Triangle(
        crate::geometry::Triangle::new([
            Vec3::new(-1.0, 1.0, -1.0),
            Vec3::new(1.0, 1.0, -1.0),
            Vec3::new(-1.0, 1.0, 1.0),
        ])
        .unwrap(),
    );
    for shape in [emitter_quad(), tri] {
        let prims = vec![Primitive { shape: shape.clone(), material: MaterialId(0) }];
        let s = scene(prims, vec![glowing(true)], textures(Rgb::ONE), Vec::new());
        let mut rng = crate::test_rng::Rng(5);
        let (mut glowing_seen, mut dark_seen) = (0, 0);
        for _ in 0..2000 {
            let u = Vec2::new(rng.next(), rng.next());
            let Some(ls) = s.lights[0].sample_li(Vec3::ZERO, u) else { continue };
            let p = ls.wi * ls.distance;
            // u of the point: x from -1 to 1 on both shapes (the triangle's u is the
            // barycentric of its vertex at x = 1, which is (x + 1) / 2 there too).
            let u_of_point = (p.x + 1.0) / 2.0;
            if (u_of_point - 0.5).abs() < 1e-3 {
                continue;
            }
            let want = if u_of_point < 0.5 { GLOW } else { Rgb::ZERO };
            assert!(close(ls.li, want, 0.0), "{shape:?} at {p}: {} vs {want}", ls.li);
            if u_of_point < 0.5 { glowing_seen += 1 } else { dark_seen += 1 }
        }
        assert!(glowing_seen > 500 && dark_seen > 500, "{glowing_seen} {dark_seen}");
    }
}

/// Whitted reads a fully transmissive glTF texel (metallic 0) as its reflection per light
/// (here no lights) plus the smooth refraction weighted `(1 - Fs) base`: a quad in front
/// of a uniform background shows `base (1 - 0.04) background` (Schlick's `Fs` is `f0` =
/// 0.04 at normal incidence and within 1e-6 of it over this 40 degree view). Half the
/// transmission halves it; emission adds on top.
#[test]
fn whitted_follows_the_smooth_refraction_of_a_transmissive_texel() {
    let base = Rgb::new(0.5, 0.6, 0.7);
    let background = Rgb::new(1.0, 2.0, 4.0);
    let render_with = |t: f32, glows: bool| {
        let mut tex = textures(base);
        tex.push(Texture::Constant(Rgb::splat(t)));
        let material = match glowing(glows) {
            Material::GltfPbr {
                base_color, metallic_roughness, ior, normal_map, emission, ..
            } => Material::GltfPbr {
                base_color,
                metallic_roughness,
                ior,
                normal_map,
                emission,
                transmission: Some(TextureId(3)),
            },
            m => m,
        };
        let prims = vec![Primitive { shape: facing_quad(), material: MaterialId(0) }];
        let mut s = scene(prims, vec![material], tex, Vec::new());
        s.background_color = background;
        shoot(&s, &facing_camera(), &settings(8, 8, IntegratorKind::Whitted, 1))
    };
    let (full, half, glowing_full) =
        (render_with(1.0, false), render_with(0.5, false), render_with(1.0, true));
    for y in 0..8 {
        for x in 0..8 {
            let want = base * background * 0.96;
            assert!(
                close(full.pixel(x, y), want, 1e-5),
                "({x}, {y}): {} vs {want}",
                full.pixel(x, y)
            );
            assert!(close(half.pixel(x, y), want * 0.5, 1e-5), "({x}, {y}): {}", half.pixel(x, y));
            let glow = if x < 4 { GLOW } else { Rgb::ZERO };
            assert!(close(glowing_full.pixel(x, y), want + glow, 1e-5), "({x}, {y})");
        }
    }
}

/// The path tracer carries a transmissive glTF texel's refracted samples through the
/// surface: a white, fully transmissive quad (roughness 0.5) seen head-on in front of a
/// uniform background returns the background times the lobe's directional albedo at
/// normal incidence (reflection and refraction alike escape to it), the albedo computed
/// here by quadrature of `f |cos|` over the sphere.
#[test]
fn the_path_tracer_refracts_through_a_transmissive_texel() {
    let background = Rgb::splat(2.0);
    let mut tex = textures(Rgb::ONE);
    tex.push(Texture::Constant(Rgb::splat(1.0)));
    let material = Material::GltfPbr {
        base_color: TextureId(2),
        metallic_roughness: TextureId(1),
        ior: 1.5,
        normal_map: None,
        emission: None,
        transmission: Some(TextureId(3)),
    };
    let prims = vec![Primitive { shape: facing_quad(), material: MaterialId(0) }];
    let mut s = scene(prims, vec![material.clone()], tex.clone(), Vec::new());
    s.background_color = background;
    let camera = CameraDesc { fov: 1.0, ..CameraDesc::default() };
    let mut settings = settings(8, 8, IntegratorKind::Path, 64);
    settings.max_depth = 2;
    let film = shoot(&s, &camera, &settings);
    let got = film.pixels.iter().map(|p| f64::from(p.x)).sum::<f64>() / 64.0;
    // The lobe seen along the camera's axis: wo = +z in the quad's frame.
    let frame = crate::math::Frame::from_z(Vec3::Z);
    let tc = crate::texture::TexCoord::default();
    let bsdf = material.bsdf(&tex, frame, &tc, true).unwrap();
    let (nt, np) = (3000, 90);
    let (dt, dp) = (std::f64::consts::PI / nt as f64, 2.0 * std::f64::consts::PI / np as f64);
    let mut albedo = 0.0;
    for i in 0..nt {
        let (st, ct) = ((i as f64 + 0.5) * dt).sin_cos();
        for j in 0..np {
            let phi = (j as f64 + 0.5) * dp;
            let wi = Vec3::new((st * phi.cos()) as f32, (st * phi.sin()) as f32, ct as f32);
            albedo += f64::from(bsdf.eval(Vec3::Z, wi).x) * ct.abs() * st * dt * dp;
        }
    }
    let want = albedo * f64::from(background.x);
    assert!(albedo > 0.8 && albedo <= 1.0, "{albedo}");
    assert!((got - want).abs() < 0.01 * want, "{got} vs {want}");
}
