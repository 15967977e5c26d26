//! Error of the batch evaluator against the f64 reference, for tests, benchmarks and
//! the speed-against-error report.

use rayon::prelude::*;

use crate::batch::{BatchEvaluator, BatchOutput, VertexArrays};
use crate::params::Lighting;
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
    /// Number of components whose error exceeds one 8-bit step (1/255).
    pub over_one_step: usize,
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
    error_against(evaluator.lighting(), vertices, output, clamped)
}

/// Compares `output` over `vertices` with the f64 reference of `lighting` (which may
/// differ from what produced it: e.g. fitted against exact falloff), clamped or not.
/// `lighting` must have the output's colour streams (same two-sided and separate
/// specular switches).
#[must_use]
pub fn error_against(
    lighting: &Lighting,
    vertices: &VertexArrays,
    output: &BatchOutput,
    clamped: bool,
) -> ErrorStats {
    let separate = lighting.model.separate_specular;
    let (max, sum_sq, count, over) = (0..vertices.len())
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
            let mut over = 0;
            for (got, want) in output.vertex(i).iter().zip(&expected) {
                for k in 0..4 {
                    let d = (f64::from(got[k]) - want[k]).abs();
                    max = max.max(d);
                    sum_sq += d * d;
                    over += usize::from(d > 1.0 / 255.0);
                }
            }
            (max, sum_sq, expected.len() * 4, over)
        })
        .reduce(
            || (0.0, 0.0, 0, 0),
            |a, b| (a.0.max(b.0), a.1 + b.1, a.2 + b.2, a.3 + b.3),
        );
    ErrorStats {
        max,
        rms: if count > 0 {
            (sum_sq / count as f64).sqrt()
        } else {
            0.0
        },
        count,
        over_one_step: over,
    }
}
