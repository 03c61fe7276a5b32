//! Whitted ray tracing, exactly as `docs/scene-format.md` ("Whitted, exactly" and "Path
//! length") defines it: direct light from every point, spot and directional light with
//! one shadow ray each at surfaces with a smooth BSDF, and every branch of a delta BSDF
//! (perfect mirror reflection; dielectric reflection plus refraction weighted by exact
//! Fresnel, with Beer-Lambert absorption inside). With `area_lights`, each area light also
//! lights smooth surfaces through one sampled point per sample (soft shadows that converge
//! as samples grow). The sky is seen, never sampled. A surface that emits and scatters
//! (a glowing glTF material) adds its emission to what its BSDF gives; a transmissive
//! glTF texel is lit per light and also followed along its smooth refraction
//! (`Bsdf::for_whitted`).
//!
//! The ray tree is walked depth first with an explicit stack instead of recursion, so a
//! deep tree (`--max-depth 10000` between two mirrors) needs heap, not thread stack. Each
//! hit with branches waits on the stack for its children's radiance, and sums them in the
//! order and with the arithmetic the recursive form had, so images are the same bit for
//! bit.

use super::direct::{Candidate, ShadowPacket, light_candidate, light_candidates};
use super::surface::Surface;
use super::{Counters, Integrator, log_shadow};
use crate::accel::MAX_PACKET_RAYS;
use crate::camera::Camera;
use crate::desc::RenderDesc;
use crate::light::Light;
use crate::material::Bsdf;
use crate::math::{Ray, Rgb};
use crate::ray_log::{NoLog, Observer, RayKind, RaySegment, SegmentHit};
use crate::sampling::SampleStream;
use crate::scene::{Leaving, PrimHit, Scene};
use crate::texture::Cone;
use glam::Vec2;
use smallvec::SmallVec;

/// The Whitted integrator. Stateless: everything it needs is in the scene, camera and
/// settings.
#[derive(Clone, Copy, Debug, Default)]
pub struct Whitted;

impl Integrator for Whitted {
    fn radiance(
        &self,
        scene: &Scene,
        camera: &Camera,
        settings: &RenderDesc,
        ray: &Ray,
        rng: &mut SampleStream,
        counters: &mut Counters,
    ) -> Rgb {
        Walk { scene, camera, settings, counters, log: &mut NoLog, rng }.radiance(ray)
    }
}

impl Whitted {
    /// The radiance along each of `rays` (camera rays of `camera`, at most
    /// [`MAX_PACKET_RAYS`]), each with its own random numbers `rngs[k]`, into `out[k]`:
    /// bit for bit what [`Integrator::radiance`] gives ray by ray. The camera rays are
    /// traced as one packet, and so are the shadow rays of each light from the smooth
    /// surfaces they hit; a ray that meets a mirror or glass walks its tree alone.
    #[allow(clippy::too_many_arguments)]
    pub fn radiance_packet(
        &self,
        scene: &Scene,
        camera: &Camera,
        settings: &RenderDesc,
        rays: &[Ray],
        rngs: &mut [SampleStream],
        counters: &mut Counters,
        out: &mut [Rgb],
    ) {
        let n = rays.len();
        assert!(n <= MAX_PACKET_RAYS, "at most {MAX_PACKET_RAYS} rays in a packet");
        assert!(rngs.len() == n && out.len() == n, "one stream and one result per ray");
        let mut hits = [None; MAX_PACKET_RAYS];
        scene.intersect_packet(rays, f32::INFINITY, Leaving::NOTHING, &mut hits[..n]);
        counters.rays += n as u64;
        // The smooth surfaces camera rays found, waiting for their direct light, and the
        // lane of each.
        let mut lit: SmallVec<[Surface; MAX_PACKET_RAYS]> = SmallVec::new();
        let mut bsdfs: SmallVec<[Bsdf; MAX_PACKET_RAYS]> = SmallVec::new();
        let mut lanes = [0u8; MAX_PACKET_RAYS];
        for k in 0..n {
            let mut walk =
                Walk { scene, camera, settings, counters, log: &mut NoLog, rng: &mut rngs[k] };
            let task = walk.camera_task(&rays[k]);
            let mut waits = false;
            let visit = walk.shade(&task, hits[k], |walk, s, bsdf, id, plain| {
                if !plain {
                    // It glows or refracts too: lit here, ray by ray, before what follows.
                    return walk.lit(s, bsdf, id);
                }
                lanes[lit.len()] = k as u8;
                lit.push(*s);
                bsdfs.push(*bsdf);
                waits = true;
                Rgb::ZERO
            });
            if !waits {
                out[k] = match visit {
                    Visit::Done(v) => v,
                    branches => walk.run(branches),
                };
            }
        }
        if lit.is_empty() {
            return;
        }
        // Direct light, light by light as `Walk::direct_light` sums it, each light's shadow
        // rays in one packet. Camera rays cross no medium, so nothing is attenuated.
        let mut sums = [Rgb::ZERO; MAX_PACKET_RAYS];
        let mut shadows = ShadowPacket::default();
        for light in &scene.lights {
            let Some(draws) = whitted_draws(light, settings.area_lights) else { continue };
            let u = |j: usize| if draws { rngs[lanes[j] as usize].next2() } else { Vec2::ZERO };
            light_candidates(scene, light, &lit, &bsdfs, u, &mut shadows);
            let blocked = shadows.occluded(scene);
            counters.rays += shadows.len() as u64;
            shadows.add_unblocked(&blocked, &lit, &bsdfs, &mut sums);
        }
        for (j, bsdf) in bsdfs.iter().enumerate() {
            out[lanes[j] as usize] = sums[j] + bsdf.diffuse_albedo() * settings.ambient;
        }
    }

    /// The radiance along `ray`, with every ray it casts recorded in `log` (the random
    /// numbers of pixel (0, 0), sample 0).
    pub fn radiance_logged<O: Observer>(
        &self,
        scene: &Scene,
        camera: &Camera,
        settings: &RenderDesc,
        ray: &Ray,
        log: &mut O,
    ) -> Rgb {
        let mut rng = SampleStream::new(settings.seed, (0, 0), 0);
        self.radiance_observed(scene, camera, settings, ray, &mut rng, log)
    }

    /// The radiance along `ray` with the given random numbers, every ray cast told to `log`.
    pub fn radiance_observed<O: Observer>(
        &self,
        scene: &Scene,
        camera: &Camera,
        settings: &RenderDesc,
        ray: &Ray,
        rng: &mut SampleStream,
        log: &mut O,
    ) -> Rgb {
        let mut counters = Counters::default();
        Walk { scene, camera, settings, counters: &mut counters, log, rng }.radiance(ray)
    }
}

/// Whether Whitted lights smooth surfaces with `light`, and if so whether each surface
/// draws two random numbers for it: `Some(false)` for a delta light (point, spot,
/// directional), `Some(true)` for an area light's sampled point when the scene asks for
/// area lights, `None` for the sky (seen, never sampled) and for area lights otherwise.
fn whitted_draws(light: &Light, area_lights: bool) -> Option<bool> {
    match light {
        Light::Point { .. } | Light::Spot { .. } | Light::Directional { .. } => Some(false),
        Light::Area { .. } => area_lights.then_some(true),
        Light::Sky(_) => None,
    }
}

/// A ray still to be traced: where it goes and what it carries.
#[derive(Clone, Copy)]
struct Trace {
    ray: Ray,
    from: Leaving,
    /// Scattering events still allowed.
    budget: u32,
    /// Absorption coefficient of the dielectric the ray travels inside, if any.
    medium: Option<Rgb>,
    kind: RayKind,
    /// The log index of the segment it was spawned from.
    parent: Option<usize>,
    /// The ray's footprint, for texture filtering.
    cone: Cone,
}

/// A hit waiting for the radiance of its branches.
struct Pending {
    /// The sum so far: `weight * radiance` of each branch traced.
    sum: Rgb,
    /// The weight of the branch being traced.
    weight: Rgb,
    /// The branch after it, with its weight.
    next: Option<(Trace, Rgb)>,
    /// Beer-Lambert attenuation of the segment that reached this hit, applied to the sum.
    attenuation: Option<Rgb>,
}

impl Pending {
    fn finish(&self) -> Rgb {
        attenuate(self.sum, self.attenuation)
    }
}

/// What one hit gives: its radiance, or branches to trace first. Returned once per hit
/// and taken apart at once, so the large variant is not boxed (that would allocate).
#[allow(clippy::large_enum_variant)]
enum Visit {
    Done(Rgb),
    Branches(Pending, Trace),
}

#[inline]
fn attenuate(l: Rgb, attenuation: Option<Rgb>) -> Rgb {
    match attenuation {
        Some(a) => l * a,
        None => l,
    }
}

/// What one sample's walk shares.
struct Walk<'a, O: Observer> {
    scene: &'a Scene,
    camera: &'a Camera,
    settings: &'a RenderDesc,
    counters: &'a mut Counters,
    log: &'a mut O,
    /// Only area lights draw random numbers.
    rng: &'a mut SampleStream,
}

impl<O: Observer> Walk<'_, O> {
    /// The task of a camera ray.
    fn camera_task(&self, ray: &Ray) -> Trace {
        Trace {
            ray: *ray,
            from: Leaving::NOTHING,
            budget: self.settings.max_depth,
            medium: None,
            kind: RayKind::Camera,
            parent: None,
            cone: Cone::camera(self.camera),
        }
    }

    fn radiance(&mut self, ray: &Ray) -> Rgb {
        let task = self.camera_task(ray);
        let first = self.visit(&task);
        self.run(first)
    }

    /// Walks the ray tree on from the first ray's visit to the radiance it carries.
    fn run(&mut self, mut visit: Visit) -> Rgb {
        // Eight levels inline: deeper trees (glass in glass, facing mirrors) spill to the heap.
        let mut stack: SmallVec<[Pending; 8]> = SmallVec::new();
        loop {
            let task = match visit {
                Visit::Branches(pending, first) => {
                    stack.push(pending);
                    first
                }
                // Hand the value up until a hit has a branch left to trace.
                Visit::Done(mut value) => loop {
                    let Some(top) = stack.last_mut() else { return value };
                    top.sum += top.weight * value;
                    if let Some((next, weight)) = top.next.take() {
                        top.weight = weight;
                        break next;
                    }
                    value = top.finish();
                    stack.pop();
                },
            };
            // One call site in the loop, so the visit is inlined once.
            visit = self.visit(&task);
        }
    }

    /// Traces one ray and shades its hit, or returns the branches the hit needs.
    #[inline]
    fn visit(&mut self, task: &Trace) -> Visit {
        self.counters.rays += 1;
        let hit = self.scene.intersect(&task.ray, f32::INFINITY, task.from);
        self.shade(task, hit, |walk, s, bsdf, id, _| walk.lit(s, bsdf, id))
    }

    /// What the ray of `task` brings back from `hit` (its closest hit, already found and
    /// counted): its radiance or the branches to trace. At a smooth surface `lit` gives the
    /// light it reflects (before the medium's attenuation): the direct light of every
    /// light plus the ambient term ([`Walk::lit`]). It is a parameter so that the packet
    /// path can gather the shadow rays of many hits before it answers, where the surface
    /// is `plain` (it neither glows nor refracts, so nothing else is added to its light),
    /// and the one-ray path copies nothing.
    #[inline(always)]
    fn shade(
        &mut self,
        task: &Trace,
        hit: Option<PrimHit>,
        lit: impl FnOnce(&mut Self, &Surface, &Bsdf, Option<usize>, bool) -> Rgb,
    ) -> Visit {
        let scene = self.scene;
        let ray = &task.ray;
        let Some(hit) = hit else {
            if O::ENABLED {
                let seg = RaySegment::new(task.kind, task.parent, ray, f32::INFINITY, None);
                self.log.ray(seg);
            }
            // A ray inside a medium that finds no exit has leaked through rounding; it is
            // given the background unattenuated rather than an arbitrary black.
            return Visit::Done(scene.background(ray.d));
        };
        let s = Surface::new(scene, ray, hit, task.cone);
        let id = if O::ENABLED {
            let material = scene.primitives[s.it.prim.index()].material;
            let seg_hit = SegmentHit { prim: s.it.prim, material, p: s.it.surface.p, n: s.ng };
            let seg = RaySegment::new(task.kind, task.parent, ray, s.it.hit.t, Some(seg_hit));
            Some(self.log.ray(seg))
        } else {
            None
        };
        // Directions are unit length, so t is the distance travelled in the medium.
        let attenuation = match task.medium {
            Some(sigma) if sigma != Rgb::ZERO => Some((-sigma * s.it.hit.t).exp()),
            _ => None,
        };
        let material = s.material(scene);
        // Emission at the hit, added to what its BSDF (if it has one) gives below; asked
        // where it is added, so that nothing is carried across the light loop.
        let emission = || material.emission(&scene.textures, &s.tc, s.front);
        // Whitted's reading of the BSDF: a rough dielectric as the smooth one.
        let Some(bsdf) = s.bsdf(scene).map(Bsdf::for_whitted).filter(|_| task.budget > 0) else {
            return Visit::Done(emission().map_or(Rgb::ZERO, |le| attenuate(le, attenuation)));
        };
        if !bsdf.is_delta() {
            let refraction = bsdf.whitted_refraction(s.wo);
            let le = emission();
            // A surface with neither may have its direct light gathered later, with other
            // rays' (the packet path); the light it reflects is the same either way.
            let plain = le.is_none() && refraction.is_none();
            let mut l = lit(self, &s, &bsdf, id, plain);
            if let Some(le) = le {
                l += le;
            }
            // A transmissive glTF texel is also followed along its smooth refraction.
            if let Some(b) = refraction {
                let (ray, from) = s.spawn(scene, b.wi);
                let medium = if s.front { material.absorption_inside() } else { None };
                let cone = task.cone.continued(s.it.hit.t);
                let kind = RayKind::Refracted;
                let budget = task.budget - 1;
                let refracted = Trace { ray, from, budget, medium, kind, parent: id, cone };
                let pending = Pending { sum: l, weight: b.weight, next: None, attenuation };
                return Visit::Branches(pending, refracted);
            }
            return Visit::Done(attenuate(l, attenuation));
        }
        // Reflected and refracted rays carry the cone on from the hit.
        let cone = task.cone.continued(s.it.hit.t);
        let mut branches = bsdf.delta_branches(s.wo).into_iter().flatten().map(|b| {
            let dir = s.guard_reflection(b.wi, b.transmitted);
            let (ray, from) = s.spawn(scene, dir);
            let (kind, medium) = if b.transmitted {
                // Entering through the front fills the ray with the inside; leaving empties it.
                let inside = if s.front { material.absorption_inside() } else { None };
                (RayKind::Refracted, inside)
            } else {
                (RayKind::Reflected, task.medium)
            };
            let budget = task.budget - 1;
            (Trace { ray, from, budget, medium, kind, parent: id, cone }, b.weight)
        });
        // A glowing delta surface: its emission, attenuated with its branches.
        let sum = emission().unwrap_or(Rgb::ZERO);
        let Some((first, weight)) = branches.next() else {
            return Visit::Done(attenuate(sum, attenuation));
        };
        let next = branches.next();
        Visit::Branches(Pending { sum, weight, next, attenuation }, first)
    }

    /// The light a smooth surface reflects: direct light (each light behind its own
    /// shadow ray) plus the ambient term.
    #[inline(always)]
    fn lit(&mut self, s: &Surface, bsdf: &Bsdf, id: Option<usize>) -> Rgb {
        self.direct_light(s, bsdf, id) + bsdf.diffuse_albedo() * self.settings.ambient
    }

    /// The sum over lights of `BSDF * E * cos`, each light behind its own shadow ray: the
    /// delta lights, and the area lights when the scene asks for them.
    fn direct_light(&mut self, s: &Surface, bsdf: &Bsdf, id: Option<usize>) -> Rgb {
        let scene = self.scene;
        let mut sum = Rgb::ZERO;
        for (index, light) in scene.lights.iter().enumerate() {
            let Some(draws) = whitted_draws(light, self.settings.area_lights) else { continue };
            let u = if draws { self.rng.next2() } else { Vec2::ZERO };
            if let Some(c) = light_candidate(scene, light, s, bsdf, u) {
                sum += self.unless_blocked(&c, bsdf, s, index, id);
            }
        }
        sum
    }

    /// A light's contribution if its shadow ray reaches it.
    fn unless_blocked(
        &mut self,
        c: &Candidate,
        bsdf: &Bsdf,
        s: &Surface,
        light: usize,
        parent: Option<usize>,
    ) -> Rgb {
        self.counters.rays += 1;
        if O::ENABLED {
            log_shadow(self.scene, self.log, &c.shadow, c.t_max, c.from, Some(light), parent);
        }
        if self.scene.occluded(&c.shadow, c.t_max, c.from) {
            Rgb::ZERO
        } else {
            c.contribution(bsdf, s)
        }
    }
}
