//! Which lights cast shadows on the plane, and the pass of each.

use glam::{DMat4, DVec3, DVec4};
use phong_core::{Light, PlanarShadow, ShadowError};

use super::ShadowPlan;
use crate::error::RenderError;
use crate::gpu_types::{GpuShadowPass, mat4};
use crate::settings::MAX_SHADOW_LIGHTS;

/// The shadow passes of the `enabled` lights (scene index, light) that are `casting`
/// (per enabled light) on the normalised `plane`, drawn into masks whose clip space is
/// `mask_clip_from_world` (the camera's, or the plane's), the brightest at the scene's
/// centre `origin` first, at most [`MAX_SHADOW_LIGHTS`] (the rest reported in `warnings`, as
/// are lights that cast none); and per enabled light, its shadow mask slot.
pub(super) fn plan_shadows(
    enabled: &[(usize, Light)],
    casting: &[bool],
    plane: DVec4,
    origin: DVec3,
    mask_clip_from_world: DMat4,
    tolerance: f32,
    warnings: &mut Vec<String>,
) -> (Vec<ShadowPlan>, Vec<Option<u32>>) {
    let mut shadows = Vec::new();
    let mut slots: Vec<Option<u32>> = vec![None; enabled.len()];
    let mut order: Vec<usize> = (0..enabled.len()).collect();
    let strength =
        |l: &Light| f64::from(l.diffuse.truncate().max_element()) * attenuation_at(l, origin);
    order.sort_by(|&a, &b| {
        strength(&enabled[b].1)
            .partial_cmp(&strength(&enabled[a].1))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut skipped = 0;
    for k in order.into_iter().filter(|&k| casting[k]) {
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
                    uniform: shadow_uniform(&shadow, origin, mask_clip_from_world, tolerance),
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
    (shadows, slots)
}

/// The distance term of `light` at `x` ([`phong_core::reference::attenuation`]), an
/// infinite one (a zero denominator) as the largest finite value so that it still ranks.
fn attenuation_at(light: &Light, x: DVec3) -> f64 {
    let p = light.position.as_dvec4();
    let distance = (!light.is_directional()).then(|| (p.truncate() / p.w - x).length());
    phong_core::reference::attenuation(light, distance).min(f64::MAX)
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
pub(super) fn normalized_plane(plane: DVec4) -> Result<DVec4, RenderError> {
    let bad = |reason: &str| RenderError::ShadowPlane {
        plane: plane.to_array(),
        reason: reason.to_owned(),
    };
    match phong_core::Plane::new(plane) {
        Ok(unit) => Ok(unit.abcd()),
        Err(phong_core::PlaneError::NotFinite(_)) => Err(bad("a component is not finite")),
        Err(phong_core::PlaneError::ZeroNormal(_)) => Err(bad("its normal (A, B, C) is zero")),
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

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
}
