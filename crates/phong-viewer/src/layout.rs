//! The window's UI: menu bar, side panel with the editors, status bar, and the 3D view
//! in the middle with its camera controls. Requests that need the application (open,
//! save, snapshot) come back as [`Action`]s.

use std::path::PathBuf;

use glam::Vec3;
use phong_render::Orbit;

use crate::state::{ViewCamera, ViewerState};

/// What the UI asks the application to do.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Load this file (off the UI thread).
    Open(PathBuf),
    /// Write the edited scene as phong scene JSON.
    SaveJson(PathBuf),
    /// Write the edited scene as glTF (GL values kept in extras).
    ExportGltf(PathBuf),
    /// Save a PNG of the current view at its size.
    Snapshot,
    /// Save a PNG of the current view at this size (pixels).
    SnapshotAt(u32, u32),
    /// Quit even with unsaved edits.
    QuitDiscarding,
    /// Open this file, dropping the unsaved edits.
    OpenDiscarding(PathBuf),
    /// Take the autosaved edits of an earlier session.
    RestoreAutosave,
    /// Delete the autosaved edits of an earlier session.
    DiscardAutosave,
    /// Show the native file dialog to pick a scene to open.
    PickFile,
}

/// UI-only state: text fields and dialogs.
#[derive(Clone, Debug, Default)]
pub struct UiState {
    /// The path typed into the open field.
    pub open_path: String,
    /// The path typed into the save field.
    pub save_path: String,
    /// Files opened before, newest first.
    pub recent: Vec<PathBuf>,
    /// The "unsaved edits" question is showing.
    pub confirm_quit: bool,
    /// The "unsaved edits: open this file anyway?" question is showing.
    pub confirm_open: Option<PathBuf>,
    /// An earlier session's autosave of this scene is offered (its file).
    pub restore_offer: Option<PathBuf>,
    /// Replace existing files when saving (asked for explicitly).
    pub overwrite: bool,
    /// The size of "Snapshot at this size".
    pub snapshot_size: (u32, u32),
    /// Hide the lights drawn over the view (and their handles).
    pub hide_lights: bool,
    /// The native file dialog is showing (set by the application each frame).
    pub picking_file: bool,
}

/// What the application tells the UI about the frame.
#[derive(Clone, Default)]
pub struct FrameInfo {
    /// Paints the rendered 3D view, if any, into the rectangle it is given (the
    /// callback's own rectangle is replaced).
    pub view: Option<egui::PaintCallback>,
    /// Milliseconds the last frame took.
    pub frame_ms: f32,
    /// The adapter, for the status bar.
    pub adapter: String,
    /// A file being loaded.
    pub loading: Option<String>,
}

/// Draws the whole UI; returns the actions requested and the 3D view's rectangle (in
/// points), into which the application renders next frame.
pub fn ui(
    root: &mut egui::Ui,
    state: &mut ViewerState,
    ui_state: &mut UiState,
    info: &FrameInfo,
) -> (Vec<Action>, egui::Rect) {
    let ctx = root.ctx().clone();
    let mut actions = Vec::new();
    if !ctx.input(|i| i.pointer.any_down()) {
        state.end_gesture();
    }
    shortcuts(&ctx, state, &mut actions);
    let panel_frame = unfilled_panel_frame(&ctx);
    egui::Panel::top("menu")
        .frame(panel_frame)
        .show(root, |ui| {
            egui::MenuBar::new().ui(ui, |ui| {
                ui.menu_button("File", |ui| {
                    if ui
                        .add_enabled(
                            !ui_state.picking_file,
                            egui::Button::new("Open... (Ctrl+O)"),
                        )
                        .clicked()
                    {
                        actions.push(Action::PickFile);
                    }
                    ui.horizontal(|ui| {
                        let label = ui.label("open");
                        ui.text_edit_singleline(&mut ui_state.open_path)
                            .labelled_by(label.id);
                        if ui.button("Open").clicked() && !ui_state.open_path.is_empty() {
                            actions.push(Action::Open(PathBuf::from(&ui_state.open_path)));
                        }
                    });
                    if !ui_state.recent.is_empty() {
                        ui.label("recent files");
                    }
                    for recent in ui_state.recent.clone() {
                        if ui.button(recent.display().to_string()).clicked() {
                            actions.push(Action::Open(recent));
                        }
                    }
                    ui.separator();
                    ui.horizontal(|ui| {
                        let label = ui.label("save as");
                        ui.text_edit_singleline(&mut ui_state.save_path)
                            .labelled_by(label.id);
                    });
                    ui.checkbox(&mut ui_state.overwrite, "replace an existing file");
                    ui.horizontal(|ui| {
                        if ui.button("Save phong JSON").clicked() && !ui_state.save_path.is_empty()
                        {
                            actions.push(Action::SaveJson(PathBuf::from(&ui_state.save_path)));
                        }
                        if ui.button("Export glTF").clicked() && !ui_state.save_path.is_empty() {
                            actions.push(Action::ExportGltf(PathBuf::from(&ui_state.save_path)));
                        }
                    });
                    ui.separator();
                    if ui.button("Snapshot of the view (F12)").clicked() {
                        actions.push(Action::Snapshot);
                    }
                    ui.horizontal(|ui| {
                        let (w, h) = &mut ui_state.snapshot_size;
                        if *w == 0 {
                            (*w, *h) = (1920, 1080);
                        }
                        ui.add(egui::DragValue::new(w).range(1..=8192).prefix("width "));
                        ui.add(egui::DragValue::new(h).range(1..=8192).prefix("height "));
                        if ui.button("Snapshot at this size").clicked() {
                            actions.push(Action::SnapshotAt(*w, *h));
                        }
                    });
                });
                ui.menu_button("Edit", |ui| {
                    if ui
                        .add_enabled(state.can_undo(), egui::Button::new("Undo (Ctrl+Z)"))
                        .clicked()
                    {
                        state.undo();
                    }
                    if ui
                        .add_enabled(state.can_redo(), egui::Button::new("Redo (Ctrl+Y)"))
                        .clicked()
                    {
                        state.redo();
                    }
                });
                ui.menu_button("View", |ui| {
                    if ui.button("Frame all (F)").clicked() {
                        frame_all(state);
                    }
                    let mut show_lights = !ui_state.hide_lights;
                    if ui
                        .checkbox(&mut show_lights, "lights in the view")
                        .changed()
                    {
                        ui_state.hide_lights = !show_lights;
                    }
                    ui.label("cameras");
                    if ui.button("orbit camera").clicked() {
                        frame_all(state);
                    }
                    for (i, camera) in state.scene.cameras.iter().enumerate() {
                        let name = camera.name.clone().unwrap_or_else(|| format!("camera {i}"));
                        if ui.button(format!("{i}: {name}")).clicked() {
                            state.camera = ViewCamera::Scene(i);
                        }
                    }
                });
            });
        });
    egui::Panel::bottom("status")
        .frame(panel_frame)
        .show(root, |ui| {
            ui.horizontal(|ui| {
                ui.label(format!("{:.1} ms/frame", info.frame_ms));
                ui.separator();
                ui.label(&info.adapter);
                ui.separator();
                let name = state
                    .path
                    .as_ref()
                    .map_or_else(|| "(no file)".to_owned(), |p| p.display().to_string());
                ui.label(if state.dirty {
                    format!("{name} (edited)")
                } else {
                    name
                });
                if let Some(loading) = &info.loading {
                    ui.separator();
                    ui.spinner();
                    ui.label(format!("loading {loading}"));
                }
                if let Some(message) = state.messages.last() {
                    ui.separator();
                    ui.label(message);
                }
            });
        });
    egui::Panel::left("editors")
        .frame(panel_frame)
        .default_size(380.0)
        .resizable(true)
        .show(root, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                egui::CollapsingHeader::new("Lights")
                    .default_open(true)
                    .show(ui, |ui| crate::panels::lights_panel(ui, state));
                egui::CollapsingHeader::new("Light model")
                    .default_open(true)
                    .show(ui, |ui| crate::panels::light_model_panel(ui, state));
                egui::CollapsingHeader::new("Shadow plane")
                    .default_open(true)
                    .show(ui, |ui| crate::panels::shadow_panel(ui, state));
                egui::CollapsingHeader::new("Materials")
                    .default_open(false)
                    .show(ui, |ui| crate::panels::materials_panel(ui, state));
                let warnings = state
                    .messages
                    .iter()
                    .filter(|m| m.starts_with("warning:"))
                    .count();
                egui::CollapsingHeader::new(format!("Messages ({warnings} warnings)"))
                    .id_salt("messages")
                    .default_open(false)
                    .show(ui, |ui| crate::panels::messages_panel(ui, state));
            });
        });
    if ui_state.confirm_quit {
        egui::Window::new("Unsaved edits")
            .collapsible(false)
            .resizable(false)
            .show(&ctx, |ui| {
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
            .show(&ctx, |ui| {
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
            .show(&ctx, |ui| {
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
    let rect = egui::CentralPanel::default()
        .frame(egui::Frame::NONE)
        .show(root, |ui| {
            let rect = ui.available_rect_before_wrap();
            let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
            if let Some(view) = &info.view {
                ui.painter().add(egui::PaintCallback {
                    rect,
                    callback: view.callback.clone(),
                });
            }
            camera_controls(ui, &response, state);
            if !ui_state.hide_lights {
                crate::overlay::light_overlay(ui, rect, state);
            }
            rect
        })
        .inner;
    (actions, rect)
}

/// The panels' frame without its fill: the window is cleared to the panel colour
/// ([`background_colour`]) before egui paints, so filling the panels again would only
/// shade their pixels twice (on lavapipe that is a few milliseconds per frame).
fn unfilled_panel_frame(ctx: &egui::Context) -> egui::Frame {
    egui::Frame::side_top_panel(&ctx.global_style()).fill(egui::Color32::TRANSPARENT)
}

/// The colour the window is cleared to: the panels' fill, which the panels themselves
/// do not paint (see `unfilled_panel_frame`).
pub fn background_colour(ctx: &egui::Context) -> egui::Color32 {
    ctx.global_style().visuals.panel_fill
}

/// Back to the orbit camera framing the scene.
pub fn frame_all(state: &mut ViewerState) {
    state.camera = ViewCamera::Orbit {
        orbit: Orbit::default(),
        pan: Vec3::ZERO,
    };
}

fn shortcuts(ctx: &egui::Context, state: &mut ViewerState, actions: &mut Vec<Action>) {
    let typing = ctx.egui_wants_keyboard_input();
    ctx.input_mut(|i| {
        if i.consume_key(egui::Modifiers::COMMAND, egui::Key::Z) {
            state.undo();
        }
        if i.consume_key(egui::Modifiers::COMMAND, egui::Key::Y) {
            state.redo();
        }
        if i.consume_key(egui::Modifiers::COMMAND, egui::Key::O) {
            actions.push(Action::PickFile);
        }
        if i.consume_key(egui::Modifiers::NONE, egui::Key::F12) {
            actions.push(Action::Snapshot);
        }
        if !typing && i.consume_key(egui::Modifiers::NONE, egui::Key::F) {
            frame_all(state);
        }
    });
}

/// Orbit with the primary button (or the arrow keys), pan with the secondary or middle
/// button, zoom with the wheel (or + and -).
fn camera_controls(ui: &egui::Ui, response: &egui::Response, state: &mut ViewerState) {
    let ViewCamera::Orbit { orbit, pan } = &mut state.camera else {
        if response.dragged() {
            // Dragging a glTF camera's view switches to the orbit camera.
            frame_all(state);
        }
        return;
    };
    let radius = phong_render::camera::bounding_radius(&state.scene.bounds);
    if response.dragged_by(egui::PointerButton::Primary) {
        let d = response.drag_delta();
        orbit.yaw_deg -= d.x * 0.4;
        orbit.pitch_deg = (orbit.pitch_deg + d.y * 0.4).clamp(-89.0, 89.0);
    }
    if response.dragged_by(egui::PointerButton::Secondary)
        || response.dragged_by(egui::PointerButton::Middle)
    {
        let d = response.drag_delta();
        let yaw = orbit.yaw_deg.to_radians();
        let right = Vec3::new(yaw.cos(), 0.0, -yaw.sin());
        let scale = radius * orbit.distance * 0.004;
        *pan += -right * d.x * scale + Vec3::Y * d.y * scale;
    }
    let (scroll, keys) = ui.ctx().input(|i| {
        (
            if response.hovered() {
                i.smooth_scroll_delta.y
            } else {
                0.0
            },
            (
                i.key_down(egui::Key::ArrowLeft),
                i.key_down(egui::Key::ArrowRight),
                i.key_down(egui::Key::ArrowUp),
                i.key_down(egui::Key::ArrowDown),
                i.key_down(egui::Key::Plus) || i.key_down(egui::Key::Equals),
                i.key_down(egui::Key::Minus),
            ),
        )
    });
    if !ui.ctx().egui_wants_keyboard_input() {
        let (left, right, up, down, zoom_in, zoom_out) = keys;
        orbit.yaw_deg += if left { 2.0 } else { 0.0 } - if right { 2.0 } else { 0.0 };
        orbit.pitch_deg = (orbit.pitch_deg + if up { 2.0 } else { 0.0 }
            - if down { 2.0 } else { 0.0 })
        .clamp(-89.0, 89.0);
        if zoom_in {
            orbit.distance *= 0.97;
        }
        if zoom_out {
            orbit.distance /= 0.97;
        }
    }
    if scroll != 0.0 {
        orbit.distance *= (-scroll * 0.002).exp();
    }
    orbit.distance = orbit.distance.clamp(0.01, 100.0);
}
