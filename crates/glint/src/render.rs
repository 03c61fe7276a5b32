//! Rendering a scene into a film: 16x16 tiles handed out dynamically over rayon.
//! Every pixel's random numbers depend only on (seed, pixel, sample), so the image is
//! bit-identical for any thread count.

use crate::film::Film;
use crate::integrator::{Counters, Integrator, Whitted};
use crate::math::Rgb;
use crate::sampling::SampleStream;
use crate::scene::Scene;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Edge length of a tile in pixels.
pub const TILE: u32 = 16;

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

/// A render that could not start (the thread pool could not be made).
#[derive(Debug, thiserror::Error)]
#[error("cannot start the render threads: {0}")]
pub struct RenderError(String);

/// The integrator the scene asks for.
pub fn integrator_for(scene: &Scene) -> Box<dyn Integrator> {
    Box::new(Whitted)
}

/// Renders `scene` at its own resolution and sample count.
pub fn render(scene: &Scene, options: &RenderOptions) -> Result<(Film, RenderStats), RenderError> {
    let start = Instant::now();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads.unwrap_or(0))
        .build()
        .map_err(|e| RenderError(e.to_string()))?;
    let integrator = integrator_for(scene);
    let (w, h) = (scene.settings.width, scene.settings.height);
    let tiles_x = w.div_ceil(TILE);
    let tiles = tiles_x * h.div_ceil(TILE);
    let done = AtomicU64::new(0);
    let total = w as u64 * h as u64;

    let results: Vec<(Vec<Rgb>, TileStats)> = pool.install(|| {
        (0..tiles)
            .into_par_iter()
            .with_max_len(1)
            .map(|tile| {
                let (x0, y0) = ((tile % tiles_x) * TILE, (tile / tiles_x) * TILE);
                let (x1, y1) = ((x0 + TILE).min(w), (y0 + TILE).min(h));
                let mut pixels = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
                let mut stats = TileStats::default();
                for y in y0..y1 {
                    for x in x0..x1 {
                        pixels.push(render_pixel(scene, integrator.as_ref(), x, y, &mut stats));
                    }
                }
                if let Some(progress) = options.progress {
                    let n = pixels.len() as u64;
                    progress(done.fetch_add(n, Ordering::Relaxed) + n, total);
                }
                (pixels, stats)
            })
            .collect()
    });

    let mut film = Film::new(w, h);
    let mut stats = RenderStats::default();
    for (tile, (pixels, ts)) in results.into_iter().enumerate() {
        let tile = tile as u32;
        let (x0, y0) = ((tile % tiles_x) * TILE, (tile / tiles_x) * TILE);
        let tw = (x0 + TILE).min(w) - x0;
        for (i, p) in pixels.into_iter().enumerate() {
            let (x, y) = (x0 + i as u32 % tw, y0 + i as u32 / tw);
            film.pixels[(y * w + x) as usize] = p;
        }
        stats.rays += ts.counters.rays;
        stats.non_finite += ts.non_finite;
    }
    stats.seconds = start.elapsed().as_secs_f64();
    Ok((film, stats))
}

/// Counts of one tile.
#[derive(Clone, Copy, Debug, Default)]
pub struct TileStats {
    pub counters: Counters,
    pub non_finite: u64,
}

/// The box-filtered average of the scene's samples for pixel `(x, y)`.
#[inline]
pub fn render_pixel(scene: &Scene, integrator: &dyn Integrator, x: u32, y: u32, stats: &mut TileStats) -> Rgb {
    let samples = scene.settings.samples;
    let mut sum = Rgb::ZERO;
    for s in 0..samples {
        let mut rng = SampleStream::new(scene.settings.seed, (x, y), s);
        let offset = rng.pixel_offset(samples);
        let lens = if scene.camera.aperture > 0.0 { rng.next2() } else { Default::default() };
        let ray = scene.camera.ray(x as f32 + offset.x, y as f32 + offset.y, lens);
        let l = integrator.radiance(scene, &ray, &mut rng, &mut stats.counters);
        if l.is_finite() {
            sum += l;
        } else {
            stats.non_finite += 1;
        }
    }
    sum / samples as f32
}
