//! glint: a small, fast, headless ray tracer.
pub mod desc;
pub mod film;
pub mod math;
pub mod output;
pub mod render;
pub mod scene;

pub use desc::{SceneDesc, SceneError};
pub use film::Film;
pub use render::{RenderOptions, RenderStats, render};
pub use scene::Scene;

/// The built-in default scene (`scenes/default.toml`): the lecture's assignment scene.
pub const DEFAULT_SCENE: &str = include_str!("../../../scenes/default.toml");
