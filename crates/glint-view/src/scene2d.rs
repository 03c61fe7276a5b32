//! The 2D debug view: what to draw, as a display list in screen pixels (headless and
//! testable), and its rasterisation with tiny-skia's anti-aliased strokes.
//!
//! It shows the slice `y = camera height` from above: outlines of the primitives it cuts,
//! the camera and its screen plane, the lights, and ray trees (the middle row's every
//! N-th pixel, and the picked pixel's, drawn stronger). Rays that leave the slice are
//! projected onto it and drawn dashed.

use crate::raster::Target;
use crate::rays::PixelTree;
use crate::slice::{Outline, SliceItem, flat};
use crate::view2d::{View, clip, clip_segment};
use glam::Vec2;
use glint::camera::Camera;
use glint::ids::PrimId;
use glint::light::Light;
use glint::ray_log::RayKind;
use glint::scene::Scene;
use tiny_skia::{Color, Paint, PathBuilder, Pixmap, Stroke, Transform};

/// What an item is, which decides its colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    Outline,
    PlaneLine,
    Screen,
    Camera,
    Light,
    Primary,
    ShadowLit,
    ShadowBlocked,
    Reflected,
    Refracted,
    Normal,
    HitPoint,
    ScaleBar,
}

impl Style {
    /// The colour, 8-bit sRGB.
    pub fn rgb(self) -> [u8; 3] {
        match self {
            Style::Outline => [190, 192, 204],
            Style::PlaneLine => [110, 130, 155],
            Style::Screen => [80, 200, 255],
            // Pure yellow is used by nothing else, so a screenshot can find the camera.
            Style::Camera => [255, 255, 0],
            Style::Light => [255, 160, 40],
            Style::Primary => [225, 225, 225],
            Style::ShadowLit => [80, 215, 110],
            Style::ShadowBlocked => [235, 55, 55],
            Style::Reflected => [90, 150, 255],
            Style::Refracted => [215, 100, 255],
            Style::Normal => [200, 200, 120],
            Style::HitPoint => [255, 110, 60],
            Style::ScaleBar => [230, 230, 230],
        }
    }
}

/// A shape in screen pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Geom {
    Line(Vec2, Vec2),
    Circle { center: Vec2, radius: f32 },
    Dot { center: Vec2, radius: f32 },
}

/// One thing to draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Item {
    pub style: Style,
    pub geom: Geom,
    /// Drawn dashed: a ray projected onto the slice from above or below it.
    pub dashed: bool,
    /// Drawn wider and opaque (the picked pixel); others are fainter while a pick shows.
    pub strong: bool,
    /// For outlines, the primitive; for rays and hit points, the primitive hit.
    pub prim: Option<PrimId>,
}

/// Everything the 2D view shows, in screen pixels of a `view.size` square.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DisplayList {
    pub items: Vec<Item>,
    /// Text labels: top-left position and text (the scale bar's length).
    pub labels: Vec<(Vec2, String)>,
}

/// Length of a drawn normal, pixels: a screen size, so normals read at any zoom.
const NORMAL_PX: f32 = 14.0;
/// Generations of rays drawn for the middle row: the camera ray, what it spawned, and
/// what those spawned. A glass sphere's whole tree has hundreds of rays, and 50 of them
/// would hide everything else; the picked pixel's tree is drawn whole.
pub const ROW_DEPTH: usize = 2;
/// A direction whose vertical part is larger than this leaves the slice visibly.
const OUT_OF_SLICE: f32 = 0.02;

/// Lays out the 2D view.
pub fn build(
    scene: &Scene,
    camera: &Camera,
    slice: &[SliceItem],
    view: &View,
    trees: &[PixelTree],
    picked: Option<&PixelTree>,
) -> DisplayList {
    let size = view.size;
    let mut list = DisplayList::default();
    let item = |style, geom, prim| Item { style, geom, dashed: false, strong: false, prim };

    for s in slice {
        match s.outline {
            Outline::Circle { center, radius } => {
                let c = view.to_screen(center);
                let r = radius * view.scale;
                // Only circles that cross the square: one around the whole view would
                // draw nothing and huge radii only cost time.
                let nearest = c.clamp(Vec2::ZERO, Vec2::splat(size));
                let corners =
                    [Vec2::ZERO, Vec2::new(size, 0.0), Vec2::new(0.0, size), Vec2::splat(size)];
                let farthest = corners.iter().map(|k| k.distance(c)).fold(0.0, f32::max);
                if nearest.distance(c) <= r && r <= farthest && r.is_finite() {
                    let geom = Geom::Circle { center: c, radius: r };
                    list.items.push(item(Style::Outline, geom, Some(s.prim)));
                }
            }
            Outline::Segment(a, b) => {
                if let Some((a, b)) = clip_segment(view.to_screen(a), view.to_screen(b), size) {
                    list.items.push(item(Style::Outline, Geom::Line(a, b), Some(s.prim)));
                }
            }
            Outline::Line { point, dir } => {
                let p = view.to_screen(point);
                let d = dir * view.scale;
                if let Some((t0, t1)) = clip(p, d, f32::NEG_INFINITY, f32::INFINITY, size) {
                    let geom = Geom::Line(p + d * t0, p + d * t1);
                    list.items.push(item(Style::PlaneLine, geom, Some(s.prim)));
                }
            }
        }
    }

    for tree in trees {
        add_tree(&mut list, view, tree, false, ROW_DEPTH);
    }
    if let Some(tree) = picked {
        add_tree(&mut list, view, tree, true, usize::MAX);
    }

    // The screen plane: the image rectangle at distance 1, where the unnormalised
    // primary directions `forward + right * sx + up * sy` end.
    let half = camera.right * (camera.tan_half * camera.aspect);
    let (a, b) = (camera.position + camera.forward - half, camera.position + camera.forward + half);
    if let Some((a, b)) = clip_segment(view.to_screen(flat(a)), view.to_screen(flat(b)), size) {
        list.items.push(item(Style::Screen, Geom::Line(a, b), None));
    }

    for light in &scene.lights {
        if let Light::Point { position, .. } | Light::Spot { position, .. } = light {
            let c = view.to_screen(flat(*position));
            if c.cmpge(Vec2::splat(-8.0)).all() && c.cmple(Vec2::splat(size + 8.0)).all() {
                list.items.push(item(Style::Light, Geom::Dot { center: c, radius: 4.0 }, None));
            }
        }
    }
    let c = view.to_screen(flat(camera.position));
    if c.cmpge(Vec2::splat(-8.0)).all() && c.cmple(Vec2::splat(size + 8.0)).all() {
        list.items.push(item(Style::Camera, Geom::Dot { center: c, radius: 4.5 }, None));
    }

    // The scale bar, bottom left, with end ticks.
    let (len, px) = view.scale_bar();
    let y = size - 14.0;
    let (x0, x1) = (12.0, 12.0 + px);
    for geom in [
        Geom::Line(Vec2::new(x0, y), Vec2::new(x1, y)),
        Geom::Line(Vec2::new(x0, y - 4.0), Vec2::new(x0, y + 4.0)),
        Geom::Line(Vec2::new(x1, y - 4.0), Vec2::new(x1, y + 4.0)),
    ] {
        list.items.push(item(Style::ScaleBar, geom, None));
    }
    list.labels.push((Vec2::new(x1 + 6.0, y - 4.0), format!("{} units", short(len))));
    list
}

/// A round number without trailing zeros: `0.05`, `2`, `5000`.
fn short(x: f32) -> String {
    if (1e-3..1e6).contains(&x) {
        let s = format!("{x:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        format!("{x:e}")
    }
}

/// The segments, hit points and normals of one tree, down to `depth` generations after
/// the camera ray.
fn add_tree(list: &mut DisplayList, view: &View, tree: &PixelTree, strong: bool, depth: usize) {
    let size = view.size;
    // Parents come before their children in the log, so one pass finds each generation.
    let mut generation = Vec::with_capacity(tree.log.segments.len());
    for seg in &tree.log.segments {
        let g = seg.parent.and_then(|p| generation.get(p).map(|g: &usize| g + 1)).unwrap_or(0);
        generation.push(g);
        if g > depth {
            continue;
        }
        let style = match seg.kind {
            RayKind::Camera => Style::Primary,
            RayKind::Shadow if seg.blocked() => Style::ShadowBlocked,
            RayKind::Shadow => Style::ShadowLit,
            RayKind::Reflected => Style::Reflected,
            RayKind::Refracted => Style::Refracted,
        };
        let o = view.to_screen(flat(seg.origin));
        // The projection keeps the ray parameter: screen point = o + t * d.
        let d = flat(seg.dir) * view.scale;
        let dashed = seg.dir.y.abs() > OUT_OF_SLICE;
        let prim = seg.hit.map(|h| h.prim);
        if let Some((t0, t1)) = clip(o, d, 0.0, seg.t, size) {
            let geom = Geom::Line(o + d * t0, o + d * t1);
            list.items.push(Item { style, geom, dashed, strong, prim });
        }
        // Hit points and normals where a ray ended on a surface (a blocked shadow ray's
        // blocker is shown by its colour).
        if let (Some(h), false) = (seg.hit, seg.kind == RayKind::Shadow) {
            let p = view.to_screen(flat(h.p));
            if p.cmpge(Vec2::ZERO).all() && p.cmple(Vec2::splat(size)).all() {
                let n = flat(h.n) * NORMAL_PX;
                let normal = Geom::Line(p, p + n);
                list.items.push(Item {
                    style: Style::Normal,
                    geom: normal,
                    dashed: false,
                    strong,
                    prim,
                });
                let dot = Geom::Dot { center: p, radius: if strong { 3.0 } else { 2.0 } };
                list.items.push(Item {
                    style: Style::HitPoint,
                    geom: dot,
                    dashed: false,
                    strong,
                    prim,
                });
            }
        }
    }
}

/// Draws the list into `pixmap` (cleared first): circle outlines with tiny-skia, the
/// many rays, normals and dots with [`crate::raster`], which is some 40 times faster.
pub fn rasterise(list: &DisplayList, pixmap: &mut Pixmap, any_strong: bool) {
    pixmap.fill(Color::from_rgba8(18, 20, 26, 255));
    let mut circles = PathBuilder::new();
    for it in &list.items {
        if let Geom::Circle { center, radius } = it.geom {
            circles.push_circle(center.x, center.y, radius);
        }
    }
    if let Some(path) = circles.finish() {
        let [r, g, b] = Style::Outline.rgb();
        let mut paint = Paint::default();
        paint.set_color_rgba8(r, g, b, 255);
        paint.anti_alias = true;
        pixmap.stroke_path(&path, &paint, &Stroke::default(), Transform::identity(), None);
    }
    let (width, height) = (pixmap.width() as usize, pixmap.height() as usize);
    let mut target = Target { data: pixmap.data_mut(), width, height };
    for it in &list.items {
        // While a pick shows, the other rays step back so its tree stands out.
        let is_ray = matches!(
            it.style,
            Style::Primary
                | Style::ShadowLit
                | Style::ShadowBlocked
                | Style::Reflected
                | Style::Refracted
                | Style::Normal
                | Style::HitPoint
        );
        let alpha = if any_strong && !it.strong && is_ray { 0.27 } else { 1.0 };
        let rgb = it.style.rgb();
        match it.geom {
            Geom::Line(a, b) => {
                let width = if it.strong { 2.0 } else { 1.0 };
                let dash = it.dashed.then_some((5.0, 4.0));
                target.line(a, b, width, rgb, alpha, dash);
            }
            // The camera dot is drawn without anti-aliasing so its pure colour is exact.
            Geom::Dot { center, radius } => {
                target.dot(center, radius, rgb, alpha, it.style != Style::Camera)
            }
            Geom::Circle { .. } => {}
        }
    }
}

/// Copies `pixmap` (opaque) into the `0x00RRGGBB` frame of width `stride` at column `x0`.
pub fn blit(pixmap: &Pixmap, frame: &mut [u32], stride: usize, x0: usize) {
    let w = pixmap.width() as usize;
    for (y, row) in pixmap.data().chunks_exact(w * 4).enumerate() {
        let Some(dst) = frame.get_mut(y * stride + x0..y * stride + x0 + w) else { break };
        for (d, p) in dst.iter_mut().zip(row.chunks_exact(4)) {
            *d = (p[0] as u32) << 16 | (p[1] as u32) << 8 | p[2] as u32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rays::middle_row;
    use crate::slice::{bounds, slice};
    use glint::desc::parse_str;
    use glint::geometry::Shape;

    fn default_scene() -> (Scene, Camera, glint::desc::RenderDesc) {
        let desc = parse_str(glint::DEFAULT_SCENE, "default.toml".as_ref()).unwrap();
        (Scene::build(&desc).unwrap(), Camera::of(&desc), desc.render)
    }

    #[test]
    fn middle_row_directions_lie_on_a_unit_arc_around_the_camera() {
        let (scene, camera, settings) = default_scene();
        let cam = &camera;
        let trees = middle_row(&scene, cam, &settings, 10);
        assert_eq!(trees.len(), 52, "columns 0, 10, ..., 510");
        let mut last_angle = f32::NEG_INFINITY;
        let half_fov_x = (cam.tan_half * cam.aspect).atan();
        for t in &trees {
            let primary = &t.log.segments[0];
            assert_eq!(primary.kind, RayKind::Camera);
            assert_eq!(primary.origin, cam.position);
            // The level camera's centre row: every direction is horizontal, so its
            // top-down projection is a unit vector from the camera.
            let d = flat(primary.dir);
            assert!((d.length() - 1.0).abs() < 1e-6, "{d:?}");
            // Left to right across the field of view, in order.
            let angle = d.x.atan2(-d.y);
            assert!(angle > last_angle && angle.abs() <= half_fov_x + 1e-6);
            last_angle = angle;
        }
    }

    #[test]
    fn every_drawn_primary_ray_ends_on_its_spheres_outline_within_a_pixel() {
        let (scene, camera, settings) = default_scene();
        let cam = &camera;
        let (min, max) = bounds(&scene, cam.position);
        let view = View::fit(min, max, 512.0);
        let cut = slice(&scene, cam.position.y);
        let trees = middle_row(&scene, cam, &settings, 10);
        let list = build(&scene, cam, &cut, &view, &trees, None);
        let circles: Vec<(PrimId, Vec2, f32)> = list
            .items
            .iter()
            .filter_map(|i| match (i.style, i.geom, i.prim) {
                (Style::Outline, Geom::Circle { center, radius }, Some(p)) => {
                    Some((p, center, radius))
                }
                _ => None,
            })
            .collect();
        let crossing = scene
            .primitives
            .iter()
            .filter(|p| match &p.shape {
                Shape::Sphere(s) => (s.center.y - cam.position.y).abs() < s.radius,
                _ => false,
            })
            .count();
        assert!(crossing >= 2, "the default scene has spheres at the camera's height");
        assert_eq!(circles.len(), crossing, "every sphere crossing the slice is a circle");
        let mut checked = 0;
        for it in &list.items {
            let (Style::Primary, Geom::Line(a, b), Some(prim)) = (it.style, it.geom, it.prim)
            else {
                continue;
            };
            assert!(!it.dashed, "the centre row lies in the slice");
            assert!(
                (a - view.to_screen(flat(cam.position))).length() < 1e-3,
                "starts at the camera"
            );
            if let Shape::Sphere(_) = scene.primitives[prim.index()].shape {
                let &(_, c, r) = circles.iter().find(|c| c.0 == prim).unwrap();
                let off = (b.distance(c) - r).abs();
                assert!(off < 1.0, "ray to objects[{prim}] ends {off} px off its outline");
                checked += 1;
            }
        }
        assert!(checked >= 10, "only {checked} rays hit spheres");
    }

    #[test]
    fn a_picked_tree_is_drawn_strong_and_escaped_rays_stop_at_the_edge() {
        let (scene, camera, settings) = default_scene();
        let cam = &camera;
        let view = View::fit(Vec2::new(-3.0, -7.0), Vec2::new(2.0, 0.0), 512.0);
        let picked = crate::rays::pick(&scene, cam, &settings, 256, 100);
        let list = build(&scene, cam, &[], &view, &[], Some(&picked));
        let strong: Vec<_> = list.items.iter().filter(|i| i.strong).collect();
        assert!(!strong.is_empty());
        for i in &list.items {
            if let Geom::Line(a, b) = i.geom {
                for p in [a, b] {
                    assert!(
                        p.cmpge(Vec2::splat(-1e-3)).all() && p.cmple(Vec2::splat(512.001)).all()
                    );
                }
            }
        }
        let mut pixmap = Pixmap::new(512, 512).unwrap();
        rasterise(&list, &mut pixmap, true);
        let mut frame = vec![0u32; 1024 * 512];
        blit(&pixmap, &mut frame, 1024, 512);
        assert!(frame[..512].iter().all(|&p| p == 0));
        assert!(frame[512..1024].iter().all(|&p| p != 0));
    }
}
