//! Cross-sections of the scene's primitives with a horizontal plane `y = h`, in the
//! top-down coordinates of the 2D view: a world point `(x, y, z)` is `(x, z)`.

use glam::Vec2;
use glint::geometry::Shape;
use glint::ids::PrimId;
use glint::math::Vec3;
use glint::scene::Scene;

/// What a primitive leaves on the slice plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outline {
    /// A sphere's circle of latitude at the slice height.
    Circle { center: Vec2, radius: f32 },
    /// A straight piece of a box side, quad or triangle.
    Segment(Vec2, Vec2),
    /// A non-horizontal plane: the infinite line through `point` along unit `dir`.
    Line { point: Vec2, dir: Vec2 },
}

/// One outline and the primitive it came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SliceItem {
    /// The entry of `Scene::primitives` (and of the builder's `SceneNames`).
    pub prim: PrimId,
    pub outline: Outline,
}

/// The top-down 2D coordinates of a world point.
#[inline]
pub fn flat(p: Vec3) -> Vec2 {
    Vec2::new(p.x, p.z)
}

/// Every outline the plane `y = h` cuts from the scene. Horizontal planes are left out
/// (they are either the slice itself or never meet it); a polygon lying in the slice
/// plane shows its whole outline.
pub fn slice(scene: &Scene, h: f32) -> Vec<SliceItem> {
    let mut items = Vec::new();
    for (i, p) in scene.primitives.iter().enumerate() {
        let prim = PrimId(i as u32);
        let mut push = |outline| items.push(SliceItem { prim, outline });
        match &p.shape {
            Shape::Sphere(s) => {
                let dy = h - s.center.y;
                let r2 = s.radius * s.radius - dy * dy;
                if r2 >= 0.0 {
                    push(Outline::Circle { center: flat(s.center), radius: r2.sqrt() });
                }
            }
            Shape::Plane(pl) => {
                let n = Vec2::new(pl.normal.x, pl.normal.z);
                let len2 = n.length_squared();
                // Within a part in a million of vertical normal the plane is horizontal.
                if len2 < 1e-12 {
                    continue;
                }
                // n.x x + n.z z = -offset - n.y h: the point of that line nearest the origin.
                let k = -pl.offset - pl.normal.y * h;
                let point = n * (k / len2);
                let dir = Vec2::new(-n.y, n.x) / len2.sqrt();
                push(Outline::Line { point, dir });
            }
            Shape::Triangle(t) => {
                polygon(&t.v, h, &mut push);
            }
            Shape::Quad(q) => {
                let (c, u, v) = (q.corner, q.edge_u, q.edge_v);
                polygon(&[c, c + u, c + u + v, c + v], h, &mut push);
            }
            Shape::Box(b) => rectangle(b.min, b.max, h, &mut push),
            // Upright cylinders and tori cut exact circles; tilted ones are drawn as the
            // slice of their bounds, and so is the sponge (whose slice is its cube's square
            // with holes).
            Shape::Cylinder(c) if c.axis.y.abs() > 0.999_999 => {
                let (y0, y1) = (
                    c.base.y.min(c.base.y + c.axis.y * c.height),
                    c.base.y.max(c.base.y + c.axis.y * c.height),
                );
                if y0 <= h && h <= y1 {
                    push(Outline::Circle { center: flat(c.base), radius: c.radius });
                }
            }
            Shape::Torus(t) if t.axis.y.abs() > 0.999_999 => {
                let dy = h - t.center.y;
                let w2 = t.minor_radius * t.minor_radius - dy * dy;
                if w2 >= 0.0 {
                    let w = w2.sqrt();
                    push(Outline::Circle { center: flat(t.center), radius: t.major_radius + w });
                    push(Outline::Circle { center: flat(t.center), radius: t.major_radius - w });
                }
            }
            Shape::Cylinder(_) | Shape::Torus(_) | Shape::Fractal(_) => {
                if let Some(b) = p.shape.bounds() {
                    rectangle(b.min, b.max, h, &mut push);
                }
            }
            Shape::Mesh(m) => {
                for slot in 0..m.len() as u32 {
                    if let Some(v) = m.triangle(slot) {
                        polygon(v, h, &mut push);
                    }
                }
            }
        }
    }
    items
}

/// The cut of an axis-aligned box with `y = h`: its four sides, when it reaches the plane.
fn rectangle(min: Vec3, max: Vec3, h: f32, push: &mut impl FnMut(Outline)) {
    if min.y <= h && h <= max.y {
        let (a, c) = (flat(min), flat(max));
        let corners = [a, Vec2::new(c.x, a.y), c, Vec2::new(a.x, c.y)];
        for k in 0..4 {
            push(Outline::Segment(corners[k], corners[(k + 1) % 4]));
        }
    }
}

/// The cut of a convex planar polygon with `y = h`: one segment, or its outline when it
/// lies in the plane.
fn polygon(v: &[Vec3], h: f32, push: &mut impl FnMut(Outline)) {
    let n = v.len();
    if v.iter().all(|p| p.y == h) {
        for k in 0..n {
            push(Outline::Segment(flat(v[k]), flat(v[(k + 1) % n])));
        }
        return;
    }
    let mut points: Vec<Vec2> = Vec::with_capacity(n);
    for k in 0..n {
        let (a, b) = (v[k], v[(k + 1) % n]);
        let (da, db) = (a.y - h, b.y - h);
        if da == 0.0 {
            points.push(flat(a));
        }
        // A strict sign change: endpoints on the plane were taken as vertices above.
        if (da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0) {
            let s = da / (da - db);
            points.push(flat(a + (b - a) * s));
        }
    }
    // A convex polygon meets a plane in one segment: its two extreme points (a vertex
    // touching the plane may have been found twice).
    let Some(&first) = points.first() else { return };
    let far = |from: Vec2| {
        points.iter().copied().fold(from, |best, p| {
            if p.distance_squared(from) > best.distance_squared(from) { p } else { best }
        })
    };
    let a = far(first);
    let b = far(a);
    push(Outline::Segment(a, b));
}

/// The top-down bounds `(min, max)` of every bounded primitive and the camera, for
/// fitting the view; planes are unbounded and left out.
pub fn bounds(scene: &Scene, camera: Vec3) -> (Vec2, Vec2) {
    let mut min = flat(camera);
    let mut max = min;
    for p in &scene.primitives {
        if let Some(b) = p.shape.bounds()
            && b.min.is_finite()
            && b.max.is_finite()
        {
            min = min.min(flat(b.min));
            max = max.max(flat(b.max));
        }
    }
    (min, max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glint::desc::parse_str;

    fn scene_with(objects: &str) -> Scene {
        let text = format!(
            "[[materials]]\nname = \"m\"\ntype = \"diffuse\"\n{objects}",
            objects = objects
        );
        let desc = parse_str(&text, "t.toml".as_ref()).unwrap();
        Scene::build(&desc).unwrap()
    }

    #[test]
    fn spheres_cut_as_circles_of_latitude_and_missed_spheres_vanish() {
        let s = scene_with(
            "[[objects]]\ntype = \"sphere\"\ncenter = [1, 0.6, -2]\nradius = 1\nmaterial = \"m\"\n\
             [[objects]]\ntype = \"sphere\"\ncenter = [0, 5, 0]\nradius = 1\nmaterial = \"m\"\n",
        );
        let items = slice(&s, 0.0);
        assert_eq!(items.len(), 1);
        let Outline::Circle { center, radius } = items[0].outline else { panic!() };
        assert_eq!(center, Vec2::new(1.0, -2.0));
        assert!((radius - 0.8).abs() < 1e-6);
    }

    #[test]
    fn boxes_quads_triangles_and_planes() {
        let s = scene_with(
            "[[objects]]\ntype = \"box\"\nmin = [0, -1, 0]\nmax = [1, 1, 2]\nmaterial = \"m\"\n\
             [[objects]]\ntype = \"quad\"\ncorner = [0, -1, -3]\nedge_u = [2, 0, 0]\nedge_v = [0, 2, 0]\nmaterial = \"m\"\n\
             [[objects]]\ntype = \"triangle\"\nvertices = [[0, -1, 0], [2, 1, 0], [0, 1, 0]]\nmaterial = \"m\"\n\
             [[objects]]\ntype = \"plane\"\nnormal = [0, 1, 0]\noffset = 1\nmaterial = \"m\"\n\
             [[objects]]\ntype = \"plane\"\nnormal = [1, 0, 0]\noffset = -3\nmaterial = \"m\"\n",
        );
        let items = slice(&s, 0.0);
        let of = |p: u32| {
            items.iter().filter(|i| i.prim == PrimId(p)).map(|i| i.outline).collect::<Vec<_>>()
        };
        assert_eq!(of(0).len(), 4, "a box cut through its sides is a rectangle");
        let [Outline::Segment(a, b)] = of(1)[..] else { panic!("{:?}", of(1)) };
        assert_eq!(
            (a.min(b), a.max(b)),
            (Vec2::new(0.0, -3.0), Vec2::new(2.0, -3.0)),
            "a vertical quad is a segment"
        );
        let [Outline::Segment(a, b)] = of(2)[..] else { panic!("{:?}", of(2)) };
        // The triangle's edges at y = 0 run from (1, 0, 0) to (0, 0, 0).
        let mut xs = [a.x, b.x];
        xs.sort_by(f32::total_cmp);
        assert!((xs[0] - 0.0).abs() < 1e-6 && (xs[1] - 1.0).abs() < 1e-6, "{a:?} {b:?}");
        assert!(of(3).is_empty(), "horizontal planes are skipped");
        let [Outline::Line { point, dir }] = of(4)[..] else { panic!() };
        assert_eq!(point, Vec2::new(3.0, 0.0));
        assert!(dir.x.abs() < 1e-6 && (dir.y.abs() - 1.0).abs() < 1e-6);
        // Nothing is cut above everything.
        assert_eq!(slice(&s, 10.0).len(), 1, "only the vertical plane reaches y = 10");
    }
}
