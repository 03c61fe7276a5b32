//! Whitted ray tracing, exactly as `docs/scene-format.md` ("Whitted, exactly" and "Path
//! length") defines it: direct light from every light with one shadow ray each at diffuse
//! and phong hits, perfect mirror reflection, and dielectric reflection plus refraction
//! weighted by exact Fresnel, with Beer-Lambert absorption inside. With `area_lights`,
//! each emissive primitive also lights diffuse and phong surfaces through one sampled
//! point per sample (soft shadows that converge as samples grow).

use super::direct::{Candidate, Receiver, delta_light, emitter_light};
use super::{Counters, Integrator};
use crate::material::{Material, fresnel_dielectric, reflect, refract};
use crate::math::{Ray, Rgb, Vec3};
use crate::ray_log::{NoLog, Observer, RayKind, RayLog, RaySegment, SegmentHit};
use crate::sampling::SampleStream;
use crate::scene::{Interaction, Leaving, Scene};
use crate::texture::Cone;

/// The Whitted integrator. Stateless: everything it needs is in the scene.
#[derive(Clone, Copy, Debug, Default)]
pub struct Whitted;

impl Integrator for Whitted {
    fn radiance(
        &self,
        scene: &Scene,
        ray: &Ray,
        rng: &mut SampleStream,
        counters: &mut Counters,
    ) -> Rgb {
        let mut ctx = Ctx { scene, counters, log: &mut NoLog, rng };
        let cone = Cone::camera(&scene.camera);
        ctx.trace(ray, Leaving::NOTHING, scene.settings.max_depth, None, Origin::CAMERA, cone)
    }
}

impl Whitted {
    /// The radiance along `ray`, with every ray it casts recorded in `log`.
    pub fn radiance_logged(&self, scene: &Scene, ray: &Ray, log: &mut RayLog) -> Rgb {
        let mut counters = Counters::default();
        let mut rng = SampleStream::new(scene.settings.seed, (0, 0), 0);
        let mut ctx = Ctx { scene, counters: &mut counters, log, rng: &mut rng };
        let cone = Cone::camera(&scene.camera);
        ctx.trace(ray, Leaving::NOTHING, scene.settings.max_depth, None, Origin::CAMERA, cone)
    }
}

/// Why a ray was cast, for the log.
#[derive(Clone, Copy)]
struct Origin {
    kind: RayKind,
    parent: Option<usize>,
}

impl Origin {
    const CAMERA: Origin = Origin { kind: RayKind::Camera, parent: None };
}

/// What one sample's recursion shares.
struct Ctx<'a, O: Observer> {
    scene: &'a Scene,
    counters: &'a mut Counters,
    log: &'a mut O,
    /// Only area lights draw random numbers.
    rng: &'a mut SampleStream,
}

impl<O: Observer> Ctx<'_, O> {
    /// Radiance along `ray`. `budget` is the number of scattering events still allowed;
    /// `medium` the absorption coefficient of the dielectric the ray travels inside, if any;
    /// `cone` the ray's footprint, for texture filtering.
    fn trace(
        &mut self,
        ray: &Ray,
        from: Leaving,
        budget: u32,
        medium: Option<Rgb>,
        why: Origin,
        cone: Cone,
    ) -> Rgb {
        let scene = self.scene;
        self.counters.rays += 1;
        let Some(hit) = scene.intersect(ray, f32::INFINITY, from) else {
            if O::ENABLED {
                self.log.ray(RaySegment::new(why.kind, why.parent, ray, f32::INFINITY, None));
            }
            // A ray inside a medium that finds no exit has leaked through rounding; it is
            // given the background unattenuated rather than an arbitrary black.
            return scene.background(ray.d);
        };
        let it = scene.interaction(ray, hit);
        let id = if O::ENABLED {
            let material = scene.primitives[it.prim as usize].material;
            let n = if it.surface.ng.dot(ray.d) < 0.0 { it.surface.ng } else { -it.surface.ng };
            let seg_hit = SegmentHit { prim: it.prim, material, p: it.surface.p, n };
            Some(self.log.ray(RaySegment::new(why.kind, why.parent, ray, it.hit.t, Some(seg_hit))))
        } else {
            None
        };
        let radiance = self.shade(ray, &it, budget, medium, id, cone);
        match medium {
            // Directions are unit length, so t is the distance travelled in the medium.
            Some(sigma) if sigma != Rgb::ZERO => radiance * (-sigma * it.hit.t).exp(),
            _ => radiance,
        }
    }

    fn shade(
        &mut self,
        ray: &Ray,
        it: &Interaction,
        budget: u32,
        medium: Option<Rgb>,
        id: Option<usize>,
        cone: Cone,
    ) -> Rgb {
        let scene = self.scene;
        let reflected = Origin { kind: RayKind::Reflected, parent: id };
        // Reflected and refracted rays carry the cone on from the hit.
        let next_cone = cone.continued(it.hit.t);
        let prim = &scene.primitives[it.prim as usize];
        let material = &scene.materials[prim.material as usize];
        let wo = -ray.d;
        let ng = it.surface.ng;
        let front = ng.dot(wo) > 0.0;
        // Shading happens on the side the ray arrived from, with the shading normal (a
        // smooth mesh's interpolated one) unless it faces away from the viewer.
        let n = if front { ng } else { -ng };
        let ns = if front { it.surface.ns } else { -it.surface.ns };
        let n = if ns.dot(wo) > 0.0 { ns } else { n };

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
                let tc = scene.tex_coord(it, ray.d, cone);
                let albedo = albedo.eval_at(&tc);
                let ns = scene.shading_normal(it, &tc, n, wo);
                self.direct_light(it, material, albedo, ns, wo, id)
                    + albedo * scene.settings.ambient
            }
            // ISSUE-10 SEAM (1.1): a rough metal is evaluated per light as phong is, and the
            // path ends; it has no albedo for `ambient` to act on.
            Material::Metal { reflectance, .. } => {
                let tc = scene.tex_coord(it, ray.d, cone);
                let r = reflectance.eval_at(&tc);
                let ns = scene.shading_normal(it, &tc, n, wo);
                self.direct_light(it, material, r, ns, wo, id)
            }
            Material::Mirror { reflectance } => {
                let tc = scene.tex_coord(it, ray.d, cone);
                let r = reflectance.eval_at(&tc);
                if r == Rgb::ZERO {
                    return Rgb::ZERO;
                }
                let (ray, from) = scene.spawn(it, mirror_direction(scene, it, &tc, n, wo));
                r * self.trace(&ray, from, budget - 1, medium, reflected, next_cone)
            }
            Material::Dielectric { .. } | Material::RoughDielectric { .. } => {
                // ISSUE-10 SEAM (1.1): Whitted renders a rough dielectric as the smooth one
                // of the same ior (without absorption).
                let (ior, absorption) = match material {
                    Material::Dielectric { ior, absorption } => (ior, absorption),
                    Material::RoughDielectric { lobe } => (&lobe.ior, &Rgb::ZERO),
                    _ => unreachable!("matched above"),
                };
                // Entering from the front (outside, vacuum) or leaving from the back.
                let eta = if front { *ior } else { 1.0 / *ior };
                let cos_i = wo.dot(n);
                let f = fresnel_dielectric(cos_i, eta);
                let mut l = Rgb::ZERO;
                if f > 0.0 {
                    let (ray, from) = scene.spawn(it, reflect(wo, n));
                    l += f * self.trace(&ray, from, budget - 1, medium, reflected, next_cone);
                }
                if f < 1.0
                    && let Some(t) = refract(wo, n, eta)
                {
                    let inside = if front { Some(*absorption) } else { None };
                    let (ray, from) = scene.spawn(it, t);
                    let refracted = Origin { kind: RayKind::Refracted, parent: id };
                    l += (1.0 - f)
                        * self.trace(&ray, from, budget - 1, inside, refracted, next_cone);
                }
                l
            }
        }
    }

    /// The sum over lights of `BRDF * E * cos`, each light behind its own shadow ray.
    fn direct_light(
        &mut self,
        it: &Interaction,
        material: &Material,
        albedo: Rgb,
        n: Vec3,
        wo: Vec3,
        id: Option<usize>,
    ) -> Rgb {
        let scene = self.scene;
        let at = Receiver { it, material, albedo, n, wo };
        let mut sum = Rgb::ZERO;
        for (index, light) in scene.lights.iter().enumerate() {
            if let Some(c) = delta_light(scene, light, &at) {
                sum += self.unless_blocked(&c, &at, Some(index), id);
            }
        }
        if scene.settings.area_lights {
            for &e in &scene.emitters {
                let u = self.rng.next2();
                if let Some(c) = emitter_light(scene, e, &at, u) {
                    sum += self.unless_blocked(&c, &at, None, id);
                }
            }
        }
        sum
    }

    /// A light's contribution if its shadow ray reaches it.
    fn unless_blocked(
        &mut self,
        c: &Candidate,
        at: &Receiver,
        light: Option<usize>,
        parent: Option<usize>,
    ) -> Rgb {
        self.counters.rays += 1;
        if O::ENABLED {
            self.log_shadow(&c.shadow, c.t_max, c.from, light, parent);
        }
        if self.scene.occluded(&c.shadow, c.t_max, c.from) { Rgb::ZERO } else { c.contribution(at) }
    }

    /// Records a shadow ray with what blocks it, found by a closest-hit query (only when
    /// logging: rendering asks the cheaper any-hit question).
    fn log_shadow(
        &mut self,
        shadow: &Ray,
        distance: f32,
        from: Leaving,
        light: Option<usize>,
        parent: Option<usize>,
    ) {
        let scene = self.scene;
        let blocker = scene.intersect(shadow, distance, from).map(|h| {
            let it = scene.interaction(shadow, h);
            let n = if it.surface.ng.dot(shadow.d) < 0.0 { it.surface.ng } else { -it.surface.ng };
            SegmentHit {
                prim: it.prim,
                material: scene.primitives[it.prim as usize].material,
                p: it.surface.p,
                n,
            }
        });
        let t = blocker.map_or(distance, |b| (b.p - shadow.o).length());
        let mut seg = RaySegment::new(RayKind::Shadow, parent, shadow, t, blocker);
        seg.light = light;
        self.log.ray(seg);
    }
}

/// The mirrored direction at a mirror hit, about the shading normal (tilted by a normal
/// map); about `n` itself when the tilted mirror would send the ray into the surface.
#[inline]
pub(crate) fn mirror_direction(
    scene: &Scene,
    it: &Interaction,
    tc: &crate::texture::TexCoord,
    n: Vec3,
    wo: Vec3,
) -> Vec3 {
    let ns = scene.shading_normal(it, tc, n, wo);
    let r = reflect(wo, ns);
    if r.dot(n) > 0.0 { r } else { reflect(wo, n) }
}
