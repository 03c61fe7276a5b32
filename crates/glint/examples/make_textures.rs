//! Writes the images the example scenes use into `scenes/textures/`, so that every scene
//! works from files the project makes itself:
//!
//! - `grid.png` (512 x 512, sRGB): coloured tiles crossed by thin dark lines, a pattern
//!   fine enough to alias badly when it recedes to the horizon without MIP maps;
//! - `bumps.png` (256 x 256, a tangent-space normal map, stored linearly): a 4 x 4 grid of
//!   round bumps, in glint's convention (`2 * rgb - 1`, x along u, y along v, z out);
//! - `sky.hdr` (256 x 128, equirectangular, linear radiance): a blue gradient sky, a
//!   broad bright sun and a darker ground, laid out as the scene format's `[sky]` says.
//!
//! `cargo run -p glint --example make_textures` (from anywhere in the workspace). The
//! output is deterministic, so re-running it leaves the committed files unchanged.

use image::{Rgb, Rgb32FImage, RgbImage};
use std::f32::consts::PI;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/textures");
    std::fs::create_dir_all(&dir)?;

    // grid.png: 8 x 8 tiles of 64 px in two colours, with a 2 px line every 16 px.
    let grid = RgbImage::from_fn(512, 512, |x, y| {
        let line = x % 16 < 2 || y % 16 < 2;
        let tile = (x / 64 + y / 64) % 2 == 0;
        let c = match (line, tile) {
            (true, _) => [20, 20, 30],
            (false, true) => [230, 190, 120],
            (false, false) => [120, 170, 220],
        };
        Rgb(c)
    });
    grid.save(dir.join("grid.png"))?;

    // bumps.png: each 64 px cell holds a spherical cap of radius 28 px.
    let bumps = RgbImage::from_fn(256, 256, |x, y| {
        // Image rows run top-down; v (and so the map's y) grows upward.
        let cx = (x % 64) as f32 + 0.5 - 32.0;
        let cy = 32.0 - ((y % 64) as f32 + 0.5);
        let r = 28.0f32;
        let d2 = cx * cx + cy * cy;
        let n = if d2 < r * r {
            let z = (r * r - d2).sqrt();
            [cx / r, cy / r, z / r]
        } else {
            [0.0, 0.0, 1.0]
        };
        Rgb(n.map(|c| ((c * 0.5 + 0.5) * 255.0).round() as u8))
    });
    bumps.save(dir.join("bumps.png"))?;

    // sky.hdr: rows top (+y) to bottom (-y), u = 0.5 looking along -z, growing toward +x.
    let sun = glam::Vec3::new(0.5, 0.55, -0.65).normalize();
    let (w, h) = (256u32, 128u32);
    let sky = Rgb32FImage::from_fn(w, h, |x, y| {
        let u = (x as f32 + 0.5) / w as f32;
        let v = (y as f32 + 0.5) / h as f32;
        let (theta, phi) = (v * PI, (u - 0.5) * 2.0 * PI);
        // Inverse of u = 0.5 + atan2(d.x, -d.z) / 2pi, v = acos(d.y) / pi.
        let d = glam::Vec3::new(theta.sin() * phi.sin(), theta.cos(), -theta.sin() * phi.cos());
        let c = if d.y >= 0.0 {
            let t = d.y.sqrt();
            let zenith = glam::Vec3::new(0.12, 0.25, 0.7);
            let horizon = glam::Vec3::new(0.8, 0.85, 0.95);
            let mut c = horizon * (1.0 - t) + zenith * t;
            // A broad sun, 10 degrees in radius with a wide glow: a path tracer that finds
            // the sky only by BRDF sampling keeps its noise low with a light this wide.
            let cos = d.dot(sun);
            if cos > (10.0f32).to_radians().cos() {
                c += glam::Vec3::new(3.0, 2.8, 2.4);
            }
            c + glam::Vec3::new(1.0, 0.8, 0.5) * 1.5 * cos.max(0.0).powi(16)
        } else {
            glam::Vec3::new(0.25, 0.21, 0.17)
        };
        Rgb(c.to_array())
    });
    sky.save(dir.join("sky.hdr"))?;

    println!("wrote grid.png, bumps.png and sky.hdr to {}", dir.display());
    Ok(())
}
