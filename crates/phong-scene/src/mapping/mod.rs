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
//! These closed forms match the reflected radiance, which is unbounded: a smooth
//! surface's peak is far above 1 (roughness 0.2 gives `Ks = 0.65` for a dielectric and
//! 16 for a metal) and GL's `(n.h)^s`, with `s <= 128`, then fills a whole lobe with
//! white. The default mapping ([`MaterialFit::Displayed`]) fits what is displayed
//! instead: the reference colour clamped to [0, 1] under a unit light, with Ka, Kd and Ks
//! kept within [0, 1]. Per texel of a metallic-roughness texture the renderer uses the
//! closed form with its specular scale bounded the same way ([`texel_terms`]).
//!
//! Specular-glossiness uses its diffuse and specular factors directly with
//! `roughness = 1 - glossiness`. Unlit materials put the base colour into the emission
//! and switch lighting off. The error of these closed forms against the glTF reference
//! BRDF is measured here too (`MappingErrors`), and `docs/MAPPING.md` compares them.
//!
//! This file is the closed forms and the choice between them and the fit; `brdf.rs` is
//! glTF's reference BRDF and the error of a GL material against it, `fit.rs` the
//! least-squares fit of the specular terms.

use glam::{Vec3, Vec4};
use phong_core::Material;

mod brdf;
#[cfg(test)]
mod brdf_tests;
mod fit;
pub mod light;

pub use brdf::{
    BrdfError, brdf_error, from_specular_glossiness, gl_colour, map_specular_glossiness,
    reference_brdf_colour, reference_specular_glossiness_colour,
};
use brdf::{error_over, samples};
pub use fit::{FittedTerms, fit_metallic_roughness};
use fit::{fit_displayed, fit_over};

/// OpenGL's largest legal shininess.
pub const MAX_SHININESS: f32 = 128.0;

/// The largest `KHR_materials_emissive_strength` kept: glTF bounds it only below, and a
/// larger one (a file's 1e308 reads as infinity in f32) would overflow the emission.
pub const MAX_EMISSIVE_STRENGTH: f32 = 1.0e6;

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

/// The terms with their specular colour scaled down, hue kept, so that no channel is
/// above 1 (terms within [0, 1] are returned as they are).
#[must_use]
pub fn bounded_specular(terms: PhongTerms) -> PhongTerms {
    let brightest = terms.specular.max_element();
    PhongTerms {
        specular: if brightest > 1.0 {
            terms.specular / brightest
        } else {
            terms.specular
        },
        ..terms
    }
}

/// The terms of one texel of a metallic-roughness texture under `fit`: the closed form,
/// its specular bounded to [0, 1] for [`MaterialFit::Displayed`]. The renderer's WGSL
/// `material_from_metallic_roughness` is this function (its tests compare the two).
#[must_use]
pub fn texel_terms(
    base_color: Vec3,
    metallic: f32,
    roughness: f32,
    fit: MaterialFit,
) -> PhongTerms {
    let terms = from_metallic_roughness(base_color, metallic, roughness);
    match fit {
        MaterialFit::Displayed => bounded_specular(terms),
        MaterialFit::Radiance => terms,
    }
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

/// The GL side of a glTF material, as [`map_source`] gives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MappedMaterial {
    /// The GL material.
    pub phong: Material,
    /// Whether lighting applies (false for unlit materials).
    pub lit: bool,
    /// The shininess before OpenGL's clamp to 128, when it was clamped.
    pub shininess_unclamped: Option<f32>,
    /// How close each candidate mapping is (lit materials).
    pub mapping_error: Option<MappingErrors>,
}

/// The GL material of a glTF material's source values, its terms fitted as `fit` says:
/// the one mapping the importer and animated material values both use.
/// `metallic_roughness_mean` is the mean roughness (green) and metallic (blue) of a
/// metallic-roughness texture, which scale the factors: one GL material stands for the
/// surface (the renderer applies the texture per texel).
#[must_use]
pub fn map_source(
    source: &crate::MaterialSource,
    metallic_roughness_mean: Option<[f32; 2]>,
    fit: MaterialFit,
) -> MappedMaterial {
    use crate::MaterialSource;
    let emission = Vec3::from(source.emission());
    let (terms, errors, alpha) = match *source {
        MaterialSource::Unlit { base_color } => {
            return MappedMaterial {
                phong: unlit_material(Vec4::from(base_color)),
                lit: false,
                shininess_unclamped: None,
                mapping_error: None,
            };
        }
        MaterialSource::SpecularGlossiness {
            diffuse,
            specular,
            glossiness,
            ..
        } => {
            let (terms, errors) = map_specular_glossiness(
                Vec3::new(diffuse[0], diffuse[1], diffuse[2]),
                Vec3::from(specular),
                glossiness,
                fit,
            );
            (terms, errors, diffuse[3])
        }
        MaterialSource::MetallicRoughness {
            base_color,
            metallic,
            roughness,
            ..
        } => {
            let [g, b] = metallic_roughness_mean.unwrap_or([1.0, 1.0]);
            let base = Vec3::new(base_color[0], base_color[1], base_color[2]);
            let (terms, errors) = map_metallic_roughness(base, metallic * b, roughness * g, fit);
            (terms, errors, base_color[3])
        }
    };
    MappedMaterial {
        phong: gl_material(&terms, emission, alpha),
        lit: true,
        shininess_unclamped: (terms.shininess_unclamped > terms.shininess)
            .then_some(terms.shininess_unclamped),
        mapping_error: Some(errors),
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

/// What a lit glTF material's GL terms are fitted to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MaterialFit {
    /// The displayed colour (the reference clamped to [0, 1] under a unit light), with
    /// Ka, Kd and Ks within [0, 1]: the default.
    #[default]
    Displayed,
    /// The reflected radiance, unclamped: the closed form or the least-squares fit,
    /// whichever is closer (smooth materials get Ks far above 1).
    Radiance,
}

impl std::str::FromStr for MaterialFit {
    type Err = String;

    /// `displayed` or `radiance`.
    fn from_str(text: &str) -> Result<Self, String> {
        match text {
            "displayed" => Ok(Self::Displayed),
            "radiance" => Ok(Self::Radiance),
            _ => Err(format!(
                "'{text}' is not a material fit: give 'displayed' or 'radiance'"
            )),
        }
    }
}

/// Which mapping a material uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MappingChoice {
    /// The fit to the displayed colour ([`MaterialFit::Displayed`]).
    Displayed,
    /// [`from_metallic_roughness`] (or specular-glossiness's direct colours).
    ClosedForm,
    /// [`fit_metallic_roughness`], where it beats the closed form.
    Fitted,
}

impl MappingChoice {
    /// The fit this mapping belongs to.
    #[must_use]
    pub fn fit(self) -> MaterialFit {
        match self {
            Self::Displayed => MaterialFit::Displayed,
            Self::ClosedForm | Self::Fitted => MaterialFit::Radiance,
        }
    }
}

/// The errors of the candidate mappings of one material against the reference BRDF,
/// each on both measures ([`BrdfError`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MappingErrors {
    /// The mapping in use.
    pub used: MappingChoice,
    /// The fit to the displayed colour (the default).
    pub displayed: BrdfError,
    /// Closed form.
    pub closed_form: BrdfError,
    /// Least-squares fit to the radiance.
    pub fitted: BrdfError,
    /// assimp's `Kd = base colour, Ns = 1000 (1 - r)^2`, for comparison.
    pub assimp: BrdfError,
}

impl MappingErrors {
    /// The errors of the mapping in use.
    #[must_use]
    pub fn of_used(&self) -> BrdfError {
        match self.used {
            MappingChoice::Displayed => self.displayed,
            MappingChoice::ClosedForm => self.closed_form,
            MappingChoice::Fitted => self.fitted,
        }
    }
}

/// The terms of a metallic-roughness material under `fit` and the errors of every
/// mapping. [`MaterialFit::Radiance`] takes the least-squares fit where it beats the
/// closed form by RMS.
#[must_use]
pub fn map_metallic_roughness(
    base_color: Vec3,
    metallic: f32,
    roughness: f32,
    fit: MaterialFit,
) -> (PhongTerms, MappingErrors) {
    let samples = samples(base_color, metallic, roughness);
    let f0 = metallic_f0(base_color, metallic);
    let closed = from_metallic_roughness(base_color, metallic, roughness);
    let closed_error = error_over(&samples, closed.diffuse, closed.specular, closed.shininess);
    let radiance = fit_over(&samples, closed.diffuse, f0);
    let displayed = fit_displayed(&samples, closed.diffuse, f0, &[closed, radiance.terms]);
    let assimp = assimp_terms(base_color, roughness);
    let assimp_error = error_over(&samples, assimp.diffuse, assimp.specular, assimp.shininess);
    let (terms, used) = match fit {
        MaterialFit::Displayed => (displayed.terms, MappingChoice::Displayed),
        MaterialFit::Radiance if radiance.error.rms < closed_error.rms => {
            (radiance.terms, MappingChoice::Fitted)
        }
        MaterialFit::Radiance => (closed, MappingChoice::ClosedForm),
    };
    (
        terms,
        MappingErrors {
            used,
            displayed: displayed.error,
            closed_form: closed_error,
            fitted: radiance.error,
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
