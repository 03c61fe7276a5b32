//! Adaptive resolution: while the camera moves, the 3D view renders at a lower resolution
//! when full frames take too long, and goes back to full resolution once the camera has
//! been still for a moment.

/// The 3D view's resolutions, full first; moving drops down this list when a frame
/// takes too long.
pub const LEVELS: [u32; 3] = [512, 256, 128];
/// While moving, a frame's render should take no more than this (30 frames per second
/// leaves the rest for the 2D view, the overlay and presenting).
pub const RENDER_BUDGET: f64 = 0.025;
/// The camera counts as still this long after it last changed: mouse drags arrive in
/// bursts, and a full-resolution frame between two of them would stall the drag.
pub const SETTLE: f32 = 0.15;

/// The resolution decisions of the 3D view.
#[derive(Clone, Debug)]
pub struct Adaptive {
    /// Seconds since the camera last changed.
    since_change: f32,
    moving: bool,
    /// The resolution used while moving, adapted to the render time.
    moving_res: u32,
}

impl Default for Adaptive {
    fn default() -> Self {
        Adaptive { since_change: f32::INFINITY, moving: false, moving_res: LEVELS[0] }
    }
}

impl Adaptive {
    /// Advances by `dt` seconds in which the camera `changed` or not; returns the
    /// resolution the next frame renders at and whether the moving state flipped.
    pub fn update(&mut self, changed: bool, dt: f32) -> (u32, bool) {
        if changed {
            self.since_change = 0.0;
        } else {
            self.since_change += dt.max(0.0);
        }
        let was_moving = self.moving;
        self.moving = self.since_change < SETTLE;
        (self.resolution(), was_moving != self.moving)
    }

    /// The resolution to render at now: the moving one while moving, else full.
    pub fn resolution(&self) -> u32 {
        if self.moving { self.moving_res } else { LEVELS[0] }
    }

    /// Whether the camera counts as moving.
    pub fn moving(&self) -> bool {
        self.moving
    }

    /// After a render of `seconds` while moving: one level down when it ran over its
    /// budget, one up when the next level (four times the pixels) would still fit with a
    /// margin of 30%, so that the level does not flip back and forth.
    pub fn adapt(&mut self, seconds: f64) {
        let level = LEVELS.iter().position(|&r| r == self.moving_res).unwrap_or(0);
        if seconds > RENDER_BUDGET && level + 1 < LEVELS.len() {
            self.moving_res = LEVELS[level + 1];
        } else if level > 0 && seconds * 4.0 < RENDER_BUDGET * 0.7 {
            self.moving_res = LEVELS[level - 1];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slow_frames_step_down_fast_ones_step_up_and_in_between_it_stays() {
        let mut a = Adaptive::default();
        assert_eq!(a.update(true, 0.0), (512, true), "a change starts moving at full size");
        a.adapt(0.030); // over the 25 ms budget
        assert_eq!(a.resolution(), 256);
        a.adapt(0.030);
        assert_eq!(a.resolution(), 128);
        a.adapt(0.030);
        assert_eq!(a.resolution(), 128, "the lowest level is the floor");
        // 4 ms: 4x the pixels would take 16 ms, under 0.7 * 25 = 17.5 ms: up.
        a.adapt(0.004);
        assert_eq!(a.resolution(), 256);
        // 5 ms: 4x = 20 ms is within the budget but not within the margin: stay.
        a.adapt(0.005);
        assert_eq!(a.resolution(), 256);
        a.adapt(0.001);
        a.adapt(0.001);
        assert_eq!(a.resolution(), 512, "the top level is the ceiling");
    }

    #[test]
    fn the_view_settles_to_full_resolution_after_the_settle_time() {
        let mut a = Adaptive::default();
        assert_eq!(a.update(false, 0.0), (512, false), "still from the start");
        a.update(true, 0.05);
        a.adapt(1.0);
        assert_eq!((a.resolution(), a.moving()), (256, true));
        // 0.1 s without change: still within SETTLE (0.15 s).
        assert_eq!(a.update(false, 0.1), (256, false));
        assert_eq!(a.update(false, 0.1), (512, true), "settled: full size, state flipped");
        assert!(!a.moving());
        // Moving again starts at the level moving last ended on.
        assert_eq!(a.update(true, 0.0), (256, true));
        // A negative dt (a clock step) does not count as time passing.
        assert_eq!(a.update(false, -5.0), (256, false));
    }
}
