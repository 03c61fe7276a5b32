//! glTF 2.0 files written by the tests themselves, read back through `glint::asset`:
//! transforms through a node hierarchy, every material field, texture transforms, the
//! three ways to store buffers, errors with their file and JSON path, and a glTF mesh
//! that renders exactly like the same geometry as OBJ under the same material.

use glam::{Vec2, Vec4};
use glint::asset::{AlphaMode, AssetLight, UvTransform, gltf};
use glint::math::Vec3;
use std::f32::consts::PI;
use std::path::{Path, PathBuf};

mod common;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("glint-gltf-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Little-endian bytes of one triangle list: positions, normals, uvs, u32 indices, and
/// the JSON of its bufferViews and accessors (buffer 0), accessor indices 0..3.
struct Geometry {
    bytes: Vec<u8>,
    json: String,
}

fn geometry(
    positions: &[[f32; 3]],
    normals: &[[f32; 3]],
    uvs: &[[f32; 2]],
    indices: &[u32],
) -> Geometry {
    let mut bytes = Vec::new();
    let mut views = Vec::new();
    let mut push = |data: Vec<u8>| {
        let offset = bytes.len();
        views.push(format!(
            r#"{{"buffer": 0, "byteOffset": {offset}, "byteLength": {}}}"#,
            data.len()
        ));
        bytes.extend(data);
        while !bytes.len().is_multiple_of(4) {
            bytes.push(0);
        }
    };
    let f = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
    push(f(&positions.concat()));
    push(f(&normals.concat()));
    push(f(&uvs.concat()));
    push(indices.iter().flat_map(|i| i.to_le_bytes()).collect());
    let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
    for p in positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let n = positions.len();
    let json = format!(
        r#""bufferViews": [{}],
        "accessors": [
          {{"bufferView": 0, "componentType": 5126, "count": {n}, "type": "VEC3", "min": {lo:?}, "max": {hi:?}}},
          {{"bufferView": 1, "componentType": 5126, "count": {n}, "type": "VEC3"}},
          {{"bufferView": 2, "componentType": 5126, "count": {n}, "type": "VEC2"}},
          {{"bufferView": 3, "componentType": 5125, "count": {}, "type": "SCALAR"}}
        ]"#,
        views.join(", "),
        indices.len()
    );
    Geometry { bytes, json }
}

const PRIMITIVE: &str =
    r#"{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}"#;

fn triangle() -> Geometry {
    geometry(
        &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        &[[0.0, 0.0, 1.0]; 3],
        &[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
        &[0, 1, 2],
    )
}

/// A `.gltf` next to its `.bin`, the JSON given everything but buffers and geometry.
fn write_gltf(d: &Path, name: &str, g: &Geometry, rest: &str) -> PathBuf {
    std::fs::write(d.join(format!("{name}.bin")), &g.bytes).unwrap();
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}},
        "buffers": [{{"uri": "{name}.bin", "byteLength": {}}}],
        {}, {rest}}}"#,
        g.bytes.len(),
        g.json
    );
    let path = d.join(format!("{name}.gltf"));
    std::fs::write(&path, json).unwrap();
    path
}

/// A 2x1 PNG, RGBA: left texel opaque red-ish, right half transparent green.
fn png(path: &Path) {
    let img = image::RgbaImage::from_raw(2, 1, vec![200, 10, 20, 255, 0, 255, 0, 64]).unwrap();
    img.save(path).unwrap();
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).length() < 1e-5
}

#[test]
fn node_hierarchy_transforms_reach_the_vertices() {
    let d = dir("hierarchy");
    // Parent: translate (1, 0, 0) after scale 2. Child: 90 degrees about +z (x -> y).
    let s = (PI / 4.0).sin();
    let rest = format!(
        r#""materials": [{{}}],
        "meshes": [{{"primitives": [{PRIMITIVE}]}}],
        "nodes": [
          {{"translation": [1, 0, 0], "scale": [2, 2, 2], "children": [1]}},
          {{"rotation": [0, 0, {s}, {s}], "mesh": 0}},
          {{"matrix": [1,0,0,0, 0,1,0,0, 0,0,-1,0, 0,0,5,1], "mesh": 0}}
        ],
        "scenes": [{{"nodes": [0, 2]}}], "scene": 0"#
    );
    let asset = gltf::load(&write_gltf(&d, "h", &triangle(), &rest)).unwrap();
    assert_eq!(asset.meshes.len(), 2);
    let m = &asset.meshes[0];
    // (0,0,0) (1,0,0) (0,1,0) rotated: (0,0,0) (0,1,0) (-1,0,0); scaled by 2, moved by +x.
    let want = [Vec3::new(1.0, 0.0, 0.0), Vec3::new(1.0, 2.0, 0.0), Vec3::new(-1.0, 0.0, 0.0)];
    for (p, w) in m.positions.iter().zip(want) {
        assert!(close(*p, w), "{p} vs {w}");
    }
    assert!(close(m.normals[0], Vec3::Z));
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    // The matrix node mirrors z (determinant -1) and moves by +5 z: the winding turns so
    // the front stays the side the normal points to.
    let m = &asset.meshes[1];
    assert!(close(m.positions[1], Vec3::new(1.0, 0.0, 5.0)));
    assert!(close(m.normals[0], -Vec3::Z));
    assert_eq!(m.triangles, vec![[0, 2, 1]]);
    let [a, b, c] = m.triangles[0].map(|i| m.positions[i as usize]);
    assert!((b - a).cross(c - a).dot(m.normals[0]) > 0.0);
}

#[test]
fn every_material_field_and_extension_is_read() {
    let d = dir("materials");
    png(&d.join("tex.png"));
    let rest = r#""images": [{"uri": "tex.png"}],
        "samplers": [{"wrapS": 33071, "wrapT": 33071}],
        "textures": [{"source": 0}, {"source": 0, "sampler": 0}],
        "extensionsUsed": ["KHR_materials_emissive_strength", "KHR_texture_transform",
                           "KHR_materials_ior", "KHR_materials_transmission"],
        "materials": [{
          "name": "everything",
          "pbrMetallicRoughness": {
            "baseColorFactor": [0.5, 0.25, 1.0, 0.75],
            "baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform":
                {"offset": [0.5, 0.25], "rotation": 1.5707964, "scale": [2, 3]}}},
            "metallicFactor": 0.3, "roughnessFactor": 0.6,
            "metallicRoughnessTexture": {"index": 1}
          },
          "normalTexture": {"index": 0, "scale": 0.5},
          "emissiveFactor": [1, 0.5, 0.25],
          "emissiveTexture": {"index": 1},
          "alphaMode": "MASK", "alphaCutoff": 0.4, "doubleSided": true,
          "extensions": {
            "KHR_materials_emissive_strength": {"emissiveStrength": 4},
            "KHR_materials_ior": {"ior": 1.33},
            "KHR_materials_transmission": {"transmissionFactor": 0.9}
          }
        }, {"alphaMode": "BLEND"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                                    "indices": 3, "material": 0}]}],
        "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]"#;
    let asset = gltf::load(&write_gltf(&d, "m", &triangle(), rest)).unwrap();
    let m = &asset.materials[0];
    assert_eq!(m.name, "everything");
    assert_eq!(m.base_color, Vec4::new(0.5, 0.25, 1.0, 0.75));
    let t = m.base_color_texture.unwrap();
    assert_eq!(t.image, 0);
    assert!(t.repeat);
    assert_eq!(t.transform.offset, Vec2::new(0.5, 0.25));
    assert_eq!(t.transform.scale, Vec2::new(2.0, 3.0));
    assert!((t.transform.rotation - PI / 2.0).abs() < 1e-6);
    assert_eq!((m.metallic, m.roughness), (0.3, 0.6));
    // The clamping sampler of texture 1.
    assert!(!m.metallic_roughness_texture.unwrap().repeat);
    assert_eq!(m.normal_scale, 0.5);
    assert!(m.normal_texture.is_some());
    // emissiveFactor times emissiveStrength.
    assert_eq!(m.emissive, glint::math::Rgb::new(4.0, 2.0, 1.0));
    assert!(m.emissive_texture.is_some());
    assert_eq!(m.alpha, AlphaMode::Mask { cutoff: 0.4 });
    assert!(m.double_sided);
    assert_eq!((m.ior, m.transmission), (1.33, 0.9));
    // Defaults of the specification for the second.
    let n = &asset.materials[1];
    assert_eq!((n.metallic, n.roughness, n.ior, n.transmission), (1.0, 1.0, 1.5, 0.0));
    assert_eq!(n.alpha, AlphaMode::Blend);
    // The image, decoded: 8-bit values over 255, RGBA.
    let img = &asset.images[0];
    assert_eq!((img.width, img.height, img.channels), (2, 1, 4));
    assert_eq!(img.rgba(1, 0), Vec4::new(0.0, 1.0, 0.0, 64.0 / 255.0));
    // A normal map and uvs but no TANGENT: tangents are generated along +u.
    let mesh = &asset.meshes[0];
    assert_eq!(mesh.tangents.len(), 3);
    assert!((mesh.tangents[0] - Vec4::new(1.0, 0.0, 0.0, 1.0)).length() < 1e-5);
}

#[test]
fn texture_transform_is_offset_rotation_scale() {
    // KHR_texture_transform: uv' = T * R * S * uv with R = [[cos, sin], [-sin, cos]].
    let t =
        UvTransform { offset: Vec2::new(0.5, 0.0), rotation: PI / 2.0, scale: Vec2::new(2.0, 2.0) };
    // (1, 0) -> scale (2, 0) -> rotate (0, -2) -> offset (0.5, -2).
    assert!((t.apply(Vec2::new(1.0, 0.0)) - Vec2::new(0.5, -2.0)).length() < 1e-6);
    assert!((t.apply(Vec2::new(0.0, 1.0)) - Vec2::new(2.5, 0.0)).length() < 1e-6);
    assert_eq!(UvTransform::IDENTITY.apply(Vec2::new(0.3, 0.7)), Vec2::new(0.3, 0.7));
}

#[test]
fn cameras_and_punctual_lights() {
    let d = dir("lights");
    let s = (PI / 4.0).sin();
    let rest = format!(
        r#""extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {{"KHR_lights_punctual": {{"lights": [
          {{"type": "directional", "color": [1, 0.5, 0.5], "intensity": 3}},
          {{"type": "spot", "intensity": 10, "spot": {{"innerConeAngle": 0.2, "outerConeAngle": 0.5}}}}
        ]}}}},
        "cameras": [{{"type": "perspective", "perspective": {{"yfov": 0.8, "znear": 0.1, "aspectRatio": 1.5}}}}],
        "materials": [{{}}],
        "meshes": [{{"primitives": [{PRIMITIVE}]}}],
        "nodes": [
          {{"translation": [0, 1, 5], "camera": 0}},
          {{"rotation": [{ns}, 0, 0, {s}], "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}},
          {{"translation": [0, 3, 0], "rotation": [{ns}, 0, 0, {s}],
            "extensions": {{"KHR_lights_punctual": {{"light": 1}}}}}},
          {{"mesh": 0}}
        ],
        "scenes": [{{"nodes": [0, 1, 2, 3]}}]"#,
        ns = -s
    );
    let asset = gltf::load(&write_gltf(&d, "l", &triangle(), &rest)).unwrap();
    let c = &asset.cameras[0];
    assert!(close(c.position, Vec3::new(0.0, 1.0, 5.0)) && close(c.forward, -Vec3::Z));
    assert!((c.yfov - 0.8f32.to_degrees()).abs() < 1e-4 && c.aspect == Some(1.5));
    // -90 degrees about x turns -z (the light's direction) to -y: straight down.
    match &asset.lights[0] {
        AssetLight::Directional { direction, irradiance } => {
            assert!(close(*direction, -Vec3::Y), "{direction}");
            assert_eq!(*irradiance, glint::math::Rgb::new(3.0, 1.5, 1.5));
        }
        other => panic!("{other:?}"),
    }
    match &asset.lights[1] {
        AssetLight::Spot { position, direction, inner_deg, outer_deg, .. } => {
            assert!(close(*position, Vec3::new(0.0, 3.0, 0.0)) && close(*direction, -Vec3::Y));
            assert!((inner_deg - 0.2f32.to_degrees()).abs() < 1e-4);
            assert!((outer_deg - 0.5f32.to_degrees()).abs() < 1e-4);
        }
        other => panic!("{other:?}"),
    }
}

fn base64(bytes: &[u8]) -> String {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in bytes.chunks(3) {
        let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[test]
fn external_embedded_and_binary_buffers_give_the_same_asset() {
    let d = dir("buffers");
    let g = triangle();
    let rest = format!(
        r#""materials": [{{"pbrMetallicRoughness": {{"metallicFactor": 0}}}}],
        "meshes": [{{"primitives": [{PRIMITIVE}]}}],
        "nodes": [{{"translation": [0, 0, -2], "mesh": 0}}], "scenes": [{{"nodes": [0]}}]"#
    );
    let external = gltf::load(&write_gltf(&d, "e", &g, &rest)).unwrap();

    let json = |uri: &str| {
        format!(
            r#"{{"asset": {{"version": "2.0"}}, "buffers": [{{{uri}"byteLength": {}}}], {}, {rest}}}"#,
            g.bytes.len(),
            g.json
        )
    };
    let embedded_path = d.join("embedded.gltf");
    let uri = format!(r#""uri": "data:application/octet-stream;base64,{}", "#, base64(&g.bytes));
    std::fs::write(&embedded_path, json(&uri)).unwrap();
    let embedded = gltf::load(&embedded_path).unwrap();

    // GLB: header, JSON chunk (padded with spaces), BIN chunk (padded with zeros).
    let mut j = json("").into_bytes();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut bin = g.bytes.clone();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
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
    let glb_path = d.join("b.glb");
    std::fs::write(&glb_path, glb).unwrap();
    let binary = gltf::load(&glb_path).unwrap();

    assert_eq!(external.meshes, embedded.meshes);
    assert_eq!(external.meshes, binary.meshes);
    assert_eq!(external.materials, binary.materials);
    assert!(close(external.meshes[0].positions[2], Vec3::new(0.0, 1.0, -2.0)));
}

#[test]
fn errors_name_the_file_and_the_json_path() {
    let d = dir("errors");
    let bad_index = geometry(
        &[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        &[[0.0, 0.0, 1.0]; 3],
        &[[0.0; 2]; 3],
        &[0, 1, 7],
    );
    let rest = format!(
        r#""materials": [{{}}], "meshes": [{{"primitives": [{PRIMITIVE}]}}],
        "nodes": [{{"mesh": 0}}], "scenes": [{{"nodes": [0]}}]"#
    );
    let path = write_gltf(&d, "idx", &bad_index, &rest);
    let e = gltf::load(&path).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: meshes[0].primitives[0].indices: element 2 is 7, but there are only 3 vertices",
            path.display()
        )
    );

    // A reference the crate's validation refuses, with its JSON path.
    let rest = r#""materials": [{}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 5}]}],
        "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]"#;
    let path = write_gltf(&d, "val", &triangle(), rest);
    let e = gltf::load(&path).unwrap_err().to_string();
    assert!(e.starts_with(&format!("{}: ", path.display())), "{e}");
    assert!(e.contains("meshes[0].primitives[0].material"), "{e}");
    // One the crate itself panics on (gltf-json 1.4.1 indexes POSITION unchecked): an
    // error all the same.
    let rest = r#""materials": [{}], "meshes": [{"primitives": [{"attributes": {"POSITION": 9}}]}],
        "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]"#;
    let path = write_gltf(&d, "panic", &triangle(), rest);
    let e = gltf::load(&path).unwrap_err().to_string();
    assert!(e.starts_with(&format!("{}: invalid glTF", path.display())), "{e}");

    // What the crate's validation lets through but its accessors unwrap: an image in a
    // bufferView without a mimeType, an image with no data at all, and a camera whose
    // type names the projection it lacks.
    let scene = format!(
        r#""materials": [{{}}], "meshes": [{{"primitives": [{PRIMITIVE}]}}],
        "scenes": [{{"nodes": [0]}}]"#
    );
    let cases = [
        (
            r#""images": [{"uri": "a.png"}, {"bufferView": 0}], "nodes": [{"mesh": 0}]"#,
            "images[1].mimeType: is in a bufferView but has no mimeType (glTF requires one there)",
        ),
        (
            r#""images": [{}], "nodes": [{"mesh": 0}]"#,
            "images[0]: has neither a uri nor a bufferView",
        ),
        (
            r#""cameras": [{"type": "perspective", "orthographic": {"xmag": 1, "ymag": 1, "zfar": 9, "znear": 1}}],
            "nodes": [{"mesh": 0, "camera": 0}]"#,
            "cameras[0]: is of type perspective but has no perspective object",
        ),
    ];
    for (k, (rest, want)) in cases.iter().enumerate() {
        let path =
            write_gltf(&d, &format!("unchecked{k}"), &triangle(), &format!("{scene}, {rest}"));
        let e = gltf::load(&path).unwrap_err().to_string();
        assert_eq!(e, format!("{}: {want}", path.display()));
    }

    // Accessors the crate's reader would misread (it panicked on each): POSITION as
    // VEC2, a POSITION bufferView whose stride is shorter than a VEC3, and no indices.
    let rest = r#""materials": [{}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 3}]}],
        "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]"#;
    let edits = [
        (
            (r#""type": "VEC3", "min""#, r#""type": "VEC2", "min""#),
            "meshes[0].primitives[0].attributes.POSITION: is VEC2 of FLOAT, where glTF allows VEC3 of FLOAT",
        ),
        (
            (r#""byteLength": 36}"#, r#""byteLength": 36, "byteStride": 4}"#),
            "meshes[0].primitives[0].attributes.POSITION: has a bufferView byteStride of 4, shorter than its elements (12 bytes)",
        ),
        (
            (r#""count": 3, "type": "SCALAR""#, r#""count": 0, "type": "SCALAR""#),
            "meshes[0].primitives[0].indices: has a count of 0 (glTF requires at least 1)",
        ),
    ];
    for (k, ((from, to), want)) in edits.iter().enumerate() {
        let mut g = triangle();
        assert!(g.json.contains(from), "{from} in {}", g.json);
        g.json = g.json.replacen(from, to, 1);
        let path = write_gltf(&d, &format!("accessor{k}"), &g, rest);
        let e = gltf::load(&path).unwrap_err().to_string();
        assert_eq!(e, format!("{}: {want}", path.display()));
    }

    // Out-of-range material factors.
    let rest = format!(
        r#""materials": [{{"pbrMetallicRoughness": {{"roughnessFactor": 2}}}}],
        "meshes": [{{"primitives": [{PRIMITIVE}]}}], "nodes": [{{"mesh": 0}}], "scenes": [{{"nodes": [0]}}]"#
    );
    let path = write_gltf(&d, "rough", &triangle(), &rest);
    assert_eq!(
        gltf::load(&path).unwrap_err().to_string(),
        format!(
            "{}: materials[0].pbrMetallicRoughness.roughnessFactor: is out of range",
            path.display()
        )
    );

    // A node that is its own child.
    let rest = format!(
        r#""materials": [{{}}], "meshes": [{{"primitives": [{PRIMITIVE}]}}],
        "nodes": [{{"mesh": 0, "children": [1]}}, {{"children": [1]}}], "scenes": [{{"nodes": [0]}}]"#
    );
    let path = write_gltf(&d, "cycle", &triangle(), &rest);
    let e = gltf::load(&path).unwrap_err().to_string();
    assert!(e.starts_with(&format!("{}: nodes[1]: ", path.display())), "{e}");

    // Broken JSON, and a missing buffer file.
    let path = d.join("broken.gltf");
    std::fs::write(&path, "{\"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [}").unwrap();
    let e = gltf::load(&path).unwrap_err().to_string();
    assert!(e.starts_with(&format!("{}: ", path.display())) && e.contains("line 2"), "{e}");
    let path = d.join("nobin.gltf");
    std::fs::write(
        &path,
        r#"{"asset": {"version": "2.0"}, "buffers": [{"uri": "gone.bin", "byteLength": 4}]}"#,
    )
    .unwrap();
    let e = gltf::load(&path).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: buffers[0].uri: cannot read \"gone.bin\": No such file or directory",
            path.display()
        )
    );
}

#[test]
fn a_gltf_quad_renders_exactly_like_the_same_obj_quad() {
    let d = dir("render");
    // A unit quad in the xz plane at y = 0, seen from above, two triangles.
    let p = [[-1.0, 0.0, -1.0], [1.0, 0.0, -1.0], [1.0, 0.0, 1.0], [-1.0, 0.0, 1.0]];
    let g = geometry(
        &p,
        &[[0.0, 1.0, 0.0]; 4],
        &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        &[0, 2, 1, 0, 3, 2],
    );
    let rest = format!(
        r#""materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [0.8, 0.2, 0.2, 1], "metallicFactor": 0}}}}],
        "meshes": [{{"primitives": [{PRIMITIVE}]}}], "nodes": [{{"mesh": 0}}], "scenes": [{{"nodes": [0]}}]"#
    );
    write_gltf(&d, "quad", &g, &rest);
    std::fs::write(
        d.join("quad.obj"),
        "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nvn 0 1 0\nf 1//1 3//1 2//1\nf 1//1 4//1 3//1\n",
    )
    .unwrap();
    let scene = |object: &str, material: &str| {
        format!(
            "[render]\nwidth = 24\nheight = 16\n\n[camera]\nposition = [0.5, 3, 2]\nlook_at = [0, 0, 0]\n\n\
             [[lights]]\ntype = \"point\"\nposition = [1, 2, 1]\nintensity = [5, 5, 5]\n\n\
             [[materials]]\nname = \"red\"\ntype = \"diffuse\"\nalbedo = [0.8, 0.2, 0.2]\n\n\
             [[objects]]\ntype = \"mesh\"\npath = \"{object}\"\nscale = 1.5\nrotate_y = 30\n{material}"
        )
    };
    let render = |text: String| {
        let path = d.join("s.toml");
        std::fs::write(&path, text).unwrap();
        let desc = glint::desc::parse_file(&path).unwrap();
        let scene = glint::Scene::build(&desc).unwrap();
        glint::render(
            &scene,
            &glint::Camera::of(&desc),
            &desc.render,
            &glint::RenderOptions::default(),
        )
        .unwrap()
        .0
    };
    let from_obj = render(scene("quad.obj", "material = \"red\"\n"));
    // The glTF's own material (metallic 0, roughness 1): appendix B's dielectric, its
    // diffuse base under a Fresnel-weighted GGX coat (about 4 % at these angles), so the
    // same pixels lit, each within 10 % of the Lambert quad.
    let from_gltf = render(scene("quad.gltf", ""));
    assert!(from_obj.pixels.iter().any(|p| p.x > 0.0));
    for (o, g) in from_obj.pixels.iter().zip(&from_gltf.pixels) {
        assert_eq!(o.x > 0.0, g.x > 0.0, "{o} vs {g}");
        assert!((*g - *o).abs().max_element() <= 0.1 * o.max_element(), "{o} vs {g}");
        assert!(g.is_finite());
    }
    assert_ne!(from_obj.pixels, from_gltf.pixels);
    // And with the scene's material overriding the file's.
    assert_eq!(from_obj.pixels, render(scene("quad.gltf", "material = \"red\"\n")).pixels);
    // An OBJ without materials still needs one.
    let e = glint::Scene::build(
        &glint::desc::parse_str(&scene("quad.obj", ""), &d.join("s.toml")).unwrap(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("objects[0].type needs a material"), "{e}");
}

/// The scene of the alpha-mask shadow tests: a white floor at y = 0 lit straight down by
/// a directional light of 1 W/m^2, a camera at y = 0.5 looking down with a 90 degree field
/// of view (it sees the floor for x and z in [-0.5, 0.5], and nothing above it), and the
/// model at `path` (a quad at y = 1 over x, z in [-1, 1], u = (x + 1) / 2) in between.
fn shadow_scene(d: &Path, path: &str) -> String {
    let text = format!(
        "[render]\nwidth = 32\nheight = 32\n\n\
         [camera]\nposition = [0, 0.5, 0]\nlook_at = [0, 0, 0]\nup = [0, 0, -1]\nfov = 90\n\n\
         [[lights]]\ntype = \"directional\"\ndirection = [0, -1, 0]\nirradiance = [1, 1, 1]\n\n\
         [[materials]]\nname = \"white\"\ntype = \"diffuse\"\nalbedo = [1, 1, 1]\n\n\
         [[objects]]\ntype = \"plane\"\nnormal = [0, 1, 0]\noffset = 0\nmaterial = \"white\"\n\n\
         [[objects]]\ntype = \"mesh\"\npath = \"{path}\"\n"
    );
    let scene = d.join(format!("{path}.toml"));
    std::fs::write(&scene, text).unwrap();
    scene.to_string_lossy().into_owned()
}

/// The fraction of pixels in shadow, checking that every pixel is either black (shadow:
/// Whitted lights nothing else) or the lit floor, `albedo / pi * E`.
fn shadow_fraction(scene: &str) -> f64 {
    let desc = glint::desc::parse_file(Path::new(scene)).unwrap();
    let scene = glint::Scene::build(&desc).unwrap();
    let camera = glint::Camera::of(&desc);
    let film =
        glint::render(&scene, &camera, &desc.render, &glint::RenderOptions::default()).unwrap().0;
    let lit = 1.0 / PI;
    let mut dark = 0;
    for p in &film.pixels {
        if p.max_element() < 1e-6 {
            dark += 1;
        } else {
            assert!((p.x - lit).abs() < 1e-4 && (p.y - lit).abs() < 1e-4, "{p}");
        }
    }
    dark as f64 / film.pixels.len() as f64
}

/// The quad above the floor, its material given as JSON, with the 2x1 image `mask.png`
/// whose alpha is 255 in the left texel and 0 in the right one: bilinear alpha falls
/// from 1 at u = 0.25 to 0 at u = 0.75, `1 - 2 (u - 0.25)`, exactly the floor the camera
/// sees (x in [-0.5, 0.5]).
fn masked_quad(d: &Path, name: &str, material: &str) -> String {
    image::RgbaImage::from_raw(2, 1, vec![90, 90, 90, 255, 90, 90, 90, 0])
        .unwrap()
        .save(d.join("mask.png"))
        .unwrap();
    let g = geometry(
        &[[-1.0, 1.0, -1.0], [1.0, 1.0, -1.0], [1.0, 1.0, 1.0], [-1.0, 1.0, 1.0]],
        &[[0.0, 1.0, 0.0]; 4],
        &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        &[0, 2, 1, 0, 3, 2],
    );
    let rest = format!(
        r#""materials": [{material}],
        "images": [{{"uri": "mask.png"}}], "textures": [{{"source": 0}}],
        "meshes": [{{"primitives": [{PRIMITIVE}]}}], "nodes": [{{"mesh": 0}}], "scenes": [{{"nodes": [0]}}]"#
    );
    write_gltf(d, name, &g, &rest);
    format!("{name}.gltf")
}

/// glTF `alphaMode: MASK` cuts the quad where `alpha < cutoff`: the floor under the quad
/// is shadowed where `1 - 2 (u - 0.25) >= cutoff`, i.e. on the fraction `(1 - cutoff)` of
/// the floor in view (u from 0.25 to 0.75 across it). OPAQUE shadows it all; BLEND is
/// drawn opaque (documented as approximated); a constant alpha below the cutoff (no
/// texture) cuts the whole quad, and one exactly at the cutoff keeps it.
#[test]
fn alpha_mask_cuts_shadows_where_alpha_is_below_the_cutoff() {
    let d = dir("mask");
    let mat = |extra: &str| {
        format!(
            r#"{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}}, "metallicFactor": 0}}{extra}}}"#
        )
    };
    let mut cases = vec![
        ("opaque", mat(""), 1.0),
        ("blend", mat(r#", "alphaMode": "BLEND""#), 1.0),
        ("mask_default", mat(r#", "alphaMode": "MASK""#), 0.5),
    ];
    for cutoff in [0.25, 0.75] {
        cases.push((
            if cutoff < 0.5 { "mask_low" } else { "mask_high" },
            mat(&format!(r#", "alphaMode": "MASK", "alphaCutoff": {cutoff}"#)),
            1.0 - cutoff,
        ));
    }
    // No texture: the factor's alpha alone, just below and exactly at the cutoff.
    let flat = |alpha: &str| {
        format!(
            r#"{{"pbrMetallicRoughness": {{"baseColorFactor": [1, 1, 1, {alpha}]}}, "alphaMode": "MASK", "alphaCutoff": 0.375}}"#
        )
    };
    cases.push(("flat_below", flat("0.37499997"), 0.0));
    cases.push(("flat_at", flat("0.375"), 1.0));
    for (name, material, want) in cases {
        let scene = shadow_scene(&d, &masked_quad(&d, name, &material));
        let got = shadow_fraction(&scene);
        // One column of 32 may fall either way at the edge of the shadow.
        assert!((got - want).abs() <= 1.0 / 32.0 + 1e-9, "{name}: {got} vs {want}");
    }
}

/// Images inside the file go through glint's own bounded decoder: one whose header
/// claims 100000 x 100000 (40 GB of RGBA) in a data URI, or 9000 x 9000 (over the 64 Mi
/// pixel limit) in a GLB's buffer view, is refused from its header with the file and the
/// JSON path (nothing is allocated for it: the refusal names the header's size, before
/// any decoding); a real embedded PNG still decodes, with its channels.
#[test]
fn embedded_images_are_decoded_within_glints_limits() {
    let d = dir("embedded_images");
    let gltf_with_image = |name: &str, image: &str| -> PathBuf {
        let path = d.join(name);
        let json = format!(r#"{{"asset": {{"version": "2.0"}}, "images": [{image}]}}"#);
        std::fs::write(&path, json).unwrap();
        path
    };
    let uri = format!(
        r#"{{"uri": "data:image/png;base64,{}"}}"#,
        base64(&common::png_claiming(100_000, 100_000))
    );
    let path = gltf_with_image("huge.gltf", &uri);
    let e = gltf::load(&path).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: images[0]: is 100000 x 100000, over the limit of 16384 on a side and 64 Mi pixels",
            path.display()
        )
    );

    // The same through a buffer view of a GLB's binary chunk.
    let bin = common::png_claiming(9000, 9000);
    let mut j = format!(
        r#"{{"asset": {{"version": "2.0"}}, "buffers": [{{"byteLength": {n}}}],
        "bufferViews": [{{"buffer": 0, "byteLength": {n}}}],
        "images": [{{"bufferView": 0, "mimeType": "image/png"}}]}}"#,
        n = bin.len()
    )
    .into_bytes();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut padded = bin.clone();
    while !padded.len().is_multiple_of(4) {
        padded.push(0);
    }
    let mut glb = Vec::new();
    glb.extend(b"glTF");
    glb.extend(2u32.to_le_bytes());
    glb.extend(((12 + 8 + j.len() + 8 + padded.len()) as u32).to_le_bytes());
    glb.extend((j.len() as u32).to_le_bytes());
    glb.extend(b"JSON");
    glb.extend(&j);
    glb.extend((padded.len() as u32).to_le_bytes());
    glb.extend(b"BIN\0");
    glb.extend(&padded);
    let glb_path = d.join("huge.glb");
    std::fs::write(&glb_path, glb).unwrap();
    let e = gltf::load(&glb_path).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: images[0]: is 9000 x 9000, over the limit of 16384 on a side and 64 Mi pixels",
            glb_path.display()
        )
    );

    // Not an image at all, and a missing file: named alike.
    let path = gltf_with_image("junk.gltf", r#"{"uri": "data:image/png;base64,AAAA"}"#);
    let e = gltf::load(&path).unwrap_err().to_string();
    assert!(e.starts_with(&format!("{}: images[0]: ", path.display())), "{e}");
    let path = gltf_with_image("gone.gltf", r#"{"uri": "gone%20away.png"}"#);
    let e = gltf::load(&path).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "{}: images[0].uri: cannot read \"gone away.png\": ",
            path.display()
        )),
        "{e}"
    );

    // A real PNG, embedded: grey-alpha keeps its two channels.
    let mut png = Vec::new();
    image::GrayAlphaImage::from_raw(2, 1, vec![10, 255, 200, 0])
        .unwrap()
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let uri = format!(r#"{{"uri": "data:image/png;base64,{}"}}"#, base64(&png));
    let asset = gltf::load(&gltf_with_image("real.gltf", &uri)).unwrap();
    let img = &asset.images[0];
    assert_eq!((img.width, img.height, img.channels), (2, 1, 2));
    assert_eq!(img.rgba(1, 0), Vec4::new(200.0 / 255.0, 200.0 / 255.0, 200.0 / 255.0, 0.0));
}
