use super::{Hit, SurfacePoint};
use crate::math::{Aabb, Ray, Vec3, gamma};
use glam::Vec2;
use std::f32::consts::PI;

use super::part::{CYLINDER_BASE as BASE_CAP, CYLINDER_SIDE as SIDE, CYLINDER_TOP as TOP_CAP};

/// A capped cylinder around the segment from `base` to `top`: a convex solid, correct for
/// rays from outside and from inside.
///
/// It is the intersection of an infinite cylinder and the slab between the two cap
/// planes, so a ray meets it on the overlap of the two parameter intervals, exactly as the
/// slab test of a box. That handles rays parallel to the axis or to the caps without a
/// special case per part.
#[derive(Clone, Debug, PartialEq)]
pub struct Cylinder {
    pub base: Vec3,
    /// Unit axis, from `base` toward `top`.
    pub axis: Vec3,
    /// Distance from `base` to `top`.
    pub height: f32,
    pub radius: f32,
    /// Reference direction across the axis where the angle `u` starts (see [`Cylinder::uv`]).
    u_ref: Vec3,
    /// `axis x u_ref`: the direction of a quarter turn.
    v_ref: Vec3,
}

/// The direction where angles around `axis` start: `normalize(axis x [0, 0, 1])`, or
/// `[1, 0, 0]` when the axis is along z. The plane's texture axis `U` of the scene format,
/// so that for the default axis +y it is +x and `u` matches the sphere's `phi`.
pub(crate) fn reference_direction(axis: Vec3) -> Vec3 {
    axis.cross(Vec3::Z).try_normalize().unwrap_or(Vec3::X)
}

impl Cylinder {
    /// `None` when `base == top`, when `top - base` overflows f32, or unless `radius > 0`.
    pub fn new(base: Vec3, top: Vec3, radius: f32) -> Option<Cylinder> {
        let a = (top - base).as_dvec3();
        let height = a.length();
        let axis = (a / height).as_vec3a();
        let height = height as f32;
        if !(height > 0.0 && height.is_finite() && axis.is_finite() && radius > 0.0) {
            return None;
        }
        let u_ref = reference_direction(axis);
        Some(Cylinder { base, axis, height, radius, u_ref, v_ref: axis.cross(u_ref) })
    }

    /// Entry and exit of the line `o + t d` through the solid, with the part of each, or
    /// `None` when the line misses it.
    #[inline]
    fn interval(&self, ray: &Ray) -> Option<((f32, u32), (f32, u32))> {
        let oc = ray.o - self.base;
        let oa = oc.dot(self.axis);
        let da = ray.d.dot(self.axis);
        // The slab between the caps.
        let (s0, s1, entry_cap, exit_cap) = if da == 0.0 {
            if !(0.0..=self.height).contains(&oa) {
                return None;
            }
            (f32::NEG_INFINITY, f32::INFINITY, SIDE, SIDE)
        } else {
            let ta = -oa / da;
            let tb = (self.height - oa) / da;
            if da > 0.0 { (ta, tb, BASE_CAP, TOP_CAP) } else { (tb, ta, TOP_CAP, BASE_CAP) }
        };
        // The infinite cylinder: a quadratic in the components across the axis.
        let op = oc - self.axis * oa;
        let dp = ray.d - self.axis * da;
        let a = dp.length_squared();
        let r2 = self.radius * self.radius;
        let (c0, c1) = if a == 0.0 {
            // Parallel to the axis: inside the tube everywhere or nowhere.
            if op.length_squared() > r2 {
                return None;
            }
            (f32::NEG_INFINITY, f32::INFINITY)
        } else {
            // As the sphere: the discriminant from the closest approach to the axis, the
            // second root by Vieta, so a thin cylinder far away keeps its digits.
            let half_b = op.dot(dp);
            let c = op.length_squared() - r2;
            let l = op - dp * (half_b / a);
            let disc = a * (r2 - l.length_squared());
            if disc < 0.0 {
                return None;
            }
            let q = -(half_b + disc.sqrt().copysign(half_b));
            let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
            if t0 <= t1 { (t0, t1) } else { (t1, t0) }
        };
        let (near, near_part) = if c0 >= s0 { (c0, SIDE) } else { (s0, entry_cap) };
        let (far, far_part) = if c1 <= s1 { (c1, SIDE) } else { (s1, exit_cap) };
        (near <= far).then_some(((near, near_part), (far, far_part)))
    }

    /// The nearest hit with `0 < t < t_max`: the entry, or the exit for a ray from inside.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        let ((near, near_part), (far, far_part)) = self.interval(ray)?;
        let (t, part) = if near > 0.0 { (near, near_part) } else { (far, far_part) };
        (t > 0.0 && t < t_max).then_some(Hit::with_part(t, 0.0, 0.0, part))
    }

    /// The exit only: the ray starts on the cylinder and goes in.
    #[inline]
    pub fn intersect_exit(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        let (_, (far, part)) = self.interval(ray)?;
        (far > 0.0 && far < t_max).then_some(Hit::with_part(far, 0.0, 0.0, part))
    }

    /// The hit point re-projected onto the side or cap it is on, and the outward normal.
    pub fn surface(&self, ray: &Ray, hit: &Hit) -> SurfacePoint {
        let q = ray.at(hit.t) - self.base;
        let along = q.dot(self.axis);
        let across = q - self.axis * along;
        // Re-project onto the part that was hit, so the error no longer grows with t.
        let (local, ng) = if hit.part == SIDE {
            let len = across.length();
            let n = if len > 0.0 { across / len } else { self.u_ref };
            (self.axis * along.clamp(0.0, self.height) + n * self.radius, n)
        } else {
            let len = across.length();
            let across = if len > self.radius { across * (self.radius / len) } else { across };
            if hit.part == TOP_CAP {
                (self.axis * self.height + across, self.axis)
            } else {
                (across, -self.axis)
            }
        };
        let p = self.base + local;
        let p_err = (self.base.abs() + local.abs()) * gamma(7);
        SurfacePoint::new(p, p_err, ng)
    }

    /// Texture coordinates and their tangents `(uv, dp/du, dp/dv)` at a point [`Self::surface`]
    /// found: computed only when a texture, a normal map or a footprint asks for them.
    pub fn uv_frame(&self, sp: &SurfacePoint, hit: &Hit) -> (Vec2, Vec3, Vec3) {
        let local = sp.p - self.base;
        let uv = self.uv(sp.p, hit);
        // The radial direction at the point; u turns it by 2 pi toward `axis x radial`.
        let across = local - self.axis * local.dot(self.axis);
        let rho = across.length();
        let radial = if rho > 0.0 { across / rho } else { self.u_ref };
        let around = self.axis.cross(radial);
        let (dpdu, dpdv) = if hit.part == SIDE {
            (around * (2.0 * PI * self.radius), self.axis * self.height)
        } else {
            // v is the distance from the axis over the radius.
            (around * (2.0 * PI * rho), radial * self.radius)
        };
        (uv, dpdu, dpdv)
    }

    /// `u` is the angle around the axis over 2 pi, from [`reference_direction`] toward
    /// `axis x reference`. On the side `v` is the height from `base` (0) to `top` (1); on
    /// the caps `v` is the distance from the axis over the radius (0 at the centre, 1 on
    /// the rim).
    pub fn uv(&self, p: Vec3, hit: &Hit) -> Vec2 {
        let q = p - self.base;
        let x = q.dot(self.u_ref);
        let y = q.dot(self.v_ref);
        let mut phi = y.atan2(x);
        if phi < 0.0 {
            phi += 2.0 * PI;
        }
        let v = if hit.part == SIDE {
            q.dot(self.axis) / self.height
        } else {
            (x * x + y * y).sqrt() / self.radius
        };
        Vec2::new(phi / (2.0 * PI), v.clamp(0.0, 1.0))
    }

    /// The tight axis-aligned box of the two cap disks.
    pub fn bounds(&self) -> Aabb {
        // A disk of radius r across unit axis a reaches r * sqrt(1 - a_i^2) along axis i.
        let e = (Vec3::ONE - self.axis * self.axis).max(Vec3::ZERO).sqrt() * self.radius;
        let top = self.base + self.axis * self.height;
        Aabb { min: self.base.min(top) - e, max: self.base.max(top) + e }
    }

    /// Side plus both caps.
    pub fn area(&self) -> f32 {
        2.0 * PI * self.radius * (self.height + self.radius)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_util::ray;
    use approx::assert_relative_eq;

    /// Radius 1 around the z axis, from z = -6 to z = -4.
    fn along_z() -> Cylinder {
        Cylinder::new(Vec3::new(0.0, 0.0, -6.0), Vec3::new(0.0, 0.0, -4.0), 1.0).unwrap()
    }

    /// Radius 0.5 around the y axis, from y = 0 to y = 2, centred at x = 0, z = -3.
    fn upright() -> Cylinder {
        Cylinder::new(Vec3::new(0.0, 0.0, -3.0), Vec3::new(0.0, 2.0, -3.0), 0.5).unwrap()
    }

    #[test]
    fn side_hit_from_outside() {
        let c = upright();
        let r = ray([0.0, 1.0, 0.0], [0.0, 0.0, -1.0]);
        let h = c.intersect(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 2.5, max_relative = 1e-6);
        let sp = c.surface(&r, &h);
        assert_relative_eq!(sp.ng.z, 1.0, max_relative = 1e-6);
        // Off-centre: the chord of a circle.
        let r = ray([0.3, 1.0, 0.0], [0.0, 0.0, -1.0]);
        let h = c.intersect(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 3.0 - 0.4, max_relative = 1e-6);
    }

    #[test]
    fn caps_along_the_axis() {
        let c = along_z();
        let r = ray([0.2, 0.3, 0.0], [0.0, 0.0, -1.0]);
        let h = c.intersect(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 4.0, max_relative = 1e-6);
        assert_eq!(c.surface(&r, &h).ng, Vec3::Z);
        // From the other side, the base cap faces -z.
        let r = ray([0.2, 0.3, -10.0], [0.0, 0.0, 1.0]);
        let h = c.intersect(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 4.0, max_relative = 1e-6);
        assert_eq!(c.surface(&r, &h).ng, -Vec3::Z);
        // Parallel to the axis but outside the tube.
        assert!(c.intersect(&ray([1.01, 0.0, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).is_none());
    }

    #[test]
    fn slanted_ray_through_a_cap_and_out_of_the_side() {
        let c = upright();
        // Down through the top cap at its centre, out of the side at 45 degrees.
        let r = ray([0.0, 3.0, -4.0], [0.0, -1.0, 1.0]);
        let h = c.intersect(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 1.0, max_relative = 1e-6);
        let sp = c.surface(&r, &h);
        assert_eq!(sp.ng, Vec3::Y);
        let into = Ray::new(sp.p, r.d);
        let e = c.intersect_exit(&into, f32::INFINITY).unwrap();
        assert_relative_eq!(e.t, 0.5, max_relative = 1e-5);
        let sp = c.surface(&into, &e);
        assert_relative_eq!(sp.ng.z, 1.0, max_relative = 1e-5);
        assert_relative_eq!(sp.p.y, 1.5, max_relative = 1e-5);
    }

    #[test]
    fn ray_parallel_to_the_caps() {
        let c = upright();
        // In the plane of the top cap: on the boundary, so inside the closed slab.
        assert!(c.intersect(&ray([0.0, 2.0, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).is_some());
        assert!(c.intersect(&ray([0.0, 2.001, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).is_none());
        assert!(c.intersect(&ray([0.0, -0.001, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).is_none());
    }

    #[test]
    fn hits_from_inside_are_the_exit_with_an_outward_normal() {
        let c = upright();
        let r = ray([0.0, 1.0, -3.0], [1.0, 0.0, 0.0]);
        let h = c.intersect(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 0.5, max_relative = 1e-6);
        assert_relative_eq!(c.surface(&r, &h).ng.x, 1.0, max_relative = 1e-6);
        let r = ray([0.1, 1.0, -3.0], [0.0, -1.0, 0.0]);
        let h = c.intersect(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 1.0, max_relative = 1e-6);
        assert_eq!(c.surface(&r, &h).ng, -Vec3::Y);
    }

    #[test]
    fn grazing_the_side_and_the_rim() {
        let c = upright();
        let h = c.intersect(&ray([0.4999, 1.0, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY);
        let half_chord = (0.25f32 - 0.4999 * 0.4999).sqrt();
        assert_relative_eq!(h.unwrap().t, 3.0 - half_chord, max_relative = 1e-4);
        assert!(c.intersect(&ray([0.5001, 1.0, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).is_none());
        // Just above the top rim, going down past it, misses; just inside hits the cap.
        assert!(c.intersect(&ray([0.5001, 3.0, -3.0], [0.0, -1.0, 0.0]), f32::INFINITY).is_none());
        let h = c.intersect(&ray([0.4999, 3.0, -3.0], [0.0, -1.0, 0.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 1.0, max_relative = 1e-6);
    }

    #[test]
    fn behind_and_t_max() {
        let c = upright();
        assert!(c.intersect(&ray([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]), f32::INFINITY).is_none());
        assert!(c.intersect(&ray([0.0, 1.0, 0.0], [0.0, 0.0, -1.0]), 2.4).is_none());
    }

    #[test]
    fn arbitrary_axis_and_far_away() {
        let base = Vec3::new(1.0e4, 1.0e4, 0.0);
        let dir = Vec3::new(1.0, 1.0, 1.0).normalize();
        let c = Cylinder::new(base, base + dir * 3.0, 0.1).unwrap();
        // Straight at the middle of the side, across the axis.
        let mid = base + dir * 1.5;
        let across = dir.cross(Vec3::Z).normalize();
        let o = mid + across * 100.0;
        let r = Ray::new(o, -across);
        let h = c.intersect(&r, f32::INFINITY).unwrap();
        // Positions near 1e4 are only good to 1e-3 in f32: that, not the solver, is the limit.
        assert_relative_eq!(h.t, 100.0 - 0.1, max_relative = 3e-5);
        let sp = c.surface(&r, &h);
        assert!(sp.ng.dot(across) > 0.999);
    }

    #[test]
    fn degenerate_axes_are_refused() {
        assert!(Cylinder::new(Vec3::ONE, Vec3::ONE, 1.0).is_none());
        assert!(Cylinder::new(Vec3::ZERO, Vec3::new(0.0, 1.0e-30, 0.0), 1.0).is_some());
        assert!(Cylinder::new(Vec3::splat(-3e38), Vec3::splat(3e38), 1.0).is_none());
    }

    #[test]
    fn uv_angle_height_and_cap_radius() {
        let c = upright();
        let side = Hit::with_part(1.0, 0.0, 0.0, SIDE);
        // +x is u = 0, -z a quarter turn (as the sphere), half way up v = 0.5.
        let uv = c.uv(Vec3::new(0.5, 1.0, -3.0), &side);
        assert_relative_eq!(uv.x, 0.0);
        assert_relative_eq!(uv.y, 0.5);
        let uv = c.uv(Vec3::new(0.0, 0.5, -3.5), &side);
        assert_relative_eq!(uv.x, 0.25, max_relative = 1e-6);
        assert_relative_eq!(uv.y, 0.25);
        let cap = Hit::with_part(1.0, 0.0, 0.0, TOP_CAP);
        let uv = c.uv(Vec3::new(-0.25, 2.0, -3.0), &cap);
        assert_relative_eq!(uv.x, 0.5, max_relative = 1e-6);
        assert_relative_eq!(uv.y, 0.5, max_relative = 1e-6);
    }

    #[test]
    fn bounds_and_area() {
        let b = upright().bounds();
        assert_relative_eq!(b.min.x, -0.5);
        assert_relative_eq!(b.max.y, 2.0);
        assert_relative_eq!(b.min.z, -3.5);
        assert_relative_eq!(upright().area(), 2.0 * PI * 0.5 * 2.5, max_relative = 1e-6);
    }
}
