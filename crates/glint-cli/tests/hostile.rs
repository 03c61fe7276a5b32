//! Hostile input to the `glint` binary, one test per class of issue 9 that only the
//! command line shows: signals, `--threads`, `bench`'s budget, atomic screenshots, and
//! how errors are printed. The library's classes are in `crates/glint/tests/hostile.rs`.

mod common;
use common::TestDir;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn glint(dir: &TestDir, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_glint")).args(args).current_dir(&dir.0).output().unwrap()
}

fn spawn(dir: &TestDir, args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_glint"))
        .args(args)
        .current_dir(&dir.0)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn signal(child: &Child, name: &str) {
    let status =
        Command::new("kill").args([&format!("-{name}"), &child.id().to_string()]).status().unwrap();
    assert!(status.success());
}

/// A sphere under a light, rendered slowly enough (many samples) to be interrupted.
const SCENE: &str = "[render]\nwidth = 64\nheight = 48\n\
    [[lights]]\ntype = \"point\"\nposition = [0, 4, 1]\nintensity = [20, 20, 20]\n\
    [[materials]]\nname = \"white\"\ntype = \"diffuse\"\n\
    [[objects]]\ntype = \"sphere\"\ncenter = [0, 0, -3]\nradius = 1\nmaterial = \"white\"\n";

const TRIANGLE_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

// ---- Hangs: --threads -----------------------------------------------------------------

#[test]
fn threads_above_1024_are_refused_by_the_parser() {
    let dir = TestDir::new("threads");
    for n in ["1025", "10000", "18446744073709551615"] {
        for command in [&["render"][..], &["view", "--screenshot", "x.png"], &["bench", "m.obj"]] {
            let args: Vec<&str> = command.iter().copied().chain(["--threads", n]).collect();
            let start = Instant::now();
            let out = glint(&dir, &args);
            assert_eq!(out.status.code(), Some(2), "{args:?}");
            let message = stderr(&out);
            assert!(
                message.contains(&format!(
                    "invalid value '{n}' for '--threads <N>': {n} is not in 1..=1024"
                )),
                "{args:?}: {message}"
            );
            assert!(start.elapsed() < Duration::from_secs(5));
        }
    }
    assert!(dir.entries().is_empty());
}

// ---- Allocations without a bound: bench -----------------------------------------------

#[test]
fn bench_refuses_a_film_over_the_shared_budget_before_allocating() {
    let dir = TestDir::new("bench-budget");
    std::fs::write(dir.path("m.obj"), TRIANGLE_OBJ).unwrap();
    let start = Instant::now();
    let out = glint(&dir, &["bench", "m.obj", "--width", "32768", "--height", "32768"]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        stderr(&out),
        "error: a 32768x32768 image needs 48.0 GiB of memory (48 bytes a pixel), more than the \
         limit of 2.0 GiB; choose a smaller --width or --height\n"
    );
    assert!(start.elapsed() < Duration::from_secs(5));
}

#[test]
fn bench_refuses_files_that_are_no_mesh_naming_them() {
    let dir = TestDir::new("bench-files");
    std::fs::write(dir.path("empty.obj"), b"").unwrap();
    for (path, expected) in [
        ("/dev/zero", "error: cannot read /dev/zero: is a device, not a regular file\n"),
        (
            "empty.obj",
            "error: empty.obj: no triangles (no f records): empty, or not a Wavefront OBJ file\n",
        ),
        ("missing.obj", "error: cannot read missing.obj: No such file or directory\n"),
    ] {
        let out = glint(&dir, &["bench", path, "--frames", "1"]);
        assert_eq!(out.status.code(), Some(1), "{path}");
        assert_eq!(stderr(&out), expected, "{path}");
    }
}

// ---- Debris and torn files ------------------------------------------------------------

/// SIGTERM during the render: exit status 143, and nothing but the scene left.
#[test]
fn sigterm_mid_render_exits_143_and_leaves_nothing() {
    let dir = TestDir::new("sigterm");
    std::fs::write(dir.path("scene.toml"), SCENE).unwrap();
    let child = spawn(&dir, &["render", "scene.toml", "--samples", "100000", "-o", "out.pfm"]);
    std::thread::sleep(Duration::from_millis(700));
    signal(&child, "TERM");
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(143), "{}", stderr(&out));
    assert_eq!(dir.entries(), ["scene.toml"]);
}

/// SIGINT while the image is being written: the temporary file is removed, status 130.
#[test]
fn sigint_while_writing_removes_the_temporary_file() {
    let dir = TestDir::new("sigint-write");
    // No objects: the render is quick, the 3000 x 3000 PFM (108 MB, fsynced) is not.
    std::fs::write(dir.path("scene.toml"), "[render]\nwidth = 3000\nheight = 3000\n").unwrap();
    let mut child = spawn(&dir, &["render", "scene.toml", "-o", "out.pfm"]);
    let deadline = Instant::now() + Duration::from_secs(120);
    let seen = loop {
        if dir.entries().iter().any(|n| n.starts_with(".out.pfm.tmp-")) {
            break true;
        }
        if child.try_wait().unwrap().is_some() || Instant::now() > deadline {
            break false;
        }
        std::thread::sleep(Duration::from_micros(200));
    };
    assert!(seen, "the temporary file was never seen: the write was too quick to interrupt");
    signal(&child, "INT");
    let out = child.wait_with_output().unwrap();
    // Either the signal came in time (130, nothing left) or the rename had just happened
    // (0, the finished image); never a temporary file.
    let entries = dir.entries();
    match out.status.code() {
        Some(130) => assert_eq!(entries, ["scene.toml"]),
        Some(0) => assert_eq!(entries, ["out.pfm", "scene.toml"]),
        other => panic!("exit status {other:?}: {}", stderr(&out)),
    }
}

#[test]
fn view_screenshot_replaces_a_file_whole_and_refuses_what_is_not_png() {
    let dir = TestDir::new("screenshot");
    std::fs::write(dir.path("scene.toml"), SCENE).unwrap();
    std::fs::write(dir.path("shot.png"), b"old").unwrap();
    let out = glint(&dir, &["view", "scene.toml", "--screenshot", "shot.png"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(image::open(dir.path("shot.png")).unwrap().to_rgb8().dimensions(), (1024, 512));
    assert_eq!(dir.entries(), ["scene.toml", "shot.png"]);

    // A name that is not a PNG is refused before any frame, the old file untouched.
    std::fs::write(dir.path("shot.jpg"), b"old").unwrap();
    let out = glint(&dir, &["view", "scene.toml", "--screenshot", "shot.jpg"]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(stderr(&out), "error: shot.jpg: --screenshot writes a PNG; name a .png file\n");
    assert_eq!(std::fs::read(dir.path("shot.jpg")).unwrap(), b"old");

    // A target that cannot be replaced (a non-empty directory): an error, no debris.
    std::fs::create_dir(dir.path("dir.png")).unwrap();
    std::fs::write(dir.path("dir.png/keep"), b"x").unwrap();
    let out = glint(&dir, &["view", "scene.toml", "--screenshot", "dir.png"]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(dir.entries(), ["dir.png", "scene.toml", "shot.jpg", "shot.png"]);
}

// ---- Silent accepts and weak messages -------------------------------------------------

#[test]
fn an_io_error_prints_its_cause_once() {
    let dir = TestDir::new("io-once");
    std::fs::write(dir.path("scene.toml"), SCENE).unwrap();
    let out = glint(&dir, &["render", "scene.toml", "-o", "no/such/dir/out.png"]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        stderr(&out),
        "error: cannot write no/such/dir/out.png: No such file or directory (os error 2)\n"
    );
}

#[test]
fn a_fifo_as_the_scene_is_refused_not_waited_on() {
    let dir = TestDir::new("fifo-scene");
    assert!(Command::new("mkfifo").arg(dir.path("scene.toml")).status().unwrap().success());
    let mut child = spawn(&dir, &["render", "scene.toml"]);
    let deadline = Instant::now() + Duration::from_secs(10);
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("glint waited on the FIFO");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        stderr(&out),
        "error: scene.toml: cannot read the scene file: is a FIFO, not a regular file\n"
    );
}

// ---- Stack overflow -------------------------------------------------------------------

fn repo_file(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(path)
}

#[test]
fn mirrors_at_max_depth_10000_do_not_overflow_the_stack() {
    let dir = TestDir::new("mirrors");
    let scene = repo_file("scenes/mirrors.toml");
    let scene = scene.to_str().unwrap();
    let out = glint(
        &dir,
        &[
            "render",
            scene,
            "--max-depth",
            "10000",
            "--width",
            "32",
            "--height",
            "24",
            "-o",
            "m.png",
        ],
    );
    assert!(out.status.success(), "{:?}: {}", out.status, stderr(&out));
    let mirrors =
        std::fs::read_to_string(scene).unwrap().replace("max_depth = 16", "max_depth = 10000");
    std::fs::write(dir.path("deep.toml"), mirrors).unwrap();
    let out = glint(&dir, &["view", "deep.toml", "--screenshot", "shot.png"]);
    assert!(out.status.success(), "{:?}: {}", out.status, stderr(&out));
}
