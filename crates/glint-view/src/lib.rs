//! `glint view`: a 1024x512 window with the scene ray traced live on the left (through
//! the same library code as `glint render`) and a 2D top-down slice at the camera's
//! height on the right, showing the primitives it cuts and the rays of the image.
//!
//! Everything but [`window`] is headless and unit-tested without a display:
//!
//! | module | holds |
//! |---|---|
//! | [`app`] | the viewer's state, input handling, one frame, the headless screenshot |
//! | [`controller`] | the first-person camera, frame-rate independent |
//! | [`slice`] | cross-sections of each shape with the plane `y = h` |
//! | [`view2d`] | world-to-screen transform, zoom, pan, scale bar, ray clipping |
//! | [`rays`] | the ray trees of the middle row and of a picked pixel, and their listing |
//! | [`scene2d`] | the 2D view as a display list, and its drawing |
//! | [`raster`] | fast anti-aliased lines and dots for the many rays |
//! | [`debug`] | normals, depth and NaN-check overlays |
//! | [`playback`] | playing the scene's `[animation]` (the K key) |
//! | [`text`], [`srgb`] | the 8x8 text overlay; an exact table-driven sRGB encoder |

pub mod app;
pub mod controller;
pub mod debug;
pub mod playback;
pub mod raster;
pub mod rays;
pub mod scene2d;
pub mod slice;
pub mod srgb;
pub mod text;
pub mod view2d;
pub mod window;

pub use app::{HeadlessReport, KEYS, Viewer, headless};
pub use window::run;
