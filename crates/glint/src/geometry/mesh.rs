//! A triangle mesh with its own BVH: the `"mesh"` object of the scene format and the
//! geometry of `glint bench`.
//!
//! The triangles are stored compactly, three world-space vertices each (48 bytes, SIMD
//! aligned), in the leaf order of the BVH, so that a leaf reads consecutive memory. A
//! hit's [`Hit::part`] is that slot; [`Mesh::file_index`] turns it back into the
//! triangle's index in the OBJ (after fanning). Shading data (vertex normals, texture
//! coordinates) is kept as index triples per slot into shared arrays.
//!
//! Every triangle is tested with the watertight test of [`RayTri`]. Triangles with a
//! non-finite vertex are left out; degenerate ones (no area) stay but are never hit.

use super::alpha_mask::{AlphaMask, MaskFilter};
use super::{Hit, RayTri, SurfacePoint};
use crate::accel::{
    AllHits, BuildQuality, Bvh, HitFilter, Isa, MAX_PACKET_RAYS, Observer, TriPacket, WideBvh,
    tie_bound,
};
use crate::math::{Aabb, Ray, Vec3, gamma};
use crate::obj::{self, ObjMesh};
use glam::Vec2;
use std::fmt;
use std::sync::Arc;

/// "Skip no triangle", for [`Mesh::intersect`] and [`Mesh::occluded`].
pub const NO_PART: u32 = u32::MAX;

/// The BVH quality of scene and benchmark meshes ([`Mesh::from_triangles`],
/// [`Mesh::from_obj`]): binned SAH, which builds as fast as Embree's default. Spatial
/// splits ([`Mesh::from_triangles_with`]) trace Sponza's primary rays with 40% fewer
/// triangle tests but build several times slower.
pub const MESH_QUALITY: BuildQuality = BuildQuality::Sah;

/// How a mesh's vertices are placed in the scene: scale, then rotate about +y, then
/// translate (the scene format's order).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshTransform {
    /// Per-axis factors, each > 0.
    pub scale: Vec3,
    /// Degrees, right-handed about +y: a positive angle turns +x toward -z.
    pub rotate_y: f32,
    pub translate: Vec3,
}

impl MeshTransform {
    /// Leaves every vertex where it is, bit for bit.
    pub const IDENTITY: MeshTransform =
        MeshTransform { scale: Vec3::ONE, rotate_y: 0.0, translate: Vec3::ZERO };

    /// `(cos, sin)` of the rotation.
    fn rotation(&self) -> (f32, f32) {
        let r = self.rotate_y.to_radians();
        (r.cos(), r.sin())
    }

    fn point(&self, p: Vec3, (c, s): (f32, f32)) -> Vec3 {
        let q = p * self.scale;
        Vec3::new(q.x * c + q.z * s, q.y, q.z * c - q.x * s) + self.translate
    }

    /// Normals transform by the inverse transpose: divide by the scale, rotate alike.
    fn normal(&self, n: Vec3, (c, s): (f32, f32)) -> Vec3 {
        let q = n / self.scale;
        Vec3::new(q.x * c + q.z * s, q.y, q.z * c - q.x * s).normalize_or_zero()
    }
}

/// A triangle mesh, ready to intersect.
#[derive(Clone, Default, PartialEq)]
pub struct Mesh {
    /// World-space vertices of each triangle, in BVH slot order.
    tris: Vec<[Vec3; 3]>,
    /// The tree; its [`Bvh::order`] is the OBJ (file order) index of the triangle at each
    /// slot.
    bvh: Bvh,
    /// Distinct triangles: fewer than the slots where spatial splits name a triangle in
    /// more than one leaf.
    triangles: usize,
    /// Unit world-space vertex normals, and per slot the three indices into them; empty
    /// when no triangle has normals at all. A triangle without them has [`obj::NONE`].
    normals: Vec<Vec3>,
    normal_idx: Vec<[u32; 3]>,
    uvs: Vec<Vec2>,
    uv_idx: Vec<[u32; 3]>,
    area: f32,
    /// How `intersect` and `occluded` traverse, and the wide tree they use.
    traversal: Traversal,
    wide: Wide,
    /// Per slot, the first slot of the same triangle, where spatial splits name some
    /// triangles in several leaves (empty otherwise): the wide tree's packets name every
    /// copy by its first slot, so that skipping the triangle a ray leaves skips all its
    /// copies.
    first_copy: Vec<u32>,
    /// An alpha cut-out (glTF MASK, MTL `map_d`): hits on its holes do not count. `None`
    /// for nearly every mesh, whose queries then run the unfiltered traversal.
    alpha: Option<Arc<AlphaMask>>,
}

/// How a mesh's queries traverse its triangles: the binary BVH with one triangle at a time
/// (the reference), or a BVH4 or BVH8 with packed triangles on one instruction set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Traversal {
    Binary,
    Bvh4(Isa),
    Bvh8(Isa),
}

impl Default for Traversal {
    fn default() -> Self {
        Traversal::best()
    }
}

impl Traversal {
    /// The fastest on this CPU: BVH8 where registers hold 8 floats, else BVH4.
    pub fn best() -> Traversal {
        let isa = Isa::best();
        if isa.width() == 8 { Traversal::Bvh8(isa) } else { Traversal::Bvh4(isa) }
    }

    /// Every traversal this CPU can run.
    pub fn supported() -> Vec<Traversal> {
        let isas = Isa::ALL.into_iter().filter(|i| i.supported());
        std::iter::once(Traversal::Binary)
            .chain(isas.flat_map(|i| [Traversal::Bvh4(i), Traversal::Bvh8(i)]))
            .collect()
    }

    /// `binary`, `bvh4-ISA` or `bvh8-ISA` (ISA as [`Isa::name`] writes it).
    pub fn name(&self) -> String {
        match self {
            Traversal::Binary => "binary".into(),
            Traversal::Bvh4(i) => format!("bvh4-{}", i.name()),
            Traversal::Bvh8(i) => format!("bvh8-{}", i.name()),
        }
    }

    /// The traversal [`Traversal::name`] names.
    pub fn from_name(name: &str) -> Option<Traversal> {
        if name == "binary" {
            return Some(Traversal::Binary);
        }
        let (width, isa) = name.split_once('-')?;
        let isa = Isa::from_name(isa)?;
        match width {
            "bvh4" => Some(Traversal::Bvh4(isa)),
            "bvh8" => Some(Traversal::Bvh8(isa)),
            _ => None,
        }
    }
}

/// The wide tree a mesh traverses, if any.
#[derive(Clone, Debug, Default, PartialEq)]
enum Wide {
    #[default]
    None,
    W4(WideBvh<4>),
    W8(WideBvh<8>),
}

impl fmt::Debug for Mesh {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Mesh")
            .field("triangles", &self.triangles)
            .field("slots", &self.tris.len())
            .field("bvh_nodes", &self.bvh.nodes.len())
            .field("smooth", &!self.normal_idx.is_empty())
            .field("uv", &!self.uv_idx.is_empty())
            .field("traversal", &self.traversal)
            .field("alpha_mask", &self.alpha.as_ref().map(|m| m.cutoff()))
            .finish()
    }
}

impl Mesh {
    /// A mesh of bare triangles (flat shaded, barycentric uv), kept in the order given
    /// as their file index.
    pub fn from_triangles(tris: &[[Vec3; 3]]) -> Mesh {
        Mesh::from_triangles_with(tris, MESH_QUALITY)
    }

    /// [`Mesh::from_triangles`] with a BVH of the given quality.
    pub fn from_triangles_with(tris: &[[Vec3; 3]], quality: BuildQuality) -> Mesh {
        Mesh::assemble(tris, None, None, quality)
    }

    /// A mesh from OBJ geometry placed by `transform`. Corners with normals give smooth
    /// shading on triangles whose three corners all have one, texture coordinates
    /// likewise.
    pub fn from_obj(obj: &ObjMesh, transform: &MeshTransform) -> Mesh {
        let rot = transform.rotation();
        let identity = *transform == MeshTransform::IDENTITY;
        let positions: Vec<Vec3> = if identity {
            obj.positions.clone()
        } else {
            obj.positions.iter().map(|&p| transform.point(p, rot)).collect()
        };
        // Indices are in range by the OBJ reader's checks; `get` keeps a stray one from
        // panicking anyway.
        let at = |i: u32| positions.get(i as usize).copied().unwrap_or(Vec3::NAN);
        let tris: Vec<[Vec3; 3]> =
            obj.triangles.iter().map(|t| [at(t[0].v), at(t[1].v), at(t[2].v)]).collect();
        let indices = |pick: fn(&obj::Corner) -> u32, len: usize| -> Option<Vec<[u32; 3]>> {
            let valid = |i: u32| (i as usize) < len;
            let idx: Vec<[u32; 3]> = obj
                .triangles
                .iter()
                .map(|t| {
                    let i = [pick(&t[0]), pick(&t[1]), pick(&t[2])];
                    if i.iter().all(|&i| valid(i)) { i } else { [obj::NONE; 3] }
                })
                .collect();
            idx.iter().any(|i| i[0] != obj::NONE).then_some(idx)
        };
        let normals: Vec<Vec3> = obj.normals.iter().map(|&n| transform.normal(n, rot)).collect();
        let normal_idx = indices(|c| c.n, normals.len());
        let uv_idx = indices(|c| c.t, obj.uvs.len());
        let mut mesh = Mesh::assemble(&tris, normal_idx, uv_idx, MESH_QUALITY);
        if !mesh.normal_idx.is_empty() {
            mesh.normals = normals;
        }
        if !mesh.uv_idx.is_empty() {
            mesh.uvs = obj.uvs.clone();
        }
        mesh
    }

    /// Builds the BVH and lays the triangles (and their shading indices) out in its
    /// slot order; a triangle that spatial splits put in several leaves is stored once
    /// per leaf, so a leaf still reads consecutive memory.
    fn assemble(
        tris: &[[Vec3; 3]],
        normal_idx: Option<Vec<[u32; 3]>>,
        uv_idx: Option<Vec<[u32; 3]>>,
        quality: BuildQuality,
    ) -> Mesh {
        // The triangles in slot order come with the tree, written where its items were.
        let (bvh, slot_tris) = Bvh::build_triangles_in_slots(tris, quality);
        let reorder = |idx: Option<Vec<[u32; 3]>>| -> Vec<[u32; 3]> {
            idx.map_or_else(Vec::new, |idx| bvh.order.iter().map(|&i| idx[i as usize]).collect())
        };
        // Over the distinct triangles in the tree: those with finite vertices.
        let (mut triangles, mut area) = (0, 0.0);
        for t in tris.iter().filter(|t| t.iter().all(|v| v.is_finite())) {
            triangles += 1;
            area += 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length();
        }
        let mut mesh = Mesh {
            tris: slot_tris,
            normal_idx: reorder(normal_idx),
            uv_idx: reorder(uv_idx),
            bvh,
            triangles,
            normals: Vec::new(),
            uvs: Vec::new(),
            area,
            traversal: Traversal::Binary,
            wide: Wide::None,
            first_copy: Vec::new(),
            alpha: None,
        };
        mesh.set_traversal(Traversal::best());
        mesh
    }

    /// Switches the traversal of [`Mesh::intersect`] and [`Mesh::occluded`], building its
    /// wide tree. One the CPU cannot run, or whose tree does not fit the traversal's
    /// limits, falls back to the binary one; returns the traversal in use.
    pub fn set_traversal(&mut self, traversal: Traversal) -> Traversal {
        // A spatial-split tree names some triangles in several leaves. The wide leaves
        // compare slots only, so their packets name each copy by the triangle's first
        // slot (every copy has the same vertices, normals and uvs), the hits they report
        // are first slots, and a skipped slot is turned into its first slot
        // (`Mesh::first_slot`): a ray leaving a triangle skips every copy of it.
        if self.first_copy.is_empty() && self.tris.len() > self.triangles {
            self.first_copy = first_copies(&self.bvh.order);
        }
        let wide = match traversal {
            Traversal::Bvh4(i) if i.supported() => self.collapse().map(Wide::W4),
            Traversal::Bvh8(i) if i.supported() => self.collapse().map(Wide::W8),
            _ => None,
        };
        let (traversal, wide) = match wide {
            Some(w) => (traversal, w),
            None => (Traversal::Binary, Wide::None),
        };
        self.traversal = traversal;
        self.wide = wide;
        traversal
    }

    /// The wide tree of `N`-child nodes, its packets naming every triangle by its first
    /// slot; `None` when it does not fit the traversal's limits.
    fn collapse<const N: usize>(&self) -> Option<WideBvh<N>> {
        let mut w = WideBvh::collapse(&self.bvh, &self.tris)?;
        name_first_copies(&mut w.packets, &self.first_copy);
        Some(w)
    }

    /// The traversal in use.
    pub fn traversal(&self) -> Traversal {
        self.traversal
    }

    /// The first slot of the triangle at `slot`: how the wide tree's packets name it, so
    /// the slot they skip for a ray leaving it, and the slot the tie rule compares.
    #[inline(always)]
    fn first_slot(&self, slot: u32) -> u32 {
        self.first_copy.get(slot as usize).copied().unwrap_or(slot)
    }

    /// Cuts the mesh out where `mask` (looked up at each hit's [`Mesh::uv`]) is below its
    /// cutoff, for every query: closest hit, any hit, packets, every traversal.
    pub fn set_alpha_mask(&mut self, mask: Option<Arc<AlphaMask>>) {
        self.alpha = mask;
    }

    /// The alpha cut-out, if any.
    pub fn alpha_mask(&self) -> Option<&AlphaMask> {
        self.alpha.as_deref()
    }

    /// Bytes of the wide tree in use (nodes and triangle packets); 0 for the binary one.
    pub fn wide_memory(&self) -> usize {
        match &self.wide {
            Wide::None => 0,
            Wide::W4(w) => w.memory(),
            Wide::W8(w) => w.memory(),
        }
    }

    /// Wide nodes of the tree in use; 0 for the binary one.
    pub fn wide_nodes(&self) -> usize {
        match &self.wide {
            Wide::None => 0,
            Wide::W4(w) => w.nodes.len(),
            Wide::W8(w) => w.nodes.len(),
        }
    }

    /// Children in use over all wide nodes (0 for the binary tree): divided by
    /// [`Mesh::wide_nodes`], how well the nodes fill their 4 or 8 lanes.
    pub fn wide_children(&self) -> usize {
        match &self.wide {
            Wide::None => 0,
            Wide::W4(w) => w.children(),
            Wide::W8(w) => w.children(),
        }
    }

    /// Triangles in the mesh (those with a non-finite vertex are not counted).
    pub fn len(&self) -> usize {
        self.triangles
    }

    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// Leaf slots: [`Mesh::len`], plus the second and later leaves of triangles that
    /// spatial splits cut. Every slot is a valid [`Hit::part`].
    pub fn slots(&self) -> usize {
        self.tris.len()
    }

    /// Whether the triangle at `slot` is the one at `skip` (the same slot, or another
    /// leaf's copy of the same triangle).
    #[inline(always)]
    fn same_triangle(&self, slot: u32, skip: u32) -> bool {
        slot == skip
            || (skip != NO_PART
                && self.bvh.order.get(skip as usize) == self.bvh.order.get(slot as usize))
    }

    /// The BVH over the triangles.
    pub fn bvh(&self) -> &Bvh {
        &self.bvh
    }

    /// The vertices of the triangle at `slot` (a [`Hit::part`]).
    pub fn triangle(&self, slot: u32) -> Option<&[Vec3; 3]> {
        self.tris.get(slot as usize)
    }

    /// The index in the OBJ file (after fanning) of the triangle at `slot`.
    pub fn file_index(&self, slot: u32) -> u32 {
        self.bvh.order.get(slot as usize).copied().unwrap_or(u32::MAX)
    }

    /// Bytes of the triangles, the BVH and the shading data.
    pub fn memory(&self) -> usize {
        use std::mem::size_of;
        // The tree's memory holds its order, the file index of each slot.
        self.tris.len() * size_of::<[Vec3; 3]>()
            + self.bvh.memory()
            + self.wide_memory()
            + (self.normal_idx.len() + self.uv_idx.len()) * 12
            + self.normals.len() * size_of::<Vec3>()
            + self.uvs.len() * size_of::<Vec2>()
    }

    pub fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    pub fn area(&self) -> f32 {
        self.area
    }

    /// The closest hit with `0 < t < t_max`, leaving out the triangle at slot `skip`
    /// (the one a ray starts from; [`NO_PART`] for none), through the mesh's
    /// [`Traversal`]. Not inlined: a whole traversal would bloat every `Shape::intersect`
    /// call site, the scalar loop of the small scenes included.
    #[inline(never)]
    pub fn intersect(&self, ray: &Ray, t_max: f32, skip: u32) -> Option<Hit> {
        self.intersect_observed(ray, t_max, skip, &mut ())
    }

    /// [`Mesh::intersect`], reporting node visits and triangle tests to `obs` (a
    /// [`crate::accel::TraversalStats`] counts them; `()` compiles to `intersect`).
    #[inline]
    pub fn intersect_observed<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        skip: u32,
        obs: &mut O,
    ) -> Option<Hit> {
        match &self.alpha {
            None => self.intersect_with(ray, t_max, skip, &AllHits, obs),
            Some(mask) => self.intersect_masked(ray, t_max, skip, mask, obs),
        }
    }

    /// [`Mesh::intersect_observed`] through an alpha mask. Out of line, so that the
    /// unmasked query, which only dispatches to its traversal, needs no frame for the
    /// filter and jumps to it (as [`Mesh::intersect_binary_with`] is out of line).
    #[inline(never)]
    fn intersect_masked<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        skip: u32,
        mask: &AlphaMask,
        obs: &mut O,
    ) -> Option<Hit> {
        self.intersect_with(ray, t_max, skip, &MaskFilter { mesh: self, mask }, obs)
    }

    #[inline(always)]
    fn intersect_with<F: HitFilter, O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        skip: u32,
        filter: &F,
        obs: &mut O,
    ) -> Option<Hit> {
        match (&self.wide, self.traversal) {
            (Wide::W8(w), Traversal::Bvh8(isa)) => {
                w.intersect_filtered(isa, ray, t_max, self.first_slot(skip), filter, obs)
            }
            (Wide::W4(w), Traversal::Bvh4(isa)) => {
                w.intersect_filtered(isa, ray, t_max, self.first_slot(skip), filter, obs)
            }
            _ => self.intersect_binary_with(ray, t_max, skip, filter, obs),
        }
    }

    /// Whether any triangle but the one at `skip` lies on the ray within `(0, t_max)`.
    #[inline(never)]
    pub fn occluded(&self, ray: &Ray, t_max: f32, skip: u32) -> bool {
        self.occluded_observed(ray, t_max, skip, &mut ())
    }

    /// [`Mesh::occluded`], reporting to `obs`.
    #[inline]
    pub fn occluded_observed<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        skip: u32,
        obs: &mut O,
    ) -> bool {
        match &self.alpha {
            None => self.occluded_with(ray, t_max, skip, &AllHits, obs),
            Some(mask) => self.occluded_masked(ray, t_max, skip, mask, obs),
        }
    }

    /// [`Mesh::occluded_observed`] through an alpha mask, out of line as
    /// [`Mesh::intersect_masked`] is.
    #[inline(never)]
    fn occluded_masked<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        skip: u32,
        mask: &AlphaMask,
        obs: &mut O,
    ) -> bool {
        self.occluded_with(ray, t_max, skip, &MaskFilter { mesh: self, mask }, obs)
    }

    #[inline(always)]
    fn occluded_with<F: HitFilter, O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        skip: u32,
        filter: &F,
        obs: &mut O,
    ) -> bool {
        match (&self.wide, self.traversal) {
            (Wide::W8(w), Traversal::Bvh8(isa)) => {
                w.occluded_filtered(isa, ray, t_max, self.first_slot(skip), filter, obs)
            }
            (Wide::W4(w), Traversal::Bvh4(isa)) => {
                w.occluded_filtered(isa, ray, t_max, self.first_slot(skip), filter, obs)
            }
            _ => self.occluded_binary_with(ray, t_max, skip, filter, obs),
        }
    }

    /// The closest hits of a packet of coherent rays (`hits[k]` for `rays[k]`, up to
    /// [`MAX_PACKET_RAYS`] of them; more are done in packets of that many), as
    /// [`Mesh::intersect`] finds them, exact ties included. Through the wide
    /// tree with one interval box test per node for the whole packet; the binary
    /// traversal does them ray by ray.
    pub fn intersect_packet(&self, rays: &[Ray], t_max: f32, skip: u32, hits: &mut [Option<Hit>]) {
        match &self.alpha {
            None => self.intersect_packet_with(rays, t_max, skip, &AllHits, hits),
            Some(mask) => self.intersect_packet_with(
                rays,
                t_max,
                skip,
                &MaskFilter { mesh: self, mask },
                hits,
            ),
        }
    }

    fn intersect_packet_with<F: HitFilter>(
        &self,
        rays: &[Ray],
        t_max: f32,
        skip: u32,
        filter: &F,
        hits: &mut [Option<Hit>],
    ) {
        let n = rays.len().min(hits.len());
        let wide_skip = self.first_slot(skip);
        for (r, h) in rays[..n].chunks(MAX_PACKET_RAYS).zip(hits[..n].chunks_mut(MAX_PACKET_RAYS)) {
            match (&self.wide, self.traversal) {
                (Wide::W8(w), Traversal::Bvh8(isa)) => {
                    w.intersect_packet_filtered(isa, r, t_max, wide_skip, filter, h)
                }
                (Wide::W4(w), Traversal::Bvh4(isa)) => {
                    w.intersect_packet_filtered(isa, r, t_max, wide_skip, filter, h)
                }
                _ => {
                    for (r, h) in r.iter().zip(h) {
                        *h = self.intersect_binary_with(r, t_max, skip, filter, &mut ());
                    }
                }
            }
        }
    }

    /// Whether each ray of a packet is blocked within `(0, t_max[k])` (shadow rays toward
    /// one light), exactly as [`Mesh::occluded`] answers, as [`Mesh::intersect_packet`].
    pub fn occluded_packet(&self, rays: &[Ray], t_max: &[f32], skip: u32, blocked: &mut [bool]) {
        match &self.alpha {
            None => self.occluded_packet_with(rays, t_max, skip, &AllHits, blocked),
            Some(mask) => {
                let filter = MaskFilter { mesh: self, mask };
                self.occluded_packet_with(rays, t_max, skip, &filter, blocked)
            }
        }
    }

    fn occluded_packet_with<F: HitFilter>(
        &self,
        rays: &[Ray],
        t_max: &[f32],
        skip: u32,
        filter: &F,
        blocked: &mut [bool],
    ) {
        let n = rays.len().min(t_max.len()).min(blocked.len());
        let chunks = rays[..n]
            .chunks(MAX_PACKET_RAYS)
            .zip(t_max[..n].chunks(MAX_PACKET_RAYS))
            .zip(blocked[..n].chunks_mut(MAX_PACKET_RAYS));
        let wide_skip = self.first_slot(skip);
        for ((r, t), b) in chunks {
            match (&self.wide, self.traversal) {
                (Wide::W8(w), Traversal::Bvh8(isa)) => {
                    w.occluded_packet_filtered(isa, r, t, wide_skip, filter, b)
                }
                (Wide::W4(w), Traversal::Bvh4(isa)) => {
                    w.occluded_packet_filtered(isa, r, t, wide_skip, filter, b)
                }
                _ => {
                    for ((r, t), b) in r.iter().zip(t).zip(b) {
                        *b = self.occluded_binary_with(r, *t, skip, filter, &mut ());
                    }
                }
            }
        }
    }

    /// The closest hit through the binary BVH, one triangle at a time: the reference the
    /// wide traversals are checked against. A node visit is one box test.
    pub fn intersect_binary<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        skip: u32,
        obs: &mut O,
    ) -> Option<Hit> {
        match &self.alpha {
            None => self.intersect_binary_with(ray, t_max, skip, &AllHits, obs),
            Some(mask) => {
                self.intersect_binary_with(ray, t_max, skip, &MaskFilter { mesh: self, mask }, obs)
            }
        }
    }

    /// Out of line, as the binary traversals are: inlined, their bodies made the wide
    /// queries' dispatch (`intersect_with`, which holds them as its fallback) save six
    /// registers and reserve a frame of some 600 bytes at every ray before it jumped to
    /// its path; called, the dispatch is a few loads, compares and a jump.
    #[inline(never)]
    fn intersect_binary_with<F: HitFilter, O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        skip: u32,
        filter: &F,
        obs: &mut O,
    ) -> Option<Hit> {
        let rt = RayTri::new(ray);
        let mut best = None;
        // The tree reports its node visits to `obs` itself; the triangle tests are summed
        // here and reported after, since the leaf closure cannot borrow `obs` as well
        // (with `()` the sum is dead code).
        let mut tests = 0;
        let leaf = |slot: u32, t_max: f32, _: &mut O| {
            if slot == skip {
                return None;
            }
            tests += 1;
            // Hits closer than the closest so far, and at its distance too where this
            // triangle's first slot is the lower (the tie rule, `accel/ties.rs`, as the
            // aggregate asks it of a primitive): every hit found is then taken.
            let key = self.first_slot(slot);
            let bound = tie_bound(best.map(|(k, _)| k), t_max, key);
            let hit = rt.intersect(&self.tris[slot as usize], bound, slot)?;
            // Another leaf's copy of the skipped triangle: checked only on a hit, where
            // it costs nothing on the rays that miss.
            if self.same_triangle(slot, skip) || !filter.keep(slot, hit.a, hit.b) {
                return None;
            }
            best = Some((key, hit));
            Some(hit.t)
        };
        self.bvh.intersect_fused(ray, t_max, leaf, obs);
        obs.prims(tests);
        best.map(|(_, hit)| hit)
    }

    /// Any hit through the binary BVH (the reference).
    pub fn occluded_binary<O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        skip: u32,
        obs: &mut O,
    ) -> bool {
        match &self.alpha {
            None => self.occluded_binary_with(ray, t_max, skip, &AllHits, obs),
            Some(mask) => {
                self.occluded_binary_with(ray, t_max, skip, &MaskFilter { mesh: self, mask }, obs)
            }
        }
    }

    /// Out of line, as [`Mesh::intersect_binary_with`] is.
    #[inline(never)]
    fn occluded_binary_with<F: HitFilter, O: Observer>(
        &self,
        ray: &Ray,
        t_max: f32,
        skip: u32,
        filter: &F,
        obs: &mut O,
    ) -> bool {
        let rt = RayTri::new(ray);
        // The tree reports its node visits as the closest-hit traversal does, and hands
        // `obs` to the leaf for the triangle tests.
        let leaf = |slot: u32, t_max: f32, obs: &mut O| {
            obs.prims(1);
            slot != skip
                && rt
                    .intersect(&self.tris[slot as usize], t_max, slot)
                    .is_some_and(|h| filter.keep(slot, h.a, h.b))
                && !self.same_triangle(slot, skip)
        };
        self.bvh.occluded_fused(ray, t_max, leaf, obs)
    }

    /// Position, error bound and normals at a hit found by [`Mesh::intersect`].
    pub fn surface(&self, ray: &Ray, hit: &Hit) -> SurfacePoint {
        let Some(v) = self.tris.get(hit.part as usize) else {
            // Not a hit of this mesh: the best answer without a triangle.
            return SurfacePoint::new(ray.at(hit.t), Vec3::ZERO, -ray.d.normalize_or(Vec3::Z));
        };
        let (b1, b2) = (hit.a, hit.b);
        let b0 = 1.0 - b1 - b2;
        let (w0, w1, w2) = (v[0] * b0, v[1] * b1, v[2] * b2);
        let p = w0 + w1 + w2;
        let p_err = (w0.abs() + w1.abs() + w2.abs()) * gamma(7);
        let ng = (v[1] - v[0]).cross(v[2] - v[0]).normalize_or(-ray.d.normalize_or(Vec3::Z));
        let mut sp = SurfacePoint::new(p, p_err, ng);
        if let Some(&[i0, i1, i2]) = self.normal_idx.get(hit.part as usize)
            && i0 != obj::NONE
        {
            let n = |i: u32| self.normals.get(i as usize).copied().unwrap_or(ng);
            let ns = (n(i0) * b0 + n(i1) * b1 + n(i2) * b2).normalize_or(ng);
            // On the side of the geometric front, whichever way the file wound it.
            sp.ns = if ns.dot(ng) < 0.0 { -ns } else { ns };
        }
        sp
    }

    /// Texture coordinates and their tangents `(uv, dp/du, dp/dv)` at a point [`Mesh::surface`]
    /// found: computed only when a texture, a normal map or a footprint asks for them.
    pub fn surface_uv_frame(&self, hit: &Hit) -> (Vec2, Vec3, Vec3) {
        match self.tris.get(hit.part as usize) {
            Some(v) => self.uv_frame(v, hit),
            None => (Vec2::ZERO, Vec3::ZERO, Vec3::ZERO),
        }
    }

    /// The uv of a hit on triangle `v` and its tangents: with OBJ `vt`, `dp/du` and
    /// `dp/dv` solve `p_i - p_2 = (u_i - u_2) dp/du + (v_i - v_2) dp/dv` for i = 0, 1
    /// (pbrt's triangle); without, or where the `vt` are degenerate, uv are the
    /// barycentrics `(b1, b2)` and the tangents the edges from vertex 0.
    fn uv_frame(&self, v: &[Vec3; 3], hit: &Hit) -> (Vec2, Vec3, Vec3) {
        let edges = (v[1] - v[0], v[2] - v[0]);
        if let Some(&[i0, i1, i2]) = self.uv_idx.get(hit.part as usize)
            && i0 != obj::NONE
        {
            let t = |i: u32| self.uvs.get(i as usize).copied().unwrap_or(Vec2::ZERO);
            let (t0, t1, t2) = (t(i0), t(i1), t(i2));
            let uv = t0 * (1.0 - hit.a - hit.b) + t1 * hit.a + t2 * hit.b;
            let (d02, d12) = (t0 - t2, t1 - t2);
            let (p02, p12) = (v[0] - v[2], v[1] - v[2]);
            let det = d02.x * d12.y - d02.y * d12.x;
            let dpdu = (p02 * d12.y - p12 * d02.y) / det;
            let dpdv = (p12 * d02.x - p02 * d12.x) / det;
            if det != 0.0 && dpdu.is_finite() && dpdv.is_finite() {
                return (uv, dpdu, dpdv);
            }
            return (uv, edges.0, edges.1);
        }
        (Vec2::new(hit.a, hit.b), edges.0, edges.1)
    }

    /// The interpolated OBJ `vt` at a hit, or its barycentrics `(b1, b2)` where the
    /// triangle has none.
    pub fn uv(&self, hit: &Hit) -> Vec2 {
        self.uv_at(hit.part, hit.a, hit.b)
    }

    /// [`Mesh::uv`] of the triangle at `slot` at barycentrics `(b1, b2)`.
    #[inline]
    pub fn uv_at(&self, slot: u32, b1: f32, b2: f32) -> Vec2 {
        if let Some(&[i0, i1, i2]) = self.uv_idx.get(slot as usize)
            && i0 != obj::NONE
        {
            let t = |i: u32| self.uvs.get(i as usize).copied().unwrap_or(Vec2::ZERO);
            return t(i0) * (1.0 - b1 - b2) + t(i1) * b1 + t(i2) * b2;
        }
        Vec2::new(b1, b2)
    }
}

/// Per slot, the first slot whose file index is the same (see [`Mesh::first_copy`]).
fn first_copies(file_index: &[u32]) -> Vec<u32> {
    let mut first = std::collections::HashMap::with_capacity(file_index.len());
    file_index.iter().enumerate().map(|(slot, &i)| *first.entry(i).or_insert(slot as u32)).collect()
}

/// Renames the packets' slots to their triangles' first slots (`first` empty: none to do).
fn name_first_copies(packets: &mut [TriPacket], first: &[u32]) {
    if first.is_empty() {
        return;
    }
    for slot in packets.iter_mut().flat_map(|p| p.slot.iter_mut()) {
        if let Some(&f) = first.get(*slot as usize) {
            *slot = f;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obj::{Corner, NONE, Records};
    use crate::test_rng::Rng;
    use crate::texture::Wrap;

    fn corner(v: u32) -> Corner {
        Corner { v, t: NONE, n: NONE }
    }

    /// A closed latitude-longitude sphere of radius 1 with shared vertices, wound outward;
    /// the poles are single vertices with a fan around each.
    fn closed_sphere(rings: u32, segments: u32) -> ObjMesh {
        let mut m = ObjMesh::default();
        m.positions.push(Vec3::Y);
        for r in 1..rings {
            let theta = r as f32 / rings as f32 * std::f32::consts::PI;
            for s in 0..segments {
                let phi = s as f32 / segments as f32 * std::f32::consts::TAU;
                m.positions.push(Vec3::new(
                    theta.sin() * phi.cos(),
                    theta.cos(),
                    -theta.sin() * phi.sin(),
                ));
            }
        }
        m.positions.push(-Vec3::Y);
        let ring = |r: u32, s: u32| 1 + (r - 1) * segments + s % segments;
        let bottom = m.positions.len() as u32 - 1;
        for s in 0..segments {
            m.triangles.push([corner(0), corner(ring(1, s)), corner(ring(1, s + 1))]);
            for r in 1..rings - 1 {
                let (a, b, c, d) = (ring(r, s), ring(r, s + 1), ring(r + 1, s), ring(r + 1, s + 1));
                m.triangles.push([corner(a), corner(c), corner(d)]);
                m.triangles.push([corner(a), corner(d), corner(b)]);
            }
            m.triangles.push([
                corner(bottom),
                corner(ring(rings - 1, s + 1)),
                corner(ring(rings - 1, s)),
            ]);
        }
        m
    }

    /// The watertight test's promise: no ray from inside a closed mesh escapes through
    /// an edge or a vertex. A million rays, from random points inside (and from the
    /// centre, where many rays pass exactly through vertices), all hit, and the any-hit
    /// query agrees.
    #[test]
    fn a_million_rays_from_inside_a_closed_mesh_all_hit() {
        let obj = closed_sphere(24, 48);
        // Moved off the origin and turned, so that no coordinate is conveniently round.
        let transform = MeshTransform {
            scale: Vec3::new(3.0, 2.0, 2.5),
            rotate_y: 33.0,
            translate: Vec3::new(1e3, -7.0, 0.5),
        };
        let mesh = Mesh::from_obj(&obj, &transform);
        // The same triangles in a spatial split tree, where some are cut between leaves.
        let tris: Vec<[Vec3; 3]> =
            (0..mesh.slots() as u32).map(|s| *mesh.triangle(s).unwrap()).collect();
        let spatial = Mesh::from_triangles_with(&tris, BuildQuality::Spatial);
        assert!(spatial.slots() > spatial.len());
        let centre = transform.translate;
        let mut rng = Rng(0xdead_beef);
        let mut misses = 0;
        for k in 0..1_000_000 {
            let mesh = if k % 2 == 0 { &mesh } else { &spatial };
            let o = if k % 4 == 0 {
                centre
            } else {
                centre + Vec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 2.0
            };
            let d = loop {
                let v = Vec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5);
                if v.length_squared() > 1e-6 {
                    break v.normalize();
                }
            };
            let ray = Ray::new(o, d);
            if mesh.intersect(&ray, f32::INFINITY, NO_PART).is_none()
                || !mesh.occluded(&ray, f32::INFINITY, NO_PART)
            {
                misses += 1;
            }
        }
        assert_eq!(misses, 0);
    }

    /// Rays lying in a plane of a node's box, parallel to it (a zero direction component
    /// with the origin exactly on the face, 0 * inf = NaN in the slab test), still find
    /// the triangles on that face's edge, on every traversal: a wall's top edge at z = 1
    /// hit along +x at z = 1, and (found by the fuzzer) a triangle whose edge lies in x =
    /// 1 hit along -z at x = 1.
    #[test]
    fn rays_in_a_box_face_plane_hit_on_every_traversal() {
        let v = Vec3::new;
        let wall = [
            [v(0.5, 0.0, 0.0), v(0.5, 1.0, 0.0), v(0.5, 1.0, 1.0)],
            [v(0.5, 0.0, 0.0), v(0.5, 1.0, 1.0), v(0.5, 0.0, 1.0)],
        ];
        let fuzzed = [[v(1.0, 0.0, 1.0), v(2.0, 1.0, 0.0), v(1.0, 3.0, 0.0)]];
        let cases = [
            (&wall[..], Ray::new(v(0.0, 0.5, 1.0), Vec3::X), 0.5),
            (&wall[..], Ray::new(v(0.0, 0.0, 0.5), Vec3::X), 0.5),
            (&fuzzed[..], Ray::new(v(1.0, 1.5, 2.545), -Vec3::Z), 2.045),
        ];
        for (tris, ray, t) in cases {
            // Checked against the triangle test alone first: the hit is on an edge.
            let rt = RayTri::new(&ray);
            let h = tris.iter().filter_map(|tri| rt.intersect(tri, f32::INFINITY, 0)).next();
            assert!((h.expect("the edge is hit").t - t).abs() < 1e-5);
            let mut mesh = Mesh::from_triangles(tris);
            for traversal in Traversal::supported() {
                mesh.set_traversal(traversal);
                let hit = mesh.intersect(&ray, f32::INFINITY, NO_PART);
                assert!(hit.is_some_and(|h| (h.t - t).abs() < 1e-5), "{traversal:?} {ray:?}");
                assert!(mesh.occluded(&ray, f32::INFINITY, NO_PART), "{traversal:?}");
                let mut hits = [None; 2];
                mesh.intersect_packet(&[ray; 2], f32::INFINITY, NO_PART, &mut hits);
                assert!(hits.iter().all(Option::is_some), "{traversal:?} packet");
            }
        }
    }

    /// A mesh whose spatial split tree names triangles in several leaves: the closest and
    /// any hit are the brute-force loop's, and a ray leaving a triangle (by any of its
    /// slots) never hits that triangle again.
    #[test]
    fn spatial_split_meshes_agree_with_brute_force_and_skip_every_copy() {
        let mut rng = Rng(0x5eed_1234);
        // Long thin strips across a tilted square, and some small triangles above it.
        let lift = |x: f32, y: f32| Vec3::new(x, y, 0.3 * x + 0.2 * y);
        let mut tris = Vec::new();
        for k in 0..60 {
            let c = k as f32 * 0.15;
            tris.push([lift(c, 0.0), lift(10.0, 10.0 - c), lift(10.0, 9.85 - c)]);
            tris.push([lift(0.0, c), lift(10.0 - c, 10.0), lift(9.85 - c, 10.0)]);
        }
        for _ in 0..300 {
            let o = Vec3::new(rng.next() * 10.0, rng.next() * 10.0, 3.0 + rng.next() * 3.0);
            tris.push([o, o + Vec3::new(0.4, 0.0, 0.1), o + Vec3::new(0.0, 0.4, -0.1)]);
        }
        let spatial = Mesh::from_triangles_with(&tris, BuildQuality::Spatial);
        assert_eq!(spatial.len(), tris.len());
        assert!(spatial.slots() > tris.len(), "no triangle was cut");
        let brute = |ray: &Ray, skip: Option<u32>| {
            let rt = RayTri::new(ray);
            let mut best: Option<(f32, u32)> = None;
            for (i, t) in tris.iter().enumerate().filter(|(i, _)| Some(*i as u32) != skip) {
                if let Some(h) = rt.intersect(t, best.map_or(f32::INFINITY, |b| b.0), 0) {
                    best = Some((h.t, i as u32));
                }
            }
            best
        };
        // Every traversal: the wide ones name a cut triangle's copies by its first slot.
        for traversal in Traversal::supported() {
            let mut mesh = spatial.clone();
            assert_eq!(mesh.set_traversal(traversal), traversal);
            let mut bounces = 0;
            for _ in 0..3000 {
                let o = Vec3::new(rng.next() * 10.0, rng.next() * 10.0, 9.0);
                let d = (Vec3::new(rng.next() - 0.5, rng.next() - 0.5, 0.0) - Vec3::Z).normalize();
                let ray = Ray::new(o, d);
                let hit = mesh.intersect(&ray, f32::INFINITY, NO_PART);
                let expected = brute(&ray, None);
                assert_eq!(hit.map(|h| h.t), expected.map(|e| e.0));
                assert_eq!(mesh.occluded(&ray, f32::INFINITY, NO_PART), expected.is_some());
                let Some(h) = hit else { continue };
                // Onward from the hit point in the same direction, leaving that triangle: it
                // is not hit again through another of its slots.
                let file = mesh.file_index(h.part);
                let onward = Ray::new(ray.at(h.t), d);
                let expected = brute(&onward, Some(file));
                // Whichever of the triangle's slots the ray is said to leave.
                for skip in (0..mesh.slots() as u32).filter(|&s| mesh.file_index(s) == file) {
                    let next = mesh.intersect(&onward, f32::INFINITY, skip);
                    assert!(next.is_none_or(|n| mesh.file_index(n.part) != file), "{traversal:?}");
                    assert_eq!(next.map(|n| n.t), expected.map(|e| e.0), "{traversal:?}");
                    assert_eq!(mesh.occluded(&onward, f32::INFINITY, skip), expected.is_some());
                    let mut hits = [None; 3];
                    mesh.intersect_packet(&[onward; 3], f32::INFINITY, skip, &mut hits);
                    assert!(hits.iter().all(|h| h.map(|n| n.t) == expected.map(|e| e.0)));
                    let mut blocked = [false; 3];
                    mesh.occluded_packet(&[onward; 3], &[f32::INFINITY; 3], skip, &mut blocked);
                    assert!(blocked.iter().all(|&b| b == expected.is_some()));
                }
                bounces += 1;
            }
            assert!(bounces > 1000, "{bounces}");
        }
    }

    fn quad_obj(text_extra: &str) -> ObjMesh {
        let text = format!("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n{text_extra}");
        obj::parse(&text, Records::All).unwrap()
    }

    /// A front quad at z = 0 over x, y in [0, 1] with uv = (x, 0), cut by a clamped 4 x 2
    /// mask whose bottom row is 0, 0, c, c (c = the cutoff) and whose top row is 1: along
    /// v = 0 bilinear alpha is 0 for u <= 0.375, rises to c at u = 0.625 and is exactly c
    /// beyond; and a back quad at z = -1 whose uvs all sit at (0.9, 1), alpha 1. Every traversal, one ray at a time and in packets,
    /// closest and any hit: the front is hit only where u >= 0.625 (alpha exactly at the
    /// cutoff counts, glTF's `alpha < cutoff` is the hole), elsewhere the ray goes on to
    /// the back quad, and a shadow ray ending between the two passes. A cutoff one ulp
    /// above c cuts the whole front.
    #[test]
    fn an_alpha_mask_cuts_hits_in_every_traversal() {
        let quads = quad_obj(
            "v 0 0 -1\nv 1 0 -1\nv 1 1 -1\nv 0 1 -1\n\
             vt 0 0\nvt 1 0\nvt 0.9 1\n\
             f 1/1 2/2 3/2 4/1\nf 5/3 6/3 7/3 8/3\n",
        );
        let c = 0.3f32;
        for (cutoff, front_from) in [(c, 0.625f32), (c.next_up(), f32::INFINITY)] {
            let texels = vec![1.0, 1.0, 1.0, 1.0, 0.0, 0.0, c, c];
            let mask = AlphaMask::from_rows_top_down(4, 2, texels, Wrap::Clamp, cutoff);
            let mask = Arc::new(mask.unwrap());
            for traversal in Traversal::supported() {
                let mut mesh = Mesh::from_obj(&quads, &MeshTransform::IDENTITY);
                mesh.set_alpha_mask(Some(mask.clone()));
                assert_eq!(mesh.set_traversal(traversal), traversal);
                let mut rays = Vec::new();
                // Columns clear of the ramp's end (u = 0.625) by more than rounding.
                for i in 0..40 {
                    let x = (i as f32 + 0.5) / 40.0;
                    for y in [0.2, 0.7] {
                        rays.push(Ray::new(Vec3::new(x, y, 1.0), -Vec3::Z));
                    }
                }
                let mut hits = vec![None; rays.len()];
                mesh.intersect_packet(&rays, f32::INFINITY, NO_PART, &mut hits);
                let mut blocked = vec![false; rays.len()];
                mesh.occluded_packet(&rays, &vec![1.5; rays.len()], NO_PART, &mut blocked);
                for (k, ray) in rays.iter().enumerate() {
                    let x = ray.o.x;
                    let front = x >= front_from;
                    let want_t = if front { 1.0 } else { 2.0 };
                    let hit = mesh.intersect(ray, f32::INFINITY, NO_PART).unwrap();
                    assert!((hit.t - want_t).abs() < 1e-5, "{traversal:?} x {x}: {}", hit.t);
                    assert!((hits[k].unwrap().t - want_t).abs() < 1e-5, "{traversal:?} x {x}");
                    let binary = mesh.intersect_binary(ray, f32::INFINITY, NO_PART, &mut ());
                    assert_eq!(binary.map(|h| h.t), Some(hit.t));
                    // A shadow ray from z = 1 to z = -0.5: blocked only by the front.
                    assert_eq!(mesh.occluded(ray, 1.5, NO_PART), front, "{traversal:?} x {x}");
                    assert_eq!(blocked[k], front, "{traversal:?} x {x}");
                    assert_eq!(mesh.occluded_binary(ray, 1.5, NO_PART, &mut ()), front);
                    // Onward from the hit, leaving its triangle: from the front the back
                    // quad is still ahead, from the back nothing is.
                    assert_eq!(mesh.occluded(ray, f32::INFINITY, hit.part), front);
                }
            }
        }
    }

    #[test]
    fn transform_scales_then_rotates_then_translates() {
        let obj = quad_obj("f 1 2 3 4\n");
        let t = MeshTransform { scale: Vec3::splat(2.0), rotate_y: 90.0, translate: Vec3::Y * 5.0 };
        let mesh = Mesh::from_obj(&obj, &t);
        // +x turns toward -z: the corner (1, 0, 0) scaled to (2, 0, 0) lands at (0, 5, -2).
        let b = mesh.bounds();
        assert!((b.min - Vec3::new(0.0, 5.0, -2.0)).abs().max_element() < 1e-5, "{b:?}");
        assert!((b.max - Vec3::new(0.0, 7.0, 0.0)).abs().max_element() < 1e-5, "{b:?}");
        let ray = Ray::new(Vec3::new(5.0, 6.0, -1.0), -Vec3::X);
        let hit = mesh.intersect(&ray, f32::INFINITY, NO_PART).unwrap();
        assert!((hit.t - 5.0).abs() < 1e-5);
        let sp = mesh.surface(&ray, &hit);
        // The front (counter-clockwise seen from +z) now faces +x.
        assert!((sp.ng - Vec3::X).length() < 1e-5 && sp.ns == sp.ng);
        assert_eq!(mesh.len(), 2);
        assert!((mesh.area() - 4.0).abs() < 1e-5);
    }

    #[test]
    fn vertex_normals_and_texture_coordinates_are_interpolated() {
        let obj = quad_obj(
            "vn -1 0 1\nvn 1 0 1\nvt 0 0\nvt 2 0\nvt 2 2\nvt 0 2\n\
             f 1/1/1 2/2/2 3/3/2 4/4/1\nv 0 0 -1\nv 1 0 -1\nv 0 1 -1\nf 5 6 7\n",
        );
        let mesh = Mesh::from_obj(&obj, &MeshTransform::IDENTITY);
        let ray = Ray::new(Vec3::new(0.75, 0.5, 1.0), -Vec3::Z);
        let hit = mesh.intersect(&ray, f32::INFINITY, NO_PART).unwrap();
        let sp = mesh.surface(&ray, &hit);
        assert_eq!(sp.ng, Vec3::Z);
        let expected = Vec3::new(0.5, 0.0, 1.0).normalize();
        assert!((sp.ns - expected).length() < 1e-5, "{:?}", sp.ns);
        let uv = mesh.uv(&hit);
        assert!((uv - Vec2::new(1.5, 1.0)).length() < 1e-5, "{uv}");
        // The plain `f 5 6 7` has neither: flat, with barycentric uv.
        let flat = (0..3u32).find(|&s| mesh.file_index(s) == 2).unwrap();
        let h = Hit::with_part(1.0, 0.25, 0.5, flat);
        assert_eq!(mesh.surface(&ray, &h).ns, Vec3::Z);
        assert_eq!(mesh.uv(&h), Vec2::new(0.25, 0.5));
    }

    #[test]
    fn the_triangle_a_ray_leaves_is_skipped_and_nan_vertices_are_left_out() {
        let obj = obj::parse(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 -1\nv 1 0 -1\nv 0 1 -1\nf 1 2 3\nf 4 5 6\n",
            Records::All,
        )
        .unwrap();
        let mesh = Mesh::from_obj(&obj, &MeshTransform::IDENTITY);
        let ray = Ray::new(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z);
        let near = mesh.intersect(&ray, f32::INFINITY, NO_PART).unwrap();
        assert_eq!(mesh.file_index(near.part), 0);
        let far = mesh.intersect(&ray, f32::INFINITY, near.part).unwrap();
        assert_eq!(mesh.file_index(far.part), 1);
        assert!(!mesh.occluded(&ray, 1.5, near.part));
        assert!(mesh.occluded(&ray, 1.5, NO_PART));

        let mut bad = obj.clone();
        bad.positions[1] = Vec3::new(f32::NAN, 0.0, 0.0);
        let mesh = Mesh::from_obj(&bad, &MeshTransform::IDENTITY);
        assert_eq!(mesh.len(), 1);
        let hit = mesh.intersect(&ray, f32::INFINITY, NO_PART).unwrap();
        assert_eq!(mesh.file_index(hit.part), 1);
        // A bogus hit does not panic.
        let _ = mesh.surface(&ray, &Hit::with_part(1.0, 0.0, 0.0, 99));
        let _ = mesh.uv(&Hit::with_part(1.0, 0.0, 0.0, 99));
    }

    #[test]
    fn the_binary_traversal_reports_its_node_visits() {
        use crate::accel::TraversalStats;
        // Two triangles make one leaf: a ray into its box visits that one node and tests
        // both triangles; a ray beside the box visits nothing.
        let mesh = Mesh::from_triangles(&[
            [Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 0.0)],
            [Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 0.0), Vec3::new(-1.0, 1.0, 0.0)],
        ]);
        let count = |x: f32| {
            let mut stats = TraversalStats::default();
            let ray = Ray::new(Vec3::new(x, 0.2, 5.0), Vec3::NEG_Z);
            let hit = mesh.intersect_binary(&ray, f32::INFINITY, NO_PART, &mut stats);
            (hit.is_some(), stats.nodes, stats.prims)
        };
        assert_eq!(count(0.3), (true, 1, 2));
        assert_eq!(count(3.0), (false, 0, 0));
    }

    /// Of two triangles at exactly the same distance (a ray through the edge or the
    /// corner they share) the one of the lower slot wins, a cut triangle's copies all
    /// counting as its first slot, in every traversal and in packets: the tie rule of
    /// `accel/ties.rs`, checked against every triangle's own test on rays aimed at the
    /// shared edges of a grid that fills many leaves. Before the rule the wide trees
    /// took whichever triangle they reached first.
    #[test]
    fn exact_ties_between_triangles_go_to_the_lower_slot_in_every_traversal() {
        let mut tris = Vec::new();
        let at = |x: u32, z: u32| Vec3::new(x as f32, 0.0, z as f32);
        for x in 0..24 {
            for z in 0..24 {
                tris.push([at(x, z), at(x + 1, z), at(x + 1, z + 1)]);
                tris.push([at(x, z), at(x + 1, z + 1), at(x, z + 1)]);
            }
        }
        let mut rng = Rng(0x7135_9bdf);
        // Blocks of 16 coherent rays (one sign per axis), each aimed at a grid line or a
        // grid point from above.
        let mut rays = Vec::new();
        for block in 0..256 {
            let (sx, sz) =
                (if block & 1 == 0 { 1.0 } else { -1.0 }, if block & 2 == 0 { 1.0 } else { -1.0 });
            for k in 0..16 {
                let whole = |r: &mut Rng| (1.0 + r.next() * 22.0).round();
                let (mut x, mut z) = (whole(&mut rng), 1.0 + rng.next() * 22.0);
                if k % 3 == 0 {
                    z = whole(&mut rng);
                }
                if k % 2 == 0 {
                    (x, z) = (z, x);
                }
                let d = if block % 8 < 4 {
                    Vec3::NEG_Y
                } else {
                    Vec3::new(sx * rng.next() * 0.5, -1.0, sz * rng.next() * 0.5).normalize()
                };
                rays.push(Ray::new(Vec3::new(x, 0.0, z) - d * (3.0 + rng.next() * 5.0), d));
            }
        }
        for quality in [BuildQuality::Sah, BuildQuality::Spatial] {
            let built = Mesh::from_triangles_with(&tris, quality);
            // Every triangle's own test, independently of the trees: the nearest hit, and
            // of equals the lowest first slot.
            let mut first = std::collections::HashMap::new();
            for s in 0..built.slots() as u32 {
                first.entry(built.file_index(s)).or_insert(s);
            }
            let key = |slot: u32| first[&built.file_index(slot)];
            let mut ties = 0;
            let expected: Vec<Option<(u32, u32)>> = rays
                .iter()
                .map(|ray| {
                    let rt = RayTri::new(ray);
                    let mut best: Option<(f32, u32)> = None;
                    for s in 0..built.slots() as u32 {
                        let Some(h) = rt.intersect(built.triangle(s).unwrap(), f32::INFINITY, s)
                        else {
                            continue;
                        };
                        match best {
                            Some((t, k)) if h.t == t && key(s) != k => {
                                ties += 1;
                                best = Some((t, k.min(key(s))));
                            }
                            Some((t, _)) if h.t >= t => {}
                            _ => best = Some((h.t, key(s))),
                        }
                    }
                    best.map(|(t, k)| (t.to_bits(), k))
                })
                .collect();
            assert!(ties >= 500, "{quality:?}: the rays must meet exact ties ({ties})");
            let got = |h: Option<Hit>| h.map(|h| (h.t.to_bits(), key(h.part)));
            for traversal in Traversal::supported() {
                let mut mesh = built.clone();
                assert_eq!(mesh.set_traversal(traversal), traversal);
                for (ray, e) in rays.iter().zip(&expected) {
                    let hit = mesh.intersect(ray, f32::INFINITY, NO_PART);
                    assert_eq!(got(hit), *e, "{quality:?} {traversal:?} {ray:?}");
                }
                for (block, e) in rays.chunks(16).zip(expected.chunks(16)) {
                    let mut hits = [None; 16];
                    mesh.intersect_packet(block, f32::INFINITY, NO_PART, &mut hits);
                    for (h, e) in hits.iter().zip(e) {
                        assert_eq!(got(*h), *e, "{quality:?} {traversal:?} packet");
                    }
                }
            }
        }
    }
}
