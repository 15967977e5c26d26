//! Every input the fuzzers once crashed on (`fuzz/regressions/<target>/`), replayed through
//! the same target function (`fuzz/targets.rs`) without libFuzzer: a crash found once
//! stays fixed. Plus the documented outcome of each regression.

#[path = "../fuzz/targets.rs"]
mod targets;

use std::path::Path;

use phong_test_support::repo_root;

type Target = fn(&[u8]);

const TARGETS: &[(&str, Target)] = &[
    ("gltf_json", targets::gltf_json),
    ("glb", targets::glb),
    ("eval_json", targets::eval_json),
    ("scene_json", targets::scene_json),
    ("light_edits", targets::light_edits),
    ("texture", targets::texture),
];

#[test]
fn every_saved_fuzz_input_runs_without_a_panic() {
    let root = repo_root().join("fuzz/regressions");
    let mut replayed = 0;
    for (name, target) in TARGETS {
        let dir = root.join(name);
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries {
            let path = entry.expect("directory entry").path();
            let bytes = std::fs::read(&path).expect("read a regression input");
            let outcome = std::panic::catch_unwind(|| target(&bytes));
            assert!(outcome.is_ok(), "{name}: {} panics again", path.display());
            replayed += 1;
        }
    }
    assert!(
        replayed > 0,
        "no regression inputs under {}",
        root.display()
    );
}

fn import(relative: &str) -> Result<phong_gltf::Import, phong_gltf::ImportError> {
    let path = repo_root().join("fuzz/regressions").join(relative);
    let bytes = std::fs::read(&path).expect("read");
    phong_gltf::import_slice(&bytes, Path::new(&path).parent(), &Default::default())
}

/// `gltf` 1.4 unwraps a camera's projection object; phong reads the JSON and falls back to
/// a 45 degree perspective with a warning.
#[test]
fn camera_without_its_projection_object_gets_the_fallback_and_a_warning() {
    let import = import("gltf_json/camera-type-without-its-projection.gltf").expect("loads");
    assert_eq!(import.scene.cameras.len(), 1);
    assert!(
        import
            .report
            .warnings
            .iter()
            .any(|w| w.contains("camera 0") && w.contains("45 degree perspective")),
        "{:?}",
        import.report.warnings
    );
}

/// The structure-aware scene fuzzer's first find: a valid scene with nothing drawn has
/// empty bounds (infinities), which the scene JSON wrote as `null` and could not read
/// back. The bounds are now left out when empty; the target reads the JSON back.
#[test]
fn an_empty_scene_is_written_as_json_that_reads_back() {
    let bytes = std::fs::read(
        repo_root().join("fuzz/regressions/scene_json/empty-bounds-written-as-null.bin"),
    )
    .expect("read");
    targets::scene_json(&bytes);
}
