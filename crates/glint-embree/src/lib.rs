//! glint against Embree 3 on the same rays: the rays of `glint::bench` (docs/bench-rays.md)
//! cast by both, alternately, on the same threads, with the checksums compared.
//!
//! The Embree side is behind the cargo feature `embree` (a small FFI in [`embree`] to
//! Debian's `libembree3`), so that the workspace builds and tests without it. What does not
//! need Embree (the options, the tiles, the medians, the checksum comparison) is here and
//! tested either way.
//!
//! `cargo run --release -p glint-embree --features embree -- MESH.obj [--camera ...] [--threads N]`

#[cfg(feature = "embree")]
pub mod embree;

use glint::accel::BuildQuality;
use glint::bench::Checksums;
use glint::math::Vec3;
use std::sync::atomic::{AtomicUsize, Ordering};

/// What `glint-vs-embree` is asked to do.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    pub mesh: String,
    pub camera: Option<(Vec3, Vec3)>,
    /// `None`: every core.
    pub threads: Option<usize>,
    /// Alternating runs (glint, then Embree, each time); the medians over them are shown.
    pub runs: usize,
    /// Timed frames per kind and run.
    pub frames: u32,
    /// The glint tree the rays are traced in.
    pub quality: BuildQuality,
    /// Embree's build quality: 0 low, 1 medium, 2 high.
    pub embree_quality: u32,
}

pub const USAGE: &str = "usage: glint-vs-embree MESH.obj [--camera px,py,pz,tx,ty,tz] \
[--threads N] [--runs 6] [--frames 2] [--quality fast|sah|spatial] [--embree low|medium|high]";

/// What the tool does, the first part of [`help`].
const ABOUT: &str = "glint-vs-embree: the rays of `glint bench` (docs/bench-rays.md) cast by \
glint and by Embree 3 in turns on the same threads; per ray kind the median Mrays/s of \
each, the ratio glint / Embree, single rays and packets (glint's 16 against Embree's \
rtcIntersect8/rtcOccluded8 over rows of 8 pixels and rtcIntersect16/rtcOccluded16 over 4x4 \
blocks, glint's own), both builds' times, and a check that both found the same \
checksums (it stops with status 1 where they differ).";

/// Each argument of [`USAGE`] with what it does and its default, the last part of [`help`].
const OPTIONS: &str =
    "  MESH.obj                      the mesh (OBJ), e.g. ../shared/data/meshes/bunny.obj
  --camera px,py,pz,tx,ty,tz    camera position and target (default: in front of the mesh,
                                framing it; Sponza is measured from -14,2.5,0,10,5,0)
  --threads N                   threads of both tracers (default: every core)
  --runs N                      runs of each tracer, in turns; medians over them (default 6)
  --frames N                    timed frames of each ray kind per run (default 2)
  --quality fast|sah|spatial    glint's tree (default sah)
  --embree low|medium|high      Embree's build quality (default medium)
  --help, -h                    this text";

/// What `--help` prints: what the tool does, the usage line, what each option does.
pub fn help() -> String {
    format!("{ABOUT}\n\n{USAGE}\n\n{OPTIONS}")
}

/// Whether the arguments ask for [`help`].
pub fn asks_for_help(args: &[String]) -> bool {
    args.iter().any(|a| a == "--help" || a == "-h")
}

impl Options {
    /// Parses the arguments after the program name.
    pub fn parse(args: &[String]) -> Result<Options, String> {
        let mut o = Options {
            mesh: String::new(),
            camera: None,
            threads: None,
            runs: 6,
            frames: 2,
            quality: glint::geometry::MESH_QUALITY,
            embree_quality: 1,
        };
        let mut it = args.iter();
        while let Some(a) = it.next() {
            let mut value = || it.next().ok_or(format!("{a}: a value is missing\n{USAGE}"));
            let number = |v: &str| -> Result<usize, String> {
                v.parse::<usize>()
                    .ok()
                    .filter(|&n| n > 0)
                    .ok_or(format!("{a}: {v:?} is not a positive whole number"))
            };
            match a.as_str() {
                "--camera" => {
                    let v = value()?;
                    let c: Vec<f32> = v
                        .split(',')
                        .map(|s| s.trim().parse::<f32>().map_err(|e| format!("--camera: {e}")))
                        .collect::<Result<_, _>>()?;
                    let [px, py, pz, tx, ty, tz] = c[..] else {
                        return Err(format!("--camera: six numbers, not {v:?}"));
                    };
                    if !c.iter().all(|x| x.is_finite()) || (px, py, pz) == (tx, ty, tz) {
                        return Err(
                            "--camera: finite, and the target away from the position".into()
                        );
                    }
                    o.camera = Some((Vec3::new(px, py, pz), Vec3::new(tx, ty, tz)));
                }
                "--threads" => o.threads = Some(number(value()?)?),
                "--runs" => o.runs = number(value()?)?,
                "--frames" => o.frames = number(value()?)?.min(1000) as u32,
                "--quality" => {
                    let v = value()?;
                    o.quality = BuildQuality::from_name(v)
                        .ok_or_else(|| format!("--quality: fast, sah or spatial, not {v:?}"))?;
                }
                "--embree" => {
                    o.embree_quality = match value()?.as_str() {
                        "low" => 0,
                        "medium" => 1,
                        "high" => 2,
                        v => return Err(format!("--embree: low, medium or high, not {v:?}")),
                    }
                }
                s if s.starts_with("--") => return Err(format!("unknown option {s}\n{USAGE}")),
                s if o.mesh.is_empty() => o.mesh = s.to_string(),
                s => return Err(format!("one mesh only, not also {s:?}\n{USAGE}")),
            }
        }
        if o.mesh.is_empty() {
            return Err(USAGE.into());
        }
        Ok(o)
    }
}

/// The median (the upper one of an even count); 0 for none.
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// Runs `f(x0, y0, x1, y1)` for every `tile x tile` block of a `w x h` image on every
/// thread of `pool`, blocks handed out one at a time (as `glint bench` does), and sums
/// what it returns.
pub fn tiles(
    pool: &rayon::ThreadPool,
    (w, h): (u32, u32),
    tile: u32,
    f: impl Fn((u32, u32, u32, u32)) -> (u64, u64) + Sync,
) -> (u64, u64) {
    let tiles_x = w.div_ceil(tile);
    let count = (tiles_x * h.div_ceil(tile)) as usize;
    let next = AtomicUsize::new(0);
    let sums: Vec<(u64, u64)> = pool.broadcast(|_| {
        let (mut a, mut b) = (0u64, 0u64);
        loop {
            let t = next.fetch_add(1, Ordering::Relaxed);
            if t >= count {
                return (a, b);
            }
            let (x0, y0) = ((t as u32 % tiles_x) * tile, (t as u32 / tiles_x) * tile);
            let (da, db) = f((x0, y0, (x0 + tile).min(w), (y0 + tile).min(h)));
            a += da;
            b += db;
        }
    });
    sums.iter().fold((0, 0), |s, t| (s.0 + t.0, s.1 + t.1))
}

/// Whether Embree's checksums are glint's, as docs/bench-rays.md asks: primary hits
/// exactly; the id sums, occluded and diffuse counts to 0.1% (rays that land on an edge
/// shared by two triangles may name either, and shadow and diffuse rays depend on every
/// rounding). Returns the differences when they are not.
pub fn checksums_agree(glint: &Checksums, embree: &Checksums) -> Result<(), String> {
    let close = |a: u64, b: u64| a.abs_diff(b) as f64 <= 2.0 + 1e-3 * a.max(b) as f64;
    let mut wrong = Vec::new();
    if glint.primary_hits != embree.primary_hits {
        wrong.push("primary hits");
    }
    for (name, a, b) in [
        ("primary id sum", glint.primary_id_sum, embree.primary_id_sum),
        ("occluded", glint.occluded, embree.occluded),
        ("diffuse hits", glint.diffuse_hits, embree.diffuse_hits),
        ("diffuse id sum", glint.diffuse_id_sum, embree.diffuse_id_sum),
    ] {
        if !close(a, b) {
            wrong.push(name);
        }
    }
    if wrong.is_empty() {
        Ok(())
    } else {
        Err(format!("checksums differ ({}): glint {glint:?}, Embree {embree:?}", wrong.join(", ")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn options_parse_and_name_what_is_wrong() {
        let o = Options::parse(&args("m.obj --camera -14,2.5,0,10,5,0 --threads 2")).unwrap();
        assert_eq!(o.mesh, "m.obj");
        assert_eq!(o.camera, Some((Vec3::new(-14.0, 2.5, 0.0), Vec3::new(10.0, 5.0, 0.0))));
        assert_eq!((o.threads, o.runs, o.frames, o.embree_quality), (Some(2), 6, 2, 1));
        let o = Options::parse(&args("m.obj --quality sah --embree high --runs 3")).unwrap();
        assert_eq!((o.quality, o.embree_quality, o.runs), (BuildQuality::Sah, 2, 3));
        for (bad, says) in [
            ("", "usage"),
            ("m.obj --threads 0", "--threads"),
            ("m.obj --threads", "value is missing"),
            ("m.obj --camera 1,2,3", "six numbers"),
            ("m.obj --camera 1,2,3,1,2,3", "away from"),
            ("m.obj --quality best", "--quality"),
            ("m.obj --fast", "unknown option"),
            ("a.obj b.obj", "one mesh"),
        ] {
            let e = Options::parse(&args(bad)).unwrap_err();
            assert!(e.contains(says), "{bad:?}: {e}");
        }
    }

    #[test]
    fn help_explains_every_option_of_the_usage_line() {
        assert!(asks_for_help(&args("m.obj --help")) && asks_for_help(&args("-h")));
        assert!(!asks_for_help(&args("m.obj --threads 2")));
        let options: Vec<&str> = USAGE.split(['[', ' ']).filter(|w| w.starts_with("--")).collect();
        assert_eq!(options.len(), 6, "{options:?}");
        for option in options {
            let explained = help().lines().any(|l| l.trim_start().starts_with(option));
            assert!(explained, "{option} is not explained in the help");
        }
        // The defaults the help states are the parser's.
        let o = Options::parse(&args("m.obj")).unwrap();
        assert_eq!((o.runs, o.frames, o.embree_quality, o.threads), (6, 2, 1, None));
        assert_eq!(o.quality, BuildQuality::Sah);
    }

    #[test]
    fn tiles_cover_the_image_once() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
        // Pixels and the sum of x + y over a 37 x 21 image, by hand: 777 pixels,
        // sum x = 21 * (36 * 37 / 2), sum y = 37 * (20 * 21 / 2).
        let (n, s) = tiles(&pool, (37, 21), 16, |(x0, y0, x1, y1)| {
            let mut s = 0;
            for y in y0..y1 {
                for x in x0..x1 {
                    s += u64::from(x + y);
                }
            }
            (u64::from((x1 - x0) * (y1 - y0)), s)
        });
        assert_eq!(n, 777);
        assert_eq!(s, 21 * 666 + 37 * 210);
    }

    #[test]
    fn checksums_agree_within_the_pages_tolerance() {
        let g = Checksums {
            primary_hits: 93_767,
            primary_id_sum: 1_725_465_998,
            occluded: 60_759,
            diffuse_hits: 8_763,
            diffuse_id_sum: 160_000_000,
        };
        // The README's bunny figures: Embree's id sum and occluded count differ a little.
        let e = Checksums { primary_id_sum: 1_725_464_250, occluded: 60_756, ..g };
        assert!(checksums_agree(&g, &e).is_ok());
        let e = Checksums { primary_hits: 93_766, ..g };
        assert!(checksums_agree(&g, &e).unwrap_err().contains("primary hits"));
        let e = Checksums { occluded: 60_000, ..g };
        assert!(checksums_agree(&g, &e).unwrap_err().contains("occluded"));
    }

    #[test]
    fn median_of_odd_even_and_none() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 3.0);
        assert_eq!(median(vec![]), 0.0);
    }
}
