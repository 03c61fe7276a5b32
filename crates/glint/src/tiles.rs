//! Tiles of a render farm: which pixels task I of N renders, and rendering only those.
//!
//! A tile is a set of whole rows, interleaved: tile `I` of `N` owns the rows `y` with
//! `y % N == I`. The cost of a path-traced image is uneven (a sky is cheap, glass under a
//! light is dear), and it changes slowly from one row to the next, so every tile gets a
//! fair share of each region. Equal horizontal strips would give one task the ceiling and
//! another the caustics. Rows also keep a part a plain rectangle of `width x rows` pixels.
//!
//! Every pixel is a pure function of (seed, pixel, sample), so the rows of tile I are bit
//! for bit the same rows of a whole-image render: [`render_rows`] computes each pixel
//! exactly as [`crate::render::Renderer::render`] does (a test holds it to that).

use crate::camera::Camera;
use crate::desc::RenderDesc;
use crate::math::Rgb;
use crate::render::{RenderStats, TileStats, pixel_mean};
use crate::scene::Scene;
use rayon::prelude::*;
use std::fmt;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// The environment variables `--tile auto/N` and `--frame auto` read, in this order:
/// a Slurm job array's task id, then a Kubernetes Indexed Job's completion index.
pub const INDEX_VARIABLES: [&str; 2] = ["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"];

/// The most tiles one image may be cut into (the largest image height).
pub const MAX_TILES: u32 = 32768;

/// Tile `index` of `count`: the rows `y` with `y % count == index`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TileSpec {
    pub index: u32,
    pub count: u32,
}

impl fmt::Display for TileSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl TileSpec {
    /// Parses `I/N` or `auto/N`; `auto` takes I from the first of [`INDEX_VARIABLES`] that
    /// `env` finds. `env` is a parameter so that tests need not change the process's
    /// environment.
    pub fn parse(text: &str, env: impl Fn(&str) -> Option<String>) -> Result<TileSpec, String> {
        let Some((index, count)) = text.split_once('/') else {
            return Err(format!("'{text}' is not I/N or auto/N (for example 3/16)"));
        };
        let count: u32 = count
            .trim()
            .parse()
            .map_err(|_| format!("'{count}' in '{text}' is not a whole number of tiles"))?;
        if count == 0 || count > MAX_TILES {
            return Err(format!("the tile count must be 1 to {MAX_TILES}, got {count}"));
        }
        let index = match index.trim() {
            "auto" => array_index(&env)?,
            i => i.parse().map_err(|_| format!("'{i}' in '{text}' is not a tile index"))?,
        };
        if index >= count {
            return Err(format!(
                "tile index {index} is out of range: {count} tiles are numbered 0 to {}",
                count - 1
            ));
        }
        Ok(TileSpec { index, count })
    }

    /// The rows of an image `height` rows high that this tile renders, top to bottom.
    pub fn rows(&self, height: u32) -> impl Iterator<Item = u32> + use<> {
        (self.index..height).step_by(self.count as usize)
    }

    /// How many rows [`TileSpec::rows`] yields.
    pub fn row_count(&self, height: u32) -> u32 {
        if self.index >= height { 0 } else { (height - self.index).div_ceil(self.count) }
    }

    /// An image of `height` rows cannot be cut into more tiles than it has rows: a task
    /// with nothing to render is a scheduling mistake worth a message, not an empty file.
    pub fn check_fits(&self, height: u32) -> Result<(), String> {
        if self.count > height {
            return Err(format!(
                "{} tiles of an image {height} rows high would leave some tiles empty; use at \
                 most {height} tiles",
                self.count
            ));
        }
        Ok(())
    }
}

/// The array index from the scheduler's environment ([`INDEX_VARIABLES`]).
pub fn array_index(env: &impl Fn(&str) -> Option<String>) -> Result<u32, String> {
    for name in INDEX_VARIABLES {
        if let Some(value) = env(name) {
            return value
                .trim()
                .parse()
                .map_err(|_| format!("${name} is '{value}', not a whole number"));
        }
    }
    Err(format!(
        "'auto' takes the index from ${} (a Slurm job array) or ${} (a Kubernetes Indexed \
         Job), and neither is set",
        INDEX_VARIABLES[0], INDEX_VARIABLES[1]
    ))
}

/// A render that could not start (the thread pool could not be made).
#[derive(Debug, thiserror::Error)]
#[error("cannot start the render threads: {0}")]
pub struct TileRenderError(String);

/// Pixels handed to a worker at a time: small enough to balance two threads on one row
/// of a narrow image, large enough that scheduling costs nothing next to tracing.
const CHUNK: usize = 64;

/// Renders the given rows of the camera's image, each whole, in the order given, into
/// `rows.len() * width` pixels. Pixel for pixel the same values as a full render.
///
/// `threads`: `None` uses every core. `progress` is called from worker threads with
/// (pixels done, pixels in all).
pub fn render_rows(
    scene: &Scene,
    camera: &Camera,
    settings: &RenderDesc,
    rows: &[u32],
    threads: Option<usize>,
    progress: Option<&(dyn Fn(u64, u64) + Sync)>,
) -> Result<(Vec<Rgb>, RenderStats), TileRenderError> {
    let pool =
        crate::pool::thread_pool(threads, false).map_err(|e| TileRenderError(e.to_string()))?;
    let start = Instant::now();
    let width = camera.width as usize;
    let height = camera.height;
    let total = (rows.len() * width) as u64;
    let done = AtomicU64::new(0);
    let mut pixels = vec![Rgb::ZERO; rows.len() * width];
    let stats = pool.install(|| {
        pixels
            .par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(chunk, out)| {
                let mut stats = TileStats::default();
                for (i, p) in out.iter_mut().enumerate() {
                    let k = chunk * CHUNK + i;
                    let (x, y) = ((k % width) as u32, rows[k / width]);
                    debug_assert!(y < height, "row {y} outside the image");
                    // `Renderer::render`'s own per-pixel function: that is what makes a part
                    // bit-identical to the whole image.
                    *p = pixel_mean(scene, camera, settings, x, y, &mut stats);
                }
                if let Some(progress) = progress {
                    let n = out.len() as u64;
                    progress(done.fetch_add(n, Ordering::Relaxed) + n, total);
                }
                stats
            })
            .reduce(TileStats::default, |mut a, b| {
                a.counters.rays += b.counters.rays;
                a.non_finite += b.non_finite;
                a
            })
    });
    let stats = RenderStats {
        rays: stats.counters.rays,
        non_finite: stats.non_finite,
        seconds: start.elapsed().as_secs_f64(),
    };
    Ok((pixels, stats))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn no_env(_: &str) -> Option<String> {
        None
    }

    #[test]
    fn tile_specs_parse_and_refuse() {
        assert_eq!(TileSpec::parse("3/16", no_env), Ok(TileSpec { index: 3, count: 16 }));
        assert_eq!(TileSpec::parse("0/1", no_env), Ok(TileSpec { index: 0, count: 1 }));
        for bad in ["16/16", "3", "a/4", "1/0", "-1/4", "1/x", "1/40000", ""] {
            assert!(TileSpec::parse(bad, no_env).is_err(), "{bad} was accepted");
        }
        let message = TileSpec::parse("5/4", no_env).unwrap_err();
        assert!(message.contains("0 to 3"), "{message}");
    }

    #[test]
    fn auto_reads_slurm_then_kubernetes() {
        let slurm = |k: &str| (k == "SLURM_ARRAY_TASK_ID").then(|| "7".to_string());
        assert_eq!(TileSpec::parse("auto/8", slurm), Ok(TileSpec { index: 7, count: 8 }));
        let k8s = |k: &str| (k == "JOB_COMPLETION_INDEX").then(|| "2".to_string());
        assert_eq!(TileSpec::parse("auto/8", k8s), Ok(TileSpec { index: 2, count: 8 }));
        let both = |k: &str| Some(if k == "SLURM_ARRAY_TASK_ID" { "1" } else { "5" }.into());
        assert_eq!(TileSpec::parse("auto/8", both).unwrap().index, 1);
        let message = TileSpec::parse("auto/8", no_env).unwrap_err();
        assert!(message.contains("SLURM_ARRAY_TASK_ID"), "{message}");
        let junk = |_: &str| Some("x".to_string());
        assert!(TileSpec::parse("auto/8", junk).unwrap_err().contains("'x'"));
        // An index past the count is refused like a typed one.
        let big = |_: &str| Some("8".to_string());
        assert!(TileSpec::parse("auto/8", big).is_err());
    }

    #[test]
    fn tiles_cover_every_row_exactly_once() {
        for height in [1u32, 2, 7, 64, 101] {
            for count in 1..=height.min(13) {
                let mut seen = vec![0u32; height as usize];
                for index in 0..count {
                    let tile = TileSpec { index, count };
                    let rows: Vec<u32> = tile.rows(height).collect();
                    assert_eq!(rows.len() as u32, tile.row_count(height));
                    for y in rows {
                        assert_eq!(y % count, index);
                        seen[y as usize] += 1;
                    }
                }
                assert!(seen.iter().all(|&n| n == 1), "{height} rows, {count} tiles");
            }
        }
        // 10 rows in 4 tiles: 0 4 8 | 1 5 9 | 2 6 | 3 7.
        let rows = |index| TileSpec { index, count: 4 }.rows(10).collect::<Vec<_>>();
        assert_eq!(rows(1), [1, 5, 9]);
        assert_eq!(rows(3), [3, 7]);
        assert!(TileSpec { index: 0, count: 11 }.check_fits(10).is_err());
        assert!(TileSpec { index: 0, count: 10 }.check_fits(10).is_ok());
    }

    #[test]
    fn rows_render_bit_identical_to_the_whole_image() {
        // A path-traced scene with glass and an area light: every kind of random draw.
        let text = include_str!("../../../scenes/cornell_path.toml");
        let mut desc = crate::desc::parse_str(text, "cornell_path.toml".as_ref()).unwrap();
        (desc.render.width, desc.render.height, desc.render.samples) = (37, 23, 3);
        let scene = Scene::build(&desc).unwrap();
        let camera = Camera::of(&desc);
        let (film, full) =
            crate::render(&scene, &camera, &desc.render, &Default::default()).unwrap();
        let mut rays = 0;
        for index in 0..3 {
            let tile = TileSpec { index, count: 3 };
            let rows: Vec<u32> = tile.rows(23).collect();
            let (pixels, stats) =
                render_rows(&scene, &camera, &desc.render, &rows, Some(2), None).unwrap();
            rays += stats.rays;
            for (j, &y) in rows.iter().enumerate() {
                let want = &film.pixels[y as usize * 37..][..37];
                let got = &pixels[j * 37..][..37];
                let bits = |p: &Rgb| p.to_array().map(f32::to_bits);
                let same = want.iter().zip(got).all(|(a, b)| bits(a) == bits(b));
                assert!(same, "row {y} of tile {tile} differs");
            }
        }
        // The same rays are cast, split among the tiles.
        assert_eq!(rays, full.rays);
    }
}
