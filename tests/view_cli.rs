//! Tests of the real viewer under Xvfb: `phong view FILE --frames N --screenshot OUT.png`
//! renders the default scene with its panels and exits 0; the screenshot shows the panels
//! (text on the dark side panel) and the lit scene, not a blank window. The faults the
//! viewer must survive (a lost device, a window resized to zero, a file that fails to
//! load, a texture that fails to decode) each leave a message (echoed to standard error
//! in this script mode) and a working viewer. Needs `xvfb-run` (Debian xvfb) and a
//! Vulkan adapter: without them it skips, except under CI.

use std::path::Path;

use phong_test_support::{repo_root, temp_dir};

fn distinct_colours(image: &image::RgbaImage, x0: u32, x1: u32) -> usize {
    let mut colours: Vec<[u8; 4]> = (0..image.height())
        .flat_map(|y| (x0..x1).map(move |x| (x, y)))
        .map(|(x, y)| image.get_pixel(x, y).0)
        .collect();
    colours.sort_unstable();
    colours.dedup();
    colours.len()
}

/// Runs `phong view` on `scene` (default: the bundled scene's file) under Xvfb with
/// `extra` arguments and returns its screenshot and standard error, or `None` (skipping)
/// without xvfb-run outside CI.
fn view_screenshot(
    name: &str,
    scene: Option<&Path>,
    extra: &[&str],
) -> Option<(image::RgbaImage, String)> {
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
    let default_scene = repo_root().join("assets/scenes/default.gltf");
    let out = std::process::Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x900x24"])
        .arg(env!("CARGO_BIN_EXE_phong"))
        .arg("view")
        .arg(scene.unwrap_or(&default_scene))
        .args(["--frames", "5", "--screenshot"])
        .arg(&shot)
        .args(extra)
        // Autosaves go to this test's own folder, never the user's.
        .env("XDG_STATE_HOME", &dir)
        .env("XDG_CONFIG_HOME", &dir)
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

/// The screenshot shows the panels (text on the dark side panel), whatever the view.
fn assert_panels(image: &image::RgbaImage) {
    assert_eq!(image.dimensions(), (1280, 720));
    // The side panel (left 300 px): anti-aliased text gives many shades of grey.
    let panel = distinct_colours(image, 0, 300);
    assert!(panel > 40, "only {panel} colours in the panel: no text?");
}

/// The screenshot shows the panels (text on the dark side panel) and the lit scene.
fn assert_panels_and_scene(image: &image::RgbaImage) {
    assert_panels(image);
    // The 3D view (right half): the lit, shadowed scene gives thousands of colours.
    let view = distinct_colours(image, 700, 1280);
    assert!(view > 1000, "only {view} colours in the view: no scene?");
}

#[test]
fn the_viewer_shows_the_default_scene_with_its_panels() {
    let Some((image, _)) = view_screenshot("view-smoke", None, &[]) else {
        return;
    };
    assert_panels_and_scene(&image);
}

/// A lost GPU device (destroyed at frame 2, as a driver reset would) is replaced: the
/// viewer says so, keeps running, and its later frames show the scene and panels again.
#[test]
fn the_viewer_recovers_from_a_lost_gpu_device() {
    let Some((image, stderr)) =
        view_screenshot("view-device-lost", None, &["--lose-device-at-frame", "2"])
    else {
        return;
    };
    assert!(stderr.contains("GPU device lost"), "{stderr}");
    assert_panels_and_scene(&image);
}

/// A window resized to 0x0 (a minimised window on some systems) pauses drawing without
/// an error; when its size comes back the viewer draws the scene and panels again.
#[test]
fn the_viewer_survives_a_window_resized_to_zero() {
    let Some((image, stderr)) =
        view_screenshot("view-zero-size", None, &["--zero-size-at-frame", "2"])
    else {
        return;
    };
    assert!(stderr.contains("drawing paused"), "{stderr}");
    assert!(stderr.contains("drawing resumed"), "{stderr}");
    assert_panels_and_scene(&image);
}

/// A file that fails to load is reported in the viewer, which keeps running (with an
/// empty scene: there was none before) and exits 0 after its frames.
#[test]
fn the_viewer_reports_a_file_that_fails_to_load_and_keeps_running() {
    let dir = temp_dir("view-broken-file");
    let broken = dir.join("broken.gltf");
    std::fs::write(
        &broken,
        b"{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [{\"mesh\": 7}]}",
    )
    .expect("write the broken file");
    let Some((image, stderr)) = view_screenshot("view-broken-file-run", Some(&broken), &[]) else {
        return;
    };
    assert!(stderr.contains("cannot load"), "{stderr}");
    assert!(stderr.contains("broken.gltf"), "{stderr}");
    assert_panels(&image);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A textured quad whose base-colour image is not an image: the viewer warns, naming the
/// image, draws the quad with the documented fallback (white texture) and keeps running.
#[test]
fn the_viewer_warns_about_a_texture_that_fails_to_decode_and_draws_the_scene() {
    let dir = temp_dir("view-broken-texture");
    let mut buffer = Vec::new();
    for p in [
        [-1.0f32, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ] {
        buffer.extend(p.iter().flat_map(|c| c.to_le_bytes()));
    }
    for n in [[0.0f32, 0.0, 1.0]; 4] {
        buffer.extend(n.iter().flat_map(|c| c.to_le_bytes()));
    }
    for t in [[0.0f32, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]] {
        buffer.extend(t.iter().flat_map(|c| c.to_le_bytes()));
    }
    for i in [0u16, 1, 2, 0, 2, 3] {
        buffer.extend(i.to_le_bytes());
    }
    std::fs::write(dir.join("quad.bin"), &buffer).expect("write the buffer");
    std::fs::write(dir.join("not-an-image.png"), b"these bytes are no PNG").expect("write");
    let gltf = format!(
        r#"{{"asset": {{"version": "2.0"}},
  "scene": 0, "scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}},
    "indices": 3, "material": 0}}]}}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}},
    "metallicFactor": 0.0}}}}],
  "textures": [{{"source": 0}}], "images": [{{"uri": "not-an-image.png"}}],
  "buffers": [{{"uri": "quad.bin", "byteLength": {len}}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 96}},
                  {{"buffer": 0, "byteOffset": 96, "byteLength": 32}},
                  {{"buffer": 0, "byteOffset": 128, "byteLength": 12}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
      "min": [-1, -1, 0], "max": [1, 1, 0]}},
    {{"bufferView": 0, "byteOffset": 48, "componentType": 5126, "count": 4, "type": "VEC3"}},
    {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"}},
    {{"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}}]}}"#,
        len = buffer.len()
    );
    let scene = dir.join("textured.gltf");
    std::fs::write(&scene, gltf).expect("write the glTF");
    let Some((image, stderr)) = view_screenshot("view-broken-texture-run", Some(&scene), &[])
    else {
        return;
    };
    assert!(stderr.contains("warning"), "{stderr}");
    assert!(
        stderr.contains("not-an-image.png") || stderr.contains("image 0"),
        "{stderr}"
    );
    assert!(stderr.contains("opened"), "{stderr}");
    assert_panels(&image);
    // The quad fills the middle of the view: lit, not the background.
    let centre = image.get_pixel(820, 360).0;
    let background = image.get_pixel(1270, 30).0;
    assert_ne!(centre, background, "the quad is not drawn");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A view that changes every frame (the camera turned, or a light moved, as by a drag)
/// is drawn as previews (lower resolution, no multisampling) and still shows the scene
/// with its panels; with `--no-previews` every redraw is at full quality.
#[test]
fn a_view_changing_every_frame_is_drawn_as_previews_unless_they_are_off() {
    let Some((image, stderr)) = view_screenshot("view-orbit", None, &["--orbit-each-frame", "3"])
    else {
        return;
    };
    let (previews, full) = view_draws(&stderr);
    assert!(previews >= 3, "{stderr}");
    assert!(
        full <= 1,
        "only the first draw is at full quality: {stderr}"
    );
    assert_panels_and_scene(&image);
    let Some((image, stderr)) =
        view_screenshot("view-light-drag", None, &["--move-light-each-frame", "5"])
    else {
        return;
    };
    let (previews, _) = view_draws(&stderr);
    assert!(previews >= 3, "{stderr}");
    assert_panels_and_scene(&image);
    let Some((image, stderr)) = view_screenshot(
        "view-orbit-full",
        None,
        &["--orbit-each-frame", "3", "--no-previews"],
    ) else {
        return;
    };
    let (previews, full) = view_draws(&stderr);
    assert_eq!(previews, 0, "{stderr}");
    assert!(full >= 4, "{stderr}");
    assert_panels_and_scene(&image);
}

/// The frame counts of the viewer's exit summary: its lines "  P preview: mean ...",
/// and "  F full quality: mean ..." plus "  1 first after the load: mean ..." (a kind
/// that did not occur has no line).
fn view_draws(stderr: &str) -> (u32, u32) {
    assert!(
        stderr.contains("frame times (previews at"),
        "no frame report: {stderr}"
    );
    let count = |kind: &str| {
        stderr
            .lines()
            .find_map(|l| {
                let (n, rest) = l.trim().split_once(' ')?;
                rest.starts_with(&format!("{kind}:"))
                    .then(|| n.parse().ok())
                    .flatten()
            })
            .unwrap_or(0)
    };
    (
        count("preview"),
        count("full quality") + count("first after the load"),
    )
}

/// `--play` starts the timeline at the load: after the run the bundled animated scene
/// is playing, its time has moved on, and the view shows the pose of that time, not the
/// rest pose a run without `--play` shows.
#[test]
fn play_starts_the_animation() {
    let scene = repo_root().join("assets/scenes/animated.gltf");
    let Some((still, stderr)) = view_screenshot("view-still", Some(&scene), &[]) else {
        return;
    };
    assert!(stderr.contains("at 0.000 s (paused)"), "{stderr}");
    let (played, stderr) = view_screenshot("view-play", Some(&scene), &["--play"])
        .expect("xvfb-run was there a moment ago");
    let time_s: f32 = stderr
        .split("animation: all animations at ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no animation time in {stderr}"));
    assert!(time_s > 0.0, "{stderr}");
    assert!(stderr.contains("(playing)"), "{stderr}");
    // The 3D view (right of the side panel, above the timeline) differs.
    let differing = (360..1200)
        .flat_map(|x| (60..560).map(move |y| (x, y)))
        .filter(|&(x, y)| still.get_pixel(x, y) != played.get_pixel(x, y))
        .count();
    assert!(differing > 500, "only {differing} pixels of the view moved");
}
