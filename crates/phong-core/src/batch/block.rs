//! One block of vertices: where its arrays come from (in place or copied and padded),
//! its normals made unit, the vector to the eye, and the per-block accumulators.

use super::*;

/// Storage for the blocks that cannot be read in place: a short last block (padded with
/// zeros, and a zero normal lights nothing) and normals to be normalised.
pub(super) struct Block {
    pub(super) p: [[f32; BLOCK]; 3],
    pub(super) n: [[f32; BLOCK]; 3],
}

/// x, y and z of one block's positions or normals, borrowed.
pub(super) type BlockAxes<'a> = [&'a [f32; BLOCK]; 3];

/// The arrays of one block as the loops read them: borrowed from the caller's vertices
/// where a whole block is there as given, else from [`Block`]'s copies.
pub(super) struct BlockView<'a> {
    pub(super) p: BlockAxes<'a>,
    pub(super) n: BlockAxes<'a>,
    /// Unit vector to the eye (local viewer only); NaN where undefined (vertex at the eye),
    /// which makes every specular test below fail.
    pub(super) to_eye: &'a [[f32; BLOCK]; 3],
}

/// `BLOCK` elements of `axis` from `start`, in place, when there are that many.
#[inline(always)]
pub(super) fn whole_block(axis: &[f32], start: usize) -> Option<&[f32; BLOCK]> {
    axis.get(start..start + BLOCK)?.try_into().ok()
}

impl Block {
    /// The positions and normals of vertices `start..start + count`: read in place where a
    /// whole block of them is there and needs no normalising (no copy: the first pass
    /// reading them is their first touch), otherwise copied in, normalised and
    /// zero-padded. `None` only where the arrays are shorter than `start + count`.
    #[inline(always)]
    pub(super) fn positions_and_normals<'a>(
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
pub(super) fn copy_padded(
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
pub(super) fn normalize_all(n: &mut [[f32; BLOCK]; 3]) {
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
pub(super) fn coordinates_are_safe(p: BlockAxes<'_>, n: BlockAxes<'_>) -> bool {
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
pub(super) fn compute_to_eye(p: BlockAxes<'_>, to_eye: &mut [[f32; BLOCK]; 3]) {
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
pub(super) struct Workspace {
    pub(super) block: Block,
    /// Unit vectors to the eye (local viewer only): see [`BlockView::to_eye`].
    pub(super) to_eye: [[f32; BLOCK]; 3],
    pub(super) acc: Accumulators,
    pub(super) scratch: Scratch,
}

impl Workspace {
    pub(super) fn new() -> Box<Self> {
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
pub(super) struct Scratch {
    /// Unit direction to the light (zero where undefined).
    pub(super) l: [[f32; BLOCK]; 3],
    /// Squared distance to the light.
    pub(super) dist2: [f32; BLOCK],
    /// Attenuation times spot factor.
    pub(super) factor: [f32; BLOCK],
    pub(super) n_dot_l: [f32; BLOCK],
    /// `(n.H)^2` per side, 0 where `n.H <= 0`, or -1 where that side gets no specular.
    pub(super) n_dot_h: [[f32; BLOCK]; 2],
    /// Spot cosines, then powers of `n_dot_h`.
    pub(super) powered: [[f32; BLOCK]; 2],
}

/// Running sums of one block: primary and specular RGB per side.
pub(super) struct Accumulators {
    pub(super) primary: [[[f32; BLOCK]; 3]; 2],
    pub(super) specular: [[[f32; BLOCK]; 3]; 2],
}

impl Accumulators {
    /// Starts every sum at the side's constant part (the back side only when used).
    #[inline(always)]
    pub(super) fn reset(&mut self, sides: &[SideConstants; 2], two_side: bool) {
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
    pub(super) fn write<const SEPARATE: bool, const TWO: bool, const CLAMP: bool>(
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
