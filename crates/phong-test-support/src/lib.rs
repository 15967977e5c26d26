//! # phong-test-support
//!
//! What phong's tests share, and nothing else depends on (a dev-dependency only):
//!
//! - [`shared_dir`]: the one place the tests find the read-only corpus folder
//!   (`../shared` beside the repository, or the folder `PHONG_SHARED_DIR` names).
//! - [`skip_or_fail`]: the rule for anything a test needs that a machine may lack
//!   (the corpus, a GPU adapter, OSMesa): skip with a message on a newcomer's machine,
//!   fail under CI (`CI` set).
//! - [`temp_dir`], [`gltf_files`], [`run`] and [`assert_success`]: small helpers.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The environment variable that names the shared corpus folder instead of
/// `../shared` (CI points it at an empty folder to prove that a newcomer's clone
/// passes).
pub const SHARED_DIR_VAR: &str = "PHONG_SHARED_DIR";

/// The repository root.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Whether the tests run under CI, where nothing they need may be missing.
pub fn in_ci() -> bool {
    std::env::var_os("CI").is_some()
}

/// `Some(value)`, or where `needed` gave an error: `None` after a `skipping: ...`
/// message naming `what` (a newcomer's machine), or a panic under CI.
pub fn skip_or_fail<T, E: std::fmt::Display>(needed: Result<T, E>, what: &str) -> Option<T> {
    match needed {
        Ok(value) => Some(value),
        Err(e) if in_ci() => panic!("CI is set and {what} cannot run: {e}"),
        Err(e) => {
            eprintln!("skipping: {e} ({what} needs it)");
            None
        }
    }
}

/// The folder the shared corpus is looked for in: `PHONG_SHARED_DIR`, else `../shared`
/// beside the repository.
pub fn shared_dir_path() -> PathBuf {
    std::env::var_os(SHARED_DIR_VAR)
        .map(PathBuf::from)
        .unwrap_or_else(|| repo_root().join("../shared"))
}

/// The shared corpus folder when it is there (a folder with something in it), for
/// `what`; else [`skip_or_fail`]'s `None` (skipped with a message) or panic (under CI).
pub fn shared_dir(what: &str) -> Option<PathBuf> {
    let dir = shared_dir_path();
    let present = std::fs::read_dir(&dir).is_ok_and(|mut entries| entries.next().is_some());
    let found = if present {
        Ok(dir)
    } else {
        Err(format!(
            "the shared corpus folder {} is absent or empty",
            dir.display()
        ))
    };
    skip_or_fail(found, what)
}

/// The animated corpus (`gltf/animated/` of the shared folder) for `what`: each file's
/// path and its entry of the corpus's `facts.json`; `None` as [`shared_dir`] gives it.
pub fn animated_facts(what: &str) -> Option<Vec<(PathBuf, serde_json::Value)>> {
    let dir = shared_dir(what)?.join("gltf/animated");
    let path = dir.join("facts.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let facts: serde_json::Value =
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let list = facts.as_array().expect("facts.json is a list");
    Some(
        list.iter()
            .map(|fact| {
                let file = fact["path"].as_str().expect("each fact has a path");
                (dir.join(file), fact.clone())
            })
            .collect(),
    )
}

/// Every `.gltf` and `.glb` file under `dir`, in sorted order, subfolders included.
pub fn gltf_files(dir: &Path) -> Vec<PathBuf> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .flatten()
        .map(|e| e.path())
        .collect();
    entries.sort();
    let mut files = Vec::new();
    for path in entries {
        if path.is_dir() {
            files.extend(gltf_files(&path));
        } else if matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("gltf" | "glb")
        ) {
            files.push(path);
        }
    }
    files
}

/// A fresh, empty temporary folder for one test (named after it and the process).
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("phong-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Runs the program `exe` (a test's `env!("CARGO_BIN_EXE_phong")`) with `args`.
pub fn run(exe: &str, args: &[&str]) -> Output {
    Command::new(exe)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("run {exe}: {e}"))
}

/// Fails with the command's standard error unless it succeeded.
pub fn assert_success(out: &Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A missing need is a `None` off CI; the value passes through when it is there.
    #[test]
    fn a_need_that_is_met_passes_through() {
        assert_eq!(skip_or_fail(Ok::<_, String>(3), "a test"), Some(3));
        if !in_ci() {
            assert_eq!(skip_or_fail(Err::<u8, _>("gone"), "a test"), None);
        }
    }
}
