//! Every numerical stability study of the report, checked against its stated bound (the
//! same code the report plots, at the report's full sweep density).

use phong_bench::plot::Series;
use phong_bench::stability::{self, Study, attenuation_names, cone_names, names, shininess_names};

const POINTS: usize = 25;

fn curve<'a>(study: &'a Study, name: &str) -> &'a Series {
    study
        .curve(name)
        .unwrap_or_else(|| panic!("{}: no curve {name}", study.id))
}

/// Every point of `name` is at or below the same point of `bound`.
fn within(study: &Study, name: &str, bound: &str) {
    let (c, b) = (curve(study, name), curve(study, bound));
    assert_eq!(
        c.points.len(),
        POINTS,
        "{}: {name} lost sweep points",
        study.id
    );
    for (p, q) in c.points.iter().zip(&b.points) {
        assert!(
            p.1 <= q.1,
            "{}: {name} = {:e} over {bound} = {:e} at {:e}",
            study.id,
            p.1,
            q.1,
            p.0
        );
    }
}

fn max_of(study: &Study, name: &str) -> f64 {
    curve(study, name)
        .points
        .iter()
        .map(|p| p.1)
        .fold(0.0, f64::max)
}

fn at_last(study: &Study, name: &str) -> f64 {
    curve(study, name).points.last().expect("points").1
}

#[test]
fn shadow_projection_keeps_its_bounds_as_the_light_nears_the_plane() {
    let s = stability::shadow_light_height(POINTS);
    within(&s, names::PHONG_F64, names::BOUND_F64);
    within(&s, names::REBASED_F32, names::BOUND_F32);
    // The kappa bound is loose here; what is measured (at most 1.3e-5 for points a few
    // units apart, f32) is held with a tenfold margin.
    assert!(
        max_of(&s, names::REBASED_F32) < 1e-4,
        "{:e}",
        max_of(&s, names::REBASED_F32)
    );
    assert!(
        max_of(&s, names::PHONG_F64) < 1e-13,
        "{:e}",
        max_of(&s, names::PHONG_F64)
    );
}

#[test]
fn shadow_projection_keeps_its_bounds_for_grazing_directional_lights() {
    let s = stability::shadow_grazing(POINTS);
    within(&s, names::PHONG_F64, names::BOUND_F64);
    within(&s, names::REBASED_F32, names::BOUND_F32);
    // Measured relative errors (6.6e-8 f32, 2.4e-16 f64), held with a tenfold margin.
    assert!(
        max_of(&s, names::REBASED_F32) < 1e-6,
        "{:e}",
        max_of(&s, names::REBASED_F32)
    );
    assert!(
        max_of(&s, names::PHONG_F64) < 1e-14,
        "{:e}",
        max_of(&s, names::PHONG_F64)
    );
}

#[test]
fn rebasing_keeps_far_scenes_precise_where_the_naive_f32_matrix_fails() {
    for s in [
        stability::shadow_far_coordinates(POINTS),
        stability::shadow_far_plane(POINTS),
    ] {
        within(&s, names::PHONG_F64, names::BOUND_F64);
        // A 10-unit scene: the GPU path stays within 1e-6 of its size at every distance.
        assert!(max_of(&s, names::REBASED_F32) < 1e-5, "{}", s.id);
        // At 1e7 the textbook f32 matrix is off by more than a centimetre per metre.
        assert!(at_last(&s, names::NAIVE_F32) > 1e-1, "{}", s.id);
    }
}

#[test]
fn narrow_khr_cones_stay_exact_in_f32_with_the_sine_formulation() {
    let s = stability::khr_cone_narrow(POINTS);
    assert!(
        max_of(&s, cone_names::STABLE) < 1e-5,
        "{}",
        max_of(&s, cone_names::STABLE)
    );
    // The batch evaluator's sin^2 cone test keeps fitted GL spots of every width.
    assert!(
        max_of(&s, cone_names::BATCH_GL) < 1e-4,
        "{}",
        max_of(&s, cone_names::BATCH_GL)
    );
    // The naive form loses the cone entirely at 0.01 degree.
    assert!(curve(&s, cone_names::NAIVE).points[0].1 > 0.5);
}

#[test]
fn spot_cutoffs_near_90_degrees_decide_the_edge_as_the_reference() {
    let s = stability::spot_cutoff_near_90(POINTS);
    assert!(max_of(&s, "f32 batch evaluator") < 1e-6);
}

#[test]
fn attenuation_is_relatively_exact_from_tiny_to_huge_distances() {
    let s = stability::attenuation_extremes(POINTS);
    for name in [
        attenuation_names::FINITE,
        attenuation_names::LINEAR,
        attenuation_names::INVERSE_SQUARE,
    ] {
        assert!(max_of(&s, name) < 1e-6, "{name}: {:e}", max_of(&s, name));
    }
}

#[test]
fn shininess_128_near_n_dot_h_1_stays_within_its_conditioning() {
    let s = stability::shininess_near_one(POINTS);
    within(&s, shininess_names::BATCH, shininess_names::BOUND);
    within(&s, shininess_names::SCALAR, shininess_names::BOUND);
}

#[test]
fn every_study_is_checked_here() {
    let mut ids: Vec<&str> = stability::all(3, &mut |_: &str| {})
        .iter()
        .map(|s| s.id)
        .collect();
    ids.sort_unstable();
    assert_eq!(
        ids,
        [
            "attenuation_extremes",
            "khr_cone_narrow",
            "shadow_far_coordinates",
            "shadow_far_plane",
            "shadow_grazing",
            "shadow_light_height",
            "shininess_near_one",
            "spot_cutoff_near_90",
        ],
        "a new study needs its test in this file"
    );
}
