//! Texture decoding (PNG, JPEG) with the importer's bounds.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| phong_fuzz::texture(data));
