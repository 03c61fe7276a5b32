//! Whitted ray tracing, exactly as `docs/scene-format.md` ("Whitted, exactly" and "Path
//! length") defines it: direct light from every light with one shadow ray each at diffuse
//! and phong hits, perfect mirror reflection, and dielectric reflection plus refraction
//! weighted by exact Fresnel, with Beer-Lambert absorption inside.

use super::{Counters, Integrator};
use crate::material::{Material, eval_brdf, fresnel_dielectric, reflect, refract};
use crate::math::{Ray, Rgb, Vec3};
use crate::sampling::SampleStream;
use crate::scene::{Interaction, Leaving, Scene};

/// The Whitted integrator. Stateless: everything it needs is in the scene.
#[derive(Clone, Copy, Debug, Default)]
pub struct Whitted;

impl Integrator for Whitted {
    fn radiance(&self, scene: &Scene, ray: &Ray, _rng: &mut SampleStream, counters: &mut Counters) -> Rgb {
        trace(scene, ray, Leaving::NOTHING, scene.settings.max_depth, None, counters)
    }
}

/// Radiance along `ray`. `budget` is the number of scattering events still allowed;
/// `medium` the absorption coefficient of the dielectric the ray travels inside, if any.
fn trace(
    scene: &Scene,
    ray: &Ray,
    from: Leaving,
    budget: u32,
    medium: Option<Rgb>,
    counters: &mut Counters,
) -> Rgb {
    counters.rays += 1;
    let Some(hit) = scene.intersect(ray, f32::INFINITY, from) else {
        // A ray inside a medium that finds no exit has leaked through rounding; it is
        // given the background unattenuated rather than an arbitrary black.
        return scene.settings.background;
    };
    let it = scene.interaction(ray, hit);
    let radiance = shade(scene, ray, &it, budget, medium, counters);
    match medium {
        // Directions are unit length, so t is the distance travelled in the medium.
        Some(sigma) if sigma != Rgb::ZERO => radiance * (-sigma * it.hit.t).exp(),
        _ => radiance,
    }
}

fn shade(
    scene: &Scene,
    ray: &Ray,
    it: &Interaction,
    budget: u32,
    medium: Option<Rgb>,
    counters: &mut Counters,
) -> Rgb {
    let prim = &scene.primitives[it.prim as usize];
    let material = &scene.materials[prim.material as usize];
    let wo = -ray.d;
    let ng = it.surface.ng;
    let front = ng.dot(wo) > 0.0;
    // Shading happens on the side the ray arrived from.
    let n = if front { ng } else { -ng };

    let uv = || prim.shape.uv(&it.surface, &it.hit);
    match material {
        Material::Emissive { radiance, two_sided } => {
            if front || *two_sided {
                *radiance
            } else {
                Rgb::ZERO
            }
        }
        _ if budget == 0 => Rgb::ZERO,
        Material::Diffuse { albedo } | Material::Phong { albedo, .. } => {
            let albedo = if albedo.needs_uv() { albedo.eval(uv()) } else { albedo.eval(Default::default()) };
            direct_light(scene, it, material, albedo, n, wo, counters) + albedo * scene.settings.ambient
        }
        Material::Mirror { reflectance } => {
            let r = if reflectance.needs_uv() { reflectance.eval(uv()) } else { reflectance.eval(Default::default()) };
            if r == Rgb::ZERO {
                return Rgb::ZERO;
            }
            let (ray, from) = scene.spawn(it, reflect(wo, n));
            r * trace(scene, &ray, from, budget - 1, medium, counters)
        }
        Material::Dielectric { ior, absorption } => {
            // Entering from the front (outside, vacuum) or leaving from the back.
            let eta = if front { *ior } else { 1.0 / *ior };
            let cos_i = wo.dot(n);
            let f = fresnel_dielectric(cos_i, eta);
            let mut l = Rgb::ZERO;
            if f > 0.0 {
                let (ray, from) = scene.spawn(it, reflect(wo, n));
                l += f * trace(scene, &ray, from, budget - 1, medium, counters);
            }
            if f < 1.0
                && let Some(t) = refract(wo, n, eta)
            {
                let inside = if front { Some(*absorption) } else { None };
                let (ray, from) = scene.spawn(it, t);
                l += (1.0 - f) * trace(scene, &ray, from, budget - 1, inside, counters);
            }
            l
        }
    }
}

/// The sum over lights of `BRDF * E * cos`, each light behind its own shadow ray.
fn direct_light(
    scene: &Scene,
    it: &Interaction,
    material: &Material,
    albedo: Rgb,
    n: Vec3,
    wo: Vec3,
    counters: &mut Counters,
) -> Rgb {
    let mut sum = Rgb::ZERO;
    for light in &scene.lights {
        let ls = light.sample(it.surface.p);
        let cos = n.dot(ls.wi);
        if cos <= 0.0 || ls.irradiance == Rgb::ZERO {
            continue;
        }
        let (shadow, from) = scene.spawn(it, ls.wi);
        counters.rays += 1;
        // The light is a point (or at infinity): nothing beyond it can block it.
        if scene.occluded(&shadow, ls.distance, from) {
            continue;
        }
        sum += eval_brdf(material, albedo, n, wo, ls.wi) * ls.irradiance * cos;
    }
    sum
}
