//! The file's animations (glTF 2.0 section 3.11, and KHR_animation_pointer's channels):
//! read from the `animations` JSON the parse took out, their samplers' keys decoded from
//! the accessors and checked. A channel that cannot be read is skipped with a warning
//! that names it; a broken animation never stops the import.

use phong_scene::animation::{
    Animation, AnimationTarget, Channel, Interpolation, NodeProperty, Sampler,
};
use phong_scene::pointer::Property;
use serde::Deserialize;

use crate::Limits;
use crate::accessor::{Buffers, read_floats};

#[derive(Deserialize)]
struct JsonAnimation {
    name: Option<String>,
    #[serde(default)]
    channels: Vec<JsonChannel>,
    #[serde(default)]
    samplers: Vec<JsonSampler>,
}

#[derive(Deserialize)]
struct JsonChannel {
    sampler: usize,
    target: JsonTarget,
}

#[derive(Deserialize)]
struct JsonTarget {
    node: Option<usize>,
    path: String,
    #[serde(default)]
    extensions: Option<JsonTargetExtensions>,
}

#[derive(Deserialize)]
struct JsonTargetExtensions {
    #[serde(rename = "KHR_animation_pointer")]
    pointer: Option<JsonPointer>,
}

#[derive(Deserialize)]
struct JsonPointer {
    pointer: String,
}

#[derive(Deserialize)]
struct JsonSampler {
    input: usize,
    output: usize,
    #[serde(default = "linear")]
    interpolation: String,
}

fn linear() -> String {
    "LINEAR".to_owned()
}

/// The animations of `json` (the file's `animations` array) with every channel phong
/// can read; what it cannot is skipped, with a warning in `warnings`. The keys decoded
/// for all channels together stay within the limits' geometry bytes.
pub(crate) fn convert(
    json: Option<&serde_json::Value>,
    document: &gltf::Document,
    buffers: &Buffers<'_>,
    limits: &Limits,
    warnings: &mut Vec<String>,
) -> Vec<Animation> {
    let Some(json) = json else {
        return Vec::new();
    };
    let list = match json.as_array() {
        Some(list) => list,
        None => {
            warnings.push("animations: not an array: ignored".to_owned());
            return Vec::new();
        }
    };
    let mut floats_left = limits.max_geometry_bytes / 4;
    let mut animations = Vec::new();
    for (a, value) in list.iter().enumerate() {
        let animation = match JsonAnimation::deserialize(value) {
            Ok(animation) => animation,
            Err(e) => {
                warnings.push(format!("animation {a}: {e}: skipped"));
                continue;
            }
        };
        let mut channels = Vec::new();
        for (c, channel) in animation.channels.iter().enumerate() {
            let mut clamped = Vec::new();
            match convert_channel(
                channel,
                &animation.samplers,
                document,
                buffers,
                limits,
                &mut floats_left,
                &mut clamped,
            ) {
                Ok(channel) => channels.push(channel),
                Err(e) => warnings.push(format!("animation {a} channel {c}: {e}: skipped")),
            }
            warnings.extend(
                clamped
                    .into_iter()
                    .map(|w| format!("animation {a} channel {c}: {w}")),
            );
        }
        animations.push(Animation {
            name: animation.name,
            channels,
        });
    }
    for (a, animation) in animations.iter().enumerate() {
        let unplayed: Vec<String> = animation
            .channels
            .iter()
            .filter(|c| c.target.property().is_none())
            .map(|c| describe(&c.target))
            .collect();
        if !unplayed.is_empty() {
            let shown = unplayed.len().min(4);
            warnings.push(format!(
                "animation {a}: {} of its {} channels animate properties phong's lighting does \
                 not model ({}{}); those stay at rest",
                unplayed.len(),
                animation.channels.len(),
                unplayed[..shown].join(", "),
                if unplayed.len() > shown { ", ..." } else { "" }
            ));
        }
    }
    animations
}

fn convert_channel(
    channel: &JsonChannel,
    samplers: &[JsonSampler],
    document: &gltf::Document,
    buffers: &Buffers<'_>,
    limits: &Limits,
    floats_left: &mut u64,
    clamped: &mut Vec<String>,
) -> Result<Channel, String> {
    let target = target(&channel.target, document)?;
    let sampler = samplers.get(channel.sampler).ok_or_else(|| {
        format!(
            "sampler {} does not exist ({} samplers)",
            channel.sampler,
            samplers.len()
        )
    })?;
    let interpolation = match sampler.interpolation.as_str() {
        "LINEAR" => Interpolation::Linear,
        "STEP" => Interpolation::Step,
        "CUBICSPLINE" => Interpolation::CubicSpline,
        other => return Err(format!("interpolation {other:?} is not one of glTF's")),
    };
    let times_s: Vec<f32> = read_scalars(document, buffers, sampler.input, limits, floats_left)?;
    let accessor = document
        .accessors()
        .nth(sampler.output)
        .ok_or_else(|| format!("output accessor {} does not exist", sampler.output))?;
    let per_element = accessor.dimensions().multiplicity();
    let values = read_any(&accessor, buffers, limits, floats_left)?;
    let groups = if interpolation == Interpolation::CubicSpline {
        3
    } else {
        1
    };
    let property = target.property();
    let weights = matches!(
        property,
        Some(
            Property::Node {
                property: NodeProperty::Weights,
                ..
            } | Property::MeshWeights { .. }
        )
    );
    let components = match weights {
        true => {
            // One scalar a morph target: the outputs are keys x groups x targets.
            let per_key = times_s.len() * groups;
            if per_key == 0 || values.len() % per_key != 0 {
                return Err(format!(
                    "{} weights do not divide into {} keys",
                    values.len(),
                    times_s.len()
                ));
            }
            values.len() / per_key
        }
        false => per_element,
    };
    let rotation = property.is_some_and(|p| p.is_rotation());
    let channel = Channel {
        target,
        sampler: Sampler {
            interpolation,
            times_s,
            components,
            values,
            rotation,
        },
    };
    channel.check()?;
    if let Some(property) = property {
        let mut values = channel.sampler.values.clone();
        if values
            .chunks_mut(channel.sampler.components)
            .fold(false, |changed, value| property.clamp(value) | changed)
        {
            clamped.push(format!(
                "{} has values outside the property's range; they are clamped into it when played",
                describe(&channel.target)
            ));
        }
    }
    Ok(channel)
}

/// The channel's target: a node property, or a pointer into a part of the file that
/// exists (its index in range).
fn target(target: &JsonTarget, document: &gltf::Document) -> Result<AnimationTarget, String> {
    let property = match target.path.as_str() {
        "translation" => Some(NodeProperty::Translation),
        "rotation" => Some(NodeProperty::Rotation),
        "scale" => Some(NodeProperty::Scale),
        "weights" => Some(NodeProperty::Weights),
        "pointer" => None,
        other => return Err(format!("target path {other:?} is not one of glTF's")),
    };
    if let Some(property) = property {
        let node = target
            .node
            .ok_or_else(|| format!("a {} channel needs a node", target.path))?;
        let nodes = document.nodes().len();
        if node >= nodes {
            return Err(format!("node {node} does not exist ({nodes} nodes)"));
        }
        return Ok(AnimationTarget::Node { node, property });
    }
    let pointer = target
        .extensions
        .as_ref()
        .and_then(|e| e.pointer.as_ref())
        .map(|p| p.pointer.clone())
        .ok_or("a pointer channel without KHR_animation_pointer's pointer")?;
    check_pointer(&pointer, document)?;
    Ok(AnimationTarget::Pointer { pointer })
}

/// The target as a warning names it: the node property, or the pointer.
fn describe(target: &AnimationTarget) -> String {
    match target {
        AnimationTarget::Node { node, property } => format!("node {node} {property:?}"),
        AnimationTarget::Pointer { pointer } => format!("pointer {pointer}"),
    }
}

/// Refuses a pointer to a list phong does not know or an index the file does not have.
fn check_pointer(pointer: &str, document: &gltf::Document) -> Result<(), String> {
    let parts: Vec<&str> = pointer.split('/').collect();
    if parts.first() != Some(&"") || parts.len() < 4 {
        return Err(format!("pointer {pointer:?} does not name a property"));
    }
    let lights = || document.lights().map_or(0, |lights| lights.len());
    let (list, index, len) = match parts[1] {
        "nodes" => ("nodes", parts[2], document.nodes().len()),
        "materials" => ("materials", parts[2], document.materials().len()),
        "cameras" => ("cameras", parts[2], document.cameras().len()),
        "meshes" => ("meshes", parts[2], document.meshes().len()),
        "extensions" if parts.get(2) == Some(&"KHR_lights_punctual") && parts.len() >= 6 => {
            ("lights", parts[4], lights())
        }
        _ => {
            return Err(format!(
                "pointer {pointer:?} is into no part of the file phong knows"
            ));
        }
    };
    let index: usize = index
        .parse()
        .map_err(|_| format!("pointer {pointer:?}: {index:?} is not an index"))?;
    if index >= len {
        return Err(format!(
            "pointer {pointer:?}: {list} {index} does not exist ({len} {list})"
        ));
    }
    Ok(())
}

/// Spends `floats` of what is left, or refuses.
fn spend(floats_left: &mut u64, floats: u64, what: &str) -> Result<(), String> {
    if floats > *floats_left {
        return Err(format!(
            "{what} would take {floats} more floats than the {floats_left} left of the file's \
             geometry budget"
        ));
    }
    *floats_left -= floats;
    Ok(())
}

fn read_scalars(
    document: &gltf::Document,
    buffers: &Buffers<'_>,
    index: usize,
    limits: &Limits,
    floats_left: &mut u64,
) -> Result<Vec<f32>, String> {
    let accessor = document
        .accessors()
        .nth(index)
        .ok_or_else(|| format!("input accessor {index} does not exist"))?;
    if accessor.dimensions() != gltf::accessor::Dimensions::Scalar {
        return Err(format!("input accessor {index} is not scalar"));
    }
    spend(
        floats_left,
        accessor.count() as u64,
        &format!("input accessor {index}"),
    )?;
    let times = read_floats::<1>(&accessor, buffers, limits.max_accessor_elements)
        .map_err(|e| e.to_string())?;
    Ok(times.into_iter().map(|[t]| t).collect())
}

/// An output accessor's floats, whatever its width (normalised integers as floats).
fn read_any(
    accessor: &gltf::Accessor<'_>,
    buffers: &Buffers<'_>,
    limits: &Limits,
    floats_left: &mut u64,
) -> Result<Vec<f32>, String> {
    use gltf::accessor::Dimensions;
    let n = accessor.dimensions().multiplicity();
    spend(
        floats_left,
        (accessor.count() as u64).saturating_mul(n as u64),
        &format!("output accessor {}", accessor.index()),
    )?;
    let max = limits.max_accessor_elements;
    match accessor.dimensions() {
        Dimensions::Scalar => flat::<1>(accessor, buffers, max),
        Dimensions::Vec2 => flat::<2>(accessor, buffers, max),
        Dimensions::Vec3 => flat::<3>(accessor, buffers, max),
        Dimensions::Vec4 => flat::<4>(accessor, buffers, max),
        other => Err(format!(
            "output accessor {} is {other:?}, which no animated property is",
            accessor.index()
        )),
    }
}

/// An accessor of `N` floats an element, flattened.
fn flat<const N: usize>(
    accessor: &gltf::Accessor<'_>,
    buffers: &Buffers<'_>,
    max_elements: usize,
) -> Result<Vec<f32>, String> {
    read_floats::<N>(accessor, buffers, max_elements)
        .map(|values| values.into_iter().flatten().collect())
        .map_err(|e| e.to_string())
}
