//! Integrators: the radiance arriving along one camera ray. The one open set in glint,
//! so a trait.

pub mod debug;
mod direct;
mod path;
mod whitted;

pub use path::PathTracer;
pub use whitted::Whitted;

use crate::math::{Ray, Rgb};
use crate::sampling::SampleStream;
use crate::scene::Scene;

/// Counts kept while tracing one sample.
#[derive(Clone, Copy, Debug, Default)]
pub struct Counters {
    /// Every ray cast: camera, shadow, reflected, refracted.
    pub rays: u64,
}

/// Computes the radiance along a camera ray.
pub trait Integrator: Sync {
    fn radiance(
        &self,
        scene: &Scene,
        ray: &Ray,
        rng: &mut SampleStream,
        counters: &mut Counters,
    ) -> Rgb;
}
