//! Unbiased path tracing. At each hit: its emission (an emitter hit by a BSDF sample
//! weighted by MIS), then, with a smooth BSDF, one light sample of every light
//! (point, spot, directional, area and sky alike, through [`Light::sample_li`]), then one
//! BSDF sample to continue. Light found by light sampling and by BSDF sampling (an
//! emitter hit, the sky seen) is weighted by the power heuristic (Veach's multiple
//! importance sampling); delta lights and delta BSDFs (mirror, glass) take weight 1.
//! Without a `[sky]` the background is seen by escaping paths but is not a light. Russian
//! roulette after three events keeps long paths cheap without bias.

use super::direct::light_candidate;
use super::surface::Surface;
use super::{Counters, Integrator, log_shadow};
use crate::camera::Camera;
use crate::desc::RenderDesc;
use crate::light::Light;
use crate::math::{Ray, Rgb, Vec3};
use crate::ray_log::{NoLog, Observer, RayKind, RaySegment, SegmentHit};
use crate::sampling::SampleStream;
use crate::scene::{Leaving, Scene};
use crate::texture::Cone;
use glam::Vec2;

/// The path tracer. Stateless.
#[derive(Clone, Copy, Debug, Default)]
pub struct PathTracer;

/// Scattering events before Russian roulette may end a path.
const ROULETTE_AFTER: u32 = 3;

#[inline]
fn power_heuristic(a: f32, b: f32) -> f32 {
    // As a ratio of the two: squaring the densities themselves overflows for a tiny
    // emitter (radius 1e-10 has a pdf of 3e19, its square is infinite) and inf / inf
    // made half of such a scene's samples NaN.
    if a >= b {
        if a > 0.0 { 1.0 / (1.0 + (b / a) * (b / a)) } else { 0.0 }
    } else {
        let r = a / b;
        r * r / (1.0 + r * r)
    }
}

/// How the path arrived at its current vertex: what MIS needs to weigh light it finds.
#[derive(Clone, Copy)]
enum Arrival {
    /// From the camera or a delta bounce: no light sample could have found the hit.
    Specular,
    /// From a BSDF sample at `p` with solid-angle density `pdf`.
    Bsdf { p: Vec3, pdf: f32 },
}

impl Integrator for PathTracer {
    fn radiance(
        &self,
        scene: &Scene,
        camera: &Camera,
        settings: &RenderDesc,
        camera_ray: &Ray,
        rng: &mut SampleStream,
        counters: &mut Counters,
    ) -> Rgb {
        trace(scene, camera, settings, camera_ray, rng, counters, &mut NoLog)
    }
}

impl PathTracer {
    /// The radiance along `ray` with the given random numbers, every ray of the path
    /// (vertices and shadow rays) told to `log`.
    pub fn radiance_observed<O: Observer>(
        &self,
        scene: &Scene,
        camera: &Camera,
        settings: &RenderDesc,
        ray: &Ray,
        rng: &mut SampleStream,
        log: &mut O,
    ) -> Rgb {
        trace(scene, camera, settings, ray, rng, &mut Counters::default(), log)
    }
}

fn trace<O: Observer>(
    scene: &Scene,
    camera: &Camera,
    settings: &RenderDesc,
    camera_ray: &Ray,
    rng: &mut SampleStream,
    counters: &mut Counters,
    log: &mut O,
) -> Rgb {
    let mut l = Rgb::ZERO;
    let mut throughput = Rgb::ONE;
    let mut ray = *camera_ray;
    let mut from = Leaving::NOTHING;
    let mut medium: Option<Rgb> = None;
    let mut arrival = Arrival::Specular;
    let (mut kind, mut parent) = (RayKind::Camera, None);
    // The ray cone, for texture filtering: carried on from every hit with its spread.
    let mut cone = Cone::camera(camera);
    let max_depth = settings.max_depth;
    for events in 0..=max_depth {
        counters.rays += 1;
        let Some(hit) = scene.intersect(&ray, f32::INFINITY, from) else {
            if O::ENABLED {
                log.ray(RaySegment::new(kind, parent, &ray, f32::INFINITY, None));
            }
            let weight = match (arrival, scene.sky_light()) {
                (Arrival::Bsdf { pdf, .. }, Some(sky)) => power_heuristic(pdf, sky.pdf(ray.d)),
                _ => 1.0,
            };
            l += throughput * scene.background(ray.d) * weight;
            break;
        };
        let s = Surface::new(scene, &ray, hit, cone);
        let id = if O::ENABLED {
            let material = scene.primitives[s.it.prim.index()].material;
            let seg_hit = SegmentHit { prim: s.it.prim, material, p: s.it.surface.p, n: s.ng };
            Some(log.ray(RaySegment::new(kind, parent, &ray, s.it.hit.t, Some(seg_hit))))
        } else {
            None
        };
        if let Some(sigma) = medium {
            throughput *= (-sigma * s.it.hit.t).exp();
        }
        let material = s.material(scene);
        // Emission at the hit; a surface that also scatters (a glowing glTF material) goes
        // on to its BSDF below, an `emissive` (no BSDF) ends the path there.
        if let Some(le) = material.emission(&scene.textures, &s.tc, s.front) {
            let shape = &scene.primitives[s.it.prim.index()].shape;
            let weight = match arrival {
                Arrival::Bsdf { p, pdf } if shape.is_sampleable() => {
                    power_heuristic(pdf, shape.pdf(p, s.it.surface.p, s.it.surface.ng))
                }
                _ => 1.0,
            };
            l += throughput * le * weight;
        }
        if events == max_depth {
            break;
        }
        cone = cone.continued(s.it.hit.t);
        let Some(bsdf) = s.bsdf(scene) else { break };
        if !bsdf.is_delta() {
            // One sample of every light; the sampled ones weighed against the BSDF's pdf.
            for (index, light) in scene.lights.iter().enumerate() {
                let u = if light.is_delta() { Vec2::ZERO } else { rng.next2() };
                let Some(c) = light_candidate(scene, light, &s, &bsdf, u) else { continue };
                counters.rays += 1;
                if O::ENABLED {
                    log_shadow(scene, log, &c.shadow, c.t_max, c.from, Some(index), id);
                }
                if !scene.occluded(&c.shadow, c.t_max, c.from) {
                    let weight = match light {
                        Light::Point { .. } | Light::Spot { .. } | Light::Directional { .. } => 1.0,
                        Light::Area { .. } | Light::Sky(_) => {
                            power_heuristic(c.sample.pdf, bsdf.pdf(s.wo, c.sample.wi))
                        }
                    };
                    l += throughput * c.contribution(&bsdf, &s) * weight;
                }
            }
        }
        let uc = rng.uniform();
        let Some(b) = bsdf.sample(s.wo, uc, rng.next2()) else { break };
        // A transmission the shading frame allows but the geometric surface does not (a
        // smooth normal near the silhouette) would leave on the near side: it is lost.
        if b.transmitted && b.wi.dot(s.ng) >= 0.0 {
            break;
        }
        throughput *= b.weight;
        arrival = if b.delta {
            Arrival::Specular
        } else {
            Arrival::Bsdf { p: s.it.surface.p, pdf: b.pdf }
        };
        if b.transmitted {
            // Entering through the front fills the path with the inside; leaving empties it.
            medium = if s.front { material.absorption_inside() } else { None };
        }
        kind = if b.transmitted { RayKind::Refracted } else { RayKind::Reflected };
        parent = id;
        (ray, from) = s.spawn(scene, s.guard_reflection(b.wi, b.transmitted));
        if events + 1 >= ROULETTE_AFTER {
            let survive = throughput.max_element().min(0.95);
            if survive <= 0.0 || rng.uniform() >= survive {
                break;
            }
            throughput /= survive;
        }
    }
    l
}
