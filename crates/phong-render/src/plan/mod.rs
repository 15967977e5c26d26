//! What one frame draws, decided on the CPU and testable without a GPU: the lights in
//! GPU form, each draw's light list (lights that cannot reach it skipped), draw order
//! (opaque, then blended back to front), the shadow passes, and the pipeline
//! specialisation. [`plan_frame`] validates and ties together `shadows.rs` (which
//! lights cast shadows, and their passes) and `draws.rs` (the draws, their light lists
//! and the ground).

use glam::{DVec4, Mat4, Vec3};
use phong_core::{Light, Material};
use phong_scene::Scene;

use crate::camera::View;
use crate::error::RenderError;
use crate::gpu_types::{GpuDraw, GpuLight, GpuShadowPass};
use crate::settings::{MAX_SHADOW_LIGHTS, RenderSettings, Shading, ShadowMasks};

mod draws;
mod mask_side;
mod shadows;

pub use draws::{MIN_GROUPED_LIGHTS, light_reaches, uv_rows};
pub use mask_side::{MIN_PLANE_MASK_TEXELS, plane_mask_side};
pub use shadows::plane_tolerance;

/// Which features of the model the scene's pipelines compute (`override` constants of
/// `lighting.wgsl`). The first group changes the result; the second only removes work
/// whose result is known, and is all `true` in the generic pipeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(clippy::struct_excessive_bools)]
pub struct Specialization {
    /// Per-fragment lighting.
    pub per_fragment: bool,
    /// Two-sided lighting.
    pub two_sided: bool,
    /// Separate specular colour.
    pub separate_specular: bool,
    /// Local viewer.
    pub local_viewer: bool,
    /// sRGB encoding of the output.
    pub srgb_output: bool,
    /// Some light is directional.
    pub has_directional: bool,
    /// Some light is positional.
    pub has_positional: bool,
    /// Some positional light has attenuation other than (1, 0, 0).
    pub has_attenuation: bool,
    /// Some light is a spot.
    pub has_spot: bool,
    /// Some light and some material have a specular colour.
    pub has_specular: bool,
    /// Some light uses glTF's exact falloff.
    pub has_gltf_falloff: bool,
    /// Some material has a texture.
    pub has_textures: bool,
    /// Some draw of the frame (in a draw's pipeline key: that draw) reaches the shadow
    /// plane of a frame with shadows; its fragments lying on the plane receive them.
    pub plane_receivers: bool,
    /// The mask layers the frame's shadows fill (four each), which shading on the plane
    /// reads once per fragment (`SHADOW_LAYERS`; the same in the generic pipeline).
    pub shadow_layers: u32,
    /// Bit g: some light's list group is g (`crate::gpu_types::light_group` where the
    /// scene has at least [`MIN_GROUPED_LIGHTS`], else one group for all). The mesh
    /// shader's module has one loop per group present (`mesh_shader_source`).
    pub light_groups: u32,
}

/// mesh.wgsl's `MaskLayers` holds every layer.
const _: () = assert!(MAX_SHADOW_LIGHTS.div_ceil(4) == 8);

impl Specialization {
    /// The same meaning with every feature on: the generic pipeline.
    #[must_use]
    pub fn generic(self) -> Self {
        Self {
            has_directional: true,
            has_positional: true,
            has_attenuation: true,
            has_spot: true,
            has_specular: true,
            has_gltf_falloff: true,
            has_textures: true,
            plane_receivers: true,
            light_groups: (1 << crate::gpu_types::LIGHT_GROUPS) - 1,
            ..self
        }
    }

    /// The `override` constants, by WGSL name.
    #[must_use]
    pub fn constants(&self, is_ground: bool, alpha_mask: bool) -> Vec<(&'static str, f64)> {
        let b = |v: bool| if v { 1.0 } else { 0.0 };
        vec![
            ("ALPHA_MASK", b(alpha_mask)),
            ("PER_FRAGMENT", b(self.per_fragment)),
            ("TWO_SIDED", b(self.two_sided)),
            ("SEPARATE_SPECULAR", b(self.separate_specular)),
            ("LOCAL_VIEWER", b(self.local_viewer)),
            ("SRGB_OUTPUT", b(self.srgb_output)),
            ("IS_GROUND", b(is_ground)),
            ("HAS_DIRECTIONAL", b(self.has_directional)),
            ("HAS_POSITIONAL", b(self.has_positional)),
            ("HAS_ATTENUATION", b(self.has_attenuation)),
            ("HAS_SPOT", b(self.has_spot)),
            ("HAS_SPECULAR", b(self.has_specular)),
            ("HAS_GLTF_FALLOFF", b(self.has_gltf_falloff)),
            ("HAS_TEXTURES", b(self.has_textures)),
            ("PLANE_RECEIVERS", b(self.plane_receivers)),
            ("SHADOW_LAYERS", f64::from(self.shadow_layers)),
        ]
    }
}

/// A bounding sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Vec3,
    /// Radius.
    pub radius: f32,
}

impl Sphere {
    /// The sphere around the box of `points` (radius 0 for none).
    #[must_use]
    pub fn around(points: &[[f32; 3]]) -> Self {
        Self::around_box(&phong_scene::Bounds::of_points(points))
    }

    /// The sphere around `bounds` (radius 0 for an empty box).
    #[must_use]
    pub fn around_box(bounds: &phong_scene::Bounds) -> Self {
        if bounds.is_empty() {
            return Self {
                center: Vec3::ZERO,
                radius: 0.0,
            };
        }
        Self {
            center: bounds.center(),
            radius: 0.5 * (bounds.max - bounds.min).length(),
        }
    }

    /// This sphere through an affine transform (radius scaled by the largest axis).
    #[must_use]
    pub fn transformed(&self, m: &Mat4) -> Self {
        let scale = m
            .x_axis
            .truncate()
            .length()
            .max(m.y_axis.truncate().length())
            .max(m.z_axis.truncate().length());
        Self {
            center: m.transform_point3(self.center),
            radius: self.radius * scale,
        }
    }
}

/// What the plan needs to know of the scene's geometry, computed once per scene.
#[derive(Clone, Debug, Default)]
pub struct SceneSummary {
    /// Local bounding sphere of each primitive, per mesh.
    pub primitive_spheres: Vec<Vec<Sphere>>,
    /// Local bounding box of each primitive, per mesh (tighter than the sphere for the
    /// test of which draws reach the shadow plane).
    pub primitive_boxes: Vec<Vec<phong_scene::Bounds>>,
    /// Per deformed instance, the local bounding spheres of its deformed primitives,
    /// which replace its mesh's.
    pub deformed_spheres: std::collections::HashMap<usize, Vec<Sphere>>,
}

impl SceneSummary {
    /// Summarises `scene`.
    #[must_use]
    pub fn new(scene: &Scene) -> Self {
        let primitive_boxes: Vec<Vec<phong_scene::Bounds>> = scene
            .meshes
            .iter()
            .map(|m| {
                m.primitives
                    .iter()
                    .map(|p| phong_scene::Bounds::of_points(&p.positions))
                    .collect()
            })
            .collect();
        Self {
            primitive_spheres: primitive_boxes
                .iter()
                .map(|boxes| boxes.iter().map(Sphere::around_box).collect())
                .collect(),
            primitive_boxes,
            deformed_spheres: std::collections::HashMap::new(),
        }
    }

    /// The range of heights above the normalised `plane` that primitive `primitive` of
    /// `mesh` spans placed by `world_from_local`: its box's, exact for the box under an
    /// affine map. `None` for a deformed instance (its vertices left the box) or an
    /// empty primitive.
    #[must_use]
    pub fn plane_heights(
        &self,
        instance: usize,
        mesh: usize,
        primitive: usize,
        world_from_local: &Mat4,
        plane: DVec4,
    ) -> Option<(f64, f64)> {
        if self.deformed_spheres.contains_key(&instance) {
            return None;
        }
        let bounds = self.primitive_boxes.get(mesh)?.get(primitive)?;
        if bounds.is_empty() {
            return None;
        }
        let m = world_from_local.as_dmat4();
        let normal = plane.truncate();
        let center = m.transform_point3(bounds.center().as_dvec3());
        let half = (bounds.max - bounds.min).as_dvec3() * 0.5;
        let reach = normal.dot(m.x_axis.truncate()).abs() * half.x
            + normal.dot(m.y_axis.truncate()).abs() * half.y
            + normal.dot(m.z_axis.truncate()).abs() * half.z;
        let height = normal.dot(center) + plane.w;
        Some((height - reach, height + reach))
    }

    /// The local bounding sphere of primitive `primitive` of instance `instance` (of
    /// mesh `mesh`): its deformed one where it is deformed; `None` if unknown.
    #[must_use]
    pub fn sphere(&self, instance: usize, mesh: usize, primitive: usize) -> Option<Sphere> {
        self.deformed_spheres
            .get(&instance)
            .or_else(|| self.primitive_spheres.get(mesh))
            .and_then(|s| s.get(primitive))
            .copied()
    }
}

/// One draw of one primitive of one instance.
#[derive(Clone, Copy, Debug)]
pub struct DrawPlan {
    /// Index into `scene.instances`.
    pub instance: usize,
    /// Primitive index within the instance's mesh.
    pub primitive: usize,
    /// Index into `scene.materials` (`None`: GL's default material).
    pub material: Option<usize>,
    /// The uniform data.
    pub uniform: GpuDraw,
    /// Drawn after opaque geometry with blending.
    pub blended: bool,
    /// Back faces drawn (glTF `doubleSided`).
    pub double_sided: bool,
    /// Alpha mode MASK (fragments below the cutoff discarded).
    pub alpha_mask: bool,
    /// The instance's transform flips the winding.
    pub flips_winding: bool,
}

/// One light's shadow pass.
#[derive(Clone, Copy, Debug)]
pub struct ShadowPlan {
    /// Index into the frame's light list.
    pub light: usize,
    /// Mask slot: layer `slot / 4`, channel `slot % 4`.
    pub slot: u32,
    /// The uniform data.
    pub uniform: GpuShadowPass,
}

/// The ground: a square on the shadow plane under the scene.
#[derive(Clone, Copy, Debug)]
pub struct GroundPlan {
    /// Its four corners, counter-clockwise seen from the side the normal points to.
    pub corners: [Vec3; 4],
    /// Its normal.
    pub normal: Vec3,
    /// The uniform data (all lights, the ground material).
    pub uniform: GpuDraw,
    /// The ground's own pipeline features: the scene's, less textures and (for its
    /// material) specular.
    pub specialization: Specialization,
}

/// Everything one frame draws.
#[derive(Clone, Debug)]
pub struct FramePlan {
    /// The enabled lights.
    pub lights: Vec<GpuLight>,
    /// Each draw's light list, concatenated.
    pub light_indices: Vec<u32>,
    /// Draws in order: opaque and masked, then blended back to front.
    pub draws: Vec<DrawPlan>,
    /// The ground, when shown.
    pub ground: Option<GroundPlan>,
    /// Shadow passes.
    pub shadows: Vec<ShadowPlan>,
    /// With plane-space masks ([`ShadowMasks::Plane`]) and shadows, the rows that take a
    /// world point to its mask texture coordinates.
    pub mask_uv: Option<[glam::Vec4; 2]>,
    /// With `mask_uv`, the corners of the square the plane-space masks cover (for
    /// [`plane_mask_side`]).
    pub mask_square: Option<[glam::DVec3; 4]>,
    /// The normalised shadow plane, oriented so that its normal is the scene's up side.
    pub plane: DVec4,
    /// How far from the plane a point still lies on it ([`plane_tolerance`]).
    pub plane_tolerance: f32,
    /// Pipeline features.
    pub specialization: Specialization,
    /// Light entries skipped by culling, summed over draws.
    pub culled_light_draws: usize,
    /// Things the user should know (lights in the plane, shadow limit).
    pub warnings: Vec<String>,
}

/// Whether a material reflects specular light.
fn has_specular(material: &Material) -> bool {
    material.specular.truncate() != Vec3::ZERO
}

/// Plans a frame of `scene` seen through `view`.
pub fn plan_frame(
    scene: &Scene,
    summary: &SceneSummary,
    view: &View,
    settings: &RenderSettings,
) -> Result<FramePlan, RenderError> {
    settings
        .light_model
        .validate()
        .map_err(|source| RenderError::Invalid {
            what: "light model".to_owned(),
            source,
        })?;
    settings
        .ground_material
        .validate()
        .map_err(|source| RenderError::Invalid {
            what: "ground material".to_owned(),
            source,
        })?;
    let mut warnings = Vec::new();
    let plane = shadows::normalized_plane(scene.shadow_plane)?;
    if settings.shading == Shading::Vertex
        && scene
            .materials
            .iter()
            .any(|m| m.textures.normal.is_some() || m.textures.occlusion.is_some())
    {
        warnings.push(
            "per-vertex shading ignores normal and occlusion textures (they apply per fragment)"
                .to_owned(),
        );
    }

    // Enabled lights, validated.
    let mut enabled: Vec<(usize, Light)> = Vec::new();
    let mut ranges: Vec<Option<f32>> = Vec::new();
    let mut casting: Vec<bool> = Vec::new();
    for (index, light) in scene.lights.iter().enumerate() {
        if !light.enabled {
            continue;
        }
        light.gl.validate().map_err(|source| RenderError::Invalid {
            what: format!("light {index}"),
            source,
        })?;
        enabled.push((index, light.gl));
        ranges.push(light.cull_range());
        casting.push(light.casts_shadows);
    }

    // Shadows: the brightest lights at the scene's centre first.
    let origin = scene.bounds.center().as_dvec3();
    let tolerance = plane_tolerance(&scene.bounds, plane);
    let square = draws::GroundSquare::new(scene, plane, settings);
    let plane_masks = settings.shadow_masks != ShadowMasks::Screen;
    let mask_clip_from_world = if plane_masks {
        square.mask_clip_from_world()
    } else {
        view.clip_from_world().as_dmat4()
    };
    let (shadows, slots) = if settings.shadows {
        shadows::plan_shadows(
            &enabled,
            &casting,
            plane,
            origin,
            mask_clip_from_world,
            tolerance,
            &mut warnings,
        )
    } else {
        (Vec::new(), vec![None; enabled.len()])
    };
    let lights: Vec<GpuLight> = enabled
        .iter()
        .zip(&slots)
        .map(|((_, l), slot)| GpuLight::new(l, *slot))
        .collect();

    // The groups of the draws' light lists (mesh.wgsl loops over each apart).
    let list_groups = draws::list_groups(&lights);
    let mut spec = Specialization {
        per_fragment: settings.shading == Shading::Fragment,
        two_sided: settings.light_model.two_side,
        separate_specular: settings.light_model.separate_specular,
        local_viewer: settings.light_model.local_viewer,
        srgb_output: settings.color == crate::settings::ColorOutput::Srgb,
        has_directional: enabled.iter().any(|(_, l)| l.is_directional()),
        has_positional: enabled.iter().any(|(_, l)| !l.is_directional()),
        has_attenuation: enabled
            .iter()
            .any(|(_, l)| !l.is_directional() && l.is_attenuated()),
        has_spot: enabled.iter().any(|(_, l)| l.is_spot()),
        has_specular: false,
        has_gltf_falloff: enabled.iter().any(|(_, l)| !l.falloff.is_gl()),
        has_textures: false,
        plane_receivers: false,
        shadow_layers: shadows.len().div_ceil(4) as u32,
        light_groups: list_groups.iter().fold(0, |bits, g| bits | 1 << g),
    };
    let any_light_specular = enabled
        .iter()
        .any(|(_, l)| l.specular.truncate() != Vec3::ZERO);

    let draws::Draws {
        mut draws,
        mut light_indices,
        culled_light_draws,
    } = draws::plan_draws(
        scene,
        summary,
        view,
        settings,
        &enabled,
        &ranges,
        plane,
        !shadows.is_empty(),
        tolerance,
        any_light_specular,
        &mut spec,
    )?;
    for draw in &mut draws {
        draws::group_light_list(&mut light_indices, &list_groups, &mut draw.uniform);
    }
    let ground = if settings.show_ground {
        let offset = light_indices.len() as u32;
        light_indices.extend(0..enabled.len() as u32);
        let ground_spec = Specialization {
            has_specular: has_specular(&settings.ground_material) && any_light_specular,
            has_textures: false,
            // The ground reads the masks anyway (IS_GROUND).
            plane_receivers: false,
            ..spec
        };
        let mut ground = draws::ground_plan(
            &square,
            plane,
            settings,
            offset,
            enabled.len() as u32,
            ground_spec,
        );
        draws::group_light_list(&mut light_indices, &list_groups, &mut ground.uniform);
        Some(ground)
    } else {
        None
    };
    Ok(FramePlan {
        lights,
        light_indices,
        draws,
        ground,
        mask_uv: (plane_masks && !shadows.is_empty())
            .then(|| square.mask_uv_rows().map(|row| row.as_vec4())),
        mask_square: (plane_masks && !shadows.is_empty()).then(|| square.corners()),
        shadows,
        plane,
        plane_tolerance: tolerance,
        specialization: spec,
        culled_light_draws,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::MAX_SHADOW_LIGHTS;
    use glam::{Vec3, Vec4};

    /// A white point light at `position`.
    pub(super) fn point_light(position: Vec3) -> Light {
        Light {
            position: position.extend(1.0),
            ..Light::gl_default(1)
        }
    }

    fn scene_with_lights(lights: Vec<Light>) -> Scene {
        Scene {
            lights: lights
                .into_iter()
                .map(|gl| phong_scene::SceneLight::added(None, gl))
                .collect(),
            ..Scene::empty()
        }
    }

    fn test_view() -> View {
        crate::camera::orbit_view(
            &phong_scene::Bounds {
                min: Vec3::splat(-1.0),
                max: Vec3::splat(1.0),
            },
            crate::camera::Orbit::default(),
            1.0,
        )
    }

    fn plan(scene: &Scene) -> FramePlan {
        let view = test_view();
        plan_frame(
            scene,
            &SceneSummary::new(scene),
            &view,
            &RenderSettings::default(),
        )
        .expect("plans")
    }

    /// A quad lying flat at height 0.3 above the floor, 2 wide: its bounding sphere
    /// (radius 1.41) reaches the floor, its box does not, so it gets no on-plane test;
    /// moved down onto the floor, it does. The box's heights under a rotation are the
    /// vertices' extremes.
    #[test]
    fn only_draws_whose_box_reaches_the_plane_receive_its_shadows() {
        let quad = phong_scene::Primitive {
            positions: vec![
                [-1.0, 0.0, -1.0],
                [1.0, 0.0, -1.0],
                [1.0, 0.0, 1.0],
                [-1.0, 0.0, 1.0],
            ],
            normals: vec![[0.0, 1.0, 0.0]; 4],
            indices: vec![0, 2, 1, 0, 3, 2],
            ..phong_scene::Primitive::default()
        };
        let at = |height: f32| {
            let mut scene = scene_with_lights(vec![point_light(Vec3::new(0.0, 3.0, 0.0))]);
            scene.meshes = vec![phong_scene::Mesh {
                primitives: vec![quad.clone()],
                ..phong_scene::Mesh::default()
            }];
            scene.instances = vec![phong_scene::Instance {
                node: 0,
                name: None,
                mesh: 0,
                world_from_local: Mat4::from_translation(Vec3::new(0.0, height, 0.0)),
                normal_matrix: glam::Mat3::IDENTITY,
                flips_winding: false,
                placement: None,
                skin: None,
            }];
            scene.shadow_plane = DVec4::new(0.0, 1.0, 0.0, 0.0);
            scene.bounds = phong_scene::Bounds {
                min: Vec3::new(-1.0, 0.0, -1.0),
                max: Vec3::new(1.0, height, 1.0),
            };
            scene
        };
        let receives = |scene: &Scene| {
            plan(scene).draws[0].uniform.flags & crate::gpu_types::DRAW_ON_SHADOW_PLANE != 0
        };
        assert!(!receives(&at(0.3)), "a quad above the floor is no receiver");
        assert!(receives(&at(0.0)), "a quad on the floor receives");

        let summary = SceneSummary::new(&at(0.0));
        let turned = Mat4::from_rotation_x(0.5) * Mat4::from_translation(Vec3::Y);
        let (low, high) = summary
            .plane_heights(0, 0, 0, &turned, DVec4::new(0.0, 1.0, 0.0, 0.0))
            .expect("a box");
        let heights: Vec<f64> = quad
            .positions
            .iter()
            .map(|&p| f64::from(turned.transform_point3(Vec3::from(p)).y))
            .collect();
        let (min, max) = heights
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &h| (a.min(h), b.max(h)));
        assert!(
            (low - min).abs() < 1e-6 && (high - max).abs() < 1e-6,
            "{low} {high} {min} {max}"
        );
    }

    #[test]
    fn lights_in_the_plane_cast_no_shadow_and_say_so() {
        let in_plane = point_light(Vec3::new(1.0, 0.0, 0.0));
        let grazing = Light {
            position: Vec4::new(1.0, 0.0, 0.0, 0.0),
            ..Light::gl_default(1)
        };
        let above = point_light(Vec3::new(0.0, 2.0, 0.0));
        let below = point_light(Vec3::new(0.0, -2.0, 0.0));
        let p = plan(&scene_with_lights(vec![in_plane, grazing, above, below]));
        // Only the lights off the plane cast shadows (the one below onto the underside).
        let casting: Vec<usize> = p.shadows.iter().map(|s| s.light).collect();
        assert_eq!(casting.len(), 2, "{casting:?}");
        assert!(casting.contains(&2) && casting.contains(&3));
        assert!(
            p.warnings
                .iter()
                .any(|w| w.contains("light 0 lies in the shadow plane"))
        );
        assert!(
            p.warnings
                .iter()
                .any(|w| w.contains("light 1 is directional and parallel"))
        );
        // Every light still lights the scene.
        assert_eq!(p.lights.len(), 4);
    }

    #[test]
    fn shadows_are_capped_and_the_rest_reported() {
        let lights = (0..MAX_SHADOW_LIGHTS + 3)
            .map(|k| point_light(Vec3::new(k as f32, 3.0, 0.0)))
            .collect();
        let p = plan(&scene_with_lights(lights));
        assert_eq!(p.shadows.len(), MAX_SHADOW_LIGHTS);
        assert!(
            p.warnings
                .iter()
                .any(|w| w.contains("3 more light the scene"))
        );
        let slots: std::collections::BTreeSet<u32> = p.shadows.iter().map(|s| s.slot).collect();
        assert_eq!(slots.len(), MAX_SHADOW_LIGHTS, "slots are distinct");
    }

    /// A light that casts no shadows lights the scene but gets no shadow pass; the
    /// casting lights' slots stay in light order.
    #[test]
    fn a_light_that_casts_no_shadows_has_no_pass() {
        let mut scene = scene_with_lights(vec![
            point_light(Vec3::new(0.0, 3.0, 0.0)),
            point_light(Vec3::new(1.0, 3.0, 0.0)),
            point_light(Vec3::new(2.0, 3.0, 0.0)),
        ]);
        scene.lights[1].casts_shadows = false;
        let p = plan(&scene);
        assert_eq!(p.lights.len(), 3);
        let lights: Vec<usize> = p.shadows.iter().map(|s| s.light).collect();
        assert_eq!(lights, vec![0, 2]);
        let slots: Vec<u32> = p.shadows.iter().map(|s| s.slot).collect();
        assert_eq!(slots, vec![0, 1]);
    }

    #[test]
    fn disabled_and_invalid_lights() {
        let mut scene = scene_with_lights(vec![point_light(Vec3::Y), point_light(Vec3::Y)]);
        scene.lights[0].enabled = false;
        assert_eq!(plan(&scene).lights.len(), 1);
        scene.lights[1].gl.spot_cutoff = 100.0;
        let view = test_view();
        let error = plan_frame(
            &scene,
            &SceneSummary::new(&scene),
            &view,
            &RenderSettings::default(),
        )
        .expect_err("cutoff 100 is illegal");
        assert!(error.to_string().contains("light 1"), "{error}");
        assert!(error.to_string().contains("spot_cutoff"), "{error}");
    }
}
