//! Writing a [`Film`] to PNG (sRGB, 8-bit, clamped), EXR or PFM (linear float).
//!
//! Contract:
//! - [`ImageFormat::from_path`] picks the format by extension (`png`, `exr`, `pfm`,
//!   case-insensitive); anything else is an error naming the extension.
//! - [`write_image`]`(path, film, exposure_stops)` scales by `2^exposure`, encodes, writes
//!   to a temporary file beside `path` and renames it over `path`, so an interrupted render
//!   never leaves a half-written image; [`write_atomic`] does the same for any file, and
//!   [`remove_temp_files_and_exit`] removes what is being written when a signal ends glint.
//! - No non-finite value reaches a file: `2^exposure` overflows are clamped and counted.
//! - [`srgb_encode`] is the exact sRGB curve, clamped, rounded to nearest.
//!
//! As `docs/scene-format.md` fixes: PNG holds the clamped linear radiance, sRGB-encoded,
//! 8 bits per channel; EXR (32-bit float) and PFM hold the linear radiance, unclamped.

use crate::film::Film;
use crate::math::Rgb;
use image::{ExtendedColorType, ImageEncoder};
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// The extensions [`ImageFormat::from_path`] accepts, for messages.
const SUPPORTED: &str = ".png, .exr, .pfm";

/// An image file format glint writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    /// 8-bit sRGB-encoded RGB; radiance is clamped to [0, 1] before encoding.
    Png,
    /// OpenEXR, 32-bit float linear RGB, unclamped.
    Exr,
    /// Portable float map: little-endian 32-bit float linear RGB, unclamped.
    Pfm,
}

impl ImageFormat {
    /// The format named by `path`'s extension (`png`, `exr` or `pfm`, any case).
    ///
    /// # Errors
    /// [`OutputError::UnknownFormat`] when the extension is missing or not one of those.
    pub fn from_path(path: &Path) -> Result<ImageFormat, OutputError> {
        let extension = path.extension().map(|e| e.to_string_lossy().into_owned());
        match extension.as_deref().map(str::to_ascii_lowercase).as_deref() {
            Some("png") => Ok(ImageFormat::Png),
            Some("exr") => Ok(ImageFormat::Exr),
            Some("pfm") => Ok(ImageFormat::Pfm),
            _ => Err(OutputError::UnknownFormat { path: path.to_path_buf(), extension }),
        }
    }
}

/// Why an image could not be written. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The output path's extension names no format glint writes.
    #[error(
        "{}: {}; supported: {SUPPORTED}",
        path.display(),
        match extension {
            Some(e) => format!("unsupported image extension \".{e}\""),
            None => "no file extension to pick an image format".to_string(),
        }
    )]
    UnknownFormat {
        /// The output path as given.
        path: PathBuf,
        /// Its extension, if it has one.
        extension: Option<String>,
    },
    /// Creating, writing or renaming the file failed.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The output path as given.
        path: PathBuf,
        /// The underlying failure.
        source: io::Error,
    },
    /// The encoder refused the image.
    #[error("cannot encode {}: {source}", path.display())]
    Encode {
        /// The output path as given.
        path: PathBuf,
        /// The encoder's error.
        source: image::ImageError,
    },
    /// The film or the exposure cannot make an image.
    #[error("cannot write {}: {reason}", path.display())]
    Invalid {
        /// The output path as given.
        path: PathBuf,
        /// What is wrong with the input.
        reason: String,
    },
}

/// What [`write_image`] had to change to write the film.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WriteStats {
    /// Channel values of an EXR or PFM that were not finite once scaled by
    /// `2^exposure` (an exposure of 128 or more, or huge radiance): written as
    /// `+-f32::MAX` (NaN as 0) instead. A PNG clamps to [0, 1] anyway and counts none.
    pub clamped: u64,
}

/// Writes `film` to `path` in the format its extension names, after scaling the radiance
/// by `2^exposure` (stops).
///
/// The image goes to a temporary file beside `path` (`.{name}.tmp-{pid}-{n}`), which is
/// then renamed over `path`: an existing file is replaced whole or not at all, and a
/// failure leaves no temporary file behind (see [`write_atomic`]). No non-finite value is
/// ever written: those the scaling makes are clamped and counted in [`WriteStats`].
///
/// # Errors
/// An unknown extension, a non-finite exposure, an empty or inconsistent film, or any
/// I/O or encoder failure, each as an [`OutputError`] naming `path`.
pub fn write_image(path: &Path, film: &Film, exposure: f32) -> Result<WriteStats, OutputError> {
    let format = ImageFormat::from_path(path)?;
    let invalid = |reason: String| OutputError::Invalid { path: path.to_path_buf(), reason };
    if !exposure.is_finite() {
        return Err(invalid(format!("exposure must be finite, got {exposure}")));
    }
    if film.width == 0 || film.height == 0 {
        return Err(invalid(format!("the film is empty ({}x{})", film.width, film.height)));
    }
    let expected = film.width as u64 * film.height as u64;
    if film.pixels.len() as u64 != expected {
        return Err(invalid(format!(
            "the film is {}x{} but holds {} pixels",
            film.width,
            film.height,
            film.pixels.len()
        )));
    }
    let mut stats = WriteStats::default();
    let scale = Scale::new(exposure);
    write_atomic(path, |out| encode(out, path, format, film, &scale, &mut stats))?;
    Ok(stats)
}

/// `2^exposure`, applied so that no value becomes infinite or NaN.
pub(crate) struct Scale {
    /// `2^exposure` in `f32`: infinite from 128 stops, so it is only the fast path.
    s32: f32,
    s64: f64,
}

impl Scale {
    pub(crate) fn new(exposure: f32) -> Scale {
        Scale { s32: exposure.exp2(), s64: f64::from(exposure).exp2() }
    }

    /// `v * 2^exposure`, finite: an overflow saturates at `+-f32::MAX` and NaN becomes 0,
    /// each counted in `clamped`.
    #[inline]
    pub(crate) fn apply(&self, v: f32, clamped: &mut u64) -> f32 {
        let x = v * self.s32;
        if x.is_finite() {
            return x;
        }
        if v == 0.0 {
            return 0.0;
        }
        // Once more in f64: a tiny value times an f32-infinite scale may still fit.
        let y = (f64::from(v) * self.s64) as f32;
        if y.is_finite() {
            return y;
        }
        *clamped += 1;
        if y.is_nan() { 0.0 } else { f32::MAX.copysign(y) }
    }
}

/// Temporary files being written right now, for [`remove_temp_files_and_exit`].
static LIVE_TEMPS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live_temps() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    // A panic while the list was held leaves it valid: every change is a single push or
    // remove.
    LIVE_TEMPS.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Writes a file atomically: `write` fills a temporary file beside `path`, which is
/// flushed, `fsync`ed and renamed over `path`. Readers (and a full disk) see the old file
/// or the new one, never a torn one. On any error the temporary file is removed; while it
/// exists it is listed for [`remove_temp_files_and_exit`], so a signal handler can remove
/// it too.
///
/// # Errors
/// What `write` returns, or an [`OutputError::Io`] naming `path`.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<(), OutputError>,
) -> Result<(), OutputError> {
    let temp = temp_path(path);
    let file = {
        // Created under the lock: a signal handler holding it either sees this file
        // listed or keeps it from ever being created.
        let mut live = live_temps();
        let file = File::create(&temp).map_err(|e| io_error(path, e))?;
        live.push(temp.clone());
        file
    };
    let result = (|| {
        let mut out = BufWriter::new(file);
        write(&mut out)?;
        let file = out.into_inner().map_err(|e| io_error(path, e.into_error()))?;
        // Without this a crash soon after the rename can leave an empty file under the
        // final name on some file systems, which is what the temporary file is there to
        // avoid.
        file.sync_all().map_err(|e| io_error(path, e))?;
        std::fs::rename(&temp, path).map_err(|e| io_error(path, e))
    })();
    let mut live = live_temps();
    if result.is_err() {
        // Best effort: the write error is the one worth reporting, not a failed cleanup.
        let _ = std::fs::remove_file(&temp);
    }
    live.retain(|t| t != &temp);
    result
}

/// Removes every temporary file [`write_atomic`] is writing and exits with `code`,
/// without returning: for a SIGINT or SIGTERM handler (run on an ordinary thread, not in
/// signal context). The list stays locked until the process is gone, so no writer can
/// create a new temporary file in between.
pub fn remove_temp_files_and_exit(code: i32) -> ! {
    let live = live_temps();
    for temp in live.iter() {
        let _ = std::fs::remove_file(temp);
    }
    std::process::exit(code)
}

/// The exact sRGB transfer function applied to linear `linear`, clamped to [0, 1] and
/// rounded to the nearest 8-bit value. NaN encodes as 0.
pub fn srgb_encode(linear: f32) -> u8 {
    // `clamp` keeps NaN, and NaN would cast to 0 anyway; mapping it explicitly says so.
    if linear.is_nan() {
        return 0;
    }
    let x = linear.clamp(0.0, 1.0);
    let v = if x <= 0.0031308 { 12.92 * x } else { 1.055 * x.powf(1.0 / 2.4) - 0.055 };
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// `.{name}.tmp-{host}-{pid}-{n}` in `path`'s directory: the same file system, so the final
/// rename is atomic; the counter keeps two writers in one process apart.
fn temp_path(path: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    // The host is in the name: tasks on several nodes of a shared file system (a render
    // farm writing its parts) never share a temporary file.
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().replace(['/', '\\'], "_"))
        .unwrap_or_else(|_| "host".to_string());
    let temp_name = format!(".{name}.tmp-{host}-{}-{n}", std::process::id());
    match path.parent() {
        Some(dir) => dir.join(temp_name),
        None => PathBuf::from(temp_name),
    }
}

fn io_error(path: &Path, source: io::Error) -> OutputError {
    OutputError::Io { path: path.to_path_buf(), source }
}

/// Encodes the scaled film into `out`; errors name `target`, the file the user asked for.
fn encode(
    out: &mut BufWriter<File>,
    target: &Path,
    format: ImageFormat,
    film: &Film,
    scale: &Scale,
    stats: &mut WriteStats,
) -> Result<(), OutputError> {
    let encode_error = |source| OutputError::Encode { path: target.to_path_buf(), source };
    match format {
        ImageFormat::Png => {
            // Through the table of `film_srgb`, the same bytes as `srgb_encode`: its `powf`
            // per channel was 9% of the instructions of `glint render`'s default scene.
            let bytes = crate::film_srgb::scaled_to_srgb8(film, scale);
            image::codecs::png::PngEncoder::new(out)
                .write_image(&bytes, film.width, film.height, ExtendedColorType::Rgb8)
                .map_err(encode_error)?;
        }
        ImageFormat::Exr => {
            // Through exr with chunks in increasing order (see `parts::write_exr_rgb`): the
            // same film must always give the same bytes, which `glint merge` relies on.
            let scaled: Vec<Rgb> = film
                .pixels
                .iter()
                .map(|&p| Rgb::from_array(p.to_array().map(|c| scale.apply(c, &mut stats.clamped))))
                .collect();
            let pixel = |i: usize| scaled[i];
            crate::parts::write_exr_rgb(
                &mut *out,
                film.width as usize,
                film.height as usize,
                pixel,
            )
            .map_err(|reason| OutputError::Invalid { path: target.to_path_buf(), reason })?;
        }
        ImageFormat::Pfm => {
            write_pfm(out, film, scale, &mut stats.clamped).map_err(|e| io_error(target, e))?
        }
    }
    Ok(())
}

/// PFM: `PF` (colour), the size, a negative scale meaning little-endian, then rows from
/// the bottom of the image to the top, as the format defines.
fn write_pfm(
    out: &mut impl Write,
    film: &Film,
    scale: &Scale,
    clamped: &mut u64,
) -> io::Result<()> {
    write!(out, "PF\n{} {}\n-1.0\n", film.width, film.height)?;
    let width = film.width as usize;
    let mut row_bytes = Vec::with_capacity(width * 12);
    for row in film.pixels.chunks_exact(width).rev() {
        row_bytes.clear();
        for &p in row {
            for c in p.to_array() {
                row_bytes.extend_from_slice(&scale.apply(c, clamped).to_le_bytes());
            }
        }
        out.write_all(&row_bytes)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rgb;

    use crate::test_dir::TestDir;

    /// 2x2: top row red 1.0, green 0.5; bottom row blue 2.5 (over white), black.
    fn film_2x2() -> Film {
        Film {
            width: 2,
            height: 2,
            pixels: vec![
                Rgb::new(1.0, 0.0, 0.0),
                Rgb::new(0.0, 0.5, 0.0),
                Rgb::new(0.0, 0.0, 2.5),
                Rgb::new(0.0, 0.0, 0.0),
            ],
        }
    }

    #[test]
    fn srgb_encode_known_values() {
        assert_eq!(srgb_encode(0.0), 0);
        assert_eq!(srgb_encode(1.0), 255);
        // 1.055 * 0.5^(1/2.4) - 0.055 = 0.73536, * 255 = 187.52.
        assert_eq!(srgb_encode(0.5), 188);
        assert_eq!(srgb_encode(f32::NAN), 0);
    }

    #[test]
    fn srgb_encode_is_continuous_at_the_linear_segment_boundary() {
        // Both branches give 0.04045 there: 10.31 of 255.
        assert_eq!(srgb_encode(0.0031308), 10);
        assert_eq!(srgb_encode(0.003_131), 10);
        assert_eq!(srgb_encode(0.003_130_6), 10);
        // Linear segment: 12.92 * 0.001 * 255 = 3.29.
        assert_eq!(srgb_encode(0.001), 3);
    }

    #[test]
    fn srgb_encode_clamps() {
        assert_eq!(srgb_encode(1.5), 255);
        assert_eq!(srgb_encode(1e30), 255);
        assert_eq!(srgb_encode(f32::INFINITY), 255);
        assert_eq!(srgb_encode(-0.5), 0);
        assert_eq!(srgb_encode(f32::NEG_INFINITY), 0);
    }

    #[test]
    fn format_from_extension_ignores_case() {
        assert_eq!(ImageFormat::from_path(Path::new("a.png")).unwrap(), ImageFormat::Png);
        assert_eq!(ImageFormat::from_path(Path::new("dir/a.PNG")).unwrap(), ImageFormat::Png);
        assert_eq!(ImageFormat::from_path(Path::new("a.Exr")).unwrap(), ImageFormat::Exr);
        assert_eq!(ImageFormat::from_path(Path::new("a.pfm")).unwrap(), ImageFormat::Pfm);
    }

    #[test]
    fn unknown_extension_is_an_error_naming_it() {
        let err = ImageFormat::from_path(Path::new("out/picture.jpg")).unwrap_err();
        let message = err.to_string();
        assert!(message.contains("out/picture.jpg"), "{message}");
        assert!(message.contains("\".jpg\""), "{message}");
        assert!(message.contains(".png, .exr, .pfm"), "{message}");

        let message = ImageFormat::from_path(Path::new("picture")).unwrap_err().to_string();
        assert!(message.contains("picture") && message.contains("no file extension"), "{message}");
    }

    #[test]
    fn unknown_extension_writes_nothing() {
        let dir = TestDir::new("unknown");
        let err = write_image(&dir.path("a.tiff"), &film_2x2(), 0.0).unwrap_err();
        assert!(matches!(err, OutputError::UnknownFormat { .. }));
        assert!(dir.entries().is_empty());
    }

    #[test]
    fn png_holds_clamped_srgb_bytes() {
        let dir = TestDir::new("png");
        let path = dir.path("a.png");
        write_image(&path, &film_2x2(), 0.0).unwrap();
        let image = image::open(&path).unwrap();
        assert_eq!(image.color(), image::ColorType::Rgb8);
        let rgb = image.to_rgb8();
        assert_eq!((rgb.width(), rgb.height()), (2, 2));
        assert_eq!(rgb.as_raw(), &[255, 0, 0, 0, 188, 0, 0, 0, 255, 0, 0, 0]);
        assert_eq!(dir.entries(), ["a.png"]);
    }

    /// Every channel of a PNG is the exact curve of its scaled value, over a ramp dense
    /// enough to cross each of the 256 codes many times, and at the values the curve
    /// clamps or maps to 0 (negative, NaN, infinite, subnormal).
    #[test]
    fn png_bytes_are_the_exact_curve_of_every_channel() {
        let dir = TestDir::new("png-curve");
        let path = dir.path("a.png");
        let special =
            [-0.0, -1.0, f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e-40, 0.0031308, 0.5, 1.0];
        let values: Vec<f32> =
            (0..3 * 4096).map(|i| i as f32 / 9000.0 - 0.05).chain(special).collect();
        let pixels: Vec<Rgb> = values.chunks_exact(3).map(|c| Rgb::new(c[0], c[1], c[2])).collect();
        let film = Film { width: pixels.len() as u32, height: 1, pixels };
        let exposure = 0.37;
        write_image(&path, &film, exposure).unwrap();
        let got = image::open(&path).unwrap().to_rgb8().into_raw();
        let scale = exposure.exp2();
        let want: Vec<u8> = film
            .pixels
            .iter()
            .flat_map(|p| p.to_array())
            .map(|c| if c.is_infinite() { u8::from(c > 0.0) * 255 } else { srgb_encode(c * scale) })
            .collect();
        assert_eq!(got, want);
        assert!(want.iter().filter(|&&b| b == 128).count() > 5, "the ramp crosses the middle");
    }

    #[test]
    fn exr_holds_the_unclamped_floats() {
        let dir = TestDir::new("exr");
        let path = dir.path("a.exr");
        let mut film = film_2x2();
        film.pixels[3] = Rgb::new(0.125, 17.0, 1e-4);
        write_image(&path, &film, 0.0).unwrap();
        let rgb = image::open(&path).unwrap().to_rgb32f();
        assert_eq!((rgb.width(), rgb.height()), (2, 2));
        let expected: Vec<f32> = film.pixels.iter().flat_map(|p| p.to_array()).collect();
        assert_eq!(rgb.as_raw(), &expected);
    }

    #[test]
    fn pfm_bytes_are_little_endian_bottom_row_first() {
        let dir = TestDir::new("pfm");
        let path = dir.path("a.pfm");
        write_image(&path, &film_2x2(), 0.0).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let header = b"PF\n2 2\n-1.0\n";
        assert_eq!(&bytes[..header.len()], header);
        let floats: Vec<f32> = bytes[header.len()..]
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
            .collect();
        // Bottom row (blue 2.5, black) first, then the top row (red, green 0.5).
        assert_eq!(floats, [0.0, 0.0, 2.5, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.5, 0.0],);
    }

    #[test]
    fn exposure_scales_by_powers_of_two() {
        let dir = TestDir::new("exposure");
        let path = dir.path("a.pfm");
        write_image(&path, &film_2x2(), 1.0).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let floats: Vec<f32> = bytes[b"PF\n2 2\n-1.0\n".len()..]
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
            .collect();
        assert_eq!(floats, [0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0, 0.0],);

        // In a PNG, green 0.5 * 2 reaches white; -1 stop halves red to 0.5.
        let png = dir.path("a.png");
        write_image(&png, &film_2x2(), 1.0).unwrap();
        assert_eq!(image::open(&png).unwrap().to_rgb8().get_pixel(1, 0).0, [0, 255, 0]);
        write_image(&png, &film_2x2(), -1.0).unwrap();
        assert_eq!(image::open(&png).unwrap().to_rgb8().get_pixel(0, 0).0, [188, 0, 0]);
    }

    #[test]
    fn non_finite_exposure_is_an_error() {
        let dir = TestDir::new("nan-exposure");
        assert!(write_image(&dir.path("a.png"), &film_2x2(), f32::NAN).is_err());
        assert!(dir.entries().is_empty());
    }

    #[test]
    fn inconsistent_film_is_an_error_not_a_panic() {
        let dir = TestDir::new("bad-film");
        let film = Film { width: 3, height: 2, pixels: vec![Rgb::ZERO; 4] };
        let message = write_image(&dir.path("a.pfm"), &film, 0.0).unwrap_err().to_string();
        assert!(message.contains("3x2") && message.contains("4 pixels"), "{message}");
        let empty = Film::new(0, 5);
        assert!(write_image(&dir.path("a.png"), &empty, 0.0).is_err());
        assert!(dir.entries().is_empty());
    }

    #[test]
    fn missing_directory_is_an_error_naming_the_file() {
        let dir = TestDir::new("missing");
        let path = dir.path("no/such/dir/a.png");
        let err = write_image(&path, &film_2x2(), 0.0).unwrap_err();
        assert!(matches!(err, OutputError::Io { .. }));
        assert!(err.to_string().contains("no/such/dir/a.png"), "{err}");
        assert!(dir.entries().is_empty());
    }

    #[test]
    fn failed_rename_leaves_no_temporary_file() {
        // The target is a non-empty directory: the encode succeeds, the rename cannot.
        let dir = TestDir::new("rename");
        let target = dir.path("a.png");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("keep"), b"x").unwrap();
        assert!(write_image(&target, &film_2x2(), 0.0).is_err());
        assert_eq!(dir.entries(), ["a.png"]);
    }

    #[test]
    fn existing_file_is_replaced_whole() {
        let dir = TestDir::new("replace");
        let path = dir.path("a.pfm");
        std::fs::write(&path, vec![0xAB; 100_000]).unwrap();
        write_image(&path, &film_2x2(), 0.0).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(bytes.len(), b"PF\n2 2\n-1.0\n".len() + 2 * 2 * 3 * 4);
        assert!(bytes.starts_with(b"PF\n"));
        assert_eq!(dir.entries(), ["a.pfm"]);
    }
}
