//! Structure-aware scenes (typed parts, troublesome numbers) that get past the parser, built and rendered at 8x8.
#![no_main]

#[path = "../../crates/glint/tests/fuzz_harness/mod.rs"]
mod fuzz_harness;

#[allow(dead_code)]
fn assets() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets")
}

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    fuzz_harness::scene_struct(data, &assets());
});
