use std::fmt;
use std::path::PathBuf;

/// A problem with a scene, located in its file: `scene.toml:14: objects[2].radius must be > 0`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneError {
    /// The scene file as the user named it.
    pub file: PathBuf,
    /// 1-based line, or 0 when the problem has no line (an unreadable file).
    pub line: u32,
    /// What is wrong, starting with the field path where there is one.
    pub message: String,
}

impl SceneError {
    pub fn new(file: impl Into<PathBuf>, line: u32, message: impl Into<String>) -> Self {
        SceneError { file: file.into(), line, message: message.into() }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            write!(f, "{}: {}", self.file.display(), self.message)
        } else {
            write!(f, "{}:{}: {}", self.file.display(), self.line, self.message)
        }
    }
}

impl std::error::Error for SceneError {}
