//! The whole window driven through egui_kittest (no GPU): the dialog windows (Open, Save
//! as, Export image) with the mouse, Enter and Esc; the error notification; the F1 help;
//! the keyboard shortcuts, with and without a text field holding the keyboard; the
//! questions about unsaved edits; the Messages section and the status bar.

use std::path::PathBuf;

use egui::{Key, Modifiers};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use phong_viewer::ViewerState;
use phong_viewer::dialogs::Dialog;
use phong_viewer::layout::{Action, FrameInfo, UiState};
use phong_viewer::state::ViewCamera;

type World = (ViewerState, UiState, Vec<Action>);

/// The whole UI over the bundled scene with the given UI state.
fn layout_harness(ui_state: UiState) -> Harness<'static, World> {
    let state = phong_viewer::app::bundled_state().expect("the bundled scene loads");
    let mut h = Harness::builder()
        .with_size(egui::vec2(1200.0, 800.0))
        .build_ui_state(
            |ui, (state, ui_state, actions): &mut World| {
                let info = FrameInfo {
                    mean_frame_ms: Some(20.0),
                    preview_scale: 0.5,
                    ..FrameInfo::default()
                };
                let (a, _) = phong_viewer::layout::ui(ui, state, ui_state, &info);
                actions.extend(a);
            },
            (state, ui_state, Vec::new()),
        );
    h.run();
    h
}

fn yaw_deg(state: &ViewerState) -> f32 {
    match state.camera {
        ViewCamera::Orbit { orbit, .. } => orbit.yaw_deg,
        ViewCamera::Scene(_) => f32::NAN,
    }
}

const OPEN_FIELD: &str = "path of a .gltf, .glb or .phong.json file";
const SAVE_FIELD: &str = "path: .phong.json (phong's scene) or .gltf (glTF, GL values in extras)";

#[test]
fn file_open_is_a_window_whose_field_takes_the_mouse_and_typing_fires_no_shortcut() {
    let mut h = layout_harness(UiState::default());
    h.get_by_label("File").click();
    h.run();
    h.get_by_label("Open... (Ctrl+O)").click();
    h.run();
    assert_eq!(h.state().1.dialog, Some(Dialog::Open));
    // A click into the field keeps the window (a menu closed on any click).
    h.get_by_label(OPEN_FIELD).click();
    h.run();
    assert_eq!(h.state().1.dialog, Some(Dialog::Open));
    let yaw = yaw_deg(&h.state().0);
    h.get_by_label(OPEN_FIELD).type_text("models/box.gltf");
    h.run();
    // Keys pressed while the field has the keyboard are not shortcuts: F is not
    // "frame all", Delete removes no light.
    h.state_mut().0.selected_light = Some(0);
    h.state_mut().0.camera = ViewCamera::Orbit {
        orbit: phong_render::Orbit {
            yaw_deg: yaw + 30.0,
            ..phong_render::Orbit::default()
        },
        pan: glam::Vec3::ZERO,
    };
    h.key_press(Key::F);
    h.key_press(Key::Delete);
    h.run();
    assert_eq!(yaw_deg(&h.state().0), yaw + 30.0, "F framed the scene");
    assert_eq!(h.state().0.edits.lights.len(), 3, "Delete removed a light");
    assert_eq!(h.state().1.open_path, "models/box.gltf");
    h.key_press(Key::Enter);
    h.run();
    assert_eq!(
        h.state().2,
        vec![Action::Open(PathBuf::from("models/box.gltf"))]
    );
    assert_eq!(h.state().1.dialog, None);
}

#[test]
fn the_open_window_lists_recent_files_and_offers_the_desktop_dialog() {
    let recent = PathBuf::from("/scenes/earlier.gltf");
    let mut h = layout_harness(UiState {
        recent: vec![recent.clone()],
        ..UiState::default()
    });
    h.key_press_modifiers(Modifiers::COMMAND, Key::O);
    h.run();
    assert_eq!(h.state().1.dialog, Some(Dialog::Open));
    h.get_by_label("Browse...").click();
    h.run();
    assert_eq!(h.state().2, vec![Action::PickFile]);
    h.get_by_label("/scenes/earlier.gltf").click();
    h.run();
    assert_eq!(h.state().2.last(), Some(&Action::Open(recent)));
    assert_eq!(h.state().1.dialog, None);
}

#[test]
fn esc_closes_a_dialog_and_cancel_too() {
    let mut h = layout_harness(UiState::default());
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::S);
    h.run();
    assert_eq!(h.state().1.dialog, Some(Dialog::SaveAs));
    h.key_press(Key::Escape);
    h.run();
    assert_eq!(h.state().1.dialog, None);
    h.state_mut().1.show_dialog(Dialog::ExportImage);
    h.run();
    h.get_by_label("Cancel").click();
    h.run();
    assert_eq!(h.state().1.dialog, None);
    assert!(h.state().2.is_empty());
}

#[test]
fn save_as_takes_the_replace_checkbox_and_saves_in_the_format_asked() {
    let mut h = layout_harness(UiState {
        save_path: "/work/helmet.phong.json".to_owned(),
        ..UiState::default()
    });
    h.get_by_label("File").click();
    h.run();
    h.get_by_label("Save as... (Ctrl+Shift+S)").click();
    h.run();
    h.get_by_label("replace an existing file").click();
    h.run();
    assert!(h.state().1.overwrite, "the checkbox took the click");
    assert_eq!(h.state().1.dialog, Some(Dialog::SaveAs));
    h.get_by_label("Export glTF").click();
    h.run();
    assert_eq!(
        h.state().2,
        vec![Action::ExportGltf(PathBuf::from("/work/helmet.phong.json"))]
    );
    // The dialog opens with its field focused and its text selected: typing replaces
    // it, and Enter saves by the extension typed (.gltf exports glTF).
    h.state_mut().1.show_dialog(Dialog::SaveAs);
    h.run();
    h.run();
    assert!(h.get_by_label(SAVE_FIELD).is_focused());
    h.get_by_label(SAVE_FIELD).type_text("/work/helmet.gltf");
    h.run();
    assert_eq!(h.state().1.save_path, "/work/helmet.gltf");
    h.key_press(Key::Enter);
    h.run();
    assert_eq!(
        h.state().2.last(),
        Some(&Action::ExportGltf(PathBuf::from("/work/helmet.gltf")))
    );
}

#[test]
fn export_image_asks_for_a_size() {
    let mut h = layout_harness(UiState::default());
    h.get_by_label("File").click();
    h.run();
    h.get_by_label("Export image...").click();
    h.run();
    h.get_by_label("Export at this size").click();
    h.run();
    assert_eq!(h.state().2, vec![Action::SnapshotAt(1920, 1080)]);
    assert_eq!(h.state().1.dialog, None);
}

#[test]
fn an_error_stays_in_a_notification_until_dismissed() {
    let mut h = layout_harness(UiState::default());
    let error = "cannot load broken.gltf: accessor 3: byteOffset 12 is past the end of \
                 bufferView 0 (8 bytes) at meshes[0].primitives[0].attributes.POSITION";
    h.state_mut().0.report_error(error);
    h.run();
    h.get_by_label("Error");
    h.get_by_label(error);
    h.run();
    // Still there frames later, and in the messages.
    h.run();
    h.get_by_label(error);
    assert!(h.state().0.messages.contains(&format!("error: {error}")));
    h.get_by_label("Copy").click();
    // The frame of the click carries the copy command (later frames do not).
    h.step();
    let copied = h
        .output()
        .platform_output
        .commands
        .iter()
        .any(|c| matches!(c, egui::OutputCommand::CopyText(text) if text == error));
    assert!(copied, "Copy puts the whole error on the clipboard");
    h.get_by_label("Dismiss").click();
    h.run();
    assert!(h.state().0.notices.is_empty());
    assert!(h.query_by_label(error).is_none());
}

#[test]
fn f1_and_the_help_menu_show_every_shortcut() {
    let mut h = layout_harness(UiState::default());
    h.key_press(Key::F1);
    h.run();
    assert!(h.state().1.show_help);
    h.get_by_label("Keyboard and mouse");
    for (keys, what) in phong_viewer::help::SHORTCUTS {
        h.get_by_label(keys);
        h.get_by_label(what);
    }
    h.key_press(Key::F1);
    h.run();
    assert!(!h.state().1.show_help);
    h.get_by_label("Help").click();
    h.run();
    h.get_by_label("Keyboard and mouse (F1)").click();
    h.run();
    assert!(h.state().1.show_help);
}

#[test]
fn shortcuts_delete_save_redo_and_quit() {
    let mut h = layout_harness(UiState::default());
    // Delete removes the selected light; Ctrl+Z brings it back, Ctrl+Shift+Z removes
    // it again.
    h.state_mut().0.selected_light = Some(1);
    h.key_press(Key::Delete);
    h.run();
    assert_eq!(h.state().0.edits.lights.len(), 2);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(h.state().0.edits.lights.len(), 3);
    assert!(!h.state().0.dirty, "undone back to the loaded state");
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h.run();
    assert_eq!(h.state().0.edits.lights.len(), 2);
    assert!(h.state().0.dirty);
    // Ctrl+S before any save asks where; after one, saves there again.
    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    h.run();
    assert_eq!(h.state().1.dialog, Some(Dialog::SaveAs));
    h.key_press(Key::Escape);
    h.run();
    h.state_mut().1.saved_to = Some((PathBuf::from("/work/a.phong.json"), false));
    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Q);
    h.run();
    assert_eq!(
        h.state().2,
        vec![
            Action::SaveAgain {
                path: PathBuf::from("/work/a.phong.json"),
                gltf: false
            },
            Action::Quit
        ]
    );
}

#[test]
fn the_status_bar_names_the_file_and_counts_the_scene() {
    let mut h = layout_harness(UiState::default());
    let state = &h.state().0;
    let triangles = state.scene.drawn_triangles();
    assert!((1000..1_000_000).contains(&triangles));
    let counts = format!(
        "{},{:03} triangles, {} materials, 3 lights",
        triangles / 1000,
        triangles % 1000,
        state.scene.materials.len()
    );
    h.get_by_label(&counts);
    h.get_by_label("(bundled default scene)");
    h.get_by_label("50 fps (20 ms), previews at 50%");
    h.state_mut().0.remove_light(0);
    h.run();
    h.get_by_label("(bundled default scene) (edited)");
}

#[test]
fn opening_another_file_over_unsaved_edits_asks_first() {
    let path = PathBuf::from("other.gltf");
    let mut h = layout_harness(UiState {
        confirm_open: Some(path.clone()),
        ..UiState::default()
    });
    h.get_by_label("Keep editing").click();
    h.run();
    assert!(h.state().1.confirm_open.is_none());
    assert!(h.state().2.is_empty(), "keeping the edits opens nothing");

    let mut h = layout_harness(UiState {
        confirm_open: Some(path.clone()),
        ..UiState::default()
    });
    h.get_by_label("Open without saving").click();
    h.run();
    assert!(matches!(h.state().2.as_slice(), [Action::OpenDiscarding(p)] if *p == path));
}

#[test]
fn an_earlier_sessions_autosave_is_offered_for_restoring_or_discarding() {
    for (button, expected) in [
        ("Restore them", Action::RestoreAutosave),
        ("Discard them", Action::DiscardAutosave),
    ] {
        let mut h = layout_harness(UiState {
            restore_offer: Some("/state/phong/autosave/x.phong.json".into()),
            ..UiState::default()
        });
        h.get_by_label(button).click();
        h.run();
        assert!(h.state().1.restore_offer.is_none());
        assert_eq!(h.state().2, vec![expected]);
    }
}

/// The Messages section counts the warnings and errors in its header and, opened, lists
/// every message of the session in full.
#[test]
fn the_messages_section_lists_the_imports_warnings_and_errors() {
    let mut h = layout_harness(UiState::default());
    h.state_mut()
        .0
        .report_error("not saved: /work/a.gltf exists");
    h.state_mut().0.messages.extend([
        "warning: ignored extension KHR_materials_sheen (not implemented)".to_owned(),
        "warning: light 0: range 0 is outside the specification's range; no range is used"
            .to_owned(),
        "opened scene.gltf".to_owned(),
    ]);
    h.run();
    h.get_by_label("Dismiss").click();
    h.run();
    h.get_by_label("Messages (2 warnings, 1 error)").click();
    h.run();
    h.get_by_label("warning: ignored extension KHR_materials_sheen (not implemented)");
    h.get_by_label(
        "warning: light 0: range 0 is outside the specification's range; no range is used",
    );
    h.get_by_label("error: not saved: /work/a.gltf exists");
    // The frame's own warnings follow.
    h.state_mut().0.frame_warnings = vec!["light 2 lies in the shadow plane: no shadow".to_owned()];
    h.run();
    h.get_by_label("warning: light 2 lies in the shadow plane: no shadow");
}

/// The View menu marks the camera in use and the cameras no node places.
#[test]
fn the_view_menu_marks_the_active_camera_and_unplaced_ones() {
    let mut h = layout_harness(UiState::default());
    let camera = |name: &str, placed: bool| phong_scene::Camera {
        name: Some(name.to_owned()),
        projection: phong_scene::Projection::Perspective {
            yfov: 0.8,
            aspect_ratio: None,
            znear: 0.1,
            zfar: None,
        },
        world_from_camera: glam::Mat4::from_translation(glam::Vec3::new(0.0, 1.0, 8.0)),
        placed,
        placement: None,
    };
    let first = h.state().0.scene.cameras.len();
    h.state_mut().0.scene.cameras.push(camera("front", true));
    h.state_mut().0.scene.cameras.push(camera("spare", false));
    h.run();
    h.get_by_label("View").click();
    h.run();
    h.get_by_label(&format!(
        "{}: spare (no node places it: at the origin)",
        first + 1
    ));
    h.get_by_label(&format!("{first}: front")).click();
    h.run();
    assert_eq!(h.state().0.camera, ViewCamera::Scene(first));
}

/// The View menu chooses the anti-aliasing of the view at rest (UiState's default is
/// auto; the application starts it at `--aa`).
#[test]
fn the_view_menu_chooses_the_anti_aliasing() {
    let mut h = layout_harness(UiState::default());
    assert_eq!(h.state().1.antialiasing, phong_render::AntiAliasing::Auto);
    h.get_by_label("View").click();
    h.run();
    h.get_by_label("FXAA").click();
    h.run();
    assert_eq!(h.state().1.antialiasing, phong_render::AntiAliasing::Fxaa);
    // A choice closes the menu, as any menu button does.
    if h.query_by_label("4x MSAA").is_none() {
        h.get_by_label("View").click();
        h.run();
    }
    h.get_by_label("4x MSAA").click();
    h.run();
    assert_eq!(h.state().1.antialiasing, phong_render::AntiAliasing::Msaa4);
}
