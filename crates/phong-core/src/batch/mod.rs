//! The fast f32 batch evaluator: the same lighting equation as [`crate::reference`],
//! over many vertices at once.
//!
//! Vertices come as a structure of arrays and are processed in blocks of [`BLOCK`]
//! vertices; each light adds its terms to per-block accumulators in a loop the compiler
//! vectorises (SSE4.1, AVX2+FMA or AVX-512, chosen at run time). Large batches are split
//! across threads with rayon.
//!
//! The evaluator models only what its inputs use: each light is classified once
//! ([`LightVariant`]) and runs a loop specialised to it, with no distance work for
//! directional lights, no attenuation for `(1, 0, 0)`, no cone work at cutoff 180, no
//! specular work when the specular products are zero and no back side unless two-sided
//! lighting is on. [`BatchOptions::specialize`] `= false` runs every light through one
//! general loop instead, for benchmarks and for the tests that both agree.

// The vectorised loops index several arrays with one lane index on purpose.
#![allow(clippy::needless_range_loop)]

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use crate::error::ValidationError;
use crate::fastmath::{madd, pow};
use crate::params::{Lighting, Material};
use crate::reference;

/// Vertices per block of the vectorised loops.
pub const BLOCK: usize = 256;

/// Batches at least this long are split across rayon's threads when
/// [`BatchOptions::parallel`] is on.
pub const PARALLEL_MIN_VERTICES: usize = 8 * BLOCK;

/// How a light's attenuation is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AttenuationKind {
    /// `(1, 0, 0)`: the factor is 1, no distance needed.
    None,
    /// `a0 > 0`: the factor is finite everywhere.
    Finite,
    /// `a0 = 0`: the factor is infinite at `d = 0` (or everywhere when all are 0) and
    /// saturates positive terms, as in the reference.
    Saturating,
}

/// The loop a light runs through, chosen from what the light and materials use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LightVariant {
    /// `w = 0`: constant direction, no attenuation, the spot factor (constant) folded
    /// into the light's colours.
    Directional {
        /// Whether any specular product is non-zero.
        specular: bool,
    },
    /// A light at a point.
    Positional {
        /// Attenuation evaluation.
        attenuation: AttenuationKind,
        /// Whether the cone is evaluated (cutoff other than 180).
        spot: bool,
        /// Whether any specular product is non-zero.
        specular: bool,
    },
    /// Every light-material product is zero: the light adds nothing and is skipped.
    Dark,
    /// One loop for every kind of light, with nothing specialised.
    General,
}

/// Options of a [`BatchEvaluator`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BatchOptions {
    /// Clamp colours to `[0, 1]` (OpenGL's behaviour); otherwise report them unclamped.
    pub clamp: bool,
    /// Specialise each light's loop to what it uses (`false`: one general loop).
    pub specialize: bool,
    /// Split large batches across the threads of the current rayon pool.
    pub parallel: bool,
}

impl Default for BatchOptions {
    fn default() -> Self {
        Self {
            clamp: true,
            specialize: true,
            parallel: true,
        }
    }
}

/// Errors of [`BatchEvaluator::evaluate`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum BatchError {
    /// The six input arrays do not all have the same length.
    #[error("vertex arrays differ in length: positions {positions:?}, normals {normals:?}")]
    LengthMismatch {
        /// Lengths of the x, y, z position arrays.
        positions: [usize; 3],
        /// Lengths of the x, y, z normal arrays.
        normals: [usize; 3],
    },
}

/// Eye-space vertices as a structure of arrays (borrowed).
#[derive(Clone, Copy, Debug)]
pub struct VertexBatch<'a> {
    /// x, y and z of the positions.
    pub positions: [&'a [f32]; 3],
    /// x, y and z of the normals.
    pub normals: [&'a [f32]; 3],
}

/// Eye-space vertices as a structure of arrays (owned); see [`VertexArrays::batch`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VertexArrays {
    /// x, y and z of the positions.
    pub positions: [Vec<f32>; 3],
    /// x, y and z of the normals.
    pub normals: [Vec<f32>; 3],
}

impl VertexArrays {
    /// Splits `(position, normal)` pairs into arrays.
    #[must_use]
    pub fn from_vertices(vertices: &[(Vec3, Vec3)]) -> Self {
        let mut arrays = Self::default();
        for (p, n) in vertices {
            for k in 0..3 {
                arrays.positions[k].push(p[k]);
                arrays.normals[k].push(n[k]);
            }
        }
        arrays
    }

    /// Number of vertices.
    #[must_use]
    pub fn len(&self) -> usize {
        self.positions[0].len()
    }

    /// Whether there are no vertices.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The vertex `i` as `(position, normal)`.
    #[must_use]
    pub fn vertex(&self, i: usize) -> (Vec3, Vec3) {
        let get = |a: &[Vec<f32>; 3]| Vec3::new(a[0][i], a[1][i], a[2][i]);
        (get(&self.positions), get(&self.normals))
    }

    /// Borrows the arrays as a [`VertexBatch`].
    #[must_use]
    pub fn batch(&self) -> VertexBatch<'_> {
        VertexBatch {
            positions: [&self.positions[0], &self.positions[1], &self.positions[2]],
            normals: [&self.normals[0], &self.normals[1], &self.normals[2]],
        }
    }
}

impl VertexBatch<'_> {
    /// Number of vertices, or the mismatch error.
    pub fn vertex_count(&self) -> Result<usize, BatchError> {
        let positions = self.positions.map(<[f32]>::len);
        let normals = self.normals.map(<[f32]>::len);
        let n = positions[0];
        if positions.iter().chain(&normals).all(|&l| l == n) {
            Ok(n)
        } else {
            Err(BatchError::LengthMismatch { positions, normals })
        }
    }
}

/// The colours of a batch: per vertex, its colour streams as RGBA.
///
/// Streams in order: front primary; front secondary (separate specular only); back
/// primary and back secondary likewise (two-sided only).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BatchOutput {
    streams: usize,
    separate_specular: bool,
    two_side: bool,
    colors: Vec<[f32; 4]>,
}

impl BatchOutput {
    /// Number of vertices.
    #[must_use]
    pub fn len(&self) -> usize {
        self.colors.len().checked_div(self.streams).unwrap_or(0)
    }

    /// Whether there are no vertices.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.colors.is_empty()
    }

    fn stream(&self, i: usize, s: usize) -> [f32; 4] {
        self.colors[i * self.streams + s]
    }

    /// Front primary colour of vertex `i`.
    #[must_use]
    pub fn front(&self, i: usize) -> [f32; 4] {
        self.stream(i, 0)
    }

    /// Front secondary colour of vertex `i` (separate specular only).
    #[must_use]
    pub fn front_secondary(&self, i: usize) -> Option<[f32; 4]> {
        self.separate_specular.then(|| self.stream(i, 1))
    }

    /// Back primary colour of vertex `i` (two-sided only).
    #[must_use]
    pub fn back(&self, i: usize) -> Option<[f32; 4]> {
        let s = if self.separate_specular { 2 } else { 1 };
        self.two_side.then(|| self.stream(i, s))
    }

    /// Back secondary colour of vertex `i` (two-sided with separate specular only).
    #[must_use]
    pub fn back_secondary(&self, i: usize) -> Option<[f32; 4]> {
        (self.two_side && self.separate_specular).then(|| self.stream(i, 3))
    }

    /// Every colour of vertex `i`, stream by stream.
    #[must_use]
    pub fn vertex(&self, i: usize) -> &[[f32; 4]] {
        &self.colors[i * self.streams..(i + 1) * self.streams]
    }
}

/// The per-side constants: `emission + global ambient * material ambient`, shininess, alpha.
#[derive(Clone, Copy, Debug)]
struct SideConstants {
    base: [f32; 3],
    /// How `((n.H)^2)^(shininess / 2)` is evaluated.
    half_shininess_power: PowerPlan,
    alpha: f32,
}

/// Evaluates the lighting equation for many vertices; see the module documentation.
#[derive(Clone, Debug)]
pub struct BatchEvaluator {
    lighting: Lighting,
    options: BatchOptions,
    lights: Vec<PreparedLight>,
    sides: [SideConstants; 2],
    /// Colours too large for f32 arithmetic: evaluate with the f64 reference.
    use_reference: bool,
}

/// Products of light and material colours whose sum could exceed this go to the f64
/// reference instead, so that f32 overflow never changes a result.
const F32_SAFE_MAGNITUDE: f64 = 1e30;

/// Coordinates (of vertices or lights) at least this large would overflow squared
/// distances in f32: such blocks go to the f64 reference.
const F32_SAFE_COORDINATE: f32 = 1e18;

impl BatchEvaluator {
    /// Validates `lighting` and prepares it with the default options.
    pub fn new(lighting: &Lighting) -> Result<Self, ValidationError> {
        Self::with_options(lighting, BatchOptions::default())
    }

    /// Validates `lighting` and prepares it.
    pub fn with_options(
        lighting: &Lighting,
        options: BatchOptions,
    ) -> Result<Self, ValidationError> {
        lighting.validate()?;
        let two_side = lighting.model.two_side;
        let materials = [lighting.materials.front, lighting.materials.back];
        let mut magnitude = 0.0f64;
        let lights = lighting
            .lights
            .iter()
            .map(|light| {
                let prepared = prepare_light(light, &materials, two_side, options.specialize);
                for side in &prepared.sides {
                    for product in [side.ambient, side.diffuse, side.specular] {
                        magnitude += product.iter().map(|c| f64::from(c.abs())).sum::<f64>();
                    }
                }
                // A light far away (or NaN), or with glTF falloff (which has no vectorised
                // loop): the reference evaluates the batch.
                let far = !prepared
                    .position
                    .iter()
                    .all(|c| c.abs() < F32_SAFE_COORDINATE);
                if far || light.falloff != crate::params::Falloff::Gl {
                    magnitude = f64::INFINITY;
                }
                prepared
            })
            .collect();
        let sides = materials.map(|m: Material| {
            let base =
                m.emission.truncate() + lighting.model.ambient.truncate() * m.ambient.truncate();
            magnitude += base.abs().element_sum() as f64;
            SideConstants {
                base: base.to_array(),
                half_shininess_power: PowerPlan::new(0.5 * m.shininess),
                alpha: m.diffuse.w,
            }
        });
        Ok(Self {
            lighting: lighting.clone(),
            options,
            lights,
            sides,
            use_reference: magnitude.is_nan() || magnitude >= F32_SAFE_MAGNITUDE,
        })
    }

    /// The loop each light runs through, in light order.
    #[must_use]
    pub fn variants(&self) -> Vec<LightVariant> {
        self.lights.iter().map(|l| l.variant).collect()
    }

    /// Whether the whole batch is evaluated by the f64 reference: a light with glTF
    /// falloff, products of light and material colours summing to 1e30 or more, or a light
    /// at a coordinate of 1e18 or more. (Blocks of vertices with such coordinates fall back
    /// one by one.)
    #[must_use]
    pub fn uses_reference_fallback(&self) -> bool {
        self.use_reference
    }

    /// The lighting this evaluator was prepared from.
    #[must_use]
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }

    fn streams(&self) -> usize {
        let per_side = if self.lighting.model.separate_specular {
            2
        } else {
            1
        };
        per_side * if self.lighting.model.two_side { 2 } else { 1 }
    }

    /// Evaluates every vertex of `vertices`.
    pub fn evaluate(&self, vertices: &VertexBatch<'_>) -> Result<BatchOutput, BatchError> {
        let mut out = BatchOutput::default();
        self.evaluate_into(vertices, &mut out)?;
        Ok(out)
    }

    /// Evaluates every vertex of `vertices` into `out`, reusing its allocation.
    pub fn evaluate_into(
        &self,
        vertices: &VertexBatch<'_>,
        out: &mut BatchOutput,
    ) -> Result<(), BatchError> {
        let n = vertices.vertex_count()?;
        let streams = self.streams();
        out.streams = streams;
        out.separate_specular = self.lighting.model.separate_specular;
        out.two_side = self.lighting.model.two_side;
        // Every element is written below: only a change of length touches memory here.
        out.colors.resize(n * streams, [0.0; 4]);
        out.colors.truncate(n * streams);
        let block_len = BLOCK * streams;
        let run = |ws: &mut Box<Workspace>, (b, colors): (usize, &mut [[f32; 4]])| {
            let start = b * BLOCK;
            let count = colors.len() / streams;
            if self.use_reference {
                self.reference_block(vertices, start, count, colors);
            } else {
                self.block(ws, vertices, start, count, colors);
            }
        };
        if self.options.parallel && n >= PARALLEL_MIN_VERTICES {
            out.colors
                .par_chunks_mut(block_len)
                .enumerate()
                .with_min_len(4)
                .for_each_init(Workspace::new, run);
        } else {
            let mut ws = Workspace::new();
            for item in out.colors.chunks_mut(block_len).enumerate() {
                run(&mut ws, item);
            }
        }
        Ok(())
    }

    /// The f64 reference over one block (used only for colours too large for f32).
    fn reference_block(
        &self,
        vertices: &VertexBatch<'_>,
        start: usize,
        count: usize,
        out: &mut [[f32; 4]],
    ) {
        let streams = self.streams();
        for i in 0..count {
            let at = |a: &[&[f32]; 3]| {
                DVec3::new(
                    a[0][start + i].into(),
                    a[1][start + i].into(),
                    a[2][start + i].into(),
                )
            };
            let mut color = reference::evaluate_vertex(
                &self.lighting,
                at(&vertices.positions),
                at(&vertices.normals),
            );
            if self.options.clamp {
                color = color.clamped();
            }
            let mut s = 0;
            for side in std::iter::once(color.front).chain(color.back) {
                out[i * streams + s] = side.primary.as_vec4().to_array();
                s += 1;
                if self.lighting.model.separate_specular {
                    out[i * streams + s] = side.secondary.as_vec4().to_array();
                    s += 1;
                }
            }
        }
    }

    fn block(
        &self,
        ws: &mut Workspace,
        vertices: &VertexBatch<'_>,
        start: usize,
        count: usize,
        out: &mut [[f32; 4]],
    ) {
        let model = self.lighting.model;
        let done = match (model.local_viewer, model.two_side) {
            (false, false) => evaluate_block::<false, false>(self, ws, vertices, start, count, out),
            (false, true) => evaluate_block::<false, true>(self, ws, vertices, start, count, out),
            (true, false) => evaluate_block::<true, false>(self, ws, vertices, start, count, out),
            (true, true) => evaluate_block::<true, true>(self, ws, vertices, start, count, out),
        };
        if !done {
            self.reference_block(vertices, start, count, out);
        }
    }
}

/// Evaluates one block of vertices into `out`: reads them (in place, or copied where they
/// must be padded or normalised), runs every light through its specialised loop and
/// writes the colours. Returns `false`, writing
/// nothing, when a coordinate is too large (or NaN) for f32: the caller then uses the
/// f64 reference.
///
/// Every pass over the block is inlined here, so all of them (not only the light loops)
/// are compiled for the SIMD width this version targets.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl+avx512dq+avx512bw+avx2+fma",
    "x86_64+avx2+fma",
    "x86_64+sse4.1",
    "aarch64+neon"
))]
fn evaluate_block<const LOCAL: bool, const TWO: bool>(
    evaluator: &BatchEvaluator,
    ws: &mut Workspace,
    vertices: &VertexBatch<'_>,
    start: usize,
    count: usize,
    out: &mut [[f32; 4]],
) -> bool {
    // Fused multiply-adds where this version's target has them.
    const FMA: bool = multiversion::target::selected_target!().supports_feature_str("fma");
    let Workspace {
        block,
        to_eye,
        acc,
        scratch,
    } = ws;
    let sides = &evaluator.sides;
    let Some((p, n)) =
        block.positions_and_normals(vertices, start, count, evaluator.lighting.normalize)
    else {
        return false;
    };
    if !coordinates_are_safe(p, n) {
        return false;
    }
    acc.reset(sides, TWO);
    if LOCAL {
        compute_to_eye(p, to_eye);
    }
    let view = BlockView { p, n, to_eye };
    accumulate_all::<LOCAL, TWO, FMA>(&evaluator.lights, sides, &view, acc, scratch);
    match (
        evaluator.lighting.model.separate_specular,
        evaluator.options.clamp,
    ) {
        (false, false) => acc.write::<false, TWO, false>(out, count, sides),
        (false, true) => acc.write::<false, TWO, true>(out, count, sides),
        (true, false) => acc.write::<true, TWO, false>(out, count, sides),
        (true, true) => acc.write::<true, TWO, true>(out, count, sides),
    }
    true
}

mod block;
mod kernel;
mod prepare;
use block::*;
use kernel::*;
pub use prepare::NARROW_CONE_DEG;
use prepare::{PreparedLight, prepare_light};

#[cfg(test)]
mod tests;
