//! Collapsing the binary [`Bvh`] into a [`WideBvh`] of `N`-child nodes, with the triangles
//! of each leaf packed a [`PACKET`] at a time into [`TriPacket`]s.
//!
//! The collapse is the SAH-optimal one of Ylitie, Karras and Laine (2017, "Efficient
//! Incoherent Ray Traversal on GPUs Through Compressed Wide BVHs", section 4.1), by
//! dynamic programming over the binary tree, bottom-up: for every binary node and every
//! `j` in `1..=N`, the least SAH cost of standing for its subtree by `j` wide children.
//! One child is the subtree as a wide leaf (when its triangles fit one) or as a wide
//! node; `j` children are a distribution of them between the node's two binary
//! children. A greedy collapse (open the largest child until `N` are gathered) used 3.7
//! of 8 lanes on average and kept small subtrees as nodes of two or three leaves; the
//! plan fills the lanes where that pays and turns subtrees of up to
//! [`MAX_LEAF_PACKETS`] packets into single leaves.
//!
//! The binary tree stays the reference: the wide tree holds exactly its triangles, each
//! leaf a range of consecutive slots, packed into packets (vertex coordinates as
//! structure-of-arrays, padded with NaN vertices that no ray hits).

use super::bvh::Bvh;
use super::slab;
use super::wide::{
    EMPTY, LEAF, LEAF_PACKETS_SHIFT, MAX_LEAF_PACKETS, MAX_NODES, MAX_PACKETS, MAX_WIDE_DEPTH,
    PACKET, TriPacket, WideBvh, WideNode,
};
use crate::math::{Aabb, Vec3};
use std::sync::atomic::AtomicU64;
use std::sync::atomic::Ordering::Relaxed;

/// The SAH cost of visiting a wide node (one `N`-lane box test), relative to testing one
/// packet of triangles.
const NODE_COST: f32 = 1.0;

/// The SAH cost of testing one packet.
const PACKET_COST: f32 = 1.0;

/// Most binary levels the plan descends: a wide level stands for at most three binary
/// ones at `N = 8`, so a deeper binary tree would be refused by the wide depth limit
/// anyway (the binary build stops at depth 61).
const MAX_PLAN_DEPTH: usize = 3 * MAX_WIDE_DEPTH;

/// Set in [`Choice::roots`]`[0]` when the subtree is best one wide leaf.
const AS_LEAF: u8 = 0x80;

/// Meshes with at least this many slots plan their top subtrees and pack their
/// triangles as parallel tasks (when there is more than one thread); smaller ones are not
/// worth a task.
const PARALLEL_SLOTS: usize = 8192;

/// Binary levels whose two children the plan computes as parallel tasks (up to 32
/// tasks).
const PARALLEL_PLAN_DEPTH: usize = 5;

/// What the plan chose for one binary node.
#[derive(Clone, Copy, Debug)]
struct Choice<const N: usize> {
    /// `roots[j - 1]` for `j` wide children: `k` (`1..j`) to give the left binary child
    /// `k` of them and the right one `j - k`, or 0 for fewer (as for `j - 1`). `roots[0]`
    /// is [`AS_LEAF`] for a wide leaf, or else the `k` of the best `N` children, which
    /// the node's own wide node holds.
    roots: [u8; N],
    /// The subtree's slots, `first..first + count`; `count` is `u32::MAX` where they are
    /// not consecutive (never in a tree of the builds), which keeps the subtree from
    /// becoming one leaf.
    first: u32,
    count: u32,
}

/// Half the surface area: the SAH compares areas only.
fn half_area(b: &Aabb) -> f32 {
    let e = (b.max - b.min).max(Vec3::ZERO);
    e.x * e.y + e.y * e.z + e.z * e.x
}

/// The SAH cost of a wide leaf of `count` triangles and half area `area`.
fn leaf_cost(count: u32, area: f32) -> f32 {
    area * count.div_ceil(PACKET as u32) as f32 * PACKET_COST
}

/// The plan of a collapse: a [`Choice`] per binary node, kept in atomics so that
/// subtrees can be planned on several threads (each node is written once, by the task
/// that plans it, and read after the task has joined; relaxed loads and stores are
/// plain moves).
struct Plan<'a, const N: usize> {
    bvh: &'a Bvh,
    /// `roots`, a byte per `j` (`N <= 8`).
    roots: Vec<AtomicU64>,
    /// `first << 32 | count`.
    span: Vec<AtomicU64>,
    parallel: bool,
}

impl<const N: usize> Plan<'_, N> {
    fn choice(&self, n: u32) -> Choice<N> {
        let (r, s) = (self.roots[n as usize].load(Relaxed), self.span[n as usize].load(Relaxed));
        let roots = std::array::from_fn(|j| (r >> (8 * j)) as u8);
        Choice { roots, first: (s >> 32) as u32, count: s as u32 }
    }

    fn set(&self, n: u32, c: &Choice<N>) {
        let r = c.roots.iter().enumerate().fold(0u64, |r, (j, &b)| r | u64::from(b) << (8 * j));
        self.roots[n as usize].store(r, Relaxed);
        self.span[n as usize].store(u64::from(c.first) << 32 | u64::from(c.count), Relaxed);
    }

    /// Plans the subtree of binary node `n` at binary depth `depth`; returns its costs
    /// for `1..=N` wide children, and its [`Choice`]. `None` for a tree too deep or with
    /// indices out of range.
    fn node(&self, n: u32, depth: usize) -> Option<([f32; N], Choice<N>)> {
        let node = *self.bvh.nodes.get(n as usize)?;
        let area = half_area(&node.bounds());
        if node.count() > 0 {
            // A binary leaf stays one wide leaf (split by `WideBvh::leaf` if too big).
            let c = leaf_cost(node.count(), area);
            let ch = Choice { roots: [AS_LEAF; N], first: node.first(), count: node.count() };
            self.set(n, &ch);
            return Some(([c; N], ch));
        }
        if depth >= MAX_PLAN_DEPTH {
            return None;
        }
        let (l, r) = (node.first(), node.first().checked_add(1)?);
        let ((lc, lch), (rc, rch)) = if self.parallel && depth < PARALLEL_PLAN_DEPTH {
            let (a, b) = rayon::join(|| self.node(l, depth + 1), || self.node(r, depth + 1));
            (a?, b?)
        } else {
            (self.node(l, depth + 1)?, self.node(r, depth + 1)?)
        };
        let count = match (lch.count, rch.count) {
            (a, b)
                if a != u32::MAX
                    && b != u32::MAX
                    && lch.first.checked_add(a) == Some(rch.first) =>
            {
                a.checked_add(b).filter(|&c| c != u32::MAX).unwrap_or(u32::MAX)
            }
            _ => u32::MAX,
        };
        // dist[j - 1]: the best `j` children split between the two sides, `j >= 2`.
        // (`split` starts at 1, so that it is never 0, even where every cost is infinite.)
        let mut dist = [f32::INFINITY; N];
        let mut split = [1u8; N];
        for j in 2..=N {
            dist[j - 1] = lc[0] + rc[j - 2];
            for k in 2..j {
                let c = lc[k - 1] + rc[j - k - 1];
                if c < dist[j - 1] {
                    dist[j - 1] = c;
                    split[j - 1] = k as u8;
                }
            }
        }
        let inner = area * NODE_COST + dist[N - 1];
        let leaf = if count as usize <= MAX_LEAF_PACKETS * PACKET {
            leaf_cost(count, area)
        } else {
            f32::INFINITY
        };
        let mut cost = [0.0f32; N];
        let mut roots = [0u8; N];
        // Ties go to the leaf: fewer nodes for the same cost.
        (cost[0], roots[0]) =
            if leaf <= inner { (leaf, AS_LEAF | split[N - 1]) } else { (inner, split[N - 1]) };
        for j in 2..=N {
            (cost[j - 1], roots[j - 1]) = if dist[j - 1] < cost[j - 2] {
                (dist[j - 1], split[j - 1])
            } else {
                (cost[j - 2], 0)
            };
        }
        let ch = Choice { roots, first: lch.first, count };
        self.set(n, &ch);
        Some((cost, ch))
    }

    /// The binary nodes that stand for the subtree of `n` as `j` wide children, appended
    /// to `out`.
    fn roots(&self, n: u32, j: usize, out: &mut [u32; N], len: &mut usize) {
        let node = &self.bvh.nodes[n as usize];
        if j <= 1 || node.count() > 0 {
            out[*len] = n;
            *len += 1;
            return;
        }
        match self.choice(n).roots[j - 1] as usize {
            0 => self.roots(n, j - 1, out, len),
            k => {
                self.roots(node.first(), k, out, len);
                self.roots(node.first() + 1, j - k, out, len);
            }
        }
    }
}

impl<const N: usize> WideBvh<N> {
    /// Collapses `bvh`, whose slots are the triangles `tris` (in slot order), into `N`-wide
    /// nodes, SAH-optimally (see the module). `None` when the result would not fit the
    /// traversal's limits (deeper than 64 levels, or over 2^28 packets), or `bvh` is not
    /// a tree the builds make (indices out of range).
    ///
    /// Big trees are planned, and their triangles packed, on several threads; the nodes
    /// are laid out on one (a walk depth first in lane order, little work once planned),
    /// and the packets go straight into the vector: the result is the same on any number
    /// of threads.
    pub fn collapse(bvh: &Bvh, tris: &[[Vec3; 3]]) -> Option<WideBvh<N>> {
        assert!((2..=8).contains(&N), "wide nodes have 2 to 8 children");
        if bvh.nodes.is_empty() {
            return Some(WideBvh { nodes: Vec::new(), packets: Vec::new(), reach: [0.0; 3] });
        }
        let atomics = || (0..bvh.nodes.len()).map(|_| AtomicU64::new(0)).collect();
        let plan = Plan {
            bvh,
            roots: atomics(),
            span: atomics(),
            parallel: tris.len() >= PARALLEL_SLOTS && rayon::current_num_threads() > 1,
        };
        let (cost, whole) = plan.node(0, 0)?;
        let root = &bvh.nodes[0];
        // Room for about what the bunny and Sponza need (a wide node per 24 triangles, a
        // packet per 3.9), so that the vectors rarely grow by copying.
        let mut layout = Layout::<N> {
            nodes: Vec::with_capacity(tris.len() / 16 + 1),
            packets: Vec::with_capacity(tris.len() / PACKET + tris.len() / 16 + 1),
            slots: tris.len(),
        };
        // The root is a wide node either way: one lane for the whole tree as a leaf, when
        // that costs no more than the best `N` children (`cost[N - 1]`, which is then a
        // distribution: the costs fall with the count of children, and the leaf is the
        // only one-child choice not dearer than the node of `N`).
        if whole.roots[0] & AS_LEAF != 0 && cost[0] <= cost[N - 1] {
            layout.nodes.push(WideNode::EMPTY);
            let code =
                layout.leaf(&root.bounds(), whole.first as usize, whole.count as usize, 1)?;
            layout.nodes[0].set(0, &root.bounds(), code);
        } else {
            layout.node(&plan, 0, 1)?;
        }
        let pack = |&(first, count): &(u32, u32)| pack(tris, first as usize, count as usize);
        let mut packets = Vec::new();
        if plan.parallel {
            use rayon::prelude::*;
            layout.packets.par_iter().map(pack).collect_into_vec(&mut packets);
        } else {
            packets.extend(layout.packets.iter().map(pack));
        }
        // The nodes' vector keeps its spare room: never written, it takes no memory,
        // while `shrink_to_fit` copied every node into a fresh block (the nodes are
        // aligned beyond what `realloc` keeps, so it cannot shrink them in place). In
        // `glint bench` of a 1.1M-triangle mesh (three builds) `perf` found 3,661 page
        // faults in that copy, and the run's total fell by about 1,000 without it.
        Some(WideBvh { nodes: layout.nodes, packets, reach: slab::reach(&root.bounds()) })
    }

    /// Children in use over all nodes (leaves and inner nodes): divided by the node count,
    /// how well the nodes fill their `N` lanes.
    pub fn children(&self) -> usize {
        self.nodes.iter().map(|n| n.child.iter().filter(|&&c| c != EMPTY).count()).sum()
    }
}

/// The packet of the `count <= PACKET` triangles at slots `first..` (checked to lie in
/// `tris` when laid out), padded with NaN vertices.
fn pack(tris: &[[Vec3; 3]], first: usize, count: usize) -> TriPacket {
    let mut packet = TriPacket { v: [[f32::NAN; PACKET]; 9], slot: [u32::MAX; PACKET] };
    for (lane, t) in tris[first..first + count].iter().enumerate() {
        for (vertex, v) in t.iter().enumerate() {
            for axis in 0..3 {
                packet.v[3 * vertex + axis][lane] = v[axis];
            }
        }
        packet.slot[lane] = (first + lane) as u32;
    }
    packet
}

/// A wide tree being laid out: its nodes, and for each packet the slots it will hold
/// (`first`, `count <= PACKET`), packed once the layout is done.
struct Layout<const N: usize> {
    nodes: Vec<WideNode<N>>,
    packets: Vec<(u32, u32)>,
    /// Slots of the mesh: no packet reaches beyond.
    slots: usize,
}

impl<const N: usize> Layout<N> {
    /// Adds the wide node of binary node `n` (planned as one) at wide depth `depth`, and
    /// below it its subtree, depth first in lane order; returns its index.
    fn node(&mut self, plan: &Plan<N>, n: u32, depth: usize) -> Option<u32> {
        let index = self.nodes.len();
        if depth > MAX_WIDE_DEPTH || index >= MAX_NODES {
            return None;
        }
        self.nodes.push(WideNode::EMPTY);
        let node = &plan.bvh.nodes[n as usize];
        let k = (plan.choice(n).roots[0] & !AS_LEAF) as usize;
        let (mut kids, mut len) = ([0u32; N], 0);
        plan.roots(node.first(), k, &mut kids, &mut len);
        plan.roots(node.first() + 1, N - k, &mut kids, &mut len);
        for (lane, &c) in kids[..len].iter().enumerate() {
            let b = plan.bvh.nodes[c as usize].bounds();
            let ch = plan.choice(c);
            let code = if ch.roots[0] & AS_LEAF != 0 {
                self.leaf(&b, ch.first as usize, ch.count as usize, depth)?
            } else {
                self.node(plan, c, depth + 1)?
            };
            self.nodes[index].set(lane, &b, code);
        }
        Some(index as u32)
    }

    /// The child code of a leaf of slots `first..first + count`: its packets, or, when
    /// it has more than a leaf code holds, a node of leaves with the same bounds.
    fn leaf(&mut self, bounds: &Aabb, first: usize, count: usize, depth: usize) -> Option<u32> {
        let per_leaf = MAX_LEAF_PACKETS * PACKET;
        if count <= per_leaf {
            let start = self.packets.len();
            let packets = count.div_ceil(PACKET);
            if start + packets > MAX_PACKETS || first.checked_add(count)? > self.slots {
                return None;
            }
            self.packets.extend((0..packets).map(|p| {
                let lo = first + p * PACKET;
                (lo as u32, PACKET.min(first + count - lo) as u32)
            }));
            return Some(LEAF | ((packets as u32) << LEAF_PACKETS_SHIFT) | start as u32);
        }
        if depth + 1 > MAX_WIDE_DEPTH || self.nodes.len() >= MAX_NODES {
            return None;
        }
        let index = self.nodes.len();
        self.nodes.push(WideNode::EMPTY);
        let chunk = count.div_ceil(N).max(1);
        for lane in 0..N {
            let lo = lane * chunk;
            if lo >= count {
                break;
            }
            let n = chunk.min(count - lo);
            let code = self.leaf(bounds, first + lo, n, depth + 1)?;
            self.nodes[index].set(lane, bounds, code);
        }
        Some(index as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::super::wide::tests::soup;
    use super::super::wide::{Isa, TraversalStats, leaf_packets};
    use super::*;
    use crate::geometry::{Mesh, NO_PART};
    use crate::math::Ray;
    use crate::test_rng::Rng;

    /// The collapse keeps every triangle exactly once, inside the box of its lane, and
    /// fills the nodes: no wide node of a tree this size has fewer than 2 children.
    #[test]
    fn collapse_keeps_every_triangle_in_its_boxes() {
        let mut rng = Rng(99);
        let tris = soup(&mut rng, 3000, 10.0, 0.5);
        let mesh = Mesh::from_triangles(&tris);
        let slot_tris: Vec<[Vec3; 3]> =
            (0..mesh.len() as u32).map(|s| *mesh.triangle(s).unwrap()).collect();
        fn check<const N: usize>(w: &WideBvh<N>, tris: &[[Vec3; 3]]) {
            let mut seen = vec![0u32; tris.len()];
            let mut todo = vec![0usize];
            let mut inner = 0;
            while let Some(i) = todo.pop() {
                let node = &w.nodes[i];
                let used = node.child.iter().filter(|&&c| c != EMPTY).count();
                assert!(used >= 2 || w.nodes.len() == 1, "node {i}: {used} children");
                inner += 1;
                for lane in 0..N {
                    let c = node.child[lane];
                    if c == EMPTY {
                        continue;
                    }
                    let lo = Vec3::new(node.lo[0][lane], node.lo[1][lane], node.lo[2][lane]);
                    let hi = Vec3::new(node.hi[0][lane], node.hi[1][lane], node.hi[2][lane]);
                    if c & LEAF == 0 {
                        todo.push(c as usize);
                        continue;
                    }
                    for pk in &w.packets[leaf_packets(c)] {
                        for l in 0..PACKET {
                            if pk.slot[l] == u32::MAX {
                                assert!(pk.v.iter().all(|a| a[l].is_nan()));
                                continue;
                            }
                            let t = &tris[pk.slot[l] as usize];
                            seen[pk.slot[l] as usize] += 1;
                            for (k, v) in t.iter().enumerate() {
                                assert!(v.cmpge(lo).all() && v.cmple(hi).all());
                                for axis in 0..3 {
                                    assert_eq!(pk.v[3 * k + axis][l], v[axis]);
                                }
                            }
                        }
                    }
                }
            }
            assert_eq!(inner, w.nodes.len(), "every node reachable once");
            assert!(seen.iter().all(|&k| k == 1));
        }
        let w4 = WideBvh::<4>::collapse(mesh.bvh(), &slot_tris).unwrap();
        let w8 = WideBvh::<8>::collapse(mesh.bvh(), &slot_tris).unwrap();
        check(&w4, &slot_tris);
        check(&w8, &slot_tris);
        // The plan fills the lanes and makes leaves of small subtrees: with packets of 8
        // this soup has 459 binary inner nodes, 169 BVH4 nodes of 3.6 children on average
        // and 82 BVH8 nodes of 6.5 (the greedy collapse made 240 and 93).
        // These are measured, not guaranteed: what the plan guarantees is the least SAH
        // cost, checked by `collapse_is_sah_optimal`.
        let binary_inner = mesh.bvh().nodes.iter().filter(|n| n.count() == 0).count();
        let (n4, n8) = (w4.nodes.len(), w8.nodes.len());
        let used = |w: &[WideNode<8>]| {
            w.iter().map(|n| n.child.iter().filter(|&&c| c != EMPTY).count()).sum::<usize>()
        };
        assert!(n4 * 2 < binary_inner, "BVH4 {n4}, binary {binary_inner}");
        assert!(n8 * 4 < binary_inner, "BVH8 {n8}, binary {binary_inner}");
        assert!(used(&w8.nodes) > 5 * n8, "BVH8 {} children in {n8} nodes", used(&w8.nodes));
        assert_eq!(w8.children(), used(&w8.nodes));
    }

    /// The SAH cost of a wide tree in the collapse's model, walked from its root: each wide
    /// node the half area of its box (the root's: the union of its lanes) times
    /// `NODE_COST`, each leaf the half area of its lane's box times its packets.
    fn wide_cost<const N: usize>(w: &WideBvh<N>) -> f32 {
        let lane = |n: &WideNode<N>, l: usize| Aabb {
            min: Vec3::new(n.lo[0][l], n.lo[1][l], n.lo[2][l]),
            max: Vec3::new(n.hi[0][l], n.hi[1][l], n.hi[2][l]),
        };
        let root = (0..N).filter(|&l| w.nodes[0].child[l] != EMPTY);
        let root_box = root.fold(Aabb::EMPTY, |b, l| b.union(lane(&w.nodes[0], l)));
        let mut todo = vec![(0usize, half_area(&root_box))];
        let mut cost = 0.0;
        while let Some((i, area)) = todo.pop() {
            cost += area * NODE_COST;
            for l in 0..N {
                let (c, a) = (w.nodes[i].child[l], half_area(&lane(&w.nodes[i], l)));
                if c == EMPTY {
                } else if c & LEAF != 0 {
                    cost += a * leaf_packets(c).len() as f32 * PACKET_COST;
                } else {
                    todo.push((c as usize, a));
                }
            }
        }
        cost
    }

    /// Triangles under binary node `n`.
    fn triangles(bvh: &Bvh, n: u32) -> u32 {
        let node = &bvh.nodes[n as usize];
        match node.count() {
            0 => triangles(bvh, node.first()) + triangles(bvh, node.first() + 1),
            c => c,
        }
    }

    /// Every way of standing for the subtree of binary node `n` by at most `N` wide
    /// children (each a leaf or a node), as (children, cost): all of them, enumerated.
    fn cuts<const N: usize>(bvh: &Bvh, n: u32) -> Vec<(usize, f32)> {
        let node = &bvh.nodes[n as usize];
        let mut all = vec![(1, as_child::<N>(bvh, n))];
        if node.count() == 0 {
            for (a, ca) in cuts::<N>(bvh, node.first()) {
                for (b, cb) in cuts::<N>(bvh, node.first() + 1) {
                    if a + b <= N {
                        all.push((a + b, ca + cb));
                    }
                }
            }
        }
        all
    }

    /// The least cost of the subtree of `n` as one wide child: a leaf where its triangles
    /// fit one (a binary leaf always is one), or a node over the best cut below it.
    fn as_child<const N: usize>(bvh: &Bvh, n: u32) -> f32 {
        let node = &bvh.nodes[n as usize];
        let area = half_area(&node.bounds());
        let tris = triangles(bvh, n);
        let leaf = area * tris.div_ceil(PACKET as u32) as f32 * PACKET_COST;
        if node.count() > 0 {
            return leaf;
        }
        let below = |k: u32| cuts::<N>(bvh, k);
        let mut best = f32::INFINITY;
        for (a, ca) in below(node.first()) {
            for (b, cb) in below(node.first() + 1) {
                if a + b <= N {
                    best = best.min(ca + cb);
                }
            }
        }
        let inner = area * NODE_COST + best;
        if tris as usize <= MAX_LEAF_PACKETS * PACKET { leaf.min(inner) } else { inner }
    }

    /// On small trees, where every collapse can be enumerated, the plan's wide tree costs
    /// exactly the least of them, at every width.
    #[test]
    fn collapse_is_sah_optimal() {
        fn case<const N: usize>(bvh: &Bvh, tris: &[[Vec3; 3]]) {
            let w = WideBvh::<N>::collapse(bvh, tris).unwrap();
            let root_area = half_area(&bvh.nodes[0].bounds());
            let best = cuts::<N>(bvh, 0).iter().map(|c| c.1).fold(f32::INFINITY, f32::min);
            let want = root_area * NODE_COST + best;
            let got = wide_cost(&w);
            assert!((got - want).abs() <= 1e-4 * want, "N = {N}: {got} against {want}");
        }
        let mut rng = Rng(0x5a4_0017);
        let mut shapes = 0;
        for n in [1, 3, 9, 20, 33, 50, 70, 90] {
            for spread in [2.0, 10.0] {
                let mesh = Mesh::from_triangles(&soup(&mut rng, n, spread, 0.7));
                let slot_tris: Vec<[Vec3; 3]> =
                    (0..mesh.len() as u32).map(|s| *mesh.triangle(s).unwrap()).collect();
                shapes += mesh.bvh().nodes.iter().filter(|n| n.count() == 0).count();
                case::<2>(mesh.bvh(), &slot_tris);
                case::<4>(mesh.bvh(), &slot_tris);
                case::<8>(mesh.bvh(), &slot_tris);
            }
        }
        // Trees with inner nodes to plan, not only single leaves.
        assert!(shapes > 40, "{shapes} inner nodes in all");
    }

    /// A tree big enough to be collapsed by parallel tasks comes out the same on one
    /// thread and on several, node for node and packet for packet, and holds every
    /// triangle.
    #[test]
    fn collapse_is_the_same_on_any_number_of_threads() {
        let mut rng = Rng(0x7ee5);
        let tris = soup(&mut rng, 3 * PARALLEL_SLOTS, 30.0, 0.5);
        let mesh = Mesh::from_triangles(&tris);
        let slot_tris: Vec<[Vec3; 3]> =
            (0..mesh.len() as u32).map(|s| *mesh.triangle(s).unwrap()).collect();
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                (
                    WideBvh::<4>::collapse(mesh.bvh(), &slot_tris).unwrap(),
                    WideBvh::<8>::collapse(mesh.bvh(), &slot_tris).unwrap(),
                )
            })
        };
        let (one, four) = (on(1), on(4));
        assert!(one == four, "BVH4 or BVH8 differs between 1 and 4 threads");
        let slots =
            |w: &[TriPacket]| w.iter().flat_map(|p| p.slot).filter(|&s| s != u32::MAX).count();
        assert_eq!(slots(&four.0.packets), tris.len());
        assert_eq!(slots(&four.1.packets), tris.len());
        assert!(four.1.nodes.len() > 100);
    }

    /// A leaf larger than a leaf code holds (the binary build makes one out of many
    /// triangles with a single centroid, beyond its depth limit) is split into leaves
    /// under extra nodes, and still found.
    #[test]
    fn oversized_leaves_are_split() {
        // A stack of 100 triangles as one binary leaf, made by hand.
        let tri = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0)];
        let tris: Vec<[Vec3; 3]> =
            (0..100).map(|k| tri.map(|v| v + Vec3::Z * (k as f32 * 0.01))).collect();
        let bounds = Aabb { min: Vec3::ZERO, max: Vec3::new(1.0, 1.0, 0.99) };
        let leaf = super::super::bvh::Node::leaf_for_tests(bounds, 0, 100);
        let bvh = Bvh { nodes: vec![leaf, Default::default()], order: (0..100).collect() };
        let w = WideBvh::<4>::collapse(&bvh, &tris).unwrap();
        assert!(w.nodes.len() > 1);
        let ray = Ray::new(Vec3::new(0.25, 0.25, 5.0), -Vec3::Z);
        for isa in Isa::ALL.into_iter().filter(|i| i.supported()) {
            let h = w.intersect(isa, &ray, f32::INFINITY, NO_PART, &mut ()).unwrap();
            // The top triangle, at z = 0.99.
            assert_eq!(h.part, 99, "{isa:?}");
            assert!((h.t - (5.0 - 0.99)).abs() < 1e-5);
            let mut stats = TraversalStats::default();
            assert!(w.occluded(isa, &ray, f32::INFINITY, NO_PART, &mut stats));
            assert!(stats.prims >= 1);
        }
    }
}
