//! What the viewer keeps between runs: autosaves of unsaved edits, recent files and
//! egui's layout memory.

use super::*;

/// Least time between two autosaves.
pub(super) const AUTOSAVE_INTERVAL: std::time::Duration = std::time::Duration::from_secs(1);

impl App {
    /// Removes this scene's autosave (its edits were saved or knowingly dropped).
    pub(super) fn forget_autosave(&mut self) {
        if let Some(file) = &self.autosave_file {
            crate::autosave::remove(file);
        }
        self.autosaved = None;
    }

    /// Writes the unsaved edits to the autosave file when they changed since the last
    /// autosave, at most once per [`AUTOSAVE_INTERVAL`]; otherwise wakes the event loop
    /// when the next one is due.
    pub(super) fn autosave_tick(&mut self, event_loop: &ActiveEventLoop) {
        let Some(file) = self.autosave_file.clone() else {
            return;
        };
        let pending = self.state.dirty
            && self
                .autosaved
                .as_ref()
                .is_none_or(|(edits, _)| edits != &self.state.edits);
        if !pending {
            return;
        }
        let due = self
            .autosaved
            .as_ref()
            .map_or(Instant::now(), |(_, at)| *at + AUTOSAVE_INTERVAL);
        if Instant::now() < due {
            event_loop.set_control_flow(ControlFlow::WaitUntil(due));
            return;
        }
        event_loop.set_control_flow(ControlFlow::Wait);
        if let Err(e) = crate::autosave::write(&file, &self.state.edits) {
            self.state.report_error(format!("autosave failed: {e}"));
            // Do not retry every frame: the next change tries again.
        }
        self.autosaved = Some((self.state.edits.clone(), Instant::now()));
    }

    pub(super) fn restore_autosave(&mut self) {
        let Some(file) = self.autosave_file.clone() else {
            return;
        };
        match crate::autosave::read(&file, &self.state.scene) {
            Ok(edits) => {
                self.state.edit(|e| *e = edits);
                self.state.messages.push(format!(
                    "restored the edits autosaved in {}",
                    file.display()
                ));
            }
            Err(e) => self
                .state
                .messages
                .push(format!("the autosaved edits cannot be restored: {e}")),
        }
    }

    /// Reads the recent files and the layout. A script run (--frames) reads them, so that
    /// its screenshot shows the user's layout, but never changes them.
    pub(super) fn load_settings(&mut self) {
        let Some(file) = crate::settings::file() else {
            return;
        };
        let (settings, warning) = crate::settings::load(&file);
        if let Some(w) = warning {
            self.state.messages.push(format!("warning: {w}"));
        }
        match settings.memory() {
            Some(Ok(memory)) => {
                self.saved_layout.clone_from(&settings.layout);
                self.egui_ctx.memory_mut(|m| *m = memory);
            }
            Some(Err(e)) => self
                .state
                .messages
                .push(format!("warning: {e}; the default layout is used")),
            None => {}
        }
        self.ui_state.recent = settings.recent;
        if self.options.frames.is_none() {
            self.settings_file = Some(file);
        }
    }

    /// The settings as they are now: the recent files and egui's memory.
    pub(super) fn settings(&self) -> crate::settings::Settings {
        crate::settings::Settings {
            recent: self.ui_state.recent.clone(),
            ..crate::settings::Settings::default()
        }
        .with_layout(&self.egui_ctx.memory(Clone::clone))
    }

    /// Writes the settings (atomically); a failure is said once in the status bar.
    pub(super) fn save_settings(&mut self) {
        let Some(file) = self.settings_file.clone() else {
            return;
        };
        let settings = self.settings();
        self.saved_layout.clone_from(&settings.layout);
        if let Err(e) = crate::settings::save(&file, &settings) {
            self.state
                .messages
                .push(format!("the settings cannot be saved: {e}"));
            self.settings_file = None;
        }
    }

    /// Saves the settings when the layout changed: checked at most once per
    /// [`AUTOSAVE_INTERVAL`] and when no button is down (a panel being resized is saved
    /// once, at the end), and on exit.
    pub(super) fn save_layout_if_changed(&mut self, exiting: bool) {
        if self.settings_file.is_none() {
            return;
        }
        if !exiting
            && (self.layout_checked.elapsed() < AUTOSAVE_INTERVAL
                || self.egui_ctx.input(|i| i.pointer.any_down()))
        {
            return;
        }
        self.layout_checked = Instant::now();
        let now = self.egui_ctx.memory(|m| ron::to_string(m).ok());
        if now != self.saved_layout {
            self.save_settings();
        }
    }
}
