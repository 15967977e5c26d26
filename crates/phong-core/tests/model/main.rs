//! The worked examples (section 3) and every row of the hard-case table (section 5) of
//! `lighting-model.md`, each checked on the f64 reference and on the f32 batch
//! evaluator (specialised and general loops).

use glam::{DVec3, DVec4, Vec3, Vec4};
use phong_core::{
    BatchEvaluator, BatchOptions, Light, LightModel, Lighting, Material, Materials,
    ValidationError, VertexArrays, evaluate_vertex,
};

/// Colours of one vertex from all three evaluators, asserting they agree.
struct Lit {
    front: DVec4,
    secondary: DVec4,
    back: Option<DVec4>,
}

fn close(a: DVec4, b: DVec4, tol: f64) -> bool {
    (a - b).abs().max_element() <= tol || a == b
}

/// Evaluates with the reference, then checks the batch evaluator (both loop kinds,
/// clamped or not as asked) gives the same colours.
fn lit_with(lighting: &Lighting, p: [f64; 3], n: [f64; 3], clamp: bool) -> Lit {
    let mut reference = evaluate_vertex(lighting, DVec3::from(p), DVec3::from(n));
    if clamp {
        reference = reference.clamped();
    }
    let arrays =
        VertexArrays::from_vertices(&[(DVec3::from(p).as_vec3(), DVec3::from(n).as_vec3())]);
    for specialize in [true, false] {
        let options = BatchOptions {
            clamp,
            specialize,
            parallel: false,
        };
        let batch = BatchEvaluator::with_options(lighting, options).expect("valid lighting");
        let out = batch.evaluate(&arrays.batch()).expect("equal lengths");
        let got = Vec4::from(out.front(0)).as_dvec4();
        assert!(
            close(got, reference.front.primary, 2e-6),
            "batch (specialize {specialize}) front {got} != reference {}",
            reference.front.primary
        );
        if let Some(sec) = out.front_secondary(0) {
            let sec = Vec4::from(sec).as_dvec4();
            assert!(
                close(sec, reference.front.secondary, 2e-6),
                "secondary {sec} != {}",
                reference.front.secondary
            );
        }
        if let (Some(b), Some(rb)) = (out.back(0), reference.back) {
            let b = Vec4::from(b).as_dvec4();
            assert!(close(b, rb.primary, 2e-6), "back {b} != {}", rb.primary);
        }
        assert_eq!(out.back(0).is_some(), reference.back.is_some());
    }
    Lit {
        front: reference.front.primary,
        secondary: reference.front.secondary,
        back: reference.back.map(|b| b.primary),
    }
}

fn lit(lighting: &Lighting, p: [f64; 3], n: [f64; 3]) -> Lit {
    lit_with(lighting, p, n, true)
}

fn assert_rgba(got: DVec4, want: [f64; 4]) {
    let want = DVec4::from(want);
    assert!(
        close(got, want, 1e-6),
        "got {got}, want {want}, diff {}",
        got - want
    );
}

fn no_global_ambient() -> LightModel {
    LightModel {
        ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
        ..LightModel::GL_DEFAULT
    }
}

/// The lighting of section 3's fourth example (also a base for hard cases).
fn example_4_lighting() -> Lighting {
    Lighting {
        model: no_global_ambient(),
        lights: vec![Light {
            position: Vec4::new(2.0, 4.0, 7.0, 1.0),
            diffuse: Vec4::new(0.9, 0.4, 0.2, 1.0),
            ..Light::GL_LIGHT0
        }],
        ..Lighting::default()
    }
}

mod gltf_falloff;
mod hard_cases;
mod worked_examples;
