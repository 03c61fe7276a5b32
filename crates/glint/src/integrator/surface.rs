//! The one place a hit becomes something to shade, for every integrator: the side the ray
//! arrived from, the shading normal (a smooth mesh's interpolated one, tilted by the
//! material's normal map), the geometric normal for ray offsets, the texture lookup
//! point, and from them the material's [`Bsdf`].

use crate::material::{Bsdf, Material, reflect};
use crate::math::{Frame, Ray, Vec3};
use crate::scene::{Interaction, Leaving, PrimHit, Scene};
use crate::texture::{Cone, TexCoord, shading_normal_reading, tex_coord_reading};

/// A hit prepared for shading.
#[derive(Clone, Copy, Debug)]
pub struct Surface {
    pub it: Interaction,
    /// Unit direction toward where the ray came from.
    pub wo: Vec3,
    /// Whether `wo` is on the geometric front (outside a closed shape).
    pub front: bool,
    /// The geometric normal turned to the side of `wo`.
    pub ng: Vec3,
    /// The interpolated shading normal on the side of `wo`; `ng` where it faces away from
    /// the viewer (a smooth mesh seen near its silhouette).
    pub n: Vec3,
    /// The shading frame: `z` is `n` tilted by the material's normal map (where the tilt
    /// keeps `wo` above it, else `n`).
    pub frame: Frame,
    /// Where the material's textures are read.
    pub tc: TexCoord,
}

impl Surface {
    /// The surface of `hit`, reached along `ray` (unit direction) with footprint `cone`.
    ///
    /// Out of line on purpose: inlined, the record (about 190 bytes) was built in one
    /// stack slot and copied to its caller's by a `memcpy` call at every hit; called, it is
    /// written straight into the caller's slot. Callgrind, the frame bench's warm-up and
    /// one frame of `scenes/default.toml`: 1,065.7 M -> 1,034.5 M instructions.
    #[inline(never)]
    pub fn new(scene: &Scene, ray: &Ray, hit: PrimHit, cone: Cone) -> Surface {
        // The material is looked up once for the surface record, the lookup point and
        // the normal map.
        let reads = scene.material_reads(scene.primitives[hit.prim.index()].material);
        let it = scene.interaction_reading(ray, hit, &reads);
        let wo = -ray.d;
        let sp = &it.surface;
        let front = sp.ng.dot(wo) > 0.0;
        let ng = if front { sp.ng } else { -sp.ng };
        let ns = if front { sp.ns } else { -sp.ns };
        let n = if ns.dot(wo) > 0.0 { ns } else { ng };
        let tc = tex_coord_reading(&it, ray.d, cone, &reads);
        let shading = shading_normal_reading(&it, &tc, n, wo, reads.normal_map);
        Surface { it, wo, front, ng, n, frame: Frame::from_z(shading), tc }
    }

    /// The material of the primitive hit.
    #[inline]
    pub fn material<'a>(&self, scene: &'a Scene) -> &'a Material {
        &scene.materials[scene.primitives[self.it.prim.index()].material.index()]
    }

    /// The BSDF here; `None` on an emitter.
    #[inline]
    pub fn bsdf(&self, scene: &Scene) -> Option<Bsdf> {
        self.material(scene).bsdf(&scene.textures, self.frame, &self.tc, self.front)
    }

    /// The direction to trace for a sampled reflection `wi`: a normal map can tilt the
    /// shading normal so far that the mirrored ray would go into the surface; it is then
    /// mirrored about `n` (the untilted shading normal) instead.
    #[inline]
    pub fn guard_reflection(&self, wi: Vec3, transmitted: bool) -> Vec3 {
        if transmitted || wi.dot(self.n) > 0.0 { wi } else { reflect(self.wo, self.n) }
    }

    /// A ray from this point along `dir`, off the surface to the side `dir` goes.
    #[inline]
    pub fn spawn(&self, scene: &Scene, dir: Vec3) -> (Ray, Leaving) {
        scene.spawn(&self.it, dir)
    }
}
