//! The binned SAH builder (Wald 2007, "On fast Construction of SAH-based Bounding Volume
//! Hierarchies"), parallel over rayon: at every node the centroids are dropped into `N`
//! bins along each axis in one pass, and the split plane of least SAH cost is taken, or
//! a leaf where splitting would not pay.
//!
//! The items themselves (box and index, 32 bytes) are partitioned in place, so binning
//! a node reads consecutive memory, and a node's slots are its range of the array: the
//! item order is the slot order once the build is done. Big nodes bin in parallel chunks
//! and build their children as two rayon tasks.

use super::{
    Binning, Bvh, Costs, MAX_DEPTH, MAX_LEAF, Node, Prim, append_relocated, best_split, bounds_of,
    half_area, parallel, partition, relocate,
};
use crate::math::Aabb;

/// The tree over `items` (their indices name the input boxes), leaves priced by `costs`.
pub(super) fn build<const N: usize>(items: &mut [Prim], costs: Costs) -> Bvh {
    if items.is_empty() {
        return Bvh::default();
    }
    let (b, cb) = bounds_of(items);
    let mut nodes = Vec::with_capacity(node_capacity(items.len()));
    nodes.extend([Node::default(); 2]);
    let root = node::<N>(items, 0, b, cb, 0, costs, &mut nodes);
    nodes[0] = root;
    let order = items.iter().map(Prim::index).collect();
    Bvh { nodes, order }
}

/// Room for the nodes of a tree over `count` items: about one node per item for SAH
/// trees (leaves of two on average, each with its sibling); more grow the vector, which
/// copies it.
fn node_capacity(count: usize) -> usize {
    count + count / 4 + 2
}

/// Builds the subtree over `items` (slots `first..`, box `bounds`, centroid box `cb`) and
/// returns its root; its descendants are appended to `out`, children in pairs.
fn node<const N: usize>(
    items: &mut [Prim],
    first: u32,
    bounds: Aabb,
    cb: Aabb,
    depth: usize,
    costs: Costs,
    out: &mut Vec<Node>,
) -> Node {
    let count = items.len();
    let leaf = Node::new(bounds, first, count as u32);
    if count == 1 || depth >= MAX_DEPTH || costs.always_leaf(count) {
        return leaf;
    }
    let area = half_area(&bounds);
    let binning = Binning::new::<N>(&cb, count);
    let split = best_split::<N>(items, &binning, costs);
    if costs.leaf(count, split.map(|s| s.cost), area) {
        return leaf;
    }
    // Split by the SAH when it pays, or when the leaf would be too big; in the middle of
    // the range when no plane separates the centroids.
    let (left_count, lb, lcb, rb, rcb) = match split {
        Some(s) if costs.pays(s.cost, count, area) || count > MAX_LEAF as usize => {
            let (n, lcb, rcb) = partition(items, &binning, &s);
            (n, s.left.0, lcb, s.right.0, rcb)
        }
        _ => {
            let mid = count / 2;
            let (l, r) = items.split_at(mid);
            let ((lb, lcb), (rb, rcb)) = (bounds_of(l), bounds_of(r));
            (mid, lb, lcb, rb, rcb)
        }
    };
    let (l_items, r_items) = items.split_at_mut(left_count);
    let right_first = first + left_count as u32;
    let pair = out.len() as u32;
    if parallel(count) {
        // The left side goes on into `out`, where the sequential build would write it;
        // the right side into a vector of its own, appended after the left one: the same
        // layout whichever thread built which side, and only the right side copied (with
        // a vector per side, every level of tasks copied the whole tree below it, and
        // faulted in fresh pages for it).
        out.extend([Node::default(); 2]);
        let (l, (r, rnodes)) = rayon::join(
            || node::<N>(l_items, first, lb, lcb, depth + 1, costs, out),
            || {
                let mut v = Vec::with_capacity(node_capacity(r_items.len()));
                (node::<N>(r_items, right_first, rb, rcb, depth + 1, costs, &mut v), v)
            },
        );
        let ro = append_relocated(out, &rnodes, 0);
        out[pair as usize] = l;
        out[pair as usize + 1] = relocate(&r, ro, 0);
    } else {
        out.extend([Node::default(); 2]);
        out[pair as usize] = node::<N>(l_items, first, lb, lcb, depth + 1, costs, out);
        out[pair as usize + 1] = node::<N>(r_items, right_first, rb, rcb, depth + 1, costs, out);
    }
    Node::new(bounds, pair, 0)
}
