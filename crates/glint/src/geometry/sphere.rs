use super::{Hit, ShapeSample, SurfacePoint};
use crate::math::{Aabb, Frame, Ray, Vec3, gamma};
use crate::sampling::uniform_cone;
use glam::Vec2;
use std::f32::consts::PI;

/// A sphere, correct for rays from outside and from inside.
#[derive(Clone, Debug, PartialEq)]
pub struct Sphere {
    pub center: Vec3,
    pub radius: f32,
}

impl Sphere {
    pub fn new(center: Vec3, radius: f32) -> Sphere {
        Sphere { center, radius }
    }

    /// Both roots of `|o + t d - c|^2 = r^2`, smaller first.
    ///
    /// The discriminant is computed from the ray's closest approach to the centre rather
    /// than as `b^2 - 4ac`, which loses every digit for small spheres far away (Haines et
    /// al., "Precision Improvements for Ray/Sphere Intersection", Ray Tracing Gems ch. 7);
    /// the second root comes from Vieta's formula to avoid cancellation.
    #[inline(always)]
    fn roots(&self, ray: &Ray) -> Option<(f32, f32)> {
        let oc = ray.o - self.center;
        let a = ray.d.length_squared();
        let half_b = oc.dot(ray.d);
        let c = oc.length_squared() - self.radius * self.radius;
        // Origin outside and centre behind it: no positive root, decided before any sqrt.
        if c > 0.0 && half_b > 0.0 {
            return None;
        }
        let l = oc - ray.d * (half_b / a);
        let disc = a * (self.radius * self.radius - l.length_squared());
        if disc < 0.0 {
            return None;
        }
        let q = -(half_b + disc.sqrt().copysign(half_b));
        let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
        Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
    }

    #[inline(always)]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        let (t0, t1) = self.roots(ray)?;
        let t = if t0 > 0.0 { t0 } else { t1 };
        (t > 0.0 && t < t_max).then(|| Hit::at(t))
    }

    /// The far root only: the ray starts on the sphere and goes in.
    #[inline]
    pub fn intersect_exit(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        let (_, t1) = self.roots(ray)?;
        (t1 > 0.0 && t1 < t_max).then(|| Hit::at(t1))
    }

    pub fn surface(&self, ray: &Ray, hit: &Hit) -> SurfacePoint {
        // Re-project onto the sphere: the error of `o + t d` grows with t, this does not.
        let local = ray.at(hit.t) - self.center;
        let len = local.length();
        let local = if len > 0.0 { local * (self.radius / len) } else { Vec3::Y * self.radius };
        let p = self.center + local;
        let p_err = local.abs() * gamma(5) + p.abs() * gamma(1);
        SurfacePoint::new(p, p_err, local / self.radius)
    }

    /// Texture coordinates and their tangents `(uv, dp/du, dp/dv)` at a point [`Self::surface`]
    /// found: computed only when a texture, a normal map or a footprint asks for them.
    pub fn uv_frame(&self, sp: &SurfacePoint) -> (Vec2, Vec3, Vec3) {
        let d = sp.ng;
        let uv = self.uv(sp.p);
        // d = (sin t cos f, cos t, -sin t sin f) with f = 2 pi u, t = pi v, so
        // dp/du = 2 pi r dd/df and dp/dv = pi r dd/dt.
        let (sin_t, cos_t) = (uv.y * PI).sin_cos();
        let (sin_f, cos_f) = (uv.x * 2.0 * PI).sin_cos();
        let dpdu = Vec3::new(d.z, 0.0, -d.x) * (2.0 * PI * self.radius);
        let dpdv = Vec3::new(cos_t * cos_f, -sin_t, -cos_t * sin_f) * (PI * self.radius);
        (uv, dpdu, dpdv)
    }

    pub fn area(&self) -> f32 {
        4.0 * PI * self.radius * self.radius
    }

    /// A point of the sphere for the reference point `r`: seen from outside, uniform in the
    /// cone of directions that hit it (pbrt's method: no sample is wasted on the far side);
    /// from inside or on it, uniform by area.
    pub fn sample(&self, r: Vec3, u: Vec2) -> Option<ShapeSample> {
        let to_c = self.center - r;
        let d2 = to_c.length_squared();
        let r2 = self.radius * self.radius;
        if d2 > r2 {
            let d = d2.sqrt();
            let sin2_max = r2 / d2;
            let cos_max = (1.0 - sin2_max).max(0.0).sqrt();
            let local = uniform_cone(u, cos_max);
            let wi = Frame::from_z(to_c / d).to_world(local);
            // Distance to the near intersection along wi, from the triangle (r, c, p).
            let cos = local.z;
            let along = d * cos - (r2 - d2 * (1.0 - cos * cos)).max(0.0).sqrt();
            let p = r + wi * along;
            let n = (p - self.center).normalize_or(-wi);
            let pdf = 1.0 / cone_solid_angle(sin2_max);
            return Some(ShapeSample { p, n, wi, distance: along, pdf });
        }
        let z = 1.0 - 2.0 * u.x;
        let sin = (1.0 - z * z).max(0.0).sqrt();
        let phi = 2.0 * PI * u.y;
        let n = Vec3::new(sin * phi.cos(), sin * phi.sin(), z);
        ShapeSample::by_area(r, self.center + n * self.radius, n, self.area())
    }

    /// The density [`Sphere::sample`] gives every direction of the cone from `r`, or `None`
    /// from inside the sphere (where it samples by area).
    pub fn cone_pdf(&self, r: Vec3) -> Option<f32> {
        let d2 = (self.center - r).length_squared();
        let r2 = self.radius * self.radius;
        (d2 > r2).then(|| 1.0 / cone_solid_angle(r2 / d2))
    }

    pub fn uv(&self, p: Vec3) -> Vec2 {
        let d = ((p - self.center) / self.radius).clamp(Vec3::splat(-1.0), Vec3::splat(1.0));
        let mut phi = (-d.z).atan2(d.x);
        if phi < 0.0 {
            phi += 2.0 * PI;
        }
        Vec2::new(phi / (2.0 * PI), d.y.acos() / PI)
    }

    pub fn bounds(&self) -> Aabb {
        Aabb {
            min: self.center - Vec3::splat(self.radius),
            max: self.center + Vec3::splat(self.radius),
        }
    }
}

/// Below this `sin^2` of a sphere's half-angle, `1 - cos` is taken from its series: the
/// direct difference loses every digit for small or distant spheres.
const SMALL_SIN2: f32 = 1e-4;

/// The solid angle of a cone of half-angle `asin(sqrt(sin2_max))`.
fn cone_solid_angle(sin2_max: f32) -> f32 {
    let one_minus_cos =
        if sin2_max < SMALL_SIN2 { 0.5 * sin2_max } else { 1.0 - (1.0 - sin2_max).max(0.0).sqrt() };
    2.0 * PI * one_minus_cos
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_util::ray;
    use approx::assert_relative_eq;

    fn unit() -> Sphere {
        Sphere::new(Vec3::new(0.0, 0.0, -5.0), 1.0)
    }

    #[test]
    fn hit_from_outside_is_the_near_root() {
        let h = unit().intersect(&ray([0.0; 3], [0.0, 0.0, -1.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 4.0, max_relative = 1e-6);
    }

    #[test]
    fn direction_length_scales_t() {
        let h = unit().intersect(&ray([0.0; 3], [0.0, 0.0, -2.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 2.0, max_relative = 1e-6);
    }

    #[test]
    fn hit_from_inside_is_the_far_root() {
        let s = unit();
        let h = s.intersect(&ray([0.0, 0.0, -5.0], [0.0, 0.0, 1.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 1.0, max_relative = 1e-6);
        let h = s.intersect(&ray([0.0, 0.5, -5.0], [1.0, 0.0, 0.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 0.75f32.sqrt(), max_relative = 1e-6);
        // The outward normal at the exit points away from the centre.
        let sp = s.surface(&ray([0.0, 0.0, -5.0], [0.0, 0.0, 1.0]), &h);
        assert!(sp.ng.dot(sp.p - s.center) > 0.0);
    }

    #[test]
    fn sphere_behind_the_ray_is_missed() {
        assert!(unit().intersect(&ray([0.0; 3], [0.0, 0.0, 1.0]), f32::INFINITY).is_none());
    }

    #[test]
    fn t_max_limits_the_hit() {
        assert!(unit().intersect(&ray([0.0; 3], [0.0, 0.0, -1.0]), 3.9).is_none());
    }

    #[test]
    fn grazing_rays() {
        let s = unit();
        // Tangent at y = 1: a double root at t = 5.
        let h = s.intersect(&ray([0.0, 1.0, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 5.0, max_relative = 1e-3);
        assert!(s.intersect(&ray([0.0, 1.0001, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).is_none());
        let h = s.intersect(&ray([0.0, 0.9999, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).unwrap();
        let half_chord = (1.0f32 - 0.9999 * 0.9999).sqrt();
        assert_relative_eq!(h.t, 5.0 - half_chord, max_relative = 1e-4);
    }

    #[test]
    fn small_sphere_far_away_keeps_its_precision() {
        let s = Sphere::new(Vec3::new(0.0, 0.0, -1.0e4), 1.0e-2);
        let h = s.intersect(&ray([0.0; 3], [0.0, 0.0, -1.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 1.0e4 - 1.0e-2, max_relative = 1e-6);
        let h = s.intersect(&ray([0.0, 0.006, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 1.0e4 - 0.008, max_relative = 1e-6);
    }

    #[test]
    fn exit_from_the_surface_skips_the_start() {
        let s = unit();
        let r = ray([0.0, 0.0, -4.0], [0.0, 0.0, -1.0]);
        let h = s.intersect_exit(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 2.0, max_relative = 1e-6);
    }

    #[test]
    fn surface_point_lies_on_the_sphere_with_outward_normal() {
        let s = unit();
        let r = ray([0.3, 0.2, 0.0], [-0.1, 0.05, -1.0]);
        let h = s.intersect(&r, f32::INFINITY).unwrap();
        let sp = s.surface(&r, &h);
        assert_relative_eq!((sp.p - s.center).length(), 1.0, max_relative = 1e-6);
        assert_relative_eq!(sp.ng.length(), 1.0, max_relative = 1e-6);
        assert!(sp.ng.dot(r.d) < 0.0);
    }

    #[test]
    fn uv_follows_the_scene_format() {
        let s = Sphere::new(Vec3::ZERO, 2.0);
        // +x: phi = 0; -z: phi = pi/2 (atan2(-d.z, d.x) = atan2(1, 0)); top: v = 0.
        assert_relative_eq!(s.uv(Vec3::new(2.0, 0.0, 0.0)).x, 0.0);
        assert_relative_eq!(s.uv(Vec3::new(0.0, 0.0, -2.0)).x, 0.25, max_relative = 1e-6);
        assert_relative_eq!(s.uv(Vec3::new(0.0, 0.0, 2.0)).x, 0.75, max_relative = 1e-6);
        assert_relative_eq!(s.uv(Vec3::new(0.0, 2.0, 0.0)).y, 0.0);
        assert_relative_eq!(s.uv(Vec3::new(2.0, 0.0, 0.0)).y, 0.5, max_relative = 1e-6);
    }
}
