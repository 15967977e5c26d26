//! phong-gltf on files nobody here wrote: every model of `../shared/gltf/real/` imports
//! with the counts of its MANIFEST.md, and every file of `../shared/gltf/invalid/` (the
//! Khronos validator's corpus and other loaders' malformed files) either loads or is
//! rejected with an error, never a panic, in bounded time.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use phong_gltf::{ImportOptions, import_file};
use phong_scene::PunctualKind;
use phong_scene::SceneLimits;
use phong_test_support::shared_dir;

/// (file under real/, drawn triangles, lights (directional, point, spot), materials, cameras).
/// Triangles and lights are MANIFEST.md's columns; materials and cameras are the counts of
/// each file's `materials` and `cameras` arrays (MANIFEST names them for 2CylinderEngine,
/// FlightHelmet, MixedLightingExample, the spec example and the Blender animation file).
const REAL: &[(&str, usize, [usize; 3], usize, usize)] = &[
    (
        "2CylinderEngine/2CylinderEngine.glb",
        121_496,
        [0, 0, 0],
        34,
        1,
    ),
    ("Bevy-CornellBox/CornellBox.glb", 36, [0, 0, 0], 5, 0),
    ("Bevy-Cubes-PointLight/Cubes.glb", 36, [0, 1, 0], 3, 0),
    (
        "Bevy-MixedLightingExample/MixedLightingExample.gltf",
        40_898,
        [1, 0, 0],
        8,
        0,
    ),
    (
        "BlenderIO-01_alpha_blend/01_alpha_blend.gltf",
        14,
        [0, 0, 0],
        2,
        0,
    ),
    (
        "BlenderIO-01_alpha_mask/01_alpha_mask.gltf",
        2,
        [0, 0, 0],
        1,
        0,
    ),
    (
        "BlenderIO-01_single_vs_double_sided/01_single_vs_double_sided.gltf",
        1_480,
        [0, 0, 0],
        2,
        0,
    ),
    ("BlenderIO-01_unlit/01_unlit.gltf", 88, [0, 0, 0], 2, 0),
    (
        "BlenderIO-04_sphere_specular_glossiness/04_sphere_specular_glossiness.gltf",
        960,
        [0, 0, 0],
        1,
        0,
    ),
    (
        "BlenderIO-12_orm_two_uvmaps/12_orm_two_uvmaps.gltf",
        12,
        [0, 0, 0],
        1,
        0,
    ),
    (
        "BlenderIO-14_emission_strength/14_emission_strength.gltf",
        17_280,
        [0, 0, 0],
        18,
        0,
    ),
    (
        "BlenderIO-22_vertex_color/22_vertex_color.gltf",
        5,
        [0, 0, 0],
        0,
        0,
    ),
    (
        "BlenderIO-24_animation_pointer/24_animation_pointer.gltf",
        14_436,
        [1, 0, 3],
        14,
        4,
    ),
    ("BoxTextured/glTF/BoxTextured.gltf", 12, [0, 0, 0], 1, 0),
    (
        "BoxTextured/glTF-Binary/BoxTextured.glb",
        12,
        [0, 0, 0],
        1,
        0,
    ),
    (
        "BoxTextured/glTF-Embedded/BoxTextured.gltf",
        12,
        [0, 0, 0],
        1,
        0,
    ),
    (
        "BoxTextured/glTF-pbrSpecularGlossiness/BoxTextured.gltf",
        12,
        [0, 0, 0],
        1,
        0,
    ),
    ("BoxVertexColors/BoxVertexColors.glb", 12, [0, 0, 0], 1, 0),
    ("Cameras/Cameras.gltf", 2, [0, 0, 0], 0, 2),
    ("FlightHelmet/FlightHelmet.gltf", 94_722, [0, 0, 0], 6, 0),
    (
        "KHR_lights_punctual-SpecExample/lights.gltf",
        1_724,
        [1, 1, 1],
        1,
        2,
    ),
    ("Magnum-LightTypes/light.gltf", 0, [1, 1, 3], 0, 0),
    (
        "MorphPrimitivesTest/MorphPrimitivesTest.gltf",
        32,
        [0, 0, 0],
        2,
        0,
    ),
    ("PalmTree/PalmTree.gltf", 10_124, [0, 0, 0], 4, 0),
    (
        "SimpleSparseAccessor/SimpleSparseAccessor.gltf",
        12,
        [0, 0, 0],
        0,
        0,
    ),
    (
        "TextureTransformTest/TextureTransformTest.gltf",
        24,
        [0, 0, 0],
        9,
        0,
    ),
    (
        "TriangleWithoutIndices/triangle-without-indices.gltf",
        1,
        [0, 0, 0],
        0,
        0,
    ),
];

fn light_counts(scene: &phong_scene::Scene) -> [usize; 3] {
    let mut counts = [0; 3];
    for light in &scene.lights {
        match light.source.map(|s| s.kind) {
            Some(PunctualKind::Directional) => counts[0] += 1,
            Some(PunctualKind::Point) => counts[1] += 1,
            Some(PunctualKind::Spot { .. }) => counts[2] += 1,
            None => {}
        }
    }
    counts
}

#[test]
fn every_real_model_imports_with_its_manifest_counts() {
    let Some(shared) = shared_dir("the real-model import test") else {
        return;
    };
    let real = shared.join("gltf/real");
    let mut checked = 0;
    for &(file, triangles, lights, materials, cameras) in REAL {
        let import = import_file(&real.join(file), &ImportOptions::default())
            .unwrap_or_else(|e| panic!("{file}: {e}"));
        let scene = &import.scene;
        assert_eq!(
            scene.drawn_triangles(),
            triangles,
            "{file}: triangles drawn"
        );
        assert_eq!(
            light_counts(scene),
            lights,
            "{file}: lights (directional, point, spot)"
        );
        assert_eq!(scene.materials.len(), materials, "{file}: materials");
        assert_eq!(scene.cameras.len(), cameras, "{file}: cameras");
        // What the importer builds keeps every rule a scene JSON is checked against.
        scene
            .validate(&SceneLimits::DEFAULT)
            .unwrap_or_else(|e| panic!("{file}: the imported scene breaks a rule: {e}"));
        checked += 1;
    }
    // Mesh_PrimitiveMode: 16 files, points and lines draw 0 triangles, the others 2.
    for k in 0..16 {
        let file = format!("Mesh_PrimitiveMode/Mesh_PrimitiveMode_{k:02}.gltf");
        let import = import_file(&real.join(&file), &ImportOptions::default())
            .unwrap_or_else(|e| panic!("{file}: {e}"));
        let expected = if matches!(k, 0..=3 | 7..=10) { 0 } else { 2 };
        assert_eq!(import.scene.drawn_triangles(), expected, "{file}");
        checked += 1;
    }
    // Points and lines are skipped with a warning; strips and fans become triangles.
    let points = import_file(
        &real.join("Mesh_PrimitiveMode/Mesh_PrimitiveMode_00.gltf"),
        &ImportOptions::default(),
    )
    .expect("imports");
    assert!(
        points
            .report
            .warnings
            .iter()
            .any(|w| w.contains("Points skipped")),
        "{:?}",
        points.report.warnings
    );
    // Negative scale (-1.56) flips the winding of PalmTree's node 0.
    let palm = import_file(
        &real.join("PalmTree/PalmTree.gltf"),
        &ImportOptions::default(),
    )
    .expect("imports");
    assert!(
        palm.scene
            .instances
            .iter()
            .any(|i| i.flips_winding && i.node == 0)
    );
    assert!(palm.scene.instances.iter().any(|i| !i.flips_winding));
    // Every .gltf/.glb under real/ is covered by the lists above.
    let files = phong_test_support::gltf_files(&real);
    assert_eq!(
        files.len(),
        checked,
        "a model of real/ is missing from the test"
    );
}

/// Every real model imports from its file (for a large GLB such as the engine, which
/// `large_glb_files_are_read_ahead_and_small_ones_whole` in phong-gltf checks: JSON read
/// ahead, the helper reading the file and, as its timing allows, mapping materials during
/// the parse, the conversion shared) exactly as from its bytes in memory on this thread
/// alone. `prefilled_mappings_change_no_import` covers the prefill without the timing.
#[test]
fn file_imports_equal_in_memory_imports() {
    let Some(shared) = shared_dir("the file against in-memory import test") else {
        return;
    };
    let real = shared.join("gltf/real");
    let options = ImportOptions::default();
    for &(file, ..) in REAL {
        let path = real.join(file);
        let from_file = import_file(&path, &options).unwrap_or_else(|e| panic!("{file}: {e}"));
        let bytes = std::fs::read(&path).expect("read");
        let mut in_memory = phong_gltf::import_slice(&bytes, path.parent(), &options)
            .unwrap_or_else(|e| panic!("{file}: {e}"));
        // Only the file import knows the file itself.
        in_memory.report.files_read.insert(0, path.clone());
        assert!(from_file == in_memory, "{file}: the two imports differ");
    }
}

/// Error codes of the validator after which nothing in the file can be used.
fn fatal(code: &str) -> bool {
    code.starts_with("GLB_") || matches!(code, "INVALID_JSON" | "NODE_LOOP")
}

/// Validator-valid files phong rejects on purpose, with the reason.
const REJECTED_VALID: &[(&str, &str)] = &[
    (
        "base/data/asset/min_version_valid.gltf",
        "asset.minVersion 2.1: the file asks for more than the glTF 2.0 phong implements",
    ),
    (
        "base/data/accessor/unknown_type.gltf",
        "accessor type outside glTF 2.0's list (the gltf crate refuses it)",
    ),
    (
        "ext/KHR_lights_punctual/data/light/unknown_type.gltf",
        "light type outside the extension's list",
    ),
    (
        "base/data/glb/extra_data.glb",
        "bytes after the GLB's declared length (the gltf crate refuses them)",
    ),
    (
        "base/data/json/integer_written_as_float.gltf",
        "indices written as floats (1.0): the gltf crate's JSON schema wants integers",
    ),
    (
        "base/data/root/named_objects.gltf",
        "a drawn mesh reads a buffer with no data (no uri in a .gltf)",
    ),
    (
        "base/data/root/unused_objects.gltf",
        "a drawn mesh reads a buffer with no data (no uri in a .gltf)",
    ),
];

#[test]
fn invalid_corpus_loads_or_fails_cleanly_never_panics() {
    let Some(shared) = shared_dir("the malformed-file corpus test") else {
        return;
    };
    let invalid = shared.join("gltf/invalid");
    let files = phong_test_support::gltf_files(&invalid);
    assert!(files.len() > 400, "the corpus has {} files", files.len());
    let (mut loaded, mut rejected) = (0, 0);
    let mut problems = Vec::new();
    for path in &files {
        let start = Instant::now();
        let result = std::panic::catch_unwind(|| import_file(path, &ImportOptions::default()));
        let elapsed = start.elapsed();
        let name = path
            .strip_prefix(&invalid)
            .unwrap_or(path)
            .display()
            .to_string();
        let Ok(result) = result else {
            problems.push(format!("{name}: panicked"));
            continue;
        };
        if elapsed > Duration::from_secs(5) {
            problems.push(format!("{name}: took {elapsed:?}"));
        }
        let report = PathBuf::from(format!("{}.report.json", path.display()));
        let codes: Vec<String> = std::fs::read_to_string(&report)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .map(|v| {
                v["issues"]["messages"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .filter(|m| m["severity"] == 0)
                    .filter_map(|m| m["code"].as_str().map(str::to_owned))
                    .collect()
            })
            .unwrap_or_default();
        match &result {
            Ok(import) => {
                loaded += 1;
                if let Err(e) = import.scene.validate(&SceneLimits::DEFAULT) {
                    problems.push(format!("{name}: loaded a scene that breaks a rule: {e}"));
                }
                if let Some(code) = codes.iter().find(|c| fatal(c)) {
                    problems.push(format!("{name}: loaded, but the validator reports {code}"));
                }
            }
            Err(error) => {
                rejected += 1;
                let message = error.to_string();
                assert!(!message.is_empty());
                let relative = name.strip_prefix("glTF-Validator/test/").unwrap_or(&name);
                if report.exists()
                    && codes.is_empty()
                    && !REJECTED_VALID.iter().any(|(f, _)| *f == relative)
                {
                    problems.push(format!(
                        "{name}: valid for the validator, rejected: {message}"
                    ));
                }
            }
        }
    }
    eprintln!(
        "{} files: {loaded} loaded, {rejected} rejected",
        files.len()
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
