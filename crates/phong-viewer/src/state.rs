//! The viewer's plain state: the scene, what the user edits (lights, light model, shadow
//! plane, materials, display switches), undo and redo, and the camera. No GPU, no window:
//! the panels and the tests work on this.

use glam::{DVec4, Vec3};
use phong_core::{Light, LightModel};
use phong_render::camera::View;
use phong_render::{ColorOutput, Orbit, RenderSettings, Shading};
use phong_scene::{Scene, SceneLight};

/// Everything an edit can change; undo and redo swap whole copies of it.
#[derive(Clone, Debug, PartialEq)]
pub struct Edits {
    /// The scene's lights (imported and added).
    pub lights: Vec<SceneLight>,
    /// The light model.
    pub light_model: LightModel,
    /// Per-vertex or per-fragment.
    pub shading: Shading,
    /// sRGB or the legacy GL look.
    pub color: ColorOutput,
    /// Draw shadows.
    pub shadows: bool,
    /// Draw the ground.
    pub show_ground: bool,
    /// The shadow plane, normalised (unit normal).
    pub plane: DVec4,
    /// The GL materials, per scene material.
    pub materials: Vec<phong_core::Materials>,
    /// GL units per cd or lux the imported lights are at (`phong_scene::exposure`).
    pub exposure: f32,
    /// Lights and materials whose edited values win over the animation's.
    pub overrides: crate::overrides::Overrides,
}

/// How the 3D view is seen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ViewCamera {
    /// The orbit camera, with a pan offset of its target from the scene's centre.
    Orbit {
        /// Angles and distance.
        orbit: Orbit,
        /// Pan offset of the target, world units.
        pan: Vec3,
    },
    /// A glTF camera by index.
    Scene(usize),
}

/// The viewer's state.
pub struct ViewerState {
    /// The scene as loaded (its lights, materials and plane are overridden by `edits`).
    pub scene: Scene,
    /// Where it came from.
    pub path: Option<std::path::PathBuf>,
    /// Every file the scene was read from (its own, its buffers and textures), which
    /// saves and snapshots never write over.
    pub files_read: Vec<std::path::PathBuf>,
    /// The current edits.
    pub edits: Edits,
    undo: Vec<Edits>,
    redo: Vec<Edits>,
    /// The camera.
    pub camera: ViewCamera,
    /// The selected light.
    pub selected_light: Option<usize>,
    /// The one light the view is lit by, if one is soloed (a viewing aid: not an edit,
    /// never saved).
    pub solo: Option<usize>,
    /// Messages for the user (load errors, saved files), newest last.
    pub messages: Vec<String>,
    /// Warnings of the last frame (a light in the plane, ...).
    pub frame_warnings: Vec<String>,
    /// Errors shown in a notification until the user dismisses them (each is also in
    /// [`Self::messages`]).
    pub notices: Vec<String>,
    /// Whether there are edits not yet saved.
    pub dirty: bool,
    /// The edits as last saved (or loaded): undoing back to them clears [`Self::dirty`].
    saved_edits: Edits,
    /// A drag gesture's first change was recorded (later ones update in place).
    pub(crate) gesture_active: bool,
    /// The animation timeline (a viewing aid: not an edit, never saved).
    pub playback: crate::playback::Playback,
}

/// Most undo steps kept.
pub const UNDO_LIMIT: usize = 200;

impl ViewerState {
    /// The state for a freshly loaded scene (a scene without lights gets phong's default
    /// key and fill lights).
    #[must_use]
    pub fn new(mut scene: Scene, path: Option<std::path::PathBuf>) -> Self {
        let mut messages = Vec::new();
        if scene.add_default_lights() {
            messages.push(
                "the scene has no lights: added phong's default key and fill lights".to_owned(),
            );
        }
        let defaults = RenderSettings::for_scene(&scene);
        let plane = normalized(scene.shadow_plane).unwrap_or(DVec4::new(0.0, 1.0, 0.0, 0.0));
        let edits = Edits {
            lights: scene.lights.clone(),
            light_model: defaults.light_model,
            shading: defaults.shading,
            color: defaults.color,
            shadows: defaults.shadows,
            show_ground: defaults.show_ground,
            plane,
            materials: scene.materials.iter().map(|m| m.phong).collect(),
            exposure: scene.exposure,
            overrides: crate::overrides::Overrides::default(),
        };
        Self {
            playback: crate::playback::Playback::new(&scene),
            saved_edits: edits.clone(),
            notices: Vec::new(),
            scene,
            files_read: path.iter().cloned().collect(),
            path,
            edits,
            undo: Vec::new(),
            redo: Vec::new(),
            camera: ViewCamera::Orbit {
                orbit: Orbit::default(),
                pan: Vec3::ZERO,
            },
            selected_light: None,
            solo: None,
            messages,
            frame_warnings: Vec::new(),
            dirty: false,
            gesture_active: false,
        }
    }

    /// Applies `change` to the edits as one undoable step; a change that leaves the edits
    /// as they were records nothing. Returns whether anything changed.
    pub fn edit(&mut self, change: impl FnOnce(&mut Edits)) -> bool {
        let mut new = self.edits.clone();
        change(&mut new);
        if new == self.edits {
            return false;
        }
        self.override_animated(&mut new);
        let before = std::mem::replace(&mut self.edits, new);
        self.record(before);
        true
    }

    /// Records `before` as the state to return to on undo (for edits made in place, such
    /// as a widget dragging a value over several frames: call once per gesture).
    pub fn record(&mut self, before: Edits) {
        if self.edits == before {
            return;
        }
        self.undo.push(before);
        if self.undo.len() > UNDO_LIMIT {
            self.undo.remove(0);
        }
        self.redo.clear();
        self.dirty = true;
        self.gesture_active = false;
    }

    /// Undoes the last edit; returns whether there was one.
    pub fn undo(&mut self) -> bool {
        match self.undo.pop() {
            Some(previous) => {
                self.redo.push(std::mem::replace(&mut self.edits, previous));
                self.dirty = self.edits != self.saved_edits;
                true
            }
            None => false,
        }
    }

    /// Redoes the last undone edit; returns whether there was one.
    pub fn redo(&mut self) -> bool {
        match self.redo.pop() {
            Some(next) => {
                self.undo.push(std::mem::replace(&mut self.edits, next));
                self.dirty = self.edits != self.saved_edits;
                true
            }
            None => false,
        }
    }

    /// The edits were saved: they are the state undo returns to as unedited.
    pub fn mark_saved(&mut self) {
        self.saved_edits = self.edits.clone();
        self.dirty = false;
    }

    /// Reports an error: in the messages, and in a notification that stays until
    /// dismissed.
    pub fn report_error(&mut self, text: impl Into<String>) {
        let text = text.into();
        self.messages.push(format!("error: {text}"));
        self.notices.push(text);
    }

    /// Whether undo / redo have something to do.
    #[must_use]
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// See [`ViewerState::can_undo`].
    #[must_use]
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// The scene with the edits applied: what is rendered and saved.
    #[must_use]
    pub fn edited_scene(&self) -> Scene {
        let mut scene = self.scene.clone();
        self.apply_edits(&mut scene);
        scene
    }

    /// `scene` (edited) as the view shows it: with a soloed light, the others off.
    pub fn apply_solo(&self, scene: &mut Scene) {
        if let Some(solo) = self.solo.filter(|&i| i < scene.lights.len()) {
            for (i, light) in scene.lights.iter_mut().enumerate() {
                light.enabled = i == solo;
            }
        }
    }

    /// Writes the edits (lights, shadow plane, materials) into `scene`, a copy of
    /// [`Self::scene`] with earlier edits applied: cheaper than [`Self::edited_scene`]
    /// for a scene with large textures, which it does not copy.
    pub fn apply_edits(&self, scene: &mut Scene) {
        scene.lights.clone_from(&self.edits.lights);
        scene.shadow_plane = self.edits.plane;
        scene.light_model = Some(self.edits.light_model);
        scene.exposure = self.edits.exposure;
        scene.cameras.clone_from(&self.scene.cameras);
        for ((m, original), phong) in scene
            .materials
            .iter_mut()
            .zip(&self.scene.materials)
            .zip(&self.edits.materials)
        {
            // The source values too: a pose of another animation may have changed them.
            m.clone_from(original);
            m.phong = *phong;
            // Edited GL values no longer come from the texture's per-texel mapping.
            m.textures.metallic_roughness = if original.phong == *phong {
                original.textures.metallic_roughness
            } else {
                None
            };
        }
    }

    /// The view of the current camera at an output of `size` pixels (the orbit camera
    /// frames the scene's bounds, or a unit box for an empty scene).
    pub fn view(&self, size: (u32, u32)) -> Result<View, phong_render::RenderError> {
        match self.camera {
            ViewCamera::Orbit { orbit, pan } => {
                let mut bounds = phong_render::camera::scene_bounds(&self.scene);
                bounds.min += pan;
                bounds.max += pan;
                Ok(phong_render::camera::orbit_view(
                    &bounds,
                    orbit,
                    size.0 as f32 / size.1.max(1) as f32,
                ))
            }
            ViewCamera::Scene(index) if !self.scene.animations.is_empty() => {
                // Through the camera as the animation has it now (its node and values).
                let camera = self
                    .playback
                    .posed_cameras(&self.scene)
                    .into_iter()
                    .nth(index)
                    .ok_or_else(|| phong_render::RenderError::Camera {
                        reason: format!("camera {index} does not exist"),
                    })?;
                View::of_camera(&camera, index, size.0 as f32 / size.1.max(1) as f32)
            }
            ViewCamera::Scene(index) => View::new(
                &self.scene,
                phong_render::CameraChoice::Scene(index),
                size.0,
                size.1,
            ),
        }
    }

    /// Ends the current drag gesture: the next edit is a new undo step even if it is
    /// part of a drag (called when no pointer button is down).
    pub fn end_gesture(&mut self) {
        self.gesture_active = false;
    }

    /// Render settings for the edits.
    #[must_use]
    pub fn render_settings(&self) -> RenderSettings {
        RenderSettings {
            shading: self.edits.shading,
            light_model: self.edits.light_model,
            shadows: self.edits.shadows,
            show_ground: self.edits.show_ground,
            color: self.edits.color,
            ..RenderSettings::for_scene(&self.scene)
        }
    }

    /// Adds a light (a white point light above the scene) and selects it.
    pub fn add_light(&mut self) {
        let top = self.new_light_position();
        let index = self.edits.lights.len();
        let light = Light {
            position: top.extend(1.0),
            diffuse: glam::Vec4::new(0.8, 0.8, 0.8, 1.0),
            specular: glam::Vec4::new(0.8, 0.8, 0.8, 1.0),
            ..Light::gl_default(1)
        };
        self.edit(|e| {
            e.lights
                .push(SceneLight::added(Some(format!("light {index}")), light));
        });
        self.selected_light = Some(index);
    }

    /// The centre of the scene's bounds and the radius the orbit camera frames: where the
    /// overlay draws and new lights go, at a size that suits the scene.
    #[must_use]
    pub fn scene_centre_and_radius(&self) -> (Vec3, f32) {
        let bounds = phong_render::camera::scene_bounds(&self.scene);
        (
            (bounds.min + bounds.max) * 0.5,
            phong_render::camera::bounding_radius(&bounds),
        )
    }

    /// Where a new light goes: above the scene's centre and towards the viewer, inside
    /// the bounding sphere the camera frames, so that it shows in the view.
    fn new_light_position(&self) -> Vec3 {
        let (centre, radius) = self.scene_centre_and_radius();
        let (up, towards_eye) = match self.view((16, 9)) {
            Ok(view) => {
                let world_from_view = view.view_from_world.inverse();
                (
                    world_from_view.transform_vector3(Vec3::Y),
                    world_from_view.transform_vector3(Vec3::Z),
                )
            }
            Err(_) => (Vec3::Y, Vec3::Z),
        };
        centre + (up * 0.6 + towards_eye * 0.4).normalize_or(Vec3::Y) * radius * 0.8
    }

    /// Removes light `index`.
    pub fn remove_light(&mut self, index: usize) {
        if index < self.edits.lights.len() {
            self.edit(|e| {
                e.lights.remove(index);
                e.overrides.lights = std::mem::take(&mut e.overrides.lights)
                    .into_iter()
                    .filter(|&i| i != index)
                    .map(|i| if i > index { i - 1 } else { i })
                    .collect();
            });
            self.selected_light = None;
            self.solo = None;
        }
    }

    /// Duplicates light `index` and selects the copy.
    pub fn duplicate_light(&mut self, index: usize) {
        if let Some(light) = self.edits.lights.get(index).cloned() {
            let copy = self.edits.lights.len();
            self.edit(|e| {
                let mut l = light;
                l.name = Some(format!("{} copy", l.name.as_deref().unwrap_or("light")));
                e.lights.push(l);
            });
            self.selected_light = Some(copy);
        }
    }

    /// The shadow plane `(A, B, C, D)` as given, normalised; a zero or non-finite normal
    /// is refused with a message and changes nothing.
    pub fn set_plane(&mut self, plane: DVec4) -> bool {
        match normalized(plane) {
            Some(p) => self.edit(|e| e.plane = p),
            None => {
                self.messages.push(format!(
                    "shadow plane {plane:?} refused: its normal is zero or not finite"
                ));
                false
            }
        }
    }

    /// Preset: the ground under the scene's bounds, facing up.
    pub fn plane_floor(&mut self) -> bool {
        self.set_plane(floor_plane(&self.scene.bounds))
    }

    /// Preset: the wall behind the scene (its far side along -z), facing +z.
    pub fn plane_wall(&mut self) -> bool {
        self.set_plane(wall_plane(&self.scene.bounds))
    }
}

/// The floor preset: the ground under `bounds`, facing up (unit normal).
#[must_use]
pub fn floor_plane(bounds: &phong_scene::Bounds) -> DVec4 {
    bounds.ground_plane()
}

/// The wall preset: the plane behind `bounds` (its far side along -z), facing +z.
#[must_use]
pub fn wall_plane(bounds: &phong_scene::Bounds) -> DVec4 {
    let z = if bounds.is_empty() {
        0.0
    } else {
        f64::from(bounds.min.z)
    };
    DVec4::new(0.0, 0.0, 1.0, -z)
}

/// `plane` scaled to a unit normal ([`phong_core::Plane`]), or `None` when the normal
/// is zero or not finite.
#[must_use]
pub fn normalized(plane: DVec4) -> Option<DVec4> {
    phong_core::Plane::new(plane).ok().map(|p| p.abcd())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> ViewerState {
        let scene: Scene = Scene::from_json(
            r#"{"meshes":[],"instances":[],"materials":[],"images":[],"cameras":[],
                "lights":[],"shadow_plane":[0,2,0,0],
                "bounds":{"min":[-1,0,-1],"max":[1,1,1]}}"#,
        )
        .expect("scene JSON");
        ViewerState::new(scene, None)
    }

    #[test]
    fn edits_applied_in_place_equal_a_freshly_edited_scene() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/fixtures/mr_metal.gltf"
        );
        let mut scene = phong_gltf::open_scene(std::path::Path::new(path), &Default::default())
            .expect("fixture")
            .scene;
        // A per-texel metallic-roughness texture, which a material edit switches off.
        scene.materials[0].textures.metallic_roughness = Some(phong_scene::TextureRef {
            image: 0,
            tex_coord: 0,
            color_space: phong_scene::ColorSpace::Linear,
            wrap: [phong_scene::Wrap::Repeat; 2],
            linear_filter: true,
            transform: None,
        });
        let mut s = ViewerState::new(scene, None);
        let mut kept = s.edited_scene();
        let steps: [fn(&mut Edits); 3] = [
            |e| e.lights[0].gl.diffuse = glam::Vec4::new(0.2, 0.3, 0.4, 1.0),
            |e| e.materials[0].front.shininess = 5.0,
            |e| e.plane = DVec4::new(0.0, 1.0, 0.0, 0.5),
        ];
        for step in steps {
            assert!(s.edit(step));
            s.apply_edits(&mut kept);
            assert_eq!(kept, s.edited_scene());
        }
        assert!(kept.materials[0].textures.metallic_roughness.is_none());
        // Undoing the material edit brings the texture's per-texel mapping back.
        assert!(s.undo() && s.undo());
        s.apply_edits(&mut kept);
        assert_eq!(kept, s.edited_scene());
        assert!(kept.materials[0].textures.metallic_roughness.is_some());
    }

    #[test]
    fn edits_undo_and_redo() {
        let mut s = state();
        assert_eq!(s.edits.lights.len(), 2, "default key and fill lights");
        assert!(!s.can_undo());
        s.add_light();
        assert_eq!(s.edits.lights.len(), 3);
        assert!(s.edit(|e| e.light_model.local_viewer = true));
        assert!(
            !s.edit(|e| e.light_model.local_viewer = true),
            "no change, no step"
        );
        assert!(s.undo());
        assert!(!s.edits.light_model.local_viewer);
        assert!(s.undo());
        assert_eq!(s.edits.lights.len(), 2);
        assert!(!s.undo());
        assert!(s.redo());
        assert_eq!(s.edits.lights.len(), 3);
        s.duplicate_light(2);
        assert_eq!(s.edits.lights.len(), 4);
        assert!(!s.can_redo(), "a new edit clears redo");
        s.remove_light(0);
        assert_eq!(s.edits.lights.len(), 3);
    }

    #[test]
    fn the_plane_stays_normalised_and_zero_normals_are_refused() {
        let mut s = state();
        assert_eq!(s.edits.plane, DVec4::new(0.0, 1.0, 0.0, 0.0));
        assert!(s.set_plane(DVec4::new(0.0, 0.0, 2.0, -4.0)));
        assert_eq!(s.edits.plane, DVec4::new(0.0, 0.0, 1.0, -2.0));
        assert!(!s.set_plane(DVec4::new(0.0, 0.0, 0.0, 1.0)));
        assert!(!s.set_plane(DVec4::new(f64::NAN, 1.0, 0.0, 1.0)));
        assert_eq!(s.edits.plane, DVec4::new(0.0, 0.0, 1.0, -2.0));
        assert!(s.plane_floor());
        assert_eq!(s.edits.plane, DVec4::new(0.0, 1.0, 0.0, 0.0));
        assert!(s.plane_wall());
        assert_eq!(s.edits.plane, DVec4::new(0.0, 0.0, 1.0, 1.0));
    }
}
