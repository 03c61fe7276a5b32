//! How long a glTF takes to become a scene, and the memory it takes: `cargo run -p glint
//! --example gltf_load_time -- MODEL.glb`. Prints the time to read and decode the file
//! (`asset::gltf::load`), the time to build the scene from it (materials, BVH), and the
//! process's peak resident memory (Linux `VmHWM`).

use std::path::PathBuf;
use std::time::Instant;

fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = PathBuf::from(std::env::args().nth(1).ok_or("usage: gltf_load_time MODEL.glb")?);
    let t0 = Instant::now();
    let asset = glint::asset::gltf::load_cached(&path)?;
    let load = t0.elapsed();
    let tris: usize = asset.meshes.iter().map(|m| m.triangles.len()).sum();
    let t1 = Instant::now();
    // The same scene `glint render MODEL.glb` builds (the asset comes from the cache).
    let desc = glint::desc::parse_file(&path)?;
    let scene = glint::Scene::build(&desc)?;
    let build = t1.elapsed();
    println!(
        "{}: {tris} triangles; load {:.2} s, scene build {:.2} s, peak memory {:.0} MiB ({} primitives)",
        path.display(),
        load.as_secs_f64(),
        build.as_secs_f64(),
        peak_rss_mib().unwrap_or(f64::NAN),
        scene.primitives.len()
    );
    Ok(())
}
