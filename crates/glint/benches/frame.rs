//! Frames per second and Mrays/s of whole renders, median of several runs.
//!
//! `cargo bench -p glint --bench frame [-- SCENE.toml [RUNS [THREADS]]]`; the default is
//! `scenes/default.toml` at its own 512x512, 1 sample, max_depth 8, 25 runs, every core.
//! The scene is searched through its aggregate, one tree (a small scene's is one leaf):
//! there is no second path to switch to. Whitted's camera and shadow rays go in packets
//! where the renderer chooses them (`Packets::Auto`, printed with the scene);
//! `GLINT_PACKETS=1` traces them as packets for any scene, `GLINT_PACKETS=0` one by one.
//!
//! Cargo runs a benchmark in its crate's folder, not where `cargo bench` was typed, so a
//! relative `SCENE.toml` that is not found there is taken from the workspace root, where
//! the README's commands run.

use std::path::{Path, PathBuf};
use std::time::Instant;

/// Print `msg` and stop with status 2, as the command line does on bad arguments.
fn fail(msg: impl std::fmt::Display) -> ! {
    eprintln!("frame bench: {msg}");
    std::process::exit(2)
}

/// The scene file `arg` names: as given where it exists, else from the workspace root.
fn scene_file(arg: &str) -> PathBuf {
    let given = PathBuf::from(arg);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    if given.is_relative() && !given.exists() && root.join(&given).exists() {
        root.join(given)
    } else {
        given
    }
}

/// Positional argument `i` as a number of at least 1, or `None` where it is absent.
fn count(args: &[String], i: usize, what: &str) -> Option<usize> {
    let arg = args.get(i)?;
    match arg.parse::<usize>() {
        Ok(n) if n >= 1 => Some(n),
        _ => fail(format!("{what} must be a whole number of at least 1, not {arg:?}")),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let scene_path = args.first().map(|a| scene_file(a)).unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml")
    });
    let runs = count(&args, 1, "RUNS").unwrap_or(25);
    let threads = count(&args, 2, "THREADS");
    let shown = args.first().map_or("scenes/default.toml", String::as_str);

    let desc = glint::desc::parse_file(&scene_path).unwrap_or_else(|e| fail(e));
    let scene = glint::Scene::build(&desc).unwrap_or_else(|e| fail(e));
    // Whitted's packet path (the same image), to compare the two: `GLINT_PACKETS=1` for
    // packets, `0` for single rays; unset, the renderer's own choice (`Packets::Auto`).
    let packets = match std::env::var("GLINT_PACKETS").as_deref() {
        Ok("0") => glint::Packets::Off,
        Ok(_) => glint::Packets::On,
        Err(_) => glint::Packets::Auto,
    };
    // One pool of render threads for every frame, as `glint view` keeps one.
    let mut renderer = glint::render::Renderer::new(threads).unwrap_or_else(|e| fail(e));
    renderer.packets = packets;
    let camera = glint::Camera::of(&desc);
    // Warm-up: page in the film and start the threads.
    let (_, stats) = renderer.render(&scene, &camera, &desc.render, None);
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            let (film, _) = renderer.render(&scene, &camera, &desc.render, None);
            std::hint::black_box(film);
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    println!(
        "{}: {}x{}, {} spp, max_depth {}, {} threads, {} runs, tree of {} nodes, {}",
        shown,
        desc.render.width,
        desc.render.height,
        desc.render.samples,
        desc.render.max_depth,
        threads.map_or_else(|| rayon::current_num_threads().to_string(), |t| t.to_string()),
        runs,
        scene.aggregate().nodes(),
        if packets.for_scene(&scene) { "packets" } else { "single rays" }
    );
    println!(
        "median {:.2} ms ({:.1} frames/s; min {:.2} ms, max {:.2} ms), {} rays/frame, {:.1} Mrays/s",
        median * 1e3,
        1.0 / median,
        times[0] * 1e3,
        times[times.len() - 1] * 1e3,
        stats.rays,
        stats.rays as f64 / median / 1e6
    );
}
