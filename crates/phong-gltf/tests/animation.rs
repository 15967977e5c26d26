//! Animations as imported: every animated file of the shared corpus with its facts.json
//! counts; InterpolationTest's STEP, LINEAR and CUBICSPLINE samplers against answers
//! worked out here; bad animation data skipped with one warning a channel while the
//! scene still loads.
//!
//! Conventions (glTF 2.0, Appendix C): before the first key the first value holds, after
//! the last the last; STEP holds a key until the next; LINEAR slerps rotations along the
//! shorter arc; CUBICSPLINE keys are (in-tangent, value, out-tangent) and the Hermite
//! tangents are scaled by the interval's length.

mod common;

use common::data_uri;
use phong_gltf::{ImportOptions, import_file, import_slice};
use phong_scene::animation::{AnimationTarget, NodeProperty};

fn animated_dir() -> Option<std::path::PathBuf> {
    phong_test_support::shared_dir("the animated glTF corpus").map(|d| d.join("gltf/animated"))
}

#[test]
fn every_animated_file_loads_with_its_facts_counts() {
    let Some(files) = phong_test_support::animated_facts("the animated corpus's counts") else {
        return;
    };
    assert_eq!(files.len(), 11);
    for (path, fact) in &files {
        let import = import_file(path, &ImportOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let animations = &import.scene.animations;
        let name = path.display();
        assert_eq!(
            animations.len() as u64,
            fact["animations"].as_u64().expect("count"),
            "{name}"
        );
        let report = phong_gltf::inspect::InspectReport::new(&import);
        let count = |key: &str| fact[key].as_u64().expect("a count") as usize;
        assert_eq!(report.skins.len(), count("skins"), "{name}");
        let joints: usize = report.skins.iter().map(|s| s.joints).sum();
        assert_eq!(joints, count("joints"), "{name}");
        assert!(
            report.skins.iter().all(|s| s.instances > 0),
            "{name}: {:?}",
            report.skins
        );
        assert_eq!(report.morph_meshes, count("morph_meshes"), "{name}");
        assert_eq!(report.morph_targets, count("morph_targets"), "{name}");
        let channels: usize = animations.iter().map(|a| a.channels.len()).sum();
        assert_eq!(
            channels as u64,
            fact["channels"].as_u64().expect("count"),
            "{name}: {:?}",
            import.report.warnings
        );
        let durations: Vec<f64> = fact["durations"]
            .as_array()
            .expect("durations")
            .iter()
            .map(|d| d.as_f64().expect("a number"))
            .collect();
        for (animation, want) in animations.iter().zip(&durations) {
            assert!(
                (f64::from(animation.duration_s()) - want).abs() < 1e-3,
                "{name}: duration {} against {want}",
                animation.duration_s()
            );
        }
        assert!(
            !import.report.warnings.iter().any(|w| w.contains("skipped")),
            "{name}: {:?}",
            import.report.warnings
        );
    }
}

fn close(got: &[f32], want: &[f32]) -> bool {
    got.len() == want.len() && got.iter().zip(want).all(|(g, w)| (g - w).abs() < 1e-4)
}

#[test]
fn interpolation_test_gives_the_worked_answers() {
    let Some(dir) = animated_dir() else { return };
    let import = import_file(
        &dir.join("InterpolationTest/InterpolationTest.glb"),
        &ImportOptions::default(),
    )
    .expect("loads");
    let sampler = |name: &str| {
        let a = import
            .scene
            .animations
            .iter()
            .find(|a| a.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no animation {name}"));
        a.channels[0].sampler.clone()
    };
    // Scale keys at 0.0417, 0.4167, 0.875, 1.25, 1.6667 s alternate 1 and 0.5.
    let (t0, t1) = (0.041_666_668, 0.416_666_66);
    let mid = (t0 + t1) / 2.0;
    let step = sampler("Step Scale");
    assert!(close(&step.sample(0.0), &[1.0; 3]), "before the first key");
    assert!(
        close(&step.sample(0.6), &[0.5; 3]),
        "key 1 holds until key 2"
    );
    assert!(close(&step.sample(3.0), &[1.0; 3]), "after the last key");
    let linear = sampler("Linear Scale");
    assert!(close(&linear.sample(mid), &[0.75; 3]));
    // The file's scale tangents are zero: the Hermite curve is the smoothstep, 0.75
    // half way and 1 - 0.5 (3/16 - 2/64) = 0.921875 a quarter of the way.
    let cubic = sampler("CubicSpline Scale");
    assert!(
        close(&cubic.sample(mid), &[0.75; 3]),
        "{:?}",
        cubic.sample(mid)
    );
    let quarter = t0 + (t1 - t0) / 4.0;
    assert!(close(&cubic.sample(quarter), &[0.921_875; 3]));
    // Rotations about -z: identity at 0 s, 45 degrees at 0.4167 s; half way 22.5.
    let half = 0.416_666_66 / 2.0;
    let angle = 22.5f32.to_radians() / 2.0;
    let want = [0.0, 0.0, -angle.sin(), angle.cos()];
    let rotation = sampler("Linear Rotation");
    assert!(rotation.rotation);
    assert!(
        close(&rotation.sample(half), &want),
        "{:?}",
        rotation.sample(half)
    );
    let step = sampler("Step Rotation");
    assert!(close(&step.sample(0.4), &[0.0, 0.0, 0.0, 1.0]));
    // Translations: STEP holds key 1, (0, 10, 0) from 0.4583 s; the CUBICSPLINE keys'
    // tangents are zero, so half way between (3.3052, 6.6401) and (3.3052, 10) is the
    // mean.
    let step = sampler("Step Translation");
    assert!(close(&step.sample(0.5), &[0.0, 10.0, 0.0]));
    let cubic = sampler("CubicSpline Translation");
    let got = cubic.sample(half);
    assert!(
        (got[0] - 3.3052).abs() < 1e-3 && (got[1] - 8.32).abs() < 1e-2,
        "{got:?}"
    );
    let linear = sampler("Linear Translation");
    assert_eq!(
        import.scene.animations[8].channels[0].target,
        AnimationTarget::Node {
            node: 10,
            property: NodeProperty::Translation
        }
    );
    assert!(
        close(&linear.sample(half), &[-3.2976, 8.3105, 0.0]),
        "{:?}",
        linear.sample(half)
    );
}

/// A triangle with `animations` (JSON) and a buffer of `floats` after its positions
/// (accessor 1 onwards as `accessors`).
fn animated(floats: &[f32], accessors: &str, animations: &str) -> String {
    let mut bytes: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    bytes.extend(floats.iter().flat_map(|v| v.to_le_bytes()));
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
            "nodes": [{{"mesh": 0}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
            "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3,
                           "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}}{accessors}],
            "bufferViews": [{{"buffer": 0, "byteLength": 36}},
                            {{"buffer": 0, "byteOffset": 36, "byteLength": {}}}],
            "buffers": [{{"byteLength": {}, "uri": "{}"}}],
            "animations": {animations}}}"#,
        floats.len() * 4,
        bytes.len(),
        data_uri(&bytes)
    )
}

/// A scalar accessor of `count` floats from float `at` of the second view.
fn scalars(at: usize, count: usize) -> String {
    format!(
        r#", {{"bufferView": 1, "byteOffset": {}, "componentType": 5126, "count": {count}, "type": "SCALAR"}}"#,
        at * 4
    )
}

fn vec3s(at: usize, count: usize) -> String {
    format!(
        r#", {{"bufferView": 1, "byteOffset": {}, "componentType": 5126, "count": {count}, "type": "VEC3"}}"#,
        at * 4
    )
}

#[test]
fn bad_animation_data_is_skipped_with_a_warning_naming_it() {
    // Floats: times 0 1 2 | times 0 1 1 | times -1 0 | translations 3 x 3 | NaN time
    let floats = [
        0.0,
        1.0,
        2.0,
        0.0,
        1.0,
        1.0,
        -1.0,
        0.0,
        0.0,
        0.0,
        0.0,
        1.0,
        1.0,
        1.0,
        2.0,
        2.0,
        2.0,
        f32::NAN,
    ];
    let accessors = [
        scalars(0, 3),  // 1: good times
        scalars(3, 3),  // 2: times that repeat
        scalars(6, 2),  // 3: a negative time
        vec3s(8, 3),    // 4: three translations
        scalars(17, 1), // 5: a NaN time
        vec3s(8, 2),    // 6: two translations
    ]
    .concat();
    let channel =
        |sampler: usize, target: &str| format!(r#"{{"sampler": {sampler}, "target": {target}}}"#);
    let node = r#"{"node": 0, "path": "translation"}"#;
    let samplers = r#"[{"input": 1, "output": 4}, {"input": 2, "output": 4},
        {"input": 3, "output": 6}, {"input": 5, "output": 4}, {"input": 1, "output": 6},
        {"input": 1, "output": 4, "interpolation": "BEZIER"}]"#;
    let channels = [
        channel(0, node),                                    // good
        channel(1, node),                                    // times repeat
        channel(2, node),                                    // negative time
        channel(3, node),                                    // NaN time
        channel(4, node),                                    // counts differ
        channel(5, node),                                    // unknown interpolation
        channel(9, node),                                    // no such sampler
        channel(0, r#"{"node": 7, "path": "translation"}"#), // no such node
        channel(0, r#"{"node": 0, "path": "colour"}"#),      // no such path
        channel(
            0,
            r#"{"path": "pointer", "extensions": {"KHR_animation_pointer":
            {"pointer": "/materials/3/emissiveFactor"}}}"#,
        ), // no such material
        channel(
            0,
            r#"{"path": "pointer", "extensions": {"KHR_animation_pointer":
            {"pointer": "/textures"}}}"#,
        ), // not a property
    ]
    .join(",");
    let animations = format!(
        r#"[{{"name": "mixed", "samplers": {samplers}, "channels": [{channels}]}},
            {{"channels": "not a list"}}]"#
    );
    let json = animated(&floats, &accessors, &animations);
    let import = import_slice(json.as_bytes(), None, &ImportOptions::default())
        .expect("bad animations never stop the import");
    let mixed = &import.scene.animations[0];
    assert_eq!(mixed.channels.len(), 1, "{:?}", import.report.warnings);
    assert_eq!(mixed.duration_s(), 2.0);
    assert_eq!(mixed.channels[0].sampler.sample(1.5), [1.5, 1.5, 1.5]);
    let skipped: Vec<&String> = import
        .report
        .warnings
        .iter()
        .filter(|w| w.ends_with("skipped"))
        .collect();
    for (channel, words) in [
        (1, "do not increase"),
        (2, "finite time of 0 or more"),
        (3, "non-finite value NaN"),
        (4, "6 values for 3 keys"),
        (5, "\"BEZIER\""),
        (6, "sampler 9 does not exist"),
        (7, "node 7 does not exist"),
        (8, "\"colour\""),
        (9, "materials 3 does not exist"),
        (10, "does not name a property"),
    ] {
        let prefix = format!("animation 0 channel {channel}: ");
        assert!(
            skipped
                .iter()
                .any(|w| w.starts_with(&prefix) && w.contains(words)),
            "channel {channel} ({words}): {skipped:#?}"
        );
    }
    assert!(
        skipped.iter().any(|w| w.starts_with("animation 1: ")),
        "{skipped:#?}"
    );
    assert_eq!(skipped.len(), 11, "{skipped:#?}");
}
