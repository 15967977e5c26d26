//! Where the viewer keeps its own files (autosaved edits, settings) and how it reads and
//! writes them: JSON, written atomically (temporary file and rename), read with a size
//! bound. Never beside the user's files.

use std::io::Read;
use std::path::{Path, PathBuf};

/// The largest file of its own the viewer reads back (an autosave of a scene with
/// thousands of materials stays far below it).
pub const MAX_STORED_BYTES: u64 = 64 << 20;

/// phong's state folder: `$XDG_STATE_HOME/phong` (else `~/.local/state/phong`) on Linux,
/// the local data folder elsewhere; `None` when the platform names none.
#[must_use]
pub fn state_folder() -> Option<PathBuf> {
    dirs::state_dir()
        .or_else(dirs::data_local_dir)
        .map(|d| d.join("phong"))
}

/// phong's config folder: `$XDG_CONFIG_HOME/phong` (else `~/.config/phong`) on Linux,
/// the platform's config folder elsewhere.
#[must_use]
pub fn config_folder() -> Option<PathBuf> {
    dirs::config_dir().map(|d| d.join("phong"))
}

/// Writes `value` as pretty JSON to `file` atomically, creating its folder. The folder
/// holds no input of the user's: replacing the previous version is the point.
pub fn write_json<T: serde::Serialize>(file: &Path, value: &T) -> Result<(), String> {
    if let Some(dir) = file.parent() {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let json = serde_json::to_string_pretty(value)
        .map_err(|e| format!("cannot write {} as JSON: {e}", file.display()))?;
    let out = phong_convert::OutputFile::bytes(file.to_path_buf(), json.into_bytes());
    phong_convert::write_all(&[out], &[], true).map_err(|e| e.to_string())
}

/// Reads the JSON `file` wrote by [`write_json`]; a file over [`MAX_STORED_BYTES`] is
/// refused unread.
pub fn read_json<T: serde::de::DeserializeOwned>(file: &Path) -> Result<T, String> {
    let opened =
        std::fs::File::open(file).map_err(|e| format!("cannot read {}: {e}", file.display()))?;
    let mut text = String::new();
    opened
        .take(MAX_STORED_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(|e| format!("cannot read {}: {e}", file.display()))?;
    if text.len() as u64 > MAX_STORED_BYTES {
        return Err(format!(
            "{} is over {} MiB: not read",
            file.display(),
            MAX_STORED_BYTES >> 20
        ));
    }
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", file.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_round_trips_and_oversized_or_broken_files_are_refused() {
        let dir = std::env::temp_dir().join(format!("phong-store-{}", std::process::id()));
        let file = dir.join("nested/value.json");
        write_json(&file, &vec![1, 2, 3]).expect("written");
        assert_eq!(read_json::<Vec<i32>>(&file).expect("read"), vec![1, 2, 3]);
        std::fs::write(&file, "[1, 2,").expect("write");
        assert!(read_json::<Vec<i32>>(&file).is_err());
        let big = std::fs::File::create(&file).expect("create");
        big.set_len(MAX_STORED_BYTES + 10).expect("sparse file");
        let error = read_json::<Vec<i32>>(&file).expect_err("refused");
        assert!(error.contains("not read"), "{error}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
