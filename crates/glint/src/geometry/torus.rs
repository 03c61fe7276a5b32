use super::poly::{Roots, roots_in};
use super::{Hit, SurfacePoint};
use crate::geometry::cylinder::reference_direction;
use crate::math::{Aabb, Ray, Vec3, gamma};
use glam::{DVec3, Vec2};
use std::f64::consts::PI;

/// A ring torus: the points at distance `minor_radius` from the circle of radius
/// `major_radius` around `axis` through `center`. Closed, so correct for rays from outside
/// and from inside the tube.
///
/// The intersection is a quartic in the ray parameter. Its coefficients are computed in
/// f64 in the torus's own frame, scaled so that the major radius is 1, with the ray origin
/// first moved to where the ray enters the bounding sphere: far-away origins would
/// otherwise put huge, nearly cancelling terms into the coefficients. The roots are
/// isolated and polished by [`roots_in`], which neither loses nor invents roots at
/// grazing angles.
#[derive(Clone, Debug, PartialEq)]
pub struct Torus {
    pub center: Vec3,
    /// Unit axis of the ring.
    pub axis: Vec3,
    pub major_radius: f32,
    pub minor_radius: f32,
    /// Local frame: `x` is where angles start (as the cylinder's), `y` the axis,
    /// `z = x cross y`, so for the axis +y the frame is the world's.
    frame: [DVec3; 3],
    /// `minor_radius / major_radius`, below 1.
    ratio: f64,
}

/// A ray in the torus's frame, scaled by `1 / major_radius`, moved up to its bounding sphere.
struct LocalRay {
    /// Origin, advanced by `shift` along `d`.
    o: DVec3,
    /// Unit direction.
    d: DVec3,
    /// Local distance from the ray's own origin to `o`.
    shift: f64,
    /// Local distance per unit of the world ray parameter.
    speed: f64,
    /// Local distance from `o` to where the ray leaves the bounding sphere.
    exit: f64,
}

impl Torus {
    /// `None` unless `0 < minor_radius < major_radius`, everything is finite and the axis
    /// is non-zero (it is normalised here).
    pub fn new(center: Vec3, axis: Vec3, major_radius: f32, minor_radius: f32) -> Option<Torus> {
        let axis = axis.try_normalize()?;
        let ok = center.is_finite()
            && major_radius.is_finite()
            && minor_radius > 0.0
            && minor_radius < major_radius;
        if !ok {
            return None;
        }
        let x = reference_direction(axis).as_dvec3();
        let y = axis.as_dvec3();
        let frame = [x, y, x.cross(y).normalize()];
        let ratio = f64::from(minor_radius) / f64::from(major_radius);
        Some(Torus { center, axis, major_radius, minor_radius, frame, ratio })
    }

    fn to_local(&self, v: DVec3) -> DVec3 {
        DVec3::new(v.dot(self.frame[0]), v.dot(self.frame[1]), v.dot(self.frame[2]))
    }

    fn to_world(&self, v: DVec3) -> DVec3 {
        self.frame[0] * v.x + self.frame[1] * v.y + self.frame[2] * v.z
    }

    /// The ray in local units, or `None` when it misses the bounding sphere.
    fn local_ray(&self, ray: &Ray) -> Option<LocalRay> {
        let inv_r = 1.0 / f64::from(self.major_radius);
        let o = self.to_local(ray.o.as_dvec3() - self.center.as_dvec3()) * inv_r;
        let d = self.to_local(ray.d.as_dvec3()) * inv_r;
        let speed = d.length();
        if !(speed > 0.0 && speed.is_finite()) {
            return None;
        }
        let d = d / speed;
        let rb = 1.0 + self.ratio;
        let b = o.dot(d);
        let c = o.length_squared() - rb * rb;
        if c > 0.0 && b > 0.0 {
            return None;
        }
        // The discriminant from the closest approach, as for the sphere.
        let l = o - d * b;
        let disc = rb * rb - l.length_squared();
        if disc < 0.0 {
            return None;
        }
        let h = disc.sqrt();
        let shift = if c > 0.0 { (-b - h).max(0.0) } else { 0.0 };
        let exit = -b + h - shift;
        Some(LocalRay { o: o + d * shift, d, shift, speed, exit })
    }

    /// Roots, in local distance from `lr.o`, of the torus quartic
    /// `(|p|^2 + 1 - k^2)^2 = 4 (p.x^2 + p.z^2)` on `p = o + s d`, in `[lo, exit]`, both
    /// ends widened by a margin for the rounding of the bounding sphere: the outer equator
    /// lies on it, so a ray in the torus's plane meets the torus right where it was moved to.
    fn roots(&self, lr: &LocalRay, lo: f64) -> Roots {
        let (o, d) = (lr.o, lr.d);
        let k2 = self.ratio * self.ratio;
        let m = o.dot(d);
        let kk = o.length_squared() + 1.0 - k2;
        let rho2 = o.x * o.x + o.z * o.z;
        let rho = rho2.sqrt();
        let y2 = o.y * o.y;
        // The constant term factored as ((rho - 1)^2 + y^2 - k^2) ((rho + 1)^2 + y^2 - k^2):
        // the first factor vanishes on the surface and is computed without cancellation.
        let c0 = ((rho - 1.0).powi(2) + y2 - k2) * ((rho + 1.0).powi(2) + y2 - k2);
        let c1 = 4.0 * m * kk - 8.0 * (o.x * d.x + o.z * d.z);
        let c2 = 4.0 * m * m + 2.0 * kk - 4.0 * (d.x * d.x + d.z * d.z);
        let c3 = 4.0 * m;
        let margin = 1e-9 * (1.0 + self.ratio + lr.shift);
        roots_in(&[c0, c1, c2, c3, 1.0], lo.min(-margin), lr.exit + margin)
    }

    /// World ray parameter of local root `s`.
    fn world_t(lr: &LocalRay, s: f64) -> f32 {
        ((lr.shift + s) / lr.speed) as f32
    }

    /// The nearest hit with `0 < t < t_max`, from outside or from inside the tube.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        let lr = self.local_ray(ray)?;
        let roots = self.roots(&lr, 0.0);
        roots
            .as_slice()
            .iter()
            .map(|&s| Self::world_t(&lr, s))
            .find(|&t| t > 0.0)
            .filter(|&t| t < t_max)
            .map(Hit::at)
    }

    /// For a ray that starts on the torus, in either direction: the next hit, skipping the
    /// point it starts from. Unlike a convex shape, a torus can be hit again by a ray that
    /// leaves it outward (from the inner side of the ring across the hole), and a ray that
    /// goes in leaves it where it exits.
    ///
    /// The starting point is the root nearest to 0 within a tolerance that covers the
    /// origin's offset from the surface; every root up to it is skipped.
    pub fn intersect_leaving(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        let lr = self.local_ray(ray)?;
        // In local units (major radius 1): the spawn offset is a few rounding errors of the
        // point, which grow with its distance from the world origin.
        let inv_r = 1.0 / f64::from(self.major_radius);
        let reach = f64::from(ray.o.abs().max_element() + self.center.abs().max_element());
        let tol = 1e-3 * (1.0 + self.ratio) + 1e-5 * reach * inv_r;
        // Roots are relative to `lr.o`, which is the ray origin itself unless the ray
        // started outside the bounding sphere (then only rounding can put it on the torus,
        // at the outer equator, and the start is still a root near `-shift`).
        let lo = if lr.shift > 0.0 { 0.0 } else { -tol };
        let roots = self.roots(&lr, lo);
        let roots = roots.as_slice();
        let start = roots
            .iter()
            .enumerate()
            .map(|(i, s)| (i, (lr.shift + s).abs()))
            .filter(|&(_, from_origin)| from_origin <= tol)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i);
        let first = start.map_or(0, |i| i + 1);
        roots[first..]
            .iter()
            .map(|&s| Self::world_t(&lr, s))
            .find(|&t| t > 0.0)
            .filter(|&t| t < t_max)
            .map(Hit::at)
    }

    /// The hit where a ray that starts on the torus and goes in leaves the tube.
    pub fn intersect_exit(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        self.intersect_leaving(ray, t_max)
    }

    /// Local point (major radius 1) of a world point, and the nearest point on the centre
    /// circle of the tube.
    fn local_and_circle(&self, p: DVec3) -> (DVec3, DVec3) {
        let q = self.to_local(p - self.center.as_dvec3()) / f64::from(self.major_radius);
        let rho = (q.x * q.x + q.z * q.z).sqrt();
        let circle = if rho > 0.0 { DVec3::new(q.x / rho, 0.0, q.z / rho) } else { DVec3::X };
        (q, circle)
    }

    /// The hit point re-projected onto the tube (in f64), and the gradient's direction as the
    /// outward normal.
    pub fn surface(&self, ray: &Ray, hit: &Hit) -> SurfacePoint {
        let p = ray.o.as_dvec3() + ray.d.as_dvec3() * f64::from(hit.t);
        let (q, circle) = self.local_and_circle(p);
        // Onto the surface, along the gradient (which points from the circle to the point).
        let n = (q - circle).try_normalize().unwrap_or(DVec3::Y);
        let on = circle + n * self.ratio;
        let p =
            (self.center.as_dvec3() + self.to_world(on) * f64::from(self.major_radius)).as_vec3a();
        let ng = self.to_world(n).normalize().as_vec3a();
        let extent = Vec3::splat(self.major_radius + self.minor_radius);
        let p_err = (p.abs() + self.center.abs() + extent) * gamma(6);
        SurfacePoint::new(p, p_err, ng)
    }

    /// Texture coordinates and their tangents `(uv, dp/du, dp/dv)` at a point [`Self::surface`]
    /// found: computed only when a texture, a normal map or a footprint asks for them.
    pub fn uv_frame(&self, sp: &SurfacePoint) -> (Vec2, Vec3, Vec3) {
        let (q, circle) = self.local_and_circle(sp.p.as_dvec3());
        let n = (q - circle).try_normalize().unwrap_or(DVec3::Y);
        let on = circle + n * self.ratio;
        // In local units on = ((1 + k cos b) cos a, k sin b, -(1 + k cos b) sin a) with
        // a = 2 pi u, b = 2 pi v, k = r / R, and the tube normal n = cos b c + sin b y
        // around the circle point c: d on / da = (on.z, 0, -on.x) and
        // d on / db = k ((n . c) y - n.y c).
        let scale = 2.0 * std::f64::consts::PI * f64::from(self.major_radius);
        let dpdu = self.to_world(DVec3::new(on.z, 0.0, -on.x)) * scale;
        let dpdv = self.to_world((DVec3::Y * n.dot(circle) - circle * n.y) * self.ratio) * scale;
        (self.uv(sp.p), dpdu.as_vec3a(), dpdv.as_vec3a())
    }

    /// `u` is the angle around the axis over 2 pi, from the frame's x (the cylinder's
    /// reference direction) toward `-z`, as the sphere's `phi` for the axis +y. `v` is the
    /// angle around the tube over 2 pi: 0 on the outer equator, 0.25 on the top (the `axis`
    /// side), 0.5 on the inner equator, 0.75 underneath.
    pub fn uv(&self, p: Vec3) -> Vec2 {
        let (q, _) = self.local_and_circle(p.as_dvec3());
        let turn = |a: f64| (if a < 0.0 { a + 2.0 * PI } else { a }) / (2.0 * PI);
        let rho = (q.x * q.x + q.z * q.z).sqrt();
        let u = turn((-q.z).atan2(q.x));
        let v = turn(q.y.atan2(rho - 1.0));
        Vec2::new(u as f32, v as f32).clamp(Vec2::ZERO, Vec2::ONE)
    }

    /// The tight axis-aligned box of the ring.
    pub fn bounds(&self) -> Aabb {
        // The ring's circle reaches R sqrt(1 - a_i^2) along world axis i; the tube adds r.
        let e = (Vec3::ONE - self.axis * self.axis).max(Vec3::ZERO).sqrt() * self.major_radius
            + Vec3::splat(self.minor_radius);
        Aabb { min: self.center - e, max: self.center + e }
    }

    /// `4 pi^2 R r` (Pappus).
    pub fn area(&self) -> f32 {
        4.0 * std::f32::consts::PI.powi(2) * self.major_radius * self.minor_radius
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_util::ray;
    use approx::assert_relative_eq;

    /// R = 2, r = 0.5 around +y at the origin.
    fn ring() -> Torus {
        Torus::new(Vec3::ZERO, Vec3::Y, 2.0, 0.5).unwrap()
    }

    /// Every root of the ray, as world t, by stepping `intersect_leaving` from hit to hit.
    fn all_hits(t: &Torus, r: &Ray) -> Vec<f32> {
        let mut out = vec![];
        let mut h = t.intersect(r, f32::INFINITY);
        while let Some(hit) = h {
            let total = out.last().copied().unwrap_or(0.0) + hit.t;
            out.push(total);
            let p = r.o + r.d * total;
            h = t.intersect_leaving(&Ray::new(p, r.d), f32::INFINITY);
            assert!(out.len() <= 4, "{out:?}");
        }
        out
    }

    #[test]
    fn a_ray_along_the_axis_through_the_hole_misses() {
        assert!(
            ring().intersect(&ray([0.0, 10.0, 0.0], [0.0, -1.0, 0.0]), f32::INFINITY).is_none()
        );
        assert!(
            ring().intersect(&ray([1.4, 10.0, 0.0], [0.0, -1.0, 0.0]), f32::INFINITY).is_none()
        );
    }

    #[test]
    fn rays_parallel_to_the_axis_hit_at_the_closed_form() {
        let t = ring();
        // Through the centre circle of the tube: t = distance - r.
        let h = t.intersect(&ray([2.0, 10.0, 0.0], [0.0, -1.0, 0.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 9.5, max_relative = 1e-6);
        // At distance x from the axis: the tube's section is the circle (x - R)^2 + y^2 = r^2.
        for x in [1.6f32, 1.9, 2.3, 2.45] {
            let h = t.intersect(&ray([0.0, 10.0, x], [0.0, -1.0, 0.0]), f32::INFINITY).unwrap();
            let y = (0.25 - (x - 2.0).powi(2)).sqrt();
            assert_relative_eq!(h.t, 10.0 - y, max_relative = 1e-6);
            let hits = all_hits(&t, &ray([0.0, 10.0, x], [0.0, -1.0, 0.0]));
            assert_eq!(hits.len(), 2, "{hits:?}");
            assert_relative_eq!(hits[1], 10.0 + y, max_relative = 1e-5);
        }
    }

    #[test]
    fn a_ray_in_the_plane_through_the_centre_meets_all_four_walls() {
        let t = ring();
        let r = ray([-10.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
        let hits = all_hits(&t, &r);
        let want = [7.5f32, 8.5, 11.5, 12.5];
        assert_eq!(hits.len(), 4, "{hits:?}");
        for (g, w) in hits.iter().zip(want) {
            assert_relative_eq!(*g, w, max_relative = 1e-5);
        }
        // The first hit's normal faces the ray, the second (inner wall) faces the hole.
        let h = t.intersect(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(t.surface(&r, &h).ng.x, -1.0, max_relative = 1e-6);
    }

    #[test]
    fn from_inside_the_tube_the_hit_is_the_exit() {
        let t = ring();
        let r = ray([2.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let h = t.intersect(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 0.5, max_relative = 1e-6);
        let sp = t.surface(&r, &h);
        assert_relative_eq!(sp.ng.y, 1.0, max_relative = 1e-6);
        // Leaving inward from the outer equator: the exit at the inner equator.
        let r = ray([2.5, 0.0, 0.0], [-1.0, 0.0, 0.0]);
        assert_relative_eq!(
            t.intersect_exit(&r, f32::INFINITY).unwrap().t,
            1.0,
            max_relative = 1e-5
        );
    }

    #[test]
    fn leaving_outward_across_the_hole_hits_the_far_side() {
        let t = ring();
        // From the inner equator at x = 1.5, across the hole to x = -1.5.
        let r = ray([1.5, 0.0, 0.0], [-1.0, 0.0, 0.0]);
        let h = t.intersect_leaving(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 3.0, max_relative = 1e-5);
        // From the outer equator outward: nothing.
        assert!(
            t.intersect_leaving(&ray([2.5, 0.0, 0.0], [1.0, 0.0, 0.0]), f32::INFINITY).is_none()
        );
    }

    #[test]
    fn grazing_rays() {
        let t = ring();
        // Tangent to the top of the tube (y = r) along z at x = R: a double root at t = 10.
        // Half a chord of sqrt(4 R sqrt(r^2 - y^2)) = 0.063 at 1e-6 below the top.
        let h = t.intersect(&ray([2.0, 0.5 - 1e-6, -10.0], [0.0, 0.0, 1.0]), f32::INFINITY);
        assert_relative_eq!(h.unwrap().t, 10.0 - 0.063, max_relative = 1e-3);
        assert!(
            t.intersect(&ray([2.0, 0.5 + 1e-4, -10.0], [0.0, 0.0, 1.0]), f32::INFINITY).is_none()
        );
        // Tangent to the outer equator in the plane: x = R + r.
        assert!(t.intersect(&ray([2.5001, 0.0, -10.0], [0.0, 0.0, 1.0]), f32::INFINITY).is_none());
        assert!(t.intersect(&ray([2.4999, 0.0, -10.0], [0.0, 0.0, 1.0]), f32::INFINITY).is_some());
        // In the plane, past the inner equator x = R - r: just outside it the line stays in
        // the tube (two walls); just inside it leaves into the hole and comes back (four).
        let hits = all_hits(&t, &ray([1.5001, 0.0, -10.0], [0.0, 0.0, 1.0]));
        assert_eq!(hits.len(), 2, "{hits:?}");
        let chord = (2.5f32.powi(2) - 1.5001f32.powi(2)).sqrt();
        assert_relative_eq!(hits[0], 10.0 - chord, max_relative = 1e-5);
        let hits = all_hits(&t, &ray([1.4999, 0.0, -10.0], [0.0, 0.0, 1.0]));
        assert_eq!(hits.len(), 4, "{hits:?}");
        let inner = (1.5f32.powi(2) - 1.4999f32.powi(2)).sqrt();
        assert_relative_eq!(hits[1], 10.0 - inner, max_relative = 1e-4);
        assert_relative_eq!(hits[2], 10.0 + inner, max_relative = 1e-4);
    }

    #[test]
    fn many_grazing_rays_agree_with_a_dense_scan() {
        // Rays at every height across the top of the tube: a hit exactly where the line
        // comes within r of the centre circle, whatever the angle.
        let t = ring();
        let mut disagreements = 0;
        for i in 0..2000 {
            let y = 0.5 - 1e-3 + i as f32 * 1e-6;
            let r = ray([0.3, y, -10.0], [0.0, 0.0, 1.0]);
            // Closed form: the circle of the tube at this y is |rho - 2| <= sqrt(r^2 - y^2).
            let w = (0.25f64 - f64::from(y).powi(2)).max(0.0).sqrt();
            let inside_somewhere = 0.25 - f64::from(y).powi(2) >= 0.0 && 0.3f64 <= 2.0 + w;
            let got = t.intersect(&r, f32::INFINITY);
            if let Some(h) = got {
                assert!(h.t.is_finite());
            }
            if got.is_some() != inside_somewhere {
                disagreements += 1;
            }
        }
        // Only rays within rounding of the tangent may disagree.
        assert!(disagreements <= 2, "{disagreements}");
    }

    #[test]
    fn a_far_away_torus_still_hits_at_the_right_t() {
        let t = Torus::new(Vec3::new(0.0, 0.0, -1.0e4), Vec3::Z, 2.0, 0.5).unwrap();
        // Seen along its axis: the ring at radius 2 is hit at 1e4 - 0.5.
        let r = Ray::new(Vec3::ZERO, Vec3::new(2.0, 0.0, -1.0e4).normalize());
        let h = t.intersect(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, (1.0e4f32.powi(2) + 4.0).sqrt() - 0.5, max_relative = 1e-6);
        // Through the hole: nothing.
        assert!(t.intersect(&ray([0.0; 3], [0.0, 0.0, -1.0]), f32::INFINITY).is_none());
        // Side on, in its plane, from far away: the outer wall at 1e4 - 2.5.
        let t = Torus::new(Vec3::new(1.0e4, 0.0, 0.0), Vec3::Y, 2.0, 0.5).unwrap();
        let h = t.intersect(&ray([0.0; 3], [1.0, 0.0, 0.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 1.0e4 - 2.5, max_relative = 1e-6);
    }

    #[test]
    fn no_nan_on_odd_rays() {
        let t = ring();
        for (o, d) in [
            ([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
            ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
            ([2.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            ([1e30, 0.0, 0.0], [-1.0, 0.0, 0.0]),
            ([0.0, 0.0, 0.0], [1e-30, 1e-30, 0.0]),
        ] {
            let r = ray(o, d);
            if let Some(h) = t.intersect(&r, f32::INFINITY) {
                assert!(h.t.is_finite() && h.t > 0.0);
                let sp = t.surface(&r, &h);
                assert!(sp.p.is_finite() && sp.ng.is_finite());
            }
        }
    }

    #[test]
    fn tilted_axis_normals_are_outward_and_unit() {
        let t = Torus::new(Vec3::new(1.0, 2.0, -6.0), Vec3::new(1.0, 1.0, 0.0), 1.5, 0.4).unwrap();
        let mut hits = 0;
        for i in 0..400 {
            let x = (i % 20) as f32 / 10.0 - 1.0;
            let y = (i / 20) as f32 / 10.0 - 1.0;
            let r =
                Ray::new(Vec3::ZERO, (Vec3::new(1.0 + 2.0 * x, 2.0 + 2.0 * y, -6.0)).normalize());
            let Some(h) = t.intersect(&r, f32::INFINITY) else { continue };
            hits += 1;
            let sp = t.surface(&r, &h);
            assert_relative_eq!(sp.ng.length(), 1.0, max_relative = 1e-5);
            assert!(sp.ng.dot(r.d) < 0.0, "a hit from outside faces the ray");
            // On the surface: distance from the centre circle is r.
            let q = sp.p - t.center;
            let along = q.dot(t.axis);
            let rho = (q - t.axis * along).length();
            assert_relative_eq!(
                ((rho - 1.5).powi(2) + along * along).sqrt(),
                0.4,
                max_relative = 1e-4
            );
        }
        assert!(hits > 50, "{hits}");
    }

    #[test]
    fn uv_around_the_axis_and_the_tube() {
        let t = ring();
        let uv = t.uv(Vec3::new(2.5, 0.0, 0.0));
        assert_relative_eq!(uv.x, 0.0);
        assert_relative_eq!(uv.y, 0.0);
        let uv = t.uv(Vec3::new(0.0, 0.5, -2.0));
        assert_relative_eq!(uv.x, 0.25, max_relative = 1e-6);
        assert_relative_eq!(uv.y, 0.25, max_relative = 1e-6);
        let uv = t.uv(Vec3::new(-1.5, 0.0, 0.0));
        assert_relative_eq!(uv.x, 0.5, max_relative = 1e-6);
        assert_relative_eq!(uv.y, 0.5, max_relative = 1e-6);
    }

    #[test]
    fn bounds_area_and_refusals() {
        let b = ring().bounds();
        assert_relative_eq!(b.max.x, 2.5);
        assert_relative_eq!(b.max.y, 0.5);
        assert_relative_eq!(b.min.z, -2.5);
        assert_relative_eq!(ring().area(), 4.0 * std::f32::consts::PI.powi(2), max_relative = 1e-6);
        assert!(Torus::new(Vec3::ZERO, Vec3::Y, 1.0, 1.0).is_none());
        assert!(Torus::new(Vec3::ZERO, Vec3::ZERO, 2.0, 1.0).is_none());
    }
}
