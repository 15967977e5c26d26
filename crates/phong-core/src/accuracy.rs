//! Error of the batch evaluator against the f64 reference, for tests, benchmarks and
//! the speed-against-error report.

use rayon::prelude::*;

use crate::batch::{BatchEvaluator, BatchOutput, VertexArrays};
use crate::reference::evaluate_vertex;

/// Absolute colour error statistics over every component of every colour stream.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ErrorStats {
    /// Largest absolute difference.
    pub max: f64,
    /// Root mean square difference.
    pub rms: f64,
    /// Number of components compared.
    pub count: usize,
}

/// Compares `output` (from `evaluator` over `vertices`) with the f64 reference,
/// clamped or not as the evaluator was. Runs on rayon's threads.
#[must_use]
pub fn error_against_reference(
    evaluator: &BatchEvaluator,
    vertices: &VertexArrays,
    output: &BatchOutput,
    clamped: bool,
) -> ErrorStats {
    let lighting = evaluator.lighting();
    let separate = lighting.model.separate_specular;
    let (max, sum_sq, count) = (0..vertices.len())
        .into_par_iter()
        .map(|i| {
            let (p, n) = vertices.vertex(i);
            let mut c = evaluate_vertex(lighting, p.as_dvec3(), n.as_dvec3());
            if clamped {
                c = c.clamped();
            }
            let mut expected = Vec::with_capacity(4);
            for side in std::iter::once(c.front).chain(c.back) {
                expected.push(side.primary);
                if separate {
                    expected.push(side.secondary);
                }
            }
            let mut max: f64 = 0.0;
            let mut sum_sq = 0.0;
            for (got, want) in output.vertex(i).iter().zip(&expected) {
                for k in 0..4 {
                    let d = (f64::from(got[k]) - want[k]).abs();
                    max = max.max(d);
                    sum_sq += d * d;
                }
            }
            (max, sum_sq, expected.len() * 4)
        })
        .reduce(
            || (0.0, 0.0, 0),
            |a, b| (a.0.max(b.0), a.1 + b.1, a.2 + b.2),
        );
    ErrorStats {
        max,
        rms: if count > 0 {
            (sum_sq / count as f64).sqrt()
        } else {
            0.0
        },
        count,
    }
}
