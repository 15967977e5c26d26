//! phong-core's evaluators on the benchmark workloads.

use phong_bench::workload::{LightMix, benchmark_lighting, benchmark_vertices};
use phong_core::evaluate_vertex;

/// The f32 scalar evaluator is the reference's code at single precision: on the
/// benchmark workloads it agrees to within a few f32 rounding steps of colours in [0, 1].
#[test]
fn scalar_f32_evaluator_agrees_with_the_reference() {
    let vertices = benchmark_vertices(2_000, 7);
    for (mix, lights, two_side) in [(LightMix::MesaBench, 1, false), (LightMix::Mixed, 8, true)] {
        let lighting = benchmark_lighting(lights, mix, two_side);
        let mut max: f64 = 0.0;
        for i in 0..vertices.len() {
            let (p, n) = vertices.vertex(i);
            let want = evaluate_vertex(&lighting, p.as_dvec3(), n.as_dvec3()).clamped();
            let got = phong_core::scalar::evaluate_vertex(&lighting, p, n).clamped();
            max = max.max(
                (got.front.primary.as_dvec4() - want.front.primary)
                    .abs()
                    .max_element(),
            );
            if let (Some(g), Some(w)) = (got.back, want.back) {
                max = max.max((g.primary.as_dvec4() - w.primary).abs().max_element());
            }
        }
        assert!(max < 1e-5, "{mix:?} {lights} lights: max error {max:e}");
    }
}
