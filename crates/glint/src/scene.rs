//! The built scene: immutable, `Send + Sync`, ready to be intersected.
use crate::desc::{SceneDesc, SceneError};

/// A scene ready to render, built from a [`SceneDesc`].
pub struct Scene {}

impl Scene {
    /// Builds the scene: resolves names, checks geometry (degenerate triangles and quads
    /// are refused with the file and line of the object).
    pub fn build(desc: &SceneDesc) -> Result<Scene, SceneError> {
        let _ = desc;
        todo!("core")
    }
}
