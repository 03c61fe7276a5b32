//! The ray tree of one pixel, as the viewer's inspector shows it.

mod common;

use common::*;
use glint::desc::*;
use glint::integrator::{Integrator, Whitted};
use glint::math::Rgb;
use glint::ray_log::{RayKind, RayLog};

#[test]
fn a_mirror_pixel_logs_camera_shadow_and_reflected_rays_with_their_hits() {
    // Camera at the origin looking at a mirror plane at z = -4 facing +z, a diffuse sphere
    // behind the camera at z = +3 that the mirror shows, two lights.
    let b = Builder::new(3, 3)
        .camera(v(0.0, 0.0, 0.0), v(0.0, 0.0, -1.0), v(0.0, 1.0, 0.0), 10.0)
        .material("m", MaterialKind::Mirror { reflectance: ColorDesc::Rgb(Rgb::ONE) })
        .diffuse("d", Rgb::ONE)
        .object(ShapeDesc::Plane { normal: v(0.0, 0.0, 1.0), offset: 4.0 }, "m")
        .object(ShapeDesc::Sphere { center: v(0.0, 0.0, 3.0), radius: 1.0 }, "d")
        .light(LightDesc::Point { position: v(0.0, 0.0, 1.0), intensity: Rgb::splat(10.0) })
        .object(ShapeDesc::Sphere { center: v(1.0, 0.0, 0.0), radius: 0.3 }, "d")
        .light(LightDesc::Point { position: v(2.0, 0.0, -2.0), intensity: Rgb::splat(10.0) });
    let scene = glint::Scene::build(&b.desc).unwrap();
    let (cam, settings) = (glint::Camera::of(&b.desc), &b.desc.render);
    let ray = cam.ray(1.5, 1.5, Default::default());
    let mut log = RayLog::default();
    let logged = Whitted.radiance_logged(&scene, &cam, settings, &ray, &mut log);

    let kinds: Vec<RayKind> = log.segments.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [RayKind::Camera, RayKind::Reflected, RayKind::Shadow, RayKind::Shadow]);
    let [camera, reflected, lit, blocked] = &log.segments[..] else { unreachable!() };
    assert!((camera.t - 4.0).abs() < 1e-5);
    assert_eq!(camera.hit.unwrap().prim, glint::ids::PrimId(0));
    assert_eq!(reflected.parent, Some(0));
    // From the mirror at z = -4 to the sphere's near side at z = 2.
    assert!((reflected.t - 6.0).abs() < 1e-4);
    assert_eq!(reflected.hit.unwrap().prim, glint::ids::PrimId(1));
    assert!((reflected.hit.unwrap().n - v(0.0, 0.0, -1.0)).length() < 1e-5);
    // The light at z = 1 is in plain view of the sphere's front; the ray to the light at
    // (2, 0, -2) passes through the small sphere at (1, 0, 0).
    assert_eq!(lit.light, Some(0));
    assert!(!lit.blocked());
    assert!((lit.t - 1.0).abs() < 1e-4);
    assert_eq!(blocked.parent, Some(1));
    assert_eq!(blocked.light, Some(1));
    assert!(blocked.blocked());
    assert_eq!(blocked.hit.unwrap().prim, glint::ids::PrimId(2));
    // Logging does not change the answer.
    let mut counters = Default::default();
    let mut rng = glint::sampling::SampleStream::new(0, (1, 1), 0);
    assert_eq!(logged, Whitted.radiance(&scene, &cam, settings, &ray, &mut rng, &mut counters));
}

#[test]
fn path_mode_logs_the_path_vertices_and_their_shadow_rays() {
    // A Lambert floor under a point light, a mirror wall behind: the path tracer's camera
    // ray, a shadow ray from each diffuse vertex, and the rays that continue the path,
    // each spawned from the vertex before it.
    let mut b = Builder::new(1, 1)
        .camera(v(0.0, 1.0, 2.0), v(0.0, 0.0, 0.0), v(0.0, 1.0, 0.0), 10.0)
        .diffuse("d", Rgb::splat(0.9))
        .object(ShapeDesc::Plane { normal: v(0.0, 1.0, 0.0), offset: 0.0 }, "d")
        .light(LightDesc::Point { position: v(0.0, 2.0, 0.0), intensity: Rgb::splat(4.0) });
    b.desc.render.integrator = IntegratorKind::Path;
    b.desc.render.max_depth = 3;
    let scene = glint::Scene::build(&b.desc).unwrap();
    let (camera, settings) = (glint::Camera::of(&b.desc), &b.desc.render);
    let ray = camera.ray(0.5, 0.5, Default::default());
    let mut log = RayLog::default();
    let mut rng = glint::sampling::SampleStream::new(1, (0, 0), 0);
    let logged =
        glint::integrator::radiance_observed(&scene, &camera, settings, &ray, &mut rng, &mut log);
    let s = &log.segments;
    assert_eq!(s[0].kind, RayKind::Camera);
    let hit = s[0].hit.expect("the camera ray meets the floor");
    // The shadow ray from the first vertex goes to the light, unblocked.
    assert_eq!((s[1].kind, s[1].parent, s[1].light), (RayKind::Shadow, Some(0), Some(0)));
    assert!(!s[1].blocked() && (s[1].origin - hit.p).length() < 1e-3);
    // The path goes on from the vertex (a floor alone: the bounce escapes upward).
    assert_eq!((s[2].kind, s[2].parent), (RayKind::Reflected, Some(0)));
    assert!(s[2].hit.is_none() && s[2].t.is_infinite() && s[2].dir.y > 0.0);
    assert_eq!(s.len(), 3);
    // Logging does not change the estimate: the render's own sample gives the same.
    let mut rng = glint::sampling::SampleStream::new(1, (0, 0), 0);
    let mut counters = Default::default();
    let plain = glint::integrator::PathTracer.radiance(
        &scene,
        &camera,
        settings,
        &ray,
        &mut rng,
        &mut counters,
    );
    assert_eq!(logged, plain);
    assert!(logged.x > 0.0);
}
