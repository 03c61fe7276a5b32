//! The first-person camera controller: keys held and mouse drags become a camera, with
//! motion in units per second so the speed does not depend on the frame rate.

use glint::desc::CameraDesc;
use glint::math::Vec3;

/// The highest pitch, in degrees: looking straight up or down would make the view
/// direction parallel to `up` and the camera basis undefined.
const MAX_PITCH: f32 = 89.0;
/// Rotation speed of the arrow keys, degrees per second.
const TURN_RATE: f32 = 90.0;
/// Rotation per pixel of a left-drag, degrees.
const DRAG_RATE: f32 = 0.25;
/// The longest step one frame may take, seconds: a stalled frame (a scene reload, the
/// window being dragged) must not teleport the camera.
pub const MAX_STEP: f32 = 0.1;
/// The field of view the `[` and `]` keys stay within, degrees.
pub const FOV_RANGE: (f32, f32) = (5.0, 150.0);

/// What the keys currently held ask for; each field is -1, 0 or 1.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// +1 forward (W), -1 back (S).
    pub forward: f32,
    /// +1 right (D), -1 left (A).
    pub right: f32,
    /// +1 up (R, Space), -1 down (F, Shift).
    pub up: f32,
    /// +1 turn right (Right arrow), -1 left.
    pub yaw: f32,
    /// +1 look up (Up arrow), -1 down.
    pub pitch: f32,
}

impl Motion {
    /// Whether any motion is asked for.
    pub fn is_moving(&self) -> bool {
        *self != Motion::default()
    }
}

/// A camera that moves like a first-person game's: yaw about the world's +y, pitch
/// clamped short of straight up or down.
#[derive(Clone, Debug)]
pub struct Controller {
    /// The camera as last built. Until the user moves it, it is the scene file's camera
    /// exactly, so a still view renders the same image as `glint render`.
    desc: CameraDesc,
    /// Degrees; 0 looks down -z, positive turns right (toward +x).
    yaw: f32,
    /// Degrees; positive looks up.
    pitch: f32,
    /// Units per second of W/A/S/D/R/F, scaled to the scene.
    pub speed: f32,
    /// The file's focus distance (by default, to its `look_at`), kept once `look_at` moves.
    focus: f32,
}

impl Controller {
    /// A controller starting at the scene's camera, moving at `speed` units per second.
    pub fn new(desc: &CameraDesc, speed: f32) -> Controller {
        let d = (desc.look_at - desc.position).normalize_or(Vec3::NEG_Z);
        let pitch = d.y.clamp(-1.0, 1.0).asin().to_degrees().clamp(-MAX_PITCH, MAX_PITCH);
        let yaw = d.x.atan2(-d.z).to_degrees();
        let speed = if speed.is_finite() && speed > 0.0 { speed } else { 1.0 };
        let focus = desc.focus_distance.unwrap_or((desc.look_at - desc.position).length());
        Controller { desc: desc.clone(), yaw, pitch, speed, focus }
    }

    /// The camera to render.
    pub fn camera(&self) -> &CameraDesc {
        &self.desc
    }

    /// Unit view direction from yaw and pitch.
    pub fn forward(&self) -> Vec3 {
        let (sy, cy) = self.yaw.to_radians().sin_cos();
        let (sp, cp) = self.pitch.to_radians().sin_cos();
        Vec3::new(sy * cp, sp, -cy * cp)
    }

    /// The view direction of the camera as it is (the file's own until it moves).
    pub fn direction(&self) -> Vec3 {
        (self.desc.look_at - self.desc.position).normalize_or(Vec3::NEG_Z)
    }

    /// Advances by `dt` seconds of `motion` (clamped to [`MAX_STEP`]); returns whether
    /// the camera changed.
    pub fn update(&mut self, motion: Motion, dt: f32) -> bool {
        if !motion.is_moving() || dt.is_nan() || dt <= 0.0 {
            return false;
        }
        let dt = dt.min(MAX_STEP);
        let turn = motion.yaw * TURN_RATE * dt;
        // Walking while turning follows an arc; stepping along the heading halfway
        // through the turn follows its chord, so long and short frames end up in
        // the same place.
        let heading = self.yaw + turn * 0.5;
        self.yaw += turn;
        self.pitch = (self.pitch + motion.pitch * TURN_RATE * dt).clamp(-MAX_PITCH, MAX_PITCH);
        // Walking stays level: W moves along the horizontal part of the view direction,
        // so looking down does not sink the camera into the floor.
        let (sy, cy) = heading.to_radians().sin_cos();
        let ahead = Vec3::new(sy, 0.0, -cy);
        let right = Vec3::new(cy, 0.0, sy);
        let step = (ahead * motion.forward + right * motion.right + Vec3::Y * motion.up)
            * (self.speed * dt);
        self.desc.position += step;
        self.rebuild();
        true
    }

    /// Rotates by a mouse drag of `dx`, `dy` pixels (right and down positive).
    pub fn drag(&mut self, dx: f32, dy: f32) -> bool {
        if (dx == 0.0 && dy == 0.0) || !dx.is_finite() || !dy.is_finite() {
            return false;
        }
        self.yaw += dx * DRAG_RATE;
        self.pitch = (self.pitch - dy * DRAG_RATE).clamp(-MAX_PITCH, MAX_PITCH);
        self.rebuild();
        true
    }

    /// Changes the vertical field of view by `delta` degrees, within [`FOV_RANGE`].
    pub fn change_fov(&mut self, delta: f32) -> bool {
        let fov = (self.desc.fov + delta).clamp(FOV_RANGE.0, FOV_RANGE.1);
        let changed = fov != self.desc.fov;
        self.desc.fov = fov;
        changed
    }

    /// Puts `look_at` one unit ahead along yaw and pitch, with +y up.
    fn rebuild(&mut self) {
        self.yaw = self.yaw.rem_euclid(360.0);
        self.desc.look_at = self.desc.position + self.forward();
        self.desc.up = Vec3::Y;
        // By default the focus distance is measured to look_at, which now moved: keep the
        // focus where the file put it.
        self.desc.focus_distance = Some(self.focus);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn walk() -> Motion {
        Motion { forward: 1.0, right: 0.5, up: -1.0, yaw: 1.0, pitch: 0.3 }
    }

    #[test]
    fn starts_at_the_scene_camera_exactly() {
        let desc = CameraDesc {
            position: Vec3::new(1.0, 2.0, 3.0),
            look_at: Vec3::new(0.0, 1.0, 0.0),
            ..CameraDesc::default()
        };
        let c = Controller::new(&desc, 1.0);
        assert_eq!(c.camera(), &desc);
        let d = (desc.look_at - desc.position).normalize();
        assert!((c.forward() - d).length() < 1e-5, "{:?} vs {d:?}", c.forward());
    }

    #[test]
    fn motion_does_not_depend_on_the_frame_rate() {
        let mut fast = Controller::new(&CameraDesc::default(), 2.0);
        let mut slow = fast.clone();
        for _ in 0..100 {
            fast.update(walk(), 0.005);
        }
        for _ in 0..5 {
            slow.update(walk(), 0.1);
        }
        // Half a second of walking (1.1 units) while turning 45 degrees: the same place
        // to half a percent of the distance, whether in 100 frames or 5 (without the
        // half-turn heading, 5 frames land 8 percent off).
        let (a, b) = (fast.camera(), slow.camera());
        assert!((a.position - b.position).length() < 5e-3, "{a:?} vs {b:?}");
        assert_relative_eq!(fast.yaw, slow.yaw, epsilon = 1e-3);
        assert_relative_eq!(fast.pitch, slow.pitch, epsilon = 1e-3);
    }

    #[test]
    fn w_walks_along_the_view_and_speed_is_units_per_second() {
        let mut c = Controller::new(&CameraDesc::default(), 3.0);
        assert!(c.update(Motion { forward: 1.0, ..Motion::default() }, 0.05));
        assert!((c.camera().position - Vec3::new(0.0, 0.0, -0.15)).length() < 1e-6);
        assert!((c.direction() - Vec3::NEG_Z).length() < 1e-6);
        // A long stall moves at most MAX_STEP seconds' worth.
        c.update(Motion { right: 1.0, ..Motion::default() }, 10.0);
        assert_relative_eq!(c.camera().position.x, 0.3, epsilon = 1e-6);
    }

    #[test]
    fn pitch_stops_short_of_the_poles_and_nothing_goes_non_finite() {
        let mut c = Controller::new(&CameraDesc::default(), 1.0);
        for _ in 0..100 {
            c.update(Motion { pitch: 1.0, ..Motion::default() }, 0.1);
        }
        assert!(c.pitch <= MAX_PITCH);
        assert!(!c.drag(f32::NAN, 1.0));
        assert!(!c.update(walk(), f32::NAN));
        let d = c.camera();
        assert!(d.position.is_finite() && d.look_at.is_finite());
        assert!(d.up.cross(d.look_at - d.position).length() > 1e-3);
        assert!(!c.change_fov(1000.0) || c.camera().fov == FOV_RANGE.1);
    }
}
