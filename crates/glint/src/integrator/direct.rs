//! Direct light at a diffuse or phong hit, shared by both integrators: what one light
//! would add, and the shadow ray that decides whether it does.

use crate::light::Light;
use crate::material::{Material, eval_brdf};
use crate::math::{Ray, Rgb, Vec3};
use crate::scene::{Interaction, Leaving, Scene};
use glam::Vec2;

/// A light's contribution if nothing blocks `shadow` before `t_max`.
pub(crate) struct Candidate {
    pub shadow: Ray,
    pub from: Leaving,
    pub t_max: f32,
    /// `E * cos` for a point or directional light, `Le * cos / pdf` for an emitter sample:
    /// the BRDF is left out so that it is evaluated only for unblocked lights.
    pub incident: Rgb,
    /// Solid-angle density of the light sample (emitters only; 0 for delta lights).
    pub pdf: f32,
    /// The direction toward the light.
    pub wi: Vec3,
}

impl Candidate {
    /// What the light adds at `at` once its shadow ray is known to be unblocked.
    #[inline]
    pub fn contribution(&self, at: &Receiver) -> Rgb {
        eval_brdf(at.material, at.albedo, at.n, at.wo, self.wi) * self.incident
    }
}

/// The surface being lit.
pub(crate) struct Receiver<'a> {
    pub it: &'a Interaction,
    pub material: &'a Material,
    pub albedo: Rgb,
    /// Shading normal on the side of `wo`.
    pub n: Vec3,
    pub wo: Vec3,
}

/// A point, spot or directional light.
#[inline]
pub(crate) fn delta_light(scene: &Scene, light: &Light, at: &Receiver) -> Option<Candidate> {
    let ls = light.sample(at.it.surface.p);
    let cos = at.n.dot(ls.wi);
    if cos <= 0.0 || ls.irradiance == Rgb::ZERO {
        return None;
    }
    let (shadow, from) = scene.spawn(at.it, ls.wi);
    let incident = ls.irradiance * cos;
    // The light is a point (or at infinity): nothing beyond it can block it.
    Some(Candidate { shadow, from, t_max: ls.distance, incident, pdf: 0.0, wi: ls.wi })
}

/// One sample of the emissive primitive `prim`, from two uniform numbers.
#[inline]
pub(crate) fn emitter_light(scene: &Scene, prim: u32, at: &Receiver, u: Vec2) -> Option<Candidate> {
    let p = &scene.primitives[prim as usize];
    let Material::Emissive { radiance, two_sided } = scene.materials[p.material as usize] else {
        return None;
    };
    let s = p.shape.sample(at.it.surface.p, u)?;
    let cos = at.n.dot(s.wi);
    // Emitters shine from their front only, unless two-sided.
    if cos <= 0.0 || s.pdf <= 0.0 || !(two_sided || s.n.dot(s.wi) < 0.0) {
        return None;
    }
    let (shadow, from) = scene.spawn(at.it, s.wi);
    // Stop short of the emitter itself, by pbrt's relative shadow epsilon.
    let t_max = s.distance * (1.0 - 1e-4);
    Some(Candidate {
        shadow,
        from,
        t_max,
        incident: radiance * (cos / s.pdf),
        pdf: s.pdf,
        wi: s.wi,
    })
}
