//! The built scene: immutable, `Send + Sync`, ready to be intersected.
//!
//! Stage 2 of the pipeline ([`crate::build`]) turns a [`SceneDesc`] into a [`Scene`]: names
//! become indices, geometry is checked (degenerate triangles and quads are refused with
//! their line) and precomputed. The scene answers two queries, the closest hit and any hit (for shadow
//! rays), which are kept separate so shadow rays stop at their first blocker.

use crate::accel::{Bvh, SpherePackets};
use crate::desc::{SceneDesc, SceneError};
use crate::geometry::{Hit, NO_PART, Plane, Shape, SurfacePoint};
use crate::ids::{MaterialId, PrimId};
use crate::light::{Light, SkyLight};
use crate::material::Material;
use crate::math::{Ray, Rgb, Vec3};
use crate::texture::{Sky, Texture};

/// Above this many bounded primitives the scene is searched through a BVH; below it a
/// plain loop (with the spheres four at a time) is faster, and the lecture's scenes of a
/// handful of spheres stay on it.
pub const BVH_MIN_PRIMITIVES: usize = 8;

/// One object: its geometry and its material.
#[derive(Clone, Debug)]
pub struct Primitive {
    pub shape: Shape,
    pub material: MaterialId,
}

/// The surface a ray starts from, so the scene can leave it out: a ray cannot hit the flat
/// primitive it leaves, and a ray leaving a closed primitive inward can only hit it where
/// it exits. This is exact at any scale; the origin offset of [`crate::math::offset_origin`]
/// then only has to clear *other* primitives touching the point. Shapes that are not
/// convex (torus, fractal) decide for themselves, in [`Shape::intersect_leaving`]. A mesh
/// is many flat triangles: a ray leaving one skips only that triangle ([`Hit::part`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Leaving {
    /// The primitive, or [`PrimId::NONE`] for a camera ray.
    pub prim: PrimId,
    /// Whether the ray goes into the primitive (against its outward normal).
    pub inward: bool,
    /// The part of the primitive the ray leaves: a mesh's triangle slot, else 0.
    pub part: u32,
}

impl Leaving {
    /// A ray that starts on no surface.
    pub const NOTHING: Leaving = Leaving { prim: PrimId::NONE, inward: false, part: NO_PART };
}

/// A ray's closest hit: which primitive, and where on it.
#[derive(Clone, Copy, Debug)]
pub struct PrimHit {
    pub prim: PrimId,
    pub hit: Hit,
}

/// Everything about a hit that shading needs, computed once for the winning hit.
#[derive(Clone, Copy, Debug)]
pub struct Interaction {
    pub prim: PrimId,
    pub hit: Hit,
    pub surface: SurfacePoint,
}

/// A scene ready to render, built from a [`SceneDesc`].
#[derive(Clone, Debug)]
pub struct Scene {
    pub primitives: Vec<Primitive>,
    pub materials: Vec<Material>,
    /// Every texture the materials read, by [`crate::ids::TextureId`]: the file's
    /// `[[textures]]` first (in file order), then constant colours, normal maps and the
    /// textures of model files as the materials are built.
    pub textures: Vec<Texture>,
    /// Every light: the file's point, spot and directional lights in order, then one area
    /// light per emissive primitive that can be sampled (in primitive order), then the sky
    /// (see [`Scene::set_sky`]).
    pub lights: Vec<Light>,
    /// Index in `lights` of the sky's light, if there is one.
    sky_light: Option<usize>,
    /// The spheres, tested four at a time.
    spheres: SpherePackets,
    /// The planes, unbounded, apart from the rest so their test is a tight loop.
    planes: Vec<(PrimId, Plane)>,
    /// Indices of every primitive that is neither a sphere nor a plane.
    others: Vec<PrimId>,
    /// The environment of `[sky]`; `None` leaves `background_color`.
    pub sky: Option<Sky>,
    /// The radiance of rays that leave a scene without a sky (`[render] background`).
    /// It is part of the scene, not of the render settings: like an emitter, it decides
    /// what a ray carries, and the camera or sample count never change it.
    pub background_color: Rgb,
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
    unbounded: Vec<PrimId>,
}

impl Scene {
    /// Builds the scene (stage 2, [`crate::build`]): resolves names, reads textures and
    /// OBJ files, checks geometry (degenerate triangles and quads are refused with the
    /// file and line of the object).
    pub fn build(desc: &SceneDesc) -> Result<Scene, SceneError> {
        crate::build::build(desc)
    }

    /// The scene of these tables (stage 2 makes them, [`crate::build`]), with what the
    /// queries derive from them: the sphere packets, the plane list and the BVH. The
    /// lights are taken as they are, area lights included.
    pub fn new(
        primitives: Vec<Primitive>,
        materials: Vec<Material>,
        textures: Vec<Texture>,
        lights: Vec<Light>,
    ) -> Scene {
        let spheres =
            SpherePackets::new(primitives.iter().enumerate().filter_map(|(i, p)| match &p.shape {
                Shape::Sphere(s) => Some((i as u32, s)),
                _ => None,
            }));
        let planes = primitives
            .iter()
            .enumerate()
            .filter_map(|(i, p)| match &p.shape {
                Shape::Plane(plane) => Some((PrimId(i as u32), plane.clone())),
                _ => None,
            })
            .collect();
        let others = (0..primitives.len() as u32)
            .map(PrimId)
            .filter(|&i| !matches!(primitives[i.index()].shape, Shape::Sphere(_) | Shape::Plane(_)))
            .collect();
        let bounded = primitives.iter().filter(|p| p.shape.bounds().is_some()).count();
        let mut scene = Scene {
            primitives,
            materials,
            textures,
            lights,
            sky_light: None,
            spheres,
            planes,
            others,
            sky: None,
            background_color: Rgb::ZERO,
            accel: None,
        };
        scene.set_bvh(bounded > BVH_MIN_PRIMITIVES);
        scene
    }

    /// Sets the environment (`None`: `background_color`), and the light that samples it.
    pub fn set_sky(&mut self, sky: Option<Sky>) {
        if let Some(i) = self.sky_light.take() {
            self.lights.remove(i);
        }
        if let Some(light) = sky.clone().and_then(SkyLight::new) {
            self.sky_light = Some(self.lights.len());
            self.lights.push(Light::Sky(light));
        }
        self.sky = sky;
    }

    /// The sky's light, if the scene has a sky that is not black.
    #[inline]
    pub fn sky_light(&self) -> Option<&SkyLight> {
        match self.sky_light.map(|i| &self.lights[i]) {
            Some(Light::Sky(s)) => Some(s),
            _ => None,
        }
    }

    /// The radiance of a ray that leaves the scene along unit direction `d`: the sky if
    /// there is one, else `background_color`.
    #[inline]
    pub fn background(&self, d: Vec3) -> Rgb {
        match &self.sky {
            Some(sky) => sky.radiance(d),
            None => self.background_color,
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
                    None => unbounded.push(PrimId(i as u32)),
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
    fn hit_prim(&self, i: PrimId, ray: &Ray, t_max: f32, from: Leaving) -> Option<Hit> {
        let shape = &self.primitives[i.index()].shape;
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
    fn blocks(&self, i: PrimId, ray: &Ray, t_max: f32, from: Leaving) -> bool {
        let shape = &self.primitives[i.index()].shape;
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
                let i = PrimId(bvh.order[slot as usize]);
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
                        self.blocks(PrimId(a.bvh.order[slot as usize]), ray, t_max, from)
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

    /// The closest hits of up to [`crate::accel::MAX_PACKET_RAYS`] rays that all leave
    /// `from` (camera rays leave nothing): `hits[k]` is exactly what
    /// [`Scene::intersect`] gives `rays[k]`.
    pub fn intersect_packet(
        &self,
        rays: &[Ray],
        t_max: f32,
        from: Leaving,
        hits: &mut [Option<PrimHit>],
    ) {
        for (ray, hit) in rays.iter().zip(hits) {
            *hit = self.intersect(ray, t_max, from);
        }
    }

    /// Whether each of up to [`crate::accel::MAX_PACKET_RAYS`] rays is blocked before its
    /// `t_max[k]`, leaving `from[k]`: `blocked[k]` is exactly [`Scene::occluded`]'s answer.
    pub fn occluded_packet(
        &self,
        rays: &[Ray],
        t_max: &[f32],
        from: &[Leaving],
        blocked: &mut [bool],
    ) {
        for (k, b) in blocked.iter_mut().enumerate().take(rays.len()) {
            *b = self.occluded(&rays[k], t_max[k], from[k]);
        }
    }

    /// The surface record of a hit: position, error bound and normals always; the uv
    /// frame (texture coordinates and their tangents) only where the material reads it
    /// through a texture or a normal map, since on curved shapes it costs trigonometry
    /// that most hits never use. Elsewhere `uv`, `dpdu` and `dpdv` are zero.
    #[inline]
    pub fn interaction(&self, ray: &Ray, hit: PrimHit) -> Interaction {
        let reads = self.material_reads(self.primitives[hit.prim.index()].material);
        self.interaction_reading(ray, hit, &reads)
    }

    /// [`Scene::interaction`] with what the material reads already known.
    #[inline]
    pub fn interaction_reading(
        &self,
        ray: &Ray,
        hit: PrimHit,
        reads: &crate::texture::MaterialReads,
    ) -> Interaction {
        let shape = &self.primitives[hit.prim.index()].shape;
        let mut surface = shape.surface_geometry(ray, &hit.hit);
        if reads.any() {
            let (uv, dpdu, dpdv) = shape.uv_frame(&surface, &hit.hit);
            surface = surface.with_uv(uv, dpdu, dpdv);
        }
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
