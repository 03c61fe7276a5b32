use super::{Hit, RayTri, SurfacePoint};
use crate::math::{Aabb, Ray, Vec3, gamma};
use crate::sampling::uniform_triangle;
use glam::Vec2;

/// A triangle `v[0], v[1], v[2]`; its front is `(v[1] - v[0]) x (v[2] - v[0])`.
#[derive(Clone, Debug, PartialEq)]
pub struct Triangle {
    /// The vertices as written: the watertight test works on them, not on edges.
    pub v: [Vec3; 3],
    /// Unit geometric normal.
    pub n: Vec3,
}

impl Triangle {
    /// `None` for a degenerate triangle: zero area to float precision, or not finite.
    pub fn new(v: [Vec3; 3]) -> Option<Triangle> {
        let (e1, e2) = (v[1] - v[0], v[2] - v[0]);
        let n = non_degenerate_normal(e1, e2)?;
        Some(Triangle { v, n })
    }

    /// The watertight test of [`RayTri`], the one mesh triangles use, so that a
    /// triangle written in the scene and one read from an OBJ meet rays alike; returns
    /// the barycentrics of vertices 1 and 2.
    #[inline(always)]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        RayTri::new(ray).intersect(&self.v, t_max, 0)
    }

    pub fn surface(&self, hit: &Hit) -> SurfacePoint {
        let (p0, e1, e2) = (self.v[0], self.v[1] - self.v[0], self.v[2] - self.v[0]);
        let p = p0 + e1 * hit.a + e2 * hit.b;
        SurfacePoint::new(p, super::affine_err(p0, e1, hit.a, e2, hit.b), self.n)
    }

    /// Texture coordinates and their tangents `(uv, dp/du, dp/dv)` at a point [`Self::surface`]
    /// found: computed only when a texture, a normal map or a footprint asks for them.
    pub fn uv_frame(&self, hit: &Hit) -> (Vec2, Vec3, Vec3) {
        // (u, v) are the barycentrics of vertices 1 and 2, so dp/du and dp/dv are the edges.
        (Vec2::new(hit.a, hit.b), self.v[1] - self.v[0], self.v[2] - self.v[0])
    }

    /// The (u, v) of a point in the triangle's plane: the barycentrics of vertices 1 and
    /// 2, as [`Self::uv_frame`] gives them for a hit.
    pub fn uv_of(&self, p: Vec3) -> Vec2 {
        let (e1, e2, q) = (self.v[1] - self.v[0], self.v[2] - self.v[0], p - self.v[0]);
        // q = a e1 + b e2 solved by Cramer's rule on the normal equations.
        let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
        let (q1, q2) = (q.dot(e1), q.dot(e2));
        let det = d11 * d22 - d12 * d12;
        if det == 0.0 {
            return Vec2::ZERO;
        }
        Vec2::new((d22 * q1 - d12 * q2) / det, (d11 * q2 - d12 * q1) / det)
    }

    /// A point uniform by area, from two uniform numbers.
    pub fn sample_area(&self, u: Vec2) -> Vec3 {
        let b = uniform_triangle(u);
        self.v[0] + (self.v[1] - self.v[0]) * b.x + (self.v[2] - self.v[0]) * b.y
    }

    pub fn area(&self) -> f32 {
        0.5 * (self.v[1] - self.v[0]).cross(self.v[2] - self.v[0]).length()
    }

    pub fn bounds(&self) -> Aabb {
        Aabb { min: self.v[0], max: self.v[0] }.grow(self.v[1]).grow(self.v[2])
    }
}

/// The unit normal of the parallelogram spanned by `a` and `b`, or `None` when they are
/// parallel to float precision (the cross product is lost in the rounding of its terms).
pub(crate) fn non_degenerate_normal(a: Vec3, b: Vec3) -> Option<Vec3> {
    let c = a.cross(b);
    let len = c.length();
    let scale = a.length() * b.length();
    if !(len.is_finite() && scale.is_finite()) || len <= gamma(4) * scale {
        return None;
    }
    Some(c / len)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_util::ray;
    use approx::assert_relative_eq;

    fn tri() -> Triangle {
        Triangle::new([
            Vec3::new(0.0, 0.0, -2.0),
            Vec3::new(1.0, 0.0, -2.0),
            Vec3::new(0.0, 1.0, -2.0),
        ])
        .unwrap()
    }

    #[test]
    fn known_hit_and_barycentrics() {
        let h = tri().intersect(&ray([0.25, 0.5, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 2.0);
        assert_relative_eq!(h.a, 0.25);
        assert_relative_eq!(h.b, 0.5);
        let sp = tri().surface(&h);
        assert_relative_eq!(sp.p.x, 0.25);
        assert_eq!(sp.ng, Vec3::Z);
    }

    #[test]
    fn both_sides_are_hit() {
        let h = tri().intersect(&ray([0.2, 0.2, -4.0], [0.0, 0.0, 1.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 2.0);
    }

    #[test]
    fn outside_and_parallel_miss() {
        let t = tri();
        assert!(t.intersect(&ray([0.6, 0.6, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).is_none());
        assert!(t.intersect(&ray([-0.1, 0.5, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).is_none());
        assert!(t.intersect(&ray([0.0, 0.0, -2.0], [1.0, 1.0, 0.0]), f32::INFINITY).is_none());
        assert!(t.intersect(&ray([0.2, 0.2, -1.0], [0.0, 0.0, 1.0]), f32::INFINITY).is_none());
    }

    #[test]
    fn grazing_ray_near_an_edge() {
        let t = tri();
        let h = t.intersect(&ray([0.5, 1e-4, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.b, 1e-4, max_relative = 1e-3);
        assert!(t.intersect(&ray([0.5, -1e-4, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).is_none());
    }

    #[test]
    fn degenerate_triangles_are_refused() {
        let a = Vec3::ZERO;
        assert!(Triangle::new([a, a, Vec3::X]).is_none());
        assert!(Triangle::new([a, Vec3::X, Vec3::X * 2.0]).is_none());
        assert!(Triangle::new([a, Vec3::X, Vec3::new(1e6, 1e-3, 0.0)]).is_none());
        assert!(Triangle::new([a, Vec3::X, Vec3::new(f32::NAN, 0.0, 0.0)]).is_none());
        // Tiny but well-shaped is fine.
        assert!(Triangle::new([a, Vec3::X * 1e-6, Vec3::Y * 1e-6]).is_some());
    }
}
