//! End-to-end tests of the `glint` binary: arguments, errors, and real renders read back.

mod common;
use common::TestDir;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A diffuse sphere at the origin under a point light above, right and in front of it.
const TINY_SCENE: &str = r#"
[render]
width = 32
height = 24

[camera]
position = [0, 0, 3]
look_at = [0, 0, 0]
fov = 45

[[lights]]
type = "point"
position = [0, 4, 1]
intensity = [20, 20, 20]

[[materials]]
name = "white"
type = "diffuse"
albedo = [0.8, 0.8, 0.8]

[[objects]]
type = "sphere"
center = [0, 0, 0]
radius = 1
material = "white"
"#;

/// A test directory with the tiny scene written into it, as `scene.toml`.
fn tiny_scene_dir(name: &str) -> (TestDir, PathBuf) {
    let dir = TestDir::new(name);
    let scene = dir.path("scene.toml");
    std::fs::write(&scene, TINY_SCENE).unwrap();
    (dir, scene)
}

/// Runs glint in `dir` (so a default `glint.png` would land there, not in the source tree).
fn glint(dir: &TestDir, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_glint")).args(args).current_dir(&dir.0).output().unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Width, height and the RGB floats of a PFM, rows reordered top to bottom.
fn read_pfm(path: &Path) -> (u32, u32, Vec<f32>) {
    let bytes = std::fs::read(path).unwrap();
    let mut lines = bytes.splitn(4, |&b| b == b'\n');
    assert_eq!(lines.next().unwrap(), b"PF", "colour PFM magic");
    let size = text(lines.next().unwrap());
    let mut size = size.split_whitespace().map(|n| n.parse::<u32>().unwrap());
    let (width, height) = (size.next().unwrap(), size.next().unwrap());
    let scale: f32 = text(lines.next().unwrap()).trim().parse().unwrap();
    assert!(scale < 0.0, "little-endian PFM has a negative scale, got {scale}");
    let data = lines.next().unwrap();
    assert_eq!(data.len(), width as usize * height as usize * 12);
    let floats: Vec<f32> =
        data.chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().unwrap())).collect();
    // PFM stores the bottom row first.
    let rows: Vec<&[f32]> = floats.chunks_exact(width as usize * 3).rev().collect();
    (width, height, rows.concat())
}

/// Sum of all channels in the top half and in the bottom half of a top-to-bottom image.
fn half_sums(values: &[f32], width: u32, height: u32) -> (f32, f32) {
    let row = width as usize * 3;
    let half = height as usize / 2 * row;
    (values[..half].iter().sum(), values[values.len() - half..].iter().sum())
}

fn assert_summary(output: &Output, out: &Path, width: u32, height: u32, spp: u32) {
    let stdout = text(&output.stdout);
    let expected = format!("wrote {}: {width}x{height}, {spp} spp, ", out.display());
    assert_eq!(stdout.lines().count(), 1, "one summary line: {stdout:?}");
    assert!(stdout.starts_with(&expected), "{stdout:?} should start with {expected:?}");
    assert!(stdout.contains(" M rays, ") && stdout.contains(" Mrays/s, load "), "{stdout:?}");
    // The peak memory, on Linux from VmHWM: some MiB, last on the line.
    let peak = stdout.trim_end().rsplit_once(", peak ").map(|(_, p)| p);
    let mib = peak.and_then(|p| p.strip_suffix(" MiB")).and_then(|m| m.parse::<u64>().ok());
    assert!(mib.is_some_and(|m| m >= 1), "{stdout:?}");
}

fn assert_succeeded(output: &Output) {
    assert!(output.status.success(), "glint failed ({}): {}", output.status, text(&output.stderr));
}

#[test]
fn help_explains_every_option() {
    let dir = TestDir::new("help");
    let top = glint(&dir, &["--help"]);
    assert_succeeded(&top);
    let top = text(&top.stdout);
    for needle in ["render", "docs/scene-format.md", "PNG", "EXR", "PFM", "Examples"] {
        assert!(top.contains(needle), "`glint --help` lacks {needle:?}:\n{top}");
    }

    let render = glint(&dir, &["render", "--help"]);
    assert_succeeded(&render);
    let render = text(&render.stdout);
    for needle in [
        "[SCENE]",
        "-o, --output",
        "--width",
        "--height",
        "--samples",
        "--max-depth",
        "--seed",
        "--threads",
        "--exposure",
        "glint.png",
        ".png",
        ".exr",
        ".pfm",
        "docs/scene-format.md",
        "Examples",
    ] {
        assert!(render.contains(needle), "`glint render --help` lacks {needle:?}:\n{render}");
    }
    assert!(dir.entries().is_empty());
}

#[test]
fn version_is_printed() {
    let dir = TestDir::new("version");
    let output = glint(&dir, &["--version"]);
    assert_succeeded(&output);
    assert_eq!(text(&output.stdout).trim(), format!("glint {}", env!("CARGO_PKG_VERSION")));
}

#[test]
fn unknown_output_extension_fails_before_rendering_and_writes_nothing() {
    let (dir, scene) = tiny_scene_dir("bad-extension");
    let out = dir.path("picture.jpg");
    // A negative exposure must parse as a value, not as a flag.
    let args = ["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--exposure", "-1"];
    let output = glint(&dir, &args);
    assert_eq!(output.status.code(), Some(1));
    let stderr = text(&output.stderr);
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(stderr.contains("picture.jpg") && stderr.contains("\".jpg\""), "{stderr}");
    assert!(stderr.contains(".png") && stderr.contains(".exr") && stderr.contains(".pfm"));
    assert!(output.stdout.is_empty());
    assert_eq!(dir.entries(), ["scene.toml"]);
}

#[test]
fn missing_scene_file_fails_with_its_path() {
    let dir = TestDir::new("missing-scene");
    let scene = dir.path("no-such-scene.toml");
    let output = glint(&dir, &["render", scene.to_str().unwrap(), "-o", "out.png"]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = text(&output.stderr);
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(stderr.contains(scene.to_str().unwrap()), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(dir.entries().is_empty());
}

#[test]
fn out_of_range_options_fail() {
    let (dir, scene) = tiny_scene_dir("bad-options");
    let scene = scene.to_str().unwrap();
    for (option, value) in [
        ("--width", "0"),
        ("--height", "40000"),
        ("--samples", "0"),
        ("--max-depth", "0"),
        ("--threads", "0"),
        ("--exposure", "nan"),
        ("--width", "wide"),
    ] {
        let output = glint(&dir, &["render", scene, option, value, "-o", "out.png"]);
        assert!(!output.status.success(), "{option} {value} was accepted");
        let stderr = text(&output.stderr);
        assert!(stderr.starts_with("error: ") && stderr.contains(option), "{stderr}");
    }
    assert_eq!(dir.entries(), ["scene.toml"]);
}

#[test]
fn film_too_large_after_overrides_fails() {
    let (dir, scene) = tiny_scene_dir("too-large");
    let args = ["render", scene.to_str().unwrap(), "--width", "32768", "--height", "32768"];
    let output = glint(&dir, &args);
    assert_eq!(output.status.code(), Some(1));
    let stderr = text(&output.stderr);
    assert!(stderr.contains("32768x32768"), "{stderr}");
    assert_eq!(dir.entries(), ["scene.toml"]);
}

#[test]
fn renders_png_exr_and_pfm_of_the_right_size() {
    let (dir, scene) = tiny_scene_dir("formats");
    let scene = scene.to_str().unwrap();
    let mut halves = Vec::new();
    for name in ["sphere.png", "sphere.exr", "sphere.pfm"] {
        let out = dir.path(name);
        let output = glint(&dir, &["render", scene, "-o", out.to_str().unwrap()]);
        assert_succeeded(&output);
        assert_summary(&output, &out, 32, 24, 1);
        // Not a terminal: no progress bar, and this scene has nothing to warn about.
        assert!(output.stderr.is_empty(), "{}", text(&output.stderr));

        let (width, height, values) = if name.ends_with(".pfm") {
            read_pfm(&out)
        } else {
            let image = image::open(&out).unwrap().to_rgb32f();
            (image.width(), image.height(), image.into_raw())
        };
        assert_eq!((width, height), (32, 24), "{name}");
        halves.push(half_sums(&values, width, height));
    }
    // The light is above the sphere: in every format the top half must be the brighter one
    // (this catches a PFM written top row first).
    for (name, (top, bottom)) in ["png", "exr", "pfm"].iter().zip(&halves) {
        assert!(*top > 2.0 * *bottom && *top > 0.0, "{name}: top {top}, bottom {bottom}");
    }
    assert_eq!(dir.entries(), ["scene.toml", "sphere.exr", "sphere.pfm", "sphere.png"]);
}

#[test]
fn command_line_overrides_the_render_table() {
    let (dir, scene) = tiny_scene_dir("overrides");
    let out = dir.path("small.png");
    let args = [
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--width",
        "8",
        "--height",
        "6",
        "--samples",
        "4",
        "--max-depth",
        "2",
        "--seed",
        "7",
        "--threads",
        "1",
        "--exposure",
        "-1",
    ];
    let output = glint(&dir, &args);
    assert_succeeded(&output);
    assert_summary(&output, &out, 8, 6, 4);
    let image = image::open(&out).unwrap();
    assert_eq!((image.width(), image.height()), (8, 6));
}

#[test]
fn exposure_one_doubles_the_float_output() {
    let (dir, scene) = tiny_scene_dir("exposure");
    let scene = scene.to_str().unwrap();
    let plain = dir.path("plain.pfm");
    let bright = dir.path("bright.pfm");
    assert_succeeded(&glint(&dir, &["render", scene, "-o", plain.to_str().unwrap()]));
    let args = ["render", scene, "-o", bright.to_str().unwrap(), "--exposure", "1"];
    assert_succeeded(&glint(&dir, &args));
    let (_, _, plain) = read_pfm(&plain);
    let (_, _, bright) = read_pfm(&bright);
    assert!(plain.iter().any(|&v| v > 0.0));
    for (p, b) in plain.iter().zip(&bright) {
        assert_eq!(p * 2.0, *b);
    }
}

#[test]
fn default_output_is_glint_png_in_the_working_directory() {
    let (dir, _) = tiny_scene_dir("default-output");
    let output = glint(&dir, &["render", "scene.toml", "--width", "4", "--height", "3"]);
    assert_succeeded(&output);
    assert_summary(&output, Path::new("glint.png"), 4, 3, 1);
    let image = image::open(dir.path("glint.png")).unwrap();
    assert_eq!((image.width(), image.height()), (4, 3));
}

#[test]
fn renders_the_built_in_scene_without_a_scene_file() {
    let dir = TestDir::new("built-in");
    let out = dir.path("default.pfm");
    let args = ["render", "-o", out.to_str().unwrap(), "--width", "16", "--height", "12"];
    let output = glint(&dir, &args);
    assert_succeeded(&output);
    assert_summary(&output, &out, 16, 12, read_default_samples());
    let (width, height, _) = read_pfm(&out);
    assert_eq!((width, height), (16, 12));
    assert_eq!(dir.entries(), ["default.pfm"]);
}

/// The built-in scene's own sample count, which the summary reports.
fn read_default_samples() -> u32 {
    let desc = glint::desc::parse_str(glint::DEFAULT_SCENE, Path::new("scenes/default.toml"))
        .expect("the built-in scene parses");
    desc.render.samples
}

#[test]
fn bench_prints_checksums_as_text_and_as_json() {
    let dir = TestDir::new("bench");
    let obj = dir.0.join("quad.obj");
    std::fs::write(&obj, "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n").unwrap();
    let args = ["bench", obj.to_str().unwrap(), "--width", "32", "--height", "32"];
    let out = Command::new(env!("CARGO_BIN_EXE_glint"))
        .args(args)
        .args(["--frames", "2", "--threads", "2"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains(": 2 triangles"), "{text}");
    assert!(text.contains("primary") && text.contains("Mrays/s"), "{text}");
    assert!(text.contains("checksums: primary hits "), "{text}");
    let out = Command::new(env!("CARGO_BIN_EXE_glint"))
        .args(args)
        .args(["--frames", "1", "--json", "--camera", "0,0,5,0,0,0", "--light", "0,3,3"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json = String::from_utf8(out.stdout).unwrap();
    assert!(json.starts_with('{') && json.trim_end().ends_with('}'), "{json}");
    assert!(json.contains("\"triangles\": 2") && json.contains("\"primary_hits\": "), "{json}");
    assert!(json.contains("\"position\": [0, 0, 5]"), "{json}");

    // A bad OBJ names its line; a missing one names the file; a bad option is a usage error.
    std::fs::write(&obj, "v 0 0 0\nf 1 1 2\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_glint")).args(args).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("quad.obj:2: f: vertex index 2"));
    let out =
        Command::new(env!("CARGO_BIN_EXE_glint")).args(["bench", "nowhere.obj"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let out = Command::new(env!("CARGO_BIN_EXE_glint"))
        .args(["bench", "x.obj", "--camera", "1,2,3"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn a_glb_renders_without_a_scene_file() {
    // The obj2gltf teapot: the model's default 4:3 framing at 800 wide, overridden here.
    let dir = TestDir::new("glb");
    let model =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/meshes/teapot_obj2gltf.glb");
    let out = dir.path("teapot.pfm");
    let output = glint(
        &dir,
        &[
            "render",
            model.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--samples",
            "2",
            "--width",
            "40",
            "--height",
            "30",
        ],
    );
    assert_succeeded(&output);
    assert_summary(&output, &out, 40, 30, 2);
    let (_, _, values) = read_pfm(&out);
    // The centre pixel is the teapot's red glaze, lit: more red than blue. The corners are
    // the sky.
    let centre = (15 * 40 + 20) * 3;
    assert!(values[centre] > 1.5 * values[centre + 2], "{:?}", &values[centre..centre + 3]);
    assert!(values[0] > 0.2 && values[2] > 0.2);
}
