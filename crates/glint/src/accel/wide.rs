//! Wide BVHs over triangles: BVH4 and BVH8 collapsed from the binary [`Bvh`](super::Bvh), with the
//! triangles of each leaf packed eight to a [`TriPacket`].
//!
//! A [`WideNode`] keeps the boxes of its `N` children as structure-of-arrays (`lo[axis]`,
//! `hi[axis]`, `N` lanes each), so that one pass of `N`-lane arithmetic tests the ray
//! against every child. The hit children are visited nearest first: their entry
//! distances and indices, packed into one `u64` key each, are pushed onto a compact stack
//! and sorted there, the nearest on top; a popped entry whose distance is beyond the
//! closest hit found since is skipped. The box test is the fused slab test of
//! `accel/slab.rs` where the CPU has FMA, the binary tree's unfused one elsewhere: the same
//! one as the binary traversal's, ray for ray.
//!
//! The collapse from the binary tree, and the packing of the leaves' triangles, are in
//! `accel/collapse.rs`.
//!
//! The triangle test is the watertight test of [`RayTri`](crate::geometry::RayTri), eight
//! lanes at a time (AVX; SSE and NEON test a packet in two halves of four), computing the same numbers in the same order (no fused multiply-add,
//! the same `f64` recomputation of edge functions that are exactly zero): the wide
//! traversal finds the same hits as the binary one, bit for bit, and keeps its
//! watertightness.
//!
//! The code is written once, generic over the width, in plain lane loops; [`Isa`]
//! instantiates it inside functions compiled for SSE4.1, AVX2+FMA (with POPCNT, BMI1/2 and
//! LZCNT, which every AVX2 CPU has) and AVX-512, chosen at
//! run time with `is_x86_feature_detected!` (the compiler vectorises the lane loops for
//! each), and for the build's baseline everywhere else (SSE2 on x86_64, NEON on aarch64).
//! Fused multiply-adds are never formed by the compiler on its own (the box test's are
//! written out, `f32::mul_add`), so every path gives the same results.

use super::bvh::cull_bound;
use super::slab::{self, Fused, distance};
use super::ties::{just_above, takes_tie};
use crate::geometry::{Hit, Shear};
use crate::math::{Aabb, Ray, Vec3, gamma};
use std::mem::MaybeUninit;
use std::sync::atomic::{AtomicU8, Ordering};

/// Triangles per packet: one AVX vector of 8 lanes (two SSE vectors). Eight rather than
/// four since the build prices leaves by the packet: leaves of up to 8 triangles are one
/// test, and `glint bench` ran 5-10% more rays per second on the bunny (3,556 BVH8 nodes
/// instead of 4,353, the same 3.9 MiB).
pub const PACKET: usize = 8;

/// Deepest wide node a traversal can meet; a deeper collapse is refused (the binary
/// build stops at depth 61, so this never happens with it).
pub(super) const MAX_WIDE_DEPTH: usize = 64;

/// Traversal stack entries: at most `N` per level on the way down, `N <= 8`.
const STACK: usize = MAX_WIDE_DEPTH * 8;
const _: () = assert!(STACK.is_power_of_two());

/// Child code of an unused lane.
pub(super) const EMPTY: u32 = LEAF;
/// Set in the child code of a leaf: bits 28..31 hold its packet count (1..=7), bits
/// 0..28 its first packet.
pub(super) const LEAF: u32 = 1 << 31;
pub(super) const LEAF_PACKETS_SHIFT: u32 = 28;
pub(super) const MAX_LEAF_PACKETS: usize = 7;
pub(super) const MAX_PACKETS: usize = 1 << LEAF_PACKETS_SHIFT;
/// Most wide nodes: a packet traversal names a leaf by its parent and lane, `parent << 3 |
/// lane`, below [`LEAF`].
pub(super) const MAX_NODES: usize = 1 << 28;

/// The conservative rounding of the slab test's exit distance, as in [`Bvh`](super::Bvh).
const ROUND_UP: f32 = 1.0 + 2.0 * gamma(3);

/// An inner node of `N` children: their boxes as structure-of-arrays and their codes
/// (an inner node's index, a leaf's packets, or [`EMPTY`], whose box is inverted so that
/// no ray enters it).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct WideNode<const N: usize> {
    pub lo: [[f32; N]; 3],
    pub hi: [[f32; N]; 3],
    pub child: [u32; N],
}

impl<const N: usize> WideNode<N> {
    pub(super) const EMPTY: WideNode<N> = WideNode {
        lo: [[f32::INFINITY; N]; 3],
        hi: [[f32::NEG_INFINITY; N]; 3],
        child: [EMPTY; N],
    };

    pub(super) fn set(&mut self, lane: usize, b: &Aabb, code: u32) {
        for axis in 0..3 {
            self.lo[axis][lane] = b.min[axis];
            self.hi[axis][lane] = b.max[axis];
        }
        self.child[lane] = code;
    }
}

/// Eight triangles: `v[3 * vertex + axis][lane]`, and the mesh slot of each lane
/// (`u32::MAX` for padding, whose vertices are NaN).
///
/// 320 bytes aligned to 64, so that a packet is exactly five cache lines, the lines
/// [`prefetch`] fetches. Aligned to 32 only (the AVX loads' need), a vector of packets
/// started on a line or half-way through one as the allocator placed it (half-way in two
/// of three builds of Sponza in one `glint bench`), and every packet then spanned six.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub struct TriPacket {
    pub v: [[f32; PACKET]; 9],
    pub slot: [u32; PACKET],
}

const _: () = assert!(size_of::<TriPacket>() == 5 * 64 && align_of::<TriPacket>() == 64);

impl PartialEq for TriPacket {
    /// Bit for bit, so that NaN padding compares equal.
    fn eq(&self, other: &TriPacket) -> bool {
        self.slot == other.slot
            && self
                .v
                .iter()
                .flatten()
                .zip(other.v.iter().flatten())
                .all(|(a, b)| a.to_bits() == b.to_bits())
    }
}

/// Counts of one traversal: wide nodes visited (each tests all its children's boxes at
/// once) and triangles tested (padding lanes not counted).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraversalStats {
    pub nodes: u64,
    pub prims: u64,
}

impl std::ops::AddAssign for TraversalStats {
    fn add_assign(&mut self, o: TraversalStats) {
        self.nodes += o.nodes;
        self.prims += o.prims;
    }
}

/// What a traversal reports as it goes; `()` reports nothing and costs nothing.
pub trait Observer {
    fn node(&mut self);
    fn prims(&mut self, n: u32);
}

impl Observer for () {
    #[inline(always)]
    fn node(&mut self) {}
    #[inline(always)]
    fn prims(&mut self, _: u32) {}
}

impl Observer for TraversalStats {
    #[inline(always)]
    fn node(&mut self) {
        self.nodes += 1;
    }
    #[inline(always)]
    fn prims(&mut self, n: u32) {
        self.prims += u64::from(n);
    }
}

/// Which triangle hits count, asked in the leaves after the triangle test: [`AllHits`]
/// (the plain queries, where the filter compiles away), or an alpha cut-out that drops
/// hits on its holes so the ray goes on past them.
pub trait HitFilter {
    /// Whether the hit on the triangle at `slot`, barycentrics `(b1, b2)`, counts.
    fn keep(&self, slot: u32, b1: f32, b2: f32) -> bool;

    /// The lanes of a packet's hit `mask` whose hits count.
    #[inline(always)]
    fn lanes(
        &self,
        mask: u32,
        slot: &[u32; PACKET],
        b1: &[f32; PACKET],
        b2: &[f32; PACKET],
    ) -> u32 {
        let (mut kept, mut rest) = (mask, mask);
        while rest != 0 {
            let l = rest.trailing_zeros() as usize;
            rest &= rest - 1;
            if !self.keep(slot[l], b1[l], b2[l]) {
                kept &= !(1 << l);
            }
        }
        kept
    }
}

/// Every hit counts.
pub struct AllHits;

impl HitFilter for AllHits {
    #[inline(always)]
    fn keep(&self, _: u32, _: f32, _: f32) -> bool {
        true
    }
    #[inline(always)]
    fn lanes(&self, mask: u32, _: &[u32; PACKET], _: &[f32; PACKET], _: &[f32; PACKET]) -> u32 {
        mask
    }
}

/// The paths this CPU runs: bit `isa as u8` for each, and [`FOUND_ALL`] once they have
/// been found (0 before).
static FOUND: AtomicU8 = AtomicU8::new(0);
const FOUND_ALL: u8 = 1 << 7;

/// The instruction sets the traversal is compiled for, best last.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Isa {
    /// The build's baseline (SSE2 on x86_64, NEON on aarch64, plain scalar elsewhere).
    Baseline,
    Sse41,
    Avx2,
    /// AVX-512 F/VL/BW/DQ: the same lane loops, with 32 vector registers and mask compares.
    Avx512,
}

impl Isa {
    pub const ALL: [Isa; 4] = [Isa::Baseline, Isa::Sse41, Isa::Avx2, Isa::Avx512];

    /// Whether this CPU can run the path, found once: the feature tests of AVX-512 are
    /// ten atomic loads and branches.
    #[inline]
    pub fn supported(self) -> bool {
        let found = match FOUND.load(Ordering::Relaxed) {
            0 => Isa::find(),
            found => found,
        };
        found & (1 << self as u8) != 0
    }

    /// Whether the path is known to run on this CPU: one load, and `false` until a first
    /// [`Isa::supported`] has found the paths. What every traversal's dispatch
    /// ([`by_isa!`]) asks: unlike `supported`, it has no call to make, so the dispatch
    /// keeps no registers across one and jumps to its path.
    #[inline(always)]
    fn known(self) -> bool {
        FOUND.load(Ordering::Relaxed) & (1 << self as u8) != 0
    }

    /// Finds the paths this CPU runs, into [`FOUND`]. Threads that race here find the same.
    #[cold]
    #[inline(never)]
    fn find() -> u8 {
        let found = Isa::ALL
            .into_iter()
            .filter(|i| i.detect())
            .fold(FOUND_ALL, |found, i| found | 1 << i as u8);
        FOUND.store(found, Ordering::Relaxed);
        found
    }

    fn detect(self) -> bool {
        match self {
            Isa::Baseline => true,
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Isa::Sse41 => std::arch::is_x86_feature_detected!("sse4.1"),
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            // Every CPU with AVX2 and FMA (Intel Haswell, AMD Zen and later) also has the
            // bit instructions, which count and find the hit children in one instruction.
            Isa::Avx2 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
                    && std::arch::is_x86_feature_detected!("popcnt")
                    && std::arch::is_x86_feature_detected!("bmi1")
                    && std::arch::is_x86_feature_detected!("bmi2")
                    && std::arch::is_x86_feature_detected!("lzcnt")
            }
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Isa::Avx512 => {
                std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512vl")
                    && std::arch::is_x86_feature_detected!("avx512bw")
                    && std::arch::is_x86_feature_detected!("avx512dq")
                    && Isa::Avx2.detect()
            }
            #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
            _ => false,
        }
    }

    /// The best path this CPU runs, found once.
    pub fn best() -> Isa {
        static BEST: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
        *BEST.get_or_init(|| {
            Isa::ALL.into_iter().rev().find(|i| i.supported()).unwrap_or(Isa::Baseline)
        })
    }

    /// The widths of wide node that suit the path: 8 where registers are 8 lanes wide.
    pub fn width(self) -> usize {
        if self >= Isa::Avx2 { 8 } else { 4 }
    }

    pub fn name(self) -> &'static str {
        match self {
            Isa::Baseline => "baseline",
            Isa::Sse41 => "sse4.1",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
    }

    /// The path named `name` (as [`Isa::name`] writes it).
    pub fn from_name(name: &str) -> Option<Isa> {
        Isa::ALL.into_iter().find(|i| i.name() == name)
    }
}

/// A wide BVH of `N`-child nodes over a mesh's triangles (root at node 0).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WideBvh<const N: usize> {
    pub nodes: Vec<WideNode<N>>,
    pub packets: Vec<TriPacket>,
    /// Per axis, the greatest magnitude of a box plane: what bounds the rounding error
    /// of the fused slab test (`accel/slab.rs`), taken from the binary tree's root box so
    /// that the binary traversal uses the same constants.
    pub reach: [f32; 3],
}

/// Runs traversal `$name` on the widest instruction set `$isa` allows and the CPU has:
/// `x86::$name_avx512`, `_avx2` or `_sse41` (each compiled with its features), else the
/// portable `$portable`; the value is the traversal's. One dispatch for every traversal,
/// single rays and packets.
macro_rules! by_isa {
    ($isa:expr, $avx512:ident, $avx2:ident, $sse41:ident, ($($arg:expr),*), $portable:expr) => {{
        let isa: Isa = $isa;
        // SAFETY: each path runs only where `Isa::supported` found its features.
        match isa {
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Isa::Avx512 if isa.known() => unsafe { x86::$avx512($($arg),*) },
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Isa::Avx2 if isa.known() => unsafe { x86::$avx2($($arg),*) },
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Isa::Sse41 if isa.known() => unsafe { x86::$sse41($($arg),*) },
            // The baseline, a path this CPU lacks, and the first query of a run, before
            // the paths are known: out of line (`portable`), where the paths are found.
            _ => $portable,
        }
    }};
}

impl<const N: usize> WideBvh<N> {
    /// Bytes of the nodes and packets.
    pub fn memory(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<WideNode<N>>()
            + self.packets.len() * std::mem::size_of::<TriPacket>()
    }

    /// The closest hit with `0 < t < t_max` on any triangle but the one at slot `skip`,
    /// on the path `isa` (which must be [`Isa::supported`]; an unsupported one falls back
    /// to the baseline), reporting to `obs`.
    #[inline]
    pub fn intersect<O: Observer>(
        &self,
        isa: Isa,
        ray: &Ray,
        t_max: f32,
        skip: u32,
        obs: &mut O,
    ) -> Option<Hit> {
        self.intersect_filtered(isa, ray, t_max, skip, &AllHits, obs)
    }

    /// [`WideBvh::intersect`] counting only the hits `filter` keeps.
    #[inline(always)]
    pub fn intersect_filtered<F: HitFilter, O: Observer>(
        &self,
        isa: Isa,
        ray: &Ray,
        t_max: f32,
        skip: u32,
        filter: &F,
        obs: &mut O,
    ) -> Option<Hit> {
        by_isa!(
            isa,
            closest_avx512,
            closest_avx2,
            closest_sse41,
            (self, ray, t_max, skip, filter, obs),
            portable::closest(isa, self, ray, t_max, skip, filter, obs)
        )
    }

    /// Whether any triangle but the one at `skip` lies on the ray within `(0, t_max)`.
    #[inline]
    pub fn occluded<O: Observer>(
        &self,
        isa: Isa,
        ray: &Ray,
        t_max: f32,
        skip: u32,
        obs: &mut O,
    ) -> bool {
        self.occluded_filtered(isa, ray, t_max, skip, &AllHits, obs)
    }

    /// [`WideBvh::occluded`] counting only the hits `filter` keeps.
    #[inline(always)]
    pub fn occluded_filtered<F: HitFilter, O: Observer>(
        &self,
        isa: Isa,
        ray: &Ray,
        t_max: f32,
        skip: u32,
        filter: &F,
        obs: &mut O,
    ) -> bool {
        by_isa!(
            isa,
            any_avx512,
            any_avx2,
            any_sse41,
            (self, ray, t_max, skip, filter, obs),
            portable::any(isa, self, ray, t_max, skip, filter, obs)
        )
    }
}

/// The traversals on the build's baseline, out of line. They are the fallback arm of every
/// dispatch ([`by_isa!`]); inlined there, their bodies made each query save six registers
/// and reserve a frame of up to 3 KiB before it jumped to its SIMD path, some 20
/// instructions of every ray. Called, the dispatch is a few loads, compares and a jump.
mod portable {
    use super::*;

    /// Whether `isa` was asked for before the paths were known and runs here: the query
    /// is then dispatched again, to it.
    #[inline(always)]
    fn found_now(isa: Isa) -> bool {
        isa != Isa::Baseline && !isa.known() && isa.supported()
    }

    #[inline(never)]
    pub(super) fn closest<const N: usize, O: Observer, F: HitFilter>(
        isa: Isa,
        bvh: &WideBvh<N>,
        ray: &Ray,
        t_max: f32,
        skip: u32,
        filter: &F,
        obs: &mut O,
    ) -> Option<Hit> {
        if found_now(isa) {
            return bvh.intersect_filtered(isa, ray, t_max, skip, filter, obs);
        }
        super::closest::<Portable, N, O, F>(bvh, ray, t_max, skip, filter, obs)
    }

    #[inline(never)]
    pub(super) fn any<const N: usize, O: Observer, F: HitFilter>(
        isa: Isa,
        bvh: &WideBvh<N>,
        ray: &Ray,
        t_max: f32,
        skip: u32,
        filter: &F,
        obs: &mut O,
    ) -> bool {
        if found_now(isa) {
            return bvh.occluded_filtered(isa, ray, t_max, skip, filter, obs);
        }
        super::any::<Portable, N, O, F>(bvh, ray, t_max, skip, filter, obs)
    }

    /// The packet traversals on the baseline: `false` where they trace nothing, as the
    /// paths' (the caller then takes the rays one by one).
    #[inline(never)]
    pub(super) fn closest_packet<const N: usize, F: HitFilter>(
        isa: Isa,
        bvh: &WideBvh<N>,
        rays: &[Ray],
        t_max: f32,
        skip: u32,
        filter: &F,
        hits: &mut [Option<Hit>],
    ) -> bool {
        if found_now(isa) {
            return bvh.dispatch_closest_packet(isa, rays, t_max, skip, filter, hits);
        }
        super::closest_packet::<Portable, N, F>(bvh, rays, t_max, skip, filter, hits)
    }

    #[inline(never)]
    pub(super) fn any_packet<const N: usize, F: HitFilter>(
        isa: Isa,
        bvh: &WideBvh<N>,
        rays: &[Ray],
        t_max: &[f32],
        skip: u32,
        filter: &F,
        blocked: &mut [bool],
    ) -> bool {
        if found_now(isa) {
            return bvh.dispatch_any_packet(isa, rays, t_max, skip, filter, blocked);
        }
        super::any_packet::<Portable, N, F>(bvh, rays, t_max, skip, filter, blocked)
    }
}

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
mod x86 {
    //! The generic traversal compiled for each instruction set. Callers must have checked
    //! the features (`Isa::supported`).
    use super::*;

    macro_rules! paths {
        ($closest:ident, $any:ident, $kernels:ty, $features:literal) => {
            #[target_feature(enable = $features)]
            pub(super) unsafe fn $closest<const N: usize, O: Observer, F: HitFilter>(
                bvh: &WideBvh<N>,
                ray: &Ray,
                t_max: f32,
                skip: u32,
                filter: &F,
                obs: &mut O,
            ) -> Option<Hit> {
                closest::<$kernels, N, O, F>(bvh, ray, t_max, skip, filter, obs)
            }

            #[target_feature(enable = $features)]
            pub(super) unsafe fn $any<const N: usize, O: Observer, F: HitFilter>(
                bvh: &WideBvh<N>,
                ray: &Ray,
                t_max: f32,
                skip: u32,
                filter: &F,
                obs: &mut O,
            ) -> bool {
                any::<$kernels, N, O, F>(bvh, ray, t_max, skip, filter, obs)
            }
        };
    }

    /// The packet traversals, compiled for an instruction set like [`paths`]: the box
    /// tests across the packet's rays are plain loops over 16 lanes, which the compiler
    /// turns into that set's widest vectors.
    macro_rules! packet_paths {
        ($closest:ident, $any:ident, $kernels:ty, $features:literal) => {
            #[target_feature(enable = $features)]
            pub(super) unsafe fn $closest<const N: usize, F: HitFilter>(
                bvh: &WideBvh<N>,
                rays: &[Ray],
                t_max: f32,
                skip: u32,
                filter: &F,
                hits: &mut [Option<Hit>],
            ) -> bool {
                closest_packet::<$kernels, N, F>(bvh, rays, t_max, skip, filter, hits)
            }

            #[target_feature(enable = $features)]
            pub(super) unsafe fn $any<const N: usize, F: HitFilter>(
                bvh: &WideBvh<N>,
                rays: &[Ray],
                t_max: &[f32],
                skip: u32,
                filter: &F,
                blocked: &mut [bool],
            ) -> bool {
                any_packet::<$kernels, N, F>(bvh, rays, t_max, skip, filter, blocked)
            }
        };
    }

    packet_paths!(closest_packet_sse41, any_packet_sse41, Sse, "sse4.1");
    // No AVX-512 instance: an AVX-512 CPU runs the packets on this AVX2 one. It measured
    // faster on an Intel Xeon with AVX-512 (`glint bench`, one thread, median of 5
    // alternating runs of `--traversal bvh8-avx512` against `bvh8-avx2`, primary / shadow
    // packets: bunny 21.42 / 10.08 against 22.32 / 11.42 Mrays/s, Sponza 9.87 / 13.05
    // against 10.55 / 15.94), where the compiler turns the 16-ray loops into 512-bit
    // vectors, which lower the core's clock; Zen 4 runs a 512-bit operation as two
    // 256-bit halves, so the wider code gains little there. Zen 5 did not gain either,
    // though its server parts' 512-bit units are full width: on an EPYC of family 26
    // model 2, an AVX-512 instance ran at 0.88 / 0.95 (bunny), 0.89 / 0.86 (Sponza) and
    // 0.85 / 0.88 (1.1M mesh) of this one (`tools/ab-bench.py`, one thread, medians of
    // B/A over 7, 7 and 5 rounds; a noisy sitting, but the 1.1M mesh's rounds were all
    // under 1, 0.81-0.93 and 0.82-0.95). Tried again once the frames were realigned
    // ([`CacheLine`]), so that its 64-byte spills no longer split lines: 0.86 / 0.79
    // (Sponza) and 0.87 / 0.91 (bunny), 7 rounds each. Single rays keep their AVX-512
    // instance, as fast as the AVX2 one on that Xeon and on that EPYC.
    packet_paths!(closest_packet_avx2, any_packet_avx2, Avx, "avx2,fma,popcnt,bmi1,bmi2,lzcnt");

    paths!(closest_sse41, any_sse41, Sse, "sse4.1");
    paths!(closest_avx2, any_avx2, Avx, "avx2,fma,popcnt,bmi1,bmi2,lzcnt");
    paths!(
        closest_avx512,
        any_avx512,
        Avx,
        "avx512f,avx512vl,avx512bw,avx512dq,avx2,fma,popcnt,bmi1,bmi2,lzcnt"
    );

    #[cfg(target_arch = "x86")]
    use std::arch::x86::*;
    #[cfg(target_arch = "x86_64")]
    use std::arch::x86_64::*;

    /// [`fused_boxes`] compiled with FMA, for the kernels whose instruction set has no
    /// multiply-add (SSE4.1 and the baseline, which run on an FMA CPU when named by
    /// `--traversal`; every traversal takes the fused test there, `accel/slab.rs`). Each
    /// plane is then one instruction instead of a call of the library's `fmaf`, with the
    /// same correctly rounded numbers; the call was ten times slower per ray (Sponza,
    /// `bvh8-sse4.1`). Out of line, as a function of other features must be. Callers
    /// must know the CPU has FMA.
    #[target_feature(enable = "fma")]
    pub(super) unsafe fn fused_boxes_fma<const N: usize>(
        node: &WideNode<N>,
        p: &Prep,
        f: &Fused,
        t_max: f32,
        near: &mut [f32; N],
    ) -> u32 {
        fused_boxes(node, p, f, t_max, near)
    }

    /// [`PacketRays::enter`]'s fused test compiled with FMA, as [`fused_boxes_fma`].
    #[target_feature(enable = "fma")]
    pub(super) unsafe fn fused_enter_fma<const N: usize>(
        rays: &PacketRays,
        node: &WideNode<N>,
        i: usize,
        t: &[f32; MAX_PACKET_RAYS],
    ) -> u32 {
        fold_bits(&rays.enter::<N, true>(node, i, t))
    }

    /// SSE4.1 kernels: 4 lanes at a time (an 8-wide node in two halves).
    pub(super) struct Sse;
    /// AVX2 kernels: 8-wide nodes in one pass; packets as with SSE, VEX-encoded.
    pub(super) struct Avx;

    /// The slab test of 4 children from lane `at`, as `super::boxes` computes it.
    #[inline(always)]
    unsafe fn boxes4<const N: usize>(
        node: &WideNode<N>,
        p: &Prep,
        t_max: f32,
        near: &mut [f32; N],
        at: usize,
    ) -> u32 {
        unsafe {
            let pick = |axis: usize, far: bool| {
                let a = if p.neg[axis] != far { &node.hi[axis] } else { &node.lo[axis] };
                _mm_loadu_ps(a.as_ptr().add(at))
            };
            let t = |axis: usize, far: bool| {
                _mm_mul_ps(
                    _mm_sub_ps(pick(axis, far), _mm_set1_ps(p.o[axis])),
                    _mm_set1_ps(p.inv_d[axis]),
                )
            };
            // The last far plane wrapped, as in `super::boxes`: a NaN never reaches `tf`.
            let tn = _mm_max_ps(
                _mm_max_ps(t(0, false), t(1, false)),
                _mm_max_ps(t(2, false), _mm_setzero_ps()),
            );
            let inf = _mm_set1_ps(f32::INFINITY);
            let tf = _mm_mul_ps(
                _mm_min_ps(_mm_min_ps(t(0, true), t(1, true)), _mm_min_ps(t(2, true), inf)),
                _mm_set1_ps(ROUND_UP),
            );
            _mm_storeu_ps(near.as_mut_ptr().add(at), tn);
            let hit = _mm_and_ps(_mm_cmple_ps(tn, tf), _mm_cmplt_ps(tn, _mm_set1_ps(t_max)));
            _mm_movemask_ps(hit) as u32
        }
    }

    /// [`super::fused_boxes`] of 8 children in one AVX pass.
    #[inline(always)]
    unsafe fn fused8<const N: usize>(
        node: &WideNode<N>,
        p: &Prep,
        f: &Fused,
        t_max: f32,
        near: &mut [f32; N],
    ) -> u32 {
        unsafe {
            let t = |axis: usize, far: bool| {
                let a = if p.neg[axis] != far { &node.hi[axis] } else { &node.lo[axis] };
                let c = if far { f.c_far[axis] } else { f.c_near[axis] };
                _mm256_fmsub_ps(
                    _mm256_loadu_ps(a.as_ptr()),
                    _mm256_set1_ps(p.inv_d[axis]),
                    _mm256_set1_ps(c),
                )
            };
            let tn = _mm256_max_ps(
                _mm256_max_ps(t(0, false), t(1, false)),
                _mm256_max_ps(t(2, false), _mm256_setzero_ps()),
            );
            let tf = _mm256_min_ps(_mm256_min_ps(t(0, true), t(1, true)), t(2, true));
            _mm256_storeu_ps(near.as_mut_ptr(), tn);
            let hit = _mm256_and_ps(
                _mm256_cmp_ps::<_CMP_LE_OQ>(tn, tf),
                _mm256_cmp_ps::<_CMP_LT_OQ>(tn, _mm256_set1_ps(t_max)),
            );
            _mm256_movemask_ps(hit) as u32
        }
    }

    /// The `f32` vectors of one instruction set, as the triangle test uses them: one
    /// test written once for 4 lanes (SSE) and 8 (AVX). `unsafe`: callable only where
    /// the set is enabled.
    trait Lanes: Copy {
        /// Lanes per vector.
        const W: usize;
        unsafe fn splat(x: f32) -> Self;
        unsafe fn load(from: &[f32]) -> Self;
        unsafe fn store(self, to: &mut [f32]);
        unsafe fn add(self, b: Self) -> Self;
        unsafe fn sub(self, b: Self) -> Self;
        unsafe fn mul(self, b: Self) -> Self;
        unsafe fn div(self, b: Self) -> Self;
        unsafe fn eq(self, b: Self) -> Self;
        unsafe fn ne(self, b: Self) -> Self;
        unsafe fn lt(self, b: Self) -> Self;
        unsafe fn gt(self, b: Self) -> Self;
        unsafe fn le(self, b: Self) -> Self;
        unsafe fn ge(self, b: Self) -> Self;
        unsafe fn and(self, b: Self) -> Self;
        unsafe fn or(self, b: Self) -> Self;
        /// `!self & b`.
        unsafe fn andnot(self, b: Self) -> Self;
        /// One bit per lane, lane 0 lowest.
        unsafe fn mask(self) -> u32;
        /// The lanes whose slot is `slot`.
        unsafe fn slot_is(slots: &[u32], slot: u32) -> Self;
        /// Bit `k` for each of the first `W` values that is 1 (each is 0 or 1).
        unsafe fn sign_bits(ones: &[u32]) -> u32;
    }

    /// The two-operand methods of [`Lanes`], each one intrinsic (`name: intrinsic`).
    macro_rules! lane_ops {
        ($($name:ident: $f:ident $(::<$p:ident>)?),*) => {
            $(
                #[inline(always)]
                unsafe fn $name(self, b: Self) -> Self {
                    unsafe { $f $(::<$p>)? (self, b) }
                }
            )*
        };
    }

    macro_rules! lanes {
        ($v:ty, $w:literal, $set1:ident, $loadu:ident, $storeu:ident, $add:ident,
         $sub:ident, $mul:ident, $div:ident, $cmp:ident, $and:ident, $or:ident,
         $andnot:ident, $movemask:ident, $loadi:ident, $set1i:ident, $cmpeqi:ident,
         $casti:ident, $slli:ident) => {
            impl Lanes for $v {
                const W: usize = $w;
                #[inline(always)]
                unsafe fn splat(x: f32) -> Self {
                    unsafe { $set1(x) }
                }
                #[inline(always)]
                unsafe fn load(from: &[f32]) -> Self {
                    debug_assert!(from.len() >= $w);
                    unsafe { $loadu(from.as_ptr()) }
                }
                #[inline(always)]
                unsafe fn store(self, to: &mut [f32]) {
                    debug_assert!(to.len() >= $w);
                    unsafe { $storeu(to.as_mut_ptr(), self) }
                }
                lane_ops!(
                    add: $add, sub: $sub, mul: $mul, div: $div, and: $and, or: $or,
                    andnot: $andnot, eq: $cmp::<_CMP_EQ_OQ>, ne: $cmp::<_CMP_NEQ_UQ>,
                    lt: $cmp::<_CMP_LT_OQ>, gt: $cmp::<_CMP_GT_OQ>, le: $cmp::<_CMP_LE_OQ>,
                    ge: $cmp::<_CMP_GE_OQ>
                );
                #[inline(always)]
                unsafe fn mask(self) -> u32 {
                    unsafe { $movemask(self) as u32 }
                }
                #[inline(always)]
                unsafe fn slot_is(slots: &[u32], slot: u32) -> Self {
                    debug_assert!(slots.len() >= $w);
                    unsafe {
                        let v = $loadi(slots.as_ptr().cast());
                        $casti($cmpeqi(v, $set1i(slot as i32)))
                    }
                }
                #[inline(always)]
                unsafe fn sign_bits(ones: &[u32]) -> u32 {
                    debug_assert!(ones.len() >= $w);
                    unsafe { $movemask($casti($slli::<31>($loadi(ones.as_ptr().cast())))) as u32 }
                }
            }
        };
    }

    /// SSE's compares by predicate, in the form AVX's `_mm256_cmp_ps` takes, so that one
    /// macro serves both (SSE4.1 has no `_mm_cmp_ps`; these are its `cmpps` forms).
    #[inline(always)]
    unsafe fn sse_cmp<const P: i32>(a: __m128, b: __m128) -> __m128 {
        unsafe {
            match P {
                _CMP_EQ_OQ => _mm_cmpeq_ps(a, b),
                _CMP_NEQ_UQ => _mm_cmpneq_ps(a, b),
                _CMP_LT_OQ => _mm_cmplt_ps(a, b),
                _CMP_LE_OQ => _mm_cmple_ps(a, b),
                _CMP_GE_OQ => _mm_cmpge_ps(a, b),
                _ => _mm_cmpgt_ps(a, b),
            }
        }
    }

    lanes!(
        __m128,
        4,
        _mm_set1_ps,
        _mm_loadu_ps,
        _mm_storeu_ps,
        _mm_add_ps,
        _mm_sub_ps,
        _mm_mul_ps,
        _mm_div_ps,
        sse_cmp,
        _mm_and_ps,
        _mm_or_ps,
        _mm_andnot_ps,
        _mm_movemask_ps,
        _mm_loadu_si128,
        _mm_set1_epi32,
        _mm_cmpeq_epi32,
        _mm_castsi128_ps,
        _mm_slli_epi32
    );
    lanes!(
        __m256,
        8,
        _mm256_set1_ps,
        _mm256_loadu_ps,
        _mm256_storeu_ps,
        _mm256_add_ps,
        _mm256_sub_ps,
        _mm256_mul_ps,
        _mm256_div_ps,
        _mm256_cmp_ps,
        _mm256_and_ps,
        _mm256_or_ps,
        _mm256_andnot_ps,
        _mm256_movemask_ps,
        _mm256_loadu_si256,
        _mm256_set1_epi32,
        _mm256_cmpeq_epi32,
        _mm256_castsi256_ps,
        _mm256_slli_epi32
    );

    /// The packet test of lanes `at..at + V::W`, as `super::packet` computes it, with an
    /// early exit when no lane passes the edge test: the hit lanes' bits (shifted to
    /// `at`), their `t` and barycentrics written to `out` at `at`.
    #[inline(always)]
    unsafe fn packet_lanes<V: Lanes>(
        pk: &TriPacket,
        at: usize,
        o: &[f32; 3],
        shear: &Shear,
        t_max: f32,
        skip: u32,
        out: &mut ([f32; PACKET], [f32; PACKET], [f32; PACKET]),
    ) -> u32 {
        unsafe {
            let [kx, ky, kz] = shear.k;
            let [sx, sy, sz] = shear.s;
            let (nsx, nsy, sz) = (V::splat(-sx), V::splat(-sy), V::splat(sz));
            let (ox, oy, oz) = (V::splat(o[kx]), V::splat(o[ky]), V::splat(o[kz]));
            // Macros, not closures: a closure is a function of its own, compiled without
            // the instruction set of the traversal it sits in, and LLVM may leave it (and
            // every intrinsic in it) out of line (an 8-lane test ran at a third of the
            // speed so).
            macro_rules! shear {
                ($vertex:expr) => {{
                    let qx = V::load(&pk.v[3 * $vertex + kx][at..]).sub(ox);
                    let qy = V::load(&pk.v[3 * $vertex + ky][at..]).sub(oy);
                    let qz = V::load(&pk.v[3 * $vertex + kz][at..]).sub(oz);
                    (qx.add(nsx.mul(qz)), qy.add(nsy.mul(qz)), sz.mul(qz))
                }};
            }
            let (ax, ay, az) = shear!(0);
            let (bx, by, bz) = shear!(1);
            let (cx, cy, cz) = shear!(2);
            let mut u = cx.mul(by).sub(cy.mul(bx));
            let mut v = ax.mul(cy).sub(ay.mul(cx));
            let mut w = bx.mul(ay).sub(by.mul(ax));
            let zero = V::splat(0.0);
            let zeros = u.eq(zero).or(v.eq(zero)).or(w.eq(zero)).mask();
            if zeros != 0 {
                // Rare: exact products for the lanes on an edge or a vertex.
                let mut a = [[0.0f32; PACKET]; 9];
                for (x, to) in [ax, ay, bx, by, cx, cy, u, v, w].into_iter().zip(&mut a) {
                    x.store(to);
                }
                let [ax, ay, bx, by, cx, cy, mut uu, mut vv, mut ww] = a;
                for l in 0..V::W {
                    if zeros & (1 << l) != 0 {
                        let e = |px: f32, py: f32, qx: f32, qy: f32| {
                            (px as f64 * qy as f64 - py as f64 * qx as f64) as f32
                        };
                        uu[l] = e(cx[l], cy[l], bx[l], by[l]);
                        vv[l] = e(ax[l], ay[l], cx[l], cy[l]);
                        ww[l] = e(bx[l], by[l], ax[l], ay[l]);
                    }
                }
                u = V::load(&uu);
                v = V::load(&vv);
                w = V::load(&ww);
            }
            // Inside: the edge functions all of one sign or zero, which for numbers is
            // `super::packet`'s `!(neg && pos)`. Unlike that form it is false for NaN,
            // the padding lanes' value, so that a vector whose triangles all miss leaves
            // here, before the division, though it is not full (a leaf of fewer than
            // eight triangles). Such a lane failed at `t` before, as a NaN does: the
            // hits are the same.
            let nonneg = u.ge(zero).and(v.ge(zero)).and(w.ge(zero));
            let nonpos = u.le(zero).and(v.le(zero)).and(w.le(zero));
            let inside = nonneg.or(nonpos);
            if inside.mask() == 0 {
                return 0;
            }
            let det = u.add(v).add(w);
            let ts = u.mul(az).add(v.mul(bz)).add(w.mul(cz));
            let inv = V::splat(1.0).div(det);
            let t = ts.mul(inv);
            let skipped = V::slot_is(&pk.slot[at..], skip);
            let ok = inside.and(det.ne(zero)).and(t.gt(zero).and(t.lt(V::splat(t_max))));
            let mask = skipped.andnot(ok).mask();
            if mask != 0 {
                t.store(&mut out.0[at..]);
                v.mul(inv).store(&mut out.1[at..]);
                w.mul(inv).store(&mut out.2[at..]);
            }
            mask << at
        }
    }

    /// The packet test in `V`'s lanes, a vector at a time; a vector whose first slot is
    /// padding is not tested (padding fills a packet from its end).
    #[inline(always)]
    unsafe fn packet_in<V: Lanes>(
        pk: &TriPacket,
        o: &[f32; 3],
        shear: &Shear,
        t_max: f32,
        skip: u32,
    ) -> (u32, [f32; PACKET], [f32; PACKET], [f32; PACKET]) {
        let mut out = ([0.0f32; PACKET], [0.0f32; PACKET], [0.0f32; PACKET]);
        let mut mask = 0;
        let mut at = 0;
        while at < PACKET && pk.slot[at] != u32::MAX {
            // SAFETY: the caller has `V`'s instruction set.
            mask |= unsafe { packet_lanes::<V>(pk, at, o, shear, t_max, skip, &mut out) };
            at += V::W;
        }
        (mask, out.0, out.1, out.2)
    }

    /// [`Kernels::bits`] a vector of `V` at a time: each 0 or 1 shifted to the sign bit,
    /// whose `movemask` is the lanes' bits. Lane by lane where `L` is not a multiple of
    /// the width.
    #[inline(always)]
    unsafe fn movemask_bits<V: Lanes, const L: usize>(ok: &[u32; L]) -> u32 {
        if !L.is_multiple_of(V::W) {
            return fold_bits(ok);
        }
        let mut m = 0;
        for at in (0..L).step_by(V::W) {
            // SAFETY: the caller has `V`'s instruction set.
            m |= unsafe { V::sign_bits(&ok[at..]) } << at;
        }
        m
    }

    impl Kernels for Sse {
        const FMA: bool = false;

        #[inline(always)]
        unsafe fn boxes<const N: usize>(
            node: &WideNode<N>,
            p: &Prep,
            fused: Option<&Fused>,
            t_max: f32,
            near: &mut [f32; N],
        ) -> u32 {
            if let Some(f) = fused {
                // SAFETY: `fused` is given only where the CPU has FMA (`Kernels::boxes`).
                return unsafe { fused_boxes_fma(node, p, f, t_max, near) };
            }
            unsafe {
                match N {
                    4 => boxes4(node, p, t_max, near, 0),
                    8 => boxes4(node, p, t_max, near, 0) | boxes4(node, p, t_max, near, 4) << 4,
                    _ => super::boxes(node, p, t_max, near),
                }
            }
        }

        #[inline(always)]
        unsafe fn packet(
            pk: &TriPacket,
            o: &[f32; 3],
            shear: &Shear,
            t_max: f32,
            skip: u32,
        ) -> (u32, [f32; PACKET], [f32; PACKET], [f32; PACKET]) {
            unsafe { packet_in::<__m128>(pk, o, shear, t_max, skip) }
        }

        #[inline(always)]
        unsafe fn bits<const L: usize>(ok: &[u32; L]) -> u32 {
            // SAFETY: SSE4.1 is enabled wherever `Sse` is instantiated.
            unsafe { movemask_bits::<__m128, L>(ok) }
        }
    }

    impl Kernels for Avx {
        const FMA: bool = true;

        #[inline(always)]
        unsafe fn boxes<const N: usize>(
            node: &WideNode<N>,
            p: &Prep,
            fused: Option<&Fused>,
            t_max: f32,
            near: &mut [f32; N],
        ) -> u32 {
            if N != 8 {
                // The fused test inline, where FMA is enabled, not `Sse`'s call of it.
                if let Some(f) = fused {
                    return fused_boxes(node, p, f, t_max, near);
                }
                return unsafe { Sse::boxes(node, p, None, t_max, near) };
            }
            if let Some(f) = fused {
                // SAFETY: AVX2 and FMA are enabled wherever `Avx` is instantiated.
                return unsafe { fused8(node, p, f, t_max, near) };
            }
            unsafe {
                let pick = |axis: usize, far: bool| {
                    let a = if p.neg[axis] != far { &node.hi[axis] } else { &node.lo[axis] };
                    _mm256_loadu_ps(a.as_ptr())
                };
                let t = |axis: usize, far: bool| {
                    _mm256_mul_ps(
                        _mm256_sub_ps(pick(axis, far), _mm256_set1_ps(p.o[axis])),
                        _mm256_set1_ps(p.inv_d[axis]),
                    )
                };
                // The last far plane wrapped, as in `super::boxes`: a NaN never reaches `tf`.
                let tn = _mm256_max_ps(
                    _mm256_max_ps(t(0, false), t(1, false)),
                    _mm256_max_ps(t(2, false), _mm256_setzero_ps()),
                );
                let inf = _mm256_set1_ps(f32::INFINITY);
                let tf = _mm256_mul_ps(
                    _mm256_min_ps(
                        _mm256_min_ps(t(0, true), t(1, true)),
                        _mm256_min_ps(t(2, true), inf),
                    ),
                    _mm256_set1_ps(ROUND_UP),
                );
                _mm256_storeu_ps(near.as_mut_ptr(), tn);
                let hit = _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_LE_OQ>(tn, tf),
                    _mm256_cmp_ps::<_CMP_LT_OQ>(tn, _mm256_set1_ps(t_max)),
                );
                _mm256_movemask_ps(hit) as u32
            }
        }

        #[inline(always)]
        unsafe fn packet(
            pk: &TriPacket,
            o: &[f32; 3],
            shear: &Shear,
            t_max: f32,
            skip: u32,
        ) -> (u32, [f32; PACKET], [f32; PACKET], [f32; PACKET]) {
            unsafe { packet_in::<__m256>(pk, o, shear, t_max, skip) }
        }

        #[inline(always)]
        unsafe fn bits<const L: usize>(ok: &[u32; L]) -> u32 {
            // SAFETY: AVX2 is enabled wherever `Avx` is instantiated.
            unsafe { movemask_bits::<__m256, L>(ok) }
        }
    }
}

/// The two kernels of a traversal, one implementation per instruction set. `unsafe`:
/// callable only where that instruction set is enabled.
trait Kernels {
    /// Whether the kernel's instruction set has a fused multiply-add, so that
    /// `f32::mul_add` compiles to one instruction in it.
    const FMA: bool;

    /// The box test of `node`'s children; the fused one with `fused`, which is given
    /// only where the CPU has FMA ([`slab::fused`]).
    unsafe fn boxes<const N: usize>(
        node: &WideNode<N>,
        p: &Prep,
        fused: Option<&Fused>,
        t_max: f32,
        near: &mut [f32; N],
    ) -> u32;
    /// The triangle test of packet `pk` for a ray from `o` sheared by `shear` (all a
    /// leaf needs of its ray).
    unsafe fn packet(
        pk: &TriPacket,
        o: &[f32; 3],
        shear: &Shear,
        t_max: f32,
        skip: u32,
    ) -> (u32, [f32; PACKET], [f32; PACKET], [f32; PACKET]);
    /// Bit `k` set where `ok[k]` is 1 (each is 0 or 1): a comparison's lanes as a mask.
    /// The packets' lane loops end in one; folded lane by lane, the compiler shifted each
    /// lane to its bit and OR-reduced the vector, or tested lanes one by one (callgrind,
    /// Sponza's camera packets: the pops' `below` was 38 instructions).
    #[inline(always)]
    unsafe fn bits<const L: usize>(ok: &[u32; L]) -> u32 {
        fold_bits(ok)
    }
}

/// [`Kernels::bits`] lane by lane.
#[inline(always)]
fn fold_bits<const L: usize>(ok: &[u32; L]) -> u32 {
    ok.iter().enumerate().fold(0, |m, (k, &b)| m | b << k)
}

/// The lane loops, for the build's baseline.
struct Portable;

impl Kernels for Portable {
    // The baseline of x86 has no multiply-add; aarch64's has.
    const FMA: bool = !cfg!(any(target_arch = "x86", target_arch = "x86_64"));

    #[inline(always)]
    unsafe fn boxes<const N: usize>(
        node: &WideNode<N>,
        p: &Prep,
        fused: Option<&Fused>,
        t_max: f32,
        near: &mut [f32; N],
    ) -> u32 {
        match fused {
            // SAFETY: `fused` is given only where the CPU has FMA (`Kernels::boxes`).
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Some(f) => unsafe { x86::fused_boxes_fma(node, p, f, t_max, near) },
            #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
            Some(f) => fused_boxes(node, p, f, t_max, near),
            None => boxes(node, p, t_max, near),
        }
    }

    #[inline(always)]
    unsafe fn packet(
        pk: &TriPacket,
        o: &[f32; 3],
        shear: &Shear,
        t_max: f32,
        skip: u32,
    ) -> (u32, [f32; PACKET], [f32; PACKET], [f32; PACKET]) {
        packet(pk, o, shear, t_max, skip)
    }
}

/// What a traversal's box tests need of its ray, computed once. The triangle tests' shear
/// is not here: a traversal makes it at its first leaf ([`Prep::shear`]), so that a ray
/// that reaches none (most of the bunny's camera rays that miss it) does not pay for its
/// two divisions and its dominant-axis branches.
#[derive(Clone, Copy)]
struct Prep {
    o: [f32; 3],
    d: Vec3,
    inv_d: [f32; 3],
    /// Per axis, whether the near plane of a box is its `hi` side (negative direction).
    neg: [bool; 3],
}

impl Prep {
    #[inline(always)]
    fn new(ray: &Ray) -> Prep {
        let inv = ray.d.recip();
        Prep {
            o: ray.o.to_array(),
            d: ray.d,
            inv_d: inv.to_array(),
            neg: [inv.x < 0.0, inv.y < 0.0, inv.z < 0.0],
        }
    }

    /// The ray's shear for the triangle tests.
    #[inline(always)]
    fn shear(&self) -> Shear {
        Shear::new(self.d)
    }

    /// The constants of the fused slab test for a tree of `reach` ([`WideBvh::reach`]),
    /// where the ray has them: every kernel then tests its boxes with them
    /// ([`fused_boxes`]), else with [`boxes`]. A kernel `K` with FMA runs only where the
    /// CPU has it, so it skips [`slab::fused`]'s question (6 instructions a ray).
    #[inline(always)]
    fn fused<K: Kernels>(&self, reach: &[f32; 3]) -> Option<Fused> {
        debug_assert!(!K::FMA || slab::fused());
        Fused::of(self.o, self.inv_d, reach).filter(|_| K::FMA || slab::fused())
    }
}

/// `a > b ? a : b` and `a < b ? a : b`, the forms that are one SIMD instruction.
#[inline(always)]
fn max(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

#[inline(always)]
fn min(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

/// The slab test of all children: bit `i` set where child `i`'s box is entered before
/// `t_max` and left after it is entered, with the entry distances (never below 0) in
/// `near`. As [`Bvh`](super::Bvh)'s: the exit distance rounded up by `1 + 2 gamma(3)`.
#[inline(always)]
fn boxes<const N: usize>(node: &WideNode<N>, p: &Prep, t_max: f32, near: &mut [f32; N]) -> u32 {
    let pick = |axis: usize, far: bool| {
        if p.neg[axis] != far { &node.hi[axis] } else { &node.lo[axis] }
    };
    let (nx, ny, nz) = (pick(0, false), pick(1, false), pick(2, false));
    let (fx, fy, fz) = (pick(0, true), pick(1, true), pick(2, true));
    let mut mask = 0;
    for i in 0..N {
        let tnx = (nx[i] - p.o[0]) * p.inv_d[0];
        let tny = (ny[i] - p.o[1]) * p.inv_d[1];
        let tnz = (nz[i] - p.o[2]) * p.inv_d[2];
        let tfx = (fx[i] - p.o[0]) * p.inv_d[0];
        let tfy = (fy[i] - p.o[1]) * p.inv_d[1];
        let tfz = (fz[i] - p.o[2]) * p.inv_d[2];
        // A ray lying in a face's plane, parallel to it, gives 0 * inf = NaN there; the
        // closed box holds it on that axis, so that distance must bound nothing. `max`
        // and `min` return their second operand when either is NaN: a NaN first operand
        // drops out, and a NaN second operand drops the pair it is in, which only widens
        // the interval (more boxes entered, never one missed), except in the last
        // operation of `tf`, where it made the whole box missed. So the last far plane is
        // wrapped in a `min` with infinity, which keeps the pairs' depth of two steps (a
        // chain of three, NaN-safe in every lane, cost 5-11% of the camera rays' speed).
        let tn = max(max(tnx, tny), max(tnz, 0.0));
        let tf = min(min(tfx, tfy), min(tfz, f32::INFINITY)) * ROUND_UP;
        near[i] = tn;
        mask |= u32::from(tn <= tf && tn < t_max) << i;
    }
    mask
}

/// [`boxes`] with the fused slab test (`accel/slab.rs`) of `f`, `p`'s constants: one
/// multiply-add per plane (an instruction where the caller is compiled with FMA, else
/// the library's correctly rounded function), no rounding step on the exit, and no NaN
/// to guard against (every constant is finite, and the inverted boxes of empty lanes
/// give infinite entry distances).
#[inline(always)]
fn fused_boxes<const N: usize>(
    node: &WideNode<N>,
    p: &Prep,
    f: &Fused,
    t_max: f32,
    near: &mut [f32; N],
) -> u32 {
    let pick = |axis: usize, far: bool| {
        if p.neg[axis] != far { &node.hi[axis] } else { &node.lo[axis] }
    };
    let (nx, ny, nz) = (pick(0, false), pick(1, false), pick(2, false));
    let (fx, fy, fz) = (pick(0, true), pick(1, true), pick(2, true));
    let [sx, sy, sz] = p.inv_d;
    let mut mask = 0;
    for i in 0..N {
        let tn = max(
            max(distance(nx[i], sx, f.c_near[0]), distance(ny[i], sy, f.c_near[1])),
            max(distance(nz[i], sz, f.c_near[2]), 0.0),
        );
        let tf = min(
            min(distance(fx[i], sx, f.c_far[0]), distance(fy[i], sy, f.c_far[1])),
            distance(fz[i], sz, f.c_far[2]),
        );
        near[i] = tn;
        mask |= u32::from(tn <= tf && tn < t_max) << i;
    }
    mask
}

/// The watertight test of one packet: bit `lane` set for each triangle hit within
/// `(0, t_max)` (and not at slot `skip`), with its `t` and barycentrics.
#[inline(always)]
fn packet(
    pk: &TriPacket,
    o: &[f32; 3],
    shear: &Shear,
    t_max: f32,
    skip: u32,
) -> (u32, [f32; PACKET], [f32; PACKET], [f32; PACKET]) {
    let [kx, ky, kz] = shear.k;
    let [sx, sy, sz] = shear.s;
    let (nsx, nsy) = (-sx, -sy);
    let (ox, oy, oz) = (o[kx], o[ky], o[kz]);
    // Sheared vertices: x, y, z per vertex, per lane.
    let mut s = [[[0.0f32; PACKET]; 3]; 3];
    for (vertex, sv) in s.iter_mut().enumerate() {
        let (vx, vy, vz) = (&pk.v[3 * vertex + kx], &pk.v[3 * vertex + ky], &pk.v[3 * vertex + kz]);
        for l in 0..PACKET {
            let (qx, qy, qz) = (vx[l] - ox, vy[l] - oy, vz[l] - oz);
            // RayTri's sums of products, less the terms that are exact zeros.
            sv[0][l] = qx + nsx * qz;
            sv[1][l] = qy + nsy * qz;
            sv[2][l] = sz * qz;
        }
    }
    let [a, b, c] = s;
    let mut u = [0.0f32; PACKET];
    let mut v = [0.0f32; PACKET];
    let mut w = [0.0f32; PACKET];
    let mut zero = 0u32;
    for l in 0..PACKET {
        u[l] = c[0][l] * b[1][l] - c[1][l] * b[0][l];
        v[l] = a[0][l] * c[1][l] - a[1][l] * c[0][l];
        w[l] = b[0][l] * a[1][l] - b[1][l] * a[0][l];
        zero |= u32::from(u[l] == 0.0 || v[l] == 0.0 || w[l] == 0.0) << l;
    }
    if zero != 0 {
        // On an edge or a vertex to f32 precision: the exact products, as RayTri does.
        for l in 0..PACKET {
            if zero & (1 << l) != 0 {
                let e = |px: f32, py: f32, qx: f32, qy: f32| {
                    (px as f64 * qy as f64 - py as f64 * qx as f64) as f32
                };
                u[l] = e(c[0][l], c[1][l], b[0][l], b[1][l]);
                v[l] = e(a[0][l], a[1][l], c[0][l], c[1][l]);
                w[l] = e(b[0][l], b[1][l], a[0][l], a[1][l]);
            }
        }
    }
    let mut t = [0.0f32; PACKET];
    let mut ba = [0.0f32; PACKET];
    let mut bb = [0.0f32; PACKET];
    let mut mask = 0u32;
    for l in 0..PACKET {
        let neg = u[l] < 0.0 || v[l] < 0.0 || w[l] < 0.0;
        let pos = u[l] > 0.0 || v[l] > 0.0 || w[l] > 0.0;
        let det = u[l] + v[l] + w[l];
        let ts = u[l] * a[2][l] + v[l] * b[2][l] + w[l] * c[2][l];
        let inv = 1.0 / det;
        t[l] = ts * inv;
        ba[l] = v[l] * inv;
        bb[l] = w[l] * inv;
        let ok = !(neg && pos) && det != 0.0 && t[l] > 0.0 && t[l] < t_max && pk.slot[l] != skip;
        mask |= u32::from(ok) << l;
    }
    (mask, t, ba, bb)
}

#[inline(always)]
fn key(dist: f32, code: u32) -> u64 {
    (u64::from(dist.to_bits()) << 32) | u64::from(code)
}

#[inline(always)]
pub(super) fn leaf_packets(code: u32) -> std::ops::Range<usize> {
    let first = (code & (MAX_PACKETS as u32 - 1)) as usize;
    let count = ((code & !LEAF) >> LEAF_PACKETS_SHIFT) as usize;
    first..first + count
}

/// The nearest lane of the hits `mask` (not empty) at distances `t`: of equals, the one of
/// the lowest slot (the tie rule, `accel/ties.rs`).
#[inline(always)]
fn nearest(mask: u32, t: &[f32; PACKET], slot: &[u32; PACKET]) -> usize {
    let mut lane = mask.trailing_zeros() as usize;
    let mut rest = mask & (mask - 1);
    while rest != 0 {
        let l = rest.trailing_zeros() as usize;
        rest &= rest - 1;
        if t[l] < t[lane] || (t[l] == t[lane] && slot[l] < slot[lane]) {
            lane = l;
        }
    }
    lane
}

/// Asks the caches for the child `code` of `bvh` (its node, or its leaf's first packet)
/// ahead of its visit, as Embree's traversal does with the children it pushes. A hint
/// only: it reads nothing and faults on no address. On x86_64, whose baseline has the
/// instruction; elsewhere nothing.
#[inline(always)]
fn prefetch<const N: usize>(bvh: &WideBvh<N>, code: u32) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let (at, bytes) = if code & LEAF == 0 {
            let node = bvh.nodes.as_ptr().wrapping_add(code as usize);
            (node.cast::<i8>(), size_of::<WideNode<N>>())
        } else {
            let first = leaf_packets(code).start;
            (bvh.packets.as_ptr().wrapping_add(first).cast::<i8>(), size_of::<TriPacket>())
        };
        for line in (0..bytes).step_by(64) {
            // SAFETY: a prefetch dereferences nothing; SSE is in the x86_64 baseline.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(at.wrapping_add(line)) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (bvh, code);
}

#[inline(always)]
fn lanes(slot: &[u32; PACKET]) -> u32 {
    slot.iter().filter(|&&s| s != u32::MAX).count() as u32
}

/// Stack index `sp` of a packet traversal: below [`STACK`] by the depth bound of the
/// collapse (a level leaves at most `N - 1` more entries than it found, `N <= 8`), which
/// `& (STACK - 1)` tells the compiler, so that the pushes and pops carry no index check.
/// Were that bound ever broken, the index would wrap onto slots already written: a wrong
/// traversal, never a read of a slot not written. (The single-ray loops keep their
/// checks: masked there, `glint bench` ran Sponza's shadow rays 4% slower.)
#[inline(always)]
fn slot(sp: usize) -> usize {
    debug_assert!(sp < STACK);
    sp & (STACK - 1)
}

/// A value on a 64-byte boundary: every traversal keeps its stack in one, so that LLVM
/// realigns the traversal's frame (`and rsp, -64`) and gives its 32-byte spill slots and
/// arrays their own alignment. Without it the frame sat wherever the caller's depth left
/// it, only 16-aligned, and its vector spills and arrays split cache lines in some
/// callers and not in others: the same code ran Sponza's camera packets at 11 Mrays/s
/// called from `glint-vs-embree` (the leaf loop's spills 16 bytes off 32, one across a
/// page) and at 17 from `glint bench` (Zen 5, one thread); split accesses cost more
/// still on Intel. The realignment costs a few instructions a query.
#[repr(C, align(64))]
struct CacheLine<T>(T);

/// The closest-hit traversal, nearest child first.
#[inline(always)]
fn closest<K: Kernels, const N: usize, O: Observer, F: HitFilter>(
    bvh: &WideBvh<N>,
    ray: &Ray,
    t_max: f32,
    skip: u32,
    filter: &F,
    obs: &mut O,
) -> Option<Hit> {
    if bvh.nodes.is_empty() {
        return None;
    }
    let p = Prep::new(ray);
    // One loop per form of the box test, so that neither carries the other's branch.
    match p.fused::<K>(&bvh.reach) {
        Some(f) => closest_from::<K, N, O, F, true>(bvh, &p, f, t_max, skip, filter, obs),
        None => closest_from::<K, N, O, F, false>(bvh, &p, Fused::UNUSED, t_max, skip, filter, obs),
    }
}

/// [`closest`] from the root, with the fused box test `f` where `FUSED`.
#[inline(always)]
fn closest_from<K: Kernels, const N: usize, O: Observer, F: HitFilter, const FUSED: bool>(
    bvh: &WideBvh<N>,
    p: &Prep,
    f: Fused,
    mut t_max: f32,
    skip: u32,
    filter: &F,
    obs: &mut O,
) -> Option<Hit> {
    let fused = if FUSED { Some(&f) } else { None };
    let mut best: Option<Hit> = None;
    // Boxes are culled against `test.cull`, leaves take hits within `t_max` ([`cull_bound`]),
    // and at `t_max` itself once there is a hit, for the tie rule (`accel/ties.rs`):
    // `bound`, kept beside `t_max` rather than found at every leaf.
    let mut test = BoxTest { bvh, p, fused, cull: cull_bound(t_max) };
    let mut bound = t_max;
    let mut best_slot = u32::MAX;
    let mut stack = CacheLine([const { MaybeUninit::<u64>::uninit() }; STACK]);
    let stack = &mut stack.0;
    let mut sp = 0usize;
    let mut code = 0u32;
    let mut near = [0.0f32; N];
    // The inner nodes down to the first leaf, which a ray may never reach (most of the
    // bunny's camera rays that miss it): the shear of the triangle tests is made there.
    // Two loops, not a check at every leaf: with a check, the triangle test broadcast the
    // shear's constants again at every leaf (+3.4% of the bunny's closest-hit
    // instructions); here they are made once, before the second loop.
    while code & LEAF == 0 {
        let next = closest_node::<K, N, O>(&test, code, &mut near, stack, &mut sp, obs);
        match next.or_else(|| pop_nearer(stack, &mut sp, test.cull)) {
            Some(c) => code = c,
            None => return None,
        }
    }
    let shear = p.shear();
    loop {
        if code & LEAF == 0 {
            let next = closest_node::<K, N, O>(&test, code, &mut near, stack, &mut sp, obs);
            if let Some(c) = next {
                code = c;
                continue;
            }
        } else {
            for pk in &bvh.packets[leaf_packets(code)] {
                obs.prims(lanes(&pk.slot));
                // SAFETY: as for `K::boxes`.
                let (mask, t, a, b) = unsafe { K::packet(pk, &p.o, &shear, bound, skip) };
                // Cut-out hits leave the mask before the nearest is chosen, so a hole in
                // front lets the next triangle behind it win.
                let mask = if mask != 0 { filter.lanes(mask, &pk.slot, &a, &b) } else { 0 };
                if mask != 0 {
                    let lane = nearest(mask, &t, &pk.slot);
                    // `takes_tie`, with the slot a plain `u32` (`u32::MAX`: no hit yet),
                    // which callgrind counted 0.2% cheaper than `best`'s `Option`.
                    if t[lane] < t_max || pk.slot[lane] < best_slot {
                        best_slot = pk.slot[lane];
                        t_max = t[lane];
                        bound = just_above(t_max);
                        test.cull = cull_bound(t_max);
                        best = Some(Hit::with_part(t[lane], a[lane], b[lane], pk.slot[lane]));
                    }
                }
            }
        }
        match pop_nearer(stack, &mut sp, test.cull) {
            Some(c) => code = c,
            None => return best,
        }
    }
}

/// What the box test of every inner node of one ray's traversal reads: the tree, the ray,
/// the fused test's constants where it has them, and the distance boxes are culled at.
struct BoxTest<'a, const N: usize> {
    bvh: &'a WideBvh<N>,
    p: &'a Prep,
    fused: Option<&'a Fused>,
    cull: f32,
}

impl<const N: usize> BoxTest<'_, N> {
    /// Inner node `code` (counted in `obs`) and the mask of the children the ray enters
    /// before `cull`, their entry distances in `near`.
    #[inline(always)]
    fn enter<K: Kernels, O: Observer>(
        &self,
        code: u32,
        near: &mut [f32; N],
        obs: &mut O,
    ) -> (&WideNode<N>, u32) {
        let node = &self.bvh.nodes[code as usize];
        obs.node();
        // SAFETY: `K`'s instruction set is enabled where this is instantiated.
        (node, unsafe { K::boxes(node, self.p, self.fused, self.cull, near) })
    }
}

/// One inner node `code` of the closest-hit traversal: the child to visit next, nearest
/// first, with the other children it enters pushed so that the nearer are popped first;
/// `None` where it enters none.
#[inline(always)]
fn closest_node<K: Kernels, const N: usize, O: Observer>(
    test: &BoxTest<N>,
    code: u32,
    near: &mut [f32; N],
    stack: &mut [MaybeUninit<u64>; STACK],
    sp: &mut usize,
    obs: &mut O,
) -> Option<u32> {
    let (node, mut mask) = test.enter::<K, O>(code, near, obs);
    match mask.count_ones() {
        0 => None,
        1 => Some(node.child[mask.trailing_zeros() as usize]),
        2 => {
            // The commonest case after one: visit the nearer, push the farther.
            let i = mask.trailing_zeros() as usize;
            let j = (mask & (mask - 1)).trailing_zeros() as usize;
            let (a, b) = (key(near[i], node.child[i]), key(near[j], node.child[j]));
            let (first, then) = if b < a { (b, a) } else { (a, b) };
            stack[*sp] = MaybeUninit::new(then);
            *sp += 1;
            Some(first as u32)
        }
        k => {
            // Push the hit children, then sort them so that the nearest is on top
            // (insertion sort of at most N keys, descending).
            let base = *sp;
            while mask != 0 {
                let i = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let kv = key(near[i], node.child[i]);
                let mut j = *sp;
                // SAFETY: slots base..sp were written above.
                while j > base && unsafe { stack[j - 1].assume_init() } < kv {
                    stack[j] = stack[j - 1];
                    j -= 1;
                }
                stack[j] = MaybeUninit::new(kv);
                *sp += 1;
            }
            debug_assert_eq!(*sp - base, k as usize);
            *sp -= 1;
            // SAFETY: slot sp was written in this loop.
            Some(unsafe { stack[*sp].assume_init() } as u32)
        }
    }
}

/// The next entry of the closest-hit stack that may still hold something nearer than
/// `cull`; `None` once the stack is empty.
#[inline(always)]
fn pop_nearer(stack: &[MaybeUninit<u64>; STACK], sp: &mut usize, cull: f32) -> Option<u32> {
    while *sp > 0 {
        *sp -= 1;
        // SAFETY: every slot below sp has been written.
        let kv = unsafe { stack[*sp].assume_init() };
        if f32::from_bits((kv >> 32) as u32) < cull {
            return Some(kv as u32);
        }
    }
    None
}

/// The any-hit traversal: stops at the first triangle hit.
#[inline(always)]
fn any<K: Kernels, const N: usize, O: Observer, F: HitFilter>(
    bvh: &WideBvh<N>,
    ray: &Ray,
    t_max: f32,
    skip: u32,
    filter: &F,
    obs: &mut O,
) -> bool {
    if bvh.nodes.is_empty() {
        return false;
    }
    let p = Prep::new(ray);
    // One loop per form of the box test, so that neither carries the other's branch.
    match p.fused::<K>(&bvh.reach) {
        Some(f) => any_from::<K, N, O, F, true>(bvh, &p, f, t_max, skip, filter, obs),
        None => any_from::<K, N, O, F, false>(bvh, &p, Fused::UNUSED, t_max, skip, filter, obs),
    }
}

/// [`any`] from the root, with the fused box test `f` where `FUSED`.
#[inline(always)]
fn any_from<K: Kernels, const N: usize, O: Observer, F: HitFilter, const FUSED: bool>(
    bvh: &WideBvh<N>,
    p: &Prep,
    f: Fused,
    t_max: f32,
    skip: u32,
    filter: &F,
    obs: &mut O,
) -> bool {
    let fused = if FUSED { Some(&f) } else { None };
    let test = BoxTest { bvh, p, fused, cull: cull_bound(t_max) };
    let mut stack = CacheLine([const { MaybeUninit::<u32>::uninit() }; STACK]);
    let stack = &mut stack.0;
    let mut sp = 0usize;
    let mut code = 0u32;
    let mut near = [0.0f32; N];
    // As in `closest_from`: the shear is made at the first leaf reached.
    while code & LEAF == 0 {
        let next = any_node::<K, N, O>(&test, code, &mut near, stack, &mut sp, obs);
        match next.or_else(|| pop(stack, &mut sp)) {
            Some(c) => code = c,
            None => return false,
        }
    }
    let shear = p.shear();
    loop {
        if code & LEAF == 0 {
            let next = any_node::<K, N, O>(&test, code, &mut near, stack, &mut sp, obs);
            if let Some(c) = next {
                code = c;
                continue;
            }
        } else {
            for pk in &bvh.packets[leaf_packets(code)] {
                obs.prims(lanes(&pk.slot));
                // SAFETY: as for `K::boxes`.
                let (mask, _, a, b) = unsafe { K::packet(pk, &p.o, &shear, t_max, skip) };
                if mask != 0 && filter.lanes(mask, &pk.slot, &a, &b) != 0 {
                    return true;
                }
            }
        }
        match pop(stack, &mut sp) {
            Some(c) => code = c,
            None => return false,
        }
    }
}

/// One inner node `code` of the any-hit traversal: the first child it enters, with the
/// others pushed; `None` where it enters none.
#[inline(always)]
fn any_node<K: Kernels, const N: usize, O: Observer>(
    test: &BoxTest<N>,
    code: u32,
    near: &mut [f32; N],
    stack: &mut [MaybeUninit<u32>; STACK],
    sp: &mut usize,
    obs: &mut O,
) -> Option<u32> {
    let (node, mut mask) = test.enter::<K, O>(code, near, obs);
    if mask == 0 {
        return None;
    }
    let i = mask.trailing_zeros() as usize;
    mask &= mask - 1;
    while mask != 0 {
        let j = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        prefetch(test.bvh, node.child[j]);
        stack[*sp] = MaybeUninit::new(node.child[j]);
        *sp += 1;
    }
    Some(node.child[i])
}

/// The top of the any-hit stack; `None` once it is empty.
#[inline(always)]
fn pop(stack: &[MaybeUninit<u32>; STACK], sp: &mut usize) -> Option<u32> {
    *sp = sp.checked_sub(1)?;
    // SAFETY: every slot below sp has been written.
    Some(unsafe { stack[*sp].assume_init() })
}

/// Most rays in one packet of [`WideBvh::intersect_packet`] / [`WideBvh::occluded_packet`].
pub const MAX_PACKET_RAYS: usize = 16;

/// A packet's rays as structure of arrays, lane `k` ray `k`, for box tests across the
/// rays. Made only when every ray's inverse direction is finite and has the first ray's
/// sign on every axis (camera rays of a small block, shadow rays toward one light): the
/// near and far planes of a box are then the same for all of them.
///
/// `repr(C)` with the 16-lane arrays first, each on its own cache line: the packet is a
/// local of the traversal, and its alignment both realigns the traversal's frame (see
/// [`CacheLine`]) and keeps the arrays' vector loads and stores within a line.
#[repr(C, align(64))]
pub(super) struct PacketRays {
    /// Each ray's [`Shear`], lane `k` ray `k`: its axes and its factors.
    shear_k: [[u32; MAX_PACKET_RAYS]; 3],
    shear_s: [[f32; MAX_PACKET_RAYS]; 3],
    o: [[f32; MAX_PACKET_RAYS]; 3],
    inv: [[f32; MAX_PACKET_RAYS]; 3],
    /// Each ray's constants of the fused slab test ([`Fused`]), lane `k` ray `k`, where
    /// `fused`.
    c_near: [[f32; MAX_PACKET_RAYS]; 3],
    c_far: [[f32; MAX_PACKET_RAYS]; 3],
    /// The greatest `c_near - c_far` per axis, by which [`PacketRays::may_enter`] widens
    /// its intervals.
    margin: [f32; 3],
    /// Whether every ray has the fused test's constants.
    fused: bool,
    /// The least and greatest origin and inverse direction of the rays on each axis, for
    /// [`PacketRays::may_enter`].
    o_range: [[f32; 2]; 3],
    inv_range: [[f32; 2]; 3],
    neg: [bool; 3],
    n: usize,
}

const _: () = assert!(align_of::<PacketRays>() == 64 && align_of::<CacheLine<u8>>() == 64);

impl PacketRays {
    /// The packet of `rays` (1 to [`MAX_PACKET_RAYS`]) for a tree of `reach`
    /// ([`WideBvh::reach`]). Computed lane by lane over all
    /// 16 lanes, the unused ones copies of the first ray (finite, never active, and no
    /// change to the ranges), so that the compiler vectorises it: it is made for every
    /// packet, and ray by ray it cost two thirds of the bunny's packet traversal.
    #[inline(always)]
    fn new(rays: &[Ray], reach: &[f32; 3]) -> Option<PacketRays> {
        const K: usize = MAX_PACKET_RAYS;
        let n = rays.len();
        if n == 0 || n > K {
            return None;
        }
        let ray = |k: usize| &rays[if k < n { k } else { 0 }];
        let (mut o, mut d) = ([[0.0f32; K]; 3], [[0.0f32; K]; 3]);
        for k in 0..K {
            let (ok, dk) = (ray(k).o.to_array(), ray(k).d.to_array());
            for a in 0..3 {
                (o[a][k], d[a][k]) = (ok[a], dk[a]);
            }
        }
        // As `Prep::new`'s `recip`: the same correctly rounded quotient. Plain loops over
        // the lanes, here and below, not `array::from_fn`: its closures are compiled
        // out of line, without the kernel's instruction set, and their arrays moved by
        // `memcpy` calls (callgrind, Sponza's shadow packets: about a third of
        // `any_packet_avx2`'s instructions were making the packet).
        let mut inv = [[0.0f32; K]; 3];
        for a in 0..3 {
            for k in 0..K {
                inv[a][k] = 1.0 / d[a][k];
            }
        }
        let neg = [inv[0][0] < 0.0, inv[1][0] < 0.0, inv[2][0] < 0.0];
        let mut coherent = true;
        for a in 0..3 {
            for k in 0..K {
                let (i, o) = (inv[a][k], o[a][k]);
                coherent &= ((i < 0.0) == neg[a]) & i.is_finite() & o.is_finite();
            }
        }
        if !coherent {
            return None;
        }
        let range = |x: &[f32; K]| [least(x), greatest(x)];
        // Each ray's constants as `Fused::new` makes them, all 16 lanes at once; the
        // packet takes the fused test where every ray has them and the machine uses it.
        // The greatest `c_near - c_far` per axis is taken as a tree of pairs
        // ([`greatest`]): a running maximum is a chain the compiler may not reorder, and
        // it left this loop unvectorised (callgrind, bunny 192x192 on the AVX2 path: 2.9 M
        // of the packet traversal's 64 M instructions).
        let (mut c_near, mut c_far) = ([[0.0f32; K]; 3], [[0.0f32; K]; 3]);
        let (mut usable, mut width) = (true, [[0.0f32; K]; 3]);
        for a in 0..3 {
            for k in 0..K {
                let (cn, cf) = Fused::constants(o[a][k], inv[a][k], reach[a]);
                (c_near[a][k], c_far[a][k]) = (cn, cf);
                usable &= Fused::usable(cn, cf);
                width[a][k] = cn - cf;
            }
        }
        let margin = [greatest(&width[0]), greatest(&width[1]), greatest(&width[2])];
        // A ray without the constants takes the unfused test alone, so a packet that
        // holds one goes back to single rays, as an incoherent one does.
        let fused = slab::fused();
        if fused && !usable {
            return None;
        }
        // Each ray's shear, `Shear::new` across the lanes (the unused lanes hold the
        // first ray, so they take its shear): `Shear::new`'s own axes and quotients, with
        // the components picked by selects (read by index, as `Shear::new` reads them,
        // they cost Sponza's packets 5-10% more instructions in callgrind).
        let (mut shear_k, mut shear_s) = ([[0u32; K]; 3], [[0.0f32; K]; 3]);
        for k in 0..K {
            let (dx, dy, dz) = (d[0][k], d[1][k], d[2][k]);
            let pick = |axis: usize| match axis {
                0 => dx,
                1 => dy,
                _ => dz,
            };
            let kz = Shear::dominant([dx, dy, dz]);
            let [kx, ky, kz] = Shear::axes(kz, pick(kz) < 0.0);
            (shear_k[0][k], shear_k[1][k], shear_k[2][k]) = (kx as u32, ky as u32, kz as u32);
            shear_s[0][k] = pick(kx) / pick(kz);
            shear_s[1][k] = pick(ky) / pick(kz);
            shear_s[2][k] = 1.0 / pick(kz);
        }
        Some(PacketRays {
            shear_k,
            shear_s,
            n,
            o_range: [range(&o[0]), range(&o[1]), range(&o[2])],
            inv_range: [range(&inv[0]), range(&inv[1]), range(&inv[2])],
            o,
            inv,
            neg,
            fused,
            c_near,
            c_far,
            margin,
        })
    }

    /// Ray `k`'s origin.
    #[inline(always)]
    fn origin(&self, k: usize) -> [f32; 3] {
        [self.o[0][k], self.o[1][k], self.o[2][k]]
    }

    /// Ray `k`'s shear, as `Shear::new` makes it of its direction.
    #[inline(always)]
    fn shear(&self, k: usize) -> Shear {
        let (a, s) = (&self.shear_k, &self.shear_s);
        Shear {
            k: [a[0][k] as usize, a[1][k] as usize, a[2][k] as usize],
            s: [s[0][k], s[1][k], s[2][k]],
        }
    }

    /// The children of `node` that some ray of the packet may enter before `bound` (bit
    /// `i` for child `i`), all at once: the slab test of [`PacketRays::enter`] on the
    /// intervals of the rays' origins and inverse directions (interval arithmetic, as in
    /// Boulos et al. 2006). Rounding is monotonic, so a ray's own entry distance on an
    /// axis is never below the least of the four corner products, nor its exit above the
    /// greatest: a child left out is one that no ray with a bound up to
    /// `bound` enters, and the packet's answers are the same. It costs about one ray's
    /// test of all children, and spares the 16-ray test of the children no ray enters,
    /// most of them in a coherent packet.
    ///
    /// Where the rays take the fused test ([`Fused`]), a ray's entry can lie below the
    /// exact one by `1.26 e` and its exit above it by as much, while this test's own
    /// rounding (as the unfused test's) is within `3 u |t|`, under `e / 5`. So each
    /// axis's interval is then widened by `2 e`, the greatest `c_near - c_far` of the
    /// packet's rays. (The interval test written as multiply-adds, `P s - c` at the
    /// corners of `s` and `c`, loses the tie between a ray's origin and its `c` and culls
    /// less: 6% more instructions on the bunny.)
    ///
    /// `near[i]` is set to a lower bound of the rays' entry distances into child `i`.
    #[inline(always)]
    fn may_enter<K: Kernels, const N: usize, const FUSED: bool>(
        &self,
        node: &WideNode<N>,
        bound: f32,
        near: &mut [f32; N],
    ) -> u32 {
        let margin = if FUSED { self.margin } else { [0.0; 3] };
        let mut ok = [0u32; N];
        for (i, ok) in ok.iter_mut().enumerate() {
            let (mut tn, mut tf) = (0.0f32, f32::INFINITY);
            for (a, &m) in margin.iter().enumerate() {
                let (pn, pf) = if self.neg[a] {
                    (node.hi[a][i], node.lo[a][i])
                } else {
                    (node.lo[a][i], node.hi[a][i])
                };
                let [o0, o1] = self.o_range[a];
                let [i0, i1] = self.inv_range[a];
                // The least and greatest of the four corner products, picked rather than
                // computed: every ray's inverse direction has the sign of `neg` on this
                // axis, so a product moves one known way with each factor, and the
                // rounded products keep that order. The least is at the greatest distance
                // to the near plane where the directions are negative (`i0 <= i1 < 0`),
                // at the least where they are positive, and the greatest the other way:
                // the same values, two products instead of eight (callgrind, the packets
                // of `glint bench` on Sponza: 2.3-2.8% fewer instructions).
                let (od, oe) = if self.neg[a] { (o0, o1) } else { (o1, o0) };
                let (d, e) = (pn - od, pf - oe);
                let least = d * if d >= 0.0 { i0 } else { i1 };
                let most = e * if e >= 0.0 { i1 } else { i0 };
                (tn, tf) = match FUSED {
                    true => (max(tn, least - m), min(tf, most + m)),
                    false => (max(tn, least), min(tf, most)),
                };
            }
            near[i] = tn;
            *ok = u32::from(tn <= tf * ROUND_UP && tn < bound);
        }
        // SAFETY: `K`'s instruction set is enabled where this is instantiated.
        unsafe { K::bits(&ok) }
    }

    /// [`PacketRays::enter`] in the code of kernel `K`, or, for a fused packet where `K`
    /// has no FMA, in a function compiled with it (as `fused_boxes_fma`).
    #[inline(always)]
    fn enter_in<K: Kernels, const N: usize, const FUSED: bool>(
        &self,
        node: &WideNode<N>,
        i: usize,
        t: &[f32; MAX_PACKET_RAYS],
    ) -> u32 {
        // Only x86 has kernels without FMA (aarch64's baseline has it).
        if FUSED && !K::FMA {
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            // SAFETY: a packet is fused only where the CPU has FMA (`slab::fused`).
            return unsafe { x86::fused_enter_fma(self, node, i, t) };
        }
        // SAFETY: `K`'s instruction set is enabled where this is instantiated.
        unsafe { K::bits(&self.enter::<N, FUSED>(node, i, t)) }
    }

    /// The rays that enter child `i` of `node` before their bound `t[k]` (lane `k` 1 for
    /// ray `k`, else 0; [`Kernels::bits`] makes the lanes a mask in the kernel's own
    /// instruction set): for each ray exactly the test of [`boxes`], or of [`fused_boxes`]
    /// where the packet is fused (so a packet culls nothing the ray alone would visit), 16
    /// rays at once. Left to the compiler's vectoriser: written with intrinsics (two AVX
    /// halves, `movemask`), it ran 3% slower on an AVX-512 CPU, where the compiler uses
    /// one 16-lane vector, and 1.5% fewer instructions on AVX2.
    #[inline(always)]
    fn enter<const N: usize, const FUSED: bool>(
        &self,
        node: &WideNode<N>,
        i: usize,
        t: &[f32; MAX_PACKET_RAYS],
    ) -> [u32; MAX_PACKET_RAYS] {
        let plane = |axis: usize, far: bool| {
            if self.neg[axis] != far { node.hi[axis][i] } else { node.lo[axis][i] }
        };
        let (n0, n1, n2) = (plane(0, false), plane(1, false), plane(2, false));
        let (f0, f1, f2) = (plane(0, true), plane(1, true), plane(2, true));
        let mut ok = [0u32; MAX_PACKET_RAYS];
        if FUSED {
            let (cn, cf) = (&self.c_near, &self.c_far);
            for k in 0..MAX_PACKET_RAYS {
                let s = |p: f32, a: usize, c: &[[f32; MAX_PACKET_RAYS]; 3]| {
                    distance(p, self.inv[a][k], c[a][k])
                };
                let tn = max(max(s(n0, 0, cn), s(n1, 1, cn)), max(s(n2, 2, cn), 0.0));
                let tf = min(min(s(f0, 0, cf), s(f1, 1, cf)), s(f2, 2, cf));
                ok[k] = u32::from(tn <= tf && tn < t[k]);
            }
            return ok;
        }
        for k in 0..MAX_PACKET_RAYS {
            let s = |p: f32, a: usize| (p - self.o[a][k]) * self.inv[a][k];
            // The last far plane wrapped, as in `boxes`.
            let tn = max(max(s(n0, 0), s(n1, 1)), max(s(n2, 2), 0.0));
            let tf = min(min(s(f0, 0), s(f1, 1)), min(s(f2, 2), f32::INFINITY)) * ROUND_UP;
            ok[k] = u32::from(tn <= tf && tn < t[k]);
        }
        ok
    }
}

/// The greatest of a packet's bounds, as a tree of pairs (the lanes' own order would make
/// a chain of 16 dependent steps).
#[inline(always)]
fn greatest(t: &[f32; MAX_PACKET_RAYS]) -> f32 {
    pairwise(t, max)
}

/// The least of a packet's values, as [`greatest`] takes the greatest.
#[inline(always)]
fn least(t: &[f32; MAX_PACKET_RAYS]) -> f32 {
    pairwise(t, min)
}

/// `pick` (`min` or `max`) of 16 values as a tree of pairs, in loops: `array::from_fn`'s
/// closures stay out of line (see `PacketRays::new`).
#[inline(always)]
fn pairwise(t: &[f32; MAX_PACKET_RAYS], pick: fn(f32, f32) -> f32) -> f32 {
    let mut h = [0.0f32; 8];
    for k in 0..8 {
        h[k] = pick(t[k], t[k + 8]);
    }
    let mut q = [0.0f32; 4];
    for k in 0..4 {
        q[k] = pick(h[k], h[k + 4]);
    }
    pick(pick(q[0], q[2]), pick(q[1], q[3]))
}

/// [`cull_bound`] of each ray's bound, in a loop (see [`greatest`]).
#[inline(always)]
fn culls(t: &[f32; MAX_PACKET_RAYS]) -> [f32; MAX_PACKET_RAYS] {
    let mut c = [0.0f32; MAX_PACKET_RAYS];
    for k in 0..MAX_PACKET_RAYS {
        c[k] = cull_bound(t[k]);
    }
    c
}

/// Bit `k` set where `d < t[k]`.
#[inline(always)]
fn below<K: Kernels>(d: f32, t: &[f32; MAX_PACKET_RAYS]) -> u32 {
    let mut ok = [0u32; MAX_PACKET_RAYS];
    for (ok, &t) in ok.iter_mut().zip(t) {
        *ok = u32::from(d < t);
    }
    // SAFETY: `K`'s instruction set is enabled where this is instantiated.
    unsafe { K::bits(&ok) }
}

/// The rays of `mask`, one index at a time (or the children of a child mask).
#[inline(always)]
fn rays_of(mut mask: u32) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (mask != 0).then(|| {
            let k = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            k
        })
    })
}

/// The closest hits of a packet in a tree with nodes; `false` (and nothing traced) where
/// its rays do not make a [`PacketRays`] packet. The packet descends the tree together, each node's
/// children tested against all its rays at once, each child entered with the rays that
/// reach it (nearest child first by its nearest ray's entry); each ray tests the
/// triangles of the leaves it reaches with its own bound, on the kernels `K`.
#[inline(always)]
fn closest_packet<K: Kernels, const N: usize, F: HitFilter>(
    bvh: &WideBvh<N>,
    rays: &[Ray],
    t_max: f32,
    skip: u32,
    filter: &F,
    hits: &mut [Option<Hit>],
) -> bool {
    // Made here, with `K`'s instruction set enabled, so that its lane loops use it.
    let Some(rays) = &PacketRays::new(rays, &bvh.reach) else {
        return false;
    };
    // One loop per form of the box test, as in `closest`.
    match rays.fused {
        true => closest_packet_from::<K, N, F, true>(bvh, rays, t_max, skip, filter, hits),
        false => closest_packet_from::<K, N, F, false>(bvh, rays, t_max, skip, filter, hits),
    }
    true
}

/// [`closest_packet`] from the root, the box tests fused where `FUSED`.
#[inline(always)]
fn closest_packet_from<K: Kernels, const N: usize, F: HitFilter, const FUSED: bool>(
    bvh: &WideBvh<N>,
    rays: &PacketRays,
    t_max: f32,
    skip: u32,
    filter: &F,
    hits: &mut [Option<Hit>],
) {
    // Each ray's bound for leaves, and for boxes ([`cull_bound`]).
    let mut t = [f32::NEG_INFINITY; MAX_PACKET_RAYS];
    t[..rays.n].fill(t_max);
    let mut cull = culls(&t);
    // Uninitialised, as in `closest`: zeroing its 6 KiB was half the instructions of a
    // bunny packet (a `memset` call per packet).
    let mut stack = CacheLine([const { MaybeUninit::<(u32, u32, f32)>::uninit() }; STACK]);
    let stack = &mut stack.0;
    let mut sp = 0usize;
    let (mut code, mut mask) = (0u32, (1u32 << rays.n) - 1);
    let mut lower = [0.0f32; N];
    loop {
        if code & LEAF == 0 {
            let node = &bvh.nodes[code as usize];
            let base = sp;
            for i in rays_of(rays.may_enter::<K, N, FUSED>(node, greatest(&cull), &mut lower)) {
                let m = rays.enter_in::<K, N, FUSED>(node, i, &cull) & mask;
                if m == 0 {
                    continue;
                }
                // The packet's entry bound orders the children and culls them as they
                // are popped: never above a ray's own entry, so nothing is culled that
                // the ray would visit.
                let d = lower[i];
                // Sorted descending by distance above `base`, so the nearest is on top.
                let mut j = sp;
                // SAFETY: slots base..sp were written above.
                while j > base && unsafe { stack[slot(j - 1)].assume_init() }.2 < d {
                    stack[slot(j)] = stack[slot(j - 1)];
                    j -= 1;
                }
                stack[slot(j)] = MaybeUninit::new((node.child[i], m, d));
                sp += 1;
            }
        } else {
            for k in rays_of(mask) {
                // What the triangle tests take of ray `k`, once for the leaf.
                let (o, shear) = (rays.origin(k), rays.shear(k));
                for pk in &bvh.packets[leaf_packets(code)] {
                    // As in `closest`; `hits` starts empty.
                    let bound = if hits[k].is_some() { just_above(t[k]) } else { t[k] };
                    // SAFETY: `K`'s instruction set is enabled where this is instantiated.
                    let (m, tt, a, b) = unsafe { K::packet(pk, &o, &shear, bound, skip) };
                    let m = if m != 0 { filter.lanes(m, &pk.slot, &a, &b) } else { 0 };
                    if m != 0 {
                        let lane = nearest(m, &tt, &pk.slot);
                        if takes_tie(hits[k].map(|h| h.part), t[k], tt[lane], pk.slot[lane]) {
                            t[k] = tt[lane];
                            cull[k] = cull_bound(t[k]);
                            hits[k] =
                                Some(Hit::with_part(tt[lane], a[lane], b[lane], pk.slot[lane]));
                        }
                    }
                }
            }
        }
        // The next entry with a ray whose bound is still beyond the entry: a ray whose
        // bound is not cannot find anything closer in it.
        loop {
            if sp == 0 {
                return;
            }
            sp -= 1;
            // SAFETY: every slot below sp has been written.
            let (c, m, d) = unsafe { stack[slot(sp)].assume_init() };
            let live = below::<K>(d, &cull) & m;
            if live != 0 {
                (code, mask) = (c, live);
                break;
            }
        }
    }
}

/// Whether each ray of a packet is blocked before its bound `t_max[k]`, the packet
/// descending the tree together as in [`closest_packet`]; a blocked ray leaves the
/// packet, and the traversal ends when none is left.
#[inline(always)]
fn any_packet<K: Kernels, const N: usize, F: HitFilter>(
    bvh: &WideBvh<N>,
    rays: &[Ray],
    t_max: &[f32],
    skip: u32,
    filter: &F,
    blocked: &mut [bool],
) -> bool {
    // As in `closest_packet`.
    let Some(rays) = &PacketRays::new(rays, &bvh.reach) else {
        return false;
    };
    match rays.fused {
        true => any_packet_from::<K, N, F, true>(bvh, rays, t_max, skip, filter, blocked),
        false => any_packet_from::<K, N, F, false>(bvh, rays, t_max, skip, filter, blocked),
    }
    true
}

/// [`any_packet`] from the root, the box tests fused where `FUSED`.
#[inline(always)]
fn any_packet_from<K: Kernels, const N: usize, F: HitFilter, const FUSED: bool>(
    bvh: &WideBvh<N>,
    rays: &PacketRays,
    t_max: &[f32],
    skip: u32,
    filter: &F,
    blocked: &mut [bool],
) {
    let mut t = [f32::NEG_INFINITY; MAX_PACKET_RAYS];
    t[..rays.n].copy_from_slice(&t_max[..rays.n]);
    let mut cull = culls(&t);
    let mut alive = (1u32 << rays.n) - 1;
    let mut stack = CacheLine([const { MaybeUninit::<(u32, u32)>::uninit() }; STACK]);
    let stack = &mut stack.0;
    let mut sp = 0usize;
    let (mut code, mut mask) = (0u32, alive);
    let mut lower = [0.0f32; N];
    loop {
        if code & LEAF == 0 {
            let node = &bvh.nodes[code as usize];
            for i in rays_of(rays.may_enter::<K, N, FUSED>(node, greatest(&cull), &mut lower)) {
                let m = rays.enter_in::<K, N, FUSED>(node, i, &cull) & mask;
                if m != 0 {
                    stack[slot(sp)] = MaybeUninit::new((node.child[i], m));
                    sp += 1;
                }
            }
        } else {
            for k in rays_of(mask & alive) {
                let (o, shear) = (rays.origin(k), rays.shear(k));
                for pk in &bvh.packets[leaf_packets(code)] {
                    // SAFETY: as in `closest_packet`.
                    let (m, _, a, b) = unsafe { K::packet(pk, &o, &shear, t[k], skip) };
                    if m != 0 && filter.lanes(m, &pk.slot, &a, &b) != 0 {
                        blocked[k] = true;
                        alive &= !(1 << k);
                        // Blocked rays enter no box again.
                        (t[k], cull[k]) = (f32::NEG_INFINITY, f32::NEG_INFINITY);
                        break;
                    }
                }
            }
            if alive == 0 {
                return;
            }
        }
        loop {
            if sp == 0 {
                return;
            }
            sp -= 1;
            // SAFETY: every slot below sp has been written.
            let (c, m) = unsafe { stack[slot(sp)].assume_init() };
            if m & alive != 0 {
                (code, mask) = (c, m & alive);
                break;
            }
        }
    }
}

impl<const N: usize> WideBvh<N> {
    /// The closest hits of up to [`MAX_PACKET_RAYS`] rays at once (`hits[k]` for
    /// `rays[k]`, each within `(0, t_max)`, `skip` left out): the packet descends the tree
    /// together, each node's child boxes tested against all its rays at once (for each ray
    /// exactly its own box test, so no node a ray needs is culled), and each ray tests the
    /// triangles of the leaves it reaches with its own distance bound. The hits are those
    /// [`WideBvh::intersect`] finds, exact ties included (`accel/ties.rs`). Packets whose rays
    /// point to both sides of an axis (or along one) are traced ray by ray. Best for
    /// coherent rays: camera rays of a small tile, shadow rays toward one light.
    pub fn intersect_packet(
        &self,
        isa: Isa,
        rays: &[Ray],
        t_max: f32,
        skip: u32,
        hits: &mut [Option<Hit>],
    ) {
        self.intersect_packet_filtered(isa, rays, t_max, skip, &AllHits, hits);
    }

    /// [`WideBvh::intersect_packet`] counting only the hits `filter` keeps.
    pub fn intersect_packet_filtered<F: HitFilter>(
        &self,
        isa: Isa,
        rays: &[Ray],
        t_max: f32,
        skip: u32,
        filter: &F,
        hits: &mut [Option<Hit>],
    ) {
        let n = rays.len().min(hits.len()).min(MAX_PACKET_RAYS);
        let (rays, hits) = (&rays[..n], &mut hits[..n]);
        hits.fill(None);
        let traced = !self.nodes.is_empty()
            && self.dispatch_closest_packet(isa, rays, t_max, skip, filter, hits);
        if !traced {
            for (h, r) in hits.iter_mut().zip(rays) {
                *h = self.intersect_filtered(isa, r, t_max, skip, filter, &mut ());
            }
        }
    }

    /// Whether each of up to [`MAX_PACKET_RAYS`] rays is blocked within `(0, t_max[k])`
    /// (`skip` left out), traced as a packet like [`WideBvh::intersect_packet`]; the
    /// answers are exactly [`WideBvh::occluded`]'s.
    pub fn occluded_packet(
        &self,
        isa: Isa,
        rays: &[Ray],
        t_max: &[f32],
        skip: u32,
        blocked: &mut [bool],
    ) {
        self.occluded_packet_filtered(isa, rays, t_max, skip, &AllHits, blocked);
    }

    /// [`WideBvh::occluded_packet`] counting only the hits `filter` keeps.
    pub fn occluded_packet_filtered<F: HitFilter>(
        &self,
        isa: Isa,
        rays: &[Ray],
        t_max: &[f32],
        skip: u32,
        filter: &F,
        blocked: &mut [bool],
    ) {
        let n = rays.len().min(t_max.len()).min(blocked.len()).min(MAX_PACKET_RAYS);
        let (rays, t_max, blocked) = (&rays[..n], &t_max[..n], &mut blocked[..n]);
        blocked.fill(false);
        let traced = !self.nodes.is_empty()
            && self.dispatch_any_packet(isa, rays, t_max, skip, filter, blocked);
        if !traced {
            for ((b, r), &t) in blocked.iter_mut().zip(rays).zip(t_max) {
                *b = self.occluded_filtered(isa, r, t, skip, filter, &mut ());
            }
        }
    }

    /// The packet traversal of `isa`: `false` where it traces nothing (the caller then
    /// takes the rays one by one).
    #[inline(always)]
    fn dispatch_closest_packet<F: HitFilter>(
        &self,
        isa: Isa,
        rays: &[Ray],
        t_max: f32,
        skip: u32,
        filter: &F,
        hits: &mut [Option<Hit>],
    ) -> bool {
        by_isa!(
            isa,
            // The AVX2 instance on AVX-512 CPUs too (see `x86::packet_paths!`'s uses).
            closest_packet_avx2,
            closest_packet_avx2,
            closest_packet_sse41,
            (self, rays, t_max, skip, filter, hits),
            portable::closest_packet(isa, self, rays, t_max, skip, filter, hits)
        )
    }

    /// [`WideBvh::dispatch_closest_packet`] for any hit.
    #[inline(always)]
    fn dispatch_any_packet<F: HitFilter>(
        &self,
        isa: Isa,
        rays: &[Ray],
        t_max: &[f32],
        skip: u32,
        filter: &F,
        blocked: &mut [bool],
    ) -> bool {
        by_isa!(
            isa,
            any_packet_avx2,
            any_packet_avx2,
            any_packet_sse41,
            (self, rays, t_max, skip, filter, blocked),
            portable::any_packet(isa, self, rays, t_max, skip, filter, blocked)
        )
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::super::bvh::{BoxTest, FusedSlab, Node};
    use super::*;
    use crate::geometry::{Mesh, NO_PART, Traversal};
    use crate::math::Vec3;
    use crate::test_rng::Rng;

    pub(crate) fn soup(rng: &mut Rng, n: usize, spread: f32, size: f32) -> Vec<[Vec3; 3]> {
        (0..n)
            .map(|_| {
                let c = rng.vec(spread);
                [c + rng.vec(size), c + rng.vec(size), c + rng.vec(size)]
            })
            .collect()
    }

    /// Each kernel's lane masks, against bits set one at a time by hand: for 16 lanes
    /// (two AVX, four SSE vectors), 8 (a node's children), 4, and 6 (no whole vector,
    /// lane by lane), over random patterns and the extremes.
    #[test]
    fn kernels_turn_lanes_into_their_bits() {
        fn check<const L: usize>(rng: &mut Rng) {
            let mut patterns = vec![[0u32; L], [1u32; L]];
            patterns.extend((0..200).map(|_| std::array::from_fn(|_| u32::from(rng.next() < 0.5))));
            for ok in &patterns {
                let mut want = 0u32;
                for (k, &b) in ok.iter().enumerate() {
                    if b == 1 {
                        want += 1 << k;
                    }
                }
                // SAFETY: the baseline's kernels run everywhere.
                assert_eq!(unsafe { Portable::bits(ok) }, want, "portable {ok:?}");
                #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
                {
                    if Isa::Sse41.supported() {
                        // SAFETY: the CPU has SSE4.1.
                        assert_eq!(unsafe { x86::Sse::bits(ok) }, want, "sse4.1 {ok:?}");
                    }
                    if Isa::Avx2.supported() {
                        // SAFETY: the CPU has AVX2.
                        assert_eq!(unsafe { x86::Avx::bits(ok) }, want, "avx2 {ok:?}");
                    }
                }
            }
        }
        let mut rng = Rng(0x5eed_b175);
        check::<16>(&mut rng);
        check::<8>(&mut rng);
        check::<4>(&mut rng);
        check::<6>(&mut rng);
    }

    /// The hit as bits, so that the comparison is exact.
    fn bits(h: Option<Hit>) -> Option<(u32, u32, u32, u32)> {
        h.map(|h| (h.t.to_bits(), h.a.to_bits(), h.b.to_bits(), h.part))
    }

    /// Every traversal this CPU runs finds, on random rays, exactly the binary BVH's
    /// closest hit (distance, barycentrics, triangle) and any-hit answer, also when a
    /// triangle is skipped; and the counts it reports are those of a real traversal.
    #[test]
    fn every_wide_path_agrees_with_the_binary_bvh() {
        let mut rng = Rng(0x51ed_2701);
        let traversals = Traversal::supported();
        assert!(traversals.len() >= 3, "{traversals:?}");
        for (n, size) in [(1, 2.0), (5, 1.0), (37, 1.0), (500, 0.6), (6000, 0.25)] {
            let tris = soup(&mut rng, n, 10.0, size);
            let mut mesh = Mesh::from_triangles(&tris);
            let rays: Vec<(Ray, f32)> = (0..4000)
                .map(|k| {
                    let t_max = if k % 3 == 0 { f32::INFINITY } else { rng.next() * 20.0 };
                    (Ray::new(rng.vec(15.0), rng.dir()), t_max)
                })
                .collect();
            let reference: Vec<_> = rays
                .iter()
                .map(|(r, t)| {
                    let h = mesh.intersect_binary(r, *t, NO_PART, &mut ());
                    let skip = h.map_or(NO_PART, |h| h.part);
                    (
                        bits(h),
                        mesh.occluded_binary(r, *t, NO_PART, &mut ()),
                        bits(mesh.intersect_binary(r, *t, skip, &mut ())),
                        skip,
                    )
                })
                .collect();
            let hits = reference.iter().filter(|r| r.0.is_some()).count();
            assert!(n < 500 || hits > 80, "{n}: {hits} hits");
            for &tr in &traversals {
                assert_eq!(mesh.set_traversal(tr), tr);
                let mut stats = TraversalStats::default();
                for ((r, t), want) in rays.iter().zip(&reference) {
                    let got = mesh.intersect_observed(r, *t, NO_PART, &mut stats);
                    assert_eq!(bits(got), want.0, "{tr:?} {n} {r:?} {t}");
                    assert_eq!(mesh.occluded(r, *t, NO_PART), want.1, "{tr:?} {n} {r:?}");
                    assert_eq!(bits(mesh.intersect(r, *t, want.3)), want.2, "{tr:?} {n} skip");
                }
                // A hit needs at least one triangle test; a wide tree visits its root.
                assert!(stats.prims >= hits as u64, "{tr:?} {stats:?}");
                if tr != Traversal::Binary {
                    assert!(stats.nodes >= rays.len() as u64, "{tr:?} {stats:?}");
                }
            }
        }
    }

    /// A query asked before the CPU's paths are known (the first of a run) finds them and
    /// is answered by its own path, every one: single rays and packets, closest and any
    /// hit, against the binary tree. Forgetting the paths races only with other tests'
    /// queries, which then take the same way and get the same answers.
    #[test]
    fn a_query_before_the_paths_are_known_finds_them_and_is_answered() {
        let mut rng = Rng(0x0f1e_57a7);
        let tris = soup(&mut rng, 3000, 10.0, 1.0);
        let mut mesh = Mesh::from_triangles(&tris);
        let rays: Vec<Ray> = (0..MAX_PACKET_RAYS)
            .map(|_| Ray::new(Vec3::new(0.0, 0.0, 25.0) + rng.vec(4.0), Vec3::NEG_Z))
            .collect();
        let t_max = [f32::INFINITY; MAX_PACKET_RAYS];
        let want: Vec<_> = rays
            .iter()
            .map(|r| bits(mesh.intersect_binary(r, f32::INFINITY, NO_PART, &mut ())))
            .collect();
        let blocked_want: Vec<_> =
            rays.iter().map(|r| mesh.occluded_binary(r, f32::INFINITY, NO_PART, &mut ())).collect();
        assert!(want.iter().filter(|h| h.is_some()).count() > 3, "{want:?}");
        for tr in Traversal::supported() {
            assert_eq!(mesh.set_traversal(tr), tr);
            let forget = || FOUND.store(0, Ordering::Relaxed);
            for (k, r) in rays.iter().enumerate() {
                forget();
                assert_eq!(bits(mesh.intersect(r, f32::INFINITY, NO_PART)), want[k], "{tr:?}");
                // Only a SIMD path looks for the paths (the binary tree and the baseline
                // need none). Tests beside this one may find them too, but none forgets
                // them, so only "found" can be asserted.
                if matches!(tr, Traversal::Bvh4(i) | Traversal::Bvh8(i) if i != Isa::Baseline) {
                    assert_ne!(FOUND.load(Ordering::Relaxed), 0, "{tr:?}: the paths were found");
                }
                forget();
                let blocked = mesh.occluded(r, f32::INFINITY, NO_PART);
                assert_eq!(blocked, blocked_want[k], "{tr:?}");
            }
            forget();
            let mut hits = [None; MAX_PACKET_RAYS];
            mesh.intersect_packet(&rays, f32::INFINITY, NO_PART, &mut hits);
            assert_eq!(hits.map(bits).to_vec(), want, "{tr:?} packet");
            forget();
            let mut blocked = [false; MAX_PACKET_RAYS];
            mesh.occluded_packet(&rays, &t_max, NO_PART, &mut blocked);
            assert_eq!(blocked.to_vec(), blocked_want, "{tr:?} packet");
        }
        assert!(Isa::best().supported() && Isa::Baseline.supported());
    }

    /// The packet's interval test leaves out no child that one of its rays enters, and
    /// its entry bound is never above a ray's own entry distance: boxes of every size,
    /// some touching the rays' origins, and packets from one point and from a patch.
    #[test]
    fn interval_test_keeps_every_child_a_ray_enters() {
        let mut rng = Rng(0x1a7e_0042);
        let (mut entered, mut spared) = (0, 0);
        for round in 0..6000 {
            let eye = rng.vec(8.0);
            let centre = rng.dir();
            // Boxes near the packet's rays, so that many are entered by some rays only.
            let mut node = WideNode::<8>::EMPTY;
            for lane in 0..8 - round % 3 {
                let c = eye + centre * (rng.next() * 10.0) + rng.vec(1.0);
                let e = Vec3::new(rng.next(), rng.next(), rng.next()) * (0.05 + 2.0 * rng.next());
                node.set(lane, &Aabb { min: c - e, max: c + e }, lane as u32);
            }
            let spread = [0.01, 0.1, 0.5][round % 3];
            let n = 1 + (rng.next() * 16.0) as usize;
            let rays: Vec<Ray> = (0..n)
                .map(|_| {
                    let o = if round % 2 == 0 { eye } else { eye + rng.vec(spread) };
                    Ray::new(o, (centre + rng.vec(spread)).normalize())
                })
                .collect();
            let reach = slab::reach(&node_bounds(&node));
            let Some(mut packet) = PacketRays::new(&rays, &reach) else { continue };
            // Both forms of the test on every machine: the constants are made whether or
            // not this CPU's traversals take them.
            packet.fused = round % 4 < 2;
            let mut bound = [f32::NEG_INFINITY; MAX_PACKET_RAYS];
            for b in &mut bound[..n] {
                *b = if rng.next() < 0.3 { f32::INFINITY } else { rng.next() * 12.0 };
            }
            let packet_bound = bound;
            let mut lower = [0.0; 8];
            let may = match packet.fused {
                true => packet.may_enter::<Portable, 8, true>(&node, greatest(&bound), &mut lower),
                false => {
                    packet.may_enter::<Portable, 8, false>(&node, greatest(&bound), &mut lower)
                }
            };
            // The textbook interval product, the least and greatest of all four corners
            // on each axis: `may_enter` picks its corners by the rays' signs, and must
            // find the same entry bounds and children.
            let (mut corners, mut lower4) = (0u32, [0.0f32; 8]);
            for (i, low) in lower4.iter_mut().enumerate() {
                let (mut tn, mut tf) = (0.0f32, f32::INFINITY);
                for a in 0..3 {
                    let m = if packet.fused { packet.margin[a] } else { 0.0 };
                    let (pn, pf) = match packet.neg[a] {
                        true => (node.hi[a][i], node.lo[a][i]),
                        false => (node.lo[a][i], node.hi[a][i]),
                    };
                    let ([o0, o1], [i0, i1]) = (packet.o_range[a], packet.inv_range[a]);
                    let (d0, d1, e0, e1) = (pn - o1, pn - o0, pf - o1, pf - o0);
                    let least = min(min(d0 * i0, d0 * i1), min(d1 * i0, d1 * i1));
                    let most = max(max(e0 * i0, e0 * i1), max(e1 * i0, e1 * i1));
                    (tn, tf) = (max(tn, least - m), min(tf, most + m));
                }
                *low = tn;
                corners |= u32::from(tn <= tf * ROUND_UP && tn < greatest(&bound)) << i;
            }
            assert_eq!(may, corners, "round {round}");
            for (picked, four) in lower.iter().zip(&lower4) {
                // Equal, not bit for bit: a zero may carry either sign.
                assert!(picked == four, "round {round}: {picked} {four}");
            }
            // Each ray's own test, as a single ray traversal makes it, and the packet's
            // 16-ray test of it.
            let mut any = 0;
            for (k, (ray, &bound)) in rays.iter().zip(&bound).enumerate() {
                let mut near = [0.0; 8];
                let prep = Prep::new(ray);
                // What the leaves take of the ray: its origin, and its shear as
                // `Shear::new` makes it, bit for bit (made across the lanes here).
                let (shear, own) = (packet.shear(k), prep.shear());
                assert_eq!(packet.origin(k).map(f32::to_bits), prep.o.map(f32::to_bits));
                assert_eq!(shear.k, own.k, "ray {k} {ray:?}");
                assert_eq!(shear.s.map(f32::to_bits), own.s.map(f32::to_bits), "ray {k}");
                let m = match packet.fused {
                    true => {
                        let f = Fused::of(prep.o, prep.inv_d, &reach).expect("usable");
                        fused_boxes(&node, &prep, &f, bound, &mut near)
                    }
                    false => boxes(&node, &prep, bound, &mut near),
                };
                for i in 0..8 {
                    let own = match packet.fused {
                        true => fold_bits(&packet.enter::<8, true>(&node, i, &packet_bound)),
                        false => fold_bits(&packet.enter::<8, false>(&node, i, &packet_bound)),
                    } >> k
                        & 1;
                    assert_eq!(own, m >> i & 1, "round {round}: ray {k}, child {i}");
                }
                for i in rays_of(m) {
                    assert!(may & 1 << i != 0, "round {round}: child {i} left out");
                    assert!(lower[i] <= near[i], "round {round}: {} > {}", lower[i], near[i]);
                }
                any |= m;
            }
            entered += any.count_ones();
            spared += (!any & !may & 0xff).count_ones();
        }
        // The test is not vacuous, and the interval test spares real work.
        assert!(entered > 1000 && spared > 1000, "{entered} {spared}");
    }

    /// The box around a node's children.
    fn node_bounds<const N: usize>(node: &WideNode<N>) -> Aabb {
        let mut b = Aabb::EMPTY;
        for i in (0..N).filter(|&i| node.child[i] != EMPTY) {
            b = b.union(Aabb {
                min: Vec3::new(node.lo[0][i], node.lo[1][i], node.lo[2][i]),
                max: Vec3::new(node.hi[0][i], node.hi[1][i], node.hi[2][i]),
            });
        }
        b
    }

    /// The fused slab test is conservative: against the slab test in `f64` (whose error,
    /// under 2^-50 of the distance, is far below the margin's 2^-22), no child entered is
    /// missed and no entry distance is above the exact one, also for origins a million
    /// box sizes away (where `P s - o s` cancels) and for direction components down to
    /// 1e-30. Without the margin it fails. Run on the lane loops (the fused instruction
    /// or the library's `fmaf`, the same numbers), and where the CPU has FMA on the AVX
    /// kernel and on the lane loops compiled with FMA for the SSE4.1 and baseline ones.
    #[test]
    fn fused_slab_test_is_conservative() {
        let mut rng = Rng(0xf05e_d5ab);
        let (mut fused, mut entered, mut close) = (0, 0, 0);
        for round in 0..20000 {
            let scale = 10f32.powi((rng.next() * 8.0) as i32 - 3);
            let centre = rng.vec(4.0) * scale;
            let mut node = WideNode::<8>::EMPTY;
            for lane in 0..8 - round % 3 {
                let c = centre + rng.vec(scale);
                let e = Vec3::new(rng.next(), rng.next(), rng.next()) * scale;
                node.set(lane, &Aabb { min: c - e, max: c + e }, lane as u32);
            }
            let reach = slab::reach(&node_bounds(&node));
            let far = [1.0, 1e3, 1e6][round % 3] * scale;
            let mut d = rng.dir();
            if round % 5 == 0 {
                // A direction component almost zero, never zero.
                let axis = (rng.next() * 3.0) as usize % 3;
                let tiny = 10f32.powi(-((rng.next() * 30.0) as i32) - 1);
                d[axis] = if rng.next() < 0.5 { tiny } else { -tiny };
            }
            let mut o = centre - d * far * (0.5 + rng.next()) + rng.vec(scale);
            if round % 7 == 0 {
                // The origin on a face's plane.
                o.x = node.lo[0][0];
            }
            let ray = Ray::new(o, d);
            let prep = Prep::new(&ray);
            let Some(f) = Fused::of(prep.o, prep.inv_d, &reach) else { continue };
            fused += 1;
            let t_max = if round % 2 == 0 { f32::INFINITY } else { far * 2.0 * rng.next() };
            let mut near = [0.0; 8];
            let mask = fused_boxes(&node, &prep, &f, t_max, &mut near);
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            if Isa::Avx2.supported() {
                let mut avx = [0.0; 8];
                // SAFETY: AVX2 and FMA are supported (checked above).
                let m = unsafe {
                    <x86::Avx as Kernels>::boxes(&node, &prep, Some(&f), t_max, &mut avx)
                };
                assert_eq!((m, avx.map(f32::to_bits)), (mask, near.map(f32::to_bits)));
                // And the SSE4.1 and baseline kernels' test, compiled with FMA for them.
                let mut sse = [0.0; 8];
                // SAFETY: FMA is supported (checked above).
                let m = unsafe { x86::fused_boxes_fma(&node, &prep, &f, t_max, &mut sse) };
                assert_eq!((m, sse.map(f32::to_bits)), (mask, near.map(f32::to_bits)));
            }
            // The binary tree's fused test, where this machine's traversals take it,
            // gives every box the same answer, bit for bit.
            if let Some(test) = FusedSlab::new(&ray, &reach) {
                for i in (0..8).filter(|&i| node.child[i] != EMPTY) {
                    let b = Aabb {
                        min: Vec3::new(node.lo[0][i], node.lo[1][i], node.lo[2][i]),
                        max: Vec3::new(node.hi[0][i], node.hi[1][i], node.hi[2][i]),
                    };
                    let want = if mask & 1 << i != 0 { near[i] } else { f32::INFINITY };
                    let got = test.entry(&Node::leaf_for_tests(b, 0, 1), t_max);
                    assert_eq!(got.to_bits(), want.to_bits(), "round {round}: child {i}");
                }
            }
            for (i, &near) in near.iter().enumerate() {
                if node.child[i] == EMPTY {
                    assert!(mask & 1 << i == 0, "round {round}: empty lane {i} entered");
                    continue;
                }
                let (mut tn, mut tf) = (0.0f64, f64::INFINITY);
                for a in 0..3 {
                    let t0 = (node.lo[a][i] as f64 - o[a] as f64) / d[a] as f64;
                    let t1 = (node.hi[a][i] as f64 - o[a] as f64) / d[a] as f64;
                    tn = tn.max(t0.min(t1));
                    tf = tf.min(t0.max(t1));
                }
                let slack = 2f64.powi(-50);
                if tn <= tf && tn < t_max as f64 {
                    entered += 1;
                    close += usize::from(tf - tn < 1e-4 * tn.abs().max(tf.abs()));
                    assert!(mask & 1 << i != 0, "round {round}: child {i} missed, {tn} {tf}");
                    assert!(
                        near as f64 <= tn + tn.abs() * slack,
                        "round {round}: child {i} entered at {near} after {tn}"
                    );
                }
            }
        }
        assert!(fused > 15000 && entered > 20000 && close > 100, "{fused} {entered} {close}");
    }

    /// Packets of coherent rays (from one point through a small patch, and from points
    /// of a patch toward one light) find exactly the hits of single rays on every path,
    /// also for t_max bounds that differ per ray; incoherent packets fall back.
    #[test]
    fn packets_agree_with_single_rays() {
        let mut rng = Rng(0x0bad_cafe);
        let tris = soup(&mut rng, 4000, 10.0, 0.4);
        let mut mesh = Mesh::from_triangles(&tris);
        for &tr in &Traversal::supported() {
            mesh.set_traversal(tr);
            let (mut hit_count, mut blocked_count) = (0, 0);
            for _ in 0..300 {
                let eye = rng.vec(14.0);
                let centre = rng.dir();
                let n = 1 + (rng.next() * 16.0) as usize;
                let rays: Vec<Ray> =
                    (0..n).map(|_| Ray::new(eye, (centre + rng.vec(0.05)).normalize())).collect();
                let mut hits = vec![None; n];
                mesh.intersect_packet(&rays, f32::INFINITY, NO_PART, &mut hits);
                for (r, h) in rays.iter().zip(&hits) {
                    assert_eq!(bits(*h), bits(mesh.intersect(r, f32::INFINITY, NO_PART)), "{tr:?}");
                    hit_count += h.is_some() as usize;
                }
                // Shadow rays from a patch around a point toward a light.
                let light = rng.vec(20.0);
                let at = rng.vec(8.0);
                let (rays, t_max): (Vec<Ray>, Vec<f32>) = (0..n)
                    .map(|_| {
                        let o = at + rng.vec(0.3);
                        let to = light - o;
                        (Ray::new(o, to.normalize()), to.length() * (0.5 + rng.next() * 0.5))
                    })
                    .unzip();
                let mut blocked = vec![false; n];
                mesh.occluded_packet(&rays, &t_max, NO_PART, &mut blocked);
                for ((r, t), b) in rays.iter().zip(&t_max).zip(&blocked) {
                    assert_eq!(*b, mesh.occluded(r, *t, NO_PART), "{tr:?}");
                    blocked_count += *b as usize;
                }
            }
            assert!(hit_count > 200 && blocked_count > 100, "{tr:?} {hit_count} {blocked_count}");
            // Incoherent rays (any direction): traced one by one, same answers.
            let rays: Vec<Ray> = (0..40).map(|_| Ray::new(rng.vec(12.0), rng.dir())).collect();
            let mut hits = vec![None; 40];
            mesh.intersect_packet(&rays, 30.0, NO_PART, &mut hits);
            for (r, h) in rays.iter().zip(&hits) {
                assert_eq!(bits(*h), bits(mesh.intersect(r, 30.0, NO_PART)));
            }
        }
    }
}
