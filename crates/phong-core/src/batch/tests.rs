use super::*;
use crate::params::Light;

#[test]
fn whole_powers_by_squaring_match_f64() {
    for k in 0..=128u32 {
        let mut values = [0.0f32; BLOCK];
        for (i, v) in values.iter_mut().enumerate() {
            *v = i as f32 / (BLOCK - 1) as f32;
        }
        let inputs = values;
        pow_block::<true>(&mut values, PowerPlan::new(k as f32));
        for (x, got) in inputs.iter().zip(values) {
            let exact = f64::from(*x).powi(k as i32);
            // Squaring doubles the relative error it is given and adds one rounding,
            // so x^k carries about k roundings (the conditioning of x^k itself);
            // values below 2^-60 flush to 0.
            let bound = (k as f64 + 8.0) * f64::from(f32::EPSILON) * exact;
            assert!(
                (f64::from(got) - exact).abs() <= bound.max(2f64.powi(-60)),
                "{x}^{k} = {got}, exact {exact}"
            );
        }
    }
}

/// A block holding a coordinate too large for f32, or a NaN, is evaluated by the
/// f64 reference (NaN is caught by the integer maximum too); the other blocks keep
/// the fast loops and agree with the reference within the batch bound.
#[test]
fn unsafe_coordinates_send_their_block_to_the_reference() {
    // A point light, a spot and a directional light over vertices spread in a box,
    // with unit normals.
    let point = Light {
        position: glam::Vec4::new(2.0, 0.5, 0.5, 1.0),
        specular: glam::Vec4::new(0.6, 0.6, 0.6, 1.0),
        linear_attenuation: 0.1,
        ..Light::gl_default(0)
    };
    let spot = Light {
        position: glam::Vec4::new(-1.0, 1.5, 0.5, 1.0),
        spot_direction: Vec3::new(0.4, -0.6, -1.0),
        spot_cutoff: 45.0,
        spot_exponent: 10.0,
        ..point
    };
    let directional = Light {
        position: glam::Vec4::new(0.3, 0.8, 0.5, 0.0),
        ..point
    };
    let lighting = Lighting {
        lights: vec![point, spot, directional],
        materials: crate::Materials::both(Material {
            specular: glam::Vec4::new(0.5, 0.5, 0.5, 1.0),
            shininess: 32.0,
            ..Material::default()
        }),
        ..Lighting::default()
    };
    let evaluator = BatchEvaluator::new(&lighting).expect("legal");
    let vertices: Vec<(Vec3, Vec3)> = (0..3 * BLOCK)
        .map(|i| {
            let t = i as f32 * 0.618_034;
            let p = Vec3::new(t.sin(), (2.0 * t).cos(), -2.0 + (3.0 * t).sin());
            let n = Vec3::new((5.0 * t).cos(), (7.0 * t).sin(), 1.0).normalize();
            (p, n)
        })
        .collect();
    let mut arrays = VertexArrays::from_vertices(&vertices);
    for (at, value) in [(BLOCK + 5, 2e18f32), (2 * BLOCK + 9, f32::NAN)] {
        arrays.positions[1][at] = value;
    }
    let out = evaluator.evaluate(&arrays.batch()).expect("lengths");
    for i in 0..3 * BLOCK {
        let (p, n) = arrays.vertex(i);
        let expected = reference::evaluate_vertex(&lighting, p.as_dvec3(), n.as_dvec3())
            .clamped()
            .front
            .primary
            .as_vec4()
            .to_array();
        let got = out.front(i);
        if i < BLOCK {
            for (g, e) in got.iter().zip(expected) {
                assert!((g - e).abs() < 1e-5, "vertex {i}: {got:?} vs {expected:?}");
            }
        } else {
            // Bit for bit what the reference gives (NaN sums clamp to 0).
            let reference_only = {
                let mut c = [0.0; 4];
                evaluator.reference_block(&arrays.batch(), i, 1, std::slice::from_mut(&mut c));
                c
            };
            assert_eq!(got, reference_only, "vertex {i}");
            assert!(got.iter().all(|c| c.is_finite()), "vertex {i}: {got:?}");
        }
    }
}

#[test]
fn power_plans() {
    assert_eq!(PowerPlan::new(16.0), PowerPlan::Integer(16));
    assert_eq!(PowerPlan::new(0.0), PowerPlan::Integer(0));
    assert_eq!(PowerPlan::new(12.5), PowerPlan::General(12.5));
    // 0^0 = 1 on the whole-exponent path too.
    let mut zeros = [0.0f32; BLOCK];
    pow_block::<false>(&mut zeros, PowerPlan::Integer(0));
    assert!(zeros.iter().all(|&v| v == 1.0));
}
