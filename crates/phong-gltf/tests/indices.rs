//! Index accessors are read in their own integer type (u8, u16, u32: every value exact,
//! u32 beyond 2^24 too), and an index past the vertex count is one clear error; the
//! bounds count exactly the vertices the triangles use; non-finite coordinates are
//! refused.

mod common;

use common::data_uri;
use phong_gltf::{ImportOptions, import_slice};

/// The quad's corners.
const VERTICES: [[f32; 3]; 4] = [[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]];

/// Four vertices and the `indices` of one triangle list, in a buffer of positions then
/// indices, the index accessor of glTF `component_type` (5121 u8, 5123 u16, 5125 u32).
fn quad(component_type: u32, indices: &[u32]) -> String {
    let mut bytes: Vec<u8> = VERTICES
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let size = match component_type {
        5121 => 1,
        5123 => 2,
        _ => 4,
    };
    for &i in indices {
        bytes.extend_from_slice(&i.to_le_bytes()[..size]);
    }
    let index_bytes = indices.len() * size;
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
            "nodes": [{{"mesh": 0}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
            "accessors": [
              {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                "min": [0, 0, 0], "max": [1, 1, 0]}},
              {{"bufferView": 1, "componentType": {component_type}, "count": {},
                "type": "SCALAR"}}],
            "bufferViews": [{{"buffer": 0, "byteLength": 48}},
                            {{"buffer": 0, "byteOffset": 48, "byteLength": {index_bytes}}}],
            "buffers": [{{"byteLength": {}, "uri": "{}"}}]}}"#,
        indices.len(),
        bytes.len(),
        data_uri(&bytes)
    )
}

#[test]
fn indices_of_every_unsigned_type_are_read_exactly() {
    let indices = [0, 1, 2, 0, 2, 3];
    for component_type in [5121, 5123, 5125] {
        let import = import_slice(
            quad(component_type, &indices).as_bytes(),
            None,
            &ImportOptions::default(),
        )
        .unwrap_or_else(|e| panic!("type {component_type}: {e}"));
        // Without normals the triangles get flat ones and their own vertices: compare
        // the corners each index selects.
        let p = &import.scene.meshes[0].primitives[0];
        let corners: Vec<[f32; 3]> = p.indices.iter().map(|&i| p.positions[i as usize]).collect();
        let expected: Vec<[f32; 3]> = indices.iter().map(|&i| VERTICES[i as usize]).collect();
        assert_eq!(corners, expected, "type {component_type}");
    }
}

#[test]
fn an_index_past_the_vertices_names_itself_and_the_vertex_count() {
    // 2^24 + 1 is not exact in f32: read as u32 it is named exactly.
    for (component_type, bad) in [(5121, 7), (5123, 40_000), (5125, (1 << 24) + 1)] {
        let err = import_slice(
            quad(component_type, &[0, 1, bad]).as_bytes(),
            None,
            &ImportOptions::default(),
        )
        .expect_err("out of range");
        let text = err.to_string();
        assert!(
            text.contains(&format!("index {bad} is out of range for 4 vertices")),
            "type {component_type}: {text}"
        );
    }
}

/// Four vertices with normals, the last far from the others, drawn by `indices` in glTF
/// primitive `mode` (4 triangles, 5 strip, 6 fan), u32 indices.
fn far_corner(mode: u32, indices: &[u32]) -> String {
    let positions = [[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [5., 5., 5.]];
    with_positions(positions, mode, indices)
}

/// Four vertices at `positions` with normals, drawn by `indices` in glTF primitive `mode`.
/// The accessor's `min`/`max` stay [-1, 1] whatever the positions: phong takes bounds
/// and the finiteness check from the vertices themselves, never from these claims.
fn with_positions(positions: [[f32; 3]; 4], mode: u32, indices: &[u32]) -> String {
    let normals = [[0., 0., 1.]; 4];
    let mut bytes: Vec<u8> = positions
        .iter()
        .chain(&normals)
        .flatten()
        .flat_map(|v: &f32| v.to_le_bytes())
        .collect();
    for &i in indices {
        bytes.extend_from_slice(&i.to_le_bytes());
    }
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
            "nodes": [{{"mesh": 0}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1}},
                                         "indices": 2, "mode": {mode}}}]}}],
            "accessors": [
              {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                "min": [-1, -1, -1], "max": [1, 1, 1]}},
              {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"}},
              {{"bufferView": 2, "componentType": 5125, "count": {}, "type": "SCALAR"}}],
            "bufferViews": [{{"buffer": 0, "byteLength": 48}},
                            {{"buffer": 0, "byteOffset": 48, "byteLength": 48}},
                            {{"buffer": 0, "byteOffset": 96, "byteLength": {}}}],
            "buffers": [{{"byteLength": {}, "uri": "{}"}}]}}"#,
        indices.len(),
        indices.len() * 4,
        bytes.len(),
        data_uri(&bytes)
    )
}

/// The scene bounds count exactly the vertices the drawn triangles use: not one named
/// only by a trailing partial triangle, nor one no index names; every vertex of a strip
/// or fan.
#[test]
fn bounds_count_the_vertices_the_triangles_use() {
    let near = [1.0, 1.0, 0.0];
    let far = [5.0, 5.0, 5.0];
    for (mode, indices, max) in [
        (4, &[0, 1, 2, 3][..], near),
        (4, &[0, 1, 2][..], near),
        (4, &[0, 1, 2, 3, 2, 1][..], far),
        (5, &[0, 1, 2, 3][..], far),
        (6, &[0, 1, 2, 3][..], far),
    ] {
        let import = import_slice(
            far_corner(mode, indices).as_bytes(),
            None,
            &ImportOptions::default(),
        )
        .unwrap_or_else(|e| panic!("mode {mode} {indices:?}: {e}"));
        let bounds = import.scene.bounds;
        assert_eq!(bounds.max.to_array(), max, "mode {mode} {indices:?}");
        assert_eq!(bounds.min.to_array(), [0.0; 3], "mode {mode} {indices:?}");
    }
}

/// A coordinate that is NaN or infinite is refused naming itself; the largest finite
/// values and subnormals load (the check looks at the exponent bits only).
#[test]
fn non_finite_coordinates_are_refused_and_extreme_finite_ones_load() {
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let json = with_positions(
            [[0., 0., 0.], [1., 0., 0.], [1., bad, 0.], [0., 1., 0.]],
            4,
            &[0, 1, 2],
        );
        let err =
            import_slice(json.as_bytes(), None, &ImportOptions::default()).expect_err("non-finite");
        let text = err.to_string();
        assert!(
            text.contains(&format!("contains the non-finite value {bad}")),
            "{bad}: {text}"
        );
    }
    let extreme = [
        [f32::MAX, 0., 0.],
        [-f32::MAX, 0., 0.],
        [0., 1e-40, 0.],
        [0., 1., 0.],
    ];
    let import = import_slice(
        with_positions(extreme, 4, &[0, 1, 2]).as_bytes(),
        None,
        &ImportOptions::default(),
    )
    .expect("finite extremes load");
    // Vertex 3 is drawn by no triangle: the primitive keeps the other three.
    assert_eq!(import.scene.meshes[0].primitives[0].positions, extreme[..3]);
}

/// Two primitives that share the quad's POSITION and NORMAL accessors (as Blender writes
/// a mesh with two materials) each keep only the vertices their triangles use, with the
/// indices renumbered to them: the triangles are the file's.
#[test]
fn primitives_sharing_vertices_keep_only_those_they_draw() {
    let normals = [[0f32, 0., 1.]; 4];
    let mut bytes: Vec<u8> = VERTICES
        .iter()
        .chain(&normals)
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    bytes.extend([3u8, 1, 2, 0, 1, 3]);
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
            "nodes": [{{"mesh": 0}}],
            "meshes": [{{"primitives": [
              {{"attributes": {{"POSITION": 0, "NORMAL": 1}}, "indices": 2}},
              {{"attributes": {{"POSITION": 0, "NORMAL": 1}}, "indices": 3}}]}}],
            "accessors": [
              {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                "min": [0, 0, 0], "max": [1, 1, 0]}},
              {{"bufferView": 0, "byteOffset": 48, "componentType": 5126, "count": 4,
                "type": "VEC3"}},
              {{"bufferView": 1, "componentType": 5121, "count": 3, "type": "SCALAR"}},
              {{"bufferView": 1, "byteOffset": 3, "componentType": 5121, "count": 3,
                "type": "SCALAR"}}],
            "bufferViews": [{{"buffer": 0, "byteLength": 96}},
                            {{"buffer": 0, "byteOffset": 96, "byteLength": 6}}],
            "buffers": [{{"byteLength": 102, "uri": "{}"}}]}}"#,
        data_uri(&bytes)
    );
    let import = import_slice(json.as_bytes(), None, &ImportOptions::default()).expect("loads");
    let primitives = &import.scene.meshes[0].primitives;
    for (p, file_indices) in primitives.iter().zip([[3, 1, 2], [0, 1, 3]]) {
        assert_eq!(p.positions.len(), 3, "only the vertices drawn");
        assert_eq!(p.normals.len(), 3);
        let corners: Vec<[f32; 3]> = p.indices.iter().map(|&i| p.positions[i as usize]).collect();
        let expected: Vec<[f32; 3]> = file_indices.iter().map(|&i| VERTICES[i]).collect();
        assert_eq!(corners, expected);
    }
    assert_eq!(import.scene.bounds.max.to_array(), [1.0, 1.0, 0.0]);
}
