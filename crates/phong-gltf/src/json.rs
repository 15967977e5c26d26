//! glTF JSON to the `gltf` crate's typed root, through simd-json's serde deserializer
//! where it reads the JSON as serde_json does, and serde_json elsewhere. simd-json takes
//! about a third less time (2CylinderEngine's 43 KB of JSON: some 210 against 310 us on
//! the 2-vCPU benchmark machines), and the parse is the longest step of an import that
//! the helper thread cannot share (docs/PERFORMANCE.md).
//!
//! The two parsers read the same JSON to the same root (every float correctly rounded
//! by both; tested on every glTF under `../shared/gltf` and `assets/`), except that
//! simd-json reads the integer `-0` as 0 where serde_json refuses it as a float. JSON
//! with the text `"extras"` is not given to simd-json: extras are kept as serde_json
//! `RawValue`s, which only serde_json makes. simd-json is held to serde_json's nesting
//! limit of 127 levels, so that both refuse deeper JSON, and its recursion over the
//! parsed tape stays as shallow as serde_json's.

/// The deepest nesting serde_json reads (its recursion limit of 128 counts down one a
/// level and stops at 0), to which simd-json is held (tested at both sides).
const MAX_NESTING: usize = 127;

/// The typed root of `json`, or `None` where it is not one (the caller then parses it
/// again the slow way, to repair it or word the error).
pub(crate) fn typed_root(json: &[u8]) -> Option<gltf::json::Root> {
    if memchr::memmem::find(json, b"\"extras\"").is_none() {
        // simd-json parses in place: on a copy, since the JSON may be shared.
        let mut copy = json.to_vec();
        let mut buffers = simd_json::Buffers::with_max_depth(copy.len(), MAX_NESTING);
        return simd_json::serde::from_slice_with_buffers(&mut copy, &mut buffers).ok();
    }
    serde_json::from_slice(json).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A document with extras goes to serde_json, and its extras survive; JSON nested
    /// up to 127 levels is read, and deeper JSON refused, by both parsers alike.
    #[test]
    fn extras_go_to_serde_json_and_both_parsers_nest_alike() {
        let with_extras = br#"{"asset":{"version":"2.0"},"nodes":[{"extras":{"a":[1,2]}}]}"#;
        let root = typed_root(with_extras).expect("a root");
        let extras = root.nodes[0].extras.as_ref().expect("extras kept");
        assert_eq!(extras.get(), r#"{"a":[1,2]}"#);
        // The root and "extensions" objects are two of the levels.
        let nested = |levels: usize| {
            let mut json = br#"{"asset":{"version":"2.0"},"extensions":{"X":"#.to_vec();
            json.extend(std::iter::repeat_n(b'[', levels - 2));
            json.extend(std::iter::repeat_n(b']', levels - 2));
            json.extend_from_slice(b"}}");
            json
        };
        for levels in [
            3,
            MAX_NESTING - 1,
            MAX_NESTING,
            MAX_NESTING + 1,
            5000,
            100_000,
        ] {
            let json = nested(levels);
            let serde = serde_json::from_slice::<gltf::json::Root>(&json).is_ok();
            assert_eq!(serde, levels <= MAX_NESTING, "{levels} levels");
            assert_eq!(typed_root(&json).is_some(), serde, "{levels} levels");
        }
    }

    /// The one reading the parsers differ on: an index written `-0`.
    #[test]
    fn an_index_written_minus_zero_is_zero() {
        let json = br#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[]}],"scene":-0}"#;
        assert!(serde_json::from_slice::<gltf::json::Root>(json).is_err());
        let root = typed_root(json).expect("read by simd-json");
        assert_eq!(root.scene.map(|s| s.value()), Some(0));
    }

    /// Every glTF JSON of `../shared/gltf` (real models and the validator's broken ones)
    /// and of `assets/` that simd-json is given reads to the same root as with
    /// serde_json, or fails with both.
    #[test]
    fn simd_json_reads_every_corpus_file_as_serde_json_does() {
        let mut files = crate::support::gltf_files(&crate::support::repo_root().join("assets"));
        if let Some(shared) = crate::support::shared_dir("the corpus half of the parser test") {
            files.extend(crate::support::gltf_files(&shared.join("gltf")));
        }
        let (mut compared, mut given, mut read) = (0, 0, 0);
        for file in &files {
            let bytes = std::fs::read(file).expect("readable");
            let json = match crate::split_container(&bytes) {
                Ok((json, _)) => json,
                Err(_) => continue,
            };
            compared += 1;
            if memchr::memmem::find(json, b"\"extras\"").is_some() {
                continue;
            }
            given += 1;
            let mut copy = json.to_vec();
            let mut buffers = simd_json::Buffers::with_max_depth(copy.len(), MAX_NESTING);
            let simd = simd_json::serde::from_slice_with_buffers::<gltf::json::Root>(
                &mut copy,
                &mut buffers,
            );
            let serde = serde_json::from_slice::<gltf::json::Root>(json);
            match (simd, serde) {
                // Debug text: every field, floats in their shortest exact form (and
                // values the crate's validation will refuse, which do not serialise).
                (Ok(a), Ok(b)) => {
                    assert_eq!(format!("{a:?}"), format!("{b:?}"), "{}", file.display());
                    read += 1;
                }
                (Err(_), Err(_)) => {}
                (a, b) => panic!(
                    "{}: simd-json {:?}, serde_json {:?}",
                    file.display(),
                    a.err().map(|e| e.to_string()),
                    b.err().map(|e| e.to_string())
                ),
            }
        }
        eprintln!(
            "{compared} glTF JSON documents, {given} given to both parsers, {read} read to a root by both"
        );
        assert!(read > 0);
    }
}
