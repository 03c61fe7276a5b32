//! What the fuzz targets (`fuzz/fuzz_targets/*.rs`) run, shared with the `cargo test`
//! that replays their corpus (`tests/fuzz_corpus.rs`): one source, so a corpus file
//! tests exactly what the fuzzer ran.
//!
//! Every function takes arbitrary bytes and panics only when glint breaks a promise:
//! a panic inside glint, a non-finite pixel, a non-finite sample, a render that takes too
//! long. An input glint refuses with an error is a pass.

#![allow(dead_code)]

use arbitrary::{Arbitrary, Unstructured};
use std::fmt::Write as _;
use std::path::Path;
use std::time::{Duration, Instant};

/// The longest an 8x8 render of a fuzzed scene may take (unoptimised, on a busy
/// machine): the fractal's 8 iterations and 12 bounces stay far below it.
pub const RENDER_TIME_LIMIT: Duration = Duration::from_secs(5);

/// The scene file the byte and structured targets pretend to read: its directory holds
/// `tri.obj` and `tex.png`, so relative mesh and texture paths resolve.
fn scene_path(assets: &Path) -> std::path::PathBuf {
    assets.join("fuzz.toml")
}

/// Arbitrary bytes as a scene file: parse, build and, if both succeed, render at 8x8.
pub fn scene_bytes(data: &[u8], assets: &Path) {
    if let Ok(desc) = glint::desc::parse_bytes(data, &scene_path(assets)) {
        build_and_render(desc);
    }
}

/// Arbitrary bytes as an OBJ file, both ways the library reads one, then as a mesh.
pub fn obj_bytes(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let _ = glint::obj::parse(&text, glint::obj::Records::PositionsOnly);
    if let Ok(obj) = glint::obj::parse(&text, glint::obj::Records::All) {
        let transform = glint::geometry::MeshTransform {
            scale: glint::math::Vec3::ONE,
            rotate_y: 30.0,
            translate: glint::math::Vec3::ZERO,
        };
        let mesh = glint::geometry::Mesh::from_obj(&obj, &transform);
        let _ = mesh.len();
        // The same triangles in a spatial-split tree (cut triangles named by several
        // leaves), queried on every traversal: each must find what the binary one finds.
        let spatial = glint::bench::bench_mesh_with(&obj, glint::accel::BuildQuality::Spatial);
        traversals_agree(spatial);
    }
}

/// Rays from the centre of `mesh`'s triangles' box (and onward from what they hit,
/// leaving it), through every traversal this CPU runs, single and in a packet: the same
/// distances as the binary traversal's.
fn traversals_agree(mut mesh: glint::geometry::Mesh) {
    use glint::geometry::{NO_PART, Traversal};
    use glint::math::{Ray, Vec3};
    let mut b = glint::math::Aabb::EMPTY;
    for s in 0..mesh.slots() as u32 {
        for v in mesh.triangle(s).into_iter().flatten() {
            b = b.grow(*v);
        }
    }
    let o = if b.min.is_finite() && b.max.is_finite() { (b.min + b.max) * 0.5 } else { Vec3::ZERO };
    let o = if o.is_finite() { o } else { Vec3::ZERO };
    let dirs = [
        Vec3::new(0.3, 0.5, 0.81),
        Vec3::new(-0.7, 0.1, 0.2),
        Vec3::new(0.1, -0.9, -0.3),
        Vec3::new(0.0, 0.0, -1.0),
    ];
    let rays: Vec<Ray> = dirs.iter().map(|d| Ray::new(o, d.normalize())).collect();
    let answers = |mesh: &glint::geometry::Mesh| {
        let mut out = Vec::new();
        for r in &rays {
            let h = mesh.intersect(r, f32::INFINITY, NO_PART);
            out.push((h.map(|h| h.t.to_bits()), mesh.occluded(r, f32::INFINITY, NO_PART)));
            if let Some(h) = h {
                let onward = Ray::new(r.at(h.t), r.d);
                let n = mesh.intersect(&onward, f32::INFINITY, h.part);
                out.push((n.map(|n| n.t.to_bits()), mesh.occluded(&onward, f32::INFINITY, h.part)));
            }
        }
        let mut hits = vec![None; rays.len()];
        mesh.intersect_packet(&rays, f32::INFINITY, NO_PART, &mut hits);
        out.extend(hits.iter().map(|h| (h.map(|h| h.t.to_bits()), h.is_some())));
        out
    };
    mesh.set_traversal(Traversal::Binary);
    let reference = answers(&mesh);
    for t in Traversal::supported() {
        mesh.set_traversal(t);
        assert_eq!(answers(&mesh), reference, "{t:?} differs from the binary traversal");
    }
}

/// Arbitrary bytes as an image file, decoded as a colour texture and as a normal map,
/// with a 64 MiB budget so that a valid huge header is refused rather than decoded.
pub fn texture_bytes(data: &[u8]) {
    for srgb in [true, false] {
        if let Ok(image) = glint::texture::image::decode(data, srgb, 64 << 20) {
            let mean = image.mean();
            assert!(mean.is_finite() && mean.min_element() >= 0.0, "texel mean {mean}");
        }
    }
}

/// Arbitrary bytes as a glTF file (`.glb`; JSON `.gltf` text is sniffed the same way):
/// read the way `glint render model.glb` reads one, then the scene made from it built and
/// rendered at 8x8, by its path tracer and by Whitted.
pub fn gltf_bytes(data: &[u8]) {
    use std::sync::atomic::{AtomicU64, Ordering};
    // A fresh name for every input: the loader caches the last file by its path, length
    // and modification time, and two inputs of one length can be written within a tick.
    static INPUTS: AtomicU64 = AtomicU64::new(0);
    let dir = std::env::temp_dir().join(format!("glint-fuzz-gltf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    let path = dir.join(format!("{}.glb", INPUTS.fetch_add(1, Ordering::Relaxed)));
    std::fs::write(&path, data).expect("a temporary file");
    // The scene names the file, which its build reads (from the loader's cache).
    if let Ok(desc) = glint::asset::model_scene::model_scene(&path) {
        let mut whitted = desc.clone();
        whitted.render.integrator = glint::desc::IntegratorKind::Whitted;
        build_and_render(desc);
        build_and_render(whitted);
    }
    let _ = std::fs::remove_file(&path);
}

/// Structure-aware: the bytes choose a scene that mostly gets past the parser (TOML built
/// from typed parts, numbers drawn from the troublesome ranges), which is then built and
/// rendered at 8x8.
pub fn scene_struct(data: &[u8], assets: &Path) {
    let mut u = Unstructured::new(data);
    let Ok(scene) = FuzzScene::arbitrary(&mut u) else { return };
    let text = scene.toml();
    if let Ok(desc) = glint::desc::parse_str(&text, &scene_path(assets)) {
        build_and_render(desc);
    }
}

/// Builds `desc` and renders it at 8x8 (a few samples, a few bounces, one thread), then
/// checks every pixel and sample was finite and the time stayed bounded.
fn build_and_render(mut desc: glint::SceneDesc) {
    desc.render.width = 8;
    desc.render.height = 8;
    desc.render.samples = desc.render.samples.min(4);
    // The Whitted recursion depth is the restructuring branch's; the fuzzer looks at
    // everything else.
    desc.render.max_depth = desc.render.max_depth.min(12);
    let Ok(scene) = glint::Scene::build(&desc) else { return };
    let start = Instant::now();
    // One ray at a time: the reference the packet path is checked against below.
    let options = glint::RenderOptions {
        threads: Some(1),
        packets: glint::Packets::Off,
        ..Default::default()
    };
    let (film, stats) = glint::render(&scene, &glint::Camera::of(&desc), &desc.render, &options)
        .expect("a one-thread pool");
    let took = start.elapsed();
    assert!(took < RENDER_TIME_LIMIT, "8x8 render took {took:?}");
    assert!(film.pixels.iter().all(|p| p.is_finite()), "non-finite pixel");
    assert_eq!(stats.non_finite, 0, "non-finite samples (replaced by black) in\n{desc:#?}");
    // Whitted's packet path must give the same image bit for bit (the packets of 4x4
    // pixels, the four-rays-at-a-time small-scene queries and the shadow packets against
    // the single-ray queries), on every scene the fuzzer makes, not only the tests' own.
    if desc.render.integrator == glint::desc::IntegratorKind::Whitted {
        let options = glint::RenderOptions { packets: glint::Packets::On, ..options };
        let (packed, _) = glint::render(&scene, &glint::Camera::of(&desc), &desc.render, &options)
            .expect("a one-thread pool");
        let same = film
            .pixels
            .iter()
            .zip(&packed.pixels)
            .all(|(a, b)| a.to_array().map(f32::to_bits) == b.to_array().map(f32::to_bits));
        assert!(same, "the packet path's image differs from single rays' in\n{desc:#?}");
    }
}

/// A number as TOML text, from the ranges where `f32` trouble starts.
#[derive(Arbitrary, Debug)]
enum Num {
    Small(i8),
    Frac(i16),
    Any(f64),
    Edge(u8),
}

const EDGES: &[&str] = &[
    "0", "1", "-1", "0.5", "1e-10", "1e-20", "1e-25", "1e-38", "1e-40", "1e-45", "1e18", "1e19",
    "2e19", "1e20", "1e30", "3.4e38", "1e39", "-1e20", "127", "128", "1000", "1e-5", "179.99",
    "0.0001",
];

impl Num {
    fn text(&self) -> String {
        match self {
            Num::Small(i) => i.to_string(),
            Num::Frac(i) => format!("{:?}", f64::from(*i) / 64.0),
            Num::Any(f) if f.is_finite() => format!("{f:e}"),
            Num::Any(_) => "0".to_string(),
            Num::Edge(k) => EDGES[*k as usize % EDGES.len()].to_string(),
        }
    }
}

#[derive(Arbitrary, Debug)]
struct V3([Num; 3]);

impl V3 {
    fn text(&self) -> String {
        format!("[{}, {}, {}]", self.0[0].text(), self.0[1].text(), self.0[2].text())
    }
}

#[derive(Arbitrary, Debug)]
struct FuzzScene {
    path: bool,
    max_depth: u8,
    samples: u8,
    exposure: Option<Num>,
    background: Option<V3>,
    ambient: Option<V3>,
    area_lights: bool,
    camera: Option<Camera>,
    sky: Option<Sky>,
    lights: Vec<Light>,
    textures: Vec<Texture>,
    materials: Vec<Material>,
    objects: Vec<Object>,
}

#[derive(Arbitrary, Debug)]
struct Camera {
    position: V3,
    look_at: V3,
    up: Option<V3>,
    fov: Option<Num>,
    aperture: Option<Num>,
}

#[derive(Arbitrary, Debug)]
enum Sky {
    Gradient(V3, V3),
    Image(Num),
}

#[derive(Arbitrary, Debug)]
enum Light {
    Point(V3, V3),
    Spot(V3, V3, V3, Option<Num>),
    Directional(V3, V3),
}

#[derive(Arbitrary, Debug)]
enum Texture {
    Checker(Num, V3, V3),
    Image(u8, bool),
    Noise(u8, Num),
}

#[derive(Arbitrary, Debug)]
enum Colour {
    Rgb(V3),
    Texture(u8),
}

#[derive(Arbitrary, Debug)]
enum Material {
    Diffuse(Colour, Option<u8>),
    Mirror(Colour),
    Dielectric(Num, V3),
    Emissive(V3, bool),
    Phong(Colour, V3, Num),
}

#[derive(Arbitrary, Debug)]
enum Shape {
    Sphere(V3, Num),
    Plane(V3, Num),
    Triangle(V3, V3, V3),
    Quad(V3, V3, V3),
    Box(V3, V3),
    Cylinder(V3, V3, Num),
    Torus(V3, V3, Num, Num),
    Fractal(V3, Num, u8),
    Mesh(V3, Num, Num),
}

#[derive(Arbitrary, Debug)]
struct Object {
    shape: Shape,
    material: u8,
}

impl FuzzScene {
    fn toml(&self) -> String {
        let mut t = String::new();
        let _ = writeln!(t, "[render]\nwidth = 8\nheight = 8");
        let _ = writeln!(t, "integrator = \"{}\"", if self.path { "path" } else { "whitted" });
        let _ = writeln!(t, "max_depth = {}", self.max_depth % 12 + 1);
        let _ = writeln!(t, "samples = {}", self.samples % 4 + 1);
        let _ = writeln!(t, "area_lights = {}", self.area_lights);
        if let Some(e) = &self.exposure {
            let _ = writeln!(t, "exposure = {}", e.text());
        }
        if let Some(c) = &self.background {
            let _ = writeln!(t, "background = {}", c.text());
        }
        if let Some(c) = &self.ambient {
            let _ = writeln!(t, "ambient = {}", c.text());
        }
        if let Some(Camera { position, look_at, up, fov, aperture }) = &self.camera {
            let _ = writeln!(
                t,
                "[camera]\nposition = {}\nlook_at = {}",
                position.text(),
                look_at.text()
            );
            if let Some(up) = up {
                let _ = writeln!(t, "up = {}", up.text());
            }
            if let Some(fov) = fov {
                let _ = writeln!(t, "fov = {}", fov.text());
            }
            if let Some(a) = aperture {
                let _ = writeln!(t, "aperture = {}", a.text());
            }
        }
        match &self.sky {
            None => {}
            Some(Sky::Gradient(z, h)) => {
                let _ = writeln!(t, "[sky]\nzenith = {}\nhorizon = {}", z.text(), h.text());
            }
            Some(Sky::Image(scale)) => {
                let _ = writeln!(t, "[sky]\nimage = \"tex.png\"\nscale = {}", scale.text());
            }
        }
        for l in self.lights.iter().take(4) {
            match l {
                Light::Point(p, i) => {
                    let _ = writeln!(
                        t,
                        "[[lights]]\ntype = \"point\"\nposition = {}\nintensity = {}",
                        p.text(),
                        i.text()
                    );
                }
                Light::Spot(p, d, i, cone) => {
                    let _ = writeln!(
                        t,
                        "[[lights]]\ntype = \"spot\"\nposition = {}\ndirection = {}\nintensity = {}",
                        p.text(),
                        d.text(),
                        i.text()
                    );
                    if let Some(c) = cone {
                        let _ = writeln!(t, "cone_angle = {}", c.text());
                    }
                }
                Light::Directional(d, i) => {
                    let _ = writeln!(
                        t,
                        "[[lights]]\ntype = \"directional\"\ndirection = {}\nirradiance = {}",
                        d.text(),
                        i.text()
                    );
                }
            }
        }
        let textures = &self.textures[..self.textures.len().min(3)];
        for (i, tex) in textures.iter().enumerate() {
            let _ = writeln!(t, "[[textures]]\nname = \"t{i}\"");
            match tex {
                Texture::Checker(s, a, b) => {
                    let _ = writeln!(
                        t,
                        "type = \"checker\"\nscale = {}\neven = {}\nodd = {}",
                        s.text(),
                        a.text(),
                        b.text()
                    );
                }
                Texture::Image(filter, clamp) => {
                    let filter = ["nearest", "bilinear", "trilinear"][*filter as usize % 3];
                    let wrap = if *clamp { "clamp" } else { "repeat" };
                    let _ = writeln!(
                        t,
                        "type = \"image\"\npath = \"tex.png\"\nfilter = \"{filter}\"\nwrap = \"{wrap}\""
                    );
                }
                Texture::Noise(kind, s) => {
                    let kind = ["perlin", "worley", "sin"][*kind as usize % 3];
                    let _ =
                        writeln!(t, "type = \"noise\"\nkind = \"{kind}\"\nscale = {}", s.text());
                }
            }
        }
        let colour = |c: &Colour| match c {
            Colour::Rgb(v) => v.text(),
            Colour::Texture(_) if textures.is_empty() => "[0.5, 0.5, 0.5]".to_string(),
            Colour::Texture(i) => format!("\"t{}\"", *i as usize % textures.len()),
        };
        let materials = &self.materials[..self.materials.len().min(4)];
        for (i, m) in materials.iter().enumerate() {
            let _ = writeln!(t, "[[materials]]\nname = \"m{i}\"");
            let _ = match m {
                Material::Diffuse(c, normal_map) => {
                    let _ = writeln!(t, "type = \"diffuse\"\nalbedo = {}", colour(c));
                    match normal_map.map(|n| n as usize) {
                        Some(n) if !textures.is_empty() => {
                            if let Texture::Image(..) = textures[n % textures.len()] {
                                writeln!(t, "normal_map = \"t{}\"", n % textures.len())
                            } else {
                                Ok(())
                            }
                        }
                        _ => Ok(()),
                    }
                }
                Material::Mirror(c) => {
                    writeln!(t, "type = \"mirror\"\nreflectance = {}", colour(c))
                }
                Material::Dielectric(ior, a) => {
                    writeln!(
                        t,
                        "type = \"dielectric\"\nior = {}\nabsorption = {}",
                        ior.text(),
                        a.text()
                    )
                }
                Material::Emissive(r, two) => {
                    writeln!(t, "type = \"emissive\"\nradiance = {}\ntwo_sided = {two}", r.text())
                }
                Material::Phong(c, s, e) => writeln!(
                    t,
                    "type = \"phong\"\nalbedo = {}\nspecular = {}\nexponent = {}",
                    colour(c),
                    s.text(),
                    e.text()
                ),
            };
        }
        if materials.is_empty() {
            return t;
        }
        for o in self.objects.iter().take(12) {
            let m = o.material as usize % materials.len();
            let _ = writeln!(t, "[[objects]]\nmaterial = \"m{m}\"");
            let _ = match &o.shape {
                Shape::Sphere(c, r) => {
                    writeln!(t, "type = \"sphere\"\ncenter = {}\nradius = {}", c.text(), r.text())
                }
                Shape::Plane(n, off) => {
                    writeln!(t, "type = \"plane\"\nnormal = {}\noffset = {}", n.text(), off.text())
                }
                Shape::Triangle(a, b, c) => writeln!(
                    t,
                    "type = \"triangle\"\nvertices = [{}, {}, {}]",
                    a.text(),
                    b.text(),
                    c.text()
                ),
                Shape::Quad(c, u, v) => writeln!(
                    t,
                    "type = \"quad\"\ncorner = {}\nedge_u = {}\nedge_v = {}",
                    c.text(),
                    u.text(),
                    v.text()
                ),
                Shape::Box(a, b) => {
                    writeln!(t, "type = \"box\"\nmin = {}\nmax = {}", a.text(), b.text())
                }
                Shape::Cylinder(a, b, r) => writeln!(
                    t,
                    "type = \"cylinder\"\nbase = {}\ntop = {}\nradius = {}",
                    a.text(),
                    b.text(),
                    r.text()
                ),
                Shape::Torus(c, a, big, small) => writeln!(
                    t,
                    "type = \"torus\"\ncenter = {}\naxis = {}\nmajor_radius = {}\nminor_radius = {}",
                    c.text(),
                    a.text(),
                    big.text(),
                    small.text()
                ),
                Shape::Fractal(c, s, it) => writeln!(
                    t,
                    "type = \"fractal\"\ncenter = {}\nscale = {}\niterations = {}",
                    c.text(),
                    s.text(),
                    it % 6
                ),
                Shape::Mesh(tr, s, rot) => writeln!(
                    t,
                    "type = \"mesh\"\npath = \"tri.obj\"\ntranslate = {}\nscale = {}\nrotate_y = {}",
                    tr.text(),
                    s.text(),
                    rot.text()
                ),
            };
        }
        t
    }
}
