//! The `phong inspect` report: a scene summary, every material and light with its source
//! values, its GL parameters and its approximation error, and every warning.
//!
//! [`InspectReport`]'s JSON form is a stable interface: `triangles` (drawn, after
//! instancing), `materials`, `lights` (each with `type` = `directional`, `point` or
//! `spot`, its `source` values and `gl`: the GL light in `phong eval`'s field names),
//! `cameras`, `exposure` (`value` in GL units per cd or lux, `ev`, and the `rule` that
//! chose it: `auto` with the key `light` and its `illuminance_lux`, `saved`,
//! `requested` or `no_photometric_light`) and `warnings` are always present.

use std::fmt::Write;

use phong_core::{Light, Material};
use phong_scene::exposure::ExposureUsed;
use phong_scene::mapping::MappingErrors;
use phong_scene::{AlphaMode, MaterialSource, Projection, PunctualKind, PunctualSource};
use serde::Serialize;

use crate::{Import, LightFit};

/// One material of the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MaterialEntry {
    /// Index in the file.
    pub index: usize,
    /// Name.
    pub name: Option<String>,
    /// Source values.
    pub source: MaterialSource,
    /// The GL material (front and back alike).
    pub gl: Material,
    /// Whether lighting applies.
    pub lit: bool,
    /// Alpha mode.
    pub alpha: AlphaMode,
    /// Two-sided.
    pub double_sided: bool,
    /// Texture slots in use.
    pub textures: Vec<&'static str>,
    /// Shininess before the clamp to 128, when clamped.
    pub shininess_unclamped: Option<f32>,
    /// The mapping in use and the error of each candidate against the glTF reference BRDF.
    pub mapping_error: Option<MappingErrors>,
}

/// One light of the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LightEntry {
    /// Index in the file's KHR_lights_punctual list.
    pub index: usize,
    /// Name.
    pub name: Option<String>,
    /// `directional`, `point` or `spot`.
    #[serde(rename = "type")]
    pub kind: &'static str,
    /// KHR values.
    pub source: PunctualSource,
    /// The GL light, in world space.
    pub gl: Light,
    /// Whether a node places it.
    pub enabled: bool,
    /// Whether it casts shadows (phong's `extras.phong.casts_shadows`; absent, it does).
    pub casts_shadows: bool,
    /// Fit errors.
    pub fit: LightFit,
}

/// One camera of the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CameraEntry {
    /// Index.
    pub index: usize,
    /// Name.
    pub name: Option<String>,
    /// Projection.
    pub projection: Projection,
    /// Whether a node places it.
    pub placed: bool,
}

/// One skin of the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SkinEntry {
    /// Name.
    pub name: Option<String>,
    /// Its joints.
    pub joints: usize,
    /// The mesh instances it deforms.
    pub instances: usize,
}

/// One animation of the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AnimationEntry {
    /// Name.
    pub name: Option<String>,
    /// Its last key's time, seconds.
    pub duration: f32,
    /// Channels read.
    pub channels: usize,
    /// Channels by target path.
    pub targets: AnimationTargets,
}

/// Channels counted by what they animate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct AnimationTargets {
    /// Node translations.
    pub translation: usize,
    /// Node rotations.
    pub rotation: usize,
    /// Node scales.
    pub scale: usize,
    /// Morph weights.
    pub weights: usize,
    /// KHR_animation_pointer channels.
    pub pointer: usize,
}

impl AnimationEntry {
    fn new(animation: &phong_scene::animation::Animation) -> Self {
        use phong_scene::animation::{AnimationTarget, NodeProperty};
        let mut targets = AnimationTargets::default();
        for channel in &animation.channels {
            let count = match &channel.target {
                AnimationTarget::Node { property, .. } => match property {
                    NodeProperty::Translation => &mut targets.translation,
                    NodeProperty::Rotation => &mut targets.rotation,
                    NodeProperty::Scale => &mut targets.scale,
                    NodeProperty::Weights => &mut targets.weights,
                },
                AnimationTarget::Pointer { .. } => &mut targets.pointer,
            };
            *count += 1;
        }
        Self {
            name: animation.name.clone(),
            duration: animation.duration_s(),
            channels: animation.channels.len(),
            targets,
        }
    }
}

/// The whole report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InspectReport {
    /// Nodes placing a mesh.
    pub instances: usize,
    /// Meshes in the file.
    pub meshes: usize,
    /// Triangles drawn, after instancing.
    pub triangles: usize,
    /// Triangles in the meshes, each mesh once.
    pub unique_triangles: usize,
    /// Images decoded.
    pub textures: usize,
    /// Materials.
    pub materials: Vec<MaterialEntry>,
    /// Lights.
    pub lights: Vec<LightEntry>,
    /// Cameras.
    pub cameras: Vec<CameraEntry>,
    /// Animations.
    pub animations: Vec<AnimationEntry>,
    /// Skins.
    pub skins: Vec<SkinEntry>,
    /// Meshes with morph targets.
    pub morph_meshes: usize,
    /// Morph targets, summed over those meshes.
    pub morph_targets: usize,
    /// Scene bounds, min and max corners.
    pub bounds: Option<[[f32; 3]; 2]>,
    /// The default shadow plane `(A, B, C, D)`.
    pub shadow_plane: [f64; 4],
    /// The exposure the lights were given, and why.
    pub exposure: ExposureUsed,
    /// Every warning of the import.
    pub warnings: Vec<String>,
}

impl InspectReport {
    /// Builds the report of an import.
    #[must_use]
    pub fn new(import: &Import) -> Self {
        let scene = &import.scene;
        let materials = scene
            .materials
            .iter()
            .enumerate()
            .map(|(index, m)| {
                let textures = m
                    .textures
                    .slots()
                    .into_iter()
                    .filter_map(|(name, texture)| texture.map(|_| name))
                    .collect();
                MaterialEntry {
                    index,
                    name: m.name.clone(),
                    source: m.source,
                    gl: m.phong.front,
                    lit: m.lit,
                    alpha: m.alpha,
                    double_sided: m.double_sided,
                    textures,
                    shininess_unclamped: m.shininess_unclamped,
                    mapping_error: m.mapping_error,
                }
            })
            .collect();
        let lights = scene
            .lights
            .iter()
            .enumerate()
            .filter_map(|(index, l)| {
                let source = l.source?;
                Some(LightEntry {
                    index,
                    name: l.name.clone(),
                    kind: match source.kind {
                        PunctualKind::Directional => "directional",
                        PunctualKind::Point => "point",
                        PunctualKind::Spot { .. } => "spot",
                    },
                    source,
                    gl: l.gl,
                    enabled: l.enabled,
                    casts_shadows: l.casts_shadows,
                    fit: import
                        .report
                        .light_fits
                        .get(index)
                        .copied()
                        .unwrap_or_default(),
                })
            })
            .collect();
        // Per mesh, its morph targets (its primitives' most).
        let morph_targets: Vec<usize> = scene
            .meshes
            .iter()
            .map(|m| {
                m.primitives
                    .iter()
                    .map(|p| p.morph_targets.len())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let cameras = scene
            .cameras
            .iter()
            .enumerate()
            .map(|(index, c)| CameraEntry {
                index,
                name: c.name.clone(),
                projection: c.projection,
                placed: c.placed,
            })
            .collect();
        Self {
            instances: scene.instances.len(),
            meshes: scene.meshes.len(),
            triangles: scene.drawn_triangles(),
            unique_triangles: scene
                .meshes
                .iter()
                .map(phong_scene::Mesh::triangle_count)
                .sum(),
            textures: scene.images.len(),
            materials,
            lights,
            cameras,
            animations: scene.animations.iter().map(AnimationEntry::new).collect(),
            skins: scene
                .skins
                .iter()
                .enumerate()
                .map(|(k, skin)| SkinEntry {
                    name: skin.name.clone(),
                    joints: skin.joints.len(),
                    instances: scene.instances.iter().filter(|i| i.skin == Some(k)).count(),
                })
                .collect(),
            morph_meshes: morph_targets.iter().filter(|&&t| t > 0).count(),
            morph_targets: morph_targets.iter().sum(),
            bounds: (!scene.bounds.is_empty())
                .then(|| [scene.bounds.min.to_array(), scene.bounds.max.to_array()]),
            shadow_plane: scene.shadow_plane.to_array(),
            exposure: import.report.exposure,
            warnings: import.report.warnings.clone(),
        }
    }

    /// The report as readable text.
    #[must_use]
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "{} triangles drawn ({} unique) by {} mesh instances of {} meshes; {} materials, {} lights, {} cameras, {} textures",
            self.triangles,
            self.unique_triangles,
            self.instances,
            self.meshes,
            self.materials.len(),
            self.lights.len(),
            self.cameras.len(),
            self.textures
        );
        if let Some([min, max]) = self.bounds {
            let _ = writeln!(
                out,
                "bounds {min:?} .. {max:?}; shadow plane {:?}",
                self.shadow_plane
            );
        }
        let _ = writeln!(out, "exposure {}", self.exposure.describe());
        for (i, a) in self.animations.iter().enumerate() {
            let t = &a.targets;
            let _ = writeln!(
                out,
                "animation {i} {}: {:.3} s, {} channels (translation {}, rotation {}, scale {}, weights {}, pointer {})",
                a.name.as_deref().unwrap_or("(unnamed)"),
                a.duration,
                a.channels,
                t.translation,
                t.rotation,
                t.scale,
                t.weights,
                t.pointer
            );
        }
        for (i, skin) in self.skins.iter().enumerate() {
            let _ = writeln!(
                out,
                "skin {i} {}: {} joints, deforms {} instances",
                skin.name.as_deref().unwrap_or("(unnamed)"),
                skin.joints,
                skin.instances
            );
        }
        if self.morph_meshes > 0 {
            let _ = writeln!(
                out,
                "morph targets: {} in {} meshes",
                self.morph_targets, self.morph_meshes
            );
        }
        for m in &self.materials {
            let name = m.name.as_deref().unwrap_or("(unnamed)");
            let _ = writeln!(out, "\nmaterial {} {name}: {:?}", m.index, m.source);
            let g = &m.gl;
            let _ = writeln!(
                out,
                "  GL: diffuse {:?} specular {:?} shininess {} emission {:?}{}{}",
                g.diffuse.to_array(),
                g.specular.truncate().to_array(),
                g.shininess,
                g.emission.truncate().to_array(),
                if m.lit { "" } else { " (unlit)" },
                if m.double_sided { ", two-sided" } else { "" }
            );
            if let Some(e) = m.mapping_error {
                let pair = |b: phong_scene::mapping::BrdfError| {
                    format!("{:.4} / {:.4}", b.displayed_rms, b.rms)
                };
                let _ = writeln!(
                    out,
                    "  RMS error against the glTF BRDF (displayed / radiance): displayed fit {}, closed form {}, radiance fit {}, assimp {}; using {:?}",
                    pair(e.displayed),
                    pair(e.closed_form),
                    pair(e.fitted),
                    pair(e.assimp),
                    e.used
                );
            }
            if !m.textures.is_empty() {
                let _ = writeln!(out, "  textures: {}", m.textures.join(", "));
            }
        }
        for l in &self.lights {
            let name = l.name.as_deref().unwrap_or("(unnamed)");
            let g = &l.gl;
            let _ = writeln!(
                out,
                "\nlight {} {name}: {} colour {:?} intensity {} range {:?}{}{}",
                l.index,
                l.kind,
                l.source.color,
                l.source.intensity,
                l.source.range,
                if l.enabled {
                    ""
                } else {
                    " (not placed: disabled)"
                },
                if l.casts_shadows {
                    ""
                } else {
                    " (casts no shadow)"
                }
            );
            let _ = writeln!(
                out,
                "  GL: position {:?} diffuse {:?} attenuation ({}, {}, {}) spot direction {:?} cutoff {} exponent {:.3}",
                g.position.to_array(),
                g.diffuse.truncate().to_array(),
                g.constant_attenuation,
                g.linear_attenuation,
                g.quadratic_attenuation,
                g.spot_direction.to_array(),
                g.spot_cutoff,
                g.spot_exponent
            );
            if l.kind == "spot" {
                let _ = writeln!(
                    out,
                    "  cone fit: RMS {:.4}, max {:.4}, step at the cutoff {:.4}",
                    l.fit.cone_rms, l.fit.cone_max, l.fit.cone_edge_step
                );
            }
        }
        for c in &self.cameras {
            let _ = writeln!(
                out,
                "\ncamera {} {}: {:?}{}",
                c.index,
                c.name.as_deref().unwrap_or("(unnamed)"),
                c.projection,
                if c.placed { "" } else { " (not placed)" }
            );
        }
        if !self.warnings.is_empty() {
            let _ = writeln!(out, "\nwarnings:");
            for w in &self.warnings {
                let _ = writeln!(out, "  {w}");
            }
        }
        out
    }
}
