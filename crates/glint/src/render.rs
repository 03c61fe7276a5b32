//! Rendering a scene into a film: 16x16 tiles handed out dynamically over rayon.
//! Every pixel's random numbers depend only on (seed, pixel, sample), so the image is
//! bit-identical for any thread count.

use crate::desc::IntegratorKind;
use crate::film::Film;
use crate::integrator::{Counters, Integrator, PathTracer, Whitted};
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

impl RenderStats {
    fn add(&mut self, tile: &TileStats) {
        self.rays += tile.counters.rays;
        self.non_finite += tile.non_finite;
    }
}

/// A render that could not start (the thread pool could not be made).
#[derive(Debug, thiserror::Error)]
#[error("cannot start the render threads: {0}")]
pub struct RenderError(String);

/// Renders `scene` at its own resolution and sample count.
pub fn render(scene: &Scene, options: &RenderOptions) -> Result<(Film, RenderStats), RenderError> {
    Ok(Renderer::new(options.threads)?.render(scene, options.progress))
}

/// A pool of render threads, kept across frames by a viewer.
pub struct Renderer {
    pool: rayon::ThreadPool,
}

impl Renderer {
    /// `threads`: `None` uses every core.
    pub fn new(threads: Option<usize>) -> Result<Renderer, RenderError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0))
            .build()
            .map_err(|e| RenderError(e.to_string()))?;
        Ok(Renderer { pool })
    }

    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// All of the scene's samples per pixel, box-filtered.
    pub fn render(
        &self,
        scene: &Scene,
        progress: Option<&(dyn Fn(u64, u64) + Sync)>,
    ) -> (Film, RenderStats) {
        let start = Instant::now();
        let samples = scene.settings.samples;
        let mut film = Film::new(scene.settings.width, scene.settings.height);
        let stats = self.for_each_tile(scene, &mut film.pixels, progress, |x, y, stats| {
            pixel_mean(scene, x, y, samples, stats)
        });
        (film, RenderStats { seconds: start.elapsed().as_secs_f64(), ..stats })
    }

    /// Adds sample number `sample` of every pixel to `sum` (row-major, the scene's size).
    /// After passes 0..n, `sum / n` is bit for bit the image [`Renderer::render`] gives
    /// with n samples.
    pub fn add_sample_pass(
        &self,
        scene: &Scene,
        sample_index: u32,
        sum: &mut [Rgb],
    ) -> RenderStats {
        let start = Instant::now();
        let mut pass = vec![Rgb::ZERO; sum.len()];
        let stats = self.for_each_tile(scene, &mut pass, None, |x, y, stats| {
            sample(scene, x, y, sample_index, stats)
        });
        for (s, p) in sum.iter_mut().zip(pass) {
            // A running f32 sum of huge samples saturates at f32::MAX instead of
            // becoming infinite: the viewer divides it by the pass count.
            *s = (*s + p).min(Rgb::splat(f32::MAX));
        }
        RenderStats { seconds: start.elapsed().as_secs_f64(), ..stats }
    }

    /// Runs `pixel` for every pixel of the scene's film, tile by tile on the pool, and
    /// stores the results in `out`.
    fn for_each_tile(
        &self,
        scene: &Scene,
        out: &mut [Rgb],
        progress: Option<&(dyn Fn(u64, u64) + Sync)>,
        pixel: impl Fn(u32, u32, &mut TileStats) -> Rgb + Sync,
    ) -> RenderStats {
        let (w, h) = (scene.settings.width, scene.settings.height);
        assert_eq!(out.len(), w as usize * h as usize, "film size must match the scene");
        let tiles_x = w.div_ceil(TILE);
        let tiles = tiles_x * h.div_ceil(TILE);
        let done = AtomicU64::new(0);
        let total = w as u64 * h as u64;
        let results: Vec<(Vec<Rgb>, TileStats)> = self.pool.install(|| {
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
                            pixels.push(pixel(x, y, &mut stats));
                        }
                    }
                    if let Some(progress) = progress {
                        let n = pixels.len() as u64;
                        progress(done.fetch_add(n, Ordering::Relaxed) + n, total);
                    }
                    (pixels, stats)
                })
                .collect()
        });
        let mut stats = RenderStats::default();
        for (tile, (pixels, ts)) in results.into_iter().enumerate() {
            let tile = tile as u32;
            let (x0, y0) = ((tile % tiles_x) * TILE, (tile / tiles_x) * TILE);
            let tw = (x0 + TILE).min(w) - x0;
            for (i, p) in pixels.into_iter().enumerate() {
                let (x, y) = (x0 + i as u32 % tw, y0 + i as u32 / tw);
                out[(y * w + x) as usize] = p;
            }
            stats.add(&ts);
        }
        stats
    }
}

/// Counts of one tile.
#[derive(Clone, Copy, Debug, Default)]
pub struct TileStats {
    pub counters: Counters,
    pub non_finite: u64,
}

/// The radiance of sample `s` of pixel `(x, y)`; a non-finite value is counted and
/// replaced by black, so no NaN or infinity ever reaches the film.
#[inline]
pub fn sample(scene: &Scene, x: u32, y: u32, s: u32, stats: &mut TileStats) -> Rgb {
    let mut rng = SampleStream::new(scene.settings.seed, (x, y), s);
    let offset = rng.pixel_offset();
    let lens = if scene.camera.aperture > 0.0 { rng.next2() } else { Default::default() };
    let ray = scene.camera.ray(x as f32 + offset.x, y as f32 + offset.y, lens);
    let l = match scene.settings.integrator {
        IntegratorKind::Whitted => Whitted.radiance(scene, &ray, &mut rng, &mut stats.counters),
        IntegratorKind::Path => PathTracer.radiance(scene, &ray, &mut rng, &mut stats.counters),
    };
    if l.is_finite() {
        l
    } else {
        stats.non_finite += 1;
        Rgb::ZERO
    }
}

/// The value of pixel `(x, y)`: the mean of its `samples` samples, summed in sample order
/// in `f32`. Finite samples near `f32::MAX` overflow an `f32` sum to infinity; their mean
/// is at most the largest of them, so the `f64` sum gives it finite. The `f32` sum stays
/// the answer otherwise: it is what the viewer's sample passes add up to, bit for bit, and
/// what a farm tile ([`crate::tiles`]) must reproduce, so both call this one function.
#[inline]
pub fn pixel_mean(scene: &Scene, x: u32, y: u32, samples: u32, stats: &mut TileStats) -> Rgb {
    let (mut sum, mut sum64) = (Rgb::ZERO, glam::DVec3::ZERO);
    for s in 0..samples {
        let l = sample(scene, x, y, s, stats);
        sum += l;
        sum64 += l.as_dvec3();
    }
    if sum.is_finite() { sum / samples as f32 } else { (sum64 / f64::from(samples)).as_vec3a() }
}
