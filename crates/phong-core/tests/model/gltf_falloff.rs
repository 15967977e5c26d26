//! KHR_lights_punctual's falloff (`Falloff::Gltf`): the windowed inverse square and the
//! smooth cone.

use super::*;

fn gltf_light(range: Option<f32>, cutoff: f32, inner_cone: f32) -> Lighting {
    Lighting {
        model: no_global_ambient(),
        materials: Materials::both(Material {
            ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
            diffuse: Vec4::ONE,
            ..Material::GL_DEFAULT
        }),
        lights: vec![Light {
            position: Vec4::new(0.0, 0.0, 0.0, 1.0),
            diffuse: Vec4::splat(16.0),
            spot_cutoff: cutoff,
            // Ignored under glTF falloff:
            constant_attenuation: 5.0,
            spot_exponent: 100.0,
            falloff: phong_core::Falloff::Gltf { range, inner_cone },
            ..Light::GL_LIGHT0
        }],
        ..Lighting::default()
    }
}

#[test]
fn gltf_falloff_is_the_windowed_inverse_square() {
    // d = 2 with range 4: window 1 - (1/2)^4 = 15/16, over d^2 = 4; times colour 16.
    let l = gltf_light(Some(4.0), 180.0, 0.0);
    let c = lit_with(&l, [0.0, 0.0, -2.0], [0.0, 0.0, 1.0], false).front;
    assert_rgba(c, [3.75, 3.75, 3.75, 1.0]);
    // At and beyond the range: nothing.
    assert_rgba(
        lit(&l, [0.0, 0.0, -4.0], [0.0, 0.0, 1.0]).front,
        [0.0, 0.0, 0.0, 1.0],
    );
    assert_rgba(
        lit(&l, [0.0, 0.0, -9.0], [0.0, 0.0, 1.0]).front,
        [0.0, 0.0, 0.0, 1.0],
    );
    // No range: exact inverse square.
    let l = gltf_light(None, 180.0, 0.0);
    let c = lit_with(&l, [0.0, 0.0, -8.0], [0.0, 0.0, 1.0], false).front;
    assert_rgba(c, [0.25, 0.25, 0.25, 1.0]);
}

#[test]
fn gltf_falloff_cone_is_the_smooth_square() {
    // Inner 20, outer 40 degrees; a vertex 30 degrees off the axis at distance 1.
    let l = gltf_light(None, 40.0, 20.0);
    let a = 30f64.to_radians();
    let t = (a.cos() - 40f64.to_radians().cos())
        / (20f64.to_radians().cos() - 40f64.to_radians().cos());
    let p = [a.sin(), 0.0, -a.cos()];
    let c = lit_with(&l, p, p.map(|x| -x), false).front;
    let want = 16.0 * t * t;
    assert_rgba(c, [want, want, want, 1.0]);
    // Inside the inner cone: the full intensity; outside the outer: nothing.
    assert_rgba(
        lit_with(&l, [0.0, 0.0, -1.0], [0.0, 0.0, 1.0], false).front,
        [16.0, 16.0, 16.0, 1.0],
    );
    let b = 45f64.to_radians();
    let q = [b.sin(), 0.0, -b.cos()];
    assert_rgba(lit(&l, q, q.map(|x| -x)).front, [0.0, 0.0, 0.0, 1.0]);
}

#[test]
fn gltf_falloff_parameters_are_validated() {
    let mut l = gltf_light(Some(0.0), 40.0, 10.0);
    assert_eq!(
        l.validate().expect_err("range 0").path(),
        "lights[0].falloff.range"
    );
    l.lights[0].falloff = phong_core::Falloff::Gltf {
        range: None,
        inner_cone: 50.0,
    };
    assert_eq!(
        l.validate().expect_err("inner > cutoff").path(),
        "lights[0].falloff.inner_cone"
    );
    l.lights[0].falloff = phong_core::Falloff::Gltf {
        range: Some(3.0),
        inner_cone: 40.0,
    };
    l.validate().expect("inner = cutoff is a hard edge");
}
