//! # phong-convert
//!
//! Writes a [`Scene`] by the output's extension:
//! - `.obj` with a `.mtl` beside it (Ka, Kd, Ks, Ns, Ke, d, illum, map_Kd, map_Ke; the
//!   textures written beside as PNG), geometry in world space;
//! - `.json`: the phong scene description ([`Scene::to_json`]), GL parameters included;
//! - `.gltf` (one file, buffer and images as data URIs) or `.glb`: the scene as glTF 2.0
//!   with its lights as KHR_lights_punctual and every GL material and light under
//!   `extras.phong.gl`, which phong's importer restores, so edited GL values survive a
//!   round trip.
//!
//! Files are never overwritten unless asked, the files the scene was read from never: each is written to a
//! temporary file in its folder and renamed into place (`tempfile`'s persist), all
//! targets are checked before the first is written.

mod gltf_out;
mod obj;
pub use obj::MAX_OBJ_BYTES;

use std::io::Write;
use std::path::{Path, PathBuf};

use phong_scene::Scene;

/// Why a conversion failed.
#[derive(Debug, thiserror::Error)]
pub enum ConvertError {
    /// The output's extension names no format phong writes.
    #[error("{0}: unknown output format (use .obj, .json, .gltf or .glb)")]
    UnknownFormat(PathBuf),
    /// The output is a file the scene reads.
    #[error(
        "{0} is read by the scene (its own file, a buffer or a texture): phong never writes over its input"
    )]
    SameAsInput(PathBuf),
    /// An output exists and `force` is off.
    #[error("{0} exists: pass --force to replace it")]
    Exists(PathBuf),
    /// Writing failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// An output would be larger than phong writes.
    #[error("{what} would be larger than {limit} bytes")]
    TooLarge {
        /// What, and why it is large.
        what: String,
        /// The limit in bytes.
        limit: u64,
    },
    /// A texture could not be encoded as PNG.
    #[error("cannot encode image {index} as PNG: {reason}")]
    Image {
        /// Image index.
        index: usize,
        /// The cause.
        reason: String,
    },
}

/// Output formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ and MTL.
    Obj,
    /// phong scene JSON.
    Json,
    /// glTF JSON with embedded data.
    Gltf,
    /// Binary glTF.
    Glb,
}

impl Format {
    /// The format an output path asks for.
    pub fn of(path: &Path) -> Result<Self, ConvertError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("obj") => Ok(Format::Obj),
            Some("json") => Ok(Format::Json),
            Some("gltf") => Ok(Format::Gltf),
            Some("glb") => Ok(Format::Glb),
            _ => Err(ConvertError::UnknownFormat(path.to_path_buf())),
        }
    }
}

/// One file to write.
pub struct OutputFile<'a> {
    /// Where.
    pub path: PathBuf,
    /// What.
    pub contents: Contents<'a>,
}

/// Writes a streamed file's contents.
pub type WriteContents<'a> = Box<dyn Fn(&mut dyn Write) -> Result<(), ConvertError> + 'a>;

/// What an [`OutputFile`] holds.
pub enum Contents<'a> {
    /// Made in memory.
    Bytes(Vec<u8>),
    /// Made while it is written, never whole in memory (an OBJ repeats each instance's
    /// geometry: a small glTF can make gigabytes of it).
    Streamed(WriteContents<'a>),
}

impl OutputFile<'_> {
    /// A file of `bytes`.
    #[must_use]
    pub fn bytes(path: PathBuf, bytes: Vec<u8>) -> Self {
        Self {
            path,
            contents: Contents::Bytes(bytes),
        }
    }

    /// Writes the contents to `out` (buffered where they are streamed).
    pub fn write_to(&self, out: &mut dyn Write) -> Result<(), ConvertError> {
        let io = |source| ConvertError::Io {
            path: self.path.clone(),
            source,
        };
        match &self.contents {
            Contents::Bytes(bytes) => out.write_all(bytes).map_err(io),
            Contents::Streamed(write) => {
                let mut buffered = std::io::BufWriter::with_capacity(1 << 20, out);
                write(&mut buffered)?;
                buffered.flush().map_err(io)
            }
        }
    }

    /// The contents in memory (for tests and the fuzz targets).
    pub fn to_bytes(&self) -> Result<Vec<u8>, ConvertError> {
        let mut bytes = Vec::new();
        self.write_to(&mut bytes)?;
        Ok(bytes)
    }
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Refuses `output` when it is one of `reads` (by canonical path, so links and `./`
/// spellings count): the check [`write_all`] makes, for callers that want it before
/// the work that makes the bytes.
pub fn refuse_read_file(output: &Path, reads: &[PathBuf]) -> Result<(), ConvertError> {
    if reads.iter().any(|read| same_file(output, read)) {
        return Err(ConvertError::SameAsInput(output.to_path_buf()));
    }
    Ok(())
}

/// The temporary files being written now, which [`remove_partial_outputs`] removes when
/// a signal ends the process before they are renamed into place.
static PARTIAL: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn partial() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    PARTIAL
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Removes every temporary file [`write_all`] has not yet renamed into place: what a
/// signal handler calls before the process exits (the binary installs one for SIGINT,
/// SIGTERM and SIGHUP), so that an interrupted write leaves nothing behind.
pub fn remove_partial_outputs() {
    remove_registered(&mut partial());
}

/// Removes the temporary files of writes in progress, then exits with `code`, holding
/// the registry's lock until the process ends: a write on another thread can neither
/// create a temporary file after the removal nor leave one it made unregistered
/// ([`temporary_beside`] creates and registers under the same lock).
pub fn exit_removing_partial_outputs(code: i32) -> ! {
    let mut registry = partial();
    remove_registered(&mut registry);
    std::process::exit(code)
}

fn remove_registered(registry: &mut Vec<PathBuf>) {
    for path in registry.drain(..) {
        let _ = std::fs::remove_file(path);
    }
}

/// A temporary file beside `path`, registered with [`PARTIAL`] while it lives.
fn temporary_beside(path: &Path) -> std::io::Result<tempfile::NamedTempFile> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    // Ordinary file permissions (0666 less the umask), not a temporary file's 0600.
    let mut builder = tempfile::Builder::new();
    builder.prefix(".phong-").suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut registry = partial();
    let tmp = builder.tempfile_in(dir)?;
    registry.push(tmp.path().to_path_buf());
    Ok(tmp)
}

/// Writes `files` all or nothing, after checking that none is one of `reads` (the files
/// the scene was read from: its own, its buffers and textures) and, unless `force`,
/// none exists. Each is first written in full to a temporary file beside it; only when
/// every one is written are they renamed into place, so a full disk or a refused write
/// leaves none of them (a rename that fails midway removes the outputs this call
/// created; a replaced file cannot be brought back).
pub fn write_all(
    files: &[OutputFile<'_>],
    reads: &[PathBuf],
    force: bool,
) -> Result<(), ConvertError> {
    for f in files {
        refuse_read_file(&f.path, reads)?;
        if !force && f.path.exists() {
            return Err(ConvertError::Exists(f.path.clone()));
        }
    }
    let result = write_then_rename(files, force);
    // Written or failed, nothing of this call is partial any more (dropped temporary
    // files remove themselves).
    partial().retain(|p| p.exists());
    result
}

fn write_then_rename(files: &[OutputFile<'_>], force: bool) -> Result<(), ConvertError> {
    let mut written = Vec::with_capacity(files.len());
    for f in files {
        let io = |source| ConvertError::Io {
            path: f.path.clone(),
            source,
        };
        let mut tmp = temporary_beside(&f.path).map_err(io)?;
        f.write_to(tmp.as_file_mut())?;
        tmp.as_file().sync_all().map_err(io)?;
        written.push(tmp);
    }
    let mut created: Vec<&Path> = Vec::new();
    for (f, tmp) in files.iter().zip(written) {
        let existed = f.path.exists();
        let renamed = if force {
            tmp.persist(&f.path)
        } else {
            tmp.persist_noclobber(&f.path)
        };
        if let Err(e) = renamed {
            for path in created {
                let _ = std::fs::remove_file(path);
            }
            return Err(ConvertError::Io {
                path: f.path.clone(),
                source: e.error,
            });
        }
        if !existed {
            created.push(&f.path);
        }
    }
    Ok(())
}

/// PNG bytes of an image.
pub(crate) fn png(scene: &Scene, index: usize) -> Result<Vec<u8>, ConvertError> {
    let image = &scene.images[index];
    let buffer = image::RgbaImage::from_raw(image.width, image.height, image.rgba8.clone())
        .ok_or_else(|| ConvertError::Image {
            index,
            reason: "texel data does not match its size".to_owned(),
        })?;
    let mut bytes = Vec::new();
    buffer
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|e| ConvertError::Image {
            index,
            reason: e.to_string(),
        })?;
    Ok(bytes)
}

/// What `scene` holds, or its own file held, that `format` cannot carry: one line each,
/// for the user (the CLI prints them once) and for the output (an `.mtl` comment, glTF
/// `extras.phong.not_carried`). phong's JSON carries everything phong holds; glTF all
/// but the animations, skins and morph targets (the rest pose, deformed, for now).
#[must_use]
pub fn not_carried(scene: &Scene, format: Format) -> Vec<String> {
    let mut lines = scene.not_imported.clone();
    if format == Format::Obj {
        lines.extend(obj::not_carried(scene));
    }
    let keeps =
        format == Format::Json || (format != Format::Obj && gltf_out::keeps_animations(scene));
    if !keeps && !scene.animations.is_empty() {
        lines.push(format!(
            "{} animation(s): the rest pose is written",
            scene.animations.len()
        ));
    }
    if !keeps && scene.deforms() {
        lines.push("skins and morph targets: baked into the rest pose's vertices".to_owned());
    }
    lines
}

/// Writes `scene` (read from the files `reads`, which are never written over) to
/// `output`; returns the files written.
pub fn convert(
    scene: &Scene,
    reads: &[PathBuf],
    output: &Path,
    force: bool,
) -> Result<Vec<PathBuf>, ConvertError> {
    let files = output_files(scene, output)?;
    write_all(&files, reads, force)?;
    Ok(files.into_iter().map(|f| f.path).collect())
}

/// The files that writing `scene` to `output` makes (an OBJ's `.mtl` and textures
/// beside it; the `.obj` itself is made as it is written): what [`convert`] writes. glTF keeps the animations with the
/// hierarchy, skins and morph targets they move, as phong's JSON does; OBJ (and glTF of
/// a scene without animations) gets the rest pose with skins and morph targets baked in.
pub fn output_files<'a>(
    scene: &'a Scene,
    output: &Path,
) -> Result<Vec<OutputFile<'a>>, ConvertError> {
    let format = Format::of(output)?;
    let keeps =
        format == Format::Json || (format != Format::Obj && gltf_out::keeps_animations(scene));
    let scene: std::borrow::Cow<'a, Scene> = match scene.rest_pose() {
        Some(rest) if !keeps && scene.deforms() => {
            std::borrow::Cow::Owned(scene.with_deformation_baked(&rest))
        }
        _ => std::borrow::Cow::Borrowed(scene),
    };
    Ok(match format {
        Format::Json => vec![OutputFile::bytes(
            output.to_path_buf(),
            scene
                .to_json()
                .map_err(|e| ConvertError::Io {
                    path: output.to_path_buf(),
                    source: e.into(),
                })?
                .into_bytes(),
        )],
        Format::Obj => obj::files(scene, output)?,
        Format::Gltf => vec![OutputFile::bytes(
            output.to_path_buf(),
            gltf_out::gltf(&scene)?,
        )],
        Format::Glb => vec![OutputFile::bytes(
            output.to_path_buf(),
            gltf_out::glb(&scene)?,
        )],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A write that fails on its second file leaves neither file, nor any temporary one;
    /// a write that succeeds leaves both and nothing registered as partial; an
    /// interrupted one's temporary file is removed by `remove_partial_outputs`.
    #[test]
    fn multi_file_writes_are_all_or_nothing() {
        let dir = phong_test_support::temp_dir("convert-all-or-nothing");
        let first = dir.join("scene.obj");
        let files = [
            OutputFile::bytes(first.clone(), b"o scene\n".to_vec()),
            OutputFile::bytes(dir.join("missing-folder/scene.mtl"), b"newmtl m\n".to_vec()),
        ];
        let error = write_all(&files, &[], false).expect_err("the second file cannot be written");
        assert!(error.to_string().contains("scene.mtl"), "{error}");
        let left: Vec<_> = std::fs::read_dir(&dir).expect("dir").flatten().collect();
        assert!(left.is_empty(), "left behind: {left:?}");
        assert!(partial().iter().all(|p| !p.starts_with(&dir)));

        let both = [
            OutputFile::bytes(first.clone(), b"o scene\n".to_vec()),
            OutputFile::bytes(dir.join("scene.mtl"), b"newmtl m\n".to_vec()),
        ];
        write_all(&both, &[], false).expect("writes");
        assert_eq!(std::fs::read(&first).expect("read"), b"o scene\n");
        assert!(partial().iter().all(|p| !p.starts_with(&dir)));

        // What a signal handler calls removes the temporary files of writes in progress
        // (in this test, not another: the registry is the process's).
        let tmp = temporary_beside(&dir.join("frame.png")).expect("temporary file");
        let path = tmp.path().to_path_buf();
        // As if the process were interrupted here: the file is not dropped.
        std::mem::forget(tmp);
        assert!(path.exists());
        remove_partial_outputs();
        assert!(!path.exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
