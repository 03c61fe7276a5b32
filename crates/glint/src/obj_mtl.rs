//! MTL materials for OBJ meshes (issue 10): an OBJ with `mtllib` / `usemtl` as an
//! [`Asset`], its materials mapped onto glTF's model so that stage 2 (`build/assets.rs`)
//! turns them into glint materials the same way as glTF's.
//!
//! Read: `newmtl`, `Kd`, `Ks`, `Ns`, `Ni`, `d`, `Tr`, `Ke`, `illum`, `Pr`, `Pm`, `map_Kd`,
//! `map_Ks`, `map_d`, `map_Bump` / `bump` (a height map, turned into a normal map),
//! `norm` (a tangent-space normal map), with the options `-bm`, `-o`, `-s`, `-clamp`
//! (others are skipped with their arguments). Other statements (`Ka`, `Tf`, `map_Ka`, ...)
//! are ignored. Texture paths are relative to the MTL file; MTL files relative to the OBJ.
//! The mapping (documented in `docs/assets.md`):
//! - `Kd` / `map_Kd` → base colour; `Ke` → emission;
//! - `Ks` > 0 with `Ns` → phong (`specular = Ks`, `exponent = Ns`), unless `illum` is 3, 5
//!   or 8 (reflection), which makes a metal of reflectance `Ks` and the GGX roughness whose
//!   width matches Phong's: `alpha = sqrt(2 / (Ns + 2))`;
//! - `d` < 1 (or `Tr` > 0), or `illum` 4, 6, 7 or 9 → a smooth dielectric of index `Ni`;
//! - `Pr` / `Pm` (the PBR extension) → roughness / metallic;
//! - `map_d` → alpha cut-out at 0.5 (applied to closest-hit and shadow queries).
//!
//! Errors: a missing MTL names the OBJ file and its `mtllib` line; a missing texture or a
//! malformed statement names the MTL file and its line; `usemtl` of an unknown material
//! names the OBJ file and line.

use crate::asset::{
    AlphaMode, Asset, AssetError, AssetImage, AssetMaterial, AssetMesh, DEFAULT_MATERIAL,
    MAX_ELEMENTS, TextureRef, UvTransform,
};
use crate::math::{Rgb, Vec3};
use crate::obj::{NONE, ObjMesh};
use glam::Vec2;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The materials of MTL files and the images they use.
#[derive(Default)]
struct Library {
    materials: Vec<AssetMaterial>,
    images: Vec<AssetImage>,
    /// Image files read so far (each decoded once), by path and whether it is a bump map.
    loaded: HashMap<(PathBuf, bool), usize>,
}

/// An OBJ mesh (already parsed from `obj_file`) and its MTL materials as an asset. `None`
/// when the OBJ has no `mtllib`.
pub fn obj_asset(obj_file: &Path, obj: &ObjMesh) -> Result<Option<Asset>, AssetError> {
    if obj.mtllibs.is_empty() {
        return Ok(None);
    }
    let dir = obj_file.parent().unwrap_or(Path::new(""));
    let mut lib = Library::default();
    for (name, line) in &obj.mtllibs {
        let path = dir.join(name);
        // Regular files only, within the scene-file limit: a FIFO or /dev/zero named as a
        // material library must not hang or exhaust memory (see `limits`).
        let text = crate::limits::read_regular_file(&path, crate::limits::MAX_SCENE_FILE_BYTES)
            .map_err(|e| {
                AssetError::at_line(obj_file, *line, format!("mtllib: cannot read {name:?}: {e}"))
            })?;
        parse_mtl(&String::from_utf8_lossy(&text), &path, &mut lib)?;
    }
    // Each triangle's material from the last `usemtl` before it.
    let mut materials = vec![DEFAULT_MATERIAL; obj.triangles.len()];
    for (k, (first, name, line)) in obj.usemtl.iter().enumerate() {
        let end = obj.usemtl.get(k + 1).map_or(obj.triangles.len(), |u| u.0);
        let index = lib.materials.iter().position(|m| &m.name == name).ok_or_else(|| {
            AssetError::at_line(
                obj_file,
                *line,
                format!("usemtl: no material {name:?} in the mtllib files"),
            )
        })?;
        for m in &mut materials[*first..end] {
            *m = index as u32;
        }
    }
    // One vertex per corner: OBJ indexes positions, uvs and normals separately.
    let mut mesh = AssetMesh { name: obj_file.display().to_string(), ..AssetMesh::default() };
    let smooth = obj.triangles.iter().all(|t| t.iter().all(|c| c.n != NONE));
    let textured = obj.triangles.iter().all(|t| t.iter().all(|c| c.t != NONE));
    for t in &obj.triangles {
        let base = mesh.positions.len() as u32;
        for c in t {
            mesh.positions.push(obj.positions[c.v as usize]);
            if smooth {
                mesh.normals.push(obj.normals[c.n as usize]);
            }
            if textured {
                // OBJ's v grows upward; the asset's, like glTF's, downward from the top row.
                let uv = obj.uvs[c.t as usize];
                mesh.uvs.push(Vec2::new(uv.x, 1.0 - uv.y));
            }
        }
        mesh.triangles.push([base, base + 1, base + 2]);
    }
    mesh.materials = materials;
    Ok(Some(Asset {
        file: obj_file.to_path_buf(),
        meshes: vec![mesh],
        materials: lib.materials,
        images: lib.images,
        ..Asset::default()
    }))
}

/// A fresh MTL material: matte white until its statements say otherwise.
fn new_material(name: &str) -> AssetMaterial {
    AssetMaterial {
        name: name.to_string(),
        metallic: 0.0,
        roughness: 1.0,
        from_mtl: true,
        ..AssetMaterial::default()
    }
}

/// What an MTL material says before it is mapped (the mapping needs all of it).
#[derive(Default, Clone)]
struct Raw {
    kd: Option<Rgb>,
    ks: Option<Rgb>,
    ns: Option<f32>,
    ni: Option<f32>,
    d: Option<f32>,
    illum: Option<u32>,
    pr: Option<f32>,
    pm: Option<f32>,
}

fn finish(m: &mut AssetMaterial, raw: &Raw) {
    if let Some(kd) = raw.kd {
        m.base_color = kd.extend(1.0);
    }
    if let Some(ni) = raw.ni {
        m.ior = ni;
    }
    let ks = raw.ks.unwrap_or(Rgb::ZERO);
    let ns = raw.ns.unwrap_or(0.0).max(0.0);
    let illum = raw.illum.unwrap_or(2);
    let glass = raw.d.is_some_and(|d| d < 1.0) || matches!(illum, 4 | 6 | 7 | 9);
    if glass {
        m.transmission = 1.0;
        m.roughness = 0.0;
    } else if matches!(illum, 3 | 5 | 8) && ks.max_element() > 0.0 {
        // Phong's cos^Ns lobe and Beckmann's are alike for alpha^2 = 2 / (Ns + 2).
        m.metallic = 1.0;
        m.base_color = ks.extend(1.0);
        m.roughness = (2.0 / (ns + 2.0)).sqrt().sqrt();
    } else if illum >= 2 && ks.max_element() > 0.0 {
        m.specular = Some((ks, ns));
    }
    if let Some(pr) = raw.pr {
        m.roughness = pr;
    }
    if let Some(pm) = raw.pm {
        m.metallic = pm;
    }
}

fn parse_mtl(text: &str, file: &Path, lib: &mut Library) -> Result<(), AssetError> {
    let dir = file.parent().unwrap_or(Path::new(""));
    let mut current: Option<(AssetMaterial, Raw)> = None;
    let flush = |current: &mut Option<(AssetMaterial, Raw)>, lib: &mut Library| {
        if let Some((mut m, raw)) = current.take() {
            finish(&mut m, &raw);
            lib.materials.push(m);
        }
    };
    for (index, raw_line) in text.lines().enumerate() {
        let line = u32::try_from(index + 1).unwrap_or(u32::MAX);
        let err = |message: String| AssetError::at_line(file, line, message);
        let content = raw_line.split('#').next().unwrap_or("").trim();
        let mut tokens = content.split_whitespace();
        let Some(keyword) = tokens.next() else { continue };
        let rest: Vec<&str> = tokens.collect();
        if keyword == "newmtl" {
            flush(&mut current, lib);
            let name = content.strip_prefix("newmtl").unwrap_or("").trim();
            if name.is_empty() {
                return Err(err("newmtl needs a name".into()));
            }
            current = Some((new_material(name), Raw::default()));
            continue;
        }
        let Some((m, raw)) = current.as_mut() else {
            return Err(err(format!("{keyword} before any newmtl")));
        };
        let num = |i: usize| -> Result<f32, AssetError> {
            let tok = rest.get(i).ok_or_else(|| err(format!("{keyword} needs a number")))?;
            tok.parse::<f32>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| err(format!("{keyword}: {tok:?} is not a finite number")))
        };
        let rgb = || -> Result<Rgb, AssetError> {
            let r = num(0)?;
            // `Kd r` alone is grey; `Kd spectral ...` and `xyz` are not supported.
            if rest.len() == 1 {
                return Ok(Rgb::splat(r));
            }
            Ok(Rgb::new(r, num(1)?, num(2)?))
        };
        let nonneg = |c: Rgb| -> Result<Rgb, AssetError> {
            if c.min_element() < 0.0 { Err(err(format!("{keyword} must be >= 0"))) } else { Ok(c) }
        };
        match keyword {
            "Kd" => raw.kd = Some(nonneg(rgb()?)?),
            "Ks" => raw.ks = Some(nonneg(rgb()?)?),
            "Ke" => m.emissive = nonneg(rgb()?)?,
            "Ns" => raw.ns = Some(num(0)?.max(0.0)),
            "Ni" => {
                let ni = num(0)?;
                if ni <= 0.0 {
                    return Err(err("Ni must be > 0".into()));
                }
                raw.ni = Some(ni);
            }
            "d" => {
                raw.d =
                    Some(num(if rest.first() == Some(&"-halo") { 1 } else { 0 })?.clamp(0.0, 1.0))
            }
            "Tr" => raw.d = Some(1.0 - num(0)?.clamp(0.0, 1.0)),
            "illum" => {
                raw.illum = Some(num(0)? as u32);
            }
            "Pr" => raw.pr = Some(num(0)?.clamp(0.0, 1.0)),
            "Pm" => raw.pm = Some(num(0)?.clamp(0.0, 1.0)),
            "map_Kd" | "map_Ks" | "map_d" | "map_Bump" | "map_bump" | "bump" | "norm" => {
                let (tex, bm) =
                    texture(&rest, keyword, dir, file, line, lib, keyword.ends_with("ump"))?;
                match keyword {
                    "map_Kd" => m.base_color_texture = Some(tex),
                    "map_Ks" => m.specular_texture = Some(tex),
                    "map_d" => {
                        m.alpha = AlphaMode::Mask { cutoff: 0.5 };
                        m.alpha_texture = Some(tex);
                    }
                    _ => {
                        m.normal_texture = Some(tex);
                        m.normal_scale = if keyword == "norm" { bm } else { 1.0 };
                    }
                }
            }
            _ => {}
        }
    }
    flush(&mut current, lib);
    Ok(())
}

/// A texture statement's options and file: the texture and its `-bm` (1 without).
fn texture(
    rest: &[&str],
    keyword: &str,
    dir: &Path,
    file: &Path,
    line: u32,
    lib: &mut Library,
    bump: bool,
) -> Result<(TextureRef, f32), AssetError> {
    let err = |message: String| AssetError::at_line(file, line, message);
    let mut transform = UvTransform::IDENTITY;
    let mut repeat = true;
    let mut bm = 1.0f32;
    let mut i = 0;
    let number = |i: usize| -> Option<f32> {
        rest.get(i).and_then(|t| t.parse::<f32>().ok()).filter(|x| x.is_finite())
    };
    while i < rest.len() && rest[i].starts_with('-') && rest[i].len() > 1 {
        let opt = rest[i];
        i += 1;
        match opt {
            "-bm" => {
                bm = number(i).ok_or_else(|| err(format!("{keyword}: -bm needs a number")))?;
                i += 1;
            }
            "-o" | "-s" | "-t" => {
                let mut v = Vec::new();
                while v.len() < 3
                    && let Some(x) = number(i)
                {
                    v.push(x);
                    i += 1;
                }
                if v.is_empty() {
                    return Err(err(format!("{keyword}: {opt} needs numbers")));
                }
                let uv =
                    Vec2::new(v[0], *v.get(1).unwrap_or(if opt == "-s" { &1.0 } else { &0.0 }));
                match opt {
                    "-o" => transform.offset = uv,
                    "-s" => transform.scale = uv,
                    _ => {}
                }
            }
            "-clamp" => {
                repeat = rest.get(i) != Some(&"on");
                i += 1;
            }
            "-mm" => i += 2,
            "-blendu" | "-blendv" | "-cc" | "-texres" | "-imfchan" | "-type" | "-boost" => i += 1,
            _ => return Err(err(format!("{keyword}: unknown option {opt}"))),
        }
    }
    let name = rest.get(i..).map(|r| r.join(" ")).unwrap_or_default();
    if name.is_empty() {
        return Err(err(format!("{keyword} needs a file name")));
    }
    let path = dir.join(&name);
    let image = match lib.loaded.get(&(path.clone(), bump)) {
        Some(&i) => i,
        None => {
            // What this file's images may take: the decode budget the live textures
            // leave, less the images this MTL library decoded already.
            let held: u64 = lib.images.iter().map(|i| i.data.len() as u64 * 4).sum();
            let budget = crate::limits::MAX_TEXTURE_BYTES
                .saturating_sub(crate::texture::image::texel_bytes_in_use())
                .saturating_sub(held);
            let img = read_image(&path, bump, bm, budget)
                .map_err(|why| err(format!("{keyword}: cannot read {name:?}: {why}")))?;
            lib.images.push(img);
            lib.loaded.insert((path, bump), lib.images.len() - 1);
            lib.images.len() - 1
        }
    };
    // MTL's -o / -s act on (u, v) with v upward; the asset's v runs downward, which only
    // flips the sign of the v offset.
    transform.offset.y = -transform.offset.y;
    Ok((TextureRef { image, tex_coord: 0, transform, repeat }, bm))
}

/// An image file as stored values (no sRGB decoding); a bump (height) map becomes a
/// tangent-space normal map by central differences, `-bm` scaling the slopes.
///
/// Read and decoded within glint's limits, as textures are: a regular file of at most
/// `MAX_IMAGE_FILE_BYTES`, its header's size checked against the image limits and
/// `budget` (at 16 bytes a texel, what the decode may hold) before decoding.
fn read_image(path: &Path, bump: bool, bm: f32, budget: u64) -> Result<AssetImage, String> {
    use crate::texture::image::{LoadError, check_header, decode_bounded};
    let bytes = crate::limits::read_regular_file(path, crate::limits::MAX_IMAGE_FILE_BYTES)
        .map_err(|e| e.to_string())?;
    let why = |e: LoadError| match e {
        LoadError::Read(m) | LoadError::Size(m) => m,
        LoadError::Decode(m) => format!("cannot decode: {m}"),
    };
    check_header(&bytes, budget, 16).map_err(why)?;
    let img = decode_bounded(&bytes).map_err(why)?;
    drop(bytes);
    let (w, h) = (img.width(), img.height());
    if w as usize * h as usize > MAX_ELEMENTS {
        return Err(format!("{w}x{h} is too large"));
    }
    // Alpha only where the file has it: `map_d` reads a grey or RGB map's first channel
    // and an RGBA map's alpha (see `build/assets.rs`).
    let (channels, data) = if img.color().has_alpha() {
        (4, img.to_rgba32f().into_raw())
    } else {
        (3, img.to_rgb32f().into_raw())
    };
    let mut out =
        AssetImage { name: path.display().to_string(), width: w, height: h, channels, data };
    if bump {
        let height = |x: i64, y: i64| -> f32 {
            let x = x.clamp(0, w as i64 - 1) as u32;
            let y = y.clamp(0, h as i64 - 1) as u32;
            out.rgba(x, y).x
        };
        let mut data = Vec::with_capacity(out.data.len());
        for y in 0..h as i64 {
            for x in 0..w as i64 {
                // Slopes, a height of 1 (times -bm) spanning a sixteenth of the texture's
                // width; +v is up in the picture, rows run downward.
                let du = (height(x + 1, y) - height(x - 1, y)) * 0.5 * bm * w as f32 / 16.0;
                let dv = (height(x, y - 1) - height(x, y + 1)) * 0.5 * bm * h as f32 / 16.0;
                let n = Vec3::new(-du, -dv, 1.0).normalize();
                let e = (n + Vec3::ONE) * 0.5;
                data.extend([e.x, e.y, e.z, 1.0]);
            }
        }
        out.data = data;
        out.channels = 4;
    }
    Ok(out)
}
