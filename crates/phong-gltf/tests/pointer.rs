//! KHR_animation_pointer channels on lights, materials and cameras, played through the
//! same GL mapping as static values.
//!
//! The expected values are worked out here from the file itself: its JSON read with
//! serde_json, its keys read from the buffers byte by byte, and LINEAR interpolated
//! (glTF 2.0 Appendix C: component-wise, the first key before the start and the last
//! after the end). They then go through the KHR-to-GL mapping at the scene's exposure
//! ([`gl_light`], [`map_source`]) and are compared with the posed scene's GL values.

mod common;

use std::path::Path;

use common::data_uri;
use phong_gltf::{ImportOptions, import_file, import_slice};
use phong_scene::mapping::light::gl_light;
use phong_scene::mapping::{MaterialFit, map_source};
use phong_scene::{MaterialSource, PunctualKind, PunctualSource};
use serde_json::Value;

/// A glTF file's JSON and its buffers' bytes (.gltf with external buffers, or .glb).
struct File {
    json: Value,
    buffers: Vec<Vec<u8>>,
}

impl File {
    fn read(path: &Path) -> Self {
        let bytes = std::fs::read(path).expect("readable");
        if bytes.starts_with(b"glTF") {
            let u32_at =
                |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().expect("present"));
            let json_len = u32_at(12) as usize;
            let json = serde_json::from_slice(&bytes[20..20 + json_len]).expect("JSON chunk");
            let bin_at = 20 + json_len;
            let bin_len = u32_at(bin_at) as usize;
            let bin = bytes[bin_at + 8..bin_at + 8 + bin_len].to_vec();
            return Self {
                json,
                buffers: vec![bin],
            };
        }
        let json: Value = serde_json::from_slice(&bytes).expect("JSON");
        let dir = path.parent().expect("a folder");
        let buffers = json["buffers"]
            .as_array()
            .expect("buffers")
            .iter()
            .map(|b| std::fs::read(dir.join(b["uri"].as_str().expect("uri"))).expect("buffer"))
            .collect();
        Self { json, buffers }
    }

    /// The floats of a float accessor, element by element.
    fn floats(&self, accessor: usize) -> Vec<Vec<f32>> {
        let a = &self.json["accessors"][accessor];
        assert_eq!(a["componentType"], 5126, "a float accessor");
        let n = match a["type"].as_str().expect("type") {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            "VEC4" => 4,
            other => panic!("{other}"),
        };
        let view = &self.json["bufferViews"][a["bufferView"].as_u64().expect("a view") as usize];
        let buffer = &self.buffers[view["buffer"].as_u64().unwrap_or(0) as usize];
        let start = view["byteOffset"].as_u64().unwrap_or(0) as usize
            + a["byteOffset"].as_u64().unwrap_or(0) as usize;
        let stride = view["byteStride"].as_u64().map_or(4 * n, |s| s as usize);
        (0..a["count"].as_u64().expect("count") as usize)
            .map(|i| {
                (0..n)
                    .map(|c| {
                        let at = start + i * stride + 4 * c;
                        f32::from_le_bytes(buffer[at..at + 4].try_into().expect("present"))
                    })
                    .collect()
            })
            .collect()
    }

    /// The value at `t` of the (LINEAR) channel of animation 0 whose pointer is `pointer`.
    fn linear_value(&self, pointer: &str, t: f32) -> Vec<f32> {
        let animation = &self.json["animations"][0];
        let channel = animation["channels"]
            .as_array()
            .expect("channels")
            .iter()
            .find(|c| c["target"]["extensions"]["KHR_animation_pointer"]["pointer"] == pointer)
            .unwrap_or_else(|| panic!("no channel animates {pointer}"));
        let sampler =
            &animation["samplers"][channel["sampler"].as_u64().expect("present") as usize];
        assert_eq!(
            sampler["interpolation"].as_str().unwrap_or("LINEAR"),
            "LINEAR"
        );
        let times: Vec<f32> = self
            .floats(sampler["input"].as_u64().expect("present") as usize)
            .into_iter()
            .map(|t| t[0])
            .collect();
        let values = self.floats(sampler["output"].as_u64().expect("present") as usize);
        if t <= times[0] {
            return values[0].clone();
        }
        let last = times.len() - 1;
        if t >= times[last] {
            return values[last].clone();
        }
        let k = times
            .iter()
            .rposition(|&key| key <= t)
            .expect("a key before t");
        let s = (t - times[k]) / (times[k + 1] - times[k]);
        values[k]
            .iter()
            .zip(&values[k + 1])
            .map(|(a, b)| a + (b - a) * s)
            .collect()
    }
}

fn close(got: f32, want: f32, what: &str) {
    let tolerance = 1e-5 * want.abs().max(1.0);
    assert!(
        (got - want).abs() <= tolerance,
        "{what}: {got} against {want}"
    );
}

#[test]
fn animated_lights_get_the_gl_values_of_their_interpolated_khr_values() {
    let Some(dir) = phong_test_support::shared_dir("BlenderIO-24's light pointers") else {
        return;
    };
    let path = dir.join("gltf/animated/BlenderIO-24_animation_pointer/24_animation_pointer.gltf");
    let file = File::read(&path);
    let mut scene = import_file(&path, &ImportOptions::default())
        .expect("imports")
        .scene;
    let exposure = scene.exposure;
    let rest: Vec<PunctualSource> = scene
        .lights
        .iter()
        .map(|l| l.source.expect("present"))
        .collect();
    for t in [0.0f32, 1.3, 2.71, 5.0, 7.77, 10.5] {
        scene.pose_at(0, t).expect("posed");
        for light in [0usize, 1, 3] {
            let pointer = |p: &str| format!("/extensions/KHR_lights_punctual/lights/{light}/{p}");
            let value = |p: &str| file.linear_value(&pointer(p), t);
            let animated = |p: &str| {
                file.json["animations"][0]["channels"]
                    .as_array()
                    .expect("present")
                    .iter()
                    .any(|c| {
                        c["target"]["extensions"]["KHR_animation_pointer"]["pointer"] == pointer(p)
                    })
            };
            let mut khr = rest[light];
            let c = value("color");
            khr.color = [c[0], c[1], c[2]];
            khr.intensity = value("intensity")[0];
            if animated("range") {
                khr.range = Some(value("range")[0]);
            }
            if let PunctualKind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } = &mut khr.kind
            {
                *outer_cone_angle = value("spot/outerConeAngle")[0];
                *inner_cone_angle = value("spot/innerConeAngle")[0].min(*outer_cone_angle);
            }
            let (want, _) = gl_light(&khr, glam::Mat4::IDENTITY, exposure);
            let got = &scene.lights[light];
            let what = |w: &str| format!("light {light} {w} at {t} s");
            assert_eq!(got.source, Some(khr), "{}", what("KHR values"));
            for k in 0..3 {
                close(got.gl.diffuse[k], want.diffuse[k], &what("diffuse"));
                close(got.gl.specular[k], want.specular[k], &what("specular"));
            }
            close(got.gl.spot_cutoff, want.spot_cutoff, &what("cutoff"));
            close(got.gl.spot_exponent, want.spot_exponent, &what("exponent"));
            assert_eq!(got.cull_range(), khr.range, "{}", what("range"));
        }
        // Light 2 is not animated: it keeps its rest values.
        assert_eq!(scene.lights[2].source, Some(rest[2]));
    }
    // The cone and intensity really move over the animation.
    let cutoffs: Vec<f32> = [0.0f32, 5.0]
        .iter()
        .map(|&t| {
            scene.pose_at(0, t);
            scene.lights[1].gl.spot_cutoff
        })
        .collect();
    assert!((cutoffs[0] - cutoffs[1]).abs() > 1.0, "{cutoffs:?}");
}

#[test]
fn animated_material_factors_are_mapped_again() {
    let Some(dir) = phong_test_support::shared_dir("AnimatedColorsCube's material pointer") else {
        return;
    };
    let path = dir.join("gltf/animated/AnimatedColorsCube/AnimatedColorsCube.glb");
    let file = File::read(&path);
    let mut scene = import_file(&path, &ImportOptions::default())
        .expect("imports")
        .scene;
    let pointer = "/materials/0/pbrMetallicRoughness/baseColorFactor";
    let mut seen = Vec::new();
    // 2.5 s is the colour's last key; 2.9 s is past it, where it must hold.
    for t in [0.0f32, 0.4, 1.25, 2.5, 2.9] {
        scene.pose_at(0, t).expect("posed");
        let want = file.linear_value(pointer, t);
        let material = &scene.materials[0];
        let MaterialSource::MetallicRoughness {
            base_color,
            metallic,
            roughness,
            ..
        } = material.source
        else {
            panic!("metallic-roughness");
        };
        for k in 0..4 {
            close(
                base_color[k],
                want[k].clamp(0.0, 1.0),
                &format!("base colour at {t} s"),
            );
        }
        let source = MaterialSource::MetallicRoughness {
            base_color,
            metallic,
            roughness,
            emissive: [0.0; 3],
            emissive_strength: 1.0,
        };
        let mapped = map_source(
            &source,
            material.metallic_roughness_mean,
            MaterialFit::Displayed,
        );
        assert_eq!(
            material.phong.front.diffuse, mapped.phong.diffuse,
            "at {t} s"
        );
        seen.push(material.phong.front.diffuse);
    }
    assert_ne!(seen[0], seen[2], "the colour changes");
    assert_eq!(seen[3], seen[4], "the last key holds");
}

/// A one-node file with a spot light and one material, its animation's floats in a
/// data URI: times 0 and 1, then the channels' values.
fn pointer_file(channels: &[(&str, &str, &[f32])]) -> String {
    let mut floats = vec![0.0f32, 1.0];
    let mut accessors = vec![
        r#"{"bufferView":0,"byteOffset":0,"componentType":5126,"count":2,"type":"SCALAR","min":[0],"max":[1]}"#.to_owned(),
    ];
    let mut json_channels = Vec::new();
    let mut samplers = Vec::new();
    for (i, (pointer, kind, values)) in channels.iter().enumerate() {
        accessors.push(format!(
            r#"{{"bufferView":0,"byteOffset":{},"componentType":5126,"count":2,"type":"{kind}"}}"#,
            4 * floats.len()
        ));
        floats.extend_from_slice(values);
        samplers.push(format!(r#"{{"input":0,"output":{}}}"#, i + 1));
        json_channels.push(format!(
            r#"{{"sampler":{i},"target":{{"path":"pointer","extensions":{{"KHR_animation_pointer":{{"pointer":"{pointer}"}}}}}}}}"#
        ));
    }
    let bytes: Vec<u8> = floats.iter().flat_map(|f| f.to_le_bytes()).collect();
    format!(
        r#"{{"asset":{{"version":"2.0"}},
        "extensionsUsed":["KHR_lights_punctual","KHR_animation_pointer"],
        "extensions":{{"KHR_lights_punctual":{{"lights":[{{"type":"spot","intensity":10,"spot":{{"innerConeAngle":0.2,"outerConeAngle":0.5}}}}]}}}},
        "materials":[{{"alphaMode":"MASK","emissiveFactor":[1,1,1]}}],
        "cameras":[{{"type":"perspective","perspective":{{"yfov":0.8,"znear":0.1,"zfar":100}}}}],
        "nodes":[{{"extensions":{{"KHR_lights_punctual":{{"light":0}}}}}},{{"camera":0}}],
        "scenes":[{{"nodes":[0,1]}}],"scene":0,
        "buffers":[{{"byteLength":{},"uri":"{}"}}],
        "bufferViews":[{{"buffer":0,"byteLength":{}}}],
        "accessors":[{}],
        "animations":[{{"channels":[{}],"samplers":[{}]}}]}}"#,
        bytes.len(),
        data_uri(&bytes),
        bytes.len(),
        accessors.join(","),
        json_channels.join(","),
        samplers.join(",")
    )
}

#[test]
fn animated_values_outside_their_range_are_clamped_with_one_warning() {
    let json = pointer_file(&[
        (
            "/extensions/KHR_lights_punctual/lights/0/spot/outerConeAngle",
            "SCALAR",
            &[0.5, 0.1],
        ),
        (
            "/extensions/KHR_lights_punctual/lights/0/color",
            "VEC3",
            &[1.0, 1.0, 1.0, 2.0, -1.0, 0.5],
        ),
        (
            "/materials/0/extensions/KHR_materials_emissive_strength/emissiveStrength",
            "SCALAR",
            &[1.0, 4.0],
        ),
        ("/materials/0/alphaCutoff", "SCALAR", &[0.1, 0.9]),
        ("/cameras/0/perspective/yfov", "SCALAR", &[0.8, 1.6]),
        (
            "/materials/0/extensions/KHR_materials_iridescence/iridescenceFactor",
            "SCALAR",
            &[0.0, 1.0],
        ),
        (
            "/extensions/KHR_lights_punctual/lights/0/intensity",
            "VEC2",
            &[0.0; 4],
        ),
    ]);
    let import = import_slice(json.as_bytes(), None, &ImportOptions::default()).expect("imports");
    let warnings = import.report.warnings.join("\n");
    assert!(
        warnings.contains("animation 0 channel 1: pointer /extensions/KHR_lights_punctual/lights/0/color has values outside"),
        "{warnings}"
    );
    assert!(
        warnings.contains("channel 6") && warnings.contains("components"),
        "{warnings}"
    );
    assert!(warnings.contains("iridescenceFactor"), "{warnings}");
    let mut scene = import.scene;
    scene.pose_at(0, 1.0).expect("posed");
    let light = &scene.lights[0];
    // The outer cone went below the inner one: the inner follows it down.
    assert_eq!(
        light.source.expect("present").kind,
        PunctualKind::Spot {
            inner_cone_angle: 0.1,
            outer_cone_angle: 0.1
        }
    );
    assert_eq!(light.source.expect("present").color, [1.0, 0.0, 0.5]);
    close(light.gl.spot_cutoff, 0.1f32.to_degrees(), "cutoff");
    assert_eq!(light.gl.spot_exponent, 0.0, "a hard edge");
    light.gl.validate().expect("a legal GL light");
    let material = &scene.materials[0];
    close(material.phong.front.emission.x, 4.0, "emission");
    assert_eq!(material.alpha, phong_scene::AlphaMode::Mask { cutoff: 0.9 });
    let phong_scene::Projection::Perspective { yfov, .. } = scene.cameras[0].projection else {
        panic!("perspective");
    };
    close(yfov, 1.6, "yfov");
    // Half way, everything is in between.
    scene.pose_at(0, 0.5).expect("posed");
    close(
        scene.materials[0].phong.front.emission.x,
        2.5,
        "emission half way",
    );
}
