//! Section 5 of `lighting-model.md`: every row of the hard-case table.

use super::*;

#[test]
fn zero_to_the_zero_is_one_for_shininess() {
    // Shininess 0 with n.H = 0 and n.L > 0: the specular factor is 0^0 = 1.
    let l = Lighting {
        model: no_global_ambient(),
        materials: Materials::both(Material {
            diffuse: Vec4::new(0.0, 0.0, 0.0, 1.0),
            specular: Vec4::new(0.5, 0.25, 0.125, 1.0),
            shininess: 0.0,
            ..Material::GL_DEFAULT
        }),
        lights: vec![Light {
            position: Vec4::new(1.0, 0.0, 0.0, 0.0),
            ..Light::GL_LIGHT0
        }],
        normalize: true,
    };
    let s = 0.5f64.sqrt();
    let c = lit(&l, [0.0; 3], [s, 0.0, -s]);
    assert_rgba(c.front, [0.5, 0.25, 0.125, 1.0]);
    // ...but n.L > 0 is still needed: facing away, no specular.
    let c = lit(&l, [0.0; 3], [-1.0, 0.0, 0.0]);
    assert_rgba(c.front, [0.0, 0.0, 0.0, 1.0]);
}

/// A spot at the origin pointing down -z with the given cutoff and exponent.
fn spot_at_origin(cutoff: f32, exponent: f32) -> Lighting {
    Lighting {
        model: no_global_ambient(),
        materials: Materials::both(Material {
            ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
            diffuse: Vec4::ONE,
            ..Material::GL_DEFAULT
        }),
        lights: vec![Light {
            position: Vec4::new(0.0, 0.0, 0.0, 1.0),
            spot_direction: Vec3::new(0.0, 0.0, -1.0),
            spot_cutoff: cutoff,
            spot_exponent: exponent,
            ..Light::GL_LIGHT0
        }],
        ..Lighting::default()
    }
}

#[test]
fn vertex_exactly_on_the_cone_edge_is_inside_and_zero_to_the_zero_is_one() {
    // Cutoff 90: the vertex (1, 0, 0) sees c = 0 = cos(90) exactly; exponent 0 gives 0^0 = 1.
    let l = spot_at_origin(90.0, 0.0);
    assert_rgba(
        lit(&l, [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]).front,
        [1.0, 1.0, 1.0, 1.0],
    );
    // Just behind the edge: dark.
    assert_rgba(
        lit(&l, [1.0, 0.0, 1e-3], [-1.0, 0.0, 0.0]).front,
        [0.0, 0.0, 0.0, 1.0],
    );
    // With exponent 2 the edge is still inside, but its factor is 0^2 = 0.
    let l = spot_at_origin(90.0, 2.0);
    assert_rgba(
        lit(&l, [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]).front,
        [0.0, 0.0, 0.0, 1.0],
    );
}

#[test]
fn spot_cutoff_zero_lights_only_the_axis() {
    let l = spot_at_origin(0.0, 0.0);
    assert_rgba(
        lit(&l, [0.0, 0.0, -5.0], [0.0, 0.0, 1.0]).front,
        [1.0, 1.0, 1.0, 1.0],
    );
    // 0.002 rad off the axis: dark. (Much closer, cos(angle) rounds to 1 in f32, so
    // only the f64 reference can tell.)
    assert_rgba(
        lit(&l, [1e-2, 0.0, -5.0], [0.0, 0.0, 1.0]).front,
        [0.0, 0.0, 0.0, 1.0],
    );
    let near = evaluate_vertex(&l, DVec3::new(1e-6, 0.0, -5.0), DVec3::Z).clamped();
    assert_rgba(near.front.primary, [0.0, 0.0, 0.0, 1.0]);
}

#[test]
fn spot_cutoff_180_ignores_the_exponent() {
    let l = spot_at_origin(180.0, 128.0);
    // Far off the (irrelevant) axis, behind the light: factor 1.
    assert_rgba(
        lit(&l, [0.0, 0.0, 5.0], [0.0, 0.0, -1.0]).front,
        [1.0, 1.0, 1.0, 1.0],
    );
}

#[test]
fn spot_exponent_shapes_the_cone() {
    // 60 degrees off-axis inside a 70 degree cone: factor cos(60)^3 = 1/8.
    let l = spot_at_origin(70.0, 3.0);
    let dir = [60f64.to_radians().sin(), 0.0, -60f64.to_radians().cos()];
    let c = lit(&l, dir, dir.map(|x| -x));
    assert_rgba(c.front, [0.125, 0.125, 0.125, 1.0]);
}

#[test]
fn facing_away_keeps_only_the_light_ambient_term() {
    let l = Lighting {
        model: no_global_ambient(),
        materials: Materials::both(Material {
            specular: Vec4::ONE,
            shininess: 5.0,
            ..Material::GL_DEFAULT
        }),
        lights: vec![Light {
            ambient: Vec4::new(0.5, 0.25, 1.0, 1.0),
            ..Light::GL_LIGHT0
        }],
        ..Lighting::default()
    };
    // Light 0 shines from +z; n.L = -1 and n.L = 0 both give ambient only (0.2 material ambient).
    for n in [[0.0, 0.0, -1.0], [1.0, 0.0, 0.0]] {
        assert_rgba(lit(&l, [0.0; 3], n).front, [0.1, 0.05, 0.2, 1.0]);
    }
}

#[test]
fn zero_length_normal_keeps_emission_and_ambient() {
    for normalize in [false, true] {
        let l = Lighting {
            materials: Materials::both(Material {
                emission: Vec4::new(0.1, 0.0, 0.0, 1.0),
                specular: Vec4::ONE,
                ..Material::GL_DEFAULT
            }),
            lights: vec![Light {
                ambient: Vec4::new(0.5, 0.5, 0.5, 1.0),
                ..Light::GL_LIGHT0
            }],
            normalize,
            ..Lighting::default()
        };
        // 0.1 emission + 0.04 global + 0.1 light ambient.
        assert_rgba(lit(&l, [0.0; 3], [0.0; 3]).front, [0.24, 0.14, 0.14, 1.0]);
    }
}

#[test]
fn undefined_halfway_vector_gives_no_specular() {
    // Directional light from -z, viewer at infinity along +z: L + Obs = 0.
    let l = Lighting {
        model: no_global_ambient(),
        materials: Materials::both(Material {
            diffuse: Vec4::new(0.5, 0.5, 0.5, 1.0),
            specular: Vec4::ONE,
            shininess: 10.0,
            ..Material::GL_DEFAULT
        }),
        lights: vec![Light {
            position: Vec4::new(0.0, 0.0, -1.0, 0.0),
            ..Light::GL_LIGHT0
        }],
        ..Lighting::default()
    };
    assert_rgba(
        lit(&l, [0.0; 3], [0.0, 0.0, -1.0]).front,
        [0.5, 0.5, 0.5, 1.0],
    );
}

#[test]
fn vertex_at_the_eye_with_local_viewer_gives_no_specular() {
    let l = Lighting {
        model: LightModel {
            local_viewer: true,
            ..no_global_ambient()
        },
        materials: Materials::both(Material {
            diffuse: Vec4::new(0.0, 0.0, 0.0, 1.0),
            specular: Vec4::ONE,
            shininess: 1.0,
            ..Material::GL_DEFAULT
        }),
        lights: vec![Light::GL_LIGHT0],
        ..Lighting::default()
    };
    assert_rgba(
        lit(&l, [0.0; 3], [0.0, 0.0, 1.0]).front,
        [0.0, 0.0, 0.0, 1.0],
    );
    // Elsewhere it is there: vertex on the -z axis, normal +z, light from +z, eye at +z.
    assert_rgba(
        lit(&l, [0.0, 0.0, -2.0], [0.0, 0.0, 1.0]).front,
        [1.0, 1.0, 1.0, 1.0],
    );
}

fn light_at_vertex(a0: f32, a1: f32, ambient: Vec4) -> Lighting {
    Lighting {
        model: no_global_ambient(),
        materials: Materials::both(Material {
            ambient: Vec4::ONE,
            specular: Vec4::ONE,
            ..Material::GL_DEFAULT
        }),
        lights: vec![Light {
            position: Vec4::new(1.0, 2.0, 3.0, 1.0),
            ambient,
            constant_attenuation: a0,
            linear_attenuation: a1,
            spot_cutoff: 45.0,
            ..Light::GL_LIGHT0
        }],
        ..Lighting::default()
    }
}

#[test]
fn vertex_at_a_positional_light() {
    // No diffuse, no specular; the ambient term attenuated by 1/a0 (and the spot apex counts as inside).
    let l = light_at_vertex(2.0, 0.0, Vec4::new(0.5, 0.25, 0.0, 1.0));
    assert_rgba(
        lit(&l, [1.0, 2.0, 3.0], [0.0, 0.0, 1.0]).front,
        [0.25, 0.125, 0.0, 1.0],
    );
    // a0 = 0: a positive component saturates, a zero one stays 0, never NaN.
    let l = light_at_vertex(0.0, 1.0, Vec4::new(0.5, 0.0, 0.25, 1.0));
    assert_rgba(
        lit(&l, [1.0, 2.0, 3.0], [0.0, 0.0, 1.0]).front,
        [1.0, 0.0, 1.0, 1.0],
    );
    let unclamped = lit_with(&l, [1.0, 2.0, 3.0], [0.0, 0.0, 1.0], false).front;
    assert_eq!(
        unclamped.to_array(),
        [f64::INFINITY, 0.0, f64::INFINITY, 1.0]
    );
}

#[test]
fn all_attenuation_coefficients_zero_saturates_without_nan() {
    let l = Lighting {
        model: no_global_ambient(),
        lights: vec![Light {
            position: Vec4::new(0.0, 0.0, 5.0, 1.0),
            diffuse: Vec4::new(1.0, 0.0, 0.0, 1.0),
            constant_attenuation: 0.0,
            ..Light::GL_LIGHT0
        }],
        ..Lighting::default()
    };
    assert_rgba(
        lit(&l, [0.0; 3], [0.0, 0.0, 1.0]).front,
        [1.0, 0.0, 0.0, 1.0],
    );
}

#[test]
fn attenuation_on_a_directional_light_is_ignored() {
    let l = Lighting {
        model: no_global_ambient(),
        lights: vec![Light {
            position: Vec4::new(0.0, 0.0, 3.0, 0.0),
            diffuse: Vec4::new(0.5, 0.5, 0.5, 1.0),
            constant_attenuation: 7.0,
            linear_attenuation: 3.0,
            quadratic_attenuation: 2.0,
            ..Light::GL_LIGHT0
        }],
        ..Lighting::default()
    };
    assert_rgba(
        lit(&l, [0.0, 0.0, -100.0], [0.0, 0.0, 1.0]).front,
        [0.4, 0.4, 0.4, 1.0],
    );
}

#[test]
fn attenuation_falls_with_distance() {
    let mut l = example_4_lighting();
    l.lights[0].constant_attenuation = 1.0;
    l.lights[0].linear_attenuation = 0.5;
    l.lights[0].quadratic_attenuation = 0.25;
    // d = 4: 1 / (1 + 2 + 4) = 1/7.
    let c = lit(&l, [2.0, 4.0, 3.0], [0.0, 0.0, 1.0]).front;
    assert_rgba(c, [0.72 / 7.0, 0.32 / 7.0, 0.16 / 7.0, 1.0]);
}

#[test]
fn light_position_with_w_other_than_one_is_divided() {
    let mut l = example_4_lighting();
    l.lights[0].position = Vec4::new(4.0, 8.0, 14.0, 2.0);
    assert_rgba(
        lit(&l, [2.0, 4.0, 3.0], [0.0, 0.0, 1.0]).front,
        [0.72, 0.32, 0.16, 1.0],
    );
    l.lights[0].position = Vec4::new(-2.0, -4.0, -7.0, -1.0);
    assert_rgba(
        lit(&l, [2.0, 4.0, 3.0], [0.0, 0.0, 1.0]).front,
        [0.72, 0.32, 0.16, 1.0],
    );
}

#[test]
fn zero_spot_direction_with_a_cone_is_an_error_naming_the_light() {
    let mut l = spot_at_origin(30.0, 1.0);
    l.lights.insert(0, Light::GL_LIGHT0);
    l.lights[1].spot_direction = Vec3::ZERO;
    let err = l.validate().expect_err("zero spot direction");
    assert!(matches!(err, ValidationError::ZeroSpotDirection { .. }));
    assert_eq!(err.path(), "lights[1].spot_direction");
    // Without a cone the direction is unused and zero is fine.
    l.lights[1].spot_cutoff = 180.0;
    l.validate().expect("cutoff 180 ignores the direction");
}

#[test]
fn colours_out_of_range_are_accepted_and_clamped() {
    let l = Lighting {
        model: no_global_ambient(),
        materials: Materials::both(Material {
            emission: Vec4::new(-3.0, 0.5, 2.0, 1.0),
            ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
            diffuse: Vec4::new(0.0, 0.0, 0.0, 1.0),
            ..Material::GL_DEFAULT
        }),
        lights: vec![Light {
            diffuse: Vec4::new(-1.0, 5.0, 0.0, 1.0),
            ..Light::GL_LIGHT0
        }],
        ..Lighting::default()
    };
    assert_rgba(
        lit(&l, [0.0; 3], [0.0, 0.0, 1.0]).front,
        [0.0, 0.5, 1.0, 1.0],
    );
    let raw = lit_with(&l, [0.0; 3], [0.0, 0.0, 1.0], false).front;
    assert_rgba(raw, [-3.0, 0.5, 2.0, 1.0]);
}

#[test]
fn more_than_eight_lights_all_count() {
    let lights: Vec<Light> = (0..20)
        .map(|i| Light {
            position: Vec4::new(0.0, 0.0, 1.0, 0.0),
            diffuse: Vec4::new(0.01, 0.02, 0.03, 1.0),
            ..Light::gl_default(i)
        })
        .collect();
    let l = Lighting {
        model: no_global_ambient(),
        materials: Materials::both(Material {
            diffuse: Vec4::ONE,
            ..Material::GL_DEFAULT
        }),
        lights,
        ..Lighting::default()
    };
    assert_rgba(
        lit(&l, [0.0; 3], [0.0, 0.0, 1.0]).front,
        [0.2, 0.4, 0.6, 1.0],
    );
}

#[test]
fn light_zero_defaults_differ_from_the_others() {
    assert_eq!(Light::gl_default(0).diffuse, Vec4::ONE);
    assert_eq!(Light::gl_default(0).specular, Vec4::ONE);
    for i in 1..10 {
        assert_eq!(Light::gl_default(i).diffuse, Vec4::new(0.0, 0.0, 0.0, 1.0));
        assert_eq!(Light::gl_default(i).specular, Vec4::new(0.0, 0.0, 0.0, 1.0));
    }
}

#[test]
fn two_sided_lighting_uses_the_back_material_and_negated_normal() {
    let l = Lighting {
        model: LightModel {
            two_side: true,
            ..no_global_ambient()
        },
        materials: Materials {
            front: Material {
                diffuse: Vec4::new(1.0, 0.0, 0.0, 0.5),
                ..Material::GL_DEFAULT
            },
            back: Material {
                diffuse: Vec4::new(0.0, 0.0, 1.0, 0.25),
                ..Material::GL_DEFAULT
            },
        },
        lights: vec![Light::GL_LIGHT0],
        ..Lighting::default()
    };
    // Normal facing away from the light: the front is dark, the back is lit.
    let c = lit(&l, [0.0; 3], [0.0, 0.0, -1.0]);
    assert_rgba(c.front, [0.0, 0.0, 0.0, 0.5]);
    assert_rgba(c.back.expect("two-sided"), [0.0, 0.0, 1.0, 0.25]);
}

#[test]
fn separate_specular_goes_to_the_secondary_colour() {
    let mut l = Lighting {
        model: no_global_ambient(),
        materials: Materials::both(Material {
            diffuse: Vec4::new(0.5, 0.5, 0.5, 1.0),
            specular: Vec4::new(0.25, 0.25, 0.25, 1.0),
            shininess: 8.0,
            ..Material::GL_DEFAULT
        }),
        lights: vec![Light::GL_LIGHT0],
        ..Lighting::default()
    };
    // Normal along the light and the viewer: n.H = 1.
    let single = lit(&l, [0.0; 3], [0.0, 0.0, 1.0]);
    assert_rgba(single.front, [0.75, 0.75, 0.75, 1.0]);
    assert_rgba(single.secondary, [0.0, 0.0, 0.0, 0.0]);
    l.model.separate_specular = true;
    let separate = lit(&l, [0.0; 3], [0.0, 0.0, 1.0]);
    assert_rgba(separate.front, [0.5, 0.5, 0.5, 1.0]);
    assert_rgba(separate.secondary, [0.25, 0.25, 0.25, 0.0]);
}

#[test]
fn directional_spot_light_uses_its_constant_cone_factor() {
    // Light from +z with its spot axis 60 degrees off -z: c = cos(60) for every vertex.
    let axis = Vec3::new(60f32.to_radians().sin(), 0.0, -60f32.to_radians().cos());
    let mut l = Lighting {
        model: no_global_ambient(),
        materials: Materials::both(Material {
            diffuse: Vec4::ONE,
            ..Material::GL_DEFAULT
        }),
        lights: vec![Light {
            spot_direction: axis,
            spot_cutoff: 70.0,
            spot_exponent: 1.0,
            ..Light::GL_LIGHT0
        }],
        ..Lighting::default()
    };
    assert_rgba(
        lit(&l, [3.0, 1.0, -2.0], [0.0, 0.0, 1.0]).front,
        [0.5, 0.5, 0.5, 1.0],
    );
    l.lights[0].spot_cutoff = 50.0;
    assert_rgba(
        lit(&l, [3.0, 1.0, -2.0], [0.0, 0.0, 1.0]).front,
        [0.0, 0.0, 0.0, 1.0],
    );
}
