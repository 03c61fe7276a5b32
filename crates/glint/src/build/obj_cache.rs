//! Stage 2, the OBJ cache: each OBJ file read once per build, however many objects use it.

use crate::obj::{self, ObjFileError, ObjMesh};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// OBJ files read so far in one build, so that a mesh used by several objects is read
/// once.
#[derive(Default)]
pub(super) struct ObjCache {
    files: HashMap<PathBuf, Arc<ObjMesh>>,
}

impl ObjCache {
    /// The OBJ at `path`, relative to the directory of the scene file `scene`.
    pub(super) fn load(&mut self, scene: &Path, path: &Path) -> Result<Arc<ObjMesh>, ObjFileError> {
        let full = match scene.parent() {
            Some(dir) => dir.join(path),
            None => path.to_path_buf(),
        };
        if let Some(obj) = self.files.get(&full) {
            return Ok(obj.clone());
        }
        let obj = Arc::new(obj::read_file(&full, obj::Records::All)?);
        self.files.insert(full, obj.clone());
        Ok(obj)
    }
}
