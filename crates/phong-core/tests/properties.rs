//! Property tests: the f32 batch evaluator against the f64 reference over random legal
//! inputs, specialised against general loops, and validation at the range boundaries.

use glam::{DVec4, Vec3, Vec4};
use phong_core::{
    BatchEvaluator, BatchOptions, Light, LightModel, Lighting, Material, Materials, VertexArrays,
    evaluate_vertex,
};
use proptest::prelude::*;

/// Largest difference allowed between the batch evaluator and the f64 reference on
/// clamped colours, for exponents (shininess, spot exponent) up to `max_exponent`.
/// The f32 rounding of a cosine (`n.H` or the spot's `c`: about seven roundings of up to
/// 6e-8 each on the way) is amplified by the slope of `x^s` at `x = 1`, which is `s`:
/// `7 * 6e-8 * s = 4.2e-7 s`, plus the 1e-6 the rest of the equation can lose, relative
/// to the size of the terms ([`magnitude`]). Bound: `(6e-7 s + 1e-6)` times that size;
/// for unit-sized terms 2.0e-5 at s = 32 and 7.8e-5 at s = 128. On the benchmark
/// workloads (shininess 32, spot exponent 10) the maximum over 1e6 vertices is about 1e-6.
///
/// Exponents in (0, 1) are excluded (see [`exponent`]).
fn batch_tolerance(max_exponent: f32) -> f64 {
    6e-7 * f64::from(max_exponent) + 1e-6
}

/// The largest unclamped sum the equation can reach for `lighting` (1 at least): rounding
/// errors are relative to the terms, so the absolute bound scales with it. Each light
/// contributes at most `1 / a0` (its largest attenuation; 1 when unattenuated) times its
/// ambient, diffuse and specular products.
fn magnitude(lighting: &Lighting) -> f64 {
    let mut total = 1.0;
    for light in &lighting.lights {
        let factor = if light.is_attenuated() {
            1.0 / f64::from(light.constant_attenuation)
        } else {
            1.0
        };
        let mut largest: f64 = 0.0;
        for m in [lighting.materials.front, lighting.materials.back] {
            let products = (light.ambient * m.ambient).truncate().max_element()
                + (light.diffuse * m.diffuse).truncate().max_element()
                + (light.specular * m.specular).truncate().max_element();
            largest = largest.max(f64::from(products));
        }
        total += factor * largest;
    }
    total
}

/// CI runs a fixed seed so that a failure reproduces; set another here (or run with a
/// random one by editing `rng_seed`) to explore.
const SEED: u64 = 0x005e_ed0f_9a11;

fn colour() -> impl Strategy<Value = Vec4> {
    (0.0f32..=1.0, 0.0f32..=1.0, 0.0f32..=1.0, 0.0f32..=1.0)
        .prop_map(|(r, g, b, a)| Vec4::new(r, g, b, a))
}

fn coordinate(range: f32) -> impl Strategy<Value = Vec3> {
    (-range..=range, -range..=range, -range..=range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn unit_vector() -> impl Strategy<Value = Vec3> {
    coordinate(1.0).prop_filter_map("non-zero", |v| (v.length() > 0.1).then(|| v.normalize()))
}

/// An exponent: 0, or in `[1, max]`. Exponents in (0, 1) make `x^s` infinitely steep at
/// `x = 0`, where f32 rounding of a nearly-perpendicular `n.H` is amplified without
/// bound; that region is measured separately (the stability study), not bounded here.
fn exponent(max: f32) -> impl Strategy<Value = f32> {
    prop_oneof![
        1 => Just(0.0f32),
        6 => 1.0f32..=max,
        // Whole exponents take the repeated-squaring path.
        3 => (1u32..=max as u32).prop_map(|k| k as f32),
    ]
}

fn material(max_shininess: f32) -> impl Strategy<Value = Material> {
    (
        colour(),
        colour(),
        colour(),
        colour(),
        exponent(max_shininess),
    )
        .prop_map(|(e, a, d, s, shininess)| Material {
            emission: e * 0.2,
            ambient: a,
            diffuse: d,
            specular: s,
            shininess,
        })
}

fn light(max_exponent: f32) -> impl Strategy<Value = Light> {
    (
        0u8..3,
        coordinate(8.0),
        (colour(), colour(), colour()),
        // a0 >= 0.5 keeps every attenuation factor finite and at most 2 (a0 = 0, which
        // saturates, has its own hard-case tests).
        (0.5f32..=2.0, 0.0f32..=1.0, 0.0f32..=0.5, any::<bool>()),
        unit_vector(),
        exponent(max_exponent),
        prop_oneof![Just(180.0f32), 0.0f32..=90.0, Just(90.0f32)],
    )
        .prop_map(
            |(
                kind,
                pos,
                (ambient, diffuse, specular),
                (a0, a1, a2, unattenuated),
                axis,
                exponent,
                cutoff,
            )| {
                let directional = kind == 0;
                Light {
                    position: pos.extend(if directional { 0.0 } else { 1.0 }),
                    ambient: ambient * 0.3,
                    diffuse,
                    specular,
                    constant_attenuation: if unattenuated { 1.0 } else { a0 },
                    linear_attenuation: if unattenuated {
                        0.0
                    } else {
                        a1 + if a0 == 0.0 { 0.1 } else { 0.0 }
                    },
                    quadratic_attenuation: if unattenuated { 0.0 } else { a2 },
                    spot_direction: axis,
                    spot_exponent: exponent,
                    spot_cutoff: if kind == 2 { cutoff.min(90.0) } else { 180.0 },
                    falloff: phong_core::Falloff::Gl,
                }
            },
        )
}

fn lighting(max_exponent: f32) -> impl Strategy<Value = Lighting> {
    (
        (colour(), any::<bool>(), any::<bool>(), any::<bool>()),
        material(max_exponent),
        material(max_exponent),
        prop::collection::vec(light(max_exponent), 0..6),
        any::<bool>(),
    )
        .prop_map(
            |(
                (ambient, local_viewer, two_side, separate_specular),
                front,
                back,
                lights,
                normalize,
            )| Lighting {
                model: LightModel {
                    ambient: ambient * 0.3,
                    local_viewer,
                    two_side,
                    separate_specular,
                },
                materials: Materials { front, back },
                lights,
                normalize,
            },
        )
}

fn vertices() -> impl Strategy<Value = Vec<(Vec3, Vec3)>> {
    prop::collection::vec((coordinate(5.0), unit_vector(), 0.5f32..2.0), 1..300)
        .prop_map(|v| v.into_iter().map(|(p, n, len)| (p, n * len)).collect())
}

/// Largest componentwise difference between the batch colours and the clamped reference.
fn max_error_against_reference(
    lighting: &Lighting,
    verts: &[(Vec3, Vec3)],
    options: BatchOptions,
) -> f64 {
    let arrays = VertexArrays::from_vertices(verts);
    let batch = BatchEvaluator::with_options(lighting, options).expect("legal");
    let out = batch.evaluate(&arrays.batch()).expect("lengths");
    let mut worst: f64 = 0.0;
    for (i, (p, n)) in verts.iter().enumerate() {
        // Normals are used as given without GL_NORMALIZE: scale them to unit there so that
        // the colours stay in a comparable range either way.
        let n = if lighting.normalize {
            *n
        } else {
            n.normalize()
        };
        let reference = evaluate_vertex(lighting, p.as_dvec3(), n.as_dvec3()).clamped();
        let mut expected = vec![reference.front.primary];
        if lighting.model.separate_specular {
            expected.push(reference.front.secondary);
        }
        if let Some(back) = reference.back {
            expected.push(back.primary);
            if lighting.model.separate_specular {
                expected.push(back.secondary);
            }
        }
        for (got, want) in out.vertex(i).iter().zip(&expected) {
            let diff = (Vec4::from(*got).as_dvec4() - *want).abs().max_element();
            worst = worst.max(diff);
        }
    }
    worst
}

fn unit_normals(verts: Vec<(Vec3, Vec3)>, lighting: &Lighting) -> Vec<(Vec3, Vec3)> {
    if lighting.normalize {
        verts
    } else {
        verts.into_iter().map(|(p, n)| (p, n.normalize())).collect()
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, rng_seed: proptest::test_runner::RngSeed::Fixed(SEED), ..ProptestConfig::default() })]

    #[test]
    fn batch_matches_reference_with_exponents_up_to_32(l in lighting(32.0), v in vertices()) {
        let v = unit_normals(v, &l);
        for parallel in [false, true] {
            let options = BatchOptions { clamp: true, specialize: true, parallel };
            let err = max_error_against_reference(&l, &v, options);
            prop_assert!(err <= batch_tolerance(32.0) * magnitude(&l), "max error {err:e}");
        }
    }

    #[test]
    fn batch_matches_reference_with_any_exponent(l in lighting(128.0), v in vertices()) {
        let v = unit_normals(v, &l);
        let options = BatchOptions { clamp: true, specialize: true, parallel: false };
        let err = max_error_against_reference(&l, &v, options);
        prop_assert!(err <= batch_tolerance(128.0) * magnitude(&l), "max error {err:e}");
    }

    #[test]
    fn specialised_and_general_loops_agree(l in lighting(128.0), v in vertices(), clamp in any::<bool>()) {
        let arrays = VertexArrays::from_vertices(&v);
        let eval = |specialize| {
            BatchEvaluator::with_options(&l, BatchOptions { clamp, specialize, parallel: false })
                .expect("legal")
                .evaluate(&arrays.batch())
                .expect("lengths")
        };
        let (special, general) = (eval(true), eval(false));
        for i in 0..v.len() {
            for (a, b) in special.vertex(i).iter().zip(general.vertex(i)) {
                let a = Vec4::from(*a).as_dvec4();
                let b = Vec4::from(*b).as_dvec4();
                // Both are f32 and round differently (the specialised loop precomputes a
                // directional light's halfway vector in f64 and folds its cone factor into
                // its colours). Clamped: each is within the reference tolerance, so within
                // twice that of each other. Unclamped with the non-unit normals drawn here,
                // (n.H)^128 with |n| up to 2 multiplies the relative rounding of n.H
                // (a few ulps, more where its terms cancel) by 128.
                if clamp {
                    prop_assert!((a - b).abs().max_element() <= 2.0 * batch_tolerance(128.0) * magnitude(&l), "{a} vs {b}");
                } else {
                    let scale = a.abs().max(b.abs()).max_element().max(1.0);
                    prop_assert!((a - b).abs().max_element() <= 1e-3 * scale, "{a} vs {b}");
                }
            }
        }
    }

    #[test]
    fn reference_never_produces_nan(l in lighting(128.0), p in coordinate(10.0), n in coordinate(2.0)) {
        let c = evaluate_vertex(&l, p.as_dvec3(), n.as_dvec3());
        for side in std::iter::once(c.front).chain(c.back) {
            prop_assert!(!side.primary.is_nan() && !side.secondary.is_nan());
        }
        let clamped = c.clamped().front.primary;
        prop_assert!(clamped.cmpge(DVec4::ZERO).all() && clamped.cmple(DVec4::ONE).all());
    }

    #[test]
    fn validation_rejects_out_of_range_values(
        which in 0usize..7,
        below in any::<bool>(),
        amount in 1e-3f32..1e3,
    ) {
        let mut light = Light::GL_LIGHT0;
        let mut material = Material::GL_DEFAULT;
        let bad = match (which, below) {
            (0, _) => { material.shininess = if below { -amount } else { 128.0 + amount }; material.shininess }
            (1, _) => { light.spot_exponent = if below { -amount } else { 128.0 + amount }; light.spot_exponent }
            (2, true) => { light.spot_cutoff = -amount; light.spot_cutoff }
            (2, false) => {
                // Above 90 and not 180.
                let c = 90.0 + amount.min(89.0);
                light.spot_cutoff = if c == 180.0 { 179.5 } else { c };
                light.spot_cutoff
            }
            (3, _) => { light.constant_attenuation = -amount; light.constant_attenuation }
            (4, _) => { light.linear_attenuation = -amount; light.linear_attenuation }
            (5, _) => { light.quadratic_attenuation = -amount; light.quadratic_attenuation }
            _ => { light.spot_cutoff = 180.0 + amount; light.spot_cutoff }
        };
        let lighting = Lighting {
            materials: Materials::both(material),
            lights: vec![light],
            ..Lighting::default()
        };
        let err = lighting.validate();
        prop_assert!(err.is_err(), "accepted {bad}");
        prop_assert!(err.expect_err("checked").to_string().contains(&bad.to_string()));
    }
}

#[test]
fn validation_accepts_every_boundary() {
    for cutoff in [0.0, 90.0, 180.0] {
        for exponent in [0.0, 128.0] {
            for shininess in [0.0, 128.0] {
                let lighting = Lighting {
                    materials: Materials::both(Material {
                        shininess,
                        ..Material::GL_DEFAULT
                    }),
                    lights: vec![Light {
                        spot_cutoff: cutoff,
                        spot_exponent: exponent,
                        constant_attenuation: 0.0,
                        linear_attenuation: 0.0,
                        quadratic_attenuation: 0.0,
                        ..Light::GL_LIGHT0
                    }],
                    ..Lighting::default()
                };
                lighting.validate().expect("boundary values are legal");
                BatchEvaluator::new(&lighting).expect("boundary values are legal");
            }
        }
    }
}

#[test]
fn validation_rejects_non_finite_values_by_path() {
    let cases: Vec<(Lighting, &str)> = vec![
        (
            Lighting {
                model: LightModel {
                    ambient: Vec4::new(0.0, f32::NAN, 0.0, 1.0),
                    ..LightModel::GL_DEFAULT
                },
                ..Lighting::default()
            },
            "light_model.ambient[1]",
        ),
        (
            Lighting {
                materials: Materials {
                    back: Material {
                        specular: Vec4::new(0.0, 0.0, f32::INFINITY, 1.0),
                        ..Material::GL_DEFAULT
                    },
                    ..Materials::default()
                },
                ..Lighting::default()
            },
            "material.back.specular[2]",
        ),
        (
            Lighting {
                lights: vec![
                    Light::GL_LIGHT0,
                    Light::GL_LIGHT0,
                    Light {
                        position: Vec4::new(0.0, f32::NEG_INFINITY, 0.0, 1.0),
                        ..Light::GL_LIGHT0
                    },
                ],
                ..Lighting::default()
            },
            "lights[2].position[1]",
        ),
        (
            Lighting {
                lights: vec![Light {
                    spot_cutoff: f32::NAN,
                    ..Light::GL_LIGHT0
                }],
                ..Lighting::default()
            },
            "lights[0].spot_cutoff",
        ),
    ];
    for (lighting, path) in cases {
        let err = lighting.validate().expect_err("non-finite");
        assert_eq!(err.path(), path, "{err}");
    }
}

#[test]
fn cutoff_error_message_reads_as_the_eval_contract_says() {
    let lighting = Lighting {
        lights: vec![
            Light::GL_LIGHT0,
            Light::GL_LIGHT_OTHER,
            Light {
                spot_cutoff: 100.0,
                ..Light::GL_LIGHT_OTHER
            },
        ],
        ..Lighting::default()
    };
    let err = lighting.validate().expect_err("100 is illegal");
    assert_eq!(
        err.to_string(),
        "lights[2].spot_cutoff: 100 is outside [0, 90] and is not 180"
    );
}
