//! What glint agrees to spend on one input, in one place: the film budget shared by
//! `render`, `view` and `bench`, bounded reads of regular files only, and the range of
//! numbers that survive the step from the scene file's `f64` to the renderer's `f32`.
//!
//! Every limit here is a refusal with a message, never a silent clamp: a scene either
//! renders what its file says or is refused saying why. The README's "Guarantees" section
//! lists them for users.

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

/// The largest film glint agrees to allocate, in bytes of linear RGB `f32` pixels
/// (`width * height * 12`). `glint bench` counts its own per-pixel buffers against the
/// same budget ([`BENCH_BYTES_PER_PIXEL`]).
pub const MAX_FILM_BYTES: u64 = 2 << 30;

/// Bytes per pixel of a render's film: linear RGB `f32`.
pub const FILM_BYTES_PER_PIXEL: u64 = 12;

/// Bytes per pixel `glint bench` holds at once: its primary-hit buffer and per-kind ray
/// results. Measured: 32768 x 32768 asked for 48 GiB, 48 bytes a pixel.
pub const BENCH_BYTES_PER_PIXEL: u64 = 48;

/// Largest scene file read, in bytes. A hand-written scene is a few KiB; this leaves room
/// for generated ones with many thousands of objects.
pub const MAX_SCENE_FILE_BYTES: u64 = 64 << 20;

/// Largest OBJ file read, in bytes (Sponza is 4.4 MiB).
pub const MAX_MESH_FILE_BYTES: u64 = 512 << 20;

/// Most triangles one OBJ file may make (Sponza has 262,267). A polygon's fan makes a
/// triangle for every 2 bytes of `f 1 1 1 1 ...`, so the file size alone would let a
/// 512 MiB file ask for 9 GiB of triangles; with this a mesh holds at most about
/// 2.5 GiB (some 150 bytes a triangle once its BVH is built).
pub const MAX_MESH_TRIANGLES: usize = 1 << 24;

/// Most triangles all the meshes of one scene may build, counting each object that uses a
/// file once per object (its vertices are placed by its own transform, so each use is its
/// own mesh and BVH): about 5 GiB at some 150 bytes a built triangle. Without it a scene
/// of many objects naming one large file would multiply that file's memory without bound.
pub const MAX_SCENE_TRIANGLES: usize = 1 << 25;

/// Most bytes the distinct mesh files of one scene may hold once parsed (positions, uvs,
/// normals, triangles and their materials), however many files it names. Each file is
/// already bounded; this bounds their sum.
pub const MAX_SCENE_MESH_DATA_BYTES: u64 = 4 << 30;

/// Largest compressed image file read, in bytes.
pub const MAX_IMAGE_FILE_BYTES: u64 = 256 << 20;

/// Most decoded image texels (`f32` RGB, 12 bytes each) alive at once over all the
/// textures and skies of the scenes in this process. Each file is decoded once and shared
/// by every entry naming it, so this is a bound on distinct images.
pub const MAX_TEXTURE_BYTES: u64 = 1 << 30;

/// Largest magnitude of a coordinate or length of the scene's geometry. glint intersects
/// in `f32`, whose largest value is 3.4e38: squares and sums of three squares of
/// numbers up to 1e18 stay below 3.1e36, with room for the products of the ray tests.
pub const MAX_COORD: f64 = 1e18;

/// Smallest non-zero length (radius, scale) of a shape: its square, 1e-36, is still a
/// normal `f32` (the smallest is 1.2e-38), so the ray tests do not flush it to zero.
pub const MIN_LENGTH: f64 = 1e-18;

/// `width x height` at `bytes_per_pixel` within [`MAX_FILM_BYTES`], or a message that
/// says how much it would take.
pub fn check_pixels(width: u32, height: u32, bytes_per_pixel: u64) -> Result<(), String> {
    let bytes = u64::from(width) * u64::from(height) * bytes_per_pixel;
    if bytes > MAX_FILM_BYTES {
        return Err(format!(
            "a {width}x{height} image needs {:.1} GiB of memory ({bytes_per_pixel} bytes a \
             pixel), more than the limit of {:.1} GiB; choose a smaller --width or --height",
            bytes as f64 / (1u64 << 30) as f64,
            MAX_FILM_BYTES as f64 / (1u64 << 30) as f64,
        ));
    }
    Ok(())
}

/// Why [`read_regular_file`] refused or failed. `Display` is the reason only: callers put
/// the path (and the scene line) in front.
#[derive(Debug)]
pub enum ReadError {
    /// Opening or reading failed.
    Io(io::Error),
    /// The path is not a regular file: a directory, a FIFO, a device, a socket.
    NotRegular(&'static str),
    /// The file is larger than the limit for its kind.
    TooLarge { limit: u64 },
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReadError::Io(e) => f.write_str(&io_message(e)),
            ReadError::NotRegular(kind) => write!(f, "is {kind}, not a regular file"),
            ReadError::TooLarge { limit } => {
                write!(f, "is larger than the limit of {} MiB", limit >> 20)
            }
        }
    }
}

impl std::error::Error for ReadError {}

/// An I/O error without Rust's ` (os error N)` suffix: `No such file or directory`.
pub fn io_message(e: &io::Error) -> String {
    let s = e.to_string();
    match s.find(" (os error") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

/// The whole of `path`, which must be a regular file of at most `limit` bytes.
///
/// The file is opened first and then checked with `fstat` on the open descriptor, not
/// with a `stat` of the path, so nothing can swap the file between the check and the
/// read. It is opened non-blocking: opening a FIFO for reading otherwise waits for a
/// writer forever, before any check could run. The read itself stops at `limit + 1`
/// bytes, so a file that grows while it is read (or lies about its size, as `/proc`
/// files do) still cannot take more than the limit.
pub fn read_regular_file(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    let file = open_nonblocking(path).map_err(ReadError::Io)?;
    let meta = file.metadata().map_err(ReadError::Io)?;
    let kind = file_kind(&meta);
    if let Some(kind) = kind {
        return Err(ReadError::NotRegular(kind));
    }
    if meta.len() > limit {
        return Err(ReadError::TooLarge { limit });
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(limit + 1).read_to_end(&mut bytes).map_err(ReadError::Io)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge { limit });
    }
    Ok(bytes)
}

#[cfg(unix)]
fn open_nonblocking(path: &Path) -> io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    std::fs::OpenOptions::new().read(true).custom_flags(libc::O_NONBLOCK).open(path)
}

#[cfg(not(unix))]
fn open_nonblocking(path: &Path) -> io::Result<File> {
    File::open(path)
}

/// `None` for a regular file, else what it is, for the message.
fn file_kind(meta: &std::fs::Metadata) -> Option<&'static str> {
    let t = meta.file_type();
    if t.is_file() {
        return None;
    }
    if t.is_dir() {
        return Some("a directory");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return Some("a FIFO");
        }
        if t.is_char_device() || t.is_block_device() {
            return Some("a device");
        }
        if t.is_socket() {
            return Some("a socket");
        }
    }
    Some("not a regular file")
}

/// Where an `f64` from the scene file stands once it is an `f32`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum F32Range {
    /// Exactly representable to `f32` precision (a normal number or zero).
    Ok(f32),
    /// Its magnitude is above `f32::MAX`.
    Overflows,
    /// Non-zero, but below the smallest normal `f32` (1.2e-38): it would become 0 or a
    /// subnormal with almost no digits left.
    Underflows,
    /// NaN or infinite already.
    NotFinite,
}

/// Classifies `x` for the step to `f32`.
pub fn to_f32(x: f64) -> F32Range {
    if !x.is_finite() {
        return F32Range::NotFinite;
    }
    let narrowed = x as f32;
    if narrowed.is_infinite() {
        F32Range::Overflows
    } else if x != 0.0 && (narrowed == 0.0 || !narrowed.is_normal()) {
        F32Range::Underflows
    } else {
        F32Range::Ok(narrowed)
    }
}

/// `v` divided by its length, the length taken in `f64` so that neither a tiny vector
/// (whose squared length underflows in `f32`) nor a huge one (whose squared length
/// overflows) loses its direction. `None` for the zero vector.
pub fn normalize_f64(v: glam::DVec3) -> Option<glam::DVec3> {
    // Scaling by the largest component first keeps even 1e-300 or 1e300 in range.
    let m = v.abs().max_element();
    if m == 0.0 || !m.is_finite() {
        return None;
    }
    let s = v / m;
    Some(s / s.length())
}

/// What the meshes of one scene have taken so far, against [`MAX_SCENE_TRIANGLES`] and
/// [`MAX_SCENE_MESH_DATA_BYTES`]. The build charges each mesh before it builds it, so a
/// refused scene never allocates the mesh that would have broken the budget.
#[derive(Debug, Default)]
pub struct MeshBudget {
    triangles: usize,
    data_bytes: u64,
}

impl MeshBudget {
    /// Charges `n` more built triangles, or says how far over the budget they go.
    pub fn charge_triangles(&mut self, n: usize) -> Result<(), String> {
        let total = self.triangles.saturating_add(n);
        if total > MAX_SCENE_TRIANGLES {
            return Err(format!(
                "would bring the scene's meshes to {total} triangles (each object counts its \
                 file again), more than the {MAX_SCENE_TRIANGLES} one scene may build"
            ));
        }
        self.triangles = total;
        Ok(())
    }

    /// Charges a newly read mesh file's parsed size, in bytes.
    pub fn charge_file_data(&mut self, bytes: u64) -> Result<(), String> {
        let total = self.data_bytes.saturating_add(bytes);
        if total > MAX_SCENE_MESH_DATA_BYTES {
            return Err(format!(
                "would bring the scene's mesh files to {} MiB parsed, more than the {} MiB \
                 one scene may read",
                total >> 20,
                MAX_SCENE_MESH_DATA_BYTES >> 20
            ));
        }
        self.data_bytes = total;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn film_budget_boundary() {
        // 2 GiB / 12 = 178956970.67 pixels: 13377^2 = 178944129 fits, 13378^2 does not.
        assert!(check_pixels(13377, 13377, FILM_BYTES_PER_PIXEL).is_ok());
        assert!(check_pixels(13378, 13378, FILM_BYTES_PER_PIXEL).is_err());
        // 2 GiB / 48 = 44739242.67: 6688^2 = 44729344 fits, 6689^2 = 44742721 does not.
        assert!(check_pixels(6688, 6688, BENCH_BYTES_PER_PIXEL).is_ok());
        let m = check_pixels(6689, 6689, BENCH_BYTES_PER_PIXEL).unwrap_err();
        assert!(m.starts_with("a 6689x6689 image needs 2.0 GiB"), "{m}");
    }

    #[test]
    fn f32_classification() {
        assert_eq!(to_f32(1.5), F32Range::Ok(1.5));
        assert_eq!(to_f32(0.0), F32Range::Ok(0.0));
        assert_eq!(to_f32(1e39), F32Range::Overflows);
        assert_eq!(to_f32(-1e39), F32Range::Overflows);
        assert_eq!(to_f32(1e-39), F32Range::Underflows);
        assert_eq!(to_f32(1e-50), F32Range::Underflows);
        assert_eq!(to_f32(f64::NAN), F32Range::NotFinite);
        assert_eq!(to_f32(1e-37), F32Range::Ok(1e-37));
    }

    #[test]
    fn normalize_keeps_tiny_and_huge_directions() {
        for s in [1e-300, 1e-25, 1.0, 1e20, 1e300] {
            let n = normalize_f64(glam::DVec3::new(0.0, s, 0.0)).unwrap();
            assert_eq!(n, glam::DVec3::Y);
            let n = normalize_f64(glam::DVec3::new(s, s, 0.0)).unwrap();
            assert!((n.x - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
        }
        assert!(normalize_f64(glam::DVec3::ZERO).is_none());
    }

    #[test]
    fn the_mesh_budget_takes_up_to_its_limits_and_refuses_past_them() {
        let mut b = MeshBudget::default();
        b.charge_file_data(3 << 30).unwrap();
        b.charge_file_data(1 << 30).unwrap();
        assert_eq!(
            b.charge_file_data(1).unwrap_err(),
            "would bring the scene's mesh files to 4096 MiB parsed, more than the 4096 MiB \
             one scene may read"
        );
        b.charge_triangles(1 << 24).unwrap();
        b.charge_triangles(1 << 24).unwrap();
        assert!(b.charge_triangles(1).is_err());
        // A refused charge takes nothing: the totals stay where they were.
        assert!(b.charge_triangles(0).is_ok());
        assert!(b.charge_triangles(usize::MAX).is_err());
    }
}
