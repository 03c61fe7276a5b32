use super::{Hit, SurfacePoint};
use crate::math::{Ray, Vec3, gamma};
use glam::Vec2;

/// The infinite plane `P . normal + offset = 0`, stored with a unit normal.
#[derive(Clone, Debug, PartialEq)]
pub struct Plane {
    /// Unit normal: the front side.
    pub normal: Vec3,
    /// Offset for the unit normal.
    pub offset: f32,
    /// Texture axes: `u = P . U`, `v = P . V`.
    u_axis: Vec3,
    v_axis: Vec3,
}

impl Plane {
    /// The plane `P . normal + offset = 0` for a non-zero `normal` of any length.
    pub fn new(normal: Vec3, offset: f32) -> Plane {
        // In f64, scaled first: the f32 length of [0, 1e-25, 0] is 0 and of [0, 1e20, 0]
        // infinite, and either would make the normal NaN or zero.
        let n64 = normal.as_dvec3();
        let len = n64.length();
        let n = crate::limits::normalize_f64(n64).unwrap_or(glam::DVec3::Y).as_vec3a();
        let offset = (f64::from(offset) / len) as f32;
        let u_axis = n.cross(Vec3::Z).try_normalize().unwrap_or(Vec3::X);
        Plane { normal: n, offset, u_axis, v_axis: u_axis.cross(n) }
    }

    #[inline(always)]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        let denom = self.normal.dot(ray.d);
        // A ray parallel to the plane never meets it (also when it lies in it).
        if denom == 0.0 {
            return None;
        }
        let t = -(self.normal.dot(ray.o) + self.offset) / denom;
        (t > 0.0 && t < t_max).then(|| Hit::at(t))
    }

    pub fn surface(&self, ray: &Ray, hit: &Hit) -> SurfacePoint {
        let p = ray.at(hit.t);
        // Project back onto the plane so the error no longer grows with t.
        let p = p - self.normal * (self.normal.dot(p) + self.offset);
        let p_err = (p.abs() + (self.normal * self.offset).abs()) * gamma(8);
        SurfacePoint::new(p, p_err, self.normal)
    }

    /// Texture coordinates and their tangents `(uv, dp/du, dp/dv)` at a point [`Self::surface`]
    /// found: computed only when a texture, a normal map or a footprint asks for them.
    pub fn uv_frame(&self, sp: &SurfacePoint) -> (Vec2, Vec3, Vec3) {
        // u and v are linear in P along orthonormal axes, which are then dp/du and dp/dv.
        (self.uv(sp.p), self.u_axis, self.v_axis)
    }

    pub fn uv(&self, p: Vec3) -> Vec2 {
        Vec2::new(p.dot(self.u_axis), p.dot(self.v_axis))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_util::ray;
    use approx::assert_relative_eq;

    fn floor() -> Plane {
        Plane::new(Vec3::new(0.0, 1.0, 0.0), 1.0)
    }

    #[test]
    fn floor_at_minus_one() {
        let h = floor().intersect(&ray([0.0; 3], [0.0, -1.0, 0.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 1.0);
        let h = floor().intersect(&ray([0.0; 3], [0.0, -1.0, -1.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 1.0);
    }

    #[test]
    fn normal_length_does_not_move_the_plane() {
        let p = Plane::new(Vec3::new(0.0, 4.0, 0.0), 4.0);
        let h = p.intersect(&ray([0.0; 3], [0.0, -1.0, 0.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 1.0);
    }

    #[test]
    fn hit_from_behind() {
        let h = floor().intersect(&ray([0.0, -3.0, 0.0], [0.0, 1.0, 0.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 2.0);
    }

    #[test]
    fn parallel_rays_miss() {
        assert!(floor().intersect(&ray([0.0; 3], [1.0, 0.0, 0.0]), f32::INFINITY).is_none());
        assert!(
            floor().intersect(&ray([0.0, -1.0, 0.0], [1.0, 0.0, 0.0]), f32::INFINITY).is_none()
        );
    }

    #[test]
    fn grazing_ray_hits_far_away() {
        let h = floor().intersect(&ray([0.0; 3], [1.0, -1e-3, 0.0]), f32::INFINITY).unwrap();
        assert_relative_eq!(h.t, 1000.0, max_relative = 1e-5);
    }

    #[test]
    fn plane_behind_the_ray_is_missed() {
        assert!(floor().intersect(&ray([0.0; 3], [0.0, 1.0, 0.0]), f32::INFINITY).is_none());
    }

    #[test]
    fn surface_point_is_on_the_plane() {
        let r = ray([0.0; 3], [0.3, -0.001, -0.5]);
        let h = floor().intersect(&r, f32::INFINITY).unwrap();
        let sp = floor().surface(&r, &h);
        assert_relative_eq!(sp.p.y, -1.0, max_relative = 1e-6);
        assert_eq!(sp.ng, Vec3::Y);
    }

    #[test]
    fn texture_axes_follow_the_scene_format() {
        let p = floor();
        assert_eq!(p.u_axis, Vec3::X);
        assert_eq!(p.v_axis, Vec3::Z);
        assert_eq!(p.uv(Vec3::new(0.5, -1.0, 0.25)), Vec2::new(0.5, 0.25));
        // A normal along z takes U = +x.
        let wall = Plane::new(Vec3::Z, 0.0);
        assert_eq!(wall.u_axis, Vec3::X);
        assert_eq!(wall.v_axis, Vec3::X.cross(Vec3::Z));
    }
}
