//! Hostile input, one test per class of issue 9: each asserts the exact behaviour (the
//! message, finite pixels, a bound on time or memory) on the library's own entry points.
//! The command-line classes (signals, `--threads`, `bench`) are in
//! `crates/glint-cli/tests/hostile.rs`.

mod common;
use common::TestDir;

use glint::desc::{parse_bytes, parse_file, parse_str};
use glint::material::Material;
use glint::output::{OutputError, write_atomic, write_image};
use glint::texture::Texture;
use glint::{Film, RenderOptions, Scene, render};
use std::path::Path;
use std::time::{Duration, Instant};

fn build_error(text: &str) -> String {
    let desc = parse_str(text, Path::new("scene.toml")).unwrap();
    Scene::build(&desc).unwrap_err().to_string()
}

fn parse_error(text: &str) -> String {
    parse_str(text, Path::new("scene.toml")).unwrap_err().to_string()
}

fn render_text(text: &str) -> (Film, glint::RenderStats) {
    let desc = parse_str(text, Path::new("scene.toml")).unwrap();
    let scene = Scene::build(&desc).unwrap();
    render(
        &scene,
        &glint::Camera::of(&desc),
        &desc.render,
        &RenderOptions { threads: Some(2), ..Default::default() },
    )
    .unwrap()
}

/// Runs `f` on a thread and fails if it is not done within `limit`: a hang is a failure,
/// not a stuck test run.
fn within<T: Send + 'static>(limit: Duration, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(limit).unwrap_or_else(|_| panic!("did not finish within {limit:?}"))
}

fn mkfifo(path: &Path) {
    let status = std::process::Command::new("mkfifo").arg(path).status().unwrap();
    assert!(status.success());
}

const MATERIAL: &str = "[[materials]]\nname = \"m\"\ntype = \"diffuse\"\n";

// ---- Allocations without a bound ------------------------------------------------------

#[test]
fn dev_zero_as_the_scene_or_a_mesh_is_refused_at_once() {
    let err = within(Duration::from_secs(5), || parse_file(Path::new("/dev/zero")));
    assert_eq!(
        err.unwrap_err().to_string(),
        "/dev/zero: cannot read the scene file: is a device, not a regular file"
    );
    let text =
        format!("{MATERIAL}[[objects]]\ntype = \"mesh\"\npath = \"/dev/zero\"\nmaterial = \"m\"\n");
    let message = within(Duration::from_secs(5), move || build_error(&text));
    assert_eq!(
        message,
        "scene.toml:6: objects[0].path: cannot read \"/dev/zero\": is a device, not a regular file"
    );
}

#[test]
fn a_directory_as_the_scene_is_refused_naming_it() {
    let dir = TestDir::new("dir-scene");
    let err = parse_file(&dir.0).unwrap_err().to_string();
    assert_eq!(
        err,
        format!(
            "{}: cannot read the scene file: is a directory, not a regular file",
            dir.0.display()
        )
    );
}

#[test]
fn textures_naming_one_file_share_one_decoded_image() {
    let dir = TestDir::new("shared-texture");
    image::RgbImage::from_pixel(256, 128, image::Rgb([200, 100, 50]))
        .save(dir.path("t.png"))
        .unwrap();
    let mut text = String::new();
    for i in 0..3 {
        text += &format!("[[textures]]\nname = \"t{i}\"\ntype = \"image\"\npath = \"t.png\"\n");
    }
    for i in 0..3 {
        text += &format!("[[materials]]\nname = \"m{i}\"\ntype = \"diffuse\"\nalbedo = \"t{i}\"\n");
    }
    let desc = parse_str(&text, &dir.path("scene.toml")).unwrap();
    let scene = Scene::build(&desc).unwrap();
    let images: Vec<&glint::texture::image::Image> = scene
        .materials
        .iter()
        .map(|m| match m {
            Material::Diffuse { albedo, .. } => match &scene.textures[albedo.index()] {
                Texture::Image(t) => t.mip.base(),
                other => panic!("not an image texture: {other:?}"),
            },
            other => panic!("not diffuse: {other:?}"),
        })
        .collect();
    assert!(images[0].shares_texels_with(images[1]) && images[0].shares_texels_with(images[2]));
    // The one decoded copy holds 256 x 128 x 12 bytes; three would be three times that.
    assert_eq!(images[0].texel_bytes(), 256 * 128 * 12);
    // A second scene naming the file while the first is alive shares it too.
    let again = Scene::build(&desc).unwrap();
    let Material::Diffuse { albedo, .. } = &again.materials[0] else { panic!() };
    let Texture::Image(t) = &again.textures[albedo.index()] else { panic!() };
    assert!(t.mip.base().shares_texels_with(images[0]));
}

/// A PNG header claiming `width x height`, with no pixel data behind it.
fn png_header(width: u32, height: u32) -> Vec<u8> {
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend_from_slice(&width.to_be_bytes());
    ihdr.extend_from_slice(&height.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
    let crc = crc32(&ihdr);
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend_from_slice(&13u32.to_be_bytes());
    png.extend_from_slice(&ihdr);
    png.extend_from_slice(&crc.to_be_bytes());
    // An empty IDAT and the IEND: the decoder reads up to the first image data before it
    // reports the size.
    for chunk in [&b"IDAT"[..], b"IEND"] {
        png.extend_from_slice(&0u32.to_be_bytes());
        png.extend_from_slice(chunk);
        png.extend_from_slice(&crc32(chunk).to_be_bytes());
    }
    png
}

/// The CRC-32 of PNG chunks (ISO 3309), bit by bit: small and obviously right.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 { (crc >> 1) ^ 0xEDB8_8320 } else { crc >> 1 };
        }
    }
    !crc
}

#[test]
fn an_image_over_the_texture_budget_is_refused_before_decoding() {
    // 16384 x 4096 is the documented pixel limit: 768 MiB of texels. Under a 64 MiB
    // budget it is refused from its header alone, in far less time than a decode takes.
    let start = Instant::now();
    let err = glint::texture::image::decode(&png_header(16384, 4096), true, 64 << 20);
    let message = format!("{:?}", err.unwrap_err());
    assert!(message.contains("is 16384 x 4096: its 768 MiB of texels"), "{message}");
    assert!(message.contains("over the limit of 1024 MiB"), "{message}");
    assert!(start.elapsed() < Duration::from_secs(2));
    // Over the pixel limit: refused as well, from the header.
    let message = format!(
        "{:?}",
        glint::texture::image::decode(&png_header(16384, 4097), true, u64::MAX).unwrap_err()
    );
    assert!(message.contains("over the limit of 16384 on a side and 64 Mi pixels"), "{message}");
}

// ---- Hangs ------------------------------------------------------------------------------

#[test]
fn a_fifo_as_a_mesh_or_a_texture_is_refused_not_waited_on() {
    let dir = TestDir::new("fifo");
    mkfifo(&dir.path("mesh.obj"));
    mkfifo(&dir.path("tex.png"));
    let scene = dir.path("scene.toml");
    let text =
        format!("{MATERIAL}[[objects]]\ntype = \"mesh\"\npath = \"mesh.obj\"\nmaterial = \"m\"\n");
    let desc = parse_str(&text, &scene).unwrap();
    let message =
        within(Duration::from_secs(5), move || Scene::build(&desc).unwrap_err().to_string());
    assert_eq!(
        message,
        format!(
            "{}:6: objects[0].path: cannot read \"mesh.obj\": is a FIFO, not a regular file",
            scene.display()
        )
    );
    let text = "[[textures]]\nname = \"t\"\ntype = \"image\"\npath = \"tex.png\"\n";
    let desc = parse_str(text, &scene).unwrap();
    let message =
        within(Duration::from_secs(5), move || Scene::build(&desc).unwrap_err().to_string());
    assert_eq!(
        message,
        format!(
            "{}:4: textures[0].path: cannot read \"tex.png\": is a FIFO, not a regular file",
            scene.display()
        )
    );
}

// ---- Debris and torn files --------------------------------------------------------------

#[test]
fn a_failed_atomic_write_keeps_the_old_file_whole_and_leaves_no_temporary() {
    let dir = TestDir::new("atomic");
    let path = dir.path("shot.png");
    std::fs::write(&path, b"the good old file").unwrap();
    // The writer fails half way, as a full disk would.
    let result = write_atomic(&path, |out| {
        use std::io::Write;
        out.write_all(&[0u8; 100_000]).unwrap();
        Err(OutputError::Invalid { path: path.clone(), reason: "disk full".into() })
    });
    assert_eq!(
        result.unwrap_err().to_string(),
        format!("cannot write {}: disk full", path.display())
    );
    assert_eq!(std::fs::read(&path).unwrap(), b"the good old file");
    assert_eq!(dir.entries(), ["shot.png"]);
}

// ---- Non-finite pixels written silently -------------------------------------------------

fn read_pfm_floats(path: &Path) -> Vec<f32> {
    let bytes = std::fs::read(path).unwrap();
    // Header: "PF\nW H\n-1.0\n".
    let mut newlines = 0;
    let start = bytes.iter().position(|&b| {
        newlines += usize::from(b == b'\n');
        newlines == 3
    });
    bytes[start.unwrap() + 1..]
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
        .collect()
}

#[test]
fn exposure_of_128_stops_is_clamped_and_counted_not_written_as_infinity() {
    let dir = TestDir::new("exposure");
    let film = Film {
        width: 2,
        height: 1,
        pixels: vec![glint::math::Rgb::new(1.0, 0.0, 1e-30), glint::math::Rgb::ONE],
    };
    let path = dir.path("a.pfm");
    // 2^127 is still an f32: written exactly, nothing clamped.
    assert_eq!(write_image(&path, &film, 127.0).unwrap().clamped, 0);
    let floats = read_pfm_floats(&path);
    assert_eq!(floats[0], 2f32.powi(127));
    // 2^128 is not: 1.0 * 2^128 saturates at f32::MAX (4 such channels), 0 stays 0 and
    // 1e-30 * 2^128 = 3.4e8 is computed in f64 and written exactly.
    let stats = write_image(&path, &film, 128.0).unwrap();
    assert_eq!(stats.clamped, 4);
    let floats = read_pfm_floats(&path);
    assert!(floats.iter().all(|x| x.is_finite()));
    assert_eq!(floats[3], f32::MAX);
    assert_eq!(floats[1], 0.0);
    assert_eq!(floats[2], (1e-30f64 * 2f64.powi(128)) as f32);
    // EXR the same; at 1000 stops 1e-30 overflows as well: 5 channels.
    let exr = dir.path("a.exr");
    assert_eq!(write_image(&exr, &film, 1000.0).unwrap().clamped, 5);
    let back = image::open(&exr).unwrap().to_rgb32f();
    assert!(back.as_raw().iter().all(|x| x.is_finite()));
}

#[test]
fn sample_sums_near_f32_max_stay_finite() {
    // The parser keeps colours within 1e18 (products of two must fit an f32) ...
    assert_eq!(
        parse_error("[render]\nbackground = [3e38, 0, 0]\n"),
        "scene.toml:2: render.background has a component of 3e38: beyond 1e18, the largest the \
         renderer's f32 shading can carry (its products would overflow)"
    );
    // ... and a scene built in code may still hold samples of 3e38: four of them sum past
    // f32::MAX, their mean does not.
    let mut desc =
        parse_str("[render]\nwidth = 4\nheight = 4\nsamples = 4\n", Path::new("s.toml")).unwrap();
    desc.render.background = glint::math::Rgb::splat(3e38);
    let scene = Scene::build(&desc).unwrap();
    let (film, stats) = render(
        &scene,
        &glint::Camera::of(&desc),
        &desc.render,
        &RenderOptions { threads: Some(2), ..Default::default() },
    )
    .unwrap();
    assert_eq!(stats.non_finite, 0);
    for p in &film.pixels {
        assert_eq!(p.to_array(), [3e38f32; 3]);
    }
}

// ---- Valid input, wrong image, no word --------------------------------------------------

const SCENE_BASE: &str = "[render]\nwidth = 24\nheight = 16\n[[lights]]\ntype = \"point\"\nposition = [1, 3, 2]\nintensity = [20, 20, 20]\n[[materials]]\nname = \"red\"\ntype = \"diffuse\"\nalbedo = [0.8, 0.2, 0.2]\n[[objects]]\ntype = \"sphere\"\ncenter = [0, 0, -3]\nradius = 1\nmaterial = \"red\"\n";

fn render_with(extra: &str) -> Vec<glint::math::Rgb> {
    render_text(&format!("{SCENE_BASE}{extra}")).0.pixels
}

#[test]
fn up_vectors_of_any_length_give_the_same_image() {
    let reference =
        render_with("[camera]\nposition = [0, 0.5, 0]\nlook_at = [0, 0, -3]\nup = [0, 1, 0]\n");
    assert!(reference.iter().any(|p| p.x > 0.05), "the sphere is in view");
    for up in ["[0, 1e-23, 0]", "[0, 1e20, 0]"] {
        let image = render_with(&format!(
            "[camera]\nposition = [0, 0.5, 0]\nlook_at = [0, 0, -3]\nup = {up}\n"
        ));
        assert_eq!(image, reference, "up = {up}");
    }
}

#[test]
fn a_look_at_2e19_away_looks_the_same_way() {
    let reference = render_with("[camera]\nposition = [0, 0, 0]\nlook_at = [0, 0, -1]\n");
    let image = render_with("[camera]\nposition = [0, 0, 0]\nlook_at = [0, 0, -2e19]\n");
    assert_eq!(image, reference);
}

#[test]
fn a_plane_normal_of_1e_minus_25_is_the_unit_normal() {
    let plane = |n: &str| {
        format!("[[objects]]\ntype = \"plane\"\nnormal = {n}\noffset = 1e-25\nmaterial = \"red\"\n")
    };
    // offset / |normal| = 1: the plane y = -1 either way.
    let reference = render_with(&plane("[0, 1, 0]").replace("offset = 1e-25", "offset = 1"));
    assert!(reference.iter().filter(|p| p.x > 0.0).count() > 100, "the plane is in view");
    assert_eq!(render_with(&plane("[0, 1e-25, 0]")), reference);
}

#[test]
fn geometry_f32_cannot_represent_is_refused_naming_the_field() {
    let sphere = format!(
        "{MATERIAL}[[objects]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1e20\nmaterial = \"m\"\n"
    );
    assert_eq!(
        parse_error(&sphere),
        "scene.toml:7: objects[0].radius is 1e20: beyond 1e18, the largest length the renderer's \
         f32 ray tests can represent (its square would overflow)"
    );
    let fractal = format!(
        "{MATERIAL}[[objects]]\ntype = \"fractal\"\ncenter = [0, 0, 0]\nscale = 1e30\nmaterial = \"m\"\n"
    );
    assert_eq!(
        parse_error(&fractal),
        "scene.toml:7: objects[0].scale is 1e30: beyond 1e18, the largest length the renderer's \
         f32 ray tests can represent (its square would overflow)"
    );
    let tiny = format!(
        "{MATERIAL}[[objects]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1e-25\nmaterial = \"m\"\n"
    );
    assert_eq!(
        parse_error(&tiny),
        "scene.toml:7: objects[0].radius is 1e-25: below 1e-18, the smallest length the \
         renderer's f32 ray tests can represent (its square would underflow to 0)"
    );
    let far = format!(
        "{MATERIAL}[[objects]]\ntype = \"sphere\"\ncenter = [0, 1e20, 0]\nradius = 1\nmaterial = \"m\"\n"
    );
    assert_eq!(
        parse_error(&far),
        "scene.toml:6: objects[0].center has a coordinate of 1e20: beyond 1e18, the largest the \
         renderer's f32 ray tests can represent (its square would overflow)"
    );
    // Found by the fuzzer: a Phong exponent of 3.4e38 made inf * 0 = NaN in its lobe.
    assert_eq!(
        parse_error("[[materials]]\nname = \"p\"\ntype = \"phong\"\nexponent = 3.4e38\n"),
        "scene.toml:4: materials[0].exponent must be >= 0 and <= 1e6"
    );
    // Found by the fuzzer: a sky scale of 3.4e38 times a mirror's reflectance.
    assert_eq!(
        parse_error("[sky]\nimage = \"sky.hdr\"\nscale = 3.4e38\n"),
        "scene.toml:3: sky.scale must be >= 0 and <= 1e18"
    );
    assert_eq!(
        parse_error("[camera]\nup = [0, 1e-40, 0]\n"),
        "scene.toml:2: camera.up is 1e-40: too small for the renderer's f32 numbers (non-zero \
         values must be at least 1.2e-38 in magnitude, or exactly 0)"
    );
}

#[test]
fn a_tiny_emissive_sphere_gives_no_nan_in_the_path_tracer() {
    let text = "[render]\nwidth = 16\nheight = 16\nintegrator = \"path\"\nsamples = 4\n\
        [[materials]]\nname = \"lamp\"\ntype = \"emissive\"\nradiance = [1e6, 1e6, 1e6]\n\
        [[materials]]\nname = \"grey\"\ntype = \"diffuse\"\n\
        [[objects]]\ntype = \"sphere\"\ncenter = [0, 1, -3]\nradius = 1e-10\nmaterial = \"lamp\"\n\
        [[objects]]\ntype = \"plane\"\nnormal = [0, 1, 0]\noffset = 1\nmaterial = \"grey\"\n";
    let (film, stats) = render_text(text);
    assert_eq!(stats.non_finite, 0, "samples that were NaN");
    assert!(film.pixels.iter().all(|p| p.is_finite()));
    // The lamp lights the floor: the light-sampling strategy carries it, weighted by MIS.
    assert!(film.pixels.iter().any(|p| p.x > 0.0));
}

// ---- Silent accepts and weak messages ---------------------------------------------------

#[test]
fn a_mesh_path_naming_a_file_that_is_no_obj_is_an_error_naming_it() {
    let dir = TestDir::new("not-obj");
    std::fs::write(dir.path("empty.obj"), b"").unwrap();
    std::fs::write(dir.path("text.obj"), b"hello, this is a note\nnot a mesh\n").unwrap();
    std::fs::write(
        dir.path("random.obj"),
        (0..4096u32).map(|i| (i.wrapping_mul(2654435761) >> 13) as u8).collect::<Vec<u8>>(),
    )
    .unwrap();
    std::fs::write(dir.path("image.obj"), png_header(4, 4)).unwrap();
    let scene = dir.path("scene.toml");
    for name in ["empty.obj", "text.obj", "random.obj", "image.obj"] {
        let text = format!(
            "{MATERIAL}[[objects]]\ntype = \"mesh\"\npath = \"{name}\"\nmaterial = \"m\"\n"
        );
        let desc = parse_str(&text, &scene).unwrap();
        let message = Scene::build(&desc).unwrap_err().to_string();
        // Random bytes may hold a malformed record: that names its line instead.
        let empty = format!(
            "{}:6: objects[0].path: {}: no triangles (no f records): empty, or not a Wavefront OBJ file",
            scene.display(),
            dir.path(name).display()
        );
        assert!(
            message == empty || message.starts_with(&format!("{}:", dir.path(name).display())),
            "{name}: {message}"
        );
        if name != "random.obj" {
            assert_eq!(message, empty);
        }
    }
}

#[test]
fn an_obj_with_a_byte_order_mark_keeps_its_first_vertex() {
    let mesh =
        glint::obj::parse("\u{feff}v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", glint::obj::Records::All)
            .unwrap();
    assert_eq!(mesh.positions.len(), 3);
    assert_eq!(mesh.triangles.len(), 1);
}

#[test]
fn a_duplicate_key_is_named() {
    assert_eq!(
        parse_error("[camera]\nfov = 40\nfov = 50\n"),
        "scene.toml:3: invalid TOML: duplicate key `fov`"
    );
}

#[test]
fn a_scene_that_is_not_utf8_is_an_error_at_its_line() {
    let err =
        parse_bytes(b"[render]\n# caf\xe9\nwidth = 4\n", Path::new("scene.toml")).unwrap_err();
    assert_eq!(
        err.to_string(),
        "scene.toml:2: byte 6 of this line is not UTF-8 text (scene files must be UTF-8)"
    );
    // A byte-order mark is not an error.
    assert!(parse_bytes(b"\xEF\xBB\xBF[render]\nwidth = 4\n", Path::new("scene.toml")).is_ok());
}

#[test]
fn io_errors_say_their_cause_once() {
    let message = parse_file(Path::new("/no/such/scene.toml")).unwrap_err().to_string();
    assert_eq!(
        message,
        "/no/such/scene.toml: cannot read the scene file: No such file or directory"
    );
}

/// Vertices within the OBJ limit (1e18) times a scale within the length limit (1e18)
/// would overflow f32 and silently drop out of the BVH: refused, naming the field.
#[test]
fn a_mesh_scaled_beyond_f32_is_refused_naming_scale() {
    let dir = TestDir::new("mesh-scale");
    std::fs::write(dir.path("big.obj"), b"v 0 0 0\nv 1e18 0 0\nv 0 1e18 0\nf 1 2 3\n").unwrap();
    let scene = dir.path("scene.toml");
    let mesh = |scale: &str| {
        format!(
            "{MATERIAL}[[objects]]\ntype = \"mesh\"\npath = \"big.obj\"\nscale = {scale}\nmaterial = \"m\"\n"
        )
    };
    let desc = parse_str(&mesh("1e18"), &scene).unwrap();
    let message = Scene::build(&desc).unwrap_err().to_string();
    assert_eq!(
        message,
        format!(
            "{}:7: objects[0].scale and translate take the mesh's vertices beyond 1e18 (or past \
             what f32 holds): scale it down or move it nearer the origin",
            scene.display()
        )
    );
    // Scaled down into range, the same file builds.
    let desc = parse_str(&mesh("1e-1"), &scene).unwrap();
    assert!(Scene::build(&desc).is_ok());
}

#[test]
fn many_objects_naming_one_large_mesh_are_refused_before_any_is_built() {
    // One polygon of 65538 corners fans into 65536 triangles (2^16) in a file of 160 KB.
    // 512 objects naming it reach the scene's 2^25 triangles exactly; the 513th would
    // build past it. Without the scene-wide budget each object builds its own copy, so
    // a small file multiplied this way asks for gigabytes.
    let dir = TestDir::new("mesh-budget");
    let mut obj = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf");
    for i in 0..65538u32 {
        obj.push_str([" 1", " 2", " 4", " 3"][(i % 4) as usize]);
    }
    obj.push('\n');
    std::fs::write(dir.path("fan.obj"), obj).unwrap();
    let scene = dir.path("scene.toml");
    let mut text = String::from(MATERIAL);
    for _ in 0..513 {
        text.push_str("[[objects]]\ntype = \"mesh\"\npath = \"fan.obj\"\nmaterial = \"m\"\n");
    }
    let desc = parse_str(&text, &scene).unwrap();
    assert_eq!(desc.objects.len(), 513);
    let message = within(Duration::from_secs(60), move || Scene::build(&desc).map(|_| ()));
    // objects[512] starts on line 4 + 4 * 512; its path is two lines further.
    assert_eq!(
        message.unwrap_err().to_string(),
        format!(
            "{}:{}: objects[512].path would bring the scene's meshes to {} triangles (each \
             object counts its file again), more than the {} one scene may build",
            scene.display(),
            4 + 4 * 512 + 2,
            513u64 << 16,
            1u64 << 25
        )
    );
}

#[test]
fn reflectances_above_one_are_refused_and_texels_above_one_clamped() {
    // Found by the fuzzer: albedo 1e18 on a plane and a box, lit by an emissive
    // triangle, made the path tracer's throughput grow 1e18 a bounce until it overflowed.
    assert_eq!(
        parse_error("[[materials]]\nname = \"d\"\ntype = \"diffuse\"\nalbedo = [1e18, 0, 0]\n"),
        "scene.toml:4: materials[0].albedo has a component of 1000000000000000000: a \
         reflectance is at most 1 (a surface cannot send back more light than reaches it)"
    );
    for (kind, field) in
        [("mirror", "reflectance"), ("metal", "reflectance"), ("phong", "specular")]
    {
        let text =
            format!("[[materials]]\nname = \"x\"\ntype = \"{kind}\"\n{field} = [0.5, 1.5, 0]\n");
        assert_eq!(
            parse_error(&text),
            format!(
                "scene.toml:4: materials[0].{field} has a component of 1.5: a reflectance is at \
                 most 1 (a surface cannot send back more light than reaches it)"
            )
        );
    }
    assert!(
        parse_error("[[textures]]\nname = \"c\"\ntype = \"checker\"\neven = [2, 2, 2]\n")
            .starts_with("scene.toml:4: textures[0].even has a component of 2: a reflectance")
    );
    // Exactly 1 is a white surface, still allowed.
    assert!(
        parse_str(
            "[[materials]]\nname = \"d\"\ntype = \"diffuse\"\nalbedo = [1, 1, 1]\n",
            Path::new("scene.toml")
        )
        .is_ok()
    );

    // What does not come through the parser (an MTL Kd of 5) is clamped to 1 when shaded:
    // a Kd 5 surface under a light renders exactly like a Kd 1 surface.
    let dir = TestDir::new("kd-above-one");
    let quad = "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nf 1 2 3 4\n";
    let pixels = |kd: &str| {
        std::fs::write(dir.path("m.mtl"), format!("newmtl w\nKd {kd} {kd} {kd}\n")).unwrap();
        std::fs::write(dir.path("q.obj"), format!("mtllib m.mtl\nusemtl w\n{quad}")).unwrap();
        let text = "[render]\nwidth = 8\nheight = 8\n[camera]\nposition = [0, 2, 0.01]\n\
                    look_at = [0, 0, 0]\n[[lights]]\ntype = \"point\"\nposition = [0, 1, 0]\n\
                    intensity = [1, 1, 1]\n[[objects]]\ntype = \"mesh\"\npath = \"q.obj\"\n";
        let desc = parse_str(text, &dir.path("scene.toml")).unwrap();
        let scene = Scene::build(&desc).unwrap();
        let options = RenderOptions { threads: Some(1), ..Default::default() };
        let (film, _) = render(&scene, &glint::Camera::of(&desc), &desc.render, &options).unwrap();
        film.pixels
    };
    let one = pixels("1");
    assert!(one.iter().any(|p| p.x > 0.0), "the quad is lit");
    assert_eq!(pixels("5"), one);
}

#[test]
fn a_point_light_on_a_surface_lights_no_infinite_sample() {
    // Found by the fuzzer: a point light at the camera, at the origin, and a plane 1e-37
    // from it (its normal [39, 3.4e38, 39]): camera rays hit the plane right at the light,
    // where `1 / distance^2` overflowed.
    for integrator in ["whitted", "path"] {
        for offset in ["1e-30", "1e-20"] {
            let text = format!(
                "[render]\nwidth = 16\nheight = 16\nintegrator = \"{integrator}\"\nsamples = 2\n\
                 [camera]\nposition = [0, 0, 0]\nlook_at = [0, -1, 0]\nup = [0, 0, -1]\n\
                 [[lights]]\ntype = \"point\"\nposition = [0, 0, 0]\nintensity = [1, 1, 1]\n\
                 {MATERIAL}[[objects]]\ntype = \"plane\"\nnormal = [0, 1, 0]\noffset = {offset}\n\
                 material = \"m\"\n"
            );
            let (film, stats) = render_text(&text);
            assert_eq!(stats.non_finite, 0, "{integrator}, plane at {offset}");
            assert!(film.pixels.iter().all(|p| p.is_finite()));
        }
    }
}

/// A library caller asking for a thread per pixel gets an error naming the limit, not a
/// million threads: the command line's `--threads` limit holds for every caller.
#[test]
fn a_renderer_of_more_than_1024_threads_is_refused_naming_the_limit() {
    let err = glint::render::Renderer::new(Some(1_000_000)).err().expect("refused");
    assert_eq!(
        err.to_string(),
        "cannot start the render threads: 1000000 threads asked for, at most 1024"
    );
    assert_eq!(glint::render::Renderer::new(Some(3)).expect("3 threads").threads(), 3);
}
