//! TOML text -> [`SceneDesc`], following `docs/scene-format.md` (the shared scene format
//! contract) to the letter.
//!
//! `#[derive(Deserialize)]` would lose the spans (and with `#[serde(tag = "type")]` the
//! field paths too), so every table is read by hand from `toml`'s span-keeping
//! [`DeTable`] through the located reads of [`super::fields`].
//!
//! One error is reported, the first found in this order: unknown top-level keys (in file
//! order), then `[render]`, `[camera]`, `[sky]`, `[[lights]]`, `[[textures]]`,
//! `[[materials]]`, `[[objects]]`, each entry in file order, then `[animation]`. Textures come before
//! materials and materials before objects because later sections refer to earlier ones
//! by name, wherever they stand in the file.
//!
//! Defaults this parser chooses where the format leaves them open:
//! - spot `cone_angle` 30 degrees; `falloff_angle` `cone_angle + 5`, pulled in halfway
//!   to 180 for cones wider than 170 so it always stays in `[cone_angle, 180)`;
//! - checker `scale` 1, `even` `[1, 1, 1]`, `odd` `[0, 0, 0]`;
//! - image `wrap` `"repeat"`, `filter` `"bilinear"` (pbrt's default), `scale` 1;
//! - noise `scale` 1, `low` `[0, 0, 0]`, `high` `[1, 1, 1]` (`kind` is required);
//! - sky `scale` 1;
//! - diffuse and phong `albedo` `[0.8, 0.8, 0.8]`; phong `specular` `[0.2, 0.2, 0.2]`
//!   (with the albedo, at most energy-conserving) and `exponent` 32;
//! - mirror `reflectance` `[1, 1, 1]`, the perfect mirror the format describes;
//! - dielectric `ior` 1.5 and `absorption` `[0, 0, 0]` (from the format);
//! - emissive `two_sided` false; plane `offset` 0;
//! - fractal `kind` `"menger"` and `iterations` 4.
//!
//! Everything else an entry needs (positions, directions, intensities, radii, ...) is
//! required: a light or a shape at a silently made-up place helps nobody.

use super::fields::{Ctx, Field, Res, Section};
use super::{
    CameraDesc, Filter, FractalKind, IntegratorKind, LightDesc, MAX_FILM_BYTES, MaterialDesc,
    MaterialKind, NoiseKind, ObjectDesc, RenderDesc, SceneDesc, SceneError, ShapeDesc, SkyDesc,
    SkyKind, TextureDesc, TextureKind, Wrap,
};
use crate::geometry::MAX_FRACTAL_ITERATIONS;
use crate::math::{Rgb, Vec3};
use std::path::Path;
use toml::de::DeTable;

/// Largest accepted `render.width` and `render.height`, each.
const MAX_IMAGE_SIDE: u32 = 32768;

/// `sin` of the smallest angle accepted between `camera.up` and the view direction. The
/// camera's right is `normalize(cross(forward, up))` in `f32`: below about 1e-4 the
/// rounding of the cross product visibly tilts the image.
const MIN_UP_SIN: f64 = 1e-4;

const TOP_LEVEL: &[&str] =
    &["render", "camera", "sky", "lights", "textures", "materials", "objects", "animation"];

/// Parses and validates scene text; `file` is only used in messages and kept in the result.
pub fn parse_str(text: &str, file: &Path) -> Result<SceneDesc, SceneError> {
    let ctx = Ctx::new(file, text);
    let root = DeTable::parse(text).map_err(|e| syntax_error(&ctx, &e))?;
    let top = Section::from_table(&ctx, String::new(), root.get_ref(), &(0..0));
    top.check_fields(TOP_LEVEL)?;

    let render = match top.get("render") {
        Some(f) => parse_render(&Section::new(&ctx, f.path, f.value)?)?,
        None => RenderDesc::default(),
    };
    let camera = match top.get("camera") {
        Some(f) => parse_camera(&Section::new(&ctx, f.path, f.value)?)?,
        None => CameraDesc::default(),
    };
    let sky = match top.get("sky") {
        Some(f) => Some(parse_sky(&Section::new(&ctx, f.path, f.value)?)?),
        None => None,
    };

    let lights =
        array_of_tables(&ctx, &top, "lights")?.iter().map(parse_light).collect::<Res<Vec<_>>>()?;

    let mut textures: Vec<TextureDesc> = Vec::new();
    for (index, s) in array_of_tables(&ctx, &top, "textures")?.iter().enumerate() {
        let texture = parse_texture(s, index, &textures)?;
        textures.push(texture);
    }

    let mut materials: Vec<MaterialDesc> = Vec::new();
    for (index, s) in array_of_tables(&ctx, &top, "materials")?.iter().enumerate() {
        let material = parse_material(s, index, &materials, &textures)?;
        materials.push(material);
    }

    let objects = array_of_tables(&ctx, &top, "objects")?
        .iter()
        .enumerate()
        .map(|(index, s)| parse_object(s, index, &materials))
        .collect::<Res<Vec<_>>>()?;

    let animation = match top.get("animation") {
        Some(f) => Some(super::animation::parse_animation(
            &ctx,
            &Section::new(&ctx, f.path, f.value)?,
            &camera,
        )?),
        None => None,
    };

    Ok(SceneDesc {
        file: file.to_path_buf(),
        render,
        camera,
        sky,
        lights,
        textures,
        materials,
        objects,
        animation,
    })
}

/// Reads and parses a scene file; an unreadable file is an error with line 0, text that
/// is not UTF-8 an error at the line of the first bad byte. A glTF file (`.gltf`, `.glb`)
/// is a scene of its own (1.1, see [`crate::asset::model_scene::model_scene`]).
pub fn parse_file(path: &Path) -> Result<SceneDesc, SceneError> {
    if crate::asset::is_gltf(path) {
        return crate::asset::model_scene::model_scene(path);
    }
    let bytes = crate::limits::read_regular_file(path, crate::limits::MAX_SCENE_FILE_BYTES)
        .map_err(|e| SceneError::new(path, 0, format!("cannot read the scene file: {e}")))?;
    parse_bytes(&bytes, path)
}

/// Parses the bytes of a scene file: UTF-8 (a leading byte-order mark is skipped), else an
/// error at the line of the first bad byte.
pub fn parse_bytes(bytes: &[u8], file: &Path) -> Result<SceneDesc, SceneError> {
    let text = scene_text(bytes).map_err(|(line, message)| SceneError::new(file, line, message))?;
    parse_str(text, file)
}

/// The bytes of a scene file as text, without a leading byte-order mark; else the line
/// of the first byte that is not UTF-8 and a message.
fn scene_text(bytes: &[u8]) -> Result<&str, (u32, String)> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    std::str::from_utf8(bytes).map_err(|e| {
        let good = &bytes[..e.valid_up_to()];
        let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
        let column = good.len() - good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1) + 1;
        (
            u32::try_from(line).unwrap_or(u32::MAX),
            format!("byte {column} of this line is not UTF-8 text (scene files must be UTF-8)"),
        )
    })
}

/// `invalid TOML: MESSAGE` at the line `toml` points at. Only the first line of its
/// message is kept: the rest is a source excerpt that would repeat what the line says.
fn syntax_error(ctx: &Ctx<'_>, e: &toml::de::Error) -> SceneError {
    let message = e.message().lines().next().unwrap_or("").trim();
    // `toml` locates its parse errors; should one come without a span, line 1 still keeps
    // the `file:line:` form every caller expects.
    let line = e.span().map_or(1, |span| ctx.line(span.start));
    // `toml` says "duplicate key" without naming it; its span covers the key's text.
    if message == "duplicate key"
        && let Some(key) = e.span().and_then(|span| ctx.text(span))
    {
        let key = key.trim().trim_matches(|c| c == '"' || c == '\'');
        return ctx.err(line, format!("invalid TOML: duplicate key `{key}`"));
    }
    ctx.err(line, format!("invalid TOML: {message}"))
}

/// The entries of `[[key]]` (or `key = [{...}, ...]`), as sections `key[i]`.
fn array_of_tables<'a, 'i>(
    ctx: &'a Ctx<'a>,
    top: &Section<'a, 'i>,
    key: &str,
) -> Res<Vec<Section<'a, 'i>>> {
    let Some(field) = top.get(key) else {
        return Ok(Vec::new());
    };
    let Some(items) = field.value.get_ref().as_array() else {
        return Err(field.err("must be an array of tables"));
    };
    items
        .iter()
        .enumerate()
        .map(|(i, item)| Section::new(ctx, format!("{key}[{i}]"), item))
        .collect()
}

fn uint32_or(s: &Section<'_, '_>, key: &str, default: u32, min: u32, max: u32) -> Res<u32> {
    let n = s.uint_or(key, u64::from(default), u64::from(min), u64::from(max))?;
    // Within [min, max] by the read above.
    Ok(u32::try_from(n).unwrap_or(max))
}

fn parse_render(s: &Section<'_, '_>) -> Res<RenderDesc> {
    s.check_fields(&[
        "width",
        "height",
        "integrator",
        "max_depth",
        "samples",
        "background",
        "ambient",
        "area_lights",
        "exposure",
        "seed",
    ])?;
    let d = RenderDesc::default();
    let width = uint32_or(s, "width", d.width, 1, MAX_IMAGE_SIDE)?;
    let height = uint32_or(s, "height", d.height, 1, MAX_IMAGE_SIDE)?;
    let film_bytes = u64::from(width) * u64::from(height) * 12;
    if film_bytes > MAX_FILM_BYTES {
        let line = if s.get("width").is_some() { s.line_of("width") } else { s.line_of("height") };
        return Err(s.err_at(
            line,
            format!(
                "{} x {} = {width} x {height} needs {} MiB of film, over the {} MiB limit",
                s.field_path("width"),
                s.field_path("height"),
                film_bytes.div_ceil(1 << 20),
                MAX_FILM_BYTES >> 20,
            ),
        ));
    }
    let integrator = match s.get("integrator") {
        None => d.integrator,
        Some(f) => match f.one_of("integrator", &["whitted", "path"])? {
            "path" => IntegratorKind::Path,
            _ => IntegratorKind::Whitted,
        },
    };
    Ok(RenderDesc {
        width,
        height,
        integrator,
        max_depth: uint32_or(s, "max_depth", d.max_depth, 1, u32::MAX)?,
        samples: uint32_or(s, "samples", d.samples, 1, u32::MAX)?,
        background: s.rgb_or("background", d.background)?,
        ambient: s.rgb_or("ambient", d.ambient)?,
        area_lights: s.bool_or("area_lights", d.area_lights)?,
        exposure: s.number_or("exposure", d.exposure)?,
        seed: s.uint_or("seed", d.seed, 0, u64::MAX)?,
    })
}

fn parse_camera(s: &Section<'_, '_>) -> Res<CameraDesc> {
    s.check_fields(&["position", "look_at", "up", "fov", "aperture", "focus_distance"])?;
    let d = CameraDesc::default();
    let position = s.vec3_or("position", d.position)?;
    super::extent::point(s, "position", &[position])?;
    let look_at = s.vec3_or("look_at", d.look_at)?;
    let up = match s.get("up") {
        Some(f) => f.nonzero_vec3()?,
        None => d.up,
    };
    // Whichever of the three was written is the one to fix; in f64 so that far-apart
    // points do not overflow into a spurious infinity.
    let first_written =
        |keys: &[&str]| keys.iter().find(|k| s.get(k).is_some()).map_or(s.line, |k| s.line_of(k));
    let view = look_at.as_dvec3() - position.as_dvec3();
    if view == glam::DVec3::ZERO {
        return Err(s.err_at(
            first_written(&["look_at", "position"]),
            format!("{} must differ from {}", s.field_path("look_at"), s.field_path("position")),
        ));
    }
    let up64 = up.as_dvec3();
    if view.normalize().cross(up64 / up64.length()).length() < MIN_UP_SIN {
        return Err(s.err_at(
            first_written(&["up", "look_at", "position"]),
            format!(
                "{} must not be parallel to the view direction ({} - {})",
                s.field_path("up"),
                s.field_path("look_at"),
                s.field_path("position")
            ),
        ));
    }
    let fov = match s.get("fov") {
        None => d.fov,
        Some(f) => checked(&f, |x| x > 0.0 && x < 180.0, "must be > 0 and < 180")?,
    };
    let aperture = match s.get("aperture") {
        None => d.aperture,
        Some(f) => checked(&f, |x| x >= 0.0, "must be >= 0")?,
    };
    let focus_distance = match s.get("focus_distance") {
        None => d.focus_distance,
        Some(f) => Some(checked(&f, |x| x > 0.0, "must be > 0")?),
    };
    Ok(CameraDesc { position, look_at, up, fov, aperture, focus_distance })
}

/// A finite number for which `ok` holds, else `PATH REASON`.
fn checked(f: &Field<'_, '_>, ok: impl Fn(f32) -> bool, reason: &str) -> Res<f32> {
    let x = f.number()?;
    if ok(x) { Ok(x) } else { Err(f.err(reason)) }
}

/// The falloff of a spot whose `falloff_angle` was not written: 5 degrees of soft edge,
/// less for cones so wide that 5 would reach 180.
pub(super) fn default_falloff(cone: f32) -> f32 {
    let falloff = cone + 5.0f32.min((180.0 - cone) * 0.5);
    // Rounding can land on 180 itself for a cone just below it.
    if falloff < 180.0 { falloff } else { cone }
}

fn parse_light(s: &Section<'_, '_>) -> Res<LightDesc> {
    let kind = s.required("type")?.one_of("type", &["point", "spot", "directional"])?;
    match kind {
        "point" => {
            s.check_fields(&["type", "position", "intensity"])?;
            let position = s.required("position")?.vec3()?;
            super::extent::point(s, "position", &[position])?;
            Ok(LightDesc::Point { position, intensity: s.required("intensity")?.rgb()? })
        }
        "spot" => {
            s.check_fields(&[
                "type",
                "position",
                "direction",
                "intensity",
                "cone_angle",
                "falloff_angle",
            ])?;
            let position = s.required("position")?.vec3()?;
            super::extent::point(s, "position", &[position])?;
            let direction = s.required("direction")?.direction()?;
            let intensity = s.required("intensity")?.rgb()?;
            let cone_angle = match s.get("cone_angle") {
                None => 30.0,
                Some(f) => checked(&f, |x| (0.0..180.0).contains(&x), "must be >= 0 and < 180")?,
            };
            let falloff_angle = match s.get("falloff_angle") {
                None => default_falloff(cone_angle),
                Some(f) => {
                    let x = f.number()?;
                    if x < cone_angle {
                        return Err(f.err(format_args!(
                            "must be >= {} ({cone_angle})",
                            s.field_path("cone_angle")
                        )));
                    }
                    checked(&f, |x| x < 180.0, "must be < 180")?
                }
            };
            Ok(LightDesc::Spot { position, direction, intensity, cone_angle, falloff_angle })
        }
        _ => {
            s.check_fields(&["type", "direction", "irradiance"])?;
            Ok(LightDesc::Directional {
                direction: s.required("direction")?.direction()?,
                irradiance: s.required("irradiance")?.rgb()?,
            })
        }
    }
}

/// `name`: a non-empty string not already used by one of `taken` (the earlier entries of
/// the same array, whose path prefix is `array`).
fn unique_name<'n>(
    s: &Section<'_, '_>,
    array: &str,
    mut taken: impl Iterator<Item = &'n str>,
) -> Res<String> {
    let f = s.required("name")?;
    let name = f.str()?;
    if name.is_empty() {
        return Err(f.err("must not be empty"));
    }
    if let Some(i) = taken.position(|t| t == name) {
        return Err(f.err(format_args!("{name:?} is already used by {array}[{i}]")));
    }
    Ok(name.to_string())
}

fn parse_texture(s: &Section<'_, '_>, index: usize, earlier: &[TextureDesc]) -> Res<TextureDesc> {
    let ty = s.required("type")?.one_of("type", &["checker", "image", "noise"])?;
    let fields: &[&str] = match ty {
        "checker" => &["name", "type", "scale", "even", "odd"],
        "image" => &["name", "type", "path", "wrap", "filter", "scale"],
        _ => &["name", "type", "kind", "scale", "low", "high"],
    };
    s.check_fields(fields)?;
    let name = unique_name(s, "textures", earlier.iter().map(|t| t.name.as_str()))?;
    let scale = match s.get("scale") {
        None => 1.0,
        Some(f) => checked(&f, |x| x > 0.0, "must be > 0")?,
    };
    let kind = match ty {
        "checker" => TextureKind::Checker {
            scale,
            even: s.reflectance_rgb_or("even", Rgb::ONE)?,
            odd: s.reflectance_rgb_or("odd", Rgb::ZERO)?,
        },
        "image" => TextureKind::Image {
            path: file_path(&s.required("path")?)?,
            wrap: match s.get("wrap") {
                None => Wrap::Repeat,
                Some(f) => match f.one_of("wrap", &["repeat", "clamp"])? {
                    "clamp" => Wrap::Clamp,
                    _ => Wrap::Repeat,
                },
            },
            filter: match s.get("filter") {
                None => Filter::Bilinear,
                Some(f) => match f.one_of("filter", &["nearest", "bilinear", "trilinear"])? {
                    "nearest" => Filter::Nearest,
                    "trilinear" => Filter::Trilinear,
                    _ => Filter::Bilinear,
                },
            },
            scale,
        },
        _ => TextureKind::Noise {
            kind: match s.required("kind")?.one_of("kind", &["perlin", "worley", "sin"])? {
                "perlin" => NoiseKind::Perlin,
                "worley" => NoiseKind::Worley,
                _ => NoiseKind::Sin,
            },
            scale,
            low: s.reflectance_rgb_or("low", Rgb::ZERO)?,
            high: s.reflectance_rgb_or("high", Rgb::ONE)?,
        },
    };
    Ok(TextureDesc { name, kind, origin: s.origin(index) })
}

/// A non-empty string naming a file; it is read when the scene is built.
fn file_path(f: &Field<'_, '_>) -> Res<String> {
    let path = f.str()?;
    if path.is_empty() { Err(f.err("must not be empty")) } else { Ok(path.to_string()) }
}

/// `[sky]`: either `image` (with `scale`) or both `zenith` and `horizon`.
fn parse_sky(s: &Section<'_, '_>) -> Res<SkyDesc> {
    s.check_fields(&["image", "scale", "zenith", "horizon"])?;
    let kind = if let Some(image) = s.get("image") {
        for key in ["zenith", "horizon"] {
            if let Some(f) = s.get(key) {
                return Err(
                    f.err(format_args!("cannot be combined with {}", s.field_path("image")))
                );
            }
        }
        let scale = match s.get("scale") {
            None => 1.0,
            // Like a colour (see `Field::rgb`): a sky radiance times a reflectance must
            // still fit an f32 (found by the fuzzer: a scale of 3.4e38).
            Some(f) => checked(&f, |x| (0.0..=1e18).contains(&x), "must be >= 0 and <= 1e18")?,
        };
        SkyKind::Image { path: file_path(&image)?, scale }
    } else {
        if let Some(f) = s.get("scale") {
            return Err(f.err(format_args!("only applies to {}", s.field_path("image"))));
        }
        if s.get("zenith").is_none() && s.get("horizon").is_none() {
            return Err(s.err(format!(
                "{} needs {}, or {} and {}",
                s.path,
                s.field_path("image"),
                s.field_path("zenith"),
                s.field_path("horizon")
            )));
        }
        SkyKind::Gradient {
            zenith: s.required("zenith")?.rgb()?,
            horizon: s.required("horizon")?.rgb()?,
        }
    };
    Ok(SkyDesc { kind, origin: s.origin(0) })
}

fn parse_material(
    s: &Section<'_, '_>,
    index: usize,
    earlier: &[MaterialDesc],
    textures: &[TextureDesc],
) -> Res<MaterialDesc> {
    let kind = s.required("type")?.one_of(
        "type",
        &["diffuse", "mirror", "dielectric", "emissive", "phong", "metal", "rough_dielectric"],
    )?;
    let fields: &[&str] = match kind {
        "metal" => &["name", "type", "reflectance", "roughness", "normal_map"],
        "rough_dielectric" => &["name", "type", "ior", "roughness"],
        "diffuse" => &["name", "type", "albedo", "normal_map"],
        "mirror" => &["name", "type", "reflectance", "normal_map"],
        "dielectric" => &["name", "type", "ior", "absorption"],
        "emissive" => &["name", "type", "radiance", "two_sided"],
        _ => &["name", "type", "albedo", "specular", "exponent", "normal_map"],
    };
    s.check_fields(fields)?;
    let name = unique_name(s, "materials", earlier.iter().map(|m| m.name.as_str()))?;
    let kind = match kind {
        "diffuse" => {
            MaterialKind::Diffuse { albedo: s.reflectance_or("albedo", Rgb::splat(0.8), textures)? }
        }
        "mirror" => MaterialKind::Mirror {
            reflectance: s.reflectance_or("reflectance", Rgb::ONE, textures)?,
        },
        "dielectric" => MaterialKind::Dielectric {
            ior: match s.get("ior") {
                None => 1.5,
                Some(f) => checked(&f, |x| x > 0.0, "must be > 0")?,
            },
            absorption: s.rgb_or("absorption", Rgb::ZERO)?,
        },
        "metal" => MaterialKind::Metal {
            reflectance: s.reflectance_or("reflectance", Rgb::ONE, textures)?,
            roughness: roughness(s)?,
        },
        "rough_dielectric" => MaterialKind::RoughDielectric {
            ior: match s.get("ior") {
                None => 1.5,
                Some(f) => checked(&f, |x| x > 0.0, "must be > 0")?,
            },
            roughness: roughness(s)?,
        },
        "emissive" => MaterialKind::Emissive {
            radiance: s.required("radiance")?.rgb()?,
            two_sided: s.bool_or("two_sided", false)?,
        },
        _ => MaterialKind::Phong {
            albedo: s.reflectance_or("albedo", Rgb::splat(0.8), textures)?,
            specular: s.reflectance_rgb_or("specular", Rgb::splat(0.2))?,
            exponent: match s.get("exponent") {
                None => 32.0,
                // Above 1e6 the lobe is a mirror to f32 precision, and its normalisation
                // `(exponent + 2) / 2pi` times `cos^exponent` becomes inf * 0 = NaN.
                Some(f) => checked(&f, |x| (0.0..=1e6).contains(&x), "must be >= 0 and <= 1e6")?,
            },
        },
    };
    let normal_map = match s.get("normal_map") {
        None => None,
        Some(f) => {
            let name = f.str()?;
            match textures.iter().find(|t| t.name == name) {
                None => return Err(f.err_colon(format_args!("unknown texture {name:?}"))),
                Some(TextureDesc { kind: TextureKind::Image { .. }, .. }) => Some(name.to_string()),
                Some(_) => {
                    return Err(f.err_colon(format_args!("{name:?} is not an image texture")));
                }
            }
        }
    };
    Ok(MaterialDesc { name, kind, normal_map, origin: s.origin(index) })
}

/// `roughness` of the 1.1 materials: in [0, 1], 0.5 when not written.
fn roughness(s: &Section<'_, '_>) -> Res<f32> {
    match s.get("roughness") {
        None => Ok(0.5),
        Some(f) => checked(&f, |x| (0.0..=1.0).contains(&x), "must be in [0, 1]"),
    }
}

fn parse_object(s: &Section<'_, '_>, index: usize, materials: &[MaterialDesc]) -> Res<ObjectDesc> {
    let ty = s.required("type")?;
    let kind = ty.one_of(
        "type",
        &["sphere", "plane", "triangle", "quad", "box", "cylinder", "torus", "mesh", "fractal"],
    )?;
    let shape_fields: &[&str] = match kind {
        "sphere" => &["center", "radius"],
        "plane" => &["normal", "offset"],
        "triangle" => &["vertices"],
        "quad" => &["corner", "edge_u", "edge_v"],
        "box" => &["min", "max"],
        "cylinder" => &["base", "top", "radius"],
        "torus" => &["center", "axis", "major_radius", "minor_radius"],
        "fractal" => &["kind", "center", "scale", "iterations"],
        "mesh" => &["path", "translate", "scale", "rotate_y"],
        _ => return Err(ty.err(format_args!("{kind:?} is not supported yet"))),
    };
    let fields: Vec<&str> = ["type", "material"].iter().chain(shape_fields).copied().collect();
    s.check_fields(&fields)?;

    // 1.1: a mesh without `material` takes its materials from its file (glTF, or OBJ
    // with MTL); the empty name says so to the build stage.
    let material = match s.get("material") {
        None if kind == "mesh" => "",
        _ => {
            let material_field = s.required("material")?;
            let material = material_field.str()?;
            if !materials.iter().any(|m| m.name == material) {
                return Err(material_field.err_colon(format_args!("unknown material {material:?}")));
            }
            material
        }
    };

    let shape = match kind {
        "sphere" => ShapeDesc::Sphere {
            center: s.required("center")?.vec3()?,
            radius: checked(&s.required("radius")?, |x| x > 0.0, "must be > 0")?,
        },
        "plane" => ShapeDesc::Plane {
            normal: s.required("normal")?.nonzero_vec3()?,
            offset: s.number_or("offset", 0.0)?,
        },
        "triangle" => {
            let v = s.required("vertices")?.points(3)?;
            ShapeDesc::Triangle { vertices: [v[0], v[1], v[2]] }
        }
        "quad" => ShapeDesc::Quad {
            corner: s.required("corner")?.vec3()?,
            edge_u: s.required("edge_u")?.vec3()?,
            edge_v: s.required("edge_v")?.vec3()?,
        },
        "cylinder" => {
            let base = s.required("base")?.vec3()?;
            let top_field = s.required("top")?;
            let top = top_field.vec3()?;
            if top == base {
                return Err(top_field.err("must differ from base"));
            }
            let radius = checked(&s.required("radius")?, |x| x > 0.0, "must be > 0")?;
            ShapeDesc::Cylinder { base, top, radius }
        }
        "torus" => {
            let center = s.required("center")?.vec3()?;
            let axis = s.required("axis")?.direction()?;
            let major_radius = checked(&s.required("major_radius")?, |x| x > 0.0, "must be > 0")?;
            let minor_field = s.required("minor_radius")?;
            let minor_radius = checked(&minor_field, |x| x > 0.0, "must be > 0")?;
            // A horn or spindle torus passes through its own axis: its inside is not the
            // tube's, and its normal is undefined where the tube meets itself.
            if minor_radius >= major_radius {
                return Err(minor_field
                    .err("must be < major_radius (horn and spindle tori are not supported)"));
            }
            ShapeDesc::Torus { center, axis, major_radius, minor_radius }
        }
        "fractal" => {
            let kind = match s.get("kind") {
                None => FractalKind::Menger,
                Some(f) => {
                    // The only kind so far; the list is where more will go.
                    f.one_of("kind", &["menger"])?;
                    FractalKind::Menger
                }
            };
            ShapeDesc::Fractal {
                kind,
                center: s.required("center")?.vec3()?,
                scale: checked(&s.required("scale")?, |x| x > 0.0, "must be > 0")?,
                iterations: s.uint_or("iterations", 4, 0, u64::from(MAX_FRACTAL_ITERATIONS))?
                    as u32,
            }
        }
        "mesh" => parse_mesh(s)?,
        _ => {
            let min: Vec3 = s.required("min")?.vec3()?;
            let max_field = s.required("max")?;
            let max = max_field.vec3()?;
            if !min.cmplt(max).all() {
                return Err(max_field.err("must be > min on every axis"));
            }
            ShapeDesc::Box { min, max }
        }
    };
    super::extent::shape(s, &shape)?;
    Ok(ObjectDesc { shape, material: material.to_string(), origin: s.origin(index) })
}

/// The fields of a `"mesh"` object (the file itself is read when the scene is built).
fn parse_mesh(s: &Section<'_, '_>) -> Res<ShapeDesc> {
    let path_field = s.required("path")?;
    let path = path_field.str()?;
    if path.is_empty() {
        return Err(path_field.err("must not be empty"));
    }
    let scale = match s.get("scale") {
        None => Vec3::ONE,
        Some(f) => {
            let v = match f.value.get_ref().as_array() {
                Some(_) => f.vec3()?,
                None => Vec3::splat(f.number()?),
            };
            if v.min_element() <= 0.0 {
                return Err(f.err("must be > 0"));
            }
            v
        }
    };
    Ok(ShapeDesc::Mesh {
        path: path.into(),
        translate: s.vec3_or("translate", Vec3::ZERO)?,
        scale,
        rotate_y: s.number_or("rotate_y", 0.0)?,
    })
}
