//! `glint render --tile I/N` and `--frame K`: the work of one render-farm task.
//!
//! A tile renders only its own rows and writes them as an OpenEXR part
//! ([`glint::parts`]) for `glint merge`; a frame renders the scene's `[animation]` camera
//! at frame K. Both fill a run of `#` in the output's file name with the number (the
//! frame, else the tile index), zero-padded to the run's length, as Blender does:
//! `-o out/frame_####.png --frame 7` writes `out/frame_0007.png`. With both, the name
//! needs two runs: the last takes the tile, the one before it the frame.
//!
//! The summary line also gives the time of each phase, so a farm's per-task overhead
//! (parse, scene build with its BVH, write) can be set against its render time.

use crate::cli::RenderArgs;
use crate::progress::Progress;
use crate::render_cmd::{Load, apply_overrides, check_film_size, peak_memory, summary};
use anyhow::{Context, Result, bail};
use glint::output::{ImageFormat, write_image};
use glint::parts::{PartInfo, scene_hash, settings_text, write_part};
use glint::tiles::{TileSpec, array_index, render_rows};
use glint::{RenderOptions, SceneDesc};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Where the built-in scene would live; only used in messages.
const DEFAULT_SCENE_PATH: &str = "scenes/default.toml";

fn env(name: &str) -> Option<String> {
    std::env::var(name).ok()
}

/// Runs `glint render` with `--tile` and/or `--frame`.
pub fn render(args: &RenderArgs) -> Result<()> {
    let start = Instant::now();
    let format = ImageFormat::from_path(&args.output)?;
    let tile = args.tile.as_deref().map(|t| TileSpec::parse(t, env)).transpose();
    let tile = tile.map_err(|e| anyhow::anyhow!("--tile: {e}"))?;
    if tile.is_some() && format != ImageFormat::Exr {
        bail!(
            "--tile writes an OpenEXR part for `glint merge`: {} must end in .exr",
            args.output.display()
        );
    }

    let (bytes, path) = read_scene_bytes(args.scene.as_deref())?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        glint::SceneError::new(&path, 0, format!("the scene file is not UTF-8: {e}"))
    })?;
    let mut desc = glint::desc::parse_str(text, &path)?;
    apply_overrides(&mut desc.render, args);
    check_film_size(desc.render.width, desc.render.height)?;
    let frame = match args.frame.as_deref() {
        None => None,
        Some(k) => Some(apply_frame(&mut desc, k)?),
    };
    if let Some(tile) = tile {
        tile.check_fits(desc.render.height).map_err(|e| anyhow::anyhow!("--tile: {e}"))?;
    }
    let output = match (frame, tile) {
        // Each tile of each frame needs its own file: the last run of # takes the tile.
        (Some(k), Some(t)) => {
            let name = args.output.file_name().map(|n| n.to_string_lossy()).unwrap_or_default();
            if hash_runs(&name) < 2 {
                bail!(
                    "with both --frame and --tile, -o needs two runs of #, the frame's and the \
                     tile's (frame_####_tile_##.exr), so that no two tasks write one file"
                );
            }
            fill_number(&fill_number(&args.output, Some(t.index)), Some(k))
        }
        (k, t) => fill_number(&args.output, k.or(t.map(|t| t.index))),
    };
    let parsed = start.elapsed().as_secs_f64();

    let scene = glint::Scene::build(&desc)?;
    // The frame's camera: `desc.camera` is already the animation's at this frame.
    let camera = glint::Camera::of(&desc);
    let built = start.elapsed().as_secs_f64();

    let progress = Progress::for_stderr();
    let report = |done, total| progress.update(done, total);
    let (width, height) = (desc.render.width, desc.render.height);
    let (line, stats) = match tile {
        Some(tile) => {
            let rows: Vec<u32> = tile.rows(height).collect();
            let rendered =
                render_rows(&scene, &camera, &desc.render, &rows, args.threads, Some(&report));
            progress.finish();
            let (pixels, stats) = rendered?;
            let (settings, settings_hash) = settings_text(&desc.render, frame);
            let info = PartInfo {
                width,
                height,
                tile,
                frame,
                scene_hash: scene_hash(&desc, &bytes).map_err(anyhow::Error::msg)?,
                settings_hash,
                settings,
                exposure: desc.render.exposure,
                pixels_hash: 0,
            };
            write_part(&output, &info, &pixels)?;
            let load = Load { seconds: built, peak_bytes: peak_memory() };
            let line = format!(
                "{} (tile {tile}, {} rows)",
                summary(&output, width, height, desc.render.samples, &stats, &load),
                rows.len()
            );
            (line, stats)
        }
        None => {
            let options = RenderOptions {
                threads: args.threads,
                progress: Some(&report),
                packets: args.packets,
            };
            let rendered = glint::render(&scene, &camera, &desc.render, &options);
            progress.finish();
            let (film, stats) = rendered?;
            write_image(&output, &film, desc.render.exposure)?;
            let load = Load { seconds: built, peak_bytes: peak_memory() };
            (summary(&output, width, height, desc.render.samples, &stats, &load), stats)
        }
    };
    let total = start.elapsed().as_secs_f64();
    if stats.non_finite > 0 {
        eprintln!(
            "warning: {} samples were NaN or infinite and were replaced by black",
            stats.non_finite
        );
    }
    let frame_text = frame.map_or(String::new(), |k| format!(", frame {k}"));
    writeln!(
        std::io::stdout().lock(),
        "{line}{frame_text}; phases: parse {parsed:.3} s, build {:.3} s, render {:.3} s, \
         write {:.3} s, total {total:.3} s",
        built - parsed,
        stats.seconds,
        (total - built - stats.seconds).max(0.0),
    )?;
    Ok(())
}

/// The scene's bytes (hashed into a part) and the path used in messages.
fn read_scene_bytes(path: Option<&Path>) -> Result<(Vec<u8>, PathBuf), glint::SceneError> {
    match path {
        Some(path) => {
            let bytes = std::fs::read(path).map_err(|e| {
                glint::SceneError::new(path, 0, format!("cannot read the scene file: {e}"))
            })?;
            Ok((bytes, path.to_path_buf()))
        }
        None => Ok((glint::DEFAULT_SCENE.as_bytes().to_vec(), DEFAULT_SCENE_PATH.into())),
    }
}

/// Puts frame `k` (a number or `auto`) of the scene's `[animation]` into its camera.
fn apply_frame(desc: &mut SceneDesc, k: &str) -> Result<u32> {
    let Some(animation) = &desc.animation else {
        bail!("--frame: {} has no [animation] table", desc.file.display());
    };
    let frame = match k.trim() {
        "auto" => array_index(&env).map_err(|e| anyhow::anyhow!("--frame: {e}"))?,
        n => n.parse().with_context(|| format!("--frame: '{n}' is not a frame number"))?,
    };
    if frame >= animation.frames {
        bail!(
            "--frame: {} has {} frames, numbered 0 to {}; {frame} is past the end",
            desc.file.display(),
            animation.frames,
            animation.frames - 1
        );
    }
    desc.camera = animation.camera(&desc.camera, frame);
    Ok(frame)
}

/// `path` with the last run of `#` in its file name replaced by `number`, zero-padded to
/// the run's length (longer numbers are written whole). Directories are left alone.
pub fn fill_number(path: &Path, number: Option<u32>) -> PathBuf {
    let (Some(number), Some(name)) = (number, path.file_name().and_then(|n| n.to_str())) else {
        return path.to_path_buf();
    };
    let Some(end) = name.rfind('#') else {
        return path.to_path_buf();
    };
    let start = name[..end].rfind(|c| c != '#').map_or(0, |i| i + 1);
    let digits = end + 1 - start;
    let filled = format!("{}{number:0digits$}{}", &name[..start], &name[end + 1..]);
    path.with_file_name(filled)
}

/// How many separate runs of `#` `name` has.
fn hash_runs(name: &str) -> usize {
    name.split(|c| c != '#').filter(|run| !run.is_empty()).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hashes_fill_with_the_number() {
        let fill = |p: &str, n| fill_number(Path::new(p), n).to_string_lossy().into_owned();
        assert_eq!(fill("out/frame_####.png", Some(7)), "out/frame_0007.png");
        assert_eq!(fill("out/frame_##.png", Some(1234)), "out/frame_1234.png");
        assert_eq!(fill("#.exr", Some(3)), "3.exr");
        // Only the last run, and only in the file name.
        assert_eq!(fill("a#/b_##_v##.png", Some(5)), "a#/b_##_v05.png");
        assert_eq!(fill("out/frame.png", Some(5)), "out/frame.png");
        assert_eq!(fill("out/frame_####.png", None), "out/frame_####.png");
        assert_eq!(
            (hash_runs("a_##_b_#.exr"), hash_runs("a##.exr"), hash_runs("a.exr")),
            (2, 1, 0)
        );
    }
}
