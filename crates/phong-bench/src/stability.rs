//! Numerical stability studies: each sweeps one hard parameter and measures phong's
//! formulation (and the naive one it replaces) against f64 or exact rational results.
//! The report plots them; `tests/stability.rs` checks each against its stated bound.

use glam::{DVec3, DVec4, Vec3, Vec4};
use phong_core::reference::khr_cone;
use phong_core::{
    BatchEvaluator, Light, LightModel, Lighting, Material, Materials, PlanarShadow, shadow_matrix,
};

use crate::exact::{distance, exact_shadow, stated_bound};
use crate::plot::{Plot, Series};
use crate::report::{ErrorUnit, Row, Section};
use crate::stats::ErrorSummary;

/// f32 unit roundoff.
pub const EPS32: f64 = f32::EPSILON as f64 / 2.0;

/// One study: curves of error against the hard parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Study {
    /// Identifier (plot file stem).
    pub id: &'static str,
    /// Heading.
    pub title: String,
    /// What is swept, what is measured, what guards the result.
    pub text: String,
    /// The swept parameter.
    pub x_label: String,
    /// The error measured.
    pub y_label: String,
    /// One curve per formulation; bounds are curves too (their names start with "bound").
    pub curves: Vec<Series>,
}

impl Study {
    /// The curve named `name`.
    #[must_use]
    pub fn curve(&self, name: &str) -> Option<&Series> {
        self.curves.iter().find(|c| c.name == name)
    }

    /// The study as a report section: the worst point of each curve, and the plot.
    #[must_use]
    pub fn section(&self) -> Section {
        let rows = self
            .curves
            .iter()
            .filter_map(|c| {
                let worst = c
                    .points
                    .iter()
                    .copied()
                    .max_by(|a, b| a.1.total_cmp(&b.1))?;
                let mut row = Row::new(self.title.clone(), c.name.clone());
                row.parameter = Some(worst.0);
                row.error = Some(ErrorSummary {
                    max: worst.1,
                    rms: (c.points.iter().map(|p| p.1 * p.1).sum::<f64>() / c.points.len() as f64)
                        .sqrt(),
                    over_one_step: 0.0,
                    count: c.points.len(),
                });
                row.note = format!("worst at {} = {:.3e}", self.x_label, worst.0);
                Some(row)
            })
            .collect();
        Section {
            id: self.id,
            title: self.title.clone(),
            text: self.text.clone(),
            error_unit: ErrorUnit::Plain,
            rows,
            plots: vec![Plot {
                file_stem: format!("stability_{}", self.id),
                title: self.title.clone(),
                x_label: self.x_label.clone(),
                y_label: self.y_label.clone(),
                series: self.curves.clone(),
                guides: Vec::new(),
            }],
            ..Section::default()
        }
    }
}

/// `n` values from `10^lo` to `10^hi`, evenly spaced in the exponent.
#[must_use]
pub fn log_sweep(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let n = n.max(2);
    (0..n)
        .map(|k| 10f64.powf(lo + (hi - lo) * k as f64 / (n - 1) as f64))
        .collect()
}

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
        let (gl, lf) = phong_gltf::light::gl_light(&source, glam::Mat4::IDENTITY, 1.0);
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

fn single_light(light: Light, material: Material) -> Lighting {
    Lighting {
        model: LightModel {
            ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
            ..LightModel::GL_DEFAULT
        },
        materials: Materials::both(material),
        lights: vec![light],
        normalize: false,
    }
}

const BLACK: Vec4 = Vec4::new(0.0, 0.0, 0.0, 1.0);

/// A white material with only a diffuse term.
const DIFFUSE_ONLY: Material = Material {
    ambient: BLACK,
    diffuse: Vec4::ONE,
    specular: BLACK,
    ..Material::GL_DEFAULT
};

/// The vertex at angle `theta` (radians) from the -z axis on the unit sphere around the
/// origin, its normal facing the origin (in f32).
fn facing_origin(theta: f64) -> (Vec3, Vec3) {
    let p = DVec3::new(theta.sin(), 0.0, -theta.cos()).as_vec3();
    (p, -p)
}

/// The largest clamped colour difference between the batch evaluator and the reference.
fn max_clamped_error(lighting: &Lighting, vertices: &[(Vec3, Vec3)]) -> f64 {
    batch_and_reference(lighting, vertices)
        .into_iter()
        .map(|(g, w)| (g.clamp(0.0, 1.0) - w.clamp(0.0, 1.0)).abs())
        .fold(0.0, f64::max)
}

/// Evaluates `lighting` at `(p, n)` with the batch evaluator (unclamped) and the f64
/// reference; returns both front primary colours' red channels.
fn batch_and_reference(lighting: &Lighting, vertices: &[(Vec3, Vec3)]) -> Vec<(f64, f64)> {
    let evaluator = BatchEvaluator::with_options(
        lighting,
        phong_core::BatchOptions {
            clamp: false,
            specialize: true,
            parallel: false,
        },
    )
    .expect("legal lighting");
    let arrays = phong_core::VertexArrays::from_vertices(vertices);
    let out = evaluator.evaluate(&arrays.batch()).expect("lengths");
    vertices
        .iter()
        .enumerate()
        .map(|(i, &(p, n))| {
            let want = phong_core::evaluate_vertex(lighting, p.as_dvec3(), n.as_dvec3());
            (f64::from(out.front(i)[0]), want.front.primary.x)
        })
        .collect()
}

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

/// A study's sweep: points per sweep to the study.
type StudyFn = fn(usize) -> Study;

/// Number of studies [`all`] runs.
pub const STUDY_COUNT: usize = 8;

/// Every study with `points` per sweep, each announced to `progress`.
pub fn all(points: usize, progress: &mut dyn crate::Progress) -> Vec<Study> {
    let studies: [(&str, StudyFn); STUDY_COUNT] = [
        ("shadow: light height", shadow_light_height),
        ("shadow: grazing light", shadow_grazing),
        ("shadow: far coordinates", shadow_far_coordinates),
        ("shadow: far plane", shadow_far_plane),
        ("narrow KHR cones", khr_cone_narrow),
        ("spot cutoffs near 90", spot_cutoff_near_90),
        ("attenuation extremes", attenuation_extremes),
        ("shininess near n.h = 1", shininess_near_one),
    ];
    studies
        .into_iter()
        .map(|(name, study)| {
            progress.step(&format!("Stability: {name}"));
            study(points)
        })
        .collect()
}
