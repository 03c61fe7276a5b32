use super::triangle::non_degenerate_normal;
use super::{Hit, SurfacePoint};
use crate::math::{Aabb, Ray, Vec3};
use glam::Vec2;

/// The parallelogram `corner + s * edge_u + t * edge_v`, `s, t` in [0, 1]; front
/// `edge_u x edge_v`.
#[derive(Clone, Debug, PartialEq)]
pub struct Quad {
    pub corner: Vec3,
    pub edge_u: Vec3,
    pub edge_v: Vec3,
    /// Unit geometric normal.
    pub n: Vec3,
    /// `cross(edge_u, edge_v) / |cross|^2`: turns a point's offset into (s, t) by two dots.
    w: Vec3,
}

impl Quad {
    /// `None` for a degenerate quad (parallel or zero edges, or not finite).
    pub fn new(corner: Vec3, edge_u: Vec3, edge_v: Vec3) -> Option<Quad> {
        let n = non_degenerate_normal(edge_u, edge_v)?;
        let c = edge_u.cross(edge_v);
        Some(Quad { corner, edge_u, edge_v, n, w: c / c.length_squared() })
    }

    #[inline(always)]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        let denom = self.n.dot(ray.d);
        if denom == 0.0 {
            return None;
        }
        let t = self.n.dot(self.corner - ray.o) / denom;
        if !(t > 0.0 && t < t_max) {
            return None;
        }
        let q = ray.at(t) - self.corner;
        let s = self.w.dot(q.cross(self.edge_v));
        let v = self.w.dot(self.edge_u.cross(q));
        ((0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&v)).then_some(Hit::new(t, s, v))
    }

    pub fn surface(&self, hit: &Hit) -> SurfacePoint {
        let p = self.corner + self.edge_u * hit.a + self.edge_v * hit.b;
        let p_err = super::affine_err(self.corner, self.edge_u, hit.a, self.edge_v, hit.b);
        SurfacePoint::new(p, p_err, self.n)
    }

    /// Texture coordinates and their tangents `(uv, dp/du, dp/dv)` at a point [`Self::surface`]
    /// found: computed only when a texture, a normal map or a footprint asks for them.
    pub fn uv_frame(&self, hit: &Hit) -> (Vec2, Vec3, Vec3) {
        // (u, v) = (s, t), so dp/du and dp/dv are the edges.
        (Vec2::new(hit.a, hit.b), self.edge_u, self.edge_v)
    }

    /// The (u, v) of a point on the quad (the `(s, t)` of [`Self::intersect`]): what an
    /// area light reads its texture at for a point it sampled.
    pub fn uv_of(&self, p: Vec3) -> Vec2 {
        let q = p - self.corner;
        Vec2::new(self.w.dot(q.cross(self.edge_v)), self.w.dot(self.edge_u.cross(q)))
    }

    pub fn area(&self) -> f32 {
        self.edge_u.cross(self.edge_v).length()
    }

    /// A point uniform by area, from two uniform numbers.
    pub fn sample_area(&self, u: Vec2) -> Vec3 {
        self.corner + self.edge_u * u.x + self.edge_v * u.y
    }

    pub fn bounds(&self) -> Aabb {
        let (c, u, v) = (self.corner, self.edge_u, self.edge_v);
        Aabb { min: c, max: c }.grow(c + u).grow(c + v).grow(c + u + v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_util::ray;
    use approx::assert_relative_eq;

    fn quad() -> Quad {
        // 2 wide along x, 1 tall along y, at z = -3, facing +z.
        Quad::new(Vec3::new(-1.0, 0.0, -3.0), Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0))
            .unwrap()
    }

    #[test]
    fn known_hit_and_parameters() {
        let h = quad().intersect(&ray([0.5, 0.25, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 3.0);
        assert_relative_eq!(h.a, 0.75);
        assert_relative_eq!(h.b, 0.25);
        assert_eq!(quad().surface(&h).ng, Vec3::Z);
    }

    #[test]
    fn oblique_quad() {
        let q = Quad::new(Vec3::ZERO, Vec3::new(1.0, 0.0, -1.0), Vec3::new(0.0, 1.0, 0.0)).unwrap();
        let h = q.intersect(&ray([0.5, 0.5, 1.0], [0.0, 0.0, -1.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 1.5, max_relative = 1e-6);
        assert_relative_eq!(h.a, 0.5, max_relative = 1e-6);
    }

    #[test]
    fn misses_outside_behind_and_parallel() {
        let q = quad();
        assert!(q.intersect(&ray([1.5, 0.5, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).is_none());
        assert!(q.intersect(&ray([0.0, -0.1, 0.0], [0.0, 0.0, -1.0]), f32::INFINITY).is_none());
        assert!(q.intersect(&ray([0.0, 0.5, -4.0], [0.0, 0.0, -1.0]), f32::INFINITY).is_none());
        assert!(q.intersect(&ray([0.0, 0.5, -3.0], [1.0, 0.0, 0.0]), f32::INFINITY).is_none());
    }

    #[test]
    fn hit_from_the_back() {
        let h = quad().intersect(&ray([0.0, 0.5, -5.0], [0.0, 0.0, 1.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 2.0);
    }

    #[test]
    fn degenerate_quads_are_refused() {
        assert!(Quad::new(Vec3::ZERO, Vec3::X, Vec3::X * 3.0).is_none());
        assert!(Quad::new(Vec3::ZERO, Vec3::ZERO, Vec3::Y).is_none());
        assert!(Quad::new(Vec3::ZERO, Vec3::X, Vec3::new(f32::INFINITY, 1.0, 0.0)).is_none());
    }
}
