//! The watertight ray-triangle test of Woop, Benthin and Wald, "Watertight Ray/Triangle
//! Intersection" (JCGT 2013).
//!
//! The ray is made the +z axis of a sheared space (its largest direction component
//! becomes z), the triangle's vertices are moved into that space, and the hit is decided
//! by the signs of three 2D edge functions. An edge shared by two triangles gives both
//! the same edge function up to sign, computed from the same numbers in the same order,
//! so a ray through the edge hits at least one of them: no ray leaks between the
//! triangles of a closed mesh. Edge functions that come out exactly zero are recomputed
//! in `f64`, where the products are exact.

use super::Hit;
use crate::math::{Ray, Vec3};

/// A ray prepared for the test: its origin and the shear that maps its direction to +z.
#[derive(Clone, Copy, Debug)]
pub struct RayTri {
    o: Vec3,
    /// Columns of the 3x3 shear `M`: `M * (p - o)` gives `(p[kx] - Sx p[kz],
    /// p[ky] - Sy p[kz], Sz p[kz])`, the paper's sheared coordinates. Its entries are
    /// 0, 1, `-Sx`, `-Sy` and `Sz`, so each product is the paper's product or an exact
    /// zero, and each sum rounds exactly as the paper's one subtraction does.
    m: [Vec3; 3],
}

impl RayTri {
    /// Prepares `ray` (whose direction need not be unit length, but must not be zero).
    #[inline]
    pub fn new(ray: &Ray) -> RayTri {
        let Shear { k: [kx, ky, kz], s: [sx, sy, sz] } = Shear::new(ray.d);
        let mut m = [Vec3::ZERO; 3];
        // Column j holds what coordinate j of a point contributes to each sheared axis.
        m[kx].x = 1.0;
        m[ky].y = 1.0;
        m[kz] = Vec3::new(-sx, -sy, sz);
        RayTri { o: ray.o, m }
    }

    #[inline(always)]
    fn shear(&self, p: Vec3) -> Vec3 {
        let q = p - self.o;
        self.m[0] * q.x + self.m[1] * q.y + self.m[2] * q.z
    }

    /// The hit with `0 < t < t_max` on the triangle `v`, both sides; `Hit::a`, `Hit::b`
    /// are the barycentrics of `v[1]` and `v[2]`, and `Hit::part` is `part`.
    #[inline(always)]
    pub fn intersect(&self, v: &[Vec3; 3], t_max: f32, part: u32) -> Option<Hit> {
        let a = self.shear(v[0]);
        let b = self.shear(v[1]);
        let c = self.shear(v[2]);
        let mut u = c.x * b.y - c.y * b.x;
        let mut w_v = a.x * c.y - a.y * c.x;
        let mut w = b.x * a.y - b.y * a.x;
        if u == 0.0 || w_v == 0.0 || w == 0.0 {
            let e = |p: Vec3, q: Vec3| (p.x as f64 * q.y as f64 - p.y as f64 * q.x as f64) as f32;
            u = e(c, b);
            w_v = e(a, c);
            w = e(b, a);
        }
        if (u < 0.0 || w_v < 0.0 || w < 0.0) && (u > 0.0 || w_v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + w_v + w;
        if det == 0.0 {
            return None;
        }
        let t_scaled = u * a.z + w_v * b.z + w * c.z;
        let inv = 1.0 / det;
        let t = t_scaled * inv;
        // Also refuses a NaN t (from a non-finite vertex).
        if !(t > 0.0 && t < t_max) {
            return None;
        }
        Some(Hit::with_part(t, w_v * inv, w * inv, part))
    }
}

/// The paper's choice of axes and shear for a ray direction `d`: `k = [kx, ky, kz]` with
/// `kz` the largest component of `d` (the winding kept), and `s = [Sx, Sy, Sz] = [d[kx] /
/// d[kz], d[ky] / d[kz], 1 / d[kz]]`. A point `p` relative to the ray origin, `q`, lands
/// at `(q[kx] - Sx q[kz], q[ky] - Sy q[kz], Sz q[kz])`. [`RayTri`] and the packed
/// triangle tests of the wide BVH both start from it, so that they compute the same
/// numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shear {
    pub k: [usize; 3],
    pub s: [f32; 3],
}

impl Shear {
    #[inline]
    pub fn new(d: Vec3) -> Shear {
        // An array, not the vector: `Vec3`'s indexing by a run-time axis is a match, three
        // branches per component read, and this runs once per ray of every traversal.
        let d = d.to_array();
        let kz = Shear::dominant(d);
        let [kx, ky, kz] = Shear::axes(kz, d[kz] < 0.0);
        Shear { k: [kx, ky, kz], s: [d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]] }
    }

    /// `kz`: the axis of `d`'s largest component (of equals, the later axis). The wide
    /// BVH's packets make their 16 rays' shears with this and [`Shear::axes`] too.
    #[inline(always)]
    pub fn dominant(d: [f32; 3]) -> usize {
        let a = [d[0].abs(), d[1].abs(), d[2].abs()];
        if a[0] > a[1] {
            if a[0] > a[2] { 0 } else { 2 }
        } else if a[1] > a[2] {
            1
        } else {
            2
        }
    }

    /// `[kx, ky, kz]` for the dominant axis `kz`, the other two in turn after it, swapped
    /// where the direction is `negative` along `kz`: that keeps the winding, which a
    /// negative z would mirror in the sheared space.
    #[inline(always)]
    pub fn axes(kz: usize, negative: bool) -> [usize; 3] {
        let next = |k: usize| if k == 2 { 0 } else { k + 1 };
        let (a, b) = (next(kz), next(next(kz)));
        if negative { [b, a, kz] } else { [a, b, kz] }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray(o: [f32; 3], d: [f32; 3]) -> Ray {
        Ray::new(Vec3::from(o), Vec3::from(d))
    }

    const TRI: [Vec3; 3] =
        [Vec3::new(0.0, 0.0, -2.0), Vec3::new(1.0, 0.0, -2.0), Vec3::new(0.0, 1.0, -2.0)];

    #[test]
    fn known_hit_and_barycentrics_along_every_axis() {
        let h =
            RayTri::new(&ray([0.25, 0.5, 0.0], [0.0, 0.0, -1.0])).intersect(&TRI, 9.0, 7).unwrap();
        assert!((h.t - 2.0).abs() < 1e-6 && (h.a - 0.25).abs() < 1e-6 && (h.b - 0.5).abs() < 1e-6);
        assert_eq!(h.part, 7);
        // The same triangle turned so that x, then y, is the dominant ray axis.
        let rot = |p: Vec3| Vec3::new(p.z, p.x, p.y);
        let t2 = TRI.map(rot);
        let h =
            RayTri::new(&ray([0.0, 0.25, 0.5], [-1.0, 0.0, 0.0])).intersect(&t2, 9.0, 0).unwrap();
        assert!((h.t - 2.0).abs() < 1e-6 && (h.a - 0.25).abs() < 1e-6 && (h.b - 0.5).abs() < 1e-6);
        let t3 = t2.map(rot);
        let h =
            RayTri::new(&ray([0.5, 0.0, 0.25], [0.0, -1.0, 0.0])).intersect(&t3, 9.0, 0).unwrap();
        assert!((h.t - 2.0).abs() < 1e-6 && (h.a - 0.25).abs() < 1e-6 && (h.b - 0.5).abs() < 1e-6);
    }

    #[test]
    fn back_side_t_max_and_misses() {
        let back = RayTri::new(&ray([0.2, 0.2, -4.0], [0.0, 0.0, 1.0]));
        assert!((back.intersect(&TRI, 9.0, 0).unwrap().t - 2.0).abs() < 1e-6);
        assert!(back.intersect(&TRI, 1.9, 0).is_none());
        let miss = RayTri::new(&ray([0.6, 0.6, 0.0], [0.0, 0.0, -1.0]));
        assert!(miss.intersect(&TRI, 9.0, 0).is_none());
        let behind = RayTri::new(&ray([0.2, 0.2, -1.0], [0.0, 0.0, 1.0]));
        assert!(behind.intersect(&TRI, 9.0, 0).is_none());
        let parallel = RayTri::new(&ray([0.0, 0.0, -2.0], [1.0, 1.0, 0.0]));
        assert!(parallel.intersect(&TRI, 9.0, 0).is_none());
        let nan = [TRI[0], Vec3::new(f32::NAN, 0.0, -2.0), TRI[2]];
        assert!(
            RayTri::new(&ray([0.1, 0.1, 0.0], [0.0, 0.0, -1.0])).intersect(&nan, 9.0, 0).is_none()
        );
    }

    /// A ray exactly through the shared edge of two triangles hits one of them, and a ray
    /// exactly through a vertex shared by a fan hits one of the fan.
    #[test]
    fn shared_edges_and_vertices_do_not_leak() {
        let (p, q) = (Vec3::new(-1.0, -1.0, -3.0), Vec3::new(1.0, 1.0, -3.0));
        let t1 = [p, Vec3::new(1.0, -1.0, -3.0), q];
        let t2 = [p, q, Vec3::new(-1.0, 1.0, -3.0)];
        for i in 0..=100 {
            let s = i as f32 / 100.0 * 1.8 - 0.9;
            let r = RayTri::new(&ray([0.0; 3], [s, s, -3.0]));
            assert!(
                r.intersect(&t1, 9.0, 0).is_some() || r.intersect(&t2, 9.0, 0).is_some(),
                "{s}"
            );
        }
        let c = Vec3::new(0.3, 0.2, -5.0);
        let ring: Vec<Vec3> = (0..7)
            .map(|k| {
                let a = k as f32 / 7.0 * std::f32::consts::TAU;
                c + Vec3::new(a.cos(), a.sin(), 0.1 * a.sin())
            })
            .collect();
        let r = RayTri::new(&Ray::new(Vec3::ZERO, c));
        let hits =
            (0..7).filter(|&k| r.intersect(&[c, ring[k], ring[(k + 1) % 7]], 9.0, 0).is_some());
        assert!(hits.count() >= 1);
    }
}
