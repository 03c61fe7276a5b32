//! The shapes glint can intersect, one per file, and the one enum that holds them.
//!
//! Every shape answers two questions. `intersect` is the hot one: it returns only a
//! [`Hit`] (distance plus two shape-specific parameters). `surface` turns the winning hit
//! into a [`SurfacePoint`] (position, rounding error bound, geometric normal) and `uv`
//! gives texture coordinates, computed only when a texture asks for them.
//!
//! Glossary: `ng` is the unit geometric normal on the shape's front side (outward for
//! closed shapes); `t` is the ray parameter, so the hit is `o + t * d`.

mod aabox;
mod cylinder;
mod fractal;
mod mesh;
mod plane;
mod poly;
mod quad;
mod sphere;
mod torus;
mod triangle;
mod watertight;

pub use aabox::AaBox;
pub use cylinder::Cylinder;
pub use fractal::{Fractal, MAX_ITERATIONS as MAX_FRACTAL_ITERATIONS};
pub use mesh::{Mesh, MeshTransform, NO_PART, Traversal};
pub use plane::Plane;
pub use quad::Quad;
pub use sphere::Sphere;
pub use torus::Torus;
pub use triangle::Triangle;
pub use watertight::{RayTri, Shear};

use crate::math::{Aabb, Ray, Vec3};
use glam::Vec2;
use std::sync::Arc;

/// The result of a successful intersection test: the least a traversal needs to keep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit, in `(0, t_max)`.
    pub t: f32,
    /// Shape-specific surface parameters (barycentrics b1, b2 for a triangle; s, t on a quad;
    /// in `a`, which part of a cylinder: side, base cap or top cap).
    pub a: f32,
    pub b: f32,
    /// Which part of the shape was hit: the triangle of a mesh (its slot in the mesh's
    /// BVH order, see [`Mesh::file_index`]); 0 for every other shape.
    pub part: u32,
}

impl Hit {
    /// A hit with surface parameters `a`, `b` on a shape of one part.
    #[inline]
    pub fn new(t: f32, a: f32, b: f32) -> Hit {
        Hit { t, a, b, part: 0 }
    }

    /// A hit whose parameters are not needed (they are recomputed from the point).
    #[inline]
    pub fn at(t: f32) -> Hit {
        Hit::new(t, 0.0, 0.0)
    }

    /// A hit on part `part` of a shape (a mesh's triangle).
    #[inline]
    pub fn with_part(t: f32, a: f32, b: f32, part: u32) -> Hit {
        Hit { t, a, b, part }
    }
}

/// Where a ray met a surface, computed once for the closest hit.
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoint {
    pub p: Vec3,
    /// Per-axis bound on the absolute rounding error of `p`.
    pub p_err: Vec3,
    /// Unit geometric normal, front side (outward for closed shapes).
    pub ng: Vec3,
    /// Unit shading normal, on the same side of the surface as `ng`: the interpolated
    /// vertex normal of a smooth mesh, `ng` everywhere else. Shading uses it; ray offsets
    /// and the side a ray leaves to use `ng`.
    pub ns: Vec3,
}

impl SurfacePoint {
    /// A point of a surface without shading normals: `ns = ng`.
    #[inline]
    pub fn new(p: Vec3, p_err: Vec3, ng: Vec3) -> SurfacePoint {
        SurfacePoint { p, p_err, ng, ns: ng }
    }
}

/// One primitive's geometry. A closed set, so an enum with one `match` per operation.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    Sphere(Sphere),
    Plane(Plane),
    Triangle(Triangle),
    Quad(Quad),
    Box(AaBox),
    Cylinder(Cylinder),
    Torus(Torus),
    Fractal(Fractal),
    /// A triangle mesh with its own BVH; shared, since one can be large.
    Mesh(Arc<Mesh>),
}

impl Shape {
    /// The nearest hit with `0 < t < t_max`.
    #[inline(always)]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        match self {
            Shape::Sphere(s) => s.intersect(ray, t_max),
            Shape::Plane(s) => s.intersect(ray, t_max),
            Shape::Triangle(s) => s.intersect(ray, t_max),
            Shape::Quad(s) => s.intersect(ray, t_max),
            Shape::Box(s) => s.intersect(ray, t_max),
            Shape::Cylinder(s) => s.intersect(ray, t_max),
            Shape::Torus(s) => s.intersect(ray, t_max),
            Shape::Fractal(s) => s.intersect(ray, t_max),
            Shape::Mesh(m) => m.intersect(ray, t_max, NO_PART),
        }
    }

    /// For a ray that leaves this shape's surface into its inside: the hit where it leaves
    /// the shape again, skipping the point it starts from. `None` for open shapes, which a
    /// ray leaving them cannot hit again.
    #[inline(always)]
    pub fn intersect_exit(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        match self {
            Shape::Sphere(s) => s.intersect_exit(ray, t_max),
            Shape::Box(s) => s.intersect_exit(ray, t_max),
            Shape::Cylinder(s) => s.intersect_exit(ray, t_max),
            Shape::Torus(s) => s.intersect_exit(ray, t_max),
            Shape::Fractal(s) => s.intersect_leaving(ray, t_max, true),
            Shape::Plane(_) | Shape::Triangle(_) | Shape::Quad(_) | Shape::Mesh(_) => None,
        }
    }

    /// For a ray that starts on this shape's surface, going `inward` (against the outward
    /// normal) or not: the next hit on this same shape, skipping the point it starts from.
    /// A flat or convex shape cannot be hit again by a ray leaving it outward, so that is
    /// `None` without a test; inward it is [`Shape::intersect_exit`]. A torus or a fractal
    /// can be hit again after leaving outward (across the hole, in a tunnel), so they
    /// answer for themselves.
    #[inline(always)]
    pub fn intersect_leaving(&self, ray: &Ray, t_max: f32, inward: bool) -> Option<Hit> {
        match self {
            Shape::Torus(s) => s.intersect_leaving(ray, t_max),
            Shape::Fractal(s) => s.intersect_leaving(ray, t_max, inward),
            _ if inward => self.intersect_exit(ray, t_max),
            _ => None,
        }
    }

    /// Position, error bound and geometric normal of a hit found by `intersect`.
    #[inline]
    pub fn surface(&self, ray: &Ray, hit: &Hit) -> SurfacePoint {
        match self {
            Shape::Sphere(s) => s.surface(ray, hit),
            Shape::Plane(s) => s.surface(ray, hit),
            Shape::Triangle(s) => s.surface(hit),
            Shape::Quad(s) => s.surface(hit),
            Shape::Box(s) => s.surface(ray, hit),
            Shape::Cylinder(s) => s.surface(ray, hit),
            Shape::Torus(s) => s.surface(ray, hit),
            Shape::Fractal(s) => s.surface(ray, hit),
            Shape::Mesh(m) => m.surface(ray, hit),
        }
    }

    /// Texture coordinates at a surface point, as `docs/scene-format.md` defines them.
    pub fn uv(&self, sp: &SurfacePoint, hit: &Hit) -> Vec2 {
        match self {
            Shape::Sphere(s) => s.uv(sp.p),
            Shape::Plane(s) => s.uv(sp.p),
            Shape::Triangle(_) | Shape::Quad(_) => Vec2::new(hit.a, hit.b),
            Shape::Box(s) => s.uv(sp.p, sp.ng),
            Shape::Cylinder(s) => s.uv(sp.p, hit),
            Shape::Torus(s) => s.uv(sp.p),
            Shape::Fractal(s) => s.uv(sp.p, sp.ng),
            Shape::Mesh(m) => m.uv(hit),
        }
    }

    /// Bounds, or `None` for an unbounded plane.
    pub fn bounds(&self) -> Option<Aabb> {
        match self {
            Shape::Sphere(s) => Some(s.bounds()),
            Shape::Plane(_) => None,
            Shape::Triangle(s) => Some(s.bounds()),
            Shape::Quad(s) => Some(s.bounds()),
            Shape::Box(s) => Some(Aabb { min: s.min, max: s.max }),
            Shape::Cylinder(s) => Some(s.bounds()),
            Shape::Torus(s) => Some(s.bounds()),
            Shape::Fractal(s) => Some(s.bounds()),
            Shape::Mesh(m) => Some(m.bounds()),
        }
    }

    /// Surface area, for area light sampling; infinite for a plane.
    pub fn area(&self) -> f32 {
        match self {
            Shape::Sphere(s) => 4.0 * std::f32::consts::PI * s.radius * s.radius,
            Shape::Plane(_) => f32::INFINITY,
            Shape::Triangle(s) => s.area(),
            Shape::Quad(s) => s.edge_u.cross(s.edge_v).length(),
            Shape::Box(s) => {
                let e = s.max - s.min;
                2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
            }
            Shape::Cylinder(s) => s.area(),
            Shape::Torus(s) => s.area(),
            Shape::Fractal(s) => s.area(),
            Shape::Mesh(m) => m.area(),
        }
    }
}

/// Rounding error bound of `a + b * s + c * t`, per axis.
#[inline]
pub(crate) fn affine_err(a: Vec3, b: Vec3, s: f32, c: Vec3, t: f32) -> Vec3 {
    (a.abs() + (b * s).abs() + (c * t).abs()) * crate::math::gamma(6)
}

#[cfg(test)]
pub(crate) mod test_util {
    use crate::math::{Ray, Vec3};

    pub fn ray(o: [f32; 3], d: [f32; 3]) -> Ray {
        Ray::new(Vec3::from(o), Vec3::from(d))
    }
}
