//! The least-squares fits of a material's specular colour and shininess against the
//! reference BRDF: to its radiance, and to its displayed colour.

use glam::Vec3;

use super::*;

use super::brdf::*;

/// The fitted mapping: diffuse as the closed form, shininess and specular scale chosen to
/// minimise the RMS difference to the reference BRDF over the grid (for each shininess
/// the best scale is linear least squares; the shininess by golden-section search over
/// [0, 128]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FittedTerms {
    /// The fitted terms.
    pub terms: PhongTerms,
    /// Their error.
    pub error: BrdfError,
}

/// Fits the specular lobe of a metallic-roughness surface; see [`FittedTerms`].
#[must_use]
pub fn fit_metallic_roughness(base_color: Vec3, metallic: f32, roughness: f32) -> FittedTerms {
    let closed = from_metallic_roughness(base_color, metallic, roughness);
    fit_over(
        &samples(base_color, metallic, roughness),
        closed.diffuse,
        metallic_f0(base_color, metallic),
    )
}

/// Fits shininess and the scale of `f0` for a fixed diffuse colour over `samples`.
pub(super) fn fit_over(samples: &[Sample], diffuse_colour: Vec3, f0: Vec3) -> FittedTerms {
    let fit = SpecularFit::new(samples, diffuse_colour.as_dvec3(), f0.as_dvec3());
    let n = minimise_shininess(|n| fit.at(n).1);
    let specular = (f0.as_dvec3() * fit.at(n).0).as_vec3();
    let terms = PhongTerms {
        diffuse: diffuse_colour,
        specular,
        shininess: n as f32,
        shininess_unclamped: n as f32,
    };
    FittedTerms {
        terms,
        error: error_over(samples, terms.diffuse, terms.specular, terms.shininess),
    }
}

/// Fits shininess and the scale of `f0` to what is displayed: the reference colour
/// clamped to [0, 1], with `k max(f0) <= 1` so that the specular colour stays within
/// [0, 1] (and the diffuse colour clamped there too). At each shininess the best bounded
/// scale is the least-squares one clamped to `[0, 1 / max(f0)]` (the error is a parabola
/// in `k`); the shininess by the same golden-section search as [`fit_over`]. The error
/// reported is [`BrdfError`]'s. That search minimises the unclamped GL colour's distance
/// to the clamped reference, a stand-in for the displayed error; so the result is the
/// best on the displayed error itself of the search's terms and of `alternatives` (the
/// radiance mappings), each with its specular bounded ([`bounded_specular`]).
pub(super) fn fit_displayed(
    samples: &[Sample],
    diffuse_colour: Vec3,
    f0: Vec3,
    alternatives: &[PhongTerms],
) -> FittedTerms {
    let diffuse_colour = diffuse_colour.clamp(Vec3::ZERO, Vec3::ONE);
    let displayed: Vec<Sample> = samples
        .iter()
        .map(|s| Sample {
            reference: s.reference.min(glam::DVec3::ONE),
            ..*s
        })
        .collect();
    let fit = SpecularFit::new(&displayed, diffuse_colour.as_dvec3(), f0.as_dvec3());
    let brightest = f64::from(f0.max_element());
    let k_max = if brightest > 0.0 {
        1.0 / brightest
    } else {
        0.0
    };
    let n = minimise_shininess(|n| fit.bounded_at(n, k_max).1);
    let specular = (f0.as_dvec3() * fit.bounded_at(n, k_max).0)
        .as_vec3()
        .min(Vec3::ONE);
    let searched = PhongTerms {
        diffuse: diffuse_colour,
        specular,
        shininess: n as f32,
        shininess_unclamped: n as f32,
    };
    let measured = |terms: PhongTerms| FittedTerms {
        terms,
        error: error_over(samples, terms.diffuse, terms.specular, terms.shininess),
    };
    alternatives
        .iter()
        .map(|t| {
            measured(PhongTerms {
                diffuse: diffuse_colour,
                shininess_unclamped: t.shininess,
                ..bounded_specular(*t)
            })
        })
        .fold(measured(searched), |best, candidate| {
            if candidate.error.displayed_rms < best.error.displayed_rms {
                candidate
            } else {
                best
            }
        })
}

/// The least-squares fit of the specular scale `k` (`specular = k F0`) for a fixed
/// diffuse colour, at any shininess.
///
/// The best `k` at shininess `n` minimises `sum |r - k b|^2` with the residual
/// `r = R - D n.l` and the basis `b = F0 (n.H)^n`: `k = r.b / b.b`, and the minimum is
/// `r.r - (r.b)^2 / b.b`. With `r.b = (r.F0) (n.H)^n` and `b.b = |F0|^2 (n.H)^2n`, the
/// weights and `r.F0` are summed once per distinct `n.H` of the grid, and
/// `(n.H)^n = exp(n ln n.H)` with the grid's logarithm.
pub(super) struct SpecularFit {
    /// Per distinct `n.H`: `(ln n.H, sum w r.F0, sum w)`.
    pub(super) lobes: Vec<(f64, f64, f64)>,
    /// `sum w r.r`.
    pub(super) rr: f64,
    /// `|F0|^2`.
    pub(super) f0_squared: f64,
}

impl SpecularFit {
    pub(super) fn new(samples: &[Sample], diffuse: glam::DVec3, f0: glam::DVec3) -> Self {
        let mut lobes: Vec<(f64, f64, f64)> = grid()
            .ln_n_dot_h
            .iter()
            .map(|&ln_nh| (ln_nh, 0.0, 0.0))
            .collect();
        let mut rr = 0.0;
        for s in samples {
            let r = s.reference - diffuse * s.n_dot_l;
            rr += s.weight * r.dot(r);
            let group = &mut lobes[s.lobe];
            group.1 += s.weight * r.dot(f0);
            group.2 += s.weight;
        }
        Self {
            lobes,
            rr,
            f0_squared: f0.dot(f0),
        }
    }

    /// `r.b` and `b.b` at shininess `n`.
    fn products(&self, n: f64) -> (f64, f64) {
        let (mut rb, mut ww) = (0.0, 0.0);
        for &(ln_nh, rf, w) in &self.lobes {
            let lobe = if n == 0.0 { 1.0 } else { (n * ln_nh).exp() };
            rb += rf * lobe;
            ww += w * lobe * lobe;
        }
        (rb, self.f0_squared * ww)
    }

    /// The best scale at shininess `n` and the weighted squared error it leaves.
    pub(super) fn at(&self, n: f64) -> (f64, f64) {
        let (rb, bb) = self.products(n);
        if bb > 0.0 && rb > 0.0 {
            (rb / bb, self.rr - rb * rb / bb)
        } else {
            (0.0, self.rr)
        }
    }

    /// The best scale within `[0, k_max]` at shininess `n`, and the weighted squared
    /// error `r.r - 2 k r.b + k^2 b.b` it leaves.
    pub(super) fn bounded_at(&self, n: f64, k_max: f64) -> (f64, f64) {
        let (rb, bb) = self.products(n);
        let k = if bb > 0.0 && rb > 0.0 {
            (rb / bb).min(k_max)
        } else {
            0.0
        };
        (k, self.rr - 2.0 * k * rb + k * k * bb)
    }
}

/// Golden-section steps of [`minimise_shininess`]: they narrow [0, 128] to
/// [`shininess_tolerance`].
pub(super) const GOLDEN_STEPS: i32 = 24;

/// The width of the interval [`minimise_shininess`] ends with: 128 times the golden ratio's
/// inverse to the power [`GOLDEN_STEPS`], about 0.0012.
pub(super) fn shininess_tolerance() -> f64 {
    f64::from(MAX_SHININESS) * golden_ratio_inverse().powi(GOLDEN_STEPS)
}

/// `(sqrt 5 - 1) / 2`, the factor each golden-section step narrows the interval by.
pub(super) fn golden_ratio_inverse() -> f64 {
    (5f64.sqrt() - 1.0) / 2.0
}

/// The shininess in [0, 128] at which `error` (unimodal) is least, to within
/// [`shininess_tolerance`]: the middle of the last interval.
///
/// A minimum at an end of the range (rough surfaces fit best with no highlight at all,
/// shininess 128; many metals at 0) is found by two evaluations there: where the error at
/// the end is no greater than one tolerance inside it, a unimodal error has its minimum
/// within that tolerance of the end. Elsewhere golden-section search, one new evaluation
/// per step (30 evaluations in all, the four at the ends included). Ties go to the upper
/// end, as the search's own steps send them.
pub(super) fn minimise_shininess(error: impl Fn(f64) -> f64) -> f64 {
    let phi = golden_ratio_inverse();
    let width = shininess_tolerance();
    let (mut lo, mut hi) = (0.0f64, f64::from(MAX_SHININESS));
    if error(hi) <= error(hi - width) {
        return hi - width / 2.0;
    }
    if error(lo) < error(lo + width) {
        return lo + width / 2.0;
    }
    let mut a = hi - phi * (hi - lo);
    let mut b = lo + phi * (hi - lo);
    let (mut fa, mut fb) = (error(a), error(b));
    for _ in 0..GOLDEN_STEPS {
        if fa < fb {
            hi = b;
            b = a;
            fb = fa;
            a = hi - phi * (hi - lo);
            fa = error(a);
        } else {
            lo = a;
            a = b;
            fa = fb;
            b = lo + phi * (hi - lo);
            fb = error(b);
        }
    }
    (lo + hi) / 2.0
}
