//! What glTF output adds for a scene that keeps its animations: one node per placement
//! of the hierarchy (its rest transform and children), skins, the primitives' joints,
//! weights and morph targets, and the animations, their channels aimed at the written
//! nodes, lights, materials, cameras and meshes.
//!
//! A file node reached by several paths was imported as several placements; its
//! channels are written once per placement. Channels phong does not play (pointers to
//! properties its lighting does not model) are not written, and are listed in
//! `extras.phong.not_carried`.

use phong_scene::animation::{AnimationTarget, Interpolation, NodeProperty};
use phong_scene::deform::{MorphTarget, SkinWeights};
use phong_scene::pointer::Property;
use phong_scene::pose::{Hierarchy, LocalTransform};
use phong_scene::{Primitive, Scene};
use serde_json::{Value, json};

use super::Builder;

/// Whether glTF output keeps the animations (and so the hierarchy, skins and morph
/// targets): the scene has animations and the hierarchy they move.
pub(crate) fn keeps_animations(scene: &Scene) -> bool {
    scene.hierarchy.is_some() && !scene.animations.is_empty()
}

/// One node per placement, with its rest transform and its children.
pub(crate) fn placement_nodes(hierarchy: &Hierarchy) -> Vec<Value> {
    let mut nodes: Vec<Value> = hierarchy
        .placements
        .iter()
        .map(|p| match p.rest {
            LocalTransform::Trs {
                translation,
                rotation,
                scale,
            } => json!({
                "translation": translation.to_array(),
                "rotation": rotation.to_array(),
                "scale": scale.to_array(),
            }),
            LocalTransform::Matrix { matrix } => json!({"matrix": matrix.to_cols_array()}),
        })
        .collect();
    for (i, p) in hierarchy.placements.iter().enumerate() {
        if let Some(parent) = p.parent {
            add_child(&mut nodes[parent], i);
        }
    }
    nodes
}

fn add_child(node: &mut Value, child: usize) {
    match node["children"].as_array_mut() {
        Some(children) => children.push(json!(child)),
        None => node["children"] = json!([child]),
    }
}

/// Puts `key: value` on node `at`, or on a new child of it (no transform) when the node
/// already has that key (a node carries one mesh, one camera, one light).
pub(crate) fn attach(nodes: &mut Vec<Value>, at: usize, key: &str, value: Value) -> usize {
    if nodes[at].get(key).is_none() {
        nodes[at][key] = value;
        return at;
    }
    nodes.push(json!({ key: value }));
    let child = nodes.len() - 1;
    add_child(&mut nodes[at], child);
    child
}

/// The indices of root nodes: placements without a parent, and the nodes after the
/// placements that no node has as a child.
pub(crate) fn roots(hierarchy: &Hierarchy, nodes: &[Value]) -> Vec<usize> {
    let mut is_child = vec![false; nodes.len()];
    for node in nodes {
        for c in node["children"].as_array().into_iter().flatten() {
            if let Some(c) = c.as_u64().and_then(|c| is_child.get_mut(c as usize)) {
                *c = true;
            }
        }
    }
    let placements = hierarchy.placements.len();
    (0..nodes.len())
        .filter(|&i| {
            if i < placements {
                hierarchy.placements[i].parent.is_none()
            } else {
                !is_child[i]
            }
        })
        .collect()
}

/// The primitive's JOINTS_n and WEIGHTS_n sets into `attributes`.
pub(crate) fn skin_attributes(
    b: &mut Builder,
    skin: &SkinWeights,
    attributes: &mut serde_json::Map<String, Value>,
) {
    let n = skin.influences;
    if n == 0 {
        return;
    }
    for set in 0..n / 4 {
        let first = set * 4;
        let joints: Vec<[u16; 4]> = skin
            .joints
            .chunks_exact(n)
            .map(|j| std::array::from_fn(|k| j[first + k]))
            .collect();
        let weights: Vec<[f32; 4]> = skin
            .weights
            .chunks_exact(n)
            .map(|w| std::array::from_fn(|k| w[first + k]))
            .collect();
        attributes.insert(format!("JOINTS_{set}"), json!(b.joints(&joints)));
        attributes.insert(
            format!("WEIGHTS_{set}"),
            json!(b.accessor(&weights, "VEC4", false, Some(34962))),
        );
    }
}

/// The primitive's morph targets (`targets`), or `None` without any.
pub(crate) fn morph_targets(b: &mut Builder, primitive: &Primitive) -> Option<Value> {
    if primitive.morph_targets.is_empty() {
        return None;
    }
    let targets: Vec<Value> = primitive
        .morph_targets
        .iter()
        .map(|t: &MorphTarget| {
            let mut target = serde_json::Map::new();
            if !t.positions.is_empty() {
                target.insert(
                    "POSITION".into(),
                    json!(b.accessor(&t.positions, "VEC3", true, Some(34962))),
                );
            }
            if !t.normals.is_empty() {
                target.insert(
                    "NORMAL".into(),
                    json!(b.accessor(&t.normals, "VEC3", false, Some(34962))),
                );
            }
            Value::Object(target)
        })
        .collect();
    Some(Value::Array(targets))
}

/// The scene's skins, their joints being the placement nodes.
pub(crate) fn skins(b: &mut Builder, scene: &Scene) -> Vec<Value> {
    scene
        .skins
        .iter()
        .map(|skin| {
            let matrices: Vec<[f32; 16]> = skin
                .inverse_bind_matrices
                .iter()
                .map(glam::Mat4::to_cols_array)
                .collect();
            let mut out = json!({
                "joints": skin.joints,
                "inverseBindMatrices": b.accessor(&matrices, "MAT4", false, None),
            });
            if let Some(name) = &skin.name {
                out["name"] = json!(name);
            }
            out
        })
        .collect()
}

/// The animations, and a line for each channel left out (for `not_carried`).
pub(crate) fn animations(b: &mut Builder, scene: &Scene) -> (Vec<Value>, Vec<String>) {
    let Some(hierarchy) = &scene.hierarchy else {
        return (Vec::new(), Vec::new());
    };
    let mut left_out = Vec::new();
    let mut out = Vec::new();
    for (a, animation) in scene.animations.iter().enumerate() {
        let mut samplers = Vec::new();
        let mut channels = Vec::new();
        for channel in &animation.channels {
            let targets = targets(scene, hierarchy, &channel.target);
            if targets.is_empty() {
                left_out.push(format!(
                    "animation {a}: a channel on {}, which phong does not play",
                    describe(&channel.target)
                ));
                continue;
            }
            let sampler = &channel.sampler;
            let times: Vec<[f32; 1]> = sampler.times_s.iter().map(|&t| [t]).collect();
            let input = b.accessor(&times, "SCALAR", true, None);
            let weights = matches!(
                channel.target.property(),
                Some(
                    Property::Node {
                        property: NodeProperty::Weights,
                        ..
                    } | Property::MeshWeights { .. }
                )
            );
            let output = match if weights { 1 } else { sampler.components } {
                2 => b.accessor(&chunks::<2>(&sampler.values), "VEC2", false, None),
                3 => b.accessor(&chunks::<3>(&sampler.values), "VEC3", false, None),
                4 => b.accessor(&chunks::<4>(&sampler.values), "VEC4", false, None),
                // Scalars, and weights: one float a morph target, in the file's order.
                _ => b.accessor(&chunks::<1>(&sampler.values), "SCALAR", false, None),
            };
            let interpolation = match sampler.interpolation {
                Interpolation::Step => "STEP",
                Interpolation::Linear => "LINEAR",
                Interpolation::CubicSpline => "CUBICSPLINE",
            };
            samplers
                .push(json!({"input": input, "output": output, "interpolation": interpolation}));
            for target in targets {
                channels.push(json!({"sampler": samplers.len() - 1, "target": target}));
            }
        }
        let mut written = json!({"channels": channels, "samplers": samplers});
        if let Some(name) = &animation.name {
            written["name"] = json!(name);
        }
        out.push(written);
    }
    (out, left_out)
}

fn chunks<const N: usize>(values: &[f32]) -> Vec<[f32; N]> {
    values
        .chunks_exact(N)
        .map(|c| std::array::from_fn(|k| c[k]))
        .collect()
}

fn describe(target: &AnimationTarget) -> String {
    match target {
        AnimationTarget::Node { node, property } => format!("node {node} {property:?}"),
        AnimationTarget::Pointer { pointer } => format!("pointer {pointer}"),
    }
}

/// The written channel targets of a channel: one per placement of an animated node,
/// one per light written from an animated file light; pointers into materials,
/// cameras and meshes keep their index (written in the same order).
fn targets(scene: &Scene, hierarchy: &Hierarchy, target: &AnimationTarget) -> Vec<Value> {
    let pointer_target = |pointer: String| json!({"path": "pointer", "extensions": {"KHR_animation_pointer": {"pointer": pointer}}});
    match (target.property(), target) {
        (Some(Property::Node { node, property }), _) => {
            let path = match property {
                NodeProperty::Translation => "translation",
                NodeProperty::Rotation => "rotation",
                NodeProperty::Scale => "scale",
                NodeProperty::Weights => "weights",
            };
            hierarchy
                .placements
                .iter()
                .enumerate()
                .filter(|(_, p)| p.node == node)
                .map(|(i, _)| json!({"node": i, "path": path}))
                .collect()
        }
        (Some(Property::Light { light, .. }), AnimationTarget::Pointer { pointer }) => {
            // "/extensions/KHR_lights_punctual/lights/L/...": L becomes the written index.
            let tail: Vec<&str> = pointer.split('/').skip(5).collect();
            scene
                .lights
                .iter()
                .enumerate()
                .filter(|(_, l)| l.file_light == Some(light))
                .map(|(i, _)| {
                    pointer_target(format!(
                        "/extensions/KHR_lights_punctual/lights/{i}/{}",
                        tail.join("/")
                    ))
                })
                .collect()
        }
        (Some(_), AnimationTarget::Pointer { pointer }) => vec![pointer_target(pointer.clone())],
        _ => Vec::new(),
    }
}
