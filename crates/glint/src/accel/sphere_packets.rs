//! Spheres tested four at a time: their centres and radii stored as structure-of-arrays in
//! SIMD lanes (glam's `Vec4`, SSE on x86_64), so one ray meets four spheres in the
//! instructions a scalar test spends on one. The Whitted scenes of the lecture are mostly
//! spheres, and this is their hot loop.

use crate::geometry::{Hit, Sphere};
use crate::ids::PrimId;
use crate::math::Ray;
use crate::scene::{Leaving, PrimHit};
use glam::{BVec4A, Vec4};

const LANES: usize = 4;

#[derive(Clone, Debug)]
struct Packet {
    cx: Vec4,
    cy: Vec4,
    cz: Vec4,
    r2: Vec4,
    /// Primitive index of each lane; `u32::MAX` in unused lanes (which have `r2 = -1`,
    /// so their discriminant is negative and they never hit).
    prim: [u32; LANES],
}

/// All spheres of a scene, in packets of four.
#[derive(Clone, Debug, Default)]
pub struct SpherePackets {
    packets: Vec<Packet>,
    /// For each primitive index, `packet * LANES + lane` of its sphere, or `u32::MAX`:
    /// a ray leaving a sphere finds its lane with one load instead of a search per packet.
    slot_of: Vec<u32>,
}

/// The per-lane roots of one packet, as bit masks and lanes.
struct Roots {
    /// The hit each lane reports: the near root, or the far one from inside.
    t: Vec4,
    /// The far root: where a ray that starts on the sphere going in leaves it.
    exit: Vec4,
    /// Lanes whose `t` lies in `(0, t_max)`.
    valid: u32,
    /// Lanes whose `exit` lies in `(0, t_max)`.
    exit_valid: u32,
}

impl SpherePackets {
    /// Packs `(primitive index, sphere)` pairs in the order given.
    pub fn new<'a>(spheres: impl IntoIterator<Item = (u32, &'a Sphere)>) -> SpherePackets {
        let spheres: Vec<(u32, &Sphere)> = spheres.into_iter().collect();
        let mut slot_of = Vec::new();
        for (slot, &(prim, _)) in spheres.iter().enumerate() {
            if slot_of.len() <= prim as usize {
                slot_of.resize(prim as usize + 1, u32::MAX);
            }
            slot_of[prim as usize] = slot as u32;
        }
        let packets = spheres
            .chunks(LANES)
            .map(|chunk| {
                let mut c = [[0.0f32; LANES]; 4];
                let mut prim = [u32::MAX; LANES];
                c[3] = [-1.0; LANES];
                for (lane, (index, s)) in chunk.iter().enumerate() {
                    c[0][lane] = s.center.x;
                    c[1][lane] = s.center.y;
                    c[2][lane] = s.center.z;
                    c[3][lane] = s.radius * s.radius;
                    prim[lane] = *index;
                }
                Packet {
                    cx: Vec4::from(c[0]),
                    cy: Vec4::from(c[1]),
                    cz: Vec4::from(c[2]),
                    r2: Vec4::from(c[3]),
                    prim,
                }
            })
            .collect();
        SpherePackets { packets, slot_of }
    }

    pub fn is_empty(&self) -> bool {
        self.packets.is_empty()
    }

    /// The packet and lane of the sphere a ray leaves, or `(usize::MAX, 0)`.
    #[inline(always)]
    fn leaving_slot(&self, from: Leaving) -> (usize, usize) {
        match self.slot_of.get(from.prim.index()) {
            Some(&slot) if slot != u32::MAX => (slot as usize / LANES, slot as usize % LANES),
            _ => (usize::MAX, 0),
        }
    }

    /// The roots of `|o + t d - c|^2 = r^2` for a unit `d`, with the same precautions as
    /// [`Sphere`]'s scalar test: the discriminant from the closest approach, the second
    /// root by Vieta. Lanes that miss, or whose hit is outside `(0, t_max)`, are cleared
    /// from `valid`.
    #[inline(always)]
    fn roots(p: &Packet, ray: &Ray, t_max: f32) -> Option<Roots> {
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
        Some(Roots { t, exit: far, valid: valid.bitmask(), exit_valid: exit_ok.bitmask() })
    }

    /// Lowers `t_max` and sets `best` for every sphere hit closer than `t_max`.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: &mut f32, from: Leaving, best: &mut Option<PrimHit>) {
        let (from_packet, lane) = self.leaving_slot(from);
        for (k, p) in self.packets.iter().enumerate() {
            let Some(r) = Self::roots(p, ray, *t_max) else { continue };
            let mut t = r.t;
            let mut valid = r.valid;
            if k == from_packet {
                // Leaving this sphere: outward it cannot be hit again, inward only where
                // the ray exits.
                valid &= !(1 << lane);
                if from.inward && r.exit_valid & (1 << lane) != 0 {
                    valid |= 1 << lane;
                    t[lane] = r.exit[lane];
                }
            }
            if valid == 0 {
                continue;
            }
            // The nearest valid lane, found without leaving the SIMD registers.
            let mask = BVec4A::new(valid & 1 != 0, valid & 2 != 0, valid & 4 != 0, valid & 8 != 0);
            let candidates = Vec4::select(mask, t, Vec4::INFINITY);
            let nearest = candidates.min_element();
            let lane = candidates.cmpeq(Vec4::splat(nearest)).bitmask().trailing_zeros() as usize;
            *t_max = nearest;
            *best = Some(PrimHit { prim: PrimId(p.prim[lane]), hit: Hit::at(nearest) });
        }
    }

    /// Whether any sphere lies on the ray within `(0, t_max)`. Only whether a root falls
    /// in the interval matters, so both roots come from the plain formula: no division,
    /// no choice between them.
    #[inline]
    pub fn occluded(&self, ray: &Ray, t_max: f32, from: Leaving) -> bool {
        let (from_packet, lane) = self.leaving_slot(from);
        let (dx, dy, dz) = (Vec4::splat(ray.d.x), Vec4::splat(ray.d.y), Vec4::splat(ray.d.z));
        let (t_lo, t_hi) = (Vec4::ZERO, Vec4::splat(t_max));
        for (k, p) in self.packets.iter().enumerate() {
            let ocx = Vec4::splat(ray.o.x) - p.cx;
            let ocy = Vec4::splat(ray.o.y) - p.cy;
            let ocz = Vec4::splat(ray.o.z) - p.cz;
            let half_b = ocx * dx + ocy * dy + ocz * dz;
            let (lx, ly, lz) = (ocx - dx * half_b, ocy - dy * half_b, ocz - dz * half_b);
            let disc = p.r2 - (lx * lx + ly * ly + lz * lz);
            let meets = disc.cmpge(Vec4::ZERO);
            if !meets.any() {
                continue;
            }
            let sq = disc.max(Vec4::ZERO).sqrt();
            let (near, far) = (-half_b - sq, -half_b + sq);
            let near_in = near.cmpgt(t_lo) & near.cmplt(t_hi);
            let far_in = meets & far.cmpgt(t_lo) & far.cmplt(t_hi);
            let mut valid = ((meets & near_in) | far_in).bitmask();
            if k == from_packet {
                valid &= !(1 << lane);
                if from.inward {
                    valid |= far_in.bitmask() & (1 << lane);
                }
            }
            if valid != 0 {
                return true;
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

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
        let packets = SpherePackets::new(spheres.iter().enumerate().map(|(i, s)| (i as u32, s)));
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
            let mut best = None;
            let mut t = t_max;
            packets.intersect(&ray, &mut t, Leaving::NOTHING, &mut best);
            match (expected, best) {
                (None, None) => {}
                (Some((i, te)), Some(b)) => {
                    assert_eq!(PrimId(i), b.prim);
                    assert!((te - b.hit.t).abs() <= 1e-5 * te.max(1.0), "{te} vs {}", b.hit.t);
                }
                (e, b) => panic!("scalar {e:?}, packet {b:?} for {ray:?}"),
            }
            assert_eq!(expected.is_some(), packets.occluded(&ray, t_max, Leaving::NOTHING));
        }
    }

    #[test]
    fn leaving_a_sphere_skips_it_or_finds_its_exit() {
        let s = Sphere::new(Vec3::new(0.0, 0.0, -3.0), 1.0);
        let packets = SpherePackets::new([(5, &s)]);
        let out = Ray::new(Vec3::new(0.0, 0.0, -2.0), Vec3::Z);
        let (mut t, mut best) = (f32::INFINITY, None);
        packets.intersect(
            &out,
            &mut t,
            Leaving { prim: PrimId(5), inward: false, part: 0 },
            &mut best,
        );
        assert!(best.is_none());
        assert!(!packets.occluded(
            &out,
            f32::INFINITY,
            Leaving { prim: PrimId(5), inward: false, part: 0 }
        ));
        let into = Ray::new(Vec3::new(0.0, 0.0, -2.0), Vec3::NEG_Z);
        packets.intersect(
            &into,
            &mut t,
            Leaving { prim: PrimId(5), inward: true, part: 0 },
            &mut best,
        );
        assert!((best.unwrap().hit.t - 2.0).abs() < 1e-6);
        assert!(packets.occluded(
            &into,
            f32::INFINITY,
            Leaving { prim: PrimId(5), inward: true, part: 0 }
        ));
    }
}
