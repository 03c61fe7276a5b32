//! Stage 2, the OBJ cache: each OBJ file read once per build, however many objects use it.

use crate::obj::{self, ObjMesh};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Why a mesh's OBJ could not be had.
pub(super) enum ObjLoadError {
    Read(std::io::Error),
    /// The OBJ file (as resolved) and where it is wrong.
    Obj(PathBuf, obj::ObjError),
}

/// OBJ files read so far in one build, so that a mesh used by several objects is read
/// once.
#[derive(Default)]
pub(super) struct ObjCache {
    files: HashMap<PathBuf, Arc<ObjMesh>>,
}

impl ObjCache {
    /// The OBJ at `path`, relative to the directory of the scene file `scene`.
    pub(super) fn load(&mut self, scene: &Path, path: &Path) -> Result<Arc<ObjMesh>, ObjLoadError> {
        let full = match scene.parent() {
            Some(dir) => dir.join(path),
            None => path.to_path_buf(),
        };
        if let Some(obj) = self.files.get(&full) {
            return Ok(obj.clone());
        }
        let bytes = std::fs::read(&full).map_err(ObjLoadError::Read)?;
        let text = String::from_utf8_lossy(&bytes);
        let obj = Arc::new(
            obj::parse(&text, obj::Records::All).map_err(|e| ObjLoadError::Obj(full.clone(), e))?,
        );
        self.files.insert(full, obj.clone());
        Ok(obj)
    }
}
