//! Meshes in scenes: the scene's aggregate gives the same hits as a loop over every
//! primitive, OBJ problems are reported with the file and line, and the example meshes
//! load.

use glint::Scene;
use glint::desc::parse_str;
use glint::geometry::Shape;
use glint::math::{Ray, Vec3};
use glint::scene::{Leaving, PrimHit};
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("glint-meshes-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const HEAD: &str = "[[materials]]\nname = \"m\"\ntype = \"diffuse\"\n\n";

/// The closest hit by testing every primitive's shape in order, with the leaving rule
/// written out again here: a ray skips a flat primitive it leaves, finds only the exit of
/// a convex one it leaves inward, and skips only its own triangle of a mesh.
fn brute_force(scene: &Scene, ray: &Ray, t_max: f32, from: Leaving) -> Option<PrimHit> {
    let mut best: Option<PrimHit> = None;
    for (i, p) in scene.primitives.iter().enumerate() {
        let limit = best.map_or(t_max, |b| b.hit.t);
        let hit = if i as u32 != from.prim.0 {
            p.shape.intersect(ray, limit)
        } else {
            match &p.shape {
                Shape::Mesh(m) => m.intersect(ray, limit, from.part),
                Shape::Sphere(_) | Shape::Box(_) if from.inward => {
                    p.shape.intersect_exit(ray, limit)
                }
                _ => None,
            }
        };
        if let Some(hit) = hit {
            best = Some(PrimHit { prim: glint::ids::PrimId(i as u32), hit });
        }
    }
    best
}

/// Random spheres, triangles, boxes, quads, two meshes and a plane: the aggregate and a
/// loop over every primitive find the same primitive at the same distance, and the any-hit
/// query agrees, also for rays that leave a surface.
#[test]
fn the_scene_aggregate_agrees_with_a_loop_over_every_primitive() {
    let dir = temp_dir("agree");
    std::fs::write(
        dir.join("tet.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    let mut state = 0x1357_9bdfu32;
    let mut rnd = move || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        (state >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
    };
    let mut text = String::from(HEAD);
    text += "[[objects]]\ntype = \"plane\"\nnormal = [0, 1, 0]\noffset = 9\nmaterial = \"m\"\n\n";
    for k in 0..300 {
        let c = [rnd() * 8.0, rnd() * 8.0, rnd() * 8.0];
        text += &match k % 5 {
            0 | 1 => format!(
                "[[objects]]\ntype = \"sphere\"\ncenter = {c:?}\nradius = {}\nmaterial = \"m\"\n\n",
                0.1 + 0.4 * rnd().abs()
            ),
            2 => format!(
                "[[objects]]\ntype = \"triangle\"\nvertices = [{c:?}, [{}, {}, {}], [{}, {}, {}]]\n\
                 material = \"m\"\n\n",
                c[0] + rnd(),
                c[1] + rnd(),
                c[2],
                c[0],
                c[1] + rnd(),
                c[2] + rnd()
            ),
            3 => format!(
                "[[objects]]\ntype = \"box\"\nmin = {c:?}\nmax = [{}, {}, {}]\nmaterial = \"m\"\n\n",
                c[0] + 0.5,
                c[1] + 0.3,
                c[2] + 0.4
            ),
            _ => format!(
                "[[objects]]\ntype = \"mesh\"\npath = \"tet.obj\"\ntranslate = {c:?}\nscale = 0.8\n\
                 rotate_y = {}\nmaterial = \"m\"\n\n",
                rnd() * 180.0
            ),
        };
    }
    let desc = parse_str(&text, &dir.join("scene.toml")).unwrap();
    let with = Scene::build(&desc).unwrap();
    assert!(with.aggregate().nodes() > 1);
    let without = |ray: &Ray, t_max: f32, from: Leaving| brute_force(&with, ray, t_max, from);
    let mut hits = 0;
    for _ in 0..20_000 {
        let o = Vec3::new(rnd() * 10.0, rnd() * 10.0, rnd() * 10.0);
        let d = Vec3::new(rnd(), rnd(), rnd()).normalize_or(Vec3::X);
        let ray = Ray::new(o, d);
        let a = with.intersect(&ray, f32::INFINITY, Leaving::NOTHING);
        let b = without(&ray, f32::INFINITY, Leaving::NOTHING);
        same(a, b, &ray);
        let t_max = 5.0 * rnd().abs();
        assert_eq!(
            with.occluded(&ray, t_max, Leaving::NOTHING),
            without(&ray, t_max, Leaving::NOTHING).is_some()
        );
        // And from the surface found, onward in a new direction.
        if let Some(h) = a {
            hits += 1;
            let it = with.interaction(&ray, h);
            let dir = Vec3::new(rnd(), rnd(), rnd()).normalize_or(Vec3::Y);
            let (next, from) = with.spawn(&it, dir);
            let a = with.intersect(&next, f32::INFINITY, from);
            let b = without(&next, f32::INFINITY, from);
            same(a, b, &next);
            assert_eq!(with.occluded(&next, 3.0, from), without(&next, 3.0, from).is_some());
        }
    }
    assert!(hits > 2000, "{hits}");
}

/// The same primitive and part at the same distance; the aggregate tests spheres four at
/// a time with its own rounding (it takes the direction as unit length), so distances
/// agree to a few ulps.
fn same(a: Option<glint::scene::PrimHit>, b: Option<glint::scene::PrimHit>, ray: &Ray) {
    match (a, b) {
        (None, None) => {}
        (Some(a), Some(b)) => {
            assert!((a.hit.t - b.hit.t).abs() <= 1e-5 * a.hit.t.max(1.0), "{ray:?}: {a:?} {b:?}");
            assert_eq!((a.prim, a.hit.part), (b.prim, b.hit.part), "{ray:?}");
        }
        _ => panic!("{ray:?}: {a:?} vs {b:?}"),
    }
}

#[test]
fn a_missing_obj_names_the_scene_line_and_a_bad_one_names_its_own_line() {
    let dir = temp_dir("errors");
    let scene = |path: &str| {
        format!("{HEAD}[[objects]]\ntype = \"mesh\"\nmaterial = \"m\"\npath = \"{path}\"\n")
    };
    let file = dir.join("scene.toml");
    let desc = parse_str(&scene("nowhere.obj"), &file).unwrap();
    let e = Scene::build(&desc).unwrap_err().to_string();
    let expected = format!("{}:8: objects[0].path: cannot read \"nowhere.obj\": ", file.display());
    assert!(e.starts_with(&expected), "{e}");

    std::fs::write(dir.join("bad.obj"), "v 0 0 0\nv 1 0 0\n# fine so far\nf 1 2 7\n").unwrap();
    let desc = parse_str(&scene("bad.obj"), &file).unwrap();
    let e = Scene::build(&desc).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}:4: f: vertex index 7 is out of range (2 read so far)",
            dir.join("bad.obj").display()
        )
    );
    std::fs::write(dir.join("nan.obj"), "v 0 0 nan\n").unwrap();
    let desc = parse_str(&scene("nan.obj"), &file).unwrap();
    let e = Scene::build(&desc).unwrap_err().to_string();
    assert!(e.ends_with("nan.obj:1: v: \"nan\" is not a finite number"), "{e}");
    // Not UTF-8: no panic. A mesh without triangles is an error naming it (issue 9: it
    // used to render as nothing, in silence).
    std::fs::write(dir.join("odd.obj"), b"v 0 0 0\xff\n".as_slice()).unwrap();
    let _ = parse_str(&scene("odd.obj"), &file).map(|d| Scene::build(&d));
    std::fs::write(dir.join("empty.obj"), "# nothing\n").unwrap();
    let desc = parse_str(&scene("empty.obj"), &file).unwrap();
    assert_eq!(
        Scene::build(&desc).unwrap_err().to_string(),
        format!(
            "{}:8: objects[0].path: {}: no triangles (no f records): empty, or not a Wavefront \
             OBJ file",
            file.display(),
            dir.join("empty.obj").display()
        )
    );
}

/// The bench scenes read the shared meshes from beside the project; they are there in
/// this workspace and in CI, but a checkout without them should not fail for it.
#[test]
fn the_bench_scenes_build_when_the_shared_meshes_are_there() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/bench");
    for name in ["bunny.toml", "sponza.toml"] {
        let file = dir.join(name);
        let desc = glint::desc::parse_file(&file).unwrap_or_else(|e| panic!("{e}"));
        let text = std::fs::read_to_string(&file).unwrap();
        assert!(text.starts_with("# ") && text.contains("SOURCES.md"), "{name}");
        match Scene::build(&desc) {
            Ok(scene) => assert!(scene.primitives.iter().any(|p| p.shape.area() > 0.0)),
            Err(e) if e.message.contains("cannot read") => {
                eprintln!("skipped {name}: {e}");
            }
            Err(e) => panic!("{e}"),
        }
    }
}
