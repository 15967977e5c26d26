//! Smoke test of the real viewer: `phong view FILE --frames N --screenshot OUT.png` under
//! Xvfb renders the default scene with its panels and exits 0; the screenshot shows the
//! panels (text on the dark side panel) and the lit scene, not a blank window. Needs
//! `xvfb-run` (Debian xvfb) and a Vulkan adapter: without them it skips, except under CI.

mod support;

use support::{repo_root, temp_dir};

fn distinct_colours(image: &image::RgbaImage, x0: u32, x1: u32) -> usize {
    let mut colours: Vec<[u8; 4]> = (0..image.height())
        .flat_map(|y| (x0..x1).map(move |x| (x, y)))
        .map(|(x, y)| image.get_pixel(x, y).0)
        .collect();
    colours.sort_unstable();
    colours.dedup();
    colours.len()
}

#[test]
fn the_viewer_shows_the_default_scene_with_its_panels() {
    let have_xvfb = std::process::Command::new("xvfb-run")
        .arg("--help")
        .output()
        .is_ok();
    if !have_xvfb {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI needs xvfb-run (Debian xvfb)"
        );
        eprintln!("skipping: xvfb-run is not installed");
        return;
    }
    let dir = temp_dir("view-smoke");
    let shot = dir.join("viewer.png");
    let scene = repo_root().join("assets/scenes/default.gltf");
    let out = std::process::Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x900x24"])
        .arg(env!("CARGO_BIN_EXE_phong"))
        .arg("view")
        .arg(&scene)
        .args(["--frames", "5", "--screenshot"])
        .arg(&shot)
        .output()
        .expect("run xvfb-run");
    assert!(
        out.status.success(),
        "phong view failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let image = image::open(&shot)
        .unwrap_or_else(|e| panic!("{}: {e}", shot.display()))
        .to_rgba8();
    assert_eq!(image.dimensions(), (1280, 720));
    // The side panel (left 300 px): anti-aliased text gives many shades of grey.
    let panel = distinct_colours(&image, 0, 300);
    assert!(panel > 40, "only {panel} colours in the panel: no text?");
    // The 3D view (right half): the lit, shadowed scene gives thousands of colours.
    let view = distinct_colours(&image, 700, 1280);
    assert!(view > 1000, "only {view} colours in the view: no scene?");
}
