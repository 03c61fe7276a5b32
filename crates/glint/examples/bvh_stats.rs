//! BVH quality on the mesh benchmark's rays: the tree's SAH cost, and triangle tests per
//! primary and per shadow ray, with the single-thread speed of the same rays with and
//! without that count.
//! `cargo run --release -p glint --example bvh_stats -- MESH.obj [px,py,pz,tx,ty,tz|-] [fast|sah|spatial]`

use glint::accel::BuildQuality;
use glint::bench::{BenchOptions, BenchSetup, vertex_bounds};
use glint::geometry::{MESH_QUALITY, Mesh, RayTri};
use glint::math::Vec3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: bvh_stats MESH.obj [px,py,pz,tx,ty,tz|-] [fast|sah|spatial]";
    let path = args.get(1).ok_or(usage)?;
    let text = std::fs::read_to_string(path)?;
    let obj = glint::obj::parse(&text, glint::obj::Records::PositionsOnly)?;
    let mut options = BenchOptions::default();
    if let Some(c) = args.get(2).filter(|c| *c != "-") {
        let v: Vec<f32> = c.split(',').map(str::parse).collect::<Result<_, _>>()?;
        let [px, py, pz, tx, ty, tz] = v[..] else { return Err(usage.into()) };
        options.camera = Some((Vec3::new(px, py, pz), Vec3::new(tx, ty, tz)));
    }
    let quality = match args.get(3) {
        None => MESH_QUALITY,
        Some(name) => BuildQuality::from_name(name).ok_or(usage)?,
    };
    let at = |i: u32| obj.positions.get(i as usize).copied().unwrap_or(Vec3::NAN);
    let tris: Vec<[Vec3; 3]> =
        obj.triangles.iter().map(|t| [at(t[0].v), at(t[1].v), at(t[2].v)]).collect();
    let start = std::time::Instant::now();
    let mesh = Mesh::from_triangles_with(&tris, quality);
    let build_ms = start.elapsed().as_secs_f64() * 1e3;
    let setup = BenchSetup::new(vertex_bounds(&obj), &options);
    let (mut tests, mut shadow_tests, mut rays, mut shadow_rays) = (0u64, 0u64, 0u64, 0u64);
    let start = std::time::Instant::now();
    for y in 0..options.height {
        for x in 0..options.width {
            let ray = setup.primary(x, y);
            let rt = RayTri::new(&ray);
            let mut hit = None;
            mesh.bvh().intersect(&ray, f32::INFINITY, |slot, t_max| {
                tests += 1;
                let h = rt.intersect(mesh.triangle(slot)?, t_max, slot)?;
                hit = Some(h);
                Some(h.t)
            });
            rays += 1;
            let Some(h) = hit else { continue };
            let p = setup.primary_hit(&ray, h.t, mesh.triangle(h.part).ok_or("no triangle")?);
            let (shadow, t_max) = setup.shadow(&p);
            let rt = RayTri::new(&shadow);
            mesh.bvh().occluded(&shadow, t_max, |slot, t_max| {
                shadow_tests += 1;
                mesh.triangle(slot).is_some_and(|t| rt.intersect(t, t_max, slot).is_some())
            });
            shadow_rays += 1;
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
    let bvh = mesh.bvh();
    let leaves = bvh.nodes.iter().filter(|n| n.count() > 0).count();
    println!(
        "{quality:?}: built in {build_ms:.1} ms; {} triangles in {} slots, {} nodes, {leaves} leaves",
        mesh.len(),
        mesh.slots(),
        bvh.nodes.len()
    );
    println!("SAH cost {:.2}", bvh.sah_cost());
    println!("{:.2} triangle tests per primary ray", tests as f64 / rays as f64);
    println!(
        "{:.2} triangle tests per shadow ray",
        shadow_tests as f64 / shadow_rays.max(1) as f64
    );
    Ok(())
}
