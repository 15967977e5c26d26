//! The loops over one block: every light through the loop specialised to its
//! variant, the dot products, the accumulation and the block's powers.

use super::*;

/// Runs every light over the block, each through its specialised loop.
#[inline(always)]
#[allow(clippy::too_many_lines)]
pub(super) fn accumulate_all<const LOCAL: bool, const TWO: bool, const FMA: bool>(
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
pub(super) fn accumulate<const FMA: bool>(
    saturating: bool,
    sum: f32,
    factor: f32,
    term: f32,
) -> f32 {
    if saturating && term == 0.0 {
        sum
    } else {
        madd::<FMA>(factor, term, sum)
    }
}

/// `a . b` of two 3-vectors given by components.
#[inline(always)]
pub(super) fn dot3<const FMA: bool>(ax: f32, ay: f32, az: f32, bx: f32, by: f32, bz: f32) -> f32 {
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
pub(super) fn light_loop<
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
pub(super) enum PowerPlan {
    /// A whole exponent in `[0, 128]`.
    Integer(u32),
    /// Any other exponent.
    General(f32),
}

impl PowerPlan {
    pub(super) fn new(exponent: f32) -> Self {
        if exponent.fract() == 0.0 && (0.0..=128.0).contains(&exponent) {
            PowerPlan::Integer(exponent as u32)
        } else {
            PowerPlan::General(exponent)
        }
    }
}

/// Raises every value (all `>= 0`) to the planned power in place; `x^0 = 1` for every `x`.
#[inline(always)]
pub(super) fn pow_block<const FMA: bool>(values: &mut [f32; BLOCK], plan: PowerPlan) {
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
pub(super) const TINY: f32 = 8.673_617e-19;
