//! A bounding volume hierarchy as plain data: a flat `Vec` of 32-byte nodes with `u32`
//! indices, built from bounds alone and traversed with a leaf closure, so one type serves
//! the triangles of a mesh and the primitives of a scene.
//!
//! The builds (binned SAH, and spatial splits for triangles) live in `accel::build`.
//! Items whose bounds are not finite (a NaN vertex) are left out of the tree: no ray can
//! hit them anyway.
//!
//! Traversal is ordered: of two children, the one the ray enters first is visited first
//! and the other is pushed with its entry distance, so that it is skipped when a closer
//! hit has been found by the time it is popped. Closest hit and any hit are separate
//! queries ([`Bvh::intersect`], [`Bvh::occluded`]); the ray's inverse direction is
//! computed once per query.

use super::slab::{Fused, distance, reach};
use super::wide::Observer;
use crate::math::{Aabb, Ray, Vec3, gamma};
use glam::{BVec4A, Vec4};

/// Deepest node the build makes, so that the fixed traversal stack cannot overflow: a
/// node this deep becomes a leaf whatever its size.
pub(super) const MAX_DEPTH: usize = 60;

/// One node: its bounds, and either its two children (`count == 0`; they sit side by side
/// at `first` and `first + 1`) or its items (`count > 0`; slots `first..first + count` of
/// [`Bvh::order`]).
///
/// Stored as two SIMD vectors, `(min.x, min.y, min.z, first)` and `(max.x, max.y, max.z,
/// count)`, the integers kept bit for bit in the fourth lanes: a box is then two aligned
/// loads, and the node is 32 bytes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct Node {
    lo: Vec4,
    hi: Vec4,
}

const _: () = assert!(std::mem::size_of::<Node>() == 32);

impl Default for Node {
    fn default() -> Self {
        Node::new(Aabb::EMPTY, 0, 0)
    }
}

impl Node {
    pub(super) fn new(b: Aabb, first: u32, count: u32) -> Node {
        Node { lo: b.min.extend(f32::from_bits(first)), hi: b.max.extend(f32::from_bits(count)) }
    }

    /// A leaf of `count` slots from `first`, for tests that need a tree the build would
    /// not make.
    #[cfg(test)]
    pub(crate) fn leaf_for_tests(b: Aabb, first: u32, count: u32) -> Node {
        Node::new(b, first, count)
    }

    /// Left child (inner node) or first item slot (leaf).
    #[inline(always)]
    pub fn first(&self) -> u32 {
        self.lo.w.to_bits()
    }

    /// Items in the leaf; 0 for an inner node.
    #[inline(always)]
    pub fn count(&self) -> u32 {
        self.hi.w.to_bits()
    }

    /// The node's box.
    #[inline(always)]
    pub fn bounds(&self) -> Aabb {
        Aabb { min: Vec3::from_vec4(self.lo), max: Vec3::from_vec4(self.hi) }
    }

    /// Entry distance of the ray into the node's box, or infinity when it misses the box
    /// or enters it at or beyond `t_max`. The exit distance is rounded up by
    /// `1 + 2 gamma(3)` (pbrt's conservative slab test), so that rounding never culls a
    /// box that a watertight triangle test would hit.
    ///
    /// The arithmetic is done on all four lanes with the fourth one defined: the integer
    /// bits kept there (`first`, `count`: small integers, denormal as floats) are
    /// replaced by 0 and +inf with a bitwise select before any float operation. Left to
    /// the compiler, the three-lane code was vectorised to four lanes with those bits in
    /// the fourth, and `first - o.w` came out denormal whenever the ray origin's lane
    /// there was 0 (a camera exactly on the plane z = 0): a microcode assist on Intel
    /// CPUs at every box test, 10x slower primary rays on Sponza.
    #[inline(always)]
    pub(super) fn entry(&self, o: Vec4, inv_d: Vec4, t_max: f32) -> f32 {
        let lo = Vec4::select(XYZ, self.lo, Vec4::ZERO);
        let hi = Vec4::select(XYZ, self.hi, Vec4::INFINITY);
        // Lane w: (0 - 0) * 1 = 0 and (inf - 0) * 1 = inf, which leave the entry and
        // the exit distance alone.
        let t0 = (lo - o) * inv_d;
        let t1 = (hi - o) * inv_d;
        // A ray lying in a face's plane, parallel to it, gives 0 * inf = NaN on that
        // axis; the closed box holds the ray there, so that axis bounds nothing. Left to
        // `min`/`max`, the NaN turned the entry into +inf and the box was missed.
        let nan = t0.is_nan_mask() | t1.is_nan_mask();
        let enter = Vec4::select(nan, Vec4::NEG_INFINITY, t0.min(t1));
        let leave = Vec4::select(nan, Vec4::INFINITY, t0.max(t1));
        let near = enter.max_element().max(0.0);
        let far = leave.min_element() * ROUND_UP;
        if near <= far && near < t_max { near } else { f32::INFINITY }
    }
}

/// How a traversal of the tree tests a box for its ray: the entry distance into `node`'s
/// box, or infinity where the ray misses it or enters it at or beyond `t_max`.
pub(super) trait BoxTest: Copy {
    fn entry(&self, node: &Node, t_max: f32) -> f32;
}

/// The slab test of [`Node::entry`]: `(P - o) / d`, the exit rounded up.
#[derive(Clone, Copy)]
struct Slab {
    o: Vec4,
    inv_d: Vec4,
}

impl Slab {
    #[inline(always)]
    fn new(ray: &Ray) -> Slab {
        let (o, inv_d) = lanes(ray);
        Slab { o, inv_d }
    }
}

impl BoxTest for Slab {
    #[inline(always)]
    fn entry(&self, node: &Node, t_max: f32) -> f32 {
        node.entry(self.o, self.inv_d, t_max)
    }
}

/// The fused slab test of a mesh's trees ([`super::slab`]), on the lanes of a node: the
/// same `fl(P s - c)` per plane as the wide traversals compute, so that this tree enters
/// exactly the boxes they do.
#[derive(Clone, Copy)]
pub(super) struct FusedSlab {
    /// Per lane, whether the near plane is the box's `hi` side (lane w: false).
    neg: BVec4A,
    /// The inverse direction (lane w: 0) and the constants (lane w: 0 near, -inf far),
    /// so that lane w, whose planes are selected to 0, gives 0 and +inf.
    s: Vec4,
    c_near: Vec4,
    c_far: Vec4,
}

impl FusedSlab {
    /// The test for `ray` in a tree of `reach` ([`super::slab::reach`]), where
    /// [`Fused::new`] gives its constants.
    #[inline(always)]
    pub(super) fn new(ray: &Ray, reach: &[f32; 3]) -> Option<FusedSlab> {
        let inv = ray.d.recip();
        let f = Fused::new(ray.o.to_array(), inv.to_array(), reach)?;
        Some(FusedSlab {
            neg: BVec4A::new(inv.x < 0.0, inv.y < 0.0, inv.z < 0.0, false),
            s: inv.extend(0.0),
            c_near: Vec3::from(f.c_near).extend(0.0),
            c_far: Vec3::from(f.c_far).extend(f32::NEG_INFINITY),
        })
    }
}

impl BoxTest for FusedSlab {
    #[inline(always)]
    fn entry(&self, node: &Node, t_max: f32) -> f32 {
        // The integer bits of lane w replaced before any arithmetic, as in `Node::entry`.
        let lo = Vec4::select(XYZ, node.lo, Vec4::ZERO);
        let hi = Vec4::select(XYZ, node.hi, Vec4::ZERO);
        let (pn, pf) = (Vec4::select(self.neg, hi, lo), Vec4::select(self.neg, lo, hi));
        let t = |p: Vec4, c: Vec4| {
            Vec4::new(
                distance(p.x, self.s.x, c.x),
                distance(p.y, self.s.y, c.y),
                distance(p.z, self.s.z, c.z),
                distance(p.w, self.s.w, c.w),
            )
        };
        // Every constant is finite and no product is 0 * inf: no NaN to guard against.
        let near = t(pn, self.c_near).max_element().max(0.0);
        let far = t(pf, self.c_far).min_element();
        if near <= far && near < t_max { near } else { f32::INFINITY }
    }
}

/// The binary traversals with the fused test, compiled with FMA so that its
/// `f32::mul_add`s are instructions (elsewhere they are calls of the library's `fmaf`,
/// the same numbers, several times slower). Callers must have found FMA on the CPU.
#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
mod fma {
    use super::*;

    #[target_feature(enable = "fma")]
    pub(super) unsafe fn intersect<O: Observer>(
        bvh: &Bvh,
        test: FusedSlab,
        t_max: f32,
        leaf: impl FnMut(u32, f32, &mut O) -> Option<f32>,
        obs: &mut O,
    ) -> f32 {
        bvh.intersect_tested(test, t_max, leaf, obs)
    }

    #[target_feature(enable = "fma")]
    pub(super) unsafe fn occluded<O: Observer>(
        bvh: &Bvh,
        test: FusedSlab,
        t_max: f32,
        leaf: impl FnMut(u32, f32, &mut O) -> bool,
        obs: &mut O,
    ) -> bool {
        bvh.occluded_tested(test, t_max, leaf, obs)
    }
}

/// The x, y, z lanes of a node vector.
const XYZ: BVec4A = BVec4A::from_array([true, true, true, false]);

/// The ray for [`Node::entry`]: origin with w = 0, inverse direction with w = 1.
#[inline(always)]
pub(super) fn lanes(ray: &Ray) -> (Vec4, Vec4) {
    (ray.o.extend(0.0), ray.d.recip().extend(1.0))
}

const ROUND_UP: f32 = 1.0 + 2.0 * gamma(3);

/// The bound boxes are culled against for a hit distance `t`: `t` raised by 2^-18 (32
/// ulps). A box's computed entry distance is within `gamma(3)` of its exact one, and a
/// watertight triangle test's `t` within a few ulps of its own; where a hit lies on a
/// box's face (a triangle cut by a spatial split, at the cut), the two can cross. Culled
/// against `t` itself, a tree could then skip the box holding a hit one ulp nearer than
/// the best found (a duplicate triangle listed with its vertices rotated), and two trees
/// over the same triangles would answer different copies. Only boxes are culled against
/// the raised bound; the leaves still take hits strictly within `t`, so the answer is the
/// nearest hit on every traversal, and the raised bound costs one multiplication per new
/// nearest hit.
#[inline(always)]
pub(crate) fn cull_bound(t: f32) -> f32 {
    t * CULL_SCALE
}

const CULL_SCALE: f32 = 1.0 + 1.0 / 262_144.0;

/// [`cull_bound`] of four distances.
#[inline(always)]
pub(super) fn cull_bound4(t: glam::Vec4) -> glam::Vec4 {
    t * glam::Vec4::splat(CULL_SCALE)
}

/// The hierarchy: nodes (root at 0, node 1 unused so that siblings are the two halves of
/// one 64-byte slot: one cache line where the buffer starts on a line, which `Vec` does
/// not promise for 32-byte nodes) and the item indices in leaf order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bvh {
    pub nodes: Vec<Node>,
    /// `order[slot]` is the index (into the bounds given to [`Bvh::build`]) of the item
    /// at that slot. Leaves refer to slots; items left out of the tree have none.
    pub order: Vec<u32>,
}

impl Bvh {
    /// The bounds of everything in the tree (empty for an empty tree).
    pub fn bounds(&self) -> Aabb {
        self.nodes.first().map_or(Aabb::EMPTY, Node::bounds)
    }

    /// Bytes of the nodes and the item order.
    pub fn memory(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node>() + self.order.len() * 4
    }

    /// The closest hit. `leaf(slot, t_max)` tests the item at `slot` and returns its hit
    /// distance when it hits within `(0, t_max)`; it is called front to back (by box
    /// entry), and boxes beyond the closest hit so far are skipped. Returns the closest
    /// distance found, or the `t_max` given.
    #[inline]
    pub fn intersect(
        &self,
        ray: &Ray,
        t_max: f32,
        leaf: impl FnMut(u32, f32) -> Option<f32>,
    ) -> f32 {
        self.intersect_observed(ray, t_max, leaf, &mut ())
    }

    /// [`Bvh::intersect`], telling `obs` of every node it visits: each node whose box the
    /// ray entered closer than the hit so far, and whose children or items it then tested
    /// (a ray that misses the root visits none). `()` compiles to `intersect`.
    #[inline]
    pub fn intersect_observed<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        mut leaf: impl FnMut(u32, f32) -> Option<f32>,
        obs: &mut O,
    ) -> f32 {
        self.intersect_reporting(ray, t_max, |slot, t, _| leaf(slot, t), obs)
    }

    /// [`Bvh::intersect_observed`] with the observer handed to the leaf too, so that what
    /// the leaf tests (a scene's primitives, a mesh's own tree) reports to the same one.
    #[inline]
    pub fn intersect_reporting<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        leaf: impl FnMut(u32, f32, &mut O) -> Option<f32>,
        obs: &mut O,
    ) -> f32 {
        self.intersect_tested(Slab::new(ray), t_max, leaf, obs)
    }

    /// [`Bvh::intersect_reporting`] with the fused slab test of a mesh's trees
    /// (`accel/slab.rs`) where the ray has its constants, else the unfused one: the box
    /// test of the wide trees collapsed from this one, so that this traversal, the
    /// reference, enters exactly the boxes they enter.
    #[inline(always)]
    pub fn intersect_fused<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        leaf: impl FnMut(u32, f32, &mut O) -> Option<f32>,
        obs: &mut O,
    ) -> f32 {
        match FusedSlab::new(ray, &reach(&self.bounds())) {
            // SAFETY: `FusedSlab::new` answers only where the CPU has FMA.
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Some(test) => unsafe { fma::intersect(self, test, t_max, leaf, obs) },
            #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
            Some(test) => self.intersect_tested(test, t_max, leaf, obs),
            None => self.intersect_tested(Slab::new(ray), t_max, leaf, obs),
        }
    }

    /// [`Bvh::intersect_reporting`] with the box test `test` (made for the ray).
    #[inline(always)]
    fn intersect_tested<T: BoxTest, O: Observer>(
        &self,
        test: T,
        mut t_max: f32,
        mut leaf: impl FnMut(u32, f32, &mut O) -> Option<f32>,
        obs: &mut O,
    ) -> f32 {
        let Some(root) = self.nodes.first() else { return t_max };
        // Boxes are culled against `cull`, leaves take hits within `t_max` ([`cull_bound`]).
        let mut cull = cull_bound(t_max);
        if test.entry(root, cull) == f32::INFINITY {
            return t_max;
        }
        let mut stack = [(0u32, 0.0f32); MAX_DEPTH + 4];
        let mut sp = 0;
        let mut node = root;
        loop {
            obs.node();
            if node.count() > 0 {
                for slot in node.first()..node.first() + node.count() {
                    if let Some(t) = leaf(slot, t_max, obs) {
                        t_max = t;
                        cull = cull_bound(t);
                    }
                }
            } else {
                let (l, r) =
                    (&self.nodes[node.first() as usize], &self.nodes[node.first() as usize + 1]);
                let (mut dl, mut dr) = (test.entry(l, cull), test.entry(r, cull));
                let (mut near, mut far) = (node.first(), node.first() + 1);
                if dr < dl {
                    std::mem::swap(&mut dl, &mut dr);
                    std::mem::swap(&mut near, &mut far);
                }
                if dl != f32::INFINITY {
                    if dr != f32::INFINITY {
                        stack[sp] = (far, dr);
                        sp += 1;
                    }
                    node = &self.nodes[near as usize];
                    continue;
                }
            }
            // Pop the next node that may still hold something closer than t_max.
            loop {
                if sp == 0 {
                    return t_max;
                }
                sp -= 1;
                let (index, entry) = stack[sp];
                if entry < cull {
                    node = &self.nodes[index as usize];
                    break;
                }
            }
        }
    }

    /// Whether any item lies on the ray within `(0, t_max)`: `leaf(slot, t_max)` says
    /// whether the item at `slot` does. Stops at the first that does.
    #[inline]
    pub fn occluded(&self, ray: &Ray, t_max: f32, mut leaf: impl FnMut(u32, f32) -> bool) -> bool {
        self.occluded_reporting(ray, t_max, |slot, t, _| leaf(slot, t), &mut ())
    }

    /// [`Bvh::occluded`], telling `obs` of every node it visits (as
    /// [`Bvh::intersect_observed`] does) and handing it to the leaf too.
    #[inline]
    pub fn occluded_reporting<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        leaf: impl FnMut(u32, f32, &mut O) -> bool,
        obs: &mut O,
    ) -> bool {
        self.occluded_tested(Slab::new(ray), t_max, leaf, obs)
    }

    /// [`Bvh::occluded_reporting`] with the box test of [`Bvh::intersect_fused`].
    #[inline(always)]
    pub fn occluded_fused<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        leaf: impl FnMut(u32, f32, &mut O) -> bool,
        obs: &mut O,
    ) -> bool {
        match FusedSlab::new(ray, &reach(&self.bounds())) {
            // SAFETY: as in `intersect_fused`.
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Some(test) => unsafe { fma::occluded(self, test, t_max, leaf, obs) },
            #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
            Some(test) => self.occluded_tested(test, t_max, leaf, obs),
            None => self.occluded_tested(Slab::new(ray), t_max, leaf, obs),
        }
    }

    /// [`Bvh::occluded_reporting`] with the box test `test` (made for the ray).
    #[inline(always)]
    fn occluded_tested<T: BoxTest, O: Observer>(
        &self,
        test: T,
        t_max: f32,
        mut leaf: impl FnMut(u32, f32, &mut O) -> bool,
        obs: &mut O,
    ) -> bool {
        let Some(root) = self.nodes.first() else { return false };
        let cull = cull_bound(t_max);
        if test.entry(root, cull) == f32::INFINITY {
            return false;
        }
        let mut stack = [0u32; MAX_DEPTH + 4];
        let mut sp = 0;
        let mut node = root;
        loop {
            obs.node();
            if node.count() > 0 {
                if (node.first()..node.first() + node.count()).any(|slot| leaf(slot, t_max, obs)) {
                    return true;
                }
            } else {
                let (l, r) =
                    (&self.nodes[node.first() as usize], &self.nodes[node.first() as usize + 1]);
                let (dl, dr) = (test.entry(l, cull), test.entry(r, cull));
                let (near, far) = if dr < dl {
                    (node.first() + 1, node.first())
                } else {
                    (node.first(), node.first() + 1)
                };
                match (dl != f32::INFINITY, dr != f32::INFINITY) {
                    (true, true) => {
                        stack[sp] = far;
                        sp += 1;
                        node = &self.nodes[near as usize];
                        continue;
                    }
                    (true, false) | (false, true) => {
                        node = &self.nodes[near as usize];
                        continue;
                    }
                    (false, false) => {}
                }
            }
            if sp == 0 {
                return false;
            }
            sp -= 1;
            node = &self.nodes[stack[sp] as usize];
        }
    }

    /// Depth of the deepest leaf (1 for a tree that is one leaf, 0 for an empty tree).
    pub fn depth(&self) -> usize {
        if self.nodes.is_empty() {
            return 0;
        }
        let mut deepest = 0;
        let mut todo = vec![(0usize, 1usize)];
        while let Some((i, d)) = todo.pop() {
            let n = &self.nodes[i];
            if n.count() > 0 {
                deepest = deepest.max(d);
            } else {
                todo.push((n.first() as usize, d + 1));
                todo.push((n.first() as usize + 1, d + 1));
            }
        }
        deepest
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::build::MAX_LEAF;
    use crate::geometry::{RayTri, Sphere};
    use crate::test_rng::Rng;

    fn tri_bounds(t: &[Vec3; 3]) -> Aabb {
        Aabb { min: t[0], max: t[0] }.grow(t[1]).grow(t[2])
    }

    /// Closest hit (slot, t) and any hit through the tree, for the items `test` tests.
    fn through_tree(
        bvh: &Bvh,
        ray: &Ray,
        t_max: f32,
        test: impl Fn(u32, f32) -> Option<f32>,
    ) -> (Option<(u32, f32)>, bool) {
        let mut best = None;
        bvh.intersect(ray, t_max, |slot, t| {
            let hit = test(bvh.order[slot as usize], t)?;
            best = Some((bvh.order[slot as usize], hit));
            Some(hit)
        });
        let any = bvh.occluded(ray, t_max, |slot, t| test(bvh.order[slot as usize], t).is_some());
        (best, any)
    }

    fn brute_force(
        n: usize,
        t_max: f32,
        test: impl Fn(u32, f32) -> Option<f32>,
    ) -> Option<(u32, f32)> {
        let mut best: Option<(u32, f32)> = None;
        for i in 0..n as u32 {
            let limit = best.map_or(t_max, |b| b.1);
            if let Some(t) = test(i, limit) {
                best = Some((i, t));
            }
        }
        best
    }

    /// Checks the tree against a loop over every item, for random rays.
    fn agrees_with_brute_force(
        bounds: &[Aabb],
        rays: impl Iterator<Item = (Ray, f32)>,
        test: impl Fn(&Ray, u32, f32) -> Option<f32>,
    ) -> usize {
        let bvh = Bvh::build(bounds);
        check_tree(&bvh, bounds);
        let mut hits = 0;
        for (ray, t_max) in rays {
            let (tree, any) = through_tree(&bvh, &ray, t_max, |i, t| test(&ray, i, t));
            let brute = brute_force(bounds.len(), t_max, |i, t| test(&ray, i, t));
            // The same distance; the same item unless two items tie at that distance.
            assert_eq!(tree.map(|h| h.1), brute.map(|h| h.1), "{ray:?} {t_max}");
            assert_eq!(any, brute.is_some(), "{ray:?} {t_max}");
            hits += brute.is_some() as usize;
        }
        hits
    }

    /// Every node bounds its items and children; every item with finite bounds is in
    /// exactly one leaf.
    fn check_tree(bvh: &Bvh, bounds: &[Aabb]) {
        let finite = bounds.iter().filter(|b| b.min.is_finite() && b.max.is_finite()).count();
        assert_eq!(bvh.order.len(), finite);
        if finite == 0 {
            assert!(bvh.nodes.is_empty());
            return;
        }
        let mut seen = vec![0u32; bounds.len()];
        let mut todo = vec![0usize];
        let inside = |outer: &Aabb, inner: &Aabb| {
            outer.min.cmple(inner.min).all() && outer.max.cmpge(inner.max).all()
        };
        while let Some(i) = todo.pop() {
            let n = &bvh.nodes[i];
            if n.count() > 0 {
                for slot in n.first()..n.first() + n.count() {
                    let item = bvh.order[slot as usize] as usize;
                    seen[item] += 1;
                    assert!(inside(&n.bounds(), &bounds[item]));
                }
            } else {
                for c in [n.first() as usize, n.first() as usize + 1] {
                    assert!(inside(&n.bounds(), &bvh.nodes[c].bounds()));
                    todo.push(c);
                }
            }
        }
        assert_eq!(seen.iter().filter(|&&k| k == 1).count(), finite);
        assert!(seen.iter().all(|&k| k <= 1));
    }

    fn random_triangles(rng: &mut Rng, n: usize, spread: f32, size: f32) -> Vec<[Vec3; 3]> {
        (0..n)
            .map(|_| {
                let c = rng.vec(spread);
                [c + rng.vec(size), c + rng.vec(size), c + rng.vec(size)]
            })
            .collect()
    }

    fn random_rays(rng: &mut Rng, n: usize, spread: f32) -> Vec<(Ray, f32)> {
        (0..n)
            .map(|k| {
                let t_max = if k % 3 == 0 { f32::INFINITY } else { rng.next() * spread };
                (Ray::new(rng.vec(spread * 1.5), rng.dir()), t_max)
            })
            .collect()
    }

    #[test]
    fn triangles_agree_with_brute_force() {
        let mut rng = Rng(0x2545_f491);
        for (n, size) in [(1, 2.0), (2, 1.0), (7, 1.0), (300, 0.6), (3000, 0.3)] {
            let tris = random_triangles(&mut rng, n, 10.0, size);
            let bounds: Vec<Aabb> = tris.iter().map(tri_bounds).collect();
            let rays = random_rays(&mut rng, 3000, 10.0);
            let hits = agrees_with_brute_force(&bounds, rays.into_iter(), |ray, i, t| {
                RayTri::new(ray).intersect(&tris[i as usize], t, i).map(|h| h.t)
            });
            assert!(n < 300 || hits > 30, "{n} triangles: only {hits} hits");
        }
    }

    #[test]
    fn spheres_agree_with_brute_force() {
        let mut rng = Rng(0x9e37_79b9);
        for n in [1, 5, 64, 2000] {
            let spheres: Vec<Sphere> =
                (0..n).map(|_| Sphere::new(rng.vec(20.0), 0.05 + rng.next() * 0.8)).collect();
            let bounds: Vec<Aabb> = spheres.iter().map(Sphere::bounds).collect();
            let rays = random_rays(&mut rng, 3000, 20.0);
            agrees_with_brute_force(&bounds, rays.into_iter(), |ray, i, t| {
                spheres[i as usize].intersect(ray, t).map(|h| h.t)
            });
        }
    }

    #[test]
    fn degenerate_inputs() {
        let mut rng = Rng(77);
        // Nothing at all.
        let empty = Bvh::build(&[]);
        assert!(empty.nodes.is_empty() && empty.depth() == 0);
        let ray = Ray::new(Vec3::ZERO, Vec3::X);
        assert_eq!(empty.intersect(&ray, 5.0, |_, _| Some(1.0)), 5.0);
        assert!(!empty.occluded(&ray, 5.0, |_, _| true));

        // Many triangles with one and the same centroid (a fan turned about its centre).
        let c = Vec3::new(0.5, -0.25, 1.0);
        let fan: Vec<[Vec3; 3]> = (0..500)
            .map(|k| {
                let a = k as f32 * 0.37;
                let e = Vec3::new(a.cos(), a.sin(), (a * 0.5).sin()) * 2.0;
                let f = Vec3::new(-a.sin(), a.cos(), 0.3) * 0.5;
                [c + e, c - e + f, c - f]
            })
            .map(|t| {
                // Move the triangle so that its centroid (of the bounds) is exactly c.
                let b = tri_bounds(&t);
                let shift = c - (b.min + b.max) * 0.5;
                t.map(|v| v + shift)
            })
            .collect();
        let bounds: Vec<Aabb> = fan.iter().map(tri_bounds).collect();
        let bvh = Bvh::build(&bounds);
        assert!(
            bvh.nodes.iter().all(|n| n.count() <= MAX_LEAF),
            "large leaves despite the split in the middle"
        );
        let rays = random_rays(&mut rng, 2000, 6.0);
        agrees_with_brute_force(&bounds, rays.into_iter(), |ray, i, t| {
            RayTri::new(ray).intersect(&fan[i as usize], t, i).map(|h| h.t)
        });

        // Zero-extent bounds: points, and flat axis-aligned triangles.
        let flat: Vec<[Vec3; 3]> = (0..200)
            .map(|k| {
                let z = (k % 10) as f32;
                let o = Vec3::new(rng.next() * 8.0, rng.next() * 8.0, z);
                [o, o + Vec3::X, o + Vec3::Y]
            })
            .collect();
        let bounds: Vec<Aabb> = flat.iter().map(tri_bounds).collect();
        let rays: Vec<(Ray, f32)> = (0..2000)
            .map(|_| (Ray::new(Vec3::new(4.0, 4.0, -3.0) + rng.vec(6.0), rng.dir()), f32::INFINITY))
            .collect();
        agrees_with_brute_force(&bounds, rays.into_iter(), |ray, i, t| {
            RayTri::new(ray).intersect(&flat[i as usize], t, i).map(|h| h.t)
        });
        let points = vec![Aabb { min: Vec3::ONE, max: Vec3::ONE }; 40];
        let bvh = Bvh::build(&points);
        check_tree(&bvh, &points);
        let toward = Ray::new(Vec3::ZERO, Vec3::ONE.normalize());
        assert_eq!(bvh.intersect(&toward, f32::INFINITY, |_, _| Some(1.0)), 1.0);

        // One item, and items with NaN bounds left out.
        let one = Bvh::build(&[Aabb { min: Vec3::ZERO, max: Vec3::ONE }]);
        assert_eq!((one.nodes.len(), one.depth()), (2, 1));
        let nan = Aabb { min: Vec3::NAN, max: Vec3::ONE };
        let mixed = [nan, Aabb { min: Vec3::ZERO, max: Vec3::ONE }, nan];
        let bvh = Bvh::build(&mixed);
        check_tree(&bvh, &mixed);
        assert_eq!(bvh.order, [1]);
    }

    #[test]
    fn nodes_are_32_bytes_and_siblings_share_a_cache_line() {
        assert_eq!(std::mem::size_of::<Node>(), 32);
        let mut rng = Rng(5);
        let tris = random_triangles(&mut rng, 1000, 10.0, 0.5);
        let bvh = Bvh::build(&tris.iter().map(tri_bounds).collect::<Vec<_>>());
        for n in bvh.nodes.iter().filter(|n| n.count() == 0) {
            assert_eq!(n.first() % 2, 0);
        }
        assert!(bvh.depth() <= MAX_DEPTH + 1);
    }

    #[test]
    fn node_visits_are_counted_as_the_traversal_makes_them() {
        use crate::accel::TraversalStats;
        // Two unit boxes on the x axis, [0, 1] and [3, 4]: a root and two leaves.
        let boxes = [0.0f32, 3.0]
            .map(|x| Aabb { min: Vec3::new(x, 0.0, 0.0), max: Vec3::new(x + 1.0, 1.0, 1.0) });
        let bvh = Bvh::build(&boxes);
        assert_eq!(bvh.nodes.iter().filter(|n| n.count() > 0).count(), 2);
        let visits = |o: Vec3, d: Vec3, leaf_t: Option<f32>| {
            let mut stats = TraversalStats::default();
            bvh.intersect_observed(&Ray::new(o, d), f32::INFINITY, |_, _| leaf_t, &mut stats);
            stats.nodes
        };
        let along_x = |y: f32| Vec3::new(-1.0, y, 0.5);
        // Through both boxes, nothing hit in them: the root and both leaves.
        assert_eq!(visits(along_x(0.5), Vec3::X, None), 3);
        // A hit at t = 1.5 in the near box: the far box (entered at t = 4) is skipped.
        assert_eq!(visits(along_x(0.5), Vec3::X, Some(1.5)), 2);
        // Up through the near box only: the root and that leaf.
        assert_eq!(visits(Vec3::new(0.5, -1.0, 0.5), Vec3::Y, None), 2);
        // Above both: the root's box is missed, nothing is visited.
        assert_eq!(visits(along_x(2.0), Vec3::X, None), 0);

        // The any-hit query counts the same way, and stops at the first blocker.
        let any_visits = |o: Vec3, d: Vec3, blocks: bool| {
            let mut stats = TraversalStats::default();
            let hit = bvh.occluded_reporting(
                &Ray::new(o, d),
                f32::INFINITY,
                |_, _, obs: &mut TraversalStats| {
                    obs.prims(1);
                    blocks
                },
                &mut stats,
            );
            (hit, stats.nodes, stats.prims)
        };
        // Nothing blocks: the root and both leaves, one item each.
        assert_eq!(any_visits(along_x(0.5), Vec3::X, false), (false, 3, 2));
        // The near box's item blocks: the root and that leaf only.
        assert_eq!(any_visits(along_x(0.5), Vec3::X, true), (true, 2, 1));
        // The root's box missed: no item asked, nothing blocks.
        assert_eq!(any_visits(along_x(2.0), Vec3::X, true), (false, 0, 0));
    }
}
