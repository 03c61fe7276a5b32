//! Arbitrary bytes as a scene file: parse, build, and an 8x8 render of what builds.
#![no_main]

#[path = "../../crates/glint/tests/fuzz_harness/mod.rs"]
mod fuzz_harness;

#[allow(dead_code)]
fn assets() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets")
}

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    fuzz_harness::scene_bytes(data, &assets());
});
