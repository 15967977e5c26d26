//! glTF URIs never leave the file's folder: `..`, absolute paths, other schemes and
//! symbolic links that lead out are refused, each with the reason; a file inside the
//! folder, also through a link that stays inside, is read.

use std::path::{Path, PathBuf};

use phong_gltf::{ImportOptions, import_file};

const POSITIONS: [f32; 9] = [0., 0., 0., 1., 0., 0., 0., 1., 0.];

/// A triangle whose positions buffer is at `uri`.
fn gltf_with_buffer(uri: &str) -> String {
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
            "nodes": [{{"mesh": 0}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
            "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3,
                           "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}}],
            "bufferViews": [{{"buffer": 0, "byteLength": 36}}],
            "buffers": [{{"byteLength": 36, "uri": {uri:?}}}]}}"#
    )
}

/// A fresh folder holding `model/` (where the glTF goes) and `outside.bin` beside it.
fn folders(name: &str) -> (PathBuf, PathBuf) {
    let root = std::env::temp_dir().join(format!("phong-paths-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let model = root.join("model");
    std::fs::create_dir_all(&model).expect("folders");
    let bytes: Vec<u8> = POSITIONS.iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::write(root.join("outside.bin"), &bytes).expect("outside");
    std::fs::write(model.join("inside.bin"), &bytes).expect("inside");
    (root, model)
}

fn import_with(model: &Path, uri: &str) -> Result<phong_gltf::Import, phong_gltf::ImportError> {
    let file = model.join("scene.gltf");
    std::fs::write(&file, gltf_with_buffer(uri)).expect("write");
    import_file(&file, &ImportOptions::default())
}

#[test]
fn uris_inside_the_folder_are_read() {
    let (root, model) = folders("inside");
    let import = import_with(&model, "inside.bin").expect("loads");
    assert_eq!(import.scene.meshes[0].primitives[0].positions.len(), 3);
    import_with(&model, "./inside.bin").expect("./ stays inside");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn uris_that_leave_the_folder_are_refused_with_the_reason() {
    let (root, model) = folders("leave");
    let absolute = root.join("outside.bin").display().to_string();
    for (uri, reason) in [
        ("../outside.bin", "leaves the glTF's folder"),
        ("sub/../../outside.bin", "leaves the glTF's folder"),
        ("%2E%2E/outside.bin", "leaves the glTF's folder"),
        (absolute.as_str(), "absolute path"),
        ("file:///etc/passwd", "only relative paths"),
        ("https://example.com/x.bin", "only relative paths"),
    ] {
        let err = import_with(&model, uri).expect_err(uri);
        let text = err.to_string();
        assert!(text.contains(reason), "{uri}: {text}");
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[cfg(unix)]
#[test]
fn symbolic_links_out_of_the_folder_are_refused_and_links_inside_are_read() {
    let (root, model) = folders("links");
    std::os::unix::fs::symlink(root.join("outside.bin"), model.join("out-link.bin"))
        .expect("symlink");
    let err = import_with(&model, "out-link.bin").expect_err("refused");
    assert!(err.to_string().contains("symbolic link"), "{err}");
    std::os::unix::fs::symlink(model.join("inside.bin"), model.join("in-link.bin"))
        .expect("symlink");
    import_with(&model, "in-link.bin").expect("a link that stays inside is read");
    let _ = std::fs::remove_dir_all(&root);
}

/// A FIFO (opening one blocks until a writer comes) named as a buffer, or as the file
/// itself, is refused as not a regular file instead of hanging the import.
#[cfg(unix)]
#[test]
fn fifos_are_refused_not_waited_for() {
    let (root, model) = folders("fifo");
    let fifo = model.join("pipe.bin");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success());
    if !made {
        eprintln!("skipping: mkfifo is not available");
        return;
    }
    let (sender, receiver) = std::sync::mpsc::channel();
    let (model_in, fifo_in) = (model.clone(), fifo.clone());
    std::thread::spawn(move || {
        let as_buffer = import_with(&model_in, "pipe.bin").map(|_| ());
        let as_file = import_file(&fifo_in, &ImportOptions::default()).map(|_| ());
        let _ = sender.send((as_buffer, as_file));
    });
    let (as_buffer, as_file) = receiver
        .recv_timeout(std::time::Duration::from_secs(20))
        .expect("the import returns instead of waiting for a writer");
    for result in [as_buffer, as_file] {
        let error = result.expect_err("refused").to_string();
        assert!(error.contains("not a regular file"), "{error}");
    }
    let _ = std::fs::remove_dir_all(&root);
}
