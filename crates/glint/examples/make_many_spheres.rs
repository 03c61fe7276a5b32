//! Writes `scenes/many_spheres.toml`: 3000 small spheres in a spiral galaxy around the
//! Utah teapot (4032 triangles), over a checkerboard: over 7000 primitives, the scene that
//! shows what the scene's tree buys (`cargo bench -p glint --bench frame --
//! scenes/many_spheres.toml`).
//!
//! `cargo run -p glint --example make_many_spheres [-- OUT.toml [COUNT]]`.

use std::fmt::Write as _;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = args.first().map_or("scenes/many_spheres.toml", |s| s.as_str()).to_string();
    let count: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(3000);
    let mut t = String::new();
    let _ = writeln!(
        t,
        "# {count} spheres in a spiral around the Utah teapot (meshes/teapot.obj, {} triangles),\n\
         # over a checkerboard: a scene of thousands of primitives, searched through the BVH.\n\
         # Written by crates/glint/examples/make_many_spheres.rs; do not edit by hand.\n",
        4032
    );
    t.push_str(
        "[render]\nwidth = 640\nheight = 360\nmax_depth = 3\nbackground = [0.5, 0.6, 0.75]\n\n\
         [camera]\nposition = [0, 5, 11]\nlook_at = [0, 0.8, 0]\nfov = 45\n\n\
         [[lights]]\ntype = \"directional\"\ndirection = [-0.3, -1, -0.4]\nirradiance = [2.5, 2.4, 2.2]\n\n\
         [[lights]]\ntype = \"point\"\nposition = [0, 6, 2]\nintensity = [20, 18, 15]\n\n\
         [[textures]]\nname = \"floor\"\ntype = \"checker\"\nscale = 1\neven = [0.75, 0.75, 0.75]\nodd = [0.25, 0.25, 0.25]\n\n\
         [[materials]]\nname = \"floor\"\ntype = \"diffuse\"\nalbedo = \"floor\"\n\n\
         [[materials]]\nname = \"teapot\"\ntype = \"phong\"\nalbedo = [0.7, 0.15, 0.1]\nspecular = [0.3, 0.3, 0.3]\nexponent = 60\n\n",
    );
    let palette = [[0.9, 0.7, 0.2], [0.2, 0.5, 0.9], [0.3, 0.8, 0.4], [0.9, 0.9, 0.9]];
    for (i, c) in palette.iter().enumerate() {
        let _ = writeln!(t, "[[materials]]\nname = \"s{i}\"\ntype = \"diffuse\"\nalbedo = {c:?}\n");
    }
    t.push_str(
        "[[materials]]\nname = \"mirror\"\ntype = \"mirror\"\nreflectance = [0.9, 0.9, 0.9]\n\n\
         [[objects]]\ntype = \"plane\"\nnormal = [0, 1, 0]\nmaterial = \"floor\"\n\n\
         [[objects]]\ntype = \"mesh\"\npath = \"meshes/teapot.obj\"\nscale = 0.5\nrotate_y = -30\nmaterial = \"teapot\"\n\n\
         [[objects]]\ntype = \"sphere\"\ncenter = [2.2, 0.6, -1.5]\nradius = 0.6\nmaterial = \"mirror\"\n\n",
    );
    // A golden-angle spiral: evenly spread, no two spheres overlapping.
    for k in 0..count {
        let f = k as f64 / count as f64;
        let r = 2.2 + 4.5 * f.sqrt();
        let a = k as f64 * 2.399_963_229_728_653;
        let (x, z) = (r * a.cos(), r * a.sin() - 1.0);
        let y = 0.06 + 0.25 * (1.0 + (a * 0.37).sin()) * (1.0 - f);
        let _ = writeln!(
            t,
            "[[objects]]\ntype = \"sphere\"\ncenter = [{x:.3}, {y:.3}, {z:.3}]\nradius = 0.06\nmaterial = \"s{}\"\n",
            k % palette.len()
        );
    }
    if let Err(e) = std::fs::write(&out, t) {
        eprintln!("cannot write {out}: {e}");
        std::process::exit(1);
    }
    println!("wrote {out}");
}
