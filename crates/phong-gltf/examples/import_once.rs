//! One import in a fresh process, for timing imports the way the command line runs them
//! (`phong inspect`, `convert` and `snapshot` import once and exit), where every page the
//! import touches is new to the process.
//!
//! In-process loops (the criterion benchmark) measure a warm allocator instead, and there
//! `gltf::import` changes regime with what ran before it: glibc's adaptive mmap threshold
//! decides whether its buffers come back as fresh pages each time. This example puts both
//! importers in the same, cold, state. Run with hyperfine, the `none` row being the process
//! itself (start, argument parsing, exit):
//!
//! ```sh
//! cargo build --release -p phong-gltf --example import_once
//! hyperfine -N -w 5 -r 100 "target/release/examples/import_once none FILE" \
//!   "target/release/examples/import_once gltf FILE" "target/release/examples/import_once phong FILE"
//! ```

use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let [_, which, file] = args.as_slice() else {
        eprintln!("usage: import_once none|gltf|phong FILE");
        return ExitCode::from(2);
    };
    let path = Path::new(file);
    let result = match which.as_str() {
        "none" => Ok(()),
        "gltf" => gltf::import(path)
            .map(|imported| drop(std::hint::black_box(imported)))
            .map_err(|e| e.to_string()),
        "phong" => phong_gltf::import_file(path, &phong_gltf::ImportOptions::default())
            .map(|imported| drop(std::hint::black_box(imported)))
            .map_err(|e| e.to_string()),
        other => Err(format!("unknown importer {other:?}: none, gltf or phong")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
