//! Stage 2, shapes: each `[[objects]]` entry as a primitive, its geometry checked
//! (degenerate triangles, quads, cylinders and tori are refused with the object's line),
//! its meshes read through the OBJ cache, its material named by index. A glTF mesh, or an
//! OBJ without a `material` whose MTL gives it its own, becomes one primitive per (node,
//! primitive, material), its materials (from `assets.rs`) appended to the scene's unless
//! the object names one.

use super::assets::to_glint;
use super::obj_cache::ObjCache;
use crate::asset::Asset;
use crate::desc::{FractalKind, Origin, SceneDesc, SceneError, ShapeDesc};
use crate::geometry::{
    AaBox, Cylinder, Fractal, Mesh, MeshTransform, Plane, Quad, Shape, Sphere, Torus, Triangle,
};
use crate::ids::MaterialId;
use crate::limits::MeshBudget;
use crate::material::Material;
use crate::obj::{ObjFileError, ObjMesh};
use crate::scene::Primitive;
use crate::texture::Texture;
use std::collections::HashSet;
use std::path::Path;
use std::sync::Arc;

/// The primitives in file order, and a label for each (`objects[i] (type)`); the materials
/// of model files are appended to `materials`, their textures to `textures`.
pub(super) fn build(
    desc: &SceneDesc,
    dir: &Path,
    materials: &mut Vec<Material>,
    textures: &mut Vec<Texture>,
) -> Result<(Vec<Primitive>, Vec<String>), SceneError> {
    let err = |line: u32, message: String| SceneError::new(&desc.file, line, message);
    let mut objs = ObjCache::default();
    check_mesh_budget(desc, dir, &mut objs)?;
    let mut primitives = Vec::with_capacity(desc.objects.len());
    let mut labels = Vec::with_capacity(desc.objects.len());
    for obj in &desc.objects {
        let o = &obj.origin;
        let at = |field: &str, what: &str| {
            err(o.line_of(field), format!("objects[{}].{field} {what}", o.index))
        };
        let file_asset = match obj.shape {
            ShapeDesc::Mesh { ref path, .. } if crate::asset::is_gltf(path) => {
                let line = o.line_of("path");
                Some(
                    crate::asset::gltf::load_cached(&dir.join(path))
                        .map_err(|e| err(line, format!("objects[{}].path: {e}", o.index)))?,
                )
            }
            ShapeDesc::Mesh { ref path, .. } if obj.material.is_empty() => {
                let mesh = objs.load(&desc.file, path).map_err(|e| obj_error(desc, o, path, e))?;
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
            let parts = to_glint(&asset, &transform, own.is_some(), textures);
            let base = materials.len() as u32;
            materials.extend(parts.materials);
            for (mesh, m, label) in parts.meshes {
                primitives.push(Primitive {
                    shape: Shape::Mesh(Arc::new(mesh)),
                    // Lazily: an overridden mesh carries u32::MAX.
                    material: MaterialId(own.unwrap_or_else(|| base + m)),
                });
                labels.push(format!("objects[{}] (mesh {label})", o.index));
            }
            continue;
        }
        if obj.material.is_empty() {
            return Err(at(
                "type",
                "needs a material: its file has none (only glTF files and OBJ files with MTL \
                 materials carry their own)",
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
            ShapeDesc::Fractal { kind: FractalKind::Menger, center, scale, iterations } => (
                Shape::Fractal(
                    Fractal::menger(center, scale, iterations)
                        .ok_or_else(|| at("iterations", "is out of range, or scale is not > 0"))?,
                ),
                "fractal",
            ),
            ShapeDesc::Mesh { ref path, translate, scale, rotate_y } => {
                let obj = objs.load(&desc.file, path).map_err(|e| obj_error(desc, o, path, e))?;
                let transform = MeshTransform { scale, rotate_y, translate };
                let mesh = Mesh::from_obj(&obj, &transform);
                check_transformed(&mesh, obj.triangles.len()).map_err(|why| at("scale", &why))?;
                (Shape::Mesh(Arc::new(mesh)), "mesh")
            }
        };
        let material =
            desc.materials.iter().position(|m| m.name == obj.material).ok_or_else(|| {
                at("material", &format!("names no material: \"{}\"", obj.material))
            })?;
        primitives.push(Primitive { shape, material: MaterialId(material as u32) });
        labels.push(format!("objects[{}] ({kind})", o.index));
    }

    Ok((primitives, labels))
}

/// Refuses a scene whose meshes, all together, would take more than
/// [`crate::limits::MeshBudget`] allows, before any mesh is built: each object's triangles
/// count (a file used by several objects counts once per object, as each builds its own
/// mesh), and each distinct file's parsed data counts once. The files are read through the
/// same caches the build then uses, so nothing is read twice.
fn check_mesh_budget(desc: &SceneDesc, dir: &Path, objs: &mut ObjCache) -> Result<(), SceneError> {
    let mut budget = MeshBudget::default();
    // Files already charged, by the address of their shared data.
    let mut charged: HashSet<usize> = HashSet::new();
    for obj in &desc.objects {
        let ShapeDesc::Mesh { ref path, .. } = obj.shape else { continue };
        let o = &obj.origin;
        let err = |message: String| {
            SceneError::new(
                &desc.file,
                o.line_of("path"),
                format!("objects[{}].path {message}", o.index),
            )
        };
        let (new, data, triangles) = if crate::asset::is_gltf(path) {
            let asset = crate::asset::gltf::load_cached(&dir.join(path)).map_err(|e| {
                SceneError::new(
                    &desc.file,
                    o.line_of("path"),
                    format!("objects[{}].path: {e}", o.index),
                )
            })?;
            let triangles = asset.meshes.iter().map(|m| m.triangles.len()).sum();
            (charged.insert(Arc::as_ptr(&asset) as usize), asset_data_bytes(&asset), triangles)
        } else {
            let mesh = objs.load(&desc.file, path).map_err(|e| obj_error(desc, o, path, e))?;
            (
                charged.insert(Arc::as_ptr(&mesh) as usize),
                obj_data_bytes(&mesh),
                mesh.triangles.len(),
            )
        };
        if new {
            budget.charge_file_data(data).map_err(err)?;
        }
        budget.charge_triangles(triangles).map_err(err)?;
    }
    Ok(())
}

/// The parsed size of an OBJ file.
fn obj_data_bytes(m: &ObjMesh) -> u64 {
    use std::mem::size_of_val;
    (size_of_val(m.positions.as_slice())
        + size_of_val(m.uvs.as_slice())
        + size_of_val(m.normals.as_slice())
        + size_of_val(m.triangles.as_slice())) as u64
}

/// The parsed size of a glTF file's meshes (its images are charged to the texture budget
/// when decoded).
fn asset_data_bytes(a: &Asset) -> u64 {
    use std::mem::size_of_val;
    a.meshes
        .iter()
        .map(|m| {
            (size_of_val(m.positions.as_slice())
                + size_of_val(m.normals.as_slice())
                + size_of_val(m.uvs.as_slice())
                + size_of_val(m.tangents.as_slice())
                + size_of_val(m.triangles.as_slice())
                + size_of_val(m.materials.as_slice())) as u64
        })
        .sum()
}

/// The scene error for an OBJ that could not be had.
fn obj_error(desc: &SceneDesc, o: &Origin, path: &Path, e: ObjFileError) -> SceneError {
    let at = |message: String| SceneError::new(&desc.file, o.line_of("path"), message);
    match e {
        ObjFileError::Obj(file, e) => SceneError::new(file, e.line, e.message),
        ObjFileError::Read(_, why) => at(format!(
            "objects[{}].path: cannot read {:?}: {why}",
            o.index,
            path.display().to_string()
        )),
        other => at(format!("objects[{}].path: {other}", o.index)),
    }
}

/// A mesh's vertices are checked within `limits::MAX_COORD` as read, but the object's
/// `scale` and `translate` can still carry them past what `f32` holds; such a triangle
/// would silently drop out of the BVH (its bounds are not finite). Refuse it instead: the
/// file must render as it says or not at all.
fn check_transformed(mesh: &Mesh, triangles: usize) -> Result<(), String> {
    let b = mesh.bounds();
    let limit = crate::limits::MAX_COORD as f32;
    let within = |v: crate::math::Vec3| v.is_finite() && v.abs().max_element() <= limit;
    let contained = mesh.is_empty() || (within(b.min) && within(b.max));
    if mesh.len() < triangles || !contained {
        return Err(format!(
            "and translate take the mesh's vertices beyond {:e} (or past what f32 holds): \
             scale it down or move it nearer the origin",
            crate::limits::MAX_COORD
        ));
    }
    Ok(())
}
