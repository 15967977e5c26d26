//! The import options every command that reads glTF shares, and loading a scene for a
//! command that writes files.

use std::path::{Path, PathBuf};

use anyhow::Context;

/// How glTF lights are imported (inspect, convert, snapshot, view).
#[derive(clap::Args)]
pub struct ImportArgs {
    /// GL light colour per candela (point, spot) or lux (directional) of glTF lights:
    /// `auto` keys the brightest light at the scene's centre to a fixed display level
    /// (docs/MAPPING.md), a scene phong saved keeps its own; or a number > 0.
    #[arg(long, default_value = "auto", value_name = "auto|VALUE")]
    pub exposure: phong_scene::exposure::Exposure,
    /// Give glTF lights KHR_lights_punctual's exact range window and smooth cone instead
    /// of the fitted GL terms.
    #[arg(long)]
    pub gltf_falloff: bool,
    /// What glTF materials' GL terms are fitted to: `displayed` (the colour as shown,
    /// Ka, Kd and Ks within [0, 1]) or `radiance` (unclamped; smooth materials get Ks
    /// far above 1).
    #[arg(long, default_value = "displayed", value_name = "displayed|radiance")]
    pub material_fit: phong_scene::mapping::MaterialFit,
}

impl ImportArgs {
    /// The library's import options of these arguments.
    pub fn options(&self) -> phong_gltf::ImportOptions {
        phong_gltf::ImportOptions {
            exposure: self.exposure,
            gltf_falloff: self.gltf_falloff,
            material_fit: self.material_fit,
            ..phong_gltf::ImportOptions::default()
        }
    }

    /// Imports a glTF file with these options.
    pub fn import(&self, path: &Path) -> anyhow::Result<phong_gltf::Import> {
        phong_gltf::open_scene(path, &self.options())
            .with_context(|| format!("cannot load {}", path.display()))
    }
}

/// A scene loaded for a command that writes files.
pub struct Loaded {
    pub scene: phong_scene::Scene,
    /// The line that says its exposure.
    pub exposure: String,
    /// The files it was read from, which no output may write over.
    pub files_read: Vec<PathBuf>,
}

/// Loads a scene from glTF/GLB or phong scene JSON, printing import warnings.
pub fn load_scene(input: &Path, import: &ImportArgs) -> anyhow::Result<Loaded> {
    let import = import.import(input)?;
    for warning in &import.report.warnings {
        eprintln!("warning: {warning}");
    }
    Ok(Loaded {
        exposure: format!("exposure {}\n", import.report.exposure.describe()),
        scene: import.scene,
        files_read: import.report.files_read,
    })
}
