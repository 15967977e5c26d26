//! The shadow projection's studies: light height, grazing light, far coordinates, far
//! plane, each against the exact rational shadow.

use glam::{DVec3, DVec4};
use phong_core::exact::{distance, exact_shadow, stated_bound};
use phong_core::{PlanarShadow, shadow_matrix};

use super::{EPS32, Study, log_sweep};
use crate::plot::Series;

/// Shadow of `x` by the textbook matrix built and applied in f32 (what a naive GPU path
/// does with world coordinates).
fn naive_f32(plane: DVec4, light: DVec4, x: DVec3) -> DVec3 {
    let m = shadow_matrix(plane, light).as_mat4();
    let h = m * x.as_vec3().extend(1.0);
    (h.truncate() / h.w).as_dvec3()
}

/// Shadow of `x` by phong's GPU path: the matrix about `origin` built in f64, cast to
/// f32, applied to the f32 offset from `origin`.
fn rebased_f32(shadow: &PlanarShadow, origin: DVec3, x: DVec3) -> DVec3 {
    let m = shadow.matrix_about(origin).as_mat4();
    let h = m * (x - origin).as_vec3().extend(1.0);
    (h.truncate() / h.w).as_dvec3() + origin
}

/// Condition number `kappa` of the shadow of `x` (see `phong_core::shadow`).
fn kappa(shadow: &PlanarShadow, x: DVec3) -> f64 {
    let n = shadow.plane().truncate();
    match shadow.light() {
        phong_core::ShadowLight::Point(l) => 1.0 + (x - l).length() / n.dot(l - x),
        phong_core::ShadowLight::Directional(_) => 1.0 + 1.0 / shadow.light_height(),
    }
}

/// Curve names of the shadow studies.
pub mod names {
    /// phong-core's f64 projection.
    pub const PHONG_F64: &str = "phong f64 projection";
    /// The rebased matrix in f32 (the GPU path).
    pub const REBASED_F32: &str = "phong rebased f32 matrix (GPU path)";
    /// The textbook matrix in f32 on world coordinates.
    pub const NAIVE_F32: &str = "naive f32 matrix";
    /// The bound stated for the f64 projection.
    pub const BOUND_F64: &str = "bound: 16 eps64 kappa scale";
    /// The bound the f32 GPU path keeps.
    pub const BOUND_F32: &str = "bound: 64 eps32 kappa scale";
}

/// One shadow case: the plane, the light, the casters and the local origin.
struct ShadowCase {
    plane: DVec4,
    light: DVec4,
    points: Vec<DVec3>,
    origin: DVec3,
}

/// Runs the shadow formulations over `cases` (one per parameter value). `relative`
/// divides every error by the bound's scale `|X| + |L| + |D| + |S|`.
fn shadow_study(params: &[f64], cases: impl Fn(f64) -> ShadowCase, relative: bool) -> Vec<Series> {
    let mut curves: Vec<Series> = [
        names::PHONG_F64,
        names::REBASED_F32,
        names::NAIVE_F32,
        names::BOUND_F64,
        names::BOUND_F32,
    ]
    .into_iter()
    .map(|n| Series::line(n, Vec::new()))
    .collect();
    for &p in params {
        let case = cases(p);
        let Ok(shadow) = PlanarShadow::new(case.plane, case.light) else {
            continue;
        };
        let mut worst = [0.0f64; 5];
        for &x in &case.points {
            let (Some(exact), Some(s)) =
                (exact_shadow(case.plane, case.light, x), shadow.project(x))
            else {
                continue;
            };
            let bound = stated_bound(&shadow, x, s);
            let scale = bound / (16.0 * EPS64 * kappa(&shadow, x));
            let norm = if relative { scale } else { 1.0 };
            let errors = [
                distance(s, &exact),
                distance(rebased_f32(&shadow, case.origin, x), &exact),
                distance(naive_f32(case.plane, case.light, x), &exact),
                bound,
                64.0 * EPS32 * kappa(&shadow, x) * scale,
            ];
            for k in 0..5 {
                worst[k] = worst[k].max(errors[k] / norm);
            }
        }
        for k in 0..5 {
            curves[k].points.push((p, worst[k]));
        }
    }
    curves
}

/// f64 unit roundoff.
pub const EPS64: f64 = f64::EPSILON / 2.0;

const SHADOW_GUARD: &str = "Guard: phong normalises the plane, makes the light Cartesian, \
    takes the height difference from the difference vector `n.(L - X)` (no cancellation of \
    two large heights), builds the GPU matrix in f64 about the scene centre and casts it to \
    f32 only then, and refuses lights within rounding of the plane (`|h_L| <= 8 eps (|n||L| \
    + |D|)`) and directional lights with `n.l <= 8 eps`. Stated bound of the f64 projection: \
    `|S - S_exact| <= 16 eps64 kappa (|X| + |L| + |D| + |S|)`, kappa `= 1 + |X - L| / n.(L - \
    X)` (point) or `1 + 1 / n.l` (directional); the f32 GPU path keeps the same form with \
    64 eps32 for coordinates relative to the scene centre. Both kappa bounds hold but are \
    loose by orders of magnitude in these sweeps (the heights are computed without \
    cancellation, so kappa's amplification does not occur); the measured errors are what \
    the tests pin down.";

/// Point lights from 1e-1 down to 1e-7 above the plane z = 0, casters at 0, 50% and
/// 90% of the light's height.
#[must_use]
pub fn shadow_light_height(points: usize) -> Study {
    let params = log_sweep(-7.0, -1.0, points);
    let curves = shadow_study(
        &params,
        |h| ShadowCase {
            plane: DVec4::new(0.0, 0.0, 1.0, 0.0),
            light: DVec4::new(0.3, -0.2, h, 1.0),
            points: [0.0, 0.5, 0.9]
                .map(|f| DVec3::new(1.0, 2.0, f * h))
                .to_vec(),
            origin: DVec3::new(1.0, 2.0, 0.0),
        },
        false,
    );
    Study {
        id: "shadow_light_height",
        title: "Shadow matrix: point light close to the plane".to_owned(),
        text: format!(
            "A point light at height h over z = 0 and casters at 0, 0.5 h and 0.9 h; the \
             error is the largest distance of a projected point from the exact rational \
             intersection of the same f64 inputs. {SHADOW_GUARD}"
        ),
        x_label: "light height over the plane".to_owned(),
        y_label: "max |S - S_exact| (scene units)".to_owned(),
        curves,
    }
}

/// Directional lights grazing the plane y = 3 at elevations (cosines to the normal) from
/// 1e-1 down to 1e-8; errors relative to the bound's scale (the shadow runs off to
/// infinity as the light grazes).
#[must_use]
pub fn shadow_grazing(points: usize) -> Study {
    let params = log_sweep(-8.0, -1.0, points);
    let curves = shadow_study(
        &params,
        |e| ShadowCase {
            plane: DVec4::new(0.0, 1.0, 0.0, -3.0),
            light: DVec4::new(1.0, e, 0.5, 0.0),
            points: vec![
                DVec3::new(0.0, 3.0, 0.0),
                DVec3::new(5.0, 4.0, -2.0),
                DVec3::new(-1e3, 3.5, 1e3),
            ],
            origin: DVec3::new(0.0, 3.0, 0.0),
        },
        true,
    );
    Study {
        id: "shadow_grazing",
        title: "Shadow matrix: directional light grazing the plane".to_owned(),
        text: format!(
            "A directional light at elevation e over the plane y = 3; errors divided by \
             `|X| + |L| + |D| + |S|` (the shadow itself moves out as 1/e). {SHADOW_GUARD}"
        ),
        x_label: "light direction's cosine to the plane normal".to_owned(),
        y_label: "max |S - S_exact| / (|X| + |L| + |D| + |S|)".to_owned(),
        curves,
    }
}

/// A 10-unit scene around `(s, s, 0)` for `s` from 1e3 to 1e7 over the plane z = 0.
#[must_use]
pub fn shadow_far_coordinates(points: usize) -> Study {
    let params = log_sweep(3.0, 7.0, points);
    let curves = shadow_study(
        &params,
        |s| {
            let origin = DVec3::new(s, s, 0.0);
            ShadowCase {
                plane: DVec4::new(0.0, 0.0, 1.0, 0.0),
                light: (origin + DVec3::new(3.0, -2.0, 10.0)).extend(1.0),
                points: vec![
                    origin + DVec3::new(0.5, 0.25, 4.0),
                    origin + DVec3::new(-2.0, 1.0, 1.0),
                    origin + DVec3::new(1.0, -1.5, 8.0),
                ],
                origin,
            }
        },
        false,
    );
    Study {
        id: "shadow_far_coordinates",
        title: "Shadow matrix: scene far from the origin".to_owned(),
        text: format!(
            "A scene of about 10 units at (s, s, 0), the plane z = 0 through it; absolute \
             error in scene units. {SHADOW_GUARD}"
        ),
        x_label: "distance of the scene from the origin".to_owned(),
        y_label: "max |S - S_exact| (scene units)".to_owned(),
        curves,
    }
}

/// The plane z = s far from the origin, the scene on it, `s` from 1e3 to 1e7.
#[must_use]
pub fn shadow_far_plane(points: usize) -> Study {
    let params = log_sweep(3.0, 7.0, points);
    let curves = shadow_study(
        &params,
        |s| ShadowCase {
            plane: DVec4::new(0.0, 0.0, 1.0, -s),
            light: DVec4::new(s, s, s + 10.0, 1.0),
            points: vec![
                DVec3::new(s + 1.0, s - 2.0, s + 3.0),
                DVec3::new(s, s, s + 9.0),
                DVec3::new(s - 5.0, s, s),
            ],
            origin: DVec3::splat(s),
        },
        false,
    );
    Study {
        id: "shadow_far_plane",
        title: "Shadow matrix: plane far from the origin".to_owned(),
        text: format!(
            "The plane z = s with the light 10 above it at (s, s), s from 1e3 to 1e7; \
             absolute error in scene units. {SHADOW_GUARD}"
        ),
        x_label: "plane offset D".to_owned(),
        y_label: "max |S - S_exact| (scene units)".to_owned(),
        curves,
    }
}
