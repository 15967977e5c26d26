//! Imported scenes posed by their animations: the bundled animated scene against
//! positions worked out by hand (a child under an animated parent, a CUBICSPLINE, a
//! light carried by an animated node), and, on every animated file of the shared corpus,
//! the rest pose reproducing the importer's own transforms and the scene's bounds
//! holding every vertex of every pose.

use glam::{Mat4, Vec3};
use phong_gltf::{ImportOptions, import_file};
use phong_scene::Scene;

fn bundled() -> Scene {
    let path = phong_test_support::repo_root().join("assets/scenes/animated.gltf");
    import_file(&path, &ImportOptions::default())
        .expect("the bundled animated scene loads")
        .scene
}

fn instance_origin(scene: &Scene, name: &str) -> Vec3 {
    let instance = scene
        .instances
        .iter()
        .find(|i| i.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no instance {name}"));
    instance.world_from_local.transform_point3(Vec3::ZERO)
}

#[test]
fn the_bundled_scene_poses_as_worked_out() {
    let mut scene = bundled();
    assert_eq!(scene.animations.len(), 2);
    assert_eq!(scene.find_animation("bounce"), Some(1));
    assert_eq!(scene.find_animation("1"), Some(1));
    assert_eq!(scene.find_animation("2"), None);
    let rest_cube = instance_origin(&scene, "cube");
    assert!(rest_cube.abs_diff_eq(Vec3::new(0.85, 1.4, 0.0), 1e-6));

    let t = 2.0 / 3.0;
    assert_eq!(scene.pose_at(0, t).expect("a hierarchy").kept_at_rest, 0);
    // The turntable (at y = 0.05) has turned 60 degrees about +y (LINEAR between keys 0
    // and 120 degrees at 0 and 4/3 s). The cube rides on it, at x = 0.85 in its frame,
    // and bobs on a CUBICSPLINE with zero tangents from y = 1.35 at 0 s to 1.75 at 1 s:
    // the smoothstep 3s^2 - 2s^3 of s = 2/3 is 20/27.
    let y = 1.35 + 0.4 * (20.0 / 27.0);
    let (sin, cos) = 60f32.to_radians().sin_cos();
    let want = Vec3::new(0.85 * cos, 0.05 + y, -0.85 * sin);
    let cube = instance_origin(&scene, "cube");
    assert!(cube.abs_diff_eq(want, 1e-5), "{cube} against {want}");
    // The sphere bounces LINEARly: 0.3 at 0 s, 1.1 at 0.5 s, 0.3 at 1 s; at 2/3 s a
    // third of the way down, 1.1 - 0.8 / 3.
    let sphere = instance_origin(&scene, "sphere");
    assert!((sphere.y - (1.1 - 0.8 / 3.0)).abs() < 1e-5, "{sphere}");
    // The spot's rig turned -60 degrees: the spot at (2.2, 2.4, 0) in the rig's frame
    // sits at (2.2 cos 60, 2.4, 2.2 sin 60), still aimed at the origin.
    let spot = scene
        .lights
        .iter()
        .find(|l| l.name.as_deref() == Some("circling spot"))
        .expect("the spot");
    let at = Vec3::new(2.2 * cos, 2.4, 2.2 * sin);
    assert!(
        spot.gl.position.truncate().abs_diff_eq(at, 1e-5),
        "{}",
        spot.gl.position
    );
    assert!(spot.gl.spot_direction.abs_diff_eq(-at.normalize(), 1e-5));
    // The sun's node is not animated: it is left as it was.
    let sun_rest = bundled().lights[0].gl;
    assert_eq!(scene.lights[0].gl, sun_rest);
    // The STEP scale holds 1.6 from 1 s to 2 s.
    scene.pose_at(0, 1.5);
    let stepping = scene
        .instances
        .iter()
        .find(|i| i.name.as_deref() == Some("stepping box"))
        .expect("the box");
    let scale = stepping.world_from_local.to_scale_rotation_translation().0;
    assert!(scale.abs_diff_eq(Vec3::splat(1.6), 1e-6), "{scale}");
    // "bounce" moves the sphere only; the turntable stays where "show" left it.
    let cube_before = instance_origin(&scene, "cube");
    scene.pose_at(1, 0.25);
    assert!((instance_origin(&scene, "sphere").y - 0.7).abs() < 1e-5);
    assert_eq!(instance_origin(&scene, "cube"), cube_before);
}

/// Every vertex `scene` draws at `pose` (which the scene is posed by: the deformed
/// instances' vertices deformed by it) lies within `bounds` (to a relative 1e-5 of
/// their size).
fn assert_within(
    scene: &Scene,
    pose: &phong_scene::pose::Pose,
    bounds: &phong_scene::Bounds,
    what: &str,
) {
    let slack = (bounds.max - bounds.min).length() * 1e-5;
    for positions in scene.drawn_positions(pose) {
        for w in positions {
            assert!(
                w.cmpge(bounds.min - slack).all() && w.cmple(bounds.max + slack).all(),
                "{what}: {w} outside {bounds:?}"
            );
        }
    }
}

#[test]
fn the_bundled_scene_is_framed_over_its_whole_animation() {
    let mut scene = bundled();
    let bounds = scene.bounds;
    for animation in 0..scene.animations.len() {
        for k in 0..=40 {
            let pose = scene
                .pose_at(animation, 4.0 * k as f32 / 40.0)
                .expect("a hierarchy");
            assert_within(
                &scene,
                &pose,
                &bounds,
                &format!("animation {animation} step {k}"),
            );
        }
    }
}

#[test]
fn every_animated_file_at_rest_is_its_import_and_its_bounds_hold_every_pose() {
    let Some(files) = phong_test_support::animated_facts("posing the animated corpus") else {
        return;
    };
    for (path, _) in files {
        let name = path.display().to_string();
        let mut scene = import_file(&path, &ImportOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .scene;
        let hierarchy = scene
            .hierarchy
            .clone()
            .expect("an animated file keeps its hierarchy");
        let rest = hierarchy.pose(None, 0.0);
        let close = |a: &Mat4, b: &Mat4| {
            a.abs_diff_eq(
                *b,
                1e-5 * b
                    .abs()
                    .to_cols_array()
                    .iter()
                    .fold(1.0f32, |m, v| m.max(*v)),
            )
        };
        for instance in &scene.instances {
            let p = instance.placement.expect("every instance is placed");
            assert!(
                close(&rest.worlds[p], &instance.world_from_local),
                "{name}: instance {:?} at rest",
                instance.name
            );
        }
        for camera in scene.cameras.iter().filter(|c| c.placed) {
            let p = camera.placement.expect("a placed camera has a placement");
            assert!(close(&rest.worlds[p], &camera.world_from_camera), "{name}");
        }
        let bounds = scene.bounds;
        for animation in 0..scene.animations.len() {
            let duration_s = scene.animations[animation].duration_s();
            for k in 0..=12 {
                let pose = scene
                    .pose_at(animation, duration_s * k as f32 / 12.0)
                    .expect("a hierarchy");
                assert_eq!(pose.kept_at_rest, 0, "{name}");
                assert_within(
                    &scene,
                    &pose,
                    &bounds,
                    &format!("{name} animation {animation} step {k}"),
                );
            }
        }
    }
}
