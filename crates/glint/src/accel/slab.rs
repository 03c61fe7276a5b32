//! The fused slab test of a mesh's trees: one multiply-add per box plane, `t = P s - c`,
//! instead of `(P - o) s` and a rounding of the exit distance (Embree computes it so too).
//! `s = fl(1/d)` is the ray's inverse direction on the axis and `c` its `o s` moved
//! outward by a bound `e` of every rounding error, so that the test stays conservative:
//! never an entry above the exact one, never an exit below it. The bound is derived in
//! `docs/fused-slab-test.md`.
//!
//! Every traversal of a mesh's triangles (the binary reference, BVH4 and BVH8 on every
//! instruction set, single rays and packets) computes the same `fl(P s - c)` for the same
//! ray, or every one the unfused test: a box within rounding of a ray is then entered by
//! all of them or by none, and they find the same hits bit for bit. (With two tests,
//! a box that one enters and the other culls can hold a hit that is an artifact of
//! rounding, a triangle at `t = 3.6e-8` behind an onward ray's origin: the fuzzer found
//! one.) The fused test is used where the CPU has a fused multiply-add instruction
//! ([`fused`]): the wide traversals' AVX2 and AVX-512 paths, and the binary one run
//! inside functions compiled with FMA (`Bvh::intersect_fused`). The traversals compiled without one (SSE4.1 and the baseline on such a
//! CPU, run when asked for by name) take their box tests from functions compiled with
//! FMA (`fused_boxes_fma`, `fused_enter_fma` in `accel/wide.rs`): the same numbers as
//! `f32::mul_add`'s correctly rounded library function, without a call per plane.

use crate::math::Aabb;
use glam::{BVec3A, Vec3A};
use std::ops::{Add, BitAnd, Mul, Sub};

/// Whether this machine's mesh traversals use the fused test: where the CPU has FMA (on
/// x86, the AVX2 path's features; on aarch64 always). Elsewhere `f32::mul_add` is a
/// library function, which would make every box test a call.
#[inline]
pub(crate) fn fused() -> bool {
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    return super::Isa::Avx2.supported();
    #[cfg(target_arch = "aarch64")]
    return true;
    #[cfg(not(any(target_arch = "x86", target_arch = "x86_64", target_arch = "aarch64")))]
    return false;
}

/// Per axis, the greatest magnitude of a plane in a tree whose root box is `root`: what
/// bounds the rounding error of the fused test ([`Fused`]). Every box in the tree lies
/// in the root's, so its planes are within these; an infinite reach (a root box that
/// is not finite) makes the constants infinite, and the ray keeps the unfused test.
pub(crate) fn reach(root: &Aabb) -> [f32; 3] {
    std::array::from_fn(|a| root.min[a].abs().max(root.max[a].abs()))
}

/// The constants of one ray's fused test, per axis: `c_near` for the planes the ray
/// enters by, `c_far` for those it leaves by.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Fused {
    pub c_near: [f32; 3],
    pub c_far: [f32; 3],
}

impl Fused {
    /// Constants for a traversal instantiated without the fused test, which never reads
    /// them.
    pub const UNUSED: Fused = Fused { c_near: [0.0; 3], c_far: [0.0; 3] };

    /// `16 u` (`u = 2^-24`): four times the rounding bound.
    const MARGIN: f32 = 1.0 / (1u32 << 20) as f32;
    /// The least `2 e` taken: `2^-60`, far above the subnormal numbers.
    const FLOOR: f32 = 1.0 / (1u64 << 60) as f32;

    /// The constants for a ray from `o` with inverse direction `inv_d` in a tree of
    /// `reach` ([`reach`]); `None` where this machine does not use the fused test, or an
    /// axis's constants are not [`Fused::usable`].
    #[inline(always)]
    pub fn new(o: [f32; 3], inv_d: [f32; 3], reach: &[f32; 3]) -> Option<Fused> {
        Fused::of(o, inv_d, reach).filter(|_| fused())
    }

    /// The constants, where every axis's are [`Fused::usable`], whether or not this
    /// machine's traversals take them.
    #[inline(always)]
    pub fn of(o: [f32; 3], inv_d: [f32; 3], reach: &[f32; 3]) -> Option<Fused> {
        // The three axes in SIMD lanes: as a loop over the axes the compiler built the
        // check from 8-lane compares and packs, about 20 instructions a ray.
        let (o, s, r) = (Vec3A::from(o), Vec3A::from(inv_d), Vec3A::from(*reach));
        let (c_near, c_far) = Fused::constants(o, s, r);
        Fused::usable(c_near, c_far)
            .all()
            .then(|| Fused { c_near: c_near.to_array(), c_far: c_far.to_array() })
    }

    /// `c_near` and `c_far` for origin `o`, inverse direction `s` and the tree's reach
    /// `r`, per axis (one in an `f32`, three in a `Vec3A`): `o s ± e`, `e = 16 u (r + |o|)
    /// |s|`. One formula for the single rays' lanes and the packets' rays, so that both
    /// round alike.
    #[inline(always)]
    pub fn constants<T: Axes>(o: T, s: T, r: T) -> (T, T) {
        let os = o * s;
        let e = (r + o.abs()) * s.abs() * T::splat(Fused::MARGIN);
        (os + e, os - e)
    }

    /// Whether an axis's constants are finite (a zero direction component gives an
    /// infinite `s`, which the unfused test handles exactly), and not for a tree or
    /// origin so small (under about 2^-40) that the rounding would fall among the
    /// subnormal numbers, where it is not relative.
    #[inline(always)]
    pub fn usable<T: Axes>(c_near: T, c_far: T) -> T::Mask {
        // `&`, not `&&`: no branches, so that a packet's 48 answers vectorise.
        c_near.finite() & c_far.finite() & (c_near - c_far).at_least(T::splat(Fused::FLOOR))
    }
}

/// The arithmetic of [`Fused::constants`] and [`Fused::usable`]: on one axis (`f32`,
/// the packets' rays lane by lane) or on three at once (`Vec3A`, a single ray).
pub(crate) trait Axes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self>
{
    /// A comparison's answer per axis.
    type Mask: BitAnd<Output = Self::Mask>;
    fn splat(x: f32) -> Self;
    fn abs(self) -> Self;
    fn finite(self) -> Self::Mask;
    fn at_least(self, floor: Self) -> Self::Mask;
}

impl Axes for f32 {
    type Mask = bool;
    fn splat(x: f32) -> f32 {
        x
    }
    fn abs(self) -> f32 {
        f32::abs(self)
    }
    fn finite(self) -> bool {
        self.is_finite()
    }
    fn at_least(self, floor: f32) -> bool {
        self >= floor
    }
}

impl Axes for Vec3A {
    type Mask = BVec3A;
    fn splat(x: f32) -> Vec3A {
        Vec3A::splat(x)
    }
    fn abs(self) -> Vec3A {
        Vec3A::abs(self)
    }
    fn finite(self) -> BVec3A {
        self.is_finite_mask()
    }
    fn at_least(self, floor: Vec3A) -> BVec3A {
        self.cmpge(floor)
    }
}

/// One plane's fused distance `fl(p s - c)`, rounded once.
#[inline(always)]
pub(crate) fn distance(p: f32, s: f32, c: f32) -> f32 {
    p.mul_add(s, -c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Rng;

    /// The constants as `docs/fused-slab-test.md` states them, written out here axis by
    /// axis in plain `f32` (not through [`Axes`]): `o s ± 2^-20 (r + |o|) |s|`, usable
    /// where both are finite and at least `2^-60` apart.
    fn by_axis(o: [f32; 3], s: [f32; 3], r: [f32; 3]) -> Option<Fused> {
        let mut f = Fused::UNUSED;
        let mut usable = true;
        for a in 0..3 {
            let e = (r[a] + o[a].abs()) * s[a].abs() * 2f32.powi(-20);
            (f.c_near[a], f.c_far[a]) = (o[a] * s[a] + e, o[a] * s[a] - e);
            let width = f.c_near[a] - f.c_far[a];
            usable &= f.c_near[a].is_finite() && f.c_far[a].is_finite() && width >= 2f32.powi(-60);
        }
        usable.then_some(f)
    }

    #[test]
    fn the_constants_are_the_documented_ones_bit_for_bit_in_every_lane_form() {
        let mut rng = Rng(7);
        // Zero and signed zero (an infinite inverse), tiny and huge values, NaN.
        let special = [0.0, -0.0, 1e-30, 1e-45, 3.0e38, f32::INFINITY, f32::NAN];
        let mut refused = 0;
        for _ in 0..20_000 {
            let mut pick = |scale: f32| {
                let u = rng.next();
                if u < 0.05 {
                    special[(u * 20.0 * special.len() as f32) as usize % special.len()]
                } else {
                    (rng.next() * 2.0 - 1.0) * scale
                }
            };
            let o = [pick(100.0), pick(1.0), pick(1e-12)];
            let d = [pick(1.0), pick(1.0), pick(1.0)];
            let r = [pick(50.0).abs(), pick(1e-13).abs(), pick(1e3).abs()];
            let s = d.map(|x| 1.0 / x);
            let bits = |f: Option<Fused>| {
                f.map(|f| (f.c_near.map(f32::to_bits), f.c_far.map(f32::to_bits)))
            };
            // A single ray's three lanes, and a packet's rays one axis at a time.
            let mut lanes = Fused::UNUSED;
            let mut usable = true;
            for a in 0..3 {
                (lanes.c_near[a], lanes.c_far[a]) = Fused::constants(o[a], s[a], r[a]);
                usable &= Fused::usable(lanes.c_near[a], lanes.c_far[a]);
            }
            let (simd, scalar) = (Fused::of(o, s, &r), by_axis(o, s, r));
            assert_eq!(bits(simd), bits(scalar), "o {o:?} s {s:?} reach {r:?}");
            assert_eq!(bits(usable.then_some(lanes)), bits(scalar), "o {o:?} s {s:?} reach {r:?}");
            refused += usize::from(scalar.is_none());
        }
        // Both answers were met: the check refused some rays and took the others.
        assert!(refused > 100 && refused < 19_000, "{refused} refused");
    }
}
