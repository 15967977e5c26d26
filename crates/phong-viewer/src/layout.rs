//! The window's UI: menu bar, side panel with the editors, status bar, and the 3D view
//! in the middle with its camera controls. Requests that need the application (open,
//! save, snapshot) come back as [`Action`]s.

use std::path::PathBuf;

use glam::Vec3;
use phong_render::{AntiAliasing, Orbit};

use crate::dialogs::{Dialog, dialog_windows, questions};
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
    /// Save again where this session last saved (phong's own file: replaced).
    SaveAgain {
        /// The file.
        path: PathBuf,
        /// Written as glTF rather than phong JSON.
        gltf: bool,
    },
    /// Quit, asking first about unsaved edits.
    Quit,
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
    /// Draw the grid on the shadow plane and the world axes.
    pub show_grid: bool,
    /// The anti-aliasing of the view at rest (`--aa`; the View menu changes it).
    pub antialiasing: AntiAliasing,
    /// The native file dialog is showing (set by the application each frame).
    pub picking_file: bool,
    /// The dialog window showing, if any.
    pub dialog: Option<Dialog>,
    /// The dialog's text field takes the keyboard on its first frame.
    pub focus_dialog_field: bool,
    /// The keyboard and mouse help shows.
    pub show_help: bool,
    /// Where this session last saved (and whether as glTF): what Ctrl+S saves to.
    pub saved_to: Option<(PathBuf, bool)>,
}

/// What the application tells the UI about the frame.
#[derive(Clone, Default)]
pub struct FrameInfo {
    /// Paints the rendered 3D view, if any, into the rectangle it is given (the
    /// callback's own rectangle is replaced).
    pub view: Option<egui::PaintCallback>,
    /// Mean milliseconds of the latest frames (see [`crate::frame_stats::RECENT_FRAMES`]).
    pub mean_frame_ms: Option<f32>,
    /// Previews' resolution as a fraction of the view's.
    pub preview_scale: f32,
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
    shortcuts(&ctx, state, ui_state, &mut actions);
    let panel_frame = unfilled_panel_frame(&ctx);
    egui::Panel::top("menu")
        .frame(panel_frame)
        .show(root, |ui| {
            egui::MenuBar::new().ui(ui, |ui| {
                ui.menu_button("File", |ui| file_menu(ui, ui_state, &mut actions));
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
                    if let Some(i) = state.selected_light
                        && ui.button("Remove the selected light (Delete)").clicked()
                    {
                        state.remove_light(i);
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
                    ui.checkbox(&mut ui_state.show_grid, "grid and axes");
                    ui.label("anti-aliasing (the view at rest)");
                    for (choice, text) in [
                        (
                            AntiAliasing::Auto,
                            "auto: FXAA on a CPU adapter, 4x MSAA on a GPU",
                        ),
                        (AntiAliasing::Msaa4, "4x MSAA"),
                        (AntiAliasing::Fxaa, "FXAA"),
                        (AntiAliasing::None, "none"),
                    ] {
                        ui.radio_value(&mut ui_state.antialiasing, choice, text);
                    }
                    ui.label("cameras");
                    let orbiting = matches!(state.camera, ViewCamera::Orbit { .. });
                    if ui.radio(orbiting, "orbit camera").clicked() {
                        frame_all(state);
                    }
                    for (i, camera) in state.scene.cameras.iter().enumerate() {
                        let name = camera.name.clone().unwrap_or_else(|| format!("camera {i}"));
                        let active = state.camera == ViewCamera::Scene(i);
                        let text = if camera.placed {
                            format!("{i}: {name}")
                        } else {
                            format!("{i}: {name} (no node places it: at the origin)")
                        };
                        if ui.radio(active, text).clicked() {
                            state.camera = ViewCamera::Scene(i);
                        }
                    }
                });
                ui.menu_button("Help", |ui| {
                    if ui.button("Keyboard and mouse (F1)").clicked() {
                        ui_state.show_help = true;
                    }
                    ui.hyperlink_to(
                        "The lighting model",
                        "https://www.khronos.org/opengl/wiki/Fixed_Function_Pipeline",
                    )
                    .on_hover_text("phong's own account: docs/lighting-model.md in its sources");
                    ui.label(format!("phong {}", env!("CARGO_PKG_VERSION")));
                });
            });
        });
    egui::Panel::bottom("status")
        .frame(panel_frame)
        .show(root, |ui| status_bar(ui, state, info));
    if !state.scene.animations.is_empty() {
        let dt_s = ctx.input(|i| i.stable_dt);
        state.playback.advance(dt_s, &state.scene);
        if state.playback.playing {
            ctx.request_repaint();
        }
        egui::Panel::bottom("timeline")
            .frame(panel_frame)
            .show(root, |ui| crate::panels::timeline(ui, state));
    }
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
                let count = |prefix: &str| {
                    state
                        .messages
                        .iter()
                        .filter(|m| m.starts_with(prefix))
                        .count()
                };
                let (warnings, errors) = (count("warning:"), count("error:"));
                let header = if errors > 0 {
                    format!(
                        "Messages ({}, {})",
                        plural(warnings, "warning"),
                        plural(errors, "error")
                    )
                } else {
                    format!("Messages ({})", plural(warnings, "warning"))
                };
                egui::CollapsingHeader::new(header)
                    .id_salt("messages")
                    .default_open(false)
                    .show(ui, |ui| crate::panels::messages_panel(ui, state));
            });
        });
    questions(&ctx, ui_state, &mut actions);
    dialog_windows(&ctx, ui_state, &mut actions);
    crate::help::help_window(&ctx, &mut ui_state.show_help);
    crate::notices::notices_window(&ctx, state);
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
            if ui_state.show_grid {
                crate::overlay::grid_overlay(ui, rect, state);
            }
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

/// The keyboard shortcuts ([`crate::help::SHORTCUTS`]); none while a text field or
/// other widget has the keyboard.
fn shortcuts(
    ctx: &egui::Context,
    state: &mut ViewerState,
    ui_state: &mut UiState,
    actions: &mut Vec<Action>,
) {
    if ctx.egui_wants_keyboard_input() {
        return;
    }
    use egui::{Key, Modifiers};
    let ctrl_shift = Modifiers::COMMAND | Modifiers::SHIFT;
    ctx.input_mut(|i| {
        // With Shift first: Ctrl+Z also matches Ctrl+Shift+Z.
        if i.consume_key(ctrl_shift, Key::Z) || i.consume_key(Modifiers::COMMAND, Key::Y) {
            state.redo();
        }
        if i.consume_key(Modifiers::COMMAND, Key::Z) {
            state.undo();
        }
        if i.consume_key(ctrl_shift, Key::S) {
            ui_state.show_dialog(Dialog::SaveAs);
        }
        if i.consume_key(Modifiers::COMMAND, Key::S) {
            save(ui_state, actions);
        }
        if i.consume_key(Modifiers::COMMAND, Key::O) {
            ui_state.show_dialog(Dialog::Open);
        }
        if i.consume_key(Modifiers::COMMAND, Key::Q) {
            actions.push(Action::Quit);
        }
        if i.consume_key(Modifiers::NONE, Key::F12) {
            actions.push(Action::Snapshot);
        }
        if i.consume_key(Modifiers::NONE, Key::F1) {
            ui_state.show_help = !ui_state.show_help;
        }
        if i.consume_key(Modifiers::NONE, Key::Delete)
            && let Some(light) = state.selected_light
        {
            state.remove_light(light);
        }
        if i.consume_key(Modifiers::NONE, Key::F) {
            frame_all(state);
        }
        if i.consume_key(Modifiers::NONE, Key::Space) && !state.scene.animations.is_empty() {
            state.playback.toggle(&state.scene);
        }
    });
}

/// The File menu: its items open dialog windows (a menu closes on any click, so fields
/// live in the windows).
fn file_menu(ui: &mut egui::Ui, ui_state: &mut UiState, actions: &mut Vec<Action>) {
    if ui.button("Open... (Ctrl+O)").clicked() {
        ui_state.show_dialog(Dialog::Open);
    }
    ui.menu_button("Open recent", |ui| {
        if ui_state.recent.is_empty() {
            ui.label("no files yet");
        }
        for recent in &ui_state.recent {
            if ui.button(recent.display().to_string()).clicked() {
                actions.push(Action::Open(recent.clone()));
            }
        }
    });
    ui.separator();
    let save_label = match &ui_state.saved_to {
        Some((path, _)) => format!("Save to {} (Ctrl+S)", file_name(path)),
        None => "Save (Ctrl+S)".to_owned(),
    };
    if ui.button(save_label).clicked() {
        save(ui_state, actions);
    }
    if ui.button("Save as... (Ctrl+Shift+S)").clicked() {
        ui_state.show_dialog(Dialog::SaveAs);
    }
    ui.separator();
    if ui.button("Export image...").clicked() {
        ui_state.show_dialog(Dialog::ExportImage);
    }
    if ui.button("Snapshot of the view (F12)").clicked() {
        actions.push(Action::Snapshot);
    }
    ui.separator();
    if ui.button("Quit (Ctrl+Q)").clicked() {
        actions.push(Action::Quit);
    }
}

/// Save (Ctrl+S): again where this session last saved, else ask where (Save as).
fn save(ui_state: &mut UiState, actions: &mut Vec<Action>) {
    match ui_state.saved_to.clone() {
        Some((path, gltf)) => actions.push(Action::SaveAgain { path, gltf }),
        None => ui_state.show_dialog(Dialog::SaveAs),
    }
}

/// A path's file name, for labels (the whole path where it has none).
fn file_name(path: &std::path::Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// The status bar: the file and its counts, the frame rate, the adapter, the latest
/// message (cut to fit; hover for all of it).
fn status_bar(ui: &mut egui::Ui, state: &ViewerState, info: &FrameInfo) {
    ui.horizontal(|ui| {
        let (name, full) = state.path.as_ref().map_or_else(
            || ("(no file)".to_owned(), String::new()),
            |p| (file_name(p), p.display().to_string()),
        );
        let name = if state.dirty {
            format!("{name} (edited)")
        } else {
            name
        };
        ui.strong(name).on_hover_text(full);
        ui.separator();
        ui.label(format!(
            "{} triangles, {} materials, {} lights",
            thousands(state.scene.drawn_triangles()),
            state.scene.materials.len(),
            state.edits.lights.len()
        ));
        ui.separator();
        let rate = match info.mean_frame_ms {
            Some(ms) => format!("{:.0} fps ({ms:.0} ms)", 1000.0 / ms.max(1e-3)),
            None => "- fps".to_owned(),
        };
        ui.label(format!(
            "{rate}, previews at {:.0}%",
            info.preview_scale * 100.0
        ))
        .on_hover_text(format!(
            "the mean of the latest {} frames; previews (drawn while the view changes) at \
             this fraction of the view's width and height",
            crate::frame_stats::RECENT_FRAMES
        ));
        ui.separator();
        ui.label(&info.adapter);
        if let Some(loading) = &info.loading {
            ui.separator();
            ui.spinner();
            ui.label(format!("loading {loading}"));
        }
        if let Some(message) = state.messages.last() {
            ui.separator();
            ui.add(egui::Label::new(crate::panels::message_text(ui, message)).truncate())
                .on_hover_text(message);
        }
    });
}

/// "1 warning", "2 warnings".
fn plural(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// `n` with thousands separated by commas.
fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// Keyboard orbit speed.
const KEY_ORBIT_DEG_PER_S: f32 = 90.0;
/// Keyboard zoom: the distance grows (or shrinks) by this factor a second.
const KEY_ZOOM_PER_S: f32 = 2.0;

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
        // Rates per second, whatever the frame rate.
        let dt = ui.ctx().input(|i| i.stable_dt).min(0.25);
        let turn = KEY_ORBIT_DEG_PER_S * dt;
        let axis = |plus: bool, minus: bool| f32::from(u8::from(plus)) - f32::from(u8::from(minus));
        orbit.yaw_deg += turn * axis(left, right);
        orbit.pitch_deg = (orbit.pitch_deg + turn * axis(up, down)).clamp(-89.0, 89.0);
        orbit.distance *= KEY_ZOOM_PER_S.powf(dt * axis(zoom_out, zoom_in));
        if left || right || up || down || zoom_in || zoom_out {
            ui.ctx().request_repaint();
        }
    }
    if scroll != 0.0 {
        orbit.distance *= (-scroll * 0.002).exp();
    }
    orbit.distance = orbit.distance.clamp(0.01, 100.0);
}
