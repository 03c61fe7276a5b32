//! What a hit needs to look up its textures: texture coordinates, the width of the ray's
//! footprint in texture space (for trilinear filtering), and the tangent frame a normal
//! map is expressed in.
//!
//! **Footprint: ray cones** (Akenine-Moller et al., "Texture Level of Detail Strategies for
//! Real-Time Ray Tracing", Ray Tracing Gems, ch. 20). A camera ray is a cone of spread
//! angle `atan(2 tan(fov / 2) / height)`, one pixel, and width 0 at the eye; at distance
//! `t` it is `width + spread * t` wide. A mirror or glass bounce continues the cone from
//! the hit with the width it has there and the same spread (the curvature term, which
//! would widen it after a convex mirror, is left out, and so is the change of spread by
//! refraction), and so does every bounce of a path. At a hit the width in texture
//! coordinates is `cone width * uv density / |cos(incidence)|`, the `1 / cos` stretching
//! the footprint along the direction the surface is seen at a slant. The uv density
//! (texture coordinates per unit of length) is the square root of the uv-to-world area
//! ratio, `1 / sqrt(|dp/du x dp/dv|)` from the tangents every shape's surface query gives
//! ([`SurfacePoint::uv_density`]): 1 on a plane, `1 / sqrt(|edge_u x edge_v|)` on a quad
//! or triangle, `1 / (pi r sqrt(2 sin(theta)))` on a sphere, `1 / sqrt(a b)` on a box face
//! of sides `a`, `b`, and on a mesh with `vt` the ratio of its triangle's uv area to its
//! area. A trilinear texture then reads the MIP level `log2(width * scale * sqrt(w h))`.
//! All of it is computed only for materials with a trilinear texture.
//!
//! **Normal maps** are tangent space: a texel's RGB in [0, 1] maps to `2 * rgb - 1`, with
//! x along the direction of growing u, y along growing v (`dp/du` and `dp/dv` of the
//! primitive's surface query, made orthonormal to the normal) and z out of the surface
//! (the shading normal's front side). A flat normal map is `(0.5, 0.5, 1)`.

use crate::camera::Camera;
#[cfg(doc)]
use crate::geometry::SurfacePoint;
use crate::ids::{MaterialId, TextureId};
use crate::material::Material;
use crate::math::{Frame, Rgb, Vec3};
use crate::scene::{Interaction, Scene};
use glam::Vec2;

/// A ray cone: the ray's footprint grows as `width + spread * t`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Cone {
    /// Width at the ray's origin, in scene units.
    pub width: f32,
    /// Spread angle, radians (small, so `tan(spread) ~ spread`).
    pub spread: f32,
}

impl Cone {
    /// The cone of a camera ray: one pixel's angle, from a point.
    pub fn camera(camera: &Camera) -> Cone {
        Cone { width: 0.0, spread: camera.pixel_spread() }
    }

    /// Width at distance `t` along the ray.
    #[inline]
    pub fn width_at(&self, t: f32) -> f32 {
        (self.width + self.spread * t).abs()
    }

    /// The cone of a ray reflected or refracted at distance `t`: it starts as wide as
    /// this one is there and keeps its spread.
    #[inline]
    pub fn continued(&self, t: f32) -> Cone {
        Cone { width: self.width_at(t), spread: self.spread }
    }
}

/// Where a hit reads its textures.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TexCoord {
    /// Texture coordinates (zero when no texture of the material reads them).
    pub uv: Vec2,
    /// Footprint width in units of (u, v) (zero when no texture needs it).
    pub width: f32,
}

/// Slant below which the `1 / cos` stretch stops growing: beyond it the footprint already
/// covers the whole texture.
const MIN_COS: f32 = 1e-4;

/// An orthonormal frame with `z = n` (unit), `x` along `du` and `y` toward `dv` as far as
/// they allow; any frame around `n` where they are degenerate.
pub fn tangent_frame(n: Vec3, tangents: Option<(Vec3, Vec3)>) -> Frame {
    if let Some((du, dv)) = tangents {
        let t = du - n * n.dot(du);
        let t_len = t.length();
        if t_len > 1e-6 * du.length() && t_len > 0.0 {
            let x = t / t_len;
            let b = dv - n * n.dot(dv) - x * x.dot(dv);
            let b_len = b.length();
            let y = if b_len > 1e-6 * dv.length() && b_len > 0.0 { b / b_len } else { n.cross(x) };
            return Frame { x, y, z: n };
        }
    }
    Frame::from_z(n)
}

/// The normal a tangent-space normal map texel `rgb` gives around the unit normal `n`;
/// `n` itself where the texel decodes to a zero vector or one at or below the surface.
pub fn perturb_normal(n: Vec3, tangents: Option<(Vec3, Vec3)>, rgb: Rgb) -> Vec3 {
    let m = rgb * 2.0 - Rgb::ONE;
    let f = tangent_frame(n, tangents);
    let p = f.x * m.x + f.y * m.y + f.z * m.z;
    let len = p.length();
    if len > 1e-6 && p.dot(n) > 0.0 && len.is_finite() { p / len } else { n }
}

/// What the material of a hit reads besides its constant colours, found once per hit so
/// that the surface record, the texture lookup point and the shading normal do not each
/// look the material and its textures up again.
#[derive(Clone, Copy, Debug)]
pub struct MaterialReads<'a> {
    /// A colour texture reads (u, v).
    pub uv: bool,
    /// A colour texture needs the ray footprint (a trilinear image).
    pub footprint: bool,
    /// The material's normal map.
    pub normal_map: Option<&'a crate::texture::Texture>,
}

impl MaterialReads<'_> {
    /// Whether the hit needs its (u, v) frame at all.
    #[inline]
    pub fn any(&self) -> bool {
        self.uv || self.normal_map.is_some()
    }
}

/// What one material reads, by texture id: [`Scene::new`] finds it once per material, so
/// that a hit looks it up instead of walking the material's textures (41 instructions a
/// hit on `scenes/default.toml`, 2% of a frame).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Reads {
    uv: bool,
    footprint: bool,
    normal_map: Option<TextureId>,
}

impl Reads {
    /// What `m` reads of `textures` (a normal map's id out of range is dropped where it
    /// is looked up, [`Scene::material_reads`]).
    pub(crate) fn of(m: &Material, textures: &[super::Texture]) -> Reads {
        // A constant colour has no footprint to need.
        let uv = m.needs_uv(textures);
        Reads { uv, footprint: uv && m.needs_footprint(textures), normal_map: m.normal_map() }
    }
}

impl Scene {
    /// What material `material` reads at a hit (nothing for an id out of range).
    #[inline]
    pub fn material_reads(&self, material: MaterialId) -> MaterialReads<'_> {
        let Some(r) = self.material_reads.get(material.index()) else {
            return MaterialReads { uv: false, footprint: false, normal_map: None };
        };
        let normal_map = r.normal_map.and_then(|id| self.textures.get(id.index()));
        MaterialReads { uv: r.uv, footprint: r.footprint, normal_map }
    }

    /// Texture coordinates and footprint of hit `it` (reached along unit direction `d` by
    /// `cone`) for its material's textures, each computed only if one of them needs it.
    #[inline]
    pub fn tex_coord(&self, it: &Interaction, d: Vec3, cone: Cone) -> TexCoord {
        let reads = self.material_reads(self.primitives[it.prim.index()].material);
        tex_coord_reading(it, d, cone, &reads)
    }

    /// The normal map of material `material`, if it has one.
    #[inline]
    pub fn normal_map(&self, material: MaterialId) -> Option<&crate::texture::Texture> {
        self.materials
            .get(material.index())
            .and_then(|m| m.normal_map())
            .and_then(|id| self.textures.get(id.index()))
    }

    /// The shading normal at `it`: `n` (the geometric normal turned toward `wo`), tilted by
    /// the material's normal map if it has one. A tilt that would put `wo` below the
    /// shading surface is dropped (`n` is returned), so shading never sees the viewer
    /// from behind.
    #[inline]
    pub fn shading_normal(&self, it: &Interaction, tc: &TexCoord, n: Vec3, wo: Vec3) -> Vec3 {
        let map = self.normal_map(self.primitives[it.prim.index()].material);
        shading_normal_reading(it, tc, n, wo, map)
    }
}

/// [`Scene::tex_coord`] with the material's reads already known.
#[inline]
pub fn tex_coord_reading(it: &Interaction, d: Vec3, cone: Cone, reads: &MaterialReads) -> TexCoord {
    if !reads.any() {
        return TexCoord::default();
    }
    let uv = it.surface.uv;
    let needs_width = reads.footprint || reads.normal_map.is_some_and(|m| m.needs_footprint());
    let width = if needs_width {
        let cos = d.dot(it.surface.ng).abs().max(MIN_COS);
        cone.width_at(it.hit.t) * it.surface.uv_density() / cos
    } else {
        0.0
    };
    TexCoord { uv, width }
}

/// [`Scene::shading_normal`] with the material's normal map already found.
#[inline]
pub fn shading_normal_reading(
    it: &Interaction,
    tc: &TexCoord,
    n: Vec3,
    wo: Vec3,
    map: Option<&crate::texture::Texture>,
) -> Vec3 {
    let Some(map) = map else {
        return n;
    };
    let ng = it.surface.ng;
    let tilted = perturb_normal(ng, it.surface.uv_tangents(), map.eval_at(tc));
    let ns = if n.dot(ng) >= 0.0 { tilted } else { -tilted };
    if ns.dot(wo) > 0.0 { ns } else { n }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::desc::CameraDesc;
    use crate::geometry::{AaBox, Plane, Quad, Shape, Sphere, SurfacePoint};
    use crate::texture::{ImageTexture, Texture};
    use approx::assert_relative_eq;
    use std::f32::consts::PI;

    /// The surface point where a ray from `o` along `d` meets `shape`.
    fn hit(shape: &Shape, o: Vec3, d: Vec3) -> SurfacePoint {
        let ray = crate::math::Ray::new(o, d.normalize());
        let h = shape.intersect(&ray, f32::INFINITY).expect("the test ray hits");
        shape.surface(&ray, &h)
    }

    #[test]
    fn camera_spread_is_one_pixel() {
        let c = Camera::new(&CameraDesc::default(), 100, 50);
        // fov 90: tan(45) = 1, so the image is 2 high at distance 1 over 50 pixels.
        assert_relative_eq!(Cone::camera(&c).spread, (2.0f32 / 50.0).atan());
        let cone = Cone { width: 0.5, spread: 0.01 };
        assert_relative_eq!(cone.width_at(10.0), 0.6);
        assert_eq!(cone.continued(10.0), Cone { width: 0.6, spread: 0.01 });
    }

    #[test]
    fn uv_density_follows_the_parameterisations() {
        let down = Vec3::NEG_Y;
        let plane = Shape::Plane(Plane::new(Vec3::Y, 0.0));
        assert_eq!(hit(&plane, Vec3::Y, down).uv_density(), 1.0);
        let q = Shape::Quad(Quad::new(Vec3::ZERO, Vec3::Z * 9.0, Vec3::X * 4.0).unwrap());
        let at = hit(&q, Vec3::new(1.0, 1.0, 1.0), down);
        assert_relative_eq!(at.uv_density(), 1.0 / 6.0);
        let b = Shape::Box(AaBox::new(Vec3::ZERO, Vec3::new(1.0, 4.0, 9.0)));
        // An x face: (u, v) = (z, y) over 9 and 4.
        let at = hit(&b, Vec3::new(3.0, 1.0, 1.0), Vec3::NEG_X);
        assert_eq!(at.ng, Vec3::X);
        assert_relative_eq!(at.uv_density(), 1.0 / 6.0);
        // On the equator of a sphere of radius 2: du/ds = 1 / (4 pi), dv/ds = 1 / (2 pi).
        let s = Shape::Sphere(Sphere::new(Vec3::ZERO, 2.0));
        let expected = (1.0 / (4.0 * PI) * 1.0 / (2.0 * PI)).sqrt();
        let at = hit(&s, Vec3::X * 5.0, Vec3::NEG_X);
        assert_relative_eq!(at.uv_density(), expected, max_relative = 1e-5);
    }

    #[test]
    fn tangents_point_where_u_and_v_grow() {
        // Sphere at +x: phi grows toward -z; theta (v) grows downward.
        let s = Sphere::new(Vec3::ZERO, 1.0);
        let shape = Shape::Sphere(s.clone());
        let at = hit(&shape, Vec3::X * 3.0, Vec3::NEG_X);
        let (du, dv) = at.uv_tangents().unwrap();
        let eps = 1e-3;
        let step = |dir: Vec3| s.uv((Vec3::X + dir * eps).normalize()) - s.uv(Vec3::X);
        assert!(step(du.normalize()).x > 0.0 && step(dv.normalize()).y > 0.0);
        // Plane with normal +y: U = +x, V = +z.
        let plane = Shape::Plane(Plane::new(Vec3::Y, 0.0));
        let (du, dv) = hit(&plane, Vec3::Y, Vec3::NEG_Y).uv_tangents().unwrap();
        assert_eq!((du, dv), (Vec3::X, Vec3::Z));
        // A sphere's pole has no u direction.
        assert!(hit(&shape, Vec3::Y * 3.0, Vec3::NEG_Y).uv_tangents().is_none());
    }

    #[test]
    fn normal_map_texels_tilt_the_normal_the_documented_way() {
        let t = Some((Vec3::X, Vec3::Z));
        // Flat texel: the normal itself.
        let flat = perturb_normal(Vec3::Y, t, Rgb::new(0.5, 0.5, 1.0));
        assert!((flat - Vec3::Y).length() < 1e-6);
        // +x in tangent space tilts toward +u.
        let n = perturb_normal(Vec3::Y, t, Rgb::new(1.0, 0.5, 1.0));
        assert!((n - Vec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-6);
        let n = perturb_normal(Vec3::Y, t, Rgb::new(0.5, 0.0, 1.0));
        assert!((n - Vec3::new(0.0, 1.0, -1.0).normalize()).length() < 1e-6);
        // A texel below the surface or zero leaves the normal as it is.
        assert_eq!(perturb_normal(Vec3::Y, t, Rgb::new(0.5, 0.5, 0.0)), Vec3::Y);
        assert_eq!(perturb_normal(Vec3::Y, t, Rgb::new(0.5, 0.5, 0.5)), Vec3::Y);
        assert_eq!(perturb_normal(Vec3::Y, None, Rgb::splat(f32::NAN)), Vec3::Y);
    }

    /// A scene of one primitive of diffuse material with an optional normal map.
    fn one_shape_scene(shape: Shape, albedo: Texture, normal_map: Option<Texture>) -> Scene {
        use crate::ids::TextureId;
        use crate::scene::Primitive;
        // The table: the albedo, then the normal map if there is one.
        let normal_map_id = normal_map.is_some().then_some(TextureId(1));
        let textures = std::iter::once(albedo).chain(normal_map).collect();
        let material =
            crate::material::Material::Diffuse { albedo: TextureId(0), normal_map: normal_map_id };
        Scene::new(
            vec![Primitive { shape, material: MaterialId(0) }],
            vec![material],
            textures,
            vec![],
        )
    }

    /// The camera the tests' cones start from: 50 pixels high, 90 degrees.
    fn test_camera() -> Camera {
        Camera::new(&CameraDesc::default(), 100, 50)
    }

    fn mesh(obj: &str) -> Shape {
        use crate::geometry::{Mesh, MeshTransform};
        let obj = crate::obj::parse(obj, crate::obj::Records::All).unwrap();
        Shape::Mesh(std::sync::Arc::new(Mesh::from_obj(&obj, &MeshTransform::IDENTITY)))
    }

    /// A 2 x 2 square at y = 0 whose `vt` run once over [0, 1]^2: half a texture unit per
    /// unit of length.
    const SQUARE_OBJ: &str = "v -1 0 1\nv 1 0 1\nv 1 0 -1\nv -1 0 -1\n\
                              vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n";

    #[test]
    fn a_mesh_reads_the_mip_level_of_its_own_uv_density() {
        use crate::texture::image::{Filter, Image, Wrap};
        let image = Image::from_rows_top_down(64, 64, vec![[0.5; 3]; 64 * 64]).unwrap();
        let tex = ImageTexture::new(image, Wrap::Repeat, Filter::Trilinear, 1.0);
        let scene = one_shape_scene(mesh(SQUARE_OBJ), Texture::Image(tex.clone()), None);
        // Straight down from height 4: the cone is spread * 4 wide, and uv change by 1/2 per
        // unit, so the footprint is 2 * spread in uv, 128 * spread texels of the 64 x 64
        // image; the camera's spread is atan(2 tan(45 deg) / 50).
        let ray = crate::math::Ray::new(Vec3::new(0.1, 4.0, 0.2), Vec3::NEG_Y);
        let hit = scene.intersect(&ray, f32::INFINITY, crate::scene::Leaving::NOTHING).unwrap();
        let it = scene.interaction(&ray, hit);
        let tc = scene.tex_coord(&it, ray.d, Cone::camera(&test_camera()));
        let spread = (2.0f32 / 50.0).atan();
        assert_relative_eq!(tc.width, 2.0 * spread, max_relative = 1e-5);
        let level = tex.mip.level(tc.width * tex.scale * tex.mip.texels_per_unit());
        assert_relative_eq!(level, (128.0 * spread).log2(), max_relative = 1e-5);
        // (0.1, 0.2) is at u = 0.55, v = 0.4 of the square (v grows toward -z).
        assert_relative_eq!(tc.uv.x, 0.55, max_relative = 1e-5);
        assert_relative_eq!(tc.uv.y, 0.4, max_relative = 1e-5);
    }

    /// Every shape that has uv, hit by a ray from `o` along `d`: its `dp/du` and `dp/dv`
    /// move the point by one unit of u (resp. v) and none of the other, found by stepping
    /// along them and intersecting the surface again; and a normal map texel that leans 45
    /// degrees toward +u turns the normal toward the direction u grows in, as measured.
    fn check_uv_frame(name: &str, shape: Shape, o: Vec3, d: Vec3, step: f32) {
        let ray = crate::math::Ray::new(o, d.normalize());
        let h = shape.intersect(&ray, f32::INFINITY).expect("the test ray hits");
        let sp = shape.surface(&ray, &h);
        let (du, dv) = sp.uv_tangents().unwrap_or_else(|| panic!("{name}: no tangents"));
        // The rate of change of uv along `dir` (central differences), each point found back
        // on the surface along the normal.
        let uv_at = |at: Vec3| {
            let back = crate::math::Ray::new(at + sp.ng * 0.05, -sp.ng);
            let h = shape.intersect(&back, f32::INFINITY).expect("the step stays on the shape");
            shape.surface(&back, &h).uv
        };
        let rate = |dir: Vec3| (uv_at(sp.p + dir * step) - uv_at(sp.p - dir * step)) / (2.0 * step);
        for (dir, unit) in [(du, Vec2::X), (dv, Vec2::Y)] {
            let r = rate(dir);
            assert!((r - unit).length() < 0.02, "{name}: {r} per unit along dp, expected {unit}");
        }
        // The surface gradients of u and v, from their rates along two unit tangents.
        let f = crate::math::Frame::from_z(sp.ng);
        let (a, b) = (f.x, f.y);
        let (ga, gb) = (rate(a * 10.0) / 10.0, rate(b * 10.0) / 10.0);
        // u's gradient on the surface: (du/da) a + (du/db) b, v's likewise.
        let grad_u = a * ga.x + b * gb.x;
        // Normal map x is along dp/du made orthogonal to n: the direction in the tangent
        // plane where v stays put, the one orthogonal to grad v, turned toward grad u.
        let grad_v = a * ga.y + b * gb.y;
        let mut x = sp.ng.cross(grad_v).normalize();
        if x.dot(grad_u) < 0.0 {
            x = -x;
        }
        let expected = (sp.ng + x).normalize();
        let scene = one_shape_scene(
            shape.clone(),
            Texture::Constant(Rgb::ONE),
            Some(Texture::Constant(Rgb::new(1.0, 0.5, 1.0))),
        );
        let it = Interaction { prim: crate::ids::PrimId(0), hit: h, surface: sp };
        let tc = scene.tex_coord(&it, ray.d, Cone::default());
        let n = scene.shading_normal(&it, &tc, sp.ng, -ray.d);
        assert!((n - expected).length() < 0.02, "{name}: normal {n}, expected {expected}");
    }

    #[test]
    fn every_shape_with_uv_has_tangents_and_takes_normal_maps() {
        use crate::geometry::{Cylinder, Fractal, Torus, Triangle};
        let tri = Triangle::new([Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.5, 0.0, -1.5)]);
        let checks = [
            ("plane", Shape::Plane(Plane::new(Vec3::new(0.3, 1.0, 0.2), 0.5)), Vec3::Y * 3.0),
            ("sphere", Shape::Sphere(Sphere::new(Vec3::ZERO, 2.0)), Vec3::new(3.0, 1.5, -3.0)),
            ("triangle", Shape::Triangle(tri.unwrap()), Vec3::new(0.8, 2.0, -0.5)),
            (
                "quad",
                Shape::Quad(Quad::new(Vec3::ZERO, Vec3::new(2.0, 0.0, 0.5), -Vec3::Z).unwrap()),
                Vec3::new(0.9, 2.0, -0.4),
            ),
            (
                "box",
                Shape::Box(AaBox::new(Vec3::ZERO, Vec3::new(1.0, 4.0, 9.0))),
                Vec3::new(3.0, 1.3, 4.2),
            ),
            (
                "cylinder side",
                Shape::Cylinder(Cylinder::new(Vec3::ZERO, Vec3::new(0.0, 3.0, 0.0), 1.0).unwrap()),
                Vec3::new(2.0, 1.2, 1.1),
            ),
            (
                "cylinder cap",
                Shape::Cylinder(Cylinder::new(Vec3::ZERO, Vec3::new(0.0, 3.0, 0.0), 1.0).unwrap()),
                Vec3::new(0.3, 5.0, 0.4),
            ),
            (
                "torus",
                Shape::Torus(Torus::new(Vec3::ZERO, Vec3::Y, 2.0, 0.5).unwrap()),
                Vec3::new(4.0, 0.8, 1.5),
            ),
            (
                "fractal",
                Shape::Fractal(Fractal::menger(Vec3::ZERO, 1.0, 1).unwrap()),
                Vec3::new(3.0, 0.7, 0.75),
            ),
            ("mesh", mesh(SQUARE_OBJ), Vec3::new(0.3, 2.0, -0.2)),
        ];
        for (name, shape, o) in checks {
            // Aim at the shape's "near" side: straight at the point o is above of.
            let target = match name {
                "sphere" | "torus" => Vec3::new(o.x * 0.5, o.y * 0.3, o.z * 0.5),
                "cylinder side" => Vec3::new(0.0, o.y, 0.0),
                "box" | "fractal" => Vec3::new(0.5, o.y, o.z.min(0.75)),
                _ => Vec3::new(o.x, 0.0, o.z),
            };
            check_uv_frame(name, shape, o, target - o, 1e-3);
        }
    }
}
