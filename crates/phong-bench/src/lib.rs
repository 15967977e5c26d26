//! # phong-bench
//!
//! `phong bench`: time against error for the choices phong makes or offers, measured in
//! one run, and the numerical stability studies of the lighting model and the shadow
//! matrix. Each part of the report is a function returning a [`report::Section`]; the
//! stability studies are also what `tests/stability.rs` checks, so that every plotted
//! curve has a test with a stated bound.
//!
//! - [`cpu`]: f64 reference, f32 scalar and f32 SIMD batch lighting, 1 and 2 threads.
//! - [`gpu`]: per-vertex against per-fragment shading over sphere tessellations,
//!   specialised against generic pipelines, light culling thresholds, and the GPU cost
//!   of exact glTF falloff.
//! - [`falloff`]: GL-fitted against exact KHR falloff (cone and range window).
//! - [`materials`]: closed-form, fitted and assimp's shininess mappings against the glTF
//!   reference BRDF.
//! - [`stability`]: the hard cases, against f64 results and `phong_core::exact`'s exact
//!   rational ones.
//! - [`timing`], [`stats`], [`report`], [`plot`]: repeated timing, error statistics, the
//!   report's Markdown and CSV, and its SVG plots.
//! - [`workload`]: the deterministic lighting workloads (Mesa's benchmark and a mix).

pub mod cpu;
pub mod falloff;
pub mod gpu;
pub mod materials;
pub mod plot;
pub mod report;
pub mod stability;
pub mod stats;
pub mod timing;
pub mod workload;

use std::path::{Path, PathBuf};

use plot::{Plot, Series};
use report::{Report, Row, Section};

/// Errors of the report.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// Something a measurement needs could not be set up.
    #[error("benchmark setup failed: {0}")]
    Setup(String),
    /// A real model could not be imported.
    #[error("could not import {path}: {reason}")]
    Import {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// Rendering failed.
    #[error("rendering failed: {0}")]
    Render(#[from] phong_render::RenderError),
    /// A plot could not be drawn.
    #[error(transparent)]
    Plot(#[from] plot::PlotError),
}

/// Told about each step of the report as it starts (the CLI shows a progress bar).
pub trait Progress {
    /// A step named `what` begins.
    fn step(&mut self, what: &str);
}

impl<F: FnMut(&str)> Progress for F {
    fn step(&mut self, what: &str) {
        self(what);
    }
}

/// What [`run`] measures on.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Sizes of the measurements.
    pub sizes: Sizes,
    /// `gltf/real/` of the shared folder; `None` leaves the real models out (said in
    /// the report).
    pub real_dir: Option<PathBuf>,
    /// The bundled default scene (`assets/scenes/default.gltf`), measured beside the real
    /// models; `None` leaves it out.
    pub bundled_scene: Option<PathBuf>,
    /// The command line, for the report's provenance.
    pub command: String,
    /// UTC date and time, for the report's provenance.
    pub date: String,
}

/// Progress steps [`run`] reports for these options and this many models (real ones and
/// the bundled scene; for a progress bar's length).
#[must_use]
pub fn step_count(sizes: &Sizes, real_models: usize, gpu: bool) -> u64 {
    let cpu = 3 + real_models;
    let gpu_steps = if gpu {
        sizes.sphere_levels.len() * 2 * sizes.resolutions.len()
            + 3 * 2
            + real_models * 2
            + 6
            + 2
            + real_models
    } else {
        0
    };
    let falloff = 2;
    let materials = 2 + real_models;
    let stability = stability::STUDY_COUNT;
    (cpu + gpu_steps + falloff + materials + stability + 1) as u64
}

/// The CPU model and the number of cores the report runs on.
#[must_use]
pub fn cpu_description() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| {
            info.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_owned())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_owned());
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    format!("{model}, {cores} cores available")
}

/// Measures everything and returns the report (plots drawn by [`write_report`]).
pub fn run(options: &RunOptions, progress: &mut dyn Progress) -> Result<Report, BenchError> {
    let start = std::time::Instant::now();
    let sizes = &options.sizes;
    progress.step("Loading the real models and the GPU");
    let mut real = Vec::new();
    let mut light_models = Vec::new();
    let mut notes = Vec::new();
    if let Some(path) = &options.bundled_scene {
        let scene =
            phong_gltf::open_scene(path, &Default::default()).map_err(|e| BenchError::Import {
                path: path.clone(),
                reason: e.to_string(),
            })?;
        real.push(("bundled default scene".to_owned(), scene.scene));
    }
    match &options.real_dir {
        Some(dir) => {
            for model in REAL_MODELS {
                real.push((
                    model_name(model),
                    import_real(dir, model, &Default::default())?,
                ));
            }
            for model in REAL_LIGHT_MODELS {
                light_models.push((
                    model_name(model),
                    import_real(dir, model, &Default::default())?,
                ));
            }
        }
        None => notes.push(
            "The shared folder (`../shared/gltf/real`) was not found: the real models are \
             left out of this report."
                .to_owned(),
        ),
    }
    let ctx = match phong_render::GpuContext::headless() {
        Ok(ctx) => Some(ctx),
        Err(e) => {
            notes.push(format!(
                "No GPU adapter ({e}): the GPU sections are left out."
            ));
            None
        }
    };
    let mut sections = vec![cpu::section(sizes, &real, progress)?];
    if let Some(ctx) = &ctx {
        sections.push(gpu::shading_section(ctx, sizes, progress)?);
        let (specialisation, culling) = gpu::pipeline_section(ctx, sizes, &real, progress)?;
        sections.push(specialisation);
        sections.push(culling);
        sections.push(gpu::antialiasing_section(ctx, sizes, &real, progress)?);
        sections.push(gpu::shadow_masks_section(ctx, sizes, &real, progress)?);
    }
    sections.push(falloff::section(
        ctx.as_ref(),
        sizes,
        &light_models,
        progress,
    )?);
    sections.push(materials::section(sizes, &real, progress)?);
    let mut stability = Vec::new();
    for study in stability::all(sizes.sweep_points, progress) {
        stability.push(study.section());
    }
    if let Some(first) = sections.first_mut() {
        for note in notes {
            first.text = format!("**Note:** {note}\n\n{}", first.text);
        }
    }
    Ok(Report {
        provenance: report::Provenance {
            cpu: cpu_description(),
            adapter: ctx.as_ref().map_or_else(
                || "none".to_owned(),
                |c| {
                    format!(
                        "{} ({:?}, {:?})",
                        c.adapter_info.name, c.adapter_info.backend, c.adapter_info.device_type
                    )
                },
            ),
            date: options.date.clone(),
            command: options.command.clone(),
            quick: sizes.quick,
            seconds: start.elapsed().as_secs_f64(),
        },
        sections,
        stability,
    })
}

/// The files of a report: `ACCURACY.md`, `accuracy/results.csv` and the plots as
/// `accuracy/*.svg`, as (path relative to the output folder, contents).
pub fn report_files(report: &Report) -> Result<Vec<(PathBuf, String)>, BenchError> {
    let mut files = vec![
        (PathBuf::from("ACCURACY.md"), report.markdown("accuracy")),
        (
            PathBuf::from("accuracy/results.csv"),
            report
                .csv()
                .map_err(|e| BenchError::Setup(format!("CSV: {e}")))?,
        ),
    ];
    for section in report.sections.iter().chain(&report.stability) {
        for plot in &section.plots {
            files.push((
                Path::new("accuracy").join(format!("{}.svg", plot.file_stem)),
                plot.svg()?,
            ));
        }
    }
    Ok(files)
}

/// How much each part of the report measures.
#[derive(Clone, Debug, PartialEq)]
pub struct Sizes {
    /// `--quick`: small sizes, a minute in all.
    pub quick: bool,
    /// Timed runs per measurement (after one warm-up run).
    pub runs: usize,
    /// Vertices of the CPU batch workloads.
    pub cpu_vertices: usize,
    /// Vertices the reference and scalar evaluators are timed on.
    pub cpu_reference_vertices: usize,
    /// Sphere tessellations (rings, segments) of the shading study.
    pub sphere_levels: Vec<(u32, u32)>,
    /// Output sizes of the shading study.
    pub resolutions: Vec<(u32, u32)>,
    /// Output size of the other GPU studies.
    pub frame: (u32, u32),
    /// Timed runs per GPU frame measurement.
    pub gpu_runs: usize,
    /// Points per stability sweep.
    pub sweep_points: usize,
}

impl Sizes {
    /// The full report's sizes.
    #[must_use]
    pub fn full() -> Self {
        Self {
            quick: false,
            runs: 5,
            cpu_vertices: 1_000_000,
            cpu_reference_vertices: 100_000,
            // 100 to about 1 million triangles (2 * rings * segments).
            sphere_levels: vec![
                (5, 10),
                (10, 20),
                (16, 32),
                (32, 64),
                (64, 128),
                (128, 256),
                (256, 512),
                (512, 1024),
            ],
            resolutions: vec![(1280, 720), (1920, 1080)],
            frame: (1280, 720),
            gpu_runs: 5,
            sweep_points: 25,
        }
    }

    /// `--quick`: the same parts, small enough to finish in under a minute here.
    #[must_use]
    pub fn quick() -> Self {
        Self {
            quick: true,
            runs: 2,
            cpu_vertices: 100_000,
            cpu_reference_vertices: 10_000,
            sphere_levels: vec![(5, 10), (16, 32), (64, 128), (256, 512)],
            resolutions: vec![(640, 360)],
            frame: (640, 360),
            gpu_runs: 2,
            sweep_points: 9,
        }
    }
}

/// The real models the report uses, relative to the shared folder's `gltf/real/`.
pub const REAL_MODELS: &[&str] = &[
    "FlightHelmet/FlightHelmet.gltf",
    "2CylinderEngine/2CylinderEngine.glb",
];

/// Real models with KHR_lights_punctual spot and point lights (the falloff section).
pub const REAL_LIGHT_MODELS: &[&str] = &[
    "KHR_lights_punctual-SpecExample/lights.gltf",
    "Magnum-LightTypes/light.gltf",
];

/// Imports `relative` from `real_dir` (`../shared/gltf/real`).
pub fn import_real(
    real_dir: &Path,
    relative: &str,
    options: &phong_gltf::ImportOptions,
) -> Result<phong_scene::Scene, BenchError> {
    let path = real_dir.join(relative);
    phong_gltf::open_scene(&path, options)
        .map(|import| import.scene)
        .map_err(|e| BenchError::Import {
            path,
            reason: e.to_string(),
        })
}

/// Short name of a real model path (`FlightHelmet/FlightHelmet.gltf` -> `FlightHelmet`).
#[must_use]
pub fn model_name(relative: &str) -> String {
    relative.split('/').next().unwrap_or(relative).to_owned()
}

/// The points of `points` no other point beats on both axes (smaller is better), by x.
#[must_use]
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut sorted: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut front: Vec<(f64, f64)> = Vec::new();
    for p in sorted {
        if front.last().is_none_or(|last| p.1 < last.1) {
            front.push(p);
        }
    }
    front
}

/// The row of `section` with this case and variant.
#[must_use]
pub fn find_row<'a>(section: &'a Section, case: &str, variant: &str) -> Option<&'a Row> {
    section
        .rows
        .iter()
        .find(|r| r.case == case && r.variant == variant)
}

/// The distinct cases of `section`, in order.
#[must_use]
pub fn cases(section: &Section) -> Vec<String> {
    let mut cases: Vec<String> = Vec::new();
    for r in &section.rows {
        if !cases.contains(&r.case) {
            cases.push(r.case.clone());
        }
    }
    cases
}

/// Median time of `a` over median time of `b`, where both are timed.
#[must_use]
pub fn time_ratio(a: Option<&Row>, b: Option<&Row>) -> Option<f64> {
    Some(a?.time?.median_s / b?.time?.median_s)
}

/// How [`pareto_plot`] groups a section's rows into series.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GroupBy {
    /// One series per case, each point labelled with its variant (few points).
    Case,
    /// One series per variant, unlabelled (many cases).
    Variant,
}

/// A time-against-error plot of `section`: x from `x_of`, y the max error, series
/// grouped by `group`. Each case's Pareto front (the variants no other variant of the
/// case beats on both time and error) is drawn as a thin line: in its series' colour
/// when grouped by case, in grey when grouped by variant.
pub fn pareto_plot(
    section: &Section,
    file_stem: &str,
    title: &str,
    x_of: impl Fn(&Row) -> Option<f64>,
    x_label: &str,
    group: GroupBy,
) -> Plot {
    let point = |r: &Row| Some((x_of(r)?, r.error?.max));
    let key = |r: &Row| match group {
        GroupBy::Case => r.case.clone(),
        GroupBy::Variant => r.variant.clone(),
    };
    let mut keys: Vec<String> = Vec::new();
    for r in &section.rows {
        if !keys.contains(&key(r)) {
            keys.push(key(r));
        }
    }
    let front_of = |case: &str| {
        let points: Vec<(f64, f64)> = section
            .rows
            .iter()
            .filter(|r| r.case == case)
            .filter_map(point)
            .collect();
        pareto_front(&points)
    };
    let mut series = Vec::new();
    for k in keys {
        let (mut points, mut labels) = (Vec::new(), Vec::new());
        for r in section.rows.iter().filter(|r| key(r) == k) {
            let Some(p) = point(r) else { continue };
            points.push(p);
            if group == GroupBy::Case {
                labels.push(r.variant.clone());
            }
        }
        if !points.is_empty() {
            let mut s = Series::markers(k.clone(), points, labels);
            if group == GroupBy::Case {
                s.front = front_of(&k);
            }
            series.push(s);
        }
    }
    if group == GroupBy::Variant {
        for case in cases(section) {
            let front = front_of(&case);
            if front.len() > 1 {
                series.push(Series {
                    front,
                    ..Series::markers(format!("Pareto front: {case}"), Vec::new(), Vec::new())
                });
            }
        }
    }
    Plot {
        file_stem: file_stem.to_owned(),
        title: title.to_owned(),
        x_label: x_label.to_owned(),
        y_label: "max error (colour units; 0 drawn a decade below the smallest)".to_owned(),
        series,
        guides: vec![(stats::ONE_STEP, "1/255".to_owned())],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pareto_front_keeps_only_undominated_points() {
        let front = pareto_front(&[(1.0, 5.0), (2.0, 3.0), (3.0, 4.0), (4.0, 1.0), (0.5, 9.0)]);
        assert_eq!(front, vec![(0.5, 9.0), (1.0, 5.0), (2.0, 3.0), (4.0, 1.0)]);
    }
}
