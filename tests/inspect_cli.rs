//! End-to-end tests of `phong inspect`: the report of real files, its stable JSON form
//! against golden files, and clean failures.
//!
//! Golden files live in `tests/golden/`; after an intentional change, regenerate them
//! with `UPDATE_GOLDEN=1 cargo test --test inspect_cli` and review the diff.

use std::process::{Command, Output};

use phong_test_support::{repo_root, shared_dir};
use serde_json::Value;

fn phong(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_phong"))
        .args(args)
        .output()
        .expect("run phong")
}

fn inspect_json(file: &str) -> Value {
    let out = phong(&["inspect", "--json", file]);
    assert!(
        out.status.success(),
        "{file}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

/// Equal as JSON, numbers within a relative 1e-6 (the BRDF error sums differ in the last
/// bits between libm builds).
fn assert_json_close(got: &Value, want: &Value, path: &str) {
    match (got, want) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (
                a.as_f64().unwrap_or(f64::NAN),
                b.as_f64().unwrap_or(f64::NAN),
            );
            assert!(
                (a - b).abs() <= 1e-6 * a.abs().max(b.abs()).max(1e-12),
                "{path}: {a} != {b}"
            );
        }
        (Value::Array(a), Value::Array(b)) => {
            assert_eq!(a.len(), b.len(), "{path}: lengths");
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                assert_json_close(x, y, &format!("{path}[{i}]"));
            }
        }
        (Value::Object(a), Value::Object(b)) => {
            let keys = |m: &serde_json::Map<String, Value>| m.keys().cloned().collect::<Vec<_>>();
            assert_eq!(keys(a), keys(b), "{path}: keys");
            for (k, v) in a {
                assert_json_close(v, &b[k], &format!("{path}.{k}"));
            }
        }
        _ => assert_eq!(got, want, "{path}"),
    }
}

#[test]
fn golden_reports_of_small_real_models() {
    let Some(shared) = shared_dir("the inspect golden tests") else {
        return;
    };
    let cases = [
        (
            "KHR_lights_punctual-SpecExample/lights.gltf",
            "lights_spec_example.json",
        ),
        (
            "Bevy-Cubes-PointLight/Cubes.glb",
            "bevy_cubes_point_light.json",
        ),
        ("Cameras/Cameras.gltf", "cameras.json"),
    ];
    for (model, golden) in cases {
        let file = shared.join("gltf/real").join(model);
        let got = inspect_json(&file.to_string_lossy());
        let golden = repo_root().join("tests/golden").join(golden);
        if std::env::var_os("UPDATE_GOLDEN").is_some() {
            let text = serde_json::to_string_pretty(&got).expect("JSON") + "\n";
            std::fs::write(&golden, text).expect("write golden file");
            continue;
        }
        let text = std::fs::read_to_string(&golden)
            .unwrap_or_else(|e| panic!("{}: {e}", golden.display()));
        let want: Value = serde_json::from_str(&text).expect("golden JSON");
        assert_json_close(&got, &want, model);
    }
}

#[test]
fn the_stable_fields_are_there_and_gl_lights_are_eval_lights() {
    let Some(shared) = shared_dir("the inspect interface test") else {
        return;
    };
    let file = shared.join("gltf/real/BlenderIO-24_animation_pointer/24_animation_pointer.gltf");
    let report = inspect_json(&file.to_string_lossy());
    assert_eq!(report["triangles"], 14_436);
    assert!(
        report["materials"]
            .as_array()
            .is_some_and(|m| m.len() == 14)
    );
    assert!(report["cameras"].as_array().is_some_and(|c| c.len() == 4));
    assert!(report["warnings"].as_array().is_some_and(|w| {
        w.iter().any(|w| {
            w.as_str()
                .is_some_and(|s| s.starts_with("ignored extension "))
        })
    }));
    let lights = report["lights"].as_array().expect("lights");
    let types: Vec<&str> = lights.iter().filter_map(|l| l["type"].as_str()).collect();
    assert_eq!(types.iter().filter(|t| **t == "spot").count(), 3);
    assert_eq!(types.iter().filter(|t| **t == "directional").count(), 1);
    // Each `gl` is a `phong eval` light: evaluating with it succeeds.
    let eval_input = serde_json::json!({
        "lights": lights.iter().map(|l| l["gl"].clone()).collect::<Vec<_>>(),
        "vertices": [{"position": [0, 0, 0], "normal": [0, 1, 0]}]
    });
    let mut child = Command::new(env!("CARGO_BIN_EXE_phong"))
        .args(["eval"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run phong eval");
    use std::io::Write;
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(eval_input.to_string().as_bytes())
        .expect("write");
    let out = child.wait_with_output().expect("wait");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn text_report_names_materials_lights_and_warnings() {
    let Some(shared) = shared_dir("the inspect text test") else {
        return;
    };
    let file = shared.join("gltf/real/KHR_lights_punctual-SpecExample/lights.gltf");
    let out = phong(&["inspect", &file.to_string_lossy()]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "1724 triangles drawn",
        "material 0",
        "light 2",
        "spot",
        "cone fit",
        "error against the glTF BRDF",
        "warnings:",
        "not placed",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in:\n{text}");
    }
}

#[test]
fn a_file_that_does_not_load_exits_1_with_one_message() {
    let dir = std::env::temp_dir().join(format!("phong-inspect-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let cases = [
        ("not_json.gltf", b"this is not JSON".to_vec(), "not a valid glTF file"),
        ("truncated.glb", b"glTF\x02\x00\x00\x00\xff\x00\x00\x00".to_vec(), "GLB container"),
        (
            "escape.gltf",
            br#"{"asset":{"version":"2.0"},"buffers":[{"uri":"../../etc/passwd","byteLength":12}],"bufferViews":[{"buffer":0,"byteLength":12}],"accessors":[{"bufferView":0,"componentType":5126,"count":1,"type":"VEC3","min":[0,0,0],"max":[0,0,0]}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]}"#.to_vec(),
            "leaves the glTF's folder",
        ),
        (
            "required.gltf",
            br#"{"asset":{"version":"2.0"},"extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"]}"#.to_vec(),
            "requires extension KHR_draco_mesh_compression",
        ),
    ];
    for (name, bytes, message) in cases {
        let path = dir.join(name);
        std::fs::write(&path, bytes).expect("write");
        let out = phong(&["inspect", &path.to_string_lossy()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{name}: {stderr}");
        assert!(out.stdout.is_empty(), "{name}");
        assert!(stderr.contains(message), "{name}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{name}: {stderr}");
    }
    let out = phong(&["inspect", "/nonexistent/model.gltf"]);
    assert_eq!(out.status.code(), Some(1));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `animations` lists each animation: name, duration, channels, and channels by target.
#[test]
fn animations_are_listed_with_their_channels_by_target() {
    let Some(shared) = shared_dir("the inspect animation test") else {
        return;
    };
    let file = shared.join("gltf/animated/CesiumMan/CesiumMan.glb");
    let report = inspect_json(&file.to_string_lossy());
    let animations = report["animations"].as_array().expect("animations");
    assert_eq!(animations.len(), 1);
    let a = &animations[0];
    assert_eq!(a["channels"], 57);
    assert!((a["duration"].as_f64().expect("seconds") - 2.0).abs() < 1e-3);
    assert_eq!(
        a["targets"],
        serde_json::json!({"translation": 19, "rotation": 19, "scale": 19, "weights": 0, "pointer": 0})
    );
    let file =
        shared.join("gltf/animated/BlenderIO-24_animation_pointer/24_animation_pointer.gltf");
    let report = inspect_json(&file.to_string_lossy());
    assert_eq!(report["animations"][0]["targets"]["pointer"], 70);
    let text = phong(&["inspect", &file.to_string_lossy()]);
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(
        text.contains("animation 0 AllAnimatedProperties: 10.017 s, 70 channels"),
        "{text}"
    );
}
