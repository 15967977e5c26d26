//! The `phong eval` document, clamped and unclamped.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| phong_fuzz::eval_json(data));
