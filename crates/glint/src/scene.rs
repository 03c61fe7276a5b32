//! The built scene: immutable, `Send + Sync`, ready to be intersected.
//!
//! Stage 2 of the pipeline turns a [`SceneDesc`] into a [`Scene`]: names become indices,
//! geometry is checked (degenerate triangles and quads are refused with their line) and
//! precomputed. The scene answers two queries, the closest hit and any hit (for shadow
//! rays), which are kept separate so shadow rays stop at their first blocker.

use crate::accel::{Bvh, SpherePackets};
use crate::camera::Camera;
use crate::desc::{
    ColorDesc, FractalKind, LightDesc, MaterialKind, Origin, RenderDesc, SceneDesc, SceneError,
    ShapeDesc, SkyKind, TextureDesc, TextureKind,
};
use crate::geometry::{
    AaBox, Cylinder, Fractal, Hit, Plane, Quad, Shape, Sphere, SurfacePoint, Torus, Triangle,
};
use crate::geometry::{Mesh, MeshTransform, NO_PART};
use crate::light::Light;
use crate::material::{Material, MetalLobe, RoughDielectricLobe};
use crate::math::{Ray, Rgb, Vec3};
use crate::obj::{self, ObjMesh};
use crate::texture::image::LoadError;
use crate::texture::{ImageTexture, Noise, Sky, Texture};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Above this many bounded primitives the scene is searched through a BVH; below it a
/// plain loop (with the spheres four at a time) is faster, and the lecture's scenes of a
/// handful of spheres stay on it.
pub const BVH_MIN_PRIMITIVES: usize = 8;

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
/// convex (torus, fractal) decide for themselves, in [`Shape::intersect_leaving`]. A mesh
/// is many flat triangles: a ray leaving one skips only that triangle ([`Hit::part`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Leaving {
    /// Index of the primitive, or `u32::MAX` for a camera ray.
    pub prim: u32,
    /// Whether the ray goes into the primitive (against its outward normal).
    pub inward: bool,
    /// The part of the primitive the ray leaves: a mesh's triangle slot, else 0.
    pub part: u32,
}

impl Leaving {
    /// A ray that starts on no surface.
    pub const NOTHING: Leaving = Leaving { prim: u32::MAX, inward: false, part: NO_PART };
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
    /// The planes, unbounded, apart from the rest so their test is a tight loop.
    planes: Vec<(u32, Plane)>,
    /// Indices of every primitive that is neither a sphere nor a plane.
    others: Vec<u32>,
    /// The environment of `[sky]`; `None` leaves `settings.background`.
    pub sky: Option<Sky>,
    /// The normal map of each material, by material index (missing entries: none).
    pub normal_maps: Vec<Option<Texture>>,
    /// The BVH over the bounded primitives, when there are more than
    /// [`BVH_MIN_PRIMITIVES`]; `spheres` and `others` are then not used.
    accel: Option<SceneBvh>,
}

/// A BVH over a scene's bounded primitives (each mesh one item, with a BVH of its own),
/// and the unbounded ones (planes) on a side list.
#[derive(Clone, Debug)]
struct SceneBvh {
    /// Its `order` holds primitive indices, so a leaf slot names a primitive directly.
    bvh: Bvh,
    /// Primitives without bounds (planes), tested one by one before the tree.
    unbounded: Vec<u32>,
}

impl Scene {
    /// Builds the scene: resolves names, checks geometry (degenerate triangles and quads
    /// are refused with the file and line of the object).
    pub fn build(desc: &SceneDesc) -> Result<Scene, SceneError> {
        let err = |line: u32, message: String| SceneError::new(&desc.file, line, message);
        let settings = desc.render.clone();

        // Every texture once, images read from disk here (relative to the scene file).
        let dir = desc.file.parent().unwrap_or(Path::new(""));
        let textures = desc
            .textures
            .iter()
            .map(|t| build_texture(desc, dir, t))
            .collect::<Result<Vec<_>, _>>()?;
        let texture =
            |field: &ColorDesc, origin: &Origin, path: String| -> Result<Texture, SceneError> {
                match field {
                    ColorDesc::Rgb(c) => Ok(Texture::Constant(*c)),
                    ColorDesc::Texture(name) => {
                        let i = desc.textures.iter().position(|t| &t.name == name).ok_or_else(
                            || {
                                err(
                                    origin.line_of(&path),
                                    format!("{path}: unknown texture \"{name}\""),
                                )
                            },
                        )?;
                        Ok(textures[i].clone())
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
                // ISSUE-10 SEAM: roughness 0 is exactly the smooth material (the format says
                // so), and is built as it so that both integrators treat it as a delta lobe.
                MaterialKind::Metal { reflectance, roughness } => {
                    let reflectance = texture(reflectance, o, "reflectance".into())?;
                    if *roughness == 0.0 {
                        Material::Mirror { reflectance }
                    } else {
                        Material::Metal { reflectance, lobe: MetalLobe::new(*roughness) }
                    }
                }
                MaterialKind::RoughDielectric { ior, roughness } => {
                    if *roughness == 0.0 {
                        Material::Dielectric { ior: *ior, absorption: Rgb::ZERO }
                    } else {
                        Material::RoughDielectric {
                            lobe: RoughDielectricLobe::new(*ior, *roughness),
                        }
                    }
                }
            });
        }

        // Normal maps are read again without sRGB decoding: they hold vectors, not colours.
        let mut normal_maps = Vec::with_capacity(desc.materials.len());
        for m in &desc.materials {
            normal_maps.push(match &m.normal_map {
                None => None,
                Some(name) => {
                    let Some(t) = desc.textures.iter().find(|t| &t.name == name) else {
                        let line = m.origin.line_of("normal_map");
                        let message = format!(
                            "materials[{}].normal_map: unknown texture \"{name}\"",
                            m.origin.index
                        );
                        return Err(err(line, message));
                    };
                    Some(build_image_texture(desc, dir, t, false)?)
                }
            });
        }

        let mut objs = ObjCache::default();
        let mut primitives = Vec::with_capacity(desc.objects.len());
        let mut labels = Vec::with_capacity(desc.objects.len());
        for obj in &desc.objects {
            let o = &obj.origin;
            let at = |field: &str, what: &str| {
                err(o.line_of(field), format!("objects[{}].{field} {what}", o.index))
            };
            // ISSUE-10 SEAM: a glTF mesh becomes one primitive per (node, primitive,
            // material), its materials appended to the scene's unless the object names one.
            // An OBJ without `material` takes its MTL materials the same way.
            let file_asset = match obj.shape {
                ShapeDesc::Mesh { ref path, .. } if crate::asset::is_gltf(path) => {
                    let line = o.line_of("path");
                    Some(
                        crate::asset::gltf::load_cached(&dir.join(path))
                            .map_err(|e| err(line, format!("objects[{}].path: {e}", o.index)))?,
                    )
                }
                ShapeDesc::Mesh { ref path, .. } if obj.material.is_empty() => {
                    let mesh =
                        objs.load(&desc.file, path).map_err(|e| obj_error(desc, o, path, e))?;
                    let line = o.line_of("path");
                    crate::obj_mtl::obj_asset(&dir.join(path), &mesh)
                        .map_err(|e| err(line, format!("objects[{}].path: {e}", o.index)))?
                        .map(Arc::new)
                }
                _ => None,
            };
            if let ShapeDesc::Mesh { translate, scale, rotate_y, .. } = obj.shape
                && let Some(asset) = file_asset
            {
                let own = if obj.material.is_empty() {
                    None
                } else {
                    Some(desc.materials.iter().position(|m| m.name == obj.material).ok_or_else(
                        || at("material", &format!("names no material: \"{}\"", obj.material)),
                    )? as u32)
                };
                let transform = MeshTransform { scale, rotate_y, translate };
                let parts = crate::asset::to_glint::to_glint(&asset, &transform, own.is_some());
                let base = materials.len() as u32;
                materials.extend(parts.materials);
                normal_maps.resize(base as usize, None);
                normal_maps.extend(parts.normal_maps);
                for (mesh, m, label) in parts.meshes {
                    primitives.push(Primitive {
                        shape: Shape::Mesh(Arc::new(mesh)),
                        material: own.unwrap_or_else(|| base + m),
                    });
                    labels.push(format!("objects[{}] (mesh {label})", o.index));
                }
                continue;
            }
            if obj.material.is_empty() {
                return Err(at(
                    "type",
                    "needs a material: its file has none (only glTF files and OBJ files with \
                     MTL materials carry their own)",
                ));
            }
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
                ShapeDesc::Mesh { ref path, translate, scale, rotate_y } => {
                    let obj =
                        objs.load(&desc.file, path).map_err(|e| obj_error(desc, o, path, e))?;
                    let transform = MeshTransform { scale, rotate_y, translate };
                    (Shape::Mesh(Arc::new(Mesh::from_obj(&obj, &transform))), "mesh")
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

        let sky = match &desc.sky {
            None => None,
            Some(sky) => Some(match &sky.kind {
                SkyKind::Gradient { zenith, horizon } => {
                    Sky::Gradient { zenith: *zenith, horizon: *horizon }
                }
                SkyKind::Image { path, scale } => {
                    let line = sky.origin.line_of("image");
                    let image = crate::texture::image::load(&dir.join(path), true)
                        .map_err(|e| load_error(desc, line, "sky.image", path, e))?;
                    Sky::Image { image: Arc::new(image), scale: *scale }
                }
            }),
        };

        let camera = Camera::new(&desc.camera, settings.width, settings.height);
        let mut scene = Scene::assemble(primitives, materials, lights, camera, settings, labels);
        scene.sky = sky;
        scene.normal_maps = normal_maps;
        Ok(scene)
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
        let planes = primitives
            .iter()
            .enumerate()
            .filter_map(|(i, p)| match &p.shape {
                Shape::Plane(plane) => Some((i as u32, plane.clone())),
                _ => None,
            })
            .collect();
        let others = (0..primitives.len() as u32)
            .filter(|&i| {
                !matches!(primitives[i as usize].shape, Shape::Sphere(_) | Shape::Plane(_))
            })
            .collect();
        let bounded = primitives.iter().filter(|p| p.shape.bounds().is_some()).count();
        let mut scene = Scene {
            primitives,
            materials,
            lights,
            emitters,
            camera,
            settings,
            labels,
            spheres,
            planes,
            others,
            sky: None,
            normal_maps: Vec::new(),
            accel: None,
        };
        scene.set_bvh(bounded > BVH_MIN_PRIMITIVES);
        scene
    }

    /// The radiance of a ray that leaves the scene along unit direction `d`: the sky if
    /// there is one, else `settings.background`.
    #[inline]
    pub fn background(&self, d: Vec3) -> Rgb {
        match &self.sky {
            Some(sky) => sky.radiance(d),
            None => self.settings.background,
        }
    }

    /// Switches the BVH over the primitives on or off (it is on by default above
    /// [`BVH_MIN_PRIMITIVES`] bounded primitives). Both ways give the same hits: this is
    /// for tests and for measuring what the BVH buys.
    pub fn set_bvh(&mut self, on: bool) {
        self.accel = on.then(|| {
            let (mut bounds, mut unbounded) = (Vec::new(), Vec::new());
            let mut index = Vec::new();
            for (i, p) in self.primitives.iter().enumerate() {
                match p.shape.bounds() {
                    Some(b) => {
                        bounds.push(b);
                        index.push(i as u32);
                    }
                    None => unbounded.push(i as u32),
                }
            }
            let mut bvh = Bvh::build(&bounds);
            // Leaves then name primitives directly.
            for slot in &mut bvh.order {
                *slot = index[*slot as usize];
            }
            // An empty mesh has empty bounds and so no place in the tree: it cannot be hit.
            SceneBvh { bvh, unbounded }
        });
    }

    /// Whether the queries go through a BVH.
    pub fn has_bvh(&self) -> bool {
        self.accel.is_some()
    }

    /// Primitive `i`'s hit, leaving out the surface the ray starts from.
    #[inline(always)]
    fn hit_prim(&self, i: u32, ray: &Ray, t_max: f32, from: Leaving) -> Option<Hit> {
        let shape = &self.primitives[i as usize].shape;
        if i != from.prim {
            return shape.intersect(ray, t_max);
        }
        match shape {
            Shape::Mesh(m) => m.intersect(ray, t_max, from.part),
            _ => shape.intersect_leaving(ray, t_max, from.inward),
        }
    }

    /// Whether primitive `i` blocks the ray, leaving out the surface it starts from.
    #[inline(always)]
    fn blocks(&self, i: u32, ray: &Ray, t_max: f32, from: Leaving) -> bool {
        let shape = &self.primitives[i as usize].shape;
        let skip = if i == from.prim { from.part } else { NO_PART };
        match shape {
            Shape::Mesh(m) => m.occluded(ray, t_max, skip),
            _ if i != from.prim => shape.intersect(ray, t_max).is_some(),
            _ => shape.intersect_leaving(ray, t_max, from.inward).is_some(),
        }
    }

    /// The closest hit with `0 < t < t_max`, leaving out the surface the ray starts from.
    /// `ray.d` must be unit length.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32, from: Leaving) -> Option<PrimHit> {
        let mut best: Option<PrimHit> = None;
        let mut t_max = t_max;
        let (linear, accel) = match &self.accel {
            Some(a) => (&a.unbounded, Some(&a.bvh)),
            None => {
                self.spheres.intersect(ray, &mut t_max, from, &mut best);
                for (i, plane) in &self.planes {
                    // A ray cannot hit the plane it leaves.
                    if *i != from.prim
                        && let Some(hit) = plane.intersect(ray, t_max)
                    {
                        t_max = hit.t;
                        best = Some(PrimHit { prim: *i, hit });
                    }
                }
                (&self.others, None)
            }
        };
        for &i in linear {
            if let Some(hit) = self.hit_prim(i, ray, t_max, from) {
                t_max = hit.t;
                best = Some(PrimHit { prim: i, hit });
            }
        }
        if let Some(bvh) = accel {
            bvh.intersect(ray, t_max, |slot, t_max| {
                let i = bvh.order[slot as usize];
                let hit = self.hit_prim(i, ray, t_max, from)?;
                best = Some(PrimHit { prim: i, hit });
                Some(hit.t)
            });
        }
        best
    }

    /// Whether anything lies on the ray with `0 < t < t_max`; `ray.d` must be unit length.
    #[inline]
    pub fn occluded(&self, ray: &Ray, t_max: f32, from: Leaving) -> bool {
        match &self.accel {
            Some(a) => {
                a.unbounded.iter().any(|&i| self.blocks(i, ray, t_max, from))
                    || a.bvh.occluded(ray, t_max, |slot, t_max| {
                        self.blocks(a.bvh.order[slot as usize], ray, t_max, from)
                    })
            }
            None => {
                self.spheres.occluded(ray, t_max, from)
                    || self
                        .planes
                        .iter()
                        .any(|(i, plane)| *i != from.prim && plane.intersect(ray, t_max).is_some())
                    || self.others.iter().any(|&i| self.blocks(i, ray, t_max, from))
            }
        }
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
        let inward = dir.dot(sp.ng) < 0.0;
        (Ray::new(o, dir), Leaving { prim: it.prim, inward, part: it.hit.part })
    }
}

/// The scene error for an OBJ that could not be had.
fn obj_error(desc: &SceneDesc, o: &Origin, path: &Path, e: ObjLoadError) -> SceneError {
    match e {
        ObjLoadError::Read(e) => SceneError::new(
            &desc.file,
            o.line_of("path"),
            format!("objects[{}].path: cannot read {:?}: {e}", o.index, path.display().to_string()),
        ),
        ObjLoadError::Obj(file, e) => SceneError::new(file, e.line, e.message),
    }
}

/// Why a mesh's OBJ could not be had.
enum ObjLoadError {
    Read(std::io::Error),
    /// The OBJ file (as resolved) and where it is wrong.
    Obj(PathBuf, obj::ObjError),
}

/// OBJ files read so far in one build, so that a mesh used by several objects is read
/// once.
#[derive(Default)]
struct ObjCache {
    files: HashMap<PathBuf, Arc<ObjMesh>>,
}

impl ObjCache {
    /// The OBJ at `path`, relative to the directory of the scene file `scene`.
    fn load(&mut self, scene: &Path, path: &Path) -> Result<Arc<ObjMesh>, ObjLoadError> {
        let full = match scene.parent() {
            Some(dir) => dir.join(path),
            None => path.to_path_buf(),
        };
        if let Some(obj) = self.files.get(&full) {
            return Ok(obj.clone());
        }
        let bytes = std::fs::read(&full).map_err(ObjLoadError::Read)?;
        let text = String::from_utf8_lossy(&bytes);
        let obj = Arc::new(
            obj::parse(&text, obj::Records::All).map_err(|e| ObjLoadError::Obj(full.clone(), e))?,
        );
        self.files.insert(full, obj.clone());
        Ok(obj)
    }
}

/// A `[[textures]]` entry as a texture, reading its image if it has one (sRGB-decoded).
fn build_texture(desc: &SceneDesc, dir: &Path, t: &TextureDesc) -> Result<Texture, SceneError> {
    Ok(match &t.kind {
        TextureKind::Checker { scale, even, odd } => {
            Texture::Checker { scale: *scale, even: *even, odd: *odd }
        }
        TextureKind::Image { .. } => build_image_texture(desc, dir, t, true)?,
        TextureKind::Noise { kind, scale, low, high } => {
            Texture::Noise(Noise { kind: *kind, scale: *scale, low: *low, high: *high })
        }
    })
}

/// An image texture entry read from disk; `srgb` decodes 8- and 16-bit files to linear.
fn build_image_texture(
    desc: &SceneDesc,
    dir: &Path,
    t: &TextureDesc,
    srgb: bool,
) -> Result<Texture, SceneError> {
    let TextureKind::Image { path, wrap, filter, scale } = &t.kind else {
        // The parser lets only image textures be normal maps; a scene built in code may not.
        let line = t.origin.line_of("type");
        return Err(SceneError::new(
            &desc.file,
            line,
            format!("textures[{}].type must be \"image\" for a normal map", t.origin.index),
        ));
    };
    let field = format!("textures[{}].path", t.origin.index);
    let line = t.origin.line_of("path");
    let image = crate::texture::image::load(&dir.join(path), srgb)
        .map_err(|e| load_error(desc, line, &field, path, e))?;
    Ok(Texture::Image(ImageTexture::new(image, *wrap, *filter, *scale)))
}

/// `FILE:LINE: FIELD: cannot read "PATH": REASON` and its decoding and size variants.
fn load_error(desc: &SceneDesc, line: u32, field: &str, path: &str, e: LoadError) -> SceneError {
    let message = match e {
        LoadError::Read(why) => format!("{field}: cannot read {path:?}: {why}"),
        LoadError::Decode(why) => format!("{field}: cannot decode {path:?}: {why}"),
        LoadError::Size(why) => format!("{field}: {path:?} {why}"),
    };
    SceneError::new(&desc.file, line, message)
}
