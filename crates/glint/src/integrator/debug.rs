//! Debug views of a scene, one camera ray per pixel: the surface normal, the distance to
//! the first hit, a NaN check of the shaded image, and the traversal cost of the camera
//! ray as a heat map. `glint view`'s Tab modes are drawn with it; as an [`Integrator`] it
//! also plugs into a renderer.
//!
//! # Cost
//!
//! The cost of a ray is what its closest-hit query did: node visits of the scene's tree
//! and primitive tests (each plane, each sphere of a packet, each other shape), a mesh
//! counting the nodes of its own tree and its triangle tests. The [`CostCounter`] runs
//! the scene's own query, [`Scene::intersect_observed`], which is [`Scene::intersect`]
//! reporting to a [`TraversalStats`]; with `()` as its observer the counting compiles
//! away, so the fast path is the one counted.

use crate::accel::TraversalStats;
use crate::camera::Camera;
use crate::desc::RenderDesc;
use crate::integrator::{Counters, Integrator};
use crate::math::{Ray, Rgb, Vec3};
use crate::sampling::SampleStream;
use crate::scene::{Leaving, PrimHit, Scene};
use std::sync::OnceLock;

/// What a debug view shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DebugMode {
    /// The geometric normal at the first hit, facing the camera, shown as
    /// `n * 0.5 + 0.5`; black where the ray leaves the scene.
    Normals,
    /// Distance to the first hit, near bright and far dark: `(1 / (1 + t / scale))^2`.
    Depth,
    /// The shaded image (the shading integrator's radiance) with every non-finite pixel
    /// in [`NAN_COLOUR`].
    NanCheck,
    /// The camera ray's traversal cost as a heat map, see [`heat`].
    Cost,
}

/// The magenta a non-finite pixel shows in the NaN check (linear, so it encodes to
/// 255, 0, 255).
pub const NAN_COLOUR: Rgb = Rgb::new(1.0, 0.0, 1.0);

/// What one camera ray's closest-hit query cost.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraversalCost {
    /// Intersection tests of shapes; a mesh adds one per triangle it tests, not one for
    /// itself.
    pub prims: u32,
    /// BVH nodes visited: the scene's tree, then each mesh's.
    pub nodes: u32,
}

impl TraversalCost {
    /// What the heat map shows: node visits plus primitive tests.
    pub fn total(&self) -> u32 {
        self.prims + self.nodes
    }
}

/// One debug pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DebugSample {
    /// Linear colour for the film: the displayed image is its sRGB encoding.
    pub colour: Rgb,
    /// Rays cast.
    pub rays: u64,
    /// The NaN check found the radiance not finite (the colour is then [`NAN_COLOUR`]).
    pub non_finite: bool,
    /// The camera ray's cost ([`DebugMode::Cost`] only; zero otherwise).
    pub cost: TraversalCost,
}

/// The counting closest-hit query of [`DebugMode::Cost`]: the scene's own query,
/// [`Scene::intersect_observed`], counting into a [`TraversalStats`].
#[derive(Clone, Copy, Debug, Default)]
pub struct CostCounter;

impl CostCounter {
    /// The counter for `scene` (it keeps nothing of it: the scene's aggregate counts).
    pub fn new(_scene: &Scene) -> CostCounter {
        CostCounter
    }

    /// The closest hit of a camera ray (one that leaves no surface) with `0 < t`, and what
    /// finding it cost.
    pub fn intersect(&self, scene: &Scene, ray: &Ray) -> (Option<PrimHit>, TraversalCost) {
        let mut stats = TraversalStats::default();
        let hit = scene.intersect_observed(ray, f32::INFINITY, Leaving::NOTHING, &mut stats);
        let clamp = |n: u64| u32::try_from(n).unwrap_or(u32::MAX);
        (hit, TraversalCost { prims: clamp(stats.prims), nodes: clamp(stats.nodes) })
    }
}

/// A debug integrator: [`DebugMode`] with what it needs to colour a pixel.
pub struct Debug<'a> {
    pub mode: DebugMode,
    /// The integrator whose radiance the NaN check tests.
    pub shade: &'a dyn Integrator,
    /// The distance that [`DebugMode::Depth`] shows at a quarter brightness; see
    /// [`depth_scale`].
    pub depth_scale: f32,
    /// The cost that [`DebugMode::Cost`] shows as the top of the heat map.
    pub cost_scale: u32,
    /// Built on the first [`DebugMode::Cost`] pixel, for the scene of that pixel: a
    /// `Debug` serves one scene.
    counter: OnceLock<CostCounter>,
}

impl<'a> Debug<'a> {
    /// A debug view of `scene` through `camera`, the NaN check shading with `shade`;
    /// the cost scale starts at 64 tests.
    pub fn new(scene: &Scene, camera: &Camera, mode: DebugMode, shade: &'a dyn Integrator) -> Self {
        let counter = OnceLock::new();
        if mode == DebugMode::Cost {
            let _ = counter.set(CostCounter::new(scene));
        }
        let depth_scale = depth_scale(scene, camera);
        Debug { mode, shade, depth_scale, cost_scale: 64, counter }
    }

    /// The pixel a camera ray of `camera` shows; `rng` is the sample's stream (the NaN
    /// check's shading draws from it, with `settings`).
    pub fn sample(
        &self,
        scene: &Scene,
        camera: &Camera,
        settings: &RenderDesc,
        ray: &Ray,
        rng: &mut SampleStream,
    ) -> DebugSample {
        let mut out =
            DebugSample { colour: Rgb::ZERO, rays: 1, non_finite: false, cost: Default::default() };
        match self.mode {
            DebugMode::NanCheck => {
                let mut counters = Counters::default();
                let l = self.shade.radiance(scene, camera, settings, ray, rng, &mut counters);
                out.rays = counters.rays;
                out.non_finite = !l.is_finite();
                out.colour = if out.non_finite { NAN_COLOUR } else { l };
            }
            DebugMode::Cost => {
                let counter = self.counter.get_or_init(|| CostCounter::new(scene));
                let (_, cost) = counter.intersect(scene, ray);
                out.cost = cost;
                out.colour = heat(cost.total(), self.cost_scale);
            }
            DebugMode::Normals | DebugMode::Depth => {
                let Some(hit) = scene.intersect(ray, f32::INFINITY, Leaving::NOTHING) else {
                    return out;
                };
                out.colour = if self.mode == DebugMode::Normals {
                    let n = scene.interaction(ray, hit).surface.ng;
                    // The side facing the camera, as shading sees it.
                    let n = if n.dot(ray.d) > 0.0 { -n } else { n };
                    let c = n * 0.5 + Vec3::splat(0.5);
                    // The film is sRGB-encoded on display: undo it so the colour reads as
                    // the plain `n * 0.5 + 0.5`.
                    c.powf(2.2)
                } else {
                    let v = 1.0 / (1.0 + hit.hit.t / self.depth_scale);
                    Rgb::splat(v * v)
                };
            }
        }
        out
    }
}

impl Integrator for Debug<'_> {
    fn radiance(
        &self,
        scene: &Scene,
        camera: &Camera,
        settings: &RenderDesc,
        ray: &Ray,
        rng: &mut SampleStream,
        counters: &mut Counters,
    ) -> Rgb {
        let s = self.sample(scene, camera, settings, ray, rng);
        counters.rays += s.rays;
        s.colour
    }
}

/// A scale for [`DebugMode::Depth`]: the distance the camera sees at the image centre,
/// or 10 where that ray hits nothing, so the centre shows at a quarter brightness.
pub fn depth_scale(scene: &Scene, camera: &Camera) -> f32 {
    let centre =
        camera.ray(camera.width as f32 * 0.5, camera.height as f32 * 0.5, Default::default());
    scene.intersect(&centre, f32::INFINITY, Leaving::NOTHING).map_or(10.0, |h| h.hit.t).max(1e-6)
}

/// The heat map's colours as displayed (8-bit sRGB), from cold to hot at even steps:
/// black, blue, red, yellow, white. Each step brightens, so the map reads in grey too.
const HEAT: [[u8; 3]; 5] =
    [[0, 0, 0], [26, 51, 217], [230, 38, 26], [255, 217, 26], [255, 255, 255]];

/// The heat map at `t` in [0, 1] (clamped) as a displayed sRGB colour, 0 to 1 per
/// channel: what an overlay draws for the scale.
pub fn heat_srgb(t: f32) -> [f32; 3] {
    let x = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) * (HEAT.len() - 1) as f32 };
    let i = (x as usize).min(HEAT.len() - 2);
    let f = x - i as f32;
    std::array::from_fn(|c| {
        let (a, b) = (f32::from(HEAT[i][c]), f32::from(HEAT[i + 1][c]));
        (a + (b - a) * f) / 255.0
    })
}

/// The linear film colour of a cost of `value` on a scale whose top is `max` (values
/// above it show as the top): [`heat_srgb`]`(value / max)` decoded from sRGB, so that the
/// film's sRGB encoding displays the map's colour.
pub fn heat(value: u32, max: u32) -> Rgb {
    let d = heat_srgb(value as f32 / max.max(1) as f32);
    let decode = |c: f32| {
        if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
    };
    Rgb::new(decode(d[0]), decode(d[1]), decode(d[2]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scene;
    use crate::desc::parse_str;
    use crate::geometry::Shape;
    use crate::ids::PrimId;
    use crate::integrator::Whitted;
    use crate::output::srgb_encode;

    fn scene(text: &str) -> Scene {
        Scene::build(&parse_str(text, "t.toml".as_ref()).unwrap()).unwrap()
    }

    fn default_scene() -> (Scene, Camera) {
        let mut desc = parse_str(crate::DEFAULT_SCENE, "default.toml".as_ref()).unwrap();
        desc.render.width = 32;
        desc.render.height = 32;
        let scene = Scene::build(&desc).unwrap();
        let camera = Camera::new(&desc.camera, 32, 32);
        (scene, camera)
    }

    fn pixel(d: &Debug, scene: &Scene, camera: &Camera, x: u32, y: u32) -> DebugSample {
        let ray = camera.ray(x as f32 + 0.5, y as f32 + 0.5, Default::default());
        d.sample(scene, camera, &RenderDesc::default(), &ray, &mut SampleStream::new(7, (x, y), 0))
    }

    #[test]
    fn normals_face_the_camera_and_depth_falls_off_with_distance() {
        let (scene, camera) = default_scene();
        let d = Debug::new(&scene, &camera, DebugMode::Normals, &Whitted);
        // The bottom row sees the floor, whose normal is +y: displayed as (0.5, 1, 0.5).
        let floor = pixel(&d, &scene, &camera, 16, 31);
        let shown = floor.colour.to_array().map(srgb_encode);
        let expect = [0.5f32, 1.0, 0.5].map(|c| srgb_encode(c.powf(2.2)));
        assert_eq!(shown, expect);
        assert!((shown[0] as i32 - 128).abs() <= 2 && shown[1] == 255, "{shown:?}");
        // The top row sees the sky: black.
        assert_eq!(pixel(&d, &scene, &camera, 16, 0).colour, Rgb::ZERO);

        let d = Debug { mode: DebugMode::Depth, ..d };
        let near = pixel(&d, &scene, &camera, 16, 31).colour.x;
        let far = pixel(&d, &scene, &camera, 16, 17).colour.x;
        assert!(near > far, "the near floor is brighter: {near} vs {far}");
        // At the centre the value is (1 / (1 + 1))^2 by the choice of scale.
        let centre = camera.ray(16.0, 16.0, Default::default());
        let mut rng = SampleStream::new(7, (16, 16), 0);
        let c = d.sample(&scene, &camera, &RenderDesc::default(), &centre, &mut rng).colour.x;
        assert!((c - 0.25).abs() < 1e-5, "{c}");
    }

    /// Radiance that is NaN left of x = 0 and one elsewhere.
    struct HalfNan;
    impl Integrator for HalfNan {
        fn radiance(
            &self,
            _: &Scene,
            _: &Camera,
            _: &RenderDesc,
            ray: &Ray,
            _: &mut SampleStream,
            c: &mut Counters,
        ) -> Rgb {
            c.rays += 3;
            if ray.d.x < 0.0 { Rgb::splat(f32::NAN) } else { Rgb::ONE }
        }
    }

    #[test]
    fn the_nan_check_marks_exactly_the_non_finite_pixels() {
        let (scene, camera) = default_scene();
        let d = Debug::new(&scene, &camera, DebugMode::NanCheck, &HalfNan);
        let left = pixel(&d, &scene, &camera, 3, 10);
        let right = pixel(&d, &scene, &camera, 28, 10);
        assert_eq!((left.colour, left.non_finite, left.rays), (NAN_COLOUR, true, 3));
        assert_eq!((right.colour, right.non_finite), (Rgb::ONE, false));
        // With Whitted on the default scene nothing is non-finite, and the colour is
        // Whitted's own radiance.
        let d = Debug::new(&scene, &camera, DebugMode::NanCheck, &Whitted);
        let s = pixel(&d, &scene, &camera, 16, 20);
        let ray = camera.ray(16.5, 20.5, Default::default());
        let mut counters = Counters::default();
        let mut rng = SampleStream::new(7, (16, 20), 0);
        let settings = RenderDesc::default();
        let l = Whitted.radiance(&scene, &camera, &settings, &ray, &mut rng, &mut counters);
        assert_eq!((s.colour, s.rays, s.non_finite), (l, counters.rays, false));
    }

    const SPHERES: &str = r#"
        [camera]
        position = [0, 0, 5]
        look_at = [0, 0, 0]
        [[materials]]
        name = "m"
        type = "diffuse"
        albedo = [0.5, 0.5, 0.5]
        "#;

    fn spheres(n: usize) -> String {
        let mut s = SPHERES.to_owned();
        for i in 0..n {
            s += &format!(
                "[[objects]]\ntype = \"sphere\"\ncenter = [{}, 0, -{}]\nradius = 0.4\nmaterial = \"m\"\n",
                i as f32 * 1.0 - 2.0,
                i
            );
        }
        s
    }

    #[test]
    fn a_small_scene_is_one_leaf_and_every_primitive_is_tested_once() {
        // Five spheres: at most LEAF_ITEMS, so the tree is one leaf. The ray enters its
        // box: one node visit (the leaf), then both packets, 4 + 1 spheres.
        let scene = scene(&spheres(5));
        assert_eq!(scene.aggregate().nodes(), 1);
        let counter = CostCounter::new(&scene);
        let ray = Ray::new(Vec3::new(-2.0, 0.0, 5.0), Vec3::NEG_Z);
        let (hit, cost) = counter.intersect(&scene, &ray);
        assert_eq!(cost, TraversalCost { prims: 5, nodes: 1 });
        assert_eq!(hit.map(|h| h.prim), Some(PrimId(0)));
        assert!((hit.unwrap().hit.t - 4.6).abs() < 1e-5);
        // Above every sphere (they reach y = 0.4): the leaf's box is missed, nothing is
        // tested.
        let (hit, cost) =
            counter.intersect(&scene, &Ray::new(Vec3::new(0.0, 1.0, 5.0), Vec3::NEG_Z));
        assert!(hit.is_none());
        assert_eq!(cost, TraversalCost::default());
    }

    #[test]
    fn with_a_bvh_a_ray_that_misses_every_box_tests_nothing_and_hits_agree() {
        let scene = scene(&spheres(40));
        assert!(scene.aggregate().nodes() > 1);
        let counter = CostCounter::new(&scene);
        // Straight up, above every sphere: no box is entered.
        let up = Ray::new(Vec3::new(0.0, 1.0, 0.0), Vec3::Y);
        let (hit, cost) = counter.intersect(&scene, &up);
        assert!(hit.is_none());
        assert_eq!(cost, TraversalCost::default());
        // Random rays toward the row of spheres: the same hit as the scene's own query,
        // found with fewer tests than the 40 of a plain loop.
        let mut rng = crate::test_rng::Rng(3);
        let mut range = |a: f32, b: f32| a + (b - a) * rng.next();
        let mut some_hit = 0;
        for _ in 0..500 {
            let o = Vec3::new(range(-3.0, 40.0), range(-0.5, 0.5), 5.0);
            let d = Vec3::new(range(-0.2, 0.2), range(-0.1, 0.1), -1.0).normalize();
            let ray = Ray::new(o, d);
            let (hit, cost) = counter.intersect(&scene, &ray);
            let want = scene.intersect(&ray, f32::INFINITY, Leaving::NOTHING);
            assert_eq!(hit.map(|h| (h.prim, h.hit)), want.map(|h| (h.prim, h.hit)), "{ray:?}");
            assert!(cost.prims < 40, "{cost:?}");
            some_hit += usize::from(hit.is_some());
        }
        assert!(some_hit > 20, "{some_hit}");
    }

    #[test]
    fn a_mesh_counts_its_triangle_tests() {
        // One mesh primitive of two triangles: a single BVH leaf, so a ray that enters
        // its box tests both, and one that misses the box tests none.
        let text = format!(
            "{SPHERES}[[objects]]\ntype = \"triangle\"\nvertices = [[-1, -1, 0], [1, -1, 0], [0, 1, 0]]\nmaterial = \"m\"\n"
        );
        let scene_tri = scene(&text);
        let tri = Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z);
        let (hit, cost) = CostCounter::new(&scene_tri).intersect(&scene_tri, &tri);
        assert_eq!((hit.map(|h| h.prim), cost.prims), (Some(PrimId(0)), 1));

        let mesh = crate::geometry::Mesh::from_triangles(&[
            [Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 0.0)],
            [Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 0.0), Vec3::new(-1.0, 1.0, 0.0)],
        ]);
        // The scene's aggregate is made from the primitives, so the mesh scene is built
        // anew from the same tables with the triangle replaced.
        let mut primitives = scene_tri.primitives.clone();
        primitives[0].shape = Shape::Mesh(std::sync::Arc::new(mesh));
        let scene_mesh = Scene::new(
            primitives,
            scene_tri.materials.clone(),
            scene_tri.textures.clone(),
            scene_tri.lights.clone(),
        );
        let counter = CostCounter::new(&scene_mesh);
        let (hit, cost) = counter.intersect(&scene_mesh, &tri);
        // The scene's tree is one leaf (one node visit) holding the mesh; the mesh's tree
        // is its root holding one leaf of both triangles: one node whose child boxes are
        // tested, then both triangles. 1 + 1 nodes, 2 triangles.
        assert_eq!(hit.map(|h| h.prim), Some(PrimId(0)));
        assert_eq!(cost, TraversalCost { prims: 2, nodes: 2 });
        let want = scene_mesh.intersect(&tri, f32::INFINITY, Leaving::NOTHING);
        assert_eq!(hit.map(|h| (h.prim, h.hit)), want.map(|h| (h.prim, h.hit)));
        let miss = Ray::new(Vec3::new(3.0, 0.0, 5.0), Vec3::NEG_Z);
        let (hit, cost) = counter.intersect(&scene_mesh, &miss);
        assert!(hit.is_none());
        // The scene's leaf box is the mesh's box, which the ray misses: no node visited,
        // no triangle tested.
        assert_eq!(cost, TraversalCost { prims: 0, nodes: 0 });
    }

    #[test]
    fn the_heat_map_runs_from_black_to_white_and_brightens() {
        assert_eq!(heat(0, 10), Rgb::ZERO);
        assert_eq!(heat(10, 10), Rgb::ONE);
        assert_eq!(heat(25, 10), Rgb::ONE, "above the scale: the top");
        // Half way is the middle stop, red, displayed as (230, 38, 26).
        let shown = heat(5, 10).to_array().map(srgb_encode);
        assert_eq!(shown, [230, 38, 26]);
        let luma = |c: [f32; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        let mut last = -1.0;
        for i in 0..=100 {
            let l = luma(heat_srgb(i as f32 / 100.0));
            assert!(l >= last - 0.02, "step {i}: {l} after {last}");
            last = last.max(l);
        }
        // The cost mode colours by that map.
        let scene = scene(&spheres(5));
        let camera = Camera::new(&scene_camera(), 16, 16);
        let mut d = Debug::new(&scene, &camera, DebugMode::Cost, &Whitted);
        d.cost_scale = 10;
        let s = pixel(&d, &scene, &camera, 8, 8);
        // The five spheres are one leaf: its visit and the five sphere tests, 1 + 5.
        assert_eq!(s.cost, TraversalCost { prims: 5, nodes: 1 });
        assert_eq!(s.colour, heat(6, 10));
    }

    fn scene_camera() -> crate::desc::CameraDesc {
        parse_str(SPHERES, "t.toml".as_ref()).unwrap().camera
    }
}
