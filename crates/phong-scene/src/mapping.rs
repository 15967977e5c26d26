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
//! BRDF is measured by `phong-gltf` (issue #3, open: the fitted alternative).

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

/// Metallic-roughness to Phong: see the module table.
#[must_use]
pub fn from_metallic_roughness(base_color: Vec3, metallic: f32, roughness: f32) -> PhongTerms {
    let metallic = metallic.clamp(0.0, 1.0);
    let f0 = Vec3::splat(DIELECTRIC_F0).lerp(base_color, metallic);
    phong_terms(base_color * (1.0 - metallic), f0, roughness)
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
    let alpha = (roughness * roughness).max(1e-4);
    let a2 = alpha * alpha;
    let visibility = 1.0
        / ((n_dot_l + (a2 + (1.0 - a2) * n_dot_l * n_dot_l).sqrt())
            * (n_dot_v + (a2 + (1.0 - a2) * n_dot_v * n_dot_v).sqrt()));
    let d = if n_dot_h > 0.0 {
        a2 / (PI * (n_dot_h * n_dot_h * (a2 - 1.0) + 1.0).powi(2))
    } else {
        0.0
    };
    let specular = visibility * d;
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
    if n_dot_l <= 0.0 {
        return glam::DVec3::ZERO;
    }
    let spec = if shininess == 0.0 {
        1.0
    } else {
        n_dot_h.max(0.0).powf(shininess)
    };
    diffuse * n_dot_l + specular * spec
}

/// Compares GL terms with the reference BRDF of a metallic-roughness surface over a grid
/// of light and view directions on the hemisphere (polar angles 0-80 degrees in 9 steps,
/// azimuths in 12 steps, each).
#[must_use]
pub fn brdf_error(
    base_color: Vec3,
    metallic: f32,
    roughness: f32,
    diffuse: Vec3,
    specular: Vec3,
    shininess: f32,
) -> BrdfError {
    use glam::DVec3;
    let directions: Vec<DVec3> = (0..9)
        .flat_map(|i| {
            let theta = (i as f64 * 10.0).to_radians();
            let steps = if i == 0 { 1 } else { 12 };
            (0..steps).map(move |j| {
                let phi = j as f64 * std::f64::consts::TAU / 12.0;
                DVec3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                )
            })
        })
        .collect();
    let base = base_color.as_dvec3();
    let (mut sum, mut max, mut count) = (0.0, 0.0f64, 0usize);
    for &l in &directions {
        for &v in &directions {
            let h = (l + v).normalize();
            let reference = reference_brdf_colour(
                base,
                f64::from(metallic),
                f64::from(roughness),
                l.z,
                v.z,
                h.z,
                v.dot(h),
            );
            let gl = gl_colour(
                diffuse.as_dvec3(),
                specular.as_dvec3(),
                f64::from(shininess),
                l.z,
                h.z,
            );
            for d in (gl - reference).abs().to_array() {
                sum += d * d;
                max = max.max(d);
                count += 1;
            }
        }
    }
    BrdfError {
        rms: (sum / count as f64).sqrt(),
        max,
    }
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

    #[test]
    fn white_lambertian_facing_the_light_is_one() {
        // Fully rough dielectric seen and lit head-on: diffuse (1 - F) plus a small specular.
        let c = reference_brdf_colour(glam::DVec3::ONE, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0);
        assert!((c.x - 1.0).abs() < 0.1, "{c}");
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
