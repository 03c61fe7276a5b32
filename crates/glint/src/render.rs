//! Rendering a scene into a film: tiles over rayon, deterministic for any thread count.
use crate::film::Film;
use crate::scene::Scene;

/// How to run a render (not what to render: that is in the scene).
#[derive(Default)]
pub struct RenderOptions<'a> {
    /// Worker threads; `None` uses every core.
    pub threads: Option<usize>,
    /// Called from worker threads as tiles finish, with (pixels done, pixels in all).
    pub progress: Option<&'a (dyn Fn(u64, u64) + Sync)>,
}

/// What a render cost.
#[derive(Clone, Debug, Default)]
pub struct RenderStats {
    /// Every ray cast: camera, shadow, reflected and refracted.
    pub rays: u64,
    /// Samples whose radiance was NaN or infinite and was replaced by black.
    pub non_finite: u64,
    /// Wall-clock seconds of the render itself.
    pub seconds: f64,
}

/// Renders `scene` at its own resolution and sample count.
pub fn render(scene: &Scene, options: &RenderOptions) -> Result<(Film, RenderStats), RenderError> {
    let _ = (scene, options);
    todo!("core")
}

/// A render that could not start (the thread pool could not be made).
#[derive(Debug, thiserror::Error)]
#[error("cannot start the render threads: {0}")]
pub struct RenderError(String);
