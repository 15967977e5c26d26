//! Scenes in and out: loading off the UI thread, the file dialog, opening (asking over
//! unsaved edits), saving the edited scene, writing PNGs.

use super::*;

/// A loaded scene, the simplified geometry of its previews and the import's report.
pub(super) type LoadResult = Result<(Scene, PreviewLod, phong_gltf::ImportReport), String>;

/// The bundled default scene (`assets/scenes/default.gltf`), built in so that plain
/// `phong` opens it from any folder.
pub const DEFAULT_SCENE: &[u8] = include_bytes!("../../../../assets/scenes/default.gltf");

/// The name the default scene is shown under.
pub const DEFAULT_SCENE_NAME: &str = "(bundled default scene)";

/// The viewer's state for the bundled scene, as a session opening it starts (the tests'
/// starting point).
///
/// # Errors
/// When the bundled scene does not import (a broken build).
pub fn bundled_state() -> Result<ViewerState, phong_gltf::ImportError> {
    let import =
        phong_gltf::import_slice(DEFAULT_SCENE, None, &phong_gltf::ImportOptions::default())?;
    Ok(ViewerState::new(
        import.scene,
        Some(PathBuf::from(DEFAULT_SCENE_NAME)),
    ))
}

/// Loads a glTF or phong scene JSON file with `options` and simplifies its geometry for
/// previews (on the loader thread).
pub(super) fn load(path: &Path, options: &phong_gltf::ImportOptions) -> LoadResult {
    let import = if path == Path::new(DEFAULT_SCENE_NAME) {
        phong_gltf::import_slice(DEFAULT_SCENE, None, options)
            .map_err(|e| format!("the bundled scene does not load: {e}"))?
    } else {
        phong_gltf::open_scene(path, options)
            .map_err(|e| format!("cannot load {}: {e}", path.display()))?
    };
    let lod = preview_lod(&import.scene);
    Ok((import.scene, lod, import.report))
}

impl App {
    pub(super) fn open(&mut self, path: PathBuf) {
        let (sender, receiver) = channel();
        let name = path.display().to_string();
        let thread_path = path.clone();
        let options = self.options.import;
        std::thread::spawn(move || {
            let result =
                std::panic::catch_unwind(|| load(&thread_path, &options)).unwrap_or_else(|_| {
                    Err(format!(
                        "loading {} failed unexpectedly",
                        thread_path.display()
                    ))
                });
            let _ = sender.send(result);
        });
        self.ui_state.open_path = name.clone();
        self.loader = Some((name, receiver));
    }

    /// Takes a finished load: a new scene replaces the current one; a failure keeps it
    /// and says why.
    pub(super) fn poll_loader(&mut self) {
        let Some((name, receiver)) = &self.loader else {
            return;
        };
        let Ok(result) = receiver.try_recv() else {
            return;
        };
        let path = PathBuf::from(name);
        self.loader = None;
        self.loaded_once = true;
        match result {
            Ok((scene, lod, report)) => {
                self.preview_lod = lod;
                self.first_full_pending = true;
                let mut state = ViewerState::new(scene, Some(path.clone()));
                for file in &report.files_read {
                    if !state.files_read.contains(file) {
                        state.files_read.push(file.clone());
                    }
                }
                state
                    .messages
                    .extend(report.warnings.into_iter().map(|w| format!("warning: {w}")));
                state
                    .messages
                    .push(format!("exposure {}", report.exposure.describe()));
                state.messages.push(format!("opened {}", path.display()));
                state.notices = std::mem::take(&mut self.state.notices);
                self.state = state;
                self.messages_echoed = 0;
                let scene_path = (path != Path::new(DEFAULT_SCENE_NAME)).then_some(path.as_path());
                self.autosave_file =
                    crate::autosave::folder().map(|f| crate::autosave::file_in(&f, scene_path));
                self.autosaved = None;
                self.ui_state.restore_offer = self
                    .autosave_file
                    .clone()
                    .filter(|f| f.exists() && self.options.frames.is_none());
                if path != Path::new(DEFAULT_SCENE_NAME) {
                    let absolute = std::path::absolute(&path).unwrap_or_else(|_| path.clone());
                    let mut settings = self.settings();
                    settings.remember(&absolute);
                    self.ui_state.recent = settings.recent;
                    self.save_settings();
                }
                self.ui_state.save_path = crate::dialogs::default_save_path(
                    Some(&path),
                    path == Path::new(DEFAULT_SCENE_NAME),
                )
                .display()
                .to_string();
                self.ui_state.saved_to = None;
                if let Some(gpu) = &mut self.gpu {
                    gpu.gpu_scene = None;
                    gpu.render_scene = None;
                    gpu.drawn = None;
                }
            }
            Err(e) => self.state.report_error(e),
        }
    }

    /// Writes the edited scene to `path` (as glTF or phong JSON), replacing an existing
    /// file only with `force` (never a file the scene reads).
    pub(super) fn save(&mut self, path: &Path, gltf: bool, force: bool) {
        let output = if gltf {
            path.with_extension("gltf")
        } else {
            path.to_path_buf()
        };
        let scene = self.state.edited_scene();
        match phong_convert::convert(&scene, &self.state.files_read, &output, force) {
            Ok(files) => {
                self.ui_state.saved_to = Some((output.clone(), gltf));
                self.state.mark_saved();
                self.forget_autosave();
                self.state.messages.push(format!(
                    "saved {}",
                    files
                        .iter()
                        .map(|p| p.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
            Err(e) => self.state.report_error(format!("not saved: {e}")),
        }
    }

    /// Shows the native file dialog (the desktop's, through the XDG portal on Linux) on
    /// its own thread; its answer is taken by [`Self::poll_file_dialog`].
    pub(super) fn pick_file(&mut self) {
        if self.file_dialog.is_some() {
            return;
        }
        #[cfg(all(unix, not(target_os = "macos")))]
        if std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_none() {
            self.state.messages.push(
                "no file dialog: there is no desktop session (D-Bus); type the path in File > Open"
                    .to_owned(),
            );
            return;
        }
        let folder = self
            .state
            .path
            .as_deref()
            .and_then(Path::parent)
            .map(Path::to_path_buf);
        let (sender, receiver) = channel();
        std::thread::spawn(move || {
            let mut dialog = rfd::FileDialog::new()
                .set_title("Open a scene")
                .add_filter("glTF and phong scenes", &["gltf", "glb", "json"])
                .add_filter("all files", &["*"]);
            if let Some(folder) = folder {
                dialog = dialog.set_directory(folder);
            }
            let _ = sender.send(dialog.pick_file());
        });
        self.file_dialog = Some(receiver);
    }

    /// Takes the file dialog's answer: a picked file opens (asking first if that drops
    /// unsaved edits); a cancelled dialog changes nothing.
    pub(super) fn poll_file_dialog(&mut self) {
        let Some(receiver) = &self.file_dialog else {
            return;
        };
        let answer = match receiver.try_recv() {
            Ok(answer) => answer,
            Err(std::sync::mpsc::TryRecvError::Empty) => return,
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                self.state
                    .messages
                    .push("the file dialog failed; type the path in File > Open".to_owned());
                None
            }
        };
        self.file_dialog = None;
        if let Some(path) = answer {
            self.open_asking(path);
        }
    }

    /// Opens `path`, first asking when that would drop unsaved edits.
    pub(super) fn open_asking(&mut self, path: PathBuf) {
        if self.state.dirty && self.options.frames.is_none() {
            self.ui_state.confirm_open = Some(path);
        } else {
            self.open(path);
        }
    }
}

/// Encodes `image` as PNG and writes it atomically; never over a file of `reads`.
pub(super) fn write_png(
    image: &image::RgbaImage,
    path: &Path,
    reads: &[PathBuf],
    force: bool,
) -> Result<(), String> {
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|e| e.to_string())?;
    let file = phong_convert::OutputFile::bytes(path.to_path_buf(), bytes);
    phong_convert::write_all(&[file], reads, force).map_err(|e| e.to_string())
}
