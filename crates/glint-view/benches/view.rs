//! Frames per second of the viewer, still and moving, and the cost of its 2D view, on the
//! headless frame path the window uses (no display needed).
//!
//! `cargo bench -p glint-view --bench view [-- SCENE.toml [FRAMES [THREADS]]]`; the default
//! is the built-in scene, 60 frames of each kind, every core.

use glint_view::app::{Input, Key, Viewer};
use std::path::PathBuf;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let scene = args.first().map(PathBuf::from);
    let frames: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(60);
    let threads: Option<usize> = args.get(2).and_then(|s| s.parse().ok());
    let mut viewer = Viewer::new(scene.as_deref(), threads).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "{}, {} frames each, {} threads",
        viewer.title(),
        frames,
        threads.map_or_else(|| rayon::current_num_threads().to_string(), |t| t.to_string())
    );

    // Still: one sample pass at 512x512 per frame, as while refining.
    viewer.frame(0.0);
    let first_2d = viewer.timings().view2d;
    let mut still = Vec::new();
    let mut compose = Vec::new();
    for _ in 0..frames {
        let t = Instant::now();
        viewer.frame(0.0);
        still.push(t.elapsed().as_secs_f64());
        compose.push(viewer.timings().compose);
    }
    let s = median(still);
    println!(
        "still:  median {:.2} ms/frame ({:.1} frames/s) at 512x512, {:.1} Mrays/s; compose {:.2} ms",
        s * 1e3,
        1.0 / s,
        viewer.timings().rays as f64 / viewer.timings().render / 1e6,
        median(compose) * 1e3
    );

    // Moving: walking and turning at a steady 30 frames/s of simulated time, so every
    // frame is a fresh render of a new camera and the 2D view is redrawn each time.
    for key in [Key::Forward, Key::TurnRight] {
        viewer.handle(Input::Press(key));
    }
    let mut moving = Vec::new();
    let mut view2d = Vec::new();
    let mut resolutions = std::collections::BTreeMap::new();
    for _ in 0..frames {
        let t = Instant::now();
        viewer.frame(1.0 / 30.0);
        moving.push(t.elapsed().as_secs_f64());
        view2d.push(viewer.timings().view2d);
        *resolutions.entry(viewer.resolution()).or_insert(0) += 1;
    }
    let m = median(moving);
    println!(
        "moving: median {:.2} ms/frame ({:.1} frames/s); frames by resolution {resolutions:?}",
        m * 1e3,
        1.0 / m
    );
    println!(
        "2D view (slice, {} ray trees, drawing): median {:.3} ms, first {:.3} ms",
        512 / 10 + 1,
        median(view2d) * 1e3,
        first_2d * 1e3
    );
    breakdown(frames);
}

/// The 2D view's parts on the default scene, each the median of `runs`.
fn breakdown(runs: usize) {
    use glint_view::{rays, scene2d, slice, view2d::View};
    let desc = glint::desc::parse_str(glint::DEFAULT_SCENE, "default.toml".as_ref()).unwrap();
    let scene = glint::Scene::build(&desc).unwrap();
    let camera = glint::Camera::of(&desc);
    let cam = &camera;
    let (min, max) = slice::bounds(&scene, cam.position);
    let view = View::fit(min, max, 512.0);
    let mut pixmap = tiny_skia::Pixmap::new(512, 512).unwrap();
    let time = |f: &mut dyn FnMut()| {
        median(
            (0..runs)
                .map(|_| {
                    let t = Instant::now();
                    f();
                    t.elapsed().as_secs_f64() * 1e3
                })
                .collect(),
        )
    };
    let cut = slice::slice(&scene, cam.position.y);
    let trees = rays::middle_row(&scene, cam, &desc.render, 10);
    let list = scene2d::build(&scene, cam, &cut, &view, &trees, None);
    let t_slice = time(&mut || drop(std::hint::black_box(slice::slice(&scene, cam.position.y))));
    let t_trees =
        time(&mut || drop(std::hint::black_box(rays::middle_row(&scene, cam, &desc.render, 10))));
    let t_build = time(&mut || {
        drop(std::hint::black_box(scene2d::build(&scene, cam, &cut, &view, &trees, None)))
    });
    let t_draw = time(&mut || scene2d::rasterise(&list, &mut pixmap, false));
    println!(
        "2D view parts: slice {t_slice:.3} ms, {} trees ({} rays) {t_trees:.3} ms, layout ({} items) {t_build:.3} ms, drawing {t_draw:.3} ms",
        trees.len(),
        trees.iter().map(|t| t.log.segments.len()).sum::<usize>(),
        list.items.len()
    );
}
