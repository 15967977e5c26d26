//! `phong snapshot --out-dir DIR`: many inputs in one process, on one device, with the
//! renderer's pipelines and shader modules kept from file to file. The next file loads
//! on a thread of its own while the current one renders, and PNGs are encoded on
//! another ([`PngWriter`]); a file that fails is reported and the others go on.

use std::collections::HashMap;
use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::sync_channel;
use std::time::{Duration, Instant};

use anyhow::Context;
use phong_render::Offscreen;
use phong_scene::Scene;

use crate::png_writer::PngWriter;
use crate::snapshot::{PendingDevice, SnapshotArgs, prepare, render_frames};

/// The scene files a folder is searched for, by extension (phong scene JSON is taken
/// only as a named file: a folder's .json files are rarely scenes).
const FOLDER_EXTENSIONS: [&str; 2] = ["gltf", "glb"];

/// The extensions of files that name their PNG alike (`x.gltf` and `x.glb` side by side
/// are named `x.gltf.png` and `x.glb.png`).
const SCENE_EXTENSIONS: [&str; 3] = ["gltf", "glb", "json"];

/// One input of a batch and the PNG it writes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Job {
    /// The scene file.
    pub input: PathBuf,
    /// Its PNG (a turntable's or sequence's frames are numbered after it).
    pub output: PathBuf,
}

fn extension_in(path: &Path, extensions: &[&str]) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| extensions.iter().any(|x| e.eq_ignore_ascii_case(x)))
}

/// Scene files per stem in each folder read so far: what [`png_name`] asks of a
/// folder, read once however many of its files a batch names.
#[derive(Default)]
struct StemCounts(HashMap<PathBuf, HashMap<OsString, usize>>);

impl StemCounts {
    /// How many scene files of `stem` the folder `folder` holds.
    fn count(&mut self, folder: &Path, stem: &OsStr) -> usize {
        let stems = self.0.entry(folder.to_path_buf()).or_insert_with(|| {
            let mut stems = HashMap::new();
            for entry in std::fs::read_dir(folder).into_iter().flatten().flatten() {
                let path = entry.path();
                if let Some(stem) = path
                    .file_stem()
                    .filter(|_| extension_in(&path, &SCENE_EXTENSIONS))
                {
                    *stems.entry(stem.to_os_string()).or_insert(0) += 1;
                }
            }
            stems
        });
        stems.get(stem).copied().unwrap_or(0)
    }
}

/// The PNG's file name for `file`: `STEM.png`, or `NAME.png` (`x.glb.png`) where its
/// folder holds another scene file of the same stem. It depends on the file and its
/// folder only, never on the rest of the batch, so that shards of a library run on
/// different machines name their PNGs as one run would.
fn png_name(file: &Path, stems: &mut StemCounts) -> PathBuf {
    let stem = file.file_stem().unwrap_or(file.as_os_str());
    let folder = match file.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let itself = usize::from(file.exists() && extension_in(file, &SCENE_EXTENSIONS));
    let mut name = if stems.count(folder, stem) > itself {
        file.file_name().unwrap_or(stem).to_os_string()
    } else {
        stem.to_os_string()
    };
    name.push(".png");
    PathBuf::from(name)
}

/// The jobs of `inputs` writing into `out_dir`, in order: a file's PNG is
/// `out_dir/`[`png_name`]; a folder's .gltf and .glb files (searched with its
/// subfolders, in name order) keep their place under `out_dir/FOLDER/`. Returns the
/// problems too (an unreadable folder, two inputs that would write one PNG), each a
/// failed input.
pub fn jobs(inputs: &[PathBuf], out_dir: &Path) -> (Vec<Job>, Vec<anyhow::Error>) {
    let mut jobs = Vec::new();
    let mut problems = Vec::new();
    let mut stems = StemCounts::default();
    for input in inputs {
        if !input.is_dir() {
            jobs.push(Job {
                input: input.clone(),
                output: out_dir.join(png_name(input, &mut stems)),
            });
            continue;
        }
        let folder_name = input
            .canonicalize()
            .ok()
            .and_then(|p| p.file_name().map(PathBuf::from))
            .unwrap_or_default();
        let walk = walkdir::WalkDir::new(input)
            .follow_links(true)
            .sort_by_file_name();
        for entry in walk {
            let entry = match entry {
                Ok(entry) => entry,
                Err(e) => {
                    problems.push(
                        anyhow::Error::new(e)
                            .context(format!("cannot search {} for scene files", input.display())),
                    );
                    continue;
                }
            };
            let path = entry.path();
            if !entry.file_type().is_file() || !extension_in(path, &FOLDER_EXTENSIONS) {
                continue;
            }
            let relative = path.strip_prefix(input).unwrap_or(path);
            let place = relative.parent().unwrap_or(Path::new(""));
            jobs.push(Job {
                input: path.to_path_buf(),
                output: out_dir
                    .join(&folder_name)
                    .join(place)
                    .join(png_name(path, &mut stems)),
            });
        }
    }
    let mut named: HashMap<PathBuf, PathBuf> = HashMap::new();
    jobs.retain(|job| match named.get(&job.output) {
        Some(first) => {
            problems.push(anyhow::anyhow!(
                "{} and {} would both write {}: pass their folders instead (a folder's \
                 PNGs keep their place under its name)",
                first.display(),
                job.input.display(),
                job.output.display()
            ));
            false
        }
        None => {
            named.insert(job.output.clone(), job.input.clone());
            true
        }
    });
    (jobs, problems)
}

/// What a batch did.
pub struct Summary {
    /// Inputs found (with those that could not be searched or named).
    pub inputs: usize,
    /// Inputs that failed.
    pub failed: usize,
    /// PNG files written, of the inputs that did not fail.
    pub frames: usize,
    /// Wall time.
    pub elapsed: Duration,
}

impl Summary {
    /// The last line a batch prints.
    pub fn line(&self) -> String {
        format!(
            "snapshot: {} of {} inputs written ({} PNG files), {} failed, in {:.1} s\n",
            self.inputs - self.failed,
            self.inputs,
            self.frames,
            self.failed,
            self.elapsed.as_secs_f64()
        )
    }
}

/// Renders every input of `args` into `out_dir`, importing glTF with `options`.
/// Fails as a whole only when the device cannot be set up; each input's failure is
/// printed and counted in the summary.
pub fn run(
    args: &SnapshotArgs,
    options: phong_gltf::ImportOptions,
    out_dir: &Path,
) -> anyhow::Result<Summary> {
    let start = Instant::now();
    let device = PendingDevice::start();
    let (jobs, problems) = jobs(&args.inputs, out_dir);
    let progress = indicatif::ProgressBar::new((jobs.len() + problems.len()) as u64);
    progress.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} files, {msg}failed, {eta} left",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let failed = Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let fail = {
        let (progress, failed) = (progress.clone(), Arc::clone(&failed));
        move |what: &Path, error: &anyhow::Error| {
            let count = failed.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress.set_message(format!("{count} "));
            progress.suspend(|| {
                eprintln!(
                    "phong snapshot: {}: {}",
                    what.display(),
                    crate::report(error)
                );
            });
        }
    };
    progress.set_message("0 ");
    for problem in &problems {
        fail(Path::new("(inputs)"), problem);
        progress.inc(1);
    }
    anyhow::ensure!(
        !jobs.is_empty() || !problems.is_empty(),
        "no .gltf or .glb files in {}",
        args.inputs
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let (ctx, _) = device.wait().context("cannot set up rendering")?;
    let mut offscreen =
        Offscreen::with_context(ctx, &Scene::empty()).context("cannot set up rendering")?;

    // The loader: one scene loaded ahead, waiting in the rendezvous while the current
    // one renders (so that at most two scenes are in memory).
    let (sender, receiver) = sync_channel(0);
    let inputs: Vec<PathBuf> = jobs.iter().map(|job| job.input.clone()).collect();
    let loader = std::thread::spawn(move || {
        for (index, input) in inputs.iter().enumerate() {
            if sender
                .send((index, phong_gltf::open_scene(input, &options)))
                .is_err()
            {
                break;
            }
        }
    });
    let writer = {
        let (fail, outputs) = (fail.clone(), jobs.clone());
        PngWriter::start(
            args.force,
            Box::new(move |index, error| fail(&outputs[index].input, error)),
        )
    };
    let mut frames_of = vec![0; jobs.len()];
    let mut render_failed = Vec::new();
    for (index, import) in receiver {
        let job = &jobs[index];
        let rendered = render_job(&mut offscreen, args, job, index, import, &writer, &progress);
        match rendered {
            Ok(frames) => frames_of[index] = frames,
            Err(error) => {
                fail(&job.input, &error);
                render_failed.push(index);
            }
        }
        progress.inc(1);
    }
    let write_failures = writer.finish();
    drop(loader.join());
    progress.finish_and_clear();
    let mut failed_inputs: Vec<usize> = render_failed;
    failed_inputs.extend(write_failures.iter().map(|(index, _)| *index));
    failed_inputs.sort_unstable();
    failed_inputs.dedup();
    for &index in &failed_inputs {
        if let Some(frames) = frames_of.get_mut(index) {
            *frames = 0;
        }
    }
    Ok(Summary {
        inputs: jobs.len() + problems.len(),
        failed: failed_inputs.len() + problems.len(),
        frames: frames_of.iter().sum(),
        elapsed: start.elapsed(),
    })
}

/// Renders one input of a batch: its import's warnings printed, its scene uploaded in
/// place of the last one. Returns the PNG files handed to the writer.
fn render_job(
    offscreen: &mut Offscreen,
    args: &SnapshotArgs,
    job: &Job,
    index: usize,
    import: Result<phong_gltf::Import, phong_gltf::ImportError>,
    writer: &PngWriter,
    progress: &indicatif::ProgressBar,
) -> anyhow::Result<usize> {
    let import = import.context("cannot load it")?;
    let say = |kind: &str, text: &str| {
        progress.suspend(|| eprintln!("{kind}: {}: {text}", job.input.display()));
    };
    for warning in &import.report.warnings {
        say("warning", warning);
    }
    let reads: Arc<[PathBuf]> = import.report.files_read.into();
    let mut scene = import.scene;
    let frames = prepare(args, &job.input, &job.output, &mut scene, &reads)?;
    for note in &frames.notes {
        say("note", note);
    }
    if let Some(folder) = job.output.parent() {
        std::fs::create_dir_all(folder)
            .with_context(|| format!("cannot make the folder {}", folder.display()))?;
    }
    offscreen
        .set_scene(&scene)
        .context("cannot upload it for rendering")?;
    render_frames(
        offscreen,
        &mut scene,
        args,
        &frames,
        writer,
        index,
        &reads,
        &mut |warning| say("warning", &warning),
        &mut || {},
        &mut crate::snapshot::Timings::default(),
    )?;
    Ok(frames.outputs.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn touch(path: &Path) {
        std::fs::create_dir_all(path.parent().expect("a folder")).expect("mkdir");
        std::fs::write(path, b"{}").expect("write");
    }

    #[test]
    fn names_are_unique_and_depend_on_the_file_and_its_folder_only() {
        let root = std::env::temp_dir().join(format!("phong-batch-names-{}", std::process::id()));
        drop(std::fs::remove_dir_all(&root));
        let lib = root.join("lib");
        for file in [
            "Box/glTF/Box.gltf",
            "Box/glTF-Binary/Box.glb",
            "Box/glTF-Embedded/Box.gltf",
            "Pair/x.gltf",
            "Pair/x.glb",
            "Pair/notes.txt",
            "Pair/x.json",
        ] {
            touch(&lib.join(file));
        }
        let out = root.join("out");
        let (found, problems) = jobs(std::slice::from_ref(&lib), &out);
        assert!(problems.is_empty(), "{problems:?}");
        let names: Vec<PathBuf> = found
            .iter()
            .map(|job| {
                job.output
                    .strip_prefix(&out)
                    .expect("under out")
                    .to_path_buf()
            })
            .collect();
        let expected = [
            "lib/Box/glTF/Box.png",
            "lib/Box/glTF-Binary/Box.png",
            "lib/Box/glTF-Embedded/Box.png",
            "lib/Pair/x.glb.png",
            "lib/Pair/x.gltf.png",
        ];
        assert_eq!(names, expected.map(PathBuf::from));

        // A shard of the library (one of its folders) names its PNGs as the whole run.
        let (shard, _) = jobs(&[lib.join("Box")], &out.join("lib"));
        assert_eq!(shard, found[..3]);

        // Files named alike in different folders would write one PNG: the second is a
        // problem that names both, the first is kept.
        let (files, problems) = jobs(
            &[
                lib.join("Box/glTF/Box.gltf"),
                lib.join("Box/glTF-Embedded/Box.gltf"),
            ],
            &out,
        );
        assert_eq!(files.len(), 1);
        assert_eq!(files[0].output, out.join("Box.png"));
        assert_eq!(problems.len(), 1);
        let text = problems[0].to_string();
        assert!(
            text.contains("glTF-Embedded") && text.contains("Box.png"),
            "{text}"
        );

        // A missing file is a job (its load fails and is reported with the others').
        let (missing, problems) = jobs(&[root.join("gone.glb")], &out);
        assert!(problems.is_empty());
        assert_eq!(missing[0].output, out.join("gone.png"));
        drop(std::fs::remove_dir_all(&root));
    }
}
