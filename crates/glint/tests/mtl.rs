//! OBJ files with MTL materials, written by the tests: every statement glint reads, the
//! mapping's inputs, errors with the OBJ or MTL file and line, and a render that matches
//! the same quad with a scene material.

use glam::{Vec2, Vec4};
use glint::asset::{AlphaMode, DEFAULT_MATERIAL};
use glint::math::Rgb;
use glint::obj::{Records, parse};
use glint::obj_mtl::obj_asset;
use std::path::{Path, PathBuf};

mod common;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("glint-mtl-{}-{name}", std::process::id()));
    std::fs::create_dir_all(d.join("tex")).unwrap();
    d
}

const QUAD: &str =
    "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 1 0\n";

fn load(d: &Path, obj: &str, mtl: &str) -> Result<glint::asset::Asset, glint::asset::AssetError> {
    std::fs::write(d.join("m.mtl"), mtl).unwrap();
    let path = d.join("m.obj");
    std::fs::write(&path, obj).unwrap();
    let mesh = parse(obj, Records::All).unwrap();
    obj_asset(&path, &mesh).map(|a| a.expect("has a mtllib"))
}

fn png(path: &Path) {
    image::RgbaImage::from_raw(
        2,
        2,
        vec![255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 128, 128, 128, 255],
    )
    .unwrap()
    .save(path)
    .unwrap();
}

#[test]
fn every_statement_reaches_the_asset() {
    let d = dir("fields");
    png(&d.join("tex/a b.png"));
    let mtl = "# comment\nnewmtl plastic\nKd 0.5 0.25 0.125\nKs 0.3 0.3 0.3\nNs 40\nillum 2\n\
               map_Kd -o 0.5 0.25 -s 2 3 tex/a b.png\nmap_Ks tex/a b.png\nnorm -bm 0.5 tex/a b.png\n\n\
               newmtl chrome\nKs 0.9 0.8 0.7\nNs 98\nillum 3\n\n\
               newmtl glass\nd 0.5\nNi 1.33\n\n\
               newmtl tinted\nTr 0.25\n\n\
               newmtl lamp\nKe 4 3 2\nmap_d -clamp on tex/a b.png\n\n\
               newmtl bumpy\nKd 0.2\nmap_Bump -bm 2 tex/a b.png\nPr 0.3\nPm 1\n";
    let obj = format!(
        "mtllib m.mtl\n{QUAD}f 1/1/1 3/3/1 2/2/1\nusemtl chrome\nf 1/1/1 4/4/1 3/3/1\nusemtl glass\n\
         f 1/1/1 4/4/1 3/3/1\nusemtl plastic\nf 1/1/1 4/4/1 3/3/1\n"
    );
    let a = load(&d, &obj, mtl).unwrap();
    let names: Vec<&str> = a.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["plastic", "chrome", "glass", "tinted", "lamp", "bumpy"]);
    // The first face comes before any usemtl; each usemtl applies up to the next.
    assert_eq!(a.meshes[0].materials, vec![DEFAULT_MATERIAL, 1, 2, 0]);
    let p = &a.materials[0];
    assert_eq!(p.base_color, Vec4::new(0.5, 0.25, 0.125, 1.0));
    assert_eq!(p.specular, Some((Rgb::splat(0.3), 40.0)));
    assert_eq!((p.metallic, p.transmission), (0.0, 0.0));
    let t = p.base_color_texture.unwrap();
    // -o's v turns sign with v (the asset's v runs down the picture); -s as written.
    assert_eq!(
        (t.transform.offset, t.transform.scale),
        (Vec2::new(0.5, -0.25), Vec2::new(2.0, 3.0))
    );
    assert!(t.repeat && p.specular_texture.is_some());
    assert_eq!((p.normal_texture.is_some(), p.normal_scale), (true, 0.5));
    // One image file, decoded once for all colour uses (and once more as a bump map).
    assert_eq!(a.images.len(), 2);
    assert_eq!(a.images[0].rgba(1, 0), Vec4::new(0.0, 1.0, 0.0, 1.0));
    // illum 3: a metal of reflectance Ks; Phong's Ns = 98 is GGX alpha = sqrt(2 / 100).
    let c = &a.materials[1];
    assert_eq!((c.metallic, c.base_color), (1.0, Vec4::new(0.9, 0.8, 0.7, 1.0)));
    assert!((c.roughness * c.roughness - 0.02f32.sqrt()).abs() < 1e-6);
    let g = &a.materials[2];
    assert_eq!((g.transmission, g.ior, g.roughness), (1.0, 1.33, 0.0));
    assert_eq!(a.materials[3].transmission, 1.0);
    let l = &a.materials[4];
    assert_eq!(l.emissive, Rgb::new(4.0, 3.0, 2.0));
    assert_eq!(l.alpha, AlphaMode::Mask { cutoff: 0.5 });
    assert!(!l.alpha_texture.unwrap().repeat);
    let b = &a.materials[5];
    assert_eq!(b.base_color, Vec4::new(0.2, 0.2, 0.2, 1.0));
    assert_eq!((b.roughness, b.metallic), (0.3, 1.0));
    // The bump map became a normal map: a flat height gives +z, a slope tilts it.
    let bump = &a.images[b.normal_texture.unwrap().image];
    let n = bump.rgba(0, 0);
    assert!(n.z > 0.5 && n.x != 0.5, "{n}");
    // One vertex per corner, v turned to run down the picture.
    assert_eq!(a.meshes[0].positions.len(), 12);
    assert_eq!(a.meshes[0].uvs[1], Vec2::new(1.0, 0.0));
}

#[test]
fn errors_name_the_obj_or_mtl_file_and_line() {
    let d = dir("errors");
    let obj = |m: &str| format!("{QUAD}mtllib {m}\nusemtl a\nf 1 2 3\n");
    let e = load(&d, &obj("gone.mtl"), "").unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "{}:10: mtllib: cannot read \"gone.mtl\"",
            d.join("m.obj").display()
        )),
        "{e}"
    );
    let e = load(&d, &obj("m.mtl"), "newmtl a\nKd 1 1 1\nmap_Kd missing.png\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(&format!(
            "{}:3: map_Kd: cannot read \"missing.png\"",
            d.join("m.mtl").display()
        )),
        "{e}"
    );
    // A texture whose header claims 100000 x 100000 is refused from the header, before
    // anything is decoded or allocated for it, like a scene's texture.
    std::fs::write(d.join("huge.png"), common::png_claiming(100_000, 100_000)).unwrap();
    let e = load(&d, &obj("m.mtl"), "newmtl a\nmap_Kd huge.png\n").unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}:2: map_Kd: cannot read \"huge.png\": is 100000 x 100000, over the limit of 16384 \
             on a side and 64 Mi pixels",
            d.join("m.mtl").display()
        )
    );
    let e = load(&d, &obj("m.mtl"), "newmtl a\nKd 1 x 1\n").unwrap_err().to_string();
    assert_eq!(e, format!("{}:2: Kd: \"x\" is not a finite number", d.join("m.mtl").display()));
    let e = load(&d, &obj("m.mtl"), "Kd 1 1 1\n").unwrap_err().to_string();
    assert_eq!(e, format!("{}:1: Kd before any newmtl", d.join("m.mtl").display()));
    let e = load(&d, &obj("m.mtl"), "newmtl b\n").unwrap_err().to_string();
    assert_eq!(
        e,
        format!("{}:11: usemtl: no material \"a\" in the mtllib files", d.join("m.obj").display())
    );
}

#[test]
fn an_mtl_quad_renders_like_the_same_quad_with_a_scene_material() {
    let d = dir("render");
    std::fs::write(d.join("q.mtl"), "newmtl red\nKd 0.8 0.2 0.2\n").unwrap();
    std::fs::write(
        d.join("q.obj"),
        format!("mtllib q.mtl\nusemtl red\n{QUAD}f 1//1 3//1 2//1\nf 1//1 4//1 3//1\n"),
    )
    .unwrap();
    let scene = |material: &str| {
        format!(
            "[render]\nwidth = 24\nheight = 16\n\n[camera]\nposition = [0.5, 3, 2]\nlook_at = [0, 0, 0]\n\n\
             [[lights]]\ntype = \"point\"\nposition = [1, 2, 1]\nintensity = [5, 5, 5]\n\n\
             [[materials]]\nname = \"red\"\ntype = \"diffuse\"\nalbedo = [0.8, 0.2, 0.2]\n\n\
             [[objects]]\ntype = \"mesh\"\npath = \"q.obj\"\n{material}"
        )
    };
    let render = |text: String| {
        let desc = glint::desc::parse_str(&text, &d.join("s.toml")).unwrap();
        glint::render(
            &glint::Scene::build(&desc).unwrap(),
            &glint::Camera::of(&desc),
            &desc.render,
            &glint::RenderOptions::default(),
        )
        .unwrap()
        .0
    };
    let own = render(scene(""));
    assert!(own.pixels.iter().any(|p| p.x > 0.0));
    assert_eq!(own.pixels, render(scene("material = \"red\"\n")).pixels);
}

/// `map_d` cuts the quad out where the map is below 0.5, in shadows as in camera rays:
/// a quad at y = 1 over x, z in [-1, 1] (u = (x + 1) / 2) between a directional light
/// straight down and a white floor, seen by a camera at y = 0.5 looking down with a 90
/// degree field of view (the floor for x in [-0.5, 0.5], u in [0.25, 0.75], and nothing
/// above). The 2x1 map is 1 on the left and 0 on the right: bilinear, `1 - 2 (u - 0.25)`
/// across the view, so the left half of the floor is in shadow and the right half lit.
/// A grey map is read from its first channel, an RGBA one from its alpha; a scene
/// material overriding the file's takes the cut-out away with it.
#[test]
fn map_d_cuts_the_shadow_where_the_map_is_below_one_half() {
    let d = dir("map_d");
    image::GrayImage::from_raw(2, 1, vec![255, 0]).unwrap().save(d.join("tex/grey.png")).unwrap();
    image::RgbaImage::from_raw(2, 1, vec![0, 0, 0, 255, 255, 255, 255, 0])
        .unwrap()
        .save(d.join("tex/rgba.png"))
        .unwrap();
    let quad = "v -1 1 -1\nv 1 1 -1\nv 1 1 1\nv -1 1 1\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
                f 1/1 3/3 2/2\nf 1/1 4/4 3/3\n";
    let fraction = |map: &str, material: &str| -> (f64, f64) {
        std::fs::write(d.join("q.mtl"), format!("newmtl leaf\nKd 0.5 0.5 0.5\n{map}")).unwrap();
        std::fs::write(d.join("q.obj"), format!("mtllib q.mtl\nusemtl leaf\n{quad}")).unwrap();
        let text = format!(
            "[render]\nwidth = 32\nheight = 32\n\n\
             [camera]\nposition = [0, 0.5, 0]\nlook_at = [0, 0, 0]\nup = [0, 0, -1]\nfov = 90\n\n\
             [[lights]]\ntype = \"directional\"\ndirection = [0, -1, 0]\nirradiance = [1, 1, 1]\n\n\
             [[materials]]\nname = \"white\"\ntype = \"diffuse\"\nalbedo = [1, 1, 1]\n\n\
             [[objects]]\ntype = \"plane\"\nnormal = [0, 1, 0]\noffset = 0\nmaterial = \"white\"\n\n\
             [[objects]]\ntype = \"mesh\"\npath = \"q.obj\"\n{material}"
        );
        let desc = glint::desc::parse_str(&text, &d.join("s.toml")).unwrap();
        let scene = glint::Scene::build(&desc).unwrap();
        let camera = glint::Camera::of(&desc);
        let film = glint::render(&scene, &camera, &desc.render, &glint::RenderOptions::default())
            .unwrap()
            .0;
        // The image's left half (world -x, with up = -z and the camera looking down) and
        // its right half, each as a fraction of black pixels.
        let (w, mut dark) = (film.width as usize, [0usize; 2]);
        for (i, p) in film.pixels.iter().enumerate() {
            if p.max_element() < 1e-6 {
                dark[usize::from(i % w >= w / 2)] += 1;
            } else {
                let lit = 1.0 / std::f32::consts::PI;
                assert!((p.x - lit).abs() < 1e-4, "{p}");
            }
        }
        let half = film.pixels.len() as f64 / 2.0;
        (dark[0] as f64 / half, dark[1] as f64 / half)
    };
    // One column of 16 per half may fall either way at the shadow's edge.
    let near = |(l, r): (f64, f64), (wl, wr): (f64, f64)| {
        (l - wl).abs() <= 1.0 / 16.0 + 1e-9 && (r - wr).abs() <= 1.0 / 16.0 + 1e-9
    };
    let grey = fraction("map_d tex/grey.png\n", "");
    assert!(near(grey, (1.0, 0.0)), "{grey:?}");
    let rgba = fraction("map_d tex/rgba.png\n", "");
    assert!(near(rgba, (1.0, 0.0)), "{rgba:?}");
    let opaque = fraction("", "");
    assert_eq!(opaque, (1.0, 1.0));
    let overridden = fraction("map_d tex/grey.png\n", "material = \"white\"\n");
    assert_eq!(overridden, (1.0, 1.0));
}
