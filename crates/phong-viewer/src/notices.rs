//! The error notification: every error of the session that the user has not dismissed,
//! in full, selectable and with a Copy button, in a window at the top right.

use crate::ViewerState;

/// Draws the notification while there are errors to show.
pub fn notices_window(ctx: &egui::Context, state: &mut ViewerState) {
    if state.notices.is_empty() {
        return;
    }
    let title = match state.notices.len() {
        1 => "Error".to_owned(),
        n => format!("{n} errors"),
    };
    let mut dismissed = None;
    let mut dismiss_all = false;
    egui::Window::new(title)
        .id(egui::Id::unique("phong notices"))
        .collapsible(false)
        .resizable(false)
        .anchor(egui::Align2::RIGHT_TOP, [-8.0, 32.0])
        .default_width(440.0)
        .show(ctx, |ui| {
            egui::ScrollArea::vertical()
                .max_height(320.0)
                .show(ui, |ui| {
                    for (i, text) in state.notices.iter().enumerate() {
                        let colour = ui.visuals().error_fg_color;
                        ui.add(
                            egui::Label::new(egui::RichText::new(text).color(colour))
                                .wrap()
                                .selectable(true),
                        );
                        ui.horizontal(|ui| {
                            if ui.button("Copy").clicked() {
                                ui.ctx().copy_text(text.clone());
                            }
                            if ui.button("Dismiss").clicked() {
                                dismissed = Some(i);
                            }
                        });
                        ui.separator();
                    }
                });
            if state.notices.len() > 1 && ui.button("Dismiss all").clicked() {
                dismiss_all = true;
            }
        });
    if dismiss_all {
        state.notices.clear();
    } else if let Some(i) = dismissed {
        state.notices.remove(i);
    }
}
