//! Materials as the scene holds them: the glTF source values, the GL material they map
//! to with the mapping's errors, alpha and sidedness, texture references and decoded
//! images.

use phong_core::Materials;
use serde::{Deserialize, Serialize};

use crate::mapping;

/// glTF alpha modes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum AlphaMode {
    /// Alpha ignored.
    #[default]
    Opaque,
    /// Fragments with alpha below the cutoff are discarded.
    Mask {
        /// The cutoff.
        cutoff: f32,
    },
    /// Alpha blending, drawn after opaque geometry.
    Blend,
}

/// The source of a material's values.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum MaterialSource {
    /// glTF core metallic-roughness.
    MetallicRoughness {
        /// Linear RGBA base colour factor.
        base_color: [f32; 4],
        /// Metallic factor.
        metallic: f32,
        /// Roughness factor.
        roughness: f32,
        /// Emissive factor.
        emissive: [f32; 3],
        /// KHR_materials_emissive_strength (1 without it): the emission is the factor
        /// times this.
        #[serde(default = "one")]
        emissive_strength: f32,
    },
    /// KHR_materials_pbrSpecularGlossiness.
    SpecularGlossiness {
        /// Linear RGBA diffuse factor.
        diffuse: [f32; 4],
        /// Linear specular factor.
        specular: [f32; 3],
        /// Glossiness factor.
        glossiness: f32,
        /// Emissive factor.
        emissive: [f32; 3],
        /// KHR_materials_emissive_strength (1 without it).
        #[serde(default = "one")]
        emissive_strength: f32,
    },
    /// KHR_materials_unlit: the base colour, no lighting.
    Unlit {
        /// Linear RGBA base colour factor.
        base_color: [f32; 4],
    },
}

impl MaterialSource {
    /// The linear emission: the emissive factor times its strength (black for unlit
    /// materials, whose colour is their base colour).
    #[must_use]
    pub fn emission(&self) -> [f32; 3] {
        match *self {
            MaterialSource::MetallicRoughness {
                emissive,
                emissive_strength,
                ..
            }
            | MaterialSource::SpecularGlossiness {
                emissive,
                emissive_strength,
                ..
            } => emissive.map(|e| e * emissive_strength),
            MaterialSource::Unlit { .. } => [0.0; 3],
        }
    }
}

/// Which texture slot a [`TextureRef`] fills, and so how its texels are decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColorSpace {
    /// sRGB-encoded colour (base colour, emissive, diffuse of spec-gloss).
    Srgb,
    /// Linear data (metallic-roughness, normal, occlusion).
    Linear,
}

/// KHR_texture_transform.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TextureTransform {
    /// UV offset.
    pub offset: [f32; 2],
    /// Rotation in radians, counter-clockwise in UV space.
    pub rotation: f32,
    /// UV scale.
    pub scale: [f32; 2],
}

impl TextureTransform {
    /// No transform.
    pub const IDENTITY: Self = Self {
        offset: [0.0, 0.0],
        rotation: 0.0,
        scale: [1.0, 1.0],
    };
}

/// glTF sampler wrap modes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Wrap {
    /// Repeat (the default).
    #[default]
    Repeat,
    /// Mirrored repeat.
    MirroredRepeat,
    /// Clamp to edge.
    ClampToEdge,
}

/// A reference from a material to an image.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TextureRef {
    /// Index into [`Scene::images`].
    pub image: usize,
    /// `TEXCOORD_n` set used (after KHR_texture_transform's override).
    pub tex_coord: u32,
    /// How the image's texels are to be decoded.
    pub color_space: ColorSpace,
    /// Horizontal and vertical wrap.
    pub wrap: [Wrap; 2],
    /// Linear (true) or nearest magnification.
    pub linear_filter: bool,
    /// Texture transform, if any.
    pub transform: Option<TextureTransform>,
}

/// Textures of a material.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MaterialTextures {
    /// Base colour (or spec-gloss diffuse): modulates ambient and diffuse.
    pub base_color: Option<TextureRef>,
    /// Emissive: modulates the emission.
    pub emissive: Option<TextureRef>,
    /// Metallic (blue) and roughness (green), mapped per texel.
    pub metallic_roughness: Option<TextureRef>,
    /// Tangent-space normals, perturbing the normal per fragment.
    pub normal: Option<TextureRef>,
    /// Ambient occlusion (red): scales the ambient terms (global and per light).
    pub occlusion: Option<TextureRef>,
    /// glTF's `normalTexture.scale`: the scale of the texel's x and y.
    #[serde(default = "one")]
    pub normal_scale: f32,
    /// glTF's `occlusionTexture.strength`: `1 + strength (texel - 1)` scales ambient.
    #[serde(default = "one")]
    pub occlusion_strength: f32,
}

impl Default for MaterialTextures {
    fn default() -> Self {
        Self {
            base_color: None,
            emissive: None,
            metallic_roughness: None,
            normal: None,
            occlusion: None,
            normal_scale: 1.0,
            occlusion_strength: 1.0,
        }
    }
}

impl MaterialTextures {
    /// Each texture slot with its name in the scene JSON.
    #[must_use]
    pub fn slots(&self) -> [(&'static str, Option<TextureRef>); 5] {
        [
            ("base_color", self.base_color),
            ("emissive", self.emissive),
            ("metallic_roughness", self.metallic_roughness),
            ("normal", self.normal),
            ("occlusion", self.occlusion),
        ]
    }

    /// [`MaterialTextures::slots`], to change.
    pub fn slots_mut(&mut self) -> [(&'static str, &mut Option<TextureRef>); 5] {
        [
            ("base_color", &mut self.base_color),
            ("emissive", &mut self.emissive),
            ("metallic_roughness", &mut self.metallic_roughness),
            ("normal", &mut self.normal),
            ("occlusion", &mut self.occlusion),
        ]
    }
}

/// The default of a factor a file may leave out.
fn one() -> f32 {
    1.0
}

/// A material: its source values and the Phong/GL material they map to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneMaterial {
    /// Name from the file.
    pub name: Option<String>,
    /// Source values.
    pub source: MaterialSource,
    /// The mapped GL material (the same on both sides).
    pub phong: Materials,
    /// Whether lighting applies (false for unlit materials).
    pub lit: bool,
    /// Alpha mode.
    pub alpha: AlphaMode,
    /// Two-sided: no culling, two-sided lighting.
    pub double_sided: bool,
    /// Textures.
    pub textures: MaterialTextures,
    /// Shininess before clamping to OpenGL's [0, 128], when it was clamped.
    pub shininess_unclamped: Option<f32>,
    /// How the GL material was chosen and how close each candidate mapping is to the
    /// glTF reference BRDF (metallic-roughness materials).
    pub mapping_error: Option<mapping::MappingErrors>,
    /// The mean roughness (green) and metallic (blue) of its metallic-roughness
    /// texture, which the GL material stands for ([`mapping::map_source`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub metallic_roughness_mean: Option<[f32; 2]>,
}

impl SceneMaterial {
    /// Maps the source values to GL again (after an animation changed them), with the
    /// fit the material was mapped with.
    pub fn remap(&mut self) {
        let fit = self
            .mapping_error
            .map_or(mapping::MaterialFit::Displayed, |e| e.used.fit());
        let mapped = mapping::map_source(&self.source, self.metallic_roughness_mean, fit);
        self.phong = Materials::both(mapped.phong);
        self.lit = mapped.lit;
        self.shininess_unclamped = mapped.shininess_unclamped;
        self.mapping_error = mapped.mapping_error;
    }
}

/// A decoded image: RGBA8 texels, row-major from the top-left.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Image {
    /// Name or URI from the file.
    pub name: Option<String>,
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// `width * height * 4` bytes.
    pub rgba8: Vec<u8>,
}
