//! What `phong convert` writes to glTF comes back through the importer: the shadow plane,
//! the light model, the exposure and the edited GL lights, whether they cast shadows
//! too (in `extras.phong`), through
//! both `.gltf` and `.glb`, and through phong's scene JSON.

use glam::DVec4;
use phong_gltf::{ImportOptions, import_file};

/// The bundled fixture with lights, its shadow plane and a light edited away from what
/// the importer maps.
fn edited_scene() -> phong_scene::Scene {
    let fixture = phong_test_support::repo_root().join("assets/fixtures/lights.gltf");
    let mut scene = import_file(&fixture, &ImportOptions::default())
        .expect("the fixture imports")
        .scene;
    scene.shadow_plane = DVec4::new(0.0, 0.0, 1.0, 2.0);
    scene.light_model = Some(phong_core::LightModel {
        ambient: glam::Vec4::new(0.1, 0.05, 0.0, 1.0),
        local_viewer: true,
        two_side: true,
        separate_specular: true,
    });
    let light = scene.lights.first_mut().expect("the fixture has lights");
    light.gl.diffuse = glam::Vec4::new(0.25, 0.5, 0.75, 1.0);
    light.casts_shadows = false;
    scene
}

#[test]
fn shadow_plane_light_model_and_edited_lights_survive_gltf_glb_and_json() {
    let scene = edited_scene();
    let dir = phong_test_support::temp_dir("convert-round-trip");
    for name in ["scene.gltf", "scene.glb", "scene.json"] {
        let out = dir.join(name);
        phong_convert::convert(&scene, &[], &out, false).expect("converts");
        let back = phong_gltf::open_scene(&out, &ImportOptions::default())
            .unwrap_or_else(|e| panic!("{name} imports: {e}"));
        assert_eq!(back.scene.shadow_plane, scene.shadow_plane, "{name}");
        assert_eq!(back.scene.light_model, scene.light_model, "{name}");
        assert_eq!(back.scene.exposure, scene.exposure, "{name}");
        assert_eq!(
            back.report.exposure.rule,
            phong_scene::exposure::ExposureRule::Saved,
            "{name}"
        );
        assert_eq!(back.scene.lights.len(), scene.lights.len(), "{name}");
        for (a, b) in back.scene.lights.iter().zip(&scene.lights) {
            assert_eq!(a.gl, b.gl, "{name}");
            assert_eq!(a.casts_shadows, b.casts_shadows, "{name}");
        }
        let report = phong_gltf::inspect::InspectReport::new(&back).to_text();
        assert!(report.contains("(casts no shadow)"), "{name}: {report}");
    }
    let _ = std::fs::remove_dir_all(dir);
}

/// A saved plane that is not one (a zero normal) falls back to the ground plane, and a
/// light model that is not legal (a NaN ambient, written as null) is ignored, each with
/// a warning naming the field.
#[test]
fn unusable_saved_values_fall_back_with_a_warning() {
    let mut scene = edited_scene();
    scene.shadow_plane = DVec4::new(0.0, 0.0, 0.0, 1.0);
    scene.light_model = Some(phong_core::LightModel {
        ambient: glam::Vec4::NAN,
        ..phong_core::LightModel::GL_DEFAULT
    });
    let dir = phong_test_support::temp_dir("convert-bad-plane");
    let out = dir.join("scene.gltf");
    phong_convert::convert(&scene, &[], &out, false).expect("converts");
    let back = import_file(&out, &ImportOptions::default()).expect("imports");
    assert_eq!(back.scene.shadow_plane, back.scene.bounds.ground_plane());
    assert!(
        back.report
            .warnings
            .iter()
            .any(|w| w.starts_with("extras.phong.shadow_plane:")),
        "{:?}",
        back.report.warnings
    );
    assert_eq!(back.scene.light_model, None);
    assert!(
        back.report
            .warnings
            .iter()
            .any(|w| w.starts_with("extras.phong.light_model ignored")),
        "{:?}",
        back.report.warnings
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// An exposure given when a saved scene is opened again rescales its lights from the
/// exposure they were saved at, edited ones included.
#[test]
fn a_requested_exposure_rescales_a_saved_scene() {
    let scene = edited_scene();
    assert_ne!(scene.exposure, 1.0, "the fixture is exposed automatically");
    let dir = phong_test_support::temp_dir("convert-exposure");
    let out = dir.join("scene.glb");
    phong_convert::convert(&scene, &[], &out, false).expect("converts");
    let doubled = scene.exposure * 2.0;
    let options = ImportOptions {
        exposure: phong_scene::exposure::Exposure::Fixed(doubled),
        ..ImportOptions::default()
    };
    let back = import_file(&out, &options).expect("imports");
    assert_eq!(back.scene.exposure, doubled);
    for (a, b) in back.scene.lights.iter().zip(&scene.lights) {
        assert_eq!(a.gl.diffuse.truncate(), b.gl.diffuse.truncate() * 2.0);
    }
    let _ = std::fs::remove_dir_all(dir);
}
