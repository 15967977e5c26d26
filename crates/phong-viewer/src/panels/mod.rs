//! The side panels: plain functions from a `Ui` and the state. Each works on a copy of
//! the edits and hands it back through [`ViewerState::apply`], which refuses values
//! outside the lighting model's legal ranges (so no NaN or illegal cutoff ever reaches
//! the renderer) and folds one drag gesture into one undo step.

use egui::Ui;
use egui_plot::{AxisHints, HLine, HoverPosition, Line, Plot, PlotPoints, VLine};
use glam::{DVec4, Vec3, Vec4};
use phong_core::{Falloff, Light, LightKind};
use phong_render::{ColorOutput, Shading};

mod materials;
pub use materials::{materials_panel, significant};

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
    pub fn apply(&mut self, new: Edits, dragging: bool) -> bool {
        if new == self.edits {
            return false;
        }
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
fn number<Num: egui::emath::Numeric>(value: &mut Num) -> egui::DragValue<'_> {
    egui::DragValue::new(value)
        .custom_parser(|text| text.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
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

/// Where the attenuation plot clips the factor (infinite at d = 0 without a0).
const ATTENUATION_PLOT_MAX: f64 = 10.0;

/// A small plot that keeps its ranges (no drag, zoom or scroll) and shows the curve's
/// values under the pointer as `x_name = .., y_name = ..`.
fn fixed_plot<'a>(id: &'a str, x_name: &'a str, y_name: &'a str, x_label: String) -> Plot<'a> {
    // Tick labels 28 points apart at least (egui_plot's default of 60 left a narrow
    // panel's distance axis with only its "0").
    let x_axis = AxisHints::new_x().label(x_label).label_spacing(28.0..=40.0);
    Plot::new(id)
        .custom_x_axes(vec![x_axis])
        .height(120.0)
        .allow_scroll(false)
        .allow_drag(false)
        .allow_zoom(false)
        .allow_boxed_zoom(false)
        .label_formatter(move |hover| {
            let (HoverPosition::NearDataPoint { position, .. }
            | HoverPosition::Elsewhere { position }) = *hover;
            Some(format!(
                "{x_name} = {}\n{y_name} = {}",
                significant(position.x),
                significant(position.y)
            ))
        })
}

/// The light's distance term ([`phong_core::reference::attenuation`]) over
/// `[0, max_distance]` (scene units), cut at [`ATTENUATION_PLOT_MAX`] (the axis says
/// so when it is), with the line of no attenuation.
fn attenuation_plot(ui: &mut Ui, light: &Light, max_distance: f64) {
    let (points, clipped) = attenuation_curve(light, max_distance);
    let peak = points.iter().map(|p| p[1]).fold(1.0, f64::max);
    let points: PlotPoints = points.into_iter().collect();
    let x_label = if clipped {
        format!("distance (scene units); factor cut at {ATTENUATION_PLOT_MAX}")
    } else {
        "distance (scene units)".to_owned()
    };
    fixed_plot("attenuation plot", "d", "factor", x_label)
        .y_axis_label("factor")
        .default_x_bounds(0.0, max_distance.max(1e-6))
        .default_y_bounds(0.0, peak * 1.1)
        .show(ui, |plot| {
            plot.line(Line::new("distance term", points));
            plot.hline(HLine::new("1: no attenuation", 1.0));
        });
}

/// The attenuation plot's points over `[0, max_distance]`, the factor clipped at
/// [`ATTENUATION_PLOT_MAX`], and whether it was.
fn attenuation_curve(light: &Light, max_distance: f64) -> (Vec<[f64; 2]>, bool) {
    let mut clipped = false;
    let points = (0..=200)
        .map(|k| {
            let d = max_distance * f64::from(k) / 200.0;
            let factor = phong_core::reference::attenuation(light, Some(d));
            if factor > ATTENUATION_PLOT_MAX || factor.is_nan() {
                clipped = true;
            }
            [d, factor.min(ATTENUATION_PLOT_MAX)]
        })
        .collect();
    (points, clipped)
}

/// The widest angle the spot plot shows: a margin past the cutoff, at most 90 degrees.
fn spot_plot_range_deg(cutoff_deg: f64) -> f64 {
    if cutoff_deg >= 90.0 {
        90.0
    } else {
        (cutoff_deg * 1.5).max(cutoff_deg + 2.0).min(90.0)
    }
}

/// The spot factor ([`phong_core::reference::cone_factor`]) against the angle from the
/// axis, over a range fitted to the cutoff (marked).
fn spot_plot(ui: &mut Ui, light: &Light) {
    let cutoff = f64::from(light.spot_cutoff);
    let range = spot_plot_range_deg(cutoff);
    let points: PlotPoints = (0..=240)
        .map(|k| {
            let angle_deg = range * f64::from(k) / 240.0;
            let c = angle_deg.to_radians().cos();
            [angle_deg, phong_core::reference::cone_factor(light, c)]
        })
        .collect();
    fixed_plot(
        "spot plot",
        "angle",
        "factor",
        "degrees from the axis".to_owned(),
    )
    .y_axis_label("spot factor")
    .default_x_bounds(0.0, range)
    .default_y_bounds(0.0, 1.1)
    .show(ui, |plot| {
        plot.line(Line::new("spot factor", points));
        plot.vline(VLine::new("cutoff", cutoff));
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
    for (i, light) in edits.lights.iter_mut().enumerate() {
        ui.horizontal(|ui| {
            ui.checkbox(&mut light.enabled, "").on_hover_text("enabled");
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
        });
    }
    if let Some(i) = state.selected_light.filter(|&i| i < edits.lights.len()) {
        ui.separator();
        let radius = f64::from(phong_render::camera::bounding_radius(&state.scene.bounds));
        light_editor(ui, &mut edits.lights[i], radius);
    }
    let drag = dragging(ui);
    state.apply(edits, drag);
}

fn light_editor(ui: &mut Ui, light: &mut phong_scene::SceneLight, scene_radius: f64) {
    let gl = &mut light.gl;
    let mut kind = gl.kind();
    egui::ComboBox::from_label("kind")
        .selected_text(format!("{kind:?}"))
        .show_ui(ui, |ui| {
            for k in [LightKind::Directional, LightKind::Point, LightKind::Spot] {
                ui.selectable_value(&mut kind, k, format!("{k:?}"));
            }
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
            for (name, a) in [
                ("a0", &mut gl.constant_attenuation),
                ("a1", &mut gl.linear_attenuation),
                ("a2", &mut gl.quadratic_attenuation),
            ] {
                ui.add(
                    number(a)
                        .range(0.0..=1.0e6)
                        .speed(0.01)
                        .prefix(format!("{name} ")),
                );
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
        ui.add(egui::Slider::new(&mut gl.spot_cutoff, 0.0..=90.0).text("spot cutoff (degrees)"));
        ui.add(egui::Slider::new(&mut gl.spot_exponent, 0.0..=128.0).text("spot exponent"));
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
                "spot, cone {:.2} to {:.2} degrees",
                inner_cone_angle.to_degrees(),
                outer_cone_angle.to_degrees()
            ),
            other => format!("{other:?}").to_lowercase(),
        };
        let range = source
            .range
            .map_or_else(|| "infinite".to_owned(), |r| format!("{r}"));
        ui.label(format!(
            "imported KHR_lights_punctual: {kind}, colour {:?}, intensity {}, range {range}",
            source.color, source.intensity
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
                .fixed_decimals(2)
                .prefix("EV "),
        );
        let field = if photometric {
            field.on_hover_text(
                "stops (log2) of GL light colour per candela or lux of the file's lights",
            )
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
    ui.checkbox(&mut edits.light_model.local_viewer, "local viewer");
    ui.checkbox(&mut edits.light_model.two_side, "two-sided lighting");
    ui.checkbox(
        &mut edits.light_model.separate_specular,
        "separate specular colour",
    );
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

/// Every message of the session, oldest first: the import's warnings (in the warning
/// colour), the exposure chosen, files opened and saved, refused edits.
pub fn messages_panel(ui: &mut Ui, state: &ViewerState) {
    for message in &state.messages {
        let text = egui::RichText::new(message);
        let text = if message.starts_with("error:") {
            text.color(ui.visuals().error_fg_color)
        } else if message.starts_with("warning:") {
            text.color(ui.visuals().warn_fg_color)
        } else {
            text
        };
        ui.add(egui::Label::new(text).wrap());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_attenuation_curve_says_when_it_clips() {
        let mut light = Light::GL_LIGHT0;
        let (points, clipped) = attenuation_curve(&light, 5.0);
        assert!(!clipped);
        assert!(points.iter().all(|p| p[1] == 1.0));
        assert_eq!(points.last().map(|p| p[0]), Some(5.0));
        light.constant_attenuation = 0.0;
        light.quadratic_attenuation = 1.0;
        let (points, clipped) = attenuation_curve(&light, 5.0);
        assert!(clipped, "1/d^2 is infinite at 0");
        assert_eq!(points[0][1], ATTENUATION_PLOT_MAX);
        assert!((points[200][1] - 1.0 / 25.0).abs() < 1e-12);
    }

    #[test]
    fn the_spot_plot_spans_a_margin_past_the_cutoff() {
        assert_eq!(spot_plot_range_deg(8.0), 12.0);
        assert_eq!(spot_plot_range_deg(1.0), 3.0);
        assert_eq!(spot_plot_range_deg(80.0), 90.0);
        assert_eq!(spot_plot_range_deg(180.0), 90.0);
    }
}
