//! Scene descriptions built in code, so these tests do not depend on the parser.
#![allow(dead_code)]

use glint::desc::*;
use glint::math::{Rgb, Vec3};

pub fn v(x: f32, y: f32, z: f32) -> Vec3 {
    Vec3::new(x, y, z)
}

pub struct Builder {
    pub desc: SceneDesc,
}

impl Builder {
    pub fn new(width: u32, height: u32) -> Builder {
        Builder {
            desc: SceneDesc {
                file: "test.toml".into(),
                render: RenderDesc { width, height, ..RenderDesc::default() },
                camera: CameraDesc::default(),
                sky: None,
                lights: vec![],
                textures: vec![],
                materials: vec![],
                objects: vec![],
                animation: None,
            },
        }
    }

    pub fn camera(mut self, position: Vec3, look_at: Vec3, up: Vec3, fov: f32) -> Self {
        self.desc.camera = CameraDesc { position, look_at, up, fov, ..CameraDesc::default() };
        self
    }

    pub fn material(mut self, name: &str, kind: MaterialKind) -> Self {
        let origin = Origin { index: self.desc.materials.len(), ..Origin::default() };
        self.desc.materials.push(MaterialDesc {
            name: name.into(),
            kind,
            normal_map: None,
            origin,
        });
        self
    }

    pub fn diffuse(self, name: &str, albedo: Rgb) -> Self {
        self.material(name, MaterialKind::Diffuse { albedo: ColorDesc::Rgb(albedo) })
    }

    pub fn emissive(self, name: &str, radiance: Rgb) -> Self {
        self.material(name, MaterialKind::Emissive { radiance, two_sided: false })
    }

    pub fn object(mut self, shape: ShapeDesc, material: &str) -> Self {
        let origin = Origin { index: self.desc.objects.len(), ..Origin::default() };
        self.desc.objects.push(ObjectDesc { shape, material: material.into(), origin });
        self
    }

    pub fn light(mut self, light: LightDesc) -> Self {
        self.desc.lights.push(light);
        self
    }

    pub fn render(&self) -> glint::Film {
        let scene = glint::Scene::build(&self.desc).expect("scene builds");
        glint::render(
            &scene,
            &glint::Camera::of(&self.desc),
            &self.desc.render,
            &glint::RenderOptions::default(),
        )
        .expect("renders")
        .0
    }
}

pub fn assert_rel(actual: f32, expected: f32, rel: f32) {
    let err = (actual - expected).abs() / expected.abs().max(1e-30);
    assert!(err <= rel, "got {actual}, expected {expected} (relative error {err:e} > {rel:e})");
}

/// Fraction of pixels whose channels differ by more than `tol` (absolute or relative).
pub fn fraction_different(a: &glint::Film, b: &glint::Film, tol: f32) -> f64 {
    let bad = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .filter(|(p, q)| {
            ((**p - **q).abs() - (p.abs().max(q.abs()) * tol + tol)).max_element() > 0.0
        })
        .count();
    bad as f64 / a.pixels.len() as f64
}

#[path = "../../src/test_dir.rs"]
mod test_dir;
#[allow(unused_imports)] // not every test binary makes a directory
pub use test_dir::TestDir;

/// CRC-32 (IEEE, as PNG uses it), bit by bit.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
        }
    }
    !c
}

/// A PNG of a few dozen bytes whose header claims `w x h` RGBA pixels: IHDR, an IDAT
/// holding an empty zlib stream, IEND, every chunk with its right CRC.
pub fn png_claiming(w: u32, h: u32) -> Vec<u8> {
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut chunk = |kind: &[u8; 4], data: &[u8]| {
        out.extend((data.len() as u32).to_be_bytes());
        let body: Vec<u8> = kind.iter().chain(data).copied().collect();
        out.extend(&body);
        out.extend(crc32(&body).to_be_bytes());
    };
    let mut ihdr = Vec::new();
    ihdr.extend(w.to_be_bytes());
    ihdr.extend(h.to_be_bytes());
    ihdr.extend([8, 6, 0, 0, 0]);
    chunk(b"IHDR", &ihdr);
    chunk(b"IDAT", &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01]);
    chunk(b"IEND", &[]);
    out
}
