//! The keyboard and mouse reference: the Help menu's window and the F1 overlay, from
//! one table.

/// Every shortcut and mouse gesture, as the help window lists them.
pub const SHORTCUTS: &[(&str, &str)] = &[
    ("F1", "show or hide this help"),
    ("Ctrl+O", "open a scene"),
    (
        "Ctrl+S",
        "save again where this session last saved (else: save as)",
    ),
    ("Ctrl+Shift+S", "save as"),
    ("F12", "export an image of the view at its size"),
    ("Ctrl+Z", "undo"),
    ("Ctrl+Y, Ctrl+Shift+Z", "redo"),
    ("Delete", "remove the selected light"),
    ("F", "frame the whole scene (orbit camera)"),
    ("arrow keys", "orbit (90 degrees a second)"),
    ("+ and -", "zoom in and out"),
    ("Ctrl+Q", "quit (asks about unsaved edits)"),
    ("Esc", "close a dialog"),
    ("left drag in the view", "orbit"),
    ("right or middle drag", "pan"),
    ("wheel", "zoom"),
    ("drag a light's handle", "move the light (or aim a spot)"),
];

/// Draws the help window while `open` is set (its close button clears it).
pub fn help_window(ctx: &egui::Context, open: &mut bool) {
    egui::Window::new("Keyboard and mouse")
        .id(egui::Id::unique("phong help"))
        .collapsible(false)
        .resizable(false)
        .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
        .open(open)
        .show(ctx, |ui| {
            ui.label("No shortcut acts while a text field has the keyboard.");
            egui::Grid::new("shortcuts")
                .striped(true)
                .num_columns(2)
                .show(ui, |ui| {
                    for (keys, what) in SHORTCUTS {
                        ui.strong(*keys);
                        ui.label(*what);
                        ui.end_row();
                    }
                });
        });
}
