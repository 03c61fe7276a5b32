//! Direct light at a surface, shared by both integrators: what one light would add, and
//! the shadow ray that decides whether it does.

use super::surface::Surface;
use crate::light::{Light, LightSample};
use crate::material::Bsdf;
use crate::math::{Ray, Rgb, Vec3};
use crate::scene::{Leaving, Scene};
use glam::Vec2;

/// A light's contribution if nothing blocks `shadow` before `t_max`.
pub(crate) struct Candidate {
    pub shadow: Ray,
    pub from: Leaving,
    pub t_max: f32,
    /// `E * cos` for a delta light, `L * cos / pdf` for a sampled one: the BSDF is left
    /// out so that it is evaluated only for unblocked lights.
    pub incident: Rgb,
    pub sample: LightSample,
}

impl Candidate {
    /// What the light adds through `bsdf` once its shadow ray is known to be unblocked.
    #[inline]
    pub fn contribution(&self, bsdf: &Bsdf, s: &Surface) -> Rgb {
        self.gain().contribution(bsdf, s)
    }

    /// The two values its contribution is made of, for a caller that keeps them apart
    /// from the shadow ray (Whitted's packets).
    #[inline]
    pub fn gain(&self) -> Gain {
        Gain { wi: self.sample.wi, incident: self.incident }
    }
}

/// What a light brings to a surface if its shadow ray is unblocked: the direction to it
/// and [`Candidate::incident`].
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Gain {
    wi: Vec3,
    incident: Rgb,
}

impl Gain {
    /// What the light adds through `bsdf` at `s`.
    #[inline]
    pub fn contribution(&self, bsdf: &Bsdf, s: &Surface) -> Rgb {
        bsdf.eval(s.wo, self.wi) * self.incident
    }
}

/// One sample of `light` toward the surface `s`, from two uniform numbers (delta lights
/// ignore them); `None` where it cannot light the side the shading normal is on (either
/// side for a BSDF that transmits).
#[inline]
pub(crate) fn light_candidate(
    scene: &Scene,
    light: &Light,
    s: &Surface,
    bsdf: &Bsdf,
    u: Vec2,
) -> Option<Candidate> {
    let ls = light.sample_li(s.it.surface.p, u)?;
    // A transmitting BSDF (rough glass) is lit from both sides of the surface.
    let cos = bsdf.n().dot(ls.wi);
    let cos = if bsdf.transmits() { cos.abs() } else { cos };
    // A delta light that sends nothing here (outside a spot's cone) costs no shadow ray.
    if cos <= 0.0 || (ls.is_delta() && ls.li == Rgb::ZERO) {
        return None;
    }
    let (shadow, from) = s.spawn(scene, ls.wi);
    let t_max = match light {
        // Stop short of the emitter itself, by pbrt's relative shadow epsilon.
        Light::Area { .. } => ls.distance * (1.0 - 1e-4),
        // A point (or a direction): nothing beyond it can block it.
        Light::Point { .. } | Light::Spot { .. } | Light::Directional { .. } | Light::Sky(_) => {
            ls.distance
        }
    };
    Some(Candidate { shadow, from, t_max, incident: ls.incident(cos), sample: ls })
}
