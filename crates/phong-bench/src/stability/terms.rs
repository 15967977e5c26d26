//! The GL terms' studies on the batch evaluator: spot cutoffs near 90 degrees,
//! attenuation at extreme distances, shininess near n.h = 1.

use glam::{DVec3, Vec3, Vec4};
use phong_core::{Light, Material};

use super::fixtures::{
    BLACK, DIFFUSE_ONLY, batch_and_reference, facing_origin, max_clamped_error, single_light,
};
use super::{EPS32, Study, log_sweep};
use crate::plot::Series;

/// GL spot cutoffs `90 - 10^-k` degrees: the f32 batch evaluator against the f64
/// reference at vertices 1e-3 degree inside and outside the cone (clamped colour error).
#[must_use]
pub fn spot_cutoff_near_90(points: usize) -> Study {
    let params = log_sweep(-6.0, 0.0, points);
    let mut curve = Vec::new();
    for &delta in &params {
        let cutoff = 90.0 - delta;
        let light = Light {
            position: Vec4::new(0.0, 0.0, 0.0, 1.0),
            spot_direction: Vec3::NEG_Z,
            spot_cutoff: cutoff as f32,
            // Exponent 0: full light inside, none outside, so a vertex put on the wrong
            // side of the edge is an error of 1 (with a positive exponent the step at a
            // cutoff near 90 degrees is c^e, too small to see).
            spot_exponent: 0.0,
            diffuse: Vec4::ONE,
            ..Light::GL_LIGHT_OTHER
        };
        let lighting = single_light(light, DIFFUSE_ONLY);
        let actual = f64::from(light.spot_cutoff);
        let vertices: Vec<(Vec3, Vec3)> = [-1e-3, -1e-2, 1e-2, 1e-3]
            .iter()
            .map(|d: &f64| facing_origin((actual + d).to_radians()))
            .collect();
        let worst = max_clamped_error(&lighting, &vertices);
        curve.push((delta, worst));
    }
    Study {
        id: "spot_cutoff_near_90",
        title: "Spot cutoffs near 90 degrees".to_owned(),
        text: "GL spot lights with cutoff 90 - delta degrees (exponent 0, so a vertex on the wrong side of the edge is an error of 1), vertices 1e-3 \
               and 1e-2 degree either side of the cone's edge facing the light; the f32 \
               batch evaluator's clamped colour against the f64 reference. `cos(cutoff)` is \
               computed in f64 (exact 0 at 90) and the edge test `c >= cos(cutoff)` decides \
               every vertex resolvable in f32 as the reference does."
            .to_owned(),
        x_label: "90 degrees - cutoff".to_owned(),
        y_label: "max |colour - reference|".to_owned(),
        curves: vec![Series::line("f32 batch evaluator", curve)],
    }
}

/// Curve names of the attenuation study.
pub mod attenuation_names {
    /// `(1, 0, 1)`.
    pub const FINITE: &str = "f32 batch, attenuation (1, 0, 1)";
    /// `(0, 1, 0)`.
    pub const LINEAR: &str = "f32 batch, attenuation (0, 1, 0)";
    /// `(0, 0, 1)`.
    pub const INVERSE_SQUARE: &str = "f32 batch, attenuation (0, 0, 1)";
}

/// Distances from 1e-20 to 1e18 from a point light: relative error of the f32 batch
/// evaluator's unclamped diffuse term against the f64 reference.
#[must_use]
pub fn attenuation_extremes(points: usize) -> Study {
    let params = log_sweep(-20.0, 18.0, points);
    let mut curves = Vec::new();
    for (name, att) in [
        (attenuation_names::FINITE, [1.0f32, 0.0, 1.0]),
        (attenuation_names::LINEAR, [0.0, 1.0, 0.0]),
        (attenuation_names::INVERSE_SQUARE, [0.0, 0.0, 1.0]),
    ] {
        let light = Light {
            position: Vec4::new(0.0, 0.0, 0.0, 1.0),
            diffuse: Vec4::new(0.5, 0.5, 0.5, 1.0),
            constant_attenuation: att[0],
            linear_attenuation: att[1],
            quadratic_attenuation: att[2],
            ..Light::GL_LIGHT_OTHER
        };
        let lighting = single_light(light, DIFFUSE_ONLY);
        let vertices: Vec<(Vec3, Vec3)> = params
            .iter()
            .map(|&d| (Vec3::new(0.0, 0.0, -(d as f32)), Vec3::Z))
            .collect();
        let curve = batch_and_reference(&lighting, &vertices)
            .into_iter()
            .zip(&params)
            .map(|((g, w), &d)| {
                // Beyond f32's range the correctly rounded result is infinite.
                let w32 = w as f32;
                let rel = if g == f64::from(w32) && (w == 0.0 || w32.is_infinite()) {
                    0.0
                } else {
                    ((g - w) / w).abs()
                };
                (d, rel)
            })
            .collect();
        curves.push(Series::line(name, curve));
    }
    Study {
        id: "attenuation_extremes",
        title: "Attenuation at huge and tiny distances".to_owned(),
        text: "A point light facing the vertex at distance d (the vertex at (0, 0, -d) in \
               f32), three attenuations; relative error of the f32 batch evaluator's \
               unclamped diffuse term against the f64 reference at the same f32 inputs. \
               Where the exact value exceeds f32's range (a0 = 0 very close to the light) the \
               correctly rounded f32 result is infinite, and an infinite output counts as \
               exact. Guards: blocks with a coordinate of 1e18 or more go to the f64 \
               reference (d^2 would overflow f32); a0 = 0 with d = 0 saturates (infinite \
               factor on positive terms, never NaN)."
            .to_owned(),
        x_label: "distance d".to_owned(),
        y_label: "relative error of the diffuse term".to_owned(),
        curves,
    }
}

/// Curve names of the shininess study.
pub mod shininess_names {
    /// The batch evaluator (fast pow).
    pub const BATCH: &str = "f32 SIMD batch (fast pow)";
    /// The scalar evaluator (powf).
    pub const SCALAR: &str = "f32 scalar (powf)";
    /// The conditioning bound.
    pub const BOUND: &str = "bound: 8 x 128 eps32 (conditioning of x^128)";
}

/// Shininess 128 with `n.h = 1 - delta`, delta from 1e-7 to 1e-1: relative error of the
/// specular term in f32 (batch and scalar) against the f64 reference.
#[must_use]
pub fn shininess_near_one(points: usize) -> Study {
    let params = log_sweep(-7.0, -1.0, points);
    let light = Light {
        position: Vec4::new(0.0, 0.0, 1.0, 0.0),
        diffuse: BLACK,
        specular: Vec4::ONE,
        ..Light::GL_LIGHT_OTHER
    };
    let material = Material {
        ambient: BLACK,
        diffuse: BLACK,
        specular: Vec4::ONE,
        shininess: 128.0,
        ..Material::GL_DEFAULT
    };
    let lighting = single_light(light, material);
    let vertices: Vec<(Vec3, Vec3)> = params
        .iter()
        .map(|&delta| {
            let c = 1.0 - delta;
            let n = DVec3::new((1.0 - c * c).sqrt(), 0.0, c).as_vec3();
            (Vec3::new(0.0, 0.0, -2.0), n)
        })
        .collect();
    let rel = |g: f64, w: f64| {
        if w == 0.0 {
            g.abs()
        } else {
            ((g - w) / w).abs()
        }
    };
    let batch: Vec<(f64, f64)> = batch_and_reference(&lighting, &vertices)
        .into_iter()
        .zip(&params)
        .map(|((g, w), &d)| (d, rel(g, w)))
        .collect();
    let scalar: Vec<(f64, f64)> = vertices
        .iter()
        .zip(&params)
        .map(|(&(p, n), &d)| {
            let g = f64::from(
                phong_core::scalar::evaluate_vertex(&lighting, p, n)
                    .front
                    .primary
                    .x,
            );
            let w = phong_core::evaluate_vertex(&lighting, p.as_dvec3(), n.as_dvec3())
                .front
                .primary
                .x;
            (d, rel(g, w))
        })
        .collect();
    let bound = params.iter().map(|&d| (d, 8.0 * 128.0 * EPS32)).collect();
    Study {
        id: "shininess_near_one",
        title: "Shininess 128 with n.h near 1".to_owned(),
        text: "`(n.h)^128` with n.h = 1 - delta (a directional light along the view \
               direction, an f32 normal tilted to give that cosine): relative error of the \
               specular term against the f64 reference of the same f32 normal. The power's \
               relative condition number is the exponent (128), so a few f32 roundings of \
               n.h allow about 128 x a few eps32; the batch's fast `pow` (exp2 of log2 in \
               polynomial form) stays within that bound."
            .to_owned(),
        x_label: "1 - n.h".to_owned(),
        y_label: "relative error of the specular term".to_owned(),
        curves: vec![
            Series::line(shininess_names::BATCH, batch),
            Series::line(shininess_names::SCALAR, scalar),
            Series::line(shininess_names::BOUND, bound),
        ],
    }
}
