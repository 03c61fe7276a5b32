//! Integrators: the radiance arriving along one camera ray. The one open set in glint,
//! so a trait. Both integrators shade through the same pieces: [`surface::Surface`] (the
//! hit prepared once: sides, shading frame, texture lookup point, BSDF), the material's
//! [`crate::material::Bsdf`] and the scene's [`crate::light::Light`]s; neither matches on
//! a material kind.

pub mod debug;
mod direct;
#[cfg(test)]
mod emission_tests;
mod path;
pub mod surface;
mod whitted;

pub use path::PathTracer;
pub use whitted::Whitted;

use crate::camera::Camera;
use crate::desc::{IntegratorKind, RenderDesc};
use crate::math::{Ray, Rgb};
use crate::ray_log::{Observer, RayKind, RaySegment, SegmentHit};
use crate::sampling::SampleStream;
use crate::scene::{Leaving, Scene};

/// Counts kept while tracing one sample.
#[derive(Clone, Copy, Debug, Default)]
pub struct Counters {
    /// Every ray cast: camera, shadow, reflected, refracted.
    pub rays: u64,
}

/// Computes the radiance along a camera ray of `camera` (whose pixel footprint starts the
/// ray cone of texture filtering), with `settings`' depth, ambient and area lights.
pub trait Integrator: Sync {
    fn radiance(
        &self,
        scene: &Scene,
        camera: &Camera,
        settings: &RenderDesc,
        ray: &Ray,
        rng: &mut SampleStream,
        counters: &mut Counters,
    ) -> Rgb;
}

/// The radiance along `ray` by the settings' integrator (`settings.integrator`), with
/// every ray it casts told to `log`: Whitted's ray tree, or a path's vertices with their
/// shadow rays. `rng` gives the random numbers (a pixel sample's stream).
pub fn radiance_observed<O: Observer>(
    scene: &Scene,
    camera: &Camera,
    settings: &RenderDesc,
    ray: &Ray,
    rng: &mut SampleStream,
    log: &mut O,
) -> Rgb {
    match settings.integrator {
        IntegratorKind::Whitted => {
            Whitted.radiance_observed(scene, camera, settings, ray, rng, log)
        }
        IntegratorKind::Path => {
            PathTracer.radiance_observed(scene, camera, settings, ray, rng, log)
        }
    }
}

/// Records a shadow ray with what blocks it, found by a closest-hit query (only when
/// logging: rendering asks the cheaper any-hit question).
pub(crate) fn log_shadow<O: Observer>(
    scene: &Scene,
    log: &mut O,
    shadow: &Ray,
    distance: f32,
    from: Leaving,
    light: Option<usize>,
    parent: Option<usize>,
) {
    let blocker = scene.intersect(shadow, distance, from).map(|h| {
        let it = scene.interaction(shadow, h);
        let n = if it.surface.ng.dot(shadow.d) < 0.0 { it.surface.ng } else { -it.surface.ng };
        SegmentHit {
            prim: it.prim,
            material: scene.primitives[it.prim.index()].material,
            p: it.surface.p,
            n,
        }
    });
    let t = blocker.map_or(distance, |b| (b.p - shadow.o).length());
    let mut seg = RaySegment::new(RayKind::Shadow, parent, shadow, t, blocker);
    seg.light = light;
    log.ray(seg);
}
