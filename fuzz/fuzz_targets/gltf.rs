//! Arbitrary bytes as a glTF file, then as the scene `glint render model.glb` makes.
#![no_main]

#[path = "../../crates/glint/tests/fuzz_harness/mod.rs"]
mod fuzz_harness;

#[allow(dead_code)]
fn assets() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets")
}

libfuzzer_sys::fuzz_target!(
    // libfuzzer-sys's panic hook aborts at every panic, also one the code catches: the
    // glTF loader catches the `gltf` crate's panics on some invalid files and refuses the
    // file. So the hook is the default one again; a panic nothing catches still aborts
    // the run (libfuzzer-sys's own `catch_unwind`), its message printed.
    init: drop(std::panic::take_hook()),
    |data: &[u8]| {
        fuzz_harness::gltf_bytes(data);
    }
);
