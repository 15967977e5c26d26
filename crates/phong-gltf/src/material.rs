//! glTF materials to [`SceneMaterial`]s: source values kept, GL material from
//! [`phong_scene::mapping`], textures referenced with their colour space.

use glam::{Vec3, Vec4};
use phong_core::Materials;
use phong_scene::mapping::{MAX_EMISSIVE_STRENGTH, MaterialFit, map_source};
use phong_scene::{
    AlphaMode, ColorSpace, MaterialSource, MaterialTextures, SceneMaterial, TextureRef,
    TextureTransform, Wrap,
};

/// Material extensions phong maps (any other is listed as ignored).
pub(crate) const MAPPED: &[&str] = &[
    "KHR_materials_emissive_strength",
    "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_unlit",
];

fn wrap(mode: gltf::texture::WrappingMode) -> Wrap {
    match mode {
        gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
    }
}

fn texture_ref(
    texture: &gltf::Texture<'_>,
    tex_coord: u32,
    transform: Option<TextureTransform>,
    color_space: ColorSpace,
    images: &ImageFacts,
) -> Option<TextureRef> {
    // A texture without a source (an extension's image format phong does not read) is
    // dropped.
    let image = texture.source()?.index();
    if image >= images.mean_green_blue.len() {
        return None;
    }
    let sampler = texture.sampler();
    Some(TextureRef {
        image,
        tex_coord,
        color_space,
        wrap: [wrap(sampler.wrap_s()), wrap(sampler.wrap_t())],
        linear_filter: !matches!(
            sampler.mag_filter(),
            Some(gltf::texture::MagFilter::Nearest)
        ),
        transform,
    })
}

/// A linear-data texture without a transform (normal and occlusion slots).
fn linear_ref(
    texture: &gltf::Texture<'_>,
    tex_coord: u32,
    images: &ImageFacts,
) -> Option<TextureRef> {
    texture_ref(texture, tex_coord, None, ColorSpace::Linear, images)
}

fn info_ref(
    info: Option<gltf::texture::Info<'_>>,
    color_space: ColorSpace,
    images: &ImageFacts,
) -> Option<TextureRef> {
    let info = info?;
    let transform = info.texture_transform();
    let tex_coord = transform
        .as_ref()
        .and_then(|t| t.tex_coord())
        .unwrap_or(info.tex_coord());
    let transform = transform.map(|t| TextureTransform {
        offset: t.offset(),
        rotation: t.rotation(),
        scale: t.scale(),
    });
    texture_ref(&info.texture(), tex_coord, transform, color_space, images)
}

/// What converting the materials needs of a file's decoded images, taken where each
/// image decodes (on its thread): per image (so as many entries as images), for those a
/// metallic-roughness texture uses, the mean of its green and blue channels
/// ([`mean_green_blue`]).
#[derive(Clone, Debug, Default)]
pub(crate) struct ImageFacts {
    /// Per image, its channel means where [`metallic_roughness_images`] marks it.
    pub(crate) mean_green_blue: Vec<Option<(f32, f32)>>,
}

/// Per image of `document`, whether the metallic-roughness texture of a material that
/// [`convert`] maps by metallic-roughness (neither unlit nor specular-glossiness) uses
/// it: only those images' means are taken.
pub(crate) fn metallic_roughness_images(document: &gltf::Document) -> Vec<bool> {
    let mut used = vec![false; document.images().len()];
    let mapped_by_metallic_roughness =
        |m: &gltf::Material<'_>| !m.unlit() && m.pbr_specular_glossiness().is_none();
    for material in document.materials().filter(mapped_by_metallic_roughness) {
        let texture = material
            .pbr_metallic_roughness()
            .metallic_roughness_texture();
        if let Some(u) = texture
            .and_then(|t| t.texture().source())
            .and_then(|image| used.get_mut(image.index()))
        {
            *u = true;
        }
    }
    used
}

/// Mean of the green (roughness) and blue (metallic) channels of RGBA8 texels, in [0, 1].
pub(crate) fn mean_green_blue(rgba8: &[u8]) -> (f32, f32) {
    let texels = rgba8.chunks_exact(4);
    let n = texels.len().max(1) as f64;
    let (g, b) = texels.fold((0u64, 0u64), |(g, b), t| {
        (g + u64::from(t[1]), b + u64::from(t[2]))
    });
    ((g as f64 / n / 255.0) as f32, (b as f64 / n / 255.0) as f32)
}

/// Brings a material's factors into glTF's ranges, with one warning per factor it
/// changes, so that the mapping never sees NaN or infinity.
struct Factors<'a> {
    material: usize,
    warnings: &'a mut Vec<String>,
}

impl Factors<'_> {
    /// `value` within `[0, max]`; NaN becomes 0.
    fn clamp(&mut self, name: &str, value: f32, max: f32) -> f32 {
        let kept = if value.is_nan() {
            0.0
        } else {
            value.clamp(0.0, max)
        };
        if kept != value {
            self.warnings.push(format!(
                "material {}: {name} {value} is outside [0, {max}]; {kept} is used",
                self.material
            ));
        }
        kept
    }

    /// Every component within `[0, 1]`, one warning for the factor.
    fn unit_all<const N: usize>(&mut self, name: &str, values: [f32; N]) -> [f32; N] {
        let kept = values.map(|v| if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) });
        if kept != values {
            self.warnings.push(format!(
                "material {}: {name} {values:?} is outside [0, 1]; {kept:?} is used",
                self.material
            ));
        }
        kept
    }
}

/// The largest texture transform offset and scale, and texture coordinate, phong uses:
/// a texture repeated a million times is beyond anything drawable, and larger values
/// (a coordinate times a scale) overflow single precision in the shader: a black
/// triangle.
pub(crate) const MAX_TEXTURE_TRANSFORM: f32 = 1e6;

/// Keeps a texture reference within what the renderer reads, with a warning per change:
/// `TEXCOORD_0` or `_1` (phong reads those two; a higher set reads `_1`), transform
/// offset and scale within [`MAX_TEXTURE_TRANSFORM`], rotation within one turn.
fn bound_texture_ref(
    material: usize,
    slot: &str,
    texture: &mut TextureRef,
    warnings: &mut Vec<String>,
) {
    if texture.tex_coord > 1 {
        warnings.push(format!(
            "material {material}: the {slot} texture reads TEXCOORD_{}; phong reads \
             TEXCOORD_0 and TEXCOORD_1, and uses TEXCOORD_1",
            texture.tex_coord
        ));
        texture.tex_coord = 1;
    }
    let Some(transform) = &mut texture.transform else {
        return;
    };
    let bound = |v: f32, default: f32| {
        if v.is_finite() {
            v.clamp(-MAX_TEXTURE_TRANSFORM, MAX_TEXTURE_TRANSFORM)
        } else {
            default
        }
    };
    let rotation = transform.rotation;
    let kept = TextureTransform {
        offset: transform.offset.map(|v| bound(v, 0.0)),
        scale: transform.scale.map(|v| bound(v, 1.0)),
        rotation: if !rotation.is_finite() {
            0.0
        } else if rotation.abs() > MAX_TEXTURE_TRANSFORM {
            rotation % std::f32::consts::TAU
        } else {
            rotation
        },
    };
    if kept != *transform {
        warnings.push(format!(
            "material {material}: the {slot} texture's transform (offset {:?}, scale {:?}, \
             rotation {rotation} rad) is kept within {MAX_TEXTURE_TRANSFORM:e}: offset {:?}, \
             scale {:?}, rotation {} rad",
            transform.offset, transform.scale, kept.offset, kept.scale, kept.rotation
        ));
    }
    *transform = kept;
}

/// Converts one material, its GL terms fitted as `fit` says.
pub(crate) fn convert(
    material: &gltf::Material<'_>,
    images: &ImageFacts,
    fit: MaterialFit,
    warnings: &mut Vec<String>,
) -> SceneMaterial {
    let index = material.index().unwrap_or(0);
    let mut factors = Factors {
        material: index,
        warnings,
    };
    let strength = factors.clamp(
        "emissiveStrength",
        material.emissive_strength().unwrap_or(1.0),
        MAX_EMISSIVE_STRENGTH,
    );
    let emissive = Vec3::from(factors.unit_all("emissiveFactor", material.emissive_factor()));
    let pbr = material.pbr_metallic_roughness();
    let base_color = Vec4::from(factors.unit_all("baseColorFactor", pbr.base_color_factor()));
    let mut textures = MaterialTextures {
        emissive: info_ref(material.emissive_texture(), ColorSpace::Srgb, images),
        normal: material
            .normal_texture()
            .and_then(|t| linear_ref(&t.texture(), t.tex_coord(), images)),
        occlusion: material
            .occlusion_texture()
            .and_then(|t| linear_ref(&t.texture(), t.tex_coord(), images)),
        normal_scale: material
            .normal_texture()
            .map(|t| t.scale())
            .filter(|s| s.is_finite())
            .unwrap_or(1.0),
        occlusion_strength: material
            .occlusion_texture()
            .map_or(1.0, |t| t.strength())
            .clamp(0.0, 1.0),
        ..MaterialTextures::default()
    };
    let mut metallic_roughness_mean = None;
    let emissive = emissive.to_array();
    let source = if material.unlit() {
        textures.base_color = info_ref(pbr.base_color_texture(), ColorSpace::Srgb, images);
        MaterialSource::Unlit {
            base_color: base_color.to_array(),
        }
    } else if let Some(sg) = material.pbr_specular_glossiness() {
        textures.base_color = info_ref(sg.diffuse_texture(), ColorSpace::Srgb, images);
        if sg.specular_glossiness_texture().is_some() {
            factors.warnings.push(format!(
                "material {index}: specular-glossiness texture not used (factors only)"
            ));
        }
        MaterialSource::SpecularGlossiness {
            diffuse: factors.unit_all("diffuseFactor", sg.diffuse_factor()),
            specular: factors.unit_all("specularFactor", sg.specular_factor()),
            glossiness: factors.clamp("glossinessFactor", sg.glossiness_factor(), 1.0),
            emissive,
            emissive_strength: strength,
        }
    } else {
        textures.base_color = info_ref(pbr.base_color_texture(), ColorSpace::Srgb, images);
        textures.metallic_roughness =
            info_ref(pbr.metallic_roughness_texture(), ColorSpace::Linear, images);
        let metallic = factors.clamp("metallicFactor", pbr.metallic_factor(), 1.0);
        let roughness = factors.clamp("roughnessFactor", pbr.roughness_factor(), 1.0);
        if let Some(&(g, b)) = textures
            .metallic_roughness
            .and_then(|t| images.mean_green_blue.get(t.image)?.as_ref())
        {
            metallic_roughness_mean = Some([g, b]);
            factors.warnings.push(format!(
                "material {index}: GL values use the mean of its metallic-roughness texture (metallic {:.3}, roughness {:.3})",
                metallic * b,
                roughness * g
            ));
        }
        MaterialSource::MetallicRoughness {
            base_color: base_color.to_array(),
            metallic,
            roughness,
            emissive,
            emissive_strength: strength,
        }
    };
    let mapped = map_source(&source, metallic_roughness_mean, fit);
    // GL values saved by phong (possibly edited) win over the mapping, when legal.
    let mut phong = mapped.phong;
    if let Some(saved) = crate::extras::phong_extra::<phong_core::Material>(material.extras(), "gl")
    {
        match saved.validate() {
            Ok(()) => phong = saved,
            Err(e) => factors
                .warnings
                .push(format!("material {index}: saved GL values ignored: {e}")),
        }
    }
    let alpha = match material.alpha_mode() {
        gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
        gltf::material::AlphaMode::Mask => AlphaMode::Mask {
            cutoff: factors.clamp(
                "alphaCutoff",
                material.alpha_cutoff().unwrap_or(0.5),
                f32::MAX,
            ),
        },
        gltf::material::AlphaMode::Blend => AlphaMode::Blend,
    };
    for (slot, texture) in textures.slots_mut() {
        if let Some(texture) = texture {
            bound_texture_ref(index, slot, texture, factors.warnings);
        }
    }
    SceneMaterial {
        name: material.name().map(str::to_owned),
        source,
        phong: Materials::both(phong),
        lit: mapped.lit,
        alpha,
        double_sided: material.double_sided(),
        textures,
        shininess_unclamped: mapped.shininess_unclamped,
        mapping_error: mapped.mapping_error,
        metallic_roughness_mean,
    }
}
