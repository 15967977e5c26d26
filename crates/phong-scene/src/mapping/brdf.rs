//! glTF's reference BRDF, the GL colour of Phong terms under the same light, and the
//! error between them over a hemisphere grid of light and view directions.

use glam::Vec3;

use super::fit::{fit_displayed, fit_over};
use super::*;

/// Error statistics of a mapping against the glTF reference BRDF, linear RGB, on two
/// measures: the reflected radiance, and the displayed colour (both colours clamped to
/// [0, 1], as the display shows them).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BrdfError {
    /// Root mean square difference over the direction grid and the three channels.
    pub rms: f64,
    /// Largest difference.
    pub max: f64,
    /// Root mean square difference of the displayed colours.
    #[serde(default)]
    pub displayed_rms: f64,
    /// Largest difference of the displayed colours.
    #[serde(default)]
    pub displayed_max: f64,
}

/// glTF's specular microfacet lobe `V D` (Appendix B): GGX distribution with
/// height-correlated Smith visibility, `alpha = roughness^2` (at least 1e-4), for
/// `n.l, n.v > 0`.
pub(super) fn ggx_lobe(roughness: f64, n_dot_l: f64, n_dot_v: f64, n_dot_h: f64) -> f64 {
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
pub(super) fn specular_lobe(shininess: f64, n_dot_h: f64) -> f64 {
    if shininess == 0.0 {
        1.0
    } else {
        n_dot_h.max(0.0).powf(shininess)
    }
}

/// [`gl_colour`] with its specular factor `lobe` already evaluated.
pub(super) fn gl_colour_of_lobe(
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
pub(super) fn hemisphere_grid() -> Vec<glam::DVec3> {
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
pub(super) struct GridPair {
    pub(super) n_dot_l: f64,
    pub(super) n_dot_v: f64,
    pub(super) n_dot_h: f64,
    pub(super) v_dot_h: f64,
    pub(super) weight: f64,
    /// The index of `n_dot_h` in [`Grid::n_dot_h`].
    pub(super) lobe: usize,
}

/// The merged grid: its pairs, and the distinct `n.h` of the pairs (49 of 89, bit for
/// bit), on which GL's specular factor is evaluated once each.
pub(super) struct Grid {
    pub(super) pairs: Vec<GridPair>,
    /// Each distinct `n.h`, in the order of the pairs' first use.
    pub(super) n_dot_h: Vec<f64>,
    /// The natural logarithm of each (`ln 0 = -inf`, giving a lobe of 0 for `n > 0`).
    pub(super) ln_n_dot_h: Vec<f64>,
}

/// The light-view pairs of [`hemisphere_grid`] with equal geometry merged.
///
/// Rotating both directions by 45 degrees about the normal, or mirroring both in a plane
/// through it, maps the grid onto itself and keeps every dot product, so the 1089 pairs
/// fall into 89 distinct geometries (counted by a test). Each is evaluated
/// once and weighted by its count: the weighted sums are the sums over all 1089 pairs
/// for a twelfth of the work.
pub(super) fn grid() -> &'static Grid {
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
pub(super) fn grid_pairs() -> &'static [GridPair] {
    &grid().pairs
}

/// GL's specular factor at shininess `n` for each distinct `n.h` of the grid.
pub(super) fn grid_lobes(n: f64) -> Vec<f64> {
    grid()
        .n_dot_h
        .iter()
        .map(|&n_dot_h| specular_lobe(n, n_dot_h))
        .collect()
}

/// Per distinct light-view geometry of the grid: the reference colour, the geometry GL
/// needs and the number of grid pairs it stands for.
#[derive(Clone, Copy)]
pub(super) struct Sample {
    pub(super) reference: glam::DVec3,
    pub(super) n_dot_l: f64,
    pub(super) weight: f64,
    /// The index of its `n.h` in [`Grid::n_dot_h`].
    pub(super) lobe: usize,
}

pub(super) fn samples(base_color: Vec3, metallic: f32, roughness: f32) -> Vec<Sample> {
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
pub(super) fn samples_of(reference: impl Fn(f64, f64, f64, f64) -> glam::DVec3) -> Vec<Sample> {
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

/// A specular-glossiness material's terms under `fit` (the displayed fit, or the
/// extension's colours used directly), with the errors of the direct mapping, the
/// radiance and displayed fits and assimp's mapping.
#[must_use]
pub fn map_specular_glossiness(
    diffuse: Vec3,
    specular: Vec3,
    glossiness: f32,
    fit: MaterialFit,
) -> (PhongTerms, MappingErrors) {
    let (d, s) = (diffuse.as_dvec3(), specular.as_dvec3());
    let samples = samples_of(|nl, nv, nh, vh| {
        reference_specular_glossiness_colour(d, s, f64::from(glossiness), nl, nv, nh, vh)
    });
    let direct = from_specular_glossiness(diffuse, specular, glossiness);
    let radiance = fit_over(&samples, direct.diffuse, specular);
    let displayed = fit_displayed(
        &samples,
        direct.diffuse,
        specular,
        &[direct, radiance.terms],
    );
    let assimp = assimp_terms(diffuse, 1.0 - glossiness);
    let (terms, used) = match fit {
        MaterialFit::Displayed => (displayed.terms, MappingChoice::Displayed),
        MaterialFit::Radiance => (direct, MappingChoice::ClosedForm),
    };
    let errors = MappingErrors {
        used,
        displayed: displayed.error,
        closed_form: error_over(&samples, direct.diffuse, direct.specular, direct.shininess),
        fitted: radiance.error,
        assimp: error_over(&samples, assimp.diffuse, assimp.specular, assimp.shininess),
    };
    (terms, errors)
}

pub(super) fn error_over(
    samples: &[Sample],
    diffuse: Vec3,
    specular: Vec3,
    shininess: f32,
) -> BrdfError {
    let (mut sum, mut max, mut count) = (0.0, 0.0f64, 0.0);
    let (mut displayed_sum, mut displayed_max) = (0.0, 0.0f64);
    let lobes = grid_lobes(f64::from(shininess));
    let one = glam::DVec3::ONE;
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
        for d in (gl.min(one) - s.reference.min(one)).abs().to_array() {
            displayed_sum += s.weight * d * d;
            displayed_max = displayed_max.max(d);
        }
    }
    BrdfError {
        rms: (sum / (3.0 * count)).sqrt(),
        max,
        displayed_rms: (displayed_sum / (3.0 * count)).sqrt(),
        displayed_max,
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
