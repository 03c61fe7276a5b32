//! The built scene: immutable, `Send + Sync`, ready to be intersected.
//!
//! Stage 2 of the pipeline ([`crate::build`]) turns a [`SceneDesc`] into a [`Scene`]: names
//! become indices, geometry is checked (degenerate triangles and quads are refused with
//! their line) and precomputed. The scene answers two queries, the closest hit and any hit (for shadow
//! rays), which are kept separate so shadow rays stop at their first blocker.

use crate::accel::{Aggregate, Observer};
use crate::desc::{SceneDesc, SceneError};
use crate::geometry::{Hit, Shape, SurfacePoint};
use crate::ids::{MaterialId, PrimId};
use crate::light::{Light, SkyLight};
use crate::material::Material;
use crate::math::{Ray, Rgb, Vec3};
use crate::texture::{Sky, Texture};

/// One object: its geometry and its material.
#[derive(Clone, Debug)]
pub struct Primitive {
    pub shape: Shape,
    pub material: MaterialId,
}

pub use crate::accel::{Leaving, PrimHit};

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
    /// The environment of `[sky]`; `None` leaves `background_color`.
    pub sky: Option<Sky>,
    /// The radiance of rays that leave a scene without a sky (`[render] background`).
    /// It is part of the scene, not of the render settings: like an emitter, it decides
    /// what a ray carries, and the camera or sample count never change it.
    pub background_color: Rgb,
    /// What the queries search: every primitive's shape, made once by [`Scene::new`]
    /// (a change to `primitives` afterwards is not seen by it).
    accel: Aggregate,
    /// What each material reads of the textures, by [`crate::ids::MaterialId`], found
    /// once by [`Scene::new`] like `accel` (a change to `materials` or `textures`
    /// afterwards is not seen by it).
    pub(crate) material_reads: Vec<crate::texture::Reads>,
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
        let accel = Aggregate::new(primitives.iter().map(|p| &p.shape));
        let material_reads =
            materials.iter().map(|m| crate::texture::Reads::of(m, &textures)).collect();
        Scene {
            primitives,
            materials,
            textures,
            lights,
            sky_light: None,
            sky: None,
            background_color: Rgb::ZERO,
            accel,
            material_reads,
        }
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

    /// The aggregate the queries go through (for its statistics).
    pub fn aggregate(&self) -> &Aggregate {
        &self.accel
    }

    /// The closest hit with `0 < t < t_max`, leaving out the surface the ray starts from.
    /// `ray.d` must be unit length. Of two primitives at exactly the same distance, the one
    /// of the lower index wins (the aggregate's documentation gives the rule).
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32, from: Leaving) -> Option<PrimHit> {
        self.accel.intersect(ray, t_max, from)
    }

    /// [`Scene::intersect`], telling `obs` of the tree nodes it visits and the primitives
    /// it tests (a mesh its own nodes and triangles): the cost map and `--stats` count
    /// with it. `()` compiles to `intersect`.
    #[inline]
    pub fn intersect_observed<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        from: Leaving,
        obs: &mut O,
    ) -> Option<PrimHit> {
        self.accel.intersect_observed(ray, t_max, from, obs)
    }

    /// Whether anything lies on the ray with `0 < t < t_max`; `ray.d` must be unit length.
    #[inline]
    pub fn occluded(&self, ray: &Ray, t_max: f32, from: Leaving) -> bool {
        self.accel.occluded(ray, t_max, from)
    }

    /// [`Scene::occluded`], reporting to `obs` as [`Scene::intersect_observed`] does.
    #[inline]
    pub fn occluded_observed<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        from: Leaving,
        obs: &mut O,
    ) -> bool {
        self.accel.occluded_observed(ray, t_max, from, obs)
    }

    /// The closest hits of a packet of rays that all leave `from` (camera rays:
    /// [`Leaving::NOTHING`]): `hits[k]` is what [`Scene::intersect`] gives `rays[k]`
    /// (exact ties included: they go to the lower index). Made for blocks of camera rays, e.g. 4x4
    /// pixels: up to [`crate::accel::MAX_PACKET_RAYS`] rays are traced together, more in packets of
    /// that many; `rays` and `hits` should be as long (the shorter decides).
    #[inline]
    pub fn intersect_packet(
        &self,
        rays: &[Ray],
        t_max: f32,
        from: Leaving,
        hits: &mut [Option<PrimHit>],
    ) {
        self.accel.intersect_packet(rays, t_max, from, hits);
    }

    /// Whether each ray of a packet is blocked within `(0, t_max[k])`, leaving out the
    /// surface `from[k]` it starts from (shadow rays toward one light from the points of a
    /// pixel block, as [`Scene::spawn`] makes them): `blocked[k]` is what
    /// [`Scene::occluded`] gives. Packets as [`Scene::intersect_packet`].
    #[inline]
    pub fn occluded_packet(
        &self,
        rays: &[Ray],
        t_max: &[f32],
        from: &[Leaving],
        blocked: &mut [bool],
    ) {
        self.accel.occluded_packet(rays, t_max, from, blocked);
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
