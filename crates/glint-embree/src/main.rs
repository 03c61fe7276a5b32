//! `glint-vs-embree MESH.obj [--camera ...] [--threads N]`: the rays of `glint bench`
//! (docs/bench-rays.md) cast by glint and by Embree 3 alternately on the same thread pool
//! (single rays, and packets: glint's 16 rays against Embree's 8 and 16),
//! medians over the runs, the ratio glint / Embree per ray kind, both builds' times, and
//! the check that both find the same checksums.

use glint::accel::BuildQuality;
use glint::bench::{
    BenchOptions, BenchSetup, Checksums, Kind, PACKET_SIDE, PrimaryHit, TILE, vertex_bounds,
};
use glint::geometry::{Mesh, NO_PART};
use glint::math::{Ray, Vec3};
use glint_embree::embree::{Device, Packet, Quality, Scene};
use glint_embree::{Options, checksums_agree, median, tiles};
use std::time::Instant;

// As `glint` itself, so that its build times are the ones a user of `glint` gets. Embree's
// own blocks ask for huge pages already.
#[global_allocator]
static ALLOC: glint::huge_pages::HugePages = glint::huge_pages::HugePages;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if glint_embree::asks_for_help(&args) {
        println!("{}", glint_embree::help());
        return;
    }
    if let Err(e) = Options::parse(&args).and_then(|o| run(&o)) {
        eprintln!("glint-vs-embree: {e}");
        std::process::exit(1);
    }
}

fn quality(q: u32) -> Quality {
    match q {
        0 => Quality::Low,
        2 => Quality::High,
        _ => Quality::Medium,
    }
}

/// What the tracers share: the triangles in file order and the rays.
struct Setup {
    tris: Vec<[Vec3; 3]>,
    setup: BenchSetup,
}

/// One tracer's answers to the three queries, and its primary hits.
trait Tracer: Sync {
    /// `(t, file index)` of the closest hit.
    fn closest(&self, ray: &Ray) -> Option<(f32, u32)>;
    fn occluded(&self, ray: &Ray, t_max: f32) -> bool;
}

impl Tracer for Mesh {
    #[inline]
    fn closest(&self, ray: &Ray) -> Option<(f32, u32)> {
        self.intersect(ray, f32::INFINITY, NO_PART).map(|h| (h.t, self.file_index(h.part)))
    }
    #[inline]
    fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        Mesh::occluded(self, ray, t_max, NO_PART)
    }
}

impl Tracer for Scene {
    #[inline]
    fn closest(&self, ray: &Ray) -> Option<(f32, u32)> {
        self.intersect(ray.o.to_array(), ray.d.to_array(), f32::INFINITY)
    }
    #[inline]
    fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        Scene::occluded(self, ray.o.to_array(), ray.d.to_array(), t_max)
    }
}

/// One kind of ray over the pixels of one tile, as `glint::bench::cast` counts them.
fn cast(
    t: &impl Tracer,
    s: &Setup,
    kind: Kind,
    hits: &[Option<PrimaryHit>],
    frame: u32,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
) -> (u64, u64) {
    let (mut count, mut ids) = (0u64, 0u64);
    let setup = &s.setup;
    for y in y0..y1 {
        for x in x0..x1 {
            let primary = || hits[(y * setup.width + x) as usize];
            match kind {
                Kind::Primary => {
                    if let Some((_, id)) = t.closest(&setup.primary(x, y)) {
                        count += 1;
                        ids += u64::from(id);
                    }
                }
                Kind::Shadow => {
                    if let Some(p) = primary() {
                        let (ray, t_max) = setup.shadow(&p);
                        count += u64::from(t.occluded(&ray, t_max));
                    }
                }
                Kind::Diffuse => {
                    if let Some(p) = primary()
                        && let Some((_, id)) = t.closest(&setup.diffuse(&p, frame, x, y))
                    {
                        count += 1;
                        ids += u64::from(id);
                    }
                }
            }
        }
    }
    (count, ids)
}

/// Each tracer's own primary hits, from which its shadow and diffuse rays start.
fn primary_hits(t: &impl Tracer, s: &Setup, pool: &rayon::ThreadPool) -> Vec<Option<PrimaryHit>> {
    use rayon::prelude::*;
    let setup = &s.setup;
    pool.install(|| {
        (0..setup.width * setup.height)
            .into_par_iter()
            .map(|i| {
                let (x, y) = (i % setup.width, i / setup.width);
                let ray = setup.primary(x, y);
                let (t, id) = t.closest(&ray)?;
                Some(setup.primary_hit(&ray, t, s.tris.get(id as usize)?))
            })
            .collect()
    })
}

/// Embree's packets of `N` rays: rows of 8 pixels of a tile for `N` = 8, as the earlier
/// sittings measured them, and 4x4 blocks for `N` = 16, the blocks of glint's packets
/// (`glint::bench::PACKET_SIDE`); coherent primary rays and their shadow rays. A pixel
/// whose primary ray missed leaves its shadow lane unused.
fn cast_embree<const N: usize>(
    scene: &Scene,
    s: &Setup,
    kind: Kind,
    hits: &[Option<PrimaryHit>],
    (x0, y0, x1, y1): (u32, u32, u32, u32),
) -> (u64, u64) {
    let setup = &s.setup;
    let w = if N == 16 { PACKET_SIDE } else { N as u32 };
    let h = N as u32 / w;
    let (mut count, mut ids) = (0u64, 0u64);
    let mut packet = Packet::<N>::default();
    let mut out = [None; N];
    for by in (y0..y1).step_by(h as usize) {
        for bx in (x0..x1).step_by(w as usize) {
            packet.clear();
            let block =
                (by..(by + h).min(y1)).flat_map(|y| (bx..(bx + w).min(x1)).map(move |x| (x, y)));
            for (k, (x, y)) in block.enumerate() {
                match kind {
                    Kind::Primary => {
                        let r = setup.primary(x, y);
                        packet.set(k, r.o.to_array(), r.d.to_array(), f32::INFINITY);
                    }
                    _ => {
                        if let Some(p) = hits[(y * setup.width + x) as usize] {
                            let (r, t_max) = setup.shadow(&p);
                            packet.set(k, r.o.to_array(), r.d.to_array(), t_max);
                        }
                    }
                }
            }
            if kind == Kind::Primary {
                scene.intersect_packet(&packet, &mut out);
                for (_, id) in out.iter().flatten() {
                    count += 1;
                    ids += u64::from(*id);
                }
            } else {
                count += scene.occluded_packet(&packet).iter().filter(|&&o| o).count() as u64;
            }
        }
    }
    (count, ids)
}

const KINDS: [Kind; 3] = [Kind::Primary, Kind::Shadow, Kind::Diffuse];

/// A tile's pixels, `(x0, y0, x1, y1)`.
type Rect = (u32, u32, u32, u32);

/// One kind of ray over one tile, from given primary hits: `(count, id sum)`.
type KindCast<'a> = dyn Fn(Kind, &[Option<PrimaryHit>], Rect) -> (u64, u64) + Sync + 'a;

fn run(o: &Options) -> Result<(), String> {
    let text = std::fs::read_to_string(&o.mesh).map_err(|e| format!("{}: {e}", o.mesh))?;
    let obj = glint::obj::parse(&text, glint::obj::Records::PositionsOnly)
        .map_err(|e| format!("{}: {e}", o.mesh))?;
    let options = BenchOptions { camera: o.camera, ..Default::default() };
    let setup = BenchSetup::new(vertex_bounds(&obj), &options);
    let at = |i: u32| obj.positions.get(i as usize).copied().unwrap_or(Vec3::NAN);
    let tris: Vec<[Vec3; 3]> =
        obj.triangles.iter().map(|t| [at(t[0].v), at(t[1].v), at(t[2].v)]).collect();
    let positions: Vec<[f32; 3]> = obj.positions.iter().map(|p| p.to_array()).collect();
    let indices: Vec<[u32; 3]> = obj.triangles.iter().map(|t| [t[0].v, t[1].v, t[2].v]).collect();
    let s = Setup { tris, setup };
    let pool = glint::pool::thread_pool(o.threads, false).map_err(|e| e.to_string())?;
    let threads = pool.current_num_threads();
    let device = Device::new(Some(threads))?;
    let runs = o.runs;

    // Builds, alternating: every glint quality, every Embree quality, `runs` times.
    let glint_q = BuildQuality::ALL;
    let embree_q = [Quality::Low, Quality::Medium, Quality::High];
    let (mut gb, mut eb) = (vec![vec![]; 3], vec![vec![]; 3]);
    let (mut mesh, mut scene) = (None, None);
    for _ in 0..runs {
        for (k, q) in glint_q.iter().enumerate() {
            let start = Instant::now();
            let m = pool.install(|| Mesh::from_triangles_with(&s.tris, *q));
            gb[k].push(start.elapsed().as_secs_f64());
            if *q == o.quality {
                mesh = Some(m);
            }
        }
        for (k, q) in embree_q.iter().enumerate() {
            let start = Instant::now();
            let sc = Scene::new(&device, &positions, &indices, *q)?;
            eb[k].push(start.elapsed().as_secs_f64());
            if *q == quality(o.embree_quality) {
                scene = Some(sc);
            }
        }
    }
    let (mesh, scene) = (mesh.ok_or("no glint mesh")?, scene.ok_or("no Embree scene")?);

    // Each tracer's own primary hits and checksums (frame 0).
    let checks = |t: &KindCast, hits: &[Option<PrimaryHit>]| {
        let whole = |k| tiles(&pool, (s.setup.width, s.setup.height), TILE, |r| t(k, hits, r));
        let (p, s_, d) = (whole(Kind::Primary), whole(Kind::Shadow), whole(Kind::Diffuse));
        Checksums {
            primary_hits: p.0,
            primary_id_sum: p.1,
            occluded: s_.0,
            diffuse_hits: d.0,
            diffuse_id_sum: d.1,
        }
    };
    let g_hits = primary_hits(&mesh, &s, &pool);
    let e_hits = primary_hits(&scene, &s, &pool);
    let g_sums = checks(&|k, h, r| cast(&mesh, &s, k, h, 0, r), &g_hits);
    let e_sums = checks(&|k, h, r| cast(&scene, &s, k, h, 0, r), &e_hits);
    let whole = |f: &(dyn Fn(Rect) -> (u64, u64) + Sync)| {
        tiles(&pool, (s.setup.width, s.setup.height), TILE, f)
    };
    // Embree's packets' checksums, 8-wide then 16-wide: primary (hits, id sum), occluded.
    let packet_sums = |cast: &(dyn Fn(Kind, Rect) -> (u64, u64) + Sync)| {
        (whole(&|r| cast(Kind::Primary, r)), whole(&|r| cast(Kind::Shadow, r)).0)
    };
    let e8_sums = packet_sums(&|k, r| cast_embree::<8>(&scene, &s, k, &e_hits, r));
    let e16_sums = packet_sums(&|k, r| cast_embree::<16>(&scene, &s, k, &e_hits, r));

    // Frames, alternating: per run and kind, `frames` glint frames then `frames` Embree
    // frames (single rays, then 8-wide packets); Mrays/s of the median frame of each run.
    let rays = |k: Kind, hits: &[Option<PrimaryHit>]| -> f64 {
        if k == Kind::Primary {
            f64::from(s.setup.width * s.setup.height)
        } else {
            hits.iter().filter(|h| h.is_some()).count() as f64
        }
    };
    let frames = |f: &(dyn Fn(u32, Rect) -> (u64, u64) + Sync), n: f64| -> f64 {
        let times: Vec<f64> = (1..=o.frames)
            .map(|frame| {
                let start = Instant::now();
                tiles(&pool, (s.setup.width, s.setup.height), TILE, |r| f(frame, r));
                start.elapsed().as_secs_f64()
            })
            .collect();
        n / median(times) / 1e6
    };
    // Per kind: glint single rays, Embree single rays, Embree 8-wide, glint packets,
    // Embree 16-wide.
    let mut table = vec![vec![vec![]; 5]; 3];
    for run in 0..runs {
        for (k, kind) in KINDS.into_iter().enumerate() {
            let g = frames(&|f, r| cast(&mesh, &s, kind, &g_hits, f, r), rays(kind, &g_hits));
            let e = frames(&|f, r| cast(&scene, &s, kind, &e_hits, f, r), rays(kind, &e_hits));
            let (g16, e8, e16) = if kind == Kind::Diffuse {
                (0.0, 0.0, 0.0)
            } else {
                let g16 = |f, r| glint::bench::cast_packets(kind, &mesh, &s.setup, &g_hits, f, r);
                let e_rays = rays(kind, &e_hits);
                (
                    frames(&g16, rays(kind, &g_hits)),
                    frames(&|_, r| cast_embree::<8>(&scene, &s, kind, &e_hits, r), e_rays),
                    frames(&|_, r| cast_embree::<16>(&scene, &s, kind, &e_hits, r), e_rays),
                )
            };
            for (column, v) in table[k].iter_mut().zip([g, e, e8, g16, e16]) {
                column.push(v);
            }
        }
        eprint!("\rrun {}/{runs}", run + 1);
    }
    eprintln!();

    let ms = |v: &Vec<f64>| median(v.clone()) * 1e3;
    println!(
        "{}: {} triangles, {threads} thread{}, {runs} alternating runs of {} frames, medians",
        o.mesh,
        obj.triangles.len(),
        if threads == 1 { "" } else { "s" },
        o.frames
    );
    println!(
        "build ms    glint fast {:.1}  sah {:.1}  spatial {:.1}   Embree low {:.1}  medium {:.1}  high {:.1}",
        ms(&gb[0]),
        ms(&gb[1]),
        ms(&gb[2]),
        ms(&eb[0]),
        ms(&eb[1]),
        ms(&eb[2])
    );
    println!(
        "traced: glint {:?} ({} slots, {:.1} MiB BVH), Embree {:?}",
        o.quality,
        mesh.slots(),
        mesh.bvh().memory() as f64 / (1 << 20) as f64,
        quality(o.embree_quality)
    );
    let native = |n| if device.native_packets(n) { "native" } else { "emulated" };
    println!("Embree's packets on this CPU: 8-wide {}, 16-wide {}", native(8), native(16));
    println!(
        "Mrays/s    glint   Embree  glint/Embree   Embree 8-wide  glint/Embree8   glint 16-ray packets  packets/Embree8   Embree 16-wide  packets/Embree16"
    );
    for (k, kind) in KINDS.into_iter().enumerate() {
        let m = |i: usize| median(table[k][i].clone());
        let (g, e, e8, g16, e16) = (m(0), m(1), m(2), m(3), m(4));
        let packets = if kind == Kind::Diffuse {
            format!("{:>14} {:>14} {:>22} {:>16} {:>16} {:>17}", "-", "-", "-", "-", "-", "-")
        } else {
            format!(
                "{e8:14.2} {:14.2} {g16:22.2} {:16.2} {e16:16.2} {:17.2}",
                g / e8,
                g16 / e8,
                g16 / e16
            )
        };
        println!(
            "{:<9} {g:7.2} {e:8.2} {:13.2}{packets}",
            format!("{kind:?}").to_lowercase(),
            g / e
        );
    }
    println!("checksums glint  {g_sums:?}");
    println!("checksums Embree {e_sums:?}");
    checksums_agree(&g_sums, &e_sums)?;
    for (width, ((primary_hits, primary_id_sum), occluded)) in [(8, e8_sums), (16, e16_sums)] {
        println!(
            "Embree {width}-wide: primary hits {primary_hits} id sum {primary_id_sum}, occluded {occluded}"
        );
        let packets = Checksums { primary_hits, primary_id_sum, occluded, ..e_sums };
        checksums_agree(&e_sums, &packets)
            .map_err(|e| format!("Embree's {width}-wide packets: {e}"))?;
    }
    println!("checksums agree (primary hits exactly, the rest to 0.1%)");
    Ok(())
}
