//! TOML text -> SceneDesc. TO BE IMPLEMENTED (helper).
use super::{SceneDesc, SceneError};
use std::path::Path;

/// Parses and validates scene text; `file` is only used in messages and kept in the result.
pub fn parse_str(text: &str, file: &Path) -> Result<SceneDesc, SceneError> {
    let _ = text;
    Err(SceneError::new(file, 0, "not implemented"))
}

/// Reads and parses a scene file; an unreadable file is an error with line 0.
pub fn parse_file(path: &Path) -> Result<SceneDesc, SceneError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| SceneError::new(path, 0, format!("cannot read the scene file: {e}")))?;
    parse_str(&text, path)
}
