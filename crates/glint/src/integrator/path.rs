//! Unbiased path tracing. At each diffuse or phong hit: next-event estimation toward every
//! point, spot and directional light and one sample of every emitter, then one BRDF
//! sample to continue; emitters found by BRDF sampling and by light sampling are weighted
//! by the power heuristic (Veach's multiple importance sampling). Mirrors and glass
//! scatter deterministically / by Fresnel choice. The sky (or the background) lights the
//! scene, found by BRDF sampling. Russian roulette after three events keeps long paths cheap without
//! bias.

use super::direct::{Receiver, delta_light, emitter_light};
use super::{Counters, Integrator};
use crate::emitter;
use crate::material::{Material, brdf_pdf, fresnel_dielectric, reflect, refract, sample_brdf};
use crate::math::{Ray, Rgb, Vec3};
use crate::sampling::SampleStream;
use crate::scene::{Leaving, Scene};
use crate::texture::Cone;

/// The path tracer. Stateless.
#[derive(Clone, Copy, Debug, Default)]
pub struct PathTracer;

/// Scattering events before Russian roulette may end a path.
const ROULETTE_AFTER: u32 = 3;

#[inline]
fn power_heuristic(a: f32, b: f32) -> f32 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 > 0.0 { a2 / (a2 + b2) } else { 0.0 }
}

/// How the path arrived at its current vertex: what MIS needs to weigh an emitter it hits.
#[derive(Clone, Copy)]
enum Arrival {
    /// From the camera or a mirror/glass bounce: no light sample could have found the hit.
    Specular,
    /// From a BRDF sample at `p` with solid-angle density `pdf`.
    Brdf { p: Vec3, pdf: f32 },
}

impl Integrator for PathTracer {
    fn radiance(
        &self,
        scene: &Scene,
        camera_ray: &Ray,
        rng: &mut SampleStream,
        counters: &mut Counters,
    ) -> Rgb {
        let mut l = Rgb::ZERO;
        let mut throughput = Rgb::ONE;
        let mut ray = *camera_ray;
        let mut from = Leaving::NOTHING;
        let mut medium: Option<Rgb> = None;
        let mut arrival = Arrival::Specular;
        // The ray cone, for texture filtering: carried on from every hit with its spread.
        let mut cone = Cone::camera(&scene.camera);
        let max_depth = scene.settings.max_depth;
        for events in 0..=max_depth {
            counters.rays += 1;
            let Some(hit) = scene.intersect(&ray, f32::INFINITY, from) else {
                l += throughput * scene.background(ray.d);
                break;
            };
            let it = scene.interaction(&ray, hit);
            if let Some(sigma) = medium {
                throughput *= (-sigma * it.hit.t).exp();
            }
            let prim = &scene.primitives[it.prim as usize];
            let material = &scene.materials[prim.material as usize];
            let wo = -ray.d;
            let ng = it.surface.ng;
            let front = ng.dot(wo) > 0.0;
            let n = if front { ng } else { -ng };

            if let Material::Emissive { radiance, two_sided } = material {
                if front || *two_sided {
                    let weight = match arrival {
                        Arrival::Brdf { p, pdf } if emitter::is_sampleable(&prim.shape) => {
                            power_heuristic(pdf, emitter::pdf(&prim.shape, p, it.surface.p, ng))
                        }
                        _ => 1.0,
                    };
                    l += throughput * *radiance * weight;
                }
                break;
            }
            if events == max_depth {
                break;
            }
            let tc = scene.tex_coord(&it, ray.d, cone);
            cone = cone.continued(it.hit.t);
            match material {
                Material::Emissive { .. } => unreachable!("handled above"),
                // ISSUE-10 SEAM (1.1): a rough metal takes the same route as diffuse and phong
                // (light sampling, then one BRDF sample by visible normals).
                Material::Diffuse { albedo: tex }
                | Material::Phong { albedo: tex, .. }
                | Material::Metal { reflectance: tex, .. } => {
                    let albedo = tex.eval_at(&tc);
                    let n = scene.shading_normal(&it, &tc, n, wo);
                    let at = Receiver { it: &it, material, albedo, n, wo };
                    for light in &scene.lights {
                        if let Some(c) = delta_light(scene, light, &at) {
                            counters.rays += 1;
                            if !scene.occluded(&c.shadow, c.t_max, c.from) {
                                l += throughput * c.contribution(&at);
                            }
                        }
                    }
                    for &e in &scene.emitters {
                        let u = rng.next2();
                        if let Some(c) = emitter_light(scene, e, &at, u) {
                            counters.rays += 1;
                            if !scene.occluded(&c.shadow, c.t_max, c.from) {
                                let w =
                                    power_heuristic(c.pdf, brdf_pdf(material, albedo, n, wo, c.wi));
                                l += throughput * c.contribution(&at) * w;
                            }
                        }
                    }
                    let Some(s) = sample_brdf(material, albedo, n, wo, rng.next2()) else { break };
                    throughput *= s.f * (n.dot(s.wi) / s.pdf);
                    arrival = Arrival::Brdf { p: it.surface.p, pdf: s.pdf };
                    (ray, from) = scene.spawn(&it, s.wi);
                }
                Material::Mirror { reflectance } => {
                    throughput *= reflectance.eval_at(&tc);
                    arrival = Arrival::Specular;
                    let dir = super::whitted::mirror_direction(scene, &it, &tc, n, wo);
                    (ray, from) = scene.spawn(&it, dir);
                }
                Material::Dielectric { ior, absorption } => {
                    let eta = if front { *ior } else { 1.0 / *ior };
                    let f = fresnel_dielectric(wo.dot(n), eta);
                    // Choosing by F makes the weight F / F = 1 either way.
                    let dir = match refract(wo, n, eta) {
                        Some(t) if rng.uniform() >= f => {
                            medium = if front { Some(*absorption) } else { None };
                            t
                        }
                        _ => reflect(wo, n),
                    };
                    arrival = Arrival::Specular;
                    (ray, from) = scene.spawn(&it, dir);
                }
                Material::RoughDielectric { lobe } => {
                    let (ray_next, pdf) = match rough_dielectric_vertex(
                        scene, &it, lobe, wo, rng, counters, throughput, &mut l,
                    ) {
                        Some(next) => next,
                        None => break,
                    };
                    throughput *= ray_next.2;
                    arrival = Arrival::Brdf { p: it.surface.p, pdf };
                    (ray, from) = (ray_next.0, ray_next.1);
                    // No absorption in a rough dielectric, and nesting is not supported.
                    medium = None;
                }
            }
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
}

/// ISSUE-10 SEAM (1.1): one vertex on a rough dielectric. Next-event estimation toward
/// every delta light and one sample of every emitter on both sides of the interface
/// (the BSDF transmits), weighted against BSDF sampling by the power heuristic, then one
/// BSDF sample by visible normals. Adds the light to `l` (times `throughput`) and returns
/// the continuing ray, its throughput factor and its density, or `None` when the sample is
/// lost. The restructuring's `Bsdf` lets the diffuse route do this for every lobe.
#[allow(clippy::too_many_arguments)]
fn rough_dielectric_vertex(
    scene: &Scene,
    it: &crate::scene::Interaction,
    lobe: &crate::material::RoughDielectricLobe,
    wo: Vec3,
    rng: &mut SampleStream,
    counters: &mut Counters,
    throughput: Rgb,
    l: &mut Rgb,
) -> Option<((Ray, Leaving, Rgb), f32)> {
    use crate::math::Frame;
    // The frame's z is the outward normal, so that the lobe knows inside from outside;
    // the interpolated normal where it agrees with the geometric one about the side of wo.
    let ng = it.surface.ng;
    let ns = it.surface.ns;
    let z = if ns.dot(wo) * ng.dot(wo) > 0.0 { ns } else { ng };
    let frame = Frame::from_z(z);
    let wo_l = frame.to_local(wo);
    let p = it.surface.p;
    for light in &scene.lights {
        let ls = light.sample(p);
        if ls.irradiance == Rgb::ZERO {
            continue;
        }
        let wi_l = frame.to_local(ls.wi);
        let f = lobe.eval(wo_l, wi_l);
        if f <= 0.0 {
            continue;
        }
        let (shadow, from) = scene.spawn(it, ls.wi);
        counters.rays += 1;
        if !scene.occluded(&shadow, ls.distance, from) {
            *l += throughput * ls.irradiance * (f * wi_l.z.abs());
        }
    }
    for &e in &scene.emitters {
        let u = rng.next2();
        let prim = &scene.primitives[e as usize];
        let Material::Emissive { radiance, two_sided } = scene.materials[prim.material as usize]
        else {
            continue;
        };
        let Some(s) = emitter::sample(&prim.shape, p, u) else { continue };
        if s.pdf <= 0.0 || !(two_sided || s.n.dot(s.wi) < 0.0) {
            continue;
        }
        let wi_l = frame.to_local(s.wi);
        let f = lobe.eval(wo_l, wi_l);
        if f <= 0.0 {
            continue;
        }
        let (shadow, from) = scene.spawn(it, s.wi);
        counters.rays += 1;
        if !scene.occluded(&shadow, s.distance * (1.0 - 1e-4), from) {
            let w = power_heuristic(s.pdf, lobe.pdf(wo_l, wi_l));
            *l += throughput * radiance * (f * wi_l.z.abs() / s.pdf * w);
        }
    }
    let u = rng.next2();
    let s = lobe.sample(wo_l, u, rng.uniform())?;
    let wi = frame.to_world(s.wi);
    // A direction the shading frame allows but the geometric surface does not (a
    // reflection that would go under the triangle, say) is lost rather than leaked.
    if (wi.dot(ng) > 0.0) != (s.wi.z > 0.0) {
        return None;
    }
    let (ray, from) = scene.spawn(it, wi);
    Some(((ray, from, Rgb::splat(s.weight)), s.pdf))
}
