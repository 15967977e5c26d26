//! Autosave of the viewer's unsaved edits: the edit state (lights, light model, shading,
//! colour output, shadows, ground, plane, materials; not the geometry) as JSON in the
//! user's state folder (`autosave/` in [`crate::store::state_folder`]:
//! `$XDG_STATE_HOME/phong/autosave`, else `~/.local/state/phong/autosave` on Linux), never
//! beside the user's files. One file per opened
//! scene, named after it; written atomically at most once a second while there are
//! unsaved edits, removed when they are saved or knowingly discarded. Opening a scene that
//! has an autosave offers to restore it.

use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};

use glam::DVec4;
use phong_core::{LightModel, Materials};
use phong_render::{ColorOutput, Shading};
use phong_scene::{Scene, SceneLight};

use crate::state::Edits;

/// The saved form of [`Edits`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SavedEdits {
    /// What this file is.
    pub format: String,
    /// The scene's lights.
    pub lights: Vec<SceneLight>,
    /// The light model.
    pub light_model: LightModel,
    /// `true`: per vertex; `false`: per fragment.
    pub per_vertex: bool,
    /// `true`: the legacy GL look; `false`: sRGB.
    pub legacy_gl: bool,
    /// Draw shadows.
    pub shadows: bool,
    /// Draw the ground.
    pub show_ground: bool,
    /// The shadow plane `(A, B, C, D)`.
    pub plane: [f64; 4],
    /// The GL materials, per scene material.
    pub materials: Vec<Materials>,
    /// The exposure the lights are at (files saved before it was kept: the scene's).
    #[serde(default)]
    pub exposure: Option<f32>,
    /// Lights and materials whose edits win over the animation.
    #[serde(default)]
    pub overrides: crate::overrides::Overrides,
}

/// The `format` of a saved edits file.
pub const FORMAT: &str = "phong viewer edits 1";

impl SavedEdits {
    /// The saved form of `edits`.
    #[must_use]
    pub fn of(edits: &Edits) -> Self {
        Self {
            format: FORMAT.to_owned(),
            lights: edits.lights.clone(),
            light_model: edits.light_model,
            per_vertex: edits.shading == Shading::Vertex,
            legacy_gl: edits.color == ColorOutput::LegacyGl,
            shadows: edits.shadows,
            show_ground: edits.show_ground,
            plane: edits.plane.to_array(),
            materials: edits.materials.clone(),
            exposure: Some(edits.exposure),
            overrides: edits.overrides.clone(),
        }
    }

    /// The edits, checked against `scene` (same number of materials) and the model's
    /// legal ranges; an error says what does not fit.
    pub fn into_edits(self, scene: &Scene) -> Result<Edits, String> {
        if self.format != FORMAT {
            return Err(format!("not a phong edits file (format {:?})", self.format));
        }
        if self.materials.len() != scene.materials.len() {
            return Err(format!(
                "the autosave has {} materials, the scene {}: it belongs to another version of the file",
                self.materials.len(),
                scene.materials.len()
            ));
        }
        self.light_model
            .validate()
            .map_err(|e| format!("light model: {e}"))?;
        for (k, l) in self.lights.iter().enumerate() {
            l.gl.validate().map_err(|e| format!("light {k}: {e}"))?;
        }
        for (k, m) in self.materials.iter().enumerate() {
            m.front
                .validate()
                .and_then(|()| m.back.validate())
                .map_err(|e| format!("material {k}: {e}"))?;
        }
        let plane = crate::state::normalized(DVec4::from_array(self.plane))
            .ok_or("the shadow plane has no normal")?;
        let light_count = self.lights.len();
        Ok(Edits {
            lights: self.lights,
            light_model: self.light_model,
            shading: if self.per_vertex {
                Shading::Vertex
            } else {
                Shading::Fragment
            },
            color: if self.legacy_gl {
                ColorOutput::LegacyGl
            } else {
                ColorOutput::Srgb
            },
            shadows: self.shadows,
            show_ground: self.show_ground,
            plane,
            materials: self.materials,
            exposure: self
                .exposure
                .filter(|e| e.is_finite() && *e > 0.0)
                .unwrap_or(scene.exposure),
            overrides: crate::overrides::Overrides {
                lights: self
                    .overrides
                    .lights
                    .into_iter()
                    .filter(|&i| i < light_count)
                    .collect(),
                materials: self
                    .overrides
                    .materials
                    .into_iter()
                    .filter(|&i| i < scene.materials.len())
                    .collect(),
            },
        })
    }
}

/// The autosave folder, or `None` when the platform names no state folder.
#[must_use]
pub fn folder() -> Option<PathBuf> {
    crate::store::state_folder().map(|d| d.join("autosave"))
}

/// The autosave file of the scene at `scene_path` (`None`: the bundled scene) in `folder`:
/// the file's stem and a hash of its absolute path, so two `scene.gltf` in different
/// folders do not share one.
#[must_use]
pub fn file_in(folder: &Path, scene_path: Option<&Path>) -> PathBuf {
    let (stem, key) = match scene_path {
        Some(p) => {
            let absolute = p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
            let stem = p
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scene".to_owned());
            (stem, absolute.display().to_string())
        }
        None => ("bundled".to_owned(), "bundled".to_owned()),
    };
    let stem: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .take(64)
        .collect();
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    key.hash(&mut hasher);
    folder.join(format!("{stem}-{:016x}.phong.json", hasher.finish()))
}

/// Writes `edits` to `file` atomically (temporary file and rename), creating the folder.
pub fn write(file: &Path, edits: &Edits) -> Result<(), String> {
    crate::store::write_json(file, &SavedEdits::of(edits))
}

/// Reads the edits autosaved in `file` for `scene`.
pub fn read(file: &Path, scene: &Scene) -> Result<Edits, String> {
    crate::store::read_json::<SavedEdits>(file)?.into_edits(scene)
}

/// Removes `file` if it exists.
pub fn remove(file: &Path) {
    let _ = std::fs::remove_file(file);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_file_per_scene_path_written_atomically_and_removed() {
        let dir = std::env::temp_dir().join(format!("phong-autosave-{}", std::process::id()));
        let a = file_in(&dir, Some(Path::new("/x/one/scene.gltf")));
        let b = file_in(&dir, Some(Path::new("/x/two/scene.gltf")));
        assert_ne!(a, b);
        assert!(
            a.file_name()
                .expect("name")
                .to_string_lossy()
                .starts_with("scene-")
        );
        assert_eq!(file_in(&dir, None), file_in(&dir, None));
        let mut scene = Scene::empty();
        scene.add_default_lights();
        let mut state = crate::state::ViewerState::new(scene.clone(), None);
        state.edit(|e| {
            e.lights[0].gl.diffuse.x = 0.25;
            e.shading = Shading::Vertex;
        });
        write(&a, &state.edits).expect("written");
        assert_eq!(read(&a, &scene).expect("read back"), state.edits);
        write(&a, &state.edits).expect("replaced");
        // Edits that do not fit are refused with the reason.
        let mut other = scene.clone();
        other
            .materials
            .push(other.materials.first().cloned().unwrap_or_else(|| {
                phong_render::workload::sphere_grid(1, 4, 8, 0, phong_core::LightKind::Point)
                    .materials[0]
                    .clone()
            }));
        assert!(read(&a, &other).expect_err("refused").contains("materials"));
        std::fs::write(&a, "{\"format\": 1}").expect("write");
        assert!(read(&a, &scene).is_err());
        remove(&a);
        assert!(!a.exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
