//! The world-to-screen transform of the 2D view (fit, zoom, pan, scale bar) and the
//! clipping of rays and lines to its square.
//!
//! The view looks down from above: world `x` runs to the right and world `-z` up the
//! screen, so a camera looking down `-z` (the scene format's default) looks up.

use glam::Vec2;

/// The smallest and largest zoom, in pixels per world unit: beyond these, float
/// precision in the transform (not the scene) would decide what is drawn.
const SCALE_RANGE: (f32, f32) = (1e-4, 1e7);

/// A square viewport of `size` pixels showing the world around `center`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// The top-down world point `(x, z)` at the middle of the square.
    pub center: Vec2,
    /// Pixels per world unit.
    pub scale: f32,
    /// Side of the square in pixels.
    pub size: f32,
}

impl View {
    /// A view of `size` pixels that shows `min..max` (top-down), with a margin.
    pub fn fit(min: Vec2, max: Vec2, size: f32) -> View {
        let extent = (max - min).max_element();
        // A scene of one point (or nothing but planes) still gets a sensible window.
        let extent = if extent.is_finite() && extent > 1e-6 { extent } else { 10.0 };
        let center = (min + max) * 0.5;
        let center = if center.is_finite() { center } else { Vec2::ZERO };
        let scale = (size * 0.85 / extent).clamp(SCALE_RANGE.0, SCALE_RANGE.1);
        View { center, scale, size }
    }

    /// Screen pixel coordinates (origin top-left, y down) of a top-down world point.
    #[inline]
    pub fn to_screen(&self, p: Vec2) -> Vec2 {
        (p - self.center) * self.scale + Vec2::splat(self.size * 0.5)
    }

    /// The top-down world point under screen position `s`.
    #[inline]
    pub fn to_world(&self, s: Vec2) -> Vec2 {
        (s - Vec2::splat(self.size * 0.5)) / self.scale + self.center
    }

    /// Zooms by `factor` (above 1 magnifies) keeping the world point under `at` in place.
    pub fn zoom_at(&mut self, at: Vec2, factor: f32) {
        if !(factor.is_finite() && factor > 0.0 && at.is_finite()) {
            return;
        }
        let fixed = self.to_world(at);
        self.scale = (self.scale * factor).clamp(SCALE_RANGE.0, SCALE_RANGE.1);
        self.center = fixed - (at - Vec2::splat(self.size * 0.5)) / self.scale;
    }

    /// Moves the picture by `delta` screen pixels (a drag to the right moves it right).
    pub fn pan(&mut self, delta: Vec2) {
        if delta.is_finite() {
            self.center -= delta / self.scale;
        }
    }

    /// A round length for the scale bar (1, 2 or 5 times a power of ten world units)
    /// drawn between about 60 and 150 pixels, and its length in pixels.
    pub fn scale_bar(&self) -> (f32, f32) {
        let target = 100.0 / self.scale;
        let power = 10f32.powf(target.log10().floor());
        let step = [1.0, 2.0, 5.0, 10.0]
            .into_iter()
            .map(|m| m * power)
            .min_by(|a, b| (a / target).ln().abs().total_cmp(&(b / target).ln().abs()))
            .unwrap_or(power);
        (step, step * self.scale)
    }
}

/// The part `[t0, t1]` of the parameter range `[lo, hi]` for which `o + t * d` lies in
/// the square `[0, size]^2`, or `None` when none of it does (Liang-Barsky). `hi` may be
/// infinite (a ray that escaped); `lo` is where the ray starts, so a ray is never drawn
/// behind its origin.
pub fn clip(o: Vec2, d: Vec2, lo: f32, hi: f32, size: f32) -> Option<(f32, f32)> {
    let (mut t0, mut t1) = (lo, hi);
    if !(o.is_finite() && d.is_finite()) || t0.is_nan() || t1.is_nan() {
        return None;
    }
    for (p, q) in [(-d.x, o.x), (d.x, size - o.x), (-d.y, o.y), (d.y, size - o.y)] {
        if p == 0.0 {
            // Parallel to this edge: inside its half-plane throughout, or never.
            if q < 0.0 {
                return None;
            }
            continue;
        }
        let r = q / p;
        if p < 0.0 {
            t0 = t0.max(r);
        } else {
            t1 = t1.min(r);
        }
    }
    (t0 <= t1 && t0.is_finite() && t1.is_finite()).then_some((t0, t1))
}

/// The segment `a..b` clipped to the square, or `None` when it lies outside.
pub fn clip_segment(a: Vec2, b: Vec2, size: f32) -> Option<(Vec2, Vec2)> {
    let d = b - a;
    clip(a, d, 0.0, 1.0, size).map(|(t0, t1)| (a + d * t0, a + d * t1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_shows_the_bounds_and_screen_and_world_are_inverse() {
        let v = View::fit(Vec2::new(-2.0, -7.0), Vec2::new(2.0, 1.0), 512.0);
        for p in [Vec2::new(-2.0, -7.0), Vec2::new(2.0, 1.0)] {
            let s = v.to_screen(p);
            assert!(s.min_element() >= 0.0 && s.max_element() <= 512.0, "{s:?}");
            assert!((v.to_world(s) - p).length() < 1e-5);
        }
        // -z is up the screen.
        assert!(v.to_screen(Vec2::new(0.0, -7.0)).y < v.to_screen(Vec2::new(0.0, 1.0)).y);
        let degenerate = View::fit(Vec2::ONE, Vec2::ONE, 512.0);
        assert!(degenerate.scale.is_finite() && degenerate.scale > 0.0);
    }

    #[test]
    fn zoom_keeps_the_point_under_the_cursor_and_pan_follows_the_drag() {
        let mut v = View::fit(Vec2::ZERO, Vec2::splat(10.0), 512.0);
        let at = Vec2::new(100.0, 400.0);
        let before = v.to_world(at);
        v.zoom_at(at, 1.7);
        assert!((v.to_world(at) - before).length() < 1e-4);
        let p = Vec2::new(3.0, 4.0);
        let s = v.to_screen(p);
        v.pan(Vec2::new(10.0, -5.0));
        assert!((v.to_screen(p) - (s + Vec2::new(10.0, -5.0))).length() < 1e-3);
        v.zoom_at(at, f32::NAN);
        v.zoom_at(at, 1e30);
        assert!(v.scale.is_finite());
    }

    #[test]
    fn the_scale_bar_is_a_round_length_of_reasonable_size() {
        for scale in [0.013, 1.0, 37.0, 51.2, 800.0, 123456.0] {
            let v = View { center: Vec2::ZERO, scale, size: 512.0 };
            let (len, px) = v.scale_bar();
            assert!((60.0..=160.0).contains(&px), "{scale}: {len} is {px} px");
            let mantissa = len / 10f32.powf(len.log10().floor());
            assert!([1.0, 2.0, 5.0, 10.0].iter().any(|m| (mantissa - m).abs() < 1e-3), "{len}");
        }
    }

    #[test]
    fn rays_are_clipped_to_the_square_and_never_behind_their_origin() {
        // From inside toward the right edge.
        let (t0, t1) = clip(Vec2::new(10.0, 10.0), Vec2::X, 0.0, f32::INFINITY, 100.0).unwrap();
        assert_eq!((t0, t1), (0.0, 90.0));
        // Starting outside and pointing away: nothing, even though the line crosses.
        assert!(clip(Vec2::new(-5.0, 50.0), -Vec2::X, 0.0, f32::INFINITY, 100.0).is_none());
        // Starting outside and pointing in: enters at the edge.
        let (t0, t1) = clip(Vec2::new(-5.0, 50.0), Vec2::X, 0.0, 20.0, 100.0).unwrap();
        assert_eq!((t0, t1), (5.0, 20.0));
        // A ray that ends before it reaches the square.
        assert!(clip(Vec2::new(-50.0, 50.0), Vec2::X, 0.0, 20.0, 100.0).is_none());
        // Degenerate and hostile input.
        assert!(clip(Vec2::new(200.0, 50.0), Vec2::ZERO, 0.0, 1.0, 100.0).is_none());
        assert!(clip(Vec2::NAN, Vec2::X, 0.0, 1.0, 100.0).is_none());
        let (a, b) = clip_segment(Vec2::new(-50.0, 50.0), Vec2::new(150.0, 50.0), 100.0).unwrap();
        assert_eq!((a, b), (Vec2::new(0.0, 50.0), Vec2::new(100.0, 50.0)));
    }
}
