//! Image textures read from files, MIP-mapped filtering measured on a rendered image, and
//! the sky, against values computed independently of the renderer.

mod common;

use common::{Builder, v};
use glam::Vec2;
use glint::desc::*;
use glint::math::{Rgb, luminance};
use glint::texture::image::load;
use glint::texture::{Filter, Wrap};
use std::path::PathBuf;

/// A fresh directory for this test's files.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("glint-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn png_rows_load_bottom_up_and_srgb_decoded_hdr_stays_linear() {
    let dir = temp_dir("texture-files");
    // File row 0 (the top): grey 188 and white; file row 1 (the bottom): red and black.
    let png = image::RgbImage::from_fn(2, 2, |x, y| match (x, y) {
        (0, 0) => image::Rgb([188, 188, 188]),
        (1, 0) => image::Rgb([255, 255, 255]),
        (0, 1) => image::Rgb([255, 0, 0]),
        _ => image::Rgb([0, 0, 0]),
    });
    png.save(dir.join("t.png")).unwrap();
    let img = load(&dir.join("t.png"), true).unwrap();
    // v = 0 is the bottom row: (0.25, 0.25) is the red texel, (0.25, 0.75) the grey one.
    assert_eq!(img.nearest(Vec2::new(0.25, 0.25), Wrap::Clamp), Rgb::new(1.0, 0.0, 0.0));
    let grey = img.nearest(Vec2::new(0.25, 0.75), Wrap::Clamp);
    // ((188 / 255 + 0.055) / 1.055)^2.4 = 0.5029.
    assert!((grey.x - 0.5029).abs() < 1e-3, "{grey}");
    // Read as stored (a normal map): 188 / 255.
    let raw = load(&dir.join("t.png"), false).unwrap();
    assert!((raw.nearest(Vec2::new(0.25, 0.75), Wrap::Clamp).x - 188.0 / 255.0).abs() < 1e-6);

    let hdr = image::Rgb32FImage::from_fn(1, 2, |_, y| image::Rgb([0.5, 2.0, 8.0 * y as f32]));
    hdr.save(dir.join("t.hdr")).unwrap();
    let img = load(&dir.join("t.hdr"), true).unwrap();
    assert_eq!(img.nearest(Vec2::new(0.5, 0.75), Wrap::Clamp), Rgb::new(0.5, 2.0, 0.0));
    assert_eq!(img.nearest(Vec2::new(0.5, 0.25), Wrap::Clamp), Rgb::new(0.5, 2.0, 8.0));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A floor under a light that makes its radiance equal its albedo, the whole image on it.
fn floor_scene(texture: TextureKind, file: PathBuf) -> Builder {
    let mut b = Builder::new(64, 48)
        .camera(v(0.0, 1.0, 0.0), v(0.0, 0.0, -3.0), v(0.0, 1.0, 0.0), 30.0)
        .light(LightDesc::Directional {
            direction: v(0.0, -1.0, 0.0),
            irradiance: Rgb::splat(std::f32::consts::PI),
        });
    b.desc.file = file;
    b.desc.textures.push(TextureDesc {
        name: "t".into(),
        kind: texture,
        origin: Origin::default(),
    });
    b.material("floor", MaterialKind::Diffuse { albedo: ColorDesc::Texture("t".into()) })
        .object(ShapeDesc::Plane { normal: v(0.0, 1.0, 0.0), offset: 0.0 }, "floor")
}

fn mean_and_variance(film: &glint::Film) -> (f32, f32) {
    let lum: Vec<f32> = film.pixels.iter().map(|p| luminance(*p)).collect();
    let mean = lum.iter().sum::<f32>() / lum.len() as f32;
    let var = lum.iter().map(|l| (l - mean).powi(2)).sum::<f32>() / lum.len() as f32;
    (mean, var)
}

#[test]
fn trilinear_filtering_removes_the_variance_of_a_distant_textured_floor() {
    // A one-texel black and white checker, 256 texels per unit: from 1.5 to 17 units away
    // every pixel covers several texels (about 8 at the bottom of the image).
    let dir = temp_dir("texture-variance");
    let n = 256;
    let checker = image::RgbImage::from_fn(n, n, |x, y| image::Rgb([((x + y) % 2 * 255) as u8; 3]));
    checker.save(dir.join("checker.png")).unwrap();
    let image = |filter| TextureKind::Image {
        path: "checker.png".into(),
        wrap: Wrap::Repeat,
        filter,
        scale: 1.0,
    };
    let scene_file = dir.join("scene.toml");
    let render = |filter| floor_scene(image(filter), scene_file.clone()).render();
    let (mean_n, var_n) = mean_and_variance(&render(Filter::Nearest));
    let (mean_t, var_t) = mean_and_variance(&render(Filter::Trilinear));
    // Nearest picks black or white at random-looking places: variance near 1/4. Trilinear
    // reads MIP levels where the checker has averaged to 1/2.
    assert!(var_n > 0.15, "nearest variance {var_n}");
    assert!(var_t < 0.01 * var_n, "trilinear variance {var_t}, nearest {var_n}");
    assert!((mean_t - 0.5).abs() < 0.01, "trilinear mean {mean_t}");
    assert!((mean_n - 0.5).abs() < 0.1, "nearest mean {mean_n}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_mirror_keeps_the_footprint_of_the_ray_that_reached_it() {
    // The same far floor seen in a mirror is no less filtered than seen directly.
    let dir = temp_dir("texture-mirror");
    let checker =
        image::RgbImage::from_fn(64, 64, |x, y| image::Rgb([((x + y) % 2 * 255) as u8; 3]));
    checker.save(dir.join("checker.png")).unwrap();
    let texture = TextureKind::Image {
        path: "checker.png".into(),
        wrap: Wrap::Repeat,
        filter: Filter::Trilinear,
        scale: 16.0,
    };
    // Looking up at a mirror ceiling 1 above the camera, which shows the floor.
    let mut b = floor_scene(texture, dir.join("scene.toml"))
        .camera(v(0.0, 1.0, 0.0), v(0.0, 2.0, -3.0), v(0.0, 1.0, 0.0), 30.0)
        .material("mirror", MaterialKind::Mirror { reflectance: ColorDesc::Rgb(Rgb::ONE) })
        .object(ShapeDesc::Plane { normal: v(0.0, -1.0, 0.0), offset: 2.0 }, "mirror");
    // The light above cannot reach the floor through the ceiling: ambient light shows
    // the albedo instead.
    b.desc.render.ambient = Rgb::ONE;
    let (mean, var) = mean_and_variance(&b.render());
    assert!(var < 2e-3, "variance {var} in the mirror");
    assert!((mean - 0.5).abs() < 0.02, "mean {mean}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_sky_lights_a_path_traced_floor_and_is_only_seen_in_whitted() {
    // A uniform sky of radiance L over a Lambert floor of albedo a: the floor reflects
    // a * L (the white furnace, half of it). The path tracer finds it both by sampling the
    // sky light and by cosine-sampling the BSDF, weighted by MIS: unbiased, not exact.
    let l = Rgb::new(0.8, 0.6, 0.4);
    let mut b = Builder::new(16, 12)
        .camera(v(0.0, 1.0, 0.0), v(0.0, 0.0, -2.0), v(0.0, 1.0, 0.0), 40.0)
        .diffuse("floor", Rgb::splat(0.5))
        .object(ShapeDesc::Plane { normal: v(0.0, 1.0, 0.0), offset: 0.0 }, "floor");
    b.desc.sky = Some(SkyDesc {
        kind: SkyKind::Gradient { zenith: l, horizon: l },
        origin: Origin::default(),
    });
    b.desc.render.integrator = IntegratorKind::Path;
    b.desc.render.max_depth = 1;
    b.desc.render.samples = 64;
    let film = b.render();
    let mean = film.pixels.iter().copied().sum::<Rgb>() / film.pixels.len() as f32;
    // 192 pixels x 64 samples: the mean within 2% (about 4 standard errors), each pixel
    // within 25%.
    assert!((mean - l * 0.5).abs().max_element() < 0.02 * 0.4, "mean {mean}");
    for p in &film.pixels {
        assert!((*p - l * 0.5).abs().max_element() < 0.25 * 0.4, "{p}");
    }
    b.desc.render.integrator = IntegratorKind::Whitted;
    for p in &b.render().pixels {
        assert_eq!(*p, Rgb::ZERO);
    }

    // Looking straight up in Whitted: the zenith colour; straight ahead: the horizon.
    let mut up =
        Builder::new(3, 3).camera(v(0.0, 0.0, 0.0), v(0.0, 1.0, 0.0), v(0.0, 0.0, -1.0), 20.0);
    let (zenith, horizon) = (Rgb::new(0.1, 0.2, 0.9), Rgb::new(1.0, 0.9, 0.8));
    up.desc.sky =
        Some(SkyDesc { kind: SkyKind::Gradient { zenith, horizon }, origin: Origin::default() });
    up.desc.render.background = Rgb::splat(7.0);
    let film = up.render();
    assert!((film.pixels[4] - zenith).abs().max_element() < 1e-6, "{}", film.pixels[4]);
    let mut ahead = up;
    ahead.desc.camera.look_at = v(0.0, 0.0, -1.0);
    ahead.desc.camera.up = v(0.0, 1.0, 0.0);
    assert!((ahead.render().pixels[4] - horizon).abs().max_element() < 1e-6);
}
