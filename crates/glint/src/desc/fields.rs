//! Typed, located reads of TOML values: the layer between `toml`'s span-keeping tree and
//! the scene sections in `parse.rs`.
//!
//! Every read knows its field path (`objects[2].radius`) and its line, so every error it
//! returns already has the `FIELD_PATH REASON` form and the right line. Numbers are checked
//! in `f64` and stored as `f32`, so a value that only overflows once narrowed (`1e39`) is
//! still refused as not finite.

use super::{ColorDesc, Origin, SceneError, TextureDesc};
use crate::math::{Rgb, Vec3};
use std::fmt::Display;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

pub(super) type Res<T> = Result<T, SceneError>;

/// Byte offsets to 1-based line numbers, for one scene text.
pub(super) struct Ctx<'f> {
    file: &'f Path,
    /// The scene text, for messages that quote it (a duplicate key).
    text: &'f str,
    /// Byte offset of the start of each line.
    line_starts: Vec<usize>,
}

impl<'f> Ctx<'f> {
    pub(super) fn new(file: &'f Path, text: &'f str) -> Self {
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Ctx { file, text, line_starts }
    }

    /// The text of `span`, if it is a short, valid slice of one line.
    pub(super) fn text(&self, span: Range<usize>) -> Option<&'f str> {
        let t = self.text.get(span)?;
        (!t.is_empty() && t.len() <= 200 && !t.contains('\n')).then_some(t)
    }

    /// The 1-based line holding byte `offset`.
    pub(super) fn line(&self, offset: usize) -> u32 {
        let line = self.line_starts.partition_point(|&start| start <= offset);
        u32::try_from(line.max(1)).unwrap_or(u32::MAX)
    }

    pub(super) fn line_of_span(&self, span: &Range<usize>) -> u32 {
        self.line(span.start)
    }

    pub(super) fn err(&self, line: u32, message: impl Into<String>) -> SceneError {
        SceneError::new(self.file, line, message)
    }
}

/// A key as it should appear in a field path: bare when TOML would allow it bare, else
/// quoted, so that `"a b" = 1` reads back unambiguously in a message.
pub(super) fn key_display(key: &str) -> String {
    let bare =
        !key.is_empty() && key.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
    if bare { key.to_string() } else { format!("{key:?}") }
}

/// One key of a table, with where it was written.
struct Entry<'a, 'i> {
    key: &'a str,
    key_line: u32,
    value: &'a Spanned<DeValue<'i>>,
}

/// A TOML table read as one scene section or entry (`render`, `objects[2]`).
pub(super) struct Section<'a, 'i> {
    ctx: &'a Ctx<'a>,
    /// Field path of the table itself: `render`, `objects[2]`.
    pub(super) path: String,
    /// Line of the table's header, or of its first key when it has no header of its own.
    pub(super) line: u32,
    /// In file order: the `toml` map is sorted by key, but messages and `Origin::fields`
    /// should follow the file.
    entries: Vec<Entry<'a, 'i>>,
}

impl<'a, 'i> Section<'a, 'i> {
    /// Reads `value` as a table; anything else is `PATH must be a table`.
    pub(super) fn new(
        ctx: &'a Ctx<'a>,
        path: String,
        value: &'a Spanned<DeValue<'i>>,
    ) -> Res<Self> {
        let span = value.span();
        let Some(table) = value.get_ref().as_table() else {
            return Err(ctx.err(ctx.line_of_span(&span), format!("{path} must be a table")));
        };
        Ok(Self::from_table(ctx, path, table, &span))
    }

    pub(super) fn from_table(
        ctx: &'a Ctx<'a>,
        path: String,
        table: &'a DeTable<'i>,
        span: &Range<usize>,
    ) -> Self {
        let mut located: Vec<(usize, Entry<'a, 'i>)> = table
            .iter()
            .map(|(k, v)| {
                let entry = Entry {
                    key: k.get_ref().as_ref(),
                    key_line: ctx.line_of_span(&k.span()),
                    value: v,
                };
                (k.span().start, entry)
            })
            .collect();
        located.sort_by_key(|(start, _)| *start);
        let entries: Vec<Entry<'a, 'i>> = located.into_iter().map(|(_, e)| e).collect();
        // Tables made implicitly (by dotted keys) may carry an empty span; their first
        // key is then the best place to point at.
        let line = if span.start < span.end {
            ctx.line_of_span(span)
        } else {
            entries.first().map_or(1, |e| e.key_line)
        };
        Section { ctx, path, line, entries }
    }

    /// The path of field `key` of this section.
    pub(super) fn field_path(&self, key: &str) -> String {
        if self.path.is_empty() {
            key_display(key)
        } else {
            format!("{}.{}", self.path, key_display(key))
        }
    }

    /// Refuses the first key, in file order, that is not in `allowed`.
    pub(super) fn check_fields(&self, allowed: &[&str]) -> Res<()> {
        match self.entries.iter().find(|e| !allowed.contains(&e.key)) {
            None => Ok(()),
            Some(e) => Err(self.ctx.err(
                e.key_line,
                format!(
                    "{}: unknown field (expected one of: {})",
                    self.field_path(e.key),
                    allowed.join(", ")
                ),
            )),
        }
    }

    /// Where this entry and each of its written fields stand, for later stages.
    pub(super) fn origin(&self, index: usize) -> Origin {
        Origin {
            line: self.line,
            index,
            fields: self.entries.iter().map(|e| (e.key.to_string(), e.key_line)).collect(),
        }
    }

    /// An error about the section as a whole, at its header line.
    pub(super) fn err(&self, message: impl Into<String>) -> SceneError {
        self.ctx.err(self.line, message)
    }

    /// An error about the section at a chosen line, for checks that involve several fields.
    pub(super) fn err_at(&self, line: u32, message: impl Into<String>) -> SceneError {
        self.ctx.err(line, message)
    }

    pub(super) fn get(&self, key: &str) -> Option<Field<'a, 'i>> {
        self.entries.iter().find(|e| e.key == key).map(|e| Field {
            ctx: self.ctx,
            path: self.field_path(key),
            key_line: e.key_line,
            value: e.value,
        })
    }

    /// `PATH.KEY is required`, at the section's header line since the key is nowhere.
    pub(super) fn required(&self, key: &str) -> Res<Field<'a, 'i>> {
        self.get(key).ok_or_else(|| self.err(format!("{} is required", self.field_path(key))))
    }

    /// Line of `key` if written, else of the section: for errors that involve a field
    /// that may have been left to its default.
    pub(super) fn line_of(&self, key: &str) -> u32 {
        self.entries.iter().find(|e| e.key == key).map_or(self.line, |e| e.key_line)
    }

    pub(super) fn number_or(&self, key: &str, default: f32) -> Res<f32> {
        self.get(key).map_or(Ok(default), |f| f.number())
    }

    pub(super) fn vec3_or(&self, key: &str, default: Vec3) -> Res<Vec3> {
        self.get(key).map_or(Ok(default), |f| f.vec3())
    }

    pub(super) fn rgb_or(&self, key: &str, default: Rgb) -> Res<Rgb> {
        self.get(key).map_or(Ok(default), |f| f.rgb())
    }

    pub(super) fn bool_or(&self, key: &str, default: bool) -> Res<bool> {
        self.get(key).map_or(Ok(default), |f| f.bool())
    }

    pub(super) fn uint_or(&self, key: &str, default: u64, min: u64, max: u64) -> Res<u64> {
        self.get(key).map_or(Ok(default), |f| f.uint(min, max))
    }

    /// A reflectance (see [`Field::reflectance`]), or `default`.
    pub(super) fn reflectance_or(
        &self,
        key: &str,
        default: Rgb,
        textures: &[TextureDesc],
    ) -> Res<ColorDesc> {
        self.get(key).map_or(Ok(ColorDesc::Rgb(default)), |f| f.reflectance(textures))
    }

    /// An RGB reflectance in `[0, 1]`, or `default`.
    pub(super) fn reflectance_rgb_or(&self, key: &str, default: Rgb) -> Res<Rgb> {
        self.get(key).map_or(Ok(default), |f| f.reflectance_rgb())
    }
}

/// One written field: its path, its line and its value.
pub(super) struct Field<'a, 'i> {
    ctx: &'a Ctx<'a>,
    pub(super) path: String,
    key_line: u32,
    pub(super) value: &'a Spanned<DeValue<'i>>,
}

impl<'a, 'i> Field<'a, 'i> {
    /// A value that starts on a later line than its key (a multi-line array) is still
    /// reported at its key: that is where the user looks for the field.
    pub(super) fn line(&self) -> u32 {
        self.key_line
    }

    /// `PATH REASON` at the field's line.
    pub(super) fn err(&self, reason: impl Display) -> SceneError {
        self.ctx.err(self.line(), format!("{} {reason}", self.path))
    }

    /// `PATH: DETAIL` at the field's line, for unknown names and types.
    pub(super) fn err_colon(&self, detail: impl Display) -> SceneError {
        self.ctx.err(self.line(), format!("{}: {detail}", self.path))
    }

    pub(super) fn str(&self) -> Res<&'a str> {
        self.value.get_ref().as_str().ok_or_else(|| self.err("must be a string"))
    }

    pub(super) fn bool(&self) -> Res<bool> {
        self.value.get_ref().as_bool().ok_or_else(|| self.err("must be a boolean"))
    }

    /// A finite number; integers are accepted where floats are expected.
    pub(super) fn number(&self) -> Res<f32> {
        self.number_at(self.value, &self.path, self.line())
    }

    fn number_at(&self, value: &Spanned<DeValue<'_>>, path: &str, line: u32) -> Res<f32> {
        let Some(x) = as_f64(value.get_ref()) else {
            return Err(self.ctx.err(line, format!("{path} must be a number")));
        };
        match crate::limits::to_f32(x) {
            crate::limits::F32Range::Ok(narrowed) => Ok(narrowed),
            crate::limits::F32Range::Underflows => Err(self.ctx.err(
                line,
                format!(
                    "{path} is {x:e}: too small for the renderer's f32 numbers (non-zero \
                     values must be at least 1.2e-38 in magnitude, or exactly 0)"
                ),
            )),
            _ => Err(self.ctx.err(line, format!("{path} must be finite"))),
        }
    }

    /// An integer in `[min, max]`; floats such as `512.0` are refused, since a pixel count
    /// or a seed written as a float is more likely a mistake than a choice.
    pub(super) fn uint(&self, min: u64, max: u64) -> Res<u64> {
        let DeValue::Integer(int) = self.value.get_ref() else {
            return Err(self.err("must be an integer"));
        };
        // Digits beyond i128 are out of any range we accept; only their sign matters.
        let n = i128::from_str_radix(int.as_str(), int.radix())
            .unwrap_or(if int.as_str().starts_with('-') { i128::MIN } else { i128::MAX });
        if n < i128::from(min) {
            Err(self.err(format_args!("must be >= {min}")))
        } else if n > i128::from(max) {
            Err(self.err(format_args!("must be <= {max}")))
        } else {
            // In range of u64 by the checks above.
            Ok(u64::try_from(n).unwrap_or(max))
        }
    }

    /// `[x, y, z]` of finite numbers.
    pub(super) fn vec3(&self) -> Res<Vec3> {
        self.vec3_at(self.value, &self.path, self.line())
    }

    fn vec3_at(&self, value: &Spanned<DeValue<'_>>, path: &str, line: u32) -> Res<Vec3> {
        let shape_err = || self.ctx.err(line, format!("{path} must be an array of 3 numbers"));
        let Some(items) = value.get_ref().as_array() else {
            return Err(shape_err());
        };
        if items.len() != 3 || items.iter().any(|v| as_f64(v.get_ref()).is_none()) {
            return Err(shape_err());
        }
        let mut xyz = [0.0f32; 3];
        for (out, item) in xyz.iter_mut().zip(items.iter()) {
            *out = self.number_at(item, path, line)?;
        }
        Ok(Vec3::from_array(xyz))
    }

    /// A non-zero `[x, y, z]`.
    pub(super) fn nonzero_vec3(&self) -> Res<Vec3> {
        let v = self.vec3()?;
        if v == Vec3::ZERO { Err(self.err("must be non-zero")) } else { Ok(v) }
    }

    /// A non-zero `[x, y, z]`, returned unit length. The length is taken in `f64` so that
    /// tiny but non-zero vectors (`[1e-30, 0, 0]`) normalise instead of dividing by zero.
    pub(super) fn direction(&self) -> Res<Vec3> {
        let v = self.nonzero_vec3()?.as_dvec3();
        Ok((v / v.length()).as_vec3a())
    }

    /// An RGB triple of finite numbers in `[0, MAX_COORD]`: a product of two such values
    /// (a light times a reflectance) still fits an `f32`.
    pub(super) fn rgb(&self) -> Res<Rgb> {
        let c = self.vec3()?;
        if c.min_element() < 0.0 {
            return Err(self.err("must be >= 0"));
        }
        let max = crate::limits::MAX_COORD;
        if f64::from(c.max_element()) > max {
            return Err(self.err(format_args!(
                "has a component of {:e}: beyond {max:e}, the largest the renderer's f32 \
                 shading can carry (its products would overflow)",
                c.max_element()
            )));
        }
        Ok(c)
    }

    /// An RGB triple in `[0, 1]`: the fraction of light a surface sends back. Above 1 a
    /// surface would make light, and a path between two such surfaces would grow until
    /// it overflows (the fuzzer found albedo 1e18 giving infinite samples).
    pub(super) fn reflectance_rgb(&self) -> Res<Rgb> {
        let c = self.rgb()?;
        if c.max_element() > 1.0 {
            return Err(self.err(format_args!(
                "has a component of {}: a reflectance is at most 1 (a surface cannot send \
                 back more light than reaches it)",
                c.max_element()
            )));
        }
        Ok(c)
    }

    /// A reflectance: an RGB triple in `[0, 1]` ([`Field::reflectance_rgb`]) or the name
    /// of one of `textures` (whose colours the parser bounds alike).
    pub(super) fn reflectance(&self, textures: &[TextureDesc]) -> Res<ColorDesc> {
        match self.value.get_ref() {
            DeValue::Array(_) => self.reflectance_rgb().map(ColorDesc::Rgb),
            _ => self.color(textures),
        }
    }

    /// An RGB triple, or the name of one of `textures`.
    pub(super) fn color(&self, textures: &[TextureDesc]) -> Res<ColorDesc> {
        match self.value.get_ref() {
            DeValue::String(name) => {
                if textures.iter().any(|t| t.name == name.as_ref()) {
                    Ok(ColorDesc::Texture(name.to_string()))
                } else {
                    Err(self.err_colon(format_args!("unknown texture {name:?}")))
                }
            }
            DeValue::Array(_) => self.rgb().map(ColorDesc::Rgb),
            _ => Err(self.err("must be an array of 3 numbers or a texture name")),
        }
    }

    /// An array of exactly `n` points, `PATH[i]` naming a bad one.
    pub(super) fn points(&self, n: usize) -> Res<Vec<Vec3>> {
        let shape_err = || self.err(format_args!("must be an array of {n} points"));
        let Some(items) = self.value.get_ref().as_array() else {
            return Err(shape_err());
        };
        if items.len() != n {
            return Err(
                self.err(format_args!("must be an array of {n} points, not {}", items.len()))
            );
        }
        items
            .iter()
            .enumerate()
            .map(|(i, item)| {
                // An element on a line of its own is reported there.
                let line = self.ctx.line_of_span(&item.span()).max(self.line());
                self.vec3_at(item, &format!("{}[{i}]", self.path), line)
            })
            .collect()
    }

    /// One of `known` names (`integrator`, `type`), refused with the list otherwise.
    pub(super) fn one_of(&self, what: &str, known: &[&str]) -> Res<&'a str> {
        let s = self.str()?;
        if known.contains(&s) {
            Ok(s)
        } else {
            Err(self.err_colon(format_args!(
                "unknown {what} {s:?} (expected one of: {})",
                known.join(", ")
            )))
        }
    }
}

/// The value of a TOML integer or float, `None` for anything else. A float `toml` kept
/// as text but Rust cannot read is NaN, so it is refused as not finite rather than as
/// not a number.
fn as_f64(v: &DeValue<'_>) -> Option<f64> {
    match v {
        DeValue::Integer(int) => Some(match i128::from_str_radix(int.as_str(), int.radix()) {
            Ok(n) => n as f64,
            Err(_) if int.radix() == 10 => int.as_str().parse::<f64>().unwrap_or(f64::INFINITY),
            Err(_) => f64::INFINITY,
        }),
        DeValue::Float(float) => Some(float.as_str().parse::<f64>().unwrap_or(f64::NAN)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_one_based_and_count_newlines() {
        let ctx = Ctx::new(Path::new("s.toml"), "a\nbc\n\nd");
        assert_eq!(ctx.line(0), 1);
        assert_eq!(ctx.line(1), 1);
        assert_eq!(ctx.line(2), 2);
        assert_eq!(ctx.line(5), 3);
        assert_eq!(ctx.line(6), 4);
        assert_eq!(ctx.line(100), 4);
    }

    #[test]
    fn odd_keys_are_quoted() {
        assert_eq!(key_display("radius"), "radius");
        assert_eq!(key_display("edge-u_2"), "edge-u_2");
        assert_eq!(key_display("a b"), "\"a b\"");
        assert_eq!(key_display(""), "\"\"");
    }
}
