//! One test per mapping branch, on the tiny fixtures of `assets/fixtures/` (written by
//! `tools/make_fixtures.py`).

use std::path::PathBuf;

use glam::{Vec3, Vec4};
use phong_gltf::{Import, ImportError, ImportOptions, import_file};
use phong_scene::exposure::{Exposure, ExposureRule};
use phong_scene::mapping::{MappingChoice, MaterialFit};
use phong_scene::{AlphaMode, MaterialSource};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/fixtures")
        .join(format!("{name}.gltf"))
}

fn load(name: &str) -> Import {
    load_with(name, &ImportOptions::default())
}

fn load_with(name: &str, options: &ImportOptions) -> Import {
    import_file(&fixture(name), options).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The import options of the radiance mapping (`--material-fit radiance`).
fn radiance() -> ImportOptions {
    ImportOptions {
        material_fit: MaterialFit::Radiance,
        ..ImportOptions::default()
    }
}

fn close(a: Vec4, b: Vec4) -> bool {
    (a - b).abs().max_element() < 1e-5
}

#[test]
fn dielectric_keeps_its_colour_and_gets_a_grey_fitted_specular() {
    let import = load("mr_dielectric");
    let m = &import.scene.materials[0];
    let gl = m.phong.front;
    assert!(close(gl.diffuse, Vec4::new(0.8, 0.4, 0.2, 1.0)), "{gl:?}");
    assert_eq!(gl.ambient.truncate(), gl.diffuse.truncate());
    assert!(
        gl.specular.x == gl.specular.y && gl.specular.y == gl.specular.z && gl.specular.x > 0.0
    );
    let errors = m.mapping_error.expect("measured");
    assert!(errors.fitted.rms <= errors.closed_form.rms);
    assert!(errors.closed_form.rms < errors.assimp.rms);
    // The default fits the displayed colour, and is the closest there.
    assert_eq!(errors.used, MappingChoice::Displayed);
    for other in [errors.closed_form, errors.fitted, errors.assimp] {
        assert!(errors.displayed.displayed_rms <= other.displayed_rms + 1e-12);
    }
    // The radiance option takes the radiance fit.
    let radiance = load_with("mr_dielectric", &radiance());
    let e = radiance.scene.materials[0].mapping_error.expect("measured");
    assert_eq!(e.used, MappingChoice::Fitted);
    assert_eq!(e.of_used(), errors.fitted);
    assert!(matches!(
        m.source,
        MaterialSource::MetallicRoughness {
            metallic: 0.0,
            roughness: 0.5,
            ..
        }
    ));
    gl.validate().expect("legal");
}

#[test]
fn metal_has_no_diffuse_and_a_specular_in_its_colour() {
    let gl = load("mr_metal").scene.materials[0].phong.front;
    assert_eq!(gl.diffuse.truncate(), Vec3::ZERO);
    let s = gl.specular.truncate();
    assert!(
        (s / s.x - Vec3::new(1.0, 0.7 / 0.9, 0.3 / 0.9))
            .abs()
            .max_element()
            < 1e-4,
        "{s}"
    );
}

#[test]
fn a_very_smooth_surface_stays_within_gl_shininess() {
    let import = load("mr_smooth");
    let m = &import.scene.materials[0];
    assert!((0.0..=128.0).contains(&m.phong.front.shininess));
    // The closed form's exponent (about 3.2e5) would be clamped; the fit needs no clamp.
    assert!(phong_scene::mapping::shininess_from_roughness(0.05) > 1e5);
}

#[test]
fn specular_glossiness_maps_its_factors_directly() {
    let displayed = load("spec_gloss");
    let e = displayed.scene.materials[0]
        .mapping_error
        .expect("measured");
    assert_eq!(e.used, MappingChoice::Displayed);
    assert!(e.displayed.displayed_rms <= e.closed_form.displayed_rms + 1e-12);
    let import = load_with("spec_gloss", &radiance());
    let gl = import.scene.materials[0].phong.front;
    // The extension's c_diff = diffuse (1 - max(specular)) = (0.5, 0.6, 0.7) * 0.8.
    assert!(close(gl.diffuse, Vec4::new(0.4, 0.48, 0.56, 1.0)), "{gl:?}");
    // Roughness 1 - 0.5: shininess 30, specular 0.2 * (30 + 2) / 8.
    assert_eq!(gl.shininess, 30.0);
    assert!(close(gl.specular, Vec4::new(0.8, 0.8, 0.8, 1.0)), "{gl:?}");
    // Its error against the extension's own BRDF is measured too; the direct mapping is kept.
    let errors = import.scene.materials[0].mapping_error.expect("measured");
    assert_eq!(errors.used, MappingChoice::ClosedForm);
    assert!(errors.closed_form.rms > 0.0 && errors.fitted.rms <= errors.closed_form.rms);
}

#[test]
fn unlit_is_emission_with_lighting_off() {
    let import = load("unlit");
    let m = &import.scene.materials[0];
    assert!(!m.lit);
    assert!(close(m.phong.front.emission, Vec4::new(0.1, 0.2, 0.3, 1.0)));
    assert_eq!(m.phong.front.diffuse, Vec4::new(0.0, 0.0, 0.0, 0.5));
}

#[test]
fn emissive_strength_scales_the_emission() {
    let gl = load("emissive_strength").scene.materials[0].phong.front;
    assert!(close(gl.emission, Vec4::new(4.0, 2.0, 0.0, 1.0)), "{gl:?}");
}

#[test]
fn alpha_modes_and_double_sided_are_kept() {
    let mask = &load("alpha_mask").scene.materials[0];
    assert_eq!(mask.alpha, AlphaMode::Mask { cutoff: 0.3 });
    assert!(mask.double_sided);
    assert_eq!(mask.phong.front.diffuse.w, 0.25);
    let blend = &load("alpha_blend").scene.materials[0];
    assert_eq!(blend.alpha, AlphaMode::Blend);
    assert!(!blend.double_sided);
}

#[test]
fn texture_transform_and_its_tex_coord_override_are_kept() {
    let import = load("texture_transform");
    let scene = &import.scene;
    let t = scene.materials[0]
        .textures
        .base_color
        .expect("base colour texture");
    assert_eq!(
        t.tex_coord, 1,
        "KHR_texture_transform's texCoord overrides the texture's"
    );
    let tr = t.transform.expect("transform");
    assert_eq!(
        (tr.offset, tr.rotation, tr.scale),
        ([0.5, 0.0], 0.25, [2.0, 2.0])
    );
    assert_eq!(t.color_space, phong_scene::ColorSpace::Srgb);
    let image = &scene.images[t.image];
    assert_eq!((image.width, image.height), (2, 2));
    assert_eq!(&image.rgba8[..4], &[255, 0, 0, 255]);
    assert_eq!(scene.meshes[0].primitives[0].tex_coords.len(), 2);
}

#[test]
fn unknown_material_extensions_are_named_in_a_warning() {
    let import = load("ignored_extension");
    assert!(
        import
            .report
            .warnings
            .iter()
            .any(|w| w.contains("KHR_materials_clearcoat")),
        "{:?}",
        import.report.warnings
    );
}

#[test]
fn a_required_unknown_extension_is_rejected_by_name() {
    match import_file(&fixture("required_unknown"), &ImportOptions::default()) {
        Err(ImportError::UnsupportedExtension(name)) => {
            assert_eq!(name, "KHR_draco_mesh_compression")
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
}

#[test]
fn punctual_lights_map_to_gl_lights() {
    let import = load_with(
        "lights",
        &ImportOptions {
            exposure: Exposure::Fixed(1.0),
            ..ImportOptions::default()
        },
    );
    assert_eq!(import.report.exposure.rule, ExposureRule::Requested);
    let lights = &import.scene.lights;
    assert_eq!(lights.len(), 4);
    // Directional: towards the light (+y), scale ignored, colour times intensity.
    let sun = &lights[0].gl;
    assert!(
        close(sun.position, Vec4::new(0.0, 1.0, 0.0, 0.0)),
        "{sun:?}"
    );
    assert!(close(sun.diffuse, Vec4::new(2.0, 1.0, 0.5, 1.0)));
    // Point: at its node, inverse square, culled at its range with the error reported.
    let bulb = &lights[1];
    assert_eq!(bulb.gl.position, Vec4::new(1.0, 2.0, 3.0, 1.0));
    assert_eq!(
        (
            bulb.gl.constant_attenuation,
            bulb.gl.linear_attenuation,
            bulb.gl.quadratic_attenuation
        ),
        (1e-4, 0.0, 1.0)
    );
    assert_eq!(bulb.cull_range(), Some(5.0));
    assert!(
        import
            .report
            .warnings
            .iter()
            .any(|w| w.contains("light 1: range 5"))
    );
    assert!(import.report.light_fits[1].range_max > 0.9);
    // Hard-edged spot: exponent 0, cutoff the outer angle, pointing down its node's -z.
    let hard = &lights[2].gl;
    assert_eq!(hard.spot_exponent, 0.0);
    assert!((hard.spot_cutoff - 0.5f32.to_degrees()).abs() < 1e-4);
    assert!(
        (hard.spot_direction - Vec3::new(0.0, -1.0, 0.0))
            .abs()
            .max_element()
            < 1e-6
    );
    // Smooth spot: a fitted exponent, its errors reported; scale does not touch the cone.
    let soft = &lights[3];
    assert!(soft.gl.spot_exponent > 0.0);
    assert!((soft.gl.spot_cutoff - 0.8f32.to_degrees()).abs() < 1e-4);
    assert!((soft.gl.spot_direction - Vec3::NEG_Z).abs().max_element() < 1e-6);
    let fit = import.report.light_fits[3];
    assert!(fit.cone_rms > 0.0 && fit.cone_rms < 0.2 && fit.cone_max >= fit.cone_rms);
    for light in lights {
        light.gl.validate().expect("legal GL light");
    }
}

#[test]
fn the_exact_gltf_falloff_switch_keeps_khr_range_and_cone() {
    let options = ImportOptions {
        gltf_falloff: true,
        ..ImportOptions::default()
    };
    let import = import_file(&fixture("lights"), &options).expect("imports");
    let lights = &import.scene.lights;
    assert_eq!(
        lights[0].gl.falloff,
        phong_core::Falloff::Gl,
        "directional lights have no falloff"
    );
    assert_eq!(
        lights[1].gl.falloff,
        phong_core::Falloff::Gltf {
            range: Some(5.0),
            inner_cone: 0.0
        }
    );
    match lights[2].gl.falloff {
        phong_core::Falloff::Gltf {
            range: None,
            inner_cone,
        } => assert!((inner_cone - 0.5f32.to_degrees()).abs() < 1e-4),
        other => panic!("{other:?}"),
    }
    for light in lights {
        light.gl.validate().expect("legal");
    }
    // Off by default.
    assert!(
        load("lights")
            .scene
            .lights
            .iter()
            .all(|l| l.gl.falloff == phong_core::Falloff::Gl)
    );
}

/// By default the brightest light at the scene's centre sets the exposure, and the GL
/// colours are the KHR ones times it, exactly.
#[test]
fn the_default_exposure_keys_on_the_brightest_light() {
    let fixed = load_with(
        "lights",
        &ImportOptions {
            exposure: Exposure::Fixed(1.0),
            ..ImportOptions::default()
        },
    );
    let auto = load("lights");
    let used = auto.report.exposure;
    let ExposureRule::Auto { key } = used.rule else {
        panic!("{used:?}");
    };
    assert!(key.illuminance_lux > 0.0);
    assert!(
        (f64::from(used.value) * key.illuminance_lux - phong_scene::exposure::KEY_DISPLAY_LEVEL)
            .abs()
            < 1e-6
    );
    assert_eq!(auto.scene.exposure, used.value);
    for (a, f) in auto.scene.lights.iter().zip(&fixed.scene.lights) {
        assert_eq!(
            a.gl.diffuse.truncate(),
            f.gl.diffuse.truncate() * used.value
        );
    }
}

/// An image no material uses is named in a warning; the used one is not.
#[test]
fn an_image_no_material_uses_is_named_in_a_warning() {
    let text = std::fs::read_to_string(fixture("texture_transform")).expect("fixture");
    let mut json: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    let image = json["images"][0].clone();
    let mut spare = image.clone();
    spare["name"] = "left behind".into();
    json["images"] = serde_json::json!([image, spare]);
    let bytes = serde_json::to_vec(&json).expect("JSON");
    let import = phong_gltf::import_slice(&bytes, None, &ImportOptions::default()).expect("loads");
    let unused: Vec<&String> = import
        .report
        .warnings
        .iter()
        .filter(|w| w.contains("used by no material"))
        .collect();
    assert_eq!(
        unused,
        ["image 1 (left behind) is used by no material"],
        "{:?}",
        import.report.warnings
    );
    assert!(
        !load("texture_transform")
            .report
            .warnings
            .iter()
            .any(|w| w.contains("used by no material"))
    );
}
