//! `glint render`: scene file -> SceneDesc (+ overrides) -> Scene -> Film -> image file.

use crate::cli::RenderArgs;
use crate::progress::Progress;
use anyhow::Result;
use glint::desc::{RenderDesc, SceneDesc};
use glint::output::{ImageFormat, write_image};
use glint::{RenderOptions, RenderStats};
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// Where the built-in scene would live; only used in messages.
const DEFAULT_SCENE_PATH: &str = "scenes/default.toml";

/// Runs `glint render`: renders, writes the image, prints the summary line.
pub fn run(args: &RenderArgs) -> Result<()> {
    // One task of a render farm: see farm_cmd.
    if args.tile.is_some() || args.frame.is_some() {
        return crate::farm_cmd::render(args);
    }
    let start = Instant::now();
    // A typo in the extension must not cost a whole render.
    ImageFormat::from_path(&args.output)?;

    let mut desc = read_scene(args.scene.as_deref())?;
    apply_overrides(&mut desc.render, args);
    check_film_size(desc.render.width, desc.render.height)?;

    let scene = glint::Scene::build(&desc)?;
    let load_seconds = start.elapsed().as_secs_f64();
    let progress = Progress::for_stderr();
    let report = |done, total| progress.update(done, total);
    let options =
        RenderOptions { threads: args.threads, progress: Some(&report), packets: args.packets };
    let camera = glint::Camera::of(&desc);
    let rendered = glint::render(&scene, &camera, &desc.render, &options);
    progress.finish();
    let (film, stats) = rendered?;

    let written = write_image(&args.output, &film, desc.render.exposure)?;
    if written.clamped > 0 {
        eprintln!(
            "warning: {} channel values overflowed f32 at exposure {} and were written as \
             +-3.4e38 (NaN as 0)",
            written.clamped, desc.render.exposure
        );
    }

    if stats.non_finite > 0 {
        eprintln!(
            "warning: {} samples were NaN or infinite and were replaced by black",
            stats.non_finite
        );
    }
    let load = Load { seconds: load_seconds, peak_bytes: peak_memory() };
    let line = summary(&args.output, film.width, film.height, desc.render.samples, &stats, &load);
    writeln!(std::io::stdout().lock(), "{line}")?;
    Ok(())
}

fn read_scene(path: Option<&Path>) -> Result<SceneDesc, glint::SceneError> {
    match path {
        Some(path) => glint::desc::parse_file(path),
        None => glint::desc::parse_str(glint::DEFAULT_SCENE, Path::new(DEFAULT_SCENE_PATH)),
    }
}

/// The command line wins over the file's `[render]` table.
pub(crate) fn apply_overrides(render: &mut RenderDesc, args: &RenderArgs) {
    let RenderArgs { width, height, samples, max_depth, seed, exposure, .. } = *args;
    if let Some(width) = width {
        render.width = width;
    }
    if let Some(height) = height {
        render.height = height;
    }
    if let Some(samples) = samples {
        render.samples = samples;
    }
    if let Some(max_depth) = max_depth {
        render.max_depth = max_depth;
    }
    if let Some(seed) = seed {
        render.seed = seed;
    }
    if let Some(exposure) = exposure {
        render.exposure = exposure;
    }
}

/// The parser checked the file's size; the overrides may have made it larger.
pub(crate) fn check_film_size(width: u32, height: u32) -> Result<()> {
    glint::limits::check_pixels(width, height, glint::limits::FILM_BYTES_PER_PIXEL)
        .map_err(anyhow::Error::msg)
}

/// What getting ready to render cost, for the summary line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Load {
    /// Seconds from the start of the command to the built scene: reading the scene file,
    /// its meshes, models and textures, and building every BVH.
    pub seconds: f64,
    /// The process's peak resident memory so far ([`peak_memory`]), if the system says.
    pub peak_bytes: Option<u64>,
}

/// The peak resident set size of this process so far, in bytes: `VmHWM` ("high water
/// mark") of `/proc/self/status`, which Linux keeps for the whole life of the process;
/// `None` where there is no such file (other systems).
pub(crate) fn peak_memory() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    parse_vm_hwm(&status)
}

/// `VmHWM:     338112 kB` (a tab after the colon) -> bytes.
fn parse_vm_hwm(status: &str) -> Option<u64> {
    let line = status.lines().find_map(|l| l.strip_prefix("VmHWM:"))?;
    let kib: u64 = line.trim().strip_suffix("kB")?.trim().parse().ok()?;
    kib.checked_mul(1024)
}

/// `wrote glint.png: 512x512, 1 spp, 0.42 s, 1.31 M rays, 3.12 Mrays/s, load 0.12 s,
/// peak 330 MiB[, N non-finite ...]`: the render's time and rays, then the time to load
/// and build the scene and the process's peak memory (left out where unknown).
pub(crate) fn summary(
    output: &Path,
    width: u32,
    height: u32,
    samples: u32,
    stats: &RenderStats,
    load: &Load,
) -> String {
    let mrays = stats.rays as f64 / 1e6;
    // A render too fast to time has no meaningful rate; avoid printing `inf`.
    let rate = if stats.seconds > 0.0 { mrays / stats.seconds } else { 0.0 };
    let mut line = format!(
        "wrote {}: {width}x{height}, {samples} spp, {:.2} s, {mrays:.2} M rays, {rate:.2} Mrays/s",
        output.display(),
        stats.seconds,
    );
    line += &format!(", load {:.2} s", load.seconds);
    if let Some(bytes) = load.peak_bytes {
        line += &format!(", peak {} MiB", bytes.div_ceil(1 << 20));
    }
    if stats.non_finite > 0 {
        line += &format!(", {} non-finite samples replaced by black", stats.non_finite);
    }
    line
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Cli, Command};
    use clap::Parser;

    fn render_args(argv: &[&str]) -> RenderArgs {
        let cli = Cli::try_parse_from(["glint", "render"].iter().chain(argv)).unwrap();
        match cli.command {
            Command::Render(args) => args,
            other => panic!("not a render command: {other:?}"),
        }
    }

    #[test]
    fn overrides_replace_only_what_is_given() {
        let mut render = RenderDesc::default();
        let args = render_args(&["--width", "64", "--samples", "9", "--exposure", "-2"]);
        apply_overrides(&mut render, &args);
        let expected =
            RenderDesc { width: 64, samples: 9, exposure: -2.0, ..RenderDesc::default() };
        assert_eq!(render, expected);

        let args =
            render_args(&["--height", "7", "--max-depth", "3", "--seed", "11", "--threads", "2"]);
        apply_overrides(&mut render, &args);
        assert_eq!((render.height, render.max_depth, render.seed), (7, 3, 11));
        assert_eq!(args.threads, Some(2));
    }

    #[test]
    fn out_of_range_options_are_refused() {
        for argv in [
            &["--width", "0"][..],
            &["--height", "32769"],
            &["--samples", "0"],
            &["--max-depth", "0"],
            &["--threads", "0"],
            &["--exposure", "inf"],
            &["--seed", "-1"],
        ] {
            let result = Cli::try_parse_from(["glint", "render"].iter().chain(argv));
            assert!(result.is_err(), "{argv:?} was accepted");
        }
    }

    #[test]
    fn film_memory_limit_applies_after_overrides() {
        assert!(check_film_size(512, 512).is_ok());
        // 2 GiB / 12 bytes is 178956970 pixels: 13377 x 13377 fits, 13378 x 13378 does not.
        assert!(check_film_size(13377, 13377).is_ok());
        assert!(check_film_size(13378, 13378).is_err());
        let message = check_film_size(32768, 32768).unwrap_err().to_string();
        assert!(message.contains("32768x32768") && message.contains("GiB"), "{message}");
    }

    #[test]
    fn summary_line_reads_as_documented() {
        let stats = RenderStats { rays: 1_310_000, non_finite: 0, seconds: 0.42 };
        let load = Load { seconds: 0.123, peak_bytes: Some(330 << 20) };
        assert_eq!(
            summary(Path::new("glint.png"), 512, 512, 1, &stats, &load),
            "wrote glint.png: 512x512, 1 spp, 0.42 s, 1.31 M rays, 3.12 Mrays/s, load 0.12 s, \
             peak 330 MiB"
        );
        // A peak is rounded up to whole MiB; without one the line leaves it out.
        let stats = RenderStats { rays: 5, non_finite: 3, seconds: 0.0 };
        let load = Load { seconds: 2.0, peak_bytes: None };
        assert_eq!(
            summary(Path::new("a.exr"), 2, 1, 4, &stats, &load),
            "wrote a.exr: 2x1, 4 spp, 0.00 s, 0.00 M rays, 0.00 Mrays/s, load 2.00 s, \
             3 non-finite samples replaced by black"
        );
        let load = Load { seconds: 0.0, peak_bytes: Some((1 << 20) + 1) };
        assert!(summary(Path::new("a.png"), 1, 1, 1, &stats, &load).contains(", peak 2 MiB,"));
    }

    #[test]
    fn peak_memory_is_read_from_vm_hwm() {
        let status = "Name:\tglint\nVmPeak:\t  999 kB\nVmHWM:\t   338112 kB\nVmRSS:\t 1 kB\n";
        assert_eq!(parse_vm_hwm(status), Some(338_112 * 1024));
        assert_eq!(parse_vm_hwm("VmRSS:\t1 kB\n"), None);
        assert_eq!(parse_vm_hwm("VmHWM:\tmany kB\n"), None);
        // This process has touched memory, so Linux reports a peak of some MiB.
        if cfg!(target_os = "linux") {
            assert!(peak_memory().is_some_and(|b| b > 1 << 20));
        }
    }
}
