//! The command line, as clap types: what every option means lives in its doc comment,
//! which is also its `--help` text.

use clap::builder::RangedU64ValueParser;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// The largest image side `--width` and `--height` accept.
pub const MAX_SIDE: u32 = 32768;

/// The most worker threads `--threads` accepts: the library's limit
/// ([`glint::pool::MAX_THREADS`]), checked while parsing.
pub const MAX_THREADS: u64 = glint::pool::MAX_THREADS as u64;

const LONG_ABOUT: &str = "\
glint is a small, fast ray tracer. It reads a scene described in a TOML file \
(camera, lights, materials, objects) and renders it to an image file, using either \
Whitted ray tracing (shadows, mirrors, glass) or unbiased path tracing. It writes \
PNG (8-bit sRGB), OpenEXR or PFM (32-bit float linear) images; `glint render --help` \
tells more.

The scene file format is documented in docs/scene-format.md.";

const AFTER_LONG_HELP: &str = "\
Examples:
  glint render                          render the built-in default scene to glint.png
  glint render scenes/cornell.toml -o cornell.exr
  glint render scene.toml --width 1920 --height 1080 --samples 64 --threads 8
  glint view scenes/default.toml        open the interactive viewer (`glint view --help`)
  glint bench bunny.obj --threads 2     time rays on a mesh
  glint render scene.toml --tile auto/16 -o parts/tile_##.exr   one task of a farm
  glint merge parts/tile_*.exr -o still.png                      its tiles put together
  glint render anim.toml --frame 7 -o out/frame_####.png         frame 7 of an animation

Exit status: 0 on success, 1 when the scene, the render or the image fails,
2 when the command line itself is wrong.";

/// glint: a ray tracer that renders TOML scene files to PNG, EXR or PFM images.
#[derive(Debug, Parser)]
#[command(
    name = "glint",
    version,
    long_about = LONG_ABOUT,
    after_long_help = AFTER_LONG_HELP,
    arg_required_else_help = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// What glint is asked to do.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render a scene file (or the built-in default scene) to an image file.
    #[command(long_about = RENDER_LONG_ABOUT, after_long_help = RENDER_AFTER_LONG_HELP)]
    Render(RenderArgs),
    /// Open the interactive viewer: the scene ray traced live beside a 2D debug slice.
    #[command(long_about = VIEW_LONG_ABOUT, after_long_help = view_after_long_help())]
    View(ViewArgs),
    /// Time primary, shadow and diffuse rays on one OBJ mesh, as docs/bench-rays.md
    /// defines them, and print the checksums that show which geometry was hit.
    #[command(long_about = BENCH_LONG_ABOUT)]
    Bench(BenchArgs),
    /// Merge the OpenEXR parts of `glint render --tile` into one image, checked first.
    #[command(long_about = crate::merge_cmd::MERGE_LONG_ABOUT)]
    Merge(crate::merge_cmd::MergeArgs),
}

const VIEW_LONG_ABOUT: &str = "\
Open a 1024x512 window on a scene file (or, without one, the built-in default scene).

Left: the scene ray traced live at 512x512 by the same code as `glint render` \
(the file's width and height are replaced by 512x512). While the camera is still the \
image refines, one sample pass per frame; while it moves the resolution drops to \
256x256 or 128x128 when needed to keep 30 frames per second, and the overlay says so.

Right: a top-down slice through the horizontal plane at the camera's height: the \
camera and its screen plane, the primitives the plane cuts, every Nth ray of the \
image's middle row with its shadow, reflected and refracted rays and the normals at \
its hits. Clicking a pixel of the 3D view shows its whole ray tree there and lists \
it (also on stdout).

The scene file is watched: save it and the view reloads; an error in it is shown \
in the window and the last good scene stays.

With --screenshot no window is opened and no display is needed: glint renders \
--frames sample passes with the camera still, writes the whole window picture and \
prints the time taken. Its left half is then the image `glint render --samples N` \
writes for the same scene (the statistics move to the right half).";

fn view_after_long_help() -> String {
    let mut text = String::from("Keys:\n");
    for (key, what) in glint_view::KEYS {
        text += &format!("  {key:<12} {what}\n");
    }
    text += "\nExamples:\n";
    text += "  glint view                               the default scene\n";
    text += "  glint view scenes/cornell.toml --threads 2\n";
    text += "  glint view --frames 16 --screenshot shot.png   headless, no display needed";
    text
}

/// `glint view`.
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// The scene file (TOML) to view and watch. Without it, the built-in default scene.
    #[arg(value_name = "SCENE")]
    pub scene: Option<PathBuf>,

    /// Headless: render this many frames (sample passes, camera still), write the
    /// picture to --screenshot and exit. At least 1.
    #[arg(long, value_name = "N", requires = "screenshot",
          value_parser = clap::value_parser!(u32).range(1..=glint_view::app::MAX_SAMPLES as i64))]
    pub frames: Option<u32>,

    /// Headless: write the 1024x512 window picture to this PNG file instead of opening
    /// a window (after --frames frames, 1 by default).
    #[arg(long, value_name = "OUT.png")]
    pub screenshot: Option<PathBuf>,

    /// Worker threads, 1 to 1024. By default glint uses every core.
    #[arg(long, value_name = "N",
          value_parser = RangedU64ValueParser::<usize>::new().range(1..=MAX_THREADS))]
    pub threads: Option<usize>,
}

const BENCH_LONG_ABOUT: &str = "\
Time primary, shadow and diffuse rays on one triangle mesh (Wavefront OBJ; only its v \
and f records count), exactly as the mesh benchmark's definition says, so that the \
figures can be set beside any other ray tracer's casting the same rays.

Prints the triangle count, the BVH build time (median of 3) and memory, Mrays/s for each \
kind of ray (rays of one frame over the median time of the timed frames, after one \
warm-up frame, on 16x16 tiles handed out to the threads one at a time), and the \
checksums: primary hits, sum of their triangle ids, occluded shadow rays, diffuse hits \
and the sum of their ids (frame 0).";

/// `glint bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// The mesh (Wavefront OBJ).
    #[arg(value_name = "MESH.obj")]
    pub mesh: PathBuf,

    /// Image width in pixels (1 to 32768).
    #[arg(long, value_name = "PIXELS", default_value_t = 512,
          value_parser = clap::value_parser!(u32).range(1..=MAX_SIDE as i64))]
    pub width: u32,

    /// Image height in pixels (1 to 32768).
    #[arg(long, value_name = "PIXELS", default_value_t = 512,
          value_parser = clap::value_parser!(u32).range(1..=MAX_SIDE as i64))]
    pub height: u32,

    /// Vertical field of view in degrees, > 0 and < 180.
    #[arg(long, value_name = "DEGREES", default_value_t = 45.0, value_parser = parse_fov)]
    pub fov: f32,

    /// Camera position and target, instead of framing the mesh from +z.
    #[arg(long, value_name = "PX,PY,PZ,TX,TY,TZ", allow_hyphen_values = true,
          value_parser = parse_numbers::<6>)]
    pub camera: Option<[f32; 6]>,

    /// Position of the point light, instead of above the mesh.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true,
          value_parser = parse_numbers::<3>)]
    pub light: Option<[f32; 3]>,

    /// Timed frames of each kind of ray, after one warm-up frame.
    #[arg(long, value_name = "N", default_value_t = 16,
          value_parser = clap::value_parser!(u32).range(1..))]
    pub frames: u32,

    /// Worker threads, 1 to 1024. By default glint uses every core.
    #[arg(long, value_name = "N",
          value_parser = RangedU64ValueParser::<usize>::new().range(1..=MAX_THREADS))]
    pub threads: Option<usize>,

    /// Print the results as one JSON object instead of text.
    #[arg(long)]
    pub json: bool,

    /// How the mesh is traversed: binary, or bvh4-ISA / bvh8-ISA with ISA one of baseline,
    /// sse4.1, avx2, avx512. By default the fastest this CPU runs.
    #[arg(long, value_name = "NAME", value_parser = parse_traversal)]
    pub traversal: Option<glint::geometry::Traversal>,

    /// Run the worker threads with flush-to-zero and denormals-are-zero.
    #[arg(long)]
    pub ftz: bool,

    /// How good a BVH to build: fast (binned SAH, 8 bins at big nodes), sah (32 bins, the
    /// default, as for every mesh of a scene) or spatial (spatial splits, SBVH: a slower
    /// build and fewer triangle tests on meshes of long thin triangles such as Sponza).
    #[arg(long, value_name = "QUALITY", value_parser = parse_quality, default_value = "sah")]
    pub quality: glint::accel::BuildQuality,

    /// Also print node visits and triangle tests per ray of each kind.
    #[arg(long)]
    pub stats: bool,
}

/// A build quality by name.
fn parse_quality(text: &str) -> Result<glint::accel::BuildQuality, String> {
    glint::accel::BuildQuality::from_name(text)
        .ok_or_else(|| format!("unknown quality {text:?} (fast, sah, spatial)"))
}

/// A traversal name, one this CPU can run.
fn parse_traversal(text: &str) -> Result<glint::geometry::Traversal, String> {
    let t = glint::geometry::Traversal::from_name(text)
        .ok_or_else(|| format!("unknown traversal {text:?} (binary, bvh4-ISA, bvh8-ISA)"))?;
    if !glint::geometry::Traversal::supported().contains(&t) {
        return Err(format!("{text}: this CPU cannot run it"));
    }
    Ok(t)
}

/// `N` finite numbers separated by commas.
fn parse_numbers<const N: usize>(text: &str) -> Result<[f32; N], String> {
    let parts: Vec<&str> = text.split(',').collect();
    if parts.len() != N {
        return Err(format!("expected {N} numbers separated by commas, got '{text}'"));
    }
    let mut out = [0.0f32; N];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = p.trim().parse().map_err(|_| format!("'{p}' is not a number"))?;
        if !o.is_finite() {
            return Err(format!("'{p}' is not a finite number"));
        }
    }
    Ok(out)
}

fn parse_fov(text: &str) -> Result<f32, String> {
    let fov: f32 = text.parse().map_err(|_| format!("'{text}' is not a number"))?;
    if fov > 0.0 && fov < 180.0 {
        Ok(fov)
    } else {
        Err(format!("the field of view must be > 0 and < 180 degrees, got '{text}'"))
    }
}

const RENDER_LONG_ABOUT: &str = "\
Render a scene file (or, without one, the built-in default scene) to an image file.

The options below override the scene file's [render] table for this run only. \
The scene file format is documented in docs/scene-format.md.

The output format follows the file extension:
  .png   8-bit sRGB: the radiance clamped to [0, 1], then sRGB-encoded
  .exr   OpenEXR, 32-bit float linear radiance, unclamped
  .pfm   portable float map, 32-bit float linear radiance, unclamped

A progress bar is shown on stderr when it is a terminal. When the render is done, \
one summary line is printed to stdout: the file, the size, the samples per pixel, \
the time and the rays cast, the time to load the scene (reading the scene file, its \
meshes, models and textures, and building the BVHs) and the process's peak memory \
(resident set high-water mark, VmHWM of /proc/self/status on Linux):
  wrote glint.png: 512x512, 1 spp, 0.42 s, 1.31 M rays, 3.12 Mrays/s, load 0.12 s, peak 330 MiB";

const RENDER_AFTER_LONG_HELP: &str = "\
Examples:
  glint render                          the default scene to glint.png
  glint render scene.toml -o out.exr    a scene to a linear float EXR
  glint render scene.toml --samples 256 --max-depth 16 --exposure 1.5 -o bright.png";

/// `glint render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The scene file (TOML) to render. Without it, glint renders its built-in default
    /// scene.
    #[arg(value_name = "SCENE")]
    pub scene: Option<PathBuf>,

    /// The image file to write. Its extension picks the format: .png, .exr or .pfm.
    /// An existing file is replaced.
    #[arg(short, long, value_name = "OUT", default_value = "glint.png")]
    pub output: PathBuf,

    /// Image width in pixels (1 to 32768), instead of the scene's.
    #[arg(long, value_name = "PIXELS",
          value_parser = clap::value_parser!(u32).range(1..=MAX_SIDE as i64))]
    pub width: Option<u32>,

    /// Image height in pixels (1 to 32768), instead of the scene's.
    #[arg(long, value_name = "PIXELS",
          value_parser = clap::value_parser!(u32).range(1..=MAX_SIDE as i64))]
    pub height: Option<u32>,

    /// Samples (rays) per pixel, at least 1, instead of the scene's. More samples mean
    /// less noise and smoother edges, and take proportionally longer.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub samples: Option<u32>,

    /// Most times a path may bounce (scatter) before it stops, at least 1, instead of the
    /// scene's. 1 means direct light at the first surface hit only.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub max_depth: Option<u32>,

    /// Random seed, instead of the scene's. The same scene, seed and samples give the
    /// same image on any number of threads.
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,

    /// Worker threads, 1 to 1024. By default glint uses every core.
    #[arg(long, value_name = "N",
          value_parser = RangedU64ValueParser::<usize>::new().range(1..=MAX_THREADS))]
    pub threads: Option<usize>,

    /// Exposure in stops, instead of the scene's: the radiance is multiplied by
    /// 2^STOPS before it is written (1 doubles it, -1 halves it).
    #[arg(long, value_name = "STOPS", allow_negative_numbers = true,
          value_parser = parse_exposure)]
    pub exposure: Option<f32>,

    /// Trace the Whitted integrator's camera rays, and the shadow rays from where they
    /// land, as packets of 4x4 pixels: `--packets=on`, `--packets=off`, or `auto` (the
    /// default: packets for the scenes they were measured faster on, a scene of spheres
    /// and planes and a scene large enough for a tree; see the README's "Speed").
    /// `--packets` alone is `on`. The image is the same bit for bit either way, exact ties
    /// between surfaces included. The path tracer always traces one ray at a time.
    #[arg(long, value_name = "WHEN", num_args = 0..=1, require_equals = true,
          default_value = "auto", default_missing_value = "on", value_parser = packets_parser())]
    pub packets: glint::Packets,

    /// Render only tile I of N (rows y with y % N == I, I from 0) and write it as an
    /// OpenEXR part for `glint merge`. `auto/N` takes I from $SLURM_ARRAY_TASK_ID or
    /// $JOB_COMPLETION_INDEX. A run of # in the output name is replaced by I.
    #[arg(long, value_name = "I/N")]
    pub tile: Option<String>,

    /// Render frame K (from 0) of the scene's [animation]. `auto` takes K from
    /// $SLURM_ARRAY_TASK_ID or $JOB_COMPLETION_INDEX. A run of # in the output name is
    /// replaced by K, zero-padded: -o out/frame_####.png.
    #[arg(long, value_name = "K")]
    pub frame: Option<String>,
}

/// A finite number of stops: `inf` or `nan` would make every pixel meaningless.
fn parse_exposure(text: &str) -> Result<f32, String> {
    let stops: f32 = text.parse().map_err(|_| format!("'{text}' is not a number"))?;
    if stops.is_finite() {
        Ok(stops)
    } else {
        Err(format!("exposure must be a finite number of stops, got '{text}'"))
    }
}

/// `--packets WHEN`: each name and what it asks for, the one place both are spelled.
const PACKETS: [(&str, glint::Packets); 3] =
    [("auto", glint::Packets::Auto), ("on", glint::Packets::On), ("off", glint::Packets::Off)];

/// Parses `--packets WHEN` by [`PACKETS`]. clap checks the word against the names first,
/// so `--help` lists them and a near miss gets a suggestion; the lookup then finds the
/// name clap accepted, and a word outside the table is an error, never a default.
fn packets_parser() -> impl clap::builder::TypedValueParser<Value = glint::Packets> {
    use clap::builder::TypedValueParser;
    let names = PACKETS.map(|(name, _)| name);
    clap::builder::PossibleValuesParser::new(names).try_map(|word| {
        let found = PACKETS.iter().find(|(name, _)| *name == word);
        found.map(|&(_, when)| when).ok_or_else(|| format!("'{word}' is not a --packets value"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_command_line_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn bench_numbers_are_checked() {
        assert_eq!(parse_numbers::<3>("1,-2, 3.5"), Ok([1.0, -2.0, 3.5]));
        assert!(parse_numbers::<3>("1,2").is_err());
        assert!(parse_numbers::<3>("1,2,x").is_err());
        assert!(parse_numbers::<3>("1,2,inf").is_err());
        assert!(parse_fov("0").is_err() && parse_fov("180").is_err() && parse_fov("45").is_ok());
    }

    #[test]
    fn packets_are_auto_unless_asked_and_take_no_value_without_an_equals_sign() {
        let parse = |args: &[&str]| match Cli::try_parse_from(args).map(|c| c.command) {
            Ok(Command::Render(r)) => Ok((r.packets, r.scene)),
            Ok(other) => panic!("not a render: {other:?}"),
            Err(e) => Err(e.kind()),
        };
        let scene = Some(PathBuf::from("s.toml"));
        assert_eq!(
            parse(&["glint", "render", "s.toml"]),
            Ok((glint::Packets::Auto, scene.clone()))
        );
        // `--packets` before the scene file must not take the file for its value.
        let on = Ok((glint::Packets::On, scene.clone()));
        assert_eq!(parse(&["glint", "render", "--packets", "s.toml"]), on);
        let off = Ok((glint::Packets::Off, scene.clone()));
        assert_eq!(parse(&["glint", "render", "--packets=off", "s.toml"]), off);
        let auto = Ok((glint::Packets::Auto, scene.clone()));
        assert_eq!(parse(&["glint", "render", "--packets=auto", "s.toml"]), auto);
        let bad = parse(&["glint", "render", "--packets=sometimes"]);
        assert_eq!(bad, Err(clap::error::ErrorKind::InvalidValue));
    }

    #[test]
    fn exposure_must_be_finite() {
        assert_eq!(parse_exposure("-1.5"), Ok(-1.5));
        assert!(parse_exposure("inf").is_err());
        assert!(parse_exposure("NaN").is_err());
        assert!(parse_exposure("bright").is_err());
    }
}
