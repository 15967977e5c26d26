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

/// Runs `phong view` on the default scene under Xvfb with `extra` arguments and returns
/// its screenshot and standard error, or `None` (skipping) without xvfb-run outside CI.
fn view_screenshot(name: &str, extra: &[&str]) -> Option<(image::RgbaImage, String)> {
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
        return None;
    }
    let dir = temp_dir(name);
    let shot = dir.join("viewer.png");
    let scene = repo_root().join("assets/scenes/default.gltf");
    let out = std::process::Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x900x24"])
        .arg(env!("CARGO_BIN_EXE_phong"))
        .arg("view")
        .arg(&scene)
        .args(["--frames", "5", "--screenshot"])
        .arg(&shot)
        .args(extra)
        // Autosaves go to this test's own folder, never the user's.
        .env("XDG_STATE_HOME", &dir)
        .output()
        .expect("run xvfb-run");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "phong view failed: {stderr}");
    let image = image::open(&shot)
        .unwrap_or_else(|e| panic!("{}: {e}", shot.display()))
        .to_rgba8();
    let _ = std::fs::remove_dir_all(&dir);
    Some((image, stderr))
}

/// The screenshot shows the panels (text on the dark side panel) and the lit scene.
fn assert_panels_and_scene(image: &image::RgbaImage) {
    assert_eq!(image.dimensions(), (1280, 720));
    // The side panel (left 300 px): anti-aliased text gives many shades of grey.
    let panel = distinct_colours(image, 0, 300);
    assert!(panel > 40, "only {panel} colours in the panel: no text?");
    // The 3D view (right half): the lit, shadowed scene gives thousands of colours.
    let view = distinct_colours(image, 700, 1280);
    assert!(view > 1000, "only {view} colours in the view: no scene?");
}

#[test]
fn the_viewer_shows_the_default_scene_with_its_panels() {
    let Some((image, _)) = view_screenshot("view-smoke", &[]) else {
        return;
    };
    assert_panels_and_scene(&image);
}

/// A lost GPU device (destroyed at frame 2, as a driver reset would) is replaced: the
/// viewer says so, keeps running, and its later frames show the scene and panels again.
#[test]
fn the_viewer_recovers_from_a_lost_gpu_device() {
    let Some((image, stderr)) =
        view_screenshot("view-device-lost", &["--lose-device-at-frame", "2"])
    else {
        return;
    };
    assert!(stderr.contains("GPU device lost"), "{stderr}");
    assert_panels_and_scene(&image);
}
