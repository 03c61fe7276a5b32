//! Writing a [`Film`] to PNG (sRGB, 8-bit, clamped), EXR or PFM (linear float).
//! TO BE IMPLEMENTED (helper): see the module contract below.
//!
//! Contract:
//! - `ImageFormat::from_path(path) -> Result<ImageFormat, OutputError>` by extension
//!   (`png`, `exr`, `pfm`, case-insensitive); anything else is an error naming the extension.
//! - `write_image(path, film, exposure_stops) -> Result<(), OutputError>`: scales by
//!   `2^exposure`, encodes, writes to a temporary file beside `path` and renames it over
//!   `path`, so an interrupted render never leaves a half-written image.
//! - `srgb_encode(linear: f32) -> u8`, the exact sRGB curve, clamped, rounded to nearest.
use crate::film::Film;
