//! Wavefront OBJ, read line by line in file order: what a `"mesh"` object and
//! `glint bench` load.
//!
//! ```text
//! v 0 0 0          # positions (a fourth number, w, and trailing colours are ignored)
//! vt 0.5 1         # texture coordinates (u, v)
//! vn 0 0 1         # vertex normals
//! f 1/1/1 2/2/1 3/3/1 4/4/1   # corners i, i/t, i//n or i/t/n; negative counts back
//! ```
//!
//! A polygon of corners `c0..c(n-1)` is fanned into the triangles `(c0, ck, ck+1)`,
//! `k = 1..n-2`, and triangles keep the order of the file over all objects and groups (the
//! mesh benchmark's primitive ids depend on both). `mtllib` and `usemtl` are recorded for
//! [`crate::obj_mtl`]; other records (`o`, `g`, `s`, `l`, `p`, ...) are skipped. A problem is an [`ObjError`] with the
//! 1-based line: a malformed number, a non-finite coordinate, an index of 0 or one that
//! refers to a vertex not yet read, a face of fewer than 3 corners.
//!
//! An own reader rather than `tobj`: it keeps the file order and fan of the benchmark
//! exactly, and it can say which line is wrong.

use crate::limits::{MAX_COORD, MAX_MESH_TRIANGLES, ReadError};
use crate::math::Vec3;
use glam::Vec2;
use std::fmt;
use std::path::{Path, PathBuf};

/// "No texture coordinate" or "no normal" in a [`Corner`].
pub const NONE: u32 = u32::MAX;

/// One corner of a triangle: indices (0-based) into the positions, texture coordinates
/// and normals of an [`ObjMesh`]; `t` and `n` are [`NONE`] where the face gave none.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Corner {
    pub v: u32,
    pub t: u32,
    pub n: u32,
}

/// The geometry of one OBJ file, triangles in file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjMesh {
    pub positions: Vec<Vec3>,
    pub uvs: Vec<Vec2>,
    pub normals: Vec<Vec3>,
    pub triangles: Vec<[Corner; 3]>,
    /// `mtllib` records: the file names as written and their line (see [`crate::obj_mtl`]).
    pub mtllibs: Vec<(String, u32)>,
    /// `usemtl` records: the first triangle they apply to, the material name, the line.
    pub usemtl: Vec<(usize, String, u32)>,
}

/// What [`parse`] reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Records {
    /// `v`, `vt`, `vn` and `f` with all its indices.
    #[default]
    All,
    /// Only `v` and `f`, and of each face corner only its vertex index: what the mesh
    /// benchmark counts (`vt` and `vn` records and indices are not even checked).
    PositionsOnly,
}

/// A problem at one line of an OBJ text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ObjError {
    /// 1-based.
    pub line: u32,
    pub message: String,
}

impl fmt::Display for ObjError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

impl std::error::Error for ObjError {}

/// Parses OBJ text. A leading byte-order mark is not part of the first record.
pub fn parse(text: &str, records: Records) -> Result<ObjMesh, ObjError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut mesh = ObjMesh::default();
    let mut corners: Vec<Corner> = Vec::new();
    for (index, raw) in text.lines().enumerate() {
        let line = u32::try_from(index + 1).unwrap_or(u32::MAX);
        let err = |message: String| ObjError { line, message };
        let content = raw.split('#').next().unwrap_or("");
        let mut tokens = content.split_whitespace();
        let Some(keyword) = tokens.next() else { continue };
        match (keyword, records) {
            ("v", _) => {
                let [x, y, z] = numbers::<3>(&mut tokens, "v", 3).map_err(err)?;
                if let Some(far) = [x, y, z].into_iter().find(|c| f64::from(c.abs()) > MAX_COORD) {
                    return Err(err(format!(
                        "v: {far:e} is beyond {MAX_COORD:e}, the largest coordinate the \
                         renderer's f32 ray tests can represent"
                    )));
                }
                mesh.positions.push(Vec3::new(x, y, z));
            }
            ("vt", Records::All) => {
                let mut uv = [0.0f32; 2];
                let first = numbers::<1>(&mut tokens, "vt", 1).map_err(err)?;
                uv[0] = first[0];
                if let Some(tok) = tokens.next() {
                    uv[1] = number(tok, "vt").map_err(err)?;
                }
                mesh.uvs.push(Vec2::from(uv));
            }
            ("vn", Records::All) => {
                let [x, y, z] = numbers::<3>(&mut tokens, "vn", 3).map_err(err)?;
                mesh.normals.push(Vec3::new(x, y, z));
            }
            ("f", _) => {
                corners.clear();
                for tok in tokens {
                    corners.push(corner(tok, &mesh, records).map_err(err)?);
                    // One line of a huge polygon is refused before it holds more corners
                    // than the triangle limit could use.
                    if mesh.triangles.len() + corners.len() > MAX_MESH_TRIANGLES + 2 {
                        return Err(err(format!(
                            "f: more than {MAX_MESH_TRIANGLES} triangles, the most one mesh \
                             may have"
                        )));
                    }
                }
                if corners.len() < 3 {
                    return Err(err(format!(
                        "f needs at least 3 corners, this one has {}",
                        corners.len()
                    )));
                }
                for k in 1..corners.len() - 1 {
                    mesh.triangles.push([corners[0], corners[k], corners[k + 1]]);
                }
            }
            // Issue 10's hook for MTL materials: what to use is decided in `obj_mtl`.
            ("mtllib", Records::All) => {
                let name = content.trim_start().strip_prefix("mtllib").unwrap_or("").trim();
                if name.is_empty() {
                    return Err(err("mtllib needs a file name".into()));
                }
                mesh.mtllibs.push((name.to_string(), line));
            }
            ("usemtl", Records::All) => {
                let name = content.trim_start().strip_prefix("usemtl").unwrap_or("").trim();
                mesh.usemtl.push((mesh.triangles.len(), name.to_string(), line));
            }
            _ => {}
        }
    }
    Ok(mesh)
}

/// Why [`read_file`] could not give a mesh. `Display` starts with the file.
#[derive(Debug)]
pub enum ObjFileError {
    /// Not a readable regular file within [`crate::limits::MAX_MESH_FILE_BYTES`].
    Read(PathBuf, ReadError),
    /// A bad record.
    Obj(PathBuf, ObjError),
    /// No triangles: an empty file, or not an OBJ at all (an image, random bytes).
    Empty(PathBuf),
}

impl fmt::Display for ObjFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ObjFileError::Read(p, e) => write!(f, "cannot read {}: {e}", p.display()),
            ObjFileError::Obj(p, e) => write!(f, "{}:{}: {}", p.display(), e.line, e.message),
            ObjFileError::Empty(p) => write!(
                f,
                "{}: no triangles (no f records): empty, or not a Wavefront OBJ file",
                p.display()
            ),
        }
    }
}

impl std::error::Error for ObjFileError {}

/// Reads and parses the OBJ file at `path` (a regular file only, with a size limit; see
/// [`crate::limits::read_regular_file`]). A file without triangles is an error: nothing
/// would render, and a mesh path naming the wrong file should not pass in silence.
pub fn read_file(path: &Path, records: Records) -> Result<ObjMesh, ObjFileError> {
    let bytes = crate::limits::read_regular_file(path, crate::limits::MAX_MESH_FILE_BYTES)
        .map_err(|e| ObjFileError::Read(path.to_path_buf(), e))?;
    // OBJ is ASCII; a stray Latin-1 byte in a comment or a name should not refuse a mesh.
    let text = String::from_utf8_lossy(&bytes);
    let mesh = parse(&text, records).map_err(|e| ObjFileError::Obj(path.to_path_buf(), e))?;
    if mesh.triangles.is_empty() {
        return Err(ObjFileError::Empty(path.to_path_buf()));
    }
    Ok(mesh)
}

/// A finite `f32`.
fn number(tok: &str, what: &str) -> Result<f32, String> {
    match tok.parse::<f32>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(format!("{what}: {tok:?} is not a finite number")),
        Err(_) => Err(format!("{what}: {tok:?} is not a number")),
    }
}

/// The first `N` numbers of a record that needs at least `need` of them; more are
/// allowed (a `w`, vertex colours).
fn numbers<'t, const N: usize>(
    tokens: &mut impl Iterator<Item = &'t str>,
    what: &str,
    need: usize,
) -> Result<[f32; N], String> {
    let mut out = [0.0f32; N];
    for (i, slot) in out.iter_mut().enumerate() {
        let Some(tok) = tokens.next() else {
            return Err(format!("{what} needs {need} numbers, this one has {i}"));
        };
        *slot = number(tok, what)?;
    }
    Ok(out)
}

/// One face corner, `i`, `i/t`, `i//n` or `i/t/n`.
fn corner(tok: &str, mesh: &ObjMesh, records: Records) -> Result<Corner, String> {
    let mut parts = tok.split('/');
    let v = index(parts.next().unwrap_or(""), mesh.positions.len(), "vertex")?;
    if records == Records::PositionsOnly {
        return Ok(Corner { v, t: NONE, n: NONE });
    }
    let t = match parts.next() {
        None | Some("") => NONE,
        Some(s) => index(s, mesh.uvs.len(), "texture coordinate")?,
    };
    let n = match parts.next() {
        None | Some("") => NONE,
        Some(s) => index(s, mesh.normals.len(), "normal")?,
    };
    if parts.next().is_some() {
        return Err(format!("f: corner {tok:?} has more than 3 indices"));
    }
    Ok(Corner { v, t, n })
}

/// A 1-based (or negative, counting back from the last of `count` read so far) index,
/// returned 0-based.
fn index(tok: &str, count: usize, what: &str) -> Result<u32, String> {
    let out_of_range = || format!("f: {what} index {tok} is out of range ({count} read so far)");
    let i: i64 = match tok.parse() {
        Ok(i) => i,
        Err(_) => {
            let digits = tok.strip_prefix('-').unwrap_or(tok);
            return Err(if !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) {
                out_of_range()
            } else {
                format!("f: {what} index {tok:?} is not an integer")
            });
        }
    };
    let count = count as i64;
    let resolved = match i {
        0 => return Err(format!("f: {what} index 0 is not allowed (indices start at 1)")),
        i if i > 0 => i - 1,
        i => count + i,
    };
    if resolved < 0 || resolved >= count {
        return Err(out_of_range());
    }
    u32::try_from(resolved).map_err(|_| out_of_range())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(v: u32, t: u32, n: u32) -> Corner {
        Corner { v, t, n }
    }

    #[test]
    fn polygons_are_fanned_in_file_order_with_every_corner_form() {
        let text = "# a comment\nv 0 0 0\nv 1 0 0\nv 1 1 0 1.0\nv 0 1 0 0.5 0.5 0.5\n\
                    vt 0 0\nvt 1\nvn 0 0 1\no first\ng part\ns 1\nusemtl red\n\
                    f 1/1/1 2/2/1 3//1 4/1\nf -4 -3 -2 # inline comment\nf 1 3 4\n";
        let m = parse(text, Records::All).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.uvs, [Vec2::ZERO, Vec2::new(1.0, 0.0)]);
        assert_eq!(m.normals, [Vec3::Z]);
        assert_eq!(
            m.triangles,
            [
                [c(0, 0, 0), c(1, 1, 0), c(2, NONE, 0)],
                [c(0, 0, 0), c(2, NONE, 0), c(3, 0, NONE)],
                [c(0, NONE, NONE), c(1, NONE, NONE), c(2, NONE, NONE)],
                [c(0, NONE, NONE), c(2, NONE, NONE), c(3, NONE, NONE)],
            ]
        );
    }

    #[test]
    fn positions_only_ignores_texture_and_normal_records_and_indices() {
        let m =
            parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn x\nf 1/9/9 2/9/9 3/9/9\n", Records::PositionsOnly)
                .unwrap();
        assert_eq!(m.triangles, [[c(0, NONE, NONE), c(1, NONE, NONE), c(2, NONE, NONE)]]);
    }

    #[test]
    fn bad_lines_are_named() {
        let cases = [
            ("v 0 0\n", "line 1: v needs 3 numbers, this one has 2"),
            ("v 0 0 x\n", "line 1: v: \"x\" is not a number"),
            ("v 0 0 nan\n", "line 1: v: \"nan\" is not a finite number"),
            ("v 0 0 1e39\n", "line 1: v: \"1e39\" is not a finite number"),
            ("v 0 0 0\n\nf 1 1\n", "line 3: f needs at least 3 corners, this one has 2"),
            ("v 0 0 0\nf 1 2 1\n", "line 2: f: vertex index 2 is out of range (1 read so far)"),
            ("v 0 0 0\nf 1 -2 1\n", "line 2: f: vertex index -2 is out of range (1 read so far)"),
            ("v 0 0 0\nf 0 1 1\n", "line 2: f: vertex index 0 is not allowed (indices start at 1)"),
            (
                "v 0 0 0\nf 1 1 99999999999999999999999\n",
                "line 2: f: vertex index 99999999999999999999999 is out of range (1 read so far)",
            ),
            ("v 0 0 0\nf 1 1 a\n", "line 2: f: vertex index \"a\" is not an integer"),
            (
                "v 0 0 0\nf 1/1 1 1\n",
                "line 2: f: texture coordinate index 1 is out of range (0 read so far)",
            ),
            ("v 0 0 0\nf 1//1 1 1\n", "line 2: f: normal index 1 is out of range (0 read so far)"),
            ("v 0 0 0\nf 1/// 1 1\n", "line 2: f: corner \"1///\" has more than 3 indices"),
        ];
        for (text, expected) in cases {
            assert_eq!(parse(text, Records::All).unwrap_err().to_string(), expected, "{text:?}");
        }
    }

    #[test]
    fn no_input_panics() {
        let mut state = 0x9e37_79b9u32;
        let alphabet = b"vtnf/-0123456789. \n#e";
        for len in 0..200 {
            let text: String = (0..len)
                .map(|_| {
                    state ^= state << 13;
                    state ^= state >> 17;
                    state ^= state << 5;
                    alphabet[state as usize % alphabet.len()] as char
                })
                .collect();
            let _ = parse(&text, Records::All);
            let _ = parse(&text, Records::PositionsOnly);
        }
    }
}
