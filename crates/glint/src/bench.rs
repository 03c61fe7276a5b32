//! The mesh benchmark of `glint bench`: the rays of `shared/bench-rays.md` (the project
//! keeps a copy of its definition in `docs/bench-rays.md`), cast exactly as written so
//! that the figures and checksums can be set beside any other ray tracer's.
//!
//! Three kinds of rays on one triangle mesh: primary (one per pixel, closest hit), shadow
//! (from each primary hit to a point light, any hit) and diffuse (from each primary hit
//! in a cosine-distributed direction, closest hit, fresh random numbers every frame).
//! Every formula is evaluated in `f32`, one operation at a time in the order the page
//! writes it, without fused multiply-adds; the helpers below spell the order out rather
//! than trust a vector library's `dot` or `length`.

use crate::accel::{BuildQuality, Observer, TraversalStats};
use crate::geometry::{Hit, Mesh, NO_PART, Traversal};
use crate::math::{Aabb, Ray, Vec3};
use crate::obj::ObjMesh;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::Instant;

/// Tiles of this many pixels square are handed to the threads one at a time.
pub const TILE: u32 = 16;

/// What `glint bench` may change; the defaults are the page's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BenchOptions {
    pub width: u32,
    pub height: u32,
    /// Vertical field of view, degrees.
    pub fov: f32,
    /// Camera position and target; `None` frames the mesh as the page says.
    pub camera: Option<(Vec3, Vec3)>,
    /// The point light; `None` puts it above the mesh as the page says.
    pub light: Option<Vec3>,
    /// The mesh's traversal; `None`: the fastest this CPU runs ([`Traversal::best`]).
    pub traversal: Option<Traversal>,
    /// How good a tree to build (the default: binned SAH, as every mesh of a scene).
    pub quality: BuildQuality,
    /// Run the worker threads with flush-to-zero and denormals-are-zero
    /// ([`crate::fp::enable_ftz_daz`]).
    pub ftz: bool,
    /// Also count node visits and triangle tests per ray of each kind (frame 0, one
    /// thread, not timed).
    pub stats: bool,
}

impl Default for BenchOptions {
    fn default() -> Self {
        BenchOptions {
            width: 512,
            height: 512,
            fov: 45.0,
            camera: None,
            light: None,
            traversal: None,
            quality: BuildQuality::Sah,
            ftz: false,
            stats: false,
        }
    }
}

/// `(a.x*a.x + a.y*a.y) + a.z*a.z`, in that order.
#[inline(always)]
fn dot(a: Vec3, b: Vec3) -> f32 {
    (a.x * b.x + a.y * b.y) + a.z * b.z
}

#[inline(always)]
fn length(a: Vec3) -> f32 {
    dot(a, a).sqrt()
}

/// `a * (1 / sqrt((a.x*a.x + a.y*a.y) + a.z*a.z))`.
#[inline(always)]
fn normalize(a: Vec3) -> Vec3 {
    a * (1.0 / length(a))
}

#[inline(always)]
fn cross(a: Vec3, b: Vec3) -> Vec3 {
    Vec3::new(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x)
}

/// The page's hash: PCG's output permutation (RXS-M-XS) of one LCG step.
#[inline]
pub fn pcg(v: u32) -> u32 {
    let state = v.wrapping_mul(747796405).wrapping_add(2891336453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277803737);
    (word >> 22) ^ word
}

/// The camera, the light and the constants of every ray, derived from the mesh's bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BenchSetup {
    pub width: u32,
    pub height: u32,
    /// Bounds of every vertex of the file.
    pub lo: Vec3,
    pub hi: Vec3,
    pub diag: f32,
    pub pos: Vec3,
    pub target: Vec3,
    pub light: Vec3,
    /// `1e-4 * diag`: how far secondary rays start off the surface.
    pub eps: f32,
    fwd: Vec3,
    right: Vec3,
    up: Vec3,
    tan_half: f32,
    aspect: f32,
    fov: f32,
}

/// Where a primary ray hit: the point and the unit geometric normal facing the camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrimaryHit {
    pub p: Vec3,
    pub n: Vec3,
}

impl BenchSetup {
    /// The setup for a mesh whose vertices span `bounds`.
    pub fn new(bounds: Aabb, options: &BenchOptions) -> BenchSetup {
        let (lo, hi) = (bounds.min, bounds.max);
        let c = (lo + hi) * 0.5;
        let half = (hi - lo) * 0.5;
        let diag = 2.0 * length(half);
        let (w, h) = (options.width, options.height);
        let aspect = w as f32 / h as f32;
        let tan_half = (options.fov * 0.5 * std::f32::consts::PI / 180.0).tan();
        let (pos, target) = options.camera.unwrap_or_else(|| {
            let dist = half.z + 1.1 * half.y.max(half.x / aspect) / tan_half;
            (Vec3::new(c.x, c.y, c.z + dist), c)
        });
        let fwd = normalize(target - pos);
        let mut world_up = Vec3::Y;
        if length(cross(fwd, world_up)) < 1e-6 {
            world_up = Vec3::Z;
        }
        let right = normalize(cross(fwd, world_up));
        let up = cross(right, fwd);
        let light = options.light.unwrap_or(Vec3::new(c.x, hi.y + 0.5 * diag, c.z));
        BenchSetup {
            width: w,
            height: h,
            lo,
            hi,
            diag,
            pos,
            target,
            light,
            eps: 1e-4 * diag,
            fwd,
            right,
            up,
            tan_half,
            aspect,
            fov: options.fov,
        }
    }

    /// The vertical field of view, degrees.
    pub fn fov(&self) -> f32 {
        self.fov
    }

    /// The primary ray through pixel `(x, y)`, `y = 0` at the top.
    #[inline]
    pub fn primary(&self, x: u32, y: u32) -> Ray {
        let (w, h) = (self.width as f32, self.height as f32);
        let sx = (2.0 * (x as f32 + 0.5) / w - 1.0) * self.tan_half * self.aspect;
        let sy = (1.0 - 2.0 * (y as f32 + 0.5) / h) * self.tan_half;
        Ray::new(self.pos, normalize((self.fwd + self.right * sx) + self.up * sy))
    }

    /// The hit point and camera-facing normal of a primary hit on triangle `tri`.
    #[inline]
    pub fn primary_hit(&self, ray: &Ray, t: f32, tri: &[Vec3; 3]) -> PrimaryHit {
        let p = ray.o + ray.d * t;
        let mut n = normalize(cross(tri[1] - tri[0], tri[2] - tri[0]));
        if dot(n, ray.d) > 0.0 {
            n = -n;
        }
        PrimaryHit { p, n }
    }

    /// The shadow ray of a primary hit and its `t_max`.
    #[inline]
    pub fn shadow(&self, hit: &PrimaryHit) -> (Ray, f32) {
        let o = hit.p + hit.n * self.eps;
        let to = self.light - o;
        let dist = length(to);
        (Ray::new(o, to * (1.0 / dist)), dist - self.eps)
    }

    /// The diffuse ray of a primary hit at pixel `(x, y)` in frame `frame`.
    #[inline]
    pub fn diffuse(&self, hit: &PrimaryHit, frame: u32, x: u32, y: u32) -> Ray {
        let (w, h) = (self.width, self.height);
        let s =
            frame.wrapping_mul(w).wrapping_mul(h).wrapping_add(y.wrapping_mul(w)).wrapping_add(x);
        let u1 = (pcg(s.wrapping_mul(2)) >> 8) as f32 * (1.0 / (1u32 << 24) as f32);
        let u2 = (pcg(s.wrapping_mul(2).wrapping_add(1)) >> 8) as f32 * (1.0 / (1u32 << 24) as f32);
        let r = u1.sqrt();
        let phi = 2.0 * std::f32::consts::PI * u2;
        let (lx, ly, lz) = (r * phi.cos(), r * phi.sin(), (1.0 - u1).max(0.0).sqrt());
        let n = hit.n;
        let sign = 1.0f32.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let t = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let b2 = Vec3::new(b, sign + n.y * n.y * a, -n.y);
        let d = t * lx + b2 * ly + n * lz;
        Ray::new(hit.p + n * self.eps, d)
    }
}

/// The page's checksums.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Checksums {
    pub primary_hits: u64,
    /// Sum of the file-order triangle ids of the primary hits.
    pub primary_id_sum: u64,
    pub occluded: u64,
    /// Of frame 0.
    pub diffuse_hits: u64,
    pub diffuse_id_sum: u64,
}

/// The mesh of the benchmark: only `v` and `f` count, triangles keep file order.
pub fn bench_mesh(obj: &ObjMesh) -> Mesh {
    bench_mesh_with(obj, BuildQuality::Sah)
}

/// [`bench_mesh`] with a tree of the given quality.
pub fn bench_mesh_with(obj: &ObjMesh, quality: BuildQuality) -> Mesh {
    let at = |i: u32| obj.positions.get(i as usize).copied().unwrap_or(Vec3::NAN);
    let tris: Vec<[Vec3; 3]> =
        obj.triangles.iter().map(|t| [at(t[0].v), at(t[1].v), at(t[2].v)]).collect();
    Mesh::from_triangles_with(&tris, quality)
}

/// Bounds of every vertex (used or not), as the page frames the camera.
pub fn vertex_bounds(obj: &ObjMesh) -> Aabb {
    obj.positions.iter().fold(Aabb::EMPTY, |b, &p| b.grow(p))
}

/// The closest hit of a primary or diffuse ray.
#[inline]
fn closest(mesh: &Mesh, ray: &Ray) -> Option<Hit> {
    mesh.intersect(ray, f32::INFINITY, NO_PART)
}

/// [`closest`] reporting to `obs`; `()` is plain [`Mesh::intersect`].
#[inline(always)]
fn closest_observed<O: Observer>(mesh: &Mesh, ray: &Ray, obs: &mut O) -> Option<Hit> {
    if std::mem::size_of::<O>() == 0 {
        // The observer counts nothing: the out-of-line call, as every other caller.
        return closest(mesh, ray);
    }
    mesh.intersect_observed(ray, f32::INFINITY, NO_PART, obs)
}

/// The primary hits of the pixels of `rows` (`y0..y1`, every column), row-major into
/// `pixels`: what the shadow and diffuse rays of [`cast`] and [`cast_packets`] start from.
pub fn primary_hits(
    mesh: &Mesh,
    setup: &BenchSetup,
    pixels: &mut [Option<PrimaryHit>],
    rows: (u32, u32),
) {
    for y in rows.0..rows.1 {
        for x in 0..setup.width {
            let ray = setup.primary(x, y);
            let i = ((y - rows.0) * setup.width + x) as usize;
            pixels[i] = closest(mesh, &ray)
                .and_then(|h| Some(setup.primary_hit(&ray, h.t, mesh.triangle(h.part)?)));
        }
    }
}

/// The checksums, on one thread: what the timed runs must reproduce.
pub fn checksums(mesh: &Mesh, setup: &BenchSetup) -> Checksums {
    let mut hits = vec![None; (setup.width * setup.height) as usize];
    primary_hits(mesh, setup, &mut hits, (0, setup.height));
    let tile = (0, 0, setup.width, setup.height);
    let (primary_hits, primary_id_sum) = cast(Kind::Primary, mesh, setup, &hits, 0, tile);
    let (occluded, _) = cast(Kind::Shadow, mesh, setup, &hits, 0, tile);
    let (diffuse_hits, diffuse_id_sum) = cast(Kind::Diffuse, mesh, setup, &hits, 0, tile);
    Checksums { primary_hits, primary_id_sum, occluded, diffuse_hits, diffuse_id_sum }
}

/// The three kinds of rays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Primary,
    Shadow,
    Diffuse,
}

/// Casts one kind of ray for the pixels `x0..x1, y0..y1`; returns the hits (occluded
/// rays for shadows) and the sum of the hit triangles' file ids.
pub fn cast(
    kind: Kind,
    mesh: &Mesh,
    setup: &BenchSetup,
    hits: &[Option<PrimaryHit>],
    frame: u32,
    rect: (u32, u32, u32, u32),
) -> (u64, u64) {
    cast_observed(kind, mesh, setup, hits, frame, rect, &mut ())
}

/// [`cast`], reporting every traversal's node visits and triangle tests to `obs`.
pub fn cast_observed<O: Observer>(
    kind: Kind,
    mesh: &Mesh,
    setup: &BenchSetup,
    hits: &[Option<PrimaryHit>],
    frame: u32,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
    obs: &mut O,
) -> (u64, u64) {
    let (mut count, mut ids) = (0u64, 0u64);
    for y in y0..y1 {
        for x in x0..x1 {
            let primary = || hits.get((y * setup.width + x) as usize).copied().flatten();
            match kind {
                Kind::Primary => {
                    if let Some(h) = closest_observed(mesh, &setup.primary(x, y), obs) {
                        count += 1;
                        ids += u64::from(mesh.file_index(h.part));
                    }
                }
                Kind::Shadow => {
                    if let Some(p) = primary() {
                        let (ray, t_max) = setup.shadow(&p);
                        let blocked = if std::mem::size_of::<O>() == 0 {
                            mesh.occluded(&ray, t_max, NO_PART)
                        } else {
                            mesh.occluded_observed(&ray, t_max, NO_PART, obs)
                        };
                        count += u64::from(blocked);
                    }
                }
                Kind::Diffuse => {
                    if let Some(p) = primary()
                        && let Some(h) =
                            closest_observed(mesh, &setup.diffuse(&p, frame, x, y), obs)
                    {
                        count += 1;
                        ids += u64::from(mesh.file_index(h.part));
                    }
                }
            }
        }
    }
    (count, ids)
}

/// Side of the pixel blocks traced as one packet (16 rays).
pub const PACKET_SIDE: u32 = 4;

/// [`cast`] for primary or shadow rays, traced as packets of the rays of each 4x4 block
/// of pixels ([`Mesh::intersect_packet`], [`Mesh::occluded_packet`]); the same counts.
/// Diffuse rays are not coherent: they go ray by ray.
pub fn cast_packets(
    kind: Kind,
    mesh: &Mesh,
    setup: &BenchSetup,
    hits: &[Option<PrimaryHit>],
    frame: u32,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
) -> (u64, u64) {
    let (mut count, mut ids) = (0u64, 0u64);
    let mut rays = Vec::with_capacity(16);
    let mut t_max = Vec::with_capacity(16);
    let mut found = [None; 16];
    let mut blocked = [false; 16];
    for by in (y0..y1).step_by(PACKET_SIDE as usize) {
        for bx in (x0..x1).step_by(PACKET_SIDE as usize) {
            rays.clear();
            t_max.clear();
            for y in by..(by + PACKET_SIDE).min(y1) {
                for x in bx..(bx + PACKET_SIDE).min(x1) {
                    match kind {
                        Kind::Primary => rays.push(setup.primary(x, y)),
                        Kind::Shadow => {
                            if let Some(p) =
                                hits.get((y * setup.width + x) as usize).copied().flatten()
                            {
                                let (r, t) = setup.shadow(&p);
                                rays.push(r);
                                t_max.push(t);
                            }
                        }
                        Kind::Diffuse => {
                            let (c, s) = cast(kind, mesh, setup, hits, frame, (x, y, x + 1, y + 1));
                            count += c;
                            ids += s;
                        }
                    }
                }
            }
            match kind {
                Kind::Primary => {
                    mesh.intersect_packet(&rays, f32::INFINITY, NO_PART, &mut found[..rays.len()]);
                    for h in found[..rays.len()].iter().flatten() {
                        count += 1;
                        ids += u64::from(mesh.file_index(h.part));
                    }
                }
                Kind::Shadow => {
                    mesh.occluded_packet(&rays, &t_max, NO_PART, &mut blocked[..rays.len()]);
                    count += blocked[..rays.len()].iter().filter(|&&b| b).count() as u64;
                }
                Kind::Diffuse => {}
            }
        }
    }
    (count, ids)
}

/// The timing of one kind of ray.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct KindTiming {
    /// Rays in one frame.
    pub rays: u64,
    /// Median seconds of a frame.
    pub median_s: f64,
}

impl KindTiming {
    /// Millions of rays per second at the median frame time.
    pub fn mrays_per_s(&self) -> f64 {
        if self.median_s > 0.0 { self.rays as f64 / self.median_s / 1e6 } else { 0.0 }
    }
}

/// Everything `glint bench` reports.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchReport {
    pub triangles: usize,
    pub setup: BenchSetup,
    /// Median of 3 builds, in seconds.
    pub build_s: f64,
    pub bvh_nodes: usize,
    /// Bytes of the BVH's nodes and item order.
    pub bvh_bytes: usize,
    /// Bytes of the whole mesh: triangles, BVH, ids.
    pub mesh_bytes: usize,
    pub threads: usize,
    pub frames: u32,
    pub primary: KindTiming,
    pub shadow: KindTiming,
    pub diffuse: KindTiming,
    pub checksums: Checksums,
    /// The traversal timed.
    pub traversal: Traversal,
    /// The quality the tree was built at.
    pub quality: BuildQuality,
    /// Bytes and nodes of its wide tree (0 for the binary one).
    pub wide_bytes: usize,
    pub wide_nodes: usize,
    /// Children in use over all its nodes (divided by `wide_nodes`: the node fill).
    pub wide_children: usize,
    /// Primary and shadow rays traced as packets of 4x4 pixels ([`cast_packets`]).
    pub primary_packets: KindTiming,
    pub shadow_packets: KindTiming,
    /// Their counts: primary hits, primary id sum, occluded (as in [`Checksums`]).
    pub packet_checksums: (u64, u64, u64),
    /// Per kind (primary, shadow, diffuse), node visits and triangle tests of frame 0
    /// summed over its rays, when asked for.
    pub stats: Option<[TraversalStats; 3]>,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// Runs the whole benchmark on `threads` threads (`None`: every core): three builds,
/// then for each kind one warm-up frame and `frames` timed ones. Fails only when the
/// thread pool cannot be made (more than [`crate::pool::MAX_THREADS`] threads, or none
/// could start).
pub fn run(
    obj: &ObjMesh,
    options: &BenchOptions,
    frames: u32,
    threads: Option<usize>,
) -> Result<BenchReport, crate::pool::PoolError> {
    let pool = crate::pool::thread_pool(threads, options.ftz)?;
    // Built on the pool, so that `--threads` bounds the build as it bounds the rays (on
    // the global pool a one-thread bench built on every core).
    let builds: Vec<(f64, Mesh)> = (0..3)
        .map(|_| {
            let start = Instant::now();
            let mesh = pool.install(|| bench_mesh_with(obj, options.quality));
            (start.elapsed().as_secs_f64(), mesh)
        })
        .collect();
    let build_s = median(builds.iter().map(|b| b.0).collect());
    let mut mesh = builds.into_iter().next().map(|b| b.1).unwrap_or_default();
    if let Some(t) = options.traversal {
        mesh.set_traversal(t);
    }
    let setup = BenchSetup::new(vertex_bounds(obj), options);
    let threads = pool.current_num_threads();

    let (w, h) = (setup.width, setup.height);
    let mut hits = vec![None; (w as usize) * (h as usize)];
    pool.install(|| {
        use rayon::prelude::*;
        hits.par_chunks_mut(w as usize).enumerate().for_each(|(y, row)| {
            primary_hits(&mesh, &setup, row, (y as u32, y as u32 + 1));
        });
    });
    let primary_count = hits.iter().filter(|h| h.is_some()).count() as u64;

    let tiles_x = w.div_ceil(TILE);
    let tiles = (tiles_x * h.div_ceil(TILE)) as usize;
    // One frame of one kind: tiles handed out one at a time from a shared counter.
    let frame = |kind: Kind, index: u32, packets: bool| -> (f64, (u64, u64)) {
        let next = AtomicUsize::new(0);
        let (count, ids) = (AtomicU64::new(0), AtomicU64::new(0));
        let start = Instant::now();
        pool.broadcast(|_| {
            let (mut c, mut s) = (0, 0);
            loop {
                let t = next.fetch_add(1, Ordering::Relaxed);
                if t >= tiles {
                    break;
                }
                let (tx, ty) = (t as u32 % tiles_x, t as u32 / tiles_x);
                let (x0, y0) = (tx * TILE, ty * TILE);
                let rect = (x0, y0, (x0 + TILE).min(w), (y0 + TILE).min(h));
                let (dc, ds) = if packets {
                    cast_packets(kind, &mesh, &setup, &hits, index, rect)
                } else {
                    cast(kind, &mesh, &setup, &hits, index, rect)
                };
                c += dc;
                s += ds;
            }
            count.fetch_add(c, Ordering::Relaxed);
            ids.fetch_add(s, Ordering::Relaxed);
        });
        (start.elapsed().as_secs_f64(), (count.into_inner(), ids.into_inner()))
    };
    let mut sums = [(0u64, 0u64); 3];
    let mut timings = [KindTiming::default(); 3];
    for (k, kind) in [Kind::Primary, Kind::Shadow, Kind::Diffuse].into_iter().enumerate() {
        // The warm-up frame is frame 0; its counts are the checksums.
        sums[k] = frame(kind, 0, false).1;
        let times: Vec<f64> = (0..frames).map(|f| frame(kind, f, false).0).collect();
        let rays = if kind == Kind::Primary { u64::from(w) * u64::from(h) } else { primary_count };
        timings[k] = KindTiming { rays, median_s: median(times) };
    }
    let mut packet_sums = [(0u64, 0u64); 2];
    let mut packet_timings = [KindTiming::default(); 2];
    for (k, kind) in [Kind::Primary, Kind::Shadow].into_iter().enumerate() {
        packet_sums[k] = frame(kind, 0, true).1;
        let times: Vec<f64> = (0..frames).map(|f| frame(kind, f, true).0).collect();
        packet_timings[k] = KindTiming { rays: timings[k].rays, median_s: median(times) };
    }
    Ok(BenchReport {
        triangles: obj.triangles.len(),
        setup,
        build_s,
        bvh_nodes: mesh.bvh().nodes.len(),
        bvh_bytes: mesh.bvh().memory(),
        mesh_bytes: mesh.memory(),
        threads,
        frames,
        primary: timings[0],
        shadow: timings[1],
        diffuse: timings[2],
        checksums: Checksums {
            primary_hits: sums[0].0,
            primary_id_sum: sums[0].1,
            occluded: sums[1].0,
            diffuse_hits: sums[2].0,
            diffuse_id_sum: sums[2].1,
        },
        primary_packets: packet_timings[0],
        shadow_packets: packet_timings[1],
        packet_checksums: (packet_sums[0].0, packet_sums[0].1, packet_sums[1].0),
        traversal: mesh.traversal(),
        quality: options.quality,
        wide_bytes: mesh.wide_memory(),
        wide_nodes: mesh.wide_nodes(),
        wide_children: mesh.wide_children(),
        stats: options.stats.then(|| traversal_stats(&mesh, &setup, &hits)),
    })
}

/// Node visits and triangle tests of every ray of frame 0, per kind.
pub fn traversal_stats(
    mesh: &Mesh,
    setup: &BenchSetup,
    hits: &[Option<PrimaryHit>],
) -> [TraversalStats; 3] {
    let all = (0, 0, setup.width, setup.height);
    [Kind::Primary, Kind::Shadow, Kind::Diffuse].map(|kind| {
        let mut stats = TraversalStats::default();
        cast_observed(kind, mesh, setup, hits, 0, all, &mut stats);
        stats
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obj::{Records, parse};

    #[test]
    fn pcg_matches_the_reference_hash() {
        // pcg_hash of Jarzynski and Olano (2020), computed independently for 0 and 1.
        assert_eq!(pcg(0), 129708002);
        assert_eq!(pcg(1), 2831084092);
    }

    /// A 2x2 quad facing the camera, framed by the default camera: it fills the middle
    /// of the image, so the primary hits are the pixels inside its projection, known in
    /// closed form.
    #[test]
    fn a_quad_facing_the_camera_has_the_known_hit_count() {
        let obj = parse(
            "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nv 0 0 0.5\nf 1 2 3 4\n",
            Records::PositionsOnly,
        )
        .unwrap();
        let mesh = bench_mesh(&obj);
        let options = BenchOptions { width: 64, height: 32, ..Default::default() };
        let setup = BenchSetup::new(vertex_bounds(&obj), &options);
        // Camera on +z looking at the centre of the bounds (0, 0, 0.25); an unused vertex
        // counts for the framing and puts the light in front of the quad.
        assert_eq!((setup.pos.x, setup.pos.y), (0.0, 0.0));
        assert!(setup.pos.z > 1.0);
        let sums = checksums(&mesh, &setup);
        // Pixel centres whose ray meets |x|, |y| <= 1 on the plane z = 0.
        let dist = setup.pos.z;
        let tan_half = (22.5f64).to_radians().tan();
        let aspect = 2.0;
        let mut expected = 0;
        for y in 0..32 {
            for x in 0..64 {
                let sx = (2.0 * (x as f64 + 0.5) / 64.0 - 1.0) * tan_half * aspect;
                let sy = (1.0 - 2.0 * (y as f64 + 0.5) / 32.0) * tan_half;
                // The direction (sx, sy, -1) reaches z = 0 after dist.
                if (sx * dist as f64).abs() <= 1.0 && (sy * dist as f64).abs() <= 1.0 {
                    expected += 1;
                }
            }
        }
        assert!(expected > 50);
        assert_eq!(sums.primary_hits, expected);
        // Ids are 0 and 1: the sum counts the hits on the second triangle.
        assert!(sums.primary_id_sum > 0 && sums.primary_id_sum < sums.primary_hits);
        // Nothing lies between the quad and the light above it; every diffuse ray leaves.
        assert_eq!(sums.occluded, 0);
        assert_eq!(sums.diffuse_hits, 0);
        // The timed run on two threads reproduces the checksums.
        let report = run(&obj, &options, 2, Some(2)).unwrap();
        assert_eq!(report.checksums, sums);
        assert_eq!(
            report.packet_checksums,
            (sums.primary_hits, sums.primary_id_sum, sums.occluded)
        );
        assert_eq!(report.primary.rays, 64 * 32);
        assert_eq!(report.shadow.rays, expected);
        assert_eq!(report.triangles, 2);
    }

    /// A floor under a box: the box shadows part of the floor, and diffuse rays from the
    /// floor hit the box, in numbers the brute-force loop over the triangles confirms.
    #[test]
    fn shadow_and_diffuse_rays_agree_with_brute_force() {
        let obj = parse(
            "v -4 0 -4\nv 4 0 -4\nv 4 0 4\nv -4 0 4\n\
             v -1 0.5 -1\nv 1 0.5 -1\nv 1 0.5 1\nv -1 0.5 1\n\
             f 1 4 3 2\nf 5 8 7 6\n",
            Records::All,
        )
        .unwrap();
        let mesh = bench_mesh(&obj);
        let options = BenchOptions {
            width: 40,
            height: 30,
            camera: Some((Vec3::new(0.0, 6.0, 7.0), Vec3::ZERO)),
            light: Some(Vec3::new(0.5, 4.0, 0.0)),
            ..Default::default()
        };
        let setup = BenchSetup::new(vertex_bounds(&obj), &options);
        let sums = checksums(&mesh, &setup);
        let tris: Vec<[Vec3; 3]> =
            (0..mesh.slots() as u32).map(|s| *mesh.triangle(s).unwrap()).collect();
        let brute = |ray: &Ray, t_max: f32| {
            tris.iter()
                .filter_map(|t| crate::geometry::RayTri::new(ray).intersect(t, t_max, 0))
                .map(|h| h.t)
                .fold(None, |a: Option<f32>, t| Some(a.map_or(t, |a| a.min(t))))
        };
        let (mut occluded, mut diffuse) = (0, 0);
        for y in 0..30 {
            for x in 0..40 {
                let ray = setup.primary(x, y);
                let Some(h) = closest(&mesh, &ray) else { continue };
                let p = setup.primary_hit(&ray, h.t, mesh.triangle(h.part).unwrap());
                let (s, t_max) = setup.shadow(&p);
                occluded += brute(&s, t_max).is_some() as u64;
                diffuse += brute(&setup.diffuse(&p, 0, x, y), f32::INFINITY).is_some() as u64;
            }
        }
        assert!(occluded > 10 && diffuse > 10, "{sums:?}");
        assert_eq!((sums.occluded, sums.diffuse_hits), (occluded, diffuse));
    }
}
