//! Primary rays traced one by one and in 4x4 packets through the scene's aggregate:
//! Mrays/s of each, the median of several alternating runs on one thread.
//!
//! `cargo run --release -p glint --example packets [-- SCENE.toml [RUNS]]`; without a
//! scene, `scenes/default.toml` and `scenes/teapot.toml`, at their own resolution.

use glam::Vec2;
use glint::Scene;
use glint::camera::Camera;
use glint::scene::{Leaving, PrimHit};
use std::path::PathBuf;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scenes: Vec<PathBuf> = match args.first() {
        Some(s) => vec![PathBuf::from(s)],
        None => vec![root.join("scenes/default.toml"), root.join("scenes/teapot.toml")],
    };
    let runs: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(9).max(1);
    for path in scenes {
        let desc = glint::desc::parse_file(&path).unwrap_or_else(|e| panic!("{e}"));
        let scene = Scene::build(&desc).unwrap_or_else(|e| panic!("{e}"));
        let camera = Camera::of(&desc);
        let (w, h) = (desc.render.width, desc.render.height);
        // The camera rays of the image in 4x4 blocks, each block's 16 rays side by side.
        let mut rays = Vec::with_capacity((w * h) as usize);
        for by in (0..h).step_by(4) {
            for bx in (0..w).step_by(4) {
                for y in by..(by + 4).min(h) {
                    for x in bx..(bx + 4).min(w) {
                        rays.push(camera.ray(x as f32 + 0.5, y as f32 + 0.5, Vec2::ZERO));
                    }
                }
            }
        }
        let mut single = vec![None; rays.len()];
        let mut packet: Vec<Option<PrimHit>> = vec![None; rays.len()];
        let (mut t_single, mut t_packet) = (Vec::new(), Vec::new());
        for _ in 0..runs {
            let start = Instant::now();
            for (r, h) in rays.iter().zip(&mut single) {
                *h = scene.intersect(r, f32::INFINITY, Leaving::NOTHING);
            }
            t_single.push(start.elapsed().as_secs_f64());
            let start = Instant::now();
            for (r, h) in rays.chunks(16).zip(packet.chunks_mut(16)) {
                scene.intersect_packet(r, f32::INFINITY, Leaving::NOTHING, h);
            }
            t_packet.push(start.elapsed().as_secs_f64());
            std::hint::black_box((&single, &packet));
        }
        let agree = single
            .iter()
            .zip(&packet)
            .filter(|(a, b)| {
                a.map(|h| (h.prim, h.hit.t.to_bits())) == b.map(|h| (h.prim, h.hit.t.to_bits()))
            })
            .count();
        let mrays = |t: f64| rays.len() as f64 / t / 1e6;
        let (s, p) = (median(t_single), median(t_packet));
        println!(
            "{}: {} primary rays ({} hit), single {:.2} Mrays/s, 4x4 packets {:.2} Mrays/s ({:.2}x); {} of {} equal",
            path.display(),
            rays.len(),
            single.iter().filter(|h| h.is_some()).count(),
            mrays(s),
            mrays(p),
            s / p,
            agree,
            rays.len()
        );
    }
}
