use super::{Hit, SurfacePoint};
use crate::math::{Aabb, Ray, Vec3, gamma};
use glam::Vec2;

/// The most iterations a sponge may have: at 8 its smallest holes are 1/6561 of its edge,
/// about the resolution of f32 sphere tracing with a hit threshold well below them.
pub const MAX_ITERATIONS: u32 = 8;

/// Most sphere-tracing steps of one ray; a ray that runs out without reaching the surface
/// is a miss (it can only be one that runs alongside a face, closer than the hole sizes).
const MAX_STEPS: u32 = 1000;

/// Most steps of the escape phase of a ray that leaves the surface (see
/// [`Fractal::intersect_leaving`]).
const MAX_ESCAPE_STEPS: u32 = 64;

/// A Menger sponge filling the cube `center +- scale`, rendered by sphere tracing its
/// signed distance function.
///
/// The distance is Inigo Quilez's: the cube's distance, intersected (`max`) with the
/// complement of the cross of holes at every level, each level's term a Lipschitz-1
/// function of the point. So the whole is Lipschitz-1 (a step of the distance never
/// crosses the surface), exact inside the sponge, and a lower bound outside. Because it
/// is signed, a ray inside the sponge (a glass sponge) marches to its exit just as a ray
/// outside marches to its entry. Everything is computed in the sponge's own units (the
/// cube `[-1, 1]^3`), so the result does not depend on the scene's scale or position.
#[derive(Clone, Debug, PartialEq)]
pub struct Fractal {
    pub center: Vec3,
    /// Half the cube's edge.
    pub scale: f32,
    /// Levels of holes; 0 is the plain cube.
    pub iterations: u32,
    /// Hit threshold on the distance, in sponge units: a small fraction of the smallest
    /// hole, 2 / 3^iterations.
    eps: f32,
}

impl Fractal {
    /// `None` unless `scale > 0`, everything is finite and `iterations <= MAX_ITERATIONS`.
    pub fn menger(center: Vec3, scale: f32, iterations: u32) -> Option<Fractal> {
        if !(center.is_finite() && scale > 0.0 && scale.is_finite()) || iterations > MAX_ITERATIONS
        {
            return None;
        }
        let smallest_hole = 2.0 / 3f32.powi(iterations as i32);
        let eps = (smallest_hole * 2e-3).min(1e-4);
        Some(Fractal { center, scale, iterations, eps })
    }

    /// The hit threshold in scene units: how far from the true surface a hit point may be.
    pub fn hit_epsilon(&self) -> f32 {
        self.eps * self.scale
    }

    /// Signed distance bound in sponge units: negative inside the solid.
    #[inline]
    pub fn distance(&self, p: Vec3) -> f32 {
        let q = p.abs() - Vec3::ONE;
        let mut d = q.max(Vec3::ZERO).length() + q.max_element().min(0.0);
        let mut s = 1.0f32;
        for _ in 0..self.iterations {
            // The cell of this level around p, from -1 to 1; the removed cross is where
            // two coordinates are within 1/3 of the cell's edge (|a| >= 2/3), which is
            // the hole centred on the cell of the level above.
            let a = (p * s).rem_euclid(Vec3::splat(2.0)) - Vec3::ONE;
            s *= 3.0;
            let r = (Vec3::ONE - a.abs() * 3.0).abs();
            let da = r.x.max(r.y);
            let db = r.y.max(r.z);
            let dc = r.z.max(r.x);
            let c = (da.min(db).min(dc) - 1.0) / s;
            d = d.max(c);
        }
        d
    }

    /// Outward unit normal at a point near the surface (sponge units): central
    /// differences of the distance, a fraction of the hit threshold apart.
    fn normal_local(&self, p: Vec3, fallback: Vec3) -> Vec3 {
        let h = self.eps * 0.5;
        let dx = Vec3::new(h, 0.0, 0.0);
        let dy = Vec3::new(0.0, h, 0.0);
        let dz = Vec3::new(0.0, 0.0, h);
        let g = Vec3::new(
            self.distance(p + dx) - self.distance(p - dx),
            self.distance(p + dy) - self.distance(p - dy),
            self.distance(p + dz) - self.distance(p - dz),
        );
        g.try_normalize().unwrap_or(fallback)
    }

    /// The ray in sponge units (the same parameter t) and the interval of t inside the
    /// cube grown by the hit threshold, or `None` when it misses the cube.
    fn local(&self, ray: &Ray, t_max: f32) -> Option<(Vec3, Vec3, f32, f32)> {
        let inv = 1.0 / self.scale;
        // In f64: the difference of two far-away positions keeps its digits.
        let o = ((ray.o.as_dvec3() - self.center.as_dvec3()) * f64::from(inv)).as_vec3a();
        let d = ray.d * inv;
        let len = d.length();
        if !(len > 0.0 && len.is_finite() && o.is_finite()) {
            return None;
        }
        let half = Vec3::splat(1.0 + 2.0 * self.eps);
        let rd = d.recip();
        let t0 = (-half - o) * rd;
        let t1 = (half - o) * rd;
        let near = t0.min(t1).max_element().max(0.0);
        let far = t0.max(t1).min_element().min(t_max);
        (near <= far).then_some((o, d, near, far))
    }

    /// Sphere tracing from `t` to `far`: `sign` is 1 outside (stop where the distance
    /// falls below the threshold) and -1 inside (stop where the negated distance does,
    /// which is the exit). With `escape`, the ray starts on the surface it leaves: it first
    /// steps until the distance (with `sign`) exceeds twice the threshold, by at least one
    /// threshold a step and for at most [`MAX_ESCAPE_STEPS`], and a distance of the wrong
    /// sign on the way is a hit (the ray went straight into another face of a corner).
    fn march(
        &self,
        o: Vec3,
        d: Vec3,
        mut t: f32,
        far: f32,
        sign: f32,
        escape: bool,
    ) -> Option<f32> {
        let speed = d.length();
        let eps = self.eps;
        let mut escaping = escape;
        let mut escape_steps = 0;
        for _ in 0..MAX_STEPS {
            if t > far {
                return None;
            }
            let dist = sign * self.distance(o + d * t);
            if escaping {
                if dist < -eps {
                    return (t > 0.0).then_some(t);
                }
                escape_steps += 1;
                if dist >= 2.0 * eps || escape_steps > MAX_ESCAPE_STEPS {
                    escaping = false;
                } else {
                    t += dist.max(eps) / speed;
                    continue;
                }
            }
            if dist < eps {
                return (t > 0.0).then_some(t);
            }
            t += dist / speed;
        }
        None
    }

    /// The nearest hit: the entry for a ray from outside, the exit for one from inside.
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        let (o, d, near, far) = self.local(ray, t_max)?;
        let sign = if self.distance(o) < 0.0 { -1.0 } else { 1.0 };
        self.march(o, d, near, far, sign, false).filter(|&t| t < t_max).map(Hit::at)
    }

    /// For a ray that starts on the sponge's surface: the next hit, skipping the start.
    /// Outward (`inward == false`) the ray may hit the sponge again elsewhere (it is far
    /// from convex); inward it finds where it leaves the solid. Either way the march begins
    /// with the escape phase of [`Fractal::march`], so the surface it starts from is never
    /// hit again at t ~ 0.
    pub fn intersect_leaving(&self, ray: &Ray, t_max: f32, inward: bool) -> Option<Hit> {
        let (o, d, near, far) = self.local(ray, t_max)?;
        let sign = if inward { -1.0 } else { 1.0 };
        self.march(o, d, near, far, sign, true).filter(|&t| t < t_max).map(Hit::at)
    }

    /// The hit point moved onto the surface along the normal, the normal from central
    /// differences, and an error bound that includes the hit threshold.
    pub fn surface(&self, ray: &Ray, hit: &Hit) -> SurfacePoint {
        let inv = 1.0 / self.scale;
        let p = ((ray.o.as_dvec3() + ray.d.as_dvec3() * f64::from(hit.t) - self.center.as_dvec3())
            * f64::from(inv))
        .as_vec3a();
        let n = self.normal_local(p, -ray.d.try_normalize().unwrap_or(Vec3::Y));
        // Onto the surface along the normal: the distance is exact near a face.
        let p = p - n * self.distance(p);
        let world = self.center + p * self.scale;
        // The point is within the hit threshold of the surface, plus rounding.
        let p_err = Vec3::splat(self.hit_epsilon()) + (world.abs() + self.center.abs()) * gamma(4);
        SurfacePoint::new(world, p_err, n)
    }

    /// Texture coordinates and their tangents `(uv, dp/du, dp/dv)` at a point [`Self::surface`]
    /// found: computed only when a texture, a normal map or a footprint asks for them.
    pub fn uv_frame(&self, sp: &SurfacePoint) -> (Vec2, Vec3, Vec3) {
        // As the box: (u, v) are two coordinates over the cube's edge of 2 * scale.
        let (a, c) = face_axes(sp.ng);
        let (mut dpdu, mut dpdv) = (Vec3::ZERO, Vec3::ZERO);
        dpdu[a] = 2.0 * self.scale;
        dpdv[c] = 2.0 * self.scale;
        (self.uv(sp.p, sp.ng), dpdu, dpdv)
    }

    /// As the box: on a surface whose normal is mostly along axis k, `(u, v)` are the
    /// other two coordinates scaled to [0, 1] over the sponge's cube: `(z, y)` facing x,
    /// `(x, z)` facing y, `(x, y)` facing z.
    pub fn uv(&self, p: Vec3, ng: Vec3) -> Vec2 {
        let rel =
            ((p - self.center) / self.scale * 0.5 + Vec3::splat(0.5)).clamp(Vec3::ZERO, Vec3::ONE);
        let (a, c) = face_axes(ng);
        Vec2::new(rel[a], rel[c])
    }

    /// The sponge's cube.
    pub fn bounds(&self) -> Aabb {
        let e = Vec3::splat(self.scale);
        Aabb { min: self.center - e, max: self.center + e }
    }

    /// The level-n sponge of edge L has area `2 L^2 (20/9)^n + 4 L^2 (8/9)^n`.
    pub fn area(&self) -> f32 {
        let edge = 2.0 * self.scale;
        let n = self.iterations as i32;
        edge * edge * (2.0 * (20.0f32 / 9.0).powi(n) + 4.0 * (8.0f32 / 9.0).powi(n))
    }
}

/// The coordinates (u, v) follow on a surface whose normal is mostly along axis k: (z, y)
/// facing x, (x, z) facing y, (x, y) facing z.
fn face_axes(ng: Vec3) -> (usize, usize) {
    let n = ng.abs();
    if n.x >= n.y && n.x >= n.z {
        (2, 1)
    } else if n.y >= n.z {
        (0, 2)
    } else {
        (0, 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_util::ray;
    use approx::assert_relative_eq;

    fn sponge() -> Fractal {
        Fractal::menger(Vec3::new(0.0, 0.0, -5.0), 1.0, 3).unwrap()
    }

    #[test]
    fn the_distance_is_signed_and_exact_near_faces() {
        let f = Fractal::menger(Vec3::ZERO, 1.0, 3).unwrap();
        // Outside the cube along an axis, off the holes: the distance to the face.
        assert_relative_eq!(f.distance(Vec3::new(0.9, 0.9, 1.5)), 0.5, max_relative = 1e-6);
        // In the solid corner cube of every level: negative.
        assert!(f.distance(Vec3::new(0.99, 0.99, 0.99)) < 0.0);
        // The centre is in the first-level cross: empty. The bound there is 1/3; the true
        // distance, to an edge of the hole, is sqrt(2) / 3.
        assert_relative_eq!(f.distance(Vec3::ZERO), 1.0 / 3.0, max_relative = 1e-5);
        // A second-level hole, centred at (2/3, 2/3) across z.
        assert!(f.distance(Vec3::new(2.0 / 3.0, 2.0 / 3.0, 0.9)) > 0.0);
        assert!(f.distance(Vec3::new(2.0 / 3.0, 0.99, 0.99)) < 0.0);
    }

    #[test]
    fn the_distance_never_exceeds_the_true_distance_along_random_lines() {
        // Lipschitz 1: |d(p) - d(q)| <= |p - q|.
        let f = Fractal::menger(Vec3::ZERO, 1.0, 4).unwrap();
        let mut x = 0x1234_5678u32;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x as f32 / u32::MAX as f32 * 3.0 - 1.5
        };
        for _ in 0..2000 {
            let p = Vec3::new(rnd(), rnd(), rnd());
            let q = p + Vec3::new(rnd(), rnd(), rnd()) * 0.01;
            let slope = (f.distance(p) - f.distance(q)).abs() / (p - q).length();
            assert!(slope <= 1.0 + 1e-3, "{slope} at {p}");
        }
    }

    #[test]
    fn hits_a_face_and_the_hole_through_the_middle_misses() {
        let f = sponge();
        // Off the holes of every level ((0.99 + 1) / 2 has no digit 1 in base 3): on the
        // front face at z = -4.
        let r = ray([0.99, 0.99, 0.0], [0.0, 0.0, -1.0]);
        let h = f.intersect(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 4.0, max_relative = 1e-3);
        let sp = f.surface(&r, &h);
        assert!(sp.ng.dot(Vec3::Z) > 0.999, "{}", sp.ng);
        assert_relative_eq!(sp.p.z, -4.0, max_relative = 1e-4);
        // Straight through the central hole.
        assert!(f.intersect(&ray([0.0, 0.0, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).is_none());
        // Beside the cube.
        assert!(f.intersect(&ray([1.2, 0.0, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).is_none());
        // In the first-level tunnel along z, aimed at its wall: the wall at x = 1/3.
        let r = ray([0.0, 0.0, -4.5], [1.0, 0.0, 0.0]);
        let h = f.intersect(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 1.0 / 3.0, max_relative = 1e-3);
        assert!(f.surface(&r, &h).ng.x < -0.999);
    }

    #[test]
    fn t_max_and_behind() {
        let f = sponge();
        assert!(f.intersect(&ray([0.99, 0.99, 0.0], [0.0, 0.0, -1.0]), 3.9).is_none());
        assert!(f.intersect(&ray([0.99, 0.99, 0.0], [0.0, 0.0, 1.0]), f32::INFINITY).is_none());
    }

    #[test]
    fn from_inside_the_solid_the_hit_is_the_exit() {
        let f = sponge();
        // Inside the solid at (0.99, 0.99, -4.5); going +z, out at z = -4.
        let r = ray([0.99, 0.99, -4.5], [0.0, 0.0, 1.0]);
        let h = f.intersect(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 0.5, max_relative = 1e-3);
        assert!(f.surface(&r, &h).ng.z > 0.999);
    }

    #[test]
    fn rays_leaving_the_surface_do_not_hit_it_at_t_near_zero() {
        let f = sponge();
        let mut x = 0x9e37_79b9u32;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x as f32 / u32::MAX as f32
        };
        let mut checked = 0;
        for _ in 0..3000 {
            let o = Vec3::new(rnd() * 4.0 - 2.0, rnd() * 4.0 - 2.0, 0.0);
            let target = Vec3::new(rnd() * 2.0 - 1.0, rnd() * 2.0 - 1.0, -5.0 + rnd() * 2.0 - 1.0);
            let r = Ray::new(o, (target - o).normalize());
            let Some(h) = f.intersect(&r, f32::INFINITY) else { continue };
            let sp = f.surface(&r, &h);
            // Along the normal and in a random outward direction.
            let tilt = Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5);
            for dir in [sp.ng, (sp.ng + tilt).normalize()] {
                if dir.dot(sp.ng) <= 0.05 {
                    continue;
                }
                let o = crate::math::offset_origin(sp.p, sp.p_err, sp.ng, dir);
                let out = Ray::new(o, dir);
                if let Some(again) = f.intersect_leaving(&out, f32::INFINITY, false) {
                    assert!(again.t > 4.0 * f.hit_epsilon(), "re-hit at {}", again.t);
                }
                checked += 1;
            }
            // Inward: the exit is found, and beyond the start.
            let inward = -sp.ng;
            let o = crate::math::offset_origin(sp.p, sp.p_err, sp.ng, inward);
            if let Some(exit) = f.intersect_leaving(&Ray::new(o, inward), f32::INFINITY, true) {
                assert!(exit.t > 4.0 * f.hit_epsilon(), "exit at {}", exit.t);
            }
        }
        assert!(checked > 1000, "{checked}");
    }

    #[test]
    fn scale_and_position_do_not_change_where_it_is_hit() {
        for (c, s) in [(Vec3::new(0.0, 0.0, -5.0e3), 1.0e3), (Vec3::new(0.0, 0.0, -5.0e-3), 1.0e-3)]
        {
            let f = Fractal::menger(c, s, 3).unwrap();
            let r = ray([0.99 * s, 0.99 * s, 0.0], [0.0, 0.0, -1.0]);
            let h = f.intersect(&r, f32::INFINITY).unwrap();
            assert_relative_eq!(h.t, 4.0 * s, max_relative = 1e-3);
        }
        // Far from the world origin.
        let f = Fractal::menger(Vec3::new(1.0e4, 0.0, 0.0), 1.0, 2).unwrap();
        let h = f.intersect(&ray([1.0e4 + 0.9, 0.9, 10.0], [0.0, 0.0, -1.0]), f32::INFINITY);
        assert_relative_eq!(h.unwrap().t, 9.0, max_relative = 1e-3);
    }

    #[test]
    fn odd_inputs_are_refused_or_harmless() {
        assert!(Fractal::menger(Vec3::ZERO, 0.0, 3).is_none());
        assert!(Fractal::menger(Vec3::ZERO, 1.0, MAX_ITERATIONS + 1).is_none());
        let f = Fractal::menger(Vec3::ZERO, 1.0, MAX_ITERATIONS).unwrap();
        assert!(f.intersect(&ray([0.0; 3], [0.0; 3]), f32::INFINITY).is_none());
        let h = f.intersect(&ray([0.95, 0.95, 5.0], [0.0, 0.0, -1.0]), f32::INFINITY);
        assert!(h.is_some_and(|h| h.t.is_finite()));
    }

    #[test]
    fn uv_bounds_and_area() {
        let f = Fractal::menger(Vec3::ZERO, 2.0, 1).unwrap();
        let uv = f.uv(Vec3::new(1.0, -1.0, 2.0), Vec3::Z);
        assert_relative_eq!(uv.x, 0.75);
        assert_relative_eq!(uv.y, 0.25);
        assert_eq!(f.bounds().max, Vec3::splat(2.0));
        // Level 1, edge 4: 8 L^2.
        assert_relative_eq!(f.area(), 8.0 * 16.0, max_relative = 1e-6);
    }
}
