//! What an animation channel animates, typed: node transforms and morph weights, and the
//! KHR_animation_pointer properties phong plays (KHR_lights_punctual lights, material
//! factors and texture transforms, cameras, mesh weights), with each value's width and
//! range. [`crate::animated_values`] writes the values into the scene.
//!
//! Values outside the glTF ranges are clamped as the importer clamps static ones; the
//! importer warns once per channel ([`Property::clamp`]).

use crate::animation::{AnimationTarget, NodeProperty};

/// A property an animation channel can animate, as phong plays it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Property {
    /// A node's transform or morph weights.
    Node {
        /// The node's index in the file.
        node: usize,
        /// Which of its properties.
        property: NodeProperty,
    },
    /// A mesh's default morph weights (`/meshes/N/weights`).
    MeshWeights {
        /// Index into [`Scene::meshes`].
        mesh: usize,
    },
    /// A KHR_lights_punctual light's value.
    Light {
        /// The light's index in the file ([`crate::SceneLight::file_light`]).
        light: usize,
        /// Which value.
        property: LightProperty,
    },
    /// A material's value.
    Material {
        /// Index into [`Scene::materials`].
        material: usize,
        /// Which value.
        property: MaterialProperty,
    },
    /// A camera's value.
    Camera {
        /// Index into [`Scene::cameras`].
        camera: usize,
        /// Which value.
        property: CameraProperty,
    },
}

/// An animatable KHR_lights_punctual value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LightProperty {
    /// `color` (3 floats).
    Color,
    /// `intensity`.
    Intensity,
    /// `range`.
    Range,
    /// `spot/innerConeAngle`, radians.
    InnerConeAngle,
    /// `spot/outerConeAngle`, radians.
    OuterConeAngle,
}

/// An animatable material value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MaterialProperty {
    /// `pbrMetallicRoughness/baseColorFactor` (4 floats).
    BaseColorFactor,
    /// `pbrMetallicRoughness/metallicFactor`.
    MetallicFactor,
    /// `pbrMetallicRoughness/roughnessFactor`.
    RoughnessFactor,
    /// `emissiveFactor` (3 floats).
    EmissiveFactor,
    /// `extensions/KHR_materials_emissive_strength/emissiveStrength`.
    EmissiveStrength,
    /// `alphaCutoff`.
    AlphaCutoff,
    /// `normalTexture/scale`.
    NormalScale,
    /// `occlusionTexture/strength`.
    OcclusionStrength,
    /// A texture's `extensions/KHR_texture_transform/offset`, `rotation` or `scale`.
    TextureTransform {
        /// Which texture.
        slot: TextureSlot,
        /// Which part of its transform.
        part: TransformPart,
    },
}

/// A material's texture slot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TextureSlot {
    /// `pbrMetallicRoughness/baseColorTexture`.
    BaseColor,
    /// `pbrMetallicRoughness/metallicRoughnessTexture`.
    MetallicRoughness,
    /// `emissiveTexture`.
    Emissive,
    /// `normalTexture`.
    Normal,
    /// `occlusionTexture`.
    Occlusion,
}

/// A part of KHR_texture_transform.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TransformPart {
    /// `offset` (2 floats).
    Offset,
    /// `rotation`, radians.
    Rotation,
    /// `scale` (2 floats).
    Scale,
}

/// An animatable camera value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CameraProperty {
    /// `perspective/yfov`, radians.
    Yfov,
    /// `perspective/aspectRatio`.
    AspectRatio,
    /// `perspective/znear` or `orthographic/znear`.
    Znear,
    /// `perspective/zfar` or `orthographic/zfar`.
    Zfar,
    /// `orthographic/xmag`.
    Xmag,
    /// `orthographic/ymag`.
    Ymag,
}

impl Property {
    /// The property a KHR_animation_pointer JSON pointer names, where phong plays it
    /// (`None`: a property phong does not model, such as a material's iridescence, or
    /// no property at all).
    #[must_use]
    pub fn parse(pointer: &str) -> Option<Self> {
        let parts: Vec<&str> = pointer.strip_prefix('/')?.split('/').collect();
        let index = |s: &str| s.parse::<usize>().ok();
        match parts.as_slice() {
            ["nodes", n, rest @ ..] => {
                let property = match rest {
                    ["translation"] => NodeProperty::Translation,
                    ["rotation"] => NodeProperty::Rotation,
                    ["scale"] => NodeProperty::Scale,
                    ["weights"] => NodeProperty::Weights,
                    _ => return None,
                };
                Some(Property::Node {
                    node: index(n)?,
                    property,
                })
            }
            ["meshes", m, "weights"] => Some(Property::MeshWeights { mesh: index(m)? }),
            ["extensions", "KHR_lights_punctual", "lights", l, rest @ ..] => {
                let property = match rest {
                    ["color"] => LightProperty::Color,
                    ["intensity"] => LightProperty::Intensity,
                    ["range"] => LightProperty::Range,
                    ["spot", "innerConeAngle"] => LightProperty::InnerConeAngle,
                    ["spot", "outerConeAngle"] => LightProperty::OuterConeAngle,
                    _ => return None,
                };
                Some(Property::Light {
                    light: index(l)?,
                    property,
                })
            }
            ["materials", m, rest @ ..] => Some(Property::Material {
                material: index(m)?,
                property: material_property(rest)?,
            }),
            ["cameras", c, kind, value] => {
                let property = match (*kind, *value) {
                    ("perspective", "yfov") => CameraProperty::Yfov,
                    ("perspective", "aspectRatio") => CameraProperty::AspectRatio,
                    ("perspective" | "orthographic", "znear") => CameraProperty::Znear,
                    ("perspective" | "orthographic", "zfar") => CameraProperty::Zfar,
                    ("orthographic", "xmag") => CameraProperty::Xmag,
                    ("orthographic", "ymag") => CameraProperty::Ymag,
                    _ => return None,
                };
                Some(Property::Camera {
                    camera: index(c)?,
                    property,
                })
            }
            _ => None,
        }
    }

    /// Floats a value has (`None` for weights: one per morph target).
    #[must_use]
    pub fn components(&self) -> Option<usize> {
        match self {
            Property::Node { property, .. } => property.components(),
            Property::MeshWeights { .. } => None,
            Property::Light { property, .. } => Some(match property {
                LightProperty::Color => 3,
                _ => 1,
            }),
            Property::Material { property, .. } => Some(match property {
                MaterialProperty::BaseColorFactor => 4,
                MaterialProperty::EmissiveFactor => 3,
                MaterialProperty::TextureTransform {
                    part: TransformPart::Offset | TransformPart::Scale,
                    ..
                } => 2,
                _ => 1,
            }),
            Property::Camera { .. } => Some(1),
        }
    }

    /// Whether values are rotations (unit quaternions, slerped).
    #[must_use]
    pub fn is_rotation(&self) -> bool {
        matches!(
            self,
            Property::Node {
                property: NodeProperty::Rotation,
                ..
            }
        )
    }

    /// `value` brought within the property's glTF range, as the importer brings static
    /// values: colours and factors in [0, 1], intensity in [0,
    /// [`crate::mapping::light::MAX_INTENSITY`]], emissive strength in [0,
    /// [`crate::mapping::MAX_EMISSIVE_STRENGTH`]], cones in [0, pi/2], distances and
    /// extents positive. Returns whether anything changed.
    pub fn clamp(&self, value: &mut [f32]) -> bool {
        let (low, high) = match self {
            Property::Node { .. } | Property::MeshWeights { .. } => return false,
            Property::Light { property, .. } => match property {
                LightProperty::Color => (0.0, 1.0),
                LightProperty::Intensity => (0.0, crate::mapping::light::MAX_INTENSITY),
                LightProperty::Range => (f32::MIN_POSITIVE, f32::MAX),
                LightProperty::InnerConeAngle | LightProperty::OuterConeAngle => {
                    (0.0, std::f32::consts::FRAC_PI_2)
                }
            },
            Property::Material { property, .. } => match property {
                MaterialProperty::EmissiveStrength => (0.0, crate::mapping::MAX_EMISSIVE_STRENGTH),
                MaterialProperty::AlphaCutoff => (0.0, f32::MAX),
                MaterialProperty::NormalScale | MaterialProperty::TextureTransform { .. } => {
                    (f32::MIN, f32::MAX)
                }
                _ => (0.0, 1.0),
            },
            Property::Camera { property, .. } => match property {
                CameraProperty::Yfov => (1e-3, std::f32::consts::PI - 1e-3),
                _ => (f32::MIN_POSITIVE, f32::MAX),
            },
        };
        let mut changed = false;
        for v in value.iter_mut() {
            let kept = v.clamp(low, high);
            changed |= kept != *v;
            *v = kept;
        }
        changed
    }
}

/// The material property of a pointer's parts after `/materials/N`.
fn material_property(rest: &[&str]) -> Option<MaterialProperty> {
    let transform = |slot: TextureSlot, part: &str| {
        let part = match part {
            "offset" => TransformPart::Offset,
            "rotation" => TransformPart::Rotation,
            "scale" => TransformPart::Scale,
            _ => return None,
        };
        Some(MaterialProperty::TextureTransform { slot, part })
    };
    let slot = |texture: &[&str]| match texture {
        ["pbrMetallicRoughness", "baseColorTexture"] => Some(TextureSlot::BaseColor),
        ["pbrMetallicRoughness", "metallicRoughnessTexture"] => {
            Some(TextureSlot::MetallicRoughness)
        }
        ["emissiveTexture"] => Some(TextureSlot::Emissive),
        ["normalTexture"] => Some(TextureSlot::Normal),
        ["occlusionTexture"] => Some(TextureSlot::Occlusion),
        _ => None,
    };
    Some(match rest {
        ["pbrMetallicRoughness", "baseColorFactor"] => MaterialProperty::BaseColorFactor,
        ["pbrMetallicRoughness", "metallicFactor"] => MaterialProperty::MetallicFactor,
        ["pbrMetallicRoughness", "roughnessFactor"] => MaterialProperty::RoughnessFactor,
        ["emissiveFactor"] => MaterialProperty::EmissiveFactor,
        [
            "extensions",
            "KHR_materials_emissive_strength",
            "emissiveStrength",
        ] => MaterialProperty::EmissiveStrength,
        ["alphaCutoff"] => MaterialProperty::AlphaCutoff,
        ["normalTexture", "scale"] => MaterialProperty::NormalScale,
        ["occlusionTexture", "strength"] => MaterialProperty::OcclusionStrength,
        [texture @ .., "extensions", "KHR_texture_transform", part] => {
            transform(slot(texture)?, part)?
        }
        _ => return None,
    })
}

impl AnimationTarget {
    /// The property the target animates, where phong plays it.
    #[must_use]
    pub fn property(&self) -> Option<Property> {
        match self {
            AnimationTarget::Node { node, property } => Some(Property::Node {
                node: *node,
                property: *property,
            }),
            AnimationTarget::Pointer { pointer } => Property::parse(pointer),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pointers_name_the_properties_phong_plays() {
        let parse = Property::parse;
        assert_eq!(
            parse("/nodes/3/rotation"),
            Some(Property::Node {
                node: 3,
                property: NodeProperty::Rotation
            })
        );
        assert_eq!(
            parse("/extensions/KHR_lights_punctual/lights/2/spot/outerConeAngle"),
            Some(Property::Light {
                light: 2,
                property: LightProperty::OuterConeAngle
            })
        );
        assert_eq!(
            parse(
                "/materials/5/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform/offset"
            ),
            Some(Property::Material {
                material: 5,
                property: MaterialProperty::TextureTransform {
                    slot: TextureSlot::BaseColor,
                    part: TransformPart::Offset
                }
            })
        );
        assert_eq!(
            parse("/cameras/1/orthographic/znear"),
            Some(Property::Camera {
                camera: 1,
                property: CameraProperty::Znear
            })
        );
        assert_eq!(
            parse("/meshes/0/weights"),
            Some(Property::MeshWeights { mesh: 0 })
        );
        // Not modelled, not a property, not an index.
        for pointer in [
            "/materials/13/extensions/KHR_materials_iridescence/iridescenceFactor",
            "/materials/5/normalTexture/offset",
            "/nodes/3/rotation/x",
            "/nodes/x/scale",
            "/cameras/0/orthographic/yfov",
            "nodes/0/scale",
        ] {
            assert_eq!(parse(pointer), None, "{pointer}");
        }
    }

    #[test]
    fn widths_and_ranges_follow_the_property() {
        let color = Property::Light {
            light: 0,
            property: LightProperty::Color,
        };
        assert_eq!(color.components(), Some(3));
        let mut value = [2.0, -1.0, 0.5];
        assert!(color.clamp(&mut value));
        assert_eq!(value, [1.0, 0.0, 0.5]);
        let offset = Property::Material {
            material: 0,
            property: MaterialProperty::TextureTransform {
                slot: TextureSlot::Normal,
                part: TransformPart::Offset,
            },
        };
        assert_eq!(offset.components(), Some(2));
        let mut value = [-3.0, 7.0];
        assert!(!offset.clamp(&mut value), "offsets have no range");
        assert!(!offset.is_rotation(), "a texture rotation is an angle");
    }
}
