//! Vertex-light evaluations per second: the f32 batch evaluator (1 and 2 threads,
//! specialised and general loops) against the f64 reference, on the workload of Mesa's
//! own fixed-function benchmark (`tools/mesa_bench.py`) and a mix with directional
//! lights. The max and RMS error of each configuration against the f64 reference is
//! printed before its timings.
//!
//! Run: `cargo bench -p phong-bench --bench lighting`. Record results in
//! docs/PERFORMANCE.md with `python3 ../shared/tools/mesa_bench.py` run in the same sitting.

// criterion_group! generates an undocumented function.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::DVec3;
use phong_bench::workload::{LightMix, benchmark_lighting, benchmark_vertices};
use phong_core::accuracy::error_against_reference;
use phong_core::{BatchEvaluator, BatchOptions, BatchOutput, evaluate_vertex};

const VERTICES: usize = 1_000_000;
/// The f64 reference is timed on fewer vertices (its rate per evaluation is what counts).
const REFERENCE_VERTICES: usize = 100_000;

fn options(specialize: bool, parallel: bool) -> BatchOptions {
    BatchOptions {
        clamp: true,
        specialize,
        parallel,
    }
}

fn batch(c: &mut Criterion) {
    let vertices = benchmark_vertices(VERTICES, 1);
    let two_threads = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("thread pool");
    let mut group = c.benchmark_group("batch_f32");
    group.sample_size(10);
    let configs = [
        (LightMix::MesaBench, 1),
        (LightMix::MesaBench, 8),
        (LightMix::Mixed, 1),
        (LightMix::Mixed, 8),
        (LightMix::Mixed, 64),
    ];
    for (mix, n_lights) in configs {
        let lighting = benchmark_lighting(n_lights, mix, false);
        let label = format!("{mix:?}/{n_lights}L");
        group.throughput(Throughput::Elements((VERTICES * n_lights) as u64));
        for specialize in [true, false] {
            let evaluator =
                BatchEvaluator::with_options(&lighting, options(specialize, false)).expect("legal");
            let mut out = BatchOutput::default();
            evaluator
                .evaluate_into(&vertices.batch(), &mut out)
                .expect("lengths");
            let err = error_against_reference(&evaluator, &vertices, &out, true);
            println!(
                "accuracy {label} specialize={specialize}: max abs error {:.3e}, rms {:.3e} over {} components",
                err.max, err.rms, err.count
            );
            let kind = if specialize { "specialised" } else { "general" };
            group.bench_function(BenchmarkId::new(format!("{kind}-1thread"), &label), |b| {
                b.iter(|| {
                    evaluator
                        .evaluate_into(&vertices.batch(), &mut out)
                        .expect("lengths")
                });
            });
            if specialize {
                let parallel =
                    BatchEvaluator::with_options(&lighting, options(true, true)).expect("legal");
                group.bench_function(BenchmarkId::new("specialised-2threads", &label), |b| {
                    b.iter(|| {
                        two_threads.install(|| {
                            parallel
                                .evaluate_into(&vertices.batch(), &mut out)
                                .expect("lengths")
                        })
                    });
                });
            }
        }
    }
    group.finish();
}

fn reference(c: &mut Criterion) {
    let vertices = benchmark_vertices(REFERENCE_VERTICES, 1);
    let mut group = c.benchmark_group("reference_f64");
    group.sample_size(10);
    for n_lights in [1, 8, 64] {
        let lighting = benchmark_lighting(n_lights, LightMix::Mixed, false);
        group.throughput(Throughput::Elements((REFERENCE_VERTICES * n_lights) as u64));
        group.bench_function(
            BenchmarkId::new("1thread", format!("Mixed/{n_lights}L")),
            |b| {
                b.iter(|| {
                    let mut sum = DVec3::ZERO;
                    for i in 0..vertices.len() {
                        let (p, n) = vertices.vertex(i);
                        sum += evaluate_vertex(&lighting, p.as_dvec3(), n.as_dvec3())
                            .clamped()
                            .front
                            .primary
                            .truncate();
                    }
                    sum
                });
            },
        );
    }
    group.finish();
}

criterion_group!(benches, batch, reference);
criterion_main!(benches);
