//! Primary rays from a camera exactly on a coordinate plane of the mesh's boxes, against
//! the same camera moved off it: the case that made denormal floats in the box test cost
//! 10x on Intel CPUs (see `Node::entry` in `accel/bvh.rs`). The two figures should agree.
//!
//! `cargo bench -p glint --bench plane_camera [-- MESH.obj [FRAMES]]`; the default mesh is
//! a grid of cubes whose faces lie on the plane z = 0, one thread, median of 9 frames,
//! for every traversal this CPU runs.

use glint::bench::{BenchOptions, BenchSetup, Kind, bench_mesh, cast, vertex_bounds};
use glint::geometry::Traversal;
use glint::math::Vec3;
use glint::obj::{ObjMesh, Records, parse};
use std::fmt::Write as _;
use std::time::Instant;

/// 40x40 cubes of side 0.5 on a 1-unit grid in x and y, each from z = -0.5 to z = 0: every
/// cube box has a face on z = 0 (and so do the inner nodes above them).
fn cubes() -> ObjMesh {
    let mut text = String::new();
    let mut n = 0;
    for i in 0..40 {
        for j in 0..40 {
            let (x, y) = (i as f32, j as f32);
            for k in 0..8 {
                let (dx, dy, dz) =
                    ((k & 1) as f32 * 0.5, (k >> 1 & 1) as f32 * 0.5, (k >> 2) as f32 * 0.5);
                let _ = writeln!(text, "v {} {} {}", x + dx, y + dy, dz - 0.5);
            }
            for f in
                [[1, 3, 4, 2], [5, 6, 8, 7], [1, 2, 6, 5], [3, 7, 8, 4], [1, 5, 7, 3], [2, 4, 8, 6]]
            {
                let _ = writeln!(text, "f {} {} {} {}", n + f[0], n + f[1], n + f[2], n + f[3]);
            }
            n += 8;
        }
    }
    parse(&text, Records::PositionsOnly).expect("the cubes parse")
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let (obj, on, off) = match args.first() {
        Some(path) => {
            let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
            let obj = parse(&text, Records::PositionsOnly).unwrap_or_else(|e| panic!("{e:?}"));
            // Sponza's camera of the README, on z = 0, and 0.01 off it.
            let t = Vec3::new(10.0, 5.0, 0.0);
            (obj, (Vec3::new(-14.0, 2.5, 0.0), t), (Vec3::new(-14.0, 2.5, 0.01), t))
        }
        None => {
            // Looking along the grid from its side, the eye on z = 0.
            let t = Vec3::new(20.0, 20.0, -0.25);
            (cubes(), (Vec3::new(-10.0, 20.0, 0.0), t), (Vec3::new(-10.0, 20.0, 0.01), t))
        }
    };
    let frames: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(9).max(1);
    let mut mesh = bench_mesh(&obj);
    for traversal in Traversal::supported() {
        mesh.set_traversal(traversal);
        let mut line = format!("{:<14}", traversal.name());
        for (label, camera) in [("on z = 0", on), ("off by 0.01", off)] {
            let options = BenchOptions { camera: Some(camera), ..Default::default() };
            let setup = BenchSetup::new(vertex_bounds(&obj), &options);
            let all = (0, 0, setup.width, setup.height);
            let mut times: Vec<f64> = (0..frames)
                .map(|_| {
                    let start = Instant::now();
                    std::hint::black_box(cast(Kind::Primary, &mesh, &setup, &[], 0, all));
                    start.elapsed().as_secs_f64()
                })
                .collect();
            times.sort_by(f64::total_cmp);
            let rays = f64::from(setup.width * setup.height);
            let _ = write!(line, "  {label}: {:6.2} Mrays/s", rays / times[frames / 2] / 1e6);
        }
        println!("{line}");
    }
}
