//! `--lights EDITS.json` (snapshot, convert): a light-edit document applied to a scene.

use std::path::Path;

use anyhow::Context;
use phong_core::LightModel;
use phong_scene::Scene;

/// Applies a light-edit file to the scene's lights and to `light_model`.
pub fn apply(path: &Path, scene: &mut Scene, light_model: &mut LightModel) -> anyhow::Result<()> {
    let text = crate::read_input(Some(&path.to_path_buf()))?;
    let edits = phong_eval::LightEdits::parse(&text)
        .with_context(|| format!("invalid light edits in {}", path.display()))?;
    let mut lights: Vec<phong_eval::EditableLight> = scene
        .lights
        .iter()
        .map(|l| phong_eval::EditableLight {
            light: l.gl,
            enabled: l.enabled,
        })
        .collect();
    edits
        .apply(&mut lights, light_model)
        .with_context(|| format!("invalid light edits in {}", path.display()))?;
    for (k, edited) in lights.into_iter().enumerate() {
        match scene.lights.get_mut(k) {
            Some(l) => {
                l.gl = edited.light;
                l.enabled = edited.enabled;
            }
            None => scene.lights.push(phong_scene::SceneLight {
                enabled: edited.enabled,
                ..phong_scene::SceneLight::added(Some(format!("added light {k}")), edited.light)
            }),
        }
    }
    Ok(())
}
