//! Skinning and morphing against references computed here from the files through the
//! `gltf` crate's own readers (not phong's importer): RiggedSimple and CesiumMan skinned
//! at rest and at animated times, AnimatedMorphCube at key times of its weights channel,
//! and SimpleMorph at its default weights; bad skins skipped with a warning naming
//! them.
//!
//! Skinning (glTF 2.0 section 3.7.3): a vertex's world position is
//! `sum_k w_k * world(joint_k) * inverse_bind_k * p`, the weights normalised to sum 1.
//! Morphing: `p + sum_t weight_t * displacement_t`.

mod common;

use glam::{Mat4, Vec3};
use phong_gltf::{ImportOptions, import_file};
use phong_scene::Scene;
use phong_scene::pose::Pose;

fn animated_dir() -> Option<std::path::PathBuf> {
    phong_test_support::shared_dir("the animated glTF corpus").map(|d| d.join("gltf/animated"))
}

/// World positions of every vertex of instance `i` as phong draws it at `pose`; the
/// references below are in world space too (a morphed mesh's node places it).
fn drawn(scene: &Scene, pose: &Pose, i: usize) -> Vec<Vec<Vec3>> {
    let deformed = scene.deformed(pose);
    let d = deformed
        .iter()
        .find(|d| d.instance == i)
        .expect("the instance is deformed");
    let world = scene.instances[i].world_from_local;
    d.primitives
        .iter()
        .map(|p| {
            p.positions
                .iter()
                .map(|v| world.transform_point3(Vec3::from(*v)))
                .collect()
        })
        .collect()
}

/// World transforms of every node of the file at rest, by the `gltf` crate's hierarchy.
fn rest_worlds(document: &gltf::Document) -> Vec<Mat4> {
    let mut worlds = vec![Mat4::IDENTITY; document.nodes().len()];
    fn walk(node: gltf::Node<'_>, parent: Mat4, worlds: &mut [Mat4]) {
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        worlds[node.index()] = world;
        for child in node.children() {
            walk(child, world, worlds);
        }
    }
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next());
    for root in scene.expect("a scene").nodes() {
        walk(root, Mat4::IDENTITY, &mut worlds);
    }
    worlds
}

fn assert_close(got: &[Vec<Vec3>], want: &[Vec<Vec3>], what: &str) {
    let scale = want
        .iter()
        .flatten()
        .fold(1.0f32, |m, v| m.max(v.abs().max_element()));
    let mut worst = 0.0f32;
    for (g, w) in got.iter().zip(want) {
        assert_eq!(g.len(), w.len(), "{what}: vertex counts");
        for (a, b) in g.iter().zip(w) {
            worst = worst.max((*a - *b).abs().max_element());
        }
    }
    assert_eq!(got.len(), want.len(), "{what}: primitive counts");
    assert!(
        worst <= 1e-5 * scale,
        "{what}: worst difference {worst} (scale {scale})"
    );
}

#[test]
fn skinning_matches_a_reference_on_rigged_simple_and_cesium_man() {
    let Some(dir) = animated_dir() else { return };
    for file in ["RiggedSimple/RiggedSimple.glb", "CesiumMan/CesiumMan.glb"] {
        let path = dir.join(file);
        let mut scene = import_file(&path, &ImportOptions::default())
            .expect("loads")
            .scene;
        let (document, buffers, _) = gltf::import(&path).expect("gltf imports it");
        let skinned_node = document
            .nodes()
            .find(|n| n.skin().is_some() && n.mesh().is_some())
            .expect("a skinned node");
        let instance = scene
            .instances
            .iter()
            .position(|i| i.node == skinned_node.index())
            .expect("its instance");
        assert!(scene.instances[instance].skin.is_some(), "{file}: skinned");
        let skin = skinned_node.skin().expect("skin");
        let skin_reader = skin.reader(|b| Some(&buffers[b.index()]));
        let inverse_binds: Vec<Mat4> = skin_reader
            .read_inverse_bind_matrices()
            .expect("inverse bind matrices")
            .map(|m| Mat4::from_cols_array_2d(&m))
            .collect();
        let joint_nodes: Vec<usize> = skin.joints().map(|j| j.index()).collect();
        let hierarchy = scene.hierarchy.clone().expect("a hierarchy");
        let placement = |node: usize| {
            hierarchy
                .placements
                .iter()
                .position(|p| p.node == node)
                .expect("the joint is placed")
        };
        let rest = rest_worlds(&document);
        let duration_s = scene.animations[0].duration_s();
        for time_s in [None, Some(0.3 * duration_s), Some(0.8 * duration_s)] {
            let pose = match time_s {
                Some(t) => scene.pose_at(0, t).expect("posed"),
                None => scene.rest_pose().expect("a rest pose"),
            };
            let joint_world = |j: usize| match time_s {
                Some(_) => pose.worlds[placement(joint_nodes[j])],
                None => rest[joint_nodes[j]],
            };
            let joints: Vec<Mat4> = (0..joint_nodes.len())
                .map(|j| joint_world(j) * inverse_binds[j])
                .collect();
            let mesh = skinned_node.mesh().expect("mesh");
            let want: Vec<Vec<Vec3>> = mesh
                .primitives()
                .map(|p| {
                    let r = p.reader(|b| Some(&buffers[b.index()]));
                    let positions: Vec<[f32; 3]> = r.read_positions().expect("positions").collect();
                    let ids: Vec<[u16; 4]> = r.read_joints(0).expect("joints").into_u16().collect();
                    let weights: Vec<[f32; 4]> =
                        r.read_weights(0).expect("weights").into_f32().collect();
                    positions
                        .iter()
                        .zip(ids.iter().zip(&weights))
                        .map(|(p, (ids, w))| {
                            let sum: f32 = w.iter().sum();
                            let m = (0..4).fold(Mat4::ZERO, |m, k| {
                                m + joints[usize::from(ids[k])] * (w[k] / sum)
                            });
                            m.transform_point3(Vec3::from(*p))
                        })
                        .collect()
                })
                .collect();
            let got = drawn(&scene, &pose, instance);
            assert_close(&got, &want, &format!("{file} at {time_s:?}"));
        }
    }
}

/// A primitive's positions and its morph targets' position displacements, by the
/// `gltf` crate's reader.
fn positions_and_deltas(
    primitive: &gltf::Primitive<'_>,
    buffers: &[gltf::buffer::Data],
) -> (Vec<Vec3>, Vec<Vec<Vec3>>) {
    let r = primitive.reader(|b| Some(&buffers[b.index()]));
    let base = r
        .read_positions()
        .expect("positions")
        .map(Vec3::from)
        .collect();
    let deltas = r
        .read_morph_targets()
        .map(|(p, _, _)| p.expect("position deltas").map(Vec3::from).collect())
        .collect();
    (base, deltas)
}

#[test]
fn morph_weights_match_a_reference_on_the_morph_cube_and_simple_morph() {
    let Some(dir) = animated_dir() else { return };
    // AnimatedMorphCube at key times of its weights channel (the key's weights exactly).
    let path = dir.join("AnimatedMorphCube/AnimatedMorphCube.glb");
    let mut scene = import_file(&path, &ImportOptions::default())
        .expect("loads")
        .scene;
    let (document, buffers, _) = gltf::import(&path).expect("gltf imports it");
    let channel = document
        .animations()
        .next()
        .expect("an animation")
        .channels()
        .next()
        .expect("a channel");
    let reader = channel.reader(|b| Some(&buffers[b.index()]));
    let times: Vec<f32> = reader.read_inputs().expect("times").collect();
    let weights: Vec<f32> = match reader.read_outputs().expect("outputs") {
        gltf::animation::util::ReadOutputs::MorphTargetWeights(w) => w.into_f32().collect(),
        _ => panic!("a weights channel"),
    };
    let node = channel.target().node();
    let targets = node
        .mesh()
        .expect("mesh")
        .primitives()
        .next()
        .expect("primitive");
    let (base, deltas) = positions_and_deltas(&targets, &buffers);
    let instance = scene
        .instances
        .iter()
        .position(|i| i.node == node.index())
        .expect("its instance");
    let n = deltas.len();
    for key in [10, 40, 90] {
        let pose = scene.pose_at(0, times[key]).expect("posed");
        let w = &weights[key * n..key * n + n];
        let want: Vec<Vec3> = base
            .iter()
            .enumerate()
            .map(|(v, p)| *p + (0..n).map(|t| deltas[t][v] * w[t]).sum::<Vec3>())
            .map(|p| {
                scene.instances[instance]
                    .world_from_local
                    .transform_point3(p)
            })
            .collect();
        assert_close(
            &drawn(&scene, &pose, instance),
            &[want],
            &format!("AnimatedMorphCube key {key}"),
        );
    }

    // SimpleMorph at rest: its mesh's default weights, 0.5 and 0.5.
    let path = dir.join("SimpleMorph/SimpleMorph.gltf");
    let scene = import_file(&path, &ImportOptions::default())
        .expect("loads")
        .scene;
    assert_eq!(scene.meshes[0].weights, [0.5, 0.5]);
    let (document, buffers, _) = gltf::import(&path).expect("gltf imports it");
    let primitive = document
        .meshes()
        .next()
        .expect("mesh")
        .primitives()
        .next()
        .expect("p");
    let (base, deltas) = positions_and_deltas(&primitive, &buffers);
    // Generated flat normals split the vertices per triangle: the triangle is vertices
    // 0, 1, 2 either way.
    let want: Vec<Vec3> = (0..base.len())
        .map(|v| base[v] + (deltas[0][v] + deltas[1][v]) * 0.5)
        .map(|p| scene.instances[0].world_from_local.transform_point3(p))
        .collect();
    let rest = scene.rest_pose().expect("a rest pose");
    assert_close(&drawn(&scene, &rest, 0), &[want], "SimpleMorph at rest");
}

/// A triangle bound to joints `joints` (JOINTS_0, u16) with weights 1, 0, 0, 0, on
/// node 0 with skin `skins` (JSON), node 1 and node 2 in the scene, node 3 not.
fn skinned_triangle(joints: [u16; 4], skins: &str) -> String {
    let mut bytes: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    for _ in 0..3 {
        bytes.extend(joints.iter().flat_map(|j| j.to_le_bytes()));
    }
    for _ in 0..3 {
        bytes.extend([1f32, 0., 0., 0.].iter().flat_map(|v| v.to_le_bytes()));
    }
    // One inverse bind matrix (identity).
    bytes.extend(
        Mat4::IDENTITY
            .to_cols_array()
            .iter()
            .flat_map(|v| v.to_le_bytes()),
    );
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0, 1, 2]}}],
            "nodes": [{{"mesh": 0, "skin": 0}}, {{"translation": [0, 1, 0]}}, {{}}, {{}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "JOINTS_0": 1, "WEIGHTS_0": 2}}}}]}}],
            "accessors": [
                {{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}},
                {{"bufferView": 1, "componentType": 5123, "count": 3, "type": "VEC4"}},
                {{"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC4"}},
                {{"bufferView": 3, "componentType": 5126, "count": 1, "type": "MAT4"}}],
            "bufferViews": [{{"buffer": 0, "byteLength": 36}},
                            {{"buffer": 0, "byteOffset": 36, "byteLength": 24}},
                            {{"buffer": 0, "byteOffset": 60, "byteLength": 48}},
                            {{"buffer": 0, "byteOffset": 108, "byteLength": 64}}],
            "buffers": [{{"byteLength": {}, "uri": "{}"}}],
            "skins": {skins}}}"#,
        bytes.len(),
        common::data_uri(&bytes)
    )
}

#[test]
fn bad_skins_are_skipped_with_a_warning_and_the_mesh_still_draws() {
    let load = |json: String| {
        phong_gltf::import_slice(json.as_bytes(), None, &ImportOptions::default())
            .expect("a bad skin never stops the import")
    };
    // A good skin: joint 0 is node 1, one unit up; the triangle follows it.
    let good = load(skinned_triangle([0, 0, 0, 0], r#"[{"joints": [1]}]"#));
    assert_eq!(good.scene.instances[0].skin, Some(0));
    let rest = good.scene.rest_pose().expect("a hierarchy");
    let moved = good.scene.deformed(&rest)[0].primitives[0].positions[1];
    assert_eq!(moved, [1.0, 1.0, 0.0]);
    assert!(
        good.scene.bounds.max.y >= 2.0 - 1e-6,
        "{:?}",
        good.scene.bounds
    );

    for (joints, skins, needle) in [
        (
            [3, 0, 0, 0],
            r#"[{"joints": [1]}]"#,
            "names joint 3 of skin 0, which has 1",
        ),
        (
            [0, 0, 0, 0],
            r#"[{"joints": [3]}]"#,
            "joint node 3 is not in the scene",
        ),
        (
            [0, 0, 0, 0],
            r#"[{"joints": [7]}]"#,
            "joint node 7 is not in the scene",
        ),
        (
            [0, 0, 0, 0],
            r#"[{"joints": [1, 2], "inverseBindMatrices": 3}]"#,
            "1 inverse bind matrices for 2 joints",
        ),
        ([0, 0, 0, 0], r#"[{"joints": []}]"#, "0 joints"),
        ([0, 0, 0, 0], r#"[{"joints": "all"}]"#, "skin 0"),
        ([0, 0, 0, 0], r#"{"joints": [1]}"#, "skins: not an array"),
    ] {
        let import = load(skinned_triangle(joints, skins));
        let warnings = import.report.warnings.join("\n");
        assert!(warnings.contains(needle), "{skins}: {warnings}");
        assert_eq!(import.scene.instances[0].skin, None, "{skins}");
        assert_eq!(import.scene.meshes[0].triangle_count(), 1);
    }
}
