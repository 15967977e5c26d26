//! Every animated file of `../shared/gltf/animated/` rendered at two times of its
//! animations, from the same camera: the pictures differ (what the file animates moves,
//! skins and morphs deform), and neither is blank.

mod gpu_support;

use phong_render::snapshot::differing_pixels;
use phong_render::{CameraChoice, Offscreen, Orbit, RenderSettings};

const WIDTH: u32 = 128;
const HEIGHT: u32 = 96;

#[test]
fn every_animated_file_moves_between_two_times() {
    let Some(files) = phong_test_support::animated_facts("renders of the animated corpus") else {
        return;
    };
    let Some(ctx) = gpu_support::context() else {
        return;
    };
    let mut ctx = Some(ctx);
    for (path, _) in files {
        let name = path.display().to_string();
        let mut scene = phong_gltf::import_file(&path, &phong_gltf::ImportOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .scene;
        scene.add_default_lights();
        let mut offscreen =
            Offscreen::with_context(ctx.take().expect("the device"), &scene).expect("upload");
        let settings = RenderSettings::for_scene(&scene);
        let duration_s = scene
            .animations
            .iter()
            .map(|a| a.duration_s())
            .fold(0.0, f32::max);
        let mut frames = Vec::new();
        // Not a half period apart: AnimatedColorsCube looks the same at 1/4 and 3/4.
        for fraction in [0.2, 0.55] {
            // Every animation in turn: each moves only what it animates, so all of
            // InterpolationTest's nine play.
            for animation in 0..scene.animations.len() {
                offscreen.pose(&mut scene, animation, fraction * duration_s);
            }
            let (image, _) = offscreen
                .render(
                    &scene,
                    CameraChoice::Orbit(Orbit::default()),
                    &settings,
                    WIDTH,
                    HEIGHT,
                )
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            let mut colours: Vec<[u8; 4]> = image.pixels().map(|p| p.0).collect();
            colours.sort_unstable();
            colours.dedup();
            // A blank frame has one or two (SimpleMorph, one flat triangle, has 15).
            assert!(
                colours.len() > 5,
                "{name}: {} colours: blank?",
                colours.len()
            );
            frames.push(image);
        }
        let moved = differing_pixels(&frames[0], &frames[1], 8);
        println!("{name}: {moved} pixels differ");
        assert!(moved > 30, "{name}: only {moved} pixels moved");
        ctx = Some(offscreen.ctx);
    }
}
