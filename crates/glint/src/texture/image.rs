//! Images in memory: linear `f32` RGB, row 0 at the bottom (so `v = 0` is the bottom row,
//! as the scene format says), with the lecture's wrap modes and its nearest and bilinear
//! lookups. Loading from disk is in [`load`].

use crate::math::Rgb;
use glam::Vec2;
use std::path::Path;

/// Largest accepted side of an image texture, in pixels.
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// Largest accepted image texture, in pixels (64 Mi): 768 MiB of `f32` RGB, 1 GiB with
/// its MIP levels.
pub const MAX_IMAGE_PIXELS: u64 = 1 << 26;

/// What a lookup outside `[0, 1)` reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    /// Tiles the image; the lecture's bitmask when the side is a power of two.
    Repeat,
    /// The nearest edge texel.
    Clamp,
}

/// How texels are combined into one colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    /// The texel under the point.
    Nearest,
    /// The four texels around the point, weighted by distance (the lecture's weights).
    Bilinear,
    /// Bilinear in the two MIP levels around the ray footprint, blended.
    Trilinear,
}

/// A linear RGB image, at least 1 x 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    width: u32,
    height: u32,
    /// Row-major, row 0 the bottom row of the picture. Shared: a clone of an image (one
    /// file named by several textures) costs no texel memory.
    pixels: std::sync::Arc<[[f32; 3]]>,
}

impl Image {
    /// An image from rows listed bottom row first; `None` unless `pixels` holds exactly
    /// `width * height >= 1` entries.
    pub fn from_rows_bottom_up(width: u32, height: u32, pixels: Vec<[f32; 3]>) -> Option<Image> {
        let n = u64::from(width) * u64::from(height);
        (n >= 1 && pixels.len() as u64 == n).then(|| Image { width, height, pixels: pixels.into() })
    }

    /// An image from rows listed top row first, as files store them.
    pub fn from_rows_top_down(width: u32, height: u32, mut pixels: Vec<[f32; 3]>) -> Option<Image> {
        let n = u64::from(width) * u64::from(height);
        if n < 1 || pixels.len() as u64 != n {
            return None;
        }
        let w = width as usize;
        let h = height as usize;
        for y in 0..h / 2 {
            let (top, bottom) = pixels.split_at_mut((h - 1 - y) * w);
            top[y * w..(y + 1) * w].swap_with_slice(&mut bottom[..w]);
        }
        Image::from_rows_bottom_up(width, height, pixels)
    }

    /// Whether `self` and `other` are one decoded image, sharing their texel memory (as
    /// every texture naming the same file does).
    pub fn shares_texels_with(&self, other: &Image) -> bool {
        std::sync::Arc::ptr_eq(&self.pixels, &other.pixels)
    }

    /// Bytes of texel memory this image holds (shared between its clones).
    pub fn texel_bytes(&self) -> u64 {
        self.pixels.len() as u64 * 12
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// Texel `(x, y)`, `y = 0` the bottom row; both must be in range.
    #[inline]
    pub fn texel(&self, x: usize, y: usize) -> Rgb {
        Rgb::from_array(self.pixels[y * self.width as usize + x])
    }

    /// The texel containing `uv` (in `[0, 1)` over the image, wrapped outside).
    #[inline]
    pub fn nearest(&self, uv: Vec2, wrap: Wrap) -> Rgb {
        let x = wrap_index(floor_i64(uv.x * self.width as f32), self.width, wrap);
        let y = wrap_index(floor_i64(uv.y * self.height as f32), self.height, wrap);
        self.texel(x, y)
    }

    /// The four texels whose centres surround `uv`, weighted as the lecture does.
    #[inline]
    pub fn bilinear(&self, uv: Vec2, wrap: Wrap) -> Rgb {
        self.bilinear_wrapped(uv, wrap, wrap)
    }

    /// [`bilinear`](Self::bilinear) with its own wrap mode along each axis (the sky
    /// repeats around u and clamps at the poles).
    #[inline]
    pub fn bilinear_wrapped(&self, uv: Vec2, wrap_u: Wrap, wrap_v: Wrap) -> Rgb {
        // Texel centres sit at (i + 0.5) / width.
        let fx = uv.x * self.width as f32 - 0.5;
        let fy = uv.y * self.height as f32 - 0.5;
        let (x0, y0) = (floor_i64(fx), floor_i64(fy));
        // In [0, 1] even where the integer part saturated or the input was NaN (which
        // fails the comparison), so the weights stay a convex combination.
        let frac = |f: f32, i: i64| {
            let x = f - i as f32;
            if x >= 0.0 { x.min(1.0) } else { 0.0 }
        };
        let w = bilinear_weights(frac(fx, x0), frac(fy, y0));
        let xa = wrap_index(x0, self.width, wrap_u);
        let xb = wrap_index(x0.saturating_add(1), self.width, wrap_u);
        let ya = wrap_index(y0, self.height, wrap_v);
        let yb = wrap_index(y0.saturating_add(1), self.height, wrap_v);
        self.texel(xa, ya) * w[0]
            + self.texel(xb, ya) * w[1]
            + self.texel(xa, yb) * w[2]
            + self.texel(xb, yb) * w[3]
    }

    /// The average of every texel.
    pub fn mean(&self) -> Rgb {
        let sum: glam::DVec3 = self
            .pixels
            .iter()
            .map(|p| glam::DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64))
            .sum();
        (sum / self.pixels.len() as f64).as_vec3a()
    }

    /// The next smaller MIP level: half the size (rounded down, at least 1), each texel the
    /// exact box average of the area it covers, so odd sizes lose nothing.
    pub fn downsample(&self) -> Image {
        let (w, h) = (self.width, self.height);
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        // Separable: rows first, then columns.
        let (w, h, nw, nh) = (w as usize, h as usize, nw as usize, nh as usize);
        let mut rows = vec![[0.0f32; 3]; nw * h];
        for (src, dst) in self.pixels.chunks_exact(w).zip(rows.chunks_exact_mut(nw)) {
            box_resample(src, dst);
        }
        let mut out = vec![[0.0f32; 3]; nw * nh];
        let (mut column, mut resampled) = (vec![[0.0f32; 3]; h], vec![[0.0f32; 3]; nh]);
        for x in 0..nw {
            for (y, c) in column.iter_mut().enumerate() {
                *c = rows[y * nw + x];
            }
            box_resample(&column, &mut resampled);
            for (y, &c) in resampled.iter().enumerate() {
                out[y * nw + x] = c;
            }
        }
        Image { width: nw as u32, height: nh as u32, pixels: out.into() }
    }
}

/// The lecture's bilinear weights for fractional position `(fx, fy)`, in texel order
/// `(x0, y0), (x1, y0), (x0, y1), (x1, y1)`; the last is `1 -` the others, so they sum to 1.
#[inline]
pub fn bilinear_weights(fx: f32, fy: f32) -> [f32; 4] {
    let w1 = (1.0 - fx) * (1.0 - fy);
    let w2 = fx * (1.0 - fy);
    let w3 = (1.0 - fx) * fy;
    [w1, w2, w3, 1.0 - (w1 + w2 + w3)]
}

/// Index `i` into `[0, n)` (`n >= 1`) by `wrap`. Power-of-two repeats use the lecture's
/// bitmask (two's complement makes it right for negative `i` too).
#[inline]
pub fn wrap_index(i: i64, n: u32, wrap: Wrap) -> usize {
    let n = i64::from(n.max(1));
    match wrap {
        Wrap::Clamp => i.clamp(0, n - 1) as usize,
        Wrap::Repeat if n & (n - 1) == 0 => (i & (n - 1)) as usize,
        Wrap::Repeat => i.rem_euclid(n) as usize,
    }
}

/// `floor` as an integer; NaN gives 0 and values beyond `i64` saturate (as `as` does), so
/// no input can index out of range once wrapped.
#[inline]
pub(crate) fn floor_i64(x: f32) -> i64 {
    let i = x as i64;
    if (i as f32) > x { i.saturating_sub(1) } else { i }
}

/// Box-filters `src` into the shorter `dst`: each output covers an equal share of the
/// input, partial input texels weighted by their overlap.
fn box_resample(src: &[[f32; 3]], dst: &mut [[f32; 3]]) {
    let n = src.len();
    let ratio = n as f64 / dst.len() as f64;
    for (j, out) in dst.iter_mut().enumerate() {
        let (a, b) = (j as f64 * ratio, (j + 1) as f64 * ratio);
        let mut acc = [0.0f64; 3];
        let mut i = a.floor() as usize;
        while (i as f64) < b && i < n {
            let overlap = (b.min(i as f64 + 1.0) - a.max(i as f64)).max(0.0);
            for (acc, &p) in acc.iter_mut().zip(&src[i]) {
                *acc += f64::from(p) * overlap;
            }
            i += 1;
        }
        *out = acc.map(|x| (x / ratio) as f32);
    }
}

/// The exact sRGB decoding curve (IEC 61966-2-1), from an encoded value in [0, 1].
#[inline]
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

/// Why an image file could not become a texture; `Display` is the part of the message
/// after the path.
#[derive(Debug)]
pub enum LoadError {
    /// The file could not be opened or read (missing, a directory, no permission).
    Read(String),
    /// The bytes are not an image the `image` crate can decode.
    Decode(String),
    /// The image is empty or over [`MAX_IMAGE_SIDE`] / [`MAX_IMAGE_PIXELS`].
    Size(String),
}

/// Loads an image file as linear RGB, bottom row first. 8- and 16-bit images (PNG, JPEG)
/// are sRGB-decoded when `srgb` is set (colour textures) and read as stored otherwise
/// (normal maps); float images (HDR, EXR) are linear already. Alpha is ignored.
///
/// Hostile files cost a bounded amount: the path must be a regular file of at most
/// [`crate::limits::MAX_IMAGE_FILE_BYTES`] (a FIFO or `/dev/zero` is refused, not read);
/// the size is checked from the header before anything is decoded, and the decoder runs
/// under its own [`::image::Limits`] as well. Each file is decoded once: while any scene
/// holds an image of it, another texture naming the same file (same canonical path,
/// length and modification time) shares those texels. All images alive at once may hold
/// at most [`crate::limits::MAX_TEXTURE_BYTES`].
pub fn load(path: &Path, srgb: bool) -> Result<Image, LoadError> {
    cache::load(path, srgb)
}

/// Decodes image file bytes (see [`load`]); `budget` is how many texel bytes this image
/// may take.
pub fn decode(bytes: &[u8], srgb: bool, budget: u64) -> Result<Image, LoadError> {
    check_header(bytes, budget, 12)?;
    let img = decode_bounded(bytes)?;
    let (w, h) = (img.width(), img.height());
    // Straight from the decoder's buffer to linear texels: no f32 copy of the whole image
    // in between (that copy made a 196 KB PNG at the size limit cost 1.5 GB).
    let pixels: Vec<[f32; 3]> = match img {
        ::image::DynamicImage::ImageRgb32F(_) | ::image::DynamicImage::ImageRgba32F(_) => img
            .into_rgb32f()
            .pixels()
            // Within [0, 1e18], like a colour in the scene file: an HDR texel of 3e38
            // times a reflectance would overflow.
            .map(|p| p.0.map(|x| if x.is_finite() { x.clamp(0.0, 1e18) } else { 0.0 }))
            .collect(),
        ::image::DynamicImage::ImageLuma16(_)
        | ::image::DynamicImage::ImageLumaA16(_)
        | ::image::DynamicImage::ImageRgb16(_)
        | ::image::DynamicImage::ImageRgba16(_) => {
            let decode = |x: u16| {
                let c = f32::from(x) / 65535.0;
                if srgb { srgb_to_linear(c) } else { c }
            };
            img.into_rgb16().pixels().map(|p| p.0.map(decode)).collect()
        }
        _ => {
            let table: Vec<f32> = (0..=255u8)
                .map(|x| {
                    let c = f32::from(x) / 255.0;
                    if srgb { srgb_to_linear(c) } else { c }
                })
                .collect();
            img.into_rgb8().pixels().map(|p| p.0.map(|x| table[x as usize])).collect()
        }
    };
    Image::from_rows_top_down(w, h, pixels)
        .ok_or_else(|| LoadError::Size(format!("is {w} x {h}: an image texture needs pixels")))
}

/// The size an encoded image's header claims, refused before anything is decoded when it
/// is empty, over [`MAX_IMAGE_SIDE`] or [`MAX_IMAGE_PIXELS`], or when its texels at
/// `bytes_per_texel` would not fit in `budget` bytes: a small file claiming a huge image
/// costs nothing. Shared by textures and the images inside model files.
pub fn check_header(
    bytes: &[u8],
    budget: u64,
    bytes_per_texel: u64,
) -> Result<(u32, u32), LoadError> {
    let reader = ::image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| LoadError::Read(crate::limits::io_message(&e)))?;
    let (w, h) = reader.into_dimensions().map_err(image_error)?;
    if w == 0 || h == 0 {
        return Err(LoadError::Size(format!("is {w} x {h}: an image texture needs pixels")));
    }
    if w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE || u64::from(w) * u64::from(h) > MAX_IMAGE_PIXELS {
        return Err(LoadError::Size(format!(
            "is {w} x {h}, over the limit of {MAX_IMAGE_SIDE} on a side and {} Mi pixels",
            MAX_IMAGE_PIXELS >> 20
        )));
    }
    let bytes_needed = u64::from(w) * u64::from(h) * bytes_per_texel;
    if bytes_needed > budget {
        return Err(LoadError::Size(format!(
            "is {w} x {h}: its {} MiB of texels would take the scene's decoded images over \
             the limit of {} MiB",
            bytes_needed.div_ceil(1 << 20),
            crate::limits::MAX_TEXTURE_BYTES >> 20
        )));
    }
    Ok((w, h))
}

/// Decodes an image whose header [`check_header`] accepted, under the decoder's own
/// [`::image::Limits`] too (a header that lies about its size still cannot make the
/// decoder allocate more than the pixel limit allows).
pub fn decode_bounded(bytes: &[u8]) -> Result<::image::DynamicImage, LoadError> {
    let mut r = ::image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| LoadError::Read(crate::limits::io_message(&e)))?;
    let mut limits = ::image::Limits::default();
    limits.max_image_width = Some(MAX_IMAGE_SIDE);
    limits.max_image_height = Some(MAX_IMAGE_SIDE);
    // The decoder's own buffer (RGBA f32 at most) must fit within the pixel limit.
    limits.max_alloc = Some(MAX_IMAGE_PIXELS * 16);
    r.limits(limits);
    r.decode().map_err(image_error)
}

/// Bytes of decoded texture texels alive now (shared files counted once): what
/// [`crate::limits::MAX_TEXTURE_BYTES`] has left is that limit less this.
pub fn texel_bytes_in_use() -> u64 {
    cache::live_bytes()
}

/// The process-wide table of decoded images, so that a file named by several textures
/// (or by a scene reloaded in the viewer) is decoded once.
mod cache {
    use super::{Image, LoadError};
    use std::collections::HashMap;
    use std::path::{Path, PathBuf};
    use std::sync::{Arc, Mutex, Weak};
    use std::time::SystemTime;

    /// A file as it was when decoded: a rewritten file is a new entry.
    #[derive(Clone, Debug, Hash, PartialEq, Eq)]
    struct Key {
        canonical: PathBuf,
        srgb: bool,
        len: u64,
        modified: Option<SystemTime>,
    }

    /// The texels of one decoded file, held weakly: the entry lives as long as a texture
    /// uses it, so the table never keeps memory alive on its own.
    struct Entry {
        width: u32,
        height: u32,
        pixels: Weak<[[f32; 3]]>,
    }

    static TABLE: Mutex<Option<HashMap<Key, Entry>>> = Mutex::new(None);

    pub(super) fn load(path: &Path, srgb: bool) -> Result<Image, LoadError> {
        let read = |e: crate::limits::ReadError| LoadError::Read(e.to_string());
        let bytes = crate::limits::read_regular_file(path, crate::limits::MAX_IMAGE_FILE_BYTES)
            .map_err(read)?;
        let meta = std::fs::metadata(path).map_err(|e| read(crate::limits::ReadError::Io(e)))?;
        let canonical = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        let key = Key { canonical, srgb, len: meta.len(), modified: meta.modified().ok() };

        // The lock is held through the decode: two threads asking for one file must not
        // both decode it, and the budget must count what the other is about to add.
        let mut guard = TABLE.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        let table = guard.get_or_insert_with(HashMap::new);
        table.retain(|_, e| e.pixels.strong_count() > 0);
        if let Some(e) = table.get(&key)
            && let Some(pixels) = e.pixels.upgrade()
        {
            return Ok(Image { width: e.width, height: e.height, pixels });
        }
        let live = live_in(table);
        let budget = crate::limits::MAX_TEXTURE_BYTES.saturating_sub(live);
        let image = super::decode(&bytes, srgb, budget)?;
        let entry = Entry {
            width: image.width,
            height: image.height,
            pixels: Arc::downgrade(&image.pixels),
        };
        table.insert(key, entry);
        Ok(image)
    }

    fn live_in(table: &HashMap<Key, Entry>) -> u64 {
        table.values().map(|e| e.pixels.upgrade().map_or(0, |p| p.len() as u64 * 12)).sum()
    }

    pub(super) fn live_bytes() -> u64 {
        let guard = TABLE.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        guard.as_ref().map_or(0, live_in)
    }
}

fn image_error(e: ::image::ImageError) -> LoadError {
    match e {
        ::image::ImageError::IoError(io) => LoadError::Read(crate::limits::io_message(&io)),
        other => LoadError::Decode(other.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn img(w: u32, h: u32, f: impl Fn(u32, u32) -> f32) -> Image {
        let px = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| [f(x, y); 3]);
        Image::from_rows_bottom_up(w, h, px.collect()).unwrap()
    }

    #[test]
    fn empty_or_mismatched_images_are_refused() {
        assert!(Image::from_rows_bottom_up(0, 4, vec![]).is_none());
        assert!(Image::from_rows_bottom_up(2, 2, vec![[0.0; 3]; 3]).is_none());
    }

    #[test]
    fn v_zero_is_the_bottom_row_of_the_file() {
        // Rows as a file stores them: top row first. Top = 1, bottom = 0.
        let top_down = vec![[1.0; 3], [1.0; 3], [0.0; 3], [0.0; 3]];
        let i = Image::from_rows_top_down(2, 2, top_down).unwrap();
        assert_eq!(i.nearest(Vec2::new(0.25, 0.1), Wrap::Clamp).x, 0.0);
        assert_eq!(i.nearest(Vec2::new(0.25, 0.9), Wrap::Clamp).x, 1.0);
        // Three rows, odd: the middle row stays.
        let i = Image::from_rows_top_down(1, 3, vec![[2.0; 3], [1.0; 3], [0.0; 3]]).unwrap();
        assert_eq!((i.texel(0, 0).x, i.texel(0, 1).x, i.texel(0, 2).x), (0.0, 1.0, 2.0));
    }

    #[test]
    fn nearest_reads_the_texel_under_uv() {
        // Value = x + 10 y.
        let i = img(4, 2, |x, y| (x + 10 * y) as f32);
        assert_eq!(i.nearest(Vec2::new(0.0, 0.0), Wrap::Clamp).x, 0.0);
        assert_eq!(i.nearest(Vec2::new(0.6, 0.2), Wrap::Clamp).x, 2.0);
        assert_eq!(i.nearest(Vec2::new(0.99, 0.99), Wrap::Clamp).x, 13.0);
    }

    #[test]
    fn clamp_and_repeat_outside_the_unit_square() {
        let i = img(4, 1, |x, _| x as f32);
        // u = -0.25: repeat reads texel 3 (u = 0.75), clamp the first texel.
        assert_eq!(i.nearest(Vec2::new(-0.25, 0.5), Wrap::Repeat).x, 3.0);
        assert_eq!(i.nearest(Vec2::new(-0.25, 0.5), Wrap::Clamp).x, 0.0);
        // u = 1.25: repeat reads texel 1 (u = 0.25), clamp the last.
        assert_eq!(i.nearest(Vec2::new(1.25, 0.5), Wrap::Repeat).x, 1.0);
        assert_eq!(i.nearest(Vec2::new(1.25, 0.5), Wrap::Clamp).x, 3.0);
        // A width that is not a power of two takes the modulo path: same answers.
        let j = img(3, 1, |x, _| x as f32);
        assert_eq!(j.nearest(Vec2::new(-0.25, 0.5), Wrap::Repeat).x, 2.0);
        assert_eq!(j.nearest(Vec2::new(1.25, 0.5), Wrap::Repeat).x, 0.0);
    }

    #[test]
    fn bitmask_repeat_equals_modulo_repeat() {
        for n in [1u32, 2, 4, 8, 256, 1024] {
            for i in -3000i64..3000 {
                assert_eq!(wrap_index(i, n, Wrap::Repeat), i.rem_euclid(i64::from(n)) as usize);
            }
            for i in [i64::MIN, i64::MAX, i64::MIN + 1] {
                assert_eq!(wrap_index(i, n, Wrap::Repeat), i.rem_euclid(i64::from(n)) as usize);
            }
        }
    }

    #[test]
    fn bilinear_weights_on_a_2x2_image() {
        // Texels 0, 1 (bottom row), 2, 3 (top row); centres at 0.25 and 0.75.
        let i = img(2, 2, |x, y| (x + 2 * y) as f32);
        // uv = (0.375, 0.625): fx = 0.25, fy = 0.75 past the bottom-left centre.
        let w = bilinear_weights(0.25, 0.75);
        assert_relative_eq!(w[0], 0.75 * 0.25);
        assert_relative_eq!(w[1], 0.25 * 0.25);
        assert_relative_eq!(w[2], 0.75 * 0.75);
        assert_relative_eq!(w[3], 0.25 * 0.75);
        let expected = w[1] * 1.0 + w[2] * 2.0 + w[3] * 3.0;
        assert_relative_eq!(i.bilinear(Vec2::new(0.375, 0.625), Wrap::Clamp).x, expected);
        assert_relative_eq!(expected, 0.25 + 2.0 * 0.75);
        // At a texel centre, exactly that texel.
        assert_eq!(i.bilinear(Vec2::new(0.75, 0.25), Wrap::Clamp).x, 1.0);
        // Halfway across the repeat seam: the two edge columns averaged.
        assert_relative_eq!(i.bilinear(Vec2::new(0.0, 0.25), Wrap::Repeat).x, 0.5);
        assert_relative_eq!(i.bilinear(Vec2::new(0.0, 0.25), Wrap::Clamp).x, 0.0);
    }

    #[test]
    fn nan_and_huge_uv_do_not_panic() {
        let i = img(3, 5, |x, y| (x * y) as f32);
        for u in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e30, -1e30] {
            for wrap in [Wrap::Repeat, Wrap::Clamp] {
                let _ = i.nearest(Vec2::new(u, u), wrap);
                let _ = i.bilinear(Vec2::new(u, 0.5), wrap);
            }
        }
    }

    #[test]
    fn downsampling_is_an_exact_box_average() {
        let i = img(4, 2, |x, y| (x + 4 * y) as f32);
        let d = i.downsample();
        assert_eq!((d.width(), d.height()), (2, 1));
        assert_relative_eq!(d.texel(0, 0).x, (0.0 + 1.0 + 4.0 + 5.0) / 4.0);
        // Odd sizes: 3 -> 1 averages all three, with nothing dropped.
        let odd = img(3, 3, |x, y| (x + 3 * y) as f32);
        let d = odd.downsample();
        assert_eq!((d.width(), d.height()), (1, 1));
        assert_relative_eq!(d.texel(0, 0).x, 4.0, max_relative = 1e-6);
        // 5 -> 2: the middle texel is shared half and half; the mean is kept.
        let five = img(5, 1, |x, _| x as f32);
        let d = five.downsample();
        assert_relative_eq!(d.texel(0, 0).x, (0.0 + 1.0 + 0.5 * 2.0) / 2.5, max_relative = 1e-6);
        assert_relative_eq!(d.mean().x, five.mean().x, max_relative = 1e-6);
    }

    #[test]
    fn srgb_188_decodes_to_about_one_half() {
        assert_relative_eq!(srgb_to_linear(188.0 / 255.0), 0.5029, max_relative = 1e-3);
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert_relative_eq!(srgb_to_linear(1.0), 1.0, max_relative = 1e-6);
    }
}
