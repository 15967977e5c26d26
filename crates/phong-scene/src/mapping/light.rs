//! KHR_lights_punctual to GL lights: the one mapping the importer and animated light
//! values (KHR_animation_pointer) both go through.
//!
//! | GL | from KHR_lights_punctual | note |
//! |---|---|---|
//! | diffuse, specular | `color * intensity * exposure` | candela (point, spot) and lux (directional) share one exposure constant, since a point light of I cd gives I lux at 1 unit; chosen from the scene's lights by default (`phong_scene::exposure`) |
//! | ambient | black | punctual lights have no ambient part |
//! | position | node's world origin, w = 1; directional: towards the light, w = 0 | lights shine down local -z; scale never changes anything |
//! | spot direction | node's world -z, normalised | |
//! | attenuation | `(a0, 0, 1)` with `a0 = ` [`NEAR_ATTENUATION`] | KHR's inverse square; `a0` keeps `d -> 0` finite. Range: the light is culled beyond it (KHR's smooth window has no GL form); the fit error over [0, range] is reported |
//! | spot cutoff | `outerConeAngle` in degrees | |
//! | spot exponent | least-squares fit of `cos(theta)^e` to KHR's cone `t^2` over [0, outer] | computed with `cos a - cos b = 2 sin((a+b)/2) sin((b-a)/2)`, stable for narrow cones; `inner = outer` is a hard edge, exponent 0 |

use crate::{PunctualKind, PunctualSource};
use glam::{Mat4, Vec3, Vec4};
use phong_core::Light;
use phong_core::reference::{khr_cone, khr_range_window};

/// Constant attenuation added to KHR's inverse square so a vertex at the light stays finite.
pub const NEAR_ATTENUATION: f32 = 1e-4;

/// How close a GL light is to its KHR source.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct LightFit {
    /// Spot: RMS difference between `cos^e` and KHR's cone over [0, outer].
    pub cone_rms: f64,
    /// Spot: largest such difference.
    pub cone_max: f64,
    /// Spot: the GL factor just inside the cutoff, where KHR's is 0 (the hard step).
    pub cone_edge_step: f64,
    /// Largest difference of `d^2 * falloff` between GL and KHR over [0, range] (or 0 when
    /// there is no range and the falloff is the same inverse square).
    pub range_max: f64,
    /// RMS of that difference over [0, range].
    pub range_rms: f64,
}

const CONE_SAMPLES: usize = 256;

/// KHR's cone sampled over `[0, outer]` at the midpoints of [`CONE_SAMPLES`] equal
/// steps: each angle's cosine and KHR's factor there, which do not depend on the GL
/// exponent being fitted.
struct ConeSamples {
    cos: [f64; CONE_SAMPLES],
    khr: [f64; CONE_SAMPLES],
}

impl ConeSamples {
    fn new(inner: f64, outer: f64) -> Self {
        let mut samples = Self {
            cos: [0.0; CONE_SAMPLES],
            khr: [0.0; CONE_SAMPLES],
        };
        for k in 0..CONE_SAMPLES {
            let theta = outer * (k as f64 + 0.5) / CONE_SAMPLES as f64;
            samples.cos[k] = theta.cos();
            samples.khr[k] = khr_cone(theta, inner, outer);
        }
        samples
    }

    /// RMS and largest difference between GL's `cos^exponent` and KHR's cone.
    fn errors(&self, exponent: f64) -> (f64, f64) {
        let mut sum = 0.0;
        let mut max: f64 = 0.0;
        for (c, khr) in self.cos.iter().zip(&self.khr) {
            let d = c.powf(exponent) - khr;
            sum += d * d;
            max = max.max(d.abs());
        }
        ((sum / CONE_SAMPLES as f64).sqrt(), max)
    }
}

/// The spot exponent in [0, 128] minimising the RMS difference to KHR's cone, by
/// golden-section search (the error is unimodal in the exponent).
#[must_use]
pub fn fit_spot_exponent(inner: f64, outer: f64) -> f64 {
    if inner >= outer {
        return 0.0;
    }
    let samples = ConeSamples::new(inner, outer);
    let (mut lo, mut hi) = (0.0f64, 128.0f64);
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..80 {
        let a = hi - phi * (hi - lo);
        let b = lo + phi * (hi - lo);
        if samples.errors(a).0 < samples.errors(b).0 {
            hi = b;
        } else {
            lo = a;
        }
    }
    (lo + hi) / 2.0
}

fn range_errors(range: f64) -> (f64, f64) {
    let a0 = f64::from(NEAR_ATTENUATION);
    let samples = 256;
    let (mut sum, mut max) = (0.0, 0.0f64);
    for k in 0..samples {
        let d = range * (k as f64 + 0.5) / samples as f64;
        let gl = d * d / (a0 + d * d);
        let diff = gl - khr_range_window(d, range);
        sum += diff * diff;
        max = max.max(diff.abs());
    }
    (max, (sum / samples as f64).sqrt())
}

/// The GL light of a KHR light placed by `world_from_light` (identity for an unplaced
/// light), with its fit errors.
#[must_use]
pub fn gl_light(
    source: &PunctualSource,
    world_from_light: Mat4,
    exposure: f32,
) -> (Light, LightFit) {
    let colour = Vec3::from(source.color) * source.intensity * exposure;
    let mut light = Light {
        ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
        diffuse: colour.extend(1.0),
        specular: colour.extend(1.0),
        ..Light::GL_LIGHT_OTHER
    };
    let mut fit = LightFit::default();
    match source.kind {
        // GL's default position is directional; placed below.
        PunctualKind::Directional => {}
        PunctualKind::Point | PunctualKind::Spot { .. } => {
            light.position = Vec4::W;
            light.constant_attenuation = NEAR_ATTENUATION;
            light.linear_attenuation = 0.0;
            light.quadratic_attenuation = 1.0;
            if let Some(range) = source.range {
                (fit.range_max, fit.range_rms) = range_errors(f64::from(range));
            }
        }
    }
    if let PunctualKind::Spot {
        inner_cone_angle,
        outer_cone_angle,
    } = source.kind
    {
        let outer = f64::from(outer_cone_angle).clamp(0.0, std::f64::consts::FRAC_PI_2);
        let inner = f64::from(inner_cone_angle).clamp(0.0, outer);
        let exponent = fit_spot_exponent(inner, outer);
        (fit.cone_rms, fit.cone_max) = ConeSamples::new(inner, outer).errors(exponent);
        fit.cone_edge_step = outer.cos().powf(exponent);
        light.spot_cutoff = (outer.to_degrees() as f32).clamp(0.0, 90.0);
        light.spot_exponent = exponent as f32;
    }
    crate::pose::place_light(&mut light, world_from_light);
    (light, fit)
}

/// The largest KHR intensity kept, in cd or lux: a thousand times the brightest real
/// light (the sun, about 1e5 lux) times ten thousand; a file's 1e308 reads as infinity.
pub const MAX_INTENSITY: f32 = 1.0e12;

impl PunctualSource {
    /// The values brought within KHR_lights_punctual's ranges, with one message per value
    /// changed: colour components in [0, 1], intensity in [0, [`MAX_INTENSITY`]], a
    /// range > 0 (else none: the specification requires it positive), and spot cones
    /// with `0 <= inner <= outer <= pi/2`. NaN becomes the range's low end.
    #[must_use]
    pub fn within_spec(self) -> (Self, Vec<String>) {
        let mut changes = Vec::new();
        let mut change = |what: &str, given: String, used: String| {
            changes.push(format!(
                "{what} {given} is outside the specification's range; {used} is used"
            ));
        };
        let clamp = |v: f32, low: f32, high: f32| if v.is_nan() { low } else { v.clamp(low, high) };
        let color = self.color.map(|c| clamp(c, 0.0, 1.0));
        if color != self.color {
            change("color", format!("{:?}", self.color), format!("{color:?}"));
        }
        let intensity = clamp(self.intensity, 0.0, MAX_INTENSITY);
        if intensity != self.intensity {
            change(
                "intensity",
                self.intensity.to_string(),
                intensity.to_string(),
            );
        }
        let range = self.range.filter(|r| r.is_finite() && *r > 0.0);
        if let Some(given) = self.range
            && range.is_none()
        {
            change("range", given.to_string(), "no range".to_owned());
        }
        let kind = match self.kind {
            PunctualKind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => {
                let outer = clamp(outer_cone_angle, 0.0, std::f32::consts::FRAC_PI_2);
                let inner = clamp(inner_cone_angle, 0.0, outer);
                if (inner, outer) != (inner_cone_angle, outer_cone_angle) {
                    change(
                        "spot cone (inner, outer)",
                        format!("({inner_cone_angle}, {outer_cone_angle}) rad"),
                        format!("({inner}, {outer}) rad"),
                    );
                }
                PunctualKind::Spot {
                    inner_cone_angle: inner,
                    outer_cone_angle: outer,
                }
            }
            other => other,
        };
        let source = Self {
            kind,
            color,
            intensity,
            range,
        };
        (source, changes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hard_edged_spot_has_exponent_zero_and_no_cone_error() {
        let e = fit_spot_exponent(0.3, 0.3);
        assert_eq!(e, 0.0);
        assert!(ConeSamples::new(0.3, 0.3).errors(e).1 < 1e-12);
    }

    #[test]
    fn narrow_cones_fit_stably() {
        for outer_deg in [0.01f64, 0.1, 1.0, 10.0, 45.0, 89.0] {
            let outer = outer_deg.to_radians();
            let e = fit_spot_exponent(0.0, outer);
            assert!(
                e.is_finite() && (0.0..=128.0).contains(&e),
                "{outer_deg}: {e}"
            );
            let (rms, _) = ConeSamples::new(0.0, outer).errors(e);
            assert!(rms.is_finite());
        }
        // Wide cones are fitted well: KHR's quadratic cone against cos^e.
        let (rms, _) = ConeSamples::new(0.0, 1.2).errors(fit_spot_exponent(0.0, 1.2));
        assert!(rms < 0.1, "{rms}");
    }

    #[test]
    fn directional_light_points_towards_the_light_and_ignores_scale() {
        let source = PunctualSource {
            kind: PunctualKind::Directional,
            color: [1.0, 0.5, 0.25],
            intensity: 2.0,
            range: None,
        };
        let world = Mat4::from_scale(Vec3::splat(5.0))
            * Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2);
        let (light, _) = gl_light(&source, world, 1.0);
        // Local -z rotated by -90 degrees about x points down -y; the light is up, +y.
        assert!(
            (light.position - Vec4::new(0.0, 1.0, 0.0, 0.0))
                .abs()
                .max_element()
                < 1e-6
        );
        assert_eq!(light.diffuse, Vec4::new(2.0, 1.0, 0.5, 1.0));
        light.validate().expect("legal");
    }

    #[test]
    fn point_light_is_inverse_square_with_a_finite_near_field() {
        let source = PunctualSource {
            kind: PunctualKind::Point,
            color: [1.0; 3],
            intensity: 10.0,
            range: Some(5.0),
        };
        let (light, fit) = gl_light(
            &source,
            Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0)),
            0.5,
        );
        assert_eq!(light.position, Vec4::new(1.0, 2.0, 3.0, 1.0));
        assert_eq!(light.diffuse, Vec4::new(5.0, 5.0, 5.0, 1.0));
        assert_eq!(
            (light.constant_attenuation, light.quadratic_attenuation),
            (NEAR_ATTENUATION, 1.0)
        );
        // The window reaches 0 at the range, the inverse square does not.
        assert!(fit.range_max > 0.9 && fit.range_rms > 0.0);
    }
}
