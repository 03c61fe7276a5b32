//! The viewer's state and its frame, with no window: input arrives as [`Input`] values
//! and each [`Viewer::frame`] leaves a finished 1024x512 picture in [`Viewer::pixels`].
//! The window (`window.rs`) and the headless screenshot path drive the same code.

use crate::accumulate::Accumulation;
use crate::adaptive::{Adaptive, LEVELS};
use crate::controller::Controller;
use crate::debug::{self, DebugReport, Mode};
pub use crate::input::{HeldKeys, Input, KEYS, Key};
use crate::overlay::{CostScale, GREY, Overlay, WHITE, YELLOW};
use crate::panel2d::Panel2d;
use crate::rays;
use crate::slice;
use crate::text::Canvas;
use crate::watch::{FileWatch, POLL};
use glam::Vec2;
use glint::build::SceneNames;
use glint::camera::Camera;
use glint::desc::{IntegratorKind, RenderDesc, SceneDesc};
use glint::integrator::debug::DebugMode;
use glint::render::Renderer;
use glint::scene::Scene;
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Width of the window (and of a screenshot) in pixels.
pub const WIDTH: usize = 1024;
/// Height of the window in pixels.
pub const HEIGHT: usize = 512;
/// Side of each half: the 3D view on the left, the 2D view on the right.
pub const PANEL: u32 = 512;
/// Refinement stops here; the view is then idle.
pub const MAX_SAMPLES: u32 = 4096;
/// How long a note (the P key's) stays on screen.
const NOTE_TIME: Duration = Duration::from_secs(3);
/// Where the built-in scene would live; only for messages.
const DEFAULT_SCENE_PATH: &str = "scenes/default.toml";

/// Timings of the last frame and running rates, for the overlay and benchmarks.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timings {
    /// Seconds of the last 3D render (a sample pass or a debug image).
    pub render: f64,
    /// Seconds the last rebuild of the 2D view took (slice, ray trees, drawing).
    pub view2d: f64,
    /// Seconds of the last frame composition (film to sRGB, text).
    pub compose: f64,
    /// Rays cast by the last 3D render.
    pub rays: u64,
    /// Frames per second, smoothed over the last frames (0 until measured).
    pub fps: f64,
    /// Seconds of work in the last frame.
    pub frame: f64,
}

/// The viewer: a scene, its own camera and render settings, the accumulated image and the
/// 2D view. The scene is shared and read-only (an `Arc`, replaced whole on a reload); the
/// camera and settings are the viewer's and go to the library beside it in every call.
pub struct Viewer {
    /// The scene file being watched, `None` for the built-in scene.
    watch: Option<FileWatch>,
    desc: SceneDesc,
    scene: Arc<Scene>,
    /// The primitives' names, for the inspector (the builder's, beside the scene).
    names: SceneNames,
    /// Material names by index, for the inspector.
    materials: Vec<String>,
    renderer: Renderer,
    /// For the debug views, which the library's renderer does not compute.
    pool: rayon::ThreadPool,
    controller: Controller,
    /// The scene file's render settings with the integrator the P key picked.
    settings: RenderDesc,
    /// The 3D view's camera at its current resolution.
    camera: Camera,
    held: HeldKeys,
    /// A change the next frame must show (a drag, the fov, a reload).
    changed: bool,
    adaptive: Adaptive,
    accumulation: Accumulation,
    mode: Mode,
    /// What the last debug image found.
    debug: DebugReport,
    panel: Panel2d,
    /// The left half must be recomposed even without a new pass.
    dirty_3d: bool,
    help: bool,
    note: Option<(String, Instant)>,
    /// The last scene file error; the last good scene stays on screen meanwhile.
    error: Option<String>,
    /// The statistics overlay covers the 3D view (the window) or sits on the 2D view
    /// (screenshots, whose left half must be exactly the rendered image).
    pub overlay_in_3d: bool,
    timings: Timings,
    last_frame: Option<Instant>,
    pixels: Vec<u32>,
    playback: crate::playback::Playback,
}

/// Why a viewer could not start.
pub type Error = Box<dyn std::error::Error + Send + Sync>;

impl Viewer {
    /// A viewer of the scene file at `path` (the built-in scene for `None`), rendering
    /// on `threads` threads (every core for `None`).
    pub fn new(path: Option<&Path>, threads: Option<usize>) -> Result<Viewer, Error> {
        let desc = read(path)?;
        let (scene, names) = build(&desc)?;
        let renderer = Renderer::new(threads)?;
        let pool = rayon::ThreadPoolBuilder::new().num_threads(renderer.threads()).build()?;
        let controller = Controller::new(&desc.camera, speed_for(&scene, &desc));
        let panel = Panel2d::new(&scene, desc.camera.position, PANEL)
            .ok_or("cannot allocate the 2D view")?;
        glint::film_srgb::warm_up();
        let mut viewer = Viewer {
            watch: path.map(|p| FileWatch::new(p, POLL)),
            materials: desc.materials.iter().map(|m| m.name.clone()).collect(),
            settings: desc.render.clone(),
            camera: Camera::new(&desc.camera, LEVELS[0], LEVELS[0]),
            desc,
            scene: Arc::new(scene),
            names,
            renderer,
            pool,
            controller,
            held: HeldKeys::default(),
            changed: false,
            adaptive: Adaptive::default(),
            accumulation: Accumulation::default(),
            mode: Mode::Shaded,
            debug: DebugReport::default(),
            panel,
            dirty_3d: true,
            help: false,
            note: None,
            error: None,
            overlay_in_3d: true,
            timings: Timings::default(),
            last_frame: None,
            pixels: vec![0; WIDTH * HEIGHT],
            playback: Default::default(),
        };
        viewer.set_resolution(LEVELS[0]);
        Ok(viewer)
    }

    /// The finished picture, `0x00RRGGBB`, 1024x512, row-major.
    pub fn pixels(&self) -> &[u32] {
        &self.pixels
    }

    /// The timings of the last frame.
    pub fn timings(&self) -> Timings {
        self.timings
    }

    /// Sample passes accumulated in the 3D view.
    pub fn samples(&self) -> u32 {
        self.accumulation.samples()
    }

    /// The 3D view's current resolution (a side; the view is square).
    pub fn resolution(&self) -> u32 {
        self.accumulation.resolution()
    }

    /// The scene as built from the file.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The render settings the 3D view uses now.
    pub fn settings(&self) -> &RenderDesc {
        &self.settings
    }

    /// The 3D view's camera at its current resolution.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// What the 3D view shows.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The file name for the window title.
    pub fn title(&self) -> String {
        let name = self.watch.as_ref().map_or(Path::new(DEFAULT_SCENE_PATH), |w| w.path());
        format!("glint view - {}", name.display())
    }

    /// Whether frames still change without input (moving, refining, a note showing).
    pub fn animating(&self) -> bool {
        self.adaptive.moving()
            || self.held.any()
            || self.changed
            || self.panel.dirty()
            || self.dirty_3d
            || (self.mode == Mode::Shaded && self.samples() < MAX_SAMPLES)
            || self.note.is_some()
            || self.playback.playing
    }

    /// Applies one input; returns `true` when it asks to quit.
    pub fn handle(&mut self, input: Input) -> bool {
        match input {
            Input::Press(key) => return self.press(key),
            Input::Release(key) => {
                self.held.set(key, false);
            }
            Input::ReleaseAll => self.held.release_all(),
            Input::Drag { dx, dy } => self.changed |= self.controller.drag(dx, dy),
            Input::Click { x, y } => {
                if (0.0..PANEL as f32).contains(&x) && (0.0..PANEL as f32).contains(&y) {
                    let camera = self.full_camera();
                    let tree = rays::pick(&self.scene, &camera, &self.settings, x as u32, y as u32);
                    // The whole listing goes to stdout too: the window shows what fits.
                    for line in rays::listing(&tree, &self.names, &self.materials) {
                        println!("{line}");
                    }
                    self.panel.set_picked(Some(tree));
                }
            }
            Input::Wheel { x, y, lines } => {
                if x >= PANEL as f32 {
                    self.panel.zoom(Vec2::new(x - PANEL as f32, y), lines);
                }
            }
            Input::Pan { dx, dy } => self.panel.pan(Vec2::new(dx, dy)),
        }
        false
    }

    fn press(&mut self, key: Key) -> bool {
        if self.held.set(key, true) {
            return false;
        }
        match key {
            Key::Quit => return true,
            Key::MoreRays => self.panel.change_density(true),
            Key::FewerRays => self.panel.change_density(false),
            Key::FovDown => self.changed |= self.controller.change_fov(-2.0),
            Key::FovUp => self.changed |= self.controller.change_fov(2.0),
            Key::NextMode => {
                self.mode = self.mode.next();
                self.restart();
            }
            Key::PathTracing => {
                let next = match self.settings.integrator {
                    IntegratorKind::Whitted => IntegratorKind::Path,
                    IntegratorKind::Path => IntegratorKind::Whitted,
                };
                self.settings.integrator = next;
                self.note(match next {
                    IntegratorKind::Path => "path tracing (P: back to Whitted)",
                    IntegratorKind::Whitted => "Whitted (P: path tracing)",
                });
                self.restart();
            }
            Key::Help => {
                self.help = !self.help;
                self.dirty_3d = true;
            }
            Key::FitView => self.panel.fit(&self.scene, self.controller.camera().position),
            Key::ResetCamera => {
                self.controller = Controller::new(&self.desc.camera, self.controller.speed);
                self.changed = true;
            }
            Key::ClearPick => self.panel.set_picked(None),
            Key::Play => {
                let note = self.playback.toggle(self.desc.animation.as_ref());
                self.note(&note);
            }
            _ => {}
        }
        self.panel.invalidate();
        false
    }

    fn note(&mut self, text: &str) {
        self.note = Some((text.to_owned(), Instant::now()));
        self.dirty_3d = true;
    }

    /// The camera at the full 512x512, for the 2D view and picking.
    fn full_camera(&self) -> Camera {
        Camera::new(self.controller.camera(), PANEL, PANEL)
    }

    /// Sets the 3D view's resolution and camera, and starts its accumulation over.
    fn set_resolution(&mut self, res: u32) {
        self.camera = Camera::new(self.controller.camera(), res, res);
        self.accumulation.restart(res);
        self.dirty_3d = true;
    }

    fn restart(&mut self) {
        self.set_resolution(self.resolution());
    }

    /// One frame: `dt` seconds of held-key motion (0 for a still camera), a sample pass
    /// (or a debug image), the 2D view if anything it shows changed, and the picture.
    pub fn frame(&mut self, dt: f32) {
        let start = Instant::now();
        // Frames per second between two frames that both did work: an idle viewer
        // wakes only now and then, which says nothing about its speed.
        if let Some(last) = self.last_frame.take() {
            let interval = start.duration_since(last).as_secs_f64();
            if interval > 0.0 {
                let fps = 1.0 / interval;
                self.timings.fps =
                    if self.timings.fps > 0.0 { self.timings.fps * 0.9 + fps * 0.1 } else { fps };
            }
        }
        if self.watch.as_mut().is_some_and(FileWatch::changed) {
            let path = self.watch.as_ref().map(|w| w.path().to_path_buf()).unwrap_or_default();
            self.reload(&path);
        }
        if let Some((_, at)) = &self.note
            && at.elapsed() > NOTE_TIME
        {
            self.note = None;
            self.dirty_3d = true;
        }

        // Playing, the animation drives the camera (see playback.rs).
        if let Some(camera) =
            self.playback.advance(self.desc.animation.as_ref(), &self.desc.camera, dt)
        {
            self.controller = Controller::new(&camera, self.controller.speed);
            self.changed = true;
        }
        let changed =
            self.controller.update(self.held.motion(), dt) | std::mem::take(&mut self.changed);
        if changed {
            self.panel.invalidate();
        }
        let (res, flipped) = self.adaptive.update(changed, dt);
        if changed || flipped || res != self.resolution() {
            self.set_resolution(res);
        }

        let mut new_image = false;
        match self.mode {
            Mode::Debug(mode) if self.samples() == 0 => {
                let t = Instant::now();
                let (camera, settings, pool) = (&self.camera, &self.settings, &self.pool);
                let scene = &self.scene;
                self.debug = self
                    .accumulation
                    .set_image(|out| debug::render(scene, camera, settings, mode, pool, out));
                self.timings.render = t.elapsed().as_secs_f64();
                self.timings.rays = self.debug.rays;
                new_image = true;
            }
            Mode::Shaded if self.samples() < MAX_SAMPLES => {
                let stats = self.accumulation.add_pass(
                    &self.renderer,
                    &self.scene,
                    &self.camera,
                    &self.settings,
                );
                self.timings.render = stats.seconds;
                self.timings.rays = stats.rays;
                new_image = true;
                if self.adaptive.moving() {
                    self.adaptive.adapt(stats.seconds);
                }
            }
            _ => {}
        }

        if self.panel.dirty() {
            let t = Instant::now();
            let camera = self.full_camera();
            self.panel.redraw(&self.scene, &camera, &self.settings);
            self.timings.view2d = t.elapsed().as_secs_f64();
            new_image = true;
        }
        if new_image || self.dirty_3d {
            // The overlay shows this frame's work so far; composing is quick.
            self.timings.frame = start.elapsed().as_secs_f64();
            let t = Instant::now();
            self.compose();
            self.timings.compose = t.elapsed().as_secs_f64();
            self.dirty_3d = false;
        }
        if new_image {
            self.last_frame = Some(start);
        }
        self.timings.frame = start.elapsed().as_secs_f64();
    }

    /// Lays the film, the 2D view and the text into [`Viewer::pixels`].
    fn compose(&mut self) {
        let scale = self.settings.exposure.exp2();
        self.accumulation.compose(&mut self.pixels, WIDTH, PANEL as usize, scale);
        self.panel.blit(&mut self.pixels, WIDTH, PANEL as usize);
        let overlay = self.overlay();
        let mut canvas = Canvas { pixels: &mut self.pixels, width: WIDTH, height: HEIGHT };
        overlay.draw(&mut canvas, if self.overlay_in_3d { 0 } else { PANEL as i32 });
    }

    /// What the overlay shows this frame.
    fn overlay(&self) -> Overlay {
        let t = self.timings;
        let cam = self.controller.camera();
        let d = self.controller.direction();
        let res = self.resolution();
        let mrays = if t.render > 0.0 { t.rays as f64 / t.render / 1e6 } else { 0.0 };
        let res_note = if res < LEVELS[0] {
            format!("  moving: {res}x{res} to keep 30 fps")
        } else {
            String::new()
        };
        let mut stats = vec![
            (format!("{:.0} fps  {:.1} ms/frame  {mrays:.1} Mrays/s", t.fps, t.frame * 1e3), WHITE),
            (format!("samples {}  {res}x{res}{res_note}", self.samples()), WHITE),
            (
                format!(
                    "pos ({:.2}, {:.2}, {:.2})  dir ({:.2}, {:.2}, {:.2})",
                    cam.position.x, cam.position.y, cam.position.z, d.x, d.y, d.z
                ),
                WHITE,
            ),
            (
                format!(
                    "fov {:.1}  max depth {}  {}  every {} ray",
                    cam.fov,
                    self.settings.max_depth,
                    self.mode.name(),
                    ordinal(self.panel.every())
                ),
                WHITE,
            ),
        ];
        if self.mode == Mode::Debug(DebugMode::NanCheck) {
            stats.push((
                format!("NaN check: {} non-finite pixels (magenta)", self.debug.non_finite),
                YELLOW,
            ));
        }
        stats.push((format!("2D view {:.2} ms   H: help", t.view2d * 1e3), GREY));
        let cost = (self.mode == Mode::Debug(DebugMode::Cost)).then_some(CostScale {
            max: self.debug.cost_max,
            counted: "BVH node visits + primitive tests",
        });
        let listing = self
            .panel
            .picked()
            .map(|tree| rays::listing(tree, &self.names, &self.materials))
            .unwrap_or_default();
        Overlay {
            stats,
            cost,
            labels: (self.panel.labels().iter())
                .map(|(p, l)| (PANEL as i32 + p.x as i32, p.y as i32, l.clone()))
                .collect(),
            error: self.error.clone(),
            note: self.note.as_ref().map(|(n, _)| n.clone()),
            listing,
            help: self.help.then(|| {
                KEYS.iter().map(|(k, what)| ((*k).to_owned(), (*what).to_owned())).collect()
            }),
        }
    }

    /// Reads the scene file again; on an error the message shows and the last good
    /// scene stays.
    pub fn reload(&mut self, path: &Path) {
        match read(Some(path)).and_then(|desc| Ok((build(&desc)?, desc))) {
            Ok(((scene, names), desc)) => {
                // A camera edited in the file moves the view there; otherwise the
                // user's camera stays where it is.
                if desc.camera != self.desc.camera {
                    self.controller = Controller::new(&desc.camera, speed_for(&scene, &desc));
                }
                // The file's settings; the integrator the P key picked stays unless the
                // file's own choice changed.
                let integrator = if desc.render.integrator == self.desc.render.integrator {
                    self.settings.integrator
                } else {
                    desc.render.integrator
                };
                self.settings = RenderDesc { integrator, ..desc.render.clone() };
                self.materials = desc.materials.iter().map(|m| m.name.clone()).collect();
                self.desc = desc;
                self.scene = Arc::new(scene);
                self.names = names;
                self.error = None;
                self.panel.set_picked(None);
                self.restart();
            }
            Err(err) => {
                self.error = Some(err.to_string());
                self.dirty_3d = true;
            }
        }
    }

    /// The picture as 8-bit RGB, row-major.
    pub fn rgb_bytes(&self) -> Vec<u8> {
        self.pixels.iter().flat_map(|&p| [(p >> 16) as u8, (p >> 8) as u8, p as u8]).collect()
    }

    /// Writes the picture as an image file (PNG by its extension).
    /// Writes the window picture as a PNG, atomically (temporary file, fsync, rename): a
    /// full disk or a signal leaves the old file whole, never a truncated one.
    pub fn save(&self, path: &Path) -> Result<(), Error> {
        use image::ImageEncoder;
        let bytes = self.rgb_bytes();
        glint::output::write_atomic(path, |out| {
            image::codecs::png::PngEncoder::new(out)
                .write_image(&bytes, WIDTH as u32, HEIGHT as u32, image::ExtendedColorType::Rgb8)
                .map_err(|source| glint::output::OutputError::Encode {
                    path: path.to_path_buf(),
                    source,
                })
        })
        .map_err(|e| e.to_string().into())
    }
}

/// `1st`, `2nd`, `3rd`, `4th`, ..., `11th`, `21st`.
fn ordinal(n: u32) -> String {
    let suffix = match (n % 10, n % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}

fn read(path: Option<&Path>) -> Result<SceneDesc, Error> {
    Ok(match path {
        Some(path) => glint::desc::parse_file(path)?,
        None => glint::desc::parse_str(glint::DEFAULT_SCENE, Path::new(DEFAULT_SCENE_PATH))?,
    })
}

/// The scene at the 3D view's 512x512: what `glint render --width 512 --height 512`
/// renders, and its primitives' names.
fn build(desc: &SceneDesc) -> Result<(Scene, SceneNames), Error> {
    let mut desc = desc.clone();
    desc.render.width = PANEL;
    desc.render.height = PANEL;
    Ok(glint::build::build_named(&desc)?)
}

/// Walking speed: a third of the scene's size per second.
fn speed_for(scene: &Scene, desc: &SceneDesc) -> f32 {
    let (min, max) = slice::bounds(scene, desc.camera.position);
    (max - min).length().clamp(0.3, 1e6) / 3.0
}

/// What a headless run measured.
#[derive(Clone, Copy, Debug)]
pub struct HeadlessReport {
    pub frames: u32,
    /// Wall-clock seconds of all frames.
    pub seconds: f64,
    /// Rays cast in all.
    pub rays: u64,
    /// Seconds of the 2D view's one rebuild.
    pub view2d: f64,
}

/// `glint view --frames N --screenshot OUT`: N sample passes with the camera still, the
/// picture written to `out`. Opens no window: this needs no display.
pub fn headless(
    path: Option<&Path>,
    threads: Option<usize>,
    frames: u32,
    out: &Path,
) -> Result<HeadlessReport, Error> {
    // The picture is always a PNG; a typo in the name must not cost the frames.
    if glint::output::ImageFormat::from_path(out).ok() != Some(glint::output::ImageFormat::Png) {
        return Err(
            format!("{}: --screenshot writes a PNG; name a .png file", out.display()).into()
        );
    }
    let mut viewer = Viewer::new(path, threads)?;
    viewer.overlay_in_3d = false;
    let start = Instant::now();
    let mut rays = 0;
    let mut view2d = 0.0;
    for _ in 0..frames.max(1) {
        viewer.frame(0.0);
        rays += viewer.timings.rays;
        view2d = f64::max(view2d, viewer.timings.view2d);
    }
    let seconds = start.elapsed().as_secs_f64();
    viewer.save(out)?;
    Ok(HeadlessReport { frames: frames.max(1), seconds, rays, view2d })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_plays_the_animation_through_the_camera() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/animation.toml");
        let mut v = Viewer::new(Some(&path), Some(2)).unwrap();
        let a = v.desc.animation.clone().unwrap();
        v.frame(0.0);
        assert_eq!(v.controller.camera(), &v.desc.camera, "still: the file's camera");
        v.handle(Input::Press(Key::Play));
        v.frame(0.0);
        assert_eq!(v.controller.camera(), &a.camera(&v.desc.camera, 0));
        // 0.5 s at 24 fps: frame 12, the camera `glint render --frame 12` uses.
        v.frame(0.5);
        assert_eq!(v.controller.camera(), &a.camera(&v.desc.camera, 12));
        assert!(v.animating(), "playing keeps the window drawing");
        v.handle(Input::Press(Key::Play));
        v.frame(0.5);
        assert_eq!(v.controller.camera(), &a.camera(&v.desc.camera, 12), "stopped");
    }

    #[test]
    fn p_switches_between_whitted_and_path_tracing_and_starts_over() {
        let mut v = Viewer::new(None, Some(2)).unwrap();
        v.frame(0.0);
        v.frame(0.0);
        assert_eq!(v.settings().integrator, IntegratorKind::Whitted);
        v.handle(Input::Press(Key::PathTracing));
        assert_eq!(v.settings().integrator, IntegratorKind::Path);
        assert_eq!(v.samples(), 0, "the accumulation restarts");
        v.frame(0.0);
        assert_eq!(v.samples(), 1);
        // The pass was path traced: it is the library's path-traced sample 0 of the
        // viewer's camera, and not the Whitted one.
        let (scene, camera) = (v.scene(), v.camera());
        let pass = |settings: &RenderDesc| {
            let mut sum = vec![glint::math::Rgb::ZERO; v.accumulation.sum().len()];
            v.renderer.add_sample_pass(scene, camera, settings, 0, &mut sum);
            sum
        };
        assert_eq!(v.accumulation.sum(), &pass(v.settings())[..]);
        let whitted = RenderDesc { integrator: IntegratorKind::Whitted, ..v.settings().clone() };
        assert_ne!(v.accumulation.sum(), &pass(&whitted)[..]);
        v.handle(Input::Press(Key::PathTracing));
        assert_eq!(v.settings().integrator, IntegratorKind::Whitted);
    }

    #[test]
    fn a_still_camera_accumulates_and_moving_restarts_at_a_lower_resolution_when_slow() {
        let mut v = Viewer::new(None, Some(2)).unwrap();
        v.frame(0.0);
        v.frame(0.0);
        assert_eq!((v.samples(), v.resolution()), (2, 512));
        v.handle(Input::Press(Key::Forward));
        v.frame(0.05);
        assert_eq!(v.samples(), 1, "moving starts over");
        assert!(v.camera().position.z < 0.0);
        // Pretend the frames take too long: the moving resolution steps down.
        v.adaptive.adapt(1.0);
        v.frame(0.05);
        assert!(v.resolution() < 512);
        v.handle(Input::Release(Key::Forward));
        v.frame(0.05);
        for _ in 0..4 {
            v.frame(0.05);
        }
        assert_eq!(v.resolution(), 512, "still again: full resolution");
        assert!(!v.handle(Input::Press(Key::NextMode)));
        v.frame(0.0);
        assert!(v.handle(Input::Press(Key::Quit)));
    }

    #[test]
    fn ordinals_read_as_english() {
        let got: Vec<String> = [1, 2, 3, 4, 10, 11, 12, 13, 21, 22, 111].map(ordinal).into();
        assert_eq!(
            got,
            ["1st", "2nd", "3rd", "4th", "10th", "11th", "12th", "13th", "21st", "22nd", "111th"]
        );
    }

    #[test]
    fn a_bad_save_shows_the_error_and_keeps_the_scene() {
        let dir = std::env::temp_dir().join(format!("glint-view-reload-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("s.toml");
        std::fs::write(&file, glint::DEFAULT_SCENE).unwrap();
        let mut v = Viewer::new(Some(&file), Some(1)).unwrap();
        v.frame(0.0);
        let prims = v.scene().primitives.len();
        std::fs::write(&file, glint::DEFAULT_SCENE.replace("radius = 0.65", "radius = -1"))
            .unwrap();
        v.reload(&file);
        let err = v.error.clone().expect("an error");
        assert!(err.contains("s.toml:") && err.contains("radius"), "{err}");
        assert_eq!(v.scene().primitives.len(), prims);
        v.frame(0.0);
        std::fs::write(&file, glint::DEFAULT_SCENE.replace("radius = 0.65", "radius = 0.3"))
            .unwrap();
        v.reload(&file);
        assert!(v.error.is_none());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
