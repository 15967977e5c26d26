//! Animation playback: which animation plays (one, or all of them at once), the time,
//! speed and looping, and the scene posed at that time. GPU-free; the viewer's timeline
//! panel drives it and the renderer draws the pose.

use phong_scene::animation::Animation;
use phong_scene::pointer::Property;
use phong_scene::pose::Pose;
use phong_scene::{Scene, SceneLight, SceneMaterial};

/// Where the timeline stands.
#[derive(Clone, Debug, PartialEq)]
pub struct Playback {
    /// The animation that plays: an index into the scene's, or `None` for all at once.
    pub animation: Option<usize>,
    /// The time in the animation, seconds.
    pub time_s: f32,
    /// Whether time advances.
    pub playing: bool,
    /// Seconds of animation a second of wall time.
    pub speed: f32,
    /// Whether it starts again at the end (else it stops there).
    pub looping: bool,
    /// Every animation's channels together, for "all".
    all: Animation,
}

/// The speeds the timeline offers.
pub const SPEED_RANGE: std::ops::RangeInclusive<f32> = 0.05..=8.0;

impl Playback {
    /// The timeline of `scene`: all its animations, at 0 s, paused, at speed 1, looping.
    #[must_use]
    pub fn new(scene: &Scene) -> Self {
        Self {
            animation: None,
            time_s: 0.0,
            playing: false,
            speed: 1.0,
            looping: true,
            all: Animation {
                name: Some("all".to_owned()),
                channels: scene
                    .animations
                    .iter()
                    .flat_map(|a| a.channels.iter().cloned())
                    .collect(),
            },
        }
    }

    /// The animation being played (all of them as one, or the chosen one).
    fn current<'a>(&'a self, scene: &'a Scene) -> &'a Animation {
        self.animation
            .and_then(|i| scene.animations.get(i))
            .unwrap_or(&self.all)
    }

    /// The length of what plays, seconds.
    #[must_use]
    pub fn duration_s(&self, scene: &Scene) -> f32 {
        self.current(scene).duration_s()
    }

    /// Advances the time by `dt_s` of wall time (at the speed), when playing: past the
    /// end it wraps when looping, else it stops at the end.
    pub fn advance(&mut self, dt_s: f32, scene: &Scene) {
        if !self.playing || !dt_s.is_finite() || dt_s <= 0.0 {
            return;
        }
        let duration_s = self.duration_s(scene);
        if duration_s <= 0.0 {
            self.time_s = 0.0;
            return;
        }
        let t = self.time_s + dt_s * self.speed.clamp(*SPEED_RANGE.start(), *SPEED_RANGE.end());
        if t <= duration_s {
            self.time_s = t;
        } else if self.looping {
            self.time_s = t.rem_euclid(duration_s);
        } else {
            self.time_s = duration_s;
            self.playing = false;
        }
    }

    /// Play or pause; playing from the end of a non-looping run starts again.
    pub fn toggle(&mut self, scene: &Scene) {
        self.playing = !self.playing;
        if self.playing && !self.looping && self.time_s >= self.duration_s(scene) {
            self.time_s = 0.0;
        }
    }

    /// Poses `scene` (which must be the one this timeline was made for) at the current
    /// time; `None` for a scene without a hierarchy.
    pub fn pose(&self, scene: &mut Scene) -> Option<Pose> {
        let hierarchy = scene.hierarchy.as_ref()?;
        let pose = hierarchy.pose(Some(self.current(scene)), self.time_s);
        scene.set_pose(&pose);
        Some(pose)
    }

    /// The pose at the current time; `None` for a scene without a hierarchy.
    fn current_pose(&self, scene: &Scene) -> Option<Pose> {
        Some(
            scene
                .hierarchy
                .as_ref()?
                .pose(Some(self.current(scene)), self.time_s),
        )
    }

    /// `lights` (the scene's, edited) as the current pose shows them: placed where it
    /// puts them and with the values it animates, mapped at `exposure` (the view's
    /// light handles and the lights panel show these, as the lighting does).
    #[must_use]
    pub fn posed_lights(
        &self,
        scene: &Scene,
        lights: &[SceneLight],
        exposure: f32,
    ) -> Vec<SceneLight> {
        let mut out = lights.to_vec();
        if let Some(pose) = self.current_pose(scene) {
            phong_scene::animated_values::animate_lights(&mut out, &pose.values, exposure);
            for light in &mut out {
                if let Some(world) = pose.moved_world(light.placement) {
                    phong_scene::pose::place_light(&mut light.gl, *world);
                }
            }
        }
        out
    }

    /// The scene's materials with the values the current pose animates.
    #[must_use]
    pub fn posed_materials(&self, scene: &Scene) -> Vec<SceneMaterial> {
        let mut out = scene.materials.clone();
        if let Some(pose) = self.current_pose(scene) {
            phong_scene::animated_values::animate_materials(&mut out, &pose.values);
        }
        out
    }

    /// The scene's cameras as the current pose has them: placed by their nodes, with the
    /// values it animates.
    #[must_use]
    pub fn posed_cameras(&self, scene: &Scene) -> Vec<phong_scene::Camera> {
        let mut cameras = scene.cameras.clone();
        if let Some(pose) = self.current_pose(scene) {
            phong_scene::animated_values::animate_cameras(&mut cameras, &pose.values);
            for camera in &mut cameras {
                if let Some(world) = pose.moved_world(camera.placement) {
                    camera.world_from_camera = *world;
                }
            }
        }
        cameras
    }

    /// Per light of `lights`, whether what plays animates it: moves its node, or sets
    /// its values through pointers.
    #[must_use]
    pub fn animated_lights(&self, scene: &Scene, lights: &[SceneLight]) -> Vec<bool> {
        let Some(pose) = self.current_pose(scene) else {
            return vec![false; lights.len()];
        };
        lights
            .iter()
            .map(|l| {
                pose.moved_world(l.placement).is_some()
                    || l.file_light.is_some_and(|f| {
                        pose.values
                            .iter()
                            .any(|(p, _)| matches!(p, Property::Light { light, .. } if *light == f))
                    })
            })
            .collect()
    }

    /// Per material of the scene, whether what plays animates its values.
    #[must_use]
    pub fn animated_materials(&self, scene: &Scene) -> Vec<bool> {
        let mut animated = vec![false; scene.materials.len()];
        for channel in &self.current(scene).channels {
            if let Some(Property::Material { material, .. }) = channel.target.property()
                && let Some(a) = animated.get_mut(material)
            {
                *a = true;
            }
        }
        animated
    }

    /// What the view's redraw depends on: the animation and the time.
    #[must_use]
    pub fn key(&self) -> (Option<usize>, u32) {
        (self.animation, self.time_s.to_bits())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use phong_scene::animation::{AnimationTarget, Channel, Interpolation, NodeProperty, Sampler};

    fn animation(node: usize, end_s: f32) -> Animation {
        Animation {
            name: None,
            channels: vec![Channel {
                target: AnimationTarget::Node {
                    node,
                    property: NodeProperty::Translation,
                },
                sampler: Sampler {
                    interpolation: Interpolation::Linear,
                    times_s: vec![0.0, end_s],
                    components: 3,
                    values: vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
                    rotation: false,
                },
            }],
        }
    }

    fn scene() -> Scene {
        let mut scene = Scene::empty();
        scene.animations = vec![animation(0, 2.0), animation(1, 3.0)];
        scene
    }

    #[test]
    fn all_animations_play_as_one_for_the_longest_duration() {
        let scene = scene();
        let mut playback = Playback::new(&scene);
        assert_eq!(playback.duration_s(&scene), 3.0);
        playback.animation = Some(0);
        assert_eq!(playback.duration_s(&scene), 2.0);
    }

    #[test]
    fn time_advances_at_the_speed_and_loops_or_stops() {
        let scene = scene();
        let mut playback = Playback::new(&scene);
        playback.advance(1.0, &scene);
        assert_eq!(playback.time_s, 0.0, "paused");
        playback.toggle(&scene);
        playback.speed = 2.0;
        playback.advance(1.0, &scene);
        assert_eq!(playback.time_s, 2.0);
        playback.advance(1.0, &scene);
        assert!((playback.time_s - 1.0).abs() < 1e-6, "wrapped past 3 s");
        playback.looping = false;
        playback.advance(5.0, &scene);
        assert_eq!(playback.time_s, 3.0);
        assert!(!playback.playing, "stopped at the end");
        playback.toggle(&scene);
        assert_eq!(
            playback.time_s, 0.0,
            "playing again from the end starts over"
        );
        playback.advance(f32::NAN, &scene);
        assert_eq!(playback.time_s, 0.0);
    }
}
