//! The 3D view's modes (Tab cycles them): the shaded image, or one of the library's debug
//! views ([`glint::integrator::debug`]) rendered one camera ray per pixel centre.

use glint::camera::Camera;
use glint::desc::{IntegratorKind, RenderDesc};
use glint::integrator::debug::{Debug, DebugMode, heat};
use glint::integrator::{Integrator, PathTracer, Whitted};
use glint::math::Rgb;
use glint::sampling::SampleStream;
use glint::scene::Scene;
use rayon::prelude::*;

/// What the 3D view shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mode {
    /// The ray-traced image, refined while the camera is still.
    #[default]
    Shaded,
    /// A debug view, one image per camera.
    Debug(DebugMode),
}

impl Mode {
    /// The next mode in Tab order: shaded, normals, depth, NaN check, cost.
    pub fn next(self) -> Mode {
        match self {
            Mode::Shaded => Mode::Debug(DebugMode::Normals),
            Mode::Debug(DebugMode::Normals) => Mode::Debug(DebugMode::Depth),
            Mode::Debug(DebugMode::Depth) => Mode::Debug(DebugMode::NanCheck),
            Mode::Debug(DebugMode::NanCheck) => Mode::Debug(DebugMode::Cost),
            Mode::Debug(DebugMode::Cost) => Mode::Shaded,
        }
    }

    /// Its name in the overlay.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Shaded => "shaded",
            Mode::Debug(DebugMode::Normals) => "normals",
            Mode::Debug(DebugMode::Depth) => "depth",
            Mode::Debug(DebugMode::NanCheck) => "NaN check",
            Mode::Debug(DebugMode::Cost) => "cost",
        }
    }
}

/// What a debug image found, for the overlay.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DebugReport {
    /// Rays cast.
    pub rays: u64,
    /// Pixels the NaN check found not finite.
    pub non_finite: u64,
    /// The cost at the top of the heat map's scale: the most any pixel cost (at least 1),
    /// in BVH node visits plus primitive tests.
    pub cost_max: u32,
}

/// The integrator a setting names.
pub fn integrator(kind: IntegratorKind) -> &'static dyn Integrator {
    match kind {
        IntegratorKind::Whitted => &Whitted,
        IntegratorKind::Path => &PathTracer,
    }
}

/// Renders the debug view `mode` of `scene` through `camera` at the camera's size into
/// `out` (row-major), on `pool`; the NaN check shades with `settings`' integrator and
/// draws sample 0 of each pixel's stream. The cost heat map's scale is the image's most
/// expensive pixel.
pub fn render(
    scene: &Scene,
    camera: &Camera,
    settings: &RenderDesc,
    mode: DebugMode,
    pool: &rayon::ThreadPool,
    out: &mut [Rgb],
) -> DebugReport {
    let debug = Debug::new(scene, camera, mode, integrator(settings.integrator));
    let w = (camera.width as usize).max(1);
    let mut costs = vec![0u32; out.len()];
    let report = pool.install(|| {
        out.par_chunks_mut(w)
            .zip(costs.par_chunks_mut(w))
            .enumerate()
            .map(|(y, (row, cost_row))| {
                let mut r = DebugReport::default();
                for (x, (px, cost)) in row.iter_mut().zip(cost_row).enumerate() {
                    let ray = camera.ray(x as f32 + 0.5, y as f32 + 0.5, Default::default());
                    let mut rng = SampleStream::new(settings.seed, (x as u32, y as u32), 0);
                    let s = debug.sample(scene, camera, settings, &ray, &mut rng);
                    *px = s.colour;
                    *cost = s.cost.total();
                    r.rays += s.rays;
                    r.non_finite += u64::from(s.non_finite);
                }
                r
            })
            .reduce(DebugReport::default, |a, b| DebugReport {
                rays: a.rays + b.rays,
                non_finite: a.non_finite + b.non_finite,
                cost_max: 0,
            })
    });
    let cost_max = costs.iter().copied().max().unwrap_or(0).max(1);
    if mode == DebugMode::Cost {
        // The library coloured against its default scale; recolour against this image's.
        for (px, &c) in out.iter_mut().zip(&costs) {
            *px = heat(c, cost_max);
        }
    }
    DebugReport { cost_max, ..report }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glint::desc::parse_str;

    fn setup() -> (Scene, Camera, RenderDesc, rayon::ThreadPool) {
        let desc = parse_str(glint::DEFAULT_SCENE, "default.toml".as_ref()).unwrap();
        let scene = Scene::build(&desc).unwrap();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        (scene, Camera::new(&desc.camera, 32, 32), desc.render, pool)
    }

    #[test]
    fn tab_visits_every_mode_once() {
        let mut m = Mode::Shaded;
        let mut names = Vec::new();
        for _ in 0..5 {
            names.push(m.name());
            m = m.next();
        }
        assert_eq!(m, Mode::Shaded);
        assert_eq!(names, ["shaded", "normals", "depth", "NaN check", "cost"]);
    }

    #[test]
    fn the_images_are_the_library_debug_views_pixel_by_pixel() {
        let (scene, camera, settings, pool) = setup();
        let mut out = vec![Rgb::ZERO; 32 * 32];
        let r = render(&scene, &camera, &settings, DebugMode::Normals, &pool, &mut out);
        assert_eq!((r.rays, r.non_finite), (1024, 0));
        let d = Debug::new(&scene, &camera, DebugMode::Normals, &Whitted);
        for (x, y) in [(0, 0), (16, 31), (20, 12)] {
            let ray = camera.ray(x as f32 + 0.5, y as f32 + 0.5, Default::default());
            let mut rng = SampleStream::new(0, (x, y), 0);
            let want = d.sample(&scene, &camera, &settings, &ray, &mut rng).colour;
            assert_eq!(out[(y * 32 + x) as usize], want);
        }
        let r = render(&scene, &camera, &settings, DebugMode::NanCheck, &pool, &mut out);
        assert!(r.rays > 1024, "shadow rays too: {}", r.rays);
        assert_eq!(r.non_finite, 0);
    }

    #[test]
    fn the_cost_map_is_scaled_to_its_most_expensive_pixel() {
        // The default scene's four spheres are one packet, which is tested without the
        // leaf's box (a flat map: 5 tests at every pixel); a fifth sphere, high and far
        // behind them, makes two packets behind the box.
        let text = format!(
            "{}\n[[objects]]\ntype = \"sphere\"\ncenter = [0, 3, -8]\nradius = 0.5\n\
             material = \"red\"\n",
            glint::DEFAULT_SCENE
        );
        let desc = parse_str(&text, "default.toml".as_ref()).unwrap();
        let scene = Scene::build(&desc).unwrap();
        let (_, camera, settings, pool) = setup();
        let mut out = vec![Rgb::ZERO; 32 * 32];
        let r = render(&scene, &camera, &settings, DebugMode::Cost, &pool, &mut out);
        // Its tree is one leaf: a camera ray that enters the leaf's box tests the plane,
        // visits the leaf and tests the five spheres (two packets), 1 + 1 + 5 = 7, the top
        // of the scale; one that misses the box tests only the plane, 1 of 7.
        assert_eq!(scene.aggregate().nodes(), 1);
        assert_eq!(scene.primitives.len(), 6);
        assert_eq!(r.cost_max, 7);
        let top = out.iter().filter(|&&p| p == Rgb::ONE).count();
        let low = out.iter().filter(|&&p| p == heat(1, 7)).count();
        assert!(top > 0 && low > 0 && top + low == out.len(), "{top} + {low}");
        // The default scene itself: the plane and the packet at every pixel.
        let (scene, ..) = setup();
        let r = render(&scene, &camera, &settings, DebugMode::Cost, &pool, &mut out);
        assert_eq!(r.cost_max, 5);
        assert!(out.iter().all(|&p| p == Rgb::ONE));
    }
}
