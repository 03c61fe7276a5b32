//! The spatial split builder (SBVH; Stich, Friedrich and Dietrich 2009). At every node the
//! best binned object split is found as in [`super::sah`]; where its two boxes overlap by
//! more than a small fraction of the root's area, spatial splits are tried too: the
//! node's box is cut into `SLABS` slabs along each axis, every reference (a triangle, or
//! the part of one, with a box) is chopped at the slab planes, and the plane of least SAH
//! cost counts a straddling reference on both sides. A spatial split that wins cuts its
//! straddling references in two, unless putting one wholly on one side is cheaper
//! ("reference unsplitting").
//!
//! References are added only within a budget (`budget * triangles` in all), handed down
//! to the children in proportion to their references: memory stays bounded, and the tree
//! does not depend on which thread ran out of budget first.
//!
//! A cut reference's box is the box of the triangle's part on its side of the plane,
//! intersected with the reference's box; the edge crossings are computed in `f32` and the
//! box widened by their rounding error, so a box never misses a point of its part.

use super::{
    Binning, Bvh, Costs, MAX_DEPTH, MAX_LEAF, Node, Prim, append_relocated, best_split, half_area,
    intersection, is_empty, partition, relocate,
};
use crate::math::{Aabb, Vec3};

/// Spatial splits are tried only where the object split's boxes overlap by more than
/// this fraction of the root's area (the paper's alpha): elsewhere they rarely win, and
/// trying them costs most of the build time.
const MIN_OVERLAP: f32 = 1e-5;

/// Bins per axis of this build's object splits, and slabs per axis of its spatial
/// splits. Not the SAH build's 32 ([`BINS`](super::BINS)): with 32 object bins, Sponza's
/// spatial tree cost its camera rays 10% more triangle tests and its shadow rays 19%
/// more (`glint bench --stats`), and took longer to build.
const SLABS: usize = 16;

/// What every node of the build reads.
struct Ctx<'a> {
    tris: &'a [[Vec3; 3]],
    /// `MIN_OVERLAP` times the root's half area.
    min_overlap: f32,
    costs: Costs,
}

/// What a subtree built into vectors of its own hands back.
struct Subtree {
    root: Node,
    nodes: Vec<Node>,
    order: Vec<u32>,
}

pub(super) fn build(tris: &[[Vec3; 3]], budget: f32, costs: Costs) -> Bvh {
    let bounds = super::triangle_bounds(tris);
    let refs: Vec<Prim> =
        bounds.iter().enumerate().filter_map(|(i, b)| Prim::new(b, i as u32)).collect();
    if refs.is_empty() {
        return Bvh::default();
    }
    let (b, cb) = super::bounds_of(&refs);
    let ctx = Ctx { tris, min_overlap: MIN_OVERLAP * half_area(&b), costs };
    let extra = ((budget.max(1.0) - 1.0) * refs.len() as f32) as usize;
    let mut nodes = Vec::with_capacity(2 * refs.len());
    nodes.extend([Node::default(); 2]);
    let mut order = Vec::with_capacity(refs.len() + extra);
    let root = node(&ctx, refs, b, cb, extra, 0, &mut nodes, &mut order);
    nodes[0] = root;
    nodes.shrink_to_fit();
    order.shrink_to_fit();
    Bvh { nodes, order }
}

/// Builds the subtree over `refs` (box `bounds`, centroid box `cb`, at most `budget` more
/// references in all) and returns its root; nodes are appended to `out` in pairs, leaf
/// slots to `order`.
#[allow(clippy::too_many_arguments)]
fn node(
    ctx: &Ctx,
    mut refs: Vec<Prim>,
    bounds: Aabb,
    cb: Aabb,
    budget: usize,
    depth: usize,
    out: &mut Vec<Node>,
    order: &mut Vec<u32>,
) -> Node {
    let count = refs.len();
    let leaf = |order: &mut Vec<u32>, refs: &[Prim]| {
        let first = order.len() as u32;
        order.extend(refs.iter().map(Prim::index));
        Node::new(bounds, first, refs.len() as u32)
    };
    if count == 1 || depth >= MAX_DEPTH || ctx.costs.always_leaf(count) {
        return leaf(order, &refs);
    }
    let area = half_area(&bounds);
    let binning = Binning::new::<SLABS>(&cb, count);
    let object = best_split::<SLABS>(&refs, &binning, ctx.costs);
    let overlap = object.map_or(f32::INFINITY, |s| {
        let o = intersection(&s.left.0, &s.right.0);
        if is_empty(&o) { 0.0 } else { half_area(&o) }
    });
    let spatial = if budget > 0 && overlap > ctx.min_overlap {
        best_spatial(ctx, &refs, &bounds)
    } else {
        None
    };
    let best_cost = match (object, spatial) {
        (Some(o), Some(s)) => Some(o.cost.min(s.cost)),
        (o, s) => o.map(|o| o.cost).or(s.map(|s| s.cost)),
    };
    if ctx.costs.leaf(count, best_cost, area) {
        return leaf(order, &refs);
    }
    let pays = |cost: f32| ctx.costs.pays(cost, count, area);
    let mut sides = None;
    if let Some(s) = spatial
        && object.is_none_or(|o| s.cost < o.cost)
        && (pays(s.cost) || count > MAX_LEAF as usize)
    {
        sides = split_spatially(ctx, &refs, &s, budget);
    }
    let (left, right, used) = match sides {
        Some((l, r)) => {
            let used = l.len() + r.len() - count;
            (l, r, used)
        }
        None => {
            let n = match object {
                Some(o) if pays(o.cost) || count > MAX_LEAF as usize => {
                    partition(&mut refs, &binning, &o).0
                }
                // No plane separates the centroids: split in the middle.
                _ => count / 2,
            };
            let right = refs.split_off(n);
            (refs, right, 0)
        }
    };
    let (lb, lcb) = super::bounds_of(&left);
    let (rb, rcb) = super::bounds_of(&right);
    // The budget left over, shared in proportion to the references on each side.
    let rest = budget - used;
    let l_budget = (rest as u64 * left.len() as u64 / (left.len() + right.len()) as u64) as usize;
    let r_budget = rest - l_budget;
    let pair = out.len() as u32;
    out.extend([Node::default(); 2]);
    if super::parallel(count) {
        let sub = |refs: Vec<Prim>, b: Aabb, cb: Aabb, budget: usize| {
            let (mut nodes, mut order) = (Vec::new(), Vec::new());
            let root = node(ctx, refs, b, cb, budget, depth + 1, &mut nodes, &mut order);
            Subtree { root, nodes, order }
        };
        let (l, r) = rayon::join(|| sub(left, lb, lcb, l_budget), || sub(right, rb, rcb, r_budget));
        for (k, s) in [l, r].into_iter().enumerate() {
            let slot_offset = order.len() as u32;
            order.extend_from_slice(&s.order);
            let node_offset = append_relocated(out, &s.nodes, slot_offset);
            out[pair as usize + k] = relocate(&s.root, node_offset, slot_offset);
        }
    } else {
        out[pair as usize] = node(ctx, left, lb, lcb, l_budget, depth + 1, out, order);
        out[pair as usize + 1] = node(ctx, right, rb, rcb, r_budget, depth + 1, out, order);
    }
    Node::new(bounds, pair, 0)
}

/// The best spatial split of a node.
#[derive(Clone, Copy, Debug)]
struct SpatialSplit {
    axis: usize,
    /// The plane's position.
    plane: f32,
    /// `sum(count * half_area)` of the two sides, a straddling reference counted on both.
    cost: f32,
    /// Bounds and reference counts of the two sides, as the binning estimated them.
    left: (Aabb, u32),
    right: (Aabb, u32),
}

/// The position of plane `k` (of `0..=SLABS`) of the slabs of `bounds` along `axis`;
/// binning and splitting both use this one expression, so they cut at the same place.
#[inline]
fn plane(bounds: &Aabb, axis: usize, k: usize) -> f32 {
    let (lo, hi) = (bounds.min[axis], bounds.max[axis]);
    if k == SLABS { hi } else { lo + (hi - lo) * (k as f32 / SLABS as f32) }
}

/// The slab of `bounds` along `axis` that coordinate `x` lies in.
#[inline]
fn slab(bounds: &Aabb, axis: usize, x: f32) -> usize {
    let (lo, hi) = (bounds.min[axis], bounds.max[axis]);
    let k = ((x - lo) / (hi - lo) * SLABS as f32) as usize;
    let mut k = k.min(SLABS - 1);
    // The division can land a coordinate one slab off its planes; the planes decide.
    while k > 0 && x < plane(bounds, axis, k) {
        k -= 1;
    }
    while k + 1 < SLABS && x >= plane(bounds, axis, k + 1) {
        k += 1;
    }
    k
}

fn best_spatial(ctx: &Ctx, refs: &[Prim], bounds: &Aabb) -> Option<SpatialSplit> {
    let mut best: Option<SpatialSplit> = None;
    for axis in 0..3 {
        if bounds.max[axis] <= bounds.min[axis] {
            continue;
        }
        let mut boxes = [Aabb::EMPTY; SLABS];
        let (mut enter, mut exit) = ([0u32; SLABS], [0u32; SLABS]);
        for r in refs {
            let b = r.bounds();
            let (first, last) = (slab(bounds, axis, b.min[axis]), slab(bounds, axis, b.max[axis]));
            enter[first] += 1;
            exit[last] += 1;
            let tri = &ctx.tris[r.index() as usize];
            let mut rest = b;
            for (k, slab_box) in boxes.iter_mut().enumerate().take(last).skip(first) {
                let (l, rr) = cut(tri, &rest, axis, plane(bounds, axis, k + 1));
                *slab_box = slab_box.union(l);
                rest = rr;
            }
            boxes[last] = boxes[last].union(rest);
        }
        // Sweep: references entering at or left of a slab are on the left of the plane
        // after it; those leaving at or right of a slab, on its right.
        let mut right = [(Aabb::EMPTY, 0u32); SLABS];
        let (mut acc, mut n) = (Aabb::EMPTY, 0u32);
        for k in (1..SLABS).rev() {
            acc = acc.union(boxes[k]);
            n += exit[k];
            right[k] = (acc, n);
        }
        let (mut acc, mut n) = (Aabb::EMPTY, 0u32);
        for k in 1..SLABS {
            acc = acc.union(boxes[k - 1]);
            n += enter[k - 1];
            let (rb, rn) = right[k];
            if n == 0 || rn == 0 {
                continue;
            }
            let cost = half_area(&acc) * ctx.costs.items(n) + half_area(&rb) * ctx.costs.items(rn);
            if best.as_ref().is_none_or(|b| cost < b.cost) {
                let plane = plane(bounds, axis, k);
                best = Some(SpatialSplit { axis, plane, cost, left: (acc, n), right: (rb, rn) });
            }
        }
    }
    best
}

/// The references of each side of a spatial split, or `None` when a side would be empty
/// or the references added would exceed `budget`.
fn split_spatially(
    ctx: &Ctx,
    refs: &[Prim],
    s: &SpatialSplit,
    budget: usize,
) -> Option<(Vec<Prim>, Vec<Prim>)> {
    let (axis, p) = (s.axis, s.plane);
    let (mut left, mut right) = (Vec::with_capacity(refs.len()), Vec::with_capacity(refs.len()));
    let ((lb, ln), (rb, rn)) = (s.left, s.right);
    let (la, ra) = (half_area(&lb), half_area(&rb));
    for r in refs {
        let b = r.bounds();
        if b.max[axis] <= p {
            left.push(*r);
        } else if b.min[axis] >= p {
            right.push(*r);
        } else {
            // Unsplitting: the whole reference on one side when that costs less than
            // having it on both.
            let both = la * ln as f32 + ra * rn as f32;
            let all_left = half_area(&lb.union(b)) * ln as f32 + ra * rn.saturating_sub(1) as f32;
            let all_right = la * ln.saturating_sub(1) as f32 + half_area(&rb.union(b)) * rn as f32;
            let (l, rr) = cut(&ctx.tris[r.index() as usize], &b, axis, p);
            if all_left < both.min(all_right) || is_empty(&rr) {
                left.push(*r);
            } else if all_right < both || is_empty(&l) {
                right.push(*r);
            } else {
                left.push(Prim::raw(l, r.index()));
                right.push(Prim::raw(rr, r.index()));
            }
        }
    }
    let added = (left.len() + right.len()).checked_sub(refs.len())?;
    (!left.is_empty() && !right.is_empty() && added <= budget).then_some((left, right))
}

/// The boxes of the parts of triangle `tri` below and above the plane `x[axis] = p`,
/// each intersected with `within` (the box of the reference being cut). Either may be
/// empty.
fn cut(tri: &[Vec3; 3], within: &Aabb, axis: usize, p: f32) -> (Aabb, Aabb) {
    // Lane `axis` replaced by selects, not by a store into the vector: a lane store then
    // a vector load stalls on store forwarding, and this runs for every slab a
    // reference crosses.
    let on_axis = glam::BVec3A::new(axis == 0, axis == 1, axis == 2);
    let plane = Vec3::splat(p);
    let (mut l, mut r) = (Aabb::EMPTY, Aabb::EMPTY);
    for i in 0..3 {
        let (v0, v1) = (tri[i], tri[(i + 1) % 3]);
        let (a0, a1) = (v0[axis], v1[axis]);
        if a0 <= p {
            l = l.grow(v0);
        }
        if a0 >= p {
            r = r.grow(v0);
        }
        if (a0 < p && a1 > p) || (a0 > p && a1 < p) {
            let t = (p - a0) / (a1 - a0);
            let x = Vec3::select(on_axis, plane, v0 + (v1 - v0) * t);
            // A few rounding errors of the larger endpoint in each other coordinate:
            // the true crossing lies within.
            let slack =
                Vec3::select(on_axis, Vec3::ZERO, v0.abs().max(v1.abs()) * (8.0 * f32::EPSILON));
            for q in [x - slack, x + slack] {
                l = l.grow(q);
                r = r.grow(q);
            }
        }
    }
    (intersection(&l, within), intersection(&r, within))
}
