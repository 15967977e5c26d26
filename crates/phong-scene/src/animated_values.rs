//! Animated values written into the scene: what [`crate::pose::Pose::values`] holds for
//! lights, materials, cameras and meshes at a time.
//!
//! An animated light or material goes through the same GL mapping as a static one
//! ([`crate::mapping::light::gl_light`] at the scene's exposure,
//! [`crate::mapping::map_source`]), from its source values with the animated ones in
//! place, clamped into their glTF ranges ([`Property::clamp`]).

use glam::Mat4;
use phong_core::Falloff;

use crate::mapping::light::gl_light;
use crate::pointer::{
    CameraProperty, LightProperty, MaterialProperty, Property, TextureSlot, TransformPart,
};
use crate::{AlphaMode, MaterialSource, Projection, PunctualKind, Scene, TextureRef};

impl Scene {
    /// Writes animated values (other than node transforms and node weights, which the
    /// pose places) into the scene: lights and materials mapped to GL again from their
    /// source values ([`animate_lights`], [`animate_materials`]), cameras and mesh
    /// weights set. A value for something the scene does not have is ignored.
    pub fn set_animated_values(&mut self, values: &[(Property, Vec<f32>)]) {
        animate_lights(&mut self.lights, values, self.exposure);
        animate_materials(&mut self.materials, values);
        animate_cameras(&mut self.cameras, values);
        for (property, value) in values {
            if let Property::MeshWeights { mesh } = *property
                && let Some(mesh) = self.meshes.get_mut(mesh)
            {
                mesh.weights.clone_from(value);
            }
        }
    }
}

/// Writes the animated camera values of `values` into `cameras` (indexed as the
/// file's).
pub fn animate_cameras(cameras: &mut [crate::Camera], values: &[(Property, Vec<f32>)]) {
    for (property, value) in values {
        if let Property::Camera { camera, property } = *property
            && let Some(camera) = cameras.get_mut(camera)
        {
            let mut value = value.clone();
            Property::Camera {
                camera: 0,
                property,
            }
            .clamp(&mut value);
            set_camera_value(&mut camera.projection, property, value[0]);
        }
    }
}

/// Writes the animated light values of `values` into `lights` (each light from a file
/// that the values name, by [`crate::SceneLight::file_light`]) and maps each changed
/// light to GL again at `exposure`; its position and direction stay (the pose places
/// them). Returns per light whether it changed.
pub fn animate_lights(
    lights: &mut [crate::SceneLight],
    values: &[(Property, Vec<f32>)],
    exposure: f32,
) -> Vec<bool> {
    let mut changed = vec![false; lights.len()];
    for (property, value) in values {
        let Property::Light { light, property } = *property else {
            continue;
        };
        let mut value = value.clone();
        Property::Light { light, property }.clamp(&mut value);
        for (i, scene_light) in lights.iter_mut().enumerate() {
            if scene_light.file_light == Some(light)
                && let Some(source) = &mut scene_light.source
            {
                changed[i] |= set_light_value(source, property, &value);
            }
        }
    }
    for (light, _) in lights.iter_mut().zip(&changed).filter(|(_, c)| **c) {
        let Some(source) = light.source else { continue };
        let (mapped, _) = gl_light(&source, Mat4::IDENTITY, exposure);
        let gl = &mut light.gl;
        gl.ambient = mapped.ambient;
        gl.diffuse = mapped.diffuse;
        gl.specular = mapped.specular;
        gl.constant_attenuation = mapped.constant_attenuation;
        gl.linear_attenuation = mapped.linear_attenuation;
        gl.quadratic_attenuation = mapped.quadratic_attenuation;
        gl.spot_cutoff = mapped.spot_cutoff;
        gl.spot_exponent = mapped.spot_exponent;
        if matches!(gl.falloff, Falloff::Gltf { .. }) {
            gl.falloff = source.exact_falloff(gl.spot_cutoff);
        }
    }
    changed
}

/// Writes the animated material values of `values` into `materials` (indexed as the
/// file's) and maps those whose factors changed to GL again. Returns per material
/// whether anything of it changed.
pub fn animate_materials(
    materials: &mut [crate::SceneMaterial],
    values: &[(Property, Vec<f32>)],
) -> Vec<bool> {
    let mut changed = vec![false; materials.len()];
    let mut remap = vec![false; materials.len()];
    for (property, value) in values {
        let Property::Material { material, property } = *property else {
            continue;
        };
        let mut value = value.clone();
        Property::Material { material, property }.clamp(&mut value);
        if let Some(m) = materials.get_mut(material) {
            changed[material] = true;
            remap[material] |= set_material_value(m, property, &value);
        }
    }
    for (material, _) in materials.iter_mut().zip(&remap).filter(|(_, r)| **r) {
        material.remap();
    }
    changed
}

/// Sets a light's KHR value; whether it must be mapped to GL again.
fn set_light_value(
    source: &mut crate::PunctualSource,
    property: LightProperty,
    value: &[f32],
) -> bool {
    match (property, &mut source.kind) {
        (LightProperty::Color, _) => source.color = [value[0], value[1], value[2]],
        (LightProperty::Intensity, _) => source.intensity = value[0],
        (LightProperty::Range, _) => source.range = Some(value[0]),
        (
            LightProperty::InnerConeAngle,
            PunctualKind::Spot {
                inner_cone_angle, ..
            },
        ) => *inner_cone_angle = value[0],
        (
            LightProperty::OuterConeAngle,
            PunctualKind::Spot {
                outer_cone_angle, ..
            },
        ) => *outer_cone_angle = value[0],
        _ => return false,
    }
    // An animated outer cone may pass below the inner one: glTF requires inner < outer.
    if let PunctualKind::Spot {
        inner_cone_angle,
        outer_cone_angle,
    } = &mut source.kind
    {
        *inner_cone_angle = inner_cone_angle.min(*outer_cone_angle);
    }
    true
}

/// Sets a material value; whether its GL material must be mapped again.
fn set_material_value(
    material: &mut crate::SceneMaterial,
    property: MaterialProperty,
    value: &[f32],
) -> bool {
    let source = &mut material.source;
    match property {
        MaterialProperty::BaseColorFactor => {
            let v = [value[0], value[1], value[2], value[3]];
            match source {
                MaterialSource::MetallicRoughness { base_color, .. }
                | MaterialSource::Unlit { base_color } => *base_color = v,
                MaterialSource::SpecularGlossiness { .. } => return false,
            }
        }
        MaterialProperty::MetallicFactor | MaterialProperty::RoughnessFactor => {
            let MaterialSource::MetallicRoughness {
                metallic,
                roughness,
                ..
            } = source
            else {
                return false;
            };
            if property == MaterialProperty::MetallicFactor {
                *metallic = value[0];
            } else {
                *roughness = value[0];
            }
        }
        MaterialProperty::EmissiveFactor | MaterialProperty::EmissiveStrength => {
            let (MaterialSource::MetallicRoughness {
                emissive,
                emissive_strength,
                ..
            }
            | MaterialSource::SpecularGlossiness {
                emissive,
                emissive_strength,
                ..
            }) = source
            else {
                return false;
            };
            if property == MaterialProperty::EmissiveFactor {
                *emissive = [value[0], value[1], value[2]];
            } else {
                *emissive_strength = value[0];
            }
        }
        MaterialProperty::AlphaCutoff => {
            if let AlphaMode::Mask { cutoff } = &mut material.alpha {
                *cutoff = value[0];
            }
            return false;
        }
        MaterialProperty::NormalScale => {
            material.textures.normal_scale = value[0];
            return false;
        }
        MaterialProperty::OcclusionStrength => {
            material.textures.occlusion_strength = value[0];
            return false;
        }
        MaterialProperty::TextureTransform { slot, part } => {
            let textures = &mut material.textures;
            let texture: &mut Option<TextureRef> = match slot {
                TextureSlot::BaseColor => &mut textures.base_color,
                TextureSlot::MetallicRoughness => &mut textures.metallic_roughness,
                TextureSlot::Emissive => &mut textures.emissive,
                TextureSlot::Normal => &mut textures.normal,
                TextureSlot::Occlusion => &mut textures.occlusion,
            };
            if let Some(texture) = texture {
                let transform = texture
                    .transform
                    .get_or_insert(crate::TextureTransform::IDENTITY);
                match part {
                    TransformPart::Offset => transform.offset = [value[0], value[1]],
                    TransformPart::Rotation => transform.rotation = value[0],
                    TransformPart::Scale => transform.scale = [value[0], value[1]],
                }
            }
            return false;
        }
    }
    true
}

/// Sets a camera value, where the projection has it; a value that would make the
/// projection unusable (a far plane before the near one) is ignored.
fn set_camera_value(projection: &mut Projection, property: CameraProperty, value: f32) {
    match (projection, property) {
        (Projection::Perspective { yfov, .. }, CameraProperty::Yfov) => *yfov = value,
        (Projection::Perspective { aspect_ratio, .. }, CameraProperty::AspectRatio) => {
            *aspect_ratio = Some(value);
        }
        (Projection::Perspective { znear, zfar, .. }, CameraProperty::Znear)
            if zfar.is_none_or(|f| value < f) =>
        {
            *znear = value;
        }
        (Projection::Perspective { znear, zfar, .. }, CameraProperty::Zfar) if value > *znear => {
            *zfar = Some(value);
        }
        (Projection::Orthographic { znear, zfar, .. }, CameraProperty::Znear) if value < *zfar => {
            *znear = value;
        }
        (Projection::Orthographic { znear, zfar, .. }, CameraProperty::Zfar) if value > *znear => {
            *zfar = value;
        }
        (Projection::Orthographic { xmag, .. }, CameraProperty::Xmag) => *xmag = value,
        (Projection::Orthographic { ymag, .. }, CameraProperty::Ymag) => *ymag = value,
        _ => {}
    }
}
