//! The pipeline sections: specialised against generic pipelines, and the light culling
//! thresholds, on sphere grids with many lights.

use phong_render::workload::{LightKind, sphere_grid};
use phong_render::{GpuContext, RenderSettings, Shading};
use phong_scene::Scene;

use super::{GridStudy, real_model_view, study_settings, timed_render};
use crate::report::{ErrorUnit, Row, Section};
use crate::stats::ErrorAccumulator;
use crate::{BenchError, Progress, Sizes};

/// Specialised against generic pipelines, and light culling thresholds, on sphere grids
/// with many lights.
pub fn pipeline_section(
    ctx: &GpuContext,
    sizes: &Sizes,
    real: &[(String, Scene)],
    progress: &mut dyn Progress,
) -> Result<(Section, Section), BenchError> {
    let size = sizes.frame;
    let grid = 6;
    let level = (24, 48);
    let mut spec_rows = Vec::new();
    for (kind, lights) in [
        (LightKind::Point, 8),
        (LightKind::Spot, 8),
        (LightKind::Directional, 64),
    ] {
        let scene = sphere_grid(grid, level.0, level.1, lights, kind);
        let study = GridStudy::new(&scene, grid, size);
        for specialize in [true, false] {
            let variant = if specialize { "specialised" } else { "generic" };
            progress.step(&format!(
                "GPU pipelines: {lights} {kind:?} lights, {variant}"
            ));
            let settings = RenderSettings {
                specialize,
                ..study_settings(Shading::Fragment)
            };
            let m = study.measure(ctx, &scene, level, &settings, sizes.gpu_runs)?;
            spec_rows.push(m.row(
                format!(
                    "6x6 spheres, {lights} {kind:?} lights, {}x{}",
                    size.0, size.1
                ),
                variant,
            ));
        }
    }
    for (name, scene) in real {
        let (scene, view, mut off) = real_model_view(ctx, scene, size)?;
        let mut images = Vec::new();
        for specialize in [true, false] {
            let variant = if specialize { "specialised" } else { "generic" };
            progress.step(&format!("GPU pipelines: {name}, {variant}"));
            let settings = RenderSettings {
                specialize,
                ..RenderSettings::for_scene(&scene)
            };
            let (t, image) =
                timed_render(&mut off, &scene, &view, &settings, size, sizes.gpu_runs)?;
            let mut row = Row::new(
                format!("{name}, snapshot settings, {}x{}", size.0, size.1),
                variant,
            );
            row.time = Some(t);
            images.push(image);
            spec_rows.push(row);
        }
        let diff: ErrorAccumulator = images[0]
            .pixels()
            .zip(images[1].pixels())
            .map(|(a, b)| {
                (0..3)
                    .map(|c| f64::from(a.0[c].abs_diff(b.0[c])) / 255.0)
                    .fold(0.0, f64::max)
            })
            .collect();
        if let Some(row) = spec_rows.last_mut() {
            row.error = Some(diff.summary());
            row.note = "error: against the specialised image (no f64 reference for a real mesh)"
                .to_owned();
        }
    }
    let mut specialisation = Section {
        id: "gpu-specialisation",
        title: "GPU: specialised against generic pipelines".to_owned(),
        text: "Specialised pipelines leave out what a scene does not use (light kinds, \
               attenuation, cones, specular terms, textures) through WGSL override \
               constants; the generic pipeline evaluates everything. Sphere grids: per \
               fragment, error against the analytic f64 reference as in the shading \
               section. Real models: the `phong snapshot` defaults (per fragment, shadows, \
               ground, the adapter kind's anti-aliasing: FXAA on a CPU adapter) with the \
               default key and fill lights added."
            .to_owned(),
        error_unit: ErrorUnit::Colour,
        rows: spec_rows,
        ..Section::default()
    };
    let mut findings = String::from("Measured in this run:\n\n");
    for case in crate::cases(&specialisation) {
        let row = |v: &str| crate::find_row(&specialisation, &case, v);
        if let Some(ratio) = crate::time_ratio(row("generic"), row("specialised")) {
            findings.push_str(&format!(
                "- {case}: the generic pipeline takes {ratio:.2}x the specialised one's frame time.\n"
            ));
        }
    }
    specialisation.findings = findings;
    specialisation.plots.push(crate::pareto_plot(
        &specialisation,
        "specialisation_time_vs_error",
        "Specialised and generic pipelines: frame time against max error",
        |r| r.time.map(|t| t.median_s),
        "frame time (s)",
        crate::GroupBy::Case,
    ));

    // Culling thresholds: many weak attenuated lights over the grid.
    let mut cull_rows = Vec::new();
    let lights = 64;
    let scene = sphere_grid(grid, level.0, level.1, lights, LightKind::Point);
    let study = GridStudy::new(&scene, grid, size);
    let mut points = Vec::new();
    for steps in [0.0f32, 0.05, 0.25, 1.0, 4.0, 16.0] {
        progress.step(&format!("GPU light culling: threshold {steps}/255"));
        let settings = RenderSettings {
            cull_threshold: steps / 255.0,
            ..study_settings(Shading::Fragment)
        };
        let m = study.measure(ctx, &scene, level, &settings, sizes.gpu_runs)?;
        let mut row = m.row(
            format!("6x6 spheres, {lights} point lights, {}x{}", size.0, size.1),
            format!("threshold {steps}/255"),
        );
        row.parameter = Some(f64::from(steps));
        points.push((m.timing.median_s, m.error.max));
        cull_rows.push(row);
    }
    let mut culling = Section {
        id: "gpu-culling",
        title: "GPU: light culling thresholds".to_owned(),
        text: "Each draw skips the lights whose largest possible contribution to the \
               object's bounding sphere is below the threshold (0: only lights that \
               provably contribute nothing, beyond a range or outside a cone). 64 point \
               lights attenuated (1, 0, 0.05) over a 6 x 6 sphere grid; per fragment; \
               error against the analytic f64 reference with every light."
            .to_owned(),
        error_unit: ErrorUnit::Colour,
        rows: cull_rows,
        ..Section::default()
    };
    let exact = culling.rows.first().and_then(|r| r.time);
    let best = culling
        .rows
        .iter()
        .filter(|r| r.error.is_some_and(|e| e.max <= crate::stats::ONE_STEP))
        .filter_map(|r| Some((r, r.time?)))
        .min_by(|a, b| a.1.median_s.total_cmp(&b.1.median_s));
    if let (Some(exact), Some((row, time))) = (exact, best) {
        // Overlapping run ranges: the saving is not told apart from the machine's noise.
        let distinct = time.max_s < exact.min_s;
        culling.findings = format!(
            "Measured in this run: the fastest threshold whose max error stays within 1/255 \
             is {} at {:.0}% of the exact frame time ({}). Each culled light may add up to \
             the threshold, so with many lights the error grows well past it.",
            row.variant.trim_start_matches("threshold "),
            100.0 * time.median_s / exact.median_s,
            if distinct {
                "every run faster than every exact run"
            } else {
                "the runs' ranges overlap: not told apart from the noise of this machine"
            }
        );
    }
    culling.plots.push(crate::pareto_plot(
        &culling,
        "culling_time_vs_error",
        "Light culling: frame time against max error",
        |r| r.time.map(|t| t.median_s),
        "frame time (s)",
        crate::GroupBy::Case,
    ));
    Ok((specialisation, culling))
}
