//! Spheres tested four at a time: their centres and radii stored as structure-of-arrays in
//! SIMD lanes (glam's `Vec4`, SSE on x86_64), so one ray meets four spheres in the
//! instructions a scalar test spends on one. The Whitted scenes of the lecture are mostly
//! spheres, and this is their hot loop.

use super::query::Admit;
use super::rays4::{Rays4, lane_mask};
use crate::geometry::Sphere;
use crate::ids::PrimId;
use crate::math::Ray;
use glam::{BVec4A, Vec4};

/// Spheres per packet.
pub(super) const LANES: usize = 4;

/// Four spheres of one leaf of the aggregate.
#[derive(Clone, Debug)]
pub(super) struct SpherePacket {
    cx: Vec4,
    cy: Vec4,
    cz: Vec4,
    r2: Vec4,
    /// Primitive index of each lane; `u32::MAX` in unused lanes (which have `r2 = -1`,
    /// so their discriminant is negative and they never hit).
    prim: [u32; LANES],
}

/// The lane of a packet that holds the sphere a ray leaves, and what the leaving rule
/// lets the ray take of it ([`super::query::admit`]).
pub(super) type FromLane = Option<(usize, Admit)>;

/// The per-lane roots of one packet, as bit masks and lanes.
struct Roots {
    /// The hit each lane reports: the near root, or the far one from inside.
    t: Vec4,
    /// The far root: where a ray that starts on the sphere going in leaves it.
    exit: Vec4,
    /// Lanes whose `t` lies in `(0, t_max)`.
    valid: BVec4A,
    /// Lanes whose `exit` lies in `(0, t_max)`.
    exit_valid: BVec4A,
}

impl SpherePacket {
    /// Packs up to [`LANES`] `(primitive, sphere)` pairs, in the order given.
    pub(super) fn new(spheres: &[(PrimId, &Sphere)]) -> SpherePacket {
        debug_assert!(spheres.len() <= LANES);
        let mut c = [[0.0f32; LANES]; 4];
        let mut prim = [u32::MAX; LANES];
        c[3] = [-1.0; LANES];
        for (lane, (index, s)) in spheres.iter().take(LANES).enumerate() {
            c[0][lane] = s.center.x;
            c[1][lane] = s.center.y;
            c[2][lane] = s.center.z;
            c[3][lane] = s.radius * s.radius;
            prim[lane] = index.0;
        }
        SpherePacket {
            cx: Vec4::from(c[0]),
            cy: Vec4::from(c[1]),
            cz: Vec4::from(c[2]),
            r2: Vec4::from(c[3]),
            prim,
        }
    }

    /// The primitive in `lane`.
    #[inline(always)]
    pub(super) fn prim(&self, lane: usize) -> PrimId {
        PrimId(self.prim[lane])
    }

    /// Spheres in the packet (the rest are padding).
    #[inline(always)]
    pub(super) fn len(&self) -> u32 {
        self.prim.iter().filter(|&&p| p != u32::MAX).count() as u32
    }

    /// The roots of `|o + t d - c|^2 = r^2` for a unit `d`, with the same precautions as
    /// [`Sphere`]'s scalar test: the discriminant from the closest approach, the second
    /// root by Vieta. Lanes that miss, or whose hit is outside `(0, t_max)`, are cleared
    /// from `valid`.
    #[inline(always)]
    fn roots(&self, ray: &Ray, t_max: f32) -> Option<Roots> {
        let p = self;
        let (dx, dy, dz) = (Vec4::splat(ray.d.x), Vec4::splat(ray.d.y), Vec4::splat(ray.d.z));
        let ocx = Vec4::splat(ray.o.x) - p.cx;
        let ocy = Vec4::splat(ray.o.y) - p.cy;
        let ocz = Vec4::splat(ray.o.z) - p.cz;
        let half_b = ocx * dx + ocy * dy + ocz * dz;
        let c = ocx * ocx + ocy * ocy + ocz * ocz - p.r2;
        let (lx, ly, lz) = (ocx - dx * half_b, ocy - dy * half_b, ocz - dz * half_b);
        let disc = p.r2 - (lx * lx + ly * ly + lz * lz);
        let meets = disc.cmpge(Vec4::ZERO);
        if !meets.any() {
            return None;
        }
        let q = -(half_b + disc.max(Vec4::ZERO).sqrt().copysign(half_b));
        let (ta, tb) = (q, c / q);
        let (near, far) = (ta.min(tb), ta.max(tb));
        let t = Vec4::select(near.cmpgt(Vec4::ZERO), near, far);
        let t_max = Vec4::splat(t_max);
        let valid: BVec4A = meets & t.cmpgt(Vec4::ZERO) & t.cmplt(t_max);
        let exit_ok: BVec4A = meets & far.cmpgt(Vec4::ZERO) & far.cmplt(t_max);
        Some(Roots { t, exit: far, valid, exit_valid: exit_ok })
    }

    /// The nearest sphere hit within `(0, t_max)`, as `(lane, t)`: of equal distances the
    /// lowest lane. `from` is the lane the ray leaves, if it is in this packet.
    #[inline(always)]
    pub(super) fn closest(&self, ray: &Ray, t_max: f32, from: FromLane) -> Option<(usize, f32)> {
        let r = self.roots(ray, t_max)?;
        let (mut t, mut valid) = (r.t, r.valid);
        // The masks stay SIMD masks throughout: rebuilding one from bits cost about a
        // dozen instructions at every packet a ray met.
        if let Some((lane, admit)) = from {
            let this = lane_mask(1 << lane);
            match admit {
                Admit::All => {}
                // The far root only: where the ray leaves the sphere it entered.
                Admit::Exit => {
                    t = Vec4::select(this, r.exit, t);
                    valid = (valid & !this) | (r.exit_valid & this);
                }
                _ => valid &= !this,
            }
        }
        if !valid.any() {
            return None;
        }
        // The nearest valid lane, found without leaving the SIMD registers.
        let candidates = Vec4::select(valid, t, Vec4::INFINITY);
        let nearest = candidates.min_element();
        let lane = candidates.cmpeq(Vec4::splat(nearest)).bitmask().trailing_zeros() as usize;
        Some((lane, nearest))
    }

    /// Whether any sphere of the packet lies on the ray within `(0, t_max)`. Only whether
    /// a root falls in the interval matters, so both roots come from the plain formula: no
    /// division, no choice between them.
    #[inline(always)]
    pub(super) fn blocks(&self, ray: &Ray, t_max: f32, from: FromLane) -> bool {
        let p = self;
        let (dx, dy, dz) = (Vec4::splat(ray.d.x), Vec4::splat(ray.d.y), Vec4::splat(ray.d.z));
        let (t_lo, t_hi) = (Vec4::ZERO, Vec4::splat(t_max));
        let ocx = Vec4::splat(ray.o.x) - p.cx;
        let ocy = Vec4::splat(ray.o.y) - p.cy;
        let ocz = Vec4::splat(ray.o.z) - p.cz;
        let half_b = ocx * dx + ocy * dy + ocz * dz;
        let (lx, ly, lz) = (ocx - dx * half_b, ocy - dy * half_b, ocz - dz * half_b);
        let disc = p.r2 - (lx * lx + ly * ly + lz * lz);
        let meets = disc.cmpge(Vec4::ZERO);
        if !meets.any() {
            return false;
        }
        let sq = disc.max(Vec4::ZERO).sqrt();
        let (near, far) = (-half_b - sq, -half_b + sq);
        let near_in = near.cmpgt(t_lo) & near.cmplt(t_hi);
        let far_in = meets & far.cmpgt(t_lo) & far.cmplt(t_hi);
        let mut valid = ((meets & near_in) | far_in).bitmask();
        if let Some((lane, admit)) = from {
            match admit {
                Admit::All => {}
                Admit::Exit => {
                    valid &= !(1 << lane);
                    valid |= far_in.bitmask() & (1 << lane);
                }
                _ => valid &= !(1 << lane),
            }
        }
        valid != 0
    }
}

/// Of four rays side by side, the sphere each leaves, in SIMD lanes so that each sphere
/// finds the rays that leave it with one compare: `slot` is the sphere's slot in the
/// aggregate (`packet * LANES + lane`) as a float, -1 for a ray that leaves no sphere, and
/// `inward` whether the ray goes into it (only its far root counts, [`Admit::Exit`]) or out
/// of it (none of it does). Slots are exact as floats below 2^24; the small scenes that use
/// this have a tree of one leaf, at most `LEAF_ITEMS` spheres.
#[derive(Clone, Copy, Debug)]
pub(super) struct FromRays {
    slot: Vec4,
    inward: BVec4A,
}

impl FromRays {
    /// For each ray, the slot of the sphere it leaves and whether it goes into it.
    #[inline(always)]
    pub(super) fn new(rays: [Option<(u32, bool)>; LANES]) -> FromRays {
        let slot = rays.map(|r| r.map_or(-1.0, |(slot, _)| slot as f32));
        let inward = rays.map(|r| r.is_some_and(|(_, inward)| inward));
        FromRays { slot: Vec4::from_array(slot), inward: BVec4A::from_array(inward) }
    }

    /// The rays that go into the sphere of `slot`, and those that leave it outward.
    #[inline(always)]
    fn at(&self, slot: u32) -> (BVec4A, BVec4A) {
        let leaving = self.slot.cmpeq(Vec4::splat(slot as f32));
        (leaving & self.inward, leaving & !self.inward)
    }
}

impl SpherePacket {
    /// Sphere `lane` against four rays, as `roots` and `blocks` begin for one ray: for
    /// `oc = o - c`, `half_b = oc . d`, `c = |oc|^2 - r^2` and the discriminant from the
    /// closest approach, `r^2 - |oc - d half_b|^2`. `None` for a padding lane.
    #[inline(always)]
    fn approach4(&self, lane: usize, r: &Rays4) -> Option<(Vec4, Vec4, Vec4)> {
        if self.prim[lane] == u32::MAX {
            return None;
        }
        let r2 = Vec4::splat(self.r2[lane]);
        let ocx = r.ox - Vec4::splat(self.cx[lane]);
        let ocy = r.oy - Vec4::splat(self.cy[lane]);
        let ocz = r.oz - Vec4::splat(self.cz[lane]);
        let half_b = ocx * r.dx + ocy * r.dy + ocz * r.dz;
        let c = ocx * ocx + ocy * ocy + ocz * ocz - r2;
        let (lx, ly, lz) = (ocx - r.dx * half_b, ocy - r.dy * half_b, ocz - r.dz * half_b);
        let disc = r2 - (lx * lx + ly * ly + lz * lz);
        Some((half_b, c, disc))
    }

    /// [`SpherePacket::closest`] for the rays `live` (a bit mask) of `r` at once, each
    /// below its own bound `t[k]`: where a sphere is hit closer, `t[k]` and `prim[k]` take
    /// its distance and primitive. Spheres are tried in lane order and a hit must be
    /// strictly closer, so of equal distances the lowest lane wins, as in `closest`; each
    /// lane's arithmetic is `roots`' own, operation for operation, so the distances are
    /// the same bit for bit.
    #[inline(always)]
    pub(super) fn closest4(
        &self,
        first_slot: u32,
        r: &Rays4,
        live: u32,
        from: &FromRays,
        t: &mut Vec4,
        prim: &mut [u32; LANES],
    ) {
        // The primitive of each ray's closest hit so far, as the bits of a float lane, so
        // that a hit replaces it with the same select as its distance.
        let mut ids = Vec4::from_array(prim.map(f32::from_bits));
        for j in 0..LANES {
            let Some((half_b, c, disc)) = self.approach4(j, r) else { break };
            let (exit, skip) = from.at(first_slot + j as u32);
            let meets = disc.cmpge(Vec4::ZERO) & lane_mask(live) & !skip;
            if !meets.any() {
                continue;
            }
            let q = -(half_b + disc.max(Vec4::ZERO).sqrt().copysign(half_b));
            let (ta, tb) = (q, c / q);
            let (near, far) = (ta.min(tb), ta.max(tb));
            let hit = Vec4::select(near.cmpgt(Vec4::ZERO), near, far);
            // Rays going into this sphere from its surface take its far root only.
            let hit = Vec4::select(exit, far, hit);
            let closer = hit.cmpgt(Vec4::ZERO) & hit.cmplt(*t) & meets;
            // As close as the hit so far, of a higher index (a plane's), it goes to this
            // sphere: the tie rule of `aggregate.rs`. Exact ties are rare, so it is one
            // compare unless there is one.
            let tie = (hit.cmpgt(Vec4::ZERO) & hit.cmpeq(*t) & meets).bitmask();
            let closer = if tie != 0 { closer | self.takes_ties(j, tie, ids) } else { closer };
            *t = Vec4::select(closer, hit, *t);
            ids = Vec4::select(closer, Vec4::splat(f32::from_bits(self.prim[j])), ids);
        }
        *prim = ids.to_array().map(f32::to_bits);
    }

    /// Of the rays `tie` whose hit so far (primitive `ids`, as float bits; `u32::MAX` for
    /// none, whose distance is the query's bound) is exactly as close as sphere `j`'s,
    /// those whose primitive has a higher index than the sphere's.
    #[cold]
    fn takes_ties(&self, j: usize, tie: u32, ids: Vec4) -> glam::BVec4A {
        let ids = ids.to_array().map(f32::to_bits);
        let mut taken = 0;
        for (lane, &id) in ids.iter().enumerate() {
            if tie & (1 << lane) != 0 && id != u32::MAX && self.prim[j] < id {
                taken |= 1 << lane;
            }
        }
        lane_mask(taken)
    }

    /// [`SpherePacket::blocks`] for the rays `live` of `r` at once, each within its own
    /// `(0, t_max[k])`: the bit mask of the rays some sphere of the packet blocks, with
    /// `blocks`' arithmetic lane for lane.
    #[inline(always)]
    pub(super) fn blocks4(
        &self,
        first_slot: u32,
        r: &Rays4,
        live: u32,
        from: &FromRays,
        t_max: Vec4,
    ) -> u32 {
        let mut open = lane_mask(live);
        for j in 0..LANES {
            let Some((half_b, _, disc)) = self.approach4(j, r) else { break };
            let (exit, skip) = from.at(first_slot + j as u32);
            let meets = disc.cmpge(Vec4::ZERO) & open & !skip;
            if !meets.any() {
                continue;
            }
            let sq = disc.max(Vec4::ZERO).sqrt();
            let (near, far) = (-half_b - sq, -half_b + sq);
            let far_in = far.cmpgt(Vec4::ZERO) & far.cmplt(t_max);
            let near_in = near.cmpgt(Vec4::ZERO) & near.cmplt(t_max) & !exit;
            open &= !((near_in | far_in) & meets);
            if !open.any() {
                break;
            }
        }
        live & !open.bitmask()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    /// The closest hit of `packets` in order, as the aggregate's leaves take them.
    fn closest(
        packets: &[SpherePacket],
        ray: &Ray,
        t_max: f32,
        from: FromLane,
    ) -> Option<(PrimId, f32)> {
        let (mut t, mut best) = (t_max, None);
        for (k, p) in packets.iter().enumerate() {
            if let Some((lane, tk)) = p.closest(ray, t, if k == 0 { from } else { None }) {
                t = tk;
                best = Some((p.prim(lane), tk));
            }
        }
        best
    }

    /// Random spheres and rays: the packets must agree with the scalar test, lane by lane.
    #[test]
    fn packets_agree_with_the_scalar_sphere_test() {
        let mut state = 0x1234_5678u32;
        let mut rnd = move || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state as f32 / u32::MAX as f32
        };
        let spheres: Vec<Sphere> = (0..7)
            .map(|_| {
                Sphere::new(
                    Vec3::new(rnd() * 8.0 - 4.0, rnd() * 8.0 - 4.0, rnd() * 8.0 - 4.0),
                    0.2 + rnd(),
                )
            })
            .collect();
        let pairs: Vec<(PrimId, &Sphere)> =
            spheres.iter().enumerate().map(|(i, s)| (PrimId(i as u32), s)).collect();
        let packets: Vec<SpherePacket> = pairs.chunks(LANES).map(SpherePacket::new).collect();
        assert_eq!(packets.iter().map(SpherePacket::len).collect::<Vec<_>>(), [4, 3]);
        for _ in 0..20_000 {
            let o = Vec3::new(rnd() * 10.0 - 5.0, rnd() * 10.0 - 5.0, rnd() * 10.0 - 5.0);
            let d = Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize();
            let ray = Ray::new(o, d);
            let t_max = rnd() * 12.0;
            let expected = spheres
                .iter()
                .enumerate()
                .filter_map(|(i, s)| s.intersect(&ray, t_max).map(|h| (i as u32, h.t)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            match (expected, closest(&packets, &ray, t_max, None)) {
                (None, None) => {}
                (Some((i, te)), Some((prim, t))) => {
                    assert_eq!(PrimId(i), prim);
                    assert!((te - t).abs() <= 1e-5 * te.max(1.0), "{te} vs {t}");
                }
                (e, b) => panic!("scalar {e:?}, packet {b:?} for {ray:?}"),
            }
            let blocked = packets.iter().any(|p| p.blocks(&ray, t_max, None));
            assert_eq!(expected.is_some(), blocked);
        }
    }

    /// Four rays at a time against one packet: the distance and the sphere each ray's own
    /// test finds, bit for bit, for every rule a ray can leave a lane of the packet under.
    #[test]
    fn four_rays_at_a_time_find_what_each_ray_finds_alone() {
        let mut rng = crate::test_rng::Rng(0x9e37_79b9);
        let mut rnd = move || rng.next();
        let spheres: Vec<Sphere> = (0..3)
            .map(|_| Sphere::new(Vec3::new(rnd() * 4.0 - 2.0, rnd() * 4.0 - 2.0, 0.0), 0.3 + rnd()))
            .collect();
        let pairs: Vec<(PrimId, &Sphere)> =
            spheres.iter().enumerate().map(|(i, s)| (PrimId(i as u32 + 7), s)).collect();
        let packet = SpherePacket::new(&pairs);
        let (mut hits, mut blocks) = (0, 0);
        for _ in 0..20_000 {
            let rays: Vec<Ray> = (0..4)
                .map(|_| {
                    let o = Vec3::new(rnd() * 8.0 - 4.0, rnd() * 8.0 - 4.0, rnd() * 4.0 - 2.0);
                    Ray::new(o, Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize())
                })
                .collect();
            let bound: Vec<f32> = (0..4).map(|_| rnd() * 10.0).collect();
            let live = (rnd() * 16.0) as u32 & 0xF;
            // Each ray leaves nothing, or lane 1 inward (its exit) or outward (skipped).
            let rules: Vec<FromLane> = (0..4)
                .map(|_| match (rnd() * 3.0) as u32 {
                    0 => None,
                    1 => Some((1, Admit::Exit)),
                    _ => Some((1, Admit::Nothing)),
                })
                .collect();
            // The packet's first slot is 4 (the aggregate's second packet).
            let from = FromRays::new(std::array::from_fn(|k| {
                rules[k].map(|(lane, admit)| (4 + lane as u32, admit == Admit::Exit))
            }));
            let r4 = Rays4::gather(&rays, 0);
            let mut t = Vec4::from_slice(&bound);
            let mut prim = [u32::MAX; LANES];
            packet.closest4(4, &r4, live, &from, &mut t, &mut prim);
            let t4 = Vec4::from_slice(&bound);
            let blocked = packet.blocks4(4, &r4, live, &from, t4);
            for k in 0..4 {
                let alone = if live & (1 << k) != 0 {
                    packet.closest(&rays[k], bound[k], rules[k])
                } else {
                    None
                };
                let four = (prim[k] != u32::MAX).then(|| (prim[k], t[k].to_bits()));
                let expected = alone.map(|(lane, tk)| (packet.prim(lane).0, tk.to_bits()));
                assert_eq!(four, expected, "ray {k} {:?}", rays[k]);
                let blocks_alone =
                    live & (1 << k) != 0 && packet.blocks(&rays[k], bound[k], rules[k]);
                assert_eq!(blocked & (1 << k) != 0, blocks_alone, "ray {k} {:?}", rays[k]);
                hits += usize::from(alone.is_some());
                blocks += usize::from(blocks_alone);
            }
        }
        assert!(hits > 2_000 && blocks > 2_000, "{hits} hits, {blocks} blocked");
    }

    #[test]
    fn leaving_a_sphere_skips_it_or_finds_its_exit() {
        let s = Sphere::new(Vec3::new(0.0, 0.0, -3.0), 1.0);
        let packets = [SpherePacket::new(&[(PrimId(5), &s)])];
        // Leaving outward (the rule admits nothing of it): no hit.
        let out = Ray::new(Vec3::new(0.0, 0.0, -2.0), Vec3::Z);
        assert!(closest(&packets, &out, f32::INFINITY, Some((0, Admit::Nothing))).is_none());
        assert!(!packets[0].blocks(&out, f32::INFINITY, Some((0, Admit::Nothing))));
        // Leaving inward: the exit, 2 away, whichever root the plain test would take.
        let into = Ray::new(Vec3::new(0.0, 0.0, -2.0), Vec3::NEG_Z);
        let (prim, t) = closest(&packets, &into, f32::INFINITY, Some((0, Admit::Exit))).unwrap();
        assert_eq!(prim, PrimId(5));
        assert!((t - 2.0).abs() < 1e-6);
        assert!(packets[0].blocks(&into, f32::INFINITY, Some((0, Admit::Exit))));
        assert!(!packets[0].blocks(&into, 1.5, Some((0, Admit::Exit))));
    }
}
