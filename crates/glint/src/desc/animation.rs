//! `[animation]`: frames, a frame rate and camera keyframes, interpolated smoothly.
//!
//! ```toml
//! [animation]
//! frames = 48          # frames 0 to 47, required
//! fps = 24             # frame K shows time K / fps seconds; default 24
//!
//! [[animation.camera]] # at least one key, in increasing time
//! time = 0             # seconds, >= 0, required
//! position = [0, 1, 4] # each of these three defaults to [camera]'s
//! look_at = [0, 0, 0]
//! fov = 40
//! ```
//!
//! Between keys each of position, look_at and fov follows a cubic Hermite curve whose
//! tangent at an inner key is the Catmull-Rom one for uneven spacing,
//! `(p[i+1] - p[i-1]) / (t[i+1] - t[i-1])`, so the motion passes through every key with
//! no kink. At the first and last key the tangent is zero, and before the first and after
//! the last key the camera holds still there: the ends are held, and the camera eases
//! into and out of the hold instead of stopping dead. `up`, `aperture` and
//! `focus_distance` stay [camera]'s (a `focus_distance` left out follows `look_at`).
//!
//! Every frame's camera is checked when the file is read, so `--frame K` cannot fail on
//! a camera the interpolation made degenerate.

use super::fields::{Ctx, Res, Section};
use super::{CameraDesc, SceneError};
use crate::math::Vec3;

/// The most frames an animation may have: over an hour at 240 fps, and checking every
/// frame's camera at parse time stays well under a second.
pub const MAX_FRAMES: u32 = 1_000_000;

/// `sin` of the smallest angle allowed between `up` and a frame's view (as for `[camera]`).
const MIN_UP_SIN: f64 = 1e-4;

/// `[animation]`.
#[derive(Clone, Debug, PartialEq)]
pub struct AnimationDesc {
    pub frames: u32,
    pub fps: f32,
    /// In strictly increasing time; at least one.
    pub keys: Vec<CameraKey>,
    /// Line of the `[animation]` header.
    pub line: u32,
}

/// One `[[animation.camera]]` entry, with `[camera]`'s values filled in where left out.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraKey {
    /// Seconds.
    pub time: f32,
    pub position: Vec3,
    pub look_at: Vec3,
    pub fov: f32,
    pub line: u32,
}

impl AnimationDesc {
    /// The time frame `frame` shows, in seconds.
    pub fn time(&self, frame: u32) -> f32 {
        (f64::from(frame) / f64::from(self.fps)) as f32
    }

    /// The camera of frame `frame`: `base` (the `[camera]` table) with the interpolated
    /// position, look_at and fov.
    pub fn camera(&self, base: &CameraDesc, frame: u32) -> CameraDesc {
        let t = self.time(frame);
        let (position, look_at, fov) = self.sample(t);
        CameraDesc { position, look_at, fov, ..base.clone() }
    }

    /// Position, look_at and fov at time `t`.
    pub fn sample(&self, t: f32) -> (Vec3, Vec3, f32) {
        let keys = &self.keys;
        let first = &keys[0];
        let last = &keys[keys.len() - 1];
        if t <= first.time {
            return (first.position, first.look_at, first.fov);
        }
        if t >= last.time {
            return (last.position, last.look_at, last.fov);
        }
        // keys[i].time <= t < keys[i + 1].time.
        let i = keys.partition_point(|k| k.time <= t) - 1;
        let (a, b) = (&keys[i], &keys[i + 1]);
        let h = b.time - a.time;
        let u = (t - a.time) / h;
        let tangent = |j: usize, get: &dyn Fn(&CameraKey) -> Vec3| -> Vec3 {
            if j == 0 || j == keys.len() - 1 {
                Vec3::ZERO
            } else {
                (get(&keys[j + 1]) - get(&keys[j - 1])) / (keys[j + 1].time - keys[j - 1].time)
            }
        };
        // Hermite basis.
        let (u2, u3) = (u * u, u * u * u);
        let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
        let h10 = u3 - 2.0 * u2 + u;
        let h01 = -2.0 * u3 + 3.0 * u2;
        let h11 = u3 - u2;
        let curve = |get: &dyn Fn(&CameraKey) -> Vec3| {
            get(a) * h00
                + tangent(i, get) * (h10 * h)
                + get(b) * h01
                + tangent(i + 1, get) * (h11 * h)
        };
        let position = curve(&|k| k.position);
        let look_at = curve(&|k| k.look_at);
        let fov = curve(&|k| Vec3::splat(k.fov)).x;
        (position, look_at, fov)
    }
}

/// Reads `[animation]` (the section `s`); `camera` is the parsed `[camera]`.
pub(super) fn parse_animation(
    ctx: &Ctx<'_>,
    s: &Section<'_, '_>,
    camera: &CameraDesc,
) -> Res<AnimationDesc> {
    s.check_fields(&["frames", "fps", "camera"])?;
    let frames = s.required("frames")?.uint(1, u64::from(MAX_FRAMES))? as u32;
    let fps = match s.get("fps") {
        None => 24.0,
        Some(f) => {
            let fps = f.number()?;
            if fps > 0.0 { fps } else { return Err(f.err("must be > 0")) }
        }
    };
    let field = s.required("camera")?;
    let Some(items) = field.value.get_ref().as_array() else {
        return Err(field.err("must be an array of tables ([[animation.camera]])"));
    };
    if items.is_empty() {
        return Err(field.err("must have at least one key"));
    }
    let mut keys: Vec<CameraKey> = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let k = Section::new(ctx, format!("{}[{i}]", s.field_path("camera")), item)?;
        k.check_fields(&["time", "position", "look_at", "fov"])?;
        let time_field = k.required("time")?;
        let time = time_field.number()?;
        if time < 0.0 {
            return Err(time_field.err("must be >= 0"));
        }
        if let Some(prev) = keys.last()
            && time <= prev.time
        {
            return Err(time_field
                .err(format!("must be later than the previous key's time ({})", prev.time)));
        }
        let fov = match k.get("fov") {
            None => camera.fov,
            Some(f) => {
                let fov = f.number()?;
                if fov > 0.0 && fov < 180.0 {
                    fov
                } else {
                    return Err(f.err("must be > 0 and < 180"));
                }
            }
        };
        keys.push(CameraKey {
            time,
            position: k.vec3_or("position", camera.position)?,
            look_at: k.vec3_or("look_at", camera.look_at)?,
            fov,
            line: k.line,
        });
    }
    let animation = AnimationDesc { frames, fps, keys, line: s.line };
    check_frames(ctx, &animation, camera)?;
    Ok(animation)
}

/// Every frame's camera must be one `[camera]` would accept.
fn check_frames(ctx: &Ctx<'_>, a: &AnimationDesc, camera: &CameraDesc) -> Res<()> {
    let up = camera.up.as_dvec3().normalize();
    for frame in 0..a.frames {
        let t = a.time(frame);
        let c = a.camera(camera, frame);
        // The key a frame comes from is where to look: the last key at or before it.
        let key = a.keys.iter().rev().find(|k| k.time <= t).unwrap_or(&a.keys[0]);
        let err = |what: String| -> SceneError {
            ctx.err(key.line, format!("animation: frame {frame} (time {t} s): {what}"))
        };
        if !(c.position.is_finite() && c.look_at.is_finite() && c.fov.is_finite()) {
            return Err(err("the interpolated camera is not finite".into()));
        }
        let view = c.look_at.as_dvec3() - c.position.as_dvec3();
        if view.length() == 0.0 {
            return Err(err("the interpolated look_at equals the position".into()));
        }
        if view.normalize().cross(up).length() < MIN_UP_SIN {
            return Err(err("camera.up is parallel to the interpolated view direction".into()));
        }
        if !(c.fov > 0.0 && c.fov < 180.0) {
            return Err(err(format!(
                "the interpolated fov is {}, outside (0, 180): space the fov keys further \
                 apart or make them change less",
                c.fov
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(time: f32, x: f32, fov: f32) -> CameraKey {
        CameraKey {
            time,
            position: Vec3::new(x, 0.0, 0.0),
            look_at: Vec3::new(x, 0.0, -1.0),
            fov,
            line: 1,
        }
    }

    fn animation(keys: Vec<CameraKey>) -> AnimationDesc {
        AnimationDesc { frames: 100, fps: 10.0, keys, line: 1 }
    }

    #[test]
    fn two_keys_ease_in_and_out() {
        let a = animation(vec![key(1.0, 0.0, 40.0), key(2.0, 4.0, 60.0)]);
        // Held before the first and after the last key.
        assert_eq!(a.sample(0.0).0.x, 0.0);
        assert_eq!(a.sample(3.0).0.x, 4.0);
        assert_eq!(a.sample(3.0).2, 60.0);
        // Zero end tangents make it smoothstep 3u^2 - 2u^3: at u = 1/4, 5/32.
        assert!((a.sample(1.25).0.x - 4.0 * 5.0 / 32.0).abs() < 1e-6);
        assert!((a.sample(1.5).0.x - 2.0).abs() < 1e-6);
        assert!((a.sample(1.5).2 - 50.0).abs() < 1e-5);
        // Frame 15 at 10 fps is t = 1.5.
        let c = a.camera(&CameraDesc { aperture: 0.1, ..CameraDesc::default() }, 15);
        assert!((c.position.x - 2.0).abs() < 1e-6 && c.aperture == 0.1);
    }

    #[test]
    fn inner_keys_use_catmull_rom_tangents() {
        // x = 0, 1, 2 at t = 0, 1, 2: the inner tangent is (2 - 0) / 2 = 1. On [1, 2] at
        // u = 1/2: h00 1/2, h10 1/8, h01 1/2, h11 -1/8 -> 1/2 + 1/8 + 1 - 0 = 1.625.
        let a = animation(vec![key(0.0, 0.0, 40.0), key(1.0, 1.0, 40.0), key(2.0, 2.0, 40.0)]);
        assert!((a.sample(1.5).0.x - 1.625).abs() < 1e-6);
        // Through the keys exactly.
        assert_eq!(a.sample(1.0).0.x, 1.0);
        // Uneven spacing: x = 0, 1, 4 at t = 0, 1, 3; inner tangent (4 - 0) / 3.
        // On [0, 1] at u = 1/2: 0 + 0 + 1/2 * 1 + (-1/8) * 1 * 4/3 = 1/2 - 1/6 = 1/3.
        let a = animation(vec![key(0.0, 0.0, 40.0), key(1.0, 1.0, 40.0), key(3.0, 4.0, 40.0)]);
        assert!((a.sample(0.5).0.x - 1.0 / 3.0).abs() < 1e-6);
    }

    #[test]
    fn one_key_holds_everywhere() {
        let a = animation(vec![key(0.5, 3.0, 30.0)]);
        for t in [0.0, 0.5, 7.0] {
            assert_eq!(a.sample(t), (Vec3::new(3.0, 0.0, 0.0), Vec3::new(3.0, 0.0, -1.0), 30.0));
        }
    }

    fn parse(text: &str) -> Result<crate::desc::SceneDesc, String> {
        crate::desc::parse_str(text, "a.toml".as_ref()).map_err(|e| e.to_string())
    }

    #[test]
    fn the_table_reads_back_with_camera_defaults() {
        let desc = parse(
            "[camera]\nposition = [0, 1, 5]\nfov = 35\n\n[animation]\nframes = 12\n\n\
             [[animation.camera]]\ntime = 0\nlook_at = [1, 0, 0]\n\n\
             [[animation.camera]]\ntime = 0.5\nposition = [2, 1, 5]\nfov = 50\n",
        )
        .unwrap();
        let a = desc.animation.unwrap();
        assert_eq!((a.frames, a.fps, a.line), (12, 24.0, 5));
        assert_eq!(a.keys.len(), 2);
        assert_eq!(a.keys[0].position, Vec3::new(0.0, 1.0, 5.0));
        assert_eq!((a.keys[0].fov, a.keys[0].line), (35.0, 8));
        assert_eq!(a.keys[1].look_at, Vec3::new(0.0, 0.0, -1.0));
        assert_eq!(a.keys[1].fov, 50.0);
        assert!(parse("").unwrap().animation.is_none());
    }

    #[test]
    fn errors_name_file_line_and_field() {
        let key = "[[animation.camera]]\ntime = 0\n";
        for (text, want) in [
            ("[animation]\nfps = 24\n".to_string(), "a.toml:1: animation.frames is required"),
            (format!("[animation]\nframes = 0\n{key}"), "a.toml:2: animation.frames"),
            (
                format!("[animation]\nframes = 2\nfps = 0\n{key}"),
                "a.toml:3: animation.fps must be > 0",
            ),
            (
                format!("[animation]\nframes = 2\nspeed = 1\n{key}"),
                "a.toml:3: animation.speed: unknown field",
            ),
            ("[animation]\nframes = 2\n".to_string(), "a.toml:1: animation.camera is required"),
            (
                format!("[animation]\nframes = 2\n{key}[[animation.camera]]\ntime = 0\n"),
                "a.toml:6: animation.camera[1].time must be later",
            ),
            (
                "[animation]\nframes = 2\n[[animation.camera]]\ntime = -1\n".to_string(),
                "a.toml:4: animation.camera[0].time must be >= 0",
            ),
            (
                format!("[animation]\nframes = 2\n{key}fov = 180\n"),
                "a.toml:5: animation.camera[0].fov must be > 0 and < 180",
            ),
            (
                format!("[animation]\nframes = 2\n{key}roll = 3\n"),
                "a.toml:5: animation.camera[0].roll: unknown field",
            ),
        ] {
            let message = parse(&text).unwrap_err();
            assert!(message.starts_with(want), "{text:?}: {message}");
        }
    }

    #[test]
    fn a_degenerate_interpolated_camera_is_refused_with_its_frame() {
        // Position moves from z = 2 to z = -2 while look_at stays at the origin: at
        // t = 0.5 (frame 12 at 24 fps) the camera sits on its target.
        let text = "[animation]\nframes = 25\n\
                    [[animation.camera]]\ntime = 0\nposition = [0, 0, 2]\nlook_at = [0, 0, 0]\n\
                    [[animation.camera]]\ntime = 1\nposition = [0, 0, -2]\nlook_at = [0, 0, 0]\n";
        let message = parse(text).unwrap_err();
        assert!(message.starts_with("a.toml:3: animation: frame 12"), "{message}");
        assert!(message.contains("look_at equals the position"), "{message}");
        // With 12 frames, frame 12 does not exist and nothing is wrong.
        assert!(parse(&text.replace("frames = 25", "frames = 12")).is_ok());
    }
}
