//! Debug overlays of the 3D view, one camera ray per pixel centre: surface normals,
//! depth, and a NaN check that marks every pixel whose Whitted radiance is not finite.

use glint::integrator::{Counters, Integrator, Whitted};
use glint::math::{Rgb, Vec3};
use glint::sampling::SampleStream;
use glint::scene::{Leaving, Scene};
use rayon::prelude::*;

/// What the 3D view shows; Tab cycles through them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mode {
    /// The ray-traced image, refined while the camera is still.
    #[default]
    Shaded,
    /// The geometric normal at the first hit, `n * 0.5 + 0.5` as colour.
    Normals,
    /// Distance to the first hit, near bright and far dark.
    Depth,
    /// The shaded image (one sample) with non-finite pixels in magenta.
    NanCheck,
}

impl Mode {
    /// The next mode in Tab order.
    pub fn next(self) -> Mode {
        match self {
            Mode::Shaded => Mode::Normals,
            Mode::Normals => Mode::Depth,
            Mode::Depth => Mode::NanCheck,
            Mode::NanCheck => Mode::Shaded,
        }
    }

    /// Its name in the overlay.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Shaded => "shaded",
            Mode::Normals => "normals",
            Mode::Depth => "depth",
            Mode::NanCheck => "NaN check",
        }
    }
}

/// The magenta a non-finite pixel shows in the NaN check (linear, so it encodes to
/// 255, 0, 255).
pub const NAN_COLOUR: Rgb = Rgb::new(1.0, 0.0, 1.0);

/// Renders `mode` (not [`Mode::Shaded`]) at the scene's own resolution into `out`
/// (row-major), on `pool`. Returns the rays cast and the pixels that were not finite.
pub fn render(scene: &Scene, mode: Mode, pool: &rayon::ThreadPool, out: &mut [Rgb]) -> (u64, u64) {
    let w = scene.settings.width as usize;
    // A scale for depth: the distance the camera sees at the image centre, or 10.
    let centre =
        scene.camera.ray(w as f32 * 0.5, scene.settings.height as f32 * 0.5, Default::default());
    let scale = scene
        .intersect(&centre, f32::INFINITY, Leaving::NOTHING)
        .map_or(10.0, |h| h.hit.t)
        .max(1e-6);
    pool.install(|| {
        out.par_chunks_mut(w.max(1))
            .enumerate()
            .map(|(y, row)| {
                let (mut rays, mut bad) = (0u64, 0u64);
                for (x, px) in row.iter_mut().enumerate() {
                    let ray = scene.camera.ray(x as f32 + 0.5, y as f32 + 0.5, Default::default());
                    *px = match mode {
                        Mode::Shaded | Mode::NanCheck => {
                            let mut rng =
                                SampleStream::new(scene.settings.seed, (x as u32, y as u32), 0);
                            let mut counters = Counters::default();
                            let l = Whitted.radiance(scene, &ray, &mut rng, &mut counters);
                            rays += counters.rays;
                            if l.is_finite() {
                                l
                            } else {
                                bad += 1;
                                NAN_COLOUR
                            }
                        }
                        Mode::Normals | Mode::Depth => {
                            rays += 1;
                            match scene.intersect(&ray, f32::INFINITY, Leaving::NOTHING) {
                                None => Rgb::ZERO,
                                Some(hit) if mode == Mode::Normals => {
                                    let n = scene.interaction(&ray, hit).surface.ng;
                                    // The side facing the camera, like shading sees it.
                                    let n = if n.dot(ray.d) > 0.0 { -n } else { n };
                                    let c = n * 0.5 + Vec3::splat(0.5);
                                    // The film is sRGB-encoded on display: undo it so
                                    // the colour reads as the plain `n * 0.5 + 0.5`.
                                    c.powf(2.2)
                                }
                                Some(hit) => {
                                    let v = 1.0 / (1.0 + hit.hit.t / scale);
                                    Rgb::splat(v * v)
                                }
                            }
                        }
                    };
                }
                (rays, bad)
            })
            .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glint::desc::parse_str;

    #[test]
    fn normals_depth_and_nan_check_on_the_default_scene() {
        let mut desc = parse_str(glint::DEFAULT_SCENE, "default.toml".as_ref()).unwrap();
        desc.render.width = 32;
        desc.render.height = 32;
        let scene = Scene::build(&desc).unwrap();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let mut out = vec![Rgb::ZERO; 32 * 32];
        let (rays, bad) = render(&scene, Mode::Normals, &pool, &mut out);
        assert_eq!((rays, bad), (1024, 0));
        // The bottom row sees the floor, whose normal is +y: green.
        let floor = out[31 * 32 + 16];
        assert!(floor.y > 0.9 && floor.x < 0.3 && floor.z < 0.3, "{floor:?}");
        // The top row sees the sky.
        assert_eq!(out[16], Rgb::ZERO);
        render(&scene, Mode::Depth, &pool, &mut out);
        assert!(out[31 * 32 + 16].x > out[17 * 32 + 16].x, "the near floor is brighter");
        let (rays, bad) = render(&scene, Mode::NanCheck, &pool, &mut out);
        assert!(rays > 1024);
        assert_eq!(bad, 0);
        assert!(out.iter().all(|p| p.is_finite()));
    }
}
