//! The geometry rules of [`Scene::validate`]: primitives' attributes and indices,
//! instances' matrices and world extents, skins and morph weights.

use glam::Mat3;

use super::{Checked, SceneError, check_attribute, check_finite, check_index, check_matrix};
use crate::{Instance, Primitive, Scene};

/// Mesh weights, skins and the instances they deform: finite weights and matrices, a
/// matrix per joint, joints among the hierarchy's placements, skins that exist.
pub(super) fn check_deformation(scene: &Scene) -> Checked {
    for (m, mesh) in scene.meshes.iter().enumerate() {
        check_finite(&format!("meshes[{m}].weights"), &mesh.weights)?;
    }
    let placements = scene.hierarchy.as_ref().map_or(0, |h| h.placements.len());
    for (s, skin) in scene.skins.iter().enumerate() {
        if skin.inverse_bind_matrices.len() != skin.joints.len() {
            return Err(SceneError::new(
                format!("skins[{s}].inverse_bind_matrices"),
                format!(
                    "has {} matrices for {} joints",
                    skin.inverse_bind_matrices.len(),
                    skin.joints.len()
                ),
            ));
        }
        for (j, m) in skin.inverse_bind_matrices.iter().enumerate() {
            check_matrix(&format!("skins[{s}].inverse_bind_matrices[{j}]"), m)?;
        }
        if let Some(j) = skin.joints.iter().position(|&p| p >= placements) {
            return Err(SceneError::new(
                format!("skins[{s}].joints[{j}]"),
                format!("names no placement of the hierarchy ({placements} placements)"),
            ));
        }
    }
    for (i, instance) in scene.instances.iter().enumerate() {
        check_index(
            &format!("instances[{i}].skin"),
            instance.skin,
            scene.skins.len(),
            "skins",
        )?;
    }
    Ok(())
}

pub(super) fn check_primitive(path: &str, primitive: &Primitive, materials: usize) -> Checked {
    let vertices = primitive.positions.len();
    if vertices == 0 {
        return Err(SceneError::new(
            format!("{path}.positions"),
            "is empty: a primitive has at least one vertex",
        ));
    }
    check_attribute(&format!("{path}.positions"), &primitive.positions, vertices)?;
    check_attribute(&format!("{path}.normals"), &primitive.normals, vertices)?;
    for (set, coords) in primitive.tex_coords.iter().enumerate() {
        check_attribute(&format!("{path}.tex_coords[{set}]"), coords, vertices)?;
    }
    if let Some(colors) = &primitive.colors {
        check_attribute(&format!("{path}.colors"), colors, vertices)?;
    }
    if let Some(tangents) = &primitive.tangents {
        check_attribute(&format!("{path}.tangents"), tangents, vertices)?;
    }
    for (t, target) in primitive.morph_targets.iter().enumerate() {
        let lists = [
            ("positions", &target.positions),
            ("normals", &target.normals),
            ("tangents", &target.tangents),
        ];
        for (name, list) in lists {
            if !list.is_empty() {
                check_attribute(&format!("{path}.morph_targets[{t}].{name}"), list, vertices)?;
            }
        }
    }
    if let Some(skin) = &primitive.skin_weights {
        let at = format!("{path}.skin_weights");
        if skin.influences == 0 || !skin.influences.is_multiple_of(4) {
            return Err(SceneError::new(
                format!("{at}.influences"),
                format!("{} is not a positive multiple of 4", skin.influences),
            ));
        }
        let expected = vertices.saturating_mul(skin.influences);
        for (name, len) in [
            ("joints", skin.joints.len()),
            ("weights", skin.weights.len()),
        ] {
            if len != expected {
                return Err(SceneError::new(
                    format!("{at}.{name}"),
                    format!(
                        "has {len} entries, {expected} expected ({} a vertex)",
                        skin.influences
                    ),
                ));
            }
        }
        check_finite(&format!("{at}.weights"), &skin.weights)?;
    }
    if !primitive.indices.len().is_multiple_of(3) {
        return Err(SceneError::new(
            format!("{path}.indices"),
            format!(
                "holds {} indices, not a whole number of triangles",
                primitive.indices.len()
            ),
        ));
    }
    if let Some(i) = primitive
        .indices
        .iter()
        .position(|&v| v as usize >= vertices)
    {
        return Err(SceneError::new(
            format!("{path}.indices[{i}]"),
            format!(
                "vertex {} does not exist (the primitive has {vertices} positions)",
                primitive.indices[i]
            ),
        ));
    }
    check_index(
        &format!("{path}.material"),
        primitive.material,
        materials,
        "materials",
    )
}

pub(super) fn check_instance(path: &str, instance: &Instance, meshes: usize) -> Checked {
    check_index(
        &format!("{path}.mesh"),
        Some(instance.mesh),
        meshes,
        "meshes",
    )?;
    check_matrix(
        &format!("{path}.world_from_local"),
        &instance.world_from_local,
    )?;
    check_finite(
        &format!("{path}.normal_matrix"),
        &Mat3::to_cols_array(&instance.normal_matrix),
    )
}

/// Every world position of `instance` (whose mesh's coordinates are at most `extent`
/// in magnitude) within `f32`'s range: a finite matrix of 3e38 would still take them to
/// infinity, and converters write world positions.
pub(super) fn check_world_extent(path: &str, instance: &Instance, extent: f64) -> Checked {
    let m = instance.world_from_local.as_dmat4();
    for row in 0..3 {
        let r = m.row(row);
        let bound = (r.x.abs() + r.y.abs() + r.z.abs()) * extent + r.w.abs();
        if bound > f64::from(f32::MAX) {
            return Err(SceneError::new(
                format!("{path}.world_from_local"),
                format!(
                    "takes its mesh's positions (up to {extent:e}) as far as {bound:e}, past \
                     single precision's {:e}",
                    f32::MAX
                ),
            ));
        }
    }
    Ok(())
}
