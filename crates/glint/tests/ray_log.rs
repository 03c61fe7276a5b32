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
    let ray = scene.camera.ray(1.5, 1.5, Default::default());
    let mut log = RayLog::default();
    let logged = Whitted.radiance_logged(&scene, &ray, &mut log);

    let kinds: Vec<RayKind> = log.segments.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [RayKind::Camera, RayKind::Reflected, RayKind::Shadow, RayKind::Shadow]);
    let [camera, reflected, lit, blocked] = &log.segments[..] else { unreachable!() };
    assert!((camera.t - 4.0).abs() < 1e-5);
    assert_eq!(camera.hit.unwrap().prim, 0);
    assert_eq!(reflected.parent, Some(0));
    // From the mirror at z = -4 to the sphere's near side at z = 2.
    assert!((reflected.t - 6.0).abs() < 1e-4);
    assert_eq!(reflected.hit.unwrap().prim, 1);
    assert!((reflected.hit.unwrap().n - v(0.0, 0.0, -1.0)).length() < 1e-5);
    // The light at z = 1 is in plain view of the sphere's front; the ray to the light at
    // (2, 0, -2) passes through the small sphere at (1, 0, 0).
    assert_eq!(lit.light, Some(0));
    assert!(!lit.blocked());
    assert!((lit.t - 1.0).abs() < 1e-4);
    assert_eq!(blocked.parent, Some(1));
    assert_eq!(blocked.light, Some(1));
    assert!(blocked.blocked());
    assert_eq!(blocked.hit.unwrap().prim, 2);
    // Logging does not change the answer.
    let mut counters = Default::default();
    let mut rng = glint::sampling::SampleStream::new(0, (1, 1), 0);
    assert_eq!(logged, Whitted.radiance(&scene, &ray, &mut rng, &mut counters));
}
