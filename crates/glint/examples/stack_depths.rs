//! The mesh queries of `glint bench` called from 255 stack depths, 16 bytes apart modulo a
//! 4 KiB page, each timed on one thread (the least of 3 passes): the median, the least,
//! and the six slowest depths of each kind of ray. A traversal whose speed depends on
//! where its caller left the stack shows the same slow depths in every invocation; one
//! that does not shows the machine's noise at different depths each time.
//!
//! ```sh
//! cargo run --release -p glint --example stack_depths -- \
//!     ../shared/data/meshes/sponza.obj -14,2.5,0,10,5,0
//! ```
//!
//! Before the traversals realigned their frames (`CacheLine` in `accel/wide.rs`),
//! Sponza's camera packets ran 1.3-1.5 times slower at three depths and its shadow
//! packets 1.4 times slower at two, the same depths in three invocations (Zen 5).
use glam::Vec3A;
use glint::bench::{
    BenchOptions, BenchSetup, Kind, cast, cast_packets, primary_hits, vertex_bounds,
};
use glint::geometry::Mesh;
use std::hint::black_box;
use std::time::Instant;

/// One kind of ray over the whole image: its name and its cast (the count it finds).
type KindCast<'a> = (&'static str, Box<dyn Fn() -> u64 + 'a>);

/// `f` called `k` frames deeper than `deep(0, f)` calls it; its result, and the address
/// of the deepest frame's pad (where the stack stood).
#[inline(never)]
fn deep(k: usize, f: &dyn Fn() -> u64) -> (u64, usize) {
    let pad = [0u8; 16];
    black_box(&pad);
    let (r, at) = if k == 0 { (f(), pad.as_ptr() as usize) } else { deep(k - 1, f) };
    // Used after the call, so that the call is not a tail call and each level keeps its frame.
    (r + u64::from(black_box(&pad)[0]), at)
}

fn camera(text: &str) -> Result<(Vec3A, Vec3A), String> {
    let v: Vec<f32> = text
        .split(',')
        .map(|x| x.trim().parse::<f32>().map_err(|e| format!("camera {text:?}: {e}")))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [px, py, pz, tx, ty, tz] => Ok((Vec3A::new(px, py, pz), Vec3A::new(tx, ty, tz))),
        _ => Err(format!("camera {text:?}: six numbers px,py,pz,tx,ty,tz")),
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        return Err("usage: stack_depths MESH.obj [px,py,pz,tx,ty,tz]".into());
    };
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let obj = glint::obj::parse(&text, glint::obj::Records::PositionsOnly)
        .map_err(|e| format!("{path}: {e}"))?;
    let camera = args.get(1).map(|c| camera(c)).transpose()?;
    let setup =
        BenchSetup::new(vertex_bounds(&obj), &BenchOptions { camera, ..Default::default() });
    let mesh = glint::bench::bench_mesh(&obj);
    let (w, h) = (setup.width, setup.height);
    let mut hits = vec![None; (w * h) as usize];
    primary_hits(&mesh, &setup, &mut hits, (0, h));
    let image = (0, 0, w, h);
    let (m, s, hits): (&Mesh, &BenchSetup, &[_]) = (&mesh, &setup, &hits);
    let kinds: [KindCast; 4] = [
        ("primary", Box::new(|| cast(Kind::Primary, m, s, hits, 0, image).0)),
        ("shadow", Box::new(|| cast(Kind::Shadow, m, s, hits, 0, image).0)),
        ("primary packets", Box::new(|| cast_packets(Kind::Primary, m, s, hits, 0, image).0)),
        ("shadow packets", Box::new(|| cast_packets(Kind::Shadow, m, s, hits, 0, image).0)),
    ];
    let base = deep(0, &|| 0).1;
    let frame = base - deep(1, &|| 0).1;
    // Depths that reach every 16-byte position of a page once where the frame is an odd
    // multiple of 16 (48 bytes here); fewer positions otherwise.
    let depths = 255;
    let at = |k: usize| (base - k * frame) % 4096;
    println!("{path}: one level {frame} bytes, {depths} depths, least of 3 passes each");
    for (name, cast) in &kinds {
        let mut ms = vec![f64::INFINITY; depths];
        for _ in 0..3 {
            for (k, t) in ms.iter_mut().enumerate() {
                let start = Instant::now();
                black_box(deep(k, &**cast));
                *t = t.min(start.elapsed().as_secs_f64() * 1e3);
            }
        }
        let mut order: Vec<usize> = (0..depths).collect();
        order.sort_by(|&a, &b| ms[b].total_cmp(&ms[a]));
        let median = ms[order[depths / 2]];
        let slowest: Vec<String> =
            order[..6].iter().map(|&k| format!("{}:{:.1}", at(k), ms[k])).collect();
        println!(
            "{name:16} median {median:6.2} ms, least {:6.2}; slowest (stack mod 4096: ms) {}",
            ms[order[depths - 1]],
            slowest.join(" ")
        );
    }
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("stack_depths: {e}");
        std::process::exit(1);
    }
}
