//! The f64 reference evaluation of the lighting equation (`lighting-model.md`, section 2),
//! written for clarity, including every hard case of section 5.
//!
//! Inputs are the single-precision parameters of [`Lighting`], promoted to `f64`; the
//! fast [`crate::batch`] evaluator is measured against this.

use glam::{DVec3, DVec4, Vec4};

use crate::params::{Falloff, Light, Lighting, Material};

/// The lit colour of one face side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SideColor {
    /// Primary colour: emission, ambient, diffuse (and specular unless separate).
    /// Its alpha is the material's diffuse alpha.
    pub primary: DVec4,
    /// Secondary colour: the specular sum when separate specular is on, else zero.
    /// Its alpha is always 0.
    pub secondary: DVec4,
}

impl SideColor {
    /// Both colours clamped to `[0, 1]`, as OpenGL clamps before rasterisation.
    #[must_use]
    pub fn clamped(self) -> Self {
        Self {
            primary: self.primary.clamp(DVec4::ZERO, DVec4::ONE),
            secondary: self.secondary.clamp(DVec4::ZERO, DVec4::ONE),
        }
    }
}

/// The lit colours of one vertex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VertexColor {
    /// Front side: front material, the normal as given.
    pub front: SideColor,
    /// Back side (only with two-sided lighting): back material, negated normal.
    pub back: Option<SideColor>,
}

impl VertexColor {
    /// Both sides clamped to `[0, 1]`.
    #[must_use]
    pub fn clamped(self) -> Self {
        Self {
            front: self.front.clamped(),
            back: self.back.map(SideColor::clamped),
        }
    }
}

/// Cosine of a spot cutoff in degrees, exact at 0 and 90 degrees so that the cone
/// edge test `c < cos(cutoff)` is decided as the model says on the boundaries.
#[must_use]
pub fn cos_cutoff(cutoff_deg: f64) -> f64 {
    if cutoff_deg == 90.0 {
        0.0
    } else if cutoff_deg == 0.0 {
        1.0
    } else {
        cutoff_deg.to_radians().cos()
    }
}

/// `base^exponent` with the limit `0^0 = 1` (and `x^0 = 1` for every `x`).
#[must_use]
pub fn pow_limit(base: f64, exponent: f64) -> f64 {
    if exponent == 0.0 {
        1.0
    } else {
        base.powf(exponent)
    }
}

/// Evaluates the lighting equation at one eye-space vertex; the result is unclamped.
///
/// The normal is used as given unless `lighting.normalize` is set.
#[must_use]
pub fn evaluate_vertex(lighting: &Lighting, position: DVec3, normal: DVec3) -> VertexColor {
    let normal = if lighting.normalize {
        normal.normalize_or_zero()
    } else {
        normal
    };
    let front = evaluate_side(lighting, &lighting.materials.front, position, normal);
    let back = lighting
        .model
        .two_side
        .then(|| evaluate_side(lighting, &lighting.materials.back, position, -normal));
    VertexColor { front, back }
}

fn rgb(v: Vec4) -> DVec3 {
    v.truncate().as_dvec3()
}

/// One side: `emission + ambient_model * ambient_material + sum over lights`.
fn evaluate_side(lighting: &Lighting, material: &Material, v: DVec3, n: DVec3) -> SideColor {
    let mut color = rgb(material.emission) + rgb(lighting.model.ambient) * rgb(material.ambient);
    let mut specular_sum = DVec3::ZERO;
    for light in &lighting.lights {
        let c = light_contribution(light, material, lighting.model.local_viewer, v, n);
        color += c.ambient_and_diffuse;
        specular_sum += c.specular;
    }
    let (primary, secondary) = if lighting.model.separate_specular {
        (color, specular_sum)
    } else {
        (color + specular_sum, DVec3::ZERO)
    };
    SideColor {
        primary: without_nan(primary).extend(f64::from(material.diffuse.w)),
        secondary: without_nan(secondary).extend(0.0),
    }
}

/// Opposite saturated contributions (`+inf + -inf`, only possible with `a0 = 0` at
/// `d = 0`) cancel to 0 rather than producing NaN.
fn without_nan(v: DVec3) -> DVec3 {
    DVec3::from_array(v.to_array().map(|x| if x.is_nan() { 0.0 } else { x }))
}

struct Contribution {
    ambient_and_diffuse: DVec3,
    specular: DVec3,
}

/// The direction towards the light and the distance to it (`None` for directional lights).
/// The direction is zero when it is undefined (vertex exactly at the light).
fn direction_to_light(light: &Light, v: DVec3) -> (DVec3, Option<f64>) {
    let p = light.position.as_dvec4();
    if p.w == 0.0 {
        (p.truncate().normalize_or_zero(), None)
    } else {
        let to_light = p.truncate() / p.w - v;
        let d = to_light.length();
        let l = if d > 0.0 { to_light / d } else { DVec3::ZERO };
        (l, Some(d))
    }
}

/// `1 / (a0 + a1 d + a2 d^2)` for positional lights (may be `+inf` when the
/// denominator is 0), 1 for directional lights; with glTF falloff KHR's windowed inverse
/// square (`+inf` at `d = 0`).
fn attenuation(light: &Light, distance: Option<f64>) -> f64 {
    match (distance, light.falloff) {
        (None, _) => 1.0,
        (Some(d), Falloff::Gl) => {
            let a0 = f64::from(light.constant_attenuation);
            let a1 = f64::from(light.linear_attenuation);
            let a2 = f64::from(light.quadratic_attenuation);
            1.0 / (a0 + a1 * d + a2 * d * d)
        }
        (Some(d), Falloff::Gltf { range, .. }) => {
            let window = range.map_or(1.0, |r| khr_range_window(d, f64::from(r)));
            if window == 0.0 { 0.0 } else { window / (d * d) }
        }
    }
}

/// `cos(x) - cos(y)` computed as `2 sin((x+y)/2) sin((y-x)/2)`, without cancellation
/// for close angles (radians).
#[must_use]
pub fn cos_difference(x: f64, y: f64) -> f64 {
    2.0 * ((x + y) / 2.0).sin() * ((y - x) / 2.0).sin()
}

/// KHR_lights_punctual's recommended range window `clamp(1 - (d / range)^4, 0, 1)`.
#[must_use]
pub fn khr_range_window(d: f64, range: f64) -> f64 {
    (1.0 - (d / range).powi(4)).clamp(0.0, 1.0)
}

/// KHR_lights_punctual's smooth cone factor `t^2` at angle `theta` from the axis
/// (radians): `t = clamp((cos theta - cos outer) / (cos inner - cos outer), 0, 1)`,
/// 0 from the outer angle on, a hard edge when `inner >= outer`.
#[must_use]
pub fn khr_cone(theta: f64, inner: f64, outer: f64) -> f64 {
    if theta >= outer {
        return 0.0;
    }
    if inner >= outer {
        return 1.0;
    }
    let t = (cos_difference(theta, outer) / cos_difference(inner, outer)).clamp(0.0, 1.0);
    t * t
}

/// The spot factor: 1 without a cone; 0 outside it; `max(c, 0)^exponent` inside,
/// the boundary `c = cos(cutoff)` included (glTF falloff: KHR's smooth `t^2`). At the
/// apex (`d = 0`, direction undefined) the vertex counts as inside with factor 1.
fn spot_factor(light: &Light, l: DVec3, distance: Option<f64>) -> f64 {
    if !light.is_spot() || distance == Some(0.0) {
        return 1.0;
    }
    let axis = light.spot_direction.as_dvec3().normalize();
    let c = (-l).dot(axis);
    if c < cos_cutoff(f64::from(light.spot_cutoff)) {
        return 0.0;
    }
    match light.falloff {
        Falloff::Gl => pow_limit(c.max(0.0), f64::from(light.spot_exponent)),
        Falloff::Gltf { inner_cone, .. } => {
            let outer = f64::from(light.spot_cutoff).to_radians();
            let inner = f64::from(inner_cone).to_radians();
            khr_cone(c.clamp(-1.0, 1.0).acos(), inner, outer)
        }
    }
}

/// Multiplies a colour by a factor that may be `+inf`, keeping zero components zero
/// (so an infinite attenuation saturates positive terms and never makes NaN).
fn scale_saturating(color: DVec3, factor: f64) -> DVec3 {
    DVec3::from_array(
        color
            .to_array()
            .map(|c| if c == 0.0 { 0.0 } else { c * factor }),
    )
}

fn light_contribution(
    light: &Light,
    material: &Material,
    local_viewer: bool,
    v: DVec3,
    n: DVec3,
) -> Contribution {
    let (l, distance) = direction_to_light(light, v);
    let factor = attenuation(light, distance) * spot_factor(light, l, distance);
    if factor == 0.0 {
        return Contribution {
            ambient_and_diffuse: DVec3::ZERO,
            specular: DVec3::ZERO,
        };
    }
    let ambient = rgb(light.ambient) * rgb(material.ambient);
    let n_dot_l = n.dot(l);
    let diffuse = n_dot_l.max(0.0) * rgb(light.diffuse) * rgb(material.diffuse);
    let to_eye = if local_viewer {
        (-v).normalize_or_zero()
    } else {
        DVec3::Z
    };
    let specular = if n_dot_l > 0.0 && to_eye != DVec3::ZERO {
        let half = (l + to_eye).normalize_or_zero();
        if half == DVec3::ZERO {
            // Halfway vector undefined (L + Obs = 0).
            DVec3::ZERO
        } else {
            let n_dot_h = n.dot(half).max(0.0);
            pow_limit(n_dot_h, f64::from(material.shininess))
                * rgb(light.specular)
                * rgb(material.specular)
        }
    } else {
        DVec3::ZERO
    };
    Contribution {
        ambient_and_diffuse: scale_saturating(ambient + diffuse, factor),
        specular: scale_saturating(specular, factor),
    }
}
