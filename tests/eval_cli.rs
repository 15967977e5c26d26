//! End-to-end tests of `phong eval`: the binary run as a user runs it, against the
//! contract in `docs/eval-format.md` and against Mesa's fixed-function pipeline.

use std::io::Write;
use std::process::{Command, Output, Stdio};

use phong_test_support::{repo_root, shared_dir};

use serde_json::{Value, json};

fn phong() -> Command {
    Command::new(env!("CARGO_BIN_EXE_phong"))
}

fn eval_stdin(input: &str, extra: &[&str]) -> Output {
    let mut child = phong()
        .arg("eval")
        .args(extra)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run phong");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(input.as_bytes())
        .expect("write stdin");
    child.wait_with_output().expect("wait")
}

fn ok_json(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "phong eval failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("output is JSON")
}

fn assert_close(got: &Value, want: &[f64]) {
    let got: Vec<f64> = got
        .as_array()
        .expect("array")
        .iter()
        .map(|v| v.as_f64().expect("number"))
        .collect();
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= 1e-6, "{got:?} vs {want:?}");
    }
}

#[test]
fn diffuse_example_prints_the_course_answer() {
    let file = repo_root().join("assets/examples/diffuse.json");
    let out = phong().arg("eval").arg(&file).output().expect("run");
    let v = ok_json(&out);
    assert_eq!(v["front"], json!([[0.72, 0.32, 0.16, 1.0]]), "exact digits");
    assert!(v.get("back").is_none() && v.get("secondary").is_none());
}

#[test]
fn every_bundled_example_evaluates_to_its_worked_answer() {
    let cases: [(&str, [f64; 4]); 4] = [
        ("defaults.json", [0.04, 0.04, 0.04, 1.0]),
        ("global-ambient.json", [0.04, 0.18, 0.06, 1.0]),
        ("light-ambient.json", [0.16, 0.2, 0.0, 1.0]),
        ("diffuse.json", [0.72, 0.32, 0.16, 1.0]),
    ];
    for (name, want) in cases {
        let file = repo_root().join("assets/examples").join(name);
        let v = ok_json(&phong().arg("eval").arg(&file).output().expect("run"));
        assert_close(&v["front"][0], &want);
    }
}

#[test]
fn the_contract_example_gives_the_contract_output() {
    let input = json!({
      "light_model": {"ambient": [0.0, 0.0, 0.0, 1.0], "local_viewer": false, "two_side": true, "separate_specular": true},
      "material": {
        "front": {"emission": [0,0,0,1], "ambient": [0.2,0.2,0.2,1], "diffuse": [0.8,0.8,0.8,1],
                  "specular": [0,0,0,1], "shininess": 0.0},
        "back":  {"emission": [0,0,0,1]}
      },
      "lights": [
        {"position": [2,4,7,1], "ambient": [0,0,0,1], "diffuse": [0.9,0.4,0.2,1], "specular": [1,1,1,1],
         "constant_attenuation": 1.0, "linear_attenuation": 0.0, "quadratic_attenuation": 0.0,
         "spot_direction": [0,0,-1], "spot_exponent": 0.0, "spot_cutoff": 180.0}
      ],
      "normalize": false,
      "vertices": [{"position": [2,4,3], "normal": [0,0,1]}],
      "shadow": {"plane": [0, 0, 1, 0], "light": [2, 4, 7, 1], "points": [[2, 4, 3]]}
    });
    let v = ok_json(&eval_stdin(&input.to_string(), &[]));
    assert_eq!(v["front"], json!([[0.72, 0.32, 0.16, 1.0]]));
    assert_eq!(v["back"], json!([[0.0, 0.0, 0.0, 1.0]]));
    assert_eq!(v["secondary"], json!([[0.0, 0.0, 0.0, 0.0]]));
    assert_eq!(
        v["shadow"]["matrix"],
        json!([
            [7.0, 0.0, -2.0, 0.0],
            [0.0, 7.0, -4.0, 0.0],
            [0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, -1.0, 7.0]
        ])
    );
    assert_eq!(v["shadow"]["points"], json!([[2.0, 4.0, 0.0]]));
}

#[test]
fn shadow_points_without_a_shadow_are_null() {
    let input = json!({
        "shadow": {"plane": [0, 0, 1, 0], "light": [0, 0, 5, 1],
                   "points": [[1, 1, 5], [1, 1, 6], [1, 1, -1], [1, 1, 2.5]]}
    });
    let v = ok_json(&eval_stdin(&input.to_string(), &[]));
    assert_eq!(
        v["shadow"]["points"],
        json!([null, null, null, [2.0, 2.0, 0.0]])
    );
    // Light in the plane: no shadow at all, the degenerate matrix still reported.
    let input =
        json!({"shadow": {"plane": [0, 0, 1, 0], "light": [3, 1, 0, 1], "points": [[1, 1, 1]]}});
    let v = ok_json(&eval_stdin(&input.to_string(), &[]));
    assert_eq!(v["shadow"]["points"], json!([null]));
    // The light defaults to lights[0]'s position (GL default: directional from +z).
    let input = json!({"shadow": {"points": [[1, 2, 3]]}});
    let v = ok_json(&eval_stdin(&input.to_string(), &[]));
    assert_eq!(v["shadow"]["points"], json!([[1.0, 2.0, 0.0]]));
}

#[test]
fn missing_fields_take_the_per_index_defaults() {
    // lights[0] defaults to white diffuse, lights[1] to black: only light 0 lights the vertex.
    let input = json!({
        "light_model": {"ambient": [0, 0, 0]},
        "material": {"front": {"ambient": [0, 0, 0], "diffuse": [1, 1, 1]}},
        "lights": [{}, {"position": [0, 0, 1, 0]}],
        "vertices": [{"position": [0, 0, 0], "normal": [0, 0, 1]}]
    });
    let v = ok_json(&eval_stdin(&input.to_string(), &[]));
    assert_eq!(v["front"], json!([[1.0, 1.0, 1.0, 1.0]]));
    // An RGB triple means alpha 1; a missing normal is GL's initial (0, 0, 1).
    let input = json!({"material": {"front": {"diffuse": [0.5, 0.5, 0.5]}}, "vertices": [{}]});
    let v = ok_json(&eval_stdin(&input.to_string(), &[]));
    assert_close(&v["front"][0], &[0.04, 0.04, 0.04, 1.0]);
    // No vertices: an empty answer.
    let v = ok_json(&eval_stdin("{}", &[]));
    assert_eq!(v["front"], json!([]));
}

#[test]
fn unclamped_reports_values_before_clamping() {
    let input = json!({
        "light_model": {"ambient": [0, 0, 0]},
        "material": {"front": {"emission": [2.0, -1.0, 0.5], "ambient": [0, 0, 0], "diffuse": [0, 0, 0]}},
        "vertices": [{}]
    });
    let clamped = ok_json(&eval_stdin(&input.to_string(), &[]));
    assert_eq!(clamped["front"], json!([[1.0, 0.0, 0.5, 1.0]]));
    let raw = ok_json(&eval_stdin(&input.to_string(), &["--unclamped"]));
    assert_eq!(raw["front"], json!([[2.0, -1.0, 0.5, 1.0]]));
}

#[test]
fn gltf_falloff_is_used_only_when_asked() {
    // Light at the origin, vertex 2 away, colour 16: GL (1, 0, 0) attenuation gives 16
    // (clamped to 1); KHR's window with range 4 gives 16 * (15/16) / 4 = 3.75.
    let base = r#"{"light_model": {"ambient": [0, 0, 0]}, "material": {"front": {"ambient": [0, 0, 0], "diffuse": [1, 1, 1]}},
                   "lights": [{"position": [0, 0, 0, 1], "diffuse": [16, 16, 16] LIGHT}], "vertices": [{"position": [0, 0, -2]}]}"#;
    let gl = ok_json(&eval_stdin(&base.replace("LIGHT", ""), &["--unclamped"]));
    assert_eq!(gl["front"], json!([[16.0, 16.0, 16.0, 1.0]]));
    let gltf = ok_json(&eval_stdin(
        &base.replace("LIGHT", r#", "falloff": {"model": "gltf", "range": 4}"#),
        &["--unclamped"],
    ));
    assert_eq!(gltf["front"], json!([[3.75, 3.75, 3.75, 1.0]]));
    let out = eval_stdin(
        &base.replace("LIGHT", r#", "falloff": {"model": "gltf", "range": -1}"#),
        &[],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("lights[0].falloff.range"));
}

/// Each bad input: exit status 2, nothing on standard output, one message naming the field.
#[test]
fn bad_input_exits_2_naming_the_field() {
    let cases = [
        (
            r#"{"lights":[{},{},{"spot_cutoff":100}]}"#,
            "lights[2].spot_cutoff: 100 is outside [0, 90] and is not 180",
        ),
        (
            r#"{"material":{"back":{"shininess":129}}}"#,
            "material.back.shininess: 129 is outside [0, 128]",
        ),
        (
            r#"{"lights":[{"linear_attenuation":-1}]}"#,
            "lights[0].linear_attenuation: -1 is outside",
        ),
        (
            r#"{"lights":[{"spot_direction":[0,0,0],"spot_cutoff":45}]}"#,
            "lights[0].spot_direction",
        ),
        (
            r#"{"lights":[{"diffuse":[1,2]}]}"#,
            "lights[0].diffuse: a colour has 3 (RGB) or 4 (RGBA) numbers",
        ),
        (
            r#"{"lights":[{"difuse":[1,2,3]}]}"#,
            "lights[0].difuse: unknown field `difuse`",
        ),
        (
            r#"{"light_model":{"two_side":"yes"}}"#,
            "light_model.two_side: invalid type",
        ),
        (
            r#"{"vertices":[{"position":[1e39,0,0]}]}"#,
            "vertices[0].position[0]: 1e39 is outside the single-precision range",
        ),
        (
            r#"{"lights":[{"position":[1,2,3]}]}"#,
            "lights[0].position: invalid length 3",
        ),
        (
            r#"{"shadow":{"plane":[0,0,0,1]}}"#,
            "shadow.plane: the shadow plane",
        ),
        (
            r#"{"shadow":{"light":[0,0,0,0]}}"#,
            "shadow.light: the light position",
        ),
        (
            r#"{"vertices": [{"position": [1, 2, 1e400]}]}"#,
            "number out of range",
        ),
        ("{", "EOF while parsing"),
        ("{} {}", "trailing characters"),
        ("[]", "invalid type"),
        ("", "EOF while parsing"),
    ];
    for (input, message) in cases {
        let out = eval_stdin(input, &[]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{input}: {stderr}");
        assert!(out.stdout.is_empty(), "{input}: stdout not empty");
        assert!(
            stderr.contains(message),
            "{input}: {stderr:?} lacks {message:?}"
        );
        assert_eq!(
            stderr.trim_end().lines().count(),
            1,
            "one message: {stderr}"
        );
    }
}

#[test]
fn unreadable_file_is_a_clear_error() {
    let out = phong()
        .args(["eval", "/nonexistent/phong-input.json"])
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("cannot open /nonexistent/phong-input.json")
    );
}

#[test]
fn agrees_with_mesa_fixed_function_lighting() {
    let Some(shared) = shared_dir("the cross-check with Mesa (tools/mesa_bench.py)") else {
        return;
    };
    let out = Command::new("python3")
        .env(phong_test_support::SHARED_DIR_VAR, &shared)
        .arg(repo_root().join("tests/mesa_conformance.py"))
        .args([
            "--phong",
            env!("CARGO_BIN_EXE_phong"),
            "--cases",
            "40",
            "--vertices",
            "200",
        ])
        .output()
        .expect("python3 runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    if out.status.code() == Some(3) && std::env::var_os("CI").is_none() {
        eprintln!("skipping: OSMesa is not installed (Debian package libosmesa6): {stderr}");
        return;
    }
    assert!(
        out.status.success(),
        "Mesa and phong disagree:\n{stdout}\n{stderr}"
    );
    println!("{stdout}");
}
