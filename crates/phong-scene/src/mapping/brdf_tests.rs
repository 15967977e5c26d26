//! The mapping against the reference BRDF: the grid, the fit and the choice.

use super::brdf::*;
use super::fit::*;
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

/// The boundaries of metallic-roughness (roughness 0 and 1, metallic 0 and 1), and
/// the corners of the base colour: the default mapping keeps Ka, Kd and Ks within
/// [0, 1] and a legal shininess, and is at least as close on what is displayed as the
/// radiance mapping and assimp's. Prints each case (--nocapture) for docs/MAPPING.md.
#[test]
fn the_displayed_fit_stays_displayable_at_the_boundaries() {
    let within = |c: Vec3| c.min_element() >= 0.0 && c.max_element() <= 1.0;
    for base in [Vec3::ZERO, Vec3::new(0.9, 0.7, 0.3), Vec3::ONE] {
        for metallic in [0.0, 1.0] {
            for roughness in [0.0, 1.0] {
                let case = format!("base {base} metallic {metallic} roughness {roughness}");
                let (terms, e) =
                    map_metallic_roughness(base, metallic, roughness, MaterialFit::Displayed);
                let m = gl_material(&terms, Vec3::ZERO, 1.0);
                assert_eq!(e.used, MappingChoice::Displayed, "{case}");
                for colour in [m.ambient, m.diffuse, m.specular] {
                    assert!(within(colour.truncate()), "{case}: {m:?}");
                }
                assert!((0.0..=MAX_SHININESS).contains(&m.shininess), "{case}");
                m.validate().expect("legal");
                let radiance =
                    map_metallic_roughness(base, metallic, roughness, MaterialFit::Radiance).1;
                let old = radiance.of_used();
                eprintln!(
                    "{case}: displayed RMS {:.4} (radiance mapping {:.4}, assimp {:.4}); Ks {}",
                    e.displayed.displayed_rms,
                    old.displayed_rms,
                    e.assimp.displayed_rms,
                    terms.specular
                );
                assert!(
                    e.displayed.displayed_rms <= old.displayed_rms + 1e-9,
                    "{case}: {e:?}"
                );
                assert!(
                    e.displayed.displayed_rms <= e.assimp.displayed_rms + 1e-9,
                    "{case}: {e:?}"
                );
                let texel = texel_terms(base, metallic, roughness, MaterialFit::Displayed);
                assert!(within(texel.specular), "{case}: texel {texel:?}");
            }
        }
    }
}

/// The radiance mapping of a mirror-smooth metal is what the displayed fit exists for:
/// its Ks is far above 1 (the 25,616,794 for the fitted mapping; the bounded
/// texel form divides it back to the hue).
#[test]
fn smooth_materials_explode_only_under_the_radiance_fit() {
    let gold = Vec3::new(1.0, 0.77, 0.34);
    let (radiance, _) = map_metallic_roughness(gold, 1.0, 0.0, MaterialFit::Radiance);
    assert!(radiance.specular.max_element() > 10.0, "{radiance:?}");
    let (displayed, _) = map_metallic_roughness(gold, 1.0, 0.0, MaterialFit::Displayed);
    assert!(displayed.specular.max_element() <= 1.0, "{displayed:?}");
    let texel = texel_terms(gold, 1.0, 0.0, MaterialFit::Displayed);
    assert!(
        (texel.specular - gold).abs().max_element() < 1e-6,
        "{texel:?}"
    );
}

/// A bounded scale is the least-squares one clamped, and the error it reports is the
/// weighted squared error at that scale.
#[test]
fn the_bounded_scale_is_the_clamped_least_squares_one() {
    let base = Vec3::new(0.9, 0.7, 0.3);
    let samples = samples(base, 1.0, 0.05);
    let fit = SpecularFit::new(&samples, glam::DVec3::ZERO, base.as_dvec3());
    let (free, free_error) = fit.at(100.0);
    let (bounded, bounded_error) = fit.bounded_at(100.0, free * 10.0);
    assert_eq!(bounded, free);
    assert!((bounded_error - free_error).abs() <= 1e-9 * free_error.abs().max(1.0));
    let (clamped, clamped_error) = fit.bounded_at(100.0, free / 2.0);
    assert_eq!(clamped, free / 2.0);
    assert!(clamped_error > free_error);
}
