//! Building the binary [`Bvh`]: a binned SAH builder over boxes ([`sah`]) and a spatial
//! split builder over triangles ([`sbvh`]), both parallel over rayon and both
//! deterministic: the tree depends only on the input, never on the number of threads.
//!
//! Determinism comes from three rules. Work is split by item counts, never by thread
//! counts. Every reduction is a union of boxes or a sum of integers, which are exact in any
//! order (the one float that could differ, `-0.0` against `0.0`, is normalised away on
//! input). And a subtree built on another thread writes its nodes into a vector of its
//! own, which the parent appends in a fixed order (left, then right) and relocates.
//!
//! The node layout is the one traversal expects: root at 0, node 1 unused, siblings side
//! by side at an even index, leaves naming slots `first..first + count` of [`Bvh::order`].

mod sah;
mod sbvh;
mod slots;

use super::bvh::{Bvh, MAX_DEPTH, Node};
use crate::math::{Aabb, Vec3};
use glam::{Vec3Swizzles, Vec4};

/// Most items a leaf holds when splitting would still pay off by the SAH; more are split
/// even when the SAH would not (a leaf of items with one and the same centroid is split
/// in the middle of its range).
pub(crate) const MAX_LEAF: u32 = 8;

/// SAH cost of one traversal step relative to one item test.
const TRAVERSAL_COST: f32 = 1.0;

/// How the SAH prices a leaf's items: they are tested `block` at a time, so a leaf of one
/// item costs what a leaf of `block` does. Triangles are tested a [`PACKET`] at a time by
/// the wide traversal, and pricing them one by one (as a scalar traversal would) gave
/// leaves of two triangles on average, half-empty packets and three times the nodes
/// (`glint bench` on the bunny, with the greedy collapse of the time: 12,594 wide nodes and
/// 8.8 MiB, against 4,353 and 3.9 MiB priced by packet, and 5-10% more rays per second).
///
/// [`PACKET`]: crate::accel::PACKET
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Costs {
    block: u32,
}

impl Costs {
    /// One item per test: boxes of the scene's shapes, each tested on its own.
    pub(crate) const ITEMS: Costs = Costs { block: 1 };
    /// Triangles, tested a packet at a time.
    pub(crate) const PACKETS: Costs = Costs { block: crate::accel::PACKET as u32 };

    /// The price of testing `n` items of one leaf, in item tests.
    #[inline(always)]
    fn items(self, n: u32) -> f32 {
        n.div_ceil(self.block) as f32
    }

    /// Whether splitting a node of `count` items and half area `area` at the price
    /// `split` (both sides, without the traversal step) costs less than a leaf.
    #[inline(always)]
    fn pays(self, split: f32, count: usize, area: f32) -> bool {
        split + TRAVERSAL_COST * area < self.items(count as u32) * area
    }

    /// Whether a node of `count` items is a leaf whatever its splits cost, so that it
    /// need not look for one: when it is small enough and its items are one test
    /// (`items(count) <= TRAVERSAL_COST`), since a split adds the traversal step over the
    /// node's whole area to its sides' costs, which are not negative, and so can never
    /// [`pay`](Costs::pays). Every leaf of 2 to 8 triangles was binned first (callgrind,
    /// a 1.1M-triangle mesh: 5% of the build's instructions).
    #[inline(always)]
    fn always_leaf(self, count: usize) -> bool {
        count <= MAX_LEAF as usize && self.items(count as u32) <= TRAVERSAL_COST
    }

    /// Whether a node of `count` items whose best split costs `split` becomes a leaf:
    /// when splitting would not pay and the leaf is small enough.
    fn leaf(self, count: usize, split: Option<f32>, area: f32) -> bool {
        count <= 1
            || (count <= MAX_LEAF as usize && split.is_none_or(|c| !self.pays(c, count, area)))
    }
}

/// Nodes with at least this many items bin in parallel chunks and build their two
/// children as parallel tasks; smaller ones are not worth a task.
const PARALLEL_ITEMS: usize = 4096;

/// Whether a node of `count` items goes parallel. Never on one thread: the parallel
/// path lays the nodes out exactly as the sequential one does (a subtree's vector is
/// appended where the sequential build would have written it), so the choice changes
/// nothing but the copying, which one thread does not need.
fn parallel(count: usize) -> bool {
    count >= PARALLEL_ITEMS && rayon::current_num_threads() > 1
}

/// Items per chunk of the parallel binning.
const CHUNK: usize = 2048;

/// How good a tree to build, at what cost in build time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BuildQuality {
    /// Binned SAH with 8 bins per axis at big nodes, for geometry that is rebuilt often.
    /// Small nodes, most of the work, bin alike at every quality (`4 + count / 20`
    /// bins), so on meshes of 70k triangles it builds no faster than [`Sah`]: its tree
    /// is a little worse for a little less binning at the top.
    ///
    /// [`Sah`]: BuildQuality::Sah
    Fast,
    /// Binned SAH with [`BINS`] bins per axis (Wald 2007).
    #[default]
    Sah,
    /// Spatial splits (Stich, Friedrich and Dietrich 2009, "Spatial Splits in Bounding
    /// Volume Hierarchies"): where the two boxes of the best object split overlap, a
    /// triangle may be cut by the split plane and referenced from both sides. Better trees
    /// for long thin triangles (Sponza), for static meshes: the build is slower, and a
    /// leaf slot may hold the same triangle as another slot (at most
    /// [`SPATIAL_BUDGET`] times as many slots as triangles). Boxes alone cannot be cut, so
    /// [`Bvh::build_with`] builds [`Sah`](BuildQuality::Sah) for it.
    Spatial,
}

impl BuildQuality {
    pub const ALL: [BuildQuality; 3] =
        [BuildQuality::Fast, BuildQuality::Sah, BuildQuality::Spatial];

    /// `fast`, `sah` or `spatial`: the name the command line and the tools use.
    pub fn name(self) -> &'static str {
        match self {
            BuildQuality::Fast => "fast",
            BuildQuality::Sah => "sah",
            BuildQuality::Spatial => "spatial",
        }
    }

    /// The quality named `name` (as [`BuildQuality::name`] writes it).
    pub fn from_name(name: &str) -> Option<BuildQuality> {
        BuildQuality::ALL.into_iter().find(|q| q.name() == name)
    }
}

/// Bins per axis of the SAH build: Embree's count (`NUM_OBJECT_BINS` of its SAH
/// builder). Against 16, Sponza's tree costs its camera rays 15% fewer node visits and
/// 4% fewer triangle tests (`glint bench --stats`), for the same build instructions
/// (callgrind) and 1-2% more build time: only nodes of 260 items or more use over 16
/// (`Binning::new`).
pub const BINS: usize = 32;

/// Bins per axis of [`BuildQuality::Fast`].
const FAST_BINS: usize = 8;

/// Slots a spatial split tree may have per triangle: the memory bound of the references
/// that spatial splits add.
pub const SPATIAL_BUDGET: f32 = 1.5;

impl Bvh {
    /// Builds the hierarchy over `bounds`, one box per item, by binned SAH. Items whose
    /// bounds are not finite (a NaN vertex) are left out of the tree: no ray can hit them.
    pub fn build(bounds: &[Aabb]) -> Bvh {
        Bvh::build_with(bounds, BuildQuality::Sah)
    }

    /// [`Bvh::build`] at the given quality ([`BuildQuality::Spatial`] needs triangles
    /// and builds [`BuildQuality::Sah`] here).
    pub fn build_with(bounds: &[Aabb], quality: BuildQuality) -> Bvh {
        let mut items = Vec::with_capacity(bounds.len());
        items.extend(bounds.iter().enumerate().filter_map(|(i, b)| Prim::new(b, i as u32)));
        sah_build(&mut items, quality, Costs::ITEMS)
    }

    /// The hierarchy over triangles. With [`BuildQuality::Spatial`], [`Bvh::order`] may
    /// name a triangle more than once (in different leaves, each leaf's box holding the
    /// part of the triangle that lies in it); every triangle with finite vertices is named
    /// at least once. Triangles with a non-finite vertex are left out. Leaves are priced
    /// by the packet, as the wide traversal tests them ([`Costs::PACKETS`]).
    pub fn build_triangles(tris: &[[Vec3; 3]], quality: BuildQuality) -> Bvh {
        triangle_tree(tris, quality, tris.len()).0
    }

    /// [`Bvh::build_triangles`], and the triangles in slot order (`tris[order[k]]` at slot
    /// `k`, as a mesh keeps them), written where the build kept its items (`build/slots.rs`
    /// says why).
    pub fn build_triangles_in_slots(
        tris: &[[Vec3; 3]],
        quality: BuildQuality,
    ) -> (Bvh, Vec<[Vec3; 3]>) {
        let (bvh, items) = triangle_tree(tris, quality, slots::item_capacity(tris.len()));
        let slots = slots::in_slot_order(items, &bvh.order, tris);
        (bvh, slots)
    }

    /// The SAH cost of the tree, in units of one item test for a ray that hits the root
    /// box: traversal steps and item tests weighted by the chance (surface area ratio) of
    /// reaching each node, items priced one by one ([`Costs::ITEMS`]), for comparing
    /// trees.
    pub fn sah_cost(&self) -> f32 {
        let Some(root) = self.nodes.first() else { return 0.0 };
        let root_area = half_area(&root.bounds());
        if root_area <= 0.0 {
            return 0.0;
        }
        let mut cost = 0.0f64;
        let mut todo = vec![0usize];
        while let Some(i) = todo.pop() {
            let n = &self.nodes[i];
            let a = f64::from(half_area(&n.bounds()));
            if n.count() > 0 {
                cost += a * f64::from(n.count());
            } else {
                cost += a * f64::from(TRAVERSAL_COST);
                todo.push(n.first() as usize);
                todo.push(n.first() as usize + 1);
            }
        }
        (cost / f64::from(root_area)) as f32
    }
}

fn sah_build(items: &mut [Prim], quality: BuildQuality, costs: Costs) -> Bvh {
    match quality {
        BuildQuality::Fast => sah::build::<FAST_BINS>(items, costs),
        BuildQuality::Sah | BuildQuality::Spatial => sah::build::<BINS>(items, costs),
    }
}

/// [`Bvh::build_triangles`]'s tree, and the block of its items (their contents dead), of
/// `capacity` items (at least `tris.len()`); empty for a spatial split tree, whose
/// references grow as it splits them.
fn triangle_tree(tris: &[[Vec3; 3]], quality: BuildQuality, capacity: usize) -> (Bvh, Vec<Prim>) {
    if quality == BuildQuality::Spatial {
        return (sbvh::build(tris, SPATIAL_BUDGET, Costs::PACKETS), Vec::new());
    }
    // One pass from vertices to items, without a vector of boxes between.
    let prim = |i: usize, t: &[Vec3; 3]| {
        let b = Aabb { min: t[0], max: t[0] }.grow(t[1]).grow(t[2]);
        t.iter().all(|v| v.is_finite()).then(|| Prim::new(&b, i as u32)).flatten()
    };
    // A mesh asks for room for its slot-ordered triangles, which are written here after
    // the build; the build never touches the part beyond the items.
    debug_assert!(capacity >= tris.len());
    let mut all = Vec::with_capacity(capacity);
    if parallel(tris.len()) {
        // Straight into the vector on every thread, a NaN box marking the triangles left
        // out, which are then dropped: the same items, in the same order, as the
        // sequential pass.
        use rayon::prelude::*;
        let left_out = Prim { lo: Vec4::NAN, hi: Vec4::NAN };
        tris.par_iter()
            .enumerate()
            .map(|(i, t)| prim(i, t).unwrap_or(left_out))
            .collect_into_vec(&mut all);
        if all.par_iter().any(|p| p.lo.x.is_nan()) {
            all.retain(|p| !p.lo.x.is_nan());
        }
    } else {
        // Sized up front: a filtered iterator promises no length, and the vector would
        // grow by copying (a tenth of a build's instructions).
        all.extend(tris.iter().enumerate().filter_map(|(i, t)| prim(i, t)));
    }
    let bvh = sah_build(&mut all, quality, Costs::PACKETS);
    (bvh, all)
}

/// Each triangle's box; a triangle with a non-finite vertex gets a NaN box, which the
/// build leaves out (`min`/`max` would silently drop the NaN).
pub fn triangle_bounds(tris: &[[Vec3; 3]]) -> Vec<Aabb> {
    tris.iter()
        .map(|t| {
            if t.iter().all(|v| v.is_finite()) {
                Aabb { min: t[0], max: t[0] }.grow(t[1]).grow(t[2])
            } else {
                Aabb { min: Vec3::NAN, max: Vec3::NAN }
            }
        })
        .collect()
}

/// One item of the build: its box, with its index kept bit for bit in the fourth lane of
/// the lower corner (32 bytes, two aligned loads, like a node). The upper corner's fourth
/// lane is always `0.0` ([`Prim::raw`] makes every item the build keeps).
#[derive(Clone, Copy, Debug)]
struct Prim {
    lo: Vec4,
    hi: Vec4,
}

impl Prim {
    /// `None` for a box that is not finite or is inverted. `+ 0.0` turns `-0.0` into `0.0`,
    /// so that min and max give the same bits in any order of reduction.
    fn new(b: &Aabb, index: u32) -> Option<Prim> {
        let ok = b.min.is_finite() && b.max.is_finite() && b.min.cmple(b.max).all();
        ok.then(|| Prim::raw(Aabb { min: b.min + 0.0, max: b.max + 0.0 }, index))
    }

    fn raw(b: Aabb, index: u32) -> Prim {
        Prim { lo: b.min.extend(f32::from_bits(index)), hi: b.max.extend(0.0) }
    }

    /// The box, its fourth lanes `0.0`: the index's bits read as a float are a
    /// denormal, and one denormal lane makes every SIMD operation on the vector take a
    /// microcode assist on Intel CPUs (a whole build ran at a third of its speed). The
    /// upper corner's is `0.0` already.
    #[inline(always)]
    fn bounds(&self) -> Aabb {
        Aabb { min: xyz(self.lo), max: Vec3::from_vec4(self.hi) }
    }

    #[inline(always)]
    fn index(&self) -> u32 {
        self.lo.w.to_bits()
    }

    /// Twice the centroid (the factor does not matter for binning and saves a multiply).
    #[inline(always)]
    fn centroid2(&self) -> Vec3 {
        xyz(self.lo) + Vec3::from_vec4(self.hi)
    }
}

/// The first three lanes, the fourth set to 0.
#[inline(always)]
fn xyz(v: Vec4) -> Vec3 {
    Vec3::from_vec4(Vec4::select(glam::BVec4A::new(true, true, true, false), v, Vec4::ZERO))
}

/// Half the surface area: the SAH only compares areas, so the factor 2 is left out.
#[inline]
fn half_area(b: &Aabb) -> f32 {
    let e = (b.max - b.min).max(Vec3::ZERO);
    e.x * e.y + e.y * e.z + e.z * e.x
}

fn is_empty(b: &Aabb) -> bool {
    !b.min.cmple(b.max).all()
}

fn intersection(a: &Aabb, b: &Aabb) -> Aabb {
    Aabb { min: a.min.max(b.min), max: a.max.min(b.max) }
}

/// Bounds and centroid bounds of items, in parallel for many.
fn bounds_of(items: &[Prim]) -> (Aabb, Aabb) {
    use rayon::prelude::*;
    let one = |c: &[Prim]| {
        c.iter().fold((Aabb::EMPTY, Aabb::EMPTY), |(b, cb), p| {
            (b.union(p.bounds()), cb.grow(p.centroid2()))
        })
    };
    if !parallel(items.len()) {
        return one(items);
    }
    items
        .par_chunks(CHUNK)
        .map(one)
        .reduce(|| (Aabb::EMPTY, Aabb::EMPTY), |a, b| (a.0.union(b.0), a.1.union(b.1)))
}

/// Centroid binning along the three axes: which bin a centroid falls in.
#[derive(Clone, Copy, Debug)]
struct Binning {
    lo: Vec3,
    /// Bins per unit length (of doubled centroids); 0 along an axis of no extent.
    scale: Vec3,
    /// Bins in use, at most the `N` of the build: fewer for small nodes, whose splits
    /// more bins would hardly improve while the sweep over them is most of their cost
    /// (Embree's rule, `4 + count / 20`).
    n: usize,
}

impl Binning {
    fn new<const N: usize>(cb: &Aabb, count: usize) -> Binning {
        let n = N.min(4 + count / 20);
        let extent = cb.max - cb.min;
        // Slightly fewer than n per extent, so the largest centroid lands in bin n - 1
        // (the clamp below catches what rounding still pushes out).
        let scale = Vec3::select(
            extent.cmpgt(Vec3::ZERO),
            Vec3::splat(n as f32 * (1.0 - 1e-6)) / extent,
            Vec3::ZERO,
        );
        Binning { lo: cb.min, scale, n }
    }

    /// Where a centroid lies along each axis, in bins: `0..=n - 1`, the bin being the
    /// whole part. Binning and partitioning both go through it, so an item always goes
    /// where it was counted.
    #[inline(always)]
    fn position(&self, c: Vec3) -> Vec3 {
        ((c - self.lo) * self.scale).clamp(Vec3::ZERO, Vec3::splat((self.n - 1) as f32))
    }

    /// The bin along each axis. Clamped in `f32` (by [`Binning::position`]) and then
    /// converted without Rust's saturating checks, which cost more than the rest.
    #[inline(always)]
    fn bins(&self, c: Vec3) -> [usize; 3] {
        // SAFETY: finite (items and bins are finite) and within 0..N after the clamp.
        self.position(c).to_array().map(|x| unsafe { x.to_int_unchecked::<u32>() } as usize)
    }
}

/// Boxes and counts per bin along each axis.
#[derive(Clone, Copy, Debug)]
struct Bins<const N: usize> {
    bounds: [[Aabb; N]; 3],
    counts: [[u32; N]; 3],
}

impl<const N: usize> Bins<N> {
    #[inline(always)]
    fn empty() -> Self {
        Bins { bounds: [[Aabb::EMPTY; N]; 3], counts: [[0; N]; 3] }
    }

    #[inline(always)]
    fn add(&mut self, items: &[Prim], binning: &Binning) {
        const { assert!(N.is_power_of_two(), "bin counts are powers of two") };
        for p in items {
            let b = p.bounds();
            let k = binning.bins(p.centroid2());
            for (axis, &k) in k.iter().enumerate() {
                // `k < binning.n <= N` already; the mask says so to the compiler, which
                // then drops the bounds checks of the hottest loop of the build.
                let k = k & (N - 1);
                self.bounds[axis][k] = self.bounds[axis][k].union(b);
                self.counts[axis][k] += 1;
            }
        }
    }

    fn merge(mut self, other: &Self) -> Self {
        for axis in 0..3 {
            for k in 0..N {
                // (Bins past the binning's `n` are empty on both sides.)
                self.bounds[axis][k] = self.bounds[axis][k].union(other.bounds[axis][k]);
                self.counts[axis][k] += other.counts[axis][k];
            }
        }
        self
    }

    /// The bins of `items`, in parallel chunks for many. Always inlined: the bins are
    /// up to 1.6 KiB, and returning them from a call copied them (a memcpy per node was
    /// a tenth of a build's instructions).
    #[inline(always)]
    fn of(items: &[Prim], binning: &Binning) -> Self {
        use rayon::prelude::*;
        if !parallel(items.len()) {
            let mut bins = Self::empty();
            bins.add(items, binning);
            return bins;
        }
        items
            .par_chunks(CHUNK)
            .map(|c| {
                let mut bins = Self::empty();
                bins.add(c, binning);
                bins
            })
            .reduce(Self::empty, |a, b| a.merge(&b))
    }

    /// The cheapest split "bins `< bin` left" over the three axes, with its cost
    /// `sum(costs.items(count) * half_area)` of the two sides; `None` when every axis has all items
    /// in one bin. Ties go to the first axis and plane, so the choice is deterministic.
    fn best(&self, binning: &Binning, costs: Costs) -> Option<ObjectSplit> {
        // (cost, axis, bin); the boxes of the winner are gathered at the end.
        let mut best: Option<(f32, usize, usize)> = None;
        let n_bins = binning.n;
        for axis in 0..3 {
            if binning.scale[axis] == 0.0 {
                continue;
            }
            // Slices of the bins in use, so that the sweeps need no bounds checks.
            let (bounds, counts) = (&self.bounds[axis][..n_bins], &self.counts[axis][..n_bins]);
            let total: u32 = counts.iter().sum();
            let mut right_cost = [0.0f32; N];
            let right_cost = &mut right_cost[..n_bins];
            let (mut acc, mut n) = (Aabb::EMPTY, 0u32);
            for k in (1..n_bins).rev() {
                acc = acc.union(bounds[k]);
                n += counts[k];
                right_cost[k] = half_area(&acc) * costs.items(n);
            }
            let (mut acc, mut n) = (Aabb::EMPTY, 0u32);
            for k in 1..n_bins {
                acc = acc.union(bounds[k - 1]);
                n += counts[k - 1];
                let cost = half_area(&acc) * costs.items(n) + right_cost[k];
                if n > 0 && n < total && best.is_none_or(|b| cost < b.0) {
                    best = Some((cost, axis, k));
                }
            }
        }
        let (cost, axis, bin) = best?;
        let side = |range: std::ops::Range<usize>| {
            range.fold((Aabb::EMPTY, 0), |(b, n), k| {
                (b.union(self.bounds[axis][k]), n + self.counts[axis][k])
            })
        };
        Some(ObjectSplit { axis, bin, cost, left: side(0..bin), right: side(bin..n_bins) })
    }
}

/// The best object split of `items` under `binning`, binned with an array no larger than
/// the bins in use. Small nodes, the great majority, use 4, 8 or 16 bins (`4 + count / 20`),
/// and filling, moving and sweeping the unused bins of an `N = 16` array was a third of
/// the build's time (callgrind, bunny). Only the first `binning.n` bins ever hold items,
/// so the split, and the tree, are the same as with the full array.
fn best_split<const N: usize>(
    items: &[Prim],
    binning: &Binning,
    costs: Costs,
) -> Option<ObjectSplit> {
    match binning.n {
        n if n <= 4 => best_split_in::<4>(items, binning, costs),
        n if n <= 8 => best_split_in::<8>(items, binning, costs),
        n if n <= 16 => best_split_in::<16>(items, binning, costs),
        _ => best_split_in::<N>(items, binning, costs),
    }
}

/// [`best_split`] with `M` bins, filled where they lie: a node's bins are never moved
/// or returned (each move was a memcpy of up to 1.6 KiB, per node).
#[inline(always)]
fn best_split_in<const M: usize>(
    items: &[Prim],
    binning: &Binning,
    costs: Costs,
) -> Option<ObjectSplit> {
    if parallel(items.len()) {
        return Bins::<M>::of(items, binning).best(binning, costs);
    }
    let mut bins = Bins::<M>::empty();
    bins.add(items, binning);
    bins.best(binning, costs)
}

/// A split of the items by centroid bin.
#[derive(Clone, Copy, Debug)]
struct ObjectSplit {
    axis: usize,
    /// Items in bins `< bin` go left.
    bin: usize,
    /// `sum(costs.items(count) * half_area)` of the two sides.
    cost: f32,
    /// Bounds and item counts of the two sides.
    left: (Aabb, u32),
    right: (Aabb, u32),
}

/// Moves the items left of `split` to the front; returns how many there are and the
/// centroid bounds of the two sides.
fn partition(items: &mut [Prim], binning: &Binning, split: &ObjectSplit) -> (usize, Aabb, Aabb) {
    match split.axis {
        0 => partition_along::<0>(items, binning, split.bin),
        1 => partition_along::<1>(items, binning, split.bin),
        _ => partition_along::<2>(items, binning, split.bin),
    }
}

/// [`partition`] along axis `AXIS`, the items of bins `< bin` to the front. One loop per
/// axis, so that the axis is a constant lane, not an index through the stack: with the
/// other changes below, 65 instructions an item became 43 (callgrind, `glint bench` of a
/// 1.1M-triangle mesh, one thread), a third of the build's.
///
/// Branchless: which side an item goes is a coin toss at the top of the tree, and
/// mispredicted branches cost more than writing every item.
fn partition_along<const AXIS: usize>(
    items: &mut [Prim],
    binning: &Binning,
    bin: usize,
) -> (usize, Aabb, Aabb) {
    // An item goes left where its bin, the whole part of its position `f >= 0`, is below
    // `bin`: exactly where `f < bin`, that is where `bin - f > 0` (a difference of floats
    // is zero only between equals).
    let plane = Vec3::splat(bin as f32);
    let inf = Vec3::INFINITY;
    let mut left = 0;
    let (mut lc, mut rc) = (Aabb::EMPTY, Aabb::EMPTY);
    for k in 0..items.len() {
        let item = items[k];
        let c = item.centroid2();
        let ahead = plane - binning.position(c);
        let ahead = match AXIS {
            0 => ahead.xxx(),
            1 => ahead.yyy(),
            _ => ahead.zzz(),
        };
        let goes_left = ahead.cmpgt(Vec3::ZERO);
        // +inf for the side the item does not go to, 0 for its own: `c + off` and
        // `c - off` are `c` itself on its side (a centroid is finite; `-0 + 0` is `+0`,
        // which neither a comparison nor the binning tells from `-0`) and out of reach on
        // the other, two adds where selects took three logic operations each.
        let (off_left, off_right) =
            (Vec3::select(goes_left, Vec3::ZERO, inf), Vec3::select(goes_left, inf, Vec3::ZERO));
        lc.min = lc.min.min(c + off_left);
        lc.max = lc.max.max(c - off_left);
        rc.min = rc.min.min(c + off_right);
        rc.max = rc.max.max(c - off_right);
        // The first right item (or the item itself) takes its place; `item` is in
        // registers, so the swap reads one item, not two.
        items[k] = items[left];
        items[left] = item;
        left += (goes_left.bitmask() & 1) as usize;
    }
    (left, lc, rc)
}

/// Adds `nodes` (a subtree built into a vector of its own, child indices relative to
/// it) to `out`, and returns the offset the relocated indices were shifted by. Leaves'
/// slots are shifted by `slot_offset`.
fn append_relocated(out: &mut Vec<Node>, nodes: &[Node], slot_offset: u32) -> u32 {
    let offset = out.len() as u32;
    out.extend(nodes.iter().map(|n| relocate(n, offset, slot_offset)));
    offset
}

fn relocate(n: &Node, node_offset: u32, slot_offset: u32) -> Node {
    if n.count() > 0 {
        Node::new(n.bounds(), n.first() + slot_offset, n.count())
    } else {
        Node::new(n.bounds(), n.first() + node_offset, 0)
    }
}

#[cfg(test)]
mod tests;
