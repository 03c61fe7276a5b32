//! The range check at the step from the file's `f64` numbers to the renderer's `f32`:
//! geometry whose coordinates or lengths `f32` ray tests cannot represent is refused
//! here, naming the field, instead of vanishing or turning into NaN when rendered.
//!
//! A sphere of radius 1e20 passes every `f64` check, but its squared radius (1e40) is
//! infinite in `f32` and the sphere is never hit; a radius of 1e-25 squares to 0. So
//! coordinates and lengths are kept within [`MAX_COORD`], and non-zero lengths at least
//! [`MIN_LENGTH`]. Directions (`up`, `axis`, `normal`) are not limited: they are
//! normalised in `f64` wherever they are used.

use super::ShapeDesc;
use super::fields::{Res, Section};
use crate::limits::{MAX_COORD, MIN_LENGTH};
use crate::math::Vec3;

/// Refuses a point (a position, a corner, an edge) beyond [`MAX_COORD`] on any axis.
pub(super) fn point(s: &Section<'_, '_>, key: &str, points: &[Vec3]) -> Res<()> {
    let Some(far) =
        points.iter().flat_map(|p| p.to_array()).find(|x| f64::from(x.abs()) > MAX_COORD)
    else {
        return Ok(());
    };
    Err(s.err_at(
        s.line_of(key),
        format!(
            "{} has a coordinate of {far:e}: beyond {MAX_COORD:e}, the largest the renderer's \
             f32 ray tests can represent (its square would overflow)",
            s.field_path(key)
        ),
    ))
}

/// Refuses a length (`> 0` already) outside `[MIN_LENGTH, MAX_COORD]`.
pub(super) fn length(s: &Section<'_, '_>, key: &str, x: f32) -> Res<()> {
    let v = f64::from(x);
    let why = if v > MAX_COORD {
        format!(
            "beyond {MAX_COORD:e}, the largest length the renderer's f32 ray tests can represent (its square would overflow)"
        )
    } else if v < MIN_LENGTH {
        format!(
            "below {MIN_LENGTH:e}, the smallest length the renderer's f32 ray tests can represent (its square would underflow to 0)"
        )
    } else {
        return Ok(());
    };
    Err(s.err_at(s.line_of(key), format!("{} is {x:e}: {why}", s.field_path(key))))
}

/// The range checks of one object's shape.
pub(super) fn shape(s: &Section<'_, '_>, shape: &ShapeDesc) -> Res<()> {
    match shape {
        ShapeDesc::Sphere { center, radius } => {
            point(s, "center", &[*center])?;
            length(s, "radius", *radius)
        }
        ShapeDesc::Plane { normal, offset } => {
            // The plane's distance from the origin, `offset / |normal|`, is what the ray
            // test uses once the normal is unit length.
            let distance = f64::from(offset.abs()) / normal.as_dvec3().length();
            if distance > MAX_COORD {
                return Err(s.err_at(
                    s.line_of("offset"),
                    format!(
                        "{} / |{}| puts the plane {distance:e} from the origin: beyond \
                         {MAX_COORD:e}, the largest the renderer's f32 ray tests can represent",
                        s.field_path("offset"),
                        s.field_path("normal")
                    ),
                ));
            }
            Ok(())
        }
        ShapeDesc::Triangle { vertices } => point(s, "vertices", vertices),
        ShapeDesc::Quad { corner, edge_u, edge_v } => {
            point(s, "corner", &[*corner])?;
            point(s, "edge_u", &[*edge_u])?;
            point(s, "edge_v", &[*edge_v])
        }
        ShapeDesc::Box { min, max } => {
            point(s, "min", &[*min])?;
            point(s, "max", &[*max])
        }
        ShapeDesc::Cylinder { base, top, radius } => {
            point(s, "base", &[*base])?;
            point(s, "top", &[*top])?;
            length(s, "radius", *radius)
        }
        ShapeDesc::Torus { center, major_radius, minor_radius, .. } => {
            point(s, "center", &[*center])?;
            length(s, "major_radius", *major_radius)?;
            length(s, "minor_radius", *minor_radius)
        }
        ShapeDesc::Fractal { center, scale, .. } => {
            point(s, "center", &[*center])?;
            length(s, "scale", *scale)
        }
        ShapeDesc::Mesh { translate, scale, .. } => {
            point(s, "translate", &[*translate])?;
            for x in scale.to_array() {
                length(s, "scale", x)?;
            }
            Ok(())
        }
    }
}
