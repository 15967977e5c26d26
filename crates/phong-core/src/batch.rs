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
use crate::params::{Light, Lighting, Material};
use crate::reference::{self, cos_cutoff, sin2_cutoff};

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

/// Light and material products of one side, as the loops use them.
#[derive(Clone, Copy, Debug, Default)]
struct SideProducts {
    ambient: [f32; 3],
    diffuse: [f32; 3],
    specular: [f32; 3],
}

/// A light prepared for the loops: eye-space geometry in f32 and colour products.
#[derive(Clone, Copy, Debug)]
struct PreparedLight {
    variant: LightVariant,
    directional: bool,
    /// Position `xyz / w`, or the unit direction towards a directional light.
    position: [f32; 3],
    /// Unit halfway vector of a directional light for the viewer at infinity (or zero
    /// when undefined).
    half: [f32; 3],
    attenuation: [f32; 3],
    /// Negated unit spot axis: `c = dot(L, neg_axis)`.
    neg_axis: [f32; 3],
    cos_cutoff: f32,
    /// `sin^2(cutoff)`, for the cone test of narrow cones.
    sin2_cutoff: f32,
    /// Cutoff below [`NARROW_CONE_DEG`]: the cone test compares `sin^2` of the angle
    /// (`|L x axis|^2`, no cancellation) instead of its cosine, which rounds to 1 in f32
    /// for cones narrower than about 0.014 degrees.
    narrow_cone: bool,
    /// How the spot exponent is applied.
    spot_power: PowerPlan,
    sides: [SideProducts; 2],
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

fn mul3(a: glam::Vec4, b: glam::Vec4) -> [f32; 3] {
    (a.truncate() * b.truncate()).to_array()
}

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

fn prepare_light(
    light: &Light,
    materials: &[Material; 2],
    two_side: bool,
    specialize: bool,
) -> PreparedLight {
    let directional = light.is_directional();
    let p = light.position.as_dvec4();
    let (position, half) = if directional {
        let l = p.truncate().normalize_or_zero();
        (l, (l + DVec3::Z).normalize_or_zero())
    } else {
        (p.truncate() / p.w, DVec3::ZERO)
    };
    let spot = light.is_spot();
    let neg_axis = if spot {
        -light.spot_direction.as_dvec3().normalize()
    } else {
        DVec3::ZERO
    };
    // A directional light's spot factor is the same at every vertex: fold it into its
    // colours (the general loop evaluates it per vertex instead).
    let colour_scale = if directional && spot && specialize {
        let c = position.dot(neg_axis);
        if c < cos_cutoff(f64::from(light.spot_cutoff)) {
            0.0
        } else {
            reference::pow_limit(c.max(0.0), f64::from(light.spot_exponent))
        }
    } else {
        1.0
    };
    let sides = [0, 1].map(|s| {
        let m = materials[s];
        let scale = |v: [f32; 3]| v.map(|c| (f64::from(c) * colour_scale) as f32);
        SideProducts {
            ambient: scale(mul3(light.ambient, m.ambient)),
            diffuse: scale(mul3(light.diffuse, m.diffuse)),
            specular: scale(mul3(light.specular, m.specular)),
        }
    });
    let used_sides = if two_side { 2 } else { 1 };
    let specular = sides[..used_sides].iter().any(|s| s.specular != [0.0; 3]);
    let attenuation = if !light.is_attenuated() {
        AttenuationKind::None
    } else if light.constant_attenuation > 0.0 {
        AttenuationKind::Finite
    } else {
        AttenuationKind::Saturating
    };
    let dark = sides[..used_sides]
        .iter()
        .all(|s| s.ambient == [0.0; 3] && s.diffuse == [0.0; 3] && s.specular == [0.0; 3]);
    let variant = if !specialize {
        LightVariant::General
    } else if dark {
        LightVariant::Dark
    } else if directional {
        LightVariant::Directional { specular }
    } else {
        LightVariant::Positional {
            attenuation,
            spot,
            specular,
        }
    };
    PreparedLight {
        variant,
        directional,
        position: position.as_vec3().to_array(),
        half: half.as_vec3().to_array(),
        attenuation: [
            light.constant_attenuation,
            light.linear_attenuation,
            light.quadratic_attenuation,
        ],
        neg_axis: neg_axis.as_vec3().to_array(),
        // No cone: everything is inside, and the exponent is ignored.
        cos_cutoff: if spot {
            cos_cutoff(f64::from(light.spot_cutoff)) as f32
        } else {
            -2.0
        },
        sin2_cutoff: sin2_cutoff(f64::from(light.spot_cutoff)) as f32,
        narrow_cone: spot && light.spot_cutoff < NARROW_CONE_DEG,
        spot_power: PowerPlan::new(if spot { light.spot_exponent } else { 0.0 }),
        sides,
    }
}

/// Spot cutoffs below this many degrees are tested by `sin^2` (well conditioned near the
/// axis), the others by the cosine (well conditioned near 90 degrees).
pub const NARROW_CONE_DEG: f32 = 60.0;

/// Storage for the blocks that cannot be read in place: a short last block (padded with
/// zeros, and a zero normal lights nothing) and normals to be normalised.
struct Block {
    p: [[f32; BLOCK]; 3],
    n: [[f32; BLOCK]; 3],
}

/// x, y and z of one block's positions or normals, borrowed.
type BlockAxes<'a> = [&'a [f32; BLOCK]; 3];

/// The arrays of one block as the loops read them: borrowed from the caller's vertices
/// where a whole block is there as given, else from [`Block`]'s copies.
struct BlockView<'a> {
    p: BlockAxes<'a>,
    n: BlockAxes<'a>,
    /// Unit vector to the eye (local viewer only); NaN where undefined (vertex at the eye),
    /// which makes every specular test below fail.
    to_eye: &'a [[f32; BLOCK]; 3],
}

/// `BLOCK` elements of `axis` from `start`, in place, when there are that many.
#[inline(always)]
fn whole_block(axis: &[f32], start: usize) -> Option<&[f32; BLOCK]> {
    axis.get(start..start + BLOCK)?.try_into().ok()
}

impl Block {
    /// The positions and normals of vertices `start..start + count`: read in place where a
    /// whole block of them is there and needs no normalising (no copy: the first pass
    /// reading them is their first touch), otherwise copied in, normalised and
    /// zero-padded. `None` only where the arrays are shorter than `start + count`.
    #[inline(always)]
    fn positions_and_normals<'a>(
        &'a mut self,
        vertices: &VertexBatch<'a>,
        start: usize,
        count: usize,
        normalize: bool,
    ) -> Option<(BlockAxes<'a>, BlockAxes<'a>)> {
        let in_place = |arrays: &[&'a [f32]; 3]| -> Option<BlockAxes<'a>> {
            Some([
                whole_block(arrays[0], start)?,
                whole_block(arrays[1], start)?,
                whole_block(arrays[2], start)?,
            ])
        };
        let whole = count == BLOCK;
        let Self { p, n } = self;
        let p = match in_place(&vertices.positions).filter(|_| whole) {
            Some(p) => p,
            None => {
                copy_padded(p, &vertices.positions, start, count)?;
                [&p[0], &p[1], &p[2]]
            }
        };
        let n = match in_place(&vertices.normals).filter(|_| whole && !normalize) {
            Some(n) => n,
            None => {
                copy_padded(n, &vertices.normals, start, count)?;
                if normalize {
                    normalize_all(n);
                }
                [&n[0], &n[1], &n[2]]
            }
        };
        Some((p, n))
    }
}

/// Copies elements `start..start + count` of each axis into `into`, zero-padding the rest.
#[inline(always)]
fn copy_padded(
    into: &mut [[f32; BLOCK]; 3],
    axes: &[&[f32]; 3],
    start: usize,
    count: usize,
) -> Option<()> {
    for (to, from) in into.iter_mut().zip(axes) {
        to[..count].copy_from_slice(from.get(start..start + count)?);
        to[count..].fill(0.0);
    }
    Some(())
}

/// Scales every non-zero normal to unit length.
#[inline(always)]
fn normalize_all(n: &mut [[f32; BLOCK]; 3]) {
    let [nx, ny, nz] = n;
    for i in 0..BLOCK {
        let len2 = nx[i] * nx[i] + ny[i] * ny[i] + nz[i] * nz[i];
        let inv = if len2 > 0.0 { 1.0 / len2.sqrt() } else { 0.0 };
        nx[i] *= inv;
        ny[i] *= inv;
        nz[i] *= inv;
    }
}

/// Whether every coordinate of `p` and `n` is finite and below [`F32_SAFE_COORDINATE`]
/// in magnitude.
///
/// Compared as the bits of `|x|`, which order like the values and put NaN above
/// infinity: an integer maximum, which vectorises (a float maximum that keeps NaN does
/// not), catches NaN too.
#[inline(always)]
fn coordinates_are_safe(p: BlockAxes<'_>, n: BlockAxes<'_>) -> bool {
    let mut max = 0u32;
    for axis in p.iter().chain(&n) {
        for &x in axis.iter() {
            max = max.max(x.to_bits() & 0x7fff_ffff);
        }
    }
    max < F32_SAFE_COORDINATE.to_bits()
}

/// The unit vectors from the positions `p` to the eye at the origin, into `to_eye`.
#[inline(always)]
fn compute_to_eye(p: BlockAxes<'_>, to_eye: &mut [[f32; BLOCK]; 3]) {
    let [px, py, pz] = p;
    let [ex, ey, ez] = to_eye;
    for i in 0..BLOCK {
        let len2 = px[i] * px[i] + py[i] * py[i] + pz[i] * pz[i];
        let inv = if len2 > 0.0 {
            -1.0 / len2.sqrt()
        } else {
            f32::NAN
        };
        ex[i] = px[i] * inv;
        ey[i] = py[i] * inv;
        ez[i] = pz[i] * inv;
    }
}

/// Per-thread working memory of the loops, allocated once per batch (or rayon task)
/// and reused for every block.
struct Workspace {
    block: Block,
    /// Unit vectors to the eye (local viewer only): see [`BlockView::to_eye`].
    to_eye: [[f32; BLOCK]; 3],
    acc: Accumulators,
    scratch: Scratch,
}

impl Workspace {
    fn new() -> Box<Self> {
        Box::new(Workspace {
            block: Block {
                p: [[0.0; BLOCK]; 3],
                n: [[0.0; BLOCK]; 3],
            },
            to_eye: [[0.0; BLOCK]; 3],
            acc: Accumulators {
                primary: [[[0.0; BLOCK]; 3]; 2],
                specular: [[[0.0; BLOCK]; 3]; 2],
            },
            scratch: Scratch {
                l: [[0.0; BLOCK]; 3],
                dist2: [0.0; BLOCK],
                factor: [0.0; BLOCK],
                n_dot_l: [0.0; BLOCK],
                n_dot_h: [[0.0; BLOCK]; 2],
                powered: [[0.0; BLOCK]; 2],
            },
        })
    }
}

/// Intermediate values of one light over one block, passed between the loop's passes.
struct Scratch {
    /// Unit direction to the light (zero where undefined).
    l: [[f32; BLOCK]; 3],
    /// Squared distance to the light.
    dist2: [f32; BLOCK],
    /// Attenuation times spot factor.
    factor: [f32; BLOCK],
    n_dot_l: [f32; BLOCK],
    /// `(n.H)^2` per side, 0 where `n.H <= 0`, or -1 where that side gets no specular.
    n_dot_h: [[f32; BLOCK]; 2],
    /// Spot cosines, then powers of `n_dot_h`.
    powered: [[f32; BLOCK]; 2],
}

/// Running sums of one block: primary and specular RGB per side.
struct Accumulators {
    primary: [[[f32; BLOCK]; 3]; 2],
    specular: [[[f32; BLOCK]; 3]; 2],
}

impl Accumulators {
    /// Starts every sum at the side's constant part (the back side only when used).
    #[inline(always)]
    fn reset(&mut self, sides: &[SideConstants; 2], two_side: bool) {
        for s in 0..(if two_side { 2 } else { 1 }) {
            for c in 0..3 {
                self.primary[s][c].fill(sides[s].base[c]);
                self.specular[s][c].fill(0.0);
            }
        }
    }

    /// Writes the colours of the first `count` vertices, stream by stream (see
    /// [`BatchOutput`]). The layout is a constant of each instance, so that the stores
    /// vectorise.
    #[inline(always)]
    fn write<const SEPARATE: bool, const TWO: bool, const CLAMP: bool>(
        &self,
        out: &mut [[f32; 4]],
        count: usize,
        sides: &[SideConstants; 2],
    ) {
        // `max` then `min` (not `clamp`) so that a NaN from opposite saturated terms
        // becomes 0, as in the reference.
        #[allow(clippy::manual_clamp)]
        let finish = |x: f32| {
            if CLAMP {
                x.max(0.0).min(1.0)
            } else if x.is_nan() {
                0.0
            } else {
                x
            }
        };
        let per_side = if SEPARATE { 2 } else { 1 };
        let side_count = if TWO { 2 } else { 1 };
        let streams = per_side * side_count;
        for side in 0..side_count {
            let p = &self.primary[side];
            let q = &self.specular[side];
            let alpha = finish(sides[side].alpha);
            let first = side * per_side;
            // Element by element into the flat floats: the pattern (stride 4 * streams)
            // that the loop vectoriser turns into wide stores.
            let flat = out[..count * streams].as_flattened_mut();
            let stride = 4 * streams;
            for i in 0..count.min(BLOCK) {
                let at = i * stride + 4 * first;
                if SEPARATE {
                    flat[at] = finish(p[0][i]);
                    flat[at + 1] = finish(p[1][i]);
                    flat[at + 2] = finish(p[2][i]);
                    flat[at + 3] = alpha;
                    flat[at + 4] = finish(q[0][i]);
                    flat[at + 5] = finish(q[1][i]);
                    flat[at + 6] = finish(q[2][i]);
                    flat[at + 7] = 0.0;
                } else {
                    flat[at] = finish(p[0][i] + q[0][i]);
                    flat[at + 1] = finish(p[1][i] + q[1][i]);
                    flat[at + 2] = finish(p[2][i] + q[2][i]);
                    flat[at + 3] = alpha;
                }
            }
        }
    }
}

/// Runs every light over the block, each through its specialised loop.
#[inline(always)]
#[allow(clippy::too_many_lines)]
fn accumulate_all<const LOCAL: bool, const TWO: bool, const FMA: bool>(
    lights: &[PreparedLight],
    sides: &[SideConstants; 2],
    block: &BlockView<'_>,
    acc: &mut Accumulators,
    scratch: &mut Scratch,
) {
    use AttenuationKind as A;
    use LightVariant as V;
    const NO: u8 = 0;
    const FIN: u8 = 1;
    const SAT: u8 = 2;
    for light in lights {
        macro_rules! positional {
            ($att:expr, $spot:expr, $spec:expr) => {
                light_loop::<false, false, $att, $spot, $spec, LOCAL, TWO, FMA>(
                    light, sides, block, acc, scratch,
                )
            };
        }
        match light.variant {
            V::Directional { specular: false } => {
                light_loop::<true, false, NO, false, false, LOCAL, TWO, FMA>(
                    light, sides, block, acc, scratch,
                )
            }
            V::Directional { specular: true } => {
                light_loop::<true, false, NO, false, true, LOCAL, TWO, FMA>(
                    light, sides, block, acc, scratch,
                )
            }
            V::Positional {
                attenuation: A::None,
                spot: false,
                specular: false,
            } => positional!(NO, false, false),
            V::Positional {
                attenuation: A::None,
                spot: false,
                specular: true,
            } => positional!(NO, false, true),
            V::Positional {
                attenuation: A::None,
                spot: true,
                specular: false,
            } => positional!(NO, true, false),
            V::Positional {
                attenuation: A::None,
                spot: true,
                specular: true,
            } => positional!(NO, true, true),
            V::Positional {
                attenuation: A::Finite,
                spot: false,
                specular: false,
            } => positional!(FIN, false, false),
            V::Positional {
                attenuation: A::Finite,
                spot: false,
                specular: true,
            } => positional!(FIN, false, true),
            V::Positional {
                attenuation: A::Finite,
                spot: true,
                specular: false,
            } => positional!(FIN, true, false),
            V::Positional {
                attenuation: A::Finite,
                spot: true,
                specular: true,
            } => positional!(FIN, true, true),
            V::Positional {
                attenuation: A::Saturating,
                spot: false,
                specular: false,
            } => positional!(SAT, false, false),
            V::Positional {
                attenuation: A::Saturating,
                spot: false,
                specular: true,
            } => positional!(SAT, false, true),
            V::Positional {
                attenuation: A::Saturating,
                spot: true,
                specular: false,
            } => positional!(SAT, true, false),
            V::Positional {
                attenuation: A::Saturating,
                spot: true,
                specular: true,
            } => positional!(SAT, true, true),
            V::Dark => {}
            V::General => light_loop::<false, true, SAT, true, true, LOCAL, TWO, FMA>(
                light, sides, block, acc, scratch,
            ),
        }
    }
}

/// `sum + factor * term`, leaving `sum` as it is for a zero term when the factor may be
/// infinite (so `inf * 0` never makes NaN).
#[inline(always)]
fn accumulate<const FMA: bool>(saturating: bool, sum: f32, factor: f32, term: f32) -> f32 {
    if saturating && term == 0.0 {
        sum
    } else {
        madd::<FMA>(factor, term, sum)
    }
}

/// `a . b` of two 3-vectors given by components.
#[inline(always)]
fn dot3<const FMA: bool>(ax: f32, ay: f32, az: f32, bx: f32, by: f32, bz: f32) -> f32 {
    madd::<FMA>(ax, bx, madd::<FMA>(ay, by, az * bz))
}

/// The loop of one light over one block.
///
/// `DIRECTIONAL`: constant direction, no attenuation or cone. `GENERAL`: the light's
/// kind is read at run time (directional or not), everything is evaluated.
/// `ATT`: 0 none, 1 finite, 2 saturating. `SPOT`: cone test and exponent.
/// `SPEC`: specular terms. `LOCAL`: local viewer. `TWO`: two-sided.
#[inline(always)]
#[allow(clippy::too_many_lines)]
fn light_loop<
    const DIRECTIONAL: bool,
    const GENERAL: bool,
    const ATT: u8,
    const SPOT: bool,
    const SPEC: bool,
    const LOCAL: bool,
    const TWO: bool,
    const FMA: bool,
>(
    light: &PreparedLight,
    sides: &[SideConstants; 2],
    block: &BlockView<'_>,
    acc: &mut Accumulators,
    scratch: &mut Scratch,
) {
    let [px, py, pz] = block.p;
    let [nx, ny, nz] = block.n;
    let [ex, ey, ez] = block.to_eye;
    let [lpx, lpy, lpz] = light.position;
    let [a0, a1, a2] = light.attenuation;
    let [sx, sy, sz] = light.neg_axis;
    let [hx0, hy0, hz0] = light.half;
    let cos_cut = light.cos_cutoff;
    let is_dir = light.directional;
    let front = light.sides[0];
    let back = light.sides[1];
    let saturating = ATT == 2;
    let half_defined = hx0 != 0.0 || hy0 != 0.0 || hz0 != 0.0;
    let [front_primary, back_primary] = &mut acc.primary;
    let [front_specular, back_specular] = &mut acc.specular;
    // The work is split into short passes over the block, with the intermediate values
    // in arrays that stay in L1: a short loop body with a short dependency chain lets the
    // processor overlap many iterations, where one long body (two `pow` chains after a
    // normalisation) left it waiting on latency.
    let Scratch {
        l,
        dist2,
        factor,
        n_dot_l,
        n_dot_h,
        powered,
    } = scratch;
    if !DIRECTIONAL {
        // Pass 1: direction to the light, distance, attenuation.
        let [lx, ly, lz] = l;
        for i in 0..BLOCK {
            let dir = GENERAL && is_dir;
            let tx = if dir { lpx } else { lpx - px[i] };
            let ty = if dir { lpy } else { lpy - py[i] };
            let tz = if dir { lpz } else { lpz - pz[i] };
            let d2 = dot3::<FMA>(tx, ty, tz, tx, ty, tz);
            let d = d2.sqrt();
            // Undefined direction (vertex at the light): L = 0 lights nothing.
            let inv = if d2 > 0.0 { 1.0 / d } else { 0.0 };
            lx[i] = tx * inv;
            ly[i] = ty * inv;
            lz[i] = tz * inv;
            dist2[i] = d2;
            factor[i] = if ATT == 0 {
                1.0
            } else {
                let den = madd::<FMA>(a2, d2, madd::<FMA>(a1, d, a0));
                let att = if den > 0.0 { 1.0 / den } else { f32::INFINITY };
                if GENERAL && is_dir { 1.0 } else { att }
            };
        }
    }
    if SPOT && !DIRECTIONAL {
        // Pass 2: the cone. At the apex (d = 0) the vertex counts as inside, factor 1.
        let [lx, ly, lz] = &*l;
        let cosine = &mut powered[0];
        for i in 0..BLOCK {
            cosine[i] = dot3::<FMA>(lx[i], ly[i], lz[i], sx, sy, sz);
        }
        let mut spot = *cosine;
        for v in &mut spot {
            *v = v.max(0.0);
        }
        pow_block::<FMA>(&mut spot, light.spot_power);
        let (narrow, sin2_cut) = (light.narrow_cone, light.sin2_cutoff);
        for i in 0..BLOCK {
            let inside = if narrow {
                // sin^2 of the angle to the axis: |L x axis|^2.
                let cx = l[1][i] * sz - l[2][i] * sy;
                let cy = l[2][i] * sx - l[0][i] * sz;
                let cz = l[0][i] * sy - l[1][i] * sx;
                cosine[i] > 0.0 && dot3::<FMA>(cx, cy, cz, cx, cy, cz) <= sin2_cut
            } else {
                cosine[i] >= cos_cut
            };
            factor[i] *= if dist2[i] == 0.0 {
                1.0
            } else if inside {
                spot[i]
            } else {
                0.0
            };
        }
    }
    let light_dir = |i: usize| {
        if DIRECTIONAL {
            (lpx, lpy, lpz)
        } else {
            (l[0][i], l[1][i], l[2][i])
        }
    };
    let factor_at = |i: usize| if DIRECTIONAL { 1.0 } else { factor[i] };
    // Pass 3: n.L and the ambient and diffuse terms of both sides.
    for i in 0..BLOCK {
        let (lx, ly, lz) = light_dir(i);
        let ndl = dot3::<FMA>(nx[i], ny[i], nz[i], lx, ly, lz);
        n_dot_l[i] = ndl;
        let f = factor_at(i);
        let diffuse = ndl.max(0.0);
        for c in 0..3 {
            let term = madd::<FMA>(diffuse, front.diffuse[c], front.ambient[c]);
            front_primary[c][i] = accumulate::<FMA>(saturating, front_primary[c][i], f, term);
        }
        if TWO {
            let diffuse = (-ndl).max(0.0);
            for c in 0..3 {
                let term = madd::<FMA>(diffuse, back.diffuse[c], back.ambient[c]);
                back_primary[c][i] = accumulate::<FMA>(saturating, back_primary[c][i], f, term);
            }
        }
    }
    if !SPEC {
        return;
    }
    // Pass 4: (n.H)^2 per side (squared so that H needs no square root: the
    // exponent is halved in pass 5), 0 where n.H <= 0, or -1 where that side gets no
    // specular (n.L <= 0, or the halfway vector or the eye direction undefined).
    {
        let [front_nh, back_nh] = &mut *n_dot_h;
        for i in 0..BLOCK {
            let (lx, ly, lz) = light_dir(i);
            let (nh, h2, half_ok) = if DIRECTIONAL && !LOCAL {
                let nh = dot3::<FMA>(nx[i], ny[i], nz[i], hx0, hy0, hz0);
                (nh, 1.0, half_defined)
            } else {
                let (ox, oy, oz) = if LOCAL {
                    (ex[i], ey[i], ez[i])
                } else {
                    (0.0, 0.0, 1.0)
                };
                let hx = lx + ox;
                let hy = ly + oy;
                let hz = lz + oz;
                let h2 = dot3::<FMA>(hx, hy, hz, hx, hy, hz);
                (dot3::<FMA>(nx[i], ny[i], nz[i], hx, hy, hz), h2, h2 > 0.0)
            };
            let cos2 = nh * nh / h2;
            let ndl = n_dot_l[i];
            front_nh[i] = match (ndl > 0.0 && half_ok, nh > 0.0) {
                (false, _) => -1.0,
                (true, true) => cos2,
                (true, false) => 0.0,
            };
            if TWO {
                back_nh[i] = match (-ndl > 0.0 && half_ok, nh < 0.0) {
                    (false, _) => -1.0,
                    (true, true) => cos2,
                    (true, false) => 0.0,
                };
            }
        }
    }
    // Pass 5: (n.H)^shininess = ((n.H)^2)^(shininess / 2) and the specular terms.
    for side in 0..(if TWO { 2 } else { 1 }) {
        let pw = &mut powered[side];
        for i in 0..BLOCK {
            pw[i] = n_dot_h[side][i].max(0.0);
        }
        pow_block::<FMA>(pw, sides[side].half_shininess_power);
        let (products, sums) = if side == 0 {
            (&front, &mut *front_specular)
        } else {
            (&back, &mut *back_specular)
        };
        for i in 0..BLOCK {
            let f = factor_at(i);
            let s = if n_dot_h[side][i] < 0.0 { 0.0 } else { pw[i] };
            for c in 0..3 {
                sums[c][i] = accumulate::<FMA>(saturating, sums[c][i], f, s * products.specular[c]);
            }
        }
    }
}

/// How `x^e` is evaluated over a block for an exponent that is constant per light or
/// material: integers by repeated squaring (no `log2`/`exp2`, and exact up to rounding
/// of the products), anything else with [`pow`].
#[derive(Clone, Copy, Debug, PartialEq)]
enum PowerPlan {
    /// A whole exponent in `[0, 128]`.
    Integer(u32),
    /// Any other exponent.
    General(f32),
}

impl PowerPlan {
    fn new(exponent: f32) -> Self {
        if exponent.fract() == 0.0 && (0.0..=128.0).contains(&exponent) {
            PowerPlan::Integer(exponent as u32)
        } else {
            PowerPlan::General(exponent)
        }
    }
}

/// Raises every value (all `>= 0`) to the planned power in place; `x^0 = 1` for every `x`.
#[inline(always)]
fn pow_block<const FMA: bool>(values: &mut [f32; BLOCK], plan: PowerPlan) {
    match plan {
        PowerPlan::General(e) => {
            for v in values.iter_mut() {
                *v = pow::<FMA>(*v, e);
            }
        }
        PowerPlan::Integer(0) => values.fill(1.0),
        PowerPlan::Integer(mut k) => {
            // Binary exponentiation, one pass over the block per bit of k. Values below
            // 2^-60 flush to 0 so that no product is subnormal (subnormal arithmetic
            // takes a slow microcode path); the error this adds is below 2^-60.
            let flush = |x: f32| if x < TINY { 0.0 } else { x };
            let mut base = *values;
            let mut started = false;
            loop {
                if k & 1 == 1 {
                    if started {
                        for i in 0..BLOCK {
                            values[i] = flush(values[i] * base[i]);
                        }
                    } else {
                        for i in 0..BLOCK {
                            values[i] = flush(base[i]);
                        }
                        started = true;
                    }
                }
                k >>= 1;
                if k == 0 {
                    break;
                }
                for b in base.iter_mut() {
                    *b = flush(*b * *b);
                }
            }
        }
    }
}

/// 2^-60: squares and products of values at least this large are normal f32 numbers.
const TINY: f32 = 8.673_617e-19;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_powers_by_squaring_match_f64() {
        for k in 0..=128u32 {
            let mut values = [0.0f32; BLOCK];
            for (i, v) in values.iter_mut().enumerate() {
                *v = i as f32 / (BLOCK - 1) as f32;
            }
            let inputs = values;
            pow_block::<true>(&mut values, PowerPlan::new(k as f32));
            for (x, got) in inputs.iter().zip(values) {
                let exact = f64::from(*x).powi(k as i32);
                // Squaring doubles the relative error it is given and adds one rounding,
                // so x^k carries about k roundings (the conditioning of x^k itself);
                // values below 2^-60 flush to 0.
                let bound = (k as f64 + 8.0) * f64::from(f32::EPSILON) * exact;
                assert!(
                    (f64::from(got) - exact).abs() <= bound.max(2f64.powi(-60)),
                    "{x}^{k} = {got}, exact {exact}"
                );
            }
        }
    }

    /// A block holding a coordinate too large for f32, or a NaN, is evaluated by the
    /// f64 reference (NaN is caught by the integer maximum too); the other blocks keep
    /// the fast loops and agree with the reference within the batch bound.
    #[test]
    fn unsafe_coordinates_send_their_block_to_the_reference() {
        // A point light, a spot and a directional light over vertices spread in a box,
        // with unit normals.
        let point = Light {
            position: glam::Vec4::new(2.0, 0.5, 0.5, 1.0),
            specular: glam::Vec4::new(0.6, 0.6, 0.6, 1.0),
            linear_attenuation: 0.1,
            ..Light::gl_default(0)
        };
        let spot = Light {
            position: glam::Vec4::new(-1.0, 1.5, 0.5, 1.0),
            spot_direction: Vec3::new(0.4, -0.6, -1.0),
            spot_cutoff: 45.0,
            spot_exponent: 10.0,
            ..point
        };
        let directional = Light {
            position: glam::Vec4::new(0.3, 0.8, 0.5, 0.0),
            ..point
        };
        let lighting = Lighting {
            lights: vec![point, spot, directional],
            materials: crate::Materials::both(Material {
                specular: glam::Vec4::new(0.5, 0.5, 0.5, 1.0),
                shininess: 32.0,
                ..Material::default()
            }),
            ..Lighting::default()
        };
        let evaluator = BatchEvaluator::new(&lighting).expect("legal");
        let vertices: Vec<(Vec3, Vec3)> = (0..3 * BLOCK)
            .map(|i| {
                let t = i as f32 * 0.618_034;
                let p = Vec3::new(t.sin(), (2.0 * t).cos(), -2.0 + (3.0 * t).sin());
                let n = Vec3::new((5.0 * t).cos(), (7.0 * t).sin(), 1.0).normalize();
                (p, n)
            })
            .collect();
        let mut arrays = VertexArrays::from_vertices(&vertices);
        for (at, value) in [(BLOCK + 5, 2e18f32), (2 * BLOCK + 9, f32::NAN)] {
            arrays.positions[1][at] = value;
        }
        let out = evaluator.evaluate(&arrays.batch()).expect("lengths");
        for i in 0..3 * BLOCK {
            let (p, n) = arrays.vertex(i);
            let expected = reference::evaluate_vertex(&lighting, p.as_dvec3(), n.as_dvec3())
                .clamped()
                .front
                .primary
                .as_vec4()
                .to_array();
            let got = out.front(i);
            if i < BLOCK {
                for (g, e) in got.iter().zip(expected) {
                    assert!((g - e).abs() < 1e-5, "vertex {i}: {got:?} vs {expected:?}");
                }
            } else {
                // Bit for bit what the reference gives (NaN sums clamp to 0).
                let reference_only = {
                    let mut c = [0.0; 4];
                    evaluator.reference_block(&arrays.batch(), i, 1, std::slice::from_mut(&mut c));
                    c
                };
                assert_eq!(got, reference_only, "vertex {i}");
                assert!(got.iter().all(|c| c.is_finite()), "vertex {i}: {got:?}");
            }
        }
    }

    #[test]
    fn power_plans() {
        assert_eq!(PowerPlan::new(16.0), PowerPlan::Integer(16));
        assert_eq!(PowerPlan::new(0.0), PowerPlan::Integer(0));
        assert_eq!(PowerPlan::new(12.5), PowerPlan::General(12.5));
        // 0^0 = 1 on the whole-exponent path too.
        let mut zeros = [0.0f32; BLOCK];
        pow_block::<false>(&mut zeros, PowerPlan::Integer(0));
        assert!(zeros.iter().all(|&v| v == 1.0));
    }
}
