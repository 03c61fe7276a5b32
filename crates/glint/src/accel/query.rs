//! What the scene's queries take and give, shared by [`crate::accel`] (which answers them)
//! and [`crate::scene`] (which re-exports them): the surface a ray leaves, the closest hit,
//! and the one statement of the rule by which a ray skips the surface it starts from.

use crate::geometry::{Hit, NO_PART, Shape};
use crate::ids::PrimId;
use crate::math::Ray;

/// The surface a ray starts from, so the scene can leave it out: a ray cannot hit the flat
/// primitive it leaves, and a ray leaving a closed primitive inward can only hit it where
/// it exits. This is exact at any scale; the origin offset of [`crate::math::offset_origin`]
/// then only has to clear *other* primitives touching the point. Shapes that are not
/// convex (torus, fractal) decide for themselves, in [`Shape::intersect_leaving`]. A mesh
/// is many flat triangles: a ray leaving one skips only that triangle ([`Hit::part`]).
/// [`admit`] states the rule; every kind of item of the aggregate goes through it.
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

/// How a shape may be met again by a ray that leaves it: what [`admit`] needs to know of
/// it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LeavingKind {
    /// Plane, triangle, quad: a ray leaving it cannot meet it again.
    Flat,
    /// Sphere, box, cylinder: leaving outward it cannot be met again, inward only where
    /// the ray exits.
    Convex,
    /// A mesh: only the triangle left is skipped.
    Mesh,
    /// Torus, fractal: the shape decides ([`Shape::intersect_leaving`]).
    Own,
}

impl LeavingKind {
    /// The kind of `shape`.
    #[inline(always)]
    pub fn of(shape: &Shape) -> LeavingKind {
        match shape {
            Shape::Plane(_) | Shape::Triangle(_) | Shape::Quad(_) => LeavingKind::Flat,
            Shape::Sphere(_) | Shape::Box(_) | Shape::Cylinder(_) => LeavingKind::Convex,
            Shape::Mesh(_) => LeavingKind::Mesh,
            Shape::Torus(_) | Shape::Fractal(_) => LeavingKind::Own,
        }
    }
}

/// Which hits of a primitive a ray may take, by [`admit`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Admit {
    /// Every hit: the ray does not leave this primitive.
    All,
    /// None: the ray leaves this flat or convex primitive outward.
    Nothing,
    /// Only where the ray leaves this convex primitive again (the far root).
    Exit,
    /// Every hit but on this part (a mesh's triangle slot).
    AllBut(u32),
    /// The shape's own [`Shape::intersect_leaving`] with this `inward`.
    Own(bool),
}

impl Admit {
    /// The mesh part a query under this rule leaves out: the triangle the ray leaves, or
    /// [`NO_PART`] (a mesh is only ever `All` or `AllBut`).
    #[inline(always)]
    pub fn skipped_part(self) -> u32 {
        if let Admit::AllBut(part) = self { part } else { NO_PART }
    }
}

/// The leaving rule, for a ray leaving `from` and primitive `prim` of kind `kind`: the one
/// place it is stated. The aggregate asks it for every kind of item (the sphere lanes, the
/// planes, the meshes, the other shapes), once per query for the primitive left.
#[inline(always)]
pub fn admit(from: Leaving, prim: PrimId, kind: LeavingKind) -> Admit {
    if prim != from.prim {
        return Admit::All;
    }
    match kind {
        LeavingKind::Flat => Admit::Nothing,
        LeavingKind::Convex if from.inward => Admit::Exit,
        LeavingKind::Convex => Admit::Nothing,
        LeavingKind::Mesh => Admit::AllBut(from.part),
        LeavingKind::Own => Admit::Own(from.inward),
    }
}

/// `shape`'s closest hit within `(0, t_max)` as [`admit`] allows it.
#[inline(always)]
pub(crate) fn hit_admitted(shape: &Shape, ray: &Ray, t_max: f32, admit: Admit) -> Option<Hit> {
    match (admit, shape) {
        (Admit::All, _) => shape.intersect(ray, t_max),
        (Admit::Nothing, _) => None,
        (Admit::Exit, _) => shape.intersect_exit(ray, t_max),
        (Admit::AllBut(part), Shape::Mesh(m)) => m.intersect(ray, t_max, part),
        // A part of a shape that is not a mesh: the rule gives this to meshes only.
        (Admit::AllBut(_), _) => shape.intersect(ray, t_max),
        (Admit::Own(inward), _) => shape.intersect_leaving(ray, t_max, inward),
    }
}

/// Whether `shape` blocks the ray within `(0, t_max)` as [`admit`] allows it: a mesh
/// through its any-hit query, the other shapes through their hit.
#[inline(always)]
pub(crate) fn blocks_admitted(shape: &Shape, ray: &Ray, t_max: f32, admit: Admit) -> bool {
    match (admit, shape) {
        (Admit::All, Shape::Mesh(m)) => m.occluded(ray, t_max, NO_PART),
        (Admit::AllBut(part), Shape::Mesh(m)) => m.occluded(ray, t_max, part),
        _ => hit_admitted(shape, ray, t_max, admit).is_some(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_by_kind() {
        let from = |inward| Leaving { prim: PrimId(3), inward, part: 7 };
        // Another primitive: everything.
        for kind in [LeavingKind::Flat, LeavingKind::Convex, LeavingKind::Mesh, LeavingKind::Own] {
            assert_eq!(admit(from(true), PrimId(4), kind), Admit::All);
            assert_eq!(admit(Leaving::NOTHING, PrimId(3), kind), Admit::All);
        }
        assert_eq!(admit(from(true), PrimId(3), LeavingKind::Flat), Admit::Nothing);
        assert_eq!(admit(from(false), PrimId(3), LeavingKind::Flat), Admit::Nothing);
        assert_eq!(admit(from(true), PrimId(3), LeavingKind::Convex), Admit::Exit);
        assert_eq!(admit(from(false), PrimId(3), LeavingKind::Convex), Admit::Nothing);
        assert_eq!(admit(from(false), PrimId(3), LeavingKind::Mesh), Admit::AllBut(7));
        assert_eq!(admit(from(true), PrimId(3), LeavingKind::Own), Admit::Own(true));
    }
}
