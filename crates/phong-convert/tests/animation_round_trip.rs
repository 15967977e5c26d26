//! glTF output keeps the animations: a scene written to .glb and read back plays the
//! same. At several times of every animation, each mesh's instances cover the same
//! world-space boxes (skinned and morphed ones by their deformed vertices) and the
//! lights and materials have the same GL values as the original's, to 1e-4 relative.

use std::path::Path;

use glam::Vec3;
use phong_gltf::{ImportOptions, import_file, import_slice};
use phong_scene::Scene;

/// Per instance, its mesh and the world-space box of its (deformed) vertices, sorted:
/// the written file orders its nodes by placement, so instances may come back in
/// another order.
fn world_boxes(scene: &Scene, animation: usize, time_s: f32) -> Vec<(usize, [f32; 6])> {
    let mut scene = scene.clone();
    let pose = scene.pose_at(animation, time_s).expect("a hierarchy");
    let mut boxes: Vec<(usize, [f32; 6])> = scene
        .drawn_positions(&pose)
        .into_iter()
        .zip(&scene.instances)
        .map(|(positions, instance)| {
            let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
            for w in positions {
                lo = lo.min(w);
                hi = hi.max(w);
            }
            (instance.mesh, [lo.x, lo.y, lo.z, hi.x, hi.y, hi.z])
        })
        .collect();
    boxes.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    boxes
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= 1e-4 * a.abs().max(b.abs()).max(1.0)
}

/// The written samplers are as glTF 2.0 (section 3.11) requires, which phong's own
/// lenient reader would not notice: inputs are scalar times with `min` and `max`;
/// weights outputs are scalars, one a morph target a key.
fn check_samplers(glb: &[u8], name: &str) {
    let json_len = u32::from_le_bytes(glb[12..16].try_into().expect("a header")) as usize;
    let json: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).expect("JSON");
    for animation in json["animations"].as_array().expect("animations") {
        for channel in animation["channels"].as_array().expect("channels") {
            let sampler =
                &animation["samplers"][channel["sampler"].as_u64().expect("index") as usize];
            let input = &json["accessors"][sampler["input"].as_u64().expect("input") as usize];
            let output = &json["accessors"][sampler["output"].as_u64().expect("output") as usize];
            assert_eq!(input["type"], "SCALAR", "{name}");
            assert!(input["min"].is_array() && input["max"].is_array(), "{name}");
            if channel["target"]["path"] == "weights" {
                assert_eq!(output["type"], "SCALAR", "{name}: {channel}");
                let keys = input["count"].as_u64().expect("count");
                assert_eq!(output["count"].as_u64().expect("count") % keys, 0, "{name}");
            }
        }
    }
}

fn assert_plays_the_same(path: &Path) {
    let name = path.display();
    let original = import_file(path, &ImportOptions::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .scene;
    assert!(!original.animations.is_empty(), "{name}");
    let files = phong_convert::output_files(&original, Path::new("out.glb")).expect("written");
    let bytes = files[0].to_bytes().expect("in memory");
    check_samplers(&bytes, &name.to_string());
    let back = import_slice(&bytes, None, &ImportOptions::default())
        .unwrap_or_else(|e| panic!("{name} read back: {e}"))
        .scene;
    assert_eq!(back.animations.len(), original.animations.len(), "{name}");
    assert_eq!(back.skins.len(), original.skins.len(), "{name}");
    for (a, animation) in original.animations.iter().enumerate() {
        let duration_s = animation.duration_s();
        for k in 0..=4 {
            let t = duration_s * k as f32 / 4.0 + 0.01 * k as f32;
            let (want, got) = (world_boxes(&original, a, t), world_boxes(&back, a, t));
            assert_eq!(want.len(), got.len(), "{name}");
            for ((mesh_a, box_a), (mesh_b, box_b)) in want.iter().zip(&got) {
                assert_eq!(mesh_a, mesh_b, "{name}");
                assert!(
                    box_a.iter().zip(box_b).all(|(x, y)| close(*x, *y)),
                    "{name}: animation {a} at {t} s: mesh {mesh_a} at {box_a:?}, read back {box_b:?}"
                );
            }
            let (mut posed_a, mut posed_b) = (original.clone(), back.clone());
            posed_a.pose_at(a, t);
            posed_b.pose_at(a, t);
            assert_eq!(posed_a.lights.len(), posed_b.lights.len(), "{name}");
            for (i, (la, lb)) in posed_a.lights.iter().zip(&posed_b.lights).enumerate() {
                let (ga, gb) = (la.gl, lb.gl);
                let values = |g: phong_core::Light| {
                    [
                        g.diffuse.to_array(),
                        g.specular.to_array(),
                        g.position.to_array(),
                        g.spot_direction.extend(g.spot_cutoff).to_array(),
                        [
                            g.spot_exponent,
                            g.constant_attenuation,
                            g.quadratic_attenuation,
                            0.0,
                        ],
                    ]
                };
                assert!(
                    values(ga)
                        .iter()
                        .flatten()
                        .zip(values(gb).iter().flatten())
                        .all(|(x, y)| close(*x, *y)),
                    "{name}: light {i} at {t} s: {ga:?} against {gb:?}"
                );
            }
            for (i, (ma, mb)) in posed_a.materials.iter().zip(&posed_b.materials).enumerate() {
                let (fa, fb) = (ma.phong.front, mb.phong.front);
                let values = |m: phong_core::Material| {
                    [m.emission, m.ambient, m.diffuse, m.specular].map(|v| v.to_array())
                };
                assert!(
                    values(fa)
                        .iter()
                        .flatten()
                        .zip(values(fb).iter().flatten())
                        .all(|(x, y)| close(*x, *y))
                        && close(fa.shininess, fb.shininess),
                    "{name}: material {i} at {t} s: {fa:?} against {fb:?}"
                );
            }
        }
    }
}

#[test]
fn the_bundled_animated_scene_plays_the_same_after_glb_output() {
    assert_plays_the_same(&phong_test_support::repo_root().join("assets/scenes/animated.gltf"));
}

#[test]
fn the_animated_corpus_plays_the_same_after_glb_output() {
    let Some(files) = phong_test_support::animated_facts("the animated corpus round trip") else {
        return;
    };
    for (path, _) in &files {
        assert_plays_the_same(path);
    }
}
