//! What the command-line tests share: the library's temporary directory for tests.

#[path = "../../../glint/src/test_dir.rs"]
mod test_dir;
#[allow(unused_imports)] // not every test binary makes a directory
pub use test_dir::TestDir;
