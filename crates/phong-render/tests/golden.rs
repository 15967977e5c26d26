//! Golden images of real models from `../shared/gltf/real/` (with their own lights and
//! with phong's default ones), 160 x 120, against PNGs in `tests/golden/render/`.
//!
//! After an intentional change, regenerate with
//! `UPDATE_GOLDEN=1 cargo test -p phong-render --test golden` and look at the images.
//!
//! Threshold: a pixel differs when a channel is more than 3/255 off, and at most 0.5 %
//! (96) of the pixels may differ. Measured on lavapipe here (Mesa 22.3, LLVM 15, 256-bit
//! vectors): repeated runs, debug and release builds, give 0 differing pixels for every
//! model (the counts print with --nocapture). The margin is an allowance, not a
//! measurement, for a CI machine whose CPU makes LLVM generate other code (FMA
//! contraction and vector width change float rounding, moving single pixels on triangle
//! and shadow edges by a step); forcing 128-bit vectors to measure it crashes this
//! lavapipe (`LP_NATIVE_VECTOR_WIDTH=128`: double free).

mod gpu_support;

use phong_render::{AntiAliasing, CameraChoice, Offscreen, Orbit, RenderSettings};
use phong_test_support::{repo_root, shared_dir};

const WIDTH: u32 = 160;
const HEIGHT: u32 = 120;
const CHANNEL_TOLERANCE: u8 = 3;
const MAX_DIFFERING_FRACTION: f64 = 0.005;

fn check(model: &str, golden: &str, default_lights: bool, exposure: f32) {
    let exposure = phong_scene::exposure::Exposure::Fixed(exposure);
    let Some(shared) = shared_dir("golden images of real models") else {
        return;
    };
    let Some(ctx) = gpu_support::context() else {
        return;
    };
    let path = shared.join("gltf/real").join(model);
    let mut scene = phong_gltf::import_file(
        &path,
        &phong_gltf::ImportOptions {
            exposure,
            ..phong_gltf::ImportOptions::default()
        },
    )
    .unwrap_or_else(|e| panic!("{model}: {e}"))
    .scene;
    if default_lights {
        assert!(scene.add_default_lights(), "{model} has lights of its own");
    }
    let mut offscreen = Offscreen::with_context(ctx, &scene).expect("upload");
    // 4x MSAA whatever the adapter kind's default, so that the images do not depend on it.
    let settings = RenderSettings {
        antialiasing: AntiAliasing::Msaa4,
        ..RenderSettings::for_scene(&scene)
    };
    let (image, _) = offscreen
        .render(
            &scene,
            CameraChoice::Orbit(Orbit::default()),
            &settings,
            WIDTH,
            HEIGHT,
        )
        .unwrap_or_else(|e| panic!("{model}: {e}"));
    let golden_path = repo_root().join("tests/golden/render").join(golden);
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        image.save(&golden_path).expect("write golden image");
        return;
    }
    let want = image::open(&golden_path)
        .unwrap_or_else(|e| panic!("{}: {e}", golden_path.display()))
        .to_rgba8();
    assert_eq!(image.dimensions(), want.dimensions(), "{golden}");
    let differing = phong_render::snapshot::differing_pixels(&image, &want, CHANNEL_TOLERANCE);
    let allowed = (MAX_DIFFERING_FRACTION * f64::from(WIDTH * HEIGHT)) as usize;
    eprintln!("{model}: {differing} pixels differ (at most {allowed})");
    if differing > allowed {
        let got = std::env::temp_dir().join(format!("phong-golden-{golden}"));
        let _ = image.save(&got);
        panic!(
            "{model}: {differing} pixels differ from {} (at most {allowed}); this run's image is {}",
            golden_path.display(),
            got.display()
        );
    }
}

#[test]
fn flight_helmet_with_default_lights() {
    check(
        "FlightHelmet/FlightHelmet.gltf",
        "flight_helmet.png",
        true,
        1.0,
    );
}

#[test]
fn cubes_with_their_point_light() {
    check(
        "Bevy-Cubes-PointLight/Cubes.glb",
        "bevy_cubes_point_light.png",
        false,
        1.0,
    );
}

#[test]
fn mixed_lighting_with_its_light_and_textures() {
    check(
        "Bevy-MixedLightingExample/MixedLightingExample.gltf",
        "bevy_mixed_lighting.png",
        false,
        // Its sun gives 2049 lux: exposed to about 1 in GL units.
        1.0 / 2049.0,
    );
}

#[test]
fn textured_box_with_default_lights() {
    check(
        "BoxTextured/glTF/BoxTextured.gltf",
        "box_textured.png",
        true,
        1.0,
    );
}

#[test]
fn alpha_blend_with_default_lights() {
    check(
        "BlenderIO-01_alpha_blend/01_alpha_blend.gltf",
        "blender_alpha_blend.png",
        true,
        1.0,
    );
}
