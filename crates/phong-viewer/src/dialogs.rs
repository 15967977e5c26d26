//! The viewer's dialog windows: Open, Save as and Export image (a path or size field,
//! Enter to accept, Esc to close), and the questions about unsaved edits. Each is an
//! egui window, so clicks inside it stay inside it (a menu closes on any click).

use std::path::{Path, PathBuf};

use crate::layout::{Action, UiState};

/// A dialog window the File menu or a shortcut opened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dialog {
    /// Open a scene: path, recent files, the desktop's file dialog.
    Open,
    /// Save the edited scene as phong JSON or glTF.
    SaveAs,
    /// Export a PNG of the view at a chosen size.
    ExportImage,
}

impl UiState {
    /// Shows `dialog`, its text field focused.
    pub fn show_dialog(&mut self, dialog: Dialog) {
        self.dialog = Some(dialog);
        self.focus_dialog_field = true;
    }
}

/// The save path offered for a scene opened from `path`: beside it, named after it
/// (`scene.phong.json` for the bundled scene, which has no folder of its own).
#[must_use]
pub fn default_save_path(path: Option<&Path>, bundled: bool) -> PathBuf {
    match path {
        Some(p) if !bundled => {
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned());
            // `scene.phong.json` saves as itself; `model.gltf` as `model.phong.json`.
            let stem = name
                .as_deref()
                .map(|n| n.strip_suffix(".phong.json").unwrap_or(n))
                .map(|n| Path::new(n).with_extension("").display().to_string())
                .unwrap_or_else(|| "scene".to_owned());
            p.with_file_name(format!("{stem}.phong.json"))
        }
        _ => PathBuf::from("scene.phong.json"),
    }
}

/// Draws the dialog that is showing, if any; what it asks for goes to `actions`.
pub fn dialog_windows(ctx: &egui::Context, ui_state: &mut UiState, actions: &mut Vec<Action>) {
    let Some(dialog) = ui_state.dialog else {
        return;
    };
    let mut keep_open = true;
    let title = match dialog {
        Dialog::Open => "Open a scene",
        Dialog::SaveAs => "Save the scene as",
        Dialog::ExportImage => "Export an image of the view",
    };
    egui::Window::new(title)
        .id(egui::Id::unique("phong dialog"))
        .collapsible(false)
        .resizable(false)
        .anchor(egui::Align2::CENTER_TOP, [0.0, 80.0])
        .open(&mut keep_open)
        .show(ctx, |ui| {
            let done = match dialog {
                Dialog::Open => open_contents(ui, ui_state, actions),
                Dialog::SaveAs => save_contents(ui, ui_state, actions),
                Dialog::ExportImage => export_contents(ui, ui_state, actions),
            };
            if done {
                ui_state.dialog = None;
            }
        });
    if !keep_open || ctx.input(|i| i.key_pressed(egui::Key::Escape)) {
        ui_state.dialog = None;
    }
}

/// A single-line path field, focused when the dialog has just opened; returns whether
/// Enter was pressed in it.
fn path_field(ui: &mut egui::Ui, ui_state: &mut UiState, label: &str, save: bool) -> bool {
    let label = ui.label(label);
    let text = if save {
        &mut ui_state.save_path
    } else {
        &mut ui_state.open_path
    };
    let chars = text.chars().count();
    let mut output = egui::TextEdit::singleline(text)
        .desired_width(460.0)
        .show(ui);
    let field = output.response.response.clone().labelled_by(label.id);
    if std::mem::take(&mut ui_state.focus_dialog_field) {
        // Focused with its text selected: typing replaces it, the arrows keep it.
        field.request_focus();
        let all = egui::text::CCursorRange::two(
            egui::epaint::text::cursor::CCursor::new(0),
            egui::epaint::text::cursor::CCursor::new(chars),
        );
        output.state.cursor.set_char_range(Some(all));
        output.state.store(ui.ctx(), field.id);
    }
    field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter))
}

fn open_contents(ui: &mut egui::Ui, ui_state: &mut UiState, actions: &mut Vec<Action>) -> bool {
    let enter = path_field(
        ui,
        ui_state,
        "path of a .gltf, .glb or .phong.json file",
        false,
    );
    let mut done = false;
    ui.horizontal(|ui| {
        let ready = !ui_state.open_path.trim().is_empty();
        if (ui.add_enabled(ready, egui::Button::new("Open")).clicked() || enter) && ready {
            actions.push(Action::Open(PathBuf::from(ui_state.open_path.trim())));
            done = true;
        }
        if ui
            .add_enabled(!ui_state.picking_file, egui::Button::new("Browse..."))
            .on_hover_text("the desktop's file dialog")
            .clicked()
        {
            actions.push(Action::PickFile);
        }
        if ui.button("Cancel").clicked() {
            done = true;
        }
    });
    if !ui_state.recent.is_empty() {
        ui.separator();
        ui.label("recent files");
        for recent in &ui_state.recent {
            if ui.button(recent.display().to_string()).clicked() {
                actions.push(Action::Open(recent.clone()));
                done = true;
            }
        }
    }
    done
}

fn save_contents(ui: &mut egui::Ui, ui_state: &mut UiState, actions: &mut Vec<Action>) -> bool {
    let enter = path_field(
        ui,
        ui_state,
        "path: .phong.json (phong's scene) or .gltf (glTF, GL values in extras)",
        true,
    );
    ui.checkbox(&mut ui_state.overwrite, "replace an existing file");
    let path = PathBuf::from(ui_state.save_path.trim());
    let ready = !ui_state.save_path.trim().is_empty();
    let gltf = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"));
    let mut done = false;
    ui.horizontal(|ui| {
        let save_json = ui
            .add_enabled(ready, egui::Button::new("Save phong JSON"))
            .clicked();
        let export = ui
            .add_enabled(ready, egui::Button::new("Export glTF"))
            .clicked();
        if ready && (save_json || (enter && !gltf)) {
            actions.push(Action::SaveJson(path.clone()));
            done = true;
        } else if ready && (export || (enter && gltf)) {
            actions.push(Action::ExportGltf(path.clone()));
            done = true;
        }
        if ui.button("Cancel").clicked() {
            done = true;
        }
    });
    done
}

fn export_contents(ui: &mut egui::Ui, ui_state: &mut UiState, actions: &mut Vec<Action>) -> bool {
    let (w, h) = &mut ui_state.snapshot_size;
    if *w == 0 || *h == 0 {
        (*w, *h) = (1920, 1080);
    }
    ui.label("a PNG named phong-snapshot-NNN.png in the working folder");
    ui.horizontal(|ui| {
        ui.add(egui::DragValue::new(w).range(1..=8192).prefix("width "));
        ui.add(egui::DragValue::new(h).range(1..=8192).prefix("height "));
        ui.label("pixels");
    });
    let enter = ui.input(|i| i.key_pressed(egui::Key::Enter));
    let mut done = false;
    ui.horizontal(|ui| {
        if ui.button("Export at this size").clicked() || enter {
            actions.push(Action::SnapshotAt(*w, *h));
            done = true;
        }
        if ui.button("At the view's size (F12)").clicked() {
            actions.push(Action::Snapshot);
            done = true;
        }
        if ui.button("Cancel").clicked() {
            done = true;
        }
    });
    done
}

/// The questions about unsaved edits and an earlier session's autosave.
pub fn questions(ctx: &egui::Context, ui_state: &mut UiState, actions: &mut Vec<Action>) {
    if ui_state.confirm_quit {
        egui::Window::new("Unsaved edits")
            .collapsible(false)
            .resizable(false)
            .show(ctx, |ui| {
                ui.label("The scene has edits that are not saved.");
                ui.horizontal(|ui| {
                    if ui.button("Quit without saving").clicked() {
                        actions.push(Action::QuitDiscarding);
                    }
                    if ui.button("Keep editing").clicked() {
                        ui_state.confirm_quit = false;
                    }
                });
            });
    }
    if let Some(path) = ui_state.confirm_open.clone() {
        egui::Window::new("Unsaved edits ")
            .collapsible(false)
            .resizable(false)
            .show(ctx, |ui| {
                ui.label(format!(
                    "The scene has edits that are not saved. Open {} anyway?",
                    path.display()
                ));
                ui.horizontal(|ui| {
                    if ui.button("Open without saving").clicked() {
                        ui_state.confirm_open = None;
                        actions.push(Action::OpenDiscarding(path.clone()));
                    }
                    if ui.button("Keep editing").clicked() {
                        ui_state.confirm_open = None;
                    }
                });
            });
    }
    if let Some(file) = ui_state.restore_offer.clone() {
        egui::Window::new("Autosaved edits")
            .collapsible(false)
            .resizable(false)
            .show(ctx, |ui| {
                ui.label(format!(
                    "Edits of this scene from an earlier session were not saved; phong kept \
                     them in {}.",
                    file.display()
                ));
                ui.horizontal(|ui| {
                    if ui.button("Restore them").clicked() {
                        ui_state.restore_offer = None;
                        actions.push(Action::RestoreAutosave);
                    }
                    if ui.button("Discard them").clicked() {
                        ui_state.restore_offer = None;
                        actions.push(Action::DiscardAutosave);
                    }
                });
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_save_path_is_beside_the_opened_file() {
        assert_eq!(
            default_save_path(Some(Path::new("/m/helmet/FlightHelmet.gltf")), false),
            PathBuf::from("/m/helmet/FlightHelmet.phong.json")
        );
        assert_eq!(
            default_save_path(Some(Path::new("rel/scene.phong.json")), false),
            PathBuf::from("rel/scene.phong.json")
        );
        assert_eq!(
            default_save_path(Some(Path::new("(bundled default scene)")), true),
            PathBuf::from("scene.phong.json")
        );
    }
}
