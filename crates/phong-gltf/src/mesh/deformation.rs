//! The attributes that deform a primitive: morph targets (POSITION, NORMAL and TANGENT
//! displacements) and skin joints and weights, each read through the [`VertexReader`],
//! checked against the primitive's vertex count, kept for the vertices it draws and
//! spent from the geometry budget.

use phong_scene::deform::{MorphTarget, SkinWeights};

use super::{GeometryBudget, VertexReader};
use crate::error::ImportError;

/// Checks an attribute's element count against the primitive's vertices (its name and
/// count; an error naming both otherwise).
pub(super) type LengthCheck<'a> = dyn Fn(&str, usize) -> Result<(), ImportError> + 'a;

/// The most morph targets a primitive may have.
pub(super) const MAX_MORPH_TARGETS: usize = 256;

/// A primitive's morph targets (POSITION, NORMAL and TANGENT displacements), each as
/// long as its positions.
pub(super) fn morph_targets(
    primitive: &gltf::Primitive<'_>,
    reader: &mut VertexReader<'_, '_>,
    kept: Option<&[u32]>,
    budget: &mut GeometryBudget,
    same_length: &LengthCheck<'_>,
) -> Result<Vec<MorphTarget>, ImportError> {
    let count = primitive.morph_targets().len();
    if count > MAX_MORPH_TARGETS {
        return Err(ImportError::Limit {
            what: "the morph targets of a primitive".to_owned(),
            value: count as u64,
            limit: MAX_MORPH_TARGETS as u64,
        });
    }
    let mut targets = Vec::with_capacity(count);
    for (t, target) in primitive.morph_targets().enumerate() {
        let mut read =
            |a: Option<gltf::Accessor<'_>>, name: &str| -> Result<Vec<[f32; 3]>, ImportError> {
                let Some(a) = a else {
                    return Ok(Vec::new());
                };
                let v = reader.read::<3>(&a, budget)?;
                same_length(&format!("morph target {t} {name}"), v.len())?;
                let v = v.keep(kept);
                budget.spend(v.len() as u64 * 12, || format!("morph target {t} {name}"))?;
                Ok(v)
            };
        targets.push(MorphTarget {
            positions: read(target.positions(), "POSITION")?,
            normals: read(target.normals(), "NORMAL")?,
            tangents: read(target.tangents(), "TANGENT")?,
        });
    }
    Ok(targets)
}

/// A primitive's JOINTS_n and WEIGHTS_n sets (read while both of a set exist), the
/// weights of each vertex normalised to sum 1; `None` without JOINTS_0.
pub(super) fn skin_weights(
    primitive: &gltf::Primitive<'_>,
    reader: &mut VertexReader<'_, '_>,
    kept: Option<&[u32]>,
    budget: &mut GeometryBudget,
    same_length: &LengthCheck<'_>,
) -> Result<Option<SkinWeights>, ImportError> {
    use gltf::mesh::Semantic;
    // Per set, its joints and weights a vertex.
    type Set = (Vec<[f32; 4]>, Vec<[f32; 4]>);
    let mut sets: Vec<Set> = Vec::new();
    for set in 0..8 {
        let (Some(j), Some(w)) = (
            primitive.get(&Semantic::Joints(set)),
            primitive.get(&Semantic::Weights(set)),
        ) else {
            break;
        };
        let joints = reader.read::<4>(&j, budget)?;
        same_length(&format!("JOINTS_{set}"), joints.len())?;
        let joints = joints.keep(kept);
        let weights = reader.read::<4>(&w, budget)?;
        same_length(&format!("WEIGHTS_{set}"), weights.len())?;
        let weights = weights.keep(kept);
        budget.spend(joints.len() as u64 * 24, || {
            format!("JOINTS_{set} and WEIGHTS_{set}")
        })?;
        sets.push((joints, weights));
    }
    let Some(first) = sets.first() else {
        return Ok(None);
    };
    let vertices = first.0.len();
    let influences = 4 * sets.len();
    let mut out = SkinWeights {
        influences,
        joints: Vec::with_capacity(vertices * influences),
        weights: Vec::with_capacity(vertices * influences),
    };
    for v in 0..vertices {
        let start = out.weights.len();
        for (joints, weights) in &sets {
            for k in 0..4 {
                // Joint indices past u16 cannot name a joint: the skin check refuses them.
                out.joints
                    .push(joints[v][k].clamp(0.0, f32::from(u16::MAX)) as u16);
                let w = weights[v][k];
                out.weights
                    .push(if w.is_finite() && w > 0.0 { w } else { 0.0 });
            }
        }
        let sum: f32 = out.weights[start..].iter().sum();
        if sum > 0.0 && sum.is_finite() {
            out.weights[start..].iter_mut().for_each(|w| *w /= sum);
        }
    }
    Ok(Some(out))
}
