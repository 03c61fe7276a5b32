//! Rendering a scene into a film: bands of 4 pixel rows (one row of the 4x4 blocks traced
//! as packets) handed out dynamically over rayon.
//! Every pixel's random numbers depend only on (seed, pixel, sample), so the image is
//! bit-identical for any thread count.
//!
//! A render takes three things apart: the [`Scene`] (what is there, immutable and shared),
//! the [`Camera`] (where it is seen from, and the film's size: `camera.width` x
//! `camera.height`) and the settings ([`RenderDesc`]: integrator, samples, seed, depth,
//! Whitted's ambient and area lights). The viewer keeps one scene and changes the other
//! two every frame; `settings.width` and `settings.height` only size the file's camera
//! ([`Camera::of`]) and are not read here.

use crate::camera::Camera;
use crate::desc::{IntegratorKind, RenderDesc};
use crate::film::Film;
use crate::integrator::{Counters, Integrator, PathTracer, Whitted};
use crate::math::Rgb;
use crate::sampling::SampleStream;
use crate::scene::Scene;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Pixels traced together as one packet: a 4x4 block of the film, whose camera rays are
/// coherent. The same as the packet limit of the acceleration structures.
pub const PACKET_PIXELS: usize = crate::accel::MAX_PACKET_RAYS;

/// Edge of the square blocks of [`PACKET_PIXELS`] pixels the film is traced in.
const BLOCK: u32 = 4;

/// How to run a render (not what to render: that is the scene, camera and settings).
#[derive(Default)]
pub struct RenderOptions<'a> {
    /// Worker threads; `None` uses every core.
    pub threads: Option<usize>,
    /// Called from worker threads as bands of the film finish, with (pixels done, pixels in all).
    pub progress: Option<&'a (dyn Fn(u64, u64) + Sync)>,
    /// Whether Whitted's camera rays, and the shadow rays from where they land, are
    /// traced as packets of 4x4 pixels ([`Packets`]).
    pub packets: Packets,
}

/// Whether Whitted's camera rays, and the shadow rays from where they land, are traced as
/// packets of 4x4 pixels ([`Whitted::radiance_packet`]) or one by one. The image is the
/// same bit for bit either way, exact ties between surfaces included (README, "The
/// scene's aggregate"), so the choice is one of speed only. The path tracer always
/// traces one ray at a time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Packets {
    /// Packets where the scene's aggregate says they save time
    /// ([`crate::accel::Aggregate::packets_save`]): a tree of one leaf of spheres and
    /// planes, or a tree with inner nodes (README, "Speed").
    #[default]
    Auto,
    /// Packets for every scene.
    On,
    /// One ray at a time for every scene.
    Off,
}

impl Packets {
    /// Whether `scene` is traced in packets.
    pub fn for_scene(self, scene: &Scene) -> bool {
        match self {
            Packets::Auto => scene.aggregate().packets_save(),
            Packets::On => true,
            Packets::Off => false,
        }
    }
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

/// A render that could not start (more than [`crate::pool::MAX_THREADS`] threads asked
/// for, or the thread pool could not be made).
#[derive(Debug, thiserror::Error)]
#[error("cannot start the render threads: {0}")]
pub struct RenderError(String);

/// Renders `scene` through `camera` (at the camera's resolution) with `settings`: its
/// integrator, sample count and seed.
pub fn render(
    scene: &Scene,
    camera: &Camera,
    settings: &RenderDesc,
    options: &RenderOptions,
) -> Result<(Film, RenderStats), RenderError> {
    let mut renderer = Renderer::new(options.threads)?;
    renderer.packets = options.packets;
    Ok(renderer.render(scene, camera, settings, options.progress))
}

/// A pool of render threads, kept across frames by a viewer.
pub struct Renderer {
    pool: rayon::ThreadPool,
    /// Whitted's packet path ([`Packets`]); [`Packets::Auto`] unless set.
    pub packets: Packets,
}

impl Renderer {
    /// `threads`: `None` uses every core; at most [`crate::pool::MAX_THREADS`].
    pub fn new(threads: Option<usize>) -> Result<Renderer, RenderError> {
        let pool =
            crate::pool::thread_pool(threads, false).map_err(|e| RenderError(e.to_string()))?;
        Ok(Renderer { pool, packets: Packets::Auto })
    }

    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// All of `settings.samples` per pixel, box-filtered, at the camera's resolution.
    pub fn render(
        &self,
        scene: &Scene,
        camera: &Camera,
        settings: &RenderDesc,
        progress: Option<&(dyn Fn(u64, u64) + Sync)>,
    ) -> (Film, RenderStats) {
        let start = Instant::now();
        let mut film = Film::new(camera.width, camera.height);
        let packets = self.packets.for_scene(scene);
        let stats =
            self.for_each_block(camera, &mut film.pixels, progress, |pixels, stats, out| {
                pixel_mean_block(scene, camera, settings, packets, pixels, stats, out)
            });
        (film, RenderStats { seconds: start.elapsed().as_secs_f64(), ..stats })
    }

    /// Adds sample number `sample` of every pixel to `sum` (row-major, the camera's
    /// size). After passes 0..n, `sum / n` is bit for bit the image [`Renderer::render`]
    /// gives with n samples.
    pub fn add_sample_pass(
        &self,
        scene: &Scene,
        camera: &Camera,
        settings: &RenderDesc,
        sample_index: u32,
        sum: &mut [Rgb],
    ) -> RenderStats {
        let start = Instant::now();
        let mut pass = vec![Rgb::ZERO; sum.len()];
        let packets = self.packets.for_scene(scene);
        let stats = self.for_each_block(camera, &mut pass, None, |pixels, stats, out| {
            sample_block(scene, camera, settings, packets, pixels, sample_index, stats, out)
        });
        for (s, p) in sum.iter_mut().zip(pass) {
            // A running f32 sum of huge samples saturates at f32::MAX instead of
            // becoming infinite: the viewer divides it by the pass count.
            *s = (*s + p).min(Rgb::splat(f32::MAX));
        }
        RenderStats { seconds: start.elapsed().as_secs_f64(), ..stats }
    }

    /// Runs `block` for every 4x4 block of the camera's film on the pool, and stores the
    /// results in `out`. The film is handed out in bands of one row of blocks, each
    /// written in place by the thread that traces it: no buffers to gather and copy on one
    /// thread afterwards. Bands of 16 rows left 32 of them in a 512x512 frame, so that a
    /// thread sat idle at the end for about half a band while the other finished its last
    /// one (a mirror's or the glass's bands cost several times the sky's); at 4 rows the
    /// last band is a quarter of that, and many threads still get several bands each.
    fn for_each_block(
        &self,
        camera: &Camera,
        out: &mut [Rgb],
        progress: Option<&(dyn Fn(u64, u64) + Sync)>,
        block: impl Fn(&[(u32, u32)], &mut TileStats, &mut [Rgb]) + Sync,
    ) -> RenderStats {
        let (w, h) = (camera.width, camera.height);
        assert_eq!(out.len(), w as usize * h as usize, "film size must match the camera");
        let done = AtomicU64::new(0);
        let total = w as u64 * h as u64;
        let band = (w * BLOCK) as usize;
        let bands: Vec<TileStats> = self.pool.install(|| {
            out.par_chunks_mut(band.max(1))
                .enumerate()
                .with_max_len(1)
                .map(|(band, rows)| {
                    let y0 = band as u32 * BLOCK;
                    let y1 = (y0 + BLOCK).min(h);
                    let mut stats = TileStats::default();
                    // 4x4 blocks, each one packet.
                    let mut coords = [(0, 0); PACKET_PIXELS];
                    let mut values = [Rgb::ZERO; PACKET_PIXELS];
                    for bx in (0..w).step_by(BLOCK as usize) {
                        let mut n = 0;
                        for y in y0..y1 {
                            for x in bx..(bx + BLOCK).min(w) {
                                coords[n] = (x, y);
                                n += 1;
                            }
                        }
                        block(&coords[..n], &mut stats, &mut values[..n]);
                        for (&(x, y), v) in coords[..n].iter().zip(&values[..n]) {
                            rows[((y - y0) * w + x) as usize] = *v;
                        }
                    }
                    if let Some(progress) = progress {
                        let n = rows.len() as u64;
                        progress(done.fetch_add(n, Ordering::Relaxed) + n, total);
                    }
                    stats
                })
                .collect()
        });
        let mut stats = RenderStats::default();
        for b in &bands {
            stats.add(b);
        }
        stats
    }
}

/// Counts of one band of the film, or of one farm tile.
#[derive(Clone, Copy, Debug, Default)]
pub struct TileStats {
    pub counters: Counters,
    pub non_finite: u64,
}

/// The camera ray of sample `s` of pixel `(x, y)`, and the stream of random numbers the
/// sample goes on drawing from.
#[inline]
fn camera_ray(
    camera: &Camera,
    settings: &RenderDesc,
    x: u32,
    y: u32,
    s: u32,
) -> (crate::math::Ray, SampleStream) {
    let mut rng = SampleStream::new(settings.seed, (x, y), s);
    let offset = rng.pixel_offset();
    let lens = if camera.aperture > 0.0 { rng.next2() } else { Default::default() };
    (camera.ray(x as f32 + offset.x, y as f32 + offset.y, lens), rng)
}

/// A sample's radiance as the film takes it: a non-finite value is counted and replaced
/// by black, so no NaN or infinity ever reaches the film.
#[inline]
fn finite_or_counted(l: Rgb, stats: &mut TileStats) -> Rgb {
    if l.is_finite() {
        l
    } else {
        stats.non_finite += 1;
        Rgb::ZERO
    }
}

/// The radiance of sample `s` of pixel `(x, y)`; a non-finite value is counted and
/// replaced by black, so no NaN or infinity ever reaches the film.
/// The integrator is `settings.integrator`.
#[inline]
pub fn sample(
    scene: &Scene,
    camera: &Camera,
    settings: &RenderDesc,
    x: u32,
    y: u32,
    s: u32,
    stats: &mut TileStats,
) -> Rgb {
    let (ray, mut rng) = camera_ray(camera, settings, x, y, s);
    let c = &mut stats.counters;
    let l = match settings.integrator {
        IntegratorKind::Whitted => Whitted.radiance(scene, camera, settings, &ray, &mut rng, c),
        IntegratorKind::Path => PathTracer.radiance(scene, camera, settings, &ray, &mut rng, c),
    };
    finite_or_counted(l, stats)
}

/// [`sample`] for up to [`PACKET_PIXELS`] pixels, into `out[k]` for `pixels[k]`, bit for
/// bit the same values. With `packets`, Whitted traces their camera rays, and the shadow
/// rays from where they land, as packets ([`Whitted::radiance_packet`]); otherwise, and
/// always for the path tracer (whose paths part at the first bounce), one by one.
#[allow(clippy::too_many_arguments)]
pub fn sample_block(
    scene: &Scene,
    camera: &Camera,
    settings: &RenderDesc,
    packets: bool,
    pixels: &[(u32, u32)],
    s: u32,
    stats: &mut TileStats,
    out: &mut [Rgb],
) {
    let n = pixels.len();
    assert!(n <= PACKET_PIXELS && out.len() == n, "one result for each of at most 16 pixels");
    if !packets || settings.integrator != IntegratorKind::Whitted {
        for (o, &(x, y)) in out.iter_mut().zip(pixels) {
            *o = sample(scene, camera, settings, x, y, s, stats);
        }
        return;
    }
    let mut rays = [crate::math::Ray::new(glam::Vec3A::ZERO, glam::Vec3A::Z); PACKET_PIXELS];
    let mut rngs = [SampleStream::new(0, (0, 0), 0); PACKET_PIXELS];
    for (k, &(x, y)) in pixels.iter().enumerate() {
        (rays[k], rngs[k]) = camera_ray(camera, settings, x, y, s);
    }
    let c = &mut stats.counters;
    Whitted.radiance_packet(scene, camera, settings, &rays[..n], &mut rngs[..n], c, out);
    for o in out.iter_mut() {
        *o = finite_or_counted(*o, stats);
    }
}

/// The value of pixel `(x, y)`: the mean of its `settings.samples` samples, summed in sample order
/// in `f32`. Finite samples near `f32::MAX` overflow an `f32` sum to infinity; their mean
/// is at most the largest of them, so the `f64` sum gives it finite. The `f32` sum stays
/// the answer otherwise: it is what the viewer's sample passes add up to, bit for bit, and
/// what a farm tile ([`crate::tiles`]) must reproduce, so both call this one function
/// (or [`pixel_mean_block`], which gives the same values).
#[inline]
pub fn pixel_mean(
    scene: &Scene,
    camera: &Camera,
    settings: &RenderDesc,
    x: u32,
    y: u32,
    stats: &mut TileStats,
) -> Rgb {
    let (mut sum, mut sum64) = (Rgb::ZERO, glam::DVec3::ZERO);
    let samples = settings.samples;
    for s in 0..samples {
        let l = sample(scene, camera, settings, x, y, s, stats);
        sum += l;
        sum64 += l.as_dvec3();
    }
    mean(sum, sum64, samples)
}

#[inline]
fn mean(sum: Rgb, sum64: glam::DVec3, samples: u32) -> Rgb {
    if sum.is_finite() { sum / samples as f32 } else { (sum64 / f64::from(samples)).as_vec3a() }
}

/// [`pixel_mean`] of up to [`PACKET_PIXELS`] pixels, into `out[k]` for `pixels[k]`, bit for
/// bit the same values, each sample of them all traced together ([`sample_block`]).
pub fn pixel_mean_block(
    scene: &Scene,
    camera: &Camera,
    settings: &RenderDesc,
    packets: bool,
    pixels: &[(u32, u32)],
    stats: &mut TileStats,
    out: &mut [Rgb],
) {
    let n = pixels.len();
    assert!(n <= PACKET_PIXELS && out.len() == n, "one result for each of at most 16 pixels");
    let mut sum = [Rgb::ZERO; PACKET_PIXELS];
    let mut sum64 = [glam::DVec3::ZERO; PACKET_PIXELS];
    let mut l = [Rgb::ZERO; PACKET_PIXELS];
    let samples = settings.samples;
    for s in 0..samples {
        sample_block(scene, camera, settings, packets, pixels, s, stats, &mut l[..n]);
        for k in 0..n {
            sum[k] += l[k];
            sum64[k] += l[k].as_dvec3();
        }
    }
    for k in 0..n {
        out[k] = mean(sum[k], sum64[k], samples);
    }
}
