//! glTF JSON (or any bytes) through the whole importer, with no folder to read from.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| phong_fuzz::gltf_json(data));
