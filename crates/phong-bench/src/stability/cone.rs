//! KHR's smooth spot cone for narrow cones: the naive f32 factor, phong's sin^2 one, the
//! GL fit.

use glam::{DVec3, Vec3, Vec4};
use phong_core::Light;
use phong_core::reference::khr_cone;

use super::fixtures::{BLACK, DIFFUSE_ONLY, facing_origin, max_clamped_error, single_light};
use super::{EPS32, Study, log_sweep};
use crate::plot::Series;

/// KHR's cone factor in f32 as a shader would write it: `t = (c - cos o) / (cos i - cos o)`.
#[must_use]
pub fn khr_cone_naive_f32(l: Vec3, axis: Vec3, cos_inner: f32, cos_outer: f32) -> f32 {
    let c = l.dot(axis);
    if c < cos_outer {
        return 0.0;
    }
    let width = cos_inner - cos_outer;
    if width <= 0.0 {
        return 1.0;
    }
    let t = ((c - cos_outer) / width).clamp(0.0, 1.0);
    t * t
}

/// KHR's cone factor in f32 without cancellation: with `s2 = |l x axis|^2 = sin^2 theta`,
/// `cos theta - cos o = (sin^2 o - sin^2 theta) / (cos theta + cos o)`, and the same for
/// the inner angle; `sin^2` of the cone angles are given (computed in f64).
#[must_use]
pub fn khr_cone_stable_f32(
    l: Vec3,
    axis: Vec3,
    (cos_inner, sin2_inner): (f32, f32),
    (cos_outer, sin2_outer): (f32, f32),
) -> f32 {
    let c = l.dot(axis);
    let s2 = l.cross(axis).length_squared();
    // Outer angles are at most 90 degrees: behind the apex, or sin^2 past the outer
    // angle's, is outside.
    if c <= 0.0 || s2 >= sin2_outer {
        return 0.0;
    }
    let width = (sin2_outer - sin2_inner) / (cos_inner + cos_outer);
    if width <= 0.0 {
        return 1.0;
    }
    let t = ((sin2_outer - s2) / (c + cos_outer) / width).clamp(0.0, 1.0);
    t * t
}

/// Curve names of the cone study.
pub mod cone_names {
    /// The shader's former formula.
    pub const NAIVE: &str = "naive f32 (c - cos o) / (cos i - cos o)";
    /// The sin^2 formulation.
    pub const STABLE: &str = "phong f32 sin^2 formulation (shader)";
    /// The GL fit's error (not a rounding error).
    pub const FIT: &str = "GL cos^e fit's RMS error (exponent capped at 128)";
    /// The batch evaluator on the fitted GL spot.
    pub const BATCH_GL: &str = "f32 batch evaluator on the fitted GL spot";
}

/// KHR's smooth spot cone for outer angles from 0.01 to 1 degree (inner = outer / 2):
/// the factor in f32 (naive and phong's formulation) against the f64 factor at the exact
/// angle, and the GL fit's own error.
#[must_use]
pub fn khr_cone_narrow(points: usize) -> Study {
    let params = log_sweep(-2.0, 0.0, points);
    let mut naive = Vec::new();
    let mut stable = Vec::new();
    let mut fit = Vec::new();
    let mut batch = Vec::new();
    let axis = Vec3::NEG_Z;
    for &outer_deg in &params {
        let outer = outer_deg.to_radians();
        let inner = outer / 2.0;
        let cones = |a: f64| (a.cos() as f32, (a.sin() * a.sin()) as f32);
        let (mut e_naive, mut e_stable) = (0.0f64, 0.0f64);
        for k in 0..=200 {
            let theta = outer * 1.2 * f64::from(k) / 200.0;
            // The direction in f32, as the GPU has it.
            let l = DVec3::new(theta.sin(), 0.0, -theta.cos()).as_vec3();
            // The exact factor at the f32 direction's true angle.
            let true_theta = l.as_dvec3().normalize().angle_between(axis.as_dvec3());
            let want = khr_cone(true_theta, inner, outer);
            let got_naive = khr_cone_naive_f32(l, axis, inner.cos() as f32, outer.cos() as f32);
            let got_stable = khr_cone_stable_f32(l, axis, cones(inner), cones(outer));
            // Points within f32 resolution of the outer edge may fall either side.
            if (true_theta - outer).abs() < 1e-6 * outer.max(1e-3) + 4.0 * EPS32 {
                continue;
            }
            e_naive = e_naive.max((f64::from(got_naive) - want).abs());
            e_stable = e_stable.max((f64::from(got_stable) - want).abs());
        }
        naive.push((outer_deg, e_naive));
        stable.push((outer_deg, e_stable));
        let source = phong_scene::PunctualSource {
            kind: phong_scene::PunctualKind::Spot {
                inner_cone_angle: inner as f32,
                outer_cone_angle: outer as f32,
            },
            color: [1.0; 3],
            intensity: 1.0,
            range: None,
        };
        let (gl, lf) = phong_scene::mapping::light::gl_light(&source, glam::Mat4::IDENTITY, 1.0);
        fit.push((outer_deg, lf.cone_rms));
        // The fitted GL spot at the origin shining down -z, vertices at unit distance.
        let light = Light {
            diffuse: Vec4::ONE,
            specular: BLACK,
            constant_attenuation: 1.0,
            linear_attenuation: 0.0,
            quadratic_attenuation: 0.0,
            ..gl
        };
        let vertices: Vec<(Vec3, Vec3)> = (0..=200)
            .map(|k| facing_origin(outer * 1.2 * f64::from(k) / 200.0))
            .collect();
        let worst = max_clamped_error(&single_light(light, DIFFUSE_ONLY), &vertices);
        batch.push((outer_deg, worst));
    }
    Study {
        id: "khr_cone_narrow",
        title: "Spot cones: narrow KHR cones in f32".to_owned(),
        text: "KHR's smooth cone `t^2` for outer angles from 0.01 to 1 degree (inner = \
               outer / 2), sampled from the axis to 1.2 x outer, evaluated in f32 from an \
               f32 direction and compared with the f64 factor at that direction's exact \
               angle. The naive form subtracts two cosines within f32 rounding of 1 and \
               loses every digit below about 0.1 degree; phong's shader uses `sin^2 = \
               |l x axis|^2`, which has no cancellation. The third curve is the GL fit's \
               own error (cos^e cannot follow a cone narrower than the exponent cap of \
               128 allows). The fourth is the f32 batch evaluator on that fitted GL spot \
               against the f64 reference (clamped colour, vertices from the axis to 1.2 x \
               the cutoff): its cone test compares sin^2 of the angle for cutoffs below 60 \
               degrees (the cosine of a 0.01 degree cutoff rounds to 1 in f32, which lost \
               the whole cone before), and the GPU shader does the same."
            .to_owned(),
        x_label: "outer cone angle (degrees)".to_owned(),
        y_label: "max |factor - exact| (1 = full light)".to_owned(),
        curves: vec![
            Series::line(cone_names::NAIVE, naive),
            Series::line(cone_names::STABLE, stable),
            Series::line(cone_names::FIT, fit),
            Series::line(cone_names::BATCH_GL, batch),
        ],
    }
}
