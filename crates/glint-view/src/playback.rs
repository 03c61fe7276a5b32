//! Playing a scene's `[animation]` in the viewer: the K key starts and stops it, and
//! while it plays the camera is the animation's at the current frame, looping.
//!
//! Time advances by the frames' real `dt`, so it plays at the file's `fps` however fast
//! the viewer renders; the frame shown is the one `glint render --frame K` renders.

use glint::desc::{AnimationDesc, CameraDesc};

/// Where playback stands.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Playback {
    pub playing: bool,
    /// Seconds since frame 0, within one loop.
    pub time: f32,
    /// The frame last shown, to change the camera only when the frame changes.
    shown: Option<u32>,
}

impl Playback {
    /// Starts or stops playback; returns the note to show. Without an `[animation]`
    /// there is nothing to play, and the note says so.
    pub fn toggle(&mut self, animation: Option<&AnimationDesc>) -> String {
        let Some(a) = animation else {
            self.playing = false;
            return "no [animation] in this scene to play".to_string();
        };
        self.playing = !self.playing;
        self.shown = None;
        if self.playing {
            format!("playing {} frames at {} fps (K: stop)", a.frames, a.fps)
        } else {
            format!("stopped at frame {} (K: play; C: the file's camera)", self.frame(a))
        }
    }

    /// The frame at the current time.
    pub fn frame(&self, a: &AnimationDesc) -> u32 {
        ((self.time * a.fps) as u32).min(a.frames - 1)
    }

    /// Advances `dt` seconds; returns the camera to show when the frame changed.
    pub fn advance(
        &mut self,
        animation: Option<&AnimationDesc>,
        base: &CameraDesc,
        dt: f32,
    ) -> Option<CameraDesc> {
        let a = animation?;
        if !self.playing {
            return None;
        }
        if self.shown.is_some() {
            let length = a.frames as f32 / a.fps;
            self.time = (self.time + dt.max(0.0)) % length;
        }
        let frame = self.frame(a);
        if self.shown == Some(frame) {
            return None;
        }
        self.shown = Some(frame);
        Some(a.camera(base, frame))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glint::desc::CameraKey;
    use glint::math::Vec3;

    fn animation() -> AnimationDesc {
        let key = |time: f32, x: f32| CameraKey {
            time,
            position: Vec3::new(x, 0.0, 0.0),
            look_at: Vec3::new(x, 0.0, -1.0),
            fov: 40.0,
            line: 1,
        };
        AnimationDesc { frames: 10, fps: 5.0, keys: vec![key(0.0, 0.0), key(2.0, 8.0)], line: 1 }
    }

    #[test]
    fn plays_at_the_file_rate_and_loops() {
        let a = animation();
        let base = CameraDesc::default();
        let mut p = Playback::default();
        assert!(p.advance(Some(&a), &base, 0.1).is_none(), "stopped: no camera");
        assert!(p.toggle(Some(&a)).contains("10 frames at 5 fps"));
        // The first advance shows frame 0 at once.
        assert_eq!(p.advance(Some(&a), &base, 0.1).unwrap().position.x, 0.0);
        // 0.1 s at 5 fps stays in frame 0; 0.1 more reaches frame 1 (t = 0.2 s).
        assert!(p.advance(Some(&a), &base, 0.1).is_none());
        let c = p.advance(Some(&a), &base, 0.1).unwrap();
        assert_eq!(c, a.camera(&base, 1));
        // 10 frames at 5 fps loop after 2 s: 1.9 s more is t = 2.1 s -> 0.1 s, frame 0.
        let c = p.advance(Some(&a), &base, 1.9).unwrap();
        assert_eq!(p.frame(&a), 0);
        assert_eq!(c, a.camera(&base, 0));
        assert!(p.toggle(Some(&a)).contains("stopped at frame 0"));
        assert!(p.advance(Some(&a), &base, 0.5).is_none());
    }

    #[test]
    fn nothing_to_play_without_an_animation() {
        let mut p = Playback::default();
        assert!(p.toggle(None).contains("no [animation]"));
        assert!(!p.playing);
        assert!(p.advance(None, &CameraDesc::default(), 1.0).is_none());
    }
}
