//! glint: a small, fast, headless ray tracer.
//!
//! The pipeline, one named type at each seam, data flowing one way:
//!
//! ```text
//! scene.toml --desc::parse_file--> SceneDesc --build (Scene::build)--> Scene --render--> Film --output--> PNG/EXR/PFM
//! ```
//!
//! At each hit an integrator prepares an [`integrator::surface::Surface`] (the side the ray
//! came from, the shading frame), asks the material for its [`material::Bsdf`] there, and
//! samples the scene's [`light::Light`]s; it never matches on a material or light kind to
//! shade.
//!
//! Glossary: `wo` and `wi` are unit directions pointing away from a surface point (toward
//! the viewer and toward the light); `ng` is the geometric normal, `ns` the shading normal
//! (a smooth mesh's interpolated one, tilted by a normal map); `uv` are texture
//! coordinates and `dpdu`, `dpdv` their tangents; `t` is the ray parameter of a hit,
//! `o + t * d`; `pdf` a density in solid angle unless it says otherwise.
//!
//! ```no_run
//! let desc = glint::desc::parse_str(glint::DEFAULT_SCENE, "default.toml".as_ref()).unwrap();
//! let scene = glint::Scene::build(&desc).unwrap();
//! let (film, stats) = glint::render(&scene, &glint::Camera::of(&desc), &desc.render, &glint::RenderOptions::default()).unwrap();
//! glint::output::write_image("out.png".as_ref(), &film, desc.render.exposure).unwrap();
//! println!("{} rays", stats.rays);
//! ```

pub mod accel;
pub mod asset;
pub mod bench;
pub mod build;
pub mod camera;
pub mod camera_sample;
pub mod desc;
pub mod distribution;
pub mod film;
pub mod film_srgb;
pub mod fp;
pub mod geometry;
pub mod huge_pages;
pub mod ids;
pub mod integrator;
pub mod light;
pub mod limits;
pub mod material;
pub mod math;
pub mod obj;
pub mod obj_mtl;
pub mod output;
pub mod parts;
pub mod pool;
pub mod ray_log;
pub mod render;
pub mod sampling;
pub mod scene;
#[cfg(test)]
mod test_dir;
#[cfg(test)]
mod test_rng;
pub mod texture;
pub mod tiles;

pub use camera::Camera;
pub use desc::{SceneDesc, SceneError};
pub use film::Film;
pub use render::{Packets, RenderOptions, RenderStats, render};
pub use scene::Scene;

/// The built-in default scene (`scenes/default.toml`): the lecture's assignment scene.
pub const DEFAULT_SCENE: &str = include_str!("../../../scenes/default.toml");
