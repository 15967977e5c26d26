//! Hostile input against the `phong` binary (robustness issue II): each case builds its
//! input here and checks for one clear error naming what is wrong (or the documented
//! bounded result), never a panic, a hang, a NaN or `null` written, or a file the scene
//! reads written over.

use std::path::{Path, PathBuf};
use std::process::Output;

use phong_test_support::{assert_success, repo_root, temp_dir};

fn phong(args: &[&str]) -> Output {
    phong_test_support::run(env!("CARGO_BIN_EXE_phong"), args)
}

fn text(path: &Path) -> &str {
    path.to_str().expect("utf-8 path")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Asserts `out` failed with exit status `code` and one error line (`phong COMMAND:
/// ...`) containing each of `words`, without a panic.
fn assert_refused(out: &Output, code: i32, words: &[&str]) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(code), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("phong ")).collect();
    assert_eq!(errors.len(), 1, "{err}");
    for w in words {
        assert!(err.contains(w), "no '{w}' in: {err}");
    }
}

/// The bundled scene as phong's scene JSON, parsed for editing.
fn default_scene_json(dir: &Path) -> serde_json::Value {
    let json = dir.join("default.json");
    let scene = repo_root().join("assets/scenes/default.gltf");
    assert_success(&phong(&["convert", text(&scene), text(&json), "--force"]));
    serde_json::from_str(&std::fs::read_to_string(&json).expect("read")).expect("json")
}

/// Each broken scene JSON is refused by `convert` (which writes nothing) with the field
/// named: dangling indices, short arrays, shininess out of range, a matrix entry of
/// 1e39 (past f32) or of 3e38 (finite, but the world positions overflow), a texture
/// that names no image.
#[test]
fn broken_scene_json_is_refused_naming_the_field() {
    let dir = temp_dir("hostile-scene-json");
    let scene = default_scene_json(&dir);
    let texture = serde_json::json!({"image": 99, "tex_coord": 0, "color_space": "srgb",
        "wrap": ["repeat", "repeat"], "linear_filter": true, "transform": null});
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(&str, Edit)> = vec![
        (
            "meshes[0].primitives[0].indices[0]: vertex 100000000 does not exist",
            Box::new(|s| s["meshes"][0]["primitives"][0]["indices"][0] = 100_000_000.into()),
        ),
        (
            "meshes[0].primitives[0].material: 77 does not exist",
            Box::new(|s| s["meshes"][0]["primitives"][0]["material"] = 77.into()),
        ),
        (
            "instances[0].mesh: 1000 does not exist",
            Box::new(|s| s["instances"][0]["mesh"] = 1000.into()),
        ),
        (
            "meshes[0].primitives[0].normals: holds 0 elements",
            Box::new(|s| s["meshes"][0]["primitives"][0]["normals"] = serde_json::json!([])),
        ),
        (
            "materials[0].phong.front.shininess: 1000000000 is outside [0, 128]",
            Box::new(|s| s["materials"][0]["phong"]["front"]["shininess"] = 1e9.into()),
        ),
        (
            "materials[0].phong.front.shininess: -5 is outside [0, 128]",
            Box::new(|s| s["materials"][0]["phong"]["front"]["shininess"] = (-5.0).into()),
        ),
        (
            "instances[0].world_from_local[0]: number out of range",
            Box::new(|s| s["instances"][0]["world_from_local"][0] = 1e39.into()),
        ),
        (
            "instances[0].world_from_local: takes its mesh's positions",
            Box::new(|s| {
                s["instances"][0]["world_from_local"][0] = 3e38.into();
                s["instances"][0]["world_from_local"][4] = 3e38.into();
                s["instances"][0]["world_from_local"][8] = 3e38.into();
            }),
        ),
        (
            "materials[0].textures.base_color.image: 99 does not exist",
            Box::new(move |s| s["materials"][0]["textures"]["base_color"] = texture.clone()),
        ),
    ];
    for (k, (words, edit)) in cases.iter().enumerate() {
        let mut broken = scene.clone();
        edit(&mut broken);
        let input = dir.join(format!("broken{k}.json"));
        std::fs::write(&input, broken.to_string()).expect("write");
        let output = dir.join(format!("out{k}.obj"));
        let out = phong(&["convert", text(&input), text(&output)]);
        assert_refused(&out, 1, &[words, "is not a phong scene"]);
        assert!(!output.exists(), "nothing written for case {k}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A model folder: `model.gltf`, its buffer `mesh.bin` and its texture `image_name`.
fn textured_model(dir: &Path, image_name: &str) -> PathBuf {
    let floats: [f32; 15] = [
        0., 0., 0., 1., 0., 0., 0., 1., 0., // positions
        0., 0., 1., 0., 0., 1., // uvs
    ];
    let bytes: Vec<u8> = floats.iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::write(dir.join("mesh.bin"), &bytes).expect("buffer");
    image::RgbaImage::from_pixel(2, 2, image::Rgba([200, 30, 30, 255]))
        .save(dir.join(image_name))
        .expect("texture");
    let gltf = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
        "nodes": [{{"mesh": 0}}],
        "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1}}, "material": 0}}]}}],
        "materials": [{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}}}}}}],
        "textures": [{{"source": 0}}], "images": [{{"uri": "{image_name}"}}],
        "accessors": [
            {{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
              "min": [0, 0, 0], "max": [1, 1, 0]}},
            {{"bufferView": 0, "byteOffset": 36, "componentType": 5126, "count": 3, "type": "VEC2"}}],
        "bufferViews": [{{"buffer": 0, "byteLength": 60}}],
        "buffers": [{{"byteLength": 60, "uri": "mesh.bin"}}]}}"#
    );
    let model = dir.join("model.gltf");
    std::fs::write(&model, gltf).expect("gltf");
    model
}

/// `--force` replaces outputs, never a file the scene reads: an OBJ whose texture PNG
/// would be the model's own texture, or a snapshot named as the model's texture, is
/// refused and the file is left as it was.
#[test]
fn outputs_never_write_over_what_the_scene_reads() {
    let dir = temp_dir("hostile-reads");
    // `out.obj` writes its texture as `out_texture0.png`: here that is the model's.
    let model = textured_model(&dir, "out_texture0.png");
    let texture = dir.join("out_texture0.png");
    let before = std::fs::read(&texture).expect("read");
    let out = phong(&[
        "convert",
        text(&model),
        text(&dir.join("out.obj")),
        "--force",
    ]);
    assert_refused(&out, 1, &["out_texture0.png", "is read by the scene"]);
    let out = phong(&["snapshot", text(&model), "-o", text(&texture), "--force"]);
    assert_refused(&out, 1, &["out_texture0.png", "is read by the scene"]);
    assert_eq!(
        std::fs::read(&texture).expect("read"),
        before,
        "texture untouched"
    );
    // An output that is not read is written as asked.
    assert_success(&phong(&[
        "convert",
        text(&model),
        text(&dir.join("copy.obj")),
    ]));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Factors of 1e308 (infinity in f32) in materials and lights are clamped with a
/// warning; what convert writes holds no NaN or inf and reads back.
#[test]
fn huge_factors_give_finite_outputs_that_read_back() {
    let dir = temp_dir("hostile-factors");
    let model = textured_model(&dir, "tex.png");
    let gltf = std::fs::read_to_string(&model).expect("read").replace(
        r#""materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]"#,
        r#""materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1e308, 1e308, 1, 1],
            "metallicFactor": 1e308, "roughnessFactor": 1e308}, "emissiveFactor": [1e308, 0, 0]}],
          "extensionsUsed": ["KHR_lights_punctual"],
          "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 1e308}]}}"#,
    ).replace(
        r#""nodes": [{"mesh": 0}]"#,
        r#""nodes": [{"mesh": 0, "children": [1]},
            {"translation": [0, 0, 2], "extensions": {"KHR_lights_punctual": {"light": 0}}}]"#,
    );
    std::fs::write(&model, gltf).expect("write");
    for name in ["out.obj", "out.json", "out.gltf"] {
        let output = dir.join(name);
        let out = phong(&["convert", text(&model), text(&output), "--exposure", "1"]);
        assert_success(&out);
        let err = stderr(&out);
        assert!(
            err.contains("baseColorFactor") && err.contains("intensity"),
            "{err}"
        );
        let mut written = std::fs::read_to_string(&output).expect("read");
        if name == "out.obj" {
            written += &std::fs::read_to_string(dir.join("out.mtl")).expect("mtl");
        }
        // JSON writes a non-finite number as null, which then cannot be read back.
        for bad in ["NaN", "inf"] {
            assert!(!written.contains(bad), "{name} holds {bad}");
        }
        if name != "out.obj" {
            assert_success(&phong(&["inspect", text(&output)]));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Files that load with warnings (a primitive without vertices, a TEXCOORD set past 1, a
/// texture transform of 1e38) convert to glTF, GLB and scene JSON that phong reads back,
/// and the transform no longer overflows the shader: the textured triangle has no black
/// pixel.
#[test]
fn odd_but_loadable_files_convert_to_files_that_read_back() {
    let dir = temp_dir("hostile-odd");
    let model = textured_model(&dir, "tex.png");
    let gltf = std::fs::read_to_string(&model).expect("read");
    let empty = dir.join("empty.gltf");
    std::fs::write(&empty, gltf.replace(r#""count": 3"#, r#""count": 0"#)).expect("write");
    let transformed = dir.join("transformed.gltf");
    std::fs::write(
        &transformed,
        gltf.replace(
            r#""baseColorTexture": {"index": 0}"#,
            r#""baseColorTexture": {"index": 0, "texCoord": 99, "extensions":
                {"KHR_texture_transform": {"offset": [3e38, 3e38], "scale": [1e38, -1e38]}}}"#,
        )
        .replace(
            r#""asset": {"version": "2.0"},"#,
            r#""asset": {"version": "2.0"}, "extensionsUsed": ["KHR_texture_transform"],"#,
        ),
    )
    .expect("write");
    for (input, warning) in [
        (&empty, "POSITION has no elements, skipped"),
        (&transformed, "transform"),
    ] {
        for name in ["out.glb", "out.gltf", "out.json"] {
            let output = dir.join(name);
            let out = phong(&["convert", text(input), text(&output), "--force"]);
            assert_success(&out);
            assert!(stderr(&out).contains(warning), "{}", stderr(&out));
            assert_success(&phong(&["inspect", text(&output)]));
        }
    }
    let png = dir.join("transformed.png");
    let out = phong(&[
        "snapshot",
        text(&transformed),
        "-o",
        text(&png),
        "--width",
        "96",
        "--height",
        "64",
        "--no-ground",
        "--orbit",
        "0,0,0.6",
    ]);
    if stderr(&out).contains("adapter") && std::env::var_os("CI").is_none() {
        eprintln!("skipping the snapshot: {}", stderr(&out));
        return;
    }
    assert_success(&out);
    let image = image::open(&png).expect("png").to_rgb8();
    let black = image.pixels().filter(|p| p.0 == [0, 0, 0]).count();
    assert_eq!(black, 0, "{black} black pixels");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A FIFO named as a buffer is refused at once (opening one would wait for a writer).
#[cfg(unix)]
#[test]
fn a_fifo_buffer_is_refused_not_waited_for() {
    let dir = temp_dir("hostile-fifo");
    let model = textured_model(&dir, "tex.png");
    std::fs::remove_file(dir.join("mesh.bin")).expect("remove");
    let made = std::process::Command::new("mkfifo")
        .arg(dir.join("mesh.bin"))
        .status()
        .is_ok_and(|s| s.success());
    if !made {
        eprintln!("skipping: mkfifo is not available");
        return;
    }
    let out = phong(&["inspect", text(&model)]);
    assert_refused(&out, 1, &["mesh.bin", "not a regular file"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--lights` may not add past the light limit; `phong eval` refuses a shadow whose
/// matrix overflows instead of printing `null`.
#[test]
fn light_edits_and_eval_keep_their_limits() {
    let dir = temp_dir("hostile-limits");
    let added = vec![r#"{"position": [0, 2, 0, 1]}"#; 5000].join(",");
    let edits = dir.join("edits.json");
    std::fs::write(&edits, format!(r#"{{"lights": [{added}]}}"#)).expect("write");
    let scene = repo_root().join("assets/scenes/default.gltf");
    let out = phong(&[
        "convert",
        text(&scene),
        text(&dir.join("out.json")),
        "--lights",
        text(&edits),
    ]);
    assert_refused(&out, 1, &["over the limit of 4096"]);
    let input = dir.join("shadow.json");
    std::fs::write(
        &input,
        r#"{"shadow": {"plane": [0, 0, 1e200, 0], "light": [0, 0, 1e200, 1]}}"#,
    )
    .expect("write");
    let out = phong(&["eval", text(&input)]);
    assert_refused(&out, 2, &["shadow.matrix", "overflows"]);
    assert!(!String::from_utf8_lossy(&out.stdout).contains("null"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// SIGTERM in the middle of a long turntable ends phong through its handler (exit 130),
/// which removes the temporary file of the frame being written: no `.phong-*.tmp` is
/// left (the frames already written stay, each whole).
#[cfg(unix)]
#[test]
fn a_signal_leaves_no_temporary_file() {
    let dir = temp_dir("hostile-signal");
    let scene = repo_root().join("assets/scenes/default.gltf");
    let out = dir.join("turn.png");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_phong"))
        .args(["snapshot", text(&scene), "-o", text(&out)])
        .args(["--turntable", "2000", "--width", "64", "--height", "48"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start phong");
    std::thread::sleep(std::time::Duration::from_secs(3));
    let killed = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(killed.success());
    let output = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&output.stderr);
    match output.status.code() {
        Some(130) => assert!(err.contains("interrupted"), "{err}"),
        // No GPU adapter here (allowed outside CI): it failed before the signal came.
        Some(1) if err.contains("adapter") && std::env::var_os("CI").is_none() => {
            eprintln!("skipping: {err}");
        }
        other => panic!("exit {other:?}: {err}"),
    }
    let temporary: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(".phong-"))
        .collect();
    assert!(temporary.is_empty(), "left behind: {temporary:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A snapshot whose render targets would pass phong's memory limit is refused with the
/// limit and the way out, not wgpu's opaque validation error.
#[test]
fn an_oversized_snapshot_names_the_memory_limit() {
    let dir = temp_dir("hostile-size");
    let scene = repo_root().join("assets/scenes/default.gltf");
    let out = phong(&[
        "snapshot",
        text(&scene),
        "-o",
        text(&dir.join("big.png")),
        "--width",
        "16384",
        "--height",
        "16384",
        "--aa",
        "msaa",
    ]);
    let err = stderr(&out);
    if err.contains("adapter") && std::env::var_os("CI").is_none() {
        eprintln!("skipping: {err}");
        return;
    }
    assert_refused(
        &out,
        1,
        &[
            "MiB of render targets, over phong's limit of 1024 MiB",
            "--aa fxaa",
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}
