//! What a hit needs to look up its textures: texture coordinates, the width of the ray's
//! footprint in texture space (for trilinear filtering), and the tangent frame a normal
//! map is expressed in.
//!
//! **Footprint: ray cones** (Akenine-Moller et al., "Texture Level of Detail Strategies for
//! Real-Time Ray Tracing", Ray Tracing Gems, ch. 20). A camera ray is a cone of spread
//! angle `atan(2 tan(fov / 2) / height)`, one pixel, and width 0 at the eye; at distance
//! `t` it is `width + spread * t` wide. A mirror or glass bounce continues the cone from
//! the hit with the width it has there and the same spread (the curvature term, which
//! would widen it after a convex mirror, is left out, and so is the change of spread by
//! refraction), and so does every bounce of a path. At a hit the width in texture
//! coordinates is `cone width * uv density / |cos(incidence)|`, the `1 / cos` stretching
//! the footprint along the direction the surface is seen at a slant. The uv density
//! (texture coordinates per unit of length) is the square root of the uv-to-world area
//! ratio: 1 on a plane, `1 / sqrt(|edge_u x edge_v|)` on a quad or triangle,
//! `1 / (pi r sqrt(2 sin(theta)))` on a sphere, `1 / sqrt(a b)` on a box face of sides
//! `a`, `b`. A trilinear texture then reads the MIP level `log2(width * scale *
//! sqrt(w h))`. All of it is computed only for materials with a trilinear texture.
//!
//! **Normal maps** are tangent space: a texel's RGB in [0, 1] maps to `2 * rgb - 1`, with
//! x along the direction of growing u, y along growing v (both from the primitive's
//! parameterisation, made orthonormal to the normal) and z out of the surface (the
//! geometric normal's front side). A flat normal map is `(0.5, 0.5, 1)`.

use crate::camera::Camera;
use crate::geometry::{Shape, SurfacePoint};
use crate::math::{Frame, Rgb, Vec3};
use crate::scene::{Interaction, Scene};
use glam::Vec2;
use std::f32::consts::PI;

/// A ray cone: the ray's footprint grows as `width + spread * t`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Cone {
    /// Width at the ray's origin, in scene units.
    pub width: f32,
    /// Spread angle, radians (small, so `tan(spread) ~ spread`).
    pub spread: f32,
}

impl Cone {
    /// The cone of a camera ray: one pixel's angle, from a point.
    pub fn camera(camera: &Camera) -> Cone {
        Cone { width: 0.0, spread: camera.pixel_spread() }
    }

    /// Width at distance `t` along the ray.
    #[inline]
    pub fn width_at(&self, t: f32) -> f32 {
        (self.width + self.spread * t).abs()
    }

    /// The cone of a ray reflected or refracted at distance `t`: it starts as wide as
    /// this one is there and keeps its spread.
    #[inline]
    pub fn continued(&self, t: f32) -> Cone {
        Cone { width: self.width_at(t), spread: self.spread }
    }
}

/// Where a hit reads its textures.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TexCoord {
    /// Texture coordinates (zero when no texture of the material reads them).
    pub uv: Vec2,
    /// Footprint width in units of (u, v) (zero when no texture needs it).
    pub width: f32,
}

/// Slant below which the `1 / cos` stretch stops growing: beyond it the footprint already
/// covers the whole texture.
const MIN_COS: f32 = 1e-4;

/// Texture coordinates per unit of length on the surface at `sp`: the square root of the
/// ratio of uv area to surface area.
pub fn uv_density(shape: &Shape, sp: &SurfacePoint) -> f32 {
    let density = match shape {
        Shape::Plane(_) => 1.0,
        Shape::Sphere(s) => {
            // du = dphi / 2pi over a latitude circle of radius r sin(theta), dv = dtheta / pi.
            let d = (sp.p - s.center) / s.radius;
            let sin_theta = (1.0 - d.y * d.y).max(0.0).sqrt().max(1e-4);
            1.0 / (PI * s.radius * (2.0 * sin_theta).sqrt())
        }
        Shape::Triangle(t) => 1.0 / (t.v[1] - t.v[0]).cross(t.v[2] - t.v[0]).length().sqrt(),
        Shape::Quad(q) => 1.0 / q.edge_u.cross(q.edge_v).length().sqrt(),
        Shape::Box(b) => {
            let e = b.max - b.min;
            let (a, c) = box_face_axes(sp.ng);
            1.0 / (e[a] * e[c]).sqrt()
        }
        // Shapes this module does not know yet: one texture unit per unit of length,
        // until they give their own.
        #[allow(unreachable_patterns)]
        _ => 1.0,
    };
    if density.is_finite() { density } else { 0.0 }
}

/// The axes (u, v) follow on the box face with normal `ng`: (z, y) on the x faces, (x, z)
/// on the y faces, (x, y) on the z faces (see the README).
fn box_face_axes(ng: Vec3) -> (usize, usize) {
    if ng.x != 0.0 {
        (2, 1)
    } else if ng.y != 0.0 {
        (0, 2)
    } else {
        (0, 1)
    }
}

/// The directions of growing u and of growing v on the surface (`dp/du`, `dp/dv`, not
/// normalised), or `None` where the parameterisation is degenerate (a sphere's poles).
pub fn uv_tangents(shape: &Shape, sp: &SurfacePoint) -> Option<(Vec3, Vec3)> {
    let (du, dv) = match shape {
        Shape::Plane(plane) => {
            // u and v are linear in P with no constant term, so their gradients are the
            // plane's texture axes.
            let grad = |axis: Vec3| plane.uv(axis);
            let (gx, gy, gz) = (grad(Vec3::X), grad(Vec3::Y), grad(Vec3::Z));
            (Vec3::new(gx.x, gy.x, gz.x), Vec3::new(gx.y, gy.y, gz.y))
        }
        Shape::Sphere(s) => {
            // u = phi / 2pi with phi = atan2(-d.z, d.x), v = theta / pi with theta = acos(d.y).
            let d = (sp.p - s.center) / s.radius;
            (Vec3::new(d.z, 0.0, -d.x), Vec3::new(d.y * d.x, d.y * d.y - 1.0, d.y * d.z))
        }
        Shape::Triangle(t) => (t.v[1] - t.v[0], t.v[2] - t.v[0]),
        Shape::Quad(q) => (q.edge_u, q.edge_v),
        Shape::Box(_) => {
            let (a, c) = box_face_axes(sp.ng);
            let mut du = Vec3::ZERO;
            let mut dv = Vec3::ZERO;
            du[a] = 1.0;
            dv[c] = 1.0;
            (du, dv)
        }
        #[allow(unreachable_patterns)]
        _ => return None,
    };
    (du.length_squared() > 0.0 && dv.length_squared() > 0.0).then_some((du, dv))
}

/// An orthonormal frame with `z = n` (unit), `x` along `du` and `y` toward `dv` as far as
/// they allow; any frame around `n` where they are degenerate.
pub fn tangent_frame(n: Vec3, tangents: Option<(Vec3, Vec3)>) -> Frame {
    if let Some((du, dv)) = tangents {
        let t = du - n * n.dot(du);
        let t_len = t.length();
        if t_len > 1e-6 * du.length() && t_len > 0.0 {
            let x = t / t_len;
            let b = dv - n * n.dot(dv) - x * x.dot(dv);
            let b_len = b.length();
            let y = if b_len > 1e-6 * dv.length() && b_len > 0.0 { b / b_len } else { n.cross(x) };
            return Frame { x, y, z: n };
        }
    }
    Frame::from_z(n)
}

/// The normal a tangent-space normal map texel `rgb` gives around the unit normal `n`;
/// `n` itself where the texel decodes to a zero vector or one at or below the surface.
pub fn perturb_normal(n: Vec3, tangents: Option<(Vec3, Vec3)>, rgb: Rgb) -> Vec3 {
    let m = rgb * 2.0 - Rgb::ONE;
    let f = tangent_frame(n, tangents);
    let p = f.x * m.x + f.y * m.y + f.z * m.z;
    let len = p.length();
    if len > 1e-6 && p.dot(n) > 0.0 && len.is_finite() { p / len } else { n }
}

impl Scene {
    /// Texture coordinates and footprint of hit `it` (reached along unit direction `d` by
    /// `cone`) for its material's textures, each computed only if one of them needs it.
    #[inline]
    pub fn tex_coord(&self, it: &Interaction, d: Vec3, cone: Cone) -> TexCoord {
        let prim = &self.primitives[it.prim as usize];
        let material = &self.materials[prim.material as usize];
        let normal_map = self.normal_map(prim.material);
        if !material.needs_uv() && normal_map.is_none() {
            return TexCoord::default();
        }
        let uv = prim.shape.uv(&it.surface, &it.hit);
        let needs_width =
            material.needs_footprint() || normal_map.is_some_and(|m| m.needs_footprint());
        let width = if needs_width {
            let cos = d.dot(it.surface.ng).abs().max(MIN_COS);
            cone.width_at(it.hit.t) * uv_density(&prim.shape, &it.surface) / cos
        } else {
            0.0
        };
        TexCoord { uv, width }
    }

    /// The normal map of material `material`, if it has one.
    #[inline]
    pub fn normal_map(&self, material: u32) -> Option<&crate::texture::Texture> {
        self.normal_maps.get(material as usize).and_then(Option::as_ref)
    }

    /// The shading normal at `it`: `n` (the geometric normal turned toward `wo`), tilted by
    /// the material's normal map if it has one. A tilt that would put `wo` below the
    /// shading surface is dropped (`n` is returned), so shading never sees the viewer
    /// from behind.
    #[inline]
    pub fn shading_normal(&self, it: &Interaction, tc: &TexCoord, n: Vec3, wo: Vec3) -> Vec3 {
        let prim = &self.primitives[it.prim as usize];
        let Some(map) = self.normal_map(prim.material) else {
            return n;
        };
        let ng = it.surface.ng;
        let tilted = perturb_normal(ng, uv_tangents(&prim.shape, &it.surface), map.eval_at(tc));
        let ns = if n.dot(ng) >= 0.0 { tilted } else { -tilted };
        if ns.dot(wo) > 0.0 { ns } else { n }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::desc::CameraDesc;
    use crate::geometry::{AaBox, Plane, Quad, Sphere};
    use approx::assert_relative_eq;

    /// The surface point where a ray from `o` along `d` meets `shape`.
    fn hit(shape: &Shape, o: Vec3, d: Vec3) -> SurfacePoint {
        let ray = crate::math::Ray::new(o, d.normalize());
        let h = shape.intersect(&ray, f32::INFINITY).expect("the test ray hits");
        shape.surface(&ray, &h)
    }

    #[test]
    fn camera_spread_is_one_pixel() {
        let c = Camera::new(&CameraDesc::default(), 100, 50);
        // fov 90: tan(45) = 1, so the image is 2 high at distance 1 over 50 pixels.
        assert_relative_eq!(Cone::camera(&c).spread, (2.0f32 / 50.0).atan());
        let cone = Cone { width: 0.5, spread: 0.01 };
        assert_relative_eq!(cone.width_at(10.0), 0.6);
        assert_eq!(cone.continued(10.0), Cone { width: 0.6, spread: 0.01 });
    }

    #[test]
    fn uv_density_follows_the_parameterisations() {
        let down = Vec3::NEG_Y;
        let plane = Shape::Plane(Plane::new(Vec3::Y, 0.0));
        assert_eq!(uv_density(&plane, &hit(&plane, Vec3::Y, down)), 1.0);
        let q = Shape::Quad(Quad::new(Vec3::ZERO, Vec3::Z * 9.0, Vec3::X * 4.0).unwrap());
        let at = hit(&q, Vec3::new(1.0, 1.0, 1.0), down);
        assert_relative_eq!(uv_density(&q, &at), 1.0 / 6.0);
        let b = Shape::Box(AaBox::new(Vec3::ZERO, Vec3::new(1.0, 4.0, 9.0)));
        // An x face: (u, v) = (z, y) over 9 and 4.
        let at = hit(&b, Vec3::new(3.0, 1.0, 1.0), Vec3::NEG_X);
        assert_eq!(at.ng, Vec3::X);
        assert_relative_eq!(uv_density(&b, &at), 1.0 / 6.0);
        // On the equator of a sphere of radius 2: du/ds = 1 / (4 pi), dv/ds = 1 / (2 pi).
        let s = Shape::Sphere(Sphere::new(Vec3::ZERO, 2.0));
        let expected = (1.0 / (4.0 * PI) * 1.0 / (2.0 * PI)).sqrt();
        let at = hit(&s, Vec3::X * 5.0, Vec3::NEG_X);
        assert_relative_eq!(uv_density(&s, &at), expected, max_relative = 1e-5);
    }

    #[test]
    fn tangents_point_where_u_and_v_grow() {
        // Sphere at +x: phi grows toward -z; theta (v) grows downward.
        let s = Sphere::new(Vec3::ZERO, 1.0);
        let shape = Shape::Sphere(s.clone());
        let at = hit(&shape, Vec3::X * 3.0, Vec3::NEG_X);
        let (du, dv) = uv_tangents(&shape, &at).unwrap();
        let eps = 1e-3;
        let step = |dir: Vec3| s.uv((Vec3::X + dir * eps).normalize()) - s.uv(Vec3::X);
        assert!(step(du.normalize()).x > 0.0 && step(dv.normalize()).y > 0.0);
        // Plane with normal +y: U = +x, V = +z.
        let plane = Shape::Plane(Plane::new(Vec3::Y, 0.0));
        let (du, dv) = uv_tangents(&plane, &hit(&plane, Vec3::Y, Vec3::NEG_Y)).unwrap();
        assert_eq!((du, dv), (Vec3::X, Vec3::Z));
        // A sphere's pole has no u direction.
        assert!(uv_tangents(&shape, &hit(&shape, Vec3::Y * 3.0, Vec3::NEG_Y)).is_none());
    }

    #[test]
    fn normal_map_texels_tilt_the_normal_the_documented_way() {
        let t = Some((Vec3::X, Vec3::Z));
        // Flat texel: the normal itself.
        let flat = perturb_normal(Vec3::Y, t, Rgb::new(0.5, 0.5, 1.0));
        assert!((flat - Vec3::Y).length() < 1e-6);
        // +x in tangent space tilts toward +u.
        let n = perturb_normal(Vec3::Y, t, Rgb::new(1.0, 0.5, 1.0));
        assert!((n - Vec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-6);
        let n = perturb_normal(Vec3::Y, t, Rgb::new(0.5, 0.0, 1.0));
        assert!((n - Vec3::new(0.0, 1.0, -1.0).normalize()).length() < 1e-6);
        // A texel below the surface or zero leaves the normal as it is.
        assert_eq!(perturb_normal(Vec3::Y, t, Rgb::new(0.5, 0.5, 0.0)), Vec3::Y);
        assert_eq!(perturb_normal(Vec3::Y, t, Rgb::new(0.5, 0.5, 0.5)), Vec3::Y);
        assert_eq!(perturb_normal(Vec3::Y, None, Rgb::splat(f32::NAN)), Vec3::Y);
    }
}
