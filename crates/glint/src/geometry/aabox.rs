use super::{Hit, SurfacePoint};
use crate::math::{Ray, Vec3, gamma};
use glam::Vec2;

/// An axis-aligned box, `min < max` on every axis.
#[derive(Clone, Debug, PartialEq)]
pub struct AaBox {
    pub min: Vec3,
    pub max: Vec3,
}

impl AaBox {
    pub fn new(min: Vec3, max: Vec3) -> AaBox {
        AaBox { min, max }
    }

    /// Entry and exit parameters of the slab test, `t_near <= t_far` when the line meets
    /// the box. Division by a zero component gives infinities that order correctly; the
    /// `0 * inf` NaN of a ray in a slab's plane is discarded by `min`/`max`'s NaN rule.
    #[inline]
    fn slabs(&self, ray: &Ray) -> (f32, f32) {
        let inv = ray.d.recip();
        let t0 = (self.min - ray.o) * inv;
        let t1 = (self.max - ray.o) * inv;
        let near = t0.min(t1).max_element();
        let far = t0.max(t1).min_element();
        (near, far)
    }

    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        let (near, far) = self.slabs(ray);
        if near > far {
            return None;
        }
        let t = if near > 0.0 { near } else { far };
        (t > 0.0 && t < t_max).then(|| Hit::at(t))
    }

    #[inline]
    pub fn intersect_exit(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        let (near, far) = self.slabs(ray);
        (near <= far && far > 0.0 && far < t_max).then(|| Hit::at(far))
    }

    /// The face is the one the hit point is nearest to, relative to the box's size.
    fn face(&self, p: Vec3) -> (usize, f32) {
        let size = self.max - self.min;
        let mut best = (0, 1.0, f32::INFINITY);
        for axis in 0..3 {
            let d_min = (p[axis] - self.min[axis]).abs() / size[axis];
            let d_max = (p[axis] - self.max[axis]).abs() / size[axis];
            if d_min < best.2 {
                best = (axis, -1.0, d_min);
            }
            if d_max < best.2 {
                best = (axis, 1.0, d_max);
            }
        }
        (best.0, best.1)
    }

    pub fn surface(&self, ray: &Ray, hit: &Hit) -> SurfacePoint {
        let mut p = ray.at(hit.t);
        let (axis, sign) = self.face(p);
        // Snap onto the face: the error along its normal is then zero.
        p[axis] = if sign > 0.0 { self.max[axis] } else { self.min[axis] };
        let p = p.clamp(self.min, self.max);
        let mut ng = Vec3::ZERO;
        ng[axis] = sign;
        SurfacePoint::new(p, p.abs() * gamma(3), ng)
    }

    /// Texture coordinates and their tangents `(uv, dp/du, dp/dv)` at a point [`Self::surface`]
    /// found: computed only when a texture, a normal map or a footprint asks for them.
    pub fn uv_frame(&self, sp: &SurfacePoint) -> (Vec2, Vec3, Vec3) {
        let axis = sp.ng.abs().max_position();
        let (a, c) = face_axes(axis);
        let e = self.max - self.min;
        let (mut dpdu, mut dpdv) = (Vec3::ZERO, Vec3::ZERO);
        dpdu[a] = e[a];
        dpdv[c] = e[c];
        (self.uv(sp.p, sp.ng), dpdu, dpdv)
    }

    pub fn area(&self) -> f32 {
        let e = self.max - self.min;
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }

    /// A point uniform by area and its outward normal: a face with probability by its
    /// area, then uniform on it.
    pub fn sample_area(&self, u: Vec2) -> (Vec3, Vec3) {
        let e = self.max - self.min;
        let areas = [e.y * e.z, e.x * e.z, e.x * e.y];
        let total = areas[0] + areas[1] + areas[2];
        let mut pick = u.x * 2.0 * total;
        let mut face = 0;
        while face < 5 && pick >= areas[face / 2] {
            pick -= areas[face / 2];
            face += 1;
        }
        let axis = face / 2;
        let v = ((pick / areas[axis]).clamp(0.0, 1.0), u.y);
        let (a1, a2) = ((axis + 1) % 3, (axis + 2) % 3);
        let mut p = self.min;
        p[axis] = if face % 2 == 1 { self.max[axis] } else { self.min[axis] };
        p[a1] = self.min[a1] + e[a1] * v.0;
        p[a2] = self.min[a2] + e[a2] * v.1;
        let mut n = Vec3::ZERO;
        n[axis] = if face % 2 == 1 { 1.0 } else { -1.0 };
        (p, n)
    }

    /// On a face of normal axis k, (u, v) are the other two coordinates scaled to [0, 1]
    /// over the box: (z, y) on the x faces, (x, z) on the y faces, (x, y) on the z faces.
    pub fn uv(&self, p: Vec3, ng: Vec3) -> Vec2 {
        let rel = (p - self.min) / (self.max - self.min);
        if ng.x != 0.0 {
            Vec2::new(rel.z, rel.y)
        } else if ng.y != 0.0 {
            Vec2::new(rel.x, rel.z)
        } else {
            Vec2::new(rel.x, rel.y)
        }
    }
}

/// The axes (u, v) follow on a face whose normal is along `axis`: (z, y) on the x faces,
/// (x, z) on the y faces, (x, y) on the z faces, as [`AaBox::uv`].
fn face_axes(axis: usize) -> (usize, usize) {
    match axis {
        0 => (2, 1),
        1 => (0, 2),
        _ => (0, 1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_util::ray;
    use approx::assert_relative_eq;

    fn cube() -> AaBox {
        AaBox::new(Vec3::new(-1.0, -1.0, -6.0), Vec3::new(1.0, 1.0, -4.0))
    }

    #[test]
    fn hit_from_outside_and_face_normal() {
        let r = ray([0.0, 0.0, 0.0], [0.0, 0.0, -1.0]);
        let h = cube().intersect(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 4.0);
        assert_eq!(cube().surface(&r, &h).ng, Vec3::Z);
        let r = ray([5.0, 0.5, -5.0], [-1.0, 0.0, 0.0]);
        let h = cube().intersect(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 4.0);
        assert_eq!(cube().surface(&r, &h).ng, Vec3::X);
    }

    #[test]
    fn hit_from_inside_is_the_exit() {
        let r = ray([0.0, 0.0, -5.0], [0.0, 1.0, 0.0]);
        let h = cube().intersect(&r, f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 1.0);
        assert_eq!(cube().surface(&r, &h).ng, Vec3::Y);
    }

    #[test]
    fn axis_parallel_rays() {
        // In the plane of a face: the NaN of 0 * inf must not make a hit or hide one.
        let b = cube();
        assert!(b.intersect(&ray([2.0, 0.0, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).is_none());
        let h = b.intersect(&ray([0.5, 0.0, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 4.0);
    }

    #[test]
    fn grazing_an_edge() {
        let h = cube().intersect(&ray([1.0 - 1e-5, 0.0, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY);
        assert_relative_eq!(h.unwrap().t, 4.0);
        assert!(
            cube()
                .intersect(&ray([1.0 + 1e-5, 0.0, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY)
                .is_none()
        );
    }

    #[test]
    fn exit_skips_the_entry() {
        let r = ray([0.0, 0.0, -4.0], [0.0, 0.0, -1.0]);
        assert_relative_eq!(cube().intersect_exit(&r, f32::INFINITY).unwrap().t, 2.0);
    }

    #[test]
    fn uv_on_faces() {
        let b = cube();
        let uv = b.uv(Vec3::new(0.0, 0.5, -4.0), Vec3::Z);
        assert_relative_eq!(uv.x, 0.5);
        assert_relative_eq!(uv.y, 0.75);
    }
}
