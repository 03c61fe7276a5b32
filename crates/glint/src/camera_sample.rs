//! Camera-ray setup: the ray sample `s` of pixel `(x, y)` is made of, and the random
//! stream its integrator goes on drawing from. `glint render` and the viewer's inspector
//! must cast the same ray for the same sample, so both take it from here.

use crate::camera::Camera;
use crate::math::Ray;
use crate::sampling::SampleStream;
use glam::Vec2;

/// Sample `s` of one pixel: its camera ray and what it needs next.
#[derive(Clone, Debug)]
pub struct CameraSample {
    /// The camera ray, unit direction.
    pub ray: Ray,
    /// The image position the ray goes through, in pixels (the pixel plus its jitter).
    pub film: Vec2,
    /// The sample's stream after the pixel jitter and the lens point were drawn: the
    /// integrator's first dimension comes next.
    pub rng: SampleStream,
}

/// The camera ray of sample `s` of pixel `(px, py)` under `seed`: jittered within the
/// pixel by the stream's pixel offset and, on a thin lens, through the lens point drawn
/// next. A pinhole draws no lens point, so its integrator starts one dimension earlier.
#[inline]
pub fn camera_sample(camera: &Camera, seed: u64, px: u32, py: u32, s: u32) -> CameraSample {
    let mut rng = SampleStream::new(seed, (px, py), s);
    let offset = rng.pixel_offset();
    let lens = if camera.aperture > 0.0 { rng.next2() } else { Vec2::ZERO };
    let film = Vec2::new(px as f32 + offset.x, py as f32 + offset.y);
    CameraSample { ray: camera.ray(film.x, film.y, lens), film, rng }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrator::{Counters, Integrator, PathTracer, Whitted};
    use crate::render::{TileStats, sample};

    /// `render::sample` casts the ray of `camera_sample` and traces it with the stream
    /// that follows: its radiance is bit for bit that of tracing the setup given here.
    fn agrees(text: &str) {
        let mut desc = crate::desc::parse_str(text, "t.toml".as_ref()).unwrap();
        desc.render.width = 24;
        desc.render.height = 16;
        for kind in [crate::desc::IntegratorKind::Whitted, crate::desc::IntegratorKind::Path] {
            desc.render.integrator = kind;
            let scene = crate::Scene::build(&desc).unwrap();
            let (camera, settings) = (Camera::of(&desc), &desc.render);
            for (x, y, s) in [(0, 0, 0), (5, 9, 0), (23, 15, 3), (12, 8, 17)] {
                let want = sample(&scene, &camera, settings, x, y, s, &mut TileStats::default());
                let mut cs = camera_sample(&camera, settings.seed, x, y, s);
                let mut c = Counters::default();
                let got = match kind {
                    crate::desc::IntegratorKind::Whitted => {
                        Whitted.radiance(&scene, &camera, settings, &cs.ray, &mut cs.rng, &mut c)
                    }
                    crate::desc::IntegratorKind::Path => {
                        PathTracer.radiance(&scene, &camera, settings, &cs.ray, &mut cs.rng, &mut c)
                    }
                };
                assert_eq!(got, want, "{kind:?} pixel ({x}, {y}) sample {s}");
                // The jitter keeps the ray inside its pixel.
                assert!(cs.film.x >= x as f32 && cs.film.x < x as f32 + 1.0);
                assert!(cs.film.y >= y as f32 && cs.film.y < y as f32 + 1.0);
            }
        }
    }

    #[test]
    fn the_render_casts_this_ray_through_a_pinhole_and_a_thin_lens() {
        agrees(crate::DEFAULT_SCENE);
        let lens = crate::DEFAULT_SCENE.replacen("[camera]", "[camera]\naperture = 0.2", 1);
        assert!(lens.contains("aperture = 0.2"));
        agrees(&lens);
    }
}
