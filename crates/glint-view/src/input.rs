//! Input: the keys with a meaning in the viewer, the inputs the window sends, the help
//! text for every key, and which of the movement keys are held.

use crate::controller::Motion;

/// A key with a meaning in the viewer (the window maps physical keys to these).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Key {
    Forward,
    Back,
    Left,
    Right,
    Up,
    Down,
    TurnLeft,
    TurnRight,
    LookUp,
    LookDown,
    /// N down: more rays in the 2D view.
    MoreRays,
    /// N up: fewer rays in the 2D view.
    FewerRays,
    FovDown,
    FovUp,
    NextMode,
    PathTracing,
    Help,
    FitView,
    ResetCamera,
    ClearPick,
    /// Play or stop the scene's `[animation]`.
    Play,
    Quit,
}

/// The keys that act while held, in the order of [`HeldKeys`]' flags.
const HELD: [Key; 10] = [
    Key::Forward,
    Key::Back,
    Key::Left,
    Key::Right,
    Key::Up,
    Key::Down,
    Key::TurnLeft,
    Key::TurnRight,
    Key::LookUp,
    Key::LookDown,
];

/// Every key and what it does, for the help overlay and `--help`.
pub const KEYS: &[(&str, &str)] = &[
    ("W A S D", "move forward, left, back, right"),
    ("R / Space", "move up"),
    ("F / Shift", "move down"),
    ("arrow keys", "turn left/right, look up/down"),
    ("left drag", "turn (in the 3D view)"),
    ("left click", "inspect that pixel's ray tree"),
    ("Backspace", "clear the inspected pixel"),
    ("+ / -", "N up / down: the 2D view draws every Nth ray"),
    ("[ / ]", "field of view narrower / wider"),
    ("Tab", "cycle: shaded, normals, depth, NaN check, cost"),
    ("P", "Whitted / path tracing"),
    ("wheel", "zoom the 2D view at the cursor"),
    ("right drag", "pan the 2D view"),
    ("0", "fit the 2D view to the scene"),
    ("C", "back to the scene file's camera"),
    ("K", "play / stop the scene's [animation]"),
    ("H", "show or hide this help"),
    ("Esc / Q", "quit"),
];

/// Input from the window, in window pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Input {
    Press(Key),
    Release(Key),
    /// Focus left the window: held keys will not report their release.
    ReleaseAll,
    /// A left drag over the 3D view, in pixels since the last one.
    Drag {
        dx: f32,
        dy: f32,
    },
    /// A left click (no drag) at a window position.
    Click {
        x: f32,
        y: f32,
    },
    /// Mouse wheel over a window position, in lines (positive zooms in).
    Wheel {
        x: f32,
        y: f32,
        lines: f32,
    },
    /// A right drag, in pixels since the last one.
    Pan {
        dx: f32,
        dy: f32,
    },
}

/// Which of the keys that act while held are down.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HeldKeys([bool; HELD.len()]);

impl HeldKeys {
    /// Notes a press (`down`) or release of `key`; returns whether it is a held key.
    pub fn set(&mut self, key: Key, down: bool) -> bool {
        match HELD.iter().position(|&k| k == key) {
            Some(i) => {
                self.0[i] = down;
                true
            }
            None => false,
        }
    }

    /// Releases every key (focus left the window: their releases will not arrive).
    pub fn release_all(&mut self) {
        self.0 = [false; HELD.len()];
    }

    /// Whether any is down.
    pub fn any(&self) -> bool {
        self.0.iter().any(|&h| h)
    }

    fn down(&self, key: Key) -> f32 {
        f32::from(u8::from(HELD.iter().position(|&k| k == key).is_some_and(|i| self.0[i])))
    }

    /// The motion the held keys ask for: -1, 0 or 1 on each axis (opposite keys cancel).
    pub fn motion(&self) -> Motion {
        let h = |k: Key| self.down(k);
        Motion {
            forward: h(Key::Forward) - h(Key::Back),
            right: h(Key::Right) - h(Key::Left),
            up: h(Key::Up) - h(Key::Down),
            yaw: h(Key::TurnRight) - h(Key::TurnLeft),
            pitch: h(Key::LookUp) - h(Key::LookDown),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn held_keys_add_up_to_a_motion_and_opposites_cancel() {
        let mut h = HeldKeys::default();
        assert!(!h.any());
        assert!(h.set(Key::Forward, true));
        assert!(h.set(Key::TurnLeft, true));
        assert!(!h.set(Key::Help, true), "not a held key");
        let m = h.motion();
        assert_eq!((m.forward, m.right, m.up, m.yaw, m.pitch), (1.0, 0.0, 0.0, -1.0, 0.0));
        h.set(Key::Back, true);
        assert_eq!(h.motion().forward, 0.0, "forward and back cancel");
        h.set(Key::Forward, false);
        assert_eq!(h.motion().forward, -1.0);
        h.release_all();
        assert!(!h.any());
        assert_eq!(h.motion().yaw, 0.0);
    }

    #[test]
    fn every_key_has_a_help_line() {
        for key in ["W A S D", "Tab", "P", "Esc / Q", "left click"] {
            assert!(KEYS.iter().any(|(k, _)| *k == key), "{key}");
        }
        let tab = KEYS.iter().find(|(k, _)| *k == "Tab").unwrap().1;
        assert!(tab.contains("cost") && tab.contains("NaN"), "{tab}");
    }
}
