//! End-to-end tests of the render-farm commands: `glint render --tile`, `glint merge` and
//! `glint render --frame`, each checked against a plain `glint render`, byte for byte.

mod common;
use common::TestDir;

use std::path::Path;
use std::process::{Command, Output};

fn scene(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes").join(name).display().to_string()
}

/// Runs glint in `dir` with `env` added to its environment.
fn glint_env(dir: &TestDir, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_glint"));
    command.args(args).current_dir(&dir.0);
    command.env_remove("SLURM_ARRAY_TASK_ID").env_remove("JOB_COMPLETION_INDEX");
    for (k, v) in env {
        command.env(k, v);
    }
    command.output().unwrap()
}

fn glint(dir: &TestDir, args: &[&str]) -> Output {
    glint_env(dir, args, &[])
}

fn ok(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "glint failed: {stderr}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn failed(out: &Output) -> String {
    assert_eq!(out.status.code(), Some(1), "glint did not fail as expected");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Path traced, with an exposure, at a size no tile count divides evenly, and over
/// several 64x64 chunks of an EXR (compressed in parallel: their order must not vary).
const SIZE: [&str; 8] = ["--width", "150", "--height", "71", "--samples", "1", "--exposure", "0.5"];

fn render_tiles(dir: &TestDir, scene: &str, count: u32) -> Vec<String> {
    (0..count)
        .map(|i| {
            let tile = format!("{i}/{count}");
            let mut args = vec!["render", scene, "--tile", &tile, "-o", "tile_##.exr"];
            args.extend(SIZE);
            let line = ok(&glint(dir, &args));
            assert!(line.contains(&format!("tile {tile}")) && line.contains("phases:"), "{line}");
            format!("tile_{i:02}.exr")
        })
        .collect()
}

#[test]
fn merged_tiles_are_byte_identical_to_a_whole_render() {
    let dir = TestDir::new("merge");
    let cornell = scene("cornell_path.toml");
    let parts = render_tiles(&dir, &cornell, 4);
    for ext in ["png", "exr", "pfm"] {
        let whole = format!("whole.{ext}");
        let mut args = vec!["render", &cornell, "-o", &whole];
        args.extend(SIZE);
        ok(&glint(&dir, &args));
        let merged = format!("merged.{ext}");
        let mut args = vec!["merge", "-o", &merged];
        args.extend(parts.iter().rev().map(String::as_str));
        let line = ok(&glint(&dir, &args));
        assert!(line.contains("150x71 from 4 parts"), "{line}");
        let (a, b) =
            (std::fs::read(dir.path(&whole)).unwrap(), std::fs::read(dir.path(&merged)).unwrap());
        assert!(a == b, "merged .{ext} differs from the whole render");
    }
}

#[test]
fn auto_takes_the_index_from_slurm_or_kubernetes() {
    let dir = TestDir::new("auto");
    let cornell = scene("cornell_path.toml");
    let mut args = vec!["render", &cornell, "--tile", "auto/3", "-o", "t#.exr"];
    args.extend(SIZE);
    ok(&glint_env(&dir, &args, &[("SLURM_ARRAY_TASK_ID", "2")]));
    ok(&glint_env(&dir, &args, &[("JOB_COMPLETION_INDEX", "0")]));
    assert_eq!(dir.entries(), ["t0.exr", "t2.exr"]);
    let message = failed(&glint(&dir, &args));
    assert!(message.contains("SLURM_ARRAY_TASK_ID"), "{message}");
}

#[test]
fn bad_merges_name_the_part_and_write_nothing() {
    let dir = TestDir::new("refuse");
    let cornell = scene("cornell_path.toml");
    let parts = render_tiles(&dir, &cornell, 3);
    let before = dir.entries();

    // Missing tile 1.
    let message = failed(&glint(&dir, &["merge", &parts[0], &parts[2], "-o", "out.png"]));
    assert!(message.contains("tile 1/3 is missing: rerun array index 1"), "{message}");

    // Tile 1 from another sample count: foreign.
    let mut args = vec!["render", &cornell, "--tile", "1/3", "-o", "other.exr"];
    args.extend(["--width", "150", "--height", "71", "--samples", "4", "--exposure", "0.5"]);
    ok(&glint(&dir, &args));
    let message =
        failed(&glint(&dir, &["merge", &parts[0], "other.exr", &parts[2], "-o", "out.png"]));
    assert!(message.contains("other.exr: foreign part"), "{message}");
    assert!(message.contains("samples: 4") && message.contains("array index 1"), "{message}");

    // Tile 1 from another scene file of the same size and settings.
    let mut args = vec!["render", "--tile", "1/3", "-o", "default.exr"];
    args.extend(SIZE);
    ok(&glint(&dir, &args));
    let message =
        failed(&glint(&dir, &["merge", &parts[0], "default.exr", &parts[2], "-o", "out.png"]));
    assert!(message.contains("a different scene file"), "{message}");

    // A part cut short, as by a node that died while copying it.
    let bytes = std::fs::read(dir.path(&parts[1])).unwrap();
    std::fs::write(dir.path("cut.exr"), &bytes[..bytes.len() / 2]).unwrap();
    let message =
        failed(&glint(&dir, &["merge", &parts[0], "cut.exr", &parts[2], "-o", "out.png"]));
    assert!(message.contains("cut.exr") && message.contains("rerun array index 1"), "{message}");

    let mut expected = before;
    expected.extend(["cut.exr", "default.exr", "other.exr"].map(String::from));
    expected.sort();
    assert_eq!(dir.entries(), expected, "a refused merge wrote something");
}

#[test]
fn tile_arguments_are_checked() {
    let dir = TestDir::new("args");
    let cornell = scene("cornell_path.toml");
    for (args, want) in [
        (vec!["render", &cornell, "--tile", "3/3", "-o", "a.exr"], "0 to 2"),
        (vec!["render", &cornell, "--tile", "0/2", "-o", "a.png"], "must end in .exr"),
        (vec!["render", &cornell, "--tile", "0/20", "--height", "10", "-o", "a.exr"], "at most 10"),
    ] {
        let message = failed(&glint(&dir, &args));
        assert!(message.contains(want), "{args:?}: {message}");
    }
    assert!(dir.entries().is_empty());
}

#[test]
fn frames_render_the_animated_camera() {
    let dir = TestDir::new("frames");
    let animation = scene("animation.toml");
    let small = ["--width", "40", "--height", "30"];
    let mut args = vec!["render", &animation, "--frame", "7", "-o", "frame_####.png"];
    args.extend(small);
    let line = ok(&glint(&dir, &args));
    assert!(line.contains("frame_0007.png") && line.contains("frame 7"), "{line}");
    let mut args = vec!["render", &animation, "--frame", "auto", "-o", "frame_####.png"];
    args.extend(small);
    ok(&glint_env(&dir, &args, &[("SLURM_ARRAY_TASK_ID", "8")]));

    // Frame 7 is the [animation] camera at 7/24 s; writing it as the [camera] table of a
    // copy of the scene must give the same bytes. Computed here from the file's keys, by
    // the library's own curve, and checked against the key values at the key times.
    let text = std::fs::read_to_string(&animation).unwrap();
    let desc = glint::desc::parse_str(&text, Path::new(&animation)).unwrap();
    let a = desc.animation.clone().unwrap();
    // 2 s at 24 fps is frame 48: the last key, held after it.
    let key = a.keys.last().unwrap();
    for frame in [48, 100] {
        let c = a.camera(&desc.camera, frame);
        assert_eq!((c.position, c.look_at, c.fov), (key.position, key.look_at, key.fov));
    }
    let c = a.camera(&desc.camera, 7);
    // The file with [camera] replaced by frame 7's camera and [animation] cut off.
    let camera_at = text.find("\n[camera]").unwrap() + 1;
    let rest = camera_at + text[camera_at..].find("\n[[").unwrap();
    let animation_at = text.find("\n[animation]").unwrap() + 1;
    let fixed = format!(
        "{}[camera]\nposition = [{}, {}, {}]\nlook_at = [{}, {}, {}]\nfov = {}\n{}",
        &text[..camera_at],
        c.position.x,
        c.position.y,
        c.position.z,
        c.look_at.x,
        c.look_at.y,
        c.look_at.z,
        c.fov,
        &text[rest..animation_at],
    );
    std::fs::write(dir.path("fixed.toml"), fixed).unwrap();
    let mut args = vec!["render", "fixed.toml", "-o", "fixed.png"];
    args.extend(small);
    ok(&glint(&dir, &args));
    let frame7 = std::fs::read(dir.path("frame_0007.png")).unwrap();
    assert!(frame7 == std::fs::read(dir.path("fixed.png")).unwrap(), "frame 7 differs");
    assert!(
        frame7 != std::fs::read(dir.path("frame_0008.png")).unwrap(),
        "the camera did not move"
    );

    // A tile of a frame: both numbers in the name, and the rows of that frame.
    let mut args = vec!["render", &animation, "--frame", "7", "--tile", "1/2", "-o", "f##_t#.exr"];
    args.extend(small);
    ok(&glint(&dir, &args));
    args[5] = "0/2";
    ok(&glint(&dir, &args));
    ok(&glint(&dir, &["merge", "f07_t0.exr", "f07_t1.exr", "-o", "merged7.png"]));
    assert!(frame7 == std::fs::read(dir.path("merged7.png")).unwrap(), "tiled frame 7 differs");
    args[7] = "f#.exr";
    assert!(failed(&glint(&dir, &args)).contains("two runs of #"));

    let message = failed(&glint(&dir, &["render", &animation, "--frame", "48"]));
    assert!(message.contains("48 frames, numbered 0 to 47"), "{message}");
    let message = failed(&glint(&dir, &["render", &scene("cornell.toml"), "--frame", "0"]));
    assert!(message.contains("no [animation]"), "{message}");
}
