//! The viewer's state and its frame, with no window: input arrives as [`Input`] values
//! and each [`Viewer::frame`] leaves a finished 1024x512 picture in [`Viewer::pixels`].
//! The window (`window.rs`) and the headless screenshot path drive the same code.

use crate::controller::{Controller, Motion};
use crate::debug::{self, Mode};
use crate::rays::{self, PixelTree};
use crate::scene2d::{self, DisplayList};
use crate::slice;
use crate::srgb;
use crate::text::{Canvas, LINE, rgb, wrap};
use crate::view2d::View;
use glam::Vec2;
use glint::camera::Camera;
use glint::desc::SceneDesc;
use glint::math::Rgb;
use glint::render::Renderer;
use glint::scene::Scene;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};
use tiny_skia::Pixmap;

/// Width of the window (and of a screenshot) in pixels.
pub const WIDTH: usize = 1024;
/// Height of the window in pixels.
pub const HEIGHT: usize = 512;
/// Side of each half: the 3D view on the left, the 2D view on the right.
pub const PANEL: u32 = 512;
/// The 3D view's resolutions, full first; moving drops down this list when a frame
/// takes too long.
const LEVELS: [u32; 3] = [512, 256, 128];
/// While moving, a frame's render should take no more than this (30 frames per second
/// leaves the rest for the 2D view, the overlay and presenting).
const RENDER_BUDGET: f64 = 0.025;
/// The camera counts as still this long after it last changed: mouse drags arrive in
/// bursts, and a full-resolution frame between two of them would stall the drag.
const SETTLE: f32 = 0.15;
/// Refinement stops here; the view is then idle.
pub const MAX_SAMPLES: u32 = 4096;
/// How often the scene file's modification time is checked.
const POLL: Duration = Duration::from_millis(400);
/// How long a note (the P key's) stays on screen.
const NOTE_TIME: Duration = Duration::from_secs(3);
/// Where the built-in scene would live; only for messages.
const DEFAULT_SCENE_PATH: &str = "scenes/default.toml";

/// A key with a meaning in the viewer (the window maps physical keys to these).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Key {
    Forward,
    Back,
    Left,
    Right,
    Up,
    Down,
    TurnLeft,
    TurnRight,
    LookUp,
    LookDown,
    /// N down: more rays in the 2D view.
    MoreRays,
    /// N up: fewer rays in the 2D view.
    FewerRays,
    FovDown,
    FovUp,
    NextMode,
    PathTracing,
    Help,
    FitView,
    ResetCamera,
    ClearPick,
    Quit,
}

/// The keys that act while held, in the order of [`Viewer::held`].
const HELD: [Key; 10] = [
    Key::Forward,
    Key::Back,
    Key::Left,
    Key::Right,
    Key::Up,
    Key::Down,
    Key::TurnLeft,
    Key::TurnRight,
    Key::LookUp,
    Key::LookDown,
];

/// Every key and what it does, for the help overlay and `--help`.
pub const KEYS: &[(&str, &str)] = &[
    ("W A S D", "move forward, left, back, right"),
    ("R / Space", "move up"),
    ("F / Shift", "move down"),
    ("arrow keys", "turn left/right, look up/down"),
    ("left drag", "turn (in the 3D view)"),
    ("left click", "inspect that pixel's ray tree"),
    ("Backspace", "clear the inspected pixel"),
    ("+ / -", "N up / down: the 2D view draws every Nth ray"),
    ("[ / ]", "field of view narrower / wider"),
    ("Tab", "cycle: shaded, normals, depth, NaN check"),
    ("P", "Whitted / path tracing"),
    ("wheel", "zoom the 2D view at the cursor"),
    ("right drag", "pan the 2D view"),
    ("0", "fit the 2D view to the scene"),
    ("C", "back to the scene file's camera"),
    ("H", "show or hide this help"),
    ("Esc / Q", "quit"),
];

/// Input from the window, in window pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Input {
    Press(Key),
    Release(Key),
    /// Focus left the window: held keys will not report their release.
    ReleaseAll,
    /// A left drag over the 3D view, in pixels since the last one.
    Drag {
        dx: f32,
        dy: f32,
    },
    /// A left click (no drag) at a window position.
    Click {
        x: f32,
        y: f32,
    },
    /// Mouse wheel over a window position, in lines (positive zooms in).
    Wheel {
        x: f32,
        y: f32,
        lines: f32,
    },
    /// A right drag, in pixels since the last one.
    Pan {
        dx: f32,
        dy: f32,
    },
}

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

/// The viewer: a scene, a camera, the accumulated image and the 2D view.
pub struct Viewer {
    /// The scene file being watched, `None` for the built-in scene.
    path: Option<PathBuf>,
    mtime: Option<SystemTime>,
    last_poll: Instant,
    desc: SceneDesc,
    /// The scene, its camera and film size set to the current 3D resolution.
    scene: Scene,
    /// Material names by index, for the inspector.
    materials: Vec<String>,
    renderer: Renderer,
    /// For the debug overlays, which the library's renderer does not compute.
    pool: rayon::ThreadPool,
    controller: Controller,
    /// Which of [`HELD`] are down.
    held: [bool; HELD.len()],
    /// A change the next frame must show (a drag, the fov, a reload).
    changed: bool,
    /// Seconds since the camera last changed.
    since_change: f32,
    moving: bool,
    /// The sum of the sample passes, `res * res`.
    sum: Vec<Rgb>,
    res: u32,
    samples: u32,
    /// The resolution used while moving, adapted to the frame time.
    moving_res: u32,
    mode: Mode,
    /// Non-finite pixels found by the NaN check.
    nan_pixels: u64,
    /// Draw the trees of every `every`-th pixel of the middle row.
    every: u32,
    view: View,
    trees: Vec<PixelTree>,
    picked: Option<PixelTree>,
    /// The 2D view must be laid out and drawn again.
    dirty_2d: bool,
    /// The left half must be recomposed even without a new pass.
    dirty_3d: bool,
    pixmap: Pixmap,
    list: DisplayList,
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
}

/// Why a viewer could not start.
pub type Error = Box<dyn std::error::Error + Send + Sync>;

impl Viewer {
    /// A viewer of the scene file at `path` (the built-in scene for `None`), rendering
    /// on `threads` threads (every core for `None`).
    pub fn new(path: Option<&Path>, threads: Option<usize>) -> Result<Viewer, Error> {
        let desc = read(path)?;
        let scene = build(&desc)?;
        let renderer = Renderer::new(threads)?;
        let pool = rayon::ThreadPoolBuilder::new().num_threads(renderer.threads()).build()?;
        let mtime = path.and_then(modified);
        let controller = Controller::new(&desc.camera, speed_for(&scene));
        let (min, max) = slice::bounds(&scene, scene.camera.position);
        srgb::warm_up();
        let mut viewer = Viewer {
            path: path.map(Path::to_path_buf),
            mtime,
            last_poll: Instant::now(),
            materials: desc.materials.iter().map(|m| m.name.clone()).collect(),
            desc,
            scene,
            renderer,
            pool,
            controller,
            held: [false; HELD.len()],
            changed: false,
            since_change: f32::INFINITY,
            moving: false,
            sum: Vec::new(),
            res: 0,
            samples: 0,
            moving_res: LEVELS[0],
            mode: Mode::Shaded,
            nan_pixels: 0,
            every: 10,
            view: View::fit(min, max, PANEL as f32),
            trees: Vec::new(),
            picked: None,
            dirty_2d: true,
            dirty_3d: true,
            pixmap: Pixmap::new(PANEL, PANEL).ok_or("cannot allocate the 2D view")?,
            list: DisplayList::default(),
            help: false,
            note: None,
            error: None,
            overlay_in_3d: true,
            timings: Timings::default(),
            last_frame: None,
            pixels: vec![0; WIDTH * HEIGHT],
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
        self.samples
    }

    /// The 3D view's current resolution (a side; the view is square).
    pub fn resolution(&self) -> u32 {
        self.res
    }

    /// The scene as it renders now.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The file name for the window title.
    pub fn title(&self) -> String {
        let name = self.path.as_deref().unwrap_or(Path::new(DEFAULT_SCENE_PATH));
        format!("glint view - {}", name.display())
    }

    /// Whether frames still change without input (moving, refining, a note showing).
    pub fn animating(&self) -> bool {
        self.moving
            || self.held.iter().any(|&h| h)
            || self.changed
            || self.dirty_2d
            || self.dirty_3d
            || (self.mode == Mode::Shaded && self.samples < MAX_SAMPLES)
            || self.note.is_some()
    }

    /// Applies one input; returns `true` when it asks to quit.
    pub fn handle(&mut self, input: Input) -> bool {
        match input {
            Input::Press(key) => return self.press(key),
            Input::Release(key) => {
                if let Some(i) = HELD.iter().position(|&k| k == key) {
                    self.held[i] = false;
                }
            }
            Input::ReleaseAll => self.held = [false; HELD.len()],
            Input::Drag { dx, dy } => self.changed |= self.controller.drag(dx, dy),
            Input::Click { x, y } => {
                if (0.0..PANEL as f32).contains(&x) && (0.0..PANEL as f32).contains(&y) {
                    let camera = self.full_camera();
                    let tree = rays::pick(&self.scene, &camera, x as u32, y as u32);
                    // The whole listing goes to stdout too: the window shows what fits.
                    for line in rays::listing(&tree, &self.scene.labels, &self.materials) {
                        println!("{line}");
                    }
                    self.picked = Some(tree);
                    self.dirty_2d = true;
                }
            }
            Input::Wheel { x, y, lines } => {
                if x >= PANEL as f32 {
                    let at = Vec2::new(x - PANEL as f32, y);
                    self.view.zoom_at(at, 1.15f32.powf(lines.clamp(-20.0, 20.0)));
                    self.dirty_2d = true;
                }
            }
            Input::Pan { dx, dy } => {
                self.view.pan(Vec2::new(dx, dy));
                self.dirty_2d = true;
            }
        }
        false
    }

    fn press(&mut self, key: Key) -> bool {
        if let Some(i) = HELD.iter().position(|&k| k == key) {
            self.held[i] = true;
            return false;
        }
        match key {
            Key::Quit => return true,
            Key::MoreRays => self.every = (self.every.saturating_sub(1)).max(1),
            Key::FewerRays => self.every = (self.every + 1).min(PANEL),
            Key::FovDown => self.changed |= self.controller.change_fov(-2.0),
            Key::FovUp => self.changed |= self.controller.change_fov(2.0),
            Key::NextMode => {
                self.mode = self.mode.next();
                self.restart();
            }
            Key::PathTracing => {
                use glint::desc::IntegratorKind;
                let next = match self.scene.settings.integrator {
                    IntegratorKind::Whitted => IntegratorKind::Path,
                    IntegratorKind::Path => IntegratorKind::Whitted,
                };
                self.scene.settings.integrator = next;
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
            Key::FitView => {
                let (min, max) = slice::bounds(&self.scene, self.controller.camera().position);
                self.view = View::fit(min, max, PANEL as f32);
            }
            Key::ResetCamera => {
                self.controller = Controller::new(&self.desc.camera, self.controller.speed);
                self.changed = true;
            }
            Key::ClearPick => self.picked = None,
            _ => {}
        }
        self.dirty_2d = true;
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

    /// Sets the 3D view's resolution and starts its accumulation over.
    fn set_resolution(&mut self, res: u32) {
        self.res = res;
        self.scene.settings.width = res;
        self.scene.settings.height = res;
        self.scene.camera = Camera::new(self.controller.camera(), res, res);
        self.restart();
    }

    fn restart(&mut self) {
        self.sum.clear();
        self.sum.resize(self.res as usize * self.res as usize, Rgb::ZERO);
        self.samples = 0;
        self.dirty_3d = true;
    }

    fn motion(&self) -> Motion {
        let h =
            |k: Key| f32::from(u8::from(self.held[HELD.iter().position(|&x| x == k).unwrap_or(0)]));
        Motion {
            forward: h(Key::Forward) - h(Key::Back),
            right: h(Key::Right) - h(Key::Left),
            up: h(Key::Up) - h(Key::Down),
            yaw: h(Key::TurnRight) - h(Key::TurnLeft),
            pitch: h(Key::LookUp) - h(Key::LookDown),
        }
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
        self.poll_file();
        if let Some((_, at)) = &self.note
            && at.elapsed() > NOTE_TIME
        {
            self.note = None;
            self.dirty_3d = true;
        }

        let changed = self.controller.update(self.motion(), dt) | std::mem::take(&mut self.changed);
        if changed {
            self.since_change = 0.0;
            self.dirty_2d = true;
        } else {
            self.since_change += dt.max(0.0);
        }
        let was_moving = self.moving;
        self.moving = self.since_change < SETTLE;
        let res = if self.moving { self.moving_res } else { LEVELS[0] };
        if changed || was_moving != self.moving || res != self.res {
            self.set_resolution(res);
        }

        let mut new_image = false;
        if self.samples == 0 && self.mode != Mode::Shaded {
            let t = Instant::now();
            let (rays, bad) = debug::render(&self.scene, self.mode, &self.pool, &mut self.sum);
            self.timings.render = t.elapsed().as_secs_f64();
            self.timings.rays = rays;
            self.nan_pixels = bad;
            self.samples = 1;
            new_image = true;
        } else if self.mode == Mode::Shaded && self.samples < MAX_SAMPLES {
            let stats = self.renderer.add_sample_pass(&self.scene, self.samples, &mut self.sum);
            self.samples += 1;
            self.timings.render = stats.seconds;
            self.timings.rays = stats.rays;
            new_image = true;
            if self.moving {
                self.adapt(stats.seconds);
            }
        }

        if self.dirty_2d {
            let t = Instant::now();
            self.redraw_2d();
            self.timings.view2d = t.elapsed().as_secs_f64();
            self.dirty_2d = false;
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

    /// Moves the moving resolution one level down when a frame ran over its budget, and
    /// one up when the next level (four times the pixels) would still fit.
    fn adapt(&mut self, seconds: f64) {
        let level = LEVELS.iter().position(|&r| r == self.moving_res).unwrap_or(0);
        if seconds > RENDER_BUDGET && level + 1 < LEVELS.len() {
            self.moving_res = LEVELS[level + 1];
        } else if level > 0 && seconds * 4.0 < RENDER_BUDGET * 0.7 {
            self.moving_res = LEVELS[level - 1];
        }
    }

    /// Rebuilds the 2D view: the slice at the camera's height, the middle row's trees,
    /// the display list and its pixels.
    fn redraw_2d(&mut self) {
        let camera = self.full_camera();
        let cut = slice::slice(&self.scene, camera.position.y);
        self.trees = rays::middle_row(&self.scene, &camera, self.every);
        self.list = scene2d::build(
            &self.scene,
            &camera,
            &cut,
            &self.view,
            &self.trees,
            self.picked.as_ref(),
        );
        scene2d::rasterise(&self.list, &mut self.pixmap, self.picked.is_some());
    }

    /// Lays the film, the 2D view and the text into [`Viewer::pixels`].
    fn compose(&mut self) {
        let scale = self.desc.render.exposure.exp2();
        let (res, n) = (self.res as usize, self.samples);
        let panel = PANEL as usize;
        for y in 0..panel {
            let row = &mut self.pixels[y * WIDTH..y * WIDTH + panel];
            if n == 0 || self.sum.len() != res * res {
                row.fill(0);
                continue;
            }
            let src = &self.sum[(y * res / panel) * res..][..res];
            for (x, out) in row.iter_mut().enumerate() {
                // The same arithmetic as `glint render` and its PNG writer: the mean of
                // the samples, times 2^exposure, sRGB-encoded per channel.
                let p = src[x * res / panel] / n as f32;
                let c = p * scale;
                *out = rgb(srgb::encode(c.x), srgb::encode(c.y), srgb::encode(c.z));
            }
        }
        scene2d::blit(&self.pixmap, &mut self.pixels, WIDTH, panel);
        self.draw_text();
    }

    fn draw_text(&mut self) {
        let (white, grey, yellow, red) =
            (rgb(235, 235, 235), rgb(170, 175, 185), rgb(255, 220, 90), rgb(255, 90, 80));
        let t = self.timings;
        let cam = self.controller.camera();
        let d = self.controller.direction();
        let mrays = if t.render > 0.0 { t.rays as f64 / t.render / 1e6 } else { 0.0 };
        let res_note = if self.res < LEVELS[0] {
            format!("  moving: {0}x{0} to keep 30 fps", self.res)
        } else {
            String::new()
        };
        let mut stats = vec![
            (format!("{:.0} fps  {:.1} ms/frame  {mrays:.1} Mrays/s", t.fps, t.frame * 1e3), white),
            (format!("samples {}  {}x{}{res_note}", self.samples, self.res, self.res), white),
            (
                format!(
                    "pos ({:.2}, {:.2}, {:.2})  dir ({:.2}, {:.2}, {:.2})",
                    cam.position.x, cam.position.y, cam.position.z, d.x, d.y, d.z
                ),
                white,
            ),
            (
                format!(
                    "fov {:.1}  max depth {}  {}  every {} ray",
                    cam.fov,
                    self.scene.settings.max_depth,
                    self.mode.name(),
                    ordinal(self.every)
                ),
                white,
            ),
        ];
        if self.mode == Mode::NanCheck {
            stats.push((
                format!("NaN check: {} non-finite pixels (magenta)", self.nan_pixels),
                yellow,
            ));
        }
        stats.push((format!("2D view {:.2} ms   H: help", t.view2d * 1e3), grey));

        let mut canvas = Canvas { pixels: &mut self.pixels, width: WIDTH, height: HEIGHT };
        let x = if self.overlay_in_3d { 0 } else { PANEL as i32 };
        canvas.panel(x, 0, &stats);
        for (pos, label) in &self.list.labels {
            canvas.text(PANEL as i32 + pos.x as i32, pos.y as i32, label, white);
        }

        // Below the statistics on the 3D view: the help, the inspected pixel, notes and
        // scene errors, bottom up.
        let mut bottom = HEIGHT as i32;
        if let Some(err) = &self.error {
            let mut lines = vec![("scene error; showing the last good scene:".to_owned(), red)];
            lines.extend(wrap(err, 62).into_iter().map(|l| (l, red)));
            bottom -= (lines.len() * LINE + 6) as i32;
            canvas.panel(0, bottom, &lines);
        }
        if let Some((note, _)) = &self.note {
            bottom -= (LINE + 6) as i32;
            canvas.panel(0, bottom, &[(note.clone(), yellow)]);
        }
        if let Some(tree) = &self.picked {
            let mut lines: Vec<(String, u32)> =
                rays::listing(tree, &self.scene.labels, &self.materials)
                    .into_iter()
                    .map(|l| (l, white))
                    .collect();
            let room = ((bottom - 80).max(0) as usize / LINE).saturating_sub(1);
            if lines.len() > room {
                let more = lines.len() - room.saturating_sub(1);
                lines.truncate(room.saturating_sub(1));
                lines.push((format!("... {more} more lines (all on stdout)"), grey));
            }
            bottom -= (lines.len() * LINE + 6) as i32;
            canvas.panel(0, bottom, &lines);
        }
        if self.help {
            let mut lines = vec![("keys".to_owned(), yellow)];
            lines.extend(KEYS.iter().map(|(k, what)| (format!("{k:<11} {what}"), white)));
            let h = (lines.len() * LINE + 6) as i32;
            canvas.panel(40, (HEIGHT as i32 - h) / 2, &lines);
        }
    }

    /// Reloads the scene when its file changed since the last look.
    fn poll_file(&mut self) {
        let Some(path) = self.path.clone() else { return };
        if self.last_poll.elapsed() < POLL {
            return;
        }
        self.last_poll = Instant::now();
        let mtime = modified(&path);
        if mtime.is_none() || mtime == self.mtime {
            return;
        }
        self.mtime = mtime;
        self.reload(&path);
    }

    /// Reads the scene file again; on an error the message shows and the last good
    /// scene stays.
    pub fn reload(&mut self, path: &Path) {
        match read(Some(path)).and_then(|desc| Ok((build(&desc)?, desc))) {
            Ok((scene, desc)) => {
                // A camera edited in the file moves the view there; otherwise the
                // user's camera stays where it is.
                if desc.camera != self.desc.camera {
                    self.controller = Controller::new(&desc.camera, speed_for(&scene));
                }
                self.materials = desc.materials.iter().map(|m| m.name.clone()).collect();
                self.desc = desc;
                self.scene = scene;
                self.error = None;
                self.picked = None;
                self.set_resolution(self.res);
                self.dirty_2d = true;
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

fn modified(path: &Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

fn read(path: Option<&Path>) -> Result<SceneDesc, Error> {
    Ok(match path {
        Some(path) => glint::desc::parse_file(path)?,
        None => glint::desc::parse_str(glint::DEFAULT_SCENE, Path::new(DEFAULT_SCENE_PATH))?,
    })
}

/// The scene at the 3D view's 512x512: what `glint render --width 512 --height 512`
/// renders.
fn build(desc: &SceneDesc) -> Result<Scene, Error> {
    let mut desc = desc.clone();
    desc.render.width = PANEL;
    desc.render.height = PANEL;
    Ok(Scene::build(&desc)?)
}

/// Walking speed: a third of the scene's size per second.
fn speed_for(scene: &Scene) -> f32 {
    let (min, max) = slice::bounds(scene, scene.camera.position);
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
    fn p_switches_between_whitted_and_path_tracing_and_starts_over() {
        use glint::desc::IntegratorKind;
        let mut v = Viewer::new(None, Some(2)).unwrap();
        v.frame(0.0);
        v.frame(0.0);
        assert_eq!(v.scene().settings.integrator, IntegratorKind::Whitted);
        v.handle(Input::Press(Key::PathTracing));
        assert_eq!(v.scene().settings.integrator, IntegratorKind::Path);
        assert_eq!(v.samples(), 0, "the accumulation restarts");
        v.frame(0.0);
        assert_eq!(v.samples(), 1);
        v.handle(Input::Press(Key::PathTracing));
        assert_eq!(v.scene().settings.integrator, IntegratorKind::Whitted);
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
        assert!(v.scene().camera.position.z < 0.0);
        // Pretend the frames take too long: the moving resolution steps down.
        v.adapt(1.0);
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
