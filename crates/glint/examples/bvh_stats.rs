//! Triangle tests per primary ray of the mesh benchmark, a measure of BVH quality, and
//! the single-thread speed of the same rays with and without that count.
//! `cargo run --release -p glint --example bvh_stats -- MESH.obj [px,py,pz,tx,ty,tz]`

use glint::bench::{BenchOptions, BenchSetup, bench_mesh, vertex_bounds};
use glint::geometry::RayTri;
use glint::math::Vec3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).ok_or("usage: bvh_stats MESH.obj [px,py,pz,tx,ty,tz]")?;
    let text = std::fs::read_to_string(path)?;
    let obj = glint::obj::parse(&text, glint::obj::Records::PositionsOnly)?;
    let mut options = BenchOptions::default();
    if let Some(c) = args.get(2) {
        let v: Vec<f32> = c.split(',').map(|s| s.parse().unwrap()).collect();
        options.camera = Some((Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5])));
    }
    let mesh = bench_mesh(&obj);
    let setup = BenchSetup::new(vertex_bounds(&obj), &options);
    let (mut tests, mut rays) = (0u64, 0u64);
    let start = std::time::Instant::now();
    for y in 0..options.height {
        for x in 0..options.width {
            let ray = setup.primary(x, y);
            let rt = RayTri::new(&ray);
            mesh.bvh().intersect(&ray, f32::INFINITY, |slot, t_max| {
                tests += 1;
                let tri = mesh.triangle(slot)?;
                rt.intersect(tri, t_max, slot).map(|h| h.t)
            });
            rays += 1;
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    println!("{:.2} Mrays/s on one thread, counting", rays as f64 / seconds / 1e6);
    let start = std::time::Instant::now();
    let mut hits = 0u32;
    for y in 0..options.height {
        for x in 0..options.width {
            let ray = setup.primary(x, y);
            hits += mesh.intersect(&ray, f32::INFINITY, glint::geometry::NO_PART).is_some() as u32;
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    println!(
        "{:.2} Mrays/s on one thread through Mesh::intersect ({hits} hits)",
        rays as f64 / seconds / 1e6
    );
    let nodes = mesh.bvh().nodes.len();
    let leaves = mesh.bvh().nodes.iter().filter(|n| n.count() > 0).count();
    println!("{} triangles, {nodes} nodes, {leaves} leaves", mesh.len());
    println!("{:.1} triangle tests per primary ray", tests as f64 / rays as f64);
    Ok(())
}
