//! Section 3 of `lighting-model.md`: the worked examples.

use super::*;

#[test]
fn example_1_no_light_every_default() {
    let l = Lighting::default();
    assert_rgba(
        lit(&l, [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]).front,
        [0.04, 0.04, 0.04, 1.0],
    );
}

#[test]
fn example_2_global_ambient_part() {
    let l = Lighting {
        model: LightModel {
            ambient: Vec4::new(0.4, 0.6, 0.3, 1.0),
            ..LightModel::GL_DEFAULT
        },
        materials: Materials::both(Material {
            ambient: Vec4::new(0.1, 0.3, 0.2, 1.0),
            ..Material::GL_DEFAULT
        }),
        ..Lighting::default()
    };
    assert_rgba(
        lit(&l, [0.0; 3], [0.0, 0.0, 1.0]).front,
        [0.04, 0.18, 0.06, 1.0],
    );
}

#[test]
fn example_3_light_ambient_term() {
    let l = Lighting {
        model: no_global_ambient(),
        materials: Materials::both(Material {
            ambient: Vec4::new(0.8, 0.2, 0.0, 1.0),
            ..Material::GL_DEFAULT
        }),
        lights: vec![Light {
            ambient: Vec4::new(0.2, 1.0, 0.9, 1.0),
            diffuse: Vec4::new(0.0, 0.0, 0.0, 1.0),
            specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
            ..Light::GL_LIGHT0
        }],
        ..Lighting::default()
    };
    // Facing away from the light: only the ambient term remains.
    assert_rgba(
        lit(&l, [0.0; 3], [0.0, 0.0, -1.0]).front,
        [0.16, 0.2, 0.0, 1.0],
    );
}

#[test]
fn example_4_diffuse_term() {
    let l = example_4_lighting();
    assert_rgba(
        lit(&l, [2.0, 4.0, 3.0], [0.0, 0.0, 1.0]).front,
        [0.72, 0.32, 0.16, 1.0],
    );
}
