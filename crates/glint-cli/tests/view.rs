//! `glint view` end to end: the headless screenshot against `glint render`, its errors,
//! and the real window under Xvfb (skipped, with a notice, where Xvfb is not installed;
//! `.ci/run` installs it).

mod common;
use common::TestDir;

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output};

/// Runs glint in `dir` with no display at all.
fn glint(dir: &TestDir, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_glint"))
        .args(args)
        .current_dir(&dir.0)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn assert_succeeded(output: &Output) {
    assert!(output.status.success(), "glint failed ({}): {}", output.status, text(&output.stderr));
}

fn read_rgb(path: &Path) -> image::RgbImage {
    image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8()
}

#[test]
fn the_screenshots_left_half_is_the_image_glint_render_writes() {
    let dir = TestDir::new("same");
    let (shot, render) = (dir.path("view.png"), dir.path("render.png"));
    let out = glint(&dir, &["view", "--frames", "3", "--screenshot", shot.to_str().unwrap()]);
    assert_succeeded(&out);
    let stdout = text(&out.stdout);
    assert!(
        stdout.starts_with(&format!("wrote {}: 1024x512, 3 frames in ", shot.display()))
            && stdout.contains(" frames/s still, ")
            && stdout.contains("2D view "),
        "{stdout}"
    );
    assert_succeeded(&glint(&dir, &["render", "--samples", "3", "-o", render.to_str().unwrap()]));

    let (shot, render) = (read_rgb(&shot), read_rgb(&render));
    assert_eq!(shot.dimensions(), (1024, 512));
    assert_eq!(render.dimensions(), (512, 512));
    let mut differ = 0;
    for (x, y, p) in render.enumerate_pixels() {
        differ += usize::from(shot.get_pixel(x, y) != p);
    }
    assert_eq!(differ, 0, "pixels of the left half that differ from glint render");
    // The right half holds the 2D view: more than a couple of colours.
    let mut colours: Vec<[u8; 3]> = (0..512)
        .flat_map(|y| (512..1024).map(move |x| (x, y)))
        .map(|(x, y)| shot.get_pixel(x, y).0)
        .collect();
    colours.sort();
    colours.dedup();
    assert!(colours.len() > 20, "the 2D view has {} colours", colours.len());
}

#[test]
fn frames_without_a_screenshot_and_bad_scenes_are_refused() {
    let dir = TestDir::new("refused");
    let out = glint(&dir, &["view", "--frames", "2"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("--screenshot"), "{}", text(&out.stderr));

    let scene = dir.path("bad.toml");
    std::fs::write(&scene, glint::DEFAULT_SCENE.replace("radius = 0.65", "radius = -0.65"))
        .unwrap();
    let shot = dir.path("s.png");
    let out =
        glint(&dir, &["view", scene.to_str().unwrap(), "--screenshot", shot.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(stderr.contains("bad.toml:") && stderr.contains("radius"), "{stderr}");
    assert!(!shot.exists());

    // Without --screenshot and without a display, the window cannot open: a clear error.
    let out = glint(&dir, &["view"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("window"), "{}", text(&out.stderr));
}

#[test]
fn view_help_lists_every_key() {
    let dir = TestDir::new("help");
    let out = glint(&dir, &["view", "--help"]);
    assert_succeeded(&out);
    let help = text(&out.stdout);
    for needle in [
        "--frames",
        "--screenshot",
        "--threads",
        "W A S D",
        "Space",
        "Shift",
        "arrow keys",
        "Tab",
        "[ / ]",
        "+ / -",
        "Esc / Q",
        "right drag",
        "wheel",
        "left click",
    ] {
        assert!(help.contains(needle), "`glint view --help` lacks {needle:?}:\n{help}");
    }
}

// ---- the real window under Xvfb ----

fn have(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Runs the viewer under a private Xvfb, sends `keys`, saves a screenshot and quits it
/// with Escape; fails unless Escape made it quit.
fn window_shot(dir: &TestDir, name: &str, keys: &str) -> image::RgbImage {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tools/xvfb-screenshot.sh");
    let out = dir.path(name);
    let run = Command::new("bash")
        .arg(&script)
        .arg(&out)
        .arg(env!("CARGO_BIN_EXE_glint"))
        .args(["view", "--threads", "2"])
        .current_dir(&dir.0)
        .env("SHOT_KEYS", keys)
        .env("SHOT_KEY_HOLD", "0.8")
        .env("SHOT_DELAY", "3")
        .env("SHOT_EXPECT_QUIT", "1")
        .env("SHOT_QUIT_TIMEOUT", "10")
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "xvfb-screenshot.sh failed ({}; 5 means Escape did not quit):\n{}\n{}",
        run.status,
        text(&run.stdout),
        text(&run.stderr)
    );
    read_rgb(&out)
}

/// The mean position of the camera dot (pure yellow) in the 2D view.
fn camera_dot(img: &image::RgbImage) -> Option<(f32, f32)> {
    let (mut n, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for (x, y, p) in img.enumerate_pixels() {
        if x >= 512 && p.0 == [255, 255, 0] {
            n += 1.0;
            sx += x as f32;
            sy += y as f32;
        }
    }
    (n > 0.0).then(|| (sx / n, sy / n))
}

/// Pixels of the 3D view showing the default scene's sky (its background colour).
fn sky_pixels(img: &image::RgbImage) -> usize {
    // The default scene's background, as the window shows it.
    let desc = glint::desc::parse_str(glint::DEFAULT_SCENE, "default.toml".as_ref()).unwrap();
    let bg = desc.render.background;
    let sky = [bg.x, bg.y, bg.z].map(glint::output::srgb_encode);
    img.enumerate_pixels()
        .filter(|(x, _, p)| *x < 512 && p.0.iter().zip(sky).all(|(&a, b)| a.abs_diff(b) <= 2))
        .count()
}

#[test]
fn the_window_opens_moves_with_w_and_quits_with_escape() {
    let missing: Vec<&str> =
        ["Xvfb", "xdotool", "import"].into_iter().filter(|t| !have(t)).collect();
    if !missing.is_empty() {
        // Straight to stderr: the test harness would swallow `println!` of a passing test.
        let _ = writeln!(
            std::io::stderr(),
            "skipped: the window test needs {missing:?} (apt-get install xvfb xdotool imagemagick; \
             .ci/run installs them)"
        );
        return;
    }
    let dir = TestDir::new("window");
    let still = window_shot(&dir, "still.png", "");
    let walked = window_shot(&dir, "walked.png", "w");
    assert_eq!(still.dimensions(), (1024, 512), "the window opens at 1024x512");
    assert_eq!(walked.dimensions(), (1024, 512));

    // W walks forward (-z), which is up the 2D view: the camera dot rises.
    let (a, b) =
        (camera_dot(&still).expect("camera dot"), camera_dot(&walked).expect("camera dot"));
    assert!(b.1 < a.1 - 5.0 && (b.0 - a.0).abs() < 2.0, "camera dot {a:?} -> {b:?}");
    // And the spheres come closer: they fill more of the 3D view, hiding sky.
    let (sky_a, sky_b) = (sky_pixels(&still), sky_pixels(&walked));
    println!("camera dot {a:?} -> {b:?}, sky pixels {sky_a} -> {sky_b}");
    assert!(sky_b * 100 < sky_a * 98, "sky pixels {sky_a} -> {sky_b}");
}
