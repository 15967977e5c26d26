//! `--lights EDITS.json` (snapshot, convert): a light-edit document applied to a scene.

use std::path::Path;

use anyhow::Context;
use phong_core::LightModel;
use phong_scene::Scene;

/// Applies a light-edit file to the scene's lights and to `light_model`.
pub fn apply(path: &Path, scene: &mut Scene, light_model: &mut LightModel) -> anyhow::Result<()> {
    let text = crate::read_input(Some(&path.to_path_buf()))?;
    let edits = phong_format::LightEdits::parse(&text)
        .with_context(|| format!("invalid light edits in {}", path.display()))?;
    scene
        .apply_light_edits(edits, light_model)
        .with_context(|| format!("invalid light edits in {}", path.display()))
}
