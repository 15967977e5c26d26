//! glTF PBR materials to Phong/GL parameters: the one function the importer (per
//! material) and the renderer (per texel of a metallic-roughness texture) both use.
//!
//! | GL parameter | from metallic-roughness | reasoning |
//! |---|---|---|
//! | diffuse | `baseColor (1 - metallic)` | glTF Appendix B: metals have no diffuse lobe |
//! | ambient | the diffuse colour | ambient light is reflected diffusely; metals reflect their environment specularly, which GL's model does not represent, so they get none |
//! | specular | `F0 (n + 2) / 8`, `F0 = mix(0.04, baseColor, metallic)` | the peak of glTF's GGX lobe at normal incidence, `pi F0 D(1) V = F0 / (4 alpha^2)`, equals the normalised Blinn-Phong peak `(n + 2) / 8` at the shininess below |
//! | shininess | `n = 2 / alpha^2 - 2`, `alpha = roughness^2`, clamped to [0, 128] | Blinn-Phong with this exponent has the same peak value and curvature as Beckmann, the usual stand-in for GGX (Walter et al. 2007); the clamp is reported |
//! | emission | `emissiveFactor * emissive_strength` | linear radiance, added unlit |
//! | alpha | `baseColor.a` | in the diffuse alpha, as GL takes it |
//!
//! Specular-glossiness uses its diffuse and specular factors directly with
//! `roughness = 1 - glossiness`. Unlit materials put the base colour into the emission
//! and switch lighting off. The error of these closed forms against the glTF reference
//! BRDF is measured here too (`MappingErrors`), and `docs/MAPPING.md` compares them.

use glam::{Vec3, Vec4};
use phong_core::Material;

/// OpenGL's largest legal shininess.
pub const MAX_SHININESS: f32 = 128.0;

/// Dielectric reflectance at normal incidence in glTF's metallic-roughness model.
pub const DIELECTRIC_F0: f32 = 0.04;

/// The Phong terms of a PBR surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhongTerms {
    /// Diffuse (and ambient) reflectance, RGB.
    pub diffuse: Vec3,
    /// Specular reflectance, RGB.
    pub specular: Vec3,
    /// Shininess clamped to [0, 128].
    pub shininess: f32,
    /// Shininess before clamping.
    pub shininess_unclamped: f32,
}

/// Blinn-Phong exponent of a perceptual roughness: `2 / alpha^2 - 2`, `alpha = r^2`.
/// Roughness is clamped to [0.01, 1] first (r = 0 would be a mirror: infinite exponent).
#[must_use]
pub fn shininess_from_roughness(roughness: f32) -> f32 {
    let r = roughness.clamp(0.01, 1.0);
    let alpha2 = (r * r) * (r * r);
    (2.0 / alpha2 - 2.0).max(0.0)
}

/// The terms for a specular reflectance `f0` and diffuse albedo at a roughness.
#[must_use]
pub fn phong_terms(diffuse: Vec3, f0: Vec3, roughness: f32) -> PhongTerms {
    let n = shininess_from_roughness(roughness);
    let shininess = n.min(MAX_SHININESS);
    PhongTerms {
        diffuse,
        specular: f0 * ((shininess + 2.0) / 8.0),
        shininess,
        shininess_unclamped: n,
    }
}

/// `F0 = mix(0.04, baseColor, metallic)`.
fn metallic_f0(base_color: Vec3, metallic: f32) -> Vec3 {
    Vec3::splat(DIELECTRIC_F0).lerp(base_color, metallic.clamp(0.0, 1.0))
}

/// Metallic-roughness to Phong: see the module table.
#[must_use]
pub fn from_metallic_roughness(base_color: Vec3, metallic: f32, roughness: f32) -> PhongTerms {
    let f0 = metallic_f0(base_color, metallic);
    phong_terms(base_color * (1.0 - metallic.clamp(0.0, 1.0)), f0, roughness)
}

/// The GL material of Phong terms with an emission and an alpha.
#[must_use]
pub fn gl_material(terms: &PhongTerms, emission: Vec3, alpha: f32) -> Material {
    Material {
        emission: emission.extend(1.0),
        ambient: terms.diffuse.extend(1.0),
        diffuse: terms.diffuse.extend(alpha),
        specular: terms.specular.extend(1.0),
        shininess: terms.shininess,
    }
}

/// The GL material of an unlit surface: its colour as emission, nothing reflected.
#[must_use]
pub fn unlit_material(base_color: Vec4) -> Material {
    Material {
        emission: base_color.truncate().extend(1.0),
        ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
        diffuse: Vec3::ZERO.extend(base_color.w),
        specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
        shininess: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dielectric_keeps_its_colour_as_diffuse_and_a_grey_specular() {
        let t = from_metallic_roughness(Vec3::new(0.8, 0.4, 0.2), 0.0, 0.5);
        assert_eq!(t.diffuse, Vec3::new(0.8, 0.4, 0.2));
        // alpha = 0.25, n = 2 / 0.0625 - 2 = 30, specular = 0.04 * 32 / 8.
        assert_eq!(t.shininess, 30.0);
        assert!((t.specular - Vec3::splat(0.16)).abs().max_element() < 1e-6);
        // Smoother: alpha = 0.04, n = 1248 -> clamped to 128 and reported.
        let t = from_metallic_roughness(Vec3::ONE, 0.0, 0.2);
        assert!((t.shininess_unclamped - 1248.0).abs() < 0.1);
        assert_eq!(t.shininess, 128.0);
        assert!(
            (t.specular - Vec3::splat(0.04 * 130.0 / 8.0))
                .abs()
                .max_element()
                < 1e-6
        );
    }

    #[test]
    fn metal_has_no_diffuse_and_a_coloured_specular() {
        let t = from_metallic_roughness(Vec3::new(1.0, 0.8, 0.3), 1.0, 1.0);
        assert_eq!(t.diffuse, Vec3::ZERO);
        assert_eq!(t.shininess, 0.0);
        assert!(
            (t.specular - Vec3::new(1.0, 0.8, 0.3) * 0.25)
                .abs()
                .max_element()
                < 1e-6
        );
    }

    #[test]
    fn shininess_falls_with_roughness_and_stays_legal() {
        let mut last = f32::INFINITY;
        for i in 0..=100 {
            let n = shininess_from_roughness(i as f32 / 100.0);
            assert!(n <= last && n >= 0.0);
            last = n;
        }
        assert_eq!(shininess_from_roughness(1.0), 0.0);
        assert!(shininess_from_roughness(0.0).is_finite());
    }

    #[test]
    fn unlit_is_pure_emission() {
        let m = unlit_material(Vec4::new(0.1, 0.2, 0.3, 0.5));
        assert_eq!(m.emission, Vec4::new(0.1, 0.2, 0.3, 1.0));
        assert_eq!(m.diffuse, Vec4::new(0.0, 0.0, 0.0, 0.5));
        m.validate().expect("legal");
    }
}

/// Error statistics of a mapping against the glTF reference BRDF, linear RGB.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BrdfError {
    /// Root mean square difference over the direction grid and the three channels.
    pub rms: f64,
    /// Largest difference.
    pub max: f64,
}

/// glTF's specular microfacet lobe `V D` (Appendix B): GGX distribution with
/// height-correlated Smith visibility, `alpha = roughness^2` (at least 1e-4), for
/// `n.l, n.v > 0`.
fn ggx_lobe(roughness: f64, n_dot_l: f64, n_dot_v: f64, n_dot_h: f64) -> f64 {
    let alpha = (roughness * roughness).max(1e-4);
    let a2 = alpha * alpha;
    let visibility = 1.0
        / ((n_dot_l + (a2 + (1.0 - a2) * n_dot_l * n_dot_l).sqrt())
            * (n_dot_v + (a2 + (1.0 - a2) * n_dot_v * n_dot_v).sqrt()));
    let d = if n_dot_h > 0.0 {
        a2 / (std::f64::consts::PI * (n_dot_h * n_dot_h * (a2 - 1.0) + 1.0).powi(2))
    } else {
        0.0
    };
    visibility * d
}

/// The glTF 2.0 reference BRDF (specification, Appendix B: GGX with height-correlated
/// Smith visibility and Lambert, dielectric Fresnel mix with IOR 1.5, conductor Fresnel
/// for metals, mixed by metallic) times `pi * n.l`: the colour GL's convention gives a
/// surface under a unit light (a white Lambertian surface facing the light is 1).
#[must_use]
pub fn reference_brdf_colour(
    base_color: glam::DVec3,
    metallic: f64,
    roughness: f64,
    n_dot_l: f64,
    n_dot_v: f64,
    n_dot_h: f64,
    v_dot_h: f64,
) -> glam::DVec3 {
    use std::f64::consts::PI;
    if n_dot_l <= 0.0 || n_dot_v <= 0.0 {
        return glam::DVec3::ZERO;
    }
    let specular = ggx_lobe(roughness, n_dot_l, n_dot_v, n_dot_h);
    let schlick = (1.0 - v_dot_h.abs()).powi(5);
    let f0 = f64::from(DIELECTRIC_F0);
    let fr = f0 + (1.0 - f0) * schlick;
    let dielectric = base_color / PI * (1.0 - fr) + glam::DVec3::splat(specular * fr);
    let metal = specular * (base_color + (glam::DVec3::ONE - base_color) * schlick);
    (dielectric * (1.0 - metallic) + metal * metallic) * PI * n_dot_l
}

/// The GL colour of a material's diffuse and specular terms under a unit white light
/// (no ambient, emission or clamping).
#[must_use]
pub fn gl_colour(
    diffuse: glam::DVec3,
    specular: glam::DVec3,
    shininess: f64,
    n_dot_l: f64,
    n_dot_h: f64,
) -> glam::DVec3 {
    gl_colour_of_lobe(
        diffuse,
        specular,
        n_dot_l,
        specular_lobe(shininess, n_dot_h),
    )
}

/// GL's specular factor `(n.h)^shininess`, with `0^0 = 1`.
fn specular_lobe(shininess: f64, n_dot_h: f64) -> f64 {
    if shininess == 0.0 {
        1.0
    } else {
        n_dot_h.max(0.0).powf(shininess)
    }
}

/// [`gl_colour`] with its specular factor `lobe` already evaluated.
fn gl_colour_of_lobe(
    diffuse: glam::DVec3,
    specular: glam::DVec3,
    n_dot_l: f64,
    lobe: f64,
) -> glam::DVec3 {
    if n_dot_l <= 0.0 {
        return glam::DVec3::ZERO;
    }
    diffuse * n_dot_l + specular * lobe
}

/// Unit directions on the upper hemisphere (normal +z) the mapping is measured over:
/// polar angles 0, 15, 30, 45 and 60 degrees, 8 azimuths each (33 directions; every
/// light-view pair, 1089 in all). Grazing directions are left out: there the reference's
/// Fresnel and visibility terms rise steeply, no Phong lobe follows them, and a fit that
/// includes them trades the whole highlight for a few grazing samples.
fn hemisphere_grid() -> Vec<glam::DVec3> {
    (0..5)
        .flat_map(|i| {
            let theta = (i as f64 * 15.0).to_radians();
            let steps = if i == 0 { 1 } else { 8 };
            (0..steps).map(move |j| {
                let phi = j as f64 * std::f64::consts::TAU / 8.0;
                glam::DVec3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                )
            })
        })
        .collect()
}

/// The geometry of one light-view pair of the grid: every dot product the reference
/// BRDFs and the GL terms depend on, and how many pairs of the grid share it.
#[derive(Clone, Copy, Debug)]
struct GridPair {
    n_dot_l: f64,
    n_dot_v: f64,
    n_dot_h: f64,
    v_dot_h: f64,
    weight: f64,
    /// The index of `n_dot_h` in [`Grid::n_dot_h`].
    lobe: usize,
}

/// The merged grid: its pairs, and the distinct `n.h` of the pairs (49 of 89, bit for
/// bit), on which GL's specular factor is evaluated once each.
struct Grid {
    pairs: Vec<GridPair>,
    /// Each distinct `n.h`, in the order of the pairs' first use.
    n_dot_h: Vec<f64>,
    /// The natural logarithm of each (`ln 0 = -inf`, giving a lobe of 0 for `n > 0`).
    ln_n_dot_h: Vec<f64>,
}

/// The light-view pairs of [`hemisphere_grid`] with equal geometry merged.
///
/// Rotating both directions by 45 degrees about the normal, or mirroring both in a plane
/// through it, maps the grid onto itself and keeps every dot product, so the 1089 pairs
/// fall into 89 distinct geometries (counted by a test). Each is evaluated
/// once and weighted by its count: the weighted sums are the sums over all 1089 pairs
/// for a twelfth of the work.
fn grid() -> &'static Grid {
    static GRID: std::sync::OnceLock<Grid> = std::sync::OnceLock::new();
    GRID.get_or_init(|| {
        let grid = hemisphere_grid();
        let mut merged = std::collections::BTreeMap::<[i64; 4], GridPair>::new();
        for &l in &grid {
            for &v in &grid {
                let h = (l + v).normalize();
                let pair = GridPair {
                    n_dot_l: l.z,
                    n_dot_v: v.z,
                    n_dot_h: h.z,
                    v_dot_h: v.dot(h),
                    weight: 1.0,
                    lobe: 0,
                };
                // Symmetric pairs agree to rounding; 1e-9 buckets merge them.
                let key = [pair.n_dot_l, pair.n_dot_v, pair.n_dot_h, pair.v_dot_h]
                    .map(|x| (x * 1e9).round() as i64);
                merged
                    .entry(key)
                    .and_modify(|p| p.weight += 1.0)
                    .or_insert(pair);
            }
        }
        let mut pairs: Vec<GridPair> = merged.into_values().collect();
        let mut n_dot_h: Vec<f64> = Vec::new();
        for pair in &mut pairs {
            let bits = pair.n_dot_h.to_bits();
            pair.lobe = match n_dot_h.iter().position(|x| x.to_bits() == bits) {
                Some(i) => i,
                None => {
                    n_dot_h.push(pair.n_dot_h);
                    n_dot_h.len() - 1
                }
            };
        }
        let ln_n_dot_h = n_dot_h.iter().map(|x| x.max(0.0).ln()).collect();
        Grid {
            pairs,
            n_dot_h,
            ln_n_dot_h,
        }
    })
}

/// The merged light-view pairs of the grid.
fn grid_pairs() -> &'static [GridPair] {
    &grid().pairs
}

/// GL's specular factor at shininess `n` for each distinct `n.h` of the grid.
fn grid_lobes(n: f64) -> Vec<f64> {
    grid()
        .n_dot_h
        .iter()
        .map(|&n_dot_h| specular_lobe(n, n_dot_h))
        .collect()
}

/// Per distinct light-view geometry of the grid: the reference colour, the geometry GL
/// needs and the number of grid pairs it stands for.
struct Sample {
    reference: glam::DVec3,
    n_dot_l: f64,
    weight: f64,
    /// The index of its `n.h` in [`Grid::n_dot_h`].
    lobe: usize,
}

fn samples(base_color: Vec3, metallic: f32, roughness: f32) -> Vec<Sample> {
    let base = base_color.as_dvec3();
    samples_of(|n_dot_l, n_dot_v, n_dot_h, v_dot_h| {
        reference_brdf_colour(
            base,
            f64::from(metallic),
            f64::from(roughness),
            n_dot_l,
            n_dot_v,
            n_dot_h,
            v_dot_h,
        )
    })
}

/// The grid's samples of a reference colour `f(n.l, n.v, n.h, v.h)`.
fn samples_of(reference: impl Fn(f64, f64, f64, f64) -> glam::DVec3) -> Vec<Sample> {
    grid_pairs()
        .iter()
        .map(|p| Sample {
            reference: reference(p.n_dot_l, p.n_dot_v, p.n_dot_h, p.v_dot_h),
            n_dot_l: p.n_dot_l,
            weight: p.weight,
            lobe: p.lobe,
        })
        .collect()
}

/// KHR_materials_pbrSpecularGlossiness's BRDF times `pi n.l`: Lambert with
/// `c_diff = diffuse (1 - max(specular))` weighted by `1 - F`, plus GGX with
/// `F0 = specular`, `alpha = (1 - glossiness)^2`.
#[must_use]
pub fn reference_specular_glossiness_colour(
    diffuse: glam::DVec3,
    specular: glam::DVec3,
    glossiness: f64,
    n_dot_l: f64,
    n_dot_v: f64,
    n_dot_h: f64,
    v_dot_h: f64,
) -> glam::DVec3 {
    use std::f64::consts::PI;
    if n_dot_l <= 0.0 || n_dot_v <= 0.0 {
        return glam::DVec3::ZERO;
    }
    let lobe = ggx_lobe(1.0 - glossiness, n_dot_l, n_dot_v, n_dot_h);
    let fresnel = specular + (glam::DVec3::ONE - specular) * (1.0 - v_dot_h.abs()).powi(5);
    let c_diff = diffuse * (1.0 - specular.max_element());
    ((glam::DVec3::ONE - fresnel) * c_diff / PI + fresnel * lobe) * PI * n_dot_l
}

/// Specular-glossiness to Phong: the extension's own diffuse colour
/// `c_diff = diffuse (1 - max(specular))`, `F0 = specular`, and shininess and the
/// `(n + 2) / 8` scale from `roughness = 1 - glossiness`.
#[must_use]
pub fn from_specular_glossiness(diffuse: Vec3, specular: Vec3, glossiness: f32) -> PhongTerms {
    phong_terms(
        diffuse * (1.0 - specular.max_element().clamp(0.0, 1.0)),
        specular,
        1.0 - glossiness,
    )
}

/// The errors of a specular-glossiness material's direct mapping (used, as the extension
/// gives the colours directly), of the fit and of assimp's mapping.
#[must_use]
pub fn specular_glossiness_errors(diffuse: Vec3, specular: Vec3, glossiness: f32) -> MappingErrors {
    let (d, s) = (diffuse.as_dvec3(), specular.as_dvec3());
    let samples = samples_of(|nl, nv, nh, vh| {
        reference_specular_glossiness_colour(d, s, f64::from(glossiness), nl, nv, nh, vh)
    });
    let direct = from_specular_glossiness(diffuse, specular, glossiness);
    let fit = fit_over(&samples, direct.diffuse, specular);
    let assimp = assimp_terms(diffuse, 1.0 - glossiness);
    MappingErrors {
        used: MappingChoice::ClosedForm,
        closed_form: error_over(&samples, direct.diffuse, direct.specular, direct.shininess),
        fitted: fit.error,
        assimp: error_over(&samples, assimp.diffuse, assimp.specular, assimp.shininess),
    }
}

fn error_over(samples: &[Sample], diffuse: Vec3, specular: Vec3, shininess: f32) -> BrdfError {
    let (mut sum, mut max, mut count) = (0.0, 0.0f64, 0.0);
    let lobes = grid_lobes(f64::from(shininess));
    for s in samples {
        count += s.weight;
        let gl = gl_colour_of_lobe(
            diffuse.as_dvec3(),
            specular.as_dvec3(),
            s.n_dot_l,
            lobes[s.lobe],
        );
        for d in (gl - s.reference).abs().to_array() {
            sum += s.weight * d * d;
            max = max.max(d);
        }
    }
    BrdfError {
        rms: (sum / (3.0 * count)).sqrt(),
        max,
    }
}

/// Compares GL terms with the reference BRDF of a metallic-roughness surface over every
/// light-view pair of a hemisphere grid (see `hemisphere_grid`: polar 0-60 degrees).
#[must_use]
pub fn brdf_error(
    base_color: Vec3,
    metallic: f32,
    roughness: f32,
    diffuse: Vec3,
    specular: Vec3,
    shininess: f32,
) -> BrdfError {
    error_over(
        &samples(base_color, metallic, roughness),
        diffuse,
        specular,
        shininess,
    )
}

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
fn fit_over(samples: &[Sample], diffuse_colour: Vec3, f0: Vec3) -> FittedTerms {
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

/// The least-squares fit of the specular scale `k` (`specular = k F0`) for a fixed
/// diffuse colour, at any shininess.
///
/// The best `k` at shininess `n` minimises `sum |r - k b|^2` with the residual
/// `r = R - D n.l` and the basis `b = F0 (n.H)^n`: `k = r.b / b.b`, and the minimum is
/// `r.r - (r.b)^2 / b.b`. With `r.b = (r.F0) (n.H)^n` and `b.b = |F0|^2 (n.H)^2n`, the
/// weights and `r.F0` are summed once per distinct `n.H` of the grid, and
/// `(n.H)^n = exp(n ln n.H)` with the grid's logarithm.
struct SpecularFit {
    /// Per distinct `n.H`: `(ln n.H, sum w r.F0, sum w)`.
    lobes: Vec<(f64, f64, f64)>,
    /// `sum w r.r`.
    rr: f64,
    /// `|F0|^2`.
    f0_squared: f64,
}

impl SpecularFit {
    fn new(samples: &[Sample], diffuse: glam::DVec3, f0: glam::DVec3) -> Self {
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

    /// The best scale at shininess `n` and the weighted squared error it leaves.
    fn at(&self, n: f64) -> (f64, f64) {
        let (mut rb, mut ww) = (0.0, 0.0);
        for &(ln_nh, rf, w) in &self.lobes {
            let lobe = if n == 0.0 { 1.0 } else { (n * ln_nh).exp() };
            rb += rf * lobe;
            ww += w * lobe * lobe;
        }
        let bb = self.f0_squared * ww;
        if bb > 0.0 && rb > 0.0 {
            (rb / bb, self.rr - rb * rb / bb)
        } else {
            (0.0, self.rr)
        }
    }
}

/// Golden-section steps of [`minimise_shininess`]: they narrow [0, 128] to
/// [`shininess_tolerance`].
const GOLDEN_STEPS: i32 = 24;

/// The width of the interval [`minimise_shininess`] ends with: 128 times the golden ratio's
/// inverse to the power [`GOLDEN_STEPS`], about 0.0012.
fn shininess_tolerance() -> f64 {
    f64::from(MAX_SHININESS) * golden_ratio_inverse().powi(GOLDEN_STEPS)
}

/// `(sqrt 5 - 1) / 2`, the factor each golden-section step narrows the interval by.
fn golden_ratio_inverse() -> f64 {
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
fn minimise_shininess(error: impl Fn(f64) -> f64) -> f64 {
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

/// Which mapping a material uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MappingChoice {
    /// [`from_metallic_roughness`].
    ClosedForm,
    /// [`fit_metallic_roughness`], where it beats the closed form.
    Fitted,
}

/// The errors of the candidate mappings of one material against the reference BRDF.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MappingErrors {
    /// The mapping in use.
    pub used: MappingChoice,
    /// Closed form.
    pub closed_form: BrdfError,
    /// Least-squares fit.
    pub fitted: BrdfError,
    /// assimp's `Kd = base colour, Ns = 1000 (1 - r)^2`, for comparison.
    pub assimp: BrdfError,
}

/// The terms a metallic-roughness material uses (the fit where it beats the closed
/// form by RMS) and the errors of all three mappings.
#[must_use]
pub fn choose_metallic_roughness(
    base_color: Vec3,
    metallic: f32,
    roughness: f32,
) -> (PhongTerms, MappingErrors) {
    let samples = samples(base_color, metallic, roughness);
    let closed = from_metallic_roughness(base_color, metallic, roughness);
    let closed_error = error_over(&samples, closed.diffuse, closed.specular, closed.shininess);
    let fit = fit_over(&samples, closed.diffuse, metallic_f0(base_color, metallic));
    let assimp = assimp_terms(base_color, roughness);
    let assimp_error = error_over(&samples, assimp.diffuse, assimp.specular, assimp.shininess);
    let (terms, used) = if fit.error.rms < closed_error.rms {
        (fit.terms, MappingChoice::Fitted)
    } else {
        (closed, MappingChoice::ClosedForm)
    };
    (
        terms,
        MappingErrors {
            used,
            closed_form: closed_error,
            fitted: fit.error,
            assimp: assimp_error,
        },
    )
}

/// assimp's mapping, for comparison: diffuse = base colour, no specular colour,
/// `Ns = 1000 (1 - roughness)^2` (clamped to GL's 128).
#[must_use]
pub fn assimp_terms(base_color: Vec3, roughness: f32) -> PhongTerms {
    let n = 1000.0 * (1.0 - roughness.clamp(0.0, 1.0)).powi(2);
    PhongTerms {
        diffuse: base_color,
        specular: Vec3::ZERO,
        shininess: n.min(MAX_SHININESS),
        shininess_unclamped: n,
    }
}

#[cfg(test)]
mod brdf_tests {
    use super::*;

    /// The merged grid stands for every one of the 1089 pairs, and the weighted error
    /// equals the error summed over all of them pair by pair.
    #[test]
    fn merged_grid_pairs_weigh_as_the_whole_grid() {
        let pairs = grid_pairs();
        assert_eq!(pairs.iter().map(|p| p.weight).sum::<f64>(), 1089.0);
        assert_eq!(pairs.len(), 89);
        let (base, metallic, roughness) = (Vec3::new(0.9, 0.5, 0.2), 0.3, 0.4);
        let terms = from_metallic_roughness(base, metallic, roughness);
        let merged = brdf_error(
            base,
            metallic,
            roughness,
            terms.diffuse,
            terms.specular,
            terms.shininess,
        );
        let grid = hemisphere_grid();
        let (mut sum, mut max) = (0.0, 0.0f64);
        for &l in &grid {
            for &v in &grid {
                let h = (l + v).normalize();
                let reference = reference_brdf_colour(
                    base.as_dvec3(),
                    f64::from(metallic),
                    f64::from(roughness),
                    l.z,
                    v.z,
                    h.z,
                    v.dot(h),
                );
                let gl = gl_colour(
                    terms.diffuse.as_dvec3(),
                    terms.specular.as_dvec3(),
                    f64::from(terms.shininess),
                    l.z,
                    h.z,
                );
                for d in (gl - reference).abs().to_array() {
                    sum += d * d;
                    max = max.max(d);
                }
            }
        }
        let rms = (sum / (3.0 * 1089.0)).sqrt();
        assert!(
            (merged.rms - rms).abs() <= 1e-12 * rms,
            "{} vs {rms}",
            merged.rms
        );
        assert!(
            (merged.max - max).abs() <= 1e-12 * max,
            "{} vs {max}",
            merged.max
        );
    }

    /// The shininess search finds a minimum inside the range to its tolerance, and one at
    /// either end (or a flat error, which goes to the upper end as the golden steps send
    /// ties) with the end's two evaluations.
    #[test]
    fn the_shininess_search_finds_minima_inside_and_at_the_ends() {
        let tolerance = shininess_tolerance();
        assert!(tolerance > 1e-3 && tolerance < 2e-3, "{tolerance}");
        let search = |error: &dyn Fn(f64) -> f64| {
            let calls = std::cell::Cell::new(0);
            let n = minimise_shininess(|n| {
                calls.set(calls.get() + 1);
                error(n)
            });
            (n, calls.get())
        };
        for inside in [0.2, 2.9, 61.1, 92.7, 127.5] {
            let (n, calls) = search(&|n| (n - inside).powi(2));
            assert!((n - inside).abs() <= tolerance, "{n} for {inside}");
            assert_eq!(calls, 30, "for {inside}");
        }
        // Within a tolerance of an end, where the end test answers.
        for (at, expected_calls) in [(127.9995, 2), (128.0, 2), (0.0, 4), (0.0004, 4)] {
            let (n, calls) = search(&|n| (n - at).abs());
            assert!((n - at).abs() <= tolerance, "{n} for {at}");
            assert_eq!(calls, expected_calls, "for {at}");
        }
        let (n, calls) = search(&|n| -n);
        assert!(
            (n - 128.0).abs() <= tolerance && calls == 2,
            "{n}, {calls} calls"
        );
        let (n, calls) = search(&|n| n.exp());
        assert!(n.abs() <= tolerance && calls == 4, "{n}, {calls} calls");
        let (n, calls) = search(&|_| 1.0);
        assert!(
            (n - 128.0).abs() <= tolerance && calls == 2,
            "{n}, {calls} calls"
        );
    }

    /// The end tests give the shininess the golden steps alone would, to the search's
    /// tolerance, on fits whose minimum is at an end: rough dielectrics (128) and a rough
    /// metal (0); and a smooth dielectric's inside the range is found by both alike.
    #[test]
    fn the_end_tests_agree_with_the_golden_steps_alone() {
        let golden_alone = |error: &dyn Fn(f64) -> f64| {
            let phi = golden_ratio_inverse();
            let (mut lo, mut hi) = (0.0f64, f64::from(MAX_SHININESS));
            for _ in 0..GOLDEN_STEPS {
                let (a, b) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
                if error(a) < error(b) {
                    hi = b;
                } else {
                    lo = a;
                }
            }
            (lo + hi) / 2.0
        };
        let tolerance = shininess_tolerance();
        for (base, metallic, roughness) in [
            (Vec3::splat(0.85), 0.0, 1.0),
            (Vec3::new(0.85, 0.561, 0.0), 0.0, 1.0),
            (Vec3::splat(0.5), 0.0, 0.5),
            (Vec3::new(0.0, 0.094, 0.099), 1.0, 0.8),
            (Vec3::splat(0.5), 1.0, 1.0),
        ] {
            let fit = fit_metallic_roughness(base, metallic, roughness);
            let closed = from_metallic_roughness(base, metallic, roughness);
            let objective = SpecularFit::new(
                &samples(base, metallic, roughness),
                closed.diffuse.as_dvec3(),
                metallic_f0(base, metallic).as_dvec3(),
            );
            let error = |n: f64| objective.at(n).1;
            let alone = golden_alone(&error);
            let found = f64::from(fit.terms.shininess);
            assert!(
                (found - alone).abs() <= 2.0 * tolerance,
                "{base} {metallic} {roughness}: {found} against {alone}"
            );
        }
    }

    #[test]
    fn white_lambertian_facing_the_light_is_one() {
        // Fully rough dielectric seen and lit head-on: diffuse (1 - F) plus a small specular.
        let c = reference_brdf_colour(glam::DVec3::ONE, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0);
        assert!((c.x - 1.0).abs() < 0.1, "{c}");
    }

    #[test]
    fn the_fit_is_never_worse_than_the_closed_form() {
        for (base, metallic, roughness) in [
            (Vec3::new(0.8, 0.2, 0.1), 0.0, 0.5),
            (Vec3::new(0.9, 0.7, 0.3), 1.0, 0.6),
            (Vec3::splat(0.5), 0.5, 0.3),
            (Vec3::ONE, 0.0, 1.0),
        ] {
            let closed = from_metallic_roughness(base, metallic, roughness);
            let e_closed = brdf_error(
                base,
                metallic,
                roughness,
                closed.diffuse,
                closed.specular,
                closed.shininess,
            );
            let fit = fit_metallic_roughness(base, metallic, roughness);
            assert!(
                fit.error.rms <= e_closed.rms + 1e-9,
                "{base} m{metallic} r{roughness}: fit {:?} closed {e_closed:?}",
                fit.error
            );
            assert!((0.0..=MAX_SHININESS).contains(&fit.terms.shininess));
        }
    }

    #[test]
    fn the_closed_form_beats_assimp_on_a_shiny_dielectric_and_a_metal() {
        for (base, metallic, roughness) in [
            (Vec3::new(0.8, 0.2, 0.1), 0.0, 0.5),
            (Vec3::new(0.9, 0.7, 0.3), 1.0, 0.6),
        ] {
            let ours = from_metallic_roughness(base, metallic, roughness);
            let e_ours = brdf_error(
                base,
                metallic,
                roughness,
                ours.diffuse,
                ours.specular,
                ours.shininess,
            );
            let theirs = assimp_terms(base, roughness);
            let e_theirs = brdf_error(
                base,
                metallic,
                roughness,
                theirs.diffuse,
                theirs.specular,
                theirs.shininess,
            );
            assert!(
                e_ours.rms < e_theirs.rms,
                "{base} m{metallic} r{roughness}: ours {e_ours:?}, assimp {e_theirs:?}"
            );
        }
    }
}
