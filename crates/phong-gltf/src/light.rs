//! The file's KHR_lights_punctual lights read into scene lights, mapped to GL by
//! [`phong_scene::mapping::light`] (whose table says how).

use glam::{Mat4, Vec4};
use phong_core::Light;
use phong_scene::mapping::light::{LightFit, gl_light};
use phong_scene::{PunctualKind, PunctualSource, SceneLight};

/// A KHR light of the file: its name, its KHR values, and what phong saved in its
/// extras: the GL values (`extras.phong.gl`), if any, and whether it casts shadows
/// (`extras.phong.casts_shadows`; absent: it does).
pub(crate) struct FileLight {
    name: Option<String>,
    source: PunctualSource,
    saved: Option<Light>,
    casts_shadows: bool,
}

/// Every KHR_lights_punctual light of the file, in file order.
pub(crate) fn sources(document: &gltf::Document) -> Vec<FileLight> {
    document
        .lights()
        .map(|lights| {
            lights
                .map(|l| FileLight {
                    name: l.name().map(str::to_owned),
                    source: punctual_source(&l),
                    saved: crate::extras::phong_extra(l.extras(), "gl"),
                    casts_shadows: crate::extras::phong_extra(l.extras(), "casts_shadows")
                        .unwrap_or(true),
                })
                .collect()
        })
        .unwrap_or_default()
}

/// The KHR light as the scene keeps it.
fn punctual_source(light: &gltf::khr_lights_punctual::Light<'_>) -> PunctualSource {
    use gltf::khr_lights_punctual::Kind;
    PunctualSource {
        kind: match light.kind() {
            Kind::Directional => PunctualKind::Directional,
            Kind::Point => PunctualKind::Point,
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => PunctualKind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            },
        },
        color: light.color(),
        intensity: light.intensity(),
        range: light.range(),
    }
}

/// The scene light of file light `index`, placed by `placement` (`None`: no node places
/// it, so it is listed but disabled), at `exposure`, with its fit errors; warnings name
/// the light.
pub(crate) fn scene_light(
    index: usize,
    light: FileLight,
    placement: Option<crate::nodes::LightPlacement>,
    exposure: f32,
    options: &crate::ImportOptions,
    warnings: &mut Vec<String>,
) -> (SceneLight, LightFit) {
    let FileLight {
        name,
        source,
        saved,
        casts_shadows,
    } = light;
    let (source, changes) = source.within_spec();
    warnings.extend(changes.into_iter().map(|c| format!("light {index}: {c}")));
    if placement.is_none() {
        warnings.push(format!(
            "light {index}: no node places it; it is listed but disabled"
        ));
    }
    let world_from_light = placement.map_or(Mat4::IDENTITY, |p| p.world_from_light);
    let (mut gl, fit) = gl_light(&source, world_from_light, exposure);
    if options.gltf_falloff && !gl.is_directional() {
        gl.falloff = source.exact_falloff(gl.spot_cutoff);
    }
    // GL values saved by phong (possibly edited) win over the mapping, when legal.
    if let Some(saved) = saved {
        match saved.validate() {
            Ok(()) => gl = saved,
            Err(e) => warnings.push(format!("light {index}: saved GL values ignored: {e}")),
        }
    }
    if let Err(e) = gl.validate() {
        warnings.push(format!(
            "light {index}: its GL values are unusable ({e}); it is made black"
        ));
        gl.ambient = Vec4::W;
        gl.diffuse = Vec4::W;
        gl.specular = Vec4::W;
    }
    if let Some(range) = source.range {
        warnings.push(format!(
            "light {index}: range {range} has no GL form; the light is culled beyond it (falloff error over [0, range]: max {:.3}, RMS {:.3})",
            fit.range_max, fit.range_rms
        ));
    }
    let light = SceneLight {
        name,
        gl,
        source: Some(source),
        enabled: placement.is_some(),
        casts_shadows,
        placement: placement.and_then(|p| p.placement),
        file_light: Some(index),
    };
    (light, fit)
}
