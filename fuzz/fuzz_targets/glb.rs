//! GLB containers: inputs starting with the GLB magic go in as they are; anything else is
//! framed as a well-formed GLB (a JSON chunk and a BIN chunk split by the first two
//! bytes), so the fuzzer spends its time past the container checks too.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| phong_fuzz::glb(data));
