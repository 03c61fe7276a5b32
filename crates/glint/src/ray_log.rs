//! The rays one pixel made, as segments: what the viewer's 2D slice draws and what its
//! pixel inspector lists. Recording is a generic parameter of the integrator, so the
//! render path (with [`NoLog`]) compiles to the same code as if it did not exist.

use crate::ids::{MaterialId, PrimId};
use crate::math::{Ray, Vec3};

/// What a segment was cast for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayKind {
    Camera,
    Shadow,
    Reflected,
    Refracted,
}

/// Where a segment ended on a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentHit {
    /// The primitive (its name: `glint::build::SceneNames::prim`).
    pub prim: PrimId,
    /// Its material.
    pub material: MaterialId,
    pub p: Vec3,
    /// Unit geometric normal, on the side the ray arrived from.
    pub n: Vec3,
}

/// One ray of a pixel's ray tree.
#[derive(Clone, Debug, PartialEq)]
pub struct RaySegment {
    pub kind: RayKind,
    /// Index of the segment this one was spawned from; `None` for the camera ray.
    pub parent: Option<usize>,
    pub origin: Vec3,
    /// Unit direction.
    pub dir: Vec3,
    /// Length: to the hit, to the light for a shadow ray, infinite for a ray that escaped.
    pub t: f32,
    /// The surface it hit (for a shadow ray: what blocked it).
    pub hit: Option<SegmentHit>,
    /// Shadow rays only: index of the light it was cast toward.
    pub light: Option<usize>,
}

impl RaySegment {
    /// Whether a shadow ray was blocked on its way to the light.
    pub fn blocked(&self) -> bool {
        self.kind == RayKind::Shadow && self.hit.is_some()
    }
}

/// Receives the rays an integrator casts.
pub trait Observer {
    /// `false` lets the integrator skip the work that only recording needs.
    const ENABLED: bool;
    /// Records a ray; returns its index for the rays spawned from it.
    fn ray(&mut self, segment: RaySegment) -> usize;
}

/// Records nothing; the render path.
pub struct NoLog;

impl Observer for NoLog {
    const ENABLED: bool = false;
    #[inline(always)]
    fn ray(&mut self, _: RaySegment) -> usize {
        0
    }
}

/// Every ray of one pixel sample, in the order they were cast.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RayLog {
    pub segments: Vec<RaySegment>,
}

impl Observer for RayLog {
    const ENABLED: bool = true;
    fn ray(&mut self, segment: RaySegment) -> usize {
        self.segments.push(segment);
        self.segments.len() - 1
    }
}

impl RaySegment {
    pub(crate) fn new(
        kind: RayKind,
        parent: Option<usize>,
        ray: &Ray,
        t: f32,
        hit: Option<SegmentHit>,
    ) -> Self {
        RaySegment { kind, parent, origin: ray.o, dir: ray.d, t, hit, light: None }
    }
}
