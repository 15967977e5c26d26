//! The bodies of phong's fuzz targets, one function per input phong reads. The
//! cargo-fuzz binaries in `fuzz_targets/` call them, and the main workspace's
//! `tests/fuzz_regressions.rs` replays every saved input (`fuzz/regressions/`) through
//! them, so a crash once found stays fixed. Each must never panic on any input, except
//! for the assertions that check what an accepted input promises.

// Callers are the fuzz binaries and the regression test; each uses a subset.
#![allow(dead_code)]

/// glTF JSON (or any bytes) through the whole importer, with no folder to read from.
pub fn gltf_json(data: &[u8]) {
    let _ = phong_gltf::import_slice(data, None, &phong_gltf::ImportOptions::default());
}

fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8], pad: u8) {
    let padded = data.len().div_ceil(4) * 4;
    out.extend_from_slice(&(padded as u32).to_le_bytes());
    out.extend_from_slice(kind);
    out.extend_from_slice(data);
    out.resize(out.len() + padded - data.len(), pad);
}

/// GLB containers: inputs starting with the GLB magic go in as they are; anything else is
/// framed as a well-formed GLB (a JSON chunk and a BIN chunk split by the first two
/// bytes), so the fuzzer spends its time past the container checks too.
pub fn glb(data: &[u8]) {
    let options = phong_gltf::ImportOptions::default();
    if data.starts_with(b"glTF") || data.len() < 2 {
        let _ = phong_gltf::import_slice(data, None, &options);
        return;
    }
    let split = (usize::from(u16::from_le_bytes([data[0], data[1]])) + 2).min(data.len());
    let (json, bin) = (&data[2..split], &data[split..]);
    let mut glb = Vec::with_capacity(data.len() + 40);
    glb.extend_from_slice(b"glTF");
    glb.extend_from_slice(&2u32.to_le_bytes());
    glb.extend_from_slice(&0u32.to_le_bytes());
    chunk(&mut glb, b"JSON", json, b' ');
    if !bin.is_empty() {
        chunk(&mut glb, b"BIN\0", bin, 0);
    }
    let total = glb.len() as u32;
    glb[8..12].copy_from_slice(&total.to_le_bytes());
    let _ = phong_gltf::import_slice(&glb, None, &options);
}

/// The `phong eval` document, clamped and unclamped.
pub fn eval_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = phong_eval::run(text, false);
    let _ = phong_eval::run(text, true);
}

/// The phong scene JSON, and what the renderer does with a scene before touching the GPU
/// (the summary and the frame plan: lights, culling, draws, shadows).
pub fn scene_json(data: &[u8]) {
    use phong_render::plan::{SceneSummary, plan_frame};
    use phong_render::{CameraChoice, Orbit, RenderSettings, View};

    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(scene) = phong_scene::Scene::from_json(text) else {
        return;
    };
    let summary = SceneSummary::new(&scene);
    for choice in [
        CameraChoice::Orbit(Orbit::default()),
        CameraChoice::Scene(0),
    ] {
        let Ok(view) = View::new(&scene, choice, 64, 48) else {
            continue;
        };
        let _ = plan_frame(&scene, &summary, &view, &RenderSettings::for_scene(&scene));
    }
}

/// The light-edit JSON (`--lights`, the viewer), applied to a scene's default lights.
pub fn light_edits(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(edits) = phong_format::LightEdits::parse(text) else {
        return;
    };
    let mut scene = phong_scene::Scene::empty();
    scene.add_default_lights();
    let mut model = phong_core::LightModel::GL_DEFAULT;
    if scene.apply_light_edits(edits, &mut model).is_ok() {
        // What is accepted must be legal.
        model.validate().expect("accepted light model is legal");
        for l in &scene.lights {
            l.gl.validate().expect("accepted light is legal");
        }
    }
}

/// Texture decoding (PNG, JPEG) with the importer's bounds.
pub fn texture(data: &[u8]) {
    // A 1024x1024 budget: bigger claims take the same refusal path, and decoding stays
    // fast enough for the fuzzer to explore the decoders.
    let limits = phong_gltf::Limits {
        max_image_texels: 1 << 20,
        ..phong_gltf::Limits::default()
    };
    if let Ok((w, h, texels)) = phong_gltf::decode_texture(data, &limits) {
        assert_eq!(texels.len() as u64, u64::from(w) * u64::from(h) * 4);
        assert!(u64::from(w) * u64::from(h) <= limits.max_image_texels);
    }
}
