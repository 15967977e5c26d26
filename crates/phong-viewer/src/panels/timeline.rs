//! The animation timeline under the view: play and pause, the time (dragged to scrub),
//! speed, looping, and which animation plays.

use egui::Ui;

use crate::playback::SPEED_RANGE;
use crate::state::ViewerState;

/// The timeline of a scene with animations.
pub fn timeline(ui: &mut Ui, state: &mut ViewerState) {
    let ViewerState {
        scene, playback, ..
    } = state;
    ui.horizontal(|ui| {
        let label = if playback.playing { "Pause" } else { "Play" };
        if ui
            .button(label)
            .on_hover_text("Space plays or pauses")
            .clicked()
        {
            playback.toggle(scene);
        }
        let duration_s = playback.duration_s(scene);
        let mut time_s = playback.time_s;
        let scrub = ui.add(
            egui::Slider::new(&mut time_s, 0.0..=duration_s.max(f32::EPSILON))
                .suffix(" s")
                .fixed_decimals(2)
                .text(format!("of {duration_s:.2} s")),
        );
        // The user's drag or typed time (egui also reports the slider's own rounding
        // of a value set by playback as a change): it pauses, to scrub.
        if scrub.changed() && (scrub.is_pointer_button_down_on() || scrub.has_focus()) {
            playback.time_s = time_s;
            playback.playing = false;
        }
        ui.add(
            egui::DragValue::new(&mut playback.speed)
                .range(SPEED_RANGE)
                .speed(0.02)
                .prefix("speed x"),
        )
        .on_hover_text("seconds of animation a second");
        ui.checkbox(&mut playback.looping, "loop");
        let name = |i: usize| {
            scene.animations[i]
                .name
                .clone()
                .unwrap_or_else(|| format!("animation {i}"))
        };
        let selected = playback
            .animation
            .map_or_else(|| "all animations".to_owned(), name);
        egui::ComboBox::from_label("plays")
            .selected_text(selected)
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut playback.animation, None, "all animations");
                for i in 0..scene.animations.len() {
                    ui.selectable_value(&mut playback.animation, Some(i), name(i));
                }
            });
        if playback.time_s > playback.duration_s(scene) {
            playback.time_s = 0.0;
        }
    });
}
