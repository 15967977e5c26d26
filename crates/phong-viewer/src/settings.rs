//! Settings that persist between runs: the recent files and the window's layout (egui's
//! memory: which sections are open, the side panel's width, dialog positions), in
//! `settings.json` of phong's config folder. A settings file that cannot be read gives
//! a warning and the defaults; it is replaced on the next save.

use std::path::{Path, PathBuf};

/// How many recent files are kept.
pub const MAX_RECENT: usize = 10;

/// The `format` of a settings file.
pub const FORMAT: &str = "phong viewer settings 1";

/// The persisted settings.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Settings {
    /// What this file is.
    pub format: String,
    /// Files opened before, newest first.
    pub recent: Vec<PathBuf>,
    /// egui's memory (layout, open sections, panel sizes) in RON, the form egui persists
    /// it in (its maps have keys JSON cannot name).
    #[serde(default)]
    pub layout: Option<String>,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            format: FORMAT.to_owned(),
            recent: Vec::new(),
            layout: None,
        }
    }
}

impl Settings {
    /// The settings with `memory` as the layout (`None` when it cannot be written).
    #[must_use]
    pub fn with_layout(mut self, memory: &egui::Memory) -> Self {
        self.layout = ron::to_string(memory).ok();
        self
    }

    /// The persisted layout as egui's memory, or why it cannot be read.
    pub fn memory(&self) -> Option<Result<egui::Memory, String>> {
        self.layout
            .as_deref()
            .map(|text| ron::from_str(text).map_err(|e| format!("the saved layout: {e}")))
    }

    /// Puts `path` first among the recent files (once), keeping at most [`MAX_RECENT`].
    pub fn remember(&mut self, path: &Path) {
        self.recent.retain(|p| p != path);
        self.recent.insert(0, path.to_path_buf());
        self.recent.truncate(MAX_RECENT);
    }
}

/// The settings file in phong's config folder, `None` when there is none.
#[must_use]
pub fn file() -> Option<PathBuf> {
    crate::store::config_folder().map(|d| d.join("settings.json"))
}

/// Reads the settings in `file`: none yet gives the defaults silently; a file that
/// cannot be read or is not a settings file gives the defaults and the reason.
#[must_use]
pub fn load(file: &Path) -> (Settings, Option<String>) {
    if !file.exists() {
        return (Settings::default(), None);
    }
    match crate::store::read_json::<Settings>(file) {
        Ok(s) if s.format == FORMAT => {
            let mut s = s;
            s.recent.truncate(MAX_RECENT);
            (s, None)
        }
        Ok(s) => (
            Settings::default(),
            Some(format!(
                "{}: not a phong settings file (format {:?}); defaults used",
                file.display(),
                s.format
            )),
        ),
        Err(e) => (
            Settings::default(),
            Some(format!("the settings cannot be read ({e}); defaults used")),
        ),
    }
}

/// Writes `settings` to `file` atomically.
pub fn save(file: &Path, settings: &Settings) -> Result<(), String> {
    crate::store::write_json(file, settings)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recent_files_and_layout_survive_a_round_trip() {
        let dir = std::env::temp_dir().join(format!("phong-settings-{}", std::process::id()));
        let file = dir.join("settings.json");
        assert!(load(&file).1.is_none(), "no file yet is not an error");
        let mut settings = Settings::default();
        for k in 0..12 {
            settings.remember(Path::new(&format!("/scenes/{k}.gltf")));
        }
        settings.remember(Path::new("/scenes/3.gltf"));
        assert_eq!(settings.recent.len(), MAX_RECENT);
        assert_eq!(settings.recent[0], Path::new("/scenes/3.gltf"));
        assert_eq!(settings.recent[1], Path::new("/scenes/11.gltf"));
        // A layout as egui keeps it: a section closed by the user.
        let ctx = egui::Context::default();
        let id = egui::Id::unique("Materials");
        let mut output = ctx.run_ui(egui::RawInput::default(), |ui| {
            let mut state = egui::collapsing_header::CollapsingState::load_with_default_open(
                ui.ctx(),
                id,
                true,
            );
            state.set_open(false);
            state.store(ui.ctx());
        });
        // No painter here: the font atlas is not uploaded anywhere.
        output.textures_delta.clear();
        settings = settings.with_layout(&ctx.memory(Clone::clone));
        save(&file, &settings).expect("saved");
        let (back, warning) = load(&file);
        assert!(warning.is_none(), "{warning:?}");
        assert_eq!(back.recent, settings.recent);
        let restored = egui::Context::default();
        let memory = back.memory().expect("a layout").expect("it reads back");
        restored.memory_mut(|m| *m = memory);
        let open =
            egui::collapsing_header::CollapsingState::load(&restored, id).map(|s| s.is_open());
        assert_eq!(open, Some(false));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_broken_settings_file_gives_the_defaults_and_says_why() {
        let dir = std::env::temp_dir().join(format!("phong-settings-bad-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let file = dir.join("settings.json");
        std::fs::write(
            &file,
            "{\"format\": \"phong viewer settings 1\", \"recent\": 7}",
        )
        .expect("write");
        let (settings, warning) = load(&file);
        assert!(settings.recent.is_empty());
        assert!(warning.expect("a warning").contains("defaults used"));
        std::fs::write(&file, "{\"format\": \"something else\", \"recent\": []}").expect("write");
        assert!(
            load(&file)
                .1
                .expect("a warning")
                .contains("not a phong settings file")
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
