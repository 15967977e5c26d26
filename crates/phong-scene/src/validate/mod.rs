//! What every consumer of a [`Scene`] (the renderer, the converters, the viewer) may rely
//! on: indices in range, attribute arrays as long as their positions, finite numbers,
//! legal GL parameters, and counts within [`SceneLimits`]. The glTF importer builds
//! scenes that satisfy it; a scene read from phong's JSON is checked with
//! [`Scene::validate`] before anything uses it, so that a hand-edited or hostile file
//! gets one error naming the field instead of a panic or a NaN picture.

use glam::Mat4;
use phong_core::{Plane, ValidationError};

use crate::Scene;

mod appearance;
mod geometry;

use appearance::{check_camera, check_image, check_light, check_material};
use geometry::{check_deformation, check_instance, check_primitive, check_world_extent};

/// Counts a scene may hold. Each bounds memory or time linearly: a light costs every
/// fragment; an instance costs its triangles and a draw per primitive of its mesh
/// (about 5 KB of draw records and recorded commands with shadows on lavapipe,
/// measured: a snapshot of 200,000 one-triangle instances peaked at 989 MB and 12 s),
/// so 2^17 instances or draws stay within 1 GiB; a primitive costs its own buffers on
/// the device besides (50,000 one-triangle primitives drawn once each peaked at 836 MB),
/// so 2^15 of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SceneLimits {
    /// Most lights (enabled or not).
    pub max_lights: usize,
    /// Most instances (meshes placed by nodes).
    pub max_instances: usize,
    /// Most primitives, over all meshes.
    pub max_primitives: usize,
    /// Most draws: every instance counting its mesh's primitives.
    pub max_draws: u64,
    /// Most triangles drawn, every instance counting its mesh's.
    pub max_drawn_triangles: u64,
}

impl SceneLimits {
    /// phong's defaults: 4,096 lights, 2^17 instances, 2^15 primitives, 2^17 draws,
    /// 2^28 drawn triangles.
    pub const DEFAULT: Self = Self {
        max_lights: 4096,
        max_instances: 1 << 17,
        max_primitives: 1 << 15,
        max_draws: 1 << 17,
        max_drawn_triangles: 1 << 28,
    };
}

impl Default for SceneLimits {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A scene that breaks [`Scene::validate`]'s rules: `path` names the field in the scene
/// JSON's names (`meshes[2].primitives[0].indices[7]`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{path}: {problem}")]
pub struct SceneError {
    /// The offending field.
    pub path: String,
    /// What is wrong with it.
    pub problem: String,
}

impl SceneError {
    fn new(path: impl Into<String>, problem: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            problem: problem.into(),
        }
    }
}

impl From<ValidationError> for SceneError {
    fn from(e: ValidationError) -> Self {
        let path = e.path().to_owned();
        let full = e.to_string();
        let problem = full
            .strip_prefix(&format!("{path}: "))
            .unwrap_or(&full)
            .to_owned();
        Self { path, problem }
    }
}

type Checked = Result<(), SceneError>;

impl Scene {
    /// Checks the whole scene against the rules above and `limits`; the first problem
    /// found is returned.
    pub fn validate(&self, limits: &SceneLimits) -> Checked {
        check_count("lights", self.lights.len(), limits.max_lights)?;
        check_count("instances", self.instances.len(), limits.max_instances)?;
        let primitives: usize = self.meshes.iter().map(|m| m.primitives.len()).sum();
        check_count("meshes[*].primitives", primitives, limits.max_primitives)?;
        for (m, mesh) in self.meshes.iter().enumerate() {
            for (p, primitive) in mesh.primitives.iter().enumerate() {
                check_primitive(
                    &format!("meshes[{m}].primitives[{p}]"),
                    primitive,
                    self.materials.len(),
                )?;
            }
        }
        // The largest coordinate of each mesh, so that each instance's world positions
        // can be bounded without transforming them.
        let extents: Vec<f64> = self
            .meshes
            .iter()
            .map(|m| {
                m.primitives
                    .iter()
                    .flat_map(|p| p.positions.iter().flatten())
                    .fold(0.0f64, |e, &c| e.max(f64::from(c.abs())))
            })
            .collect();
        let (mut drawn, mut draws): (u64, u64) = (0, 0);
        for (i, instance) in self.instances.iter().enumerate() {
            check_instance(&format!("instances[{i}]"), instance, self.meshes.len())?;
            check_world_extent(&format!("instances[{i}]"), instance, extents[instance.mesh])?;
            let mesh = &self.meshes[instance.mesh];
            drawn = drawn.saturating_add(mesh.triangle_count() as u64);
            draws = draws.saturating_add(mesh.primitives.len() as u64);
            for (count, what, limit) in [
                (drawn, "triangles", limits.max_drawn_triangles),
                (draws, "draws (a draw per primitive)", limits.max_draws),
            ] {
                if count > limit {
                    return Err(SceneError::new(
                        format!("instances[{i}]"),
                        format!(
                            "the instances so far make {count} {what}, over the limit of {limit}"
                        ),
                    ));
                }
            }
        }
        for (k, material) in self.materials.iter().enumerate() {
            check_material(&format!("materials[{k}]"), material, self.images.len())?;
        }
        for (k, image) in self.images.iter().enumerate() {
            check_image(&format!("images[{k}]"), image)?;
        }
        for (c, camera) in self.cameras.iter().enumerate() {
            check_camera(&format!("cameras[{c}]"), camera)?;
        }
        for (l, light) in self.lights.iter().enumerate() {
            check_light(&format!("lights[{l}]"), light)?;
        }
        for (a, animation) in self.animations.iter().enumerate() {
            for (c, channel) in animation.channels.iter().enumerate() {
                channel
                    .check()
                    .map_err(|e| SceneError::new(format!("animations[{a}].channels[{c}]"), e))?;
            }
        }
        check_deformation(self)?;
        if let Some(hierarchy) = &self.hierarchy {
            hierarchy
                .check(self)
                .map_err(|(path, problem)| SceneError::new(path, problem))?;
        }
        Plane::new(self.shadow_plane)
            .map_err(|e| SceneError::new("shadow_plane", e.to_string()))?;
        if let Some(model) = &self.light_model {
            model
                .validate()
                .map_err(|e| SceneError::from(e.within("light_model")))?;
        }
        if !self.bounds.is_empty() {
            check_finite("bounds.min", &self.bounds.min.to_array())?;
            check_finite("bounds.max", &self.bounds.max.to_array())?;
        }
        if !crate::exposure::is_exposure(self.exposure) {
            let (low, high) = crate::exposure::EXPOSURE_RANGE;
            return Err(SceneError::new(
                "exposure",
                format!("{} is not within [{low:e}, {high:e}]", self.exposure),
            ));
        }
        Ok(())
    }
}

fn check_count(path: &str, count: usize, limit: usize) -> Checked {
    if count > limit {
        return Err(SceneError::new(
            path,
            format!("{count} is over the limit of {limit}"),
        ));
    }
    Ok(())
}

/// The first non-finite component of `values`, named by index.
fn check_finite(path: &str, values: &[f32]) -> Checked {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(SceneError::new(
            format!("{path}[{i}]"),
            format!("{} is not a finite number", values[i]),
        )),
        None => Ok(()),
    }
}

/// Every element of a per-vertex array finite, and the array as long as the positions.
fn check_attribute<const N: usize>(path: &str, values: &[[f32; N]], vertices: usize) -> Checked {
    if values.len() != vertices {
        return Err(SceneError::new(
            path,
            format!(
                "holds {} elements but the primitive has {vertices} positions",
                values.len()
            ),
        ));
    }
    // The element's path is formatted only for the one that fails (a path per vertex
    // cost more than the check).
    match values.as_flattened().iter().position(|c| !c.is_finite()) {
        Some(at) => check_finite(&format!("{path}[{}]", at / N), &values[at / N]),
        None => Ok(()),
    }
}

/// An optional index into a list of `len` elements called `list`.
fn check_index(path: &str, index: Option<usize>, len: usize, list: &str) -> Checked {
    match index {
        Some(i) if i >= len => Err(SceneError::new(
            path,
            format!("{i} does not exist (the scene has {len} {list})"),
        )),
        _ => Ok(()),
    }
}

/// A positive finite number.
fn check_positive(path: &str, value: f32) -> Checked {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SceneError::new(
            path,
            format!("{value} is not a positive finite number"),
        ))
    }
}

fn check_matrix(path: &str, matrix: &Mat4) -> Checked {
    check_finite(path, &matrix.to_cols_array())
}
