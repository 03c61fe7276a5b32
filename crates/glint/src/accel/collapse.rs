//! Collapsing the binary [`Bvh`] into a [`WideBvh`] of `N`-child nodes, with the triangles
//! of each leaf packed a [`PACKET`] at a time into [`TriPacket`]s.
//!
//! The collapse (as Embree and tinybvh do it) takes a binary node and opens, again and
//! again, the child of largest surface area among those that are inner nodes, until `N`
//! children are gathered or only leaves are left. Leaves keep the binary tree's leaves:
//! their triangles (consecutive slots) are packed into packets, vertex coordinates as
//! structure-of-arrays, padded with NaN vertices that no ray hits.

use super::bvh::Bvh;
use super::wide::{
    LEAF, LEAF_PACKETS_SHIFT, MAX_LEAF_PACKETS, MAX_NODES, MAX_PACKETS, MAX_WIDE_DEPTH, PACKET,
    TriPacket, WideBvh, WideNode,
};
use crate::math::{Aabb, Vec3};

/// Half the surface area, for choosing which child to open.
fn half_area(b: &Aabb) -> f32 {
    let e = (b.max - b.min).max(Vec3::ZERO);
    e.x * e.y + e.y * e.z + e.z * e.x
}

impl<const N: usize> WideBvh<N> {
    /// Collapses `bvh`, whose slots are the triangles `tris` (in slot order), into `N`-wide
    /// nodes. `None` when the result would not fit the traversal's limits (deeper than 64
    /// levels, or over 2^28 packets).
    pub fn collapse(bvh: &Bvh, tris: &[[Vec3; 3]]) -> Option<WideBvh<N>> {
        assert!((2..=8).contains(&N), "wide nodes have 2 to 8 children");
        let mut out = WideBvh { nodes: Vec::new(), packets: Vec::new() };
        if bvh.nodes.is_empty() {
            return Some(out);
        }
        out.nodes.push(WideNode::EMPTY);
        // (wide node to fill, binary node it stands for, depth)
        let mut todo = vec![(0usize, 0u32, 1usize)];
        while let Some((w, b, depth)) = todo.pop() {
            if depth > MAX_WIDE_DEPTH {
                return None;
            }
            let node = &bvh.nodes[b as usize];
            let mut kids: Vec<u32> =
                if node.count() > 0 { vec![b] } else { vec![node.first(), node.first() + 1] };
            while kids.len() < N {
                let open = kids
                    .iter()
                    .enumerate()
                    .filter(|(_, k)| bvh.nodes[**k as usize].count() == 0)
                    .max_by(|a, b| {
                        half_area(&bvh.nodes[*a.1 as usize].bounds())
                            .total_cmp(&half_area(&bvh.nodes[*b.1 as usize].bounds()))
                    })
                    .map(|(i, _)| i);
                let Some(i) = open else { break };
                let first = bvh.nodes[kids[i] as usize].first();
                kids[i] = first;
                kids.push(first + 1);
            }
            for (lane, &k) in kids.iter().enumerate() {
                let kn = &bvh.nodes[k as usize];
                let code = if kn.count() > 0 {
                    out.leaf(&kn.bounds(), kn.first() as usize, kn.count() as usize, tris, depth)?
                } else {
                    let index = out.nodes.len();
                    if index >= MAX_NODES {
                        return None;
                    }
                    out.nodes.push(WideNode::EMPTY);
                    todo.push((index, k, depth + 1));
                    index as u32
                };
                out.nodes[w].set(lane, &kn.bounds(), code);
            }
        }
        Some(out)
    }

    /// The child code of a leaf of slots `first..first + count`: its packets, or, when
    /// it has more than a leaf code holds, a node of leaves with the same bounds.
    fn leaf(
        &mut self,
        bounds: &Aabb,
        first: usize,
        count: usize,
        tris: &[[Vec3; 3]],
        depth: usize,
    ) -> Option<u32> {
        let per_leaf = MAX_LEAF_PACKETS * PACKET;
        if count <= per_leaf {
            let start = self.packets.len();
            let packets = count.div_ceil(PACKET);
            if start + packets > MAX_PACKETS {
                return None;
            }
            for p in 0..packets {
                let mut packet = TriPacket { v: [[f32::NAN; PACKET]; 9], slot: [u32::MAX; PACKET] };
                for lane in 0..PACKET {
                    let slot = first + p * PACKET + lane;
                    if slot >= first + count {
                        break;
                    }
                    let t = tris.get(slot)?;
                    for (vertex, v) in t.iter().enumerate() {
                        for axis in 0..3 {
                            packet.v[3 * vertex + axis][lane] = v[axis];
                        }
                    }
                    packet.slot[lane] = slot as u32;
                }
                self.packets.push(packet);
            }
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
            let code = self.leaf(bounds, first + lo, n, tris, depth + 1)?;
            self.nodes[index].set(lane, bounds, code);
        }
        Some(index as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::super::wide::tests::soup;
    use super::super::wide::{EMPTY, Isa, TraversalStats, leaf_packets};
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
        // Collapsing shrinks the node count, though by less than the width: with leaves
        // priced by the packet the binary tree ends in leaves of 4-8 triangles, and the
        // greedy collapse leaves the subtrees of a few leaves in nodes of their own (this
        // soup: 744 binary inner nodes, 346 BVH4 and 270 BVH8 nodes).
        let binary_inner = mesh.bvh().nodes.iter().filter(|n| n.count() == 0).count();
        let (n4, n8) = (w4.nodes.len(), w8.nodes.len());
        assert!(n4 * 2 < binary_inner, "BVH4 {n4}, binary {binary_inner}");
        assert!(n8 * 5 < binary_inner * 2, "BVH8 {n8}, binary {binary_inner}");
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
