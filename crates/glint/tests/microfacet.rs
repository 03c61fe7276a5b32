//! The GGX materials of scene format 1.1 in whole renders, against values computed here
//! from the formulas of `docs/scene-format.md` (never from the renderer's own functions).

mod common;

use common::*;
use glint::desc::*;
use glint::math::Rgb;
use std::f64::consts::PI;

/// GGX `D(h)` at `cos(h)`, and Smith's `G1` at `cos(v)`: the format's definitions.
fn d(cos_h: f64, alpha: f64) -> f64 {
    let a2 = alpha * alpha;
    let k = cos_h * cos_h * (a2 - 1.0) + 1.0;
    a2 / (PI * k * k)
}
fn g1(cos_v: f64, alpha: f64) -> f64 {
    let tan2 = (1.0 - cos_v * cos_v) / (cos_v * cos_v);
    2.0 / (1.0 + (1.0 + alpha * alpha * tan2).sqrt())
}
/// Unpolarised Fresnel reflectance from vacuum into `n` at incidence cosine `c`.
fn fresnel(c: f64, n: f64) -> f64 {
    let g = (n * n - 1.0 + c * c).sqrt();
    let a = (g - c) / (g + c);
    let b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
    0.5 * a * a * (1.0 + b * b)
}

/// A plane y = 0 of material `kind` seen straight down through the centre pixel, lit by
/// a directional light `theta` degrees from the zenith with irradiance `e`.
fn lit_plane(kind: MaterialKind, theta: f64, e: f32, integrator: IntegratorKind) -> Rgb {
    let t = theta.to_radians();
    let mut b = Builder::new(3, 3)
        .camera(v(0.0, 1.0, 0.0), v(0.0, 0.0, 0.0), v(0.0, 0.0, -1.0), 30.0)
        .material("m", kind)
        .object(ShapeDesc::Plane { normal: v(0.0, 1.0, 0.0), offset: 0.0 }, "m")
        .light(LightDesc::Directional {
            direction: v(t.sin() as f32, -t.cos() as f32, 0.0),
            irradiance: Rgb::splat(e),
        });
    b.desc.render.integrator = integrator;
    b.desc.render.max_depth = 1;
    b.render().pixel(1, 1)
}

/// `f cos E` of the metal and of the reflection of the rough dielectric, seen along the
/// normal: wo = n, wi at theta, h halfway.
fn expected_reflection(theta: f64, roughness: f64, fresnel_ior: Option<f64>) -> f64 {
    let alpha = roughness * roughness;
    let t = theta.to_radians();
    let cos_h = (t / 2.0).cos();
    let f = fresnel_ior.map_or(1.0, |n| fresnel(cos_h, n));
    f * d(cos_h, alpha) * g1(1.0, alpha) * g1(t.cos(), alpha) / (4.0 * t.cos())
}

#[test]
fn whitted_and_path_evaluate_a_rough_metal_per_light() {
    let (theta, e, roughness) = (50.0, 3.0f32, 0.6f32);
    let kind =
        MaterialKind::Metal { reflectance: ColorDesc::Rgb(Rgb::new(1.0, 0.5, 0.25)), roughness };
    let expected =
        expected_reflection(theta, roughness as f64, None) * e as f64 * theta.to_radians().cos();
    for integrator in [IntegratorKind::Whitted, IntegratorKind::Path] {
        let p = lit_plane(kind.clone(), theta, e, integrator);
        assert_rel(p.x, expected as f32, 1e-3);
        assert_rel(p.y, 0.5 * expected as f32, 1e-3);
        assert_rel(p.z, 0.25 * expected as f32, 1e-3);
    }
}

#[test]
fn path_tracer_lights_a_rough_dielectric_by_its_reflection_with_exact_fresnel() {
    // Light from above reaches the camera only by reflection (the plane is one interface;
    // what is transmitted goes below it and the background is black).
    let (theta, e, roughness, ior) = (30.0, 2.0f32, 0.5f32, 1.5f32);
    let kind = MaterialKind::RoughDielectric { ior, roughness };
    let expected = expected_reflection(theta, roughness as f64, Some(ior as f64))
        * e as f64
        * theta.to_radians().cos();
    let p = lit_plane(kind.clone(), theta, e, IntegratorKind::Path);
    assert_rel(p.x, expected as f32, 1e-3);
    // Whitted renders it as the smooth dielectric: a directional light is then invisible.
    assert_eq!(lit_plane(kind, theta, e, IntegratorKind::Whitted), Rgb::ZERO);
}

/// A sphere of `kind` in a uniform white environment, path traced: the mean of the
/// pixels well inside its outline. A lossless material would give exactly 1.
fn furnace(kind: MaterialKind) -> f32 {
    let mut b = Builder::new(16, 16)
        .camera(v(0.0, 0.0, 4.0), v(0.0, 0.0, 0.0), v(0.0, 1.0, 0.0), 30.0)
        .material("m", kind)
        .object(ShapeDesc::Sphere { center: v(0.0, 0.0, 0.0), radius: 1.0 }, "m");
    b.desc.render.integrator = IntegratorKind::Path;
    b.desc.render.background = Rgb::ONE;
    b.desc.render.samples = 64;
    b.desc.render.max_depth = 64;
    let film = b.render();
    let mut sum = 0.0;
    let mut n = 0;
    for y in 5..11 {
        for x in 5..11 {
            sum += film.pixel(x, y).x;
            n += 1;
        }
    }
    sum / n as f32
}

#[test]
fn white_furnace_metal_and_rough_glass() {
    // Single scattering at alpha = 0.09 loses under 3% (see the lobe's own furnace test,
    // which integrates the closed form); nothing may exceed 1 beyond the noise.
    let metal =
        furnace(MaterialKind::Metal { reflectance: ColorDesc::Rgb(Rgb::ONE), roughness: 0.3 });
    assert!(metal > 0.95 && metal < 1.01, "{metal}");
    let glass = furnace(MaterialKind::RoughDielectric { ior: 1.5, roughness: 0.3 });
    assert!(glass > 0.93 && glass < 1.02, "{glass}");
    // A rougher metal loses visibly more, and still no energy appears.
    let rough =
        furnace(MaterialKind::Metal { reflectance: ColorDesc::Rgb(Rgb::ONE), roughness: 1.0 });
    assert!(rough < metal - 0.05 && rough > 0.2, "{rough}");
}

#[test]
fn roughness_zero_renders_as_the_mirror_and_the_dielectric() {
    let scene = |kind: MaterialKind| {
        let mut b = Builder::new(24, 24)
            .camera(v(0.0, 1.0, 4.0), v(0.0, 0.0, 0.0), v(0.0, 1.0, 0.0), 40.0)
            .material("m", kind)
            .diffuse("floor", Rgb::splat(0.5))
            .object(ShapeDesc::Sphere { center: v(0.0, 0.0, 0.0), radius: 1.0 }, "m")
            .object(ShapeDesc::Plane { normal: v(0.0, 1.0, 0.0), offset: 1.0 }, "floor")
            .light(LightDesc::Point { position: v(2.0, 4.0, 3.0), intensity: Rgb::splat(20.0) });
        b.desc.render.background = Rgb::new(0.2, 0.3, 0.5);
        b.render()
    };
    let white = ColorDesc::Rgb(Rgb::ONE);
    let a = scene(MaterialKind::Metal { reflectance: white.clone(), roughness: 0.0 });
    let b = scene(MaterialKind::Mirror { reflectance: white });
    assert_eq!(a.pixels, b.pixels);
    let a = scene(MaterialKind::RoughDielectric { ior: 1.5, roughness: 0.0 });
    let b = scene(MaterialKind::Dielectric { ior: 1.5, absorption: Rgb::ZERO });
    assert_eq!(a.pixels, b.pixels);
}
