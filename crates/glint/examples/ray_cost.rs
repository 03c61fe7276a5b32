//! One kind of the mesh benchmark's rays over the whole image, on one thread, for
//! instruction counts under `valgrind --tool=callgrind --toggle-collect=ray_cost::trace`
//! (timings on a shared machine are noise; instruction counts are not).
//! `cargo run --release -p glint --example ray_cost -- MESH.obj primary|shadow|diffuse
//! [px,py,pz,tx,ty,tz] [packets]`

use glint::bench::{BenchOptions, BenchSetup, Kind, PrimaryHit, bench_mesh, cast, vertex_bounds};
use glint::geometry::{Mesh, NO_PART};
use glint::math::Vec3;

/// The rays, all of them; kept out of line so that callgrind can count it alone.
#[inline(never)]
fn trace(
    kind: Kind,
    mesh: &Mesh,
    setup: &BenchSetup,
    hits: &[Option<PrimaryHit>],
    packets: bool,
) -> (u64, u64) {
    let all = (0, 0, setup.width, setup.height);
    if packets {
        return glint::bench::cast_packets(kind, mesh, setup, hits, 0, all); // packets
    }
    cast(kind, mesh, setup, hits, 0, all)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: ray_cost MESH.obj primary|shadow|diffuse [px,py,pz,tx,ty,tz] [packets]";
    let (path, kind) = (args.get(1).ok_or(usage)?, args.get(2).ok_or(usage)?);
    let kind = match kind.as_str() {
        "primary" => Kind::Primary,
        "shadow" => Kind::Shadow,
        "diffuse" => Kind::Diffuse,
        _ => return Err(usage.into()),
    };
    let text = std::fs::read_to_string(path)?;
    let obj = glint::obj::parse(&text, glint::obj::Records::PositionsOnly)?;
    let mut options = BenchOptions::default();
    if let Some(c) = args.get(3).filter(|a| a.contains(',')) {
        let v: Vec<f32> = c.split(',').map(|s| s.parse()).collect::<Result<_, _>>()?;
        if v.len() != 6 {
            return Err("the camera is 6 numbers".into());
        }
        options.camera = Some((Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5])));
    }
    let packets = args.iter().skip(3).any(|a| a == "packets");
    let mesh = bench_mesh(&obj);
    let setup = BenchSetup::new(vertex_bounds(&obj), &options);
    let hits: Vec<Option<PrimaryHit>> = (0..setup.height)
        .flat_map(|y| (0..setup.width).map(move |x| (x, y)))
        .map(|(x, y)| {
            let ray = setup.primary(x, y);
            let h = mesh.intersect(&ray, f32::INFINITY, NO_PART)?;
            Some(setup.primary_hit(&ray, h.t, mesh.triangle(h.part)?))
        })
        .collect();
    let rays = match kind {
        Kind::Primary => hits.len(),
        _ => hits.iter().flatten().count(),
    };
    let (count, ids) = trace(kind, &mesh, &setup, &hits, packets);
    println!("{rays} rays, {count} hits, id sum {ids}");
    Ok(())
}
