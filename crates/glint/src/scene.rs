//! The built scene: immutable, `Send + Sync`, ready to be intersected.
//!
//! Stage 2 of the pipeline turns a [`SceneDesc`] into a [`Scene`]: names become indices,
//! geometry is checked (degenerate triangles and quads are refused with their line) and
//! precomputed. The scene answers two queries, the closest hit and any hit (for shadow
//! rays), which are kept separate so shadow rays stop at their first blocker.

use crate::accel::SpherePackets;
use crate::camera::Camera;
use crate::desc::{
    ColorDesc, FractalKind, IntegratorKind, LightDesc, MaterialKind, Origin, RenderDesc, SceneDesc,
    SceneError, ShapeDesc, TextureKind,
};
use crate::geometry::{
    AaBox, Cylinder, Fractal, Hit, Plane, Quad, Shape, Sphere, SurfacePoint, Torus, Triangle,
};
use crate::light::Light;
use crate::material::Material;
use crate::math::{Ray, Vec3};
use crate::texture::Texture;

/// One object: its geometry and the index of its material.
#[derive(Clone, Debug)]
pub struct Primitive {
    pub shape: Shape,
    pub material: u32,
}

/// The surface a ray starts from, so the scene can leave it out: a ray cannot hit the flat
/// primitive it leaves, and a ray leaving a closed primitive inward can only hit it where
/// it exits. This is exact at any scale; the origin offset of [`crate::math::offset_origin`]
/// then only has to clear *other* primitives touching the point. Shapes that are not
/// convex (torus, fractal) decide for themselves, in [`Shape::intersect_leaving`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Leaving {
    /// Index of the primitive, or `u32::MAX` for a camera ray.
    pub prim: u32,
    /// Whether the ray goes into the primitive (against its outward normal).
    pub inward: bool,
}

impl Leaving {
    /// A ray that starts on no surface.
    pub const NOTHING: Leaving = Leaving { prim: u32::MAX, inward: false };
}

/// A ray's closest hit: which primitive, and where on it.
#[derive(Clone, Copy, Debug)]
pub struct PrimHit {
    pub prim: u32,
    pub hit: Hit,
}

/// Everything about a hit that shading needs, computed once for the winning hit.
#[derive(Clone, Copy, Debug)]
pub struct Interaction {
    pub prim: u32,
    pub hit: Hit,
    pub surface: SurfacePoint,
}

/// A scene ready to render, built from a [`SceneDesc`].
#[derive(Clone, Debug)]
pub struct Scene {
    pub primitives: Vec<Primitive>,
    pub materials: Vec<Material>,
    pub lights: Vec<Light>,
    /// Indices of primitives with an emissive material.
    pub emitters: Vec<u32>,
    pub camera: Camera,
    pub settings: RenderDesc,
    /// `objects[i] (type)` for each primitive, for messages and ray inspection.
    pub labels: Vec<String>,
    /// The spheres, tested four at a time.
    spheres: SpherePackets,
    /// Indices of every primitive that is not a sphere.
    others: Vec<u32>,
}

impl Scene {
    /// Builds the scene: resolves names, checks geometry (degenerate triangles and quads
    /// are refused with the file and line of the object).
    pub fn build(desc: &SceneDesc) -> Result<Scene, SceneError> {
        let err = |line: u32, message: String| SceneError::new(&desc.file, line, message);
        let settings = desc.render.clone();
        if settings.integrator == IntegratorKind::Path {
            return Err(err(0, "render.integrator \"path\" is not supported yet".into()));
        }
        if settings.area_lights {
            return Err(err(0, "render.area_lights is not supported yet".into()));
        }

        let texture = |field: &ColorDesc,
                       origin: &Origin,
                       path: String|
         -> Result<Texture, SceneError> {
            match field {
                ColorDesc::Rgb(c) => Ok(Texture::Constant(*c)),
                ColorDesc::Texture(name) => {
                    let t = desc.textures.iter().find(|t| &t.name == name).ok_or_else(|| {
                        err(origin.line_of(&path), format!("{path}: unknown texture \"{name}\""))
                    })?;
                    Ok(match t.kind {
                        TextureKind::Checker { scale, even, odd } => {
                            Texture::Checker { scale, even, odd }
                        }
                    })
                }
            }
        };

        let mut materials = Vec::with_capacity(desc.materials.len());
        for m in &desc.materials {
            let o = &m.origin;
            materials.push(match &m.kind {
                MaterialKind::Diffuse { albedo } => {
                    Material::Diffuse { albedo: texture(albedo, o, "albedo".into())? }
                }
                MaterialKind::Phong { albedo, specular, exponent } => Material::Phong {
                    albedo: texture(albedo, o, "albedo".into())?,
                    specular: *specular,
                    exponent: *exponent,
                },
                MaterialKind::Mirror { reflectance } => {
                    Material::Mirror { reflectance: texture(reflectance, o, "reflectance".into())? }
                }
                MaterialKind::Dielectric { ior, absorption } => {
                    Material::Dielectric { ior: *ior, absorption: *absorption }
                }
                MaterialKind::Emissive { radiance, two_sided } => {
                    Material::Emissive { radiance: *radiance, two_sided: *two_sided }
                }
            });
        }

        let mut primitives = Vec::with_capacity(desc.objects.len());
        let mut labels = Vec::with_capacity(desc.objects.len());
        for obj in &desc.objects {
            let o = &obj.origin;
            let at = |field: &str, what: &str| {
                err(o.line_of(field), format!("objects[{}].{field} {what}", o.index))
            };
            let (shape, kind) = match obj.shape {
                ShapeDesc::Sphere { center, radius } => {
                    (Shape::Sphere(Sphere::new(center, radius)), "sphere")
                }
                ShapeDesc::Plane { normal, offset } => {
                    (Shape::Plane(Plane::new(normal, offset)), "plane")
                }
                ShapeDesc::Triangle { vertices } => (
                    Shape::Triangle(Triangle::new(vertices).ok_or_else(|| {
                        at("vertices", "make a degenerate triangle (no area to float precision)")
                    })?),
                    "triangle",
                ),
                ShapeDesc::Quad { corner, edge_u, edge_v } => (
                    Shape::Quad(Quad::new(corner, edge_u, edge_v).ok_or_else(|| {
                        at("edge_v", "is parallel to edge_u or zero: the quad has no area")
                    })?),
                    "quad",
                ),
                ShapeDesc::Box { min, max } => (Shape::Box(AaBox::new(min, max)), "box"),
                ShapeDesc::Cylinder { base, top, radius } => (
                    Shape::Cylinder(Cylinder::new(base, top, radius).ok_or_else(|| {
                        at("top", "and base make a degenerate axis (zero or overflowing in f32)")
                    })?),
                    "cylinder",
                ),
                ShapeDesc::Torus { center, axis, major_radius, minor_radius } => (
                    Shape::Torus(
                        Torus::new(center, axis, major_radius, minor_radius)
                            .ok_or_else(|| at("minor_radius", "must be > 0 and < major_radius"))?,
                    ),
                    "torus",
                ),
                ShapeDesc::Fractal { kind: FractalKind::Menger, center, scale, iterations } => {
                    (
                        Shape::Fractal(Fractal::menger(center, scale, iterations).ok_or_else(
                            || at("iterations", "is out of range, or scale is not > 0"),
                        )?),
                        "fractal",
                    )
                }
            };
            let material =
                desc.materials.iter().position(|m| m.name == obj.material).ok_or_else(|| {
                    at("material", &format!("names no material: \"{}\"", obj.material))
                })?;
            primitives.push(Primitive { shape, material: material as u32 });
            labels.push(format!("objects[{}] ({kind})", o.index));
        }

        let lights = desc
            .lights
            .iter()
            .map(|l| match *l {
                LightDesc::Point { position, intensity } => Light::Point { position, intensity },
                LightDesc::Spot { position, direction, intensity, cone_angle, falloff_angle } => {
                    Light::Spot {
                        position,
                        direction,
                        intensity,
                        cos_inner: cone_angle.to_radians().cos(),
                        cos_outer: falloff_angle.to_radians().cos(),
                    }
                }
                LightDesc::Directional { direction, irradiance } => {
                    Light::Directional { direction, irradiance }
                }
            })
            .collect();

        let camera = Camera::new(&desc.camera, settings.width, settings.height);
        Ok(Scene::assemble(primitives, materials, lights, camera, settings, labels))
    }

    /// A scene from built parts: indexes emitters and packs the spheres.
    pub fn assemble(
        primitives: Vec<Primitive>,
        materials: Vec<Material>,
        lights: Vec<Light>,
        camera: Camera,
        settings: RenderDesc,
        labels: Vec<String>,
    ) -> Scene {
        let emitters = (0..primitives.len() as u32)
            .filter(|&i| {
                matches!(
                    materials[primitives[i as usize].material as usize],
                    Material::Emissive { .. }
                )
            })
            .collect();
        let spheres =
            SpherePackets::new(primitives.iter().enumerate().filter_map(|(i, p)| match &p.shape {
                Shape::Sphere(s) => Some((i as u32, s)),
                _ => None,
            }));
        let others = (0..primitives.len() as u32)
            .filter(|&i| !matches!(primitives[i as usize].shape, Shape::Sphere(_)))
            .collect();
        Scene { primitives, materials, lights, emitters, camera, settings, labels, spheres, others }
    }

    /// The closest hit with `0 < t < t_max`, leaving out the surface the ray starts from.
    /// `ray.d` must be unit length.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32, from: Leaving) -> Option<PrimHit> {
        let mut best: Option<PrimHit> = None;
        let mut t_max = t_max;
        self.spheres.intersect(ray, &mut t_max, from, &mut best);
        for &i in &self.others {
            let shape = &self.primitives[i as usize].shape;
            let hit = if i == from.prim {
                shape.intersect_leaving(ray, t_max, from.inward)
            } else {
                shape.intersect(ray, t_max)
            };
            if let Some(hit) = hit {
                t_max = hit.t;
                best = Some(PrimHit { prim: i, hit });
            }
        }
        best
    }

    /// Whether anything lies on the ray with `0 < t < t_max`; `ray.d` must be unit length.
    #[inline]
    pub fn occluded(&self, ray: &Ray, t_max: f32, from: Leaving) -> bool {
        self.spheres.occluded(ray, t_max, from)
            || self.others.iter().any(|&i| {
                let shape = &self.primitives[i as usize].shape;
                if i == from.prim {
                    shape.intersect_leaving(ray, t_max, from.inward).is_some()
                } else {
                    shape.intersect(ray, t_max).is_some()
                }
            })
    }

    /// The full surface record of a hit.
    #[inline]
    pub fn interaction(&self, ray: &Ray, hit: PrimHit) -> Interaction {
        let surface = self.primitives[hit.prim as usize].shape.surface(ray, &hit.hit);
        Interaction { prim: hit.prim, hit: hit.hit, surface }
    }

    /// A ray from a surface point along `dir`, its origin moved off the surface to the
    /// side `dir` goes.
    #[inline]
    pub fn spawn(&self, it: &Interaction, dir: Vec3) -> (Ray, Leaving) {
        let sp = &it.surface;
        let o = crate::math::offset_origin(sp.p, sp.p_err, sp.ng, dir);
        (Ray::new(o, dir), Leaving { prim: it.prim, inward: dir.dot(sp.ng) < 0.0 })
    }
}
