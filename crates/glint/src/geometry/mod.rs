//! The shapes glint can intersect, one per file, and the one enum that holds them.
//!
//! Every shape answers its questions itself. `intersect` is the hot one: it returns only a
//! [`Hit`] (distance, two shape-specific parameters and the part hit). `surface` turns the
//! winning hit into the full [`SurfacePoint`]: position and its rounding error bound, the
//! geometric and shading normals, texture coordinates and their tangents `dp/du`,
//! `dp/dv` (from which the texture footprint and the normal-map frame follow, with no
//! per-shape code outside the shape). A shape that can be an area light samples a point
//! of itself for a reference point ([`Shape::sample`]) and gives the density of doing so
//! ([`Shape::pdf`]).
//!
//! Glossary: `ng` is the unit geometric normal on the shape's front side (outward for
//! closed shapes); `t` is the ray parameter, so the hit is `o + t * d`.
//!
//! # Adding a shape
//!
//! 1. Its own file here (`geometry/foo.rs`) with `intersect`, `intersect_exit` if it is
//!    closed, `surface` (every field of [`SurfacePoint`], `uv` as `docs/scene-format.md`
//!    defines it and `dpdu`/`dpdv` its derivatives), `bounds`, `area`, and `sample`/`pdf`
//!    if it may emit; unit tests beside it (re-intersect from a hit, uv and tangents
//!    against finite differences).
//! 2. A variant of [`Shape`] here, and one arm in each `match` of `impl Shape` (the
//!    compiler lists them: no arm falls through to a default).
//! 3. One entry in the parser's shape table (`desc/parse.rs`, with its [`crate::desc`]
//!    `ShapeDesc` variant) and its build step in the scene builder (`build/shapes.rs`:
//!    a `Primitive { shape, material }` with the object's [`crate::ids::MaterialId`]; its
//!    place in `Scene::primitives` is its [`crate::ids::PrimId`], and its name goes in
//!    the same place of the builder's `SceneNames`).
//! 4. The viewer's slice of it (`crates/glint-view/src/slice.rs`), so the 2D view draws it.

mod aabox;
mod alpha_mask;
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
pub use alpha_mask::AlphaMask;
pub use cylinder::Cylinder;
pub use fractal::{Fractal, MAX_ITERATIONS as MAX_FRACTAL_ITERATIONS};
pub use mesh::{MESH_QUALITY, Mesh, MeshTransform, NO_PART, Traversal};
pub use plane::Plane;
pub use quad::Quad;
pub use sphere::Sphere;
pub use torus::Torus;
pub use triangle::Triangle;
pub use watertight::{RayTri, Shear};

use crate::math::{Aabb, Ray, Vec3};
use glam::Vec2;
use std::sync::Arc;

/// Part ids of the shapes made of several surfaces, in [`Hit::part`].
pub mod part {
    /// A cylinder's side.
    pub const CYLINDER_SIDE: u32 = 0;
    /// A cylinder's cap at `base`.
    pub const CYLINDER_BASE: u32 = 1;
    /// A cylinder's cap at `top`.
    pub const CYLINDER_TOP: u32 = 2;
}

/// The result of a successful intersection test: the least a traversal needs to keep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit, in `(0, t_max)`.
    pub t: f32,
    /// Shape-specific surface parameters (barycentrics b1, b2 for a triangle; s, t on a
    /// quad), 0 where the shape recomputes what it needs from the point.
    pub a: f32,
    pub b: f32,
    /// Which part of the shape was hit: the triangle of a mesh (its slot in the mesh's
    /// BVH order, see [`Mesh::file_index`]); a cylinder's side or cap (see [`part`]); 0
    /// for every other shape.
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

    /// A hit on part `part` of a shape (a mesh's triangle, a cylinder's cap).
    #[inline]
    pub fn with_part(t: f32, a: f32, b: f32, part: u32) -> Hit {
        Hit { t, a, b, part }
    }
}

/// Where a ray met a surface, computed once for the closest hit, by the shape itself.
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
    /// Texture coordinates, as `docs/scene-format.md` defines them for the shape.
    pub uv: Vec2,
    /// `dp/du` and `dp/dv`: how the point moves per unit of u and of v (not unit length;
    /// zero where the parameterisation is degenerate, as at a sphere's poles). Their cross
    /// product's length is the surface area per unit of uv area.
    pub dpdu: Vec3,
    pub dpdv: Vec3,
}

impl SurfacePoint {
    /// A point of a surface without shading normals (`ns = ng`) or texture
    /// parameterisation yet; see [`SurfacePoint::with_uv`].
    #[inline]
    pub fn new(p: Vec3, p_err: Vec3, ng: Vec3) -> SurfacePoint {
        SurfacePoint { p, p_err, ng, ns: ng, uv: Vec2::ZERO, dpdu: Vec3::ZERO, dpdv: Vec3::ZERO }
    }

    /// The same point with texture coordinates `uv` and their tangents.
    #[inline]
    pub fn with_uv(self, uv: Vec2, dpdu: Vec3, dpdv: Vec3) -> SurfacePoint {
        SurfacePoint { uv, dpdu, dpdv, ..self }
    }

    /// Texture coordinates per unit of length on the surface: the square root of the
    /// ratio of uv area to surface area, `1 / sqrt(|dp/du x dp/dv|)`; 0 where the
    /// parameterisation is degenerate (the footprint is then taken as a point).
    #[inline]
    pub fn uv_density(&self) -> f32 {
        let density = 1.0 / self.dpdu.cross(self.dpdv).length().sqrt();
        if density.is_finite() { density } else { 0.0 }
    }

    /// `(dp/du, dp/dv)`, or `None` where either is zero (a sphere's pole, a cap's centre).
    #[inline]
    pub fn uv_tangents(&self) -> Option<(Vec3, Vec3)> {
        let ok = |v: Vec3| v.length_squared() > 0.0 && v.is_finite();
        (ok(self.dpdu) && ok(self.dpdv)).then_some((self.dpdu, self.dpdv))
    }
}

/// A point chosen on a shape, as seen from a reference point: what an area light needs.
#[derive(Clone, Copy, Debug)]
pub struct ShapeSample {
    /// The point on the shape.
    pub p: Vec3,
    /// Unit normal there, on the shape's front (outward) side.
    pub n: Vec3,
    /// Unit direction from the reference point to `p`.
    pub wi: Vec3,
    /// Distance from the reference point to `p`.
    pub distance: f32,
    /// Density of this direction in solid angle at the reference point.
    pub pdf: f32,
}

impl ShapeSample {
    /// The sample of point `p` (normal `n`) chosen uniformly by area on a shape of area
    /// `area`, seen from `r`; `None` where the density is not defined (`p` at `r`, or seen
    /// edge-on).
    pub(crate) fn by_area(r: Vec3, p: Vec3, n: Vec3, area: f32) -> Option<ShapeSample> {
        let to = p - r;
        let distance = to.length();
        if distance == 0.0 {
            return None;
        }
        let wi = to / distance;
        let pdf = area_to_solid_angle(area, distance, n.dot(wi))?;
        Some(ShapeSample { p, n, wi, distance, pdf })
    }
}

/// `1 / area` per unit area, as density per steradian seen from `distance` away at
/// cosine `cos` to the surface's normal.
pub(crate) fn area_to_solid_angle(area: f32, distance: f32, cos: f32) -> Option<f32> {
    let cos = cos.abs();
    (cos > 0.0 && area > 0.0).then(|| distance * distance / (cos * area))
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

    /// The full surface record of a hit found by `intersect`: position, error bound,
    /// normals, uv and its tangents.
    #[inline]
    pub fn surface(&self, ray: &Ray, hit: &Hit) -> SurfacePoint {
        let sp = self.surface_geometry(ray, hit);
        let (uv, dpdu, dpdv) = self.uv_frame(&sp, hit);
        sp.with_uv(uv, dpdu, dpdv)
    }

    /// The surface record without its uv frame: position, error bound and normals, what
    /// every hit needs. Texture coordinates cost trigonometry on curved shapes, so they
    /// are [`Shape::uv_frame`]'s, asked for only by materials that read them.
    #[inline]
    pub fn surface_geometry(&self, ray: &Ray, hit: &Hit) -> SurfacePoint {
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

    /// `(uv, dp/du, dp/dv)` at the point [`Shape::surface_geometry`] found for `hit`.
    #[inline]
    pub fn uv_frame(&self, sp: &SurfacePoint, hit: &Hit) -> (Vec2, Vec3, Vec3) {
        match self {
            Shape::Sphere(s) => s.uv_frame(sp),
            Shape::Plane(s) => s.uv_frame(sp),
            Shape::Triangle(s) => s.uv_frame(hit),
            Shape::Quad(s) => s.uv_frame(hit),
            Shape::Box(s) => s.uv_frame(sp),
            Shape::Cylinder(s) => s.uv_frame(sp, hit),
            Shape::Torus(s) => s.uv_frame(sp),
            Shape::Fractal(s) => s.uv_frame(sp),
            Shape::Mesh(m) => m.surface_uv_frame(hit),
        }
    }

    /// Whether [`Shape::sample`] can choose points on this shape. Planes are infinite;
    /// the curved and many-faced shapes are lit by when a path hits them only.
    pub fn is_sampleable(&self) -> bool {
        match self {
            Shape::Sphere(_) | Shape::Triangle(_) | Shape::Quad(_) | Shape::Box(_) => true,
            Shape::Plane(_)
            | Shape::Cylinder(_)
            | Shape::Torus(_)
            | Shape::Fractal(_)
            | Shape::Mesh(_) => false,
        }
    }

    /// A point of this shape for the reference point `r`, from two uniform numbers:
    /// spheres seen from outside by the cone they subtend, the others uniformly by area.
    /// `None` for shapes that cannot be sampled, and for samples without a density.
    #[inline]
    pub fn sample(&self, r: Vec3, u: Vec2) -> Option<ShapeSample> {
        match self {
            Shape::Sphere(s) => s.sample(r, u),
            Shape::Triangle(s) => ShapeSample::by_area(r, s.sample_area(u), s.n, s.area()),
            Shape::Quad(s) => ShapeSample::by_area(r, s.sample_area(u), s.n, s.area()),
            Shape::Box(s) => {
                let (p, n) = s.sample_area(u);
                ShapeSample::by_area(r, p, n, s.area())
            }
            Shape::Plane(_)
            | Shape::Cylinder(_)
            | Shape::Torus(_)
            | Shape::Fractal(_)
            | Shape::Mesh(_) => None,
        }
    }

    /// The texture coordinates of a point `p` (outward unit normal `n`) that
    /// [`Shape::sample`] chose, as [`Shape::uv_frame`] gives them for a hit there; (0, 0)
    /// for shapes that cannot be sampled.
    pub fn uv_at(&self, p: Vec3, n: Vec3) -> Vec2 {
        match self {
            Shape::Sphere(s) => s.uv(p),
            Shape::Triangle(s) => s.uv_of(p),
            Shape::Quad(s) => s.uv_of(p),
            Shape::Box(s) => s.uv(p, n),
            Shape::Plane(_)
            | Shape::Cylinder(_)
            | Shape::Torus(_)
            | Shape::Fractal(_)
            | Shape::Mesh(_) => Vec2::ZERO,
        }
    }

    /// The solid-angle density with which [`Shape::sample`] chooses the point `p` (unit
    /// normal `n`) from `r`; 0 for shapes it cannot sample.
    pub fn pdf(&self, r: Vec3, p: Vec3, n: Vec3) -> f32 {
        if let Shape::Sphere(s) = self
            && let Some(pdf) = s.cone_pdf(r)
        {
            return pdf;
        }
        if !self.is_sampleable() {
            return 0.0;
        }
        let to = p - r;
        let distance = to.length();
        if distance == 0.0 {
            return 0.0;
        }
        area_to_solid_angle(self.area(), distance, n.dot(to / distance)).unwrap_or(0.0)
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
            Shape::Sphere(s) => s.area(),
            Shape::Plane(_) => f32::INFINITY,
            Shape::Triangle(s) => s.area(),
            Shape::Quad(s) => s.area(),
            Shape::Box(s) => s.area(),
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

#[cfg(test)]
mod sample_tests {
    //! Area lights' sampling: each shape's `sample` against solid angles known in closed
    //! form, and its `pdf` against the density `sample` reported.
    use super::*;
    use std::f32::consts::PI;

    fn grid(n: u32) -> impl Iterator<Item = Vec2> {
        (0..n * n).map(move |i| {
            Vec2::new(((i % n) as f32 + 0.5) / n as f32, ((i / n) as f32 + 0.5) / n as f32)
        })
    }

    /// Integrating 1/pdf over the samples estimates the solid angle the shape subtends.
    fn solid_angle(shape: &Shape, r: Vec3) -> f32 {
        let n = 200;
        let sum: f32 = grid(n).filter_map(|u| shape.sample(r, u)).map(|s| 1.0 / s.pdf).sum();
        sum / (n * n) as f32
    }

    #[test]
    fn sphere_cone_sampling_covers_its_solid_angle_and_lands_on_it() {
        let s = Shape::Sphere(Sphere::new(Vec3::new(0.0, 0.0, -4.0), 1.0));
        let expected = 2.0 * PI * (1.0 - (1.0f32 - 1.0 / 16.0).sqrt());
        assert!((solid_angle(&s, Vec3::ZERO) - expected).abs() < 1e-4 * expected.max(1.0));
        for u in grid(20) {
            let e = s.sample(Vec3::ZERO, u).unwrap();
            assert!(((e.p - Vec3::new(0.0, 0.0, -4.0)).length() - 1.0).abs() < 1e-4);
            assert!(e.n.dot(e.wi) <= 1e-4, "the sampled point faces the reference point");
            assert!((s.pdf(Vec3::ZERO, e.p, e.n) - e.pdf).abs() < 1e-6 * e.pdf);
        }
    }

    #[test]
    fn distant_small_sphere_keeps_its_solid_angle() {
        let s = Shape::Sphere(Sphere::new(Vec3::new(0.0, 0.0, -1000.0), 0.1));
        let expected = PI * 0.1f32 * 0.1 / (1000.0 * 1000.0);
        let got = 1.0 / s.sample(Vec3::ZERO, Vec2::splat(0.5)).unwrap().pdf;
        assert!((got - expected).abs() < 1e-3 * expected, "{got} vs {expected}");
    }

    #[test]
    fn area_sampled_shapes_cover_their_solid_angle() {
        // A unit square at distance 1 subtends 4 * asin(1/4 / sqrt((1/4 + 1)^2)) ... use the
        // exact formula for a rectangle of half-sides a, b at distance h on its axis.
        let (a, b, h) = (0.5f32, 0.5f32, 1.0f32);
        let expected = 4.0 * ((a * b) / (h * (a * a + b * b + h * h).sqrt())).atan();
        let q = Shape::Quad(Quad::new(Vec3::new(-a, -b, -h), Vec3::X, Vec3::Y).unwrap());
        assert!((solid_angle(&q, Vec3::ZERO) - expected).abs() < 2e-3 * expected);
        // Two triangles make the same square.
        let t1 = Shape::Triangle(
            Triangle::new([Vec3::new(-a, -b, -h), Vec3::new(a, -b, -h), Vec3::new(a, b, -h)])
                .unwrap(),
        );
        let t2 = Shape::Triangle(
            Triangle::new([Vec3::new(-a, -b, -h), Vec3::new(a, b, -h), Vec3::new(-a, b, -h)])
                .unwrap(),
        );
        let both = solid_angle(&t1, Vec3::ZERO) + solid_angle(&t2, Vec3::ZERO);
        assert!((both - expected).abs() < 5e-3 * expected, "{both} vs {expected}");
    }

    #[test]
    fn box_samples_lie_on_its_faces_with_outward_normals() {
        let b = AaBox::new(Vec3::new(-1.0, -2.0, -3.0), Vec3::new(1.0, 0.0, -2.0));
        let shape = Shape::Box(b.clone());
        let mut faces = [0u32; 6];
        for u in grid(40) {
            let e = shape.sample(Vec3::new(5.0, 5.0, 5.0), u).unwrap();
            let axis = (0..3).find(|&k| e.n[k] != 0.0).unwrap();
            let on = if e.n[axis] > 0.0 { b.max[axis] } else { b.min[axis] };
            assert_eq!(e.p[axis], on);
            assert!(e.p.cmpge(b.min).all() && e.p.cmple(b.max).all());
            faces[axis * 2 + (e.n[axis] > 0.0) as usize] += 1;
        }
        // Face areas 2, 2, 2, 2, 4, 4 (x: 2x1, y: 2x1, z: 2x2) of 16.
        let expected = [200.0, 200.0, 200.0, 200.0, 400.0, 400.0];
        for (got, want) in faces.iter().zip(expected) {
            assert!((*got as f32 - want).abs() <= 0.1 * want, "{faces:?}");
        }
    }
}
