//! Emissive primitives as area lights: sampling a point on a shape as seen from a
//! reference point, and the solid-angle density of doing so (for multiple importance
//! sampling). Spheres seen from outside are sampled by the cone they subtend (pbrt's
//! method: no sample is wasted on the far side); the other shapes uniformly by area.
//! Planes are infinite and cannot be sampled: they light a scene only when a path hits
//! them.

use crate::geometry::Shape;
use crate::math::{Frame, Vec3};
use crate::sampling::{uniform_cone, uniform_triangle};
use glam::Vec2;
use std::f32::consts::PI;

/// A point chosen on an emitter.
#[derive(Clone, Copy, Debug)]
pub struct EmitterSample {
    /// The point on the emitter.
    pub p: Vec3,
    /// Unit normal there, on the emitter's front (outward) side.
    pub n: Vec3,
    /// Unit direction from the reference point to `p`.
    pub wi: Vec3,
    /// Distance from the reference point to `p`.
    pub distance: f32,
    /// Density of this direction in solid angle at the reference point.
    pub pdf: f32,
}

/// Whether `sample` can choose points on this shape.
pub fn is_sampleable(shape: &Shape) -> bool {
    matches!(shape, Shape::Sphere(_) | Shape::Triangle(_) | Shape::Quad(_) | Shape::Box(_))
}

/// Below this `sin^2` of a sphere's half-angle, `1 - cos` is taken from its series: the
/// direct difference loses every digit for small or distant spheres.
const SMALL_SIN2: f32 = 1e-4;

fn cone_solid_angle(sin2_max: f32) -> f32 {
    let one_minus_cos =
        if sin2_max < SMALL_SIN2 { 0.5 * sin2_max } else { 1.0 - (1.0 - sin2_max).max(0.0).sqrt() };
    2.0 * PI * one_minus_cos
}

/// A point on `shape` for the reference point `r`, from two uniform numbers.
pub fn sample(shape: &Shape, r: Vec3, u: Vec2) -> Option<EmitterSample> {
    let (p, n) = match shape {
        Shape::Sphere(s) => {
            let to_c = s.center - r;
            let d2 = to_c.length_squared();
            let r2 = s.radius * s.radius;
            if d2 > r2 {
                // Uniform in the cone of directions that hit the sphere.
                let d = d2.sqrt();
                let sin2_max = r2 / d2;
                let cos_max = (1.0 - sin2_max).max(0.0).sqrt();
                let local = uniform_cone(u, cos_max);
                let wi = Frame::from_z(to_c / d).to_world(local);
                // Distance to the near intersection along wi, from the triangle (r, c, p).
                let cos = local.z;
                let along = d * cos - (r2 - d2 * (1.0 - cos * cos)).max(0.0).sqrt();
                let p = r + wi * along;
                let n = (p - s.center).normalize_or(-wi);
                let pdf = 1.0 / cone_solid_angle(sin2_max);
                return Some(EmitterSample { p, n, wi, distance: along, pdf });
            }
            let z = 1.0 - 2.0 * u.x;
            let sin = (1.0 - z * z).max(0.0).sqrt();
            let phi = 2.0 * PI * u.y;
            let n = Vec3::new(sin * phi.cos(), sin * phi.sin(), z);
            (s.center + n * s.radius, n)
        }
        Shape::Quad(q) => (q.corner + q.edge_u * u.x + q.edge_v * u.y, q.n),
        Shape::Triangle(t) => {
            let b = uniform_triangle(u);
            (t.v[0] + (t.v[1] - t.v[0]) * b.x + (t.v[2] - t.v[0]) * b.y, t.n)
        }
        Shape::Box(b) => {
            // A face with probability by its area, then uniform on it.
            let e = b.max - b.min;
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
            let mut p = b.min;
            p[axis] = if face % 2 == 1 { b.max[axis] } else { b.min[axis] };
            p[a1] = b.min[a1] + e[a1] * v.0;
            p[a2] = b.min[a2] + e[a2] * v.1;
            let mut n = Vec3::ZERO;
            n[axis] = if face % 2 == 1 { 1.0 } else { -1.0 };
            (p, n)
        }
        _ => return None,
    };
    let to = p - r;
    let distance = to.length();
    if distance == 0.0 {
        return None;
    }
    let wi = to / distance;
    let pdf = area_to_solid_angle(shape.area(), distance, n.dot(wi))?;
    Some(EmitterSample { p, n, wi, distance, pdf })
}

/// The solid-angle density with which [`sample`] chooses the point `p` (normal `n`) of
/// `shape` from `r`; 0 for shapes it cannot sample.
pub fn pdf(shape: &Shape, r: Vec3, p: Vec3, n: Vec3) -> f32 {
    if let Shape::Sphere(s) = shape {
        let d2 = (s.center - r).length_squared();
        let r2 = s.radius * s.radius;
        if d2 > r2 {
            return 1.0 / cone_solid_angle(r2 / d2);
        }
    }
    if !is_sampleable(shape) {
        return 0.0;
    }
    let to = p - r;
    let distance = to.length();
    if distance == 0.0 {
        return 0.0;
    }
    area_to_solid_angle(shape.area(), distance, n.dot(to / distance)).unwrap_or(0.0)
}

/// `1 / area` per unit area, as density per steradian seen from `distance` away at
/// cosine `cos` to the surface's normal.
fn area_to_solid_angle(area: f32, distance: f32, cos: f32) -> Option<f32> {
    let cos = cos.abs();
    (cos > 0.0 && area > 0.0).then(|| distance * distance / (cos * area))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{AaBox, Quad, Sphere, Triangle};

    fn grid(n: u32) -> impl Iterator<Item = Vec2> {
        (0..n * n).map(move |i| {
            Vec2::new(((i % n) as f32 + 0.5) / n as f32, ((i / n) as f32 + 0.5) / n as f32)
        })
    }

    /// Integrating 1/pdf over the samples estimates the solid angle the shape subtends.
    fn solid_angle(shape: &Shape, r: Vec3) -> f32 {
        let n = 200;
        let sum: f32 = grid(n).filter_map(|u| sample(shape, r, u)).map(|s| 1.0 / s.pdf).sum();
        sum / (n * n) as f32
    }

    #[test]
    fn sphere_cone_sampling_covers_its_solid_angle_and_lands_on_it() {
        let s = Shape::Sphere(Sphere::new(Vec3::new(0.0, 0.0, -4.0), 1.0));
        let expected = 2.0 * PI * (1.0 - (1.0f32 - 1.0 / 16.0).sqrt());
        assert!((solid_angle(&s, Vec3::ZERO) - expected).abs() < 1e-4 * expected.max(1.0));
        for u in grid(20) {
            let e = sample(&s, Vec3::ZERO, u).unwrap();
            assert!(((e.p - Vec3::new(0.0, 0.0, -4.0)).length() - 1.0).abs() < 1e-4);
            assert!(e.n.dot(e.wi) <= 1e-4, "the sampled point faces the reference point");
            assert!((pdf(&s, Vec3::ZERO, e.p, e.n) - e.pdf).abs() < 1e-6 * e.pdf);
        }
    }

    #[test]
    fn distant_small_sphere_keeps_its_solid_angle() {
        let s = Shape::Sphere(Sphere::new(Vec3::new(0.0, 0.0, -1000.0), 0.1));
        let expected = PI * 0.1f32 * 0.1 / (1000.0 * 1000.0);
        let got = 1.0 / sample(&s, Vec3::ZERO, Vec2::splat(0.5)).unwrap().pdf;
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
            let e = sample(&shape, Vec3::new(5.0, 5.0, 5.0), u).unwrap();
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
