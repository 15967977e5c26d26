//! `phong bench`: runs the speed-against-error report and writes it.

use std::path::{Path, PathBuf};

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

/// Arguments of `phong bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Small sizes: the same parts in under a minute.
    #[arg(long)]
    quick: bool,
    /// Folder for ACCURACY.md and accuracy/ (the CSV and the plots).
    #[arg(long, default_value = "bench-report")]
    out: PathBuf,
    /// The shared folder with gltf/real/ (the real models); left out when absent.
    #[arg(long, default_value = "../shared")]
    shared: PathBuf,
    /// The bundled scene measured beside the real models (left out when absent).
    #[arg(long, default_value = "assets/scenes/default.gltf")]
    scene: PathBuf,
    /// Replace an existing report in --out.
    #[arg(long)]
    force: bool,
}

/// Runs the report and writes its files; returns the summary line.
pub fn run(args: &BenchArgs) -> anyhow::Result<String> {
    let report_path = args.out.join("ACCURACY.md");
    anyhow::ensure!(
        args.force || !report_path.exists(),
        "{} exists: pass --force to replace it",
        report_path.display()
    );
    let real_dir = args.shared.join("gltf/real");
    let real_dir = real_dir.is_dir().then_some(real_dir);
    if real_dir.is_none() {
        eprintln!(
            "warning: {} not found: the real models are left out",
            args.shared.join("gltf/real").display()
        );
    }
    let sizes = if args.quick {
        phong_bench::Sizes::quick()
    } else {
        phong_bench::Sizes::full()
    };
    let bundled_scene = Some(args.scene.clone()).filter(|p| p.is_file());
    if bundled_scene.is_none() {
        eprintln!(
            "warning: {} not found: the bundled scene is left out",
            args.scene.display()
        );
    }
    let models = usize::from(bundled_scene.is_some())
        + if real_dir.is_some() {
            phong_bench::REAL_MODELS.len()
        } else {
            0
        };
    let options = phong_bench::RunOptions {
        sizes,
        real_dir,
        bundled_scene,
        command: std::env::args()
            .skip(1)
            .fold("phong".to_owned(), |cmd, a| format!("{cmd} {a}")),
        date: humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string(),
    };
    let bar = ProgressBar::new(phong_bench::step_count(&options.sizes, models, true));
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
            .context("progress bar template")?
            .progress_chars("=> "),
    );
    let mut progress = |what: &str| {
        bar.inc(1);
        bar.set_message(what.to_owned());
    };
    let report = phong_bench::run(&options, &mut progress).context("the report failed")?;
    bar.finish_and_clear();
    let files = phong_bench::report_files(&report).context("drawing the report")?;
    write(&args.out, &files, args.force)?;
    Ok(format!(
        "wrote {} ({} sections, {} stability studies, {} files) in {:.0} s",
        report_path.display(),
        report.sections.len(),
        report.stability.len(),
        files.len(),
        report.provenance.seconds
    ))
}

fn write(out: &Path, files: &[(PathBuf, String)], force: bool) -> anyhow::Result<()> {
    std::fs::create_dir_all(out.join("accuracy"))
        .with_context(|| format!("cannot create {}", out.join("accuracy").display()))?;
    let files: Vec<phong_convert::OutputFile> = files
        .iter()
        .map(|(path, text)| {
            phong_convert::OutputFile::bytes(out.join(path), text.clone().into_bytes())
        })
        .collect();
    // The report reads no input file: nothing can be overwritten but an old report.
    phong_convert::write_all(&files, &[], force).context("writing the report")
}
