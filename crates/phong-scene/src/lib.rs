//! # phong-scene
//!
//! The plain-data description of a scene, between the importer (`phong-gltf`) and the
//! renderer: CPU meshes, materials with their source values and their Phong/GL mapping,
//! lights as `phong-core` lights in world space, cameras, decoded textures, the shadow
//! plane and the bounds. No GPU, no file format.
//!
//! [`Scene::to_json`] and [`Scene::from_json`] are its documented JSON form (serde, the
//! field names below), which `phong convert` writes and the viewer saves.

pub mod animated_bounds;
pub mod animated_values;
pub mod animation;
pub mod deform;
pub mod exposure;
mod light_edits;
pub mod mapping;
mod material;
pub mod pointer;
pub mod pose;
mod validate;

use glam::{DVec4, Mat3, Mat4, Vec3};
pub use material::{
    AlphaMode, ColorSpace, Image, MaterialSource, MaterialTextures, SceneMaterial, TextureRef,
    TextureTransform, Wrap,
};
use phong_core::{Falloff, Light, LightModel};
use serde::{Deserialize, Serialize};
pub use validate::{SceneError, SceneLimits};

/// A whole scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// Unique meshes (a mesh drawn by several nodes appears once here).
    pub meshes: Vec<Mesh>,
    /// Meshes placed in the world by nodes.
    pub instances: Vec<Instance>,
    /// Materials, indexed by [`Primitive::material`].
    pub materials: Vec<SceneMaterial>,
    /// Decoded images, indexed by [`TextureRef::image`].
    pub images: Vec<Image>,
    /// Cameras placed by nodes (and unplaced ones, at the origin).
    pub cameras: Vec<Camera>,
    /// Lights in world space.
    pub lights: Vec<SceneLight>,
    /// Plane `(A, B, C, D)` shadows are cast on.
    pub shadow_plane: DVec4,
    /// The light model the scene was edited to (`--lights`, the viewer), kept when it is
    /// saved; `None`: the renderer's default for the scene.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub light_model: Option<LightModel>,
    /// Axis-aligned bounds of every drawn triangle in world space. Left out of the
    /// JSON when empty (its infinities have no JSON form: they were written as `null`,
    /// which could not be read back).
    #[serde(default, skip_serializing_if = "Bounds::is_empty")]
    pub bounds: Bounds,
    /// GL light-colour units per candela or lux that the imported lights' GL colours
    /// are at ([`exposure`]); 1 in scene files written before it was kept.
    #[serde(default = "unit_exposure")]
    pub exposure: f32,
    /// What the scene's file held that phong could not carry (ignored extensions), one
    /// line each, so that every conversion can say so.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub not_imported: Vec<String>,
    /// The file's animations, played through [`Scene::hierarchy`].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub animations: Vec<animation::Animation>,
    /// The node hierarchy, kept for a scene with animations (`None` for others: a static
    /// scene needs only its world transforms).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hierarchy: Option<pose::Hierarchy>,
    /// Skins, indexed by [`Instance::skin`].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub skins: Vec<deform::Skin>,
}

/// The exposure of a scene file that does not say.
fn unit_exposure() -> f32 {
    1.0
}

impl Default for Scene {
    fn default() -> Self {
        Self::empty()
    }
}

impl Scene {
    /// A scene with nothing in it (shadow plane y = 0, exposure 1).
    #[must_use]
    pub fn empty() -> Self {
        Self {
            meshes: Vec::new(),
            instances: Vec::new(),
            materials: Vec::new(),
            images: Vec::new(),
            cameras: Vec::new(),
            lights: Vec::new(),
            shadow_plane: DVec4::new(0.0, 1.0, 0.0, 0.0),
            light_model: None,
            bounds: Bounds::EMPTY,
            exposure: 1.0,
            not_imported: Vec::new(),
            animations: Vec::new(),
            hierarchy: None,
            skins: Vec::new(),
        }
    }

    /// Gives a scene without lights phong's default rig and returns whether it did: a
    /// white directional key light from the upper left of the default view (it casts
    /// shadows and highlights) and a dimmer fill from the right with no specular.
    /// Directional, so that they suit any scene scale.
    pub fn add_default_lights(&mut self) -> bool {
        if !self.lights.is_empty() {
            return false;
        }
        let from = |yaw_deg: f32, pitch_deg: f32| {
            let (yaw, pitch) = (yaw_deg.to_radians(), pitch_deg.to_radians());
            glam::Vec4::new(
                pitch.cos() * yaw.sin(),
                pitch.sin(),
                pitch.cos() * yaw.cos(),
                0.0,
            )
        };
        // Levels: a white Lambertian surface facing the key gets 0.6, plus OpenGL's
        // default global ambient 0.2 and at most 0.18 of fill: below 1, so that white
        // materials stay shaded (the key's 0.85 of before saturated them).
        let key = Light {
            position: from(-15.0, 55.0),
            diffuse: glam::Vec4::new(0.6, 0.59, 0.57, 1.0),
            specular: glam::Vec4::new(0.6, 0.6, 0.6, 1.0),
            ..Light::gl_default(1)
        };
        let fill = Light {
            position: from(100.0, 20.0),
            diffuse: glam::Vec4::new(0.16, 0.17, 0.18, 1.0),
            ..Light::gl_default(1)
        };
        // The fill casts no shadow, as in three-point lighting: at 20 degrees its
        // shadows would streak the ground, and they cost a pass.
        for (name, gl, casts_shadows) in [
            ("default key light", key, true),
            ("default fill light", fill, false),
        ] {
            self.lights.push(SceneLight {
                casts_shadows,
                ..SceneLight::added(Some(name.to_owned()), gl)
            });
        }
        true
    }

    /// Triangles drawn: each instance counts its mesh's triangles.
    #[must_use]
    pub fn drawn_triangles(&self) -> usize {
        self.instances
            .iter()
            .map(|i| self.meshes.get(i.mesh).map_or(0, Mesh::triangle_count))
            .sum()
    }

    /// The JSON form.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string(self)
    }

    /// Reads the JSON form; the error names the field (`lights[2].gl.diffuse`) where
    /// the text is not a scene. Check what it reads with [`Scene::validate`].
    pub fn from_json(text: &str) -> Result<Self, SceneError> {
        // Plain serde_json first: tracking the path of every value (for the error's
        // field name) is a large part of reading a large scene. Only a document that
        // fails is read again with it.
        if let Ok(scene) = serde_json::from_str(text) {
            return Ok(scene);
        }
        let mut reader = serde_json::Deserializer::from_str(text);
        let scene: Self = serde_path_to_error::deserialize(&mut reader).map_err(|e| {
            let path = e.path().to_string();
            SceneError {
                path: if path == "." {
                    "(document)".to_owned()
                } else {
                    path
                },
                problem: e.into_inner().to_string(),
            }
        })?;
        reader.end().map_err(|e| SceneError {
            path: "(document)".to_owned(),
            problem: e.to_string(),
        })?;
        Ok(scene)
    }
}

/// Axis-aligned bounding box; empty when `min > max`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Default for Bounds {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl Bounds {
    /// The empty box.
    pub const EMPTY: Self = Self {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    /// Whether nothing was added.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x
    }

    /// The box of `points` (empty for none).
    #[must_use]
    pub fn of_points(points: &[[f32; 3]]) -> Self {
        let mut bounds = Self::EMPTY;
        for &p in points {
            bounds.add(Vec3::from(p));
        }
        bounds
    }

    /// Grows the box to contain `p`.
    pub fn add(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    /// Centre of the box (origin when empty).
    #[must_use]
    pub fn center(&self) -> Vec3 {
        if self.is_empty() {
            Vec3::ZERO
        } else {
            (self.min + self.max) * 0.5
        }
    }

    /// The default shadow plane: the ground under the box, facing up (+y, glTF's up axis),
    /// `y = min.y`, or `y = 0` for an empty box.
    #[must_use]
    pub fn ground_plane(&self) -> DVec4 {
        let y = if self.is_empty() {
            0.0
        } else {
            f64::from(self.min.y)
        };
        DVec4::new(0.0, 1.0, 0.0, -y)
    }
}

/// A mesh: one or more primitives.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Mesh {
    /// Name from the file.
    pub name: Option<String>,
    /// Its triangle lists.
    pub primitives: Vec<Primitive>,
    /// Default morph target weights, one per target of its primitives (empty: none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub weights: Vec<f32>,
}

impl Mesh {
    /// Triangles in all primitives.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.primitives.iter().map(|p| p.indices.len() / 3).sum()
    }
}

/// A triangle list with per-vertex attributes (all arrays as long as `positions`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Primitive {
    /// Object-space positions.
    pub positions: Vec<[f32; 3]>,
    /// Object-space unit normals (generated flat when the file has none).
    pub normals: Vec<[f32; 3]>,
    /// Texture coordinate sets, `TEXCOORD_n` at index n.
    pub tex_coords: Vec<Vec<[f32; 2]>>,
    /// Linear RGBA vertex colours (`COLOR_0`), if any.
    pub colors: Option<Vec<[f32; 4]>>,
    /// Three indices per triangle, counter-clockwise front faces.
    pub indices: Vec<u32>,
    /// Index into [`Scene::materials`], or `None` for glTF's default material.
    pub material: Option<usize>,
    /// Whether the normals were generated (flat) because the file had none.
    pub generated_normals: bool,
    /// Tangents (xyz, and w = +-1 the bitangent's sign), for normal textures: the
    /// file's, or generated with MikkTSpace (glTF's convention) where the material has
    /// a normal texture and the file gives none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tangents: Option<Vec<[f32; 4]>>,
    /// Morph targets: displacements added in proportion to the weights
    /// ([`deform`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub morph_targets: Vec<deform::MorphTarget>,
    /// The joints and weights that bind each vertex to a skin ([`deform`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub skin_weights: Option<deform::SkinWeights>,
}

/// A mesh placed by a node.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Instance {
    /// glTF node index.
    pub node: usize,
    /// Node name.
    pub name: Option<String>,
    /// Index into [`Scene::meshes`].
    pub mesh: usize,
    /// Object to world.
    pub world_from_local: Mat4,
    /// Inverse transpose of the upper 3x3, for normals.
    pub normal_matrix: Mat3,
    /// Negative determinant: the winding (and so the front face) flips.
    pub flips_winding: bool,
    /// Its node's place in [`Scene::hierarchy`], for a scene with animations.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub placement: Option<usize>,
    /// The skin that deforms its mesh (an index into [`Scene::skins`]): its vertices
    /// are then placed by the skin's joints, not by `world_from_local`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub skin: Option<usize>,
}

/// How a camera projects.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Projection {
    /// Perspective with vertical field of view in radians.
    Perspective {
        /// Vertical field of view, radians.
        yfov: f32,
        /// Aspect ratio, if the file fixes it.
        aspect_ratio: Option<f32>,
        /// Near plane distance.
        znear: f32,
        /// Far plane distance; `None` is infinite.
        zfar: Option<f32>,
    },
    /// Orthographic with half extents.
    Orthographic {
        /// Half width.
        xmag: f32,
        /// Half height.
        ymag: f32,
        /// Near plane distance.
        znear: f32,
        /// Far plane distance.
        zfar: f32,
    },
}

/// A camera.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    /// Name from the file.
    pub name: Option<String>,
    /// Projection.
    pub projection: Projection,
    /// Camera to world (the camera looks down its local -z).
    pub world_from_camera: Mat4,
    /// Whether a node places it (otherwise it sits at the origin).
    pub placed: bool,
    /// Its node's place in [`Scene::hierarchy`], for a scene with animations.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub placement: Option<usize>,
}

/// A KHR_lights_punctual light as the file gives it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum PunctualKind {
    /// Parallel light, intensity in lux.
    Directional,
    /// Point light, intensity in candela.
    Point,
    /// Spot light, intensity in candela, cone angles in radians.
    Spot {
        /// Inner cone angle.
        inner_cone_angle: f32,
        /// Outer cone angle.
        outer_cone_angle: f32,
    },
}

/// The source values of an imported light.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PunctualSource {
    /// Kind and cone.
    pub kind: PunctualKind,
    /// Linear RGB colour.
    pub color: [f32; 3],
    /// Intensity (candela or lux).
    pub intensity: f32,
    /// Range beyond which the light has no effect; `None` is infinite.
    pub range: Option<f32>,
}

impl PunctualSource {
    /// KHR_lights_punctual's own falloff for this light, whose GL spot cutoff is
    /// `spot_cutoff_deg`: its range where positive (glTF requires it; any other is
    /// infinite) and, for a spot, its inner cone in degrees, within `[0, cutoff]` as
    /// [`Falloff::Gltf`] requires. The importer's `--gltf-falloff` and the viewer's
    /// switch both build it here.
    #[must_use]
    pub fn exact_falloff(&self, spot_cutoff_deg: f32) -> Falloff {
        let inner_cone = match self.kind {
            PunctualKind::Spot {
                inner_cone_angle, ..
            } => inner_cone_angle
                .to_degrees()
                .clamp(0.0, spot_cutoff_deg.min(90.0)),
            _ => 0.0,
        };
        Falloff::Gltf {
            range: self.range.filter(|r| *r > 0.0),
            inner_cone,
        }
    }
}

/// A light of the scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneLight {
    /// Name from the file.
    pub name: Option<String>,
    /// The GL light in world space.
    pub gl: Light,
    /// The imported values, for lights from a file.
    pub source: Option<PunctualSource>,
    /// Whether the light is on.
    pub enabled: bool,
    /// Whether it casts a shadow on the shadow plane (every light does, unless turned
    /// off: phong's default fill light does not).
    #[serde(default = "casts_by_default", skip_serializing_if = "is_true")]
    pub casts_shadows: bool,
    /// Its node's place in [`Scene::hierarchy`], for a scene with animations.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub placement: Option<usize>,
    /// Its index among the file's KHR_lights_punctual lights (what animation pointers
    /// name), for a light from a file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file_light: Option<usize>,
}

fn casts_by_default() -> bool {
    true
}

#[allow(clippy::trivially_copy_pass_by_ref)] // serde's skip_serializing_if passes a reference
fn is_true(value: &bool) -> bool {
    *value
}

impl SceneLight {
    /// A light added by phong (not imported): on, casting shadows, no range, no source
    /// values.
    #[must_use]
    pub fn added(name: Option<String>, gl: Light) -> Self {
        Self {
            name,
            gl,
            source: None,
            enabled: true,
            casts_shadows: true,
            placement: None,
            file_light: None,
        }
    }

    /// The distance beyond which the light lights nothing, where the renderer culls it:
    /// the KHR range of an imported light that has one.
    #[must_use]
    pub fn cull_range(&self) -> Option<f32> {
        self.source.and_then(|s| s.range)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// phong's default lights: a key that casts shadows and a fill that does not; a
    /// scene with lights of its own gets none.
    #[test]
    fn the_default_key_casts_shadows_and_the_fill_does_not() {
        let mut scene = Scene::empty();
        assert!(scene.add_default_lights());
        let casts: Vec<bool> = scene.lights.iter().map(|l| l.casts_shadows).collect();
        assert_eq!(casts, vec![true, false]);
        assert!(!scene.add_default_lights());
        assert_eq!(scene.lights.len(), 2);
    }

    fn spot(inner_rad: f32, outer_rad: f32, range: Option<f32>) -> PunctualSource {
        PunctualSource {
            kind: PunctualKind::Spot {
                inner_cone_angle: inner_rad,
                outer_cone_angle: outer_rad,
            },
            color: [1.0; 3],
            intensity: 1.0,
            range,
        }
    }

    /// The exact falloff keeps a positive range only, and an inner cone within the GL
    /// cutoff (an inner angle past the outer one, or a negative one, is clamped).
    #[test]
    fn exact_falloff_is_legal_for_the_gl_light() {
        let falloff = spot(0.2, 0.5, Some(4.0)).exact_falloff(0.5f32.to_degrees());
        assert_eq!(
            falloff,
            Falloff::Gltf {
                range: Some(4.0),
                inner_cone: 0.2f32.to_degrees()
            }
        );
        let wide = spot(1.0, 0.5, Some(0.0)).exact_falloff(30.0);
        assert_eq!(
            wide,
            Falloff::Gltf {
                range: None,
                inner_cone: 30.0
            }
        );
        let negative = spot(-0.1, 0.5, None).exact_falloff(30.0);
        assert_eq!(
            negative,
            Falloff::Gltf {
                range: None,
                inner_cone: 0.0
            }
        );
        let point = PunctualSource {
            kind: PunctualKind::Point,
            ..spot(0.0, 0.0, Some(2.0))
        };
        assert_eq!(
            point.exact_falloff(180.0),
            Falloff::Gltf {
                range: Some(2.0),
                inner_cone: 0.0
            }
        );
    }
}
