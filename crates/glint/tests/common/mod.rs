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
