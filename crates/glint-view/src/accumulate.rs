//! Accumulation: the 3D view's sum of sample passes at its current resolution, how a pass
//! is rendered, and how the sum becomes the left half of the picture.

use glint::camera::Camera;
use glint::desc::RenderDesc;
use glint::film_srgb;
use glint::math::Rgb;
use glint::render::{RenderStats, Renderer};
use glint::scene::Scene;

/// The sum of the sample passes of the 3D view, `res * res`, row-major.
#[derive(Clone, Debug, Default)]
pub struct Accumulation {
    sum: Vec<Rgb>,
    res: u32,
    samples: u32,
}

impl Accumulation {
    /// Starts over, empty, at `res * res`.
    pub fn restart(&mut self, res: u32) {
        self.res = res;
        self.sum.clear();
        self.sum.resize(res as usize * res as usize, Rgb::ZERO);
        self.samples = 0;
    }

    /// The side of the image.
    pub fn resolution(&self) -> u32 {
        self.res
    }

    /// The sum of the passes, row-major.
    pub fn sum(&self) -> &[Rgb] {
        &self.sum
    }

    /// Passes summed so far.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// Adds sample pass number [`Accumulation::samples`] of `scene` seen through `camera`
    /// (of this resolution) with `settings`. After n passes the mean is bit for bit the
    /// image `glint render` makes with n samples.
    pub fn add_pass(
        &mut self,
        renderer: &Renderer,
        scene: &Scene,
        camera: &Camera,
        settings: &RenderDesc,
    ) -> RenderStats {
        let stats = renderer.add_sample_pass(scene, camera, settings, self.samples, &mut self.sum);
        self.samples += 1;
        stats
    }

    /// Replaces the sum with one finished image of this resolution (a debug view), as one
    /// sample. The closure fills the zeroed buffer.
    pub fn set_image<R>(&mut self, fill: impl FnOnce(&mut [Rgb]) -> R) -> R {
        self.sum.fill(Rgb::ZERO);
        let r = fill(&mut self.sum);
        self.samples = 1;
        r
    }

    /// Writes the mean, times `scale` (2^exposure) and sRGB-encoded through the
    /// library's film-to-sRGB step, into the `panel * panel` square at the top-left of
    /// `pixels` (`0x00RRGGBB`, rows of `stride`), each image pixel repeated to fill it.
    /// Black before the first pass.
    pub fn compose(&self, pixels: &mut [u32], stride: usize, panel: usize, scale: f32) {
        let res = self.res as usize;
        for y in 0..panel {
            let row = &mut pixels[y * stride..y * stride + panel];
            if self.samples == 0 || res == 0 || self.sum.len() != res * res {
                row.fill(0);
                continue;
            }
            let src = &self.sum[(y * res / panel) * res..][..res];
            for (x, out) in row.iter_mut().enumerate() {
                let [r, g, b] = film_srgb::pixel(src[x * res / panel], self.samples, scale);
                *out = u32::from(r) << 16 | u32::from(g) << 8 | u32::from(b);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glint::desc::parse_str;
    use glint::output::srgb_encode;

    fn setup(res: u32) -> (Scene, Camera, RenderDesc, Renderer) {
        let desc = parse_str(glint::DEFAULT_SCENE, "default.toml".as_ref()).unwrap();
        let scene = Scene::build(&desc).unwrap();
        (scene, Camera::new(&desc.camera, res, res), desc.render, Renderer::new(Some(2)).unwrap())
    }

    #[test]
    fn passes_add_up_to_the_rendered_image_and_compose_shows_its_mean() {
        let (scene, camera, settings, renderer) = setup(16);
        let mut acc = Accumulation::default();
        acc.restart(16);
        let mut pixels = vec![7u32; 32 * 20];
        acc.compose(&mut pixels, 32, 16, 1.0);
        assert!(pixels[..16].iter().all(|&p| p == 0), "black before the first pass");
        for _ in 0..3 {
            acc.add_pass(&renderer, &scene, &camera, &settings);
        }
        assert_eq!((acc.samples(), acc.resolution()), (3, 16));
        // Independently: the library's render at 16x16 with 3 samples, encoded per channel
        // with the exact curve.
        let mut desc = parse_str(glint::DEFAULT_SCENE, "default.toml".as_ref()).unwrap();
        desc.render.width = 16;
        desc.render.height = 16;
        desc.render.samples = 3;
        let scene = Scene::build(&desc).unwrap();
        let (film, _) = renderer.render(&scene, &glint::Camera::of(&desc), &desc.render, None);
        let scale = 2.0;
        acc.compose(&mut pixels, 32, 16, scale);
        for y in 0..16 {
            for x in 0..16 {
                let p = film.pixel(x, y) * scale;
                let want = u32::from(srgb_encode(p.x)) << 16
                    | u32::from(srgb_encode(p.y)) << 8
                    | u32::from(srgb_encode(p.z));
                assert_eq!(pixels[y as usize * 32 + x as usize], want, "({x}, {y})");
            }
        }
        assert!(pixels[16..32].iter().all(|&p| p == 7), "right of the panel: untouched");
        acc.restart(8);
        assert_eq!((acc.samples(), acc.resolution()), (0, 8));
    }

    #[test]
    fn a_low_resolution_fills_the_panel_with_repeated_pixels() {
        let mut acc = Accumulation::default();
        acc.restart(2);
        let colours = [Rgb::new(1.0, 0.0, 0.0), Rgb::ZERO, Rgb::ONE, Rgb::new(0.0, 0.0, 1.0)];
        acc.set_image(|sum| sum.copy_from_slice(&colours));
        assert_eq!(acc.samples(), 1);
        let mut pixels = vec![0u32; 4 * 4];
        acc.compose(&mut pixels, 4, 4, 1.0);
        let (r, k, w, b) = (0xff0000, 0, 0xffffff, 0x0000ff);
        assert_eq!(pixels, [r, r, k, k, r, r, k, k, w, w, b, b, w, w, b, b]);
    }
}
