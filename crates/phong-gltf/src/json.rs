//! glTF JSON to the `gltf` crate's typed root, through simd-json's serde deserializer
//! where it reads the JSON as serde_json does, and serde_json elsewhere. simd-json takes
//! about a third less time (2CylinderEngine's 43 KB of JSON: some 210 against 310 us on
//! the 2-vCPU benchmark machines), and the parse is the longest step of an import that
//! the helper thread cannot share (docs/PERFORMANCE.md).
//!
//! The two parsers read the same JSON to the same root (every float correctly rounded
//! by both; tested on every glTF under `../shared/gltf` and `assets/`), except that
//! simd-json reads the integer `-0` as 0 where serde_json refuses it as a float. JSON
//! simd-json is not given: any with the text `"extras"` (extras are kept as serde_json
//! `RawValue`s, which only serde_json makes) and any nested deeper than serde_json's 128
//! levels (which serde_json refuses, and simd-json's recursion would take further).

/// serde_json's nesting limit, which simd-json is held to.
const MAX_NESTING: usize = 128;

/// The typed root of `json`, or `None` where it is not one (the caller then parses it
/// again the slow way, to repair it or word the error).
pub(crate) fn typed_root(json: &[u8]) -> Option<gltf::json::Root> {
    if simd_reads_alike(json) {
        // simd-json parses in place: on a copy, since the JSON may be shared.
        let mut copy = json.to_vec();
        if let Ok(root) = simd_json::serde::from_slice(&mut copy) {
            return Some(root);
        }
    }
    serde_json::from_slice(json).ok()
}

/// Whether simd-json reads `json` as serde_json would (see the module's documentation).
fn simd_reads_alike(json: &[u8]) -> bool {
    memchr::memmem::find(json, b"\"extras\"").is_none() && nests_at_most(json, MAX_NESTING)
}

/// Whether the brackets of `json` (`[`, `{` against `]`, `}`, those inside strings
/// counted too, which only overstates the nesting) never nest deeper than `limit`.
/// Counted 64 bytes at a time: a block whose opening brackets cannot take the depth past
/// the limit is only counted, not followed byte by byte.
fn nests_at_most(json: &[u8], limit: usize) -> bool {
    fn is_open(b: &u8) -> bool {
        *b == b'[' || *b == b'{'
    }
    fn is_close(b: &u8) -> bool {
        *b == b']' || *b == b'}'
    }
    // Counted in bytes (at most 64 a block), which the compiler vectorises 16 or 32 at
    // a time.
    let count = |block: &[u8], is: fn(&u8) -> bool| -> usize {
        usize::from(block.iter().map(|b| u8::from(is(b))).sum::<u8>())
    };
    let mut depth = 0usize;
    for block in json.chunks(64) {
        let opens = count(block, is_open);
        if depth + opens <= limit {
            depth = (depth + opens).saturating_sub(count(block, is_close));
            continue;
        }
        for b in block {
            if is_open(b) {
                depth += 1;
                if depth > limit {
                    return false;
                }
            } else if is_close(b) {
                depth = depth.saturating_sub(1);
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The deepest nesting of `json`, byte by byte.
    fn deepest(json: &[u8]) -> usize {
        let (mut depth, mut deepest) = (0usize, 0usize);
        for b in json {
            match b {
                b'[' | b'{' => {
                    depth += 1;
                    deepest = deepest.max(depth);
                }
                b']' | b'}' => depth = depth.saturating_sub(1),
                _ => {}
            }
        }
        deepest
    }

    /// The block count agrees with the byte-by-byte count about every limit, on nesting
    /// that crosses block boundaries, closes more than it opens, and fills whole blocks.
    #[test]
    fn nesting_is_counted_exactly_across_blocks() {
        let mut cases: Vec<Vec<u8>> = vec![Vec::new(), b"{}".to_vec(), b"]]]][[".to_vec()];
        for depth in [1, 63, 64, 65, 127, 128, 129, 200] {
            let mut deep = b"{\"a\":".to_vec();
            deep.extend(std::iter::repeat_n(b'[', depth));
            deep.extend(std::iter::repeat_n(b']', depth));
            deep.push(b'}');
            cases.push(deep);
            // Rising and falling in turn, with padding that shifts the block boundaries.
            let mut wave = vec![b' '; depth % 7];
            for _ in 0..3 {
                wave.extend(std::iter::repeat_n(b'{', depth));
                wave.extend(std::iter::repeat_n(b'}', depth / 2 + 1));
            }
            cases.push(wave);
        }
        for case in &cases {
            let deepest = deepest(case);
            for limit in [0, 1, 64, 127, 128, 129, 300] {
                assert_eq!(
                    nests_at_most(case, limit),
                    deepest <= limit,
                    "limit {limit}, deepest {deepest}, {} bytes",
                    case.len()
                );
            }
        }
    }

    /// A document with extras goes to serde_json, and its extras survive; one nested
    /// deeper than 128 levels is refused, as serde_json refuses it.
    #[test]
    fn extras_and_deep_nesting_go_to_serde_json() {
        let with_extras = br#"{"asset":{"version":"2.0"},"nodes":[{"extras":{"a":[1,2]}}]}"#;
        assert!(!simd_reads_alike(with_extras));
        let root = typed_root(with_extras).expect("a root");
        let extras = root.nodes[0].extras.as_ref().expect("extras kept");
        assert_eq!(extras.get(), r#"{"a":[1,2]}"#);
        let nested = |depth: usize| {
            let mut json = br#"{"asset":{"version":"2.0"},"extensions":{"X":"#.to_vec();
            json.extend(std::iter::repeat_n(b'[', depth));
            json.extend(std::iter::repeat_n(b']', depth));
            json.extend_from_slice(b"}}");
            json
        };
        // The root and "extensions" objects are two of the levels.
        assert!(simd_reads_alike(&nested(MAX_NESTING - 2)));
        assert!(typed_root(&nested(MAX_NESTING - 2)).is_some());
        assert!(!simd_reads_alike(&nested(MAX_NESTING - 1)));
        assert!(typed_root(&nested(MAX_NESTING - 1)).is_none());
        assert!(typed_root(&nested(100_000)).is_none());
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
        let manifest = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let shared = manifest.join("../../../shared/gltf");
        if !shared.is_dir() {
            assert!(
                std::env::var_os("CI").is_none(),
                "../shared/gltf is missing and CI is set"
            );
            eprintln!("skipping the corpus files: ../shared/gltf is absent");
        }
        let mut files = Vec::new();
        for dir in [shared, manifest.join("../../assets")] {
            collect_gltf(&dir, &mut files);
        }
        let (mut compared, mut given, mut read) = (0, 0, 0);
        for file in &files {
            let bytes = std::fs::read(file).expect("readable");
            let json = match crate::split_container(&bytes) {
                Ok((json, _)) => json,
                Err(_) => continue,
            };
            compared += 1;
            if !simd_reads_alike(json) {
                continue;
            }
            given += 1;
            let mut copy = json.to_vec();
            let simd = simd_json::serde::from_slice::<gltf::json::Root>(&mut copy);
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

    /// Every `.gltf` and `.glb` under `dir`.
    fn collect_gltf(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                collect_gltf(&path, out);
            } else if path
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
            {
                out.push(path);
            }
        }
    }
}
