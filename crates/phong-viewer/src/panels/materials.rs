//! The materials panel: per material a table of its glTF values, a table of each
//! mapping's error against the glTF BRDF (the one in use marked), and the editable GL
//! values it mapped to.

use egui::Ui;
use phong_scene::mapping::{BrdfError, MappingChoice, MappingErrors};
use phong_scene::{MaterialSource, SceneMaterial};

use super::{colour_row, dragging};
use crate::state::ViewerState;

/// The materials panel: per material its glTF values, its mapping errors and its Phong
/// values (editable).
pub fn materials_panel(ui: &mut Ui, state: &mut ViewerState) {
    let mut edits = state.edits.clone();
    // What the timeline animates, as it plays now (the scene's own for the others).
    let animated = state.playback.animated_materials(&state.scene);
    let posed = if animated.contains(&true) {
        state.playback.posed_materials(&state.scene)
    } else {
        state.scene.materials.clone()
    };
    for (i, (material, phong)) in posed.iter().zip(edits.materials.iter_mut()).enumerate() {
        let name = material
            .name
            .clone()
            .unwrap_or_else(|| format!("material {i}"));
        let overridden = edits.overrides.materials.contains(&i);
        let playing = animated[i] && !overridden;
        egui::CollapsingHeader::new(format!("{i}: {name}"))
            .id_salt(("material", i))
            .show(ui, |ui| {
                if overridden {
                    if super::override_row(ui, "the edited GL values override the animation") {
                        edits.overrides.materials.remove(&i);
                    }
                } else if playing {
                    ui.label(
                        "animated: the values shown play with the timeline; an edit pauses it \
                         and overrides the animation for this material",
                    );
                }
                source_table(ui, i, material);
                if let Some(errors) = &material.mapping_error {
                    errors_table(ui, i, errors);
                }
                if let Some(shininess) = material.shininess_unclamped {
                    ui.label(format!(
                        "shininess {} clamped to GL's [0, 128]",
                        significant(f64::from(shininess))
                    ));
                }
                ui.label("GL material (both sides)");
                // An animated material shows (and an edit starts from) its playing values.
                let mut gl = if playing { material.phong } else { *phong };
                let before = gl;
                let m = &mut gl.front;
                colour_row(ui, "emission", &mut m.emission);
                colour_row(ui, "ambient", &mut m.ambient);
                colour_row(ui, "diffuse", &mut m.diffuse);
                colour_row(ui, "specular", &mut m.specular);
                super::labelled_slider(
                    ui,
                    "shininess",
                    egui::Slider::new(&mut m.shininess, 0.0..=128.0),
                    "GL_SHININESS: the specular highlight's exponent, 0 to 128 (higher is \
                     sharper)",
                );
                gl.back = gl.front;
                if gl != before {
                    *phong = gl;
                }
            });
    }
    let drag = dragging(ui);
    state.apply(edits, drag);
}

/// `x` with three significant digits (exponent form outside 0.001 to 10,000).
#[must_use]
pub fn significant(x: f64) -> String {
    let magnitude = x.abs();
    if x == 0.0 {
        "0".to_owned()
    } else if !(1e-3..1e4).contains(&magnitude) {
        format!("{x:.2e}")
    } else {
        let decimals = (2 - magnitude.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    }
}

fn values(v: &[f32]) -> String {
    v.iter()
        .map(|&c| significant(f64::from(c)))
        .collect::<Vec<_>>()
        .join("  ")
}

/// The glTF values the material was mapped from.
fn source_table(ui: &mut Ui, index: usize, material: &SceneMaterial) {
    let rows: Vec<(&str, String)> = match material.source {
        MaterialSource::MetallicRoughness {
            base_color,
            metallic,
            roughness,
            emissive,
            emissive_strength,
        } => vec![
            ("model", "metallic-roughness".to_owned()),
            ("base colour", values(&base_color)),
            ("metallic", significant(f64::from(metallic))),
            ("roughness", significant(f64::from(roughness))),
            ("emissive", values(&emissive)),
            (
                "emissive strength",
                significant(f64::from(emissive_strength)),
            ),
        ],
        MaterialSource::SpecularGlossiness {
            diffuse,
            specular,
            glossiness,
            emissive,
            emissive_strength,
        } => vec![
            ("model", "specular-glossiness".to_owned()),
            ("diffuse", values(&diffuse)),
            ("specular", values(&specular)),
            ("glossiness", significant(f64::from(glossiness))),
            ("emissive", values(&emissive)),
            (
                "emissive strength",
                significant(f64::from(emissive_strength)),
            ),
        ],
        MaterialSource::Unlit { base_color } => vec![
            ("model", "unlit".to_owned()),
            ("base colour", values(&base_color)),
        ],
    };
    ui.label("glTF material");
    egui::Grid::new(("material source", index))
        .striped(true)
        .num_columns(2)
        .show(ui, |ui| {
            for (name, value) in rows {
                ui.label(name);
                ui.monospace(value);
                ui.end_row();
            }
        });
}

/// Each mapping's error against the glTF BRDF, in radiance and as displayed.
fn errors_table(ui: &mut Ui, index: usize, errors: &MappingErrors) {
    ui.label("error against the glTF BRDF (radiance; displayed colour)");
    let rows: [(&str, BrdfError, Option<MappingChoice>); 4] = [
        (
            "fit to the displayed colour",
            errors.displayed,
            Some(MappingChoice::Displayed),
        ),
        (
            "closed form",
            errors.closed_form,
            Some(MappingChoice::ClosedForm),
        ),
        (
            "fit to the radiance",
            errors.fitted,
            Some(MappingChoice::Fitted),
        ),
        ("assimp's mapping", errors.assimp, None),
    ];
    egui::Grid::new(("material errors", index))
        .striped(true)
        .num_columns(5)
        .show(ui, |ui| {
            for heading in ["mapping", "RMS", "max", "shown RMS", "shown max"] {
                ui.strong(heading);
            }
            ui.end_row();
            for (name, e, choice) in rows {
                if choice == Some(errors.used) {
                    ui.strong(format!("{name} (used)"));
                } else {
                    ui.label(name);
                }
                for v in [e.rms, e.max, e.displayed_rms, e.displayed_max] {
                    ui.monospace(significant(v));
                }
                ui.end_row();
            }
        });
}

#[cfg(test)]
mod tests {
    use super::significant;

    #[test]
    fn three_significant_digits() {
        assert_eq!(significant(0.0358008107099696), "0.0358");
        assert_eq!(significant(1.0), "1.00");
        assert_eq!(significant(15.707964), "15.7");
        assert_eq!(significant(128.0), "128");
        assert_eq!(significant(-0.25), "-0.250");
        assert_eq!(significant(0.0), "0");
        assert_eq!(significant(1.5e-5), "1.50e-5");
        assert_eq!(significant(25000.0), "2.50e4");
    }
}
