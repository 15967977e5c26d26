//! The appearance rules of [`Scene::validate`]: materials and their textures, images,
//! cameras and lights.

use super::{Checked, SceneError, check_finite, check_index, check_matrix, check_positive};
use crate::{
    AlphaMode, Camera, Image, MaterialSource, MaterialTextures, Projection, PunctualKind,
    PunctualSource, SceneLight, SceneMaterial, TextureRef,
};

pub(super) fn check_material(path: &str, material: &SceneMaterial, images: usize) -> Checked {
    material
        .phong
        .validate()
        .map_err(|e| SceneError::from(e.within(&format!("{path}.phong"))))?;
    let source = format!("{path}.source");
    match material.source {
        MaterialSource::MetallicRoughness {
            base_color,
            metallic,
            roughness,
            emissive,
            emissive_strength,
        } => {
            check_finite(&format!("{source}.base_color"), &base_color)?;
            check_finite(&format!("{source}.metallic"), &[metallic])?;
            check_finite(&format!("{source}.roughness"), &[roughness])?;
            check_finite(&format!("{source}.emissive"), &emissive)?;
            check_finite(&format!("{source}.emissive_strength"), &[emissive_strength])?;
        }
        MaterialSource::SpecularGlossiness {
            diffuse,
            specular,
            glossiness,
            emissive,
            emissive_strength,
        } => {
            check_finite(&format!("{source}.diffuse"), &diffuse)?;
            check_finite(&format!("{source}.specular"), &specular)?;
            check_finite(&format!("{source}.glossiness"), &[glossiness])?;
            check_finite(&format!("{source}.emissive"), &emissive)?;
            check_finite(&format!("{source}.emissive_strength"), &[emissive_strength])?;
        }
        MaterialSource::Unlit { base_color } => {
            check_finite(&format!("{source}.base_color"), &base_color)?;
        }
    }
    if let AlphaMode::Mask { cutoff } = material.alpha {
        check_finite(&format!("{path}.alpha.cutoff"), &[cutoff])?;
    }
    check_textures(&format!("{path}.textures"), &material.textures, images)
}

fn check_textures(path: &str, textures: &MaterialTextures, images: usize) -> Checked {
    for (slot, texture) in textures.slots() {
        if let Some(texture) = texture {
            check_texture(&format!("{path}.{slot}"), &texture, images)?;
        }
    }
    check_finite(&format!("{path}.normal_scale"), &[textures.normal_scale])?;
    check_finite(
        &format!("{path}.occlusion_strength"),
        &[textures.occlusion_strength],
    )
}

fn check_texture(path: &str, texture: &TextureRef, images: usize) -> Checked {
    check_index(
        &format!("{path}.image"),
        Some(texture.image),
        images,
        "images",
    )?;
    if let Some(t) = texture.transform {
        let transform = format!("{path}.transform");
        check_finite(&format!("{transform}.offset"), &t.offset)?;
        check_finite(&format!("{transform}.rotation"), &[t.rotation])?;
        check_finite(&format!("{transform}.scale"), &t.scale)?;
    }
    Ok(())
}

pub(super) fn check_image(path: &str, image: &Image) -> Checked {
    let expected = u64::from(image.width) * u64::from(image.height) * 4;
    if image.width == 0 || image.height == 0 || image.rgba8.len() as u64 != expected {
        return Err(SceneError::new(
            format!("{path}.rgba8"),
            format!(
                "holds {} bytes, but a {} x {} RGBA8 image needs {expected} (and both sides \
                 must be at least 1)",
                image.rgba8.len(),
                image.width,
                image.height
            ),
        ));
    }
    Ok(())
}

pub(super) fn check_camera(path: &str, camera: &Camera) -> Checked {
    check_matrix(
        &format!("{path}.world_from_camera"),
        &camera.world_from_camera,
    )?;
    camera.projection.validate().map_err(|e| SceneError {
        path: format!("{path}.{}", e.path),
        problem: e.problem,
    })
}

impl Projection {
    /// Checks that the projection can project: a field of view in (0, pi), positive
    /// near planes (orthographic: non-negative), far planes past them, non-zero
    /// magnifications. Paths start at `projection`.
    pub fn validate(&self) -> Checked {
        let projection = "projection";
        match *self {
            Projection::Perspective {
                yfov,
                aspect_ratio,
                znear,
                zfar,
            } => {
                check_positive(&format!("{projection}.yfov"), yfov)?;
                if yfov >= std::f32::consts::PI {
                    return Err(SceneError::new(
                        format!("{projection}.yfov"),
                        format!("{yfov} radians is not below pi"),
                    ));
                }
                if let Some(aspect) = aspect_ratio {
                    check_positive(&format!("{projection}.aspect_ratio"), aspect)?;
                }
                check_positive(&format!("{projection}.znear"), znear)?;
                if let Some(zfar) = zfar {
                    check_far(projection, znear, zfar)?;
                }
            }
            Projection::Orthographic {
                xmag,
                ymag,
                znear,
                zfar,
            } => {
                check_finite(&format!("{projection}.xmag"), &[xmag])?;
                check_finite(&format!("{projection}.ymag"), &[ymag])?;
                if xmag == 0.0 || ymag == 0.0 {
                    return Err(SceneError::new(
                        projection,
                        "xmag and ymag must not be zero",
                    ));
                }
                if !(znear.is_finite() && znear >= 0.0) {
                    return Err(SceneError::new(
                        format!("{projection}.znear"),
                        format!("{znear} is not a non-negative finite number"),
                    ));
                }
                check_far(projection, znear, zfar)?;
            }
        }
        Ok(())
    }
}

fn check_far(projection: &str, znear: f32, zfar: f32) -> Checked {
    if zfar.is_finite() && zfar > znear {
        Ok(())
    } else {
        Err(SceneError::new(
            format!("{projection}.zfar"),
            format!("{zfar} is not a finite number past znear ({znear})"),
        ))
    }
}

pub(super) fn check_light(path: &str, light: &SceneLight) -> Checked {
    light
        .gl
        .validate()
        .map_err(|e| SceneError::from(e.within(&format!("{path}.gl"))))?;
    if let Some(source) = &light.source {
        check_source(&format!("{path}.source"), source)?;
    }
    Ok(())
}

fn check_source(path: &str, source: &PunctualSource) -> Checked {
    check_finite(&format!("{path}.color"), &source.color)?;
    if !(source.intensity.is_finite() && source.intensity >= 0.0) {
        return Err(SceneError::new(
            format!("{path}.intensity"),
            format!("{} is not a non-negative finite number", source.intensity),
        ));
    }
    if let Some(range) = source.range {
        check_positive(&format!("{path}.range"), range)?;
    }
    if let PunctualKind::Spot {
        inner_cone_angle,
        outer_cone_angle,
    } = source.kind
    {
        check_finite(
            &format!("{path}.kind.inner_cone_angle"),
            &[inner_cone_angle],
        )?;
        check_finite(
            &format!("{path}.kind.outer_cone_angle"),
            &[outer_cone_angle],
        )?;
    }
    Ok(())
}
