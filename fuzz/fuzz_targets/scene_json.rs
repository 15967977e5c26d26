//! The phong scene JSON, and what the renderer does with a scene before touching the GPU
//! (the summary and the frame plan: lights, culling, draws, shadows).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| phong_fuzz::scene_json(data));
