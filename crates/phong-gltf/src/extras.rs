//! What phong's own glTF export (`phong convert`, the viewer's Save) wrote into
//! `extras.phong`, read back: the exposure, the light model and the shadow plane of the
//! root, and (through [`phong_extra`]) each light's and material's GL values. A value
//! that is there but not usable gets a warning and is ignored.

use glam::DVec4;

/// `extras.phong.<key>` of an element, as written by phong's glTF export.
pub(crate) fn phong_extra<T: serde::de::DeserializeOwned>(
    extras: &gltf::json::Extras,
    key: &str,
) -> Option<T> {
    let value: serde_json::Value = serde_json::from_str(extras.as_ref()?.get()).ok()?;
    serde_json::from_value(value.get("phong")?.get(key)?.clone()).ok()
}

/// The exposure phong saved in the root's extras (`extras.phong.exposure`), when it is
/// one ([`phong_scene::exposure::is_exposure`]); one that is there but is not gets a
/// warning and is ignored.
pub(crate) fn saved_exposure(document: &gltf::Document, warnings: &mut Vec<String>) -> Option<f32> {
    let saved = phong_extra::<serde_json::Value>(&document.as_json().extras, "exposure")?;
    let exposure = saved
        .as_f64()
        .map(|e| e as f32)
        .filter(|e| phong_scene::exposure::is_exposure(*e));
    if exposure.is_none() {
        let (low, high) = phong_scene::exposure::EXPOSURE_RANGE;
        warnings.push(format!(
            "extras.phong.exposure: {saved} is not an exposure (a number from {low:e} to {high:e}); it is ignored"
        ));
    }
    exposure
}

/// The light model phong saved in the root's extras (`extras.phong.light_model`), when
/// it is legal; one that is there but is not gets a warning and is ignored.
pub(crate) fn saved_light_model(
    document: &gltf::Document,
    warnings: &mut Vec<String>,
) -> Option<phong_core::LightModel> {
    let extras = &document.as_json().extras;
    let saved = phong_extra::<serde_json::Value>(extras, "light_model")?;
    let model = serde_json::from_value::<phong_core::LightModel>(saved)
        .map_err(|e| e.to_string())
        .and_then(|m| m.validate().map(|()| m).map_err(|e| e.to_string()));
    match model {
        Ok(model) => Some(model),
        Err(e) => {
            warnings.push(format!("extras.phong.light_model ignored: {e}"));
            None
        }
    }
}

/// The shadow plane phong saved in the root's extras (`extras.phong.shadow_plane`, as
/// `phong convert` and the viewer write it), when it is a usable plane: finite, with a
/// non-zero normal. Otherwise `None` (with a warning for one that is there but unusable),
/// and the scene's ground plane is used.
pub(crate) fn saved_shadow_plane(
    document: &gltf::Document,
    warnings: &mut Vec<String>,
) -> Option<DVec4> {
    let extras = &document.as_json().extras;
    let saved = phong_extra::<serde_json::Value>(extras, "shadow_plane")?;
    let plane = serde_json::from_value::<[f64; 4]>(saved.clone())
        .ok()
        .map(DVec4::from_array)
        .filter(|p| phong_core::Plane::new(*p).is_ok());
    if plane.is_none() {
        warnings.push(format!(
            "extras.phong.shadow_plane: {saved} is not a plane [A, B, C, D] with a non-zero normal; the ground plane is used"
        ));
    }
    plane
}
