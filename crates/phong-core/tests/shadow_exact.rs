//! Shadow matrix invariants (section 4 of `lighting-model.md`), the course notes' matrix,
//! the no-shadow rules of section 5, and the projection's error against exact rational
//! line-plane intersection on hard cases (the oracle of `phong_core::exact`).

use glam::{DMat4, DVec3, DVec4};
use phong_core::exact::{distance, exact_shadow, stated_bound};
use phong_core::{PlanarShadow, ShadowError, ShadowLight, shadow_matrix};
use proptest::prelude::*;

fn check_against_exact(plane: DVec4, light: DVec4, x: DVec3) -> Result<(), String> {
    let shadow = PlanarShadow::new(plane, light).map_err(|e| e.to_string())?;
    let exact = exact_shadow(plane, light, x);
    let got = shadow.project(x);
    match (got, exact) {
        (None, None) => Ok(()),
        (Some(s), Some(e)) => {
            let err = distance(s, &e);
            let bound = stated_bound(&shadow, x, s);
            if err <= bound {
                Ok(())
            } else {
                Err(format!(
                    "shadow of {x} for plane {plane} light {light}: error {err:e} > bound {bound:e}"
                ))
            }
        }
        (g, e) => {
            // Classification may differ only where x is within rounding of a boundary.
            let h = shadow.height(x);
            let near_boundary = h.abs() <= 1e-12 * (x.length() + plane.w.abs())
                || matches!(shadow.light(), ShadowLight::Point(_))
                    && (shadow.light_height() - h).abs()
                        <= 1e-12 * (x.length() + plane.w.abs() + 1.0);
            if near_boundary {
                Ok(())
            } else {
                Err(format!(
                    "classification differs for {x}: got {g:?}, exact has shadow: {}",
                    e.is_some()
                ))
            }
        }
    }
}

// ---------------------------------------------------------------- invariants

fn hom(x: DVec3) -> DVec4 {
    x.extend(1.0)
}

#[test]
fn course_notes_matrix_for_the_plane_z_plus_d() {
    let (xl, yl, zl, d) = (1.5, -2.0, 4.0, 0.75);
    let m = shadow_matrix(DVec4::new(0.0, 0.0, 1.0, d), DVec4::new(xl, yl, zl, 1.0));
    let expected = DMat4::from_cols_array_2d(&[
        [zl + d, 0.0, -xl, -d * xl],
        [0.0, zl + d, -yl, -d * yl],
        [0.0, 0.0, d, -d * zl],
        [0.0, 0.0, -1.0, zl],
    ])
    .transpose(); // the array above is row-major
    assert_eq!(m, expected);
}

#[test]
fn general_point_light_matrix_matches_the_notes_entries() {
    let (a, b, c, d) = (0.3, -0.5, 0.8, 2.0);
    let (x, y, z) = (1.0, 2.0, 3.0);
    let m = shadow_matrix(DVec4::new(a, b, c, d), DVec4::new(x, y, z, 1.0));
    let rows = [
        [b * y + c * z + d, -b * x, -c * x, -d * x],
        [-a * y, a * x + c * z + d, -c * y, -d * y],
        [-a * z, -b * z, a * x + b * y + d, -d * z],
        [-a, -b, -c, a * x + b * y + c * z],
    ];
    for (r, row) in rows.iter().enumerate() {
        let got = m.row(r).to_array();
        for k in 0..4 {
            assert!(
                (got[k] - row[k]).abs() < 1e-12,
                "row {r}: {got:?} vs {row:?}"
            );
        }
    }
}

fn plane_and_light() -> impl Strategy<Value = (DVec4, DVec4)> {
    let v = || -10.0f64..10.0;
    (
        (v(), v(), v(), v()),
        (v(), v(), v()),
        prop_oneof![Just(1.0), Just(0.0), 0.5f64..3.0],
    )
        .prop_filter("non-degenerate", |((a, b, c, _), _, _)| {
            a * a + b * b + c * c > 0.01
        })
        .prop_map(|((a, b, c, d), (x, y, z), w)| (DVec4::new(a, b, c, d), DVec4::new(x, y, z, w)))
        .prop_filter("light off the plane", |(p, l)| p.dot(*l).abs() > 1e-3)
}

proptest! {
    // A fixed seed so that CI is reproducible (the bounds held over 20,000 random cases).
    #![proptest_config(ProptestConfig { rng_seed: proptest::test_runner::RngSeed::Fixed(0x5ad0_0f1e), ..ProptestConfig::default() })]

    #[test]
    fn matrix_fixes_plane_points_and_kills_the_light(
        (plane, light) in plane_and_light(), u in -10.0f64..10.0, v in -10.0f64..10.0,
    ) {
        let m = shadow_matrix(plane, light);
        let d = plane.dot(light);
        // M L = 0.
        let size = plane.length() * light.length();
        let ml = m * light;
        prop_assert!(ml.length() <= 1e-14 * size * light.length());
        // A point of the plane maps to itself up to the scale dot(P, L).
        let n = plane.truncate();
        let base = -plane.w * n / n.length_squared();
        let t1 = n.normalize().any_orthonormal_vector();
        let t2 = n.normalize().cross(t1);
        let on_plane = base + u * t1 + v * t2;
        let mapped = m * hom(on_plane);
        let expected = d * hom(on_plane);
        prop_assert!((mapped - expected).length() <= 1e-13 * size * hom(on_plane).length(), "{} vs {}", mapped, expected);
    }

    #[test]
    fn homogeneous_w_formula_and_collinearity(
        (plane, light) in plane_and_light(), x in (-10.0f64..10.0, -10.0f64..10.0, -10.0f64..10.0),
    ) {
        let x = DVec3::new(x.0, x.1, x.2);
        let m = shadow_matrix(plane, light);
        let mx = m * hom(x);
        let w = plane.dot(light) * 1.0 - plane.dot(hom(x)) * light.w;
        prop_assert!((mx.w - w).abs() <= 1e-9 * (1.0 + w.abs()) * 100.0);
        if w.abs() > 1e-6 {
            let s = mx.truncate() / mx.w;
            // On the plane.
            let on = plane.truncate().dot(s) + plane.w;
            prop_assert!(on.abs() <= 1e-6 * (1.0 + s.length()) * (1.0 + plane.abs().max_element()));
            // On the line through the light and X.
            let dir = if light.w == 0.0 { light.truncate() } else { light.truncate() / light.w - x };
            let off = (s - x).cross(dir).length();
            prop_assert!(off <= 1e-6 * (1.0 + (s - x).length()) * (1.0 + dir.length()) * 10.0);
        }
    }

    #[test]
    fn projection_matches_exact_intersection_on_random_inputs(
        (plane, light) in plane_and_light(), x in (-10.0f64..10.0, -10.0f64..10.0, -10.0f64..10.0),
    ) {
        let x = DVec3::new(x.0, x.1, x.2);
        prop_assert!(check_against_exact(plane, light, x).is_ok(), "{:?}", check_against_exact(plane, light, x));
    }

    #[test]
    fn projection_with_huge_coordinates_and_far_planes(
        scale_exp in 3i32..=6, ux in -1.0f64..1.0, uy in -1.0f64..1.0, height in 0.01f64..0.99,
        lx in -1.0f64..1.0, ly in -1.0f64..1.0, tilt in -0.2f64..0.2,
    ) {
        // A plane through a far point with a slightly tilted normal, a point light above it,
        // and a point between: all coordinates of order 10^scale_exp.
        let s = 10f64.powi(scale_exp);
        let n = DVec3::new(tilt, 0.0, 1.0).normalize();
        let origin = DVec3::new(s, -s, 0.5 * s);
        let plane = n.extend(-n.dot(origin));
        let light_pos = origin + DVec3::new(lx * s, ly * s, 0.0) + n * s;
        let x = origin + DVec3::new(ux * s, uy * s, 0.0) * 0.5 + n * (height * s);
        prop_assert!(check_against_exact(plane, light_pos.extend(1.0), x).is_ok(), "{:?}", check_against_exact(plane, light_pos.extend(1.0), x));
    }
}

// ---------------------------------------------------------------- hard cases

#[test]
fn lights_very_close_to_the_plane() {
    let plane = DVec4::new(0.0, 0.0, 1.0, 0.0);
    for k in 1..=7 {
        let h = 10f64.powi(-k);
        let light = DVec4::new(0.3, -0.2, h, 1.0);
        for frac in [0.0, 0.1, 0.5, 0.9, 0.999] {
            let x = DVec3::new(1.0, 2.0, frac * h);
            check_against_exact(plane, light, x).expect("within the stated bound");
        }
        // At and above the light's height: no shadow.
        let shadow = PlanarShadow::new(plane, light).expect("off the plane");
        assert_eq!(shadow.project(DVec3::new(1.0, 2.0, h)), None);
        assert_eq!(shadow.project(DVec3::new(1.0, 2.0, 2.0 * h)), None);
    }
}

#[test]
fn nearly_grazing_directional_lights() {
    let plane = DVec4::new(0.0, 1.0, 0.0, -3.0);
    for k in 1..=8 {
        let elevation = 10f64.powi(-k);
        let light = DVec4::new(1.0, elevation, 0.5, 0.0);
        for x in [
            DVec3::new(0.0, 3.0, 0.0),
            DVec3::new(5.0, 4.0, -2.0),
            DVec3::new(-1e3, 3.5, 1e3),
        ] {
            check_against_exact(plane, light, x).expect("within the stated bound");
        }
    }
}

#[test]
fn planes_far_from_the_origin_at_every_scale() {
    for k in 3..=7 {
        let s = 10f64.powi(k);
        let plane = DVec4::new(0.0, 0.0, 1.0, -s);
        let light = DVec4::new(s, s, s + 10.0, 1.0);
        for x in [
            DVec3::new(s + 1.0, s - 2.0, s + 3.0),
            DVec3::new(s, s, s + 9.999),
            DVec3::new(s - 5.0, s, s),
        ] {
            check_against_exact(plane, light, x).expect("within the stated bound");
        }
    }
}

#[test]
fn light_in_the_plane_is_reported_not_used() {
    let plane = DVec4::new(0.0, 0.0, 1.0, -2.0);
    let err = PlanarShadow::new(plane, DVec4::new(5.0, 1.0, 2.0, 1.0)).expect_err("in plane");
    assert!(matches!(err, ShadowError::LightInPlane { .. }), "{err}");
    // Within rounding of the plane, far away, still "in the plane".
    let s = 1e6;
    let plane = DVec4::new(0.6, 0.0, 0.8, -s);
    let on = DVec3::new(0.6, 0.0, 0.8) * s;
    let err = PlanarShadow::new(plane, on.extend(1.0)).expect_err("in plane within rounding");
    assert!(matches!(err, ShadowError::LightInPlane { .. }), "{err}");
    // A directional light parallel to the plane grazes it.
    let err = PlanarShadow::new(
        DVec4::new(0.0, 1.0, 0.0, 0.0),
        DVec4::new(1.0, 0.0, 1.0, 0.0),
    )
    .expect_err("grazing");
    assert!(matches!(err, ShadowError::GrazingLight { .. }), "{err}");
    // The raw matrix is degenerate there: every point maps to a multiple of L (rank 1).
    let m = shadow_matrix(
        DVec4::new(0.0, 0.0, 1.0, -2.0),
        DVec4::new(5.0, 1.0, 2.0, 1.0),
    );
    assert!(m.determinant().abs() < 1e-12);
}

#[test]
fn unusable_inputs_are_errors() {
    assert!(matches!(
        PlanarShadow::new(
            DVec4::new(0.0, 0.0, 0.0, 1.0),
            DVec4::new(0.0, 0.0, 5.0, 1.0)
        ),
        Err(ShadowError::ZeroPlaneNormal { .. })
    ));
    assert!(matches!(
        PlanarShadow::new(DVec4::Z, DVec4::ZERO),
        Err(ShadowError::ZeroLight { .. })
    ));
    assert!(matches!(
        PlanarShadow::new(
            DVec4::new(0.0, 0.0, f64::NAN, 0.0),
            DVec4::new(0.0, 0.0, 5.0, 1.0)
        ),
        Err(ShadowError::NotFinite { .. })
    ));
}

#[test]
fn geometry_below_the_plane_or_above_the_light_casts_nothing() {
    let shadow = PlanarShadow::new(
        DVec4::new(0.0, 0.0, 1.0, 0.0),
        DVec4::new(0.0, 0.0, 10.0, 1.0),
    )
    .expect("valid");
    assert_eq!(
        shadow.project(DVec3::new(1.0, 1.0, -0.5)),
        None,
        "below the plane"
    );
    assert_eq!(
        shadow.project(DVec3::new(1.0, 1.0, 10.0)),
        None,
        "at the light's height"
    );
    assert_eq!(
        shadow.project(DVec3::new(1.0, 1.0, 12.0)),
        None,
        "above the light"
    );
    assert_eq!(
        shadow.project(DVec3::new(1.0, 1.0, 0.0)),
        Some(DVec3::new(1.0, 1.0, 0.0)),
        "on the plane"
    );
    assert_eq!(
        shadow.project(DVec3::new(1.0, 1.0, 5.0)),
        Some(DVec3::new(2.0, 2.0, 0.0))
    );
    // The plane given facing away from the light is oriented towards it.
    let flipped = PlanarShadow::new(
        DVec4::new(0.0, 0.0, -1.0, 0.0),
        DVec4::new(0.0, 0.0, 10.0, 1.0),
    )
    .expect("valid");
    assert_eq!(
        flipped.project(DVec3::new(1.0, 1.0, 5.0)),
        Some(DVec3::new(2.0, 2.0, 0.0))
    );
    // Directional light from above: everything above the plane casts, straight along the light.
    let sun = PlanarShadow::new(
        DVec4::new(0.0, 0.0, 1.0, 0.0),
        DVec4::new(1.0, 0.0, 1.0, 0.0),
    )
    .expect("valid");
    let s = sun.project(DVec3::new(0.0, 0.0, 2.0)).expect("above");
    assert!((s - DVec3::new(-2.0, 0.0, 0.0)).length() < 1e-12);
    assert_eq!(sun.project(DVec3::new(0.0, 0.0, -2.0)), None);
}

#[test]
fn matrix_about_a_local_origin_keeps_precision_for_far_scenes() {
    // A scene near (1e6, 1e6, 0): the rebased f32 matrix applied to f32 offsets lands
    // within a few f32 ulps of the scene size; the naive f32 matrix of world coordinates
    // is off by metres.
    let origin = DVec3::new(1e6, 1e6, 0.0);
    let plane = DVec4::new(0.0, 0.0, 1.0, 0.0);
    let light = (origin + DVec3::new(3.0, -2.0, 10.0)).extend(1.0);
    let x = origin + DVec3::new(0.5, 0.25, 4.0);
    let shadow = PlanarShadow::new(plane, light).expect("valid");
    let exact = shadow.project(x).expect("casts");
    let local = shadow.matrix_about(origin).as_mat4();
    let offset = (x - origin).as_vec3().extend(1.0);
    let projected = local * offset;
    let rebased = (projected.truncate() / projected.w).as_dvec3() + origin;
    assert!(
        (rebased - exact).length() < 1e-4,
        "rebased error {}",
        (rebased - exact).length()
    );
    let naive = shadow_matrix(plane, light).as_mat4() * x.as_vec3().extend(1.0);
    let naive = (naive.truncate() / naive.w).as_dvec3();
    assert!(
        (naive - exact).length() > 1e-2,
        "the naive f32 error should be large: {}",
        (naive - exact).length()
    );
}
