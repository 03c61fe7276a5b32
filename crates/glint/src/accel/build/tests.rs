//! Tests of the builders: the trees they make, their determinism, and the closest and any
//! hits through spatial split trees (which name triangles more than once) against a loop
//! over every triangle.

use super::*;
use crate::geometry::RayTri;
use crate::math::Ray;
use crate::test_rng::Rng;

fn tri_box(t: &[Vec3; 3]) -> Aabb {
    Aabb { min: t[0], max: t[0] }.grow(t[1]).grow(t[2])
}

/// The build's items of `boxes`, item `i` of box `i`.
fn items_of(boxes: &[Aabb]) -> Vec<Prim> {
    boxes.iter().enumerate().map(|(i, b)| Prim::new(b, i as u32).unwrap()).collect()
}

fn inside(outer: &Aabb, inner: &Aabb) -> bool {
    outer.min.cmple(inner.min).all() && outer.max.cmpge(inner.max).all()
}

/// Random triangles; `thin` makes each a long sliver in a random direction (Sponza's
/// kind, which spatial splits are for).
fn random_triangles(rng: &mut Rng, n: usize, spread: f32, size: f32, thin: bool) -> Vec<[Vec3; 3]> {
    (0..n)
        .map(|_| {
            let c = rng.vec(spread);
            if thin {
                let along = rng.dir() * spread * 0.1;
                [c - along, c + along, c + rng.vec(size * 0.2)]
            } else {
                [c + rng.vec(size), c + rng.vec(size), c + rng.vec(size)]
            }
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

/// Structure every tree must have; returns how often each item is named.
fn check_structure(bvh: &Bvh) -> Vec<u32> {
    let mut named = vec![];
    if bvh.nodes.is_empty() {
        return named;
    }
    let mut slots_seen = vec![0u32; bvh.order.len()];
    let mut todo = vec![0usize];
    while let Some(i) = todo.pop() {
        let n = &bvh.nodes[i];
        if n.count() > 0 {
            for slot in n.first()..n.first() + n.count() {
                slots_seen[slot as usize] += 1;
                let item = bvh.order[slot as usize] as usize;
                if named.len() <= item {
                    named.resize(item + 1, 0);
                }
                named[item] += 1;
            }
        } else {
            assert_eq!(n.first() % 2, 0, "siblings share a cache line");
            for c in [n.first() as usize, n.first() as usize + 1] {
                assert!(inside(&n.bounds(), &bvh.nodes[c].bounds()));
                todo.push(c);
            }
        }
    }
    assert!(slots_seen.iter().all(|&k| k == 1), "every slot in exactly one leaf");
    named
}

/// Closest distance and any hit through the tree, testing `tris[order[slot]]`.
fn through(bvh: &Bvh, tris: &[[Vec3; 3]], ray: &Ray, t_max: f32) -> (Option<f32>, bool, u32) {
    let rt = RayTri::new(ray);
    let mut tests = 0;
    let mut best = None;
    bvh.intersect(ray, t_max, |slot, t| {
        tests += 1;
        let i = bvh.order[slot as usize];
        let h = rt.intersect(&tris[i as usize], t, i)?;
        best = Some(h.t);
        Some(h.t)
    });
    let any = bvh.occluded(ray, t_max, |slot, t| {
        let i = bvh.order[slot as usize];
        rt.intersect(&tris[i as usize], t, i).is_some()
    });
    (best, any, tests)
}

fn brute(tris: &[[Vec3; 3]], ray: &Ray, t_max: f32) -> Option<f32> {
    let rt = RayTri::new(ray);
    let mut best: Option<f32> = None;
    for (i, t) in tris.iter().enumerate() {
        if let Some(h) = rt.intersect(t, best.unwrap_or(t_max), i as u32) {
            best = Some(h.t);
        }
    }
    best
}

#[test]
fn sah_cost_of_two_boxes_by_hand() {
    // Root box 3 x 1 x 1: half area 3 + 1 + 3 = 7. One leaf would cost 2 * 7 = 14; two
    // leaves of half area 3 cost 7 (the step) + 3 + 3 = 13, so the build splits.
    let boxes = [
        Aabb { min: Vec3::ZERO, max: Vec3::ONE },
        Aabb { min: Vec3::new(2.0, 0.0, 0.0), max: Vec3::new(3.0, 1.0, 1.0) },
    ];
    for q in [BuildQuality::Fast, BuildQuality::Sah] {
        let bvh = Bvh::build_with(&boxes, q);
        assert_eq!(bvh.nodes.len(), 4, "{q:?}");
        assert!((bvh.sah_cost() - 13.0 / 7.0).abs() < 1e-6, "{}", bvh.sah_cost());
    }
    // Two boxes on top of each other: splitting cannot pay, one leaf of cost 2.
    let same = [boxes[0], boxes[0]];
    let bvh = Bvh::build(&same);
    assert_eq!((bvh.nodes.len(), bvh.order.len()), (2, 2));
    assert_eq!(bvh.sah_cost(), 2.0);
}

/// The same tree, node for node, on 1, 2, 3 and 4 threads, for every quality, on enough
/// items that the parallel binning and the parallel subtrees are both used.
#[test]
fn trees_do_not_depend_on_the_thread_count() {
    let mut rng = Rng(0x1234_5678);
    let mut tris = random_triangles(&mut rng, 30_000, 50.0, 0.8, false);
    tris.extend(random_triangles(&mut rng, 6_000, 50.0, 0.8, true));
    // Coordinates of -0.0 and 0.0 alike, which min and max could order either way.
    tris.extend((0..300).map(|k| {
        let z = if k % 2 == 0 { 0.0 } else { -0.0 };
        [
            Vec3::new(k as f32 * 0.1, 0.0, z),
            Vec3::new(k as f32 * 0.1, 1.0, z),
            Vec3::new(-0.0, 0.5, 1.0),
        ]
    }));
    for q in [BuildQuality::Fast, BuildQuality::Sah, BuildQuality::Spatial] {
        let build = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| Bvh::build_triangles(&tris, q))
        };
        let one = build(1);
        let bits = |b: &Bvh| -> Vec<[u32; 8]> {
            b.nodes
                .iter()
                .map(|n| {
                    let bb = n.bounds();
                    let (a, c) = (bb.min.to_array(), bb.max.to_array());
                    [a[0], a[1], a[2], c[0], c[1], c[2], n.first() as f32, n.count() as f32]
                        .map(f32::to_bits)
                })
                .collect()
        };
        for threads in [2, 3, 4] {
            let other = build(threads);
            assert_eq!(other.order, one.order, "{q:?} on {threads} threads");
            assert!(bits(&other) == bits(&one), "{q:?} on {threads} threads: other nodes");
        }
        check_structure(&one);
    }
}

/// Spatial split trees: every triangle named at least once, within the budget, and the
/// closest and any hit of random rays those of the loop over every triangle, on random,
/// long thin and degenerate triangles.
#[test]
fn spatial_split_trees_agree_with_brute_force() {
    let mut rng = Rng(0x0bad_cafe);
    let mut cases = vec![
        random_triangles(&mut rng, 1, 10.0, 2.0, false),
        random_triangles(&mut rng, 9, 10.0, 2.0, true),
        random_triangles(&mut rng, 400, 10.0, 0.6, true),
        random_triangles(&mut rng, 6000, 10.0, 0.3, true),
        random_triangles(&mut rng, 3000, 10.0, 0.5, false),
    ];
    // Flat axis-aligned triangles (no extent along z), in layers.
    cases.push(
        (0..300)
            .map(|k| {
                let o = Vec3::new(rng.next() * 8.0 - 4.0, rng.next() * 8.0 - 4.0, (k % 5) as f32);
                [o, o + Vec3::new(3.0, 0.2, 0.0), o + Vec3::new(0.1, 0.1, 0.0)]
            })
            .collect(),
    );
    for tris in &cases {
        let bvh = Bvh::build_triangles(tris, BuildQuality::Spatial);
        let named = check_structure(&bvh);
        assert_eq!(named.len(), tris.len());
        assert!(named.iter().all(|&k| k >= 1), "a triangle is missing");
        let budget = (SPATIAL_BUDGET * tris.len() as f32) as usize;
        assert!(bvh.order.len() <= budget.max(tris.len()), "{} slots", bvh.order.len());
        // Each leaf's box overlaps the triangles it names.
        for n in bvh.nodes.iter().filter(|n| n.count() > 0) {
            for slot in n.first()..n.first() + n.count() {
                let tb = tri_box(&tris[bvh.order[slot as usize] as usize]);
                assert!(!is_empty(&intersection(&n.bounds(), &tb)));
                assert!(inside(&tb, &intersection(&n.bounds(), &tb)));
            }
        }
        let mut hits = 0;
        for (ray, t_max) in random_rays(&mut rng, 3000, 10.0) {
            let (tree, any, _) = through(&bvh, tris, &ray, t_max);
            let expected = brute(tris, &ray, t_max);
            assert_eq!(tree, expected, "{ray:?} {t_max}");
            assert_eq!(any, expected.is_some(), "{ray:?} {t_max}");
            hits += expected.is_some() as usize;
        }
        assert!(tris.len() < 400 || hits > 30, "only {hits} hits");
    }
}

/// A tilted square cut into long thin strips along its diagonal (Sponza's kind): most
/// strips' boxes cover much of the square, so object splits cannot separate them. Spatial
/// splits cut them (within the budget), and rays then test a third fewer triangles, with
/// the same hits.
#[test]
fn spatial_splits_cut_the_triangle_tests_of_thin_triangles() {
    let mut rng = Rng(0xfeed_beef);
    let lift = |x: f32, y: f32| Vec3::new(x, y, 0.3 * x + 0.2 * y);
    let mut tris = Vec::new();
    for k in 0..100 {
        let c = k as f32 * 0.1;
        // The strip along y = x - c, and its mirror along x = y - c.
        for flip in [false, true] {
            let p = |x: f32, y: f32| if flip { lift(y, x) } else { lift(x, y) };
            let (a, b) = ((c, 0.0), (10.0, 10.0 - c));
            let (a2, b2) = ((c + 0.1, 0.0), (10.0, 9.9 - c));
            tris.push([p(a.0, a.1), p(b.0, b.1), p(b2.0, b2.1)]);
            tris.push([p(a.0, a.1), p(b2.0, b2.1), p(a2.0, a2.1)]);
        }
    }
    let sah = Bvh::build_triangles(&tris, BuildQuality::Sah);
    let sbvh = Bvh::build_triangles(&tris, BuildQuality::Spatial);
    assert!(sbvh.order.len() > tris.len(), "no reference was split");
    let (mut tests_sah, mut tests_sbvh, mut hits) = (0, 0, 0);
    for _ in 0..4000 {
        let o = Vec3::new(rng.next() * 10.0, rng.next() * 10.0, 8.0);
        let ray = Ray::new(o, (rng.vec(1.0) - Vec3::Z).normalize());
        let a = through(&sah, &tris, &ray, f32::INFINITY);
        let b = through(&sbvh, &tris, &ray, f32::INFINITY);
        assert_eq!((a.0, a.1), (b.0, b.1));
        assert_eq!(a.0, brute(&tris, &ray, f32::INFINITY));
        tests_sah += a.2;
        tests_sbvh += b.2;
        hits += a.1 as u32;
    }
    assert!(hits > 2000, "{hits} hits");
    assert!(tests_sbvh * 10 < tests_sah * 7, "{tests_sbvh} tests against {tests_sah}");
    assert!(sbvh.sah_cost() < sah.sah_cost());
}

#[test]
fn degenerate_triangles_and_nan_vertices() {
    for q in [BuildQuality::Fast, BuildQuality::Sah, BuildQuality::Spatial] {
        assert_eq!(Bvh::build_triangles(&[], q), Bvh::default());
        let nan = [Vec3::NAN, Vec3::ONE, Vec3::ZERO];
        let good = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let bvh = Bvh::build_triangles(&[nan, good, nan], q);
        assert_eq!(bvh.order, [1], "{q:?}");
        // 500 copies of one triangle: no split separates them, and none may loop.
        let same = vec![good; 500];
        let bvh = Bvh::build_triangles(&same, q);
        let named = check_structure(&bvh);
        assert!(named.iter().all(|&k| k >= 1) && named.len() == 500);
        assert!(bvh.nodes.iter().all(|n| n.count() <= MAX_LEAF), "{q:?}");
        assert!(bvh.depth() <= MAX_DEPTH + 1);
        let ray = Ray::new(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z);
        let hit = through(&bvh, &same, &ray, f32::INFINITY);
        assert_eq!((hit.0, hit.1), (Some(1.0), true));
    }
}

#[test]
fn narrow_bin_arrays_find_the_split_of_the_full_array() {
    // `best_split` bins small nodes in 4-, 8- or 16-bin arrays; the full `BINS` array over
    // the same binning is the reference, for every node size where the choice switches
    // (`4 + count / 20` bins: 5 at 20 items, 9 at 100, 17 at 260, all 32 from 560).
    let mut rng = Rng(0x5eed_0007);
    for count in [2, 3, 5, 19, 20, 21, 79, 80, 81, 99, 100, 101, 200, 259, 260, 261, 500, 560] {
        let tris = random_triangles(&mut rng, count, 10.0, 1.0, count % 2 == 0);
        let items = items_of(&tris.iter().map(tri_box).collect::<Vec<_>>());
        let (_, cb) = bounds_of(&items);
        let binning = Binning::new::<BINS>(&cb, count);
        let narrow = best_split::<BINS>(&items, &binning, Costs::ITEMS);
        let full = Bins::<BINS>::of(&items, &binning).best(&binning, Costs::ITEMS);
        let key = |s: Option<ObjectSplit>| {
            s.map(|s| (s.axis, s.bin, s.cost.to_bits(), s.left.1, s.right.1, s.left.0, s.right.0))
        };
        assert_eq!(key(narrow), key(full), "{count} items");
    }
}

#[test]
fn partition_puts_each_item_on_the_side_of_its_bin() {
    // The reference is the binning's own `bins`, item by item: `partition` must send left
    // exactly the items counted in bins below the split, whatever its arithmetic, or the
    // children's boxes would not be the ones the split was priced with. Items sit at the
    // ends of the centroid box too (bin 0, and the last bin by the clamp), and one layout
    // is flat along y (no extent: every item in bin 0).
    let mut rng = Rng(0x5eed_0011);
    for (count, flat) in [(2, false), (7, false), (40, true), (100, false), (700, false)] {
        let mut boxes: Vec<Aabb> =
            random_triangles(&mut rng, count, 10.0, 1.0, false).iter().map(tri_box).collect();
        if flat {
            for b in &mut boxes {
                (b.min.y, b.max.y) = (2.5, 2.5);
            }
        }
        // Two items share the lowest corner and two the highest, so that centroids lie
        // exactly on the centroid box's faces.
        let (lo, hi) = (Vec3::splat(-20.0), Vec3::splat(20.0));
        boxes[0] = Aabb { min: lo, max: lo };
        boxes[count - 1] = Aabb { min: hi, max: hi };
        let items = items_of(&boxes);
        let (_, cb) = bounds_of(&items);
        let binning = Binning::new::<BINS>(&cb, count);
        for axis in 0..3 {
            for bin in 1..binning.n {
                let goes_left = |p: &Prim| binning.bins(p.centroid2())[axis] < bin;
                let side = |left: bool| {
                    let of: Vec<&Prim> = items.iter().filter(|p| goes_left(p) == left).collect();
                    let mut ids: Vec<u32> = of.iter().map(|p| p.index()).collect();
                    ids.sort_unstable();
                    let cb = of.iter().fold(Aabb::EMPTY, |b, p| b.grow(p.centroid2()));
                    (ids, cb)
                };
                let ((left_ids, left_cb), (right_ids, right_cb)) = (side(true), side(false));
                let split = ObjectSplit {
                    axis,
                    bin,
                    cost: 0.0,
                    left: (Aabb::EMPTY, 0),
                    right: (Aabb::EMPTY, 0),
                };
                let mut moved = items.clone();
                let (n, lc, rc) = partition(&mut moved, &binning, &split);
                let what = format!("{count} items, axis {axis}, bin {bin} of {}", binning.n);
                assert_eq!(n, left_ids.len(), "{what}");
                let ids = |part: &[Prim]| {
                    let mut ids: Vec<u32> = part.iter().map(Prim::index).collect();
                    ids.sort_unstable();
                    ids
                };
                assert_eq!(ids(&moved[..n]), left_ids, "{what}");
                assert_eq!(ids(&moved[n..]), right_ids, "{what}");
                assert_eq!((lc.min, lc.max), (left_cb.min, left_cb.max), "{what}");
                assert_eq!((rc.min, rc.max), (right_cb.min, right_cb.max), "{what}");
            }
        }
    }
}

#[test]
fn no_split_of_a_packet_of_triangles_pays() {
    // Why the builders take a node of at most a packet of triangles as a leaf without
    // binning it (`Costs::always_leaf`): its best split never pays, on any layout. Priced
    // item by item, two items far apart do split.
    let mut rng = Rng(0x5eed_0012);
    for round in 0..300 {
        let count = 2 + round % 7;
        let thin = round % 3 == 0;
        let tris = random_triangles(&mut rng, count, 1.0 + round as f32, 1.0, thin);
        let items = items_of(&tris.iter().map(tri_box).collect::<Vec<_>>());
        let (b, cb) = bounds_of(&items);
        let binning = Binning::new::<BINS>(&cb, count);
        let split = Bins::<BINS>::of(&items, &binning).best(&binning, Costs::PACKETS);
        assert!(Costs::PACKETS.always_leaf(count));
        if let Some(s) = split {
            assert!(!Costs::PACKETS.pays(s.cost, count, half_area(&b)), "round {round}");
        }
    }
    let far = [
        Aabb { min: Vec3::ZERO, max: Vec3::ONE },
        Aabb { min: Vec3::splat(100.0), max: Vec3::splat(101.0) },
    ];
    let items = items_of(&far);
    let (b, cb) = bounds_of(&items);
    let binning = Binning::new::<BINS>(&cb, 2);
    let split = Bins::<BINS>::of(&items, &binning).best(&binning, Costs::ITEMS).unwrap();
    assert!(!Costs::ITEMS.always_leaf(2));
    assert!(Costs::ITEMS.pays(split.cost, 2, half_area(&b)));
}

/// The names the command line and the tools take, each read back to its quality.
#[test]
fn quality_names_read_back() {
    let names: Vec<&str> = BuildQuality::ALL.iter().map(|q| q.name()).collect();
    assert_eq!(names, ["fast", "sah", "spatial"]);
    for q in BuildQuality::ALL {
        assert_eq!(BuildQuality::from_name(q.name()), Some(q));
    }
    assert_eq!(BuildQuality::from_name("SAH"), None);
    assert_eq!(BuildQuality::from_name(""), None);
}

/// A mesh's triangles come with its tree in slot order, at every quality and on one thread
/// and two, and (but for spatial splits) in the items' own block: its capacity is the one
/// the items were given room for, an odd count rounded up to even, where a fresh vector
/// would have exactly the slots.
#[test]
fn the_triangles_come_in_slot_order_in_the_items_block() {
    let mut rng = Rng(41);
    let mut tris = random_triangles(&mut rng, 20_001, 10.0, 0.5, false);
    tris[7][1] = Vec3::NAN;
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        for q in [BuildQuality::Fast, BuildQuality::Sah, BuildQuality::Spatial] {
            let (bvh, slots) = pool.install(|| Bvh::build_triangles_in_slots(&tris, q));
            assert_eq!(bvh, pool.install(|| Bvh::build_triangles(&tris, q)), "{q:?}");
            let want: Vec<[Vec3; 3]> = bvh.order.iter().map(|&i| tris[i as usize]).collect();
            assert_eq!(slots, want, "{q:?}, {threads} threads");
            if q != BuildQuality::Spatial {
                assert_eq!(slots.len(), 20_000, "the NaN triangle is left out");
                assert_eq!(slots.capacity(), 20_002, "{q:?}, {threads} threads");
            }
        }
    }
}
