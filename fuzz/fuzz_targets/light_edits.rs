//! The light-edit JSON (`--lights`, the viewer), applied to a scene's default lights.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| phong_fuzz::light_edits(data));
