//! `import_file` on large GLB files, whose JSON chunk is parsed while the import's
//! helper thread reads the whole file: the same scene, warnings and errors as `import_slice` of the
//! file's bytes, for well-formed files and for containers that lie about their lengths.

use phong_gltf::{ImportOptions, import_file, import_slice};

/// Bytes after the JSON chunk from which `import_file` reads ahead (1 MiB); the files
/// here have more.
const LARGE_BIN: usize = (1 << 20) + 4096;

/// A GLB of one triangle whose BIN chunk holds its 36 bytes of positions and then
/// `LARGE_BIN` bytes in all; `json_extra` is spliced into the JSON's top level.
fn glb(json_extra: &str) -> Vec<u8> {
    let mut bin: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    bin.resize(LARGE_BIN, 0);
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
            "nodes": [{{"mesh": 0, "translation": [1, 2, 3]}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
            "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3,
                           "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}}],
            "bufferViews": [{{"buffer": 0, "byteLength": 36}}],
            "buffers": [{{"byteLength": {}}}]{json_extra}}}"#,
        bin.len()
    );
    let mut json = json.into_bytes();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// Writes `bytes` to a file and imports it both ways.
fn both_ways(
    bytes: &[u8],
) -> (
    Result<phong_gltf::Import, String>,
    Result<phong_gltf::Import, String>,
) {
    let dir = tempfile::tempdir().expect("temporary folder");
    let path = dir.path().join("large.glb");
    std::fs::write(&path, bytes).expect("write");
    let options = ImportOptions::default();
    let from_file = import_file(&path, &options).map_err(|e| e.to_string());
    let from_bytes = import_slice(bytes, Some(dir.path()), &options).map_err(|e| e.to_string());
    (from_file, from_bytes)
}

#[test]
fn a_large_glb_imports_as_its_bytes_do() {
    let bytes = glb("");
    let (from_file, from_bytes) = both_ways(&bytes);
    let from_file = from_file.expect("imports");
    assert_eq!(Ok(&from_file), from_bytes.as_ref());
    let mesh = &from_file.scene.meshes[0].primitives[0];
    assert_eq!(mesh.positions.len(), 3);
    assert_eq!(from_file.scene.bounds.min.to_array(), [1.0, 2.0, 3.0]);
}

#[test]
fn its_warnings_come_through_the_read_ahead() {
    // The repairing parse's warning (animations dropped) and an ignored extension's.
    let (from_file, from_bytes) = both_ways(&glb(
        r#", "animations": [{"channels": [], "samplers": []}], "extensionsUsed": ["EXT_unknown"]"#,
    ));
    let from_file = from_file.expect("imports");
    assert_eq!(Ok(&from_file), from_bytes.as_ref());
    let warnings = from_file.report.warnings.join("\n");
    assert!(warnings.contains("animations ignored"), "{warnings}");
    assert!(warnings.contains("EXT_unknown"), "{warnings}");
}

#[test]
fn broken_large_containers_fail_as_their_bytes_do() {
    let good = glb("");
    let json_len = u32::from_le_bytes([good[12], good[13], good[14], good[15]]) as usize;
    let mut cases: Vec<(&str, Vec<u8>)> = Vec::new();
    // The header declares more bytes than the file has.
    let mut total_too_big = good.clone();
    total_too_big[8..12].copy_from_slice(&(good.len() as u32 + 8).to_le_bytes());
    cases.push(("header total", total_too_big));
    // The JSON chunk claims to run past the end of the file.
    let mut json_too_long = good.clone();
    json_too_long[12..16].copy_from_slice(&(good.len() as u32).to_le_bytes());
    cases.push(("JSON length", json_too_long));
    // The BIN chunk's length is not a multiple of 4 (its JSON is fine).
    let mut bin_unaligned = good.clone();
    let bin_header = 20 + json_len;
    bin_unaligned[bin_header..bin_header + 4]
        .copy_from_slice(&(LARGE_BIN as u32 - 1).to_le_bytes());
    cases.push(("BIN length", bin_unaligned));
    // A JSON chunk that is not JSON.
    let mut not_json = good.clone();
    not_json[20..24].copy_from_slice(b"{{{{");
    // Both: the container's error comes first, as it does from the bytes.
    let mut both = not_json.clone();
    both[8..12].copy_from_slice(&(good.len() as u32 + 8).to_le_bytes());
    cases.push(("JSON text", not_json));
    cases.push(("header total and JSON text", both));
    // Valid JSON that glTF validation refuses (an accessor's missing buffer view).
    cases.push(("validation", glb(r#", "textures": [{"source": 7}]"#)));
    for (what, bytes) in cases {
        let (from_file, from_bytes) = both_ways(&bytes);
        let error = from_file.expect_err(what);
        assert_eq!(Err(&error), from_bytes.as_ref().map(|_| ()), "{what}");
        assert!(!error.is_empty(), "{what}");
    }
}
