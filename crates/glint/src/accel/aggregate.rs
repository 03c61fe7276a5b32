//! The scene's aggregate: every primitive of a scene behind one closest-hit and one any-hit
//! query, for single rays and for packets of up to [`MAX_PACKET_RAYS`].
//!
//! The bounded primitives sit in ONE binary tree ([`Bvh`], built by the SAH builder over
//! their boxes) whose leaves hold typed items: spheres packed four to a SIMD packet
//! ([`SpherePacket`]), and every other bounded shape one by one, a mesh with its own wide
//! BVH. Any subtree of at most [`LEAF_ITEMS`] primitives is one leaf, so a small scene (the
//! lecture's handful of spheres) is a tree of one leaf: a box test, then every sphere four
//! at a time, which is the plain loop it always was. The unbounded planes are on a side
//! list, tested first as one tight loop, which also lowers `t_max` before the tree is
//! entered.
//!
//! # Which hit wins a tie
//!
//! Of two primitives at exactly the same distance the one of the lower primitive index
//! wins, whatever order they are tested in: the rule of `accel/ties.rs`, with
//! [`tie_bound`] asked of the lowest index a test can report and [`takes_tie`] of the one
//! it did. Within a sphere packet, whose lanes are in primitive order, the nearest lane is
//! the lowest of equals; a mesh keeps the same rule among its own triangles.
//!
//! The leaving rule (skip the surface a ray starts from) is [`admit`]'s, asked for every
//! kind of item.

use super::bvh::{Bvh, MAX_DEPTH, Node, cull_bound, cull_bound4, lanes};
use super::query::{Admit, Leaving, LeavingKind, PrimHit, admit, blocks_admitted, hit_admitted};
use super::rays4::{Rays4, lane_mask};
use super::sphere_packets::{FromLane, FromRays, LANES, SpherePacket};
use super::ties::{takes_tie, tie_bound};
use super::wide::{MAX_PACKET_RAYS, Observer};
use crate::geometry::{Hit, NO_PART, Plane, Shape, Sphere};
use crate::ids::PrimId;
use crate::math::{Aabb, Ray};
use glam::Vec4;

/// Most primitives in one leaf: a subtree of this many or fewer becomes a leaf. Eight is
/// two sphere packets, and the builder's own largest leaf.
pub const LEAF_ITEMS: usize = 8;

/// A primitive that is neither a sphere nor a plane, in a leaf.
#[derive(Clone, Debug)]
struct Item {
    prim: PrimId,
    kind: LeavingKind,
    shape: Shape,
}

/// One leaf: a range of `spheres` and a range of `items`.
#[derive(Clone, Copy, Debug, Default)]
struct Leaf {
    spheres: (u32, u32),
    items: (u32, u32),
}

/// The primitive a ray leaves, if it is a sphere of the tree: its packet, its lane and what
/// the leaving rule admits of it.
#[derive(Clone, Copy, Debug)]
struct FromSphere {
    packet: usize,
    lane: usize,
    admit: Admit,
}

impl FromSphere {
    const NONE: FromSphere = FromSphere { packet: usize::MAX, lane: 0, admit: Admit::All };

    #[inline(always)]
    fn lane_in(&self, packet: usize) -> FromLane {
        (packet == self.packet).then_some((self.lane, self.admit))
    }

    /// Its slot (`packet * LANES + lane`) and whether the ray goes into it, as
    /// [`FromRays`] takes them; `None` for a ray that leaves no sphere.
    #[inline(always)]
    fn slot(&self) -> Option<(u32, bool)> {
        let slot = self.packet.checked_mul(LANES)? + self.lane;
        Some((slot as u32, self.admit == Admit::Exit))
    }
}

/// Every primitive of a scene, ready to be intersected; see the module documentation.
#[derive(Clone, Debug, Default)]
pub struct Aggregate {
    /// The tree over the bounded primitives: a leaf node has `count == 1` and `first` is
    /// its index in `leaves`.
    tree: Bvh,
    leaves: Vec<Leaf>,
    spheres: Vec<SpherePacket>,
    items: Vec<Item>,
    /// The unbounded primitives, tested one by one before the tree.
    planes: Vec<(PrimId, Plane)>,
    /// For each primitive index, `packet * LANES + lane` of its sphere, or `u32::MAX`: a
    /// ray leaving a sphere finds its lane with one load.
    sphere_slot: Vec<u32>,
}

impl Aggregate {
    /// The aggregate of `shapes`, where `shapes[i]` is primitive `i`'s. A shape with empty
    /// or non-finite bounds (an empty mesh) has no place in the tree and is never hit.
    pub fn new<'a>(shapes: impl IntoIterator<Item = &'a Shape>) -> Aggregate {
        let shapes: Vec<&Shape> = shapes.into_iter().collect();
        let mut planes = Vec::new();
        let (mut bounds, mut index) = (Vec::new(), Vec::new());
        for (i, shape) in shapes.iter().enumerate() {
            match (shape, shape.bounds()) {
                (Shape::Plane(p), _) => planes.push((PrimId(i as u32), p.clone())),
                (_, Some(b)) => {
                    bounds.push(b);
                    index.push(i as u32);
                }
                // A bounded shape without bounds: none such today.
                (_, None) => {}
            }
        }
        let built = Bvh::build(&bounds);
        let mut agg =
            Aggregate { planes, sphere_slot: vec![u32::MAX; shapes.len()], ..Aggregate::default() };
        if built.nodes.is_empty() {
            return agg;
        }
        // Items of each subtree, to find the ones small enough to be a leaf.
        let mut below = vec![0usize; built.nodes.len()];
        count_below(&built, 0, &mut below);
        let mut nodes = vec![Node::default(); 2];
        agg.emit(&built, &index, &shapes, &below, 0, 0, &mut nodes);
        let leaves = agg.leaves.len() as u32;
        agg.tree = Bvh { nodes, order: (0..leaves).collect() };
        agg
    }

    /// Writes node `old` of `built` (and what is below it) as node `at` of `nodes`: a
    /// leaf when at most [`LEAF_ITEMS`] primitives are below it.
    #[allow(clippy::too_many_arguments)]
    fn emit(
        &mut self,
        built: &Bvh,
        index: &[u32],
        shapes: &[&Shape],
        below: &[usize],
        old: usize,
        at: usize,
        nodes: &mut Vec<Node>,
    ) {
        let node = &built.nodes[old];
        if below[old] <= LEAF_ITEMS || node.count() > 0 {
            let mut prims = Vec::new();
            gather(built, old, &mut prims);
            let mut prims: Vec<u32> =
                prims.iter().map(|&slot| index[built.order[slot as usize] as usize]).collect();
            // Primitive order within the leaf: the tie rule of the module documentation.
            prims.sort_unstable();
            let leaf = self.leaf(&prims, shapes);
            nodes[at] = Node::new(node.bounds(), leaf, 1);
            return;
        }
        let first = nodes.len();
        nodes.push(Node::default());
        nodes.push(Node::default());
        nodes[at] = Node::new(node.bounds(), first as u32, 0);
        let (l, r) = (node.first() as usize, node.first() as usize + 1);
        self.emit(built, index, shapes, below, l, first, nodes);
        self.emit(built, index, shapes, below, r, first + 1, nodes);
    }

    /// Makes the leaf of primitives `prims` (in the order given) and returns its index.
    fn leaf(&mut self, prims: &[u32], shapes: &[&Shape]) -> u32 {
        let spheres: Vec<(PrimId, &Sphere)> = prims
            .iter()
            .filter_map(|&i| match shapes[i as usize] {
                Shape::Sphere(s) => Some((PrimId(i), s)),
                _ => None,
            })
            .collect();
        let first_packet = self.spheres.len() as u32;
        for chunk in spheres.chunks(LANES) {
            let packet = self.spheres.len();
            for (lane, (prim, _)) in chunk.iter().enumerate() {
                self.sphere_slot[prim.index()] = (packet * LANES + lane) as u32;
            }
            self.spheres.push(SpherePacket::new(chunk));
        }
        let first_item = self.items.len() as u32;
        for &i in prims {
            let shape = shapes[i as usize];
            if !matches!(shape, Shape::Sphere(_)) {
                let kind = LeavingKind::of(shape);
                self.items.push(Item { prim: PrimId(i), kind, shape: shape.clone() });
            }
        }
        self.leaves.push(Leaf {
            spheres: (first_packet, self.spheres.len() as u32),
            items: (first_item, self.items.len() as u32),
        });
        self.leaves.len() as u32 - 1
    }

    /// The bounds of the bounded primitives (empty when there are none).
    pub fn bounds(&self) -> Aabb {
        self.tree.bounds()
    }

    /// Nodes of the tree (a scene of a few primitives has one).
    pub fn nodes(&self) -> usize {
        // Node 1 is never used (siblings are paired from node 2 on; see `Bvh`).
        self.tree.nodes.len().saturating_sub(1)
    }

    /// Leaves of the tree.
    pub fn leaves(&self) -> usize {
        self.leaves.len()
    }

    /// The packet and lane of the sphere a ray leaves, and what the rule admits of it.
    #[inline(always)]
    fn sphere_left(&self, from: Leaving) -> FromSphere {
        match self.sphere_slot.get(from.prim.index()) {
            Some(&slot) if slot != u32::MAX => FromSphere {
                packet: slot as usize / LANES,
                lane: slot as usize % LANES,
                admit: admit(from, from.prim, LeavingKind::Convex),
            },
            _ => FromSphere::NONE,
        }
    }

    /// For a tree that is one leaf: `Some(Some(()))` when the ray enters its box within
    /// `t_max` (counted as a node visit), `Some(None)` when it misses it. `None` for a
    /// tree with inner nodes, which [`Bvh`]'s traversal takes.
    #[inline(always)]
    fn root_leaf<O: Observer>(&self, ray: &Ray, t_max: f32, obs: &mut O) -> Option<Option<()>> {
        let root = self.tree.nodes.first()?;
        if root.count() == 0 {
            return None;
        }
        if self.spheres.len() == 1 && self.items.is_empty() {
            // One sphere packet and nothing else: its own test rejects a ray about as
            // cheaply as the box would (both are one SIMD pass), so the box only adds.
            return Some(Some(()));
        }
        let (o, inv_d) = lanes(ray);
        if root.entry(o, inv_d, cull_bound(t_max)) == f32::INFINITY {
            return Some(None);
        }
        obs.node();
        Some(Some(()))
    }

    /// Every sphere packet and item: the one leaf of a tree of one leaf.
    #[inline(always)]
    fn all(&self) -> Leaf {
        Leaf { spheres: (0, self.spheres.len() as u32), items: (0, self.items.len() as u32) }
    }

    /// The closest hit with `0 < t < t_max`, leaving out the surface the ray starts from.
    /// `ray.d` must be unit length.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32, from: Leaving) -> Option<PrimHit> {
        self.intersect_observed(ray, t_max, from, &mut ())
    }

    /// [`Aggregate::intersect`], telling `obs` of every tree node it visits and every
    /// primitive it tests (a mesh reports its own nodes and triangles; a sphere packet its
    /// spheres). `()` compiles to `intersect`. Inlined like the plain loop it replaces,
    /// which the shading code's hot loops had inline.
    #[inline(always)]
    pub fn intersect_observed<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        from: Leaving,
        obs: &mut O,
    ) -> Option<PrimHit> {
        let mut best: Option<PrimHit> = None;
        let mut t_max = t_max;
        for (i, plane) in &self.planes {
            obs.prims(1);
            if admit(from, *i, LeavingKind::Flat) == Admit::All
                && let Some(hit) = plane.intersect(ray, t_max)
            {
                t_max = hit.t;
                best = Some(PrimHit { prim: *i, hit });
            }
        }
        if self.tree.nodes.is_empty() {
            return best;
        }
        if let Some(leaf) = self.root_leaf(ray, t_max, obs) {
            // A tree of one leaf (a small scene): its box, then its primitives, with no
            // traversal to set up. `None` from `root_leaf` is a root box missed or a
            // root with children.
            return match leaf {
                Some(()) => {
                    let fs = self.sphere_left(from);
                    self.leaf_closest(self.all(), ray, t_max, best, from, fs, obs)
                }
                None => best,
            };
        }
        let fs = self.sphere_left(from);
        self.intersect_tree(ray, t_max, best, from, fs, obs)
    }

    /// The closest hit in a tree with inner nodes. Out of line, so that the small scenes'
    /// query around it stays lean; a traversal dwarfs the call.
    #[inline(never)]
    fn intersect_tree<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        mut best: Option<PrimHit>,
        from: Leaving,
        fs: FromSphere,
        obs: &mut O,
    ) -> Option<PrimHit> {
        self.tree.intersect_reporting(
            ray,
            t_max,
            |leaf, t_max, obs| {
                let leaf = self.leaves[leaf as usize];
                best = self.leaf_closest(leaf, ray, t_max, best, from, fs, obs);
                best.map(|b| b.hit.t)
            },
            obs,
        );
        best
    }

    /// The closest hit of `best` (at `t_max`, or the query's bound where `None`) and leaf
    /// `leaf`'s primitives within `(0, t_max)`, ties going to the lower index.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn leaf_closest<O: Observer>(
        &self,
        leaf: Leaf,
        ray: &Ray,
        mut t_max: f32,
        mut best: Option<PrimHit>,
        from: Leaving,
        fs: FromSphere,
        obs: &mut O,
    ) -> Option<PrimHit> {
        let first = leaf.spheres.0 as usize;
        for (j, p) in self.spheres[first..leaf.spheres.1 as usize].iter().enumerate() {
            let k = first + j;
            obs.prims(p.len());
            let was = best.map(|b| b.prim);
            // Lane 0 holds the packet's lowest index.
            let bound = tie_bound(was, t_max, p.prim(0));
            if let Some((lane, t)) = p.closest(ray, bound, fs.lane_in(k))
                && takes_tie(was, t_max, t, p.prim(lane))
            {
                t_max = t;
                best = Some(PrimHit { prim: p.prim(lane), hit: Hit::at(t) });
            }
        }
        for item in &self.items[leaf.items.0 as usize..leaf.items.1 as usize] {
            let rule = admit(from, item.prim, item.kind);
            let bound = tie_bound(best.map(|b| b.prim), t_max, item.prim);
            let hit = match &item.shape {
                Shape::Mesh(m) => {
                    let skip = rule.skipped_part();
                    m.intersect_observed(ray, bound, skip, obs)
                }
                shape => {
                    obs.prims(1);
                    hit_admitted(shape, ray, bound, rule)
                }
            };
            if let Some(hit) = hit {
                t_max = hit.t;
                best = Some(PrimHit { prim: item.prim, hit });
            }
        }
        best
    }

    /// Whether anything lies on the ray with `0 < t < t_max`, leaving out the surface the
    /// ray starts from; `ray.d` must be unit length.
    #[inline]
    pub fn occluded(&self, ray: &Ray, t_max: f32, from: Leaving) -> bool {
        self.occluded_observed(ray, t_max, from, &mut ())
    }

    /// [`Aggregate::occluded`], telling `obs` of the tree nodes it visits and the
    /// primitives it tests, as [`Aggregate::intersect_observed`] does.
    #[inline(always)]
    pub fn occluded_observed<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        from: Leaving,
        obs: &mut O,
    ) -> bool {
        for (i, plane) in &self.planes {
            obs.prims(1);
            if admit(from, *i, LeavingKind::Flat) == Admit::All
                && plane.intersect(ray, t_max).is_some()
            {
                return true;
            }
        }
        if self.tree.nodes.is_empty() {
            return false;
        }
        if let Some(leaf) = self.root_leaf(ray, t_max, obs) {
            return leaf.is_some_and(|()| {
                let fs = self.sphere_left(from);
                self.leaf_blocks(self.all(), ray, t_max, from, fs, obs)
            });
        }
        let fs = self.sphere_left(from);
        self.occluded_tree(ray, t_max, from, fs, obs)
    }

    /// Any hit in a tree with inner nodes, out of line as [`Aggregate::intersect_tree`].
    #[inline(never)]
    fn occluded_tree<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        from: Leaving,
        fs: FromSphere,
        obs: &mut O,
    ) -> bool {
        self.tree.occluded_reporting(
            ray,
            t_max,
            |leaf, t_max, obs| {
                self.leaf_blocks(self.leaves[leaf as usize], ray, t_max, from, fs, obs)
            },
            obs,
        )
    }

    /// Whether one of leaf `leaf`'s primitives lies on the ray within `(0, t_max)`.
    #[inline(always)]
    fn leaf_blocks<O: Observer>(
        &self,
        leaf: Leaf,
        ray: &Ray,
        t_max: f32,
        from: Leaving,
        fs: FromSphere,
        obs: &mut O,
    ) -> bool {
        let first = leaf.spheres.0 as usize;
        for (j, p) in self.spheres[first..leaf.spheres.1 as usize].iter().enumerate() {
            let k = first + j;
            obs.prims(p.len());
            if p.blocks(ray, t_max, fs.lane_in(k)) {
                return true;
            }
        }
        for item in &self.items[leaf.items.0 as usize..leaf.items.1 as usize] {
            let rule = admit(from, item.prim, item.kind);
            let blocks = match &item.shape {
                Shape::Mesh(m) => {
                    let skip = rule.skipped_part();
                    m.occluded_observed(ray, t_max, skip, obs)
                }
                shape => {
                    obs.prims(1);
                    blocks_admitted(shape, ray, t_max, rule)
                }
            };
            if blocks {
                return true;
            }
        }
        false
    }

    /// The closest hits of a packet of rays that all leave `from` (camera rays leave
    /// [`Leaving::NOTHING`]): `hits[k]` for `rays[k]`, within `(0, t_max)`, as
    /// [`Aggregate::intersect`] finds them (see the module documentation for ties). Up to
    /// [`MAX_PACKET_RAYS`] rays are traced together; more are done in packets of that
    /// many. The planes are tested for every ray, the tree is traversed once per packet
    /// with the mask of the rays still in each box, and a mesh answers all of a leaf's
    /// rays with its own packet query. Coherent rays (a block of camera rays) gain most.
    pub fn intersect_packet(
        &self,
        rays: &[Ray],
        t_max: f32,
        from: Leaving,
        hits: &mut [Option<PrimHit>],
    ) {
        let n = rays.len().min(hits.len());
        for (r, h) in rays[..n].chunks(MAX_PACKET_RAYS).zip(hits[..n].chunks_mut(MAX_PACKET_RAYS)) {
            self.intersect_packet16(r, t_max, from, h);
        }
    }

    fn intersect_packet16(
        &self,
        rays: &[Ray],
        t_max: f32,
        from: Leaving,
        hits: &mut [Option<PrimHit>],
    ) {
        if self.small_packets() {
            return self.intersect_small16(rays, t_max, from, hits);
        }
        if !self.packets_pay() {
            for (ray, hit) in rays.iter().zip(hits) {
                *hit = self.intersect(ray, t_max, from);
            }
            return;
        }
        let n = rays.len();
        let mut t = [t_max; MAX_PACKET_RAYS];
        hits.fill(None);
        for (i, plane) in &self.planes {
            if admit(from, *i, LeavingKind::Flat) != Admit::All {
                continue;
            }
            for k in 0..n {
                if let Some(hit) = plane.intersect(&rays[k], t[k]) {
                    t[k] = hit.t;
                    hits[k] = Some(PrimHit { prim: *i, hit });
                }
            }
        }
        if self.tree.nodes.is_empty() {
            return;
        }
        let fs = self.sphere_left(from);
        let all = ((1u32 << n) - 1) as u16;
        self.traverse_packet(rays, all, &t.clone(), |leaf, mask| {
            let leaf = self.leaves[leaf as usize];
            for s in leaf.spheres.0 as usize..leaf.spheres.1 as usize {
                let p = &self.spheres[s];
                for k in bits(mask) {
                    // As in `leaf_closest`.
                    let was = hits[k].map(|h| h.prim);
                    let bound = tie_bound(was, t[k], p.prim(0));
                    if let Some((lane, tk)) = p.closest(&rays[k], bound, fs.lane_in(s))
                        && takes_tie(was, t[k], tk, p.prim(lane))
                    {
                        t[k] = tk;
                        hits[k] = Some(PrimHit { prim: p.prim(lane), hit: Hit::at(tk) });
                    }
                }
            }
            for item in &self.items[leaf.items.0 as usize..leaf.items.1 as usize] {
                let rule = admit(from, item.prim, item.kind);
                match &item.shape {
                    Shape::Mesh(m) => {
                        let skip = rule.skipped_part();
                        // The rays of the mask side by side, under the largest of their
                        // bounds; a hit beyond a ray's own bound is dropped below.
                        let mut sub = [Ray::new(rays[0].o, rays[0].d); MAX_PACKET_RAYS];
                        let mut which = [0usize; MAX_PACKET_RAYS];
                        let mut m_count = 0;
                        let mut bound = 0.0f32;
                        for k in bits(mask) {
                            sub[m_count] = rays[k];
                            which[m_count] = k;
                            bound = bound.max(tie_bound(hits[k].map(|h| h.prim), t[k], item.prim));
                            m_count += 1;
                        }
                        let mut found = [None; MAX_PACKET_RAYS];
                        m.intersect_packet(&sub[..m_count], bound, skip, &mut found[..m_count]);
                        for (j, hit) in found[..m_count].iter().enumerate() {
                            let k = which[j];
                            let was = hits[k].map(|h| h.prim);
                            if let Some(hit) = hit
                                && hit.t <= t[k]
                                && takes_tie(was, t[k], hit.t, item.prim)
                            {
                                t[k] = hit.t;
                                hits[k] = Some(PrimHit { prim: item.prim, hit: *hit });
                            }
                        }
                    }
                    shape => {
                        for k in bits(mask) {
                            let bound = tie_bound(hits[k].map(|h| h.prim), t[k], item.prim);
                            if let Some(hit) = hit_admitted(shape, &rays[k], bound, rule) {
                                t[k] = hit.t;
                                hits[k] = Some(PrimHit { prim: item.prim, hit });
                            }
                        }
                    }
                }
            }
            t
        });
    }

    /// Whether each ray of a packet is blocked within `(0, t_max[k])`, leaving out the
    /// surface `from[k]` it starts from (shadow rays toward a light from the points of a
    /// block of pixels): `blocked[k]` exactly as [`Aggregate::occluded`] answers. Packets
    /// of up to [`MAX_PACKET_RAYS`], as [`Aggregate::intersect_packet`]; a ray stops being
    /// tested at its first blocker.
    pub fn occluded_packet(
        &self,
        rays: &[Ray],
        t_max: &[f32],
        from: &[Leaving],
        blocked: &mut [bool],
    ) {
        let n = rays.len().min(t_max.len()).min(from.len()).min(blocked.len());
        let chunks = rays[..n]
            .chunks(MAX_PACKET_RAYS)
            .zip(t_max[..n].chunks(MAX_PACKET_RAYS))
            .zip(from[..n].chunks(MAX_PACKET_RAYS))
            .zip(blocked[..n].chunks_mut(MAX_PACKET_RAYS));
        for (((r, t), f), b) in chunks {
            self.occluded_packet16(r, t, f, b);
        }
    }

    fn occluded_packet16(
        &self,
        rays: &[Ray],
        t_max: &[f32],
        from: &[Leaving],
        blocked: &mut [bool],
    ) {
        if self.small_packets() {
            return self.occluded_small16(rays, t_max, from, blocked);
        }
        if !self.packets_pay() {
            for (((ray, &t), &f), b) in rays.iter().zip(t_max).zip(from).zip(blocked) {
                *b = self.occluded(ray, t, f);
            }
            return;
        }
        let n = rays.len();
        blocked.fill(false);
        let mut open = ((1u32 << n) - 1) as u16;
        for (i, plane) in &self.planes {
            for k in bits(open) {
                if admit(from[k], *i, LeavingKind::Flat) == Admit::All
                    && plane.intersect(&rays[k], t_max[k]).is_some()
                {
                    blocked[k] = true;
                    open &= !(1 << k);
                }
            }
        }
        if self.tree.nodes.is_empty() || open == 0 {
            return;
        }
        let mut fs = [FromSphere::NONE; MAX_PACKET_RAYS];
        for k in 0..n {
            fs[k] = self.sphere_left(from[k]);
        }
        // A blocked ray's bound drops to 0, so that no box takes it in again.
        let mut bound = [0.0f32; MAX_PACKET_RAYS];
        for k in bits(open) {
            bound[k] = t_max[k];
        }
        self.traverse_packet(rays, open, &bound.clone(), |leaf, mask| {
            let leaf = self.leaves[leaf as usize];
            let mut mask = mask;
            for s in leaf.spheres.0 as usize..leaf.spheres.1 as usize {
                let p = &self.spheres[s];
                for k in bits(mask) {
                    if p.blocks(&rays[k], t_max[k], fs[k].lane_in(s)) {
                        mask &= !(1 << k);
                        blocked[k] = true;
                        bound[k] = 0.0;
                    }
                }
            }
            for item in &self.items[leaf.items.0 as usize..leaf.items.1 as usize] {
                if mask == 0 {
                    break;
                }
                match &item.shape {
                    Shape::Mesh(m) => {
                        // The rays that do not leave this mesh, as one packet; those that
                        // do skip their own triangle, one by one.
                        let mut sub = [Ray::new(rays[0].o, rays[0].d); MAX_PACKET_RAYS];
                        let mut sub_t = [0.0f32; MAX_PACKET_RAYS];
                        let mut which = [0usize; MAX_PACKET_RAYS];
                        let mut m_count = 0;
                        for k in bits(mask) {
                            match admit(from[k], item.prim, item.kind) {
                                Admit::AllBut(part) => {
                                    if m.occluded(&rays[k], t_max[k], part) {
                                        mask &= !(1 << k);
                                        blocked[k] = true;
                                        bound[k] = 0.0;
                                    }
                                }
                                _ => {
                                    sub[m_count] = rays[k];
                                    sub_t[m_count] = t_max[k];
                                    which[m_count] = k;
                                    m_count += 1;
                                }
                            }
                        }
                        let mut found = [false; MAX_PACKET_RAYS];
                        if m_count > 0 {
                            m.occluded_packet(
                                &sub[..m_count],
                                &sub_t[..m_count],
                                NO_PART,
                                &mut found[..m_count],
                            );
                        }
                        for (j, &hit) in found[..m_count].iter().enumerate() {
                            if hit {
                                let k = which[j];
                                mask &= !(1 << k);
                                blocked[k] = true;
                                bound[k] = 0.0;
                            }
                        }
                    }
                    shape => {
                        for k in bits(mask) {
                            let rule = admit(from[k], item.prim, item.kind);
                            if blocks_admitted(shape, &rays[k], t_max[k], rule) {
                                mask &= !(1 << k);
                                blocked[k] = true;
                                bound[k] = 0.0;
                            }
                        }
                    }
                }
            }
            bound
        });
    }

    /// Whether Whitted's packets of camera and shadow rays ([`crate::Packets::Auto`]) take
    /// less time than the same rays one by one, as measured (README, "Speed"): for a tree
    /// of one leaf of spheres (and any planes), whose packets go four rays at a time, and
    /// for a tree with inner nodes, whose boxes a packet tests once for all its rays. A
    /// tree of one leaf with other shapes answers its packets ray by ray, and one holding
    /// a mesh saves less in the mesh's packet query than the packet path spends gathering
    /// its hits (the teapot, 5% slower).
    pub fn packets_save(&self) -> bool {
        self.small_packets() || self.leaves.len() > 1
    }

    /// Whether a packet is traced four rays at a time ([`Aggregate::intersect_small16`]):
    /// a tree of one leaf of spheres and nothing else bounded, the lecture's small scenes.
    #[inline(always)]
    fn small_packets(&self) -> bool {
        self.leaves.len() == 1 && self.items.is_empty() && !self.spheres.is_empty()
    }

    /// [`Aggregate::intersect_packet16`] for a tree of one leaf of spheres: the planes, the
    /// leaf's box and its spheres each tested four rays at a time ([`Rays4`]), with the
    /// same arithmetic per ray as the single-ray query, so the same hits bit for bit. A
    /// group of four with at most [`SPARSE`] rays in the box tests them ray by ray.
    fn intersect_small16(
        &self,
        rays: &[Ray],
        t_max: f32,
        from: Leaving,
        hits: &mut [Option<PrimHit>],
    ) {
        let fs = self.sphere_left(from);
        // Every ray of the packet leaves the same sphere, if any, the same way.
        let from_rays = FromRays::new([fs.slot(); LANES]);
        let root = self.tree.nodes[0].bounds();
        let planes_admitted: SmallPlanes = self
            .planes
            .iter()
            .filter(|(i, _)| admit(from, *i, LeavingKind::Flat) == Admit::All)
            .collect();
        for (rays, hits) in rays.chunks(4).zip(hits.chunks_mut(4)) {
            let r4 = Rays4::gather(rays, 0);
            let live_bits = (1u32 << rays.len()) - 1;
            let live = lane_mask(live_bits);
            let mut t = Vec4::splat(t_max);
            let mut prim = [u32::MAX; LANES];
            // The planes in primitive order per ray.
            for (i, plane) in &planes_admitted {
                let (meets, at) = r4.plane(plane.normal, plane.offset, live, t);
                t = Vec4::select(meets, at, t);
                let meets = meets.bitmask();
                for (lane, p) in prim.iter_mut().enumerate() {
                    if meets & (1 << lane) != 0 {
                        *p = i.0;
                    }
                }
            }
            let inside = r4.enter(&root, cull_bound4(t)).bitmask() & live_bits;
            let alone = inside.count_ones() <= SPARSE;
            if !alone {
                for (s, p) in self.spheres.iter().enumerate() {
                    p.closest4((s * LANES) as u32, &r4, inside, &from_rays, &mut t, &mut prim);
                }
            }
            let t = t.to_array();
            for (lane, hit) in hits.iter_mut().enumerate() {
                *hit = (prim[lane] != u32::MAX)
                    .then(|| PrimHit { prim: PrimId(prim[lane]), hit: Hit::at(t[lane]) });
                if alone && inside & (1 << lane) != 0 {
                    // The single-ray query's own leaf, below the plane it may have hit.
                    let (ray, t) = (&rays[lane], t[lane]);
                    *hit = self.leaf_closest(self.all(), ray, t, *hit, from, fs, &mut ());
                }
            }
        }
    }

    /// [`Aggregate::occluded_packet16`] for a tree of one leaf of spheres, four rays at a
    /// time as [`Aggregate::intersect_small16`].
    fn occluded_small16(
        &self,
        rays: &[Ray],
        t_max: &[f32],
        from: &[Leaving],
        blocked: &mut [bool],
    ) {
        let root = self.tree.nodes[0].bounds();
        let groups = rays.chunks(4).zip(t_max.chunks(4)).zip(from.chunks(4));
        for (((rays, t_max), from), blocked) in groups.zip(blocked.chunks_mut(4)) {
            let r4 = Rays4::gather(rays, 0);
            let mut padded = [0.0f32; 4];
            padded[..rays.len()].copy_from_slice(t_max);
            let t = Vec4::from_array(padded);
            // The rays not blocked so far.
            let mut open = (1u32 << rays.len()) - 1;
            for (i, plane) in &self.planes {
                // The rays that do not leave this plane.
                let mut live = 0;
                for (k, f) in from.iter().enumerate() {
                    if admit(*f, *i, LeavingKind::Flat) == Admit::All {
                        live |= 1 << k;
                    }
                }
                let (meets, _) = r4.plane(plane.normal, plane.offset, lane_mask(live & open), t);
                open &= !meets.bitmask();
            }
            let inside = open & r4.enter(&root, cull_bound4(t)).bitmask();
            if inside == 0 {
                // Nothing to ask of the spheres.
            } else if inside.count_ones() > SPARSE {
                let leaving = FromRays::new(std::array::from_fn(|k| {
                    from.get(k).and_then(|f| self.sphere_left(*f).slot())
                }));
                let mut live = inside;
                for (s, p) in self.spheres.iter().enumerate() {
                    live &= !p.blocks4((s * LANES) as u32, &r4, live, &leaving, t);
                    if live == 0 {
                        break;
                    }
                }
                open &= !(inside & !live);
            } else {
                for k in bits(inside as u16) {
                    // The single-ray query's own leaf.
                    let fs = self.sphere_left(from[k]);
                    if self.leaf_blocks(self.all(), &rays[k], t_max[k], from[k], fs, &mut ()) {
                        open &= !(1 << k);
                    }
                }
            }
            for (k, b) in blocked.iter_mut().enumerate() {
                *b = open & (1 << k) == 0;
            }
        }
    }

    /// Whether tracing rays together can save anything: a tree with inner nodes (whose
    /// boxes a packet tests once for all its rays) or a mesh (whose own packet query does).
    /// A tree of one leaf with shapes other than spheres tests every primitive per ray
    /// either way, and its packets are answered ray by ray, which measured faster; one of
    /// spheres alone goes four rays at a time ([`Aggregate::small_packets`]).
    #[inline(always)]
    fn packets_pay(&self) -> bool {
        self.leaves.len() > 1 || self.items.iter().any(|i| matches!(i.shape, Shape::Mesh(_)))
    }

    /// Traverses the tree once for a packet: `leaf(index, mask)` is called for
    /// every leaf some ray of `mask` enters closer than its bound, with the mask of those
    /// rays, and returns the rays' bounds after it (lowered by the hits it found). A
    /// node's box is tested for each ray of its mask as the node is taken off the stack,
    /// against the ray's bound then, so that a box behind a ray's hit drops that ray.
    /// Children are visited nearer first along the first ray of the mask.
    #[inline(always)]
    fn traverse_packet(
        &self,
        rays: &[Ray],
        mask: u16,
        bounds: &[f32; MAX_PACKET_RAYS],
        mut leaf: impl FnMut(u32, u16) -> [f32; MAX_PACKET_RAYS],
    ) {
        // Boxes are tested against the rays' bounds raised by `cull_bound`, made anew only
        // when a leaf lowers the bounds.
        let mut cull = bounds.map(cull_bound);
        let mut prep = [(glam::Vec4::ZERO, glam::Vec4::ZERO); MAX_PACKET_RAYS];
        for k in bits(mask) {
            prep[k] = lanes(&rays[k]);
        }
        let nodes = &self.tree.nodes;
        if nodes[0].count() > 0 {
            // A tree of one leaf: its box for each ray, then the leaf, no stack.
            let mut inside = 0u16;
            for k in bits(mask) {
                if nodes[0].entry(prep[k].0, prep[k].1, cull[k]) != f32::INFINITY {
                    inside |= 1 << k;
                }
            }
            if inside != 0 {
                leaf(nodes[0].first(), inside);
            }
            return;
        }
        let mut stack = [(0u32, 0u16); MAX_DEPTH + 4];
        stack[0] = (0, mask);
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let (index, mask) = stack[sp];
            let node = &nodes[index as usize];
            let mut inside = 0u16;
            for k in bits(mask) {
                if node.entry(prep[k].0, prep[k].1, cull[k]) != f32::INFINITY {
                    inside |= 1 << k;
                }
            }
            if inside == 0 {
                continue;
            }
            if node.count() > 0 {
                cull = leaf(node.first(), inside).map(cull_bound);
                continue;
            }
            let (l, r) = (node.first(), node.first() + 1);
            let lead = inside.trailing_zeros() as usize;
            let centre = |i: u32| {
                let b = nodes[i as usize].bounds();
                b.min + b.max
            };
            // The nearer child goes on top of the stack.
            let (near, far) =
                if (centre(r) - centre(l)).dot(rays[lead].d) < 0.0 { (r, l) } else { (l, r) };
            stack[sp] = (far, inside);
            stack[sp + 1] = (near, inside);
            sp += 2;
        }
    }
}

/// Planes a packet's rays do not leave, in primitive order.
type SmallPlanes<'a> = smallvec::SmallVec<[&'a (PrimId, Plane); 4]>;

/// In a group of four rays of a small scene's packet ([`Aggregate::intersect_small16`]),
/// the most rays in the leaf's box that are tested ray by ray (each against four spheres
/// at once) rather than four rays at a time, which pays only when most lanes are live.
const SPARSE: u32 = 1;

/// The indices of the set bits of `mask`, lowest first.
#[inline(always)]
fn bits(mask: u16) -> impl Iterator<Item = usize> {
    let mut m = mask;
    std::iter::from_fn(move || {
        (m != 0).then(|| {
            let k = m.trailing_zeros() as usize;
            m &= m - 1;
            k
        })
    })
}

/// `below[i]`: the items in node `i`'s subtree of `bvh`.
fn count_below(bvh: &Bvh, i: usize, below: &mut [usize]) -> usize {
    let n = &bvh.nodes[i];
    let count = if n.count() > 0 {
        n.count() as usize
    } else {
        count_below(bvh, n.first() as usize, below)
            + count_below(bvh, n.first() as usize + 1, below)
    };
    below[i] = count;
    count
}

/// The item slots of node `i`'s subtree of `bvh`.
fn gather(bvh: &Bvh, i: usize, out: &mut Vec<u32>) {
    let n = &bvh.nodes[i];
    if n.count() > 0 {
        out.extend(n.first()..n.first() + n.count());
    } else {
        gather(bvh, n.first() as usize, out);
        gather(bvh, n.first() as usize + 1, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::TraversalStats;
    use crate::math::Vec3;

    /// Five spheres in a row along x (centres x = 0..4, radius 0.4, on y = 0) and the
    /// plane y = -1.
    fn row() -> Aggregate {
        let mut shapes: Vec<Shape> = (0..5)
            .map(|i| Shape::Sphere(Sphere::new(Vec3::new(i as f32, 0.0, 0.0), 0.4)))
            .collect();
        shapes.push(Shape::Plane(Plane::new(Vec3::Y, 1.0)));
        Aggregate::new(&shapes)
    }

    #[test]
    fn a_small_scene_is_one_leaf_and_its_queries_count_what_they_test() {
        let agg = row();
        assert_eq!((agg.nodes(), agg.leaves()), (1, 1));
        // Down the -z axis through sphere 2: the plane, the leaf, its 4 + 1 spheres.
        let ray = Ray::new(Vec3::new(2.0, 0.0, 5.0), Vec3::NEG_Z);
        let mut stats = TraversalStats::default();
        let hit = agg.intersect_observed(&ray, f32::INFINITY, Leaving::NOTHING, &mut stats);
        assert_eq!(hit.map(|h| h.prim), Some(PrimId(2)));
        assert!((hit.unwrap().hit.t - 4.6).abs() < 1e-6);
        assert_eq!(stats, TraversalStats { nodes: 1, prims: 6 });
        // Any hit: the plane (missed, the ray is parallel to it), the leaf, then the first
        // packet (spheres 0-3) blocks: 1 + 4 tests, the second packet untested.
        let mut stats = TraversalStats::default();
        assert!(agg.occluded_observed(&ray, f32::INFINITY, Leaving::NOTHING, &mut stats));
        assert_eq!(stats, TraversalStats { nodes: 1, prims: 5 });
        // Straight down onto the plane between two spheres: it blocks first, before the
        // tree is entered.
        let down = Ray::new(Vec3::new(2.5, 3.0, 0.0), Vec3::NEG_Y);
        let mut stats = TraversalStats::default();
        assert!(agg.occluded_observed(&down, f32::INFINITY, Leaving::NOTHING, &mut stats));
        assert_eq!(stats, TraversalStats { nodes: 0, prims: 1 });
        let hit = agg.intersect(&down, f32::INFINITY, Leaving::NOTHING).unwrap();
        assert_eq!((hit.prim, hit.hit.t), (PrimId(5), 4.0));
        // Leaving the plane upward: it is skipped; leaving sphere 2 inward along -z: its
        // exit, 0.8 further.
        let from_plane = Leaving { prim: PrimId(5), inward: false, part: 0 };
        let up = Ray::new(Vec3::new(2.5, -1.0, 0.0), Vec3::Y);
        assert!(agg.intersect(&up, f32::INFINITY, from_plane).is_none());
        let into = Ray::new(Vec3::new(2.0, 0.0, 0.4), Vec3::NEG_Z);
        let from_sphere = Leaving { prim: PrimId(2), inward: true, part: 0 };
        let exit = agg.intersect(&into, f32::INFINITY, from_sphere).unwrap();
        assert_eq!(exit.prim, PrimId(2));
        assert!((exit.hit.t - 0.8).abs() < 1e-6);
    }

    #[test]
    fn a_leaf_of_one_sphere_packet_is_tested_without_its_box() {
        // Four spheres and a plane, as the default scene: one packet, no box test.
        let mut shapes: Vec<Shape> = (0..4)
            .map(|i| Shape::Sphere(Sphere::new(Vec3::new(i as f32, 0.0, 0.0), 0.4)))
            .collect();
        shapes.push(Shape::Plane(Plane::new(Vec3::Y, 1.0)));
        let agg = Aggregate::new(&shapes);
        // Far above the spheres, away from them: the packet rejects it itself.
        let miss = Ray::new(Vec3::new(0.0, 5.0, 5.0), Vec3::NEG_Z);
        let mut stats = TraversalStats::default();
        assert!(
            agg.intersect_observed(&miss, f32::INFINITY, Leaving::NOTHING, &mut stats).is_none()
        );
        assert_eq!(stats, TraversalStats { nodes: 0, prims: 5 });
        let mut stats = TraversalStats::default();
        assert!(!agg.occluded_observed(&miss, f32::INFINITY, Leaving::NOTHING, &mut stats));
        assert_eq!(stats, TraversalStats { nodes: 0, prims: 5 });
        // Through sphere 3 along -z, and blocked by it.
        let ray = Ray::new(Vec3::new(3.0, 0.0, 5.0), Vec3::NEG_Z);
        let hit = agg.intersect(&ray, f32::INFINITY, Leaving::NOTHING).unwrap();
        assert_eq!(hit.prim, PrimId(3));
        assert!((hit.hit.t - 4.6).abs() < 1e-6);
        assert!(agg.occluded(&ray, 4.7, Leaving::NOTHING));
        assert!(!agg.occluded(&ray, 4.5, Leaving::NOTHING));
    }

    #[test]
    fn packets_are_chosen_for_a_leaf_of_spheres_and_for_a_tree() {
        // A leaf of spheres (and a plane): four rays at a time.
        assert!(row().packets_save());
        // The same leaf with a quad in it: its packets would be answered ray by ray.
        let mut shapes: Vec<Shape> = vec![Shape::Sphere(Sphere::new(Vec3::ZERO, 1.0))];
        shapes.push(Shape::Quad(crate::geometry::Quad::new(Vec3::ONE, Vec3::X, Vec3::Y).unwrap()));
        let leaf = Aggregate::new(&shapes);
        assert_eq!(leaf.leaves(), 1);
        assert!(!leaf.packets_save());
        // Enough of the same for inner nodes, whose boxes a packet tests once.
        let shapes: Vec<Shape> = (0..40)
            .map(|i| match i % 2 {
                0 => Shape::Sphere(Sphere::new(Vec3::new(i as f32, 0.0, 0.0), 0.4)),
                _ => Shape::Quad(
                    crate::geometry::Quad::new(Vec3::new(i as f32, 0.0, 0.0), Vec3::X, Vec3::Y)
                        .unwrap(),
                ),
            })
            .collect();
        let tree = Aggregate::new(&shapes);
        assert!(tree.leaves() > 1);
        assert!(tree.packets_save());
        // Planes alone: no tree, nothing to share.
        assert!(!Aggregate::new(&[Shape::Plane(Plane::new(Vec3::Y, 1.0))]).packets_save());
    }

    #[test]
    fn a_large_scene_is_a_tree_of_small_leaves_with_every_primitive_in_one() {
        // 200 spheres on a grid: more than a leaf holds.
        let shapes: Vec<Shape> = (0..200)
            .map(|i| {
                let c = Vec3::new((i % 20) as f32, (i / 20) as f32, 0.0);
                Shape::Sphere(Sphere::new(c, 0.3))
            })
            .collect();
        let agg = Aggregate::new(&shapes);
        assert!(agg.leaves() > 200 / LEAF_ITEMS);
        let mut seen = vec![0; 200];
        for leaf in &agg.leaves {
            let n: u32 =
                (leaf.spheres.0..leaf.spheres.1).map(|k| agg.spheres[k as usize].len()).sum();
            assert!(n as usize <= LEAF_ITEMS);
            for k in leaf.spheres.0..leaf.spheres.1 {
                for lane in 0..LANES {
                    let p = agg.spheres[k as usize].prim(lane);
                    if p != PrimId(u32::MAX) {
                        seen[p.index()] += 1;
                    }
                }
            }
        }
        assert!(seen.iter().all(|&k| k == 1));
        // Each sphere hit straight on from the front, through the tree.
        for (i, s) in shapes.iter().enumerate() {
            let Shape::Sphere(s) = s else { unreachable!() };
            let ray = Ray::new(s.center + Vec3::Z * 5.0, Vec3::NEG_Z);
            let hit = agg.intersect(&ray, f32::INFINITY, Leaving::NOTHING).unwrap();
            assert_eq!(hit.prim, PrimId(i as u32));
            assert!((hit.hit.t - 4.7).abs() < 1e-5);
        }
    }
}
