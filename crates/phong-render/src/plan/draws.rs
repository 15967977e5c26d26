//! The draws of a frame: each primitive of each instance with its material uniform and
//! the lights that can reach it, in drawing order; and the ground.

use glam::{DMat4, DVec3, DVec4, Mat4, Vec3};
use phong_core::{Falloff, Light, Material};
use phong_scene::mapping::MaterialFit;
use phong_scene::{AlphaMode, Scene};

use super::{DrawPlan, GroundPlan, SceneSummary, Specialization, Sphere, has_specular};
use crate::camera::{View, bounding_radius};
use crate::error::RenderError;
use crate::gpu_types::{
    DRAW_ALPHA_BLEND, DRAW_ALPHA_MASK, DRAW_BASE_TEXTURE, DRAW_BOUNDED_SPECULAR,
    DRAW_EMISSIVE_TEXTURE, DRAW_MR_TEXTURE, DRAW_NORMAL_TEXTURE, DRAW_OCCLUSION_TEXTURE,
    DRAW_ON_SHADOW_PLANE, DRAW_VERTEX_COLORS, GpuDraw, GpuLight, GpuMaterial, IDENTITY_UV,
    LIGHT_GROUPS, light_group, mat3_columns, mat4,
};
use crate::settings::RenderSettings;

/// What [`plan_draws`] gives.
pub(super) struct Draws {
    /// Opaque draws front to back, then blended ones back to front.
    pub(super) draws: Vec<DrawPlan>,
    /// Every draw's light list, one after the other (indices into the enabled lights).
    pub(super) light_indices: Vec<u32>,
    /// Light entries skipped by culling, summed over draws.
    pub(super) culled_light_draws: usize,
}

/// The draws of `scene` seen from `view`, each with the `enabled` lights (their cull
/// `ranges` beside) that can reach it; fragments of draws that reach the normalised
/// `plane` (within `tolerance`) receive its shadows when the frame `has_shadows`. Sets
/// what the draws need in `spec`.
#[allow(clippy::too_many_arguments)]
pub(super) fn plan_draws(
    scene: &Scene,
    summary: &SceneSummary,
    view: &View,
    settings: &RenderSettings,
    enabled: &[(usize, Light)],
    ranges: &[Option<f32>],
    plane: DVec4,
    has_shadows: bool,
    tolerance: f32,
    any_light_specular: bool,
    spec: &mut Specialization,
) -> Result<Draws, RenderError> {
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
                .sphere(instance_index, instance.mesh, primitive_index)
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
                primitive.tangents.is_some(),
                &instance.world_from_local,
                instance.normal_matrix,
                light_offset,
                light_count,
                spec,
                any_light_specular,
            );
            // Fragments of this draw may lie on the plane: they receive its shadows. Its
            // box's heights where known (a sphere around a hose above the floor reaches
            // it), else its sphere's.
            let tolerance = f64::from(tolerance);
            let height = plane.truncate().dot(sphere.center.as_dvec3()) + plane.w;
            let (low, high) = summary
                .plane_heights(
                    instance_index,
                    instance.mesh,
                    primitive_index,
                    &instance.world_from_local,
                    plane,
                )
                .unwrap_or((
                    height - f64::from(sphere.radius),
                    height + f64::from(sphere.radius),
                ));
            if has_shadows && low <= tolerance && high >= -tolerance {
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
    Ok(Draws {
        draws,
        light_indices,
        culled_light_draws,
    })
}

/// The group of each of `lights` in the draws' lists: its [`light_group`] where the scene
/// has at least [`MIN_GROUPED_LIGHTS`], else the last group (the one that keeps every
/// flag), for all.
pub(super) fn list_groups(lights: &[GpuLight]) -> Vec<usize> {
    let grouped = lights.len() >= MIN_GROUPED_LIGHTS;
    lights
        .iter()
        .map(|l| {
            if grouped {
                light_group(l.flags)
            } else {
                LIGHT_GROUPS - 1
            }
        })
        .collect()
}

/// The fewest lights whose lists are split into groups. Each group the scene has is a
/// loop of its own in the shaders, which lavapipe builds at the first frame: with two or
/// three lights the split saved no measurable time and made the pipelines slower to
/// build, with eight it paid (docs/PERFORMANCE.md, "What lavapipe's shader code costs").
pub const MIN_GROUPED_LIGHTS: usize = 4;

/// Orders the light list of `uniform` (its entries of `light_indices`, indices of the
/// lights whose list `groups` are given) by group, each group in light order, and sets
/// where each group ends: mesh.wgsl loops over each group apart.
pub(super) fn group_light_list(light_indices: &mut [u32], groups: &[usize], uniform: &mut GpuDraw) {
    let start = uniform.light_offset as usize;
    let list = &mut light_indices[start..start + uniform.light_count as usize];
    let group = |k: u32| groups.get(k as usize).copied().unwrap_or(LIGHT_GROUPS - 1);
    list.sort_by_key(|&k| group(k));
    let mut ends = [0; LIGHT_GROUPS];
    for &k in list.iter() {
        ends[group(k)] += 1;
    }
    for g in 1..LIGHT_GROUPS {
        ends[g] += ends[g - 1];
    }
    uniform.light_group_ends = ends;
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
        // An infinite attenuation (a zero denominator) never culls.
        let attenuation = phong_core::reference::attenuation(light, Some(nearest));
        let strongest = (light.ambient.truncate().abs()
            + light.diffuse.truncate().abs()
            + light.specular.truncate().abs())
        .max_element();
        if attenuation.is_finite() && f64::from(strongest) * attenuation < f64::from(threshold) {
            return false;
        }
    }
    true
}

#[allow(clippy::too_many_arguments)]
fn draw_uniform(
    scene: &Scene,
    material: Option<&phong_scene::SceneMaterial>,
    has_colors: bool,
    has_tangents: bool,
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
        normal_scale: 1.0,
        occlusion_strength: 1.0,
        light_group_ends: [0; LIGHT_GROUPS],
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
        let fit = m
            .mapping_error
            .map_or(MaterialFit::Displayed, |e| e.used.fit());
        if fit == MaterialFit::Displayed {
            uniform.flags |= DRAW_BOUNDED_SPECULAR;
        }
    }
    uniform.normal_scale = m.textures.normal_scale;
    uniform.occlusion_strength = m.textures.occlusion_strength;
    let slots = [
        (0, m.textures.base_color, DRAW_BASE_TEXTURE),
        (1, m.textures.emissive, DRAW_EMISSIVE_TEXTURE),
        (2, m.textures.metallic_roughness, DRAW_MR_TEXTURE),
        (3, m.textures.normal, DRAW_NORMAL_TEXTURE),
        (4, m.textures.occlusion, DRAW_OCCLUSION_TEXTURE),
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
        // Normal and occlusion textures change lighting only: unlit materials have none
        // to change, and a normal texture needs the primitive's tangents.
        if (flag == DRAW_NORMAL_TEXTURE && !(m.lit && has_tangents))
            || (flag == DRAW_OCCLUSION_TEXTURE && !m.lit)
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

/// The ground's square on the plane: centred on the foot of the scene's centre, `half`
/// of a side its bounding radius times the ground scale, along the unit axes `u`, `v`
/// (`u x v` is the plane's normal).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct GroundSquare {
    pub(super) foot: DVec3,
    pub(super) u: DVec3,
    pub(super) v: DVec3,
    pub(super) half: f64,
}

impl GroundSquare {
    /// The square of `scene` on the normalised `plane` with `settings`' ground scale
    /// (2 where it is not a positive number).
    pub(super) fn new(scene: &Scene, plane: DVec4, settings: &RenderSettings) -> Self {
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
        let foot = center - normal * (normal.dot(center) + plane.w);
        let scale = if settings.ground_scale.is_finite() && settings.ground_scale > 0.0 {
            settings.ground_scale
        } else {
            2.0
        };
        let helper = if normal.x.abs() < 0.9 {
            DVec3::X
        } else {
            DVec3::Y
        };
        let u = normal.cross(helper).normalize();
        Self {
            foot,
            u,
            v: normal.cross(u),
            half: f64::from(bounding_radius(&bounds) * scale),
        }
    }

    /// The square's corners, counter-clockwise seen from the side the normal points to.
    pub(super) fn corners(&self) -> [DVec3; 4] {
        let Self { foot, u, v, half } = *self;
        [
            foot + (-u - v) * half,
            foot + (u - v) * half,
            foot + (u + v) * half,
            foot + (-u + v) * half,
        ]
    }

    /// Clip space of a plane-space shadow mask: the square fills x and y in -1..1
    /// (x along `u`, y along `v`); z is constant and w the homogeneous point's, so that
    /// projected points behind a light are clipped as in screen space.
    pub(super) fn mask_clip_from_world(&self) -> DMat4 {
        let row = |axis: DVec3| (axis / self.half).extend(-axis.dot(self.foot) / self.half);
        DMat4::from_cols(
            row(self.u),
            row(self.v),
            DVec4::new(0.0, 0.0, 0.0, 0.5),
            DVec4::W,
        )
        .transpose()
    }

    /// The rows that take a world point (w = 1) to its mask texture coordinates (0..1
    /// over the square, v down the texture as clip y goes up).
    pub(super) fn mask_uv_rows(&self) -> [DVec4; 2] {
        let clip = self.mask_clip_from_world().transpose();
        [
            0.5 * clip.x_axis + 0.5 * clip.w_axis,
            -0.5 * clip.y_axis + 0.5 * clip.w_axis,
        ]
    }
}

/// The ground's draw: the `square` on the plane, lit by the frame's lights.
pub(super) fn ground_plan(
    square: &GroundSquare,
    plane: DVec4,
    settings: &RenderSettings,
    light_offset: u32,
    light_count: u32,
    specialization: Specialization,
) -> GroundPlan {
    let normal = plane.truncate();
    let material = &settings.ground_material;
    let corners = square.corners().map(|c| c.as_vec3());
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
        normal_scale: 1.0,
        occlusion_strength: 1.0,
        light_group_ends: [0; LIGHT_GROUPS],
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
    use crate::plan::tests::point_light;
    use glam::Vec4;

    /// The ground square's corners land on the corners of the mask's clip space and of
    /// its texture (v down), its foot in the middle; a projected point with w < 0 (behind
    /// the light) keeps its negative w, which the rasteriser clips.
    /// Lists split into groups (plain, specular, spot, spot with specular), each in light
    /// order, with where each ends; a scene of fewer than four lights keeps one group.
    #[test]
    fn light_lists_come_in_groups_from_four_lights() {
        use crate::gpu_types::{LIGHT_SPECULAR, LIGHT_SPOT};
        let light = |flags: u32| GpuLight {
            flags,
            ..GpuLight::new(&Light::gl_default(1), None)
        };
        let lights = [
            light(LIGHT_SPOT),
            light(0),
            light(LIGHT_SPECULAR),
            light(0),
            light(LIGHT_SPOT | LIGHT_SPECULAR),
        ];
        let groups = list_groups(&lights);
        assert_eq!(groups, [2, 0, 1, 0, 3]);
        let mut indices = vec![9, 0, 1, 2, 3, 4];
        let mut uniform = GpuDraw {
            light_offset: 1,
            light_count: 5,
            ..bytemuck::Zeroable::zeroed()
        };
        group_light_list(&mut indices, &groups, &mut uniform);
        assert_eq!(
            indices,
            [9, 1, 3, 2, 0, 4],
            "the entry before the list stays"
        );
        assert_eq!(uniform.light_group_ends, [2, 3, 4, 5]);

        let few = list_groups(&lights[..3]);
        assert_eq!(few, [LIGHT_GROUPS - 1; 3]);
        let mut indices = vec![0, 1, 2];
        let mut uniform = GpuDraw {
            light_count: 3,
            ..bytemuck::Zeroable::zeroed()
        };
        group_light_list(&mut indices, &few, &mut uniform);
        assert_eq!(indices, [0, 1, 2]);
        assert_eq!(uniform.light_group_ends, [0, 0, 0, 3]);
    }

    #[test]
    fn the_mask_space_maps_the_ground_square_onto_the_texture() {
        let plane = DVec4::new(0.0, 1.0, 0.0, 0.5);
        let scene = Scene {
            bounds: phong_scene::Bounds {
                min: Vec3::new(-1.0, -0.5, -2.0),
                max: Vec3::new(3.0, 2.0, 1.0),
            },
            ..Scene::default()
        };
        let square = GroundSquare::new(&scene, plane, &RenderSettings::default());
        let clip = square.mask_clip_from_world();
        let [row_u, row_v] = square.mask_uv_rows();
        for (a, b) in [
            (-1.0, -1.0),
            (1.0, -1.0),
            (1.0, 1.0),
            (-1.0, 1.0),
            (0.0, 0.0),
        ] {
            let corner = square.foot + (square.u * a + square.v * b) * square.half;
            let c = clip * corner.extend(1.0);
            assert!((c.x - a).abs() < 1e-12 && (c.y - b).abs() < 1e-12, "{c}");
            assert!(
                (c.z - 0.5).abs() < 1e-12 && (c.w - 1.0).abs() < 1e-12,
                "{c}"
            );
            let uv = (row_u.dot(corner.extend(1.0)), row_v.dot(corner.extend(1.0)));
            assert!((uv.0 - 0.5 * (1.0 + a)).abs() < 1e-12, "{uv:?}");
            assert!((uv.1 - 0.5 * (1.0 - b)).abs() < 1e-12, "{uv:?}");
        }
        assert!((clip * DVec4::new(0.0, 0.0, 0.0, -2.0)).w < 0.0);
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
