//! Parts: the OpenEXR file one farm task writes, and merging parts back into the image.
//!
//! A part holds the linear radiance of one tile's rows (see [`crate::tiles`]), before
//! exposure, as a `width x rows` RGB 32-bit float image, and these header attributes:
//!
//! | attribute            | type | meaning                                              |
//! |----------------------|------|------------------------------------------------------|
//! | `glint.width`        | int  | width of the whole image                             |
//! | `glint.height`       | int  | height of the whole image                            |
//! | `glint.tile_index`   | int  | I of `--tile I/N`: the array index that wrote it     |
//! | `glint.tile_count`   | int  | N                                                    |
//! | `glint.rows`         | text | the pixel set, `y % N == I, x 0..width` (for people) |
//! | `glint.frame`        | int  | the animation frame, -1 for a still                  |
//! | `glint.scene_hash`   | text | hash of the scene file and every file it reads       |
//! | `glint.settings_hash`| text | hash of `glint.settings`                             |
//! | `glint.settings`     | text | every setting that changes pixels, glint's version   |
//! | `glint.exposure`     | float| stops the merged image is scaled by                  |
//! | `glint.pixels_hash`  | text | hash of the part's pixel bits: catches truncation    |
//!
//! The hashes are 64-bit FNV-1a: they tell parts of different renders apart, which is an
//! accident to catch, not an attack to resist.
//!
//! [`merge`] checks every part before it builds the image, and reports every problem at
//! once with the array indices to rerun, so a farm job is fixed in one resubmission.

use crate::desc::{MAX_FILM_BYTES, RenderDesc, SceneDesc, ShapeDesc, SkyKind, TextureKind};
use crate::film::Film;
use crate::math::Rgb;
use crate::tiles::TileSpec;
use exr::meta::attribute::{AttributeValue, Text};
use exr::prelude::{
    Encoding, Image, Layer, LayerAttributes, ReadChannels, ReadLayers, SpecificChannels, Vec2,
    WritableImage,
};
use std::collections::{BTreeMap, HashMap};
use std::io::Write;
use std::path::{Path, PathBuf};

/// glint's version, part of every settings hash: a newer glint may trace differently.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// 64-bit FNV-1a, fed piece by piece.
#[derive(Clone, Copy, Debug)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    pub fn bytes(&mut self, bytes: &[u8]) -> &mut Self {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
        self
    }

    /// A length, then the bytes: `("ab", "c")` and `("a", "bc")` hash apart.
    pub fn item(&mut self, bytes: &[u8]) -> &mut Self {
        self.bytes(&(bytes.len() as u64).to_le_bytes()).bytes(bytes)
    }

    pub fn finish(&self) -> u64 {
        self.0
    }
}

/// The hash of the scene: the scene file's bytes (`text`) and the bytes of every file it
/// reads (meshes, image textures, the sky image), resolved as [`crate::Scene::build`]
/// resolves them. Editing any of them makes old parts foreign.
///
/// # Errors
/// A referenced file that cannot be read, named; building the scene would fail on it too.
pub fn scene_hash(desc: &SceneDesc, text: &[u8]) -> Result<u64, String> {
    let mut hash = Fnv::default();
    hash.item(text);
    let dir = desc.file.parent().unwrap_or(Path::new(""));
    let mut files: Vec<PathBuf> = Vec::new();
    for object in &desc.objects {
        if let ShapeDesc::Mesh { path, .. } = &object.shape {
            files.push(dir.join(path));
        }
    }
    for texture in &desc.textures {
        if let TextureKind::Image { path, .. } = &texture.kind {
            files.push(dir.join(path));
        }
    }
    if let Some(SkyKind::Image { path, .. }) = desc.sky.as_ref().map(|s| &s.kind) {
        files.push(dir.join(path));
    }
    for file in files {
        let bytes =
            std::fs::read(&file).map_err(|e| format!("cannot read {}: {e}", file.display()))?;
        hash.item(&bytes);
    }
    Ok(hash.finish())
}

/// Every setting that changes the pixels, as one line for people, and its hash. The
/// whole `[render]` table after command-line overrides goes in (its `Debug` form, so a
/// setting added later is covered without touching this), with glint's version and the
/// animation frame.
pub fn settings_text(render: &RenderDesc, frame: Option<u32>) -> (String, u64) {
    let frame = frame.map_or("still".to_string(), |k| format!("frame {k}"));
    let text = format!("glint {VERSION}; {frame}; {render:?}");
    let hash = Fnv::default().item(text.as_bytes()).finish();
    (text, hash)
}

/// Hash of pixel values, bit for bit.
pub fn pixels_hash(pixels: &[Rgb]) -> u64 {
    let mut hash = Fnv::default();
    for p in pixels {
        for c in p.to_array() {
            hash.bytes(&c.to_bits().to_le_bytes());
        }
    }
    hash.finish()
}

/// What a part's header says.
#[derive(Clone, Debug, PartialEq)]
pub struct PartInfo {
    /// Size of the whole image.
    pub width: u32,
    pub height: u32,
    pub tile: TileSpec,
    pub frame: Option<u32>,
    pub scene_hash: u64,
    pub settings_hash: u64,
    pub settings: String,
    pub exposure: f32,
    pub pixels_hash: u64,
}

impl PartInfo {
    /// Rows in this part: its EXR image is `width x rows`.
    pub fn rows(&self) -> u32 {
        self.tile.row_count(self.height)
    }
}

/// A part read back: its header and `width * rows` pixels, row by row.
#[derive(Clone, Debug)]
pub struct Part {
    pub info: PartInfo,
    pub pixels: Vec<Rgb>,
}

/// Why a part could not be written or read. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum PartError {
    #[error("cannot write {}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("cannot write {}: {reason}", path.display())]
    Encode { path: PathBuf, reason: String },
    /// The file is unreadable, cut short or corrupt, or not a glint part. `tile` is the
    /// tile its header names, when the header itself could be read.
    #[error("{}: {reason}", path.display())]
    Invalid { path: PathBuf, tile: Option<TileSpec>, reason: String },
}

/// Encodes a `width x height` RGB 32-bit float OpenEXR image, pixel `i` (row-major from
/// the top) being `pixel(i)`, with RLE compression in 64x64 tiles (what `image` wrote).
///
/// The chunks are compressed in parallel; with the line order `Increasing` the writer
/// puts them in order, where `Unspecified` (`image`'s choice) writes them as they finish,
/// so one image gave different bytes from run to run once it had more than one chunk.
pub fn write_exr_rgb(
    out: impl Write + std::io::Seek,
    width: usize,
    height: usize,
    pixel: impl Fn(usize) -> Rgb + Sync,
) -> Result<(), String> {
    let channels = SpecificChannels::rgb(|pos: Vec2<usize>| {
        let p = pixel(pos.y() * width + pos.x());
        (p.x, p.y, p.z)
    });
    let encoding = Encoding {
        line_order: exr::meta::attribute::LineOrder::Increasing,
        ..Encoding::FAST_LOSSLESS
    };
    let layer = Layer::new((width, height), LayerAttributes::default(), encoding, channels);
    Image::from_layer(layer)
        .write()
        .to_buffered(out)
        .map_err(|e| format!("cannot encode OpenEXR: {e}"))
}

/// Writes a part atomically ([`crate::output::write_atomic`]): to `.NAME.tmp-HOST-PID-N` beside `path`, synced, then
/// renamed over `path`. Tasks on different nodes of a shared file system never share a
/// temporary name (the host is in it), and a reader never sees half a part.
///
/// `pixels` are the rows of `info.tile`, `info.width` each; `info.pixels_hash` is
/// computed here.
pub fn write_part(path: &Path, info: &PartInfo, pixels: &[Rgb]) -> Result<(), PartError> {
    let rows = info.rows() as usize;
    let width = info.width as usize;
    let invalid = |reason: String| PartError::Encode { path: path.to_path_buf(), reason };
    if pixels.len() != rows * width || rows == 0 {
        return Err(invalid(format!(
            "tile {} of a {}x{} image has {rows} rows of {width}, but {} pixels were given",
            info.tile,
            info.width,
            info.height,
            pixels.len()
        )));
    }
    let mut attributes: HashMap<Text, AttributeValue> = HashMap::new();
    let text = |s: &str| {
        Text::new_or_none(s).map(AttributeValue::Text).ok_or_else(|| invalid(format!("{s:?}")))
    };
    let int = |n: i64| i32::try_from(n).map(AttributeValue::I32).unwrap_or(AttributeValue::I32(-1));
    let hex = |h: u64| format!("{h:016x}");
    let entries = [
        ("glint.width", int(i64::from(info.width))),
        ("glint.height", int(i64::from(info.height))),
        ("glint.tile_index", int(i64::from(info.tile.index))),
        ("glint.tile_count", int(i64::from(info.tile.count))),
        (
            "glint.rows",
            text(&format!("y % {} == {}, x 0..{}", info.tile.count, info.tile.index, width))?,
        ),
        ("glint.frame", int(info.frame.map_or(-1, i64::from))),
        ("glint.scene_hash", text(&hex(info.scene_hash))?),
        ("glint.settings_hash", text(&hex(info.settings_hash))?),
        ("glint.settings", text(&info.settings)?),
        ("glint.exposure", AttributeValue::F32(info.exposure)),
        ("glint.pixels_hash", text(&hex(pixels_hash(pixels)))?),
    ];
    for (name, value) in entries {
        attributes.insert(Text::from(name), value);
    }
    let channels = SpecificChannels::rgb(|pos: Vec2<usize>| {
        let p = pixels[pos.y() * width + pos.x()];
        (p.x, p.y, p.z)
    });
    let layer = Layer::new(
        (width, rows),
        LayerAttributes::named("glint part"),
        Encoding::SMALL_LOSSLESS,
        channels,
    );
    let mut image = Image::from_layer(layer);
    image.attributes.other = attributes;

    // Through the one atomic writer of `output`: a temporary name with the host in it,
    // fsync, rename, and the temporary file listed for the SIGINT/SIGTERM handler, so a
    // task the scheduler kills mid-write leaves nothing behind.
    crate::output::write_atomic(path, |out| {
        image.write().to_buffered(&mut *out).map_err(|e| crate::output::OutputError::Invalid {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        out.flush()
            .map_err(|source| crate::output::OutputError::Io { path: path.to_path_buf(), source })
    })
    .map_err(|e| match e {
        crate::output::OutputError::Io { path, source } => PartError::Io { path, source },
        other => PartError::Encode { path: path.to_path_buf(), reason: other.to_string() },
    })
}

/// Reads a part and checks it: the header must be glint's and consistent, and the pixels
/// must be all there and hash to `glint.pixels_hash`.
pub fn read_part(path: &Path) -> Result<Part, PartError> {
    let info = read_info(path)?;
    let invalid = |reason: String| PartError::Invalid {
        path: path.to_path_buf(),
        tile: Some(info.tile),
        reason,
    };
    let width = info.width as usize;
    let rows = info.rows() as usize;
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .rgb_channels(
            |size, _| vec![Rgb::ZERO; size.width() * size.height()],
            move |pixels: &mut Vec<Rgb>, pos: Vec2<usize>, (r, g, b): (f32, f32, f32)| {
                pixels[pos.y() * width + pos.x()] = Rgb::new(r, g, b);
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| invalid(format!("truncated or corrupt pixel data: {e}")))?;
    let pixels = image.layer_data.channel_data.pixels;
    if pixels.len() != width * rows || pixels_hash(&pixels) != info.pixels_hash {
        return Err(invalid(
            "truncated or corrupt: its pixels do not match the hash in its header".to_string(),
        ));
    }
    Ok(Part { info, pixels })
}

/// Reads only the header: cheap, and it bounds what reading the pixels may allocate.
pub fn read_info(path: &Path) -> Result<PartInfo, PartError> {
    let invalid = |tile: Option<TileSpec>, reason: String| PartError::Invalid {
        path: path.to_path_buf(),
        tile,
        reason,
    };
    let meta = exr::meta::MetaData::read_from_file(path, false)
        .map_err(|e| invalid(None, format!("not a readable OpenEXR file: {e}")))?;
    let [header] = meta.headers.as_slice() else {
        return Err(invalid(None, "not a glint part: it must have exactly one layer".into()));
    };
    // Which of the two maps a reader files header attributes under is the exr crate's
    // business; glint's names cannot clash with the standard ones, so look in both.
    let get = |name: &str| {
        let name = Text::from(name);
        header.shared_attributes.other.get(&name).or_else(|| header.own_attributes.other.get(&name))
    };
    let not_part = |what: &str| invalid(None, format!("not a glint part: {what}"));
    let int = |name: &str| match get(name) {
        Some(AttributeValue::I32(n)) => Ok(*n),
        _ => Err(not_part(&format!("no integer attribute {name}"))),
    };
    let uint = |name: &str| {
        u32::try_from(int(name)?).map_err(|_| not_part(&format!("{name} is negative")))
    };
    let text = |name: &str| match get(name) {
        Some(AttributeValue::Text(t)) => Ok(t.to_string()),
        _ => Err(not_part(&format!("no text attribute {name}"))),
    };
    let hash = |name: &str| {
        u64::from_str_radix(&text(name)?, 16).map_err(|_| not_part(&format!("{name} is not hex")))
    };
    let (width, height) = (uint("glint.width")?, uint("glint.height")?);
    let (index, count) = (uint("glint.tile_index")?, uint("glint.tile_count")?);
    if width == 0 || height == 0 || u64::from(width) * u64::from(height) * 12 > MAX_FILM_BYTES {
        return Err(not_part(&format!("an image of {width}x{height} is out of range")));
    }
    if count == 0 || index >= count || count > height {
        return Err(not_part(&format!("tile {index}/{count} of {height} rows is out of range")));
    }
    let tile = TileSpec { index, count };
    let frame = match int("glint.frame")? {
        -1 => None,
        k => Some(u32::try_from(k).map_err(|_| not_part("glint.frame is negative"))?),
    };
    let exposure = match get("glint.exposure") {
        Some(AttributeValue::F32(x)) if x.is_finite() => *x,
        _ => return Err(not_part("no finite float attribute glint.exposure")),
    };
    let info = PartInfo {
        width,
        height,
        tile,
        frame,
        scene_hash: hash("glint.scene_hash")?,
        settings_hash: hash("glint.settings_hash")?,
        settings: text("glint.settings")?,
        exposure,
        pixels_hash: hash("glint.pixels_hash")?,
    };
    let size = header.layer_size;
    if (size.x(), size.y()) != (width as usize, info.rows() as usize) {
        return Err(invalid(
            Some(tile),
            format!(
                "its image is {}x{}, but tile {tile} of a {width}x{height} image is {width}x{}",
                size.x(),
                size.y(),
                info.rows()
            ),
        ));
    }
    Ok(info)
}

/// The image put back together from its parts, and the exposure to write it with.
#[derive(Clone, Debug)]
pub struct Merged {
    pub film: Film,
    pub exposure: f32,
    /// The header every part shares (its tile and pixel hash are the first part's).
    pub info: PartInfo,
}

/// Why parts could not be merged: every problem found, and the array indices to rerun.
#[derive(Debug, Clone, PartialEq)]
pub struct MergeError {
    pub problems: Vec<String>,
    /// Sorted, without repeats.
    pub rerun: Vec<u32>,
}

impl std::fmt::Display for MergeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.problems.len();
        write!(
            f,
            "cannot merge, nothing was written ({n} problem{}):",
            if n == 1 { "" } else { "s" }
        )?;
        for p in &self.problems {
            write!(f, "\n  {p}")?;
        }
        if !self.rerun.is_empty() {
            let list: Vec<String> = self.rerun.iter().map(u32::to_string).collect();
            write!(
                f,
                "\nrerun array indices {} (sbatch --array={} ...)",
                list.join(","),
                list.join(",")
            )?;
        }
        Ok(())
    }
}

impl std::error::Error for MergeError {}

/// What makes parts belong to one image.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Identity {
    scene_hash: u64,
    settings_hash: u64,
    width: u32,
    height: u32,
    count: u32,
    frame: Option<u32>,
}

impl Identity {
    fn of(info: &PartInfo) -> Identity {
        Identity {
            scene_hash: info.scene_hash,
            settings_hash: info.settings_hash,
            width: info.width,
            height: info.height,
            count: info.tile.count,
            frame: info.frame,
        }
    }
}

/// Merges parts into the whole image. Every part must be a readable glint part of the
/// same scene, settings, size, frame and tile count, and the parts must hold each tile
/// exactly once. The image most parts belong to is the reference; a part of any other
/// is foreign.
pub fn merge(paths: &[PathBuf]) -> Result<Merged, MergeError> {
    let mut problems = Vec::new();
    let mut rerun = Vec::new();
    if paths.is_empty() {
        return Err(MergeError { problems: vec!["no parts were given".into()], rerun });
    }
    // Headers first: the vote on which image this is costs no pixel reads.
    let mut infos: Vec<(&PathBuf, PartInfo)> = Vec::new();
    for path in paths {
        match read_info(path) {
            Ok(info) => infos.push((path, info)),
            Err(e) => problems.push(describe(&e, &mut rerun)),
        }
    }
    let mut votes: BTreeMap<Identity, usize> = BTreeMap::new();
    for (_, info) in &infos {
        *votes.entry(Identity::of(info)).or_default() += 1;
    }
    // Most parts win; on a tie, the image of the first part given.
    let reference = infos.iter().map(|(_, i)| Identity::of(i)).max_by_key(|id| {
        let first = infos.iter().position(|(_, i)| Identity::of(i) == *id).unwrap_or(0);
        (votes[id], std::cmp::Reverse(first))
    });
    let Some(reference) = reference else {
        return Err(MergeError { problems, rerun });
    };
    let reference_info =
        infos.iter().find(|(_, i)| Identity::of(i) == reference).map(|(_, i)| i.clone());
    let Some(reference_info) = reference_info else {
        return Err(MergeError { problems, rerun });
    };

    let mut by_tile: HashMap<u32, Vec<&PathBuf>> = HashMap::new();
    for (path, info) in &infos {
        if Identity::of(info) == reference {
            by_tile.entry(info.tile.index).or_default().push(path);
        } else {
            let why = foreign_reason(info, &reference_info);
            problems.push(format!(
                "{}: foreign part ({why}); it was written by array index {}",
                path.display(),
                info.tile.index
            ));
            if info.tile.index < reference.count {
                rerun.push(info.tile.index);
            }
        }
    }
    let count = reference.count;
    for index in 0..count {
        match by_tile.get(&index).map(Vec::as_slice) {
            None | Some([]) => {
                problems
                    .push(format!("tile {index}/{count} is missing: rerun array index {index}"));
                rerun.push(index);
            }
            Some([_]) => {}
            Some(several) => {
                let names: Vec<String> = several.iter().map(|p| p.display().to_string()).collect();
                problems.push(format!(
                    "tile {index}/{count} is given {} times: {}; give one (all come from \
                     array index {index})",
                    several.len(),
                    names.join(", ")
                ));
            }
        }
    }
    if !problems.is_empty() {
        rerun.sort_unstable();
        rerun.dedup();
        return Err(MergeError { problems, rerun });
    }

    let (width, height) = (reference.width, reference.height);
    let mut film = Film::new(width, height);
    for index in 0..count {
        let path = by_tile[&index][0];
        match read_part(path) {
            Ok(part) => {
                let rows = part.info.tile.rows(height);
                for (row, y) in part.pixels.chunks_exact(width as usize).zip(rows) {
                    let start = y as usize * width as usize;
                    film.pixels[start..start + width as usize].copy_from_slice(row);
                }
            }
            Err(e) => problems.push(describe(&e, &mut rerun)),
        }
    }
    if !problems.is_empty() {
        rerun.sort_unstable();
        rerun.dedup();
        return Err(MergeError { problems, rerun });
    }
    Ok(Merged { film, exposure: reference_info.exposure, info: reference_info })
}

/// A part that could not be read, as one problem line; its tile, when known, is rerun.
fn describe(e: &PartError, rerun: &mut Vec<u32>) -> String {
    match e {
        PartError::Invalid { tile: Some(tile), .. } => {
            rerun.push(tile.index);
            format!("{e}; rerun array index {}", tile.index)
        }
        _ => format!(
            "{e}; the tile it should hold is reported missing below, if no other part has it"
        ),
    }
}

/// Why `info` does not belong with `reference`, in words.
fn foreign_reason(info: &PartInfo, reference: &PartInfo) -> String {
    let mut why = String::new();
    let mut add = |s: String| {
        if !why.is_empty() {
            why += "; ";
        }
        why += &s;
    };
    if info.scene_hash != reference.scene_hash {
        add(format!(
            "a different scene file: hash {:016x}, the others {:016x}",
            info.scene_hash, reference.scene_hash
        ));
    }
    if info.settings != reference.settings {
        add(format!("settings '{}', the others '{}'", info.settings, reference.settings));
    } else if info.settings_hash != reference.settings_hash {
        add("a different settings hash".to_string());
    }
    if (info.width, info.height) != (reference.width, reference.height) {
        add(format!(
            "a {}x{} image, the others {}x{}",
            info.width, info.height, reference.width, reference.height
        ));
    }
    if info.tile.count != reference.tile.count {
        add(format!("{} tiles, the others {}", info.tile.count, reference.tile.count));
    }
    if info.frame != reference.frame {
        add(format!("frame {:?}, the others {:?}", info.frame, reference.frame));
    }
    why
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::test_dir::TestDir;

    /// Pixel (x, y) of the 5x7 test image: distinct, exact in f32, some negative and
    /// huge, so a misplaced or rounded value shows.
    fn value(x: u32, y: u32) -> Rgb {
        Rgb::new(x as f32 + 0.25, y as f32 * -3.0, ((x * 7 + y) as f32).exp2())
    }

    fn info(tile: TileSpec) -> PartInfo {
        PartInfo {
            width: 5,
            height: 7,
            tile,
            frame: None,
            scene_hash: 0x1234,
            settings_hash: 0x5678,
            settings: "glint test; still; samples 1".into(),
            exposure: 0.5,
            pixels_hash: 0,
        }
    }

    /// Writes tile `index` of `count` of the test image as `tile_{index}.exr`.
    fn write_tile(dir: &TestDir, index: u32, count: u32, edit: impl Fn(&mut PartInfo)) -> PathBuf {
        let tile = TileSpec { index, count };
        let mut info = info(tile);
        edit(&mut info);
        let pixels: Vec<Rgb> =
            tile.rows(7).flat_map(|y| (0..5).map(move |x| value(x, y))).collect();
        let path = dir.path(&format!("tile_{index}.exr"));
        write_part(&path, &info, &pixels).unwrap();
        path
    }

    #[test]
    fn exr_images_of_many_chunks_are_written_the_same_every_time() {
        // 300x200 is 5x4 tiles of 64x64, compressed in parallel.
        let dir = TestDir::new("deterministic");
        let (w, h) = (300u32, 200u32);
        let pixels: Vec<Rgb> = (0..w * h)
            .map(|i| Rgb::new((i % 7) as f32, (i % 13) as f32 * 0.5, (i / w) as f32))
            .collect();
        let film = Film { width: w, height: h, pixels };
        let first = dir.path("a.exr");
        crate::output::write_image(&first, &film, 0.0).unwrap();
        let bytes = std::fs::read(&first).unwrap();
        for _ in 0..4 {
            let again = dir.path("b.exr");
            crate::output::write_image(&again, &film, 0.0).unwrap();
            assert!(std::fs::read(&again).unwrap() == bytes, "the same film gave other bytes");
        }
        let read = image::open(&first).unwrap().to_rgb32f();
        let want: Vec<f32> = film.pixels.iter().flat_map(|p| p.to_array()).collect();
        assert_eq!(read.as_raw(), &want);
    }

    #[test]
    fn fnv_known_values() {
        // The published FNV-1a 64 test vectors.
        assert_eq!(Fnv::default().finish(), 0xcbf2_9ce4_8422_2325);
        assert_eq!(Fnv::default().bytes(b"a").finish(), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(Fnv::default().bytes(b"foobar").finish(), 0x8594_4171_f739_67e8);
        let (a, b) = (
            Fnv::default().item(b"ab").item(b"c").finish(),
            Fnv::default().item(b"a").item(b"bc").finish(),
        );
        assert_ne!(a, b);
    }

    #[test]
    fn settings_text_names_what_changes_pixels() {
        let render = RenderDesc { samples: 9, seed: 4, ..RenderDesc::default() };
        let (text, hash) = settings_text(&render, Some(3));
        assert!(text.contains(VERSION) && text.contains("frame 3"), "{text}");
        assert!(text.contains("samples: 9") && text.contains("seed: 4"), "{text}");
        let (_, other) = settings_text(&RenderDesc { samples: 10, ..render.clone() }, Some(3));
        assert_ne!(hash, other);
        assert_ne!(hash, settings_text(&render, None).1);
        assert_ne!(hash, settings_text(&RenderDesc { exposure: 1.0, ..render }, Some(3)).1);
    }

    #[test]
    fn a_part_reads_back_as_written() {
        let dir = TestDir::new("roundtrip");
        let path = write_tile(&dir, 1, 3, |_| {});
        let part = read_part(&path).unwrap();
        let tile = TileSpec { index: 1, count: 3 };
        let want = PartInfo { pixels_hash: part.info.pixels_hash, ..info(tile) };
        assert_eq!(part.info, want);
        // Rows 1 and 4 of 7.
        let expected: Vec<Rgb> =
            [1, 4].iter().flat_map(|&y| (0..5).map(move |x| value(x, y))).collect();
        assert_eq!(part.pixels, expected);
        assert_eq!(dir.entries(), ["tile_1.exr"], "no temporary file is left");
    }

    #[test]
    fn merge_puts_every_pixel_back() {
        let dir = TestDir::new("merge");
        let paths: Vec<PathBuf> =
            [2, 0, 1].iter().map(|&i| write_tile(&dir, i, 3, |_| {})).collect();
        let merged = merge(&paths).unwrap();
        assert_eq!((merged.film.width, merged.film.height, merged.exposure), (5, 7, 0.5));
        for y in 0..7 {
            for x in 0..5 {
                assert_eq!(merged.film.pixel(x, y), value(x, y), "pixel {x},{y}");
            }
        }
    }

    #[test]
    fn missing_and_duplicated_tiles_are_named() {
        let dir = TestDir::new("missing");
        let a = write_tile(&dir, 0, 4, |_| {});
        let b = write_tile(&dir, 2, 4, |_| {});
        let err = merge(&[a.clone(), b.clone(), a.clone()]).unwrap_err();
        assert_eq!(err.rerun, [1, 3]);
        let text = err.to_string();
        assert!(text.contains("tile 1/4 is missing: rerun array index 1"), "{text}");
        assert!(text.contains("tile 3/4 is missing"), "{text}");
        assert!(text.contains("tile 0/4 is given 2 times"), "{text}");
        assert!(text.contains("--array=1,3"), "{text}");
    }

    #[test]
    fn foreign_parts_are_named_with_what_differs() {
        let dir = TestDir::new("foreign");
        let mut paths: Vec<PathBuf> = (0..3).map(|i| write_tile(&dir, i, 3, |_| {})).collect();
        std::fs::remove_file(&paths[1]).unwrap();
        paths[1] = write_tile(&dir, 1, 3, |i| {
            i.settings = "glint test; still; samples 2".into();
            i.settings_hash = 0x9999;
        });
        let err = merge(&paths).unwrap_err();
        assert_eq!(err.rerun, [1]);
        let text = err.to_string();
        assert!(text.contains("tile_1.exr: foreign part"), "{text}");
        assert!(text.contains("samples 2") && text.contains("array index 1"), "{text}");

        // Another scene file: the scene hash differs, the settings agree.
        paths[1] = write_tile(&dir, 1, 3, |i| i.scene_hash = 0x4321);
        let text = merge(&paths).unwrap_err().to_string();
        assert!(text.contains("a different scene file"), "{text}");
    }

    #[test]
    fn truncated_and_corrupt_parts_are_refused() {
        let dir = TestDir::new("truncated");
        let paths: Vec<PathBuf> = (0..2).map(|i| write_tile(&dir, i, 2, |_| {})).collect();
        let bytes = std::fs::read(&paths[1]).unwrap();
        std::fs::write(&paths[1], &bytes[..bytes.len() - 20]).unwrap();
        let err = merge(&paths).unwrap_err();
        assert_eq!(err.rerun, [1], "{err}");
        assert!(err.to_string().contains("tile_1.exr"), "{err}");

        // Cut inside the header: the tile is unknown, so it is reported missing.
        std::fs::write(&paths[1], &bytes[..40]).unwrap();
        let err = merge(&paths).unwrap_err();
        assert_eq!(err.rerun, [1], "{err}");
        assert!(err.to_string().contains("tile 1/2 is missing"), "{err}");

        // A plain EXR that glint did not write as a part.
        let plain = dir.path("plain.exr");
        let film = Film { width: 5, height: 7, pixels: vec![Rgb::ONE; 35] };
        crate::output::write_image(&plain, &film, 0.0).unwrap();
        let err = read_part(&plain).unwrap_err().to_string();
        assert!(err.contains("plain.exr") && err.contains("not a glint part"), "{err}");

        // Not an EXR at all.
        std::fs::write(&plain, b"hello").unwrap();
        assert!(read_part(&plain).is_err());
        assert!(merge(&[]).is_err());
    }
}
