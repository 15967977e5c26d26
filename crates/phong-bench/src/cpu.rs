//! CPU lighting: the f64 reference, the f32 scalar evaluator and the f32 SIMD batch
//! evaluator (general and specialised loops, 1 and 2 threads), on Mesa's benchmark
//! workload and on the vertices of real models.

use crate::workload::{LightMix, benchmark_lighting, benchmark_vertices};
use glam::Vec3;
use phong_core::accuracy::error_against_reference;
use phong_core::{BatchEvaluator, BatchOptions, BatchOutput, Lighting, VertexArrays};
use phong_scene::Scene;

use crate::report::{ErrorUnit, Row, Section};
use crate::stats::{ErrorAccumulator, ErrorSummary};
use crate::timing::measure;
use crate::{BenchError, Progress, Sizes};

/// One CPU workload: eye-space vertices and the lighting they are lit with.
pub struct CpuWorkload {
    /// Name in the report.
    pub name: String,
    /// The vertices.
    pub vertices: VertexArrays,
    /// The lighting.
    pub lighting: Lighting,
}

/// The vertices of `scene` (every instance, world space), scaled into the benchmark's
/// eye-space box (bounding sphere of radius 1 around `(0, 0, -2)`), at most `limit` of
/// them: a real model's vertex and normal distribution under the benchmark's lights.
#[must_use]
pub fn scene_vertices(scene: &Scene, limit: usize) -> VertexArrays {
    let centre = scene.bounds.center();
    let radius = (scene.bounds.max - scene.bounds.min).length().max(1e-6) / 2.0;
    let mut arrays = VertexArrays::default();
    'outer: for instance in &scene.instances {
        let Some(mesh) = scene.meshes.get(instance.mesh) else {
            continue;
        };
        for primitive in &mesh.primitives {
            for (p, n) in primitive.positions.iter().zip(&primitive.normals) {
                if arrays.len() >= limit {
                    break 'outer;
                }
                let world = instance.world_from_local.transform_point3(Vec3::from(*p));
                let p = (world - centre) / radius + Vec3::new(0.0, 0.0, -2.0);
                let n = (instance.normal_matrix * Vec3::from(*n)).normalize_or_zero();
                for k in 0..3 {
                    arrays.positions[k].push(p[k]);
                    arrays.normals[k].push(n[k]);
                }
            }
        }
    }
    arrays
}

/// The workloads of the CPU section: Mesa's benchmark with 1 and 8 lights, the mix with
/// directional lights two-sided, and each real model's vertices under 8 mixed lights.
#[must_use]
pub fn workloads(sizes: &Sizes, real: &[(String, Scene)]) -> Vec<CpuWorkload> {
    let synthetic = benchmark_vertices(sizes.cpu_vertices, 1);
    let mut w = vec![
        CpuWorkload {
            name: format!("Mesa benchmark, 1 light, {} vertices", sizes.cpu_vertices),
            vertices: synthetic.clone(),
            lighting: benchmark_lighting(1, LightMix::MesaBench, false),
        },
        CpuWorkload {
            name: format!("Mesa benchmark, 8 lights, {} vertices", sizes.cpu_vertices),
            vertices: synthetic.clone(),
            lighting: benchmark_lighting(8, LightMix::MesaBench, false),
        },
        CpuWorkload {
            name: format!("mixed 8 lights, two-sided, {} vertices", sizes.cpu_vertices),
            vertices: synthetic,
            lighting: benchmark_lighting(8, LightMix::Mixed, true),
        },
    ];
    for (name, scene) in real {
        let vertices = scene_vertices(scene, sizes.cpu_vertices);
        if vertices.is_empty() {
            continue;
        }
        w.push(CpuWorkload {
            name: format!("{name}, 8 mixed lights, {} vertices", vertices.len()),
            vertices,
            lighting: benchmark_lighting(8, LightMix::Mixed, false),
        });
    }
    w
}

fn summary(stats: phong_core::accuracy::ErrorStats) -> ErrorSummary {
    ErrorSummary {
        max: stats.max,
        rms: stats.rms,
        over_one_step: if stats.count > 0 {
            stats.over_one_step as f64 / stats.count as f64
        } else {
            0.0
        },
        count: stats.count,
    }
}

/// The first `n` vertices of `v`.
fn prefix(v: &VertexArrays, n: usize) -> VertexArrays {
    let n = n.min(v.len());
    VertexArrays {
        positions: v.positions.clone().map(|a| a[..n].to_vec()),
        normals: v.normals.clone().map(|a| a[..n].to_vec()),
    }
}

/// Measures one workload: every evaluator's rate and its error against the f64 reference.
pub fn measure_workload(workload: &CpuWorkload, sizes: &Sizes) -> Result<Vec<Row>, BenchError> {
    let lighting = &workload.lighting;
    let lights = lighting.lights.len();
    let few = prefix(&workload.vertices, sizes.cpu_reference_vertices);
    let pool = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| BenchError::Setup(format!("thread pool: {e}")))
    };
    let one = pool(1)?;
    let two = pool(2)?;
    let mut rows = Vec::new();

    // The f64 reference and the f32 scalar evaluator, one vertex at a time.
    let (t, _) = measure(sizes.runs, || {
        let mut sink = 0.0;
        for i in 0..few.len() {
            let (p, n) = few.vertex(i);
            sink += phong_core::evaluate_vertex(lighting, p.as_dvec3(), n.as_dvec3())
                .clamped()
                .front
                .primary
                .x;
        }
        Ok::<f64, BenchError>(std::hint::black_box(sink))
    })?;
    let mut row = Row::new(&workload.name, "f64 reference, 1 thread");
    row.rate = Some((few.len() * lights) as f64 / t.median_s);
    row.time = Some(t);
    row.note = format!("timed on {} vertices; the reference itself", few.len());
    rows.push(row);

    let (t, _) = measure(sizes.runs, || {
        let mut sink = 0.0f32;
        for i in 0..few.len() {
            let (p, n) = few.vertex(i);
            sink += phong_core::scalar::evaluate_vertex(lighting, p, n)
                .clamped()
                .front
                .primary
                .x;
        }
        Ok::<f32, BenchError>(std::hint::black_box(sink))
    })?;
    let errors: ErrorAccumulator = (0..few.len())
        .flat_map(|i| {
            let (p, n) = few.vertex(i);
            let want = phong_core::evaluate_vertex(lighting, p.as_dvec3(), n.as_dvec3()).clamped();
            let got = phong_core::scalar::evaluate_vertex(lighting, p, n).clamped();
            let mut diffs = Vec::with_capacity(8);
            for (g, w) in std::iter::once((got.front, want.front)).chain(got.back.zip(want.back)) {
                diffs.extend((g.primary.as_dvec4() - w.primary).to_array().map(f64::abs));
            }
            diffs
        })
        .collect();
    let mut row = Row::new(&workload.name, "f32 scalar, 1 thread");
    row.rate = Some((few.len() * lights) as f64 / t.median_s);
    row.time = Some(t);
    row.error = Some(errors.summary());
    row.note = format!("timed on {} vertices", few.len());
    rows.push(row);

    // The batch evaluator over every vertex.
    let n = workload.vertices.len();
    let configs = [
        ("f32 batch, general loop, 1 thread", false, &one),
        ("f32 SIMD batch, 1 thread", true, &one),
        ("f32 SIMD batch, 2 threads", true, &two),
    ];
    for (variant, specialize, pool) in configs {
        let evaluator = BatchEvaluator::with_options(
            lighting,
            BatchOptions {
                clamp: true,
                specialize,
                parallel: true,
            },
        )
        .map_err(|e| BenchError::Setup(e.to_string()))?;
        let mut out = BatchOutput::default();
        let (t, ()) = pool.install(|| {
            measure(sizes.runs, || {
                evaluator
                    .evaluate_into(&workload.vertices.batch(), &mut out)
                    .map_err(|e| BenchError::Setup(e.to_string()))
            })
        })?;
        let error = error_against_reference(&evaluator, &workload.vertices, &out, true);
        let mut row = Row::new(&workload.name, variant);
        row.rate = Some((n * lights) as f64 / t.median_s);
        row.time = Some(t);
        row.error = Some(summary(error));
        if evaluator.uses_reference_fallback() {
            row.note = "the f64 reference fallback ran".to_owned();
        }
        rows.push(row);
    }
    Ok(rows)
}

/// The CPU lighting section.
pub fn section(
    sizes: &Sizes,
    real: &[(String, Scene)],
    progress: &mut dyn Progress,
) -> Result<Section, BenchError> {
    let mut rows = Vec::new();
    for w in workloads(sizes, real) {
        progress.step(&format!("CPU lighting: {}", w.name));
        rows.extend(measure_workload(&w, sizes)?);
    }
    let mut section = Section {
        id: "cpu",
        title: "CPU lighting: reference, scalar and SIMD evaluators".to_owned(),
        text: "Vertex-light evaluations per second and the error of the clamped colours \
               (every component of every colour stream) against the f64 reference, \
               evaluated at the same f32 inputs. The Mesa benchmark workload is the one \
               `../shared/tools/mesa_bench.py` draws (local viewer, positional lights \
               attenuated (1, 0.1, 0.02), every other one a spot); the vertices of the \
               bundled default scene and of real models are scaled into the same eye-space \
               box. The reference and the \
               scalar evaluator are timed on a prefix of the vertices."
            .to_owned(),
        rate_unit: "vertex-lights/s",
        error_unit: ErrorUnit::Colour,
        rows,
        ..Section::default()
    };
    let mut findings = String::from("Measured in this run:\n\n");
    for case in crate::cases(&section) {
        let row = |v: &str| crate::find_row(&section, &case, v);
        let simd2 = row("f32 SIMD batch, 2 threads");
        let rate = |r: Option<&Row>| r.and_then(|r| r.rate);
        if let (Some(fast), Some(reference), Some(scalar)) = (
            rate(simd2),
            rate(row("f64 reference, 1 thread")),
            rate(row("f32 scalar, 1 thread")),
        ) {
            let one = rate(row("f32 SIMD batch, 1 thread")).unwrap_or(fast);
            findings.push_str(&format!(
                "- {case}: the SIMD batch on 2 threads evaluates {:.1}x as fast as the f64 \
                 reference and {:.1}x as fast as the f32 scalar code ({:.2}x from the \
                 second thread), with a max error of {:.2e}/255.\n",
                fast / reference,
                fast / scalar,
                fast / one,
                simd2.and_then(|r| r.error).map_or(0.0, |e| e.max * 255.0)
            ));
        }
    }
    section.findings = findings;
    section.plots.push(crate::pareto_plot(
        &section,
        "cpu_time_vs_error",
        "CPU lighting: time per vertex-light against max error",
        |row| row.rate.map(|r| 1.0 / r),
        "seconds per vertex-light evaluation",
        crate::GroupBy::Variant,
    ));
    Ok(section)
}
