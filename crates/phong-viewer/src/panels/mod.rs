//! The side panels: plain functions from a `Ui` and the state. Each works on a copy of
//! the edits and hands it back through [`ViewerState::apply`], which refuses values
//! outside the lighting model's legal ranges (so no NaN or illegal cutoff ever reaches
//! the renderer) and folds one drag gesture into one undo step.

use egui::Ui;
use glam::{DVec4, Vec3, Vec4};
use phong_core::{Falloff, Light, LightKind};
use phong_render::{ColorOutput, Shading};

mod materials;
mod plots;
mod timeline;
pub use materials::{materials_panel, significant};
use plots::{attenuation_plot, spot_plot};
pub use timeline::timeline;

use crate::help::terms;
use crate::state::{Edits, ViewerState};

/// Changes a light's kind, keeping what it can: a directional light keeps the direction
/// towards its old position, a point or spot light sits where the directional one came
/// from, a new spot gets a 30 degree cone down its old axis.
pub fn set_kind(light: &mut Light, kind: LightKind) {
    let p = light.position;
    match kind {
        LightKind::Directional => {
            let towards = if p.w == 0.0 {
                p.truncate()
            } else {
                p.truncate() / p.w
            };
            light.position = towards.normalize_or(Vec3::Y).extend(0.0);
            light.spot_cutoff = 180.0;
        }
        LightKind::Point | LightKind::Spot => {
            if p.w == 0.0 {
                light.position = (p.truncate().normalize_or(Vec3::Y) * 3.0).extend(1.0);
            }
            light.spot_cutoff = if kind == LightKind::Spot { 30.0 } else { 180.0 };
            if kind == LightKind::Spot && light.spot_direction == Vec3::ZERO {
                light.spot_direction = Vec3::NEG_Y;
            }
        }
    }
}

impl ViewerState {
    /// Takes edited values from a panel: refused (with a message, nothing changes) when a
    /// light or the light model is outside the model's legal ranges; otherwise recorded
    /// as an undo step, one per gesture while `dragging` continues.
    pub fn apply(&mut self, mut new: Edits, dragging: bool) -> bool {
        if new == self.edits {
            return false;
        }
        self.override_animated(&mut new);
        for (i, l) in new.lights.iter().enumerate() {
            if let Err(e) = l.gl.validate() {
                self.messages.push(format!("light {i}: {e}: refused"));
                return false;
            }
        }
        if let Err(e) = new.light_model.validate() {
            self.messages.push(format!("light model: {e}: refused"));
            return false;
        }
        for (i, m) in new.materials.iter().enumerate() {
            if let Err(e) = m.validate() {
                self.messages.push(format!("material {i}: {e}: refused"));
                return false;
            }
        }
        if crate::state::normalized(new.plane).is_none() {
            self.messages
                .push("shadow plane: its normal is zero: refused".to_owned());
            return false;
        }
        if dragging && self.gesture_active {
            // Same gesture: update in place, the step recorded at its start stays.
            self.edits = new;
            self.dirty = true;
        } else {
            let before = std::mem::replace(&mut self.edits, new);
            self.record(before);
        }
        self.gesture_active = dragging;
        true
    }
}

/// A number field that refuses text which is not a finite number (egui would read
/// "NaN" or "inf" and clamp them to a range end), so typing them changes nothing.
/// Shown with three significant digits ([`significant`]), as everywhere in the panels.
fn number<Num: egui::emath::Numeric>(value: &mut Num) -> egui::DragValue<'_> {
    egui::DragValue::new(value)
        .custom_parser(|text| text.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
        .custom_formatter(|v, _| significant(v))
}

fn dragging(ui: &Ui) -> bool {
    ui.ctx().input(|i| i.pointer.any_down())
}

/// An RGB colour that may exceed 1 (GL light colours do): a picker for the hue and a
/// number for the strength.
fn colour_row(ui: &mut Ui, label: &str, colour: &mut Vec4) {
    ui.horizontal(|ui| {
        ui.label(label);
        let rgb = colour.truncate();
        let strength = rgb.max_element().max(0.0);
        let mut hue = if strength > 0.0 {
            (rgb / strength).to_array()
        } else {
            [0.0; 3]
        };
        let mut s = strength;
        let picked = egui::color_picker::color_edit_button_rgb(ui, &mut hue).changed();
        let scaled = ui
            .add(number(&mut s).range(0.0..=1.0e6).speed(0.01).prefix("× "))
            .on_hover_text(format!("{label} strength (the largest component)"))
            .changed();
        if picked || scaled {
            let s = if picked && strength == 0.0 { 1.0 } else { s };
            let h = Vec3::from_array(hue);
            *colour = (h * s).extend(colour.w);
        }
    });
}

/// A slider with its label on the left, as every other field.
fn labelled_slider(ui: &mut Ui, label: &str, slider: egui::Slider<'_>, tip: &str) {
    ui.horizontal(|ui| {
        let label = ui.label(label);
        ui.add(slider).labelled_by(label.id).on_hover_text(tip);
    });
}

/// A small square of a light's colour (normalised to its strongest channel).
fn swatch(ui: &mut Ui, colour: Vec4) {
    let rgb = colour.truncate();
    let rgb = rgb / rgb.max_element().max(1e-6);
    let (rect, response) = ui.allocate_exact_size(egui::vec2(14.0, 14.0), egui::Sense::hover());
    let fill = egui::Rgba::from_rgb(rgb.x, rgb.y, rgb.z);
    ui.painter().rect_filled(rect, 2.0, fill);
    response.on_hover_text(format!(
        "diffuse colour {} {} {}",
        significant(f64::from(colour.x)),
        significant(f64::from(colour.y)),
        significant(f64::from(colour.z))
    ));
}

fn vec3_row(ui: &mut Ui, label: &str, v: &mut Vec3, speed: f64) {
    ui.horizontal(|ui| {
        ui.label(label);
        for (axis, c) in ["x", "y", "z"].iter().zip([&mut v.x, &mut v.y, &mut v.z]) {
            ui.add(
                number(c)
                    .speed(speed)
                    .range(-1.0e7..=1.0e7)
                    .prefix(format!("{axis} ")),
            );
        }
    });
}

/// The lights panel: every light, add, remove, duplicate, enable, and the selected
/// light's parameters with live plots.
pub fn lights_panel(ui: &mut Ui, state: &mut ViewerState) {
    ui.horizontal(|ui| {
        if ui.button("Add light").clicked() {
            state.add_light();
        }
        if let Some(i) = state.selected_light {
            if ui.button("Duplicate").clicked() {
                state.duplicate_light(i);
            }
            if ui.button("Remove").clicked() {
                state.remove_light(i);
            }
        }
    });
    let mut edits = state.edits.clone();
    // The colours as they play now (as edited without animations).
    let shown = state.shown_lights();
    for (i, light) in edits.lights.iter_mut().enumerate() {
        ui.horizontal(|ui| {
            ui.checkbox(&mut light.enabled, "on")
                .on_hover_text("the light is on (off: it lights nothing)");
            swatch(ui, shown.get(i).unwrap_or(light).gl.diffuse);
            let name = light.name.clone().unwrap_or_else(|| format!("light {i}"));
            let kind = format!("{:?}", light.gl.kind()).to_lowercase();
            if ui
                .selectable_label(
                    state.selected_light == Some(i),
                    format!("{i}: {name} ({kind})"),
                )
                .clicked()
            {
                state.selected_light = Some(i);
            }
            let solo = state.solo == Some(i);
            if ui
                .selectable_label(solo, "solo")
                .on_hover_text(terms::SOLO)
                .clicked()
            {
                state.solo = if solo { None } else { Some(i) };
            }
        });
    }
    if let Some(i) = state.selected_light.filter(|&i| i < edits.lights.len()) {
        ui.separator();
        let radius = f64::from(phong_render::camera::bounding_radius(&state.scene.bounds));
        let animated = state
            .playback
            .animated_lights(&state.scene, &state.edits.lights)[i];
        if edits.overrides.lights.contains(&i) {
            if override_row(ui, "the edited values override the animation") {
                edits.overrides.lights.remove(&i);
            }
            light_editor(ui, &mut edits.lights[i], radius);
        } else if animated {
            ui.label("animated: the values shown play with the timeline; an edit pauses it and overrides the animation for this light")
                .on_hover_text(terms::ANIMATED);
            // The values as they play, edited: an edit takes them all, at this time.
            let mut light = shown[i].clone();
            light_editor(ui, &mut light, radius);
            if light != shown[i] {
                edits.lights[i] = light;
            }
        } else {
            light_editor(ui, &mut edits.lights[i], radius);
        }
    }
    let drag = dragging(ui);
    state.apply(edits, drag);
}

/// The note on an overridden light or material, with its Reset button: whether Reset
/// was clicked (the animation then drives it again).
fn override_row(ui: &mut Ui, text: &str) -> bool {
    ui.horizontal(|ui| {
        ui.colored_label(ui.visuals().warn_fg_color, text);
        ui.button("Reset")
            .on_hover_text("follow the animation again")
            .clicked()
    })
    .inner
}

fn light_editor(ui: &mut Ui, light: &mut phong_scene::SceneLight, scene_radius: f64) {
    ui.checkbox(&mut light.casts_shadows, "casts shadows")
        .on_hover_text(terms::CASTS_SHADOWS);
    let gl = &mut light.gl;
    let mut kind = gl.kind();
    ui.horizontal(|ui| {
        let label = ui.label("kind");
        egui::ComboBox::from_id_salt("light kind")
            .selected_text(format!("{kind:?}"))
            .show_ui(ui, |ui| {
                for k in [LightKind::Directional, LightKind::Point, LightKind::Spot] {
                    ui.selectable_value(&mut kind, k, format!("{k:?}"));
                }
            })
            .response
            .labelled_by(label.id);
    });
    if kind != gl.kind() {
        set_kind(gl, kind);
    }
    if kind == LightKind::Directional {
        let mut towards = gl.position.truncate();
        vec3_row(ui, "towards the light", &mut towards, 0.01);
        if towards != Vec3::ZERO {
            gl.position = towards.extend(0.0);
        }
    } else {
        let mut position = gl.position.truncate() / gl.position.w;
        vec3_row(ui, "position", &mut position, 0.01 * scene_radius);
        gl.position = position.extend(1.0);
    }
    colour_row(ui, "ambient", &mut gl.ambient);
    colour_row(ui, "diffuse", &mut gl.diffuse);
    colour_row(ui, "specular", &mut gl.specular);
    if kind != LightKind::Directional {
        ui.horizontal(|ui| {
            ui.label("attenuation");
            for (name, a, tip) in [
                ("a0", &mut gl.constant_attenuation, terms::A0),
                ("a1", &mut gl.linear_attenuation, terms::A1),
                ("a2", &mut gl.quadratic_attenuation, terms::A2),
            ] {
                ui.add(
                    number(a)
                        .range(0.0..=1.0e6)
                        .speed(0.01)
                        .prefix(format!("{name} ")),
                )
                .on_hover_text(tip);
            }
        });
        if gl.constant_attenuation == 0.0
            && gl.linear_attenuation == 0.0
            && gl.quadratic_attenuation == 0.0
        {
            ui.colored_label(
                ui.visuals().warn_fg_color,
                "a0 = a1 = a2 = 0 divides by zero: the light saturates every surface it \
                 reaches",
            );
        }
        attenuation_plot(ui, gl, scene_radius * 4.0);
    }
    if kind == LightKind::Spot {
        let mut direction = gl.spot_direction;
        vec3_row(ui, "spot direction", &mut direction, 0.01);
        if direction != Vec3::ZERO {
            gl.spot_direction = direction;
        }
        labelled_slider(
            ui,
            "spot cutoff (degrees)",
            egui::Slider::new(&mut gl.spot_cutoff, 0.0..=90.0),
            terms::SPOT_CUTOFF,
        );
        labelled_slider(
            ui,
            "spot exponent",
            egui::Slider::new(&mut gl.spot_exponent, 0.0..=128.0),
            terms::SPOT_EXPONENT,
        );
        spot_plot(ui, gl);
    }
    if let Some(source) = &light.source {
        let mut exact = !gl.falloff.is_gl();
        if ui
            .checkbox(&mut exact, "exact glTF falloff (KHR range window and cone)")
            .changed()
        {
            gl.falloff = if exact {
                source.exact_falloff(gl.spot_cutoff)
            } else {
                Falloff::Gl
            };
        }
        let kind = match source.kind {
            phong_scene::PunctualKind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => format!(
                "spot, cone {} to {} degrees",
                significant(f64::from(inner_cone_angle.to_degrees())),
                significant(f64::from(outer_cone_angle.to_degrees()))
            ),
            other => format!("{other:?}").to_lowercase(),
        };
        let unit = if matches!(source.kind, phong_scene::PunctualKind::Directional) {
            "lux"
        } else {
            "cd"
        };
        let range = source
            .range
            .map_or_else(|| "infinite".to_owned(), |r| significant(f64::from(r)));
        let colour = source.color.map(|c| significant(f64::from(c))).join(" ");
        ui.label(format!(
            "imported KHR_lights_punctual: {kind}, colour {colour}, intensity {} {unit}, \
             range {range}",
            significant(f64::from(source.intensity))
        ));
    }
}

/// The exposure in EV stops (log2 of GL units per cd or lux): changing it rescales the
/// imported lights, exactly as the importer applies it.
fn exposure_row(ui: &mut Ui, edits: &mut Edits) {
    let photometric = edits.lights.iter().any(|l| l.source.is_some());
    ui.horizontal(|ui| {
        ui.label("exposure");
        let mut ev = phong_scene::exposure::exposure_ev(edits.exposure);
        let field = ui.add_enabled(
            photometric,
            number(&mut ev)
                .speed(0.05)
                .range(-40.0..=40.0)
                .prefix("EV "),
        );
        let field = if photometric {
            field.on_hover_text(terms::EXPOSURE)
        } else {
            field.on_disabled_hover_text("the scene has no glTF lights to expose")
        };
        if field.changed() {
            let exposure = phong_scene::exposure::exposure_from_ev(ev);
            if phong_scene::exposure::rescale_lights(&mut edits.lights, edits.exposure, exposure) {
                edits.exposure = exposure;
            }
        }
    });
}

/// The light-model panel, shading and colour output.
pub fn light_model_panel(ui: &mut Ui, state: &mut ViewerState) {
    let mut edits = state.edits.clone();
    exposure_row(ui, &mut edits);
    colour_row(ui, "global ambient", &mut edits.light_model.ambient);
    ui.checkbox(&mut edits.light_model.local_viewer, "local viewer")
        .on_hover_text(terms::LOCAL_VIEWER);
    ui.checkbox(&mut edits.light_model.two_side, "two-sided lighting")
        .on_hover_text(terms::TWO_SIDED);
    ui.checkbox(
        &mut edits.light_model.separate_specular,
        "separate specular colour",
    )
    .on_hover_text(terms::SEPARATE_SPECULAR);
    ui.horizontal(|ui| {
        ui.label("shading");
        ui.radio_value(&mut edits.shading, Shading::Vertex, "per vertex");
        ui.radio_value(&mut edits.shading, Shading::Fragment, "per fragment");
    });
    let mut legacy = edits.color == ColorOutput::LegacyGl;
    ui.checkbox(&mut legacy, "legacy GL colour (no sRGB encoding)");
    edits.color = if legacy {
        ColorOutput::LegacyGl
    } else {
        ColorOutput::Srgb
    };
    let drag = dragging(ui);
    state.apply(edits, drag);
}

/// The shadow panel: shadows and ground on or off, the plane as A, B, C, D and as normal
/// and offset (kept consistent and normalised), presets, and the frame's warnings.
pub fn shadow_panel(ui: &mut Ui, state: &mut ViewerState) {
    let mut edits = state.edits.clone();
    ui.checkbox(&mut edits.shadows, "shadows");
    ui.checkbox(&mut edits.show_ground, "ground");
    let mut p = edits.plane.to_array();
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.label("plane");
        for (name, c) in ["A", "B", "C", "D"].iter().zip(p.iter_mut()) {
            changed |= ui
                .add(
                    number(c)
                        .speed(0.01)
                        .range(-1.0e7..=1.0e7)
                        .prefix(format!("{name} ")),
                )
                .changed();
        }
    });
    let mut normal = glam::DVec3::new(p[0], p[1], p[2]);
    let mut offset = -p[3];
    ui.horizontal(|ui| {
        ui.label("normal");
        let axes = [&mut normal.x, &mut normal.y, &mut normal.z];
        for (name, c) in ["nx", "ny", "nz"].into_iter().zip(axes) {
            let field = number(c)
                .speed(0.01)
                .range(-1.0..=1.0)
                .prefix(format!("{name} "));
            changed |= ui.add(field).changed();
        }
        let field = number(&mut offset)
            .speed(0.01)
            .range(-1.0e7..=1.0e7)
            .prefix("offset ");
        changed |= ui.add(field).changed();
    });
    if changed {
        // The normal + offset row wins where both moved: it is applied last.
        let from_abcd = DVec4::from_array(p);
        let from_normal = normal.extend(-offset);
        let candidate = if from_normal != edits.plane {
            from_normal
        } else {
            from_abcd
        };
        match crate::state::normalized(candidate) {
            Some(plane) => edits.plane = plane,
            None => state
                .messages
                .push("shadow plane: its normal is zero: refused".to_owned()),
        }
    }
    ui.horizontal(|ui| {
        if ui.button("Floor under the scene").clicked() {
            edits.plane = crate::state::floor_plane(&state.scene.bounds);
        }
        if ui.button("Wall behind it").clicked() {
            edits.plane = crate::state::wall_plane(&state.scene.bounds);
        }
    });
    for w in &state.frame_warnings {
        ui.colored_label(egui::Color32::YELLOW, w);
    }
    let drag = dragging(ui);
    state.apply(edits, drag);
}

/// A message as shown: errors in the error colour, warnings in the warning colour.
#[must_use]
pub fn message_text(ui: &Ui, message: &str) -> egui::RichText {
    let text = egui::RichText::new(message);
    if message.starts_with("error:") {
        text.color(ui.visuals().error_fg_color)
    } else if message.starts_with("warning:") {
        text.color(ui.visuals().warn_fg_color)
    } else {
        text
    }
}

/// Every message of the session, oldest first (the import's warnings, the exposure
/// chosen, files opened and saved, refused edits, errors), then the warnings of the
/// frame on screen (a light that casts no shadow, ...).
pub fn messages_panel(ui: &mut Ui, state: &ViewerState) {
    for message in &state.messages {
        ui.add(egui::Label::new(message_text(ui, message)).wrap());
    }
    if !state.frame_warnings.is_empty() {
        ui.separator();
        ui.label("this frame:");
        for warning in &state.frame_warnings {
            let text = message_text(ui, &format!("warning: {warning}"));
            ui.add(egui::Label::new(text).wrap());
        }
    }
}
