//! Vectors, rays and colours. glam's `Vec3A` is the one 3-vector type: 16 bytes,
//! SIMD-friendly, used for points, directions and linear RGB alike.

pub use glam::Vec3A as Vec3;

/// Linear RGB radiance or reflectance. The same type as [`Vec3`]: `x` is red.
pub type Rgb = glam::Vec3A;

/// A ray `o + t * d`. `d` need not be unit length unless a function says so.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub o: Vec3,
    pub d: Vec3,
}

impl Ray {
    #[inline]
    pub fn new(o: Vec3, d: Vec3) -> Ray {
        Ray { o, d }
    }

    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.o + self.d * t
    }
}

/// An axis-aligned bounding box; empty when `min > max` on any axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub const EMPTY: Aabb =
        Aabb { min: Vec3::splat(f32::INFINITY), max: Vec3::splat(f32::NEG_INFINITY) };

    pub fn union(self, other: Aabb) -> Aabb {
        Aabb { min: self.min.min(other.min), max: self.max.max(other.max) }
    }

    pub fn grow(self, p: Vec3) -> Aabb {
        Aabb { min: self.min.min(p), max: self.max.max(p) }
    }
}

/// An orthonormal basis whose `z` is a given unit normal; shading happens in it.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub x: Vec3,
    pub y: Vec3,
    pub z: Vec3,
}

impl Frame {
    /// The branchless basis of Duff et al. 2017, "Building an Orthonormal Basis, Revisited".
    pub fn from_z(n: Vec3) -> Frame {
        let sign = 1.0f32.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        Frame {
            x: Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
            y: Vec3::new(b, sign + n.y * n.y * a, -n.y),
            z: n,
        }
    }

    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.x * v.x + self.y * v.y + self.z * v.z
    }

    /// `v` in this frame's coordinates (the inverse of [`Frame::to_world`]).
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.x), v.dot(self.y), v.dot(self.z))
    }
}

/// Bound on the relative rounding error of `n` chained f32 operations (pbrt's `gamma`).
#[inline]
pub const fn gamma(n: i32) -> f32 {
    let e = f32::EPSILON * 0.5 * n as f32;
    e / (1.0 - e)
}

/// Moves a surface point off the surface along the geometric normal `ng`, to the side `w`
/// points to, by enough to clear the point's rounding error `err` (per axis, absolute).
/// A ray spawned from the result with `t > 0` cannot hit the surface it left through
/// rounding, at any scale (pbrt-v4 `OffsetRayOrigin`). Instead of pbrt's rounding of each
/// component away from `p`, the offset grows by one unit of `p`'s largest component, which
/// covers the rounding of the addition with plain arithmetic.
#[inline]
pub fn offset_origin(p: Vec3, err: Vec3, ng: Vec3, w: Vec3) -> Vec3 {
    let d = ng.abs().dot(err) + p.abs().max_element() * f32::EPSILON;
    let offset = ng * d;
    if w.dot(ng) < 0.0 { p - offset } else { p + offset }
}

/// The luminance weights of Rec. 709 primaries.
#[inline]
pub fn luminance(c: Rgb) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}
