//! Helpers shared by the top-level tests.

use std::path::{Path, PathBuf};

/// The repository root.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `../shared` beside the repository, or `None` (the caller skips, with a message) on a
/// newcomer's clone; under CI its absence is a failure.
pub fn shared_dir(what: &str) -> Option<PathBuf> {
    let dir = repo_root().join("../shared");
    if dir.is_dir() {
        Some(dir)
    } else if std::env::var_os("CI").is_some() {
        panic!("../shared is missing and CI is set: {what} cannot run");
    } else {
        eprintln!("skipping: ../shared is absent ({what} needs it)");
        None
    }
}
