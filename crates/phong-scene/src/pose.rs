//! Posing a scene: the node hierarchy its instances, lights and cameras were placed by
//! (kept for scenes with animations), the world transforms an animation gives at a time,
//! and the scene moved to them.
//!
//! A glTF node's local transform is `T * R * S`, or a matrix; a node's world transform
//! is its parent's world times its local (glTF 2.0 section 3.5.3). An animated channel
//! replaces one of T, R or S for the time being; a node given as a matrix is decomposed
//! first (the specification forbids animating such a node; phong does what it can).
//! The hierarchy is kept as it was walked: a node reached by several paths (a file that
//! shares nodes between parents) has one [`Placement`] per path.

use glam::{Mat3, Mat4, Quat, Vec3};
use phong_core::Light;
use serde::{Deserialize, Serialize};

use crate::animation::{Animation, AnimationTarget, NodeProperty};
use crate::pointer::Property;
use crate::{Instance, Scene};

/// A node's transform relative to its parent.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum LocalTransform {
    /// Translation, rotation (unit quaternion) and scale: `T * R * S`.
    Trs {
        /// Translation.
        translation: Vec3,
        /// Rotation.
        rotation: Quat,
        /// Scale.
        scale: Vec3,
    },
    /// A matrix (column-major, as glTF's `matrix`).
    Matrix {
        /// The matrix.
        matrix: Mat4,
    },
}

impl LocalTransform {
    /// The transform as a matrix.
    #[must_use]
    pub fn matrix(&self) -> Mat4 {
        match *self {
            LocalTransform::Trs {
                translation,
                rotation,
                scale,
            } => Mat4::from_scale_rotation_translation(scale, rotation, translation),
            LocalTransform::Matrix { matrix } => matrix,
        }
    }

    /// Translation, rotation and scale (a matrix decomposed).
    #[must_use]
    pub fn trs(&self) -> (Vec3, Quat, Vec3) {
        match *self {
            LocalTransform::Trs {
                translation,
                rotation,
                scale,
            } => (translation, rotation, scale),
            LocalTransform::Matrix { matrix } => {
                let (scale, rotation, translation) = matrix.to_scale_rotation_translation();
                (translation, rotation, scale)
            }
        }
    }
}

/// A node as the hierarchy reached it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Placement {
    /// The node's index in the file (what animation channels name).
    pub node: usize,
    /// The placement of its parent (an earlier one), `None` for a root.
    pub parent: Option<usize>,
    /// Its transform at rest.
    pub rest: LocalTransform,
}

/// The node hierarchy a scene was placed by; instances, lights and cameras name their
/// placement.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Hierarchy {
    /// Placements, parents before their children.
    pub placements: Vec<Placement>,
}

impl Hierarchy {
    /// Why the hierarchy does not fit `scene`, if it does not: a parent that is not an
    /// earlier placement, a rest transform (local, or world down its parents) that is
    /// not finite, or an instance, light or camera that names no placement. The error is `(path, problem)`, the path from the
    /// scene's root.
    pub fn check(&self, scene: &Scene) -> Result<(), (String, String)> {
        for (p, placement) in self.placements.iter().enumerate() {
            let path = format!("hierarchy.placements[{p}]");
            if placement.parent.is_some_and(|parent| parent >= p) {
                return Err((
                    format!("{path}.parent"),
                    "is not an earlier placement".to_owned(),
                ));
            }
            let finite = match placement.rest {
                LocalTransform::Trs {
                    translation,
                    rotation,
                    scale,
                } => translation.is_finite() && rotation.is_finite() && scale.is_finite(),
                LocalTransform::Matrix { matrix } => matrix.is_finite(),
            };
            if !finite {
                return Err((format!("{path}.rest"), "is not finite".to_owned()));
            }
        }
        // Finite parts can still multiply past f32 down a chain of parents.
        if let Some(p) = self
            .pose(None, 0.0)
            .worlds
            .iter()
            .position(|w| !w.is_finite())
        {
            return Err((
                format!("hierarchy.placements[{p}]"),
                "its world transform at rest is not finite".to_owned(),
            ));
        }
        let placed = scene
            .instances
            .iter()
            .enumerate()
            .map(|(i, x)| (format!("instances[{i}]"), x.placement))
            .chain(
                scene
                    .lights
                    .iter()
                    .enumerate()
                    .map(|(i, x)| (format!("lights[{i}]"), x.placement)),
            )
            .chain(
                scene
                    .cameras
                    .iter()
                    .enumerate()
                    .map(|(i, x)| (format!("cameras[{i}]"), x.placement)),
            );
        for (path, placement) in placed {
            if placement.is_some_and(|p| p >= self.placements.len()) {
                return Err((
                    format!("{path}.placement"),
                    format!("names no placement ({} placements)", self.placements.len()),
                ));
            }
        }
        Ok(())
    }

    /// The world transform of every placement with `animation` at `time_s` (`None`:
    /// at rest). A world transform that comes out non-finite (animated scales that
    /// overflow) is left at rest, and counted in [`Pose::kept_at_rest`].
    #[must_use]
    pub fn pose(&self, animation: Option<&Animation>, time_s: f32) -> Pose {
        // Per file node: its first placement, and its T, R and S at this time where a
        // channel animates it; every other node stays at rest.
        let nodes = self
            .placements
            .iter()
            .map(|p| p.node + 1)
            .max()
            .unwrap_or(0);
        let mut first_placement: Vec<Option<usize>> = vec![None; nodes];
        for (i, placement) in self.placements.iter().enumerate() {
            first_placement[placement.node].get_or_insert(i);
        }
        let mut animated: Vec<Option<(Vec3, Quat, Vec3)>> = vec![None; nodes];
        let mut weights: Vec<Option<Vec<f32>>> = vec![None; nodes];
        let mut values = Vec::new();
        for channel in animation.iter().flat_map(|a| &a.channels) {
            let (node, property) = match channel.target.property() {
                Some(Property::Node { node, property }) => (node, property),
                Some(other) => {
                    values.push((other, channel.sampler.sample(time_s)));
                    continue;
                }
                None => continue,
            };
            let Some(&Some(first)) = first_placement.get(node) else {
                continue;
            };
            let value = channel.sampler.sample(time_s);
            if property == NodeProperty::Weights {
                weights[node] = Some(value);
                continue;
            }
            let trs = animated[node].get_or_insert_with(|| self.placements[first].rest.trs());
            match property {
                NodeProperty::Translation => trs.0 = Vec3::from_slice(&value),
                NodeProperty::Rotation => trs.1 = Quat::from_slice(&value),
                NodeProperty::Scale => trs.2 = Vec3::from_slice(&value),
                NodeProperty::Weights => {}
            }
        }
        let mut worlds: Vec<Mat4> = Vec::with_capacity(self.placements.len());
        let mut rest_worlds: Vec<Mat4> = Vec::with_capacity(self.placements.len());
        let mut kept_at_rest = 0;
        let mut moves: Vec<bool> = Vec::with_capacity(self.placements.len());
        for placement in &self.placements {
            let parent_moves = placement.parent.is_some_and(|p| moves[p]);
            moves.push(parent_moves || animated[placement.node].is_some());
            let rest_local = placement.rest.matrix();
            let local = animated[placement.node].map_or(rest_local, |(t, r, s)| {
                Mat4::from_scale_rotation_translation(s, r, t)
            });
            let (parent, rest_parent) = placement
                .parent
                .map_or((Mat4::IDENTITY, Mat4::IDENTITY), |p| {
                    (worlds[p], rest_worlds[p])
                });
            let rest_world = rest_parent * rest_local;
            let mut world = parent * local;
            if !world.is_finite() {
                world = rest_world;
                kept_at_rest += 1;
            }
            worlds.push(world);
            rest_worlds.push(rest_world);
        }
        Pose {
            worlds,
            moves,
            weights,
            values,
            kept_at_rest,
        }
    }
}

/// World transforms, one per [`Placement`].
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    /// Per placement, node to world.
    pub worlds: Vec<Mat4>,
    /// Per placement, whether the animation moves it (animates its node or an
    /// ancestor): [`Scene::set_pose`] moves only those, so that edits of what the
    /// animation does not move (a light the viewer dragged) stay.
    pub moves: Vec<bool>,
    /// Per node of the file, its morph target weights where the animation sets them.
    pub weights: Vec<Option<Vec<f32>>>,
    /// The other animated values (lights, materials, cameras, mesh weights) at this
    /// time, for [`Scene::set_animated_values`].
    pub values: Vec<(Property, Vec<f32>)>,
    /// Placements whose animated world transform was not finite, left at rest.
    pub kept_at_rest: usize,
}

impl Pose {
    /// The world transform of `placement` where this pose moves it; `None` where it
    /// does not (or for no placement).
    #[must_use]
    pub fn moved_world(&self, placement: Option<usize>) -> Option<&Mat4> {
        placement
            .filter(|&p| self.moves.get(p) == Some(&true))
            .and_then(|p| self.worlds.get(p))
    }
}

impl AnimationTarget {
    /// The node and node property the target animates: a channel's node target, or a
    /// KHR_animation_pointer to `/nodes/N/translation` (`rotation`, `scale`, `weights`).
    #[must_use]
    pub fn node_property(&self) -> Option<(usize, NodeProperty)> {
        match self.property()? {
            Property::Node { node, property } => Some((node, property)),
            _ => None,
        }
    }
}

impl Instance {
    /// Places the instance by `world_from_local`: its normal matrix (the inverse
    /// transpose of the linear part; the linear part itself when singular) and winding.
    pub fn set_world(&mut self, world_from_local: Mat4) {
        let linear = Mat3::from_mat4(world_from_local);
        let det = linear.determinant();
        self.world_from_local = world_from_local;
        self.normal_matrix = if det == 0.0 {
            linear
        } else {
            linear.inverse().transpose()
        };
        self.flips_winding = det < 0.0;
    }
}

/// Places a GL light by the frame of the node that carries it (glTF lights shine down
/// their node's -z): a directional light's position is the direction towards it (w = 0);
/// a point or spot light sits at the node's origin, and a spot points down its -z. The
/// frame's scale is ignored.
pub fn place_light(light: &mut Light, world_from_light: Mat4) {
    let axis = world_from_light
        .transform_vector3(Vec3::NEG_Z)
        .normalize_or(Vec3::NEG_Z);
    if light.is_directional() {
        light.position = (-axis).extend(0.0);
    } else {
        light.position = world_from_light.transform_point3(Vec3::ZERO).extend(1.0);
        if light.spot_cutoff != 180.0 {
            light.spot_direction = axis;
        }
    }
}

impl Scene {
    /// The animation a name or index picks: `None` when the scene has none by that name
    /// or index. An index is tried first.
    #[must_use]
    pub fn find_animation(&self, name_or_index: &str) -> Option<usize> {
        if let Ok(index) = name_or_index.parse::<usize>() {
            return (index < self.animations.len()).then_some(index);
        }
        self.animations
            .iter()
            .position(|a| a.name.as_deref() == Some(name_or_index))
    }

    /// Moves the instances, lights and cameras that `pose` (from this scene's
    /// [`Hierarchy::pose`]) moves, and sets the light, material and camera values it
    /// animates; the others (what the animation leaves alone, lights phong added) stay
    /// as they are.
    pub fn set_pose(&mut self, pose: &Pose) {
        self.set_animated_values(&pose.values);
        let world = |placement: Option<usize>| pose.moved_world(placement);
        for instance in &mut self.instances {
            if let Some(w) = world(instance.placement) {
                instance.set_world(*w);
            }
        }
        for light in &mut self.lights {
            if let Some(w) = world(light.placement) {
                place_light(&mut light.gl, *w);
            }
        }
        for camera in &mut self.cameras {
            if let Some(w) = world(camera.placement) {
                camera.world_from_camera = *w;
            }
        }
    }

    /// The scene at `time_s` of animation `animation` (an index into
    /// [`Scene::animations`]; past the end: the rest pose): its hierarchy posed and
    /// applied. Returns the pose (for [`Scene::deformed`]); `None` without a hierarchy.
    pub fn pose_at(&mut self, animation: usize, time_s: f32) -> Option<Pose> {
        let hierarchy = self.hierarchy.as_ref()?;
        let pose = hierarchy.pose(self.animations.get(animation), time_s);
        self.set_pose(&pose);
        Some(pose)
    }

    /// The rest pose (no animation); `None` without a hierarchy.
    #[must_use]
    pub fn rest_pose(&self) -> Option<Pose> {
        Some(self.hierarchy.as_ref()?.pose(None, 0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::animation::{Channel, Interpolation, Sampler};

    fn trs(translation: Vec3, rotation: Quat) -> LocalTransform {
        LocalTransform::Trs {
            translation,
            rotation,
            scale: Vec3::ONE,
        }
    }

    /// Node 0 (root) at x = 1 with node 1 under it at y = 2; node 0 turns about +y from
    /// 0 to 90 degrees over 1 s.
    fn two_nodes() -> (Hierarchy, Animation) {
        let hierarchy = Hierarchy {
            placements: vec![
                Placement {
                    node: 0,
                    parent: None,
                    rest: trs(Vec3::X, Quat::IDENTITY),
                },
                Placement {
                    node: 1,
                    parent: Some(0),
                    rest: trs(Vec3::new(0.0, 2.0, 1.0), Quat::IDENTITY),
                },
            ],
        };
        let quarter = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
        let animation = Animation {
            name: Some("turn".to_owned()),
            channels: vec![Channel {
                target: AnimationTarget::Node {
                    node: 0,
                    property: NodeProperty::Rotation,
                },
                sampler: Sampler {
                    interpolation: Interpolation::Linear,
                    times_s: vec![0.0, 1.0],
                    components: 4,
                    values: [Quat::IDENTITY.to_array(), quarter.to_array()].concat(),
                    rotation: true,
                },
            }],
        };
        (hierarchy, animation)
    }

    #[test]
    fn a_child_follows_its_animated_parent() {
        let (hierarchy, animation) = two_nodes();
        let rest = hierarchy.pose(None, 0.0);
        assert_eq!(rest.moves, [false, false]);
        assert!(
            rest.worlds[1]
                .transform_point3(Vec3::ZERO)
                .abs_diff_eq(Vec3::new(1.0, 2.0, 1.0), 1e-6)
        );
        let pose = hierarchy.pose(Some(&animation), 1.0);
        assert_eq!(pose.moves, [true, true]);
        // The child's offset (0, 2, 1) turned 90 degrees about +y is (1, 2, 0), after the
        // parent's own translation (1, 0, 0).
        let child = pose.worlds[1].transform_point3(Vec3::ZERO);
        assert!(child.abs_diff_eq(Vec3::new(2.0, 2.0, 0.0), 1e-6), "{child}");
        // Half way: 45 degrees.
        let half = hierarchy.pose(Some(&animation), 0.5).worlds[1].transform_point3(Vec3::ZERO);
        let s = std::f32::consts::FRAC_1_SQRT_2;
        assert!(half.abs_diff_eq(Vec3::new(1.0 + s, 2.0, s), 1e-6), "{half}");
    }

    #[test]
    fn a_matrix_node_is_decomposed_when_animated_and_kept_exactly_when_not() {
        let sheared = Mat4::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 3.0, 0.0, 0.0, 1.0,
        ]);
        let hierarchy = Hierarchy {
            placements: vec![Placement {
                node: 0,
                parent: None,
                rest: LocalTransform::Matrix { matrix: sheared },
            }],
        };
        assert_eq!(hierarchy.pose(None, 0.0).worlds[0], sheared);
        let (_, animation) = two_nodes();
        let pose = hierarchy.pose(Some(&animation), 0.0);
        // Decomposed: the translation survives.
        assert!(
            pose.worlds[0]
                .transform_point3(Vec3::ZERO)
                .abs_diff_eq(Vec3::new(3.0, 0.0, 0.0), 1e-6)
        );
    }

    #[test]
    fn a_shared_node_moves_on_every_path() {
        // Node 1 placed under node 0 and under node 2 (a file that shares it).
        let (mut hierarchy, animation) = two_nodes();
        hierarchy.placements.push(Placement {
            node: 2,
            parent: None,
            rest: trs(Vec3::new(0.0, 0.0, -5.0), Quat::IDENTITY),
        });
        hierarchy.placements.push(Placement {
            node: 1,
            parent: Some(2),
            rest: trs(Vec3::new(0.0, 2.0, 1.0), Quat::IDENTITY),
        });
        let pose = hierarchy.pose(Some(&animation), 1.0);
        assert_eq!(pose.moves, [true, true, false, false]);
        let other = pose.worlds[3].transform_point3(Vec3::ZERO);
        assert!(other.abs_diff_eq(Vec3::new(0.0, 2.0, -4.0), 1e-6));
    }

    #[test]
    fn an_overflowing_transform_stays_at_rest() {
        let (hierarchy, mut animation) = two_nodes();
        animation.channels.push(Channel {
            target: AnimationTarget::Pointer {
                pointer: "/nodes/0/scale".to_owned(),
            },
            sampler: Sampler {
                interpolation: Interpolation::Step,
                times_s: vec![0.0],
                components: 3,
                values: vec![3.0e38; 3],
                rotation: false,
            },
        });
        let pose = hierarchy.pose(Some(&animation), 0.0);
        // The root's scale is finite; its child's world (2 * 3e38) is not.
        assert_eq!(pose.kept_at_rest, 1);
        assert!(pose.worlds.iter().all(Mat4::is_finite));
    }

    #[test]
    fn pointers_to_node_properties_are_node_channels() {
        let target = |p: &str| {
            AnimationTarget::Pointer {
                pointer: p.to_owned(),
            }
            .node_property()
        };
        assert_eq!(
            target("/nodes/3/rotation"),
            Some((3, NodeProperty::Rotation))
        );
        assert_eq!(target("/nodes/3/rotation/x"), None);
        assert_eq!(target("/nodes/x/scale"), None);
        assert_eq!(target("/materials/0/emissiveFactor"), None);
    }

    #[test]
    fn a_hierarchy_that_does_not_fit_the_scene_is_named() {
        let (mut hierarchy, _) = two_nodes();
        let scene = Scene::empty();
        assert_eq!(hierarchy.check(&scene), Ok(()));
        hierarchy.placements[0].parent = Some(1);
        let (path, problem) = hierarchy.check(&scene).expect_err("refused");
        assert_eq!(path, "hierarchy.placements[0].parent");
        assert!(problem.contains("earlier"), "{problem}");
        let (mut hierarchy, _) = two_nodes();
        let mut scene = Scene::empty();
        scene.add_default_lights();
        scene.lights[1].placement = Some(7);
        let (path, _) = hierarchy.check(&scene).expect_err("refused");
        assert_eq!(path, "lights[1].placement");
        hierarchy.placements[1].rest = LocalTransform::Matrix {
            matrix: Mat4::from_scale(Vec3::splat(f32::NAN)),
        };
        let (path, _) = hierarchy.check(&Scene::empty()).expect_err("refused");
        assert_eq!(path, "hierarchy.placements[1].rest");
    }

    #[test]
    fn a_light_is_placed_by_its_node_frame() {
        let frame = Mat4::from_rotation_translation(
            Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2),
            Vec3::new(1.0, 4.0, 0.0),
        );
        // -z turned -90 degrees about x points down.
        let mut spot = Light {
            position: glam::Vec4::W,
            spot_cutoff: 30.0,
            ..Light::GL_LIGHT_OTHER
        };
        place_light(&mut spot, frame * Mat4::from_scale(Vec3::splat(3.0)));
        assert_eq!(spot.position, glam::Vec4::new(1.0, 4.0, 0.0, 1.0));
        assert!(spot.spot_direction.abs_diff_eq(Vec3::NEG_Y, 1e-6));
        let mut sun = Light::GL_LIGHT_OTHER;
        place_light(&mut sun, frame);
        assert!(
            sun.position.abs_diff_eq(glam::Vec4::Y, 1e-6),
            "towards the light"
        );
    }
}
