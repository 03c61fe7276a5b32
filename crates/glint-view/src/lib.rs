//! `glint view`: a 1024x512 window with the scene ray traced live on the left (through
//! the same library code as `glint render`) and a 2D top-down slice at the camera's
//! height on the right, showing the primitives it cuts and the rays of the image.
//!
//! Everything but [`window`] is headless and unit-tested without a display:
//!
//! | module | holds |
//! |---|---|
//! | [`app`] | the viewer's state, input handling, one frame, the headless screenshot |
//! | [`input`] | the keys, the window's inputs, the help text, the held keys' motion |
//! | [`accumulate`] | the sum of sample passes, the one bridge to the library's renderer, film to pixels |
//! | [`adaptive`] | the resolution decisions while moving and once still |
//! | [`watch`] | polling the scene file's modification time |
//! | [`debug`] | the Tab modes: shaded, or one of the library's debug views |
//! | [`overlay`] | statistics, cost scale, help, notes, errors, the pixel listing |
//! | [`panel2d`] | the 2D view's state: zoom, pan, trees, picked pixel, redraws |
//! | [`controller`] | the first-person camera, frame-rate independent |
//! | [`slice`] | cross-sections of each shape with the plane `y = h` |
//! | [`view2d`] | world-to-screen transform, zoom, pan, scale bar, ray clipping |
//! | [`rays`] | the ray trees of the middle row and of a picked pixel, and their listing |
//! | [`scene2d`] | the 2D view as a display list, and its drawing |
//! | [`raster`] | fast anti-aliased lines and dots for the many rays |
//! | [`text`] | the 8x8 text and its shaded panels |
//! | [`playback`] | playing the scene's `[animation]` (the K key) |
//!
//! The film-to-sRGB step, the camera-ray setup and the debug views are the library's
//! ([`glint::film_srgb`], [`glint::camera_sample`], [`glint::integrator::debug`]).

pub mod accumulate;
pub mod adaptive;
pub mod app;
pub mod controller;
pub mod debug;
pub mod input;
pub mod overlay;
pub mod panel2d;
pub mod playback;
pub mod raster;
pub mod rays;
pub mod scene2d;
pub mod slice;
pub mod text;
pub mod view2d;
pub mod watch;
pub mod window;

pub use app::{HeadlessReport, KEYS, Viewer, headless};
pub use window::run;
