//! Writes a textured glTF binary (`.glb`) of a wavy grid: `SIDE x SIDE` quads, two
//! triangles each, with normals, uvs and an embedded PNG base-colour texture (the grid of
//! `scenes/textures/grid.png`'s kind, drawn here), its material rough and non-metallic.
//!
//! `cargo run -p glint --example make_gltf_grid -- OUT.glb SIDE`
//! - `scenes/meshes/wavy_grid.glb` (SIDE 32, 2048 triangles) is the example model of
//!   `scenes/gltf_model.toml`;
//! - SIDE 708 gives 1 002 528 triangles, the model README's load figures were measured on.

use image::RgbImage;
use std::io::Cursor;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = args.get(1).ok_or("usage: make_gltf_grid OUT.glb SIDE")?;
    let side: usize = args.get(2).map_or(Ok(32), |s| s.parse())?;
    if side == 0 || side > 4096 {
        return Err("SIDE must be in 1..=4096".into());
    }
    let n = side + 1;
    let (mut pos, mut nrm, mut uv) = (Vec::new(), Vec::new(), Vec::new());
    let h = |x: f32, z: f32| 0.08 * (3.0 * x).sin() * (2.0 * z).cos();
    for j in 0..n {
        for i in 0..n {
            let (u, v) = (i as f32 / side as f32, j as f32 / side as f32);
            let (x, z) = (2.0 * u - 1.0, 2.0 * v - 1.0);
            pos.extend([x, h(x, z), z]);
            // The normal of y = h(x, z): (-dh/dx, 1, -dh/dz), normalised.
            let dx = 0.24 * (3.0 * x).cos() * (2.0 * z).cos();
            let dz = -0.16 * (3.0 * x).sin() * (2.0 * z).sin();
            let l = (dx * dx + 1.0 + dz * dz).sqrt();
            nrm.extend([-dx / l, 1.0 / l, -dz / l]);
            uv.extend([u * 4.0, v * 4.0]);
        }
    }
    let mut idx: Vec<u32> = Vec::with_capacity(side * side * 6);
    for j in 0..side {
        for i in 0..side {
            let a = (j * n + i) as u32;
            let (b, c, d) = (a + 1, a + n as u32, a + n as u32 + 1);
            // Counter-clockwise seen from +y.
            idx.extend([a, c, b, b, c, d]);
        }
    }
    let tex = RgbImage::from_fn(128, 128, |x, y| {
        let line = x % 32 < 2 || y % 32 < 2;
        let tile = (x / 64 + y / 64).is_multiple_of(2);
        image::Rgb(match (line, tile) {
            (true, _) => [20, 20, 30],
            (false, true) => [230, 190, 120],
            (false, false) => [120, 170, 220],
        })
    });
    let mut png = Vec::new();
    tex.write_to(&mut Cursor::new(&mut png), image::ImageFormat::Png)?;

    let mut bin = Vec::new();
    let mut views = Vec::new();
    let mut push = |bytes: Vec<u8>| {
        views.push(format!(
            r#"{{"buffer":0,"byteOffset":{},"byteLength":{}}}"#,
            bin.len(),
            bytes.len()
        ));
        bin.extend(bytes);
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
    };
    let f32s = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
    push(f32s(&pos));
    push(f32s(&nrm));
    push(f32s(&uv));
    push(idx.iter().flat_map(|x| x.to_le_bytes()).collect());
    push(png);
    let (lo, hi) = pos.chunks(3).fold(([f32::MAX; 3], [f32::MIN; 3]), |(mut lo, mut hi), p| {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
        (lo, hi)
    });
    let verts = n * n;
    let json = format!(
        r#"{{"asset":{{"version":"2.0","generator":"glint make_gltf_grid"}},
"buffers":[{{"byteLength":{}}}],"bufferViews":[{}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":{verts},"type":"VEC3","min":{lo:?},"max":{hi:?}}},
{{"bufferView":1,"componentType":5126,"count":{verts},"type":"VEC3"}},
{{"bufferView":2,"componentType":5126,"count":{verts},"type":"VEC2"}},
{{"bufferView":3,"componentType":5125,"count":{},"type":"SCALAR"}}],
"images":[{{"bufferView":4,"mimeType":"image/png"}}],"textures":[{{"source":0}}],
"materials":[{{"name":"tiles","pbrMetallicRoughness":{{"baseColorTexture":{{"index":0}},"metallicFactor":0,"roughnessFactor":0.8}}}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2}},"indices":3,"material":0}}]}}],
"nodes":[{{"mesh":0}}],"scenes":[{{"nodes":[0]}}],"scene":0}}"#,
        bin.len(),
        views.join(","),
        idx.len()
    );
    let mut j = json.into_bytes();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut glb = Vec::new();
    glb.extend(b"glTF");
    glb.extend(2u32.to_le_bytes());
    glb.extend(((12 + 8 + j.len() + 8 + bin.len()) as u32).to_le_bytes());
    glb.extend((j.len() as u32).to_le_bytes());
    glb.extend(b"JSON");
    glb.extend(&j);
    glb.extend((bin.len() as u32).to_le_bytes());
    glb.extend(b"BIN\0");
    glb.extend(&bin);
    std::fs::write(out, glb)?;
    println!("wrote {out}: {} triangles, {verts} vertices", idx.len() / 3);
    Ok(())
}
