//! Edits that win over the animation: which animated lights and materials the user has
//! overridden, and the values the view and the panels show while a file plays.

use phong_scene::{Scene, SceneLight};

use crate::state::{Edits, ViewerState};

/// The lights and materials (indices into [`Edits::lights`] and [`Edits::materials`])
/// whose edited values win over what the animation gives them: an edit of an animated
/// light or material sets its entry and pauses playback; the panel's Reset clears it.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Overrides {
    /// Overridden lights.
    pub lights: std::collections::BTreeSet<usize>,
    /// Overridden materials.
    pub materials: std::collections::BTreeSet<usize>,
}

impl ViewerState {
    /// The edited lights as the animation's current pose shows them, placed and with
    /// their animated values (overridden ones as edited; all as edited for a scene
    /// without animations): what the view's light handles and the lights panel show.
    #[must_use]
    pub fn shown_lights(&self) -> Vec<SceneLight> {
        if self.scene.animations.is_empty() {
            return self.edits.lights.clone();
        }
        let mut shown =
            self.playback
                .posed_lights(&self.scene, &self.edits.lights, self.edits.exposure);
        for &i in &self.edits.overrides.lights {
            if let (Some(s), Some(edited)) = (shown.get_mut(i), self.edits.lights.get(i)) {
                s.clone_from(edited);
            }
        }
        shown
    }

    /// The GL materials as the current pose shows them: animated ones mapped from their
    /// animated values, the others (and overridden ones) as edited.
    #[must_use]
    pub fn shown_materials(&self) -> Vec<phong_core::Materials> {
        let mut shown = self.edits.materials.clone();
        if self.scene.animations.is_empty() {
            return shown;
        }
        let posed = self.playback.posed_materials(&self.scene);
        let animated = self.playback.animated_materials(&self.scene);
        for (i, m) in shown.iter_mut().enumerate() {
            if animated.get(i) == Some(&true) && !self.edits.overrides.materials.contains(&i) {
                *m = posed[i].phong;
            }
        }
        shown
    }

    /// `scene`, posed by the timeline, with the overridden lights and materials put back
    /// to their edited values.
    pub fn apply_overrides(&self, scene: &mut Scene) {
        for &i in &self.edits.overrides.lights {
            if let (Some(l), Some(edited)) = (scene.lights.get_mut(i), self.edits.lights.get(i)) {
                l.clone_from(edited);
            }
        }
        for &i in &self.edits.overrides.materials {
            if let (Some(m), Some(edited)) =
                (scene.materials.get_mut(i), self.edits.materials.get(i))
            {
                m.phong = *edited;
            }
        }
    }

    /// Marks the lights and materials that `new` changes and the timeline animates as
    /// overridden, and pauses playback when there are any: an edit of an animated value
    /// holds until the panel's Reset.
    pub(crate) fn override_animated(&mut self, new: &mut Edits) {
        if self.scene.animations.is_empty() {
            return;
        }
        let mut overrode = false;
        if new.lights.len() == self.edits.lights.len() {
            let animated = self
                .playback
                .animated_lights(&self.scene, &self.edits.lights);
            for (i, (a, b)) in new.lights.iter().zip(&self.edits.lights).enumerate() {
                if a != b && animated[i] {
                    overrode |= new.overrides.lights.insert(i);
                }
            }
        }
        let animated = self.playback.animated_materials(&self.scene);
        for (i, (a, b)) in new.materials.iter().zip(&self.edits.materials).enumerate() {
            if a != b && animated.get(i) == Some(&true) {
                overrode |= new.overrides.materials.insert(i);
            }
        }
        if overrode {
            self.playback.playing = false;
        }
    }
}
