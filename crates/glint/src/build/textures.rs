//! Stage 2, textures: every `[[textures]]` entry once, images read from disk (relative
//! to the scene file) and MIP-mapped where their filter asks for it.

use crate::desc::{SceneDesc, SceneError, TextureDesc, TextureKind};
use crate::texture::image::LoadError;
use crate::texture::{ImageTexture, Noise, Texture};
use std::path::Path;

/// Every texture of the file, in its order.
pub(super) fn build(desc: &SceneDesc, dir: &Path) -> Result<Vec<Texture>, SceneError> {
    desc.textures.iter().map(|t| build_texture(desc, dir, t)).collect()
}

/// A `[[textures]]` entry as a texture, reading its image if it has one (sRGB-decoded).
fn build_texture(desc: &SceneDesc, dir: &Path, t: &TextureDesc) -> Result<Texture, SceneError> {
    Ok(match &t.kind {
        TextureKind::Checker { scale, even, odd } => {
            Texture::Checker { scale: *scale, even: *even, odd: *odd }
        }
        TextureKind::Image { .. } => build_image_texture(desc, dir, t, true)?,
        TextureKind::Noise { kind, scale, low, high } => {
            Texture::Noise(Noise { kind: *kind, scale: *scale, low: *low, high: *high })
        }
    })
}

/// An image texture entry read from disk; `srgb` decodes 8- and 16-bit files to linear.
pub(super) fn build_image_texture(
    desc: &SceneDesc,
    dir: &Path,
    t: &TextureDesc,
    srgb: bool,
) -> Result<Texture, SceneError> {
    let TextureKind::Image { path, wrap, filter, scale } = &t.kind else {
        // The parser lets only image textures be normal maps; a scene built in code may not.
        let line = t.origin.line_of("type");
        return Err(SceneError::new(
            &desc.file,
            line,
            format!("textures[{}].type must be \"image\" for a normal map", t.origin.index),
        ));
    };
    let field = format!("textures[{}].path", t.origin.index);
    let line = t.origin.line_of("path");
    let image = crate::texture::image::load(&dir.join(path), srgb)
        .map_err(|e| load_error(desc, line, &field, path, e))?;
    Ok(Texture::Image(ImageTexture::new(image, *wrap, *filter, *scale)))
}

/// `FILE:LINE: FIELD: cannot read "PATH": REASON` and its decoding and size variants.
pub(super) fn load_error(
    desc: &SceneDesc,
    line: u32,
    field: &str,
    path: &str,
    e: LoadError,
) -> SceneError {
    let message = match e {
        LoadError::Read(why) => format!("{field}: cannot read {path:?}: {why}"),
        LoadError::Decode(why) => format!("{field}: cannot decode {path:?}: {why}"),
        LoadError::Size(why) => format!("{field}: {path:?} {why}"),
    };
    SceneError::new(&desc.file, line, message)
}
