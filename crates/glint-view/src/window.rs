//! The window: winit events become [`Input`]s for the [`Viewer`], and its picture goes
//! to the screen through softbuffer. Nothing here decides anything the headless code
//! could not test.

use crate::app::{Error, HEIGHT, Input, Key, PANEL, Viewer, WIDTH};
use std::num::NonZeroU32;
use std::rc::Rc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::dpi::{PhysicalPosition, PhysicalSize};
use winit::event::{
    ElementState, KeyEvent, MouseButton, MouseScrollDelta, StartCause, WindowEvent,
};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key as Logical, KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

/// A left press that moves less than this many pixels is a click, not a drag.
const CLICK_SLOP: f64 = 3.0;
/// How often an idle viewer wakes to look at its scene file.
const IDLE_WAKE: Duration = Duration::from_millis(250);

type Surface = softbuffer::Surface<Rc<Window>, Rc<Window>>;

/// Opens the window on `viewer` and runs until the user quits.
///
/// # Errors
/// No display, or a window or surface that cannot be made.
pub fn run(viewer: Viewer) -> Result<(), Error> {
    let event_loop = EventLoop::new().map_err(|e| format!("cannot open a window: {e}"))?;
    let mut app = App {
        viewer,
        window: None,
        surface: None,
        last: Instant::now(),
        cursor: PhysicalPosition::new(0.0, 0.0),
        left: None,
        right: false,
        error: None,
    };
    event_loop.run_app(&mut app)?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

struct App {
    viewer: Viewer,
    window: Option<Rc<Window>>,
    surface: Option<Surface>,
    last: Instant,
    cursor: PhysicalPosition<f64>,
    /// Where a left press started, and whether it has become a drag.
    left: Option<(PhysicalPosition<f64>, bool)>,
    right: bool,
    error: Option<Error>,
}

impl App {
    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<(), Error> {
        let attributes = Window::default_attributes()
            .with_title(self.viewer.title())
            .with_inner_size(PhysicalSize::new(WIDTH as u32, HEIGHT as u32))
            .with_resizable(false);
        let window = Rc::new(event_loop.create_window(attributes)?);
        let context = softbuffer::Context::new(window.clone()).map_err(|e| e.to_string())?;
        let mut surface = Surface::new(&context, window.clone()).map_err(|e| e.to_string())?;
        let size = window.inner_size();
        resize(&mut surface, size)?;
        self.window = Some(window);
        self.surface = Some(surface);
        Ok(())
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, err: Error) {
        self.error = Some(err);
        event_loop.exit();
    }

    fn redraw(&mut self) -> Result<(), Error> {
        let now = Instant::now();
        let dt = now.duration_since(self.last).as_secs_f32();
        self.last = now;
        self.viewer.frame(dt);
        let (Some(window), Some(surface)) = (&self.window, &mut self.surface) else {
            return Ok(());
        };
        let size = window.inner_size();
        let (w, h) = (size.width as usize, size.height as usize);
        let mut buffer = surface.buffer_mut().map_err(|e| e.to_string())?;
        if buffer.len() != w * h {
            // The surface has not caught up with a resize yet; skip this frame.
            return Ok(());
        }
        // A window manager may have given another size: show what fits, black around.
        let pixels = self.viewer.pixels();
        for y in 0..h {
            let dst = &mut buffer[y * w..(y + 1) * w];
            if y < HEIGHT {
                let n = w.min(WIDTH);
                dst[..n].copy_from_slice(&pixels[y * WIDTH..y * WIDTH + n]);
                dst[n..].fill(0);
            } else {
                dst.fill(0);
            }
        }
        buffer.present().map_err(|e| e.to_string())?;
        Ok(())
    }

    fn input(&mut self, event_loop: &ActiveEventLoop, input: Input) {
        if self.viewer.handle(input) {
            event_loop.exit();
        }
    }
}

fn resize(surface: &mut Surface, size: PhysicalSize<u32>) -> Result<(), Error> {
    if let (Some(w), Some(h)) = (NonZeroU32::new(size.width), NonZeroU32::new(size.height)) {
        surface.resize(w, h).map_err(|e| e.to_string())?;
    }
    Ok(())
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_none()
            && let Err(err) = self.open(event_loop)
        {
            self.fail(event_loop, format!("cannot open the window: {err}").into());
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some(surface) = &mut self.surface
                    && let Err(err) = resize(surface, size)
                {
                    self.fail(event_loop, err);
                }
            }
            WindowEvent::RedrawRequested => {
                if let Err(err) = self.redraw() {
                    self.fail(event_loop, err);
                }
            }
            // Synthetic events replay keys that were down when focus arrived: they were
            // not pressed in this window.
            WindowEvent::KeyboardInput { event, is_synthetic: false, .. } => {
                if let Some(key) = key_of(&event) {
                    match event.state {
                        ElementState::Pressed if !event.repeat => {
                            self.input(event_loop, Input::Press(key))
                        }
                        ElementState::Pressed => {}
                        ElementState::Released => self.input(event_loop, Input::Release(key)),
                    }
                }
            }
            WindowEvent::Focused(false) => self.input(event_loop, Input::ReleaseAll),
            WindowEvent::CursorMoved { position, .. } => {
                let (dx, dy) = (position.x - self.cursor.x, position.y - self.cursor.y);
                self.cursor = position;
                if let Some((start, dragging)) = &mut self.left {
                    let moved = (position.x - start.x).hypot(position.y - start.y);
                    if !*dragging && moved > CLICK_SLOP && start.x < PANEL as f64 {
                        *dragging = true;
                    }
                    if *dragging {
                        self.input(event_loop, Input::Drag { dx: dx as f32, dy: dy as f32 });
                    }
                }
                if self.right {
                    self.input(event_loop, Input::Pan { dx: dx as f32, dy: dy as f32 });
                }
            }
            WindowEvent::MouseInput { state, button, .. } => match (button, state) {
                (MouseButton::Left, ElementState::Pressed) => {
                    self.left = Some((self.cursor, false))
                }
                (MouseButton::Left, ElementState::Released) => {
                    if let Some((start, false)) = self.left.take() {
                        self.input(
                            event_loop,
                            Input::Click { x: start.x as f32, y: start.y as f32 },
                        );
                    }
                }
                (MouseButton::Right, state) => self.right = state == ElementState::Pressed,
                _ => {}
            },
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => (p.y / 40.0) as f32,
                };
                let (x, y) = (self.cursor.x as f32, self.cursor.y as f32);
                self.input(event_loop, Input::Wheel { x, y, lines });
            }
            _ => {}
        }
    }

    fn new_events(&mut self, _: &ActiveEventLoop, cause: StartCause) {
        // An idle viewer's timer: one frame to look at the scene file.
        if let (StartCause::ResumeTimeReached { .. }, Some(window)) = (cause, &self.window) {
            window.request_redraw();
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(window) = &self.window else { return };
        if self.viewer.animating() {
            event_loop.set_control_flow(ControlFlow::Poll);
            window.request_redraw();
        } else if !matches!(event_loop.control_flow(), ControlFlow::WaitUntil(t) if t > Instant::now())
        {
            // Idle: sleep, waking now and then to notice a saved scene file. Asking for
            // a redraw here would wake the loop at once and spin it.
            event_loop.set_control_flow(ControlFlow::WaitUntil(Instant::now() + IDLE_WAKE));
        }
    }
}

/// The viewer key for a key event: letters and digits by their position (so W/A/S/D
/// work on any layout), `+` and `-` by what they type.
fn key_of(event: &KeyEvent) -> Option<Key> {
    if let Logical::Character(c) = &event.logical_key {
        match c.as_str() {
            "+" => return Some(Key::FewerRays),
            "-" => return Some(Key::MoreRays),
            _ => {}
        }
    }
    let PhysicalKey::Code(code) = event.physical_key else { return None };
    Some(match code {
        KeyCode::KeyW => Key::Forward,
        KeyCode::KeyS => Key::Back,
        KeyCode::KeyA => Key::Left,
        KeyCode::KeyD => Key::Right,
        KeyCode::KeyR | KeyCode::Space => Key::Up,
        KeyCode::KeyF | KeyCode::ShiftLeft | KeyCode::ShiftRight => Key::Down,
        KeyCode::ArrowLeft => Key::TurnLeft,
        KeyCode::ArrowRight => Key::TurnRight,
        KeyCode::ArrowUp => Key::LookUp,
        KeyCode::ArrowDown => Key::LookDown,
        KeyCode::Equal | KeyCode::NumpadAdd => Key::FewerRays,
        KeyCode::Minus | KeyCode::NumpadSubtract => Key::MoreRays,
        KeyCode::BracketLeft => Key::FovDown,
        KeyCode::BracketRight => Key::FovUp,
        KeyCode::Tab => Key::NextMode,
        KeyCode::KeyP => Key::PathTracing,
        KeyCode::KeyH => Key::Help,
        KeyCode::Digit0 | KeyCode::Numpad0 => Key::FitView,
        KeyCode::KeyC => Key::ResetCamera,
        KeyCode::KeyK => Key::Play,
        KeyCode::Backspace => Key::ClearPick,
        KeyCode::Escape | KeyCode::KeyQ => Key::Quit,
        _ => return None,
    })
}
