//! The ray trees the 2D view draws and the inspector lists, traced with the library's
//! logging integrators (whichever the settings name) so they are the rays the image
//! is made of.

use glam::Vec2;
use glint::build::SceneNames;
use glint::camera::Camera;
use glint::camera_sample::camera_sample;
use glint::desc::RenderDesc;
use glint::ids::{MaterialId, PrimId};
use glint::math::Rgb;
use glint::ray_log::{RayKind, RayLog, RaySegment};
use glint::sampling::SampleStream;
use glint::scene::Scene;

/// One pixel's ray tree.
#[derive(Clone, Debug, PartialEq)]
pub struct PixelTree {
    /// The image position the camera ray went through, in pixels of `camera`.
    pub x: f32,
    pub y: f32,
    /// The radiance the tree adds up to.
    pub radiance: Rgb,
    pub log: RayLog,
}

/// The trees of every `every`-th pixel of the image's middle row (columns 0, N, 2N, ...
/// through their centres). The row is the image's centre line `y = height / 2`, so
/// with a level camera every ray lies in the slice plane of the 2D view.
pub fn middle_row(
    scene: &Scene,
    camera: &Camera,
    settings: &RenderDesc,
    every: u32,
) -> Vec<PixelTree> {
    let every = every.max(1);
    let y = camera.height as f32 * 0.5;
    (0..camera.width)
        .step_by(every as usize)
        .map(|px| {
            let x = px as f32 + 0.5;
            // The lens centre: the ray from the camera position itself.
            let ray = camera.ray(x, y, Vec2::splat(0.5));
            let mut log = RayLog::default();
            let mut rng = SampleStream::new(settings.seed, (px, y as u32), 0);
            let radiance = glint::integrator::radiance_observed(
                scene, camera, settings, &ray, &mut rng, &mut log,
            );
            PixelTree { x, y, radiance, log }
        })
        .collect()
}

/// The tree of sample 0 of pixel `(px, py)` of `camera` under `settings.seed`: the ray
/// the library's renderer casts for that sample (its jitter and, on a thin lens, its lens
/// point), so the first ray the image shows there.
pub fn pick(scene: &Scene, camera: &Camera, settings: &RenderDesc, px: u32, py: u32) -> PixelTree {
    let sample = camera_sample(camera, settings.seed, px, py, 0);
    let mut log = RayLog::default();
    // The settings' integrator, on the random numbers this sample uses.
    let mut rng = sample.rng;
    let radiance = glint::integrator::radiance_observed(
        scene,
        camera,
        settings,
        &sample.ray,
        &mut rng,
        &mut log,
    );
    PixelTree { x: sample.film.x, y: sample.film.y, radiance, log }
}

/// A word for what a segment was cast for.
pub fn kind_name(kind: RayKind) -> &'static str {
    match kind {
        RayKind::Camera => "camera",
        RayKind::Shadow => "shadow",
        RayKind::Reflected => "reflected",
        RayKind::Refracted => "refracted",
    }
}

/// The text listing of a tree: two lines per ray, each at most 64 characters (the width
/// of the 3D view in 8-pixel glyphs). `names` names primitives, `materials` materials.
pub fn listing(tree: &PixelTree, names: &SceneNames, materials: &[String]) -> Vec<String> {
    let v = |p: glint::math::Vec3| format!("({:.2},{:.2},{:.2})", p.x, p.y, p.z);
    let label = |i: PrimId| names.prim(i).to_owned();
    let material = |i: MaterialId| materials.get(i.index()).map_or("?", String::as_str).to_owned();
    let mut lines = vec![format!(
        "pixel ({:.1}, {:.1}): {} rays, radiance ({:.3},{:.3},{:.3})",
        tree.x,
        tree.y,
        tree.log.segments.len(),
        tree.radiance.x,
        tree.radiance.y,
        tree.radiance.z
    )];
    for (i, s) in tree.log.segments.iter().enumerate() {
        let RaySegment { kind, parent, origin, dir, t, hit, light } = s;
        let from = parent.map_or(String::new(), |p| format!("<#{p}"));
        let t = if t.is_finite() { format!("{t:.3}") } else { "inf".into() };
        lines.push(format!("#{i} {}{from} o{} d{} t {t}", kind_name(*kind), v(*origin), v(*dir)));
        let what = match (kind, hit) {
            (RayKind::Shadow, None) => format!("reached light {}: lit", light.unwrap_or(0)),
            (RayKind::Shadow, Some(h)) => format!(
                "to light {}: blocked by {} {}",
                light.unwrap_or(0),
                label(h.prim),
                material(h.material)
            ),
            (_, None) => "missed everything: background".into(),
            (_, Some(h)) => {
                format!("hit {} {} n{}", label(h.prim), material(h.material), v(h.n))
            }
        };
        lines.push(format!("   {what}"));
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;
    use glint::desc::parse_str;

    fn default_scene() -> (Scene, Camera, RenderDesc) {
        let desc = parse_str(glint::DEFAULT_SCENE, "default.toml".as_ref()).unwrap();
        (Scene::build(&desc).unwrap(), Camera::of(&desc), desc.render)
    }

    /// The pixel whose centre ray passes closest to `target`.
    fn pixel_towards(camera: &Camera, target: glint::math::Vec3) -> (u32, u32) {
        let d = target - camera.position;
        let f = d.dot(camera.forward);
        let sx = d.dot(camera.right) / f / (camera.tan_half * camera.aspect);
        let sy = d.dot(camera.up) / f / camera.tan_half;
        let px = (sx + 1.0) * 0.5 * camera.width as f32;
        let py = (1.0 - sy) * 0.5 * camera.height as f32;
        (px as u32, py as u32)
    }

    #[test]
    fn a_picked_pixel_on_the_glass_sphere_has_the_expected_segments() {
        let (scene, camera, settings) = default_scene();
        let cam = &camera;
        // The default scene's glass sphere, wherever the scene file puts it.
        let (glass, centre, radius) = scene
            .primitives
            .iter()
            .enumerate()
            .find_map(|(i, p)| match (&p.shape, &scene.materials[p.material.index()]) {
                (
                    glint::geometry::Shape::Sphere(s),
                    glint::material::Material::Dielectric { .. },
                ) => Some((PrimId(i as u32), s.center, s.radius)),
                _ => None,
            })
            .expect("the default scene has a glass sphere");
        let (px, py) = pixel_towards(cam, centre);
        let tree = pick(&scene, cam, &settings, px, py);
        let segs = &tree.log.segments;
        assert_eq!(segs[0].kind, RayKind::Camera);
        assert_eq!(segs[0].parent, None);
        let hit = segs[0].hit.expect("the camera ray hits the glass");
        assert_eq!(hit.prim, glass);
        // The hit lies on the sphere, at the distance the ray travelled.
        assert!(((hit.p - centre).length() - radius).abs() < 1e-4);
        assert!((segs[0].origin + segs[0].dir * segs[0].t - hit.p).length() < 1e-4);
        // Glass: a reflected and a refracted child of the camera ray, and the refracted
        // ray leaves the sphere through its far side (hits prim 4 again from inside).
        let children: Vec<_> = segs.iter().filter(|s| s.parent == Some(0)).collect();
        let kinds: Vec<_> = children.iter().map(|s| s.kind).collect();
        assert_eq!(kinds, [RayKind::Reflected, RayKind::Refracted]);
        assert_eq!(children[1].hit.map(|h| h.prim), Some(glass));
        // Every parent index points backwards and every direction is unit length.
        for (i, s) in segs.iter().enumerate() {
            assert!(s.parent.is_none_or(|p| p < i));
            assert!((s.dir.length() - 1.0).abs() < 1e-5);
        }
        let desc = parse_str(glint::DEFAULT_SCENE, "default.toml".as_ref()).unwrap();
        let (_, names) = glint::build::build_named(&desc).unwrap();
        let lines = listing(&tree, &names, &[]);
        assert_eq!(lines.len(), 1 + 2 * segs.len());
        let label = format!("hit objects[{glass}] (sphere)");
        assert!(lines[2].contains(&label), "{lines:?}");
        assert!(lines.iter().all(|l| l.len() <= 72), "{lines:?}");
    }

    #[test]
    fn a_picked_diffuse_pixel_has_one_shadow_ray_per_light() {
        let (scene, camera, settings) = default_scene();
        let cam = &camera;
        // objects[1], the red diffuse sphere; aim at its upper half, which both lights see.
        let (px, py) = pixel_towards(cam, glint::math::Vec3::new(-2.1, -0.1, -5.2));
        let tree = pick(&scene, cam, &settings, px, py);
        let kinds: Vec<_> = tree.log.segments.iter().map(|s| s.kind).collect();
        assert_eq!(kinds, [RayKind::Camera, RayKind::Shadow, RayKind::Shadow]);
        assert_eq!(tree.log.segments[0].hit.unwrap().prim, PrimId(1));
        let lights: Vec<_> = tree.log.segments[1..].iter().map(|s| s.light).collect();
        assert_eq!(lights, [Some(0), Some(1)]);
        // Each shadow ray that is not blocked ends at its light.
        for s in &tree.log.segments[1..] {
            if !s.blocked() {
                let glint::light::Light::Point { position, .. } = scene.lights[s.light.unwrap()]
                else {
                    panic!()
                };
                assert!((s.origin + s.dir * s.t - position).length() < 1e-3);
            }
        }
    }
}
