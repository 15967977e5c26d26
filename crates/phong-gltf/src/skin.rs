//! The file's skins (glTF 2.0 section 3.7.3), read from the JSON the parse took out:
//! joints as placements of the scene's hierarchy, inverse bind matrices, and which
//! instances each skin deforms. A skin that cannot be used is skipped with a warning
//! naming it, and the meshes it would have deformed are drawn as the file gives them.

use glam::Mat4;
use phong_scene::Scene;
use phong_scene::deform::Skin;
use serde::Deserialize;

use crate::accessor::{Buffers, read_floats};
use crate::parse::TakenOut;

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct JsonSkin {
    name: Option<String>,
    joints: Vec<usize>,
    inverse_bind_matrices: Option<usize>,
}

/// The most joints a skin may have (JOINTS_n name them with 16 bits).
pub(crate) const MAX_JOINTS: usize = 1 << 16;

/// Adds the file's skins to `scene` (whose hierarchy and instances are placed) and
/// binds the instances of skinned nodes to them.
pub(crate) fn convert(
    taken_out: &TakenOut,
    document: &gltf::Document,
    buffers: &Buffers<'_>,
    max_accessor_elements: usize,
    scene: &mut Scene,
    warnings: &mut Vec<String>,
) {
    let Some(json) = &taken_out.skins else {
        return;
    };
    let Some(list) = json.as_array() else {
        warnings.push("skins: not an array: ignored".to_owned());
        return;
    };
    // Per skin of the file, its index in scene.skins (None: skipped).
    let mut kept: Vec<Option<usize>> = Vec::with_capacity(list.len());
    for (s, value) in list.iter().enumerate() {
        match convert_skin(value, document, buffers, max_accessor_elements, scene) {
            Ok(skin) => {
                scene.skins.push(skin);
                kept.push(Some(scene.skins.len() - 1));
            }
            Err(e) => {
                warnings.push(format!(
                    "skin {s}: {e}: skipped; its meshes are not deformed"
                ));
                kept.push(None);
            }
        }
    }
    for (index, instance) in scene.instances.iter_mut().enumerate() {
        let Some(value) = taken_out
            .node_skins
            .get(instance.node)
            .and_then(Option::as_ref)
        else {
            continue;
        };
        let Some(file_skin) = value.as_u64().map(|s| s as usize) else {
            warnings.push(format!(
                "node {}: skin {value} is not an index",
                instance.node
            ));
            continue;
        };
        let Some(&Some(skin)) = kept.get(file_skin) else {
            if file_skin >= kept.len() {
                warnings.push(format!(
                    "node {}: skin {file_skin} does not exist ({} skins)",
                    instance.node,
                    kept.len()
                ));
            }
            continue;
        };
        let joints = scene.skins[skin].joints.len();
        let mesh = &scene.meshes[instance.mesh];
        let largest = mesh
            .primitives
            .iter()
            .filter_map(|p| p.skin_weights.as_ref())
            .flat_map(|w| w.joints.iter().zip(&w.weights))
            .filter(|(_, w)| **w > 0.0)
            .map(|(j, _)| usize::from(*j))
            .max();
        match largest {
            None => warnings.push(format!(
                "node {}: its mesh {} has no JOINTS_0 and WEIGHTS_0; skin {file_skin} is not applied",
                instance.node, instance.mesh
            )),
            Some(j) if j >= joints => warnings.push(format!(
                "node {} (instance {index}): its mesh names joint {j} of skin {file_skin}, which has {joints}; not skinned",
                instance.node
            )),
            Some(_) => instance.skin = Some(skin),
        }
    }
}

/// One skin, its joints found among the scene's placements.
fn convert_skin(
    value: &serde_json::Value,
    document: &gltf::Document,
    buffers: &Buffers<'_>,
    max_accessor_elements: usize,
    scene: &Scene,
) -> Result<Skin, String> {
    let json = JsonSkin::deserialize(value).map_err(|e| e.to_string())?;
    if json.joints.is_empty() || json.joints.len() > MAX_JOINTS {
        return Err(format!(
            "{} joints (1 to {MAX_JOINTS} expected)",
            json.joints.len()
        ));
    }
    let placements = &scene
        .hierarchy
        .as_ref()
        .ok_or("the scene keeps no hierarchy")?
        .placements;
    let joints = json
        .joints
        .iter()
        .map(|&node| {
            placements
                .iter()
                .position(|p| p.node == node)
                .ok_or_else(|| format!("joint node {node} is not in the scene"))
        })
        .collect::<Result<Vec<usize>, String>>()?;
    let inverse_bind_matrices = match json.inverse_bind_matrices {
        None => vec![Mat4::IDENTITY; joints.len()],
        Some(index) => {
            let accessor = document
                .accessors()
                .nth(index)
                .ok_or_else(|| format!("inverseBindMatrices accessor {index} does not exist"))?;
            if accessor.count() > MAX_JOINTS {
                return Err(format!(
                    "inverseBindMatrices accessor {index} has {} matrices, more than a skin's \
                     {MAX_JOINTS} joints",
                    accessor.count()
                ));
            }
            let matrices = read_floats::<16>(&accessor, buffers, max_accessor_elements)
                .map_err(|e| format!("inverseBindMatrices: {e}"))?;
            if matrices.len() < joints.len() {
                return Err(format!(
                    "{} inverse bind matrices for {} joints",
                    matrices.len(),
                    joints.len()
                ));
            }
            let matrices: Vec<Mat4> = matrices
                .iter()
                .take(joints.len())
                .map(Mat4::from_cols_array)
                .collect();
            if matrices.iter().any(|m| !m.is_finite()) {
                return Err("an inverse bind matrix is not finite".to_owned());
            }
            matrices
        }
    };
    Ok(Skin {
        name: json.name,
        joints,
        inverse_bind_matrices,
    })
}
