//! What one frame draws, decided on the CPU and testable without a GPU: the lights in
//! GPU form, each draw's light list (lights that cannot reach it skipped), draw order
//! (opaque, then blended back to front), the shadow passes, and the pipeline
//! specialisation.

use glam::{DMat4, DVec3, DVec4, Mat4, Vec3};
use phong_core::{Falloff, Light, Material, PlanarShadow, ShadowError};
use phong_scene::{AlphaMode, Scene};

use crate::camera::{View, bounding_radius};
use crate::error::RenderError;
use crate::gpu_types::{
    DRAW_ALPHA_BLEND, DRAW_ALPHA_MASK, DRAW_BASE_TEXTURE, DRAW_EMISSIVE_TEXTURE, DRAW_MR_TEXTURE,
    DRAW_ON_SHADOW_PLANE, DRAW_VERTEX_COLORS, GpuDraw, GpuLight, GpuMaterial, GpuShadowPass,
    IDENTITY_UV, mat3_columns, mat4,
};
use crate::settings::{MAX_SHADOW_LIGHTS, RenderSettings, Shading};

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
}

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
        let mut bounds = phong_scene::Bounds::EMPTY;
        for p in points {
            bounds.add(Vec3::from_array(*p));
        }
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
}

impl SceneSummary {
    /// Summarises `scene`.
    #[must_use]
    pub fn new(scene: &Scene) -> Self {
        Self {
            primitive_spheres: scene
                .meshes
                .iter()
                .map(|m| {
                    m.primitives
                        .iter()
                        .map(|p| Sphere::around(&p.positions))
                        .collect()
                })
                .collect(),
        }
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

/// Does light `light` possibly contribute to points within `sphere`? `false` only where
/// the model gives exactly 0 (beyond a glTF range, outside a spot cone), or, with a
/// positive `threshold`, where the largest possible contribution is below it. `range` is
/// the scene light's glTF range: beyond it glTF lights have no effect, and the importer
/// promises that GL-fitted lights are culled there too.
#[must_use]
pub fn light_reaches(light: &Light, range: Option<f32>, sphere: &Sphere, threshold: f32) -> bool {
    if light.is_directional() {
        return true;
    }
    let p = light.position.as_dvec4();
    let position = p.truncate() / p.w;
    let to_center = sphere.center.as_dvec3() - position;
    let distance = to_center.length();
    let radius = f64::from(sphere.radius);
    // A margin against rounding in the shader: cull only what is clearly out.
    let margin = 1e-4 * (distance + radius) + 1e-6;
    let nearest = (distance - radius - margin).max(0.0);
    let range = match light.falloff {
        Falloff::Gltf { range, .. } => range,
        Falloff::Gl => range,
    };
    if let Some(r) = range
        && nearest >= f64::from(r)
    {
        return false;
    }
    if light.is_spot() && distance > radius + margin {
        let axis = light.spot_direction.as_dvec3().normalize_or_zero();
        let angle_to_center = (to_center / distance).dot(axis).clamp(-1.0, 1.0).acos();
        let half_angle = (radius / distance).asin();
        let cutoff = f64::from(light.spot_cutoff).to_radians();
        if angle_to_center - half_angle > cutoff + 1e-4 {
            return false;
        }
    }
    if threshold > 0.0 && matches!(light.falloff, Falloff::Gl) {
        let a0 = f64::from(light.constant_attenuation);
        let a1 = f64::from(light.linear_attenuation);
        let a2 = f64::from(light.quadratic_attenuation);
        let denominator = a0 + a1 * nearest + a2 * nearest * nearest;
        let strongest = (light.ambient.truncate().abs()
            + light.diffuse.truncate().abs()
            + light.specular.truncate().abs())
        .max_element();
        if denominator > 0.0 && f64::from(strongest) / denominator < f64::from(threshold) {
            return false;
        }
    }
    true
}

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
    let plane = normalized_plane(settings.shadow_plane.unwrap_or(scene.shadow_plane))?;

    // Enabled lights, validated.
    let mut enabled: Vec<(usize, Light)> = Vec::new();
    let mut ranges: Vec<Option<f32>> = Vec::new();
    for (index, light) in scene.lights.iter().enumerate() {
        if !light.enabled {
            continue;
        }
        light.gl.validate().map_err(|source| RenderError::Invalid {
            what: format!("light {index}"),
            source,
        })?;
        enabled.push((index, light.gl));
        ranges.push(light.range);
    }

    // Shadows: the brightest lights at the scene's centre first.
    let origin = scene.bounds.center().as_dvec3();
    let tolerance = plane_tolerance(&scene.bounds, plane);
    let mut shadows = Vec::new();
    let mut slots: Vec<Option<u32>> = vec![None; enabled.len()];
    if settings.shadows {
        let mut order: Vec<usize> = (0..enabled.len()).collect();
        let strength =
            |l: &Light| f64::from(l.diffuse.truncate().max_element()) * attenuation_at(l, origin);
        order.sort_by(|&a, &b| {
            strength(&enabled[b].1)
                .partial_cmp(&strength(&enabled[a].1))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let clip_from_world = view.clip_from_world().as_dmat4();
        let mut skipped = 0;
        for k in order {
            let (index, light) = &enabled[k];
            match PlanarShadow::new(plane, light.position.as_dvec4()) {
                Ok(shadow) => {
                    if shadows.len() == MAX_SHADOW_LIGHTS {
                        skipped += 1;
                        continue;
                    }
                    let slot = shadows.len() as u32;
                    slots[k] = Some(slot);
                    shadows.push(ShadowPlan {
                        light: k,
                        slot,
                        uniform: shadow_uniform(&shadow, origin, clip_from_world, tolerance),
                    });
                }
                Err(ShadowError::LightInPlane { .. }) => warnings.push(format!(
                    "light {index} lies in the shadow plane: it casts no shadow"
                )),
                Err(ShadowError::GrazingLight { .. }) => warnings.push(format!(
                    "light {index} is directional and parallel to the shadow plane: it casts no shadow"
                )),
                Err(e) => warnings.push(format!("light {index} casts no shadow: {e}")),
            }
        }
        // Mask slots in light order, not brightness order: a light made brighter or
        // dimmer keeps its slot, so the renderer's kept masks stay valid.
        shadows.sort_by_key(|s| s.light);
        for (slot, shadow) in shadows.iter_mut().enumerate() {
            shadow.slot = slot as u32;
            slots[shadow.light] = Some(slot as u32);
        }
        if skipped > 0 {
            warnings.push(format!(
                "shadows drawn for the {MAX_SHADOW_LIGHTS} brightest lights; {skipped} more light the scene without casting shadows"
            ));
        }
    }
    let lights: Vec<GpuLight> = enabled
        .iter()
        .zip(&slots)
        .map(|((_, l), slot)| GpuLight::new(l, *slot))
        .collect();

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
    };
    let any_light_specular = enabled
        .iter()
        .any(|(_, l)| l.specular.truncate() != Vec3::ZERO);

    // Draws.
    let eye = view.eye;
    let mut light_indices = Vec::new();
    let mut opaque: Vec<(f32, DrawPlan)> = Vec::new();
    let mut blended: Vec<(f32, DrawPlan)> = Vec::new();
    let mut culled_light_draws = 0;
    for (instance_index, instance) in scene.instances.iter().enumerate() {
        let mesh = scene.meshes.get(instance.mesh).ok_or_else(|| {
            RenderError::Scene(format!(
                "instance {instance_index} uses mesh {} of {}",
                instance.mesh,
                scene.meshes.len()
            ))
        })?;
        for (primitive_index, primitive) in mesh.primitives.iter().enumerate() {
            if primitive.indices.is_empty() {
                continue;
            }
            let material = match primitive.material {
                Some(m) => Some(scene.materials.get(m).ok_or_else(|| {
                    RenderError::Scene(format!(
                        "mesh {} primitive {primitive_index} uses material {m} of {}",
                        instance.mesh,
                        scene.materials.len()
                    ))
                })?),
                None => None,
            };
            let sphere = summary
                .primitive_spheres
                .get(instance.mesh)
                .and_then(|s| s.get(primitive_index))
                .copied()
                .unwrap_or(Sphere {
                    center: Vec3::ZERO,
                    radius: f32::INFINITY,
                })
                .transformed(&instance.world_from_local);
            let light_offset = light_indices.len() as u32;
            let lit = material.is_none_or(|m| m.lit);
            if lit {
                for (k, (_, light)) in enabled.iter().enumerate() {
                    if light_reaches(light, ranges[k], &sphere, settings.cull_threshold) {
                        light_indices.push(k as u32);
                    } else {
                        culled_light_draws += 1;
                    }
                }
            }
            let light_count = light_indices.len() as u32 - light_offset;
            let (mut uniform, is_blended, double_sided) = draw_uniform(
                scene,
                material,
                primitive.colors.is_some(),
                &instance.world_from_local,
                instance.normal_matrix,
                light_offset,
                light_count,
                &mut spec,
                any_light_specular,
            );
            // Fragments of this draw may lie on the plane: they receive its shadows.
            let height = plane.truncate().dot(sphere.center.as_dvec3()) + plane.w;
            if !shadows.is_empty()
                && height.abs() <= f64::from(sphere.radius) + f64::from(tolerance)
            {
                uniform.flags |= DRAW_ON_SHADOW_PLANE;
                spec.plane_receivers = true;
            }
            let plan = DrawPlan {
                instance: instance_index,
                primitive: primitive_index,
                material: primitive.material,
                uniform,
                blended: is_blended,
                double_sided,
                alpha_mask: uniform.flags & DRAW_ALPHA_MASK != 0,
                flips_winding: instance.flips_winding,
            };
            let distance = sphere.center.distance_squared(eye);
            if is_blended {
                blended.push((distance, plan));
            } else {
                opaque.push((distance, plan));
            }
        }
    }
    // Opaque front to back (hidden fragments fail the depth test before shading),
    // blended back to front (each blends over what is behind it).
    opaque.sort_by(|a, b| a.0.total_cmp(&b.0));
    blended.sort_by(|a, b| b.0.total_cmp(&a.0));
    let draws: Vec<DrawPlan> = opaque.into_iter().chain(blended).map(|(_, d)| d).collect();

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
        Some(ground_plan(
            scene,
            plane,
            settings,
            offset,
            enabled.len() as u32,
            ground_spec,
        ))
    } else {
        None
    };
    Ok(FramePlan {
        lights,
        light_indices,
        draws,
        ground,
        shadows,
        plane,
        plane_tolerance: tolerance,
        specialization: spec,
        culled_light_draws,
        warnings,
    })
}

fn attenuation_at(light: &Light, x: DVec3) -> f64 {
    if light.is_directional() {
        return 1.0;
    }
    let p = light.position.as_dvec4();
    let d = (p.truncate() / p.w - x).length();
    let denominator = f64::from(light.constant_attenuation)
        + f64::from(light.linear_attenuation) * d
        + f64::from(light.quadratic_attenuation) * d * d;
    if denominator > 0.0 {
        1.0 / denominator
    } else {
        f64::MAX
    }
}

/// How far from the shadow plane (normalised) a point of a scene with `bounds` still lies
/// on it, for receiving shadows there and casting none: a ten-thousandth of the scene's
/// size (a floor modelled a little off the plane under the scene's lowest point is on
/// it), or the rounding of f32 coordinates of that magnitude where larger, but at most a
/// hundredth of the size. Zero for an empty or point-sized scene.
#[must_use]
pub fn plane_tolerance(bounds: &phong_scene::Bounds, plane: DVec4) -> f32 {
    if bounds.is_empty() {
        return 0.0;
    }
    let size = f64::from((bounds.max - bounds.min).length());
    let magnitude = f64::from(bounds.min.abs().max(bounds.max.abs()).max_element()) + plane.w.abs();
    let rounding = 16.0 * f64::from(f32::EPSILON) * magnitude;
    rounding.min(1e-2 * size).max(1e-4 * size) as f32
}

/// The plane normalised (unit normal), or an error naming what is wrong.
fn normalized_plane(plane: DVec4) -> Result<DVec4, RenderError> {
    let bad = |reason: &str| RenderError::ShadowPlane {
        plane: plane.to_array(),
        reason: reason.to_owned(),
    };
    if !plane.is_finite() {
        return Err(bad("a component is not finite"));
    }
    let length = plane.truncate().length();
    if length == 0.0 || !length.is_normal() {
        return Err(bad("its normal (A, B, C) is zero"));
    }
    Ok(plane / length)
}

/// The shadow pass uniform of one light: the rebased matrix combined with the camera in
/// f64, so that f32 keeps the precision of coordinates near the scene's centre.
fn shadow_uniform(
    shadow: &PlanarShadow,
    origin: DVec3,
    clip_from_world: DMat4,
    min_height: f32,
) -> GpuShadowPass {
    let clip_from_rebased =
        clip_from_world * DMat4::from_translation(origin) * shadow.matrix_about(origin);
    let plane = shadow.plane();
    let rebased_plane = plane
        .truncate()
        .extend(plane.w + plane.truncate().dot(origin));
    let light_height = match shadow.light() {
        phong_core::ShadowLight::Point(_) => shadow.light_height() as f32,
        phong_core::ShadowLight::Directional(_) => f32::MAX,
    };
    GpuShadowPass {
        clip_from_rebased: mat4(clip_from_rebased.as_mat4()),
        origin: origin.as_vec3().extend(1.0).to_array(),
        plane: rebased_plane.as_vec4().to_array(),
        light_height,
        min_height,
        pad: [0.0; 2],
    }
}

#[allow(clippy::too_many_arguments)]
fn draw_uniform(
    scene: &Scene,
    material: Option<&phong_scene::SceneMaterial>,
    has_colors: bool,
    world_from_local: &Mat4,
    normal_matrix: glam::Mat3,
    light_offset: u32,
    light_count: u32,
    spec: &mut Specialization,
    any_light_specular: bool,
) -> (GpuDraw, bool, bool) {
    let mut flags = 0;
    if has_colors {
        flags |= DRAW_VERTEX_COLORS;
    }
    let mut uniform = GpuDraw {
        world_from_local: mat4(*world_from_local),
        normal_matrix: mat3_columns(normal_matrix),
        front: GpuMaterial::from(&Material::GL_DEFAULT),
        back: GpuMaterial::from(&Material::GL_DEFAULT),
        base_color_factor: [1.0; 4],
        uv_transform: IDENTITY_UV,
        metallic: 1.0,
        roughness: 1.0,
        alpha_cutoff: 0.5,
        flags,
        light_offset,
        light_count,
        pad: [0; 2],
    };
    let Some(m) = material else {
        return (uniform, false, false);
    };
    uniform.front = GpuMaterial::from(&m.phong.front);
    uniform.back = GpuMaterial::from(&m.phong.back);
    if any_light_specular
        && m.lit
        && (has_specular(&m.phong.front)
            || has_specular(&m.phong.back)
            || m.textures.metallic_roughness.is_some())
    {
        spec.has_specular = true;
    }
    let mut blended = false;
    match m.alpha {
        AlphaMode::Opaque => {}
        AlphaMode::Mask { cutoff } => {
            uniform.flags |= DRAW_ALPHA_MASK;
            uniform.alpha_cutoff = cutoff;
        }
        AlphaMode::Blend => {
            uniform.flags |= DRAW_ALPHA_BLEND;
            blended = true;
        }
    }
    if let phong_scene::MaterialSource::MetallicRoughness {
        base_color,
        metallic,
        roughness,
        ..
    } = m.source
    {
        uniform.base_color_factor = base_color;
        uniform.metallic = metallic;
        uniform.roughness = roughness;
    }
    let slots = [
        (0, m.textures.base_color, DRAW_BASE_TEXTURE),
        (1, m.textures.emissive, DRAW_EMISSIVE_TEXTURE),
        (2, m.textures.metallic_roughness, DRAW_MR_TEXTURE),
    ];
    for (slot, texture, flag) in slots {
        let Some(t) = texture else { continue };
        if t.image >= scene.images.len() {
            continue;
        }
        // Emissive textures only matter where there is emission; metallic-roughness
        // only for lit metallic-roughness materials.
        if flag == DRAW_MR_TEXTURE
            && !(m.lit
                && matches!(
                    m.source,
                    phong_scene::MaterialSource::MetallicRoughness { .. }
                ))
        {
            continue;
        }
        uniform.flags |= flag;
        spec.has_textures = true;
        let [r0, r1] = uv_rows(t.transform);
        uniform.uv_transform[2 * slot] = [r0[0], r0[1], r0[2], t.tex_coord.min(1) as f32];
        uniform.uv_transform[2 * slot + 1] = [r1[0], r1[1], r1[2], 0.0];
    }
    (uniform, blended, m.double_sided)
}

/// KHR_texture_transform as the two rows of `T * R * S` (the extension's order).
#[must_use]
pub fn uv_rows(transform: Option<phong_scene::TextureTransform>) -> [[f32; 3]; 2] {
    let Some(t) = transform else {
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    };
    let (s, c) = t.rotation.sin_cos();
    let [sx, sy] = t.scale;
    let [ox, oy] = t.offset;
    // Rows (c, s) and (-s, c): the extension's sample TextureTransformTest (its arrow
    // points at the green marker only so) and its GLSL `mat3(c, s, 0, -s, c, 0, 0, 0, 1)`
    // read row by row, as glTF viewers do. With v pointing down the image, this turns
    // the texture counter-clockwise as seen.
    [[c * sx, s * sy, ox], [-s * sx, c * sy, oy]]
}

fn ground_plan(
    scene: &Scene,
    plane: DVec4,
    settings: &RenderSettings,
    light_offset: u32,
    light_count: u32,
    specialization: Specialization,
) -> GroundPlan {
    let normal = plane.truncate();
    let bounds = if scene.bounds.is_empty() {
        phong_scene::Bounds {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        }
    } else {
        scene.bounds
    };
    let center = bounds.center().as_dvec3();
    // The centre's foot on the plane.
    let foot = center - normal * (normal.dot(center) + plane.w);
    let scale = if settings.ground_scale.is_finite() && settings.ground_scale > 0.0 {
        settings.ground_scale
    } else {
        2.0
    };
    let half = f64::from(bounding_radius(&bounds) * scale);
    let material = &settings.ground_material;
    let helper = if normal.x.abs() < 0.9 {
        DVec3::X
    } else {
        DVec3::Y
    };
    let u = normal.cross(helper).normalize();
    let v = normal.cross(u);
    let corners = [
        foot + (-u - v) * half,
        foot + (u - v) * half,
        foot + (u + v) * half,
        foot + (-u + v) * half,
    ]
    .map(|c| c.as_vec3());
    let uniform = GpuDraw {
        world_from_local: mat4(Mat4::IDENTITY),
        normal_matrix: mat3_columns(glam::Mat3::IDENTITY),
        front: GpuMaterial::from(material),
        back: GpuMaterial::from(material),
        base_color_factor: [1.0; 4],
        uv_transform: IDENTITY_UV,
        metallic: 1.0,
        roughness: 1.0,
        alpha_cutoff: 0.5,
        flags: 0,
        light_offset,
        light_count,
        pad: [0; 2],
    };
    GroundPlan {
        corners,
        normal: normal.as_vec3(),
        uniform,
        specialization,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Vec3, Vec4};

    /// A ten-thousandth of the scene's size; the rounding of f32 coordinates far from the
    /// origin, up to a hundredth of the size; nothing for an empty scene.
    #[test]
    fn plane_tolerance_follows_size_and_coordinates() {
        let bounds = |min: Vec3, max: Vec3| phong_scene::Bounds { min, max };
        let plane = DVec4::new(0.0, 1.0, 0.0, 0.0);
        let unit = plane_tolerance(&bounds(Vec3::ZERO, Vec3::new(3.0, 4.0, 0.0)), plane);
        assert!((unit - 5e-4).abs() < 1e-9, "{unit}");
        let far = bounds(
            Vec3::splat(1e4),
            Vec3::splat(1e4) + Vec3::new(3.0, 4.0, 0.0),
        );
        let rounding = 16.0 * f32::EPSILON * (1e4 + 4.0);
        assert!((plane_tolerance(&far, plane) - rounding).abs() < 1e-6);
        let very_far = bounds(
            Vec3::splat(1e6),
            Vec3::splat(1e6) + Vec3::new(3.0, 4.0, 0.0),
        );
        assert!((plane_tolerance(&very_far, plane) - 5e-2).abs() < 1e-6);
        assert_eq!(plane_tolerance(&phong_scene::Bounds::EMPTY, plane), 0.0);
    }

    fn point_light(position: Vec3) -> Light {
        Light {
            position: position.extend(1.0),
            ..Light::gl_default(1)
        }
    }

    #[test]
    fn directional_and_plain_point_lights_reach_everything() {
        let far = Sphere {
            center: Vec3::splat(1e6),
            radius: 1.0,
        };
        assert!(light_reaches(&Light::gl_default(0), None, &far, 0.0));
        assert!(light_reaches(&point_light(Vec3::ZERO), None, &far, 0.0));
    }

    #[test]
    fn gltf_range_culls_only_beyond_the_range() {
        let mut light = point_light(Vec3::ZERO);
        light.falloff = Falloff::Gltf {
            range: Some(10.0),
            inner_cone: 0.0,
        };
        let sphere = |x: f32| Sphere {
            center: Vec3::new(x, 0.0, 0.0),
            radius: 1.0,
        };
        assert!(light_reaches(&light, None, &sphere(10.5), 0.0));
        assert!(!light_reaches(&light, None, &sphere(11.1), 0.0));
        // A GL-fitted light with the scene's range: culled there too.
        light.falloff = Falloff::Gl;
        assert!(light_reaches(&light, None, &sphere(11.1), 0.0));
        assert!(!light_reaches(&light, Some(10.0), &sphere(11.1), 0.0));
    }

    #[test]
    fn spot_cone_culls_spheres_wholly_outside() {
        let mut light = point_light(Vec3::ZERO);
        light.spot_direction = Vec3::NEG_Z;
        light.spot_cutoff = 30.0;
        let on_axis = Sphere {
            center: Vec3::new(0.0, 0.0, -10.0),
            radius: 1.0,
        };
        let behind = Sphere {
            center: Vec3::new(0.0, 0.0, 10.0),
            radius: 1.0,
        };
        // Centre at 33 degrees, radius reaching back inside the cone.
        let edge = Sphere {
            center: Vec3::new(
                10.0 * 33f32.to_radians().sin(),
                0.0,
                -10.0 * 33f32.to_radians().cos(),
            ),
            radius: 1.0,
        };
        assert!(light_reaches(&light, None, &on_axis, 0.0));
        assert!(!light_reaches(&light, None, &behind, 0.0));
        assert!(light_reaches(&light, None, &edge, 0.0));
        // Containing the light: always reached.
        let around = Sphere {
            center: Vec3::new(0.0, 0.0, 0.5),
            radius: 1.0,
        };
        assert!(light_reaches(&light, None, &around, 0.0));
    }

    #[test]
    fn threshold_culls_faint_attenuated_lights() {
        let mut light = point_light(Vec3::ZERO);
        light.diffuse = Vec4::ONE;
        light.quadratic_attenuation = 1.0;
        let sphere = Sphere {
            center: Vec3::new(100.0, 0.0, 0.0),
            radius: 1.0,
        };
        // Largest contribution about 1 / 99^2 = 1.02e-4.
        assert!(light_reaches(&light, None, &sphere, 1e-4));
        assert!(!light_reaches(&light, None, &sphere, 2e-4));
    }

    fn scene_with_lights(lights: Vec<Light>) -> Scene {
        Scene {
            meshes: Vec::new(),
            instances: Vec::new(),
            materials: Vec::new(),
            images: Vec::new(),
            cameras: Vec::new(),
            lights: lights
                .into_iter()
                .map(|gl| phong_scene::SceneLight::added(None, gl))
                .collect(),
            shadow_plane: DVec4::new(0.0, 1.0, 0.0, 0.0),
            bounds: phong_scene::Bounds::EMPTY,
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

    #[test]
    fn uv_rows_follow_khr_texture_transform() {
        let t = phong_scene::TextureTransform {
            offset: [0.5, 0.25],
            rotation: std::f32::consts::FRAC_PI_2,
            scale: [2.0, 3.0],
        };
        let [r0, r1] = uv_rows(Some(t));
        let apply = |u: f32, v: f32| (r0[0] * u + r0[1] * v + r0[2], r1[0] * u + r1[1] * v + r1[2]);
        // KHR_texture_transform: uv' = T R S uv; (1, 0) scaled to (2, 0), rotated a
        // quarter turn to (0, -2), offset to (0.5, -1.75).
        let (u, v) = apply(1.0, 0.0);
        assert!((u - 0.5).abs() < 1e-6 && (v + 1.75).abs() < 1e-6, "{u} {v}");
        // (0, 1): scaled to (0, 3), rotated to (3, 0), offset to (3.5, 0.25).
        let (u, v) = apply(0.0, 1.0);
        assert!((u - 3.5).abs() < 1e-6 && (v - 0.25).abs() < 1e-6, "{u} {v}");
    }
}
