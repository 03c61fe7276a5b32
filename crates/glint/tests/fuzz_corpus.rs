//! Replays every input of the committed fuzz corpus (`fuzz/corpus/<target>/`) through
//! the same code the fuzz targets run (`fuzz_harness`), without libFuzzer: every input
//! the fuzzer ever kept, crashes it found included, stays a regression test.

mod fuzz_harness;

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

/// Runs `run` on every file of `fuzz/corpus/<target>`; returns how many there were.
fn replay(target: &str, run: impl Fn(&[u8])) -> usize {
    let dir = root().join("corpus").join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    for file in &files {
        let data = std::fs::read(file).unwrap();
        // The name of the input that fails is what one needs to reproduce it.
        eprintln!("replaying {}", file.display());
        run(&data);
    }
    files.len()
}

#[test]
fn scene_bytes_corpus() {
    let assets = root().join("assets");
    assert!(replay("scene_bytes", |d| fuzz_harness::scene_bytes(d, &assets)) > 0);
}

#[test]
fn scene_struct_corpus() {
    let assets = root().join("assets");
    assert!(replay("scene_struct", |d| fuzz_harness::scene_struct(d, &assets)) > 0);
}

#[test]
fn obj_corpus() {
    assert!(replay("obj", fuzz_harness::obj_bytes) > 0);
}

#[test]
fn texture_corpus() {
    assert!(replay("texture", fuzz_harness::texture_bytes) > 0);
}

#[test]
fn gltf_corpus() {
    assert!(replay("gltf", fuzz_harness::gltf_bytes) > 0);
}
