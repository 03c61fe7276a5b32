//! Which hit wins a tie: of two hits at exactly the same distance, the one of the lower
//! index, whatever order they are tested in. Every closest-hit query keeps this rule: the
//! scene's aggregate between primitives (by primitive index), and a mesh's traversals
//! between its triangles (by slot, a cut triangle's copies all by their first slot), the
//! binary reference, the wide trees on every instruction set and the packets alike.
//!
//! Without it the first hit tested would win, and that depends on the order in which a
//! traversal reaches the leaves: nearest box first, but a packet orders the boxes by its
//! nearest ray's entry, and a BVH4 and a BVH8 group them differently. A ray through the
//! edge where two quads meet, or onto a triangle that a mesh holds twice, then found one
//! surface as a single ray and the other in a packet (the fuzzer's packet check found a
//! Cornell box pixel that differed so).
//!
//! A test after the first hit is asked for hits closer than the closest so far, and also
//! at its distance (the next float up, [`tie_bound`]) where the item's index could be the
//! lower; a hit at exactly that distance is then taken from a lower index only
//! ([`takes_tie`]). The boxes need nothing more: they are culled at [`cull_bound`], which
//! lies above the next float up.
//!
//! [`cull_bound`]: super::bvh::cull_bound

/// The next float above the distance `t` of a hit: `t` is positive and finite, so this is
/// `f32::next_up` without its cases for zero, negatives, infinity and NaN.
#[inline(always)]
pub(crate) fn just_above(t: f32) -> f32 {
    f32::from_bits(t.to_bits() + 1)
}

/// The bound of a test of the item `key` (the lowest index the test can report) when the
/// closest hit so far is `best`'s at `t_max`: hits strictly closer, and also at `t_max`
/// itself where `key` is the lower index.
#[inline(always)]
pub(crate) fn tie_bound<K: Ord>(best: Option<K>, t_max: f32, key: K) -> f32 {
    match best {
        Some(b) if key < b => just_above(t_max),
        _ => t_max,
    }
}

/// Whether a hit of `key` at `t`, found under [`tie_bound`] of the lowest index the test
/// could report, replaces `best` at `t_max`: it is closer, or as close and of a lower index.
#[inline(always)]
pub(crate) fn takes_tie<K: Ord>(best: Option<K>, t_max: f32, t: f32, key: K) -> bool {
    t < t_max || best.is_some_and(|b| key < b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bound_admits_the_tied_distance_for_a_lower_index_only() {
        let t = 1.5f32;
        assert_eq!(just_above(t), t.next_up());
        assert_eq!(just_above(f32::MIN_POSITIVE), f32::MIN_POSITIVE.next_up());
        assert_eq!(just_above(f32::MAX), f32::INFINITY);
        // No hit yet: the query's own bound, exclusive.
        assert_eq!(tie_bound(None::<u32>, t, 0), t);
        assert_eq!(tie_bound(Some(5u32), t, 4), t.next_up());
        assert_eq!(tie_bound(Some(5u32), t, 5), t);
        assert_eq!(tie_bound(Some(5u32), t, 6), t);
        assert!(takes_tie(Some(5u32), t, t, 4));
        assert!(!takes_tie(Some(5u32), t, t, 5));
        assert!(!takes_tie(Some(5u32), t, t, 6));
        assert!(takes_tie(Some(5u32), t, t.next_down(), 6));
    }
}
