//! The CPU adapters' default anti-aliasing (FXAA) keeps its stated bound on the bundled
//! scene: its mean error over edge pixels against the 16x-supersampled reference is
//! within `AntiAliasing::CPU_DEFAULT_EDGE_ERROR_BOUND`, and it is better than none there.

use phong_bench::gpu::antialiasing::measure_choices;
use phong_render::{AntiAliasing, CameraChoice, GpuContext, Offscreen, Orbit, View};
use phong_test_support::{repo_root, skip_or_fail};

#[test]
fn fxaa_keeps_the_cpu_defaults_bound_on_the_bundled_scene() {
    let Some(ctx) = skip_or_fail(GpuContext::headless(), "the anti-aliasing bound") else {
        return;
    };
    let path = repo_root().join("assets/scenes/default.gltf");
    let scene = phong_gltf::import_file(&path, &phong_gltf::ImportOptions::default())
        .expect("the bundled scene")
        .scene;
    let size = (320, 180);
    let view = View::new(
        &scene,
        CameraChoice::Orbit(Orbit::default()),
        size.0,
        size.1,
    )
    .expect("view");
    let mut off = Offscreen::with_context(ctx, &scene).expect("upload");
    let measured = measure_choices(&mut off, &scene, &view, size, 1).expect("render");
    let edge = |choice| {
        measured
            .iter()
            .find(|m| m.choice == choice)
            .map(|m| m.error.edge_mean)
            .expect("measured")
    };
    let (msaa, fxaa, none) = (
        edge(AntiAliasing::Msaa4),
        edge(AntiAliasing::Fxaa),
        edge(AntiAliasing::None),
    );
    eprintln!(
        "mean edge error: 4x MSAA {:.1}/255, FXAA {:.1}/255, none {:.1}/255",
        msaa * 255.0,
        fxaa * 255.0,
        none * 255.0
    );
    assert!(
        fxaa <= AntiAliasing::CPU_DEFAULT_EDGE_ERROR_BOUND,
        "FXAA's mean edge error {:.1}/255 is past the CPU default's bound",
        fxaa * 255.0
    );
    assert!(fxaa < none, "FXAA {fxaa} does not improve on none {none}");
    assert!(
        msaa < none,
        "4x MSAA {msaa} does not improve on none {none}"
    );
}
