//! Memory and time stay bounded on hostile input: `phong inspect` runs each hostile file
//! in a child process limited to 1 GiB of address space (`ulimit -v`), and must end in
//! under 60 s with a clear message or a load, never by a signal or an allocation abort.
//! The bound it checks, from `phong_gltf::Limits`' defaults: a file's images decode to at
//! most 2^27 texels in all (512 MiB of RGBA), each at most 2^26, and nothing is allocated
//! for what a buffer or accessor only claims.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use phong_test_support::{repo_root, temp_dir};

const ADDRESS_SPACE_KIB: u64 = 1 << 20;

fn data_uri(mime: &str, bytes: &[u8]) -> String {
    use base64::Engine as _;
    format!(
        "data:{mime};base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

/// A document with one image per entry of `images`, a buffer claiming `claimed` bytes
/// (it holds 48) and a drawn accessor claiming `count` positions.
fn hostile(images: &[(&str, Vec<u8>)], claimed: u64, count: u64) -> String {
    let images: Vec<String> = images
        .iter()
        .map(|(mime, bytes)| format!(r#"{{"uri": "{}"}}"#, data_uri(mime, bytes)))
        .collect();
    let materials: Vec<String> = (0..images.len())
        .map(|k| format!(r#"{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": {k}}}}}}}"#))
        .collect();
    let textures: Vec<String> = (0..images.len())
        .map(|k| format!(r#"{{"source": {k}}}"#))
        .collect();
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "images": [{}], "textures": [{}], "materials": [{}],
            "buffers": [{{"byteLength": {claimed}, "uri": "{}"}}],
            "bufferViews": [{{"buffer": 0, "byteLength": {claimed}}}],
            "accessors": [{{"bufferView": 0, "componentType": 5126, "count": {count},
                           "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
            "nodes": [{{"mesh": 0}}], "scenes": [{{"nodes": [0]}}], "scene": 0}}"#,
        images.join(","),
        textures.join(","),
        materials.join(","),
        data_uri("application/octet-stream", &[0; 48]),
    )
}

/// The progressive JPEG the GLB fuzzer found slow: 876 bytes declaring 65282 x 771 texels.
fn jpeg_bomb() -> Vec<u8> {
    let input =
        std::fs::read(repo_root().join("fuzz/regressions/glb/slow-progressive-jpeg-65282x771.bin"))
            .expect("regression input");
    let start = input
        .windows(2)
        .position(|w| w == [0xff, 0xd8])
        .expect("SOI");
    let end = input
        .windows(2)
        .rposition(|w| w == [0xff, 0xd9])
        .expect("EOI")
        + 2;
    input[start..end].to_vec()
}

/// A PNG header claiming `side` x `side` texels.
fn png_claiming(side: u32) -> Vec<u8> {
    let mut png = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new(&mut png);
    image::ImageEncoder::write_image(encoder, &[255u8; 4], 1, 1, image::ExtendedColorType::Rgba8)
        .expect("encode");
    png[16..20].copy_from_slice(&side.to_be_bytes());
    png[20..24].copy_from_slice(&side.to_be_bytes());
    png
}

/// `primitives` primitives of one mesh, all reading one accessor of `count` positions
/// that has no buffer view (zeros, as glTF defines it): a file of a few hundred bytes
/// that claims `primitives * count` vertices.
fn shared_viewless_accessor(count: u64, primitives: usize) -> String {
    let primitive = r#"{"attributes": {"POSITION": 0}}"#;
    format!(
        r#"{{"asset": {{"version": "2.0"}},
            "accessors": [{{"componentType": 5126, "count": {count}, "type": "VEC3",
                           "min": [0, 0, 0], "max": [0, 0, 0]}}],
            "meshes": [{{"primitives": [{}]}}],
            "nodes": [{{"mesh": 0}}], "scenes": [{{"nodes": [0]}}], "scene": 0}}"#,
        vec![primitive; primitives].join(",")
    )
}

/// 60 levels of two nodes, each a child of both nodes above: 2^60 instances of mesh 0
/// from about 2 KB (glTF asks for trees; the `gltf` crate does not check).
fn doubling_dag() -> String {
    let levels = 60;
    let nodes: Vec<String> = (0..2 * levels)
        .map(|k| {
            let level = k / 2;
            if level + 1 < levels {
                format!(r#"{{"children": [{}, {}]}}"#, 2 * level + 2, 2 * level + 3)
            } else {
                r#"{"mesh": 0}"#.to_owned()
            }
        })
        .collect();
    shared_viewless_accessor(3, 1).replace(
        r#""nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]"#,
        &format!(
            r#""nodes": [{}], "scenes": [{{"nodes": [0, 1]}}]"#,
            nodes.join(",")
        ),
    )
}

/// 200 buffers naming one 20 MB file beside the glTF (`big.bin`, written by the
/// caller): held once, 20 MB; read once per buffer, 4 GB.
fn buffers_sharing_one_file() -> String {
    let buffers = vec![r#"{"byteLength": 20000000, "uri": "big.bin"}"#; 200].join(",");
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "buffers": [{buffers}],
            "bufferViews": [{{"buffer": 199, "byteLength": 36}}],
            "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                           "min": [0, 0, 0], "max": [0, 0, 0]}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
            "nodes": [{{"mesh": 0}}], "scenes": [{{"nodes": [0]}}], "scene": 0}}"#
    )
}

fn inspect_bounded(file: &Path) -> (std::process::ExitStatus, String, Duration) {
    let start = Instant::now();
    let out = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v {ADDRESS_SPACE_KIB} && exec \"$0\" inspect \"$1\""
        ))
        .arg(env!("CARGO_BIN_EXE_phong"))
        .arg(file)
        .output()
        .expect("run phong under ulimit");
    (
        out.status,
        String::from_utf8_lossy(&out.stderr).into_owned(),
        start.elapsed(),
    )
}

#[test]
fn hostile_files_end_cleanly_within_1_gib_and_a_minute() {
    let dir = temp_dir("memory-bound");
    let cases: Vec<(&str, String)> = vec![
        (
            "buffer-and-accessor-claims",
            hostile(&[], 1 << 40, 4_000_000_000),
        ),
        (
            "png-claims-4-gigatexels",
            hostile(&[("image/png", png_claiming(65535))], 48, 3),
        ),
        (
            "jpeg-bomb-x4",
            hostile(&vec![("image/jpeg", jpeg_bomb()); 4], 48, 3),
        ),
        ("node-dag-2^60-instances", doubling_dag()),
        (
            "viewless-accessor-2^27-elements",
            shared_viewless_accessor(1 << 27, 1),
        ),
        (
            "one-accessor-read-by-1000-primitives",
            shared_viewless_accessor(1 << 16, 1000),
        ),
        (
            "200-buffers-naming-one-20-MB-file",
            buffers_sharing_one_file(),
        ),
    ];
    std::fs::write(dir.join("big.bin"), vec![0u8; 20_000_000]).expect("write big.bin");
    for (name, json) in cases {
        let file: PathBuf = dir.join(format!("{name}.gltf"));
        std::fs::write(&file, json).expect("write");
        let (status, stderr, took) = inspect_bounded(&file);
        assert!(
            status.code().is_some(),
            "{name}: killed by a signal (out of memory?): {stderr}"
        );
        assert!(
            !stderr.contains("memory allocation") && !stderr.contains("panicked"),
            "{name}: {stderr}"
        );
        assert!(took < Duration::from_secs(60), "{name}: took {took:?}");
        if name.starts_with("node-dag") || name.contains("accessor") {
            assert!(stderr.contains("over the limit"), "{name}: {stderr}");
        }
        if name.starts_with("200-buffers") {
            assert_eq!(
                status.code(),
                Some(0),
                "{name}: the file is read once: {stderr}"
            );
        }
        eprintln!(
            "{name}: exit {:?} in {took:?}: {}",
            status.code(),
            stderr.trim()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A 200-triangle grid placed by `instances` nodes side by side.
fn instanced_grid(instances: usize) -> String {
    const SIDE: u16 = 11;
    let mut positions = Vec::new();
    for j in 0..SIDE {
        for i in 0..SIDE {
            positions.extend([f32::from(i) / 10.0, f32::from(j) / 10.0, 0.0]);
        }
    }
    let mut indices: Vec<u16> = Vec::new();
    for j in 0..SIDE - 1 {
        for i in 0..SIDE - 1 {
            let a = j * SIDE + i;
            indices.extend([a, a + 1, a + SIDE, a + 1, a + SIDE + 1, a + SIDE]);
        }
    }
    let mut bytes: Vec<u8> = positions.iter().flat_map(|v| v.to_le_bytes()).collect();
    let position_bytes = bytes.len();
    bytes.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    let nodes: Vec<String> = (0..instances)
        .map(|k| {
            format!(
                r#"{{"mesh": 0, "translation": [{}, {}, 0]}}"#,
                (k % 200) as f32 * 1.2,
                (k / 200) as f32 * 1.2
            )
        })
        .collect();
    let roots: Vec<String> = (0..instances).map(|k| k.to_string()).collect();
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [{}]}}],
            "nodes": [{}], "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
            "accessors": [
                {{"bufferView": 0, "componentType": 5126, "count": {}, "type": "VEC3",
                  "min": [0, 0, 0], "max": [1, 1, 0]}},
                {{"bufferView": 1, "componentType": 5123, "count": {}, "type": "SCALAR"}}],
            "bufferViews": [{{"buffer": 0, "byteLength": {position_bytes}}},
                {{"buffer": 0, "byteOffset": {position_bytes}, "byteLength": {}}}],
            "buffers": [{{"byteLength": {}, "uri": "{}"}}]}}"#,
        roots.join(","),
        nodes.join(","),
        positions.len() / 3,
        indices.len(),
        bytes.len() - position_bytes,
        bytes.len(),
        data_uri("application/octet-stream", &bytes)
    )
}

/// `phong convert` to OBJ writes each instance's geometry as it goes: 10,000 instances
/// of a 200-triangle grid make an OBJ of about 264 MB, written by a process limited to
/// 150 MB of address space (the OBJ was built whole in memory before).
#[test]
fn an_obj_larger_than_the_address_space_is_streamed() {
    const OBJ_ADDRESS_SPACE_KIB: u64 = 150_000;
    let dir = temp_dir("memory-bound-obj");
    let gltf = dir.join("grid.gltf");
    std::fs::write(&gltf, instanced_grid(10_000)).expect("write");
    let obj = dir.join("grid.obj");
    let out = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v {OBJ_ADDRESS_SPACE_KIB} && exec \"$0\" convert \"$1\" \"$2\""
        ))
        .arg(env!("CARGO_BIN_EXE_phong"))
        .arg(&gltf)
        .arg(&obj)
        .output()
        .expect("run phong under ulimit");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let size = std::fs::metadata(&obj).expect("the OBJ").len();
    assert!(
        size > OBJ_ADDRESS_SPACE_KIB * 1024,
        "{size} bytes: not larger than the address space"
    );
    let faces = std::io::BufRead::lines(std::io::BufReader::new(
        std::fs::File::open(&obj).expect("open"),
    ))
    .map_while(Result::ok)
    .filter(|l| l.starts_with("f "))
    .count();
    assert_eq!(faces, 10_000 * 200);
    let _ = std::fs::remove_dir_all(&dir);
}
