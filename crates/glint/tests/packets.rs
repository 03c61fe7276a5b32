//! The scene's packet queries against its single-ray ones: for camera rays in 4x4 pixel
//! blocks, random incoherent rays, and shadow rays from a block's hits toward a point
//! light, every packet answer is the single-ray answer exactly (the same primitive, the
//! same distance to the bit; blocked or not), over scenes of spheres only, spheres and
//! planes, the teapot mesh, and a mix of every kind of shape.

use glam::Vec2;
use glint::Scene;
use glint::camera::Camera;
use glint::desc::{parse_file, parse_str};
use glint::math::{Ray, Vec3};
use glint::scene::{Leaving, PrimHit};
use std::path::{Path, PathBuf};

const HEAD: &str = "[[materials]]\nname = \"m\"\ntype = \"diffuse\"\n\n\
                    [camera]\nposition = [0, 1, 12]\nlook_at = [0, 0, 0]\nfov = 50\n\n";

struct Rnd(u32);

impl Rnd {
    /// Uniform in [-1, 1).
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 17;
        self.0 ^= self.0 << 5;
        (self.0 >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
    }

    fn vec(&mut self, s: f32) -> Vec3 {
        Vec3::new(self.next() * s, self.next() * s, self.next() * s)
    }
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn from_text(text: &str) -> (Scene, Camera) {
    let desc = parse_str(text, &root().join("scenes/test.toml")).unwrap();
    (Scene::build(&desc).unwrap(), Camera::new(&desc.camera, 64, 48))
}

fn spheres_text(rnd: &mut Rnd, n: usize) -> String {
    let mut text = String::from(HEAD);
    for _ in 0..n {
        let c = rnd.vec(5.0);
        let r = 0.2 + 0.8 * rnd.next().abs();
        text += &format!(
            "[[objects]]\ntype = \"sphere\"\ncenter = {:?}\nradius = {r}\nmaterial = \"m\"\n\n",
            c.to_array()
        );
    }
    text
}

fn scenes() -> Vec<(&'static str, Scene, Camera)> {
    let mut rnd = Rnd(0x2468_ace1);
    let mut out = Vec::new();
    let (s, c) = from_text(&spheres_text(&mut rnd, 40));
    assert!(s.aggregate().nodes() > 1);
    out.push(("40 spheres", s, c));
    let mut few = spheres_text(&mut rnd, 5);
    few += "[[objects]]\ntype = \"plane\"\nnormal = [0, 1, 0]\noffset = 2\nmaterial = \"m\"\n\n";
    few += "[[objects]]\ntype = \"plane\"\nnormal = [0, 0, 1]\noffset = 8\nmaterial = \"m\"\n\n";
    let (s, c) = from_text(&few);
    assert_eq!(s.aggregate().nodes(), 1);
    out.push(("5 spheres, 2 planes", s, c));
    let desc = parse_file(&root().join("scenes/teapot.toml")).unwrap();
    let camera = Camera::new(&desc.camera, 64, 40);
    out.push(("teapot", Scene::build(&desc).unwrap(), camera));
    let mut mixed = spheres_text(&mut rnd, 12);
    mixed += "[[objects]]\ntype = \"plane\"\nnormal = [0, 1, 0]\noffset = 6\nmaterial = \"m\"\n\n";
    for _ in 0..12 {
        let c = rnd.vec(5.0);
        mixed += &format!(
            "[[objects]]\ntype = \"box\"\nmin = {:?}\nmax = {:?}\nmaterial = \"m\"\n\n\
             [[objects]]\ntype = \"triangle\"\nvertices = [{:?}, {:?}, {:?}]\nmaterial = \"m\"\n\n\
             [[objects]]\ntype = \"cylinder\"\nbase = {:?}\ntop = {:?}\nradius = 0.3\nmaterial = \"m\"\n\n",
            c.to_array(),
            (c + Vec3::new(0.6, 0.4, 0.5)).to_array(),
            (c + Vec3::X).to_array(),
            (c + rnd.vec(1.0)).to_array(),
            (c + rnd.vec(1.0)).to_array(),
            (c - Vec3::Y * 2.0).to_array(),
            (c - Vec3::Y * 2.0 + rnd.vec(1.0)).to_array(),
        );
    }
    mixed += "[[objects]]\ntype = \"torus\"\ncenter = [0, 0, 0]\naxis = [0, 1, 0.3]\nmajor_radius = 2\nminor_radius = 0.4\nmaterial = \"m\"\n\n";
    mixed += "[[objects]]\ntype = \"mesh\"\npath = \"meshes/teapot.obj\"\nscale = 0.6\ntranslate = [1, -1, 2]\nmaterial = \"m\"\n\n";
    let (s, c) = from_text(&mixed);
    out.push(("mixed", s, c));
    out
}

/// The same primitive at the same distance, bit for bit.
fn same(a: Option<PrimHit>, b: Option<PrimHit>, what: &str, ray: &Ray) {
    assert_eq!(
        a.map(|h| (h.prim, h.hit.t.to_bits())),
        b.map(|h| (h.prim, h.hit.t.to_bits())),
        "{what}: {ray:?}: packet {a:?}, single {b:?}"
    );
}

/// The 4x4 blocks of camera rays of the whole image, each block one packet.
fn camera_blocks(camera: &Camera, w: u32, h: u32) -> Vec<Vec<Ray>> {
    let mut blocks = Vec::new();
    for by in (0..h).step_by(4) {
        for bx in (0..w).step_by(4) {
            let mut rays = Vec::new();
            for y in by..(by + 4).min(h) {
                for x in bx..(bx + 4).min(w) {
                    rays.push(camera.ray(x as f32 + 0.5, y as f32 + 0.5, Vec2::ZERO));
                }
            }
            blocks.push(rays);
        }
    }
    blocks
}

#[test]
fn packets_give_the_single_ray_answers_exactly() {
    let mut rnd = Rnd(0x1357_9bdf);
    let light = Vec3::new(3.0, 6.0, 5.0);
    for (name, scene, camera) in scenes() {
        let mut blocks = camera_blocks(&camera, 64, 40);
        // Incoherent rays from everywhere, in packets of every size up to 16 and beyond
        // (21: a packet of 16, then one of 5).
        for size in [1, 3, 8, 16, 21] {
            for _ in 0..40 {
                blocks.push(
                    (0..size)
                        .map(|_| Ray::new(rnd.vec(9.0), rnd.vec(1.0).normalize_or(Vec3::X)))
                        .collect(),
                );
            }
        }
        let (mut hits, mut shadows, mut blocked_count, mut onward_hits) = (0, 0, 0, 0);
        for rays in &blocks {
            let mut packet = vec![None; rays.len()];
            scene.intersect_packet(rays, f32::INFINITY, Leaving::NOTHING, &mut packet);
            let t_max: Vec<f32> = (0..rays.len()).map(|_| 8.0 * rnd.next().abs()).collect();
            let mut packet_t = vec![None; rays.len()];
            scene.intersect_packet(rays, 6.0, Leaving::NOTHING, &mut packet_t);
            let from = vec![Leaving::NOTHING; rays.len()];
            let mut blocked = vec![true; rays.len()];
            scene.occluded_packet(rays, &t_max, &from, &mut blocked);
            // Shadow rays from each hit toward the light, each leaving its own surface.
            let (mut s_rays, mut s_t, mut s_from) = (Vec::new(), Vec::new(), Vec::new());
            for (k, ray) in rays.iter().enumerate() {
                let single = scene.intersect(ray, f32::INFINITY, Leaving::NOTHING);
                same(packet[k], single, name, ray);
                same(packet_t[k], scene.intersect(ray, 6.0, Leaving::NOTHING), name, ray);
                assert_eq!(blocked[k], scene.occluded(ray, t_max[k], Leaving::NOTHING), "{name}");
                if let Some(h) = single {
                    hits += 1;
                    let it = scene.interaction(ray, h);
                    let to = light - it.surface.p;
                    let (r, f) = scene.spawn(&it, to.normalize());
                    s_rays.push(r);
                    s_t.push(to.length());
                    s_from.push(f);
                }
            }
            let mut s_blocked = vec![false; s_rays.len()];
            scene.occluded_packet(&s_rays, &s_t, &s_from, &mut s_blocked);
            for k in 0..s_rays.len() {
                let single = scene.occluded(&s_rays[k], s_t[k], s_from[k]);
                assert_eq!(s_blocked[k], single, "{name}: shadow {:?} {:?}", s_rays[k], s_from[k]);
                shadows += 1;
                blocked_count += usize::from(single);
            }
            // Onward from the first hit's surface in the packet's directions: rays that all
            // leave one primitive (the rule skips it for all of them, or lets them find its
            // exit).
            if let Some(h) = rays
                .iter()
                .find_map(|r| scene.intersect(r, f32::INFINITY, Leaving::NOTHING).map(|h| (r, h)))
            {
                let it = scene.interaction(h.0, h.1);
                // Spawned (origin offset off the surface) and from the hit point itself,
                // where only the leaving rule keeps a ray off the surface it starts on;
                // inward (on along the camera rays) and outward (back along them).
                for sign in [1.0f32, -1.0] {
                    for offset in [true, false] {
                        let onward: Vec<(Ray, Leaving)> = rays
                            .iter()
                            .map(|r| {
                                let (spawned, from) = scene.spawn(&it, r.d * sign);
                                let ray = if offset {
                                    spawned
                                } else {
                                    Ray::new(it.surface.p, r.d * sign)
                                };
                                (ray, from)
                            })
                            .collect();
                        let from = onward[0].1;
                        let o_rays: Vec<Ray> =
                            onward.iter().filter(|o| o.1 == from).map(|o| o.0).collect();
                        let mut o_hits = vec![None; o_rays.len()];
                        scene.intersect_packet(&o_rays, f32::INFINITY, from, &mut o_hits);
                        for (r, got) in o_rays.iter().zip(&o_hits) {
                            let single = scene.intersect(r, f32::INFINITY, from);
                            same(*got, single, name, r);
                            onward_hits += usize::from(single.is_some());
                        }
                        let t: Vec<f32> = o_rays.iter().map(|_| 3.0).collect();
                        let f = vec![from; o_rays.len()];
                        let mut b = vec![false; o_rays.len()];
                        scene.occluded_packet(&o_rays, &t, &f, &mut b);
                        for (k, r) in o_rays.iter().enumerate() {
                            assert_eq!(b[k], scene.occluded(r, 3.0, from), "{name}: {r:?}");
                        }
                    }
                }
            }
        }
        assert!(hits > 200, "{name}: {hits} hits");
        assert!(onward_hits > 50, "{name}: {onward_hits} onward hits");
        assert!(
            blocked_count > 0 && blocked_count < shadows,
            "{name}: {blocked_count} of {shadows}"
        );
    }
}

/// Floor tiles and wall tiles of one unit (quads, in many leaves of the tree) and, last in
/// the file, a plane through the wall: rays straight down onto the tiles' shared edges and
/// corners, and straight at the wall's, meet two to four tiles (and the plane) at exactly
/// the same distance.
fn tiles_text() -> String {
    let mut text = String::from(HEAD);
    let quad = |corner: [i32; 3], u: [i32; 3], v: [i32; 3]| {
        format!(
            "[[objects]]\ntype = \"quad\"\ncorner = {corner:?}\nedge_u = {u:?}\nedge_v = {v:?}\n\
             material = \"m\"\n\n"
        )
    };
    for x in -3..3 {
        for z in -3..3 {
            text += &quad([x, 0, z], [0, 0, 1], [1, 0, 0]);
        }
        for y in 0..3 {
            text += &quad([x, y, -3], [1, 0, 0], [0, 1, 0]);
        }
    }
    text + "[[objects]]\ntype = \"plane\"\nnormal = [0, 0, 1]\noffset = 3\nmaterial = \"m\"\n\n"
}

/// Three unit spheres resting on a plane listed after them (a tree of one leaf, whose
/// packets go four rays at a time): a ray from within a sphere straight down leaves it at
/// its lowest point, where the plane is, at exactly the same distance (1, 1.25, 1.5 or
/// 1.75 from the heights it starts at).
fn resting_spheres() -> (Scene, Vec<Ray>) {
    let mut text = String::from(HEAD);
    let centres = [[-2.0f32, 1.0, 0.0], [0.0, 1.0, -1.0], [2.5, 1.0, 0.5]];
    for c in centres {
        text += &format!(
            "[[objects]]\ntype = \"sphere\"\ncenter = {c:?}\nradius = 1\nmaterial = \"m\"\n\n"
        );
    }
    text += "[[objects]]\ntype = \"plane\"\nnormal = [0, 1, 0]\noffset = 0\nmaterial = \"m\"\n\n";
    let (scene, _) = from_text(&text);
    assert_eq!(scene.aggregate().nodes(), 1);
    let mut rays = Vec::new();
    for i in 0..64 {
        let c = centres[i % 3];
        let y = 1.0 + 0.25 * (i % 4) as f32;
        rays.push(Ray::new(Vec3::new(c[0], y, c[2]), Vec3::NEG_Y));
    }
    (scene, rays)
}

#[test]
fn exact_ties_go_to_the_lower_index_in_every_query() {
    let (scene, _) = from_text(&tiles_text());
    assert!(scene.aggregate().leaves() > 4, "the tiles must fill many leaves");
    ties_go_to_the_lower_index(&scene, &tile_edge_rays(), 1000);
    let (scene, rays) = resting_spheres();
    ties_go_to_the_lower_index(&scene, &rays, 64);
}

/// Rays straight down onto the tiles' shared edges and corners, and straight at the
/// wall's.
fn tile_edge_rays() -> Vec<Ray> {
    let mut rnd = Rnd(0x1357_9bdf);
    // On a shared edge (one coordinate a whole number) or a corner (both).
    let mut edge = |corner: bool| -> (f32, f32) {
        let whole = (rnd.next() * 2.9).round();
        let free = rnd.next() * 2.9;
        let other = if corner { (rnd.next() * 2.9).round() } else { free };
        if rnd.next() < 0.0 { (whole, other) } else { (other, whole) }
    };
    let mut rays = Vec::new();
    for i in 0..4096 {
        let (a, b) = edge(i % 3 == 0);
        rays.push(if i % 2 == 0 {
            Ray::new(Vec3::new(a, 7.0, b), Vec3::NEG_Y)
        } else {
            Ray::new(Vec3::new(a, b.abs(), 9.0), Vec3::NEG_Z)
        });
    }
    rays
}

/// Each ray's closest hit, single and in packets of 16, is the nearest of every
/// primitive's own hit and of equals the lowest index; at least `min_ties` rays meet a tie.
fn ties_go_to_the_lower_index(scene: &Scene, rays: &[Ray], min_ties: usize) {
    let mut ties = 0;
    for ray in rays {
        // Independently of the aggregate: every primitive's own test, the nearest and of
        // equals the lowest index.
        let mut expected: Option<(f32, usize)> = None;
        for (i, p) in scene.primitives.iter().enumerate() {
            if let Some(h) = p.shape.intersect(ray, f32::INFINITY) {
                match expected {
                    Some((t, _)) if h.t == t => ties += 1,
                    Some((t, _)) if h.t > t => {}
                    _ => expected = Some((h.t, i)),
                }
            }
        }
        let got = scene.intersect(ray, f32::INFINITY, Leaving::NOTHING);
        assert_eq!(
            got.map(|h| (h.hit.t.to_bits(), h.prim.index())),
            expected.map(|(t, i)| (t.to_bits(), i)),
            "single ray {ray:?}"
        );
    }
    assert!(ties >= min_ties, "the rays must meet exact ties ({ties})");
    for block in rays.chunks(16) {
        let mut hits = vec![None; block.len()];
        scene.intersect_packet(block, f32::INFINITY, Leaving::NOTHING, &mut hits);
        for (ray, hit) in block.iter().zip(hits) {
            same(hit, scene.intersect(ray, f32::INFINITY, Leaving::NOTHING), "tie", ray);
        }
    }
}
