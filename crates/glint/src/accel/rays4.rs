//! Four rays side by side, one per SIMD lane (glam's `Vec4`: SSE on x86_64, NEON on
//! aarch64): the form a packet's rays take where each primitive is cheap and the same for
//! all of them, as in a small scene of spheres and planes. One primitive is tested against
//! four rays in the vector operations a single ray spends on it alone, and the rays' own
//! set-up (their components splatted, their inverse direction) is made once per packet.
//!
//! Each test here is its single-ray counterpart's arithmetic, operation for operation and
//! lane for lane, so that a packet finds what its rays find one by one, bit for bit.

use crate::math::{Aabb, Ray, Vec3, gamma};
use glam::{BVec4A, Vec4};

/// Four rays: origins, directions and inverse directions, by component.
#[derive(Clone, Copy, Debug)]
pub(super) struct Rays4 {
    pub ox: Vec4,
    pub oy: Vec4,
    pub oz: Vec4,
    pub dx: Vec4,
    pub dy: Vec4,
    pub dz: Vec4,
    /// `1 / d`, as `Ray::d.recip()` gives it per ray.
    inv: [Vec4; 3],
}

impl Rays4 {
    /// `rays[first..first + 4]`; lanes past the end of `rays` repeat `rays[first]` (the
    /// callers never count them live).
    #[inline(always)]
    pub(super) fn gather(rays: &[Ray], first: usize) -> Rays4 {
        let r = |lane: usize| rays.get(first + lane).unwrap_or(&rays[first]);
        let (a, b, c, d) = (r(0), r(1), r(2), r(3));
        let (dx, dy, dz) = (
            Vec4::new(a.d.x, b.d.x, c.d.x, d.d.x),
            Vec4::new(a.d.y, b.d.y, c.d.y, d.d.y),
            Vec4::new(a.d.z, b.d.z, c.d.z, d.d.z),
        );
        Rays4 {
            ox: Vec4::new(a.o.x, b.o.x, c.o.x, d.o.x),
            oy: Vec4::new(a.o.y, b.o.y, c.o.y, d.o.y),
            oz: Vec4::new(a.o.z, b.o.z, c.o.z, d.o.z),
            dx,
            dy,
            dz,
            inv: [Vec4::ONE / dx, Vec4::ONE / dy, Vec4::ONE / dz],
        }
    }

    /// The rays that enter `bounds` closer than their own `cull[k]`: the box test of
    /// [`super::bvh::Node::entry`] for each ray (its NaN rule for a ray in a face's plane,
    /// its exit rounded up by `1 + 2 gamma(3)`), as a SIMD mask.
    #[inline(always)]
    pub(super) fn enter(&self, bounds: &Aabb, cull: Vec4) -> BVec4A {
        let o = [self.ox, self.oy, self.oz];
        let (lo, hi) = (bounds.min.to_array(), bounds.max.to_array());
        let (mut near, mut far) = (Vec4::ZERO, Vec4::INFINITY);
        for axis in 0..3 {
            let t0 = (Vec4::splat(lo[axis]) - o[axis]) * self.inv[axis];
            let t1 = (Vec4::splat(hi[axis]) - o[axis]) * self.inv[axis];
            let nan = t0.is_nan_mask() | t1.is_nan_mask();
            near = near.max(Vec4::select(nan, Vec4::NEG_INFINITY, t0.min(t1)));
            far = far.min(Vec4::select(nan, Vec4::INFINITY, t0.max(t1)));
        }
        let far = far * Vec4::splat(1.0 + 2.0 * gamma(3));
        near.cmple(far) & near.cmplt(cull)
    }

    /// The rays of `live` that meet the plane `P . normal + offset = 0` within `(0, t[k])`,
    /// and the distances where they do (in the lanes of the mask): `Plane::intersect`'s
    /// arithmetic for each ray, a ray parallel to the plane never meeting it.
    #[inline(always)]
    pub(super) fn plane(&self, normal: Vec3, offset: f32, live: BVec4A, t: Vec4) -> (BVec4A, Vec4) {
        let (nx, ny, nz) = (Vec4::splat(normal.x), Vec4::splat(normal.y), Vec4::splat(normal.z));
        let denom = nx * self.dx + ny * self.dy + nz * self.dz;
        let along = nx * self.ox + ny * self.oy + nz * self.oz;
        let hit = -(along + Vec4::splat(offset)) / denom;
        let meets = live & denom.cmpne(Vec4::ZERO) & hit.cmpgt(Vec4::ZERO) & hit.cmplt(t);
        (meets, hit)
    }
}

/// The SIMD mask of each 4-bit set of lanes (bit `k` for lane `k`): one load instead of
/// four compares.
const LANE_MASKS: [BVec4A; 16] = {
    let mut m = [BVec4A::new(false, false, false, false); 16];
    let mut i = 0;
    while i < 16 {
        m[i] = BVec4A::new(i & 1 != 0, i & 2 != 0, i & 4 != 0, i & 8 != 0);
        i += 1;
    }
    m
};

/// The lanes of the low four bits of `bits` as a SIMD mask.
#[inline(always)]
pub(super) fn lane_mask(bits: u32) -> BVec4A {
    LANE_MASKS[(bits & 0xF) as usize]
}
