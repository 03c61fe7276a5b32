//! A mesh's triangles in slot order (`tris[order[k]]` at slot `k`), written into the block
//! that held the build's items.
//!
//! Why: the items are dead once the tree is built (its order is a vector of its own), and
//! the slot-ordered triangles are the next big vector a mesh needs. A block of fresh memory
//! costs its first touch of every page, and on the VMs glint is measured on that dominated
//! a big build: `perf` put 64% of `Mesh::assemble`'s samples of a 1.1M-triangle mesh in the
//! kernel zeroing fresh pages, for the items (36 MB), the slot-ordered triangles (53 MB) and
//! the wide tree (55 MB). Written where the items were, the triangles touch only their last
//! third fresh.
//!
//! So the items are allocated for this from the start: [`item_capacity`] items take exactly
//! the bytes of [`slot_capacity`] triangles (an item is 32 bytes, a triangle 48, both
//! aligned to 16), and the part of the block beyond the items is never touched by the
//! build, so it costs no memory until the triangles are written there.

use super::Prim;
use crate::math::Vec3;
use std::mem::{ManuallyDrop, align_of, size_of};

/// Whether the block's two views have one layout, which [`Vec::from_raw_parts`] asks of a
/// vector made of another's memory: the same alignment, and three items to two triangles.
/// True wherever `glam`'s vectors are aligned to 16 (x86_64, aarch64); elsewhere the
/// triangles get a block of their own.
const ONE_LAYOUT: bool = align_of::<Prim>() == align_of::<[Vec3; 3]>()
    && 3 * size_of::<Prim>() == 2 * size_of::<[Vec3; 3]>();

/// Slots from which the triangles are gathered on every thread; fewer are not worth the
/// tasks.
const PARALLEL_GATHER: usize = 8192;

/// Triangles the block of [`item_capacity`]`(n)` items holds: `n`, rounded up to even.
pub(super) fn slot_capacity(n: usize) -> usize {
    n + (n & 1)
}

/// Items to allocate for a build over `n` triangles: the bytes of
/// [`slot_capacity`]`(n)` triangles.
pub(super) fn item_capacity(n: usize) -> usize {
    slot_capacity(n) / 2 * 3
}

/// `tris[order[k]]` for every slot `k`, in the block of `items`, whose contents are dead.
/// A block that is not whole triangles, or too small for `order`, is freed, and the
/// triangles go into a vector of their own: the same vector either way.
pub(super) fn in_slot_order(items: Vec<Prim>, order: &[u32], tris: &[[Vec3; 3]]) -> Vec<[Vec3; 3]> {
    let mut slots = reuse(items, order.len()).unwrap_or_default();
    let at = |&i: &u32| tris[i as usize];
    if order.len() >= PARALLEL_GATHER && rayon::current_num_threads() > 1 {
        use rayon::prelude::*;
        // `collect_into_vec` reserves room for the slots, which the block already has.
        order.par_iter().map(at).collect_into_vec(&mut slots);
    } else {
        slots.extend(order.iter().map(at));
    }
    slots
}

/// The block of `items` as an empty vector of triangles with room for at least `n`, or
/// `None` (the block freed) where its capacity does not make a whole number of triangles
/// or too few.
fn reuse(items: Vec<Prim>, n: usize) -> Option<Vec<[Vec3; 3]>> {
    let cap = items.capacity();
    if !ONE_LAYOUT || !cap.is_multiple_of(3) || cap / 3 * 2 < n {
        return None;
    }
    let mut items = ManuallyDrop::new(items);
    let at = items.as_mut_ptr().cast::<[Vec3; 3]>();
    // SAFETY: the block was allocated by the global allocator for `cap` items, `cap * 32`
    // bytes aligned to 16; that is exactly the layout of `cap / 3 * 2` triangles
    // ([`ONE_LAYOUT`]). (Where `cap == 0` there is no block: the pointer is an empty
    // vector's, dangling and aligned to 16, which an empty vector of triangles may hold.)
    // The length is 0, so no element is read; `Prim` has no `Drop`, so forgetting the
    // items leaks nothing but the block, which the new vector owns.
    Some(unsafe { Vec::from_raw_parts(at, 0, cap / 3 * 2) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    fn items(cap: usize, len: usize) -> Vec<Prim> {
        let mut v = Vec::with_capacity(cap);
        v.extend((0..len).map(|i| Prim { lo: Vec4::splat(i as f32), hi: Vec4::ZERO }));
        v
    }

    fn tris(n: usize) -> Vec<[Vec3; 3]> {
        (0..n)
            .map(|i| {
                let f = i as f32;
                [Vec3::new(f, 0.0, 1.0), Vec3::new(0.0, f, 2.0), Vec3::new(3.0, 4.0, f)]
            })
            .collect()
    }

    #[test]
    fn the_capacities_make_one_layout() {
        // Where glint is measured, the block must be reused, or the saving is gone unseen.
        #[cfg(any(target_arch = "x86_64", target_arch = "aarch64"))]
        const {
            assert!(ONE_LAYOUT)
        };
        for n in [0, 1, 2, 3, 7, 8, 1_000_001] {
            let (items, slots) = (item_capacity(n), slot_capacity(n));
            assert!(items >= n && slots >= n, "{n}");
            assert_eq!(items * size_of::<Prim>(), slots * size_of::<[Vec3; 3]>(), "{n}");
        }
    }

    /// The triangles come out in slot order whether the block is reused or not, on one
    /// thread and on several, and a reused block is the items' own.
    #[test]
    fn the_triangles_are_in_slot_order() {
        let t = tris(20_000);
        // A reversed order with a gap (a triangle left out of the tree) and a repeat.
        let mut order: Vec<u32> = (0..20_000u32).rev().filter(|&i| i != 17).collect();
        order.push(5);
        let want: Vec<[Vec3; 3]> = order.iter().map(|&i| t[i as usize]).collect();
        let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
        for threads in [1, 3] {
            for (cap, reused) in [(item_capacity(order.len()), true), (order.len(), false)] {
                let it = items(cap, order.len().min(cap));
                let block = it.as_ptr() as usize;
                let got = pool(threads).install(|| in_slot_order(it, &order, &t));
                assert_eq!(got, want, "{threads} threads, capacity {cap}");
                assert_eq!(got.as_ptr() as usize == block, reused, "{threads} threads, {cap}");
            }
            // Small enough to gather on one thread.
            let few = &order[..100];
            let got = pool(threads).install(|| in_slot_order(items(150, 100), few, &t));
            assert_eq!(got, want[..100], "{threads} threads");
        }
    }

    #[test]
    fn a_block_too_small_or_of_no_whole_triangles_is_not_reused() {
        assert!(reuse(items(3, 3), 3).is_none(), "room for two triangles, not three");
        assert!(reuse(items(4, 1), 1).is_none(), "128 bytes are not whole triangles");
        assert_eq!(reuse(items(3, 3), 2).map(|v| v.capacity()), Some(2));
        assert_eq!(reuse(Vec::new(), 0).map(|v| v.capacity()), Some(0));
    }
}
