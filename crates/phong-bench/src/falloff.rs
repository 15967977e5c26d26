//! GL-fitted against exact KHR_lights_punctual falloff: the error of the fit (spot cone
//! `cos^e` against KHR's smooth `t^2`, inverse square plus `a0` against the range
//! window), and the cost of evaluating the exact terms on the CPU and the GPU.

use glam::{Mat4, Vec3};
use phong_core::accuracy::error_against;
use phong_core::{BatchEvaluator, BatchOutput, Light, LightModel, Lighting, Materials};
use phong_render::GpuContext;
use phong_scene::mapping::light::gl_light;
use phong_scene::{PunctualKind, PunctualSource, Scene, SceneLight};

use crate::report::{ErrorUnit, Row, Section};
use crate::stats::ErrorSummary;
use crate::timing::measure;
use crate::{BenchError, Progress, Sizes};

/// A KHR spot cone, radians.
#[derive(Clone, Debug, PartialEq)]
pub struct Cone {
    /// Where it comes from.
    pub name: String,
    /// Inner cone angle.
    pub inner: f32,
    /// Outer cone angle.
    pub outer: f32,
    /// Range, if any.
    pub range: Option<f32>,
}

/// The spot cones of the real models' KHR lights, then a sweep of outer angles with
/// inner 0 and inner = outer / 2.
#[must_use]
pub fn cones(real_light_scenes: &[(String, Scene)]) -> Vec<Cone> {
    let mut cones = Vec::new();
    for (name, scene) in real_light_scenes {
        for light in &scene.lights {
            if let Some(PunctualSource {
                kind:
                    PunctualKind::Spot {
                        inner_cone_angle,
                        outer_cone_angle,
                    },
                range,
                ..
            }) = light.source
            {
                cones.push(Cone {
                    name: format!(
                        "{name}: {}",
                        light.name.clone().unwrap_or_else(|| "spot".to_owned())
                    ),
                    inner: inner_cone_angle,
                    outer: outer_cone_angle,
                    range,
                });
            }
        }
    }
    for outer_deg in [1.0f32, 5.0, 15.0, 30.0, 45.0, 60.0, 80.0] {
        for inner_fraction in [0.0f32, 0.5] {
            cones.push(Cone {
                name: format!("outer {outer_deg} deg, inner {inner_fraction} x outer"),
                inner: (outer_deg * inner_fraction).to_radians(),
                outer: outer_deg.to_radians(),
                range: None,
            });
        }
    }
    cones
}

/// The KHR source values of a spot light with `cone` and `intensity` (candela).
#[must_use]
pub fn khr_spot(cone: &Cone, intensity: f32) -> PunctualSource {
    PunctualSource {
        kind: PunctualKind::Spot {
            inner_cone_angle: cone.inner,
            outer_cone_angle: cone.outer,
        },
        color: [1.0, 0.95, 0.9],
        intensity,
        range: cone.range,
    }
}

/// The GL-fitted light of `source` at `position` pointing down, and the same light with
/// exact KHR falloff, as scene lights.
#[must_use]
pub fn fitted_and_exact(source: &PunctualSource, position: Vec3) -> (SceneLight, SceneLight) {
    let placement =
        Mat4::from_translation(position) * Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    let (fitted, _) = gl_light(source, placement, 1.0);
    let exact = Light {
        falloff: source.exact_falloff(fitted.spot_cutoff),
        ..fitted
    };
    let scene_light = |gl| SceneLight {
        name: None,
        gl,
        source: Some(*source),
        enabled: true,
        casts_shadows: true,
        placement: None,
        file_light: None,
    };
    (scene_light(fitted), scene_light(exact))
}

/// The row of a range window's fit error (`d^2` times the falloff, over [0, range]).
fn range_row(name: &str, fit: &phong_gltf::LightFit) -> Row {
    let mut row = Row::new(
        format!("range: {name}"),
        "inverse square + a0, culled at the range",
    );
    row.error = Some(ErrorSummary {
        max: fit.range_max,
        rms: fit.range_rms,
        over_one_step: 0.0,
        count: 256,
    });
    row.note = "error of d^2 x falloff over [0, range]".to_owned();
    row
}

/// The falloff section.
pub fn section(
    ctx: Option<&GpuContext>,
    sizes: &Sizes,
    real_light_scenes: &[(String, Scene)],
    progress: &mut dyn Progress,
) -> Result<Section, BenchError> {
    progress.step("Falloff: fit errors");
    let mut rows = Vec::new();
    for cone in cones(real_light_scenes) {
        let (fitted, fit) = gl_light(&khr_spot(&cone, 1.0), Mat4::IDENTITY, 1.0);
        let mut row = Row::new(format!("cone: {}", cone.name), "GL cos^e fit of the cone");
        row.error = Some(ErrorSummary {
            max: fit.cone_max,
            rms: fit.cone_rms,
            over_one_step: 0.0,
            count: 256,
        });
        row.parameter = Some(f64::from(cone.outer).to_degrees());
        row.note = format!(
            "exponent {:.2}; step at the cutoff {:.3}",
            fitted.spot_exponent, fit.cone_edge_step
        );
        rows.push(row);
        if cone.range.is_some() {
            rows.push(range_row(&cone.name, &fit));
        }
    }
    for range in [1.0f32, 10.0, 100.0] {
        let cone = Cone {
            name: format!("point light, range {range}"),
            inner: 0.0,
            outer: 0.0,
            range: Some(range),
        };
        let source = PunctualSource {
            kind: PunctualKind::Point,
            range: Some(range),
            ..khr_spot(&cone, 1.0)
        };
        let (_, fit) = gl_light(&source, Mat4::IDENTITY, 1.0);
        let mut row = range_row(&cone.name, &fit);
        row.parameter = Some(f64::from(range));
        rows.push(row);
    }

    // Cost: 8 spots (inner 20, outer 30 degrees, range 8) over the benchmark box (CPU)
    // and over a 4 x 4 sphere grid (GPU).
    let cone = Cone {
        name: "8 spots, inner 20, outer 30 deg, range 8".to_owned(),
        inner: 20f32.to_radians(),
        outer: 30f32.to_radians(),
        range: Some(8.0),
    };
    let source = khr_spot(&cone, 6.0);
    let positions: Vec<Vec3> = (0..8)
        .map(|k| {
            let a = k as f32 * std::f32::consts::TAU / 8.0;
            Vec3::new(3.0 * a.cos(), 3.0, 3.0 * a.sin())
        })
        .collect();
    let (fitted, exact): (Vec<SceneLight>, Vec<SceneLight>) = positions
        .iter()
        .map(|&p| fitted_and_exact(&source, p))
        .unzip();
    progress.step("Falloff: CPU cost of the exact terms");
    rows.extend(cpu_cost(sizes, &cone.name, &fitted, &exact)?);
    if let Some(ctx) = ctx {
        rows.extend(crate::gpu::falloff_rows(
            ctx, sizes, &cone.name, fitted, exact, progress,
        )?);
    }
    let mut section = Section {
        id: "falloff",
        title: "Falloff: GL fit against exact KHR_lights_punctual".to_owned(),
        text: "The importer maps KHR's smooth spot cone `t^2` to `cos(theta)^e` with `e` \
               fitted by least squares over [0, outer] and the cutoff at the outer angle, \
               and KHR's windowed inverse square to `1 / (a0 + d^2)` (a0 = 1e-4) culled at \
               the range. Cone and range rows: the fitted factor against KHR's over 256 \
               samples (plain factors, 1 = full light). Cost rows: the same lights \
               evaluated by the CPU batch evaluator (the exact terms have no vectorised \
               loop: the f64 reference runs) and by the GPU (the exact terms are a \
               specialisation of the shader), both compared with the f64 reference of the \
               exact KHR lights."
            .to_owned(),
        error_unit: ErrorUnit::Plain,
        rows,
        ..Section::default()
    };
    let mut findings = String::from("Measured in this run:\n\n");
    for case in crate::cases(&section)
        .iter()
        .filter(|c| c.contains("CPU") || c.contains("GPU"))
    {
        let fit = section
            .rows
            .iter()
            .find(|r| &r.case == case && r.variant.starts_with("GL fit"));
        let exact = section
            .rows
            .iter()
            .find(|r| &r.case == case && r.variant.starts_with("exact"));
        if let (Some(ratio), Some(f), Some(e)) = (
            crate::time_ratio(exact, fit),
            fit.and_then(|r| r.error),
            exact.and_then(|r| r.error),
        ) {
            findings.push_str(&format!(
                "- {case}: the exact terms take {ratio:.2}x the fit's time; max error {:.1}/255 \
                 with the fit, {:.2}/255 exact.\n",
                f.max * 255.0,
                e.max * 255.0
            ));
        }
    }
    section.findings = findings;
    let cone_points: Vec<(f64, f64)> = section
        .rows
        .iter()
        .filter(|r| r.case.starts_with("cone: outer") && r.case.ends_with("inner 0 x outer"))
        .filter_map(|r| Some((r.parameter?, r.error?.rms)))
        .collect();
    let half_points: Vec<(f64, f64)> = section
        .rows
        .iter()
        .filter(|r| r.case.starts_with("cone: outer") && r.case.ends_with("inner 0.5 x outer"))
        .filter_map(|r| Some((r.parameter?, r.error?.rms)))
        .collect();
    section.plots.push(crate::plot::Plot {
        file_stem: "falloff_cone_fit".to_owned(),
        title: "Spot cone fit: RMS of cos^e against KHR's t^2".to_owned(),
        x_label: "outer cone angle (degrees)".to_owned(),
        y_label: "RMS factor difference over [0, outer]".to_owned(),
        series: vec![
            crate::plot::Series::line("inner = 0", cone_points),
            crate::plot::Series::line("inner = outer / 2", half_points),
        ],
        guides: vec![(crate::stats::ONE_STEP, "1/255".to_owned())],
    });
    Ok(section)
}

/// The benchmark workload's material under `lights`, GL's default light model.
fn lighting_of(lights: &[SceneLight]) -> Lighting {
    let benchmark =
        crate::workload::benchmark_lighting(0, crate::workload::LightMix::MesaBench, false);
    Lighting {
        model: LightModel::GL_DEFAULT,
        materials: Materials::both(benchmark.materials.front),
        lights: lights.iter().map(|l| l.gl).collect(),
        normalize: false,
    }
}

/// The lights in the benchmark box's frame: the box centre is `(0, 0, -2)` in eye space,
/// the lights 3 above it.
fn into_box(lights: &[SceneLight]) -> Vec<SceneLight> {
    lights
        .iter()
        .map(|l| {
            let mut l = l.clone();
            let p = l.gl.position.truncate() * 0.5;
            l.gl.position = (p + Vec3::new(0.0, 0.0, -2.0)).extend(1.0);
            l
        })
        .collect()
}

fn cpu_cost(
    sizes: &Sizes,
    case: &str,
    fitted: &[SceneLight],
    exact: &[SceneLight],
) -> Result<Vec<Row>, BenchError> {
    let vertices = crate::workload::benchmark_vertices(sizes.cpu_reference_vertices, 3);
    let exact_lighting = lighting_of(&into_box(exact));
    let mut rows = Vec::new();
    for (variant, lighting) in [
        (
            "GL fit (cos^e, inverse square + a0)",
            lighting_of(&into_box(fitted)),
        ),
        (
            "exact KHR falloff (f64 reference fallback)",
            exact_lighting.clone(),
        ),
    ] {
        let evaluator =
            BatchEvaluator::new(&lighting).map_err(|e| BenchError::Setup(e.to_string()))?;
        let mut out = BatchOutput::default();
        let (t, ()) = measure(sizes.runs, || {
            evaluator
                .evaluate_into(&vertices.batch(), &mut out)
                .map_err(|e| BenchError::Setup(e.to_string()))
        })?;
        let stats = error_against(&exact_lighting, &vertices, &out, true);
        let mut row = Row::new(
            format!("{case}, CPU batch, {} vertices", vertices.len()),
            variant,
        );
        row.time = Some(t);
        row.error = Some(ErrorSummary {
            max: stats.max,
            rms: stats.rms,
            over_one_step: stats.over_one_step as f64 / stats.count.max(1) as f64,
            count: stats.count,
        });
        row.note = "error in colour units; the CPU batch does not cull at the range".to_owned();
        rows.push(row);
    }
    Ok(rows)
}
