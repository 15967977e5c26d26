//! A light-edit document (`phong_format::LightEdits`: `--lights EDITS.json`, the fuzzed
//! light-edit JSON) applied to a scene's lights.

use phong_core::LightModel;
use phong_format::{EditableLight, FormatError, LightEdits};

use crate::{Scene, SceneLight, SceneLimits};

impl Scene {
    /// Applies `edits` to this scene's lights and to `light_model`: edited lights keep
    /// their names and source values, new ones are added as `added light K`, up to
    /// [`SceneLimits::DEFAULT`]'s light limit. On an error nothing is changed.
    pub fn apply_light_edits(
        &mut self,
        edits: LightEdits,
        light_model: &mut LightModel,
    ) -> Result<(), FormatError> {
        let mut lights: Vec<EditableLight> = self
            .lights
            .iter()
            .map(|l| EditableLight {
                light: l.gl,
                enabled: l.enabled,
                casts_shadows: l.casts_shadows,
            })
            .collect();
        edits.apply(&mut lights, light_model)?;
        let limit = SceneLimits::DEFAULT.max_lights;
        if lights.len() > limit {
            return Err(FormatError::Json {
                path: "lights".to_owned(),
                message: format!(
                    "the edits make {} lights, over the limit of {limit}",
                    lights.len()
                ),
            });
        }
        for (k, edited) in lights.into_iter().enumerate() {
            match self.lights.get_mut(k) {
                Some(l) => {
                    l.gl = edited.light;
                    l.enabled = edited.enabled;
                    l.casts_shadows = edited.casts_shadows;
                }
                None => self.lights.push(SceneLight {
                    enabled: edited.enabled,
                    casts_shadows: edited.casts_shadows,
                    ..SceneLight::added(Some(format!("added light {k}")), edited.light)
                }),
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edits_change_existing_lights_and_add_new_ones() {
        let mut scene = Scene::empty();
        scene.add_default_lights();
        let before = scene.lights.len();
        let name = scene.lights[0].name.clone();
        let edits = LightEdits::parse(
            r#"{"lights": [{"index": 0, "enabled": false},
                           {"index": 1, "casts_shadows": true},
                           {"position": [0, 2, 0, 1]}]}"#,
        )
        .expect("parse");
        let mut model = LightModel::GL_DEFAULT;
        scene.apply_light_edits(edits, &mut model).expect("apply");
        assert!(!scene.lights[0].enabled);
        assert!(
            scene.lights[1].casts_shadows,
            "the default fill made to cast"
        );
        assert_eq!(scene.lights[0].name, name);
        assert_eq!(scene.lights.len(), before + 1);
        assert_eq!(
            scene.lights[before].name.as_deref(),
            Some(format!("added light {before}").as_str())
        );
    }

    /// `--lights` may not take a scene past the light limit that files keep to.
    #[test]
    fn edits_cannot_pass_the_light_limit() {
        let mut scene = Scene::empty();
        let limit = SceneLimits::DEFAULT.max_lights;
        let added = vec![r#"{"position": [0, 2, 0, 1]}"#; limit + 1].join(",");
        let edits = LightEdits::parse(&format!(r#"{{"lights": [{added}]}}"#)).expect("parse");
        let mut model = LightModel::GL_DEFAULT;
        let error = scene
            .apply_light_edits(edits, &mut model)
            .expect_err("over the limit")
            .to_string();
        assert!(
            error.contains(&format!(
                "the edits make {} lights, over the limit of {limit}",
                limit + 1
            )),
            "{error}"
        );
        assert!(scene.lights.is_empty());
    }

    #[test]
    fn a_refused_edit_changes_nothing() {
        let mut scene = Scene::empty();
        scene.add_default_lights();
        let lights = scene.lights.clone();
        let edits =
            LightEdits::parse(r#"{"lights": [{"index": 9, "enabled": false}]}"#).expect("parse");
        let mut model = LightModel::GL_DEFAULT;
        assert!(scene.apply_light_edits(edits, &mut model).is_err());
        assert_eq!(scene.lights, lights);
    }
}
