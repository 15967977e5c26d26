//! glTF JSON to a validated `gltf::Document`, by serde_json: straight to the typed root
//! where the file needs nothing more (the usual case), else through a `Value` tree with
//! the repairs glTF allows but the `gltf` crate does not (each with a warning) and the
//! reference checks that keep the crate's validation from panicking; then that
//! validation.

use crate::SUPPORTED_EXTENSIONS;
use crate::error::ImportError;

/// A validated document, and what was taken out of the JSON before the `gltf` crate
/// saw it: the animations (the crate rejects channels without a `node`, which
/// KHR_animation_pointer allows; [`crate::animation`] reads them instead) and the skins
/// (whose bad references would fail the whole file there; [`crate::skin`] reads them,
/// and skips a bad one).
#[derive(Default)]
pub(crate) struct TakenOut {
    /// The `animations` JSON array, if the file has one.
    pub animations: Option<serde_json::Value>,
    /// The `skins` JSON array, if the file has one.
    pub skins: Option<serde_json::Value>,
    /// Per node, its `skin` value, if any.
    pub node_skins: Vec<Option<serde_json::Value>>,
}

/// A validated document and what was taken out of its JSON.
pub(crate) struct Parsed {
    /// The document, without animations and skins.
    pub document: gltf::Document,
    /// Animations and skins.
    pub taken_out: TakenOut,
}

/// Parses glTF JSON (a GLB's JSON chunk or a whole `.gltf` file) into a validated
/// document, animations and skins taken out ([`TakenOut`]).
pub(crate) fn parse_json(json: &[u8], warnings: &mut Vec<String>) -> Result<Parsed, ImportError> {
    let mut taken_out = TakenOut::default();
    let root = match direct_root(json) {
        Some(root) => root,
        None => repaired_root(json, warnings, &mut taken_out)?,
    };
    Ok(Parsed {
        document: validate_root(root)?,
        taken_out,
    })
}

/// The typed root of glTF JSON that needs none of [`repaired_root`]'s repairs or checks
/// (the usual file), parsed straight from the text; `None` for anything else, which
/// [`repaired_root`] then handles (and words the errors of). Skips building a
/// `serde_json::Value` tree of the whole JSON first: about a fifth of 2CylinderEngine's
/// import.
fn direct_root(json: &[u8]) -> Option<gltf::json::Root> {
    let root: gltf::json::Root = serde_json::from_slice(json).ok()?;
    let accessors = root.accessors.len();
    let known = |i: &gltf::json::Index<gltf::json::Accessor>| i.value() < accessors;
    let clean = root
        .extensions_required
        .iter()
        .all(|e| SUPPORTED_EXTENSIONS.contains(&e.as_str()) && e != "KHR_mesh_quantization")
        && root.animations.is_empty()
        && root.skins.is_empty()
        && root.nodes.iter().all(|n| n.skin.is_none())
        && root.meshes.iter().flat_map(|m| &m.primitives).all(|p| {
            p.attributes
                .contains_key(&gltf::json::validation::Checked::Valid(
                    gltf::json::mesh::Semantic::Positions,
                ))
                && p.attributes.values().all(known)
                && p.indices.as_ref().is_none_or(known)
                && p.targets.iter().flatten().all(|t| {
                    [&t.positions, &t.normals, &t.tangents]
                        .into_iter()
                        .flatten()
                        .all(known)
                })
        })
        && check_node_graph(
            &root
                .nodes
                .iter()
                .map(|n| n.children.iter().flatten().map(|c| c.value()).collect())
                .collect::<Vec<Vec<usize>>>(),
        )
        .is_ok();
    clean.then_some(root)
}

/// The typed root of glTF JSON after the repairs glTF allows but the `gltf` crate does
/// not (with a warning for each) and the checks that keep its validation from
/// panicking, through a `serde_json::Value` tree.
fn repaired_root(
    json: &[u8],
    warnings: &mut Vec<String>,
    taken_out: &mut TakenOut,
) -> Result<gltf::json::Root, ImportError> {
    let parse_error = |e: &dyn std::fmt::Display| ImportError::Parse(e.to_string());
    let mut value: serde_json::Value = serde_json::from_slice(json).map_err(|e| parse_error(&e))?;
    if let Some(root) = value.as_object_mut() {
        if let Some(required) = root
            .get_mut("extensionsRequired")
            .and_then(serde_json::Value::as_array_mut)
        {
            for ext in required.iter() {
                let name = ext.as_str().unwrap_or_default();
                if !SUPPORTED_EXTENSIONS.contains(&name) {
                    return Err(ImportError::UnsupportedExtension(name.to_owned()));
                }
            }
            // Implemented here but unknown to the `gltf` crate, whose validation would
            // refuse it as required.
            required.retain(|e| e.as_str() != Some("KHR_mesh_quantization"));
        }
        // glTF allows a scene without `nodes`; the crate requires the field.
        if let Some(scenes) = root
            .get_mut("scenes")
            .and_then(serde_json::Value::as_array_mut)
        {
            for scene in scenes
                .iter_mut()
                .filter_map(serde_json::Value::as_object_mut)
            {
                scene
                    .entry("nodes")
                    .or_insert_with(|| serde_json::Value::Array(Vec::new()));
            }
        }
        // Primitives without POSITION draw nothing; the crate refuses them.
        if let Some(meshes) = root
            .get_mut("meshes")
            .and_then(serde_json::Value::as_array_mut)
        {
            for (m, mesh) in meshes.iter_mut().enumerate() {
                if let Some(primitives) = mesh
                    .get_mut("primitives")
                    .and_then(serde_json::Value::as_array_mut)
                {
                    let before = primitives.len();
                    primitives.retain(|p| {
                        p.get("attributes")
                            .and_then(|a| a.get("POSITION"))
                            .is_some()
                    });
                    if primitives.len() < before {
                        warnings.push(format!(
                            "mesh {m}: {} primitive(s) without POSITION dropped",
                            before - primitives.len()
                        ));
                    }
                }
            }
        }
        taken_out.animations = root.remove("animations");
        taken_out.skins = root.remove("skins");
        if let Some(nodes) = root
            .get_mut("nodes")
            .and_then(serde_json::Value::as_array_mut)
        {
            taken_out.node_skins = nodes
                .iter_mut()
                .map(|node| node.as_object_mut().and_then(|n| n.remove("skin")))
                .collect();
        }
    }
    check_mesh_references(&value)?;
    check_node_graph(&node_children(&value))?;
    serde_json::from_value(value).map_err(|e| parse_error(&e))
}

/// Refuses a file of another major glTF version, or one whose `asset.minVersion` asks
/// for more than glTF 2.0 (what phong implements); a later 2.x minor version loads, as
/// the specification asks of 2.0 readers.
fn check_version(asset: &gltf::json::Asset) -> Result<(), ImportError> {
    let major_minor = |text: &str| -> Option<(u32, u32)> {
        let (major, minor) = text.split_once('.')?;
        Some((major.parse().ok()?, minor.parse().ok()?))
    };
    match major_minor(&asset.version) {
        Some((2, _)) => {}
        _ => {
            return Err(ImportError::Parse(format!(
                "asset.version is {:?}: phong reads glTF 2.x",
                asset.version
            )));
        }
    }
    if let Some(min) = &asset.min_version
        && major_minor(min).is_none_or(|v| v > (2, 0))
    {
        return Err(ImportError::Parse(format!(
            "asset.minVersion is {min:?}: phong implements glTF 2.0"
        )));
    }
    Ok(())
}

/// The `gltf` crate's validation of `root`, and the document it makes.
fn validate_root(root: gltf::json::Root) -> Result<gltf::Document, ImportError> {
    check_version(&root.asset)?;
    // The crate's validation (what `Document::from_json` runs, called here on the root
    // in place so that the root needs no copy) has panicked on malformed files (an index
    // it did not check first); known cases are rejected above, and any other becomes an
    // error here.
    let mut errors = Vec::new();
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        use gltf::json::validation::Validate;
        root.validate(&root, gltf::json::Path::new, &mut |path, error| {
            errors.push((path(), error));
        });
    }))
    .map_err(|_| {
        ImportError::Parse(
            "the glTF validator failed on this file (malformed references)".to_owned(),
        )
    })?;
    // The crate rejects accessors with neither bufferView nor sparse, which glTF defines
    // as zeros (and which the accessor reader here reads as zeros): those findings are
    // dropped, and the document is valid when nothing else remains.
    let remaining: Vec<String> = errors
        .iter()
        .filter(|(path, error)| {
            !(matches!(error, gltf::json::validation::Error::Missing)
                && is_accessor_buffer_view(&path.to_string()))
        })
        .map(|(path, error)| format!("{path}: {error}"))
        .collect();
    if !remaining.is_empty() {
        return Err(ImportError::Parse(format!(
            "invalid glTF: {}",
            remaining.join("; ")
        )));
    }
    Ok(gltf::Document::from_json_without_validation(root))
}

/// Each node's children in glTF JSON (an index that is not a whole number counts as one
/// that does not exist).
fn node_children(value: &serde_json::Value) -> Vec<Vec<usize>> {
    let Some(nodes) = value.get("nodes").and_then(serde_json::Value::as_array) else {
        return Vec::new();
    };
    nodes
        .iter()
        .map(|n| {
            n.get("children")
                .and_then(serde_json::Value::as_array)
                .map(|c| {
                    c.iter()
                        .map(|v| v.as_u64().map_or(usize::MAX, |i| i as usize))
                        .collect()
                })
                .unwrap_or_default()
        })
        .collect()
}

/// Rejects a node graph (each node's `children`) with a cycle anywhere (not only under
/// the scene's roots) or a child index that does not exist.
fn check_node_graph(children: &[Vec<usize>]) -> Result<(), ImportError> {
    // Iterative depth-first search: 0 unvisited, 1 on the current path, 2 done.
    let mut state = vec![0u8; children.len()];
    for start in 0..children.len() {
        if state[start] != 0 {
            continue;
        }
        let mut stack = vec![(start, 0usize)];
        state[start] = 1;
        while let Some(&mut (node, ref mut next)) = stack.last_mut() {
            if let Some(&child) = children[node].get(*next) {
                *next += 1;
                match state.get(child) {
                    None => {
                        return Err(ImportError::Node {
                            node,
                            reason: format!("child {child} does not exist"),
                        });
                    }
                    Some(1) => {
                        return Err(ImportError::Node {
                            node: child,
                            reason: "it is its own ancestor (the node graph has a cycle)"
                                .to_owned(),
                        });
                    }
                    Some(0) => {
                        state[child] = 1;
                        stack.push((child, 0));
                    }
                    Some(_) => {}
                }
            } else {
                state[node] = 2;
                stack.pop();
            }
        }
    }
    Ok(())
}

/// Whether a validation path is `accessors[N].bufferView`.
fn is_accessor_buffer_view(path: &str) -> bool {
    path.strip_prefix("accessors[")
        .and_then(|rest| rest.strip_suffix("].bufferView"))
        .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
}

/// Rejects primitives whose accessor indices do not exist: the `gltf` crate's validation
/// indexes its accessors with them before checking.
fn check_mesh_references(value: &serde_json::Value) -> Result<(), ImportError> {
    let accessors = value
        .get("accessors")
        .and_then(serde_json::Value::as_array)
        .map_or(0, Vec::len);
    let Some(meshes) = value.get("meshes").and_then(serde_json::Value::as_array) else {
        return Ok(());
    };
    for (m, mesh) in meshes.iter().enumerate() {
        let Some(primitives) = mesh.get("primitives").and_then(serde_json::Value::as_array) else {
            continue;
        };
        for (p, primitive) in primitives.iter().enumerate() {
            let mut refs: Vec<(String, &serde_json::Value)> = Vec::new();
            if let Some(attributes) = primitive
                .get("attributes")
                .and_then(serde_json::Value::as_object)
            {
                refs.extend(
                    attributes
                        .iter()
                        .map(|(k, v)| (format!("attributes.{k}"), v)),
                );
            }
            if let Some(indices) = primitive.get("indices") {
                refs.push(("indices".to_owned(), indices));
            }
            if let Some(targets) = primitive
                .get("targets")
                .and_then(serde_json::Value::as_array)
            {
                for (t, target) in targets.iter().enumerate() {
                    if let Some(target) = target.as_object() {
                        refs.extend(target.iter().map(|(k, v)| (format!("targets[{t}].{k}"), v)));
                    }
                }
            }
            for (field, v) in refs {
                let index = v.as_u64().or_else(|| {
                    v.as_f64()
                        .filter(|f| f.fract() == 0.0 && *f >= 0.0)
                        .map(|f| f as u64)
                });
                if index.is_none_or(|i| i >= accessors as u64) {
                    return Err(ImportError::Parse(format!(
                        "meshes[{m}].primitives[{p}].{field}: {v} is not the index of one of the {accessors} accessors"
                    )));
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#"{"asset":{"version":"2.0"},"accessors":[{"count":3,"componentType":5126,"type":"VEC3","min":[0,0,0],"max":[1,1,1]}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
        "nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]}"#;

    fn parse(json: &str) -> (Result<gltf::Document, ImportError>, Vec<String>) {
        let mut warnings = Vec::new();
        (
            parse_json(json.as_bytes(), &mut warnings).map(|p| p.document),
            warnings,
        )
    }

    /// glTF 2.x loads; another major version, or a minVersion past 2.0, is refused.
    #[test]
    fn only_gltf_2_is_read() {
        let with_asset = |asset: &str| BASE.replace(r#"{"version":"2.0"}"#, asset);
        assert!(parse(&with_asset(r#"{"version":"2.1"}"#)).0.is_ok());
        for (asset, words) in [
            (r#"{"version":"3.0"}"#, r#"asset.version is "3.0""#),
            (r#"{"version":"two"}"#, r#"asset.version is "two""#),
            (
                r#"{"version":"2.1","minVersion":"2.1"}"#,
                r#"asset.minVersion is "2.1""#,
            ),
        ] {
            let error = parse(&with_asset(asset)).0.expect_err(asset).to_string();
            assert!(error.contains(words), "{asset}: {error}");
        }
    }

    /// What glTF allows and the crate does not is repaired, with a warning where
    /// something is dropped; an accessor without a buffer view (zeros) is valid.
    #[test]
    fn repairs_let_valid_gltf_through() {
        let (doc, warnings) = parse(BASE);
        assert_eq!(doc.expect("valid").accessors().len(), 1);
        assert!(warnings.is_empty(), "{warnings:?}");
        let (doc, _) = parse(&BASE.replace(r#""scenes":[{"nodes":[0]}]"#, r#""scenes":[{}]"#));
        assert_eq!(doc.expect("a scene without nodes").scenes().len(), 1);
        let (doc, warnings) = parse(&BASE.replace(r#""POSITION":0"#, r#""NORMAL":0"#));
        assert_eq!(
            doc.expect("valid")
                .meshes()
                .next()
                .expect("mesh")
                .primitives()
                .len(),
            0
        );
        assert_eq!(
            warnings,
            ["mesh 0: 1 primitive(s) without POSITION dropped"]
        );
        let (doc, warnings) =
            parse(&BASE.replace(r#""asset""#, r#""skins":[{"joints":[0]}],"asset""#));
        assert!(doc.is_ok());
        assert_eq!(warnings, Vec::<String>::new());
        let quantized = BASE.replace(
            r#""asset""#,
            r#""extensionsUsed":["KHR_mesh_quantization"],"extensionsRequired":["KHR_mesh_quantization"],"asset""#,
        );
        assert!(parse(&quantized).0.is_ok());
    }

    /// Where the direct typed parse takes a file, it gives the root the repairing path
    /// gives: over phong's own files and every glTF of the shared corpus.
    #[test]
    fn the_direct_parse_agrees_with_the_repairing_one() {
        let mut files =
            phong_test_support::gltf_files(&phong_test_support::repo_root().join("assets"));
        if let Some(shared) = phong_test_support::shared_dir("the corpus half of the parse test") {
            files.extend(phong_test_support::gltf_files(&shared.join("gltf")));
        }
        let mut direct = 0;
        for file in &files {
            let bytes = std::fs::read(file).expect("read");
            let json = if bytes.starts_with(b"glTF") {
                match crate::source::split_glb(&bytes) {
                    Ok((json, _)) => json.to_vec(),
                    Err(_) => continue,
                }
            } else {
                bytes
            };
            let Some(root) = direct_root(&json) else {
                continue;
            };
            direct += 1;
            let repaired = repaired_root(&json, &mut Vec::new(), &mut TakenOut::default())
                .expect("a direct root also repairs");
            // As JSON values (extras are raw text, whose spacing only the Value route
            // rewrites); roots with the invalid corpus's `Checked::Invalid` values, which
            // do not serialise, by their Debug forms.
            match (serde_json::to_value(&root), serde_json::to_value(&repaired)) {
                (Ok(a), Ok(b)) => assert_eq!(a, b, "{}", file.display()),
                _ => assert_eq!(
                    format!("{root:?}"),
                    format!("{repaired:?}"),
                    "{}",
                    file.display()
                ),
            }
        }
        assert!(
            direct >= 5,
            "only {direct} of {} files took the direct parse",
            files.len()
        );
    }

    /// Files that need a repair (or whose references would make the crate panic) go the
    /// repairing way.
    #[test]
    fn files_needing_repairs_or_checks_are_not_parsed_directly() {
        assert!(direct_root(BASE.as_bytes()).is_some());
        let variants = [
            BASE.replace(r#""scenes":[{"nodes":[0]}]"#, r#""scenes":[{}]"#),
            BASE.replace(r#""POSITION":0"#, r#""NORMAL":0"#),
            BASE.replace(r#""POSITION":0"#, r#""POSITION":7"#),
            BASE.replace(
                r#""nodes":[{"mesh":0}]"#,
                r#""nodes":[{"mesh":0,"children":[0]}]"#,
            ),
            BASE.replace(
                r#""asset""#,
                r#""extensionsRequired":["KHR_mesh_quantization"],"asset""#,
            ),
            BASE.replace(r#""asset""#, r#""skins":[{"joints":[0]}],"asset""#),
        ];
        for json in variants {
            assert!(direct_root(json.as_bytes()).is_none(), "{json}");
        }
    }

    /// References the crate would index before checking, cycles and unknown required
    /// extensions are refused with one error naming the element.
    #[test]
    fn bad_references_are_refused_by_name() {
        let error = |json: String| parse(&json).0.expect_err("refused").to_string();
        assert!(
            error(BASE.replace(r#""POSITION":0"#, r#""POSITION":7"#))
                .contains("meshes[0].primitives[0].attributes.POSITION: 7 is not the index")
        );
        assert!(
            error(BASE.replace(
                r#""nodes":[{"mesh":0}]"#,
                r#""nodes":[{"mesh":0,"children":[0]}]"#
            ))
            .contains("cycle")
        );
        assert!(
            error(BASE.replace(
                r#""nodes":[{"mesh":0}]"#,
                r#""nodes":[{"mesh":0,"children":[3]}]"#
            ))
            .contains("child 3 does not exist")
        );
        assert!(
            error(BASE.replace(
                r#""asset""#,
                r#""extensionsRequired":["EXT_unknown"],"asset""#
            ))
            .contains("EXT_unknown")
        );
        assert!(error("{".to_owned()).contains("not a valid glTF file"));
    }
}
