//! End-to-end tests of `phong convert`: glTF -> phong -> glTF keeps lights and GL
//! parameters (edited ones too), OBJ/MTL read back with a real OBJ parser (tobj) gives
//! the same geometry and values, and no input or existing output is ever overwritten.

use std::path::Path;
use std::process::Output;

use phong_gltf::{ImportOptions, import_file};
use phong_test_support::assert_success as ok;
use phong_test_support::{shared_dir, temp_dir};

/// Runs this crate's `phong` binary with `args`.
fn phong(args: &[&str]) -> Output {
    phong_test_support::run(env!("CARGO_BIN_EXE_phong"), args)
}

fn convert(input: &Path, output: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "convert",
        input.to_str().expect("utf-8"),
        output.to_str().expect("utf-8"),
    ];
    args.extend_from_slice(extra);
    phong(&args)
}

#[test]
fn gltf_round_trip_keeps_lights_materials_and_geometry() {
    let Some(shared) = shared_dir("the convert round-trip test") else {
        return;
    };
    let dir = temp_dir("roundtrip");
    for model in [
        "BlenderIO-24_animation_pointer/24_animation_pointer.gltf",
        "KHR_lights_punctual-SpecExample/lights.gltf",
        "BoxTextured/glTF/BoxTextured.gltf",
    ] {
        let input = shared.join("gltf/real").join(model);
        let original = import_file(&input, &ImportOptions::default())
            .expect("imports")
            .scene;
        for ext in ["glb", "gltf"] {
            let output = dir.join(format!("out.{ext}"));
            ok(&convert(&input, &output, &["--force"]));
            let back = import_file(&output, &ImportOptions::default())
                .unwrap_or_else(|e| panic!("{model} -> {ext}: {e}"))
                .scene;
            assert_eq!(
                back.drawn_triangles(),
                original.drawn_triangles(),
                "{model} {ext}"
            );
            assert_eq!(
                back.materials.len(),
                original.materials.len(),
                "{model} {ext}"
            );
            for (a, b) in original.materials.iter().zip(&back.materials) {
                assert_eq!(a.phong, b.phong, "{model} {ext}: GL material");
                assert_eq!(a.source, b.source, "{model} {ext}: source");
            }
            assert_eq!(back.lights.len(), original.lights.len(), "{model} {ext}");
            for (a, b) in original.lights.iter().zip(&back.lights) {
                assert_eq!(a.source, b.source, "{model} {ext}: KHR values");
                if a.enabled {
                    let close = (a.gl.position - b.gl.position).abs().max_element() < 1e-4
                        && (a.gl.spot_direction - b.gl.spot_direction)
                            .abs()
                            .max_element()
                            < 1e-4;
                    assert!(close, "{model} {ext}: {:?} vs {:?}", a.gl, b.gl);
                    assert_eq!(a.gl.diffuse, b.gl.diffuse);
                    assert_eq!(a.gl.spot_exponent, b.gl.spot_exponent);
                }
            }
            assert_eq!(back.cameras.len(), original.cameras.len(), "{model} {ext}");
            assert_eq!(back.images.len(), original.images.len(), "{model} {ext}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn edited_gl_values_survive_json_and_gltf() {
    let Some(shared) = shared_dir("the convert edit test") else {
        return;
    };
    let dir = temp_dir("edit");
    let input = shared.join("gltf/real/BlenderIO-24_animation_pointer/24_animation_pointer.gltf");
    let json = dir.join("scene.json");
    ok(&convert(&input, &json, &[]));
    // Edit as a user would: a spot exponent and a material's shininess in the JSON.
    let mut scene: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("read")).expect("JSON");
    let spot = scene["lights"]
        .as_array_mut()
        .expect("lights")
        .iter_mut()
        .find(|l| l["gl"]["spot_cutoff"].as_f64().is_some_and(|c| c < 180.0))
        .expect("a spot light");
    spot["gl"]["spot_exponent"] = serde_json::json!(77.0);
    scene["materials"][0]["phong"]["front"]["shininess"] = serde_json::json!(99.0);
    let edited = dir.join("edited.json");
    std::fs::write(&edited, scene.to_string()).expect("write");
    let gltf = dir.join("edited.gltf");
    ok(&convert(&edited, &gltf, &[]));
    let back = import_file(&gltf, &ImportOptions::default())
        .expect("imports")
        .scene;
    assert!(
        back.lights.iter().any(|l| l.gl.spot_exponent == 77.0),
        "edited exponent lost"
    );
    assert_eq!(
        back.materials[0].phong.front.shininess, 99.0,
        "edited shininess lost"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn obj_reads_back_with_tobj() {
    let Some(shared) = shared_dir("the OBJ export test") else {
        return;
    };
    let dir = temp_dir("obj");
    for model in [
        "2CylinderEngine/2CylinderEngine.glb",
        "BoxTextured/glTF/BoxTextured.gltf",
        "PalmTree/PalmTree.gltf",
    ] {
        let input = shared.join("gltf/real").join(model);
        let scene = import_file(&input, &ImportOptions::default())
            .expect("imports")
            .scene;
        let output = dir.join("out.obj");
        ok(&convert(&input, &output, &["--force"]));
        let (models, materials) =
            tobj::load_obj(&output, &tobj::LoadOptions::default()).expect("tobj reads it");
        let materials = materials.expect("tobj reads the MTL");
        let triangles: usize = models.iter().map(|m| m.mesh.indices.len() / 3).sum();
        assert_eq!(triangles, scene.drawn_triangles(), "{model}");
        // Geometry: the first instance's first vertex, in world space.
        let instance = &scene.instances[0];
        let v = instance.world_from_local.transform_point3(glam::Vec3::from(
            scene.meshes[instance.mesh].primitives[0].positions[0],
        ));
        let p = &models[0].mesh.positions;
        assert!(
            (glam::Vec3::new(p[0], p[1], p[2]) - v).abs().max_element()
                < 1e-4 * (1.0 + v.abs().max_element()),
            "{model}"
        );
        // Materials, after `default` and in the scene's order: Kd, Ks, Ns as the GL
        // material, under the glTF name.
        assert_eq!(materials.len(), scene.materials.len() + 1, "{model}");
        for (i, m) in scene.materials.iter().enumerate() {
            let mtl = &materials[i + 1];
            if let Some(name) = m.name.as_deref().filter(|n| {
                n.chars()
                    .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
            }) {
                // A name the file repeats (2CylinderEngine: 34 materials, 7 names) is
                // made unique with the material's index.
                assert!(
                    mtl.name == name || mtl.name == format!("{name}_{i}"),
                    "{model} material {i}: {} for {name}",
                    mtl.name
                );
            }
            let kd = mtl.diffuse.expect("Kd");
            assert_eq!(
                kd,
                m.phong.front.diffuse.truncate().to_array(),
                "{model} material {i}"
            );
            assert_eq!(
                mtl.specular.expect("Ks"),
                m.phong.front.specular.truncate().to_array()
            );
            assert_eq!(mtl.shininess.expect("Ns"), m.phong.front.shininess);
            if m.textures.base_color.is_some() {
                let name = mtl.diffuse_texture.clone().expect("map_Kd");
                assert!(dir.join(&name).is_file(), "{name} written beside");
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every real model converts to an MTL whose colours are all within [0, 1] (the GL
/// values of the displayed fit; emission above 1 is clamped and said), whose material
/// names are the glTF names made safe and unique, and which says what it could not
/// carry, as the command does on stderr.
#[test]
fn mtl_colours_are_displayable_and_names_are_kept() {
    let Some(shared) = shared_dir("the MTL test on real models") else {
        return;
    };
    let dir = temp_dir("mtl-names");
    let mut checked = 0;
    for entry in std::fs::read_dir(shared.join("gltf/real")).expect("the corpus") {
        let folder = entry.expect("an entry").path();
        if !folder.is_dir() {
            continue;
        }
        let Some(input) = phong_test_support::gltf_files(&folder).into_iter().next() else {
            continue;
        };
        let output = dir.join("out.obj");
        let run = convert(&input, &output, &["--force"]);
        ok(&run);
        let mtl = std::fs::read_to_string(dir.join("out.mtl")).expect("the MTL");
        let mut names = std::collections::HashSet::new();
        for line in mtl.lines() {
            let mut words = line.split_whitespace();
            match words.next() {
                Some("newmtl") => {
                    let name = words.next().expect("a name");
                    assert!(names.insert(name.to_owned()), "{input:?}: {name} twice");
                }
                Some("Ka" | "Kd" | "Ks" | "Ke") => {
                    for c in words {
                        let c: f32 = c.parse().expect("a number");
                        assert!((0.0..=1.0).contains(&c), "{input:?}: {line}");
                    }
                }
                _ => {}
            }
        }
        let scene = import_file(&input, &ImportOptions::default())
            .expect("imports")
            .scene;
        for m in &scene.materials {
            if let Some(name) = &m.name {
                let safe: String = name
                    .chars()
                    .map(|c| {
                        if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                            c
                        } else {
                            '_'
                        }
                    })
                    .collect();
                assert!(
                    names.iter().any(|n| n.starts_with(&safe)),
                    "{input:?}: {name} not kept"
                );
            }
        }
        let stderr = String::from_utf8_lossy(&run.stderr);
        for comment in mtl
            .lines()
            .filter_map(|l| l.strip_prefix("# not carried: "))
        {
            assert!(stderr.contains(comment), "{input:?}: {comment} not said");
        }
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} models");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn never_overwrites_the_input_or_an_existing_output() {
    let Some(shared) = shared_dir("the convert safety test") else {
        return;
    };
    let dir = temp_dir("safety");
    let source = shared.join("gltf/real/BoxTextured/glTF-Binary/BoxTextured.glb");
    let input = dir.join("box.glb");
    std::fs::copy(&source, &input).expect("copy");
    let before = std::fs::read(&input).expect("read");
    // Output = input, even with --force.
    let out = convert(&input, &input, &["--force"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("never writes over its input"));
    assert_eq!(
        std::fs::read(&input).expect("read"),
        before,
        "input untouched"
    );
    // An existing output needs --force.
    let output = dir.join("existing.json");
    std::fs::write(&output, "keep me").expect("write");
    let out = convert(&input, &output, &[]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("pass --force"));
    assert_eq!(std::fs::read_to_string(&output).expect("read"), "keep me");
    ok(&convert(&input, &output, &["--force"]));
    assert!(
        std::fs::read_to_string(&output)
            .expect("read")
            .starts_with('{')
    );
    // Unknown output format: refused before anything is read or written.
    let out = convert(&input, &dir.join("out.fbx"), &[]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown output format"));
    // No temporary files left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(".phong-"))
        .collect();
    assert!(leftovers.is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--lights` edits of the light model are kept in the converted file: the bundled
/// scene converted with `assets/examples/light-edits.json` (local viewer, ambient 0.1)
/// reads back with that light model, and its edited light.
#[test]
fn light_edits_with_a_light_model_survive_conversion() {
    let root = phong_test_support::repo_root();
    let dir = temp_dir("convert-light-model");
    let output = dir.join("edited.gltf");
    let edits = root.join("assets/examples/light-edits.json");
    ok(&convert(
        &root.join("assets/scenes/default.gltf"),
        &output,
        &["--lights", edits.to_str().expect("utf-8")],
    ));
    let back = import_file(&output, &ImportOptions::default()).expect("imports");
    let model = back.scene.light_model.expect("the light model is kept");
    assert!(model.local_viewer);
    assert_eq!(model.ambient, glam::Vec4::new(0.1, 0.1, 0.1, 1.0));
    assert_eq!(back.scene.lights[0].gl.spot_cutoff, 30.0);
    assert!(!back.scene.lights[1].enabled);
    let _ = std::fs::remove_dir_all(dir);
}

/// `--animation` and `--time` write the pose at that time into OBJ and glTF: the
/// bundled animated scene at 2.25 s, read back, has its sphere where the animation puts
/// it; the refusals name what is wrong.
#[test]
fn time_writes_the_pose_and_refusals_are_named() {
    let input = phong_test_support::repo_root().join("assets/scenes/animated.gltf");
    let dir = temp_dir("convert-pose");
    let (rest, posed) = (dir.join("rest.glb"), dir.join("posed.glb"));
    ok(&convert(&input, &rest, &[]));
    let run = convert(&input, &posed, &["--animation", "show", "--time", "2.25"]);
    ok(&run);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("the pose of show at 2.25 s is written"),
        "{stderr}"
    );
    let origin = |path: &Path| {
        let scene = import_file(path, &ImportOptions::default())
            .expect("reads back")
            .scene;
        let sphere = scene
            .instances
            .iter()
            .find(|i| i.name.as_deref() == Some("sphere"))
            .expect("the sphere")
            .world_from_local;
        sphere.transform_point3(glam::Vec3::ZERO)
    };
    // The bounce is LINEAR between 0.3 at 2 s and 1.1 at 2.5 s: 0.7 at 2.25 s.
    assert!((origin(&rest).y - 0.3).abs() < 1e-5);
    assert!((origin(&posed).y - 0.7).abs() < 1e-5, "{}", origin(&posed));

    for (output, extra, needle) in [
        (
            "x.json",
            &["--time", "1"][..],
            "a .json scene keeps the animations",
        ),
        ("x.obj", &["--animation", "dance"][..], "no such animation"),
        ("x.obj", &["--time", "-2"][..], "0 or more"),
    ] {
        let run = convert(&input, &dir.join(output), extra);
        assert!(!run.status.success(), "{extra:?}");
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(stderr.contains(needle), "{extra:?}: {stderr}");
        assert!(!dir.join(output).exists());
    }
}
