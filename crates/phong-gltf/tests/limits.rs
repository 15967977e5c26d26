//! Resource limits on hostile input: each bound of `phong_gltf::Limits` gives one clear
//! error (or a documented fallback with a warning) naming what was too big, and nothing
//! is allocated for what a file only claims.

mod common;

use base64::Engine as _;
use common::data_uri;
use phong_gltf::{ImportError, ImportOptions, Limits, import_slice};

/// One triangle: positions in a 36-byte buffer, drawn by node 0 of scene 0, with `extra`
/// JSON members spliced into the document.
fn triangle(count: u64, byte_length: u64, extra: &str) -> String {
    let positions: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
            "nodes": [{{"mesh": 0}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
            "accessors": [{{"bufferView": 0, "componentType": 5126, "count": {count},
                           "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}}],
            "bufferViews": [{{"buffer": 0, "byteLength": {byte_length}}}],
            "buffers": [{{"byteLength": {byte_length}, "uri": "{}"}}]{extra}}}"#,
        data_uri(&positions)
    )
}

/// `json` (a [`triangle`]) with scene 0's roots and the nodes replaced.
fn with_nodes(json: &str, roots: &str, nodes: &str) -> String {
    json.replace(
        r#""scenes": [{"nodes": [0]}],
            "nodes": [{"mesh": 0}],"#,
        &format!(r#""scenes": [{{"nodes": [{roots}]}}], "nodes": [{nodes}],"#),
    )
}

fn import(json: &str, limits: Limits) -> Result<phong_gltf::Import, ImportError> {
    import_slice(
        json.as_bytes(),
        None,
        &ImportOptions {
            limits,
            ..ImportOptions::default()
        },
    )
}

#[test]
fn the_well_formed_triangle_loads() {
    let import = import(&triangle(3, 36, ""), Limits::default()).expect("loads");
    assert_eq!(import.scene.meshes[0].primitives[0].positions.len(), 3);
}

#[test]
fn a_buffer_that_claims_a_terabyte_is_refused_without_allocating_it() {
    let err = import(&triangle(3, 1 << 40, ""), Limits::default()).expect_err("refused");
    let text = err.to_string();
    assert!(
        text.contains("buffer 0") || text.contains("accessor 0"),
        "{text}"
    );
}

#[test]
fn an_accessor_longer_than_its_buffer_view_is_refused() {
    let err = import(&triangle(1000, 36, ""), Limits::default()).expect_err("refused");
    assert!(err.to_string().contains("accessor 0"), "{err}");
}

#[test]
fn an_accessor_over_the_element_limit_is_refused() {
    let limits = Limits {
        max_accessor_elements: 2,
        ..Limits::default()
    };
    let err = import(&triangle(3, 36, ""), limits).expect_err("refused");
    let text = err.to_string();
    assert!(text.contains("over the limit of 2"), "{text}");
}

#[test]
fn too_many_triangles_in_one_primitive_are_refused() {
    let limits = Limits {
        max_primitive_triangles: 0,
        ..Limits::default()
    };
    let err = import(&triangle(3, 36, ""), limits).expect_err("refused");
    assert!(err.to_string().contains("over the limit of 0"), "{err}");
}

#[test]
fn too_many_lights_are_refused() {
    let lights: Vec<String> = (0..5).map(|_| r#"{"type": "point"}"#.to_owned()).collect();
    let extra = format!(
        r#", "extensionsUsed": ["KHR_lights_punctual"],
             "extensions": {{"KHR_lights_punctual": {{"lights": [{}]}}}}"#,
        lights.join(",")
    );
    let limits = Limits {
        scene: phong_scene::SceneLimits {
            max_lights: 4,
            ..phong_scene::SceneLimits::DEFAULT
        },
        ..Limits::default()
    };
    let err = import(&triangle(3, 36, &extra), limits).expect_err("refused");
    assert!(err.to_string().contains("over the limit of 4"), "{err}");
}

/// A chain of `depth` nodes under the scene root.
fn chain(depth: usize) -> String {
    let nodes: Vec<String> = (0..depth)
        .map(|i| {
            if i + 1 < depth {
                format!(r#"{{"children": [{}]}}"#, i + 1)
            } else {
                "{}".to_owned()
            }
        })
        .collect();
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
            "nodes": [{}]}}"#,
        nodes.join(",")
    )
}

#[test]
fn node_hierarchies_deeper_than_the_limit_are_refused() {
    import(&chain(100), Limits::default()).expect("100 levels load");
    let err = import(&chain(600), Limits::default()).expect_err("refused");
    assert!(err.to_string().contains("node"), "{err}");
}

#[test]
fn node_cycles_are_refused() {
    let json = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
                   "nodes": [{"children": [1]}, {"children": [0]}]}"#;
    let err = import(json, Limits::default()).expect_err("refused");
    let text = err.to_string();
    assert!(
        text.contains("node") || text.contains("not a valid glTF"),
        "{text}"
    );
}

/// A PNG whose header claims `width` x `height` (its pixel data is one tiny IDAT).
fn png_claiming(width: u32, height: u32) -> Vec<u8> {
    let mut png = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new(&mut png);
    image::ImageEncoder::write_image(encoder, &[255u8; 4], 1, 1, image::ExtendedColorType::Rgba8)
        .expect("encode");
    // IHDR's width and height are bytes 16..24; the CRC is left wrong on purpose too.
    png[16..20].copy_from_slice(&width.to_be_bytes());
    png[20..24].copy_from_slice(&height.to_be_bytes());
    png
}

fn with_images(images: &[Vec<u8>]) -> String {
    let list: Vec<String> = images
        .iter()
        .map(|png| {
            format!(
                r#"{{"uri": "data:image/png;base64,{}"}}"#,
                base64::engine::general_purpose::STANDARD.encode(png)
            )
        })
        .collect();
    triangle(3, 36, &format!(r#", "images": [{}]"#, list.join(",")))
}

#[test]
fn a_texture_header_claiming_four_billion_texels_falls_back_to_white_with_a_warning() {
    let import = import(
        &with_images(&[png_claiming(65535, 65535)]),
        Limits::default(),
    )
    .expect("the scene still loads");
    let image = &import.scene.images[0];
    assert_eq!(
        (image.width, image.height),
        (1, 1),
        "the documented white texel"
    );
    assert!(
        import
            .report
            .warnings
            .iter()
            .any(|w| w.starts_with("image 0")),
        "{:?}",
        import.report.warnings
    );
}

#[test]
fn a_files_images_share_one_texel_budget() {
    let mut png = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new(&mut png);
    image::ImageEncoder::write_image(
        encoder,
        &[128u8; 64 * 64 * 4],
        64,
        64,
        image::ExtendedColorType::Rgba8,
    )
    .expect("encode");
    let limits = Limits {
        max_total_image_texels: 2 * 64 * 64,
        ..Limits::default()
    };
    let import = import(&with_images(&[png.clone(), png.clone(), png]), limits).expect("loads");
    let sizes: Vec<(u32, u32)> = import
        .scene
        .images
        .iter()
        .map(|i| (i.width, i.height))
        .collect();
    assert_eq!(sizes, vec![(64, 64), (64, 64), (1, 1)]);
    assert!(
        import
            .report
            .warnings
            .iter()
            .any(|w| w.starts_with("image 2") && w.contains("total of 8192 texels")),
        "{:?}",
        import.report.warnings
    );
}

#[test]
fn a_file_over_the_size_limit_is_refused_before_it_is_read() {
    let dir = std::env::temp_dir().join(format!("phong-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("big.gltf");
    std::fs::write(&path, triangle(3, 36, "")).expect("write");
    let options = ImportOptions {
        limits: Limits {
            max_file_bytes: 100,
            ..Limits::default()
        },
        ..ImportOptions::default()
    };
    let err = phong_gltf::import_file(&path, &options).expect_err("refused");
    assert!(err.to_string().contains("100"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `levels` levels of two nodes each, both children of both nodes of the level above
/// (glTF asks for trees; the `gltf` crate does not check): the last level's nodes draw
/// mesh 0 if `meshes`, so the hierarchy expands to `2^levels` instances from a file of
/// a few kilobytes.
fn doubling_dag(levels: usize, meshes: bool) -> String {
    let mut nodes = Vec::new();
    for level in 0..levels {
        for _ in 0..2 {
            nodes.push(if level + 1 < levels {
                format!(r#"{{"children": [{}, {}]}}"#, 2 * level + 2, 2 * level + 3)
            } else if meshes {
                r#"{"mesh": 0}"#.to_owned()
            } else {
                "{}".to_owned()
            });
        }
    }
    with_nodes(&triangle(3, 36, ""), "0, 1", &nodes.join(","))
}

/// Shared nodes are counted once per path before anything is expanded: 2^60 instances
/// (or 2^60 node visits without a mesh) are refused at once with the limit named.
#[test]
fn a_hierarchy_that_expands_past_the_limits_is_refused_before_expanding() {
    let start = std::time::Instant::now();
    let err = import(&doubling_dag(60, true), Limits::default()).expect_err("refused");
    assert!(
        err.to_string()
            .contains("mesh instances of the node hierarchy")
            && err.to_string().contains("over the limit of 131072"),
        "{err}"
    );
    let err = import(&doubling_dag(60, false), Limits::default()).expect_err("refused");
    assert!(err.to_string().contains("node visits"), "{err}");
    assert!(start.elapsed() < std::time::Duration::from_secs(5));
    // 2^10 instances of the shared mesh load.
    let import = import(&doubling_dag(10, true), Limits::default()).expect("loads");
    assert_eq!(import.scene.instances.len(), 1 << 10);
}

/// Factors far outside glTF's ranges (1e308 reads as infinity in f32) are clamped with
/// a warning naming each; the GL values and the fit errors stay finite.
#[test]
fn factors_out_of_range_are_clamped_with_a_warning() {
    let extra = r#", "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1e308, 0.5, -1, 1],
                     "metallicFactor": 1e308, "roughnessFactor": -3},
                     "emissiveFactor": [1e308, 0, 0],
                     "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 1e308}}}],
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_emissive_strength"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "point", "intensity": 1e308, "color": [1e308, 1, 1], "range": 0},
            {"type": "spot", "spot": {"innerConeAngle": 2, "outerConeAngle": 3}}]}}"#;
    let json = triangle(3, 36, extra)
        .replace(
            r#""attributes": {"POSITION": 0}"#,
            r#""attributes": {"POSITION": 0}, "material": 0"#,
        )
        .replace(
            r#""nodes": [{"mesh": 0}]"#,
            r#""nodes": [{"mesh": 0, "children": [1, 2]},
                {"extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [0, 0, 2]},
                {"extensions": {"KHR_lights_punctual": {"light": 1}}, "translation": [0, 0, 3]}]"#,
        );
    let import = import(&json, Limits::default()).expect("loads");
    let warnings = import.report.warnings.join("\n");
    for words in [
        "material 0: baseColorFactor",
        "material 0: metallicFactor",
        "material 0: roughnessFactor",
        "material 0: emissiveFactor",
        "material 0: emissiveStrength",
        "light 0: intensity",
        "light 0: color",
        "light 0: range 0 is outside",
        "light 1: spot cone (inner, outer)",
    ] {
        assert!(
            warnings.contains(words),
            "no warning '{words}' in:\n{warnings}"
        );
    }
    assert!(!warnings.contains("NaN"), "{warnings}");
    import
        .scene
        .validate(&phong_scene::SceneLimits::DEFAULT)
        .expect("a legal scene");
    let errors = import.scene.materials[0].mapping_error.expect("mapped");
    assert!(errors.closed_form.rms.is_finite() && errors.displayed.rms.is_finite());
}

/// A 16-bit image decodes to 8 bytes a texel: one within the texel limit whose decode
/// would take more than 4 bytes for each texel of that limit falls back to white with a
/// warning naming the bytes, before it is decoded.
#[test]
fn sixteen_bit_textures_are_counted_in_bytes() {
    let image = image::ImageBuffer::<image::Rgba<u16>, Vec<u16>>::from_pixel(
        30,
        30,
        image::Rgba([1000, 2000, 3000, 65535]),
    );
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .expect("encode");
    let extra = format!(
        r#", "images": [{{"uri": "data:image/png;base64,{}"}}], "textures": [{{"source": 0}}],
            "materials": [{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}}}}}}]"#,
        base64::engine::general_purpose::STANDARD.encode(&png)
    );
    let json = triangle(3, 36, &extra);
    // 900 texels of 8 bytes: 7,200 bytes, over 4 x 1,000.
    let limits = Limits {
        max_image_texels: 1000,
        ..Limits::default()
    };
    let import = import(&json, limits).expect("loads with the fallback");
    let warnings = import.report.warnings.join("\n");
    assert!(
        warnings.contains("take 7200 bytes to decode, over the limit of 4000"),
        "{warnings}"
    );
    assert_eq!(import.scene.images[0].width, 1);
    // With room for it, the same image decodes.
    let import = self::import(&json, Limits::default()).expect("loads");
    assert_eq!(import.scene.images[0].width, 30);
}

/// A file's converted geometry is bounded by its own data: an accessor of zeros without
/// a buffer view, read by many primitives, is refused once the budget is spent.
#[test]
fn geometry_is_bounded_by_the_budget() {
    let primitive = r#"{"attributes": {"POSITION": 0}}"#;
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}},
            "accessors": [{{"componentType": 5126, "count": 3000, "type": "VEC3",
                           "min": [0, 0, 0], "max": [0, 0, 0]}}],
            "meshes": [{{"primitives": [{}]}}],
            "nodes": [{{"mesh": 0}}], "scenes": [{{"nodes": [0]}}], "scene": 0}}"#,
        vec![primitive; 100].join(",")
    );
    let limits = Limits {
        max_geometry_bytes: 1 << 20,
        ..Limits::default()
    };
    let err = import(&json, limits)
        .expect_err("over the budget")
        .to_string();
    assert!(
        err.contains("bytes of geometry") && err.contains("over the limit of 1048576"),
        "{err}"
    );
    import(&json, Limits::default()).expect("within the default budget");
}

/// One large POSITION accessor (2^20 vertices, no buffer view) read by 2,000 primitives
/// that each draw one triangle of it is decoded once, and each primitive keeps its three
/// vertices: the file loads within the budget (each primitive once took a copy of all
/// 2^20, 24 GB in all, refused only when the budget ran out).
#[test]
fn an_accessor_shared_by_many_primitives_is_decoded_once() {
    let primitives = 2000;
    let primitive = r#"{"attributes": {"POSITION": 0}, "indices": 1}"#;
    let indices: Vec<u8> = [0u32, 1, 2].iter().flat_map(|i| i.to_le_bytes()).collect();
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}},
            "accessors": [{{"componentType": 5126, "count": {}, "type": "VEC3",
                           "min": [0, 0, 0], "max": [0, 0, 0]}},
                          {{"bufferView": 0, "componentType": 5125, "count": 3,
                           "type": "SCALAR"}}],
            "bufferViews": [{{"buffer": 0, "byteLength": 12}}],
            "buffers": [{{"byteLength": 12, "uri": "{}"}}],
            "meshes": [{{"primitives": [{}]}}],
            "nodes": [{{"mesh": 0}}], "scenes": [{{"nodes": [0]}}], "scene": 0}}"#,
        1 << 20,
        data_uri(&indices),
        vec![primitive; primitives].join(",")
    );
    let limits = Limits {
        max_geometry_bytes: 1 << 24,
        ..Limits::default()
    };
    let import = import(&json, limits).expect("loads");
    let mesh = &import.scene.meshes[0];
    assert_eq!(mesh.primitives.len(), primitives);
    assert!(mesh.primitives.iter().all(|p| p.positions.len() == 3));
}

/// One more flat node with a mesh than the instance limit is refused by name (a million
/// such nodes once reached the renderer and panicked in wgpu on an oversized buffer).
#[test]
fn flat_nodes_past_the_instance_limit_are_refused() {
    let limit = phong_scene::SceneLimits::DEFAULT.max_instances;
    let nodes = vec![r#"{"mesh": 0}"#; limit + 1].join(",");
    let roots: Vec<String> = (0..=limit).map(|k| k.to_string()).collect();
    let json = with_nodes(&triangle(3, 36, ""), &roots.join(","), &nodes);
    let err = import(&json, Limits::default()).expect_err("refused");
    assert!(
        err.to_string()
            .contains(&format!("is {}, over the limit of {limit}", limit + 1)),
        "{err}"
    );
}

/// `triangle`'s mesh with `primitives` copies of its primitive, placed by `nodes` nodes.
fn many_primitives(primitives: usize, nodes: usize) -> String {
    let primitive = r#"{"attributes": {"POSITION": 0}}"#;
    let list = vec![primitive; primitives].join(",");
    let node_list = vec![r#"{"mesh": 0}"#; nodes].join(",");
    let roots: Vec<String> = (0..nodes).map(|k| k.to_string()).collect();
    let json = triangle(3, 36, "").replace(
        r#"{"primitives": [{"attributes": {"POSITION": 0}}]}"#,
        &format!(r#"{{"primitives": [{list}]}}"#),
    );
    with_nodes(&json, &roots.join(","), &node_list)
}

/// Each primitive costs buffers on the device and a draw per instance (one mesh of
/// 200,000 one-triangle primitives took 2.6 GB to snapshot): past the primitive limit
/// the file is refused before any is decoded, and so is a hierarchy whose instances
/// would make more draws than the draw limit.
#[test]
fn primitives_and_draws_past_their_limits_are_refused_before_decoding() {
    let limits = phong_scene::SceneLimits::DEFAULT;
    let over = limits.max_primitives + 1;
    let err = import(&many_primitives(over, 1), Limits::default()).expect_err("refused");
    assert!(
        err.to_string().contains(&format!(
            "primitive count of the meshes is {over}, over the limit of {}",
            limits.max_primitives
        )),
        "{err}"
    );
    // 64 primitives instanced 2,049 times: 131,136 draws, one past 2^17 by 64.
    let instances = (limits.max_draws / 64 + 1) as usize;
    let err = import(&many_primitives(64, instances), Limits::default()).expect_err("refused");
    assert!(
        err.to_string()
            .contains(&format!("over the limit of {}", limits.max_draws))
            && err.to_string().contains("draws"),
        "{err}"
    );
    // Within both limits the same shapes load.
    let import = import(&many_primitives(64, 16), Limits::default()).expect("loads");
    assert_eq!(import.scene.meshes[0].primitives.len(), 64);
}

/// A primitive whose POSITION has no elements (glTF asks for at least one) draws
/// nothing: it is skipped with a warning, so that what phong writes of the file has no
/// empty buffer and reads back.
#[test]
fn an_empty_primitive_is_skipped_with_a_warning() {
    let import = import(&triangle(0, 36, ""), Limits::default()).expect("loads");
    assert!(import.scene.meshes[0].primitives.is_empty());
    assert!(
        import
            .report
            .warnings
            .iter()
            .any(|w| w.contains("mesh 0 primitive 0: POSITION has no elements, skipped")),
        "{:?}",
        import.report.warnings
    );
}

/// A texture reference past what the renderer reads is brought within it with a
/// warning: a TEXCOORD set past 1 reads set 1, and a transform whose offset or scale
/// would overflow single precision in the shader (a black triangle) is clamped.
#[test]
fn texture_references_are_kept_within_what_the_renderer_reads() {
    let png = base64::engine::general_purpose::STANDARD.encode(png_claiming(1, 1));
    let textured = |texture_info: &str| {
        triangle(3, 36, &format!(
            r#", "images": [{{"uri": "data:image/png;base64,{png}"}}], "textures": [{{"source": 0}}],
               "materials": [{{"pbrMetallicRoughness": {{"baseColorTexture": {texture_info}}}}}],
               "extensionsUsed": ["KHR_texture_transform"]"#
        ))
        .replace(r#""attributes": {"POSITION": 0}"#, r#""attributes": {"POSITION": 0}, "material": 0"#)
    };
    let import_one = |info: &str| {
        let import = import(&textured(info), Limits::default()).expect("loads");
        let texture = import.scene.materials[0]
            .textures
            .base_color
            .expect("a base colour texture");
        (texture, import.report.warnings)
    };
    let (texture, warnings) = import_one(r#"{"index": 0, "texCoord": 99}"#);
    assert_eq!(texture.tex_coord, 1);
    assert!(
        warnings.iter().any(|w| w.contains("reads TEXCOORD_99")),
        "{warnings:?}"
    );
    let (texture, warnings) = import_one(
        r#"{"index": 0, "extensions": {"KHR_texture_transform":
            {"offset": [3e38, -3e38], "scale": [1e38, 2], "rotation": 1e30}}}"#,
    );
    let transform = texture.transform.expect("a transform");
    let max = 1e6;
    assert_eq!(transform.offset, [max, -max]);
    assert_eq!(transform.scale, [max, 2.0]);
    assert!(transform.rotation.abs() <= std::f32::consts::TAU);
    assert!(
        warnings.iter().any(|w| w.contains("transform")),
        "{warnings:?}"
    );
    // An ordinary transform is kept as it is, without a word.
    let (texture, warnings) = import_one(
        r#"{"index": 0, "extensions": {"KHR_texture_transform":
            {"offset": [0.5, 0.25], "scale": [4, 4], "rotation": 7.0}}}"#,
    );
    let transform = texture.transform.expect("a transform");
    assert_eq!(transform.offset, [0.5, 0.25]);
    assert_eq!(transform.rotation, 7.0);
    assert!(
        !warnings.iter().any(|w| w.contains("texture")),
        "{warnings:?}"
    );
}
