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

use super::direct::{Candidate, light_candidate};
use super::surface::Surface;
use super::{Counters, Integrator, log_shadow};
use crate::camera::Camera;
use crate::desc::RenderDesc;
use crate::light::Light;
use crate::material::Bsdf;
use crate::math::{Ray, Rgb};
use crate::ray_log::{NoLog, Observer, RayKind, RaySegment, SegmentHit};
use crate::sampling::SampleStream;
use crate::scene::{Leaving, Scene};
use crate::texture::Cone;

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
    fn radiance(&mut self, ray: &Ray) -> Rgb {
        let mut task = Trace {
            ray: *ray,
            from: Leaving::NOTHING,
            budget: self.settings.max_depth,
            medium: None,
            kind: RayKind::Camera,
            parent: None,
            cone: Cone::camera(self.camera),
        };
        let mut stack: Vec<Pending> = Vec::new();
        loop {
            let mut value = match self.visit(&task) {
                Visit::Done(v) => v,
                Visit::Branches(pending, first) => {
                    stack.push(pending);
                    task = first;
                    continue;
                }
            };
            // Hand the value up until a hit has a branch left to trace.
            loop {
                let Some(top) = stack.last_mut() else { return value };
                top.sum += top.weight * value;
                if let Some((next, weight)) = top.next.take() {
                    top.weight = weight;
                    task = next;
                    break;
                }
                value = top.finish();
                stack.pop();
            }
        }
    }

    /// Traces one ray and shades its hit, or returns the branches the hit needs.
    fn visit(&mut self, task: &Trace) -> Visit {
        let scene = self.scene;
        let ray = &task.ray;
        self.counters.rays += 1;
        let Some(hit) = scene.intersect(ray, f32::INFINITY, task.from) else {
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
            let mut l =
                self.direct_light(&s, &bsdf, id) + bsdf.diffuse_albedo() * self.settings.ambient;
            if let Some(le) = emission() {
                l += le;
            }
            // A transmissive glTF texel is also followed along its smooth refraction.
            if let Some(b) = bsdf.whitted_refraction(s.wo) {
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

    /// The sum over lights of `BSDF * E * cos`, each light behind its own shadow ray: the
    /// delta lights, and the area lights when the scene asks for them.
    fn direct_light(&mut self, s: &Surface, bsdf: &Bsdf, id: Option<usize>) -> Rgb {
        let scene = self.scene;
        let mut sum = Rgb::ZERO;
        for (index, light) in scene.lights.iter().enumerate() {
            let u = match light {
                Light::Point { .. } | Light::Spot { .. } | Light::Directional { .. } => {
                    Default::default()
                }
                Light::Area { .. } if self.settings.area_lights => self.rng.next2(),
                Light::Area { .. } | Light::Sky(_) => continue,
            };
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
