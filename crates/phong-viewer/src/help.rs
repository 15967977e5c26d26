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
    ("Space", "play or pause the animation"),
    ("arrow keys", "orbit (90 degrees a second)"),
    ("+ and -", "zoom in and out"),
    ("Ctrl+Q", "quit (asks about unsaved edits)"),
    ("Esc", "close a dialog"),
    ("left drag in the view", "orbit"),
    ("right or middle drag", "pan"),
    ("wheel", "zoom"),
    ("drag a light's handle", "move the light (or aim a spot)"),
];

/// One sentence on each GL term the panels edit, shown as the field's tooltip.
pub mod terms {
    /// Local viewer.
    pub const LOCAL_VIEWER: &str = "Specular highlights use the direction to the eye at each \
        vertex (GL_LIGHT_MODEL_LOCAL_VIEWER) instead of one direction for the whole view.";
    /// Two-sided lighting.
    pub const TWO_SIDED: &str = "Back faces are lit with the back material and the reversed \
        normal (GL_LIGHT_MODEL_TWO_SIDE) instead of as front faces.";
    /// Separate specular colour.
    pub const SEPARATE_SPECULAR: &str = "The specular term is added after texturing \
        (GL_SEPARATE_SPECULAR_COLOR), so a texture does not darken the highlights.";
    /// Global ambient.
    pub const GLOBAL_AMBIENT: &str = "Ambient light from no light in particular, times each \
        material's ambient colour (GL_LIGHT_MODEL_AMBIENT).";
    /// Exposure.
    pub const EXPOSURE: &str = "Stops (log2) of GL light colour per candela or lux of the \
        file's lights: +1 doubles every imported light.";
    /// Constant attenuation.
    pub const A0: &str = "Constant attenuation: the light is divided by a0 + a1 d + a2 d^2 \
        at distance d.";
    /// Linear attenuation.
    pub const A1: &str = "Linear attenuation: the a1 d part of a0 + a1 d + a2 d^2.";
    /// Quadratic attenuation.
    pub const A2: &str = "Quadratic attenuation: the a2 d^2 part (1/d^2 falloff, as physical \
        light).";
    /// Spot cutoff.
    pub const SPOT_CUTOFF: &str = "Half-angle of the cone in degrees: nothing is lit outside \
        it (GL_SPOT_CUTOFF, 0 to 90, or 180 for no cone).";
    /// Spot exponent.
    pub const SPOT_EXPONENT: &str = "How fast the light falls from the axis to the cutoff: \
        cos(angle)^exponent (GL_SPOT_EXPONENT, 0 to 128).";
    /// Casting shadows.
    pub const CASTS_SHADOWS: &str = "The light casts a shadow on the shadow plane (the \
        planar projected shadow of fixed-function OpenGL); off, it still lights the plane.";
    /// Solo.
    pub const SOLO: &str = "Light the view with this light only (not saved; click again \
        for all).";
    /// Animated values.
    pub const ANIMATED: &str = "The file's animation drives these values (its node moves \
        the light, or KHR_animation_pointer channels set its colour, intensity, range or \
        cone, mapped to GL as at load). Editing one pauses playback and keeps your values \
        over the animation's until you press Reset.";
}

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
